"""Common task segmentation and skill recognition (thesis Sec. 6.2.2–6.2.3, Fig. 6.3).

On the medoid time axis of :class:`~.preprocess.DemonstrationPreprocessor` (N_m samples):

1. **Contact states** (Algorithm 4): the averaged wrench [F_m, T_m] is segmented into
   in-contact (IC) and no-contact (NC) stretches by the project's
   :class:`~fof_framework.recognition.segmentation.ContactSegmenter` (δ_f = 5 N,
   δ_ϱ = 2 Nm; rising edge of either norm starts IC, both below ends it; NC gaps shorter
   than 0.25 s are merged). The wrench is already low-passed by the pre-processing, so the
   segmenter's own filter is off.
2. **Gripper states**: the gripper events of every trial are detected on its
   pre-processed (unwarped) opening g (:func:`gripper_events`), mapped onto the medoid axis
   through the trial's DTW path (:meth:`~.preprocess.DemonstrationPreprocessor.to_medoid_index`)
   and averaged over the trials: n̄_GC = (1/I) Σ_i n_GC^[i] (rounded), likewise n̄_GO.
   The NC stretch that ends with a gripper event is labelled GC or GO.
3. **Skills** (Fig. 6.3): NC followed by IC → HE (data [S_NC, S_IC]); GC → GC; GO → GO;
   a remaining NC → MO.

A segment is ``[start, end)`` on the medoid axis (end exclusive) with the per-trial data
S_s ∈ R^{I×N_s×15} taken from C (the thesis' S_s ∈ R^{I×N_s×13} is ``data[..., :13]``; the
gripper columns are kept for the GC/GO skills).

Decisions where the thesis is silent:

* a gripper event is the last sample before the opening g starts to move by more than
  :data:`GRIPPER_CHANGE` (a hysteresis on g, robust to a slow squeeze, to the jump idle
  removal leaves and to the creep of a held object, :data:`GRIPPER_JITTER`); its segment
  *includes* that sample, so the GC/GO key point (last sample, p_g,r of Sec. 6.3.1) is
  the pose at which the gripper was actuated. Only g is used: the grasp status h tells a
  pick from a closing on nothing, a distinction GC/GO of Fig. 6.3 do not make, and h
  reads 0 while the fingers move, which makes it no better a clock;
* every trial must show the same gripper actions in the same order, and every trial must
  itself be in contact (its warped wrench over the thresholds) somewhere in every averaged
  IC segment; otherwise the demonstrations have no common segmentation and
  :class:`SegmentationError` says so ("demonstrations of different tasks");
* a gripper event inside an IC segment, and an IC segment with no NC stretch before it
  (contact at the very start, or right at a gripper event) are errors: Fig. 6.3 has no
  skill for them;
* a task without any contact is a valid segmentation (GC/GO/MO only); it is the task
  learner (:class:`~.learner.ExplorationTaskLearner`) that rejects it when an exploration
  skill is required.
"""

# sklearn naming (X for the data handed to fit) is kept on purpose.
# ruff: noqa: N803

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, clone

from fof_framework.demo.model import FORCE, GRIPPER, POSITION, TORQUE, Demonstration
from fof_framework.recognition.segmentation import ContactSegment, ContactSegmenter

from .preprocess import DemonstrationPreprocessor

__all__ = [
    "GRIPPER_CHANGE",
    "GRIPPER_JITTER",
    "GripperEvent",
    "SegmentLabel",
    "SegmentationError",
    "SegmentedSkill",
    "SkillKind",
    "TaskSegment",
    "TaskSegmenter",
    "gripper_events",
    "segments_to_skills",
]

SegmentLabel = Literal["NC", "IC", "GC", "GO"]
"""Segment labels of Sec. 6.2.2."""
SkillKind = Literal["HE", "GC", "GO", "MO"]
"""Skill kinds of Sec. 6.2.3: haptic exploration, gripper close, gripper open, move."""

GRIPPER_CHANGE = 0.05
"""Change of the normalised opening g (0 closed … 1 open) from its last extreme that counts
as a gripper action (4 mm of an 80 mm stroke; thesis: not given). Well above the jitter of
a still gripper, well below any grasp (a finger stroke onto an object moves it by ≥ 0.1)."""


GRIPPER_JITTER = 0.01
"""Creep of g (0.8 mm of an 80 mm stroke) that still counts as "not moving" when the start
of a gripper action is located (:func:`gripper_events`)."""


class SegmentationError(ValueError):
    """The demonstrations have no common segmentation (e.g. demonstrations of different tasks)."""


@dataclass(frozen=True, slots=True)
class GripperEvent:
    """Gripper action ``kind`` (GC close, GO open) commanded at sample ``index``."""

    kind: Literal["GC", "GO"]
    index: int


def gripper_events(
    data: ArrayLike,
    *,
    change: float = GRIPPER_CHANGE,
    jitter: float = GRIPPER_JITTER,
    column: int = GRIPPER,
) -> list[GripperEvent]:
    """Gripper close/open events of one (N, 15) trial (or an (N,) opening) from its g.

    A hysteresis (Schmitt trigger) on g: the running maximum (minimum) since the last
    event is tracked; once g falls below it by more than ``change`` a GC event (rises above
    it, a GO event) is recorded at the last sample before the fingers started to move:
    the last sample, up to the trigger, still within ``jitter`` of the extreme (a held
    object lets the reading creep by a fraction of a millimetre, so "the last sample *at*
    the extreme" would be too early). Events therefore alternate GC, GO, GC, …

    Returns:
        The events in time order.
    """
    g = np.asarray(data, dtype=float)
    g = g[:, column] if g.ndim == 2 else g
    events: list[GripperEvent] = []
    if len(g) == 0:
        return events
    hi_val, hi_idx = g[0], 0
    lo_val, lo_idx = g[0], 0
    state: Literal["GC", "GO"] | None = None  # last event seen
    for t in range(1, len(g)):
        v = g[t]
        if v >= hi_val:
            hi_val, hi_idx = v, t
        if v <= lo_val:
            lo_val, lo_idx = v, t
        if state != "GC" and v < hi_val - change:
            still = np.flatnonzero(g[hi_idx : t + 1] >= hi_val - jitter)
            events.append(GripperEvent("GC", hi_idx + int(still[-1])))
            state = "GC"
            lo_val, lo_idx = v, t
        elif state != "GO" and v > lo_val + change:
            still = np.flatnonzero(g[lo_idx : t + 1] <= lo_val + jitter)
            events.append(GripperEvent("GO", lo_idx + int(still[-1])))
            state = "GO"
            hi_val, hi_idx = v, t
    return events


@dataclass(frozen=True, eq=False)
class TaskSegment:
    """Segment ``label`` on the medoid axis, samples ``start`` … ``end − 1``.

    Attributes:
        data: S_s, the per-trial samples (I, end − start, 15) from C.
    """

    label: SegmentLabel
    start: int
    end: int
    data: NDArray[np.float64] = field(repr=False)

    def __len__(self) -> int:
        return self.end - self.start


@dataclass(frozen=True, eq=False)
class SegmentedSkill:
    """A recognized skill R_r of Sec. 6.2.3 (a ``RecognizedSkill``-like record).

    Attributes:
        index: r, position in the skill sequence (0-based, as the labels of Fig. 6.9).
        kind: HE, GC, GO or MO.
        start, end: its samples on the medoid axis, ``[start, end)``.
        data: the per-trial data R_r ∈ R^{I×N_r×15} (HE: [S_NC, S_IC] stacked in time).
        contact_start: HE only: the index into ``data`` at which the IC part begins
            (``data[:, contact_start:]`` is S_IC); ``None`` for the other kinds.
    """

    index: int
    kind: SkillKind
    start: int
    end: int
    data: NDArray[np.float64] = field(repr=False)
    contact_start: int | None = None

    @property
    def name(self) -> str:
        """Label as in Fig. 6.9, kind and sequence number (``HE0``, ``GC2`` …)."""
        return f"{self.kind}{self.index}"

    @property
    def positions(self) -> NDArray[np.float64]:
        """P_r, the (I, N_r, 3) positions."""
        return self.data[:, :, POSITION]

    @property
    def key_points(self) -> NDArray[np.float64]:
        """K_r ∈ R^{I×3}: the goal position p_g,r^[i] = last sample of R_r^[i] (Sec. 6.3.1)."""
        return self.data[:, -1, POSITION]

    def __len__(self) -> int:
        return self.end - self.start


def segments_to_skills(segments: Sequence[TaskSegment]) -> list[SegmentedSkill]:
    """Fig. 6.3: (NC, IC) → HE, GC → GC, GO → GO, NC → MO, in sequence order.

    Raises:
        SegmentationError: an IC segment not directly preceded by an NC segment.
    """
    skills: list[SegmentedSkill] = []
    pending: TaskSegment | None = None  # an NC that may start an HE
    kinds: dict[str, SkillKind] = {"GC": "GC", "GO": "GO", "NC": "MO"}

    def add(kind: SkillKind, start: int, end: int, data: NDArray, contact: int | None) -> None:
        skills.append(SegmentedSkill(len(skills), kind, start, end, data, contact))

    for seg in segments:
        if seg.label == "IC":
            if pending is None:
                where = (
                    "at the start of the demonstrations"
                    if seg.start == 0
                    else "right after a gripper action"
                )
                raise SegmentationError(
                    f"contact segment [{seg.start}, {seg.end}) {where} has no free motion (NC) "
                    "before it; Fig. 6.3 recognises contact only as the end of a haptic "
                    "exploration (NC, IC) → HE"
                )
            data = np.concatenate([pending.data, seg.data], axis=1)
            add("HE", pending.start, seg.end, data, len(pending))
            pending = None
            continue
        if pending is not None:
            add("MO", pending.start, pending.end, pending.data, None)
            pending = None
        if seg.label == "NC":
            pending = seg
        else:
            add(kinds[seg.label], seg.start, seg.end, seg.data, None)
    if pending is not None:
        add("MO", pending.start, pending.end, pending.data, None)
    return skills


def _norm(x: NDArray) -> NDArray:
    return np.asarray(np.linalg.norm(x, axis=-1))


class TaskSegmenter(BaseEstimator):
    """Sec. 6.2.2–6.2.3: common segmentation of I trials and the skills of Fig. 6.3.

    ``fit(demonstrations)`` pre-processes the trials (a clone of ``preprocessor``), or
    takes an already fitted :class:`DemonstrationPreprocessor` as ``X``.

    Args:
        preprocessor: the pre-processing (default: :class:`DemonstrationPreprocessor()`).
        contact_segmenter: Algorithm 4 (default: ``ContactSegmenter()`` — 5 N, 2 Nm,
            0.25 s gap merging); it is applied to the 6 averaged wrench columns, so only
            its thresholds, gap and minimum length matter (its own low-pass is not used:
            the wrench is already filtered).
        gripper_change: hysteresis of :func:`gripper_events`.

    Attributes:
        preprocessor_: the fitted pre-processing.
        contacts_: IC segments of the averaged wrench (medoid axis).
        gripper_events_: per trial, its events on the pre-processed trial's axis.
        gripper_indices_: (I, E) event indices mapped onto the medoid axis.
        gripper_kinds_: the E event kinds (common to all trials).
        mean_gripper_indices_: (E,) n̄ (rounded mean over trials).
        segments_: the segment list S (time order, covering all N_m samples).
        skills_: the recognized skills R (Fig. 6.3).

    Raises (from fit):
        SegmentationError: no common segmentation (see the module docstring).
    """

    def __init__(
        self,
        preprocessor: DemonstrationPreprocessor | None = None,
        contact_segmenter: ContactSegmenter | None = None,
        gripper_change: float = GRIPPER_CHANGE,
    ) -> None:
        self.preprocessor = preprocessor
        self.contact_segmenter = contact_segmenter
        self.gripper_change = gripper_change

    def _segmenter(self, rate: float) -> ContactSegmenter:
        base = self.contact_segmenter if self.contact_segmenter is not None else ContactSegmenter()
        params = base.get_params()
        params.update(
            force_columns=(0, 1, 2),
            torque_columns=(3, 4, 5),
            lowpass_cutoff=None,
            sample_rate=rate,
        )
        return ContactSegmenter(**params)

    def fit(
        self,
        X: DemonstrationPreprocessor | Sequence[ArrayLike | Demonstration],
        y: Any = None,
    ) -> TaskSegmenter:
        """Segment the demonstrations ``X``; ``y`` is ignored. Returns ``self``."""
        change = self.gripper_change
        real = isinstance(change, numbers.Real) and not isinstance(change, bool)
        if not (real and math.isfinite(change) and change > 0):
            raise ValueError(f"gripper_change must be a finite number > 0, got {change!r}")
        if isinstance(X, DemonstrationPreprocessor):
            if not hasattr(X, "aligned_"):
                raise ValueError("the DemonstrationPreprocessor passed as X is not fitted")
            pre = X
        else:
            base = (
                self.preprocessor if self.preprocessor is not None else DemonstrationPreprocessor()
            )
            pre = clone(base).fit(X)
        rate = float(pre.sample_rate)
        segmenter = self._segmenter(rate)
        contacts = segmenter.segment(pre.wrench_mean_)
        self._check_trial_contacts(pre, contacts, segmenter)
        events = [gripper_events(t, change=float(change)) for t in pre.trials_]
        kinds = self._common_kinds(events)
        indices = np.array(
            [[pre.to_medoid_index(i, e.index) for e in ev] for i, ev in enumerate(events)],
            dtype=np.intp,
        ).reshape(pre.n_trials_, len(kinds))
        mean = np.round(indices.mean(axis=0)).astype(np.intp) if len(kinds) else indices[0]
        self.preprocessor_ = pre
        self.contacts_ = contacts
        self.gripper_events_ = events
        self.gripper_indices_ = indices
        self.gripper_kinds_ = kinds
        self.mean_gripper_indices_ = mean
        self.segments_ = self._segments(pre, contacts, kinds, mean)
        self.skills_ = segments_to_skills(self.segments_)
        return self

    @staticmethod
    def _common_kinds(events: list[list[GripperEvent]]) -> tuple[Literal["GC", "GO"], ...]:
        sequences = [tuple(e.kind for e in ev) for ev in events]
        first = sequences[0]
        for i, seq in enumerate(sequences[1:], start=1):
            if seq != first:
                raise SegmentationError(
                    "demonstrations of different tasks: trial 0 has the gripper actions "
                    f"({', '.join(first) or 'none'}) but trial {i} has "
                    f"({', '.join(seq) or 'none'}); every trial must open and close the "
                    "gripper the same number of times in the same order"
                )
        return first

    @staticmethod
    def _check_trial_contacts(
        pre: DemonstrationPreprocessor,
        contacts: list[ContactSegment],
        segmenter: ContactSegmenter,
    ) -> None:
        """Every trial is itself in contact somewhere in every averaged IC segment."""
        f_thr = float(segmenter.force_threshold)
        t_thr = float(segmenter.torque_threshold)
        for seg in contacts:
            part = pre.aligned_[:, seg.start : seg.end]
            f = _norm(part[:, :, FORCE]).max(axis=1)
            t = _norm(part[:, :, TORQUE]).max(axis=1)
            for i in range(pre.n_trials_):
                if not (f[i] > f_thr or t[i] > t_thr):
                    raise SegmentationError(
                        f"trial {i} is not in contact during the averaged contact segment "
                        f"[{seg.start}, {seg.end}) (max |f| = {f[i]:.3g} N, max |τ| = "
                        f"{t[i]:.3g} Nm; thresholds {f_thr:g} N / {t_thr:g} Nm): the trials "
                        "have no common segmentation (demonstrations of different tasks?)"
                    )

    @staticmethod
    def _segments(
        pre: DemonstrationPreprocessor,
        contacts: list[ContactSegment],
        kinds: tuple[Literal["GC", "GO"], ...],
        mean: NDArray[np.intp],
    ) -> list[TaskSegment]:
        n = pre.n_samples_
        c = pre.aligned_
        for kind, idx in zip(kinds, mean, strict=True):
            for seg in contacts:
                if seg.start <= idx < seg.end:
                    raise SegmentationError(
                        f"the averaged gripper action {kind} at sample {int(idx)} lies inside "
                        f"the contact segment [{seg.start}, {seg.end}); gripper actions are "
                        "segmented only within free motion (NC), Sec. 6.2.2"
                    )
        # boundaries: (position, label of the segment that ends there)
        ends: list[tuple[int, SegmentLabel]] = []
        for seg in contacts:
            ends.append((seg.start, "NC"))
            ends.append((seg.end, "IC"))
        ends.extend((int(idx) + 1, kind) for kind, idx in zip(kinds, mean, strict=True))
        ends.sort(key=lambda e: e[0])
        segments: list[TaskSegment] = []
        start = 0
        for end, label in ends:
            if end > start:
                segments.append(TaskSegment(label, start, end, c[:, start:end].copy()))
            elif label in ("GC", "GO"):
                raise SegmentationError(
                    f"the averaged gripper actions collide at sample {end - 1}: two events "
                    "on one sample (demonstrations of different tasks?)"
                )
            start = max(start, end)
        if start < n:
            segments.append(TaskSegment("NC", start, n, c[:, start:n].copy()))
        return segments
