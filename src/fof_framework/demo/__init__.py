"""Demonstrations: the 15-D sample data model (thesis Eq. 3.3) and its file formats.

See :mod:`.model` (``Demonstration``, ``Segment``), :mod:`.kinematics` (velocities, wrench
norms) and :mod:`.io` (KROCO HDF5, sequence HDF5, CSV); docs/formats.md "Demonstrations".
"""

from __future__ import annotations

from .model import Demonstration, DemonstrationError, Segment, segments_from_labels

__all__ = [
    "Demonstration",
    "DemonstrationError",
    "Segment",
    "segments_from_labels",
]
