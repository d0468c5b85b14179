"""Features of the data-driven sequence recognition (thesis Sec. 5.2.3, Table 5.1).

The sliding-window recognizer of whole-task demonstrations (Algorithm 2) describes the
samples ``[X⁽ᵗ⁻ᵂ⁺¹⁾; …; X⁽ᵗ⁾]`` of a window of length W by

* ``F_tsfresh`` (28 values): the seven statistics of tsfresh's minimal feature set —
  standard deviation, sum of values, maximum, median, minimum, variance and mean — of each
  of the four signals ``[‖ṗ‖, ‖ȯ‖, ‖f‖, ‖ϱ‖]``, stacked signal by signal;
* ``F_add`` (7 values, Table 5.1): mean translation and rotation power, the slopes to and
  from the maximum force, the duration, the distance between the first and the last
  position, and the R² of the linear approximation ϱ → f.

:func:`window_features` computes both for every window of a demonstration at once, with
numpy's strided sliding views (the thesis used tsfresh; the seven statistics need no
library), and :func:`segment_features` for one whole segment (the second SVM of Sec.
5.2.4 classifies complete segment candidates). Readings of the table chosen here
(docs/recognition.md, "Sequence features"): velocities are central differences as in
:mod:`..features`; powers are means over the window's samples, W; slopes are in N/s, the
time to (from) the maximum measured in seconds, and 0 when the maximum is the first (last)
sample; duration in seconds; R² as in Table 4.1's, summed over the three force axes, 0
when the force is constant. All values are invariant to a rigid transform of the world.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import ArrayLike, NDArray

from ...constants import SAMPLE_RATE
from ...demo.model import FORCE, POSITION, QUATERNION, TORQUE
from ..features import MIN_SAMPLES, angular_steps, central_velocity, check_samples

__all__ = [
    "ADDED_FEATURES",
    "SEQUENCE_FEATURE_VERSION",
    "SIGNALS",
    "STATISTICS",
    "WINDOW_FEATURE_NAMES",
    "WINDOW_SECONDS",
    "segment_features",
    "segments_features",
    "signal_norms",
    "window_features",
]

SEQUENCE_FEATURE_VERSION = "table5.1-v1"
"""Version of the sequence features; sequence model and feature files record it and are
refused by code that computes other features. Bump it with any change of the values."""

WINDOW_SECONDS = 0.4
"""Window length W of the sliding-window recognizer, s (thesis Table 5.2: 0.4 s, i.e. 20
samples at 50 Hz)."""

SIGNALS: tuple[str, ...] = ("speed_p", "speed_o", "force", "torque")
"""The four univariate signals the statistics are taken of: ‖ṗ‖, ‖ȯ‖, ‖f‖, ‖ϱ‖."""

STATISTICS: tuple[str, ...] = ("std", "sum", "max", "median", "min", "variance", "mean")
"""tsfresh's minimal feature set in the thesis' order (Sec. 5.2.3)."""

ADDED_FEATURES: tuple[str, ...] = (
    "mean_power_p",
    "mean_power_o",
    "slope_to_max_f",
    "slope_from_max_f",
    "duration",
    "distance_p",
    "r2_tau_f",
)
"""Table 5.1's additional contact features, in the table's order."""

WINDOW_FEATURE_NAMES: tuple[str, ...] = (
    *(f"{signal}_{stat}" for signal in SIGNALS for stat in STATISTICS),
    *ADDED_FEATURES,
)
"""Names of the 35 columns of :func:`window_features`."""

_R2_REL = 1e-12
"""Total variance at or below this fraction of the mean square counts as constant."""
_R2_RCOND = 1e-10
"""Input directions with less variance than this fraction of the largest are dropped."""


def _check(samples: ArrayLike) -> NDArray[np.float64]:
    return check_samples(samples, what="demonstration", min_samples=MIN_SAMPLES)


def _velocities(arr: NDArray, sample_rate: float) -> tuple[NDArray, NDArray]:
    """Central-difference ṗ and ȯ (n, 3) of the samples, as :mod:`..features` takes them."""
    dt = 1.0 / sample_rate
    return (
        central_velocity(np.diff(arr[:, POSITION], axis=0), dt),
        central_velocity(angular_steps(arr[:, QUATERNION]), dt),
    )


def signal_norms(samples: ArrayLike, *, sample_rate: float = SAMPLE_RATE) -> NDArray:
    """The (n, 4) signals ``[‖ṗ‖, ‖ȯ‖, ‖f‖, ‖ϱ‖]`` of a demonstration (Sec. 5.2.3).

    Raises:
        SegmentTooShort: fewer than 3 samples (a ``ValueError``).
        ValueError: not (n, 15), NaN/inf in pose or wrench, a zero quaternion.
    """
    return _signals(_check(samples), sample_rate)[2]


def _statistics(views: NDArray) -> NDArray:
    """The seven statistics over the last axis of ``views`` (m, 4, W) → (m, 28)."""
    stats = np.stack(
        [
            views.std(axis=-1),
            views.sum(axis=-1),
            views.max(axis=-1),
            np.median(views, axis=-1),
            views.min(axis=-1),
            views.var(axis=-1),
            views.mean(axis=-1),
        ],
        axis=-1,
    )  # (m, 4, 7): signal-major, as the names
    return stats.reshape(len(views), -1)


def _r2(x: NDArray, y: NDArray) -> NDArray:
    """R² of the least-squares fits y = A x + b per window; x, y (m, W, 3) → (m,)."""
    xc = x - x.mean(axis=1, keepdims=True)
    yc = y - y.mean(axis=1, keepdims=True)
    s_xx = np.einsum("mwi,mwj->mij", xc, xc)
    s_xy = np.einsum("mwi,mwj->mij", xc, yc)
    ss_tot = np.einsum("mwi,mwi->m", yc, yc)
    y_sq = np.einsum("mwi,mwi->m", y, y)
    lam, u = np.linalg.eigh(s_xx)
    keep = lam > _R2_RCOND * np.maximum(lam[:, -1:], 0.0)
    proj = np.einsum("mik,mij->mkj", u, s_xy)  # uᵀ S_xy
    inv = np.where(keep, 1.0 / np.where(keep, lam, 1.0), 0.0)
    explained = np.einsum("mkj,mk->m", proj * proj, inv)
    constant = (ss_tot <= _R2_REL * y_sq) | (ss_tot == 0.0)
    r2 = np.where(constant, 0.0, explained / np.where(constant, 1.0, ss_tot))
    return np.clip(r2, 0.0, 1.0)


def _added(
    p: NDArray,
    v: NDArray,
    w: NDArray,
    f: NDArray,
    tau: NDArray,
    force_norm: NDArray,
    sample_rate: float,
) -> NDArray:
    """Table 5.1 per window; every input windowed as (m, W, 3) or (m, W) → (m, 7)."""
    width = force_norm.shape[1]
    dt = 1.0 / sample_rate
    power_p = np.einsum("mwi,mwi->m", f, v) / width
    power_o = np.einsum("mwi,mwi->m", tau, w) / width
    peak_at = np.argmax(force_norm, axis=1)
    peak = force_norm[np.arange(len(force_norm)), peak_at]
    rise = peak_at * dt
    fall = (width - 1 - peak_at) * dt
    to_max = np.where(rise > 0.0, (peak - force_norm[:, 0]) / np.where(rise > 0, rise, 1.0), 0.0)
    from_max = np.where(fall > 0.0, (force_norm[:, -1] - peak) / np.where(fall > 0, fall, 1.0), 0.0)
    duration = np.full(len(force_norm), width / sample_rate)
    distance = np.linalg.norm(p[:, -1] - p[:, 0], axis=1)
    return np.column_stack([power_p, power_o, to_max, from_max, duration, distance, _r2(tau, f)])


def _signals(arr: NDArray, sample_rate: float) -> tuple[NDArray, NDArray, NDArray]:
    """Velocities ṗ, ȯ (n, 3) and the signal norms (n, 4) of checked samples."""
    v, w = _velocities(arr, sample_rate)
    norms = np.column_stack(
        [np.linalg.norm(x, axis=1) for x in (v, w, arr[:, FORCE], arr[:, TORQUE])]
    )
    return v, w, norms


def window_features(
    samples: ArrayLike,
    *,
    window: int | None = None,
    sample_rate: float = SAMPLE_RATE,
) -> NDArray:
    """The 35 features (:data:`WINDOW_FEATURE_NAMES`) of every window of ``window`` samples.

    Row ``k`` describes samples ``k … k + window − 1``, i.e. the window *ending* at sample
    ``k + window − 1`` (Algorithm 2 predicts sample t from the window ending there); there
    are ``n − window + 1`` rows. ``window`` defaults to :data:`WINDOW_SECONDS` × rate.

    Raises:
        ValueError: bad shape or values, ``window`` < 3 or longer than the samples.
    """
    arr = _check(samples)
    width = round(WINDOW_SECONDS * sample_rate) if window is None else int(window)
    if width < MIN_SAMPLES:
        raise ValueError(f"window must hold at least {MIN_SAMPLES} samples, got {width}")
    if width > len(arr):
        raise ValueError(f"window of {width} samples is longer than the {len(arr)} samples")
    v, w, norms = _signals(arr, sample_rate)

    def windows(x: NDArray) -> NDArray:
        view = sliding_window_view(x, width, axis=0)  # (m, …, W)
        return np.moveaxis(view, -1, 1) if x.ndim == 2 else view

    stats = _statistics(sliding_window_view(norms, width, axis=0))  # (m, 4, W)
    added = _added(
        windows(arr[:, POSITION]),
        windows(v),
        windows(w),
        windows(arr[:, FORCE]),
        windows(arr[:, TORQUE]),
        windows(norms[:, 2]),
        sample_rate,
    )
    return np.hstack([stats, added])


def segments_features(
    samples: ArrayLike,
    bounds: Sequence[tuple[int, int]],
    *,
    sample_rate: float = SAMPLE_RATE,
) -> NDArray:
    """The 35 features of the segments ``[start, end)`` of ``samples`` (m, 35), each
    described as one window over all its samples, with the velocities of ``samples``
    (central differences across a segment's ends, where there are neighbours).

    The combined recognition scores its candidates (Sec. 5.2.4) and the segment SVM is
    trained through this one function, so candidates and training segments are described
    alike; a segment's features do not depend on samples more than one step outside it.

    Raises:
        ValueError: bad samples, or a segment of fewer than 3 samples or outside them.
    """
    arr = _check(samples)
    v, w, norms = _signals(arr, sample_rate)
    rows = np.empty((len(bounds), len(WINDOW_FEATURE_NAMES)))
    for k, (start, end) in enumerate(bounds):
        if not (start >= 0 and end <= len(arr) and end - start >= MIN_SAMPLES):
            raise ValueError(
                f"segment [{start}, {end}) must hold at least {MIN_SAMPLES} of the "
                f"{len(arr)} samples"
            )
        part = slice(start, end)
        rows[k, : len(SIGNALS) * len(STATISTICS)] = _statistics(norms[part].T[None])[0]
        rows[k, len(SIGNALS) * len(STATISTICS) :] = _added(
            arr[None, part, POSITION],
            v[None, part],
            w[None, part],
            arr[None, part, FORCE],
            arr[None, part, TORQUE],
            norms[None, part, 2],
            sample_rate,
        )[0]
    return rows


def segment_features(samples: ArrayLike, *, sample_rate: float = SAMPLE_RATE) -> NDArray:
    """The 35 features of one whole segment (a single window over all its samples)."""
    arr = _check(samples)
    return segments_features(arr, [(0, len(arr))], sample_rate=sample_rate)[0]
