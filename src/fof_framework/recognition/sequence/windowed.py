"""Data-driven segmentation and recognition on a sliding window (thesis Algorithm 2).

:class:`WindowRecognizer` is the SVM of Sec. 5.2.3: the window features
(:mod:`.sequence_features`) z-scored dimension-wise, an RBF SVM with C = 100 and γ = 0.01
(Table 5.2), predicting the *Classified Skills* of Fig. 5.2b (:data:`CLASSIFIED_SKILLS`).
:meth:`WindowRecognizer.predict_samples` labels every sample of a demonstration with the
prediction of the window centred on it (Algorithm 2 takes the window ending there; see
:func:`label_lead`), and :func:`label_runs` turns the per-sample labels into Algorithm
2's segments (a new segment wherever the prediction changes).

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
from itertools import pairwise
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
    "early_splits",
    "grid_stop",
    "label_lead",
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
PREDICTION_CHUNK = 40
"""Windows predicted together (0.8 s at 50 Hz): one feature computation and one SVM call
per chunk instead of per sample is what keeps the online path above 10 000 samples/s on
two cores (25: about 10 000, 40: 12 000, best of three on 135 s of assembly); the
preliminary labels lag by at most this many samples. Consolidation does not wait for a
chunk to fill (:func:`early_splits`)."""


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
        self._prepare_pairs()
        return self

    def _prepare_pairs(self) -> None:
        """The one-vs-one decisions as one matrix product (see :meth:`_pairwise`):
        column p of ``pair_coef_`` holds the dual coefficients of pair p = (i, j) at the
        support vectors of classes i and j (libsvm's layout), zero elsewhere."""
        svc, k = self.svc_, len(self.svc_.classes_)
        starts = np.concatenate([[0], np.cumsum(svc.n_support_)])
        self.pairs_ = [(i, j) for i in range(k) for j in range(i + 1, k)]
        dual = svc.dual_coef_
        intercept = svc.intercept_
        if k == 2:  # scikit-learn flips both for two classes; libsvm's signs below
            dual, intercept = -dual, -intercept
        coef = np.zeros((len(svc.support_vectors_), len(self.pairs_)))
        for p, (i, j) in enumerate(self.pairs_):
            si, sj = slice(starts[i], starts[i + 1]), slice(starts[j], starts[j + 1])
            coef[si, p] = dual[j - 1, si]
            coef[sj, p] = dual[i, sj]
        self.pair_coef_ = coef
        self.pair_intercept_ = np.asarray(intercept, dtype=float)
        self.sv_sq_ = np.einsum("ij,ij->i", svc.support_vectors_, svc.support_vectors_)

    def _pairwise(self, Xs: NDArray) -> NDArray:
        """One-vs-one decision values (m, pairs) of scaled rows, positive for the pair's
        first class: the RBF kernel against all support vectors in one BLAS product
        instead of libsvm's per-sample loops (3 times faster on the online path's small
        chunks; equal to ``SVC.decision_function`` to rounding, and the same predictions —
        tested)."""
        sv = self.svc_.support_vectors_
        d2 = np.einsum("ij,ij->i", Xs, Xs)[:, None] + self.sv_sq_[None, :] - 2.0 * (Xs @ sv.T)
        kernel = np.exp(-float(self.svc_.gamma) * np.maximum(d2, 0.0))
        return kernel @ self.pair_coef_ + self.pair_intercept_

    def _fitted(self) -> None:
        if not hasattr(self, "svc_"):
            raise NotFittedError("WindowRecognizer is not fitted; call fit(X, y) first")
        if not hasattr(self, "pair_coef_"):  # unpickled from before the matrix form
            self._prepare_pairs()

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
        """Labels of window feature rows ``X``: the one-vs-one vote (libsvm's rule: the
        most votes, ties to the first class)."""
        self._fitted()
        d = self._pairwise(self._scaled(X))
        votes = np.zeros((len(d), len(self.classes_)), dtype=int)
        rows = np.arange(len(d))
        for p, (i, j) in enumerate(self.pairs_):
            np.add.at(votes, (rows, np.where(d[:, p] > 0, i, j)), 1)
        return self.classes_[np.argmax(votes, axis=1)]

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
        d = self._pairwise(self._scaled(X))
        z = np.full((len(d), len(self.classes_)), np.inf)
        for column, (i, j) in enumerate(self.pairs_):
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
        splits: Sequence[int] = (),
    ) -> NDArray:
        """A label per sample: the prediction of the window centred on it (the window
        ending :func:`label_lead` samples after it; Algorithm 2 takes the window ending
        at the sample — see :func:`label_lead` for why not).

        The first samples, before a window is centred on them, take the first window's,
        the last ones the last window's.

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
        for ends in prediction_chunks(len(arr), width, chunk, splits):
            lo, hi = chunk_rows(ends, len(arr), width)
            parts.append(self.predict_ends(arr[lo:hi], lo, ends, sample_rate=sample_rate))
        predicted = np.concatenate(parts)
        lead = label_lead(width)
        return np.concatenate(
            [np.repeat(predicted[:1], width - 1 - lead), predicted, np.repeat(predicted[-1:], lead)]
        )

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = False
        return tags


def label_lead(width: int) -> int:
    """How many samples after a sample the window that labels it ends: W // 2, so that a
    window's prediction labels its centre.

    Algorithm 2 labels the sample a window ends at; a window then still holds up to
    W − 1 samples of the skill before, and every data-driven boundary is found about
    W / 2 late. The SVM is trained on windows that lie inside one skill, so its label
    describes the window as a whole, best its centre. Labelled at the centre, the
    held-out careful teacher's presses and slides gain F1 0.88–0.91 → 0.98 (their force
    rises slowly, and the 5 N points of the symbolic source lie late too); online it
    costs W / 2 = 0.2 s before a sample's label is known.
    """
    return width // 2


def grid_stop(end: int, width: int, chunk: int = PREDICTION_CHUNK) -> int:
    """The end (exclusive) of the regular chunk holding the window that ends at ``end``."""
    return width - 1 + ((end - (width - 1)) // chunk + 1) * chunk


def prediction_chunks(
    n_samples: int, width: int, chunk: int = PREDICTION_CHUNK, splits: Sequence[int] = ()
) -> list[range]:
    """The window ends ``W − 1 …`` of ``n_samples`` samples in runs of ``chunk``, each
    run also cut at the window ends in ``splits`` (see :func:`early_splits`)."""
    if chunk < 1:
        raise ValueError(f"chunk must be at least 1, got {chunk}")
    points = sorted({p for p in splits if width - 1 < p < n_samples})
    out = []
    for start in range(width - 1, n_samples, chunk):
        stop = min(start + chunk, n_samples)
        bounds = [start, *(p for p in points if start < p < stop), stop]
        out += [range(a, b) for a, b in pairwise(bounds)]
    return out


def early_splits(
    gripper: Sequence[Segment], width: int, chunk: int = PREDICTION_CHUNK
) -> list[int]:
    """Where the online recognizer cuts a chunk short: after the window that labels the
    sample before a gripper skill (:func:`label_lead`), when the regular chunk would end
    after the skill does. Consolidating everything before a gripper skill needs the
    labels up to its start; waiting for the rest of the chunk would delay the
    consolidation by up to a chunk after the gripper event, so the online path predicts
    those windows at once — and the batch path cuts its chunks at the same points, so
    that both still agree to the bit. (A gripper skill shorter than the lead cannot be
    consolidated at once; the online path then waits for the regular chunk.)"""
    lead = label_lead(width)
    return [
        g.start + lead
        for g in gripper
        if g.start + lead > width - 1
        and g.start + lead <= g.end
        and grid_stop(g.start + lead - 1, width, chunk) > g.end
    ]


def chunk_rows(ends: range, n_samples: int, width: int) -> tuple[int, int]:
    """The rows ``[lo, hi)`` :meth:`WindowRecognizer.predict_ends` needs for ``ends``."""
    return max(0, ends.start - width), min(n_samples, ends.stop + 1)


def label_runs(labels: Sequence[str] | NDArray) -> tuple[Segment, ...]:
    """Algorithm 2's segments: maximal runs of equal per-sample labels (end exclusive)."""
    return segments_from_labels([str(label) for label in labels])
