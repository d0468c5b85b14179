"""Demonstrations: the 15-D sample data model (thesis Eq. 3.3) and its file formats.

See :mod:`.model` (``Demonstration``, ``Segment``), :mod:`.kinematics` (velocities, wrench
norms) and :mod:`.io` (KROCO HDF5, sequence HDF5, CSV); docs/formats.md "Demonstrations".
The names below are imported on first use, so that the ``fof`` command line can register
the demonstration commands without loading numpy.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy_exports import lazy_exports

if TYPE_CHECKING:
    from .model import Demonstration, DemonstrationError, Segment, segments_from_labels

_LAZY = {
    "Demonstration": "model",
    "DemonstrationError": "model",
    "Segment": "model",
    "segments_from_labels": "model",
}


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)


__all__ = [
    "Demonstration",
    "DemonstrationError",
    "Segment",
    "segments_from_labels",
]
