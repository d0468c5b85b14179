"""The whole skill-sequence recognizer of thesis ch. 5: both SVMs and the symbolic rules.

:class:`SequenceRecognizer` bundles the window SVM (Algorithm 2), the segment SVM of the
combined recognition (Sec. 5.2.4) and the parameters of the symbolic recognition
(Algorithm 1). :meth:`~SequenceRecognizer.fit` trains both SVMs from labelled whole-task
demonstrations (and single-skill ones mapped to the sequence vocabulary);
:meth:`~SequenceRecognizer.recognize` runs the batch pipeline of Fig. 5.3 and
:meth:`~SequenceRecognizer.stream` the online one (Algorithm 3, :mod:`.online`). Both end
with the same sequence.
"""

# sklearn naming (X for feature matrices, C for the SVM regulariser) is kept on purpose.
# ruff: noqa: N803, N806

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constants import FORCE_THRESHOLD, SAMPLE_RATE, TORQUE_THRESHOLD
from ...demo.model import Demonstration, DemonstrationError, Segment
from ..features import MIN_SAMPLES
from .combined import MIN_SKILL_SECONDS, combine, fixed_gripper_skills
from .result import RecognizedSkill
from .sequence_features import segments_features
from .symbolic import GRIPPER_STEP, MIN_CONTACT, symbolic_segments
from .windowed import (
    CLASSIFIED_SKILLS,
    PREDICTION_CHUNK,
    WINDOW_C,
    WINDOW_GAMMA,
    WINDOW_STRIDE,
    WindowRecognizer,
    early_splits,
    label_runs,
    training_windows,
)

if TYPE_CHECKING:
    from .online import OnlineSequenceRecognizer

__all__ = ["SequenceRecognizer", "as_demonstration", "training_segments"]


SYMBOLIC_VIEW_PURITY = 0.8
"""Share of a symbolic segment's samples that must carry one ground-truth label for it to
be trained on as that skill (see :func:`training_segments`)."""


def training_segments(
    demonstrations: Iterable[Demonstration],
    *,
    labels: Sequence[str] = CLASSIFIED_SKILLS,
    symbolic: Callable[[Demonstration], Sequence[Segment]] | None = None,
    purity: float = SYMBOLIC_VIEW_PURITY,
) -> tuple[NDArray, NDArray]:
    """Features and labels of the complete classified-skill segments (the segment SVM's
    training data, Sec. 5.2.4 difference 1): one row per ground-truth segment of at
    least 3 samples whose label is in ``labels``.

    With ``symbolic`` (Algorithm 1 over a demonstration), also each symbolic ``move`` /
    ``contact`` segment whose samples carry one ground-truth label to at least
    ``purity``, as that label. The candidates the combined recognition scores begin and
    end where the symbolic recognition's contacts do — at 5 N, where a person's
    annotation (and the simulator's) includes the force's rise and fall — and their
    minimum force, slopes and duration differ from those of the annotated skill by
    several standard deviations; a press cut at 5 N then looked like nothing the SVM had
    seen, and lost to the moves around it. Training on both views of the same skill is
    this project's addition (docs/recognition.md, "Combined recognition").

    Raises:
        ValueError: no such segment.
    """
    wanted = set(labels)
    rows, names = [], []
    for demo in demonstrations:
        chosen = [
            (s.start, s.end, s.label)
            for s in demo.segments
            if s.label in wanted and len(s) >= MIN_SAMPLES
        ]
        if symbolic is not None and demo.labels is not None:
            truth = np.array([x or "" for x in demo.labels], dtype=object)
            known = {(a, b) for a, b, _ in chosen}
            for seg in symbolic(demo):
                if seg.label not in ("move", "contact") or len(seg) < MIN_SAMPLES:
                    continue
                values, counts = np.unique(truth[seg.start : seg.end], return_counts=True)
                best = int(np.argmax(counts))
                label = str(values[best])
                if (
                    label in wanted
                    and counts[best] >= purity * len(seg)
                    and (seg.start, seg.end) not in known
                ):
                    chosen.append((seg.start, seg.end, label))
        if chosen:
            bounds = [(a, b) for a, b, _ in chosen]
            rows.append(segments_features(demo.data, bounds, sample_rate=demo.sample_rate))
            names += [label for _, _, label in chosen]
    if not rows:
        raise ValueError(f"no labelled segment of the skills {tuple(labels)} to train on")
    return np.vstack(rows), np.array(names, dtype=object)


def as_demonstration(samples: ArrayLike | Demonstration, *, what: str) -> Demonstration:
    """``samples`` checked as a demonstration (width 15, finite, unit quaternions, g in
    [0, 1], h in {−1, 0, 1}); the error names ``what`` and the sample."""
    if isinstance(samples, Demonstration):
        return samples
    try:
        return Demonstration(samples, name=what, min_samples=1)
    except DemonstrationError as exc:
        raise ValueError(str(exc)) from None


@dataclass
class SequenceRecognizer:
    """Symbolic + data-driven skill-sequence recognition (thesis ch. 5, Fig. 5.3).

    Attributes:
        window_svm: the sliding-window SVM (Algorithm 2), trained on whole skills and
            their windows.
        segment_svm: the SVM of the combined recognition, trained on complete skills.
        force_threshold, torque_threshold: contact thresholds δ_f, δ_ϱ (5 N, 2 Nm).
        gripper_step, min_contact: the symbolic recognition's gripper and flicker
            parameters (:mod:`.symbolic`).
        min_skill: minimum skill length before merging, s (Table 5.2: 0.4 s).
        chunk: windows predicted together (:data:`~.windowed.PREDICTION_CHUNK`).
        training: provenance of the training data (files, hashes, counts).
    """

    window_svm: WindowRecognizer = field(default_factory=WindowRecognizer)
    segment_svm: WindowRecognizer = field(default_factory=WindowRecognizer)
    force_threshold: float = FORCE_THRESHOLD
    torque_threshold: float = TORQUE_THRESHOLD
    gripper_step: float = GRIPPER_STEP
    min_contact: float = MIN_CONTACT
    min_skill: float = MIN_SKILL_SECONDS
    chunk: int = PREDICTION_CHUNK
    training: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def create(
        cls, *, C: float = WINDOW_C, gamma: float = WINDOW_GAMMA, **kwargs: Any
    ) -> SequenceRecognizer:
        """An unfitted recognizer whose two SVMs have ``C`` and ``gamma`` (Table 5.2)."""
        return cls(
            window_svm=WindowRecognizer(C=C, gamma=gamma),
            segment_svm=WindowRecognizer(C=C, gamma=gamma),
            **kwargs,
        )

    def fit(
        self, demonstrations: Iterable[Demonstration], *, stride: int = WINDOW_STRIDE
    ) -> SequenceRecognizer:
        """Train both SVMs on labelled demonstrations (sequence vocabulary labels; other
        labels, e.g. the gripper skills, are not classified and left out).

        Raises:
            ValueError: no classified-skill segment, or fewer than two skill classes.
        """
        demos = list(demonstrations)
        Xw, yw = training_windows(demos, stride=stride)
        Xs, ys = training_segments(demos, symbolic=self.symbolic)
        return self.fit_features(Xw, yw, Xs, ys)

    def fit_features(
        self, Xw: ArrayLike, yw: ArrayLike, Xs: ArrayLike, ys: ArrayLike
    ) -> SequenceRecognizer:
        """Train the window SVM on rows ``Xw`` (windows and whole skills) and the segment
        SVM on rows ``Xs`` (complete skills), from :func:`~.windowed.training_windows` and
        :func:`training_segments` or a stored feature file.

        Raises:
            ValueError: fewer than two skill classes for either SVM.
        """
        for what, y in (("window", yw), ("segment", ys)):
            found = sorted({str(v) for v in np.asarray(y, dtype=object)})
            if len(found) < 2:
                raise ValueError(f"the {what} SVM needs at least two skill classes, got {found}")
        self.window_svm.fit(Xw, yw)
        self.segment_svm.fit(Xs, ys)
        return self

    @property
    def classes(self) -> tuple[str, ...]:
        """The classified skills the segment SVM scores."""
        return tuple(str(c) for c in self.segment_svm.classes_)

    # ------------------------------------------------------------------ the stages

    def symbolic(
        self, samples: ArrayLike | Demonstration, *, sample_rate: float | None = None
    ) -> tuple[Segment, ...]:
        """Stage (1a): Algorithm 1's segments (gripper skills, ``contact``, ``move``)."""
        demo = as_demonstration(samples, what="demonstration")
        return symbolic_segments(
            demo.data,
            force_threshold=self.force_threshold,
            torque_threshold=self.torque_threshold,
            gripper_step=self.gripper_step,
            min_contact=self.min_contact,
            sample_rate=sample_rate or demo.sample_rate,
        )

    def predict_samples(
        self, samples: ArrayLike | Demonstration, *, sample_rate: float | None = None
    ) -> NDArray:
        """Stage (1b): the window SVM's label of every sample (Algorithm 2), predicted in
        the chunks the online recognizer uses (cut where it consolidates early)."""
        demo = as_demonstration(samples, what="demonstration")
        rate = sample_rate or demo.sample_rate
        width = self.window_svm.window_length(rate)
        gripper = fixed_gripper_skills(
            self.symbolic(demo, sample_rate=rate), max(1, round(self.min_skill * rate))
        )
        splits = early_splits([g for g, region in gripper if region], width, self.chunk)
        return self.window_svm.predict_samples(
            demo.data, sample_rate=rate, chunk=self.chunk, splits=splits
        )

    def data_driven(
        self, samples: ArrayLike | Demonstration, *, sample_rate: float | None = None
    ) -> tuple[Segment, ...]:
        """Stage (1b) as segments: runs of equal window predictions."""
        return label_runs(self.predict_samples(samples, sample_rate=sample_rate))

    def recognize(
        self, samples: ArrayLike | Demonstration, *, sample_rate: float | None = None
    ) -> list[RecognizedSkill]:
        """The combined recognition (stages 1–4) of a whole demonstration: skills tiling
        it in time order, all consolidated.

        Raises:
            ValueError: bad samples (the message names the sample and column), or fewer
                samples than one window (0.4 s).
        """
        demo = as_demonstration(samples, what="demonstration")
        rate = sample_rate or demo.sample_rate
        self._check_length(len(demo), rate)
        return combine(
            demo.data,
            self.symbolic(demo, sample_rate=rate),
            self.data_driven(demo, sample_rate=rate),
            self.segment_svm,
            sample_rate=rate,
            min_skill=self.min_skill,
        )

    def stream(self, *, sample_rate: float = SAMPLE_RATE) -> OnlineSequenceRecognizer:
        """The online recognizer (Algorithm 3) over this recognizer's models."""
        from .online import OnlineSequenceRecognizer

        return OnlineSequenceRecognizer(self, sample_rate=sample_rate)

    def _check_length(self, n: int, rate: float) -> None:
        width = self.window_svm.window_length(rate)
        if n < width:
            raise ValueError(
                f"demonstration of {n} samples is shorter than one recognition window "
                f"({width} samples = {width / rate:g} s); record at least that long"
            )
