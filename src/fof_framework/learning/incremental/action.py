"""One action of collaborative incremental programming (CIP, thesis 7.3.3–7.3.4).

In CIP the person demonstrates a new behaviour only once, ``X_Udem`` (N_U, 15); the robot
then repeats it, ``X_Rrep`` (N_R, 15) (thesis 7.3.3). The repetition adds the variance of
the environment (objects set back with some uncertainty) and the difference between the
human's and the controller's dynamics. :class:`IncrementalAction` learns from these trials:

1. quaternion signs made consistent (:func:`..solutions.clustering.consistent_quaternions`);
2. z-transform over all trials (:func:`..solutions.clustering.z_transform`), DTW alignment
   of every repetition onto the demonstration's time axis (:func:`..dtw.align_to`), the
   z-transform undone — the joint time vector has the demonstration's length N = N_U;
3. the time-based GMM over ``G_s = [X_U n; X_R n]`` (Eq. 7.8) and GMR, or the per-step
   ``"aligned"`` estimator, both by :class:`..solutions.action.ProbabilisticAction`
   (mean ``Y_s`` (N, 15), covariances ``Z_s`` (N, 15, 15), regularised);
4. the automatic anomaly thresholds (thesis 7.3.4): for every trial d ∈ {U, R} and
   modality m the largest Mahalanobis distance of the trial under the model,

       D̃_{m,d} = max_t sqrt((M_{m,d}^{(t)} − Y_m^{(t)}) (Z_m^{(t)})⁻¹ (…)ᵀ)      (Eq. 7.9)

   and the largest over the trials, ε_m = max_d D̃_{m,d} (Eq. 7.10);
5. the online monitor: an anomaly when any ``D_m`` stays above ε_m for e = 30 consecutive
   steps (:class:`..solutions.monitor.Monitor` with ``modality_thresholds``; the total
   ``D_M`` is not monitored in CIP).

Choices where the thesis is silent (documented parameters):

* ``min_threshold`` (default 1.0) bounds every ε_m from below. A modality that all trials
  repeat exactly (the gripper width during a free motion) has D̃ ≈ 0 under the noise
  floor of ``ProbabilisticAction``, and ε_m = 0 would flag every sensor sample.
* ``estimator`` defaults to ``"aligned"`` (the project's default, see
  ``ProbabilisticAction``: GMR with one component per second rounds the corners of a
  motion); ``"gmr"`` is the thesis' GMM/GMR.
* more than one repetition is accepted (refinement trials of 7.3.4 are further
  "repetitions", the thesis' ``X_R`` placeholder), and none: then the model holds the
  demonstration alone (covariance = noise floor).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Self

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constants import SAMPLE_RATE, SAMPLE_WIDTH
from ...demo.model import QUATERNION
from ..dtw import align_to
from ..solutions.action import ProbabilisticAction
from ..solutions.clustering import (
    _quaternion_columns,
    consistent_quaternions,
    validate_demonstrations,
    z_transform,
)
from ..solutions.monitor import DEFAULT_CONSECUTIVE, MODALITIES, MahalanobisFactors, Monitor

__all__ = ["DEFAULT_ALPHA", "DEFAULT_CONSECUTIVE", "IncrementalAction"]

FloatArray = NDArray[np.float64]

DEFAULT_ALPHA = 1.0 / 3.0
"""α of Eq. 7.11 (thesis 7.3.4: α = 1/3 with e = 30)."""


class IncrementalAction:
    """An action learned from one demonstration and the robot's repetition(s) (7.3.3).

    Args:
        estimator: ``"aligned"`` (default) or ``"gmr"`` (thesis Eq. 7.8, GMM/GMR), passed
            to :class:`~..solutions.action.ProbabilisticAction`.
        consecutive: e, consecutive steps above ε_m that raise an anomaly (thesis: 30).
        min_threshold: lower bound of every ε_m (see the module docstring).
        noise_std, relative_ridge, window, random_state: passed to ``ProbabilisticAction``.
        band: Sakoe–Chiba band of the DTW alignment (None: unconstrained).
        sample_rate: f_s, Hz.

    Attributes (after :meth:`fit`):
        model_: the fitted ``ProbabilisticAction`` (``mean_`` ``Y_s``, ``covariance_``
            ``Z_s``).
        factors_: the ``MahalanobisFactors`` of the model.
        aligned_: the trials on the joint time axis, ``[X_U, X_R1, …]`` each (N, 15).
        max_distances_: ``D̃_{m,d}`` (Eq. 7.9), one mapping modality → value per trial.
        thresholds_: ε_m (Eq. 7.10, bounded below by ``min_threshold``).
    """

    def __init__(
        self,
        *,
        estimator: str = "aligned",
        consecutive: int = DEFAULT_CONSECUTIVE,
        min_threshold: float = 1.0,
        noise_std: Mapping[str, float] | ArrayLike | float | None = None,
        relative_ridge: float = 0.1,
        window: float = 0.5,
        random_state: int | None = 0,
        band: int | float | None = None,
        sample_rate: float = SAMPLE_RATE,
    ) -> None:
        self.estimator = estimator
        self.consecutive = consecutive
        self.min_threshold = min_threshold
        self.noise_std = noise_std
        self.relative_ridge = relative_ridge
        self.window = window
        self.random_state = random_state
        self.band = band
        self.sample_rate = sample_rate

    def params(self) -> dict[str, object]:
        """The constructor arguments (a new, unfitted action: ``IncrementalAction(**p)``)."""
        return {
            "estimator": self.estimator,
            "consecutive": self.consecutive,
            "min_threshold": self.min_threshold,
            "noise_std": self.noise_std,
            "relative_ridge": self.relative_ridge,
            "window": self.window,
            "random_state": self.random_state,
            "band": self.band,
            "sample_rate": self.sample_rate,
        }

    def clone(self) -> IncrementalAction:
        """An unfitted action with the same parameters."""
        return IncrementalAction(**self.params())  # type: ignore[arg-type]

    # -- learning ------------------------------------------------------------------------

    def fit(
        self,
        demonstration: ArrayLike,
        repetitions: ArrayLike | Sequence[ArrayLike] = (),
        *,
        align: bool | Sequence[bool] = True,
    ) -> Self:
        """Align, encode and threshold (thesis 7.3.3, Eqs. 7.8–7.10).

        Args:
            demonstration: ``X_Udem``, (N_U, 15), N_U ≥ 2.
            repetitions: ``X_Rrep`` (one (N_R, 15) array) or a sequence of them (further
                trials such as refinements, 7.3.4); may be empty.
            align: DTW-align the repetitions to the demonstration (7.3.3). ``False``: they
                are already on its time axis and must have its length (parts of a split
                action, :meth:`split`). One flag per repetition mixes both.

        Raises:
            ValueError: a bad array (shape, NaN/inf, too short), unequal lengths with
                ``align=False``, bad parameters.
        """
        self._check_params()
        demo = validate_demonstrations([demonstration], width=SAMPLE_WIDTH, min_samples=2)[0]
        if isinstance(repetitions, np.ndarray) and repetitions.ndim == 2:
            repetitions = [repetitions]
        reps = list(repetitions)  # type: ignore[arg-type]
        reps_arr = (
            validate_demonstrations(reps, width=SAMPLE_WIDTH, min_samples=2, what="repetition")
            if reps
            else []
        )
        flags = [bool(align)] * len(reps_arr) if isinstance(align, bool) else list(align)
        if len(flags) != len(reps_arr):
            raise ValueError(f"{len(flags)} align flags for {len(reps_arr)} repetitions")
        trials = consistent_quaternions([demo, *reps_arr], QUATERNION)
        bad = [
            i
            for i, (r, f) in enumerate(zip(trials[1:], flags, strict=True))
            if not f and len(r) != len(trials[0])
        ]
        if bad:
            raise ValueError(
                f"repetition(s) {bad} do not have the demonstration's length "
                f"{len(trials[0])}: DTW-align them (align=True)"
            )
        aligned = self._align(trials, flags)
        model = ProbabilisticAction(
            estimator=self.estimator,
            noise_std=self.noise_std,
            relative_ridge=self.relative_ridge,
            window=self.window,
            random_state=self.random_state,
            sample_rate=self.sample_rate,
        ).fit(aligned)
        factors = MahalanobisFactors.from_action(model)
        maxima: list[Mapping[str, float]] = []
        for trial in aligned:  # Eq. 7.9
            dist = factors.distances(trial)
            maxima.append(
                MappingProxyType({m: float(np.max(v)) for m, v in dist.modalities.items()})
            )
        thresholds = {  # Eq. 7.10
            m: max(float(self.min_threshold), max(d[m] for d in maxima)) for m in factors.names
        }
        self.model_ = model
        self.factors_ = factors
        self.aligned_: list[FloatArray] = aligned
        self.max_distances_: list[Mapping[str, float]] = maxima
        self.thresholds_: Mapping[str, float] = MappingProxyType(thresholds)
        self.align_flags_: tuple[bool, ...] = tuple(flags)
        return self

    def _check_params(self) -> None:
        e = self.consecutive
        if isinstance(e, bool) or not isinstance(e, int | np.integer) or e < 1:
            raise ValueError(f"consecutive (e) must be an integer >= 1, got {e!r}")
        t = self.min_threshold
        if (
            isinstance(t, bool)
            or not isinstance(t, int | float)
            or not (math.isfinite(t) and t > 0)
        ):
            raise ValueError(f"min_threshold must be a finite number > 0, got {t!r}")

    def _align(self, trials: list[FloatArray], flags: Sequence[bool]) -> list[FloatArray]:
        """DTW on z-transformed trials onto the demonstration's time axis (7.3.3)."""
        if not any(flags):
            return trials
        standardised, mean, scale = z_transform(trials)
        q_idx = _quaternion_columns(QUATERNION, SAMPLE_WIDTH)
        out = [trials[0]]
        for series, raw, flag in zip(standardised[1:], trials[1:], flags, strict=True):
            if not flag:
                out.append(raw)
                continue
            w = align_to(standardised[0], series, band=self.band) * scale + mean
            if q_idx is not None:
                w[:, q_idx] /= np.linalg.norm(w[:, q_idx], axis=1, keepdims=True)
            out.append(w)
        return out

    # -- use -----------------------------------------------------------------------------

    def _check_fitted(self) -> None:
        if not hasattr(self, "model_"):
            raise RuntimeError("IncrementalAction is not fitted: call fit() first")

    def __len__(self) -> int:
        self._check_fitted()
        return len(self.model_)

    @property
    def mean_(self) -> FloatArray:
        """``Y_s`` (N, 15)."""
        self._check_fitted()
        return self.model_.mean_

    @property
    def covariance_(self) -> FloatArray:
        """``Z_s`` (N, 15, 15)."""
        self._check_fitted()
        return self.model_.covariance_

    def first_state(self, modality: str | None = None) -> FloatArray:
        """``Y_s^{(0)}``, or its columns of ``modality`` (Eq. 7.12)."""
        self._check_fitted()
        y0 = self.model_.mean_[0]
        if modality is None:
            return y0.copy()
        return y0[modality_columns(modality)].copy()

    def monitor(self, solution: str | None = None) -> Monitor:
        """A fresh online monitor: ε_m per modality, e consecutive steps (7.3.4)."""
        self._check_fitted()
        return Monitor(
            self.factors_,
            threshold=None,
            consecutive=int(self.consecutive),
            modality_thresholds=dict(self.thresholds_),
            solution=solution,
        )

    def split(self, t: int) -> tuple[IncrementalAction, IncrementalAction]:
        """Two actions, steps ``[0, t)`` and ``[t, N)`` of the aligned trials (7.3.4).

        Each part is encoded again from its slice of the aligned trials (no new DTW) and
        gets its own thresholds by Eqs. 7.9/7.10 over its steps.

        Raises:
            ValueError: a part shorter than 2 steps.
        """
        self._check_fitted()
        n = len(self)
        if isinstance(t, bool) or not isinstance(t, int | np.integer) or not 2 <= t <= n - 2:
            raise ValueError(
                f"cannot split an action of {n} steps at {t!r}: each part needs >= 2 steps"
            )
        head = self.clone().fit(
            self.aligned_[0][:t], [a[:t] for a in self.aligned_[1:]], align=False
        )
        tail = self.clone().fit(
            self.aligned_[0][t:], [a[t:] for a in self.aligned_[1:]], align=False
        )
        return head, tail


def modality_columns(modality: str) -> NDArray[np.intp]:
    """The sample columns of a monitored modality name (``p``, ``o``, ``f``, ``tau``,
    ``g``, ``h``; :data:`..solutions.monitor.MODALITIES`)."""
    if modality not in MODALITIES:
        raise ValueError(f"unknown modality {modality!r}: use {list(MODALITIES)}")
    cols = MODALITIES[modality]
    return np.atleast_1d(np.arange(SAMPLE_WIDTH)[cols]).astype(np.intp)
