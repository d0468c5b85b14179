"""Write the robot state recorded during a run as a whole-task sequence file.

The layout is the sequence format of docs/formats.md, written by
:func:`fof_framework.demo.io.write_sequence`: group ``demos/0`` with ``data`` (N × 15 at
50 Hz, thesis Eq. 3.3), ``labels`` (the skill running at each sample), ``task`` and one
segment per executed step, so that two consecutive steps of the same skill stay two.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..constants import SAMPLE_RATE
from ..demo.io import write_sequence
from ..demo.model import Demonstration, Segment


def step_segments(labels: Sequence[str], steps: Sequence[int]) -> list[Segment]:
    """One segment per maximal run of equal (step index, skill) pairs (end exclusive).

    Samples before the first step carry step index −1 and form a segment of their own.
    """
    if len(labels) != len(steps):
        raise ValueError(f"{len(labels)} labels for {len(steps)} step indices")
    segments: list[Segment] = []
    start = 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or (steps[i], labels[i]) != (steps[start], labels[start]):
            segments.append(Segment(start, i, labels[start]))
            start = i
    return segments


def write_sequence_file(
    path: str | Path,
    samples: Sequence[np.ndarray],
    labels: Sequence[str],
    task: str,
    steps: Sequence[int] | None = None,
) -> None:
    """Write one recorded run as ``demos/0`` of a new sequence file (atomically).

    ``steps`` (the step index of each sample) splits consecutive steps of the same skill
    into separate segments; without it segments are the runs of equal labels.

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
        segments=None if steps is None else step_segments(labels, steps),
        attributes={"task": task},
    )
    write_sequence(path, [demo], vocabulary=None, tasks=[task])
