"""Training data of the sequence recognizer: whole-task and single-skill files (Sec. 5.3.1).

Both SVMs of :class:`~.recognizer.SequenceRecognizer` learn from demonstrations labelled
in the sequence vocabulary (:data:`~fof_framework.demo.io.SEQUENCE_LABELS`).
:func:`read_training_demonstrations` reads

* **whole-task (sequence) files** — labels of the vocabulary pass; recordings of the
  executor (``fof run --record``) carry its skill names, mapped by
  :data:`~.metrics.EXECUTOR_TO_SEQUENCE`;
* **KROCO single-skill files** — each demonstration is approach, contact, retreat
  (thesis 4.1.1); approach and retreat are ``move``, the contact gets its class mapped by
  :data:`~.metrics.KROCO_TO_SEQUENCE`. Classes without a counterpart among the classified
  skills of Fig. 5.2b (touch, turn, push) are left out, and counted.

A label no table knows is an error naming the file, the demonstration and the sample;
nothing is trained on a file that has one.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from ...demo.io import KROCO_LABELS, detect_format, read_demonstrations
from ...demo.model import Demonstration
from .metrics import EXECUTOR_TO_SEQUENCE, KROCO_TO_SEQUENCE, map_labels

__all__ = ["KROCO_PHASES", "TrainingData", "read_training_demonstrations"]

KROCO_PHASES = {"approach": "move", "retreat": "move"}
"""The free-motion phases of a KROCO demonstration in the sequence vocabulary."""


@dataclass
class TrainingData:
    """Demonstrations in the sequence vocabulary, and what was left out of each file."""

    demonstrations: list[Demonstration] = field(default_factory=list)
    files: dict[str, dict[str, object]] = field(default_factory=dict)
    """Per file: ``format``, ``demonstrations`` used, ``left_out`` (class → count)."""


def read_training_demonstrations(
    paths: Iterable[str | Path], *, kroco_left_out: Iterable[str] = ()
) -> TrainingData:
    """The demonstrations of whole-task and KROCO files, labelled in the sequence
    vocabulary (see the module docstring); KROCO demonstrations of the classes in
    ``kroco_left_out`` are left out too (and counted).

    Raises:
        DemonstrationError: a missing or malformed file.
        ValueError: a label that is neither in the vocabulary nor in a mapping table (the
            message names the file, the demonstration and the sample); a CSV file.
    """
    out = TrainingData()
    skipped = set(kroco_left_out)
    unknown = skipped - set(KROCO_LABELS)
    if unknown:
        raise ValueError(
            f"cannot leave out {sorted(unknown)}: not KROCO classes ({', '.join(KROCO_LABELS)})"
        )
    for path in map(Path, paths):
        kind = detect_format(path)
        if kind == "csv":
            raise ValueError(
                f"{path}: a CSV file holds no labelled skills to train on (expected a "
                "whole-task sequence file or a KROCO file)"
            )
        left_out: Counter[str] = Counter()
        used = 0
        for k, demo in enumerate(read_demonstrations(path, vocabulary=None)):
            where = f"{path}, demonstration {k} ({demo.name})"
            if demo.labels is None:
                raise ValueError(f"{where}: no per-sample labels to train on")
            if kind == "kroco":
                cls = demo.label or ""
                if cls not in KROCO_TO_SEQUENCE or cls in skipped:
                    left_out[cls] += 1
                    continue
                table = {**KROCO_PHASES, cls: KROCO_TO_SEQUENCE[cls]}
            else:
                table = dict(EXECUTOR_TO_SEQUENCE)
            out.demonstrations.append(
                demo.replace(labels=map_labels(demo.labels, table=table, where=where))
            )
            used += 1
        out.files[str(path)] = {
            "format": kind,
            "demonstrations": used,
            "left_out": dict(sorted(left_out.items())),
        }
    return out
