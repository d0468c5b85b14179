"""Write the robot state recorded during a run as a whole-task sequence file.

The layout is the sequence format of docs/formats.md, written by
:func:`fof_framework.demo.io.write_sequence`: group ``demos/0`` with ``data`` (N × 15 at
50 Hz, thesis Eq. 3.3), ``labels`` (the skill running at each sample) and ``task``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..constants import SAMPLE_RATE
from ..demo.io import write_sequence
from ..demo.model import Demonstration


def write_sequence_file(
    path: str | Path, samples: Sequence[np.ndarray], labels: Sequence[str], task: str
) -> None:
    """Write one recorded run as ``demos/0`` of a new sequence file (atomically).

    Raises:
        DemonstrationError: samples that are not valid demonstration data, or labels that
            do not match them.
    """
    demo = Demonstration(
        np.asarray(samples, dtype=float),
        sample_rate=SAMPLE_RATE,
        name=task,
        source="fof run",
        labels=list(labels),
        attributes={"task": task},
    )
    write_sequence(path, [demo], vocabulary=None, tasks=[task])
