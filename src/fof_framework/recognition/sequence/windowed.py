"""Data-driven segmentation and recognition on a sliding window (thesis Algorithm 2).

:class:`WindowRecognizer` is the SVM of Sec. 5.2.3: the window features
(:mod:`.sequence_features`) z-scored dimension-wise, an RBF SVM with C = 100 and γ = 0.01
(Table 5.2), predicting the *Classified Skills* of Fig. 5.2b (:data:`CLASSIFIED_SKILLS`).
:meth:`WindowRecognizer.predict_samples` labels every sample of a demonstration with the
prediction of the window ending there (the first W − 1 samples, before a window is
complete, take the first window's), and :func:`label_runs` turns the per-sample labels into
Algorithm 2's segments (a new segment wherever the prediction changes).

:func:`training_windows` builds the training data as the thesis does, "both consisting of
the whole skill as well as sub-segments of the skills that lie within the sliding
window": from every ground-truth segment of a classified skill, the features of the whole
segment and of its windows (every ``stride``-th). Samples of the gripper skills (pick,
place, open and close gripper) are left out: the symbolic pipeline recognizes them.
"""

# sklearn naming (X for feature matrices, C for the SVM regulariser) is kept on purpose.
# ruff: noqa: N803, N806

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.exceptions import NotFittedError
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from ...constants import SAMPLE_RATE
from ...demo.model import Demonstration, Segment, segments_from_labels
from ..features import MIN_SAMPLES
from .sequence_features import (
    WINDOW_FEATURE_NAMES,
    WINDOW_SECONDS,
    segments_features,
    window_features,
)

__all__ = [
    "CLASSIFIED_SKILLS",
    "PREDICTION_CHUNK",
    "WINDOW_C",
    "WINDOW_GAMMA",
    "WINDOW_STRIDE",
    "WindowRecognizer",
    "chunk_rows",
    "label_runs",
    "prediction_chunks",
    "training_windows",
]

CLASSIFIED_SKILLS: tuple[str, ...] = ("move", "press", "slide", "contour", "peg_in_hole", "user")
"""The skills the data-driven pipeline predicts (thesis Fig. 5.2b)."""

WINDOW_C = 100.0
"""SVM regulariser C of the window classifier (thesis Table 5.2)."""
WINDOW_GAMMA = 0.01
"""RBF kernel coefficient γ of the window classifier (thesis Table 5.2)."""
WINDOW_STRIDE = 10
"""Every how many windows inside a skill the window SVM is trained on (0.2 s at 50 Hz;
the thesis does not say). Every 5th gave no better held-out recognition than every 10th
(stamping and assembly of seed 1: F1 0.983 vs 0.989) at twice the training rows."""
PREDICTION_CHUNK = 25
"""Windows predicted together (0.5 s at 50 Hz): one feature computation and one SVM call
per chunk instead of per sample is what keeps the online path above 10 000 samples/s;
the preliminary labels lag by at most this many samples."""


def _window_length(window: int | None, sample_rate: float) -> int:
    return round(WINDOW_SECONDS * sample_rate) if window is None else int(window)


def training_windows(
    demonstrations: Iterable[Demonstration],
    *,
    window: int | None = None,
    stride: int = WINDOW_STRIDE,
    labels: Sequence[str] = CLASSIFIED_SKILLS,
) -> tuple[NDArray, NDArray]:
    """Features and labels for :class:`WindowRecognizer` from labelled demonstrations.

    Each ground-truth segment whose label is in ``labels`` gives its whole-segment
    features and those of every ``stride``-th window inside it (a segment shorter than
    the window gives only the whole one; segments of fewer than 3 samples none). All
    velocities are the demonstration's, as in prediction.

    Raises:
        ValueError: ``stride`` < 1, or no segment of the wanted labels at all.
    """
    if stride < 1:
        raise ValueError(f"stride must be at least 1, got {stride}")
    wanted = set(labels)
    rows: list[NDArray] = []
    names: list[str] = []
    for demo in demonstrations:
        width = _window_length(window, demo.sample_rate)
        chosen = [s for s in demo.segments if s.label in wanted and len(s) >= MIN_SAMPLES]
        if not chosen:
            continue
        # windows over the whole demonstration, so that their velocities are the ones
        # prediction sees (central differences across a segment's ends)
        windows = (
            window_features(demo.data, window=width, sample_rate=demo.sample_rate)
            if len(demo) >= width
            else np.empty((0, len(WINDOW_FEATURE_NAMES)))
        )
        whole = segments_features(
            demo.data, [(s.start, s.end) for s in chosen], sample_rate=demo.sample_rate
        )
        for seg, features in zip(chosen, whole, strict=True):
            inside = windows[seg.start : seg.end - width + 1 : stride]  # row k = [k, k + W)
            block = np.vstack([features[None, :], inside])
            rows.append(block)
            names += [seg.label] * len(block)
    if not rows:
        raise ValueError(f"no labelled segment of the skills {tuple(labels)} to train on")
    X = np.vstack(rows)
    return X, np.array(names, dtype=object)


class WindowRecognizer(ClassifierMixin, BaseEstimator):
    """The sliding-window skill classifier of thesis Sec. 5.2.3 (Algorithm 2).

    Parameters
    ----------
    C, gamma:
        The RBF SVM's regulariser and kernel coefficient (Table 5.2: 100 and 0.01).
    window:
        Window length in samples; ``None`` = :data:`WINDOW_SECONDS` × the sample rate.
    """

    def __init__(self, C: float = WINDOW_C, gamma: float = WINDOW_GAMMA, window: int | None = None):
        self.C = C
        self.gamma = gamma
        self.window = window

    def fit(self, X: ArrayLike, y: ArrayLike) -> WindowRecognizer:
        """Fit the z-scoring and the SVM on window features ``X`` (m, 35) and labels."""
        Xa = np.asarray(X, dtype=float)
        ya = np.asarray(y, dtype=object)
        if Xa.ndim != 2 or len(Xa) != len(ya) or len(Xa) == 0:
            raise ValueError(f"X must be (m, features) with one label each; got {Xa.shape}")
        if not np.isfinite(Xa).all():
            raise ValueError("X contains NaN or inf")
        self.scaler_ = StandardScaler().fit(Xa)
        self.svc_ = SVC(C=self.C, kernel="rbf", gamma=self.gamma, decision_function_shape="ovo")
        self.svc_.fit(self.scaler_.transform(Xa), ya)
        self.classes_ = self.svc_.classes_
        return self

    def _fitted(self) -> None:
        if not hasattr(self, "svc_"):
            raise NotFittedError("WindowRecognizer is not fitted; call fit(X, y) first")

    def _scaled(self, X: ArrayLike) -> NDArray:
        # StandardScaler.transform's arithmetic without its input validation, which
        # costs more than the arithmetic on the online path's small chunks
        Xa = np.array(X, dtype=float)
        if Xa.ndim != 2 or Xa.shape[1] != len(self.scaler_.mean_):
            raise ValueError(
                f"expected feature rows of {len(self.scaler_.mean_)} values, got {Xa.shape}"
            )
        Xa -= self.scaler_.mean_
        Xa /= self.scaler_.scale_
        return Xa

    def predict(self, X: ArrayLike) -> NDArray:
        """Labels of window feature rows ``X``."""
        self._fitted()
        return self.svc_.predict(self._scaled(X))

    def decision_function(self, X: ArrayLike) -> NDArray:
        """Decision scores z (m, classes) of feature rows ``X``, columns in ``classes_``
        order (thesis Eq. 5.1): for each class, its SVM margin against the strongest
        rival, ``z_c = min_{c' ≠ c} d_{c,c'}`` over the one-vs-one decision values
        (positive: ``c`` beats every other class).

        The thesis does not say which form of the decision function it compares across
        candidates. scikit-learn's one-vs-rest form adds vote counts and saturates: a
        candidate that spans a move and a press still wins all its votes as ``move``
        and then scores as high as a clean one. The margin to the nearest rival is
        small for such a mixture and large for a clean skill, which is what the greedy
        best-first insertion (Sec. 5.2.4) needs to compare candidates of any length.
        """
        self._fitted()
        d = np.atleast_2d(self.svc_.decision_function(self._scaled(X)))
        k = len(self.classes_)
        if k == 2:  # one column: positive favours the second class
            d = d.reshape(-1, 1)
            return np.column_stack([-d[:, 0], d[:, 0]])
        z = np.full((len(d), k), np.inf)
        pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]  # libsvm's order
        for column, (i, j) in enumerate(pairs):
            z[:, i] = np.minimum(z[:, i], d[:, column])
            z[:, j] = np.minimum(z[:, j], -d[:, column])
        return z

    def window_length(self, sample_rate: float = SAMPLE_RATE) -> int:
        """Window length W in samples at ``sample_rate``."""
        return _window_length(self.window, sample_rate)

    def predict_ends(
        self, rows: NDArray, offset: int, ends: range, *, sample_rate: float = SAMPLE_RATE
    ) -> NDArray:
        """Predictions of the windows ending at the samples ``ends`` (demonstration
        indices), from ``rows``: the samples from index ``offset`` on, holding the sample
        before the first window (when there is one) and the one after the last window
        end (unless it is the demonstration's last sample), so that the central-difference
        velocities (:mod:`.sequence_features`) are those of the whole demonstration.

        The batch (:meth:`predict_samples`) and the streaming path
        (:class:`~.online.OnlineSequenceRecognizer`) both predict in the chunks of
        :func:`prediction_chunks`, through this method, so they agree to the bit.
        """
        self._fitted()
        width = self.window_length(sample_rate)
        features = window_features(rows, window=width, sample_rate=sample_rate)
        first = ends.start - (offset + width - 1)  # row of the window ending at ends.start
        return self.predict(features[first : first + len(ends)])

    def predict_samples(
        self,
        samples: ArrayLike,
        *,
        sample_rate: float = SAMPLE_RATE,
        chunk: int = PREDICTION_CHUNK,
    ) -> NDArray:
        """A label per sample: the prediction of the window ending at it (Algorithm 2).

        The first W − 1 samples, before a window is complete, take the first window's.

        Raises:
            ValueError: bad samples (see :func:`~.sequence_features.window_features`), or
                fewer samples than a window.
        """
        self._fitted()
        arr = np.asarray(samples, dtype=float)
        width = self.window_length(sample_rate)
        if len(arr) < width:  # the same message as window_features', before any slicing
            window_features(arr, window=width, sample_rate=sample_rate)
        parts = []
        for ends in prediction_chunks(len(arr), width, chunk):
            lo, hi = chunk_rows(ends, len(arr), width)
            parts.append(self.predict_ends(arr[lo:hi], lo, ends, sample_rate=sample_rate))
        predicted = np.concatenate(parts)
        return np.concatenate([np.repeat(predicted[:1], width - 1), predicted])

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = False
        return tags


def prediction_chunks(n_samples: int, width: int, chunk: int = PREDICTION_CHUNK) -> list[range]:
    """The window ends ``W − 1 …`` of ``n_samples`` samples in runs of ``chunk``."""
    if chunk < 1:
        raise ValueError(f"chunk must be at least 1, got {chunk}")
    return [
        range(start, min(start + chunk, n_samples)) for start in range(width - 1, n_samples, chunk)
    ]


def chunk_rows(ends: range, n_samples: int, width: int) -> tuple[int, int]:
    """The rows ``[lo, hi)`` :meth:`WindowRecognizer.predict_ends` needs for ``ends``."""
    return max(0, ends.start - width), min(n_samples, ends.stop + 1)


def label_runs(labels: Sequence[str] | NDArray) -> tuple[Segment, ...]:
    """Algorithm 2's segments: maximal runs of equal per-sample labels (end exclusive)."""
    return segments_from_labels([str(label) for label in labels])
