"""Pre-processing of the demonstration set T (thesis Sec. 6.2.2, "Pre-Processing").

The I ≥ 2 trials X^[i] ∈ R^{N_i×15} of one task (columns of Eq. 3.3, see
:mod:`fof_framework.demo.model`) are brought onto one common time axis:

1. every sample at which neither the linear nor the angular TCP velocity exceeds its
   threshold is removed (the waiting times of the demonstration);
2. the wrench W^[i] is low-passed by a first-order Butterworth filter at f_co = 1 Hz
   (zero-phase, :func:`fof_framework.learning.signal.butter_lowpass`);
3. the pairwise DTW distances d_DTW^[i,j] are computed and the medoid trial m, the one with
   the *minimum* sum of squared distances to all others, is selected (the thesis' formula
   prints ``argmax`` but its text says "minimum sum of squared distances", and only the
   minimum is a medoid);
4. every trial is warped onto the medoid's N_m samples along its DTW path, giving
   C ∈ R^{I×N_m×N_d} (N_d = 15: all columns are kept);
5. the averaged force and torque F_m, T_m ∈ R^{N_m×3} are the means over the I warped
   trials (the thesis prints the factor 1/N^[m]; an average over trials is 1/I).

Choices the thesis leaves open (documented at the parameters of
:class:`DemonstrationPreprocessor`): the velocity thresholds, which signals DTW compares
(velocity, wrench, gripper — not positions, :data:`DEFAULT_DTW_SIGNALS`) and how they are
scaled, and how a many-to-one stretch of a warping path becomes one sample.
"""

# sklearn naming (X for the data handed to fit) is kept on purpose.
# ruff: noqa: N803

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator

from fof_framework.constants import (
    FORCE_THRESHOLD,
    SAMPLE_RATE,
    SAMPLE_WIDTH,
    TORQUE_THRESHOLD,
)
from fof_framework.demo.model import (
    FORCE,
    GRASP,
    GRIPPER,
    POSITION,
    QUATERNION,
    TORQUE,
    Demonstration,
)
from fof_framework.learning import dtw
from fof_framework.learning import signal as lsignal

__all__ = [
    "ANGULAR_VELOCITY_THRESHOLD",
    "DEFAULT_DTW_SIGNALS",
    "DTW_SIGNALS",
    "LINEAR_VELOCITY_THRESHOLD",
    "WRENCH_CUTOFF",
    "DemonstrationPreprocessor",
    "as_trials",
    "idle_mask",
    "remove_idle",
]

LINEAR_VELOCITY_THRESHOLD = 0.005
"""Linear TCP speed at or below which a sample is idle, m/s (thesis 6.2.2 gives no value).

5 mm/s is 0.1 mm per 50 Hz sample: far above the jitter of an arm held still under
impedance control (well below 0.05 mm per sample) and far below the slowest deliberate
guiding motion of kinesthetic teaching (a few cm/s), so only real waiting is cut."""

ANGULAR_VELOCITY_THRESHOLD = 0.02
"""Angular TCP speed at or below which a sample is idle, rad/s (≈ 1.1 °/s; thesis 6.2.2
gives no value). The same reasoning as :data:`LINEAR_VELOCITY_THRESHOLD`: a deliberate
re-orientation turns at tens of °/s, a hand holding the arm still at well under 1 °/s."""

WRENCH_CUTOFF = 1.0
"""Cut-off of the first-order Butterworth low-pass on the wrench, Hz (thesis 6.2.2)."""

DTW_SIGNALS: tuple[str, ...] = (
    "position",
    "velocity",
    "orientation",
    "force",
    "torque",
    "gripper",
)
"""Signals DTW can compare: the sample's position p, orientation q, force f, torque τ,
gripper opening g, and the linear velocity ṗ (central differences, m/s)."""

DEFAULT_DTW_SIGNALS: tuple[str, ...] = ("velocity", "force", "torque", "gripper")
"""Signals DTW compares by default (the thesis does not say which). The wrench and the
gripper opening carry the events the common segmentation needs to coincide (contacts,
grasps); the *velocity* carries the motion in between. Positions are left out on purpose:
the trials differ in space by design (that variance is what the exploration learns), and
DTW on positions warps a trial to where the other one is *near in space* instead of to
the same phase of the task — on the box task of Fig. 6.6 it misaligned the release of a
touch by 20 mm. Quaternions are left out too (constant in most exploration tasks, and
their sign ambiguity is no Euclidean quantity); "position" and "orientation" can be
chosen."""

_SIGNAL_COLUMNS: dict[str, slice | int] = {
    "position": POSITION,
    "orientation": QUATERNION,
    "force": FORCE,
    "torque": TORQUE,
    "gripper": GRIPPER,
}

_STD_FLOOR = 1e-12
"""A pooled column standard deviation below this marks a constant column (left out of DTW)."""


def _what(index: int, demo: Any) -> str:
    name = getattr(demo, "name", None)
    return f"trial {index} ({name!r})" if name else f"trial {index}"


def as_trials(
    demonstrations: Sequence[ArrayLike | Demonstration],
    *,
    sample_rate: float = SAMPLE_RATE,
    min_trials: int = 2,
) -> list[NDArray[np.float64]]:
    """The demonstration set T as a list of (N_i, 15) float arrays (copies).

    Args:
        demonstrations: I (N_i, 15) arrays or :class:`Demonstration` objects of one task.
        sample_rate: the rate every demonstration must have, Hz.
        min_trials: fewest trials accepted (the thesis needs I ≥ 2, Sec. 6.2.1).

    Raises:
        ValueError: fewer than ``min_trials`` trials, a trial of the wrong shape, with
            NaN/inf, with fewer than 2 samples or at another sample rate.
    """
    single = isinstance(demonstrations, Demonstration) or (
        isinstance(demonstrations, np.ndarray) and demonstrations.ndim != 3
    )
    if single:
        raise ValueError(
            "expected a sequence of demonstrations (a list of (N_i, 15) arrays, "
            "Demonstration objects or an (I, N, 15) array), got a single "
            f"{type(demonstrations).__name__}; wrap it in a list"
        )
    demos = list(demonstrations)
    if len(demos) < min_trials:
        raise ValueError(
            f"{len(demos)} demonstration trial(s) given; learning an adaptive task needs at "
            f"least {min_trials} trials of the same task (I ≥ 2, thesis Sec. 6.2.1) to "
            "exploit the variance between them"
        )
    out: list[NDArray[np.float64]] = []
    for i, demo in enumerate(demos):
        what = _what(i, demo)
        if not isinstance(demo, Demonstration):
            # the project's one check of a sample array: width, NaN/inf, quaternions, g, h
            demo = Demonstration(demo, sample_rate=sample_rate, name=what, min_samples=2)
        elif not math.isclose(demo.sample_rate, sample_rate):
            raise ValueError(
                f"{what} is sampled at {demo.sample_rate:g} Hz but {sample_rate:g} Hz is "
                "expected; resample it first (Demonstration.resample)"
            )
        arr = np.array(demo.data, dtype=float)
        norms = np.linalg.norm(arr[:, QUATERNION], axis=1)
        arr[:, QUATERNION] /= norms[:, None]
        out.append(_continuous_quaternions(arr))
    return out


def _continuous_quaternions(data: NDArray[np.float64]) -> NDArray[np.float64]:
    """Flip q ↦ −q where needed so consecutive quaternions lie in one hemisphere (in place).

    q and −q are the same orientation; averaging samples (DTW warping, Markley's mean)
    needs them on the same side.
    """
    q = data[:, QUATERNION]
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    flips = np.concatenate(([1.0], np.cumprod(np.where(dots < 0.0, -1.0, 1.0))))
    data[:, QUATERNION] = q * flips[:, None]
    return data


def _rotation_angles(qa: NDArray[np.float64], qb: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise angle of the rotation between unit quaternions qa and qb (M, 4), rad."""
    dots = np.abs(np.einsum("ij,ij->i", qa, qb)).clip(0.0, 1.0)
    return np.asarray(2.0 * np.arccos(dots))


def idle_mask(
    data: ArrayLike,
    *,
    linear_threshold: float = LINEAR_VELOCITY_THRESHOLD,
    angular_threshold: float = ANGULAR_VELOCITY_THRESHOLD,
    sample_rate: float = SAMPLE_RATE,
    force_threshold: float = FORCE_THRESHOLD,
    torque_threshold: float = TORQUE_THRESHOLD,
) -> NDArray[np.bool_]:
    """Per-sample idle flag (N,) of one (N, 15) trial (thesis 6.2.2, first step).

    A sample is idle when neither its linear speed ‖ṗ‖ exceeds ``linear_threshold`` (m/s)
    nor its angular speed ‖ω‖ exceeds ``angular_threshold`` (rad/s). Both speeds are
    central differences over the neighbouring samples (one-sided at the ends); the angular
    speed is the angle of the relative rotation between the neighbours' quaternions.

    A sample in contact (‖f‖ above ``force_threshold`` or ‖τ‖ above ``torque_threshold``,
    the thresholds of Algorithm 4) is never idle: the thesis removes *waiting* times, and
    a person leaning into an object stands still exactly while the contact that the
    segmentation must see happens (departure from a literal reading, documented in
    docs/learning.md).
    """
    arr = np.asarray(data, dtype=float)
    n = len(arr)
    if n < 2:
        return np.zeros(n, dtype=bool)
    lo = np.maximum(np.arange(n) - 1, 0)
    hi = np.minimum(np.arange(n) + 1, n - 1)
    dt = (hi - lo) / sample_rate
    linear = np.linalg.norm(arr[hi, POSITION] - arr[lo, POSITION], axis=1) / dt
    angular = _rotation_angles(arr[hi, QUATERNION], arr[lo, QUATERNION]) / dt
    contact = (np.linalg.norm(arr[:, FORCE], axis=1) > force_threshold) | (
        np.linalg.norm(arr[:, TORQUE], axis=1) > torque_threshold
    )
    return np.asarray((linear <= linear_threshold) & (angular <= angular_threshold) & ~contact)


def remove_idle(
    data: ArrayLike,
    *,
    linear_threshold: float = LINEAR_VELOCITY_THRESHOLD,
    angular_threshold: float = ANGULAR_VELOCITY_THRESHOLD,
    sample_rate: float = SAMPLE_RATE,
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """The (M, 15) samples of a trial that move, and their indices (M,) in ``data``.

    See :func:`idle_mask`. Gripper actions survive the cut even though the arm stands still
    while the fingers move: the opening ``g`` then jumps between the kept samples, which
    is still a change the gripper segmentation detects.
    """
    arr = np.asarray(data, dtype=float)
    keep = ~idle_mask(
        arr,
        linear_threshold=linear_threshold,
        angular_threshold=angular_threshold,
        sample_rate=sample_rate,
    )
    index = np.flatnonzero(keep)
    return arr[index], index


def _positive(value: Any, name: str, *, allow_zero: bool = False) -> float:
    ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
    if not (ok and math.isfinite(value) and (value >= 0 if allow_zero else value > 0)):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be a finite number {bound}, got {value!r}")
    return float(value)


class DemonstrationPreprocessor(BaseEstimator):
    """Thesis Sec. 6.2.2 pre-processing: idle removal, 1 Hz low-pass, DTW to the medoid.

    ``fit(demonstrations)`` takes the I ≥ 2 trials (a list of (N_i, 15) arrays or
    :class:`Demonstration` objects) and learns the common time axis of the medoid trial.

    Args:
        linear_threshold: idle linear speed, m/s (:data:`LINEAR_VELOCITY_THRESHOLD`).
        angular_threshold: idle angular speed, rad/s (:data:`ANGULAR_VELOCITY_THRESHOLD`).
        wrench_cutoff: Butterworth cut-off for the wrench, Hz (thesis: 1 Hz).
        wrench_order: Butterworth order (thesis: first order).
        sample_rate: Hz.
        dtw_signals: the signals DTW compares, names of :data:`DTW_SIGNALS`
            (default :data:`DEFAULT_DTW_SIGNALS`).
        standardize: scale every DTW channel by its standard deviation pooled over all
            trials (default). Without it m/s, newtons and the 0 … 1 opening would be
            compared raw and the force (tens of N) would decide alone; a pooled (not
            per-trial) scale keeps the differences between trials. Constant channels are
            left out.
        band: Sakoe–Chiba band of the DTW: a radius in samples (int), a fraction of the
            longer trial (float in (0, 1]) or ``None`` = unconstrained
            (:mod:`fof_framework.learning.dtw`).

    Attributes:
        n_trials_: I.
        trials_: the I pre-processed trials (N_i', 15): idle samples removed, wrench
            filtered, quaternions sign-continuous.
        kept_indices_: for each trial the indices (N_i',) of the kept raw samples.
        distances_: (I, I) pairwise DTW distances d_DTW^[i,j].
        medoid_: index m of the medoid trial (minimum sum of squared distances).
        paths_: for each trial its DTW warping path to the medoid, an (L_i, 2) int array
            of (medoid sample, trial sample) pairs, monotone; the medoid's own path is the
            identity.
        aligned_: C ∈ R^{I×N_m×15}, every trial warped onto the medoid's samples. A medoid
            sample matched to several samples of a trial gets their mean (quaternions
            renormalised; the grasp status h takes the last of them so it stays in
            {−1, 0, 1}).
        force_mean_, torque_mean_: F_m, T_m ∈ R^{N_m×3}, means of the warped force and
            torque over the I trials.
    """

    def __init__(
        self,
        linear_threshold: float = LINEAR_VELOCITY_THRESHOLD,
        angular_threshold: float = ANGULAR_VELOCITY_THRESHOLD,
        wrench_cutoff: float = WRENCH_CUTOFF,
        wrench_order: int = 1,
        sample_rate: float = SAMPLE_RATE,
        dtw_signals: Sequence[str] = DEFAULT_DTW_SIGNALS,
        standardize: bool = True,
        band: int | float | None = None,
    ) -> None:
        self.linear_threshold = linear_threshold
        self.angular_threshold = angular_threshold
        self.wrench_cutoff = wrench_cutoff
        self.wrench_order = wrench_order
        self.sample_rate = sample_rate
        self.dtw_signals = dtw_signals
        self.standardize = standardize
        self.band = band

    # ------------------------------------------------------------------ helpers

    def _check_params(self) -> tuple[float, list[str]]:
        rate = _positive(self.sample_rate, "sample_rate")
        _positive(self.linear_threshold, "linear_threshold", allow_zero=True)
        _positive(self.angular_threshold, "angular_threshold", allow_zero=True)
        cutoff = _positive(self.wrench_cutoff, "wrench_cutoff")
        if cutoff >= rate / 2:
            raise ValueError(
                f"wrench_cutoff must be below the Nyquist frequency {rate / 2:g} Hz, "
                f"got {self.wrench_cutoff}"
            )
        if (
            isinstance(self.wrench_order, bool)
            or not isinstance(self.wrench_order, int | np.integer)
            or self.wrench_order < 1
        ):
            raise ValueError(f"wrench_order must be an integer >= 1, got {self.wrench_order!r}")
        if isinstance(self.dtw_signals, str):
            raise ValueError(
                f"dtw_signals must be a sequence of names, got the string {self.dtw_signals!r}"
            )
        signals = list(self.dtw_signals)
        unknown = [x for x in signals if x not in DTW_SIGNALS]
        if not signals or unknown:
            raise ValueError(
                f"dtw_signals must be non-empty names of {', '.join(DTW_SIGNALS)}; got "
                f"{self.dtw_signals!r}"
            )
        return rate, signals

    @staticmethod
    def _signals(trial: NDArray[np.float64], signals: list[str], rate: float) -> NDArray:
        """The (N_i, k) raw DTW channels of one trial."""
        parts = []
        for name in signals:
            if name == "velocity":
                parts.append(np.gradient(trial[:, POSITION], 1.0 / rate, axis=0))
            else:
                parts.append(trial[:, _SIGNAL_COLUMNS[name]].reshape(len(trial), -1))
        return np.concatenate(parts, axis=1)

    def _features(
        self, trials: list[NDArray[np.float64]], signals: list[str], rate: float
    ) -> list[NDArray[np.float64]]:
        """The (N_i, k) DTW feature series of the trials (pooled-standardised channels)."""
        raw = [self._signals(t, signals, rate) for t in trials]
        if not self.standardize:
            return raw
        pooled = np.concatenate(raw)
        std = pooled.std(axis=0)
        used = std > _STD_FLOOR
        if not used.any():
            # every compared channel is constant: all trials look alike, any alignment fits
            return [np.zeros((len(t), 1)) for t in trials]
        mean = pooled.mean(axis=0)[used]
        scale = std[used]
        return [(r[:, used] - mean) / scale for r in raw]

    # ------------------------------------------------------------------ fitting

    def fit(
        self, X: Sequence[ArrayLike | Demonstration], y: Any = None
    ) -> DemonstrationPreprocessor:
        """Pre-process the I trials ``X`` (list of (N_i, 15)); ``y`` is ignored.

        Raises:
            ValueError: fewer than two trials, malformed trials (see :func:`as_trials`), a
                trial that is idle almost throughout, or an invalid parameter.
        """
        rate, signals = self._check_params()
        demos = list(X) if not isinstance(X, np.ndarray | Demonstration) else X
        raw = as_trials(demos, sample_rate=rate)
        trials: list[NDArray[np.float64]] = []
        kept: list[NDArray[np.intp]] = []
        for i, arr in enumerate(raw):
            moving, index = remove_idle(
                arr,
                linear_threshold=float(self.linear_threshold),
                angular_threshold=float(self.angular_threshold),
                sample_rate=rate,
            )
            if len(moving) < _MIN_MOVING:
                raise ValueError(
                    f"{_what(i, demos[i])}: only {len(moving)} of {len(arr)} samples move faster "
                    f"than {self.linear_threshold:g} m/s or {self.angular_threshold:g} rad/s; "
                    f"expected at least {_MIN_MOVING} (a demonstration that stands still?)"
                )
            wrench = slice(FORCE.start, TORQUE.stop)
            moving = moving.copy()
            moving[:, wrench] = lsignal.butter_lowpass(
                moving[:, wrench], float(self.wrench_cutoff), rate, order=int(self.wrench_order)
            )
            trials.append(moving)
            kept.append(index)
        features = self._features(trials, signals, rate)
        distances = np.asarray(dtw.dtw_matrix(features, band=self.band), dtype=float)
        # thesis 6.2.2: the trial with the minimum sum of squared distances (the printed
        # argmax contradicts the text; only the minimum is a medoid)
        medoid = dtw.medoid_from_distances(distances)
        reference = trials[medoid]
        paths: list[NDArray[np.intp]] = []
        aligned = np.empty((len(trials), len(reference), SAMPLE_WIDTH))
        for i, trial in enumerate(trials):
            if i == medoid:
                path = np.repeat(np.arange(len(reference))[:, None], 2, axis=1)
            else:
                path = _as_path(
                    dtw.dtw_path(features[medoid], features[i], band=self.band)[0],
                    len(reference),
                    len(trial),
                )
            paths.append(path)
            aligned[i] = _warp(trial, path, len(reference))
        self.n_trials_ = len(trials)
        self.trials_ = trials
        self.kept_indices_ = kept
        self.distances_ = distances
        self.medoid_ = medoid
        self.paths_ = paths
        self.aligned_ = aligned
        self.force_mean_ = aligned[:, :, FORCE].mean(axis=0)
        self.torque_mean_ = aligned[:, :, TORQUE].mean(axis=0)
        return self

    # ------------------------------------------------------------------ queries

    @property
    def n_samples_(self) -> int:
        """N_m, samples of the medoid time axis."""
        return int(self.aligned_.shape[1])

    @property
    def wrench_mean_(self) -> NDArray[np.float64]:
        """[F_m, T_m] ∈ R^{N_m×6}, the averaged wrench the IC segmentation runs on."""
        return np.concatenate([self.force_mean_, self.torque_mean_], axis=1)

    def to_medoid_index(self, trial: int, index: int) -> int:
        """The medoid sample matched to sample ``index`` of pre-processed trial ``trial``.

        The first medoid sample the DTW path pairs with it (paths are monotone, so this
        keeps the order of events).

        Raises:
            ValueError: a trial or sample index out of range.
        """
        if not 0 <= trial < self.n_trials_:
            raise ValueError(f"trial {trial} out of range (0 … {self.n_trials_ - 1})")
        n = len(self.trials_[trial])
        if not 0 <= index < n:
            raise ValueError(f"sample {index} out of range for trial {trial} (0 … {n - 1})")
        path = self.paths_[trial]
        return int(path[np.flatnonzero(path[:, 1] == index)[0], 0])

    def trial_span(self, trial: int, start: int, end: int) -> tuple[int, int]:
        """The samples ``[a, b)`` of pre-processed trial ``trial`` that the DTW path pairs
        with the medoid samples ``[start, end)`` — a segment on the trial's own time axis
        (e.g. to encode a skill's motion from the unwarped trials).

        Raises:
            ValueError: a trial out of range or an empty / out-of-range span.
        """
        if not 0 <= trial < self.n_trials_:
            raise ValueError(f"trial {trial} out of range (0 … {self.n_trials_ - 1})")
        if not 0 <= start < end <= self.n_samples_:
            raise ValueError(
                f"span [{start}, {end}) must satisfy 0 <= start < end <= {self.n_samples_}"
            )
        path = self.paths_[trial]
        inside = path[(path[:, 0] >= start) & (path[:, 0] < end), 1]
        return int(inside.min()), int(inside.max()) + 1


_MIN_MOVING = 10
"""Fewest moving samples a trial must keep (0.2 s at 50 Hz): the zero-phase filter and the
segmentation need some data, and a shorter demonstration is no task."""


def _as_path(path: Any, n_ref: int, n_trial: int) -> NDArray[np.intp]:
    """A DTW path as an (L, 2) int array of (reference, trial) index pairs, checked."""
    arr = np.asarray(path, dtype=np.intp)
    if arr.ndim != 2 or arr.shape[1] != 2:
        arr = arr.reshape(-1, 2)
    ok = (
        len(arr) > 0
        and tuple(arr[0]) == (0, 0)
        and tuple(arr[-1]) == (n_ref - 1, n_trial - 1)
        and bool((np.diff(arr, axis=0) >= 0).all())
    )
    if not ok:  # pragma: no cover - guards the contract of learning.dtw
        raise ValueError(
            "DTW warping path must run monotonically from (0, 0) to "
            f"({n_ref - 1}, {n_trial - 1}); got one from {tuple(arr[0])} to {tuple(arr[-1])}"
        )
    return arr


def _warp(trial: NDArray[np.float64], path: NDArray[np.intp], n_ref: int) -> NDArray[np.float64]:
    """The (n_ref, 15) trial resampled onto the reference axis along ``path``."""
    out = np.zeros((n_ref, trial.shape[1]))
    counts = np.zeros(n_ref)
    np.add.at(out, path[:, 0], trial[path[:, 1]])
    np.add.at(counts, path[:, 0], 1.0)
    out /= counts[:, None]
    q = out[:, QUATERNION]
    out[:, QUATERNION] = q / np.linalg.norm(q, axis=1, keepdims=True)
    last = np.zeros(n_ref, dtype=np.intp)
    np.maximum.at(last, path[:, 0], path[:, 1])
    out[:, GRASP] = trial[last, GRASP]
    return out
