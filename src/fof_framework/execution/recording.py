"""Write the robot state recorded during a run as a whole-task sequence file.

Layout (the sequence format of docs/formats.md): HDF5 group ``demos/<k>`` with dataset
``data`` (N × 15 float64: ``[p, q_xyzw, f, τ, g, h]`` at 50 Hz, thesis Eq. 3.3) and
dataset ``labels`` (N UTF-8 strings: the skill running at each sample), attribute
``task`` on the group, and ``sample_rate`` on the file.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..robot import SAMPLE_WIDTH
from .executor import SAMPLE_RATE


def write_sequence_file(
    path: str | Path, samples: Sequence[np.ndarray], labels: Sequence[str], task: str
) -> None:
    """Write one recorded run as ``demos/0`` of a new sequence file (atomically).

    Raises:
        ValueError: samples of the wrong width, or labels that do not match them.
    """
    import h5py

    data = np.asarray(samples, dtype=float).reshape(-1, SAMPLE_WIDTH)
    if len(labels) != len(data):
        raise ValueError(f"{len(labels)} labels for {len(data)} samples")
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent or ".")
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as handle:
            handle.attrs["sample_rate"] = SAMPLE_RATE
            group = handle.create_group("demos/0")
            group.attrs["task"] = task
            group.create_dataset("data", data=data)
            group.create_dataset(
                "labels", data=np.array(labels, dtype=object), dtype=h5py.string_dtype()
            )
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
