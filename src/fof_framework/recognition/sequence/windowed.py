"""Data-driven segmentation and recognition on a sliding window (thesis Algorithm 2).

:class:`WindowRecognizer` is the SVM of Sec. 5.2.3: the window features
(:mod:`.window_features`) z-scored dimension-wise, an RBF SVM with C = 100 and γ = 0.01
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
from .window_features import WINDOW_SECONDS, segment_features, window_features

__all__ = [
    "CLASSIFIED_SKILLS",
    "WINDOW_C",
    "WINDOW_GAMMA",
    "WindowRecognizer",
    "label_runs",
    "training_windows",
]

CLASSIFIED_SKILLS: tuple[str, ...] = ("move", "press", "slide", "contour", "peg_in_hole", "user")
"""The skills the data-driven pipeline predicts (thesis Fig. 5.2b)."""

WINDOW_C = 100.0
"""SVM regulariser C of the window classifier (thesis Table 5.2)."""
WINDOW_GAMMA = 0.01
"""RBF kernel coefficient γ of the window classifier (thesis Table 5.2)."""


def _window_length(window: int | None, sample_rate: float) -> int:
    return round(WINDOW_SECONDS * sample_rate) if window is None else int(window)


def training_windows(
    demonstrations: Iterable[Demonstration],
    *,
    window: int | None = None,
    stride: int = 5,
    labels: Sequence[str] = CLASSIFIED_SKILLS,
) -> tuple[NDArray, NDArray]:
    """Features and labels for :class:`WindowRecognizer` from labelled demonstrations.

    Each ground-truth segment whose label is in ``labels`` gives its whole-segment
    features and those of every ``stride``-th window inside it (a segment shorter than
    the window gives only the whole one; segments of fewer than 3 samples none).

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
        for seg in demo.segments:
            if seg.label not in wanted or seg.end - seg.start < 3:
                continue
            part = demo.data[seg.start : seg.end]
            features = [segment_features(part, sample_rate=demo.sample_rate)[None, :]]
            if len(part) >= width:
                windows = window_features(part, window=width, sample_rate=demo.sample_rate)
                features.append(windows[::stride])
            block = np.vstack(features)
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
        self.svc_ = SVC(C=self.C, kernel="rbf", gamma=self.gamma)
        self.svc_.fit(self.scaler_.transform(Xa), ya)
        self.classes_ = self.svc_.classes_
        return self

    def _fitted(self) -> None:
        if not hasattr(self, "svc_"):
            raise NotFittedError("WindowRecognizer is not fitted; call fit(X, y) first")

    def predict(self, X: ArrayLike) -> NDArray:
        """Labels of window feature rows ``X``."""
        self._fitted()
        return self.svc_.predict(self.scaler_.transform(np.asarray(X, dtype=float)))

    def predict_samples(self, samples: ArrayLike, *, sample_rate: float = SAMPLE_RATE) -> NDArray:
        """A label per sample: the prediction of the window ending at it (Algorithm 2).

        Raises:
            ValueError: bad samples (see :func:`~.window_features.window_features`), or
                fewer samples than a window.
        """
        self._fitted()
        width = _window_length(self.window, sample_rate)
        predicted = self.predict(window_features(samples, window=width, sample_rate=sample_rate))
        return np.concatenate([np.repeat(predicted[:1], width - 1), predicted])

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = False
        return tags


def label_runs(labels: Sequence[str] | NDArray) -> tuple[Segment, ...]:
    """Algorithm 2's segments: maximal runs of equal per-sample labels (end exclusive)."""
    return segments_from_labels([str(label) for label in labels])
