"""Online segmentation with immediate feedback (thesis Sec. 5.2.5, Algorithm 3, Fig. 5.4).

:class:`OnlineSequenceRecognizer` takes one sample at a time and keeps the task
representation up to date while the person demonstrates:

* **preliminary** (Fig. 5.4 yellow): the samples after the symbolic recognition's last
  completed skill carry the window SVM's current labels;
* **symbolic** (green): a skill the symbolic recognition has ended; a ``contact`` gets
  the skill the segment SVM scores best for the whole contact (Fig. 5.4a);
* **consolidated** (turquoise): once the symbolic recognition detects the end of a
  gripper skill — a fixed segmentation point — everything before it is run through the
  combined recognition (:mod:`.combined`) and no longer changes (Fig. 5.4b); at
  :meth:`~OnlineSequenceRecognizer.finish` the rest is (Fig. 5.4c).

:meth:`~OnlineSequenceRecognizer.push` returns the changes as
:class:`SequenceUpdate` s: "from position ``first`` on, the sequence is now ``skills``".
Because the window predictions are made in the batch's chunks and the combined
recognition is local to the stretches between gripper skills, the final sequence is
exactly :meth:`SequenceRecognizer.recognize`'s. Memory holds the samples since the last
gripper skill (plus one window), not the whole demonstration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constants import SAMPLE_RATE
from ...demo.model import GRASP, GRIPPER, WIDTH, Segment
from ..features import MIN_SAMPLES
from .combined import absorb_short_region, combine_region
from .recognizer import SequenceRecognizer
from .result import RecognizedSkill
from .sequence_features import segments_features
from .symbolic import GRIPPER_SKILLS, SymbolicRecognizer
from .windowed import chunk_rows, grid_stop, label_lead, label_runs

__all__ = ["OnlineSequenceRecognizer", "SequenceUpdate"]

_FINITE_COLUMNS = slice(0, 13)  # pose and wrench; g and h are range-checked


@dataclass(frozen=True)
class SequenceUpdate:
    """From position ``first`` of the task representation on, it is now ``skills``."""

    first: int
    skills: tuple[RecognizedSkill, ...]


class OnlineSequenceRecognizer:
    """Algorithm 3, sample by sample (see the module docstring).

    Args:
        recognizer: a fitted :class:`~.recognizer.SequenceRecognizer`.
        sample_rate: samples per second of the stream.
    """

    def __init__(self, recognizer: SequenceRecognizer, *, sample_rate: float = SAMPLE_RATE):
        self.recognizer = recognizer
        self.sample_rate = float(sample_rate)
        self._width = recognizer.window_svm.window_length(self.sample_rate)
        self._min_skill = max(1, round(recognizer.min_skill * self.sample_rate))
        self._lead = label_lead(self._width)
        self._symbolic = SymbolicRecognizer(
            force_threshold=recognizer.force_threshold,
            torque_threshold=recognizer.torque_threshold,
            gripper_step=recognizer.gripper_step,
            min_contact=recognizer.min_contact,
            sample_rate=self.sample_rate,
        )
        self._n = 0
        self._rows: list[NDArray] = []  # samples from index _row0 on
        self._row0 = 0
        self._labels: list[str] = []  # sample labels (windows' centres) from _label0 on
        self._label0 = 0
        self._next_end = self._width - 1  # first window end of the next chunk
        self._last_label = ""  # the latest window's prediction
        self._fixed = 0  # samples before this are consolidated
        self._consolidated: list[RecognizedSkill] = []
        self._pending: list[Segment] = []  # symbolic segments since _fixed
        self._symbolic_view: list[RecognizedSkill] = []
        self._waiting: list[Segment] = []  # gripper skills waiting for predictions
        self._shown: tuple[RecognizedSkill, ...] = ()
        self._finished = False
        self._changed = False  # something the view is made of changed since _publish

    # ------------------------------------------------------------------ public

    @property
    def samples_seen(self) -> int:
        """Samples pushed so far."""
        return self._n

    @property
    def sequence(self) -> tuple[RecognizedSkill, ...]:
        """The current task representation (consolidated, symbolic, preliminary)."""
        return self._shown

    @property
    def buffered_samples(self) -> int:
        """Samples held in memory (those since the last gripper skill, plus a window)."""
        return len(self._rows)

    def push(self, sample: ArrayLike) -> list[SequenceUpdate]:
        """Add the next (15,) sample; the changes of the task representation (often none).

        Raises:
            ValueError: wrong width, NaN/inf in pose or wrench, g outside [0, 1] or h
                outside {−1, 0, 1} (naming the sample); the recognizer is unchanged.
            RuntimeError: after :meth:`finish`.
        """
        if self._finished:
            raise RuntimeError("the demonstration is finished; start a new stream()")
        row, values = self._check(sample)
        self._rows.append(row)
        self._n += 1
        self._predict_ready(final=False)
        for seg in self._symbolic.push_checked(values):
            self._changed = True
            self._pending.append(seg)
            if seg.label in GRIPPER_SKILLS:
                self._waiting.append(seg)
            else:
                self._symbolic_view.append(self._symbolic_skill(seg))
        self._consolidate_ready()
        return self._publish()

    def finish(self) -> list[SequenceUpdate]:
        """End of the demonstration: consolidate the rest (Fig. 5.4c).

        Raises:
            ValueError: fewer samples than one recognition window.
        """
        if self._finished:
            return []
        self.recognizer._check_length(self._n, self.sample_rate)
        self._finished = True
        self._predict_ready(final=True)
        self._labels += [self._last_label] * self._lead  # the last samples: the last window's
        self._pending += self._symbolic.finish()
        self._consolidate_ready()
        self._consolidate(self._n)
        return self._publish()

    # ------------------------------------------------------------------ internals

    def _check(self, sample: ArrayLike) -> tuple[NDArray, list[float]]:
        """The sample as an array and as a list (the symbolic recognition's form)."""
        where = f"sample {self._n}"
        row = np.asarray(sample, dtype=float)
        if row.shape != (WIDTH,):
            raise ValueError(f"{where}: expected {WIDTH} values, got shape {row.shape}")
        values = row.tolist()
        if not all(map(math.isfinite, values[_FINITE_COLUMNS])):
            column = next(k for k, v in enumerate(values) if not math.isfinite(v))
            raise ValueError(f"{where}: NaN or inf in column {column}")
        if not 0.0 <= values[GRIPPER] <= 1.0:
            raise ValueError(f"{where}: gripper opening g = {values[GRIPPER]} outside [0, 1]")
        if values[GRASP] not in (-1.0, 0.0, 1.0):
            raise ValueError(f"{where}: grasp status h = {values[GRASP]} not in {{-1, 0, 1}}")
        return row, values

    def _block(self, lo: int, hi: int) -> NDArray:
        return np.array(self._rows[lo - self._row0 : hi - self._row0])

    def _around(self, lo: int, hi: int) -> tuple[NDArray, int]:
        """The samples ``[lo, hi)`` with the one before and after where there are (for
        the central differences at the ends), and the index of the first."""
        first = max(self._row0, lo - 1)
        return self._block(first, min(self._n, hi + 1)), first

    def _predict_ready(self, *, final: bool, until: int | None = None) -> None:
        """Window predictions of every chunk whose samples are all in; with ``until``,
        also the windows ending before it at once (:func:`~.windowed.early_splits`)."""
        width, chunk = self._width, self.recognizer.chunk
        while self._next_end < self._n:
            stop = grid_stop(self._next_end, width, chunk)
            if until is not None and self._next_end < until < stop:
                self._predict(range(self._next_end, until))
                continue
            if not final and stop >= self._n:
                return  # its last window's sample after it has not come yet
            self._predict(range(self._next_end, min(stop, self._n)))

    def _predict(self, ends: range) -> None:
        width = self._width
        lo, hi = chunk_rows(ends, self._n, width)
        svm = self.recognizer.window_svm
        labels = [str(y) for y in svm.predict_ends(self._block(lo, hi), lo, ends)]
        if not self._labels and self._label0 == 0:  # before the first window's centre
            labels = [labels[0]] * (width - 1 - self._lead) + labels
        self._labels += labels  # sample labels: window end e labels sample e − lead
        self._last_label = labels[-1]
        self._next_end = ends.stop
        self._changed = True

    def _predicted_until(self) -> int:
        return self._label0 + len(self._labels)

    def _symbolic_skill(self, seg: Segment) -> RecognizedSkill:
        if seg.label != "contact" or len(seg) < MIN_SAMPLES:
            return RecognizedSkill(seg.start, seg.end, seg.label, {}, "symbolic")
        svm = self.recognizer.segment_svm
        rows, first = self._around(seg.start, seg.end)
        bounds = [(seg.start - first, seg.end - first)]
        z = svm.decision_function(segments_features(rows, bounds, sample_rate=self.sample_rate))[0]
        classes = [str(c) for c in svm.classes_]
        best = classes[int(np.argmax(z))]
        scores = dict(zip(classes, z, strict=True))
        return RecognizedSkill(seg.start, seg.end, best, scores, "symbolic")

    def _consolidate_ready(self) -> None:
        """Consolidate up to each detected gripper skill, predicting what it needs."""
        while self._waiting:
            gripper = absorb_short_region(self._fixed, self._waiting[0], self._min_skill)
            if gripper.start > self._fixed and gripper.start > self._predicted_until():
                needed = gripper.start + self._lead  # windows ending before this
                if needed <= self._width - 1 or needed > self._waiting[0].end:
                    return  # its windows need samples still to come: the regular chunk
                self._predict_ready(final=False, until=needed)
            self._waiting.pop(0)
            self._consolidate(gripper.start)
            self._consolidated.append(RecognizedSkill(gripper.start, gripper.end, gripper.label))
            self._fixed = gripper.end
            self._pending = [s for s in self._pending if s.start >= gripper.end]
            self._trim()

    def _consolidate(self, hi: int) -> None:
        """The combined recognition of ``[_fixed, hi)``."""
        lo = self._fixed
        self._symbolic_view = [s for s in self._symbolic_view if s.start >= hi]
        if hi <= lo:
            return
        runs = label_runs(self._labels[lo - self._label0 : hi - self._label0])
        data_driven = [Segment(s.start + lo, s.end + lo, s.label) for s in runs]
        rows, first = self._around(lo, hi)
        self._consolidated += combine_region(
            rows,
            [s for s in self._pending if s.label not in GRIPPER_SKILLS],
            data_driven,
            lo,
            hi,
            self.recognizer.segment_svm,
            sample_rate=self.sample_rate,
            min_skill=self.recognizer.min_skill,
            offset=first,
        )
        self._fixed = hi

    def _trim(self) -> None:
        """Forget the samples and predictions nothing will look at again."""
        # the next region's first sample has one before it (central differences)
        keep = max(0, min(self._fixed - 1, self._next_end - self._width))
        if keep > self._row0:
            del self._rows[: keep - self._row0]
            self._row0 = keep
        drop = min(self._fixed, self._predicted_until())  # not past what is predicted
        if drop > self._label0:
            del self._labels[: drop - self._label0]
            self._label0 = drop

    def _preliminary(self) -> list[RecognizedSkill]:
        start = max(self._fixed, self._symbolic_view[-1].end if self._symbolic_view else 0)
        start = max(start, self._pending[-1].end if self._pending else 0)
        stop = self._predicted_until()
        if self._finished or stop <= start:
            return []
        runs = label_runs(self._labels[start - self._label0 : stop - self._label0])
        return [
            RecognizedSkill(s.start + start, s.end + start, s.label, state="preliminary")
            for s in runs
        ]

    def _publish(self) -> list[SequenceUpdate]:
        if not (self._changed or self._finished):
            return []
        self._changed = False
        waiting = [
            RecognizedSkill(s.start, s.end, s.label, state="symbolic") for s in self._waiting
        ]
        view = tuple(
            sorted(
                [*self._consolidated, *self._symbolic_view, *waiting, *self._preliminary()],
                key=lambda s: s.start,
            )
        )
        old = self._shown
        first = next(
            (i for i, (a, b) in enumerate(zip(old, view, strict=False)) if a != b),
            min(len(old), len(view)),
        )
        self._shown = view
        if first == len(old) == len(view):
            return []
        return [SequenceUpdate(first, view[first:])]
