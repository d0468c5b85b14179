"""Evaluation of whole-task skill-sequence recognition (thesis Sec. 5.3.1, Table 5.3).

The thesis judges a recognized skill sequence by two metrics [191]:

* **temporal tolerance** — the segmentation points (where one skill ends and the next
  begins) found by the algorithm against those of the ground truth, labels ignored: a
  found point within ``±t_err`` of a ground-truth point is a true positive, any other
  found point a false positive, a ground-truth point left without a found point a false
  negative, combined by the F1 score of **Eq. 5.3**, ``F1 = 2TP / (2TP + FN + FP)``, with
  ``t_err = 0.2 s`` (:func:`boundary_f1`);
* **classification by data point label** — the share of samples whose recognized label is
  the ground-truth one, **Eq. 5.4**, ``C = N_correct / N_all`` (:func:`sample_accuracy`),
  broken down into the confusion matrix of **Fig. 5.5** (:func:`confusion_matrix`).

The user study (Sec. 5.4.3) adds a third view, **Table 5.3**: whether the recognized label
sequence equals the instructed one. :func:`evaluate_sequences` computes all three over a
set of demonstrations and reports them as JSON, text and a heat map.

Sequence files recorded by the executor or converted from KROCO carry labels outside the
sequence vocabulary of Fig. 5.2; :func:`map_labels` translates them with the explicit tables
:data:`EXECUTOR_TO_SEQUENCE` and :data:`KROCO_TO_SEQUENCE` and rejects what has no
counterpart rather than guessing.

Import-light on purpose (numpy only): the plot loads matplotlib and
:mod:`~fof_framework.recognition.evaluation` when called.
"""

from __future__ import annotations

import itertools
import math
import operator
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...demo.io import SEQUENCE_LABELS, SEQUENCE_SKILLS
from ...demo.model import Segment
from .result import RecognizedSkill, as_segments

__all__ = [
    "DEFAULT_TOLERANCE_SECONDS",
    "EXECUTOR_TO_SEQUENCE",
    "KROCO_TO_SEQUENCE",
    "UNRECOGNIZED",
    "BoundaryScore",
    "ConfusionMatrix",
    "DemoEvaluation",
    "SequenceEvaluation",
    "boundary_f1",
    "confusion_matrix",
    "evaluate_sequences",
    "map_labels",
    "sample_accuracy",
    "segmentation_points",
]

DEFAULT_TOLERANCE_SECONDS = 0.2
"""The thesis' region margin ``t_err`` around a ground-truth segmentation point, s."""

UNRECOGNIZED = "(none)"
"""Confusion-matrix column of samples that no recognized skill covers. The parentheses
keep it apart from any skill name, which are identifiers."""

SequenceItem = Segment | RecognizedSkill


# -- label vocabularies ----------------------------------------------------------------

EXECUTOR_TO_SEQUENCE: Mapping[str, str] = MappingProxyType(
    {skill: label for label, skill in SEQUENCE_SKILLS.items()}
)
"""Executor skill names (the skill library, ``skills/``) to the sequence vocabulary: the
inverse of :data:`~fof_framework.demo.io.SEQUENCE_SKILLS` (move, pick, place, the gripper
skills, press, contour as themselves; press_and_slide → slide, insert → peg_in_hole,
hand_over → user — Fig. 5.2b's *user* skill is the person taking over the held object).

``fof run --record`` labels each sample with the skill of the step that is running, so
these are the labels of recorded runs. Left out, so that :func:`map_labels` rejects them,
are the skills without a counterpart among the classified and logic skills of Fig. 5.2:

* ``touch`` (exploration motion that stops at the first contact) and ``push`` (shifting an
  object by its side): the thesis classifies neither in chapter 5; calling them *press*
  or *slide* would score the recognizer against a label it was never meant to output;
* ``turn`` (turning a grasped handle): a pick, a rotation under contact and a release
  in one step, which no single Fig. 5.2 label describes;
* ``equip_device``: it produces no samples with the shipped robot (no tool changer); a
  tool change would be no skill of the thesis' vocabulary either.

The executor labels the *whole* step, including its approach and retreat motions (a
recorded ``pick`` also covers the motion to the object), whereas the thesis annotates
those as *move*; ground truth from a recording is therefore coarser than the thesis'
manual annotation, which no mapping can repair.
"""

KROCO_TO_SEQUENCE: Mapping[str, str] = MappingProxyType(
    {
        "press": "press",
        "press_and_slide": "slide",
        "contour": "contour",
        "insert": "peg_in_hole",
        "hand_over": "user",
    }
)
"""KROCO single-skill class names (:data:`~fof_framework.demo.io.KROCO_LABELS`) to the
sequence vocabulary, after the classified contact skills of Fig. 5.2b, which chapter 5
took from chapter 4's KROCO set. ``touch``, ``turn`` and ``push`` are not in Fig. 5.2b
and are therefore not mapped: :func:`map_labels` rejects them."""


def map_labels(
    labels: Iterable[str | None], *, table: Mapping[str, str], where: str
) -> list[str | None]:
    """Per-sample labels translated into the sequence vocabulary.

    Labels of :data:`~fof_framework.demo.io.SEQUENCE_LABELS` pass through, others are
    looked up in ``table`` (e.g. :data:`EXECUTOR_TO_SEQUENCE`), ``None`` (no label) stays
    ``None``.

    Args:
        labels: one label per sample.
        table: translation of foreign labels.
        where: the labels' origin for the error message, e.g. ``"run.h5, demonstration 3"``.

    Raises:
        ValueError: a label that is neither in the vocabulary nor in ``table``; the
            message names ``where``, the first sample carrying it, the label and the
            accepted labels.
    """
    vocabulary = frozenset(SEQUENCE_LABELS)
    mapped: list[str | None] = []
    for index, label in enumerate(labels):
        if label is None or label in vocabulary:
            mapped.append(label)
        elif label in table:
            mapped.append(table[label])
        else:
            accepted = ", ".join([*SEQUENCE_LABELS, *(k for k in table if k not in vocabulary)])
            raise ValueError(
                f"{where}: sample {index} has label {label!r}, which is neither a skill of the "
                f"sequence vocabulary nor mapped onto one; accepted labels: {accepted}"
            )
    return mapped


# -- segmentation points and Eq. 5.3 ---------------------------------------------------


def _sorted_without_overlap(skills: Iterable[SequenceItem], where: str = "") -> list[Segment]:
    segments = sorted(as_segments(list(skills)), key=lambda s: (s.start, s.end))
    for before, after in itertools.pairwise(segments):
        if after.start < before.end:
            raise ValueError(
                f"{where}segments overlap: {before.label!r} [{before.start}, {before.end}) "
                f"and {after.label!r} [{after.start}, {after.end})"
            )
    return segments


def segmentation_points(segments: Iterable[SequenceItem]) -> NDArray[np.int64]:
    """The segmentation points of a skill sequence: the first sample of every skill but
    the first one (sorted by start), as the points that Eq. 5.3 compares.

    The beginning of the first skill is no segmentation point: the demonstration starts
    there, whatever is recognized. Segments may come in any order and leave gaps; a gap
    contributes the start of the skill after it.

    Raises:
        ValueError: two segments overlap (the message names both).
    """
    ordered = _sorted_without_overlap(segments)
    return np.array([s.start for s in ordered[1:]], dtype=np.int64)


@dataclass(frozen=True)
class BoundaryScore:
    """Matched segmentation points (Eq. 5.3).

    Attributes:
        tp: found points matched one-to-one to a ground-truth point within the tolerance.
        fp: found points left unmatched.
        fn: ground-truth points left unmatched.
    """

    tp: int
    fp: int
    fn: int

    def __post_init__(self) -> None:
        if min(self.tp, self.fp, self.fn) < 0:
            raise ValueError(f"point counts must not be negative, got {self}")

    @property
    def precision(self) -> float:
        """``TP / (TP + FP)``; 1.0 without found points (nothing was claimed wrongly)."""
        claimed = self.tp + self.fp
        return self.tp / claimed if claimed else 1.0

    @property
    def recall(self) -> float:
        """``TP / (TP + FN)``; 1.0 without ground-truth points (nothing was missed)."""
        present = self.tp + self.fn
        return self.tp / present if present else 1.0

    @property
    def f1(self) -> float:
        """Eq. 5.3, ``2TP / (2TP + FN + FP)``.

        1.0 when neither side has a point: a demonstration of a single skill recognized
        as a single skill is segmented perfectly, and pooling it with others must not
        change their score (it adds no counts). This agrees with ``2PR / (P + R)`` of the
        precision and recall above in every case.
        """
        denominator = 2 * self.tp + self.fn + self.fp
        return 2 * self.tp / denominator if denominator else 1.0

    def __add__(self, other: BoundaryScore) -> BoundaryScore:
        """Pooled counts (Eq. 5.3 over several demonstrations)."""
        return BoundaryScore(self.tp + other.tp, self.fp + other.fp, self.fn + other.fn)

    def to_dict(self) -> dict[str, Any]:
        return {
            "tp": self.tp,
            "fp": self.fp,
            "fn": self.fn,
            "precision": self.precision,
            "recall": self.recall,
            "f1": self.f1,
        }


def _points(values: ArrayLike, what: str) -> NDArray[np.int64]:
    array = np.asarray(values)
    if array.size == 0:
        return np.zeros(0, dtype=np.int64)
    if array.ndim != 1 or not np.issubdtype(array.dtype, np.integer):
        raise ValueError(f"{what} points must be a 1-D array of sample indices, got {array!r}")
    return np.sort(array.astype(np.int64))


def boundary_f1(truth: ArrayLike, found: ArrayLike, *, tolerance: int) -> BoundaryScore:
    """Found segmentation points scored against ground-truth ones (thesis Eq. 5.3).

    A found point is a true positive when it lies within ``±tolerance`` samples
    (inclusive) of a ground-truth point that no other found point has been matched to:
    the matching is one-to-one, so two found points near one ground-truth point are one
    TP and one FP. The matching has maximum cardinality, so TP does not depend on the
    order of the points.

    Args:
        truth: ground-truth segmentation points (sample indices, any order), e.g. from
            :func:`segmentation_points`.
        found: the algorithm's segmentation points.
        tolerance: ``t_err`` in samples (``round(0.2 s · sample_rate)`` in the thesis).
    """
    tol = operator.index(tolerance)
    if tol < 0:
        raise ValueError(f"tolerance must be a non-negative number of samples, got {tol}")
    t, f = _points(truth, "ground-truth"), _points(found, "found")
    # Greedy on the sorted points is a maximum matching: let t0, f0 be the smallest
    # unmatched points. If f0 < t0 − tol, f0 is too early for every remaining truth point;
    # if f0 > t0 + tol, t0 is too early for every remaining found point. Otherwise some
    # maximum matching pairs t0 with f0: if one pairs t0–f' and t'–f0 instead, then
    # t' ≥ t0, f' ≥ f0 and |t' − f'| ≤ tol, so swapping to t0–f0, t'–f' keeps the count.
    i = j = matched = 0
    while i < len(t) and j < len(f):
        offset = int(f[j] - t[i])
        if offset < -tol:
            j += 1
        elif offset > tol:
            i += 1
        else:
            matched += 1
            i += 1
            j += 1
    return BoundaryScore(matched, len(f) - matched, len(t) - matched)


# -- per-sample labels, Eq. 5.4 and Fig. 5.5 -----------------------------------------------


def _label_pairs(
    truth_labels: Sequence[str | None], found_labels: Sequence[str | None]
) -> list[tuple[str, str | None]]:
    """The scored samples as (ground truth, recognized): samples without ground truth are
    skipped, since nothing says what they should have been."""
    if len(truth_labels) != len(found_labels):
        raise ValueError(
            f"{len(truth_labels)} ground-truth labels but {len(found_labels)} recognized labels"
        )
    return [
        (str(t), None if f is None else str(f))
        for t, f in zip(truth_labels, found_labels, strict=True)
        if t is not None
    ]


def sample_accuracy(
    truth_labels: Sequence[str | None], found_labels: Sequence[str | None]
) -> float:
    """Eq. 5.4, ``C = N_correct_labels / N_all_labels``: the share of samples whose
    recognized label is the ground-truth one.

    A recognized ``None`` (no skill covers the sample) is wrong; a sample whose ground
    truth is ``None`` is not scored. NaN when no sample has a ground truth.

    Raises:
        ValueError: the two label sequences differ in length.
    """
    pairs = _label_pairs(truth_labels, found_labels)
    if not pairs:
        return math.nan
    return sum(t == f for t, f in pairs) / len(pairs)


@dataclass(frozen=True, eq=False)
class ConfusionMatrix:
    """Samples per (ground-truth label, recognized label), as Fig. 5.5.

    Attributes:
        labels: the label of each row and column. The column :data:`UNRECOGNIZED` holds
            samples no recognized skill covers; its row is empty.
        counts: ``counts[i, j]`` samples of ground truth ``labels[i]`` recognized as
            ``labels[j]``.
    """

    labels: tuple[str, ...]
    counts: NDArray[np.int64]

    @property
    def fractions(self) -> NDArray[np.float64]:
        """Row-normalised counts: which share of each ground-truth label was recognized
        as which label (rows sum to 1; rows without samples stay 0)."""
        counts = self.counts.astype(float)
        rows = counts.sum(axis=1, keepdims=True)
        return np.divide(counts, rows, out=np.zeros_like(counts), where=rows > 0)

    @property
    def accuracy(self) -> float:
        """Eq. 5.4 over the counted samples (NaN without samples)."""
        total = int(self.counts.sum())
        return float(np.trace(self.counts)) / total if total else math.nan

    def to_dict(self) -> dict[str, Any]:
        return {
            "labels": list(self.labels),
            "counts": self.counts.tolist(),
            "fractions": self.fractions.tolist(),
        }

    def to_text(self) -> str:
        """The row-normalised matrix with two decimals, rows ground truth (Fig. 5.5)."""
        name_width = max([len("ground truth"), *map(len, self.labels)])
        cell = max([4, *map(len, self.labels)])
        lines = [
            f"{'ground truth':<{name_width}}  "
            + " ".join(f"{label:>{cell}}" for label in self.labels)
        ]
        for label, row in zip(self.labels, self.fractions, strict=True):
            lines.append(
                f"{label:<{name_width}}  " + " ".join(f"{value:>{cell}.2f}" for value in row)
            )
        return "\n".join(lines)

    def plot(self, path: str | os.PathLike[str], *, title: str | None = None) -> Path:
        """Write the row-normalised matrix as an annotated PNG heat map (like Fig. 5.5)."""
        # The single-skill report already draws exactly this plot; it only needs the
        # per-class metrics it lists, which follow from the counts.
        from ..evaluation import ClassificationReport

        counts = self.counts.astype(float)
        diagonal = np.diag(counts)
        recognized, present = counts.sum(axis=0), counts.sum(axis=1)
        precision = np.divide(
            diagonal, recognized, out=np.zeros_like(diagonal), where=recognized > 0
        )
        recall = np.divide(diagonal, present, out=np.zeros_like(diagonal), where=present > 0)
        both = precision + recall
        f1 = np.divide(2 * precision * recall, both, out=np.zeros_like(both), where=both > 0)
        report = ClassificationReport(
            labels=self.labels,
            confusion=self.counts,
            accuracy=self.accuracy,
            precision=precision,
            recall=recall,
            f1=f1,
            support=self.counts.sum(axis=1),
        )
        return report.plot_confusion(path, title=title)


def _label_order(seen: set[str], labels: Sequence[str] | None) -> list[str]:
    if labels is None:
        ordered = [c for c in SEQUENCE_LABELS if c in seen]
        return ordered + sorted(seen - set(ordered))
    ordered = [str(c) for c in labels]
    if len(set(ordered)) != len(ordered):
        raise ValueError(f"confusion-matrix labels must be distinct, got {ordered}")
    missing = sorted(seen - set(ordered))
    if missing:
        raise ValueError(f"labels {missing} occur but are not among the given labels {ordered}")
    return ordered


def confusion_matrix(
    truth_labels: Sequence[str | None],
    found_labels: Sequence[str | None],
    labels: Sequence[str] | None = None,
) -> ConfusionMatrix:
    """Confusion of per-sample labels, rows ground truth and columns recognized (Fig. 5.5).

    Args:
        truth_labels: ground-truth label per sample (``None`` samples are not counted).
        found_labels: recognized label per sample (``None``: counted in the column
            :data:`UNRECOGNIZED`).
        labels: row and column order. Default: the labels that occur, those of
            :data:`~fof_framework.demo.io.SEQUENCE_LABELS` in its order, then any other
            (e.g. the abstract ``contact`` of the symbolic stage) alphabetically.
            :data:`UNRECOGNIZED` is appended when needed.

    Raises:
        ValueError: the label sequences differ in length, or a label occurs that the
            given ``labels`` lack.
    """
    pairs = _label_pairs(truth_labels, found_labels)
    seen = {t for t, _ in pairs} | {f for _, f in pairs if f is not None}
    seen.discard(UNRECOGNIZED)
    order = _label_order(seen, labels)
    if any(f is None for _, f in pairs) and UNRECOGNIZED not in order:
        order.append(UNRECOGNIZED)
    index = {label: i for i, label in enumerate(order)}
    n = len(order)
    flat = [index[t] * n + index[UNRECOGNIZED if f is None else f] for t, f in pairs]
    counts = np.bincount(np.asarray(flat, dtype=np.int64), minlength=n * n).reshape(n, n)
    return ConfusionMatrix(tuple(order), counts.astype(np.int64))


# -- whole evaluation ------------------------------------------------------------------------


def _painted(segments: Sequence[Segment], n_samples: int, where: str) -> list[str | None]:
    labels: list[str | None] = [None] * n_samples
    for s in segments:
        if s.end > n_samples:
            raise ValueError(
                f"{where}segment {s.label!r} [{s.start}, {s.end}) ends after the "
                f"demonstration's {n_samples} samples"
            )
        labels[s.start : s.end] = [s.label] * len(s)
    return labels


def _tolerance_samples(seconds: float, sample_rate: float) -> int:
    # Half up rather than Python's half-to-even: 0.25 s at 10 Hz should be 3 samples,
    # the wider region, not 2.
    return math.floor(seconds * sample_rate + 0.5)


def _json_number(value: float) -> float | None:
    return None if math.isnan(value) else value


def _text_number(value: float, digits: int = 3) -> str:
    return "n/a" if math.isnan(value) else f"{value:.{digits}f}"


@dataclass(frozen=True)
class DemoEvaluation:
    """The metrics of one demonstration.

    Attributes:
        name: the demonstration's name.
        n_samples: its number of samples.
        tolerance_samples: ``t_err`` in its samples.
        boundaries: its segmentation points scored by Eq. 5.3.
        accuracy: Eq. 5.4 over its samples (NaN when none has a ground truth).
        truth_sequence: ground-truth labels in temporal order.
        recognized_sequence: recognized labels in temporal order.
    """

    name: str
    n_samples: int
    tolerance_samples: int
    boundaries: BoundaryScore
    accuracy: float
    truth_sequence: tuple[str, ...]
    recognized_sequence: tuple[str, ...]

    @property
    def f1(self) -> float:
        return self.boundaries.f1

    @property
    def extra_skills(self) -> int:
        """Recognized minus ground-truth skills: positive when over-segmented."""
        return len(self.recognized_sequence) - len(self.truth_sequence)

    @property
    def sequence_matches(self) -> bool:
        """Table 5.3's check mark: the recognized label sequence is the ground-truth one
        (labels compared in order; two adjacent skills of one label are two skills)."""
        return self.recognized_sequence == self.truth_sequence

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "n_samples": self.n_samples,
            "tolerance_samples": self.tolerance_samples,
            "f1": self.f1,
            "boundaries": self.boundaries.to_dict(),
            "accuracy": _json_number(self.accuracy),
            "extra_skills": self.extra_skills,
            "truth_sequence": list(self.truth_sequence),
            "recognized_sequence": list(self.recognized_sequence),
            "sequence_matches": self.sequence_matches,
        }


@dataclass(frozen=True)
class SequenceEvaluation:
    """Outcome of :func:`evaluate_sequences`: the pooled metrics and one
    :class:`DemoEvaluation` per demonstration.

    Attributes:
        tolerance_seconds: ``t_err``.
        boundaries: segmentation-point counts summed over the demonstrations (Eq. 5.3).
        confusion: per-sample confusion over all demonstrations (Fig. 5.5).
        per_demo: the demonstrations in input order.
    """

    tolerance_seconds: float
    boundaries: BoundaryScore
    confusion: ConfusionMatrix
    per_demo: tuple[DemoEvaluation, ...]

    @property
    def f1(self) -> float:
        return self.boundaries.f1

    @property
    def precision(self) -> float:
        return self.boundaries.precision

    @property
    def recall(self) -> float:
        return self.boundaries.recall

    @property
    def accuracy(self) -> float:
        """Eq. 5.4 over all samples of all demonstrations (not the mean of the
        demonstrations' accuracies: a long demonstration weighs more)."""
        return self.confusion.accuracy

    @property
    def mean_extra_skills(self) -> float:
        """Mean over demonstrations of recognized minus ground-truth skills (> 0:
        over-segmentation, the data-driven stage's weakness in Sec. 5.3.2)."""
        return float(np.mean([d.extra_skills for d in self.per_demo]))

    @property
    def mean_absolute_extra_skills(self) -> float:
        """Mean of ``|recognized − ground-truth skills|``: unlike the mean, missing skills
        in one demonstration do not hide extra ones in another."""
        return float(np.mean([abs(d.extra_skills) for d in self.per_demo]))

    @property
    def matching_sequences(self) -> int:
        """Demonstrations whose recognized sequence is the ground-truth one (Table 5.3)."""
        return sum(d.sequence_matches for d in self.per_demo)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (NaN accuracies become ``null``)."""
        return {
            "f1": self.f1,
            "precision": self.precision,
            "recall": self.recall,
            "boundaries": self.boundaries.to_dict(),
            "accuracy": _json_number(self.accuracy),
            "tolerance": {
                "seconds": self.tolerance_seconds,
                "samples": sorted({d.tolerance_samples for d in self.per_demo}),
            },
            "over_segmentation": {
                "mean_extra_skills": self.mean_extra_skills,
                "mean_absolute_extra_skills": self.mean_absolute_extra_skills,
            },
            "matching_sequences": self.matching_sequences,
            "n_demonstrations": len(self.per_demo),
            "confusion": self.confusion.to_dict(),
            "per_demo": [d.to_dict() for d in self.per_demo],
        }

    def to_text(self) -> str:
        """Summary, the confusion matrix (Fig. 5.5) and per demonstration the ground-truth
        and recognized sequences with ✓ / ✗ (Table 5.3)."""
        b = self.boundaries
        samples = int(self.confusion.counts.sum())
        correct = int(np.trace(self.confusion.counts))
        lines = [
            f"skill-sequence recognition of {len(self.per_demo)} demonstration(s)",
            f"segmentation points (Eq. 5.3, ±{self.tolerance_seconds:g} s): F1 {b.f1:.3f}, "
            f"precision {b.precision:.3f}, recall {b.recall:.3f} "
            f"(TP {b.tp}, FP {b.fp}, FN {b.fn})",
            f"per-sample accuracy (Eq. 5.4): {_text_number(self.accuracy)} "
            f"({correct} of {samples} samples)",
            f"extra skills per demonstration: mean {self.mean_extra_skills:+.2f}, "
            f"mean absolute {self.mean_absolute_extra_skills:.2f}",
            f"recognized sequence = ground truth: {self.matching_sequences} of "
            f"{len(self.per_demo)}",
            "",
            "confusion (rows: ground truth, columns: recognized; share of each row):",
            self.confusion.to_text(),
        ]
        for d in self.per_demo:
            lines += [
                "",
                f"{d.name}: {'✓' if d.sequence_matches else '✗'}  F1 {d.f1:.3f}, "
                f"accuracy {_text_number(d.accuracy)}, extra skills {d.extra_skills:+d}",
                f"  ground truth: {', '.join(d.truth_sequence)}",
                f"  recognized:   {', '.join(d.recognized_sequence)}",
            ]
        return "\n".join(lines)

    def plot_confusion(self, path: str | os.PathLike[str], *, title: str | None = None) -> Path:
        """Write the pooled row-normalised confusion matrix as a PNG heat map (Fig. 5.5)."""
        if title is None:
            title = f"accuracy {_text_number(self.accuracy)}, F1 {self.f1:.3f}"
        return self.confusion.plot(path, title=title)


def evaluate_sequences(
    pairs: Iterable[tuple[str, int, float, Sequence[SequenceItem], Sequence[SequenceItem]]],
    *,
    tolerance_seconds: float = DEFAULT_TOLERANCE_SECONDS,
    labels: Sequence[str] | None = None,
) -> SequenceEvaluation:
    """Score recognized skill sequences against the ground truth (Sec. 5.3.1, Table 5.3).

    Args:
        pairs: per demonstration ``(name, n_samples, sample_rate, truth, found)`` with the
            ground-truth and the recognized skills as segments (found may also be
            :class:`~.result.RecognizedSkill`), each set free of overlaps.
        tolerance_seconds: ``t_err``; per demonstration ``round(t_err · sample_rate)``
            samples (half up).
        labels: confusion-matrix order (see :func:`confusion_matrix`).

    Both sets of skills are painted onto the ``n_samples`` samples; a sample no
    recognized skill covers counts as wrong, one no ground-truth skill covers is not
    scored. F1 and accuracy are pooled over the demonstrations (summed counts).

    Raises:
        ValueError: no demonstrations, a segment beyond ``n_samples``, overlapping
            segments or a non-positive sample rate (naming the demonstration).
    """
    if not math.isfinite(tolerance_seconds) or tolerance_seconds < 0:
        raise ValueError(f"tolerance_seconds must be >= 0, got {tolerance_seconds}")
    demos: list[DemoEvaluation] = []
    all_truth: list[str | None] = []
    all_found: list[str | None] = []
    pooled = BoundaryScore(0, 0, 0)
    for name, n_samples, sample_rate, truth, found in pairs:
        where = f"demonstration {name!r}: "
        if operator.index(n_samples) < 1:
            raise ValueError(f"{where}needs at least one sample, got {n_samples}")
        if not (math.isfinite(sample_rate) and sample_rate > 0):
            raise ValueError(f"{where}sample rate must be positive, got {sample_rate}")
        truth_segments = _sorted_without_overlap(truth, f"{where}ground truth: ")
        found_segments = _sorted_without_overlap(found, f"{where}recognized: ")
        truth_labels = _painted(truth_segments, n_samples, f"{where}ground truth: ")
        found_labels = _painted(found_segments, n_samples, f"{where}recognized: ")
        tolerance = _tolerance_samples(tolerance_seconds, sample_rate)
        score = boundary_f1(
            segmentation_points(truth_segments),
            segmentation_points(found_segments),
            tolerance=tolerance,
        )
        demos.append(
            DemoEvaluation(
                name=str(name),
                n_samples=int(n_samples),
                tolerance_samples=tolerance,
                boundaries=score,
                accuracy=sample_accuracy(truth_labels, found_labels),
                truth_sequence=tuple(s.label for s in truth_segments),
                recognized_sequence=tuple(s.label for s in found_segments),
            )
        )
        pooled += score
        all_truth += truth_labels
        all_found += found_labels
    if not demos:
        raise ValueError("no demonstrations to evaluate")
    return SequenceEvaluation(
        tolerance_seconds=float(tolerance_seconds),
        boundaries=pooled,
        confusion=confusion_matrix(all_truth, all_found, labels),
        per_demo=tuple(demos),
    )
