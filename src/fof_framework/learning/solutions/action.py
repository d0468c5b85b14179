"""The probabilistic action of one solution: GMM/GMR over its demonstrations (thesis 7.2.3).

The aligned demonstrations ``C_s`` of solution s (I_s arrays of N_s samples, thesis
7.2.2) are stacked with the repeated time vector into ``G_s`` (Eq. 7.3) and encoded in a
time-based GMM with ``N_G = N_s / f_s`` components, one per second (k-means
initialisation, EM; :class:`~fof_framework.learning.gmr.TimeGMM`). GMR conditioned on
the time gives the generalised trajectory ``Y_s`` (N_s, 15) and its covariances ``Z_s``
(N_s, 15, 15), whose blocks are those of Eq. 7.4 (:data:`BLOCKS`: pose ``p`` and ``o``,
wrench ``w``, gripper width ``g``, grasp status ``h``). ``Y_s`` is what the execution
commands (Eq. 7.1), ``Z_s`` the confidence bound of the monitoring (Eq. 7.2).

Quaternions (thesis 3.2, 7.2.3): GMR works in Euclidean space, so the quaternion signs of
all demonstrations are first made consistent (the hemisphere of the first sample of the
first demonstration, then sign continuity; :func:`.clustering.consistent_quaternions`),
and the regressed mean quaternion is re-normalised. The covariance stays in the
Euclidean embedding, as in the thesis.

Covariance regularisation (the thesis does not regularise; choices of this project,
parameters of :class:`ProbabilisticAction`): ``Z_s`` is the covariance of a handful of
demonstrations. Along a channel that they repeat (nearly) exactly — the grasp status
during a free motion, the gripper width while it stays open, the position at a point all
demonstrations pass — its variance is (nearly) 0, and then any sensor noise on that
channel makes the Mahalanobis distance (Eq. 7.2) explode. With I_s demonstrations the
spread between them also spans at most I_s − 1 directions of the 15-D space, so some
combinations of channels look (nearly) deterministic too. Hence

    Z_s(t) = Z_GMR(t) + λ · diag(Z_GMR(t)) + diag(σ_floor²),

* ``σ_floor`` (``noise_std``, per column, :data:`SENSOR_NOISE_STD`): the measurement
  noise that a real execution adds to the demonstrated state. It bounds every variance
  from below, so a deviation on a single channel needs about ε·σ_floor to raise an
  anomaly (ε = 6: 6 mm of position, 3 N of force, 0.6 of grasp status, i.e. a real
  change of the status −1/0/1 is always detected).
* ``λ`` (``relative_ridge``, default 0.1): a ridge relative to each channel's own
  variance. It bounds the condition number of the correlation matrix (its eigenvalues
  become ≥ λ / (1 + λ)), so a combination of channels that the few demonstrations happen
  to correlate perfectly cannot be held to the noise floor alone; it inflates every
  variance by only 1 + λ (distances shrink by ≤ 5 %).

Both terms are added to a positive semi-definite matrix, so ``Z_s`` stays symmetric
positive definite and :mod:`.monitor` can factor it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import TYPE_CHECKING, Self

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constants import SAMPLE_RATE, SAMPLE_WIDTH
from ...demo.model import FORCE, GRASP, GRIPPER, POSITION, QUATERNION, TORQUE
from .clustering import _quaternion_columns, consistent_quaternions, validate_demonstrations

if TYPE_CHECKING:
    from ..gmr import TimeGMM

__all__ = ["BLOCKS", "SENSOR_NOISE_STD", "ProbabilisticAction", "noise_floor"]

FloatArray = NDArray[np.float64]

WRENCH = slice(FORCE.start, TORQUE.stop)

BLOCKS: Mapping[str, slice] = MappingProxyType(
    {
        "p": POSITION,
        "o": QUATERNION,
        "w": WRENCH,
        "g": slice(GRIPPER, GRIPPER + 1),
        "h": slice(GRASP, GRASP + 1),
    }
)
"""The modality blocks of the covariance ``Z(t)`` (thesis Eq. 7.4): position, orientation
(quaternion x, y, z, w), wrench (force, torque), gripper finger distance, grasp status."""

SENSOR_NOISE_STD: Mapping[str, float] = MappingProxyType(
    {
        "p": 1e-3,  # m: tracking / kinematic noise of an impedance-controlled arm
        "o": 1e-2,  # quaternion components: about 1.1°, the arm's tracking error (docs)
        "f": 0.5,  # N: wrist FTS after the 1 Hz low-pass, bias included
        "tau": 0.05,  # Nm
        "g": 0.01,  # gripper opening 0 … 1: 1 % of the stroke
        "h": 0.1,  # grasp status −1 / 0 / 1: a real change is ≥ 10 σ
    }
)
"""Default noise floor σ per channel group (``p``, ``o``, ``f``, ``tau``, ``g``, ``h``);
see the module docstring. The simulated wrist sensor of the teaching simulator has
0.2 N / 0.02 Nm white noise and biases of up to 0.6 N (``demo.teaching.sensor``)."""

_NOISE_COLUMNS: Mapping[str, slice] = MappingProxyType(
    {
        "p": POSITION,
        "o": QUATERNION,
        "f": FORCE,
        "tau": TORQUE,
        "g": slice(GRIPPER, GRIPPER + 1),
        "h": slice(GRASP, GRASP + 1),
    }
)


def noise_floor(
    noise_std: Mapping[str, float] | ArrayLike | float | None = None,
    width: int = SAMPLE_WIDTH,
) -> FloatArray:
    """The per-column noise floor σ_floor, shape (width,).

    Args:
        noise_std: ``None`` (:data:`SENSOR_NOISE_STD`), a mapping overriding some of its
            groups (``{"f": 1.0}``), one float for every column, or a (width,) array.
        width: the number of columns; the group mapping needs the 15-column sample.

    Raises:
        ValueError: an unknown group, a negative or non-finite value, a wrong shape.
    """
    if noise_std is None or isinstance(noise_std, Mapping):
        if width != SAMPLE_WIDTH:
            raise ValueError(
                f"per-group noise floors need the {SAMPLE_WIDTH}-column sample; "
                f"give an array of {width} values instead"
            )
        groups = dict(SENSOR_NOISE_STD)
        if noise_std is not None:
            unknown = sorted(set(noise_std) - set(groups))
            if unknown:
                raise ValueError(f"unknown noise group(s) {unknown}: use {sorted(_NOISE_COLUMNS)}")
            groups.update({k: float(v) for k, v in noise_std.items()})
        out = np.zeros(width)
        for name, cols in _NOISE_COLUMNS.items():
            out[cols] = groups[name]
    else:
        arr = np.asarray(noise_std, dtype=np.float64)
        if arr.ndim == 0:
            arr = np.full(width, float(arr))
        if arr.shape != (width,):
            raise ValueError(f"noise_std must be a float or have shape ({width},), got {arr.shape}")
        out = arr.copy()
    if not np.all(np.isfinite(out)) or np.any(out < 0.0):
        raise ValueError("noise floors must be finite and >= 0")
    return out


def _stack_equal_length(
    demonstrations: ArrayLike | Sequence[ArrayLike], width: int | None
) -> list[FloatArray]:
    if isinstance(demonstrations, np.ndarray) and demonstrations.ndim == 2:
        demonstrations = [demonstrations]
    elif isinstance(demonstrations, np.ndarray) and demonstrations.ndim != 3:
        raise ValueError(
            "demonstrations must be a list of (N_s, D) arrays or one (I_s, N_s, D) array, "
            f"got shape {demonstrations.shape}"
        )
    seq = list(demonstrations)  # type: ignore[arg-type]
    if not seq:
        raise ValueError("no demonstrations given")
    first = np.asarray(seq[0])
    w = int(first.shape[-1]) if width is None and first.ndim == 2 else (width or SAMPLE_WIDTH)
    demos = validate_demonstrations(seq, width=w, min_samples=2)
    lengths = {len(d) for d in demos}
    if len(lengths) > 1:
        raise ValueError(
            f"the demonstrations of one action must be aligned to one length, got lengths "
            f"{sorted(lengths)}: align them first (SolutionClustering.fit does, 7.2.2)"
        )
    return demos


def _aligned_moments(
    demos: Sequence[FloatArray], window: float, rate: float, quaternion: NDArray[np.intp] | None
) -> tuple[FloatArray, FloatArray]:
    """Per-step mean of aligned demonstrations and their spread about the per-step mean,
    pooled over the steps within ±window/2 (the ``"aligned"`` estimator of
    :class:`ProbabilisticAction`; pooling gives the few demonstrations' covariance more
    than I − 1 directions)."""
    stack = np.stack(demos)  # (I, N, D)
    mean = stack.mean(axis=0)
    if quaternion is not None:
        mean[:, quaternion] /= np.linalg.norm(mean[:, quaternion], axis=1, keepdims=True)
    n, d = mean.shape
    half = max(0, round(window * rate / 2))
    cov = np.empty((n, d, d))
    for t in range(n):
        lo, hi = max(0, t - half), min(n, t + half + 1)
        residual = (stack[:, lo:hi] - stack[:, lo:hi].mean(axis=0)).reshape(-1, d)
        cov[t] = residual.T @ residual / len(residual)
    return mean, cov


def _check_nonneg(value: float, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    return v


class ProbabilisticAction:
    """Mean trajectory and covariances of one solution (thesis 7.2.3, Eqs. 7.3–7.4).

    Args:
        n_components: GMM components; ``None``: ``N_s / f_s`` scaled by
            ``components_per_second`` (thesis 7.2.3: one per second).
        components_per_second: λ of thesis 3.2 (1.0 gives ``N_G = N_s / f_s``).
        sample_rate: f_s, Hz (the time of step ``i`` is ``i / f_s``).
        noise_std: the noise floor σ_floor, see :func:`noise_floor`.
        relative_ridge: λ of the relative ridge ``λ · diag(Z)``, see the module docstring.
        quaternion: the quaternion columns (sign-aligned before learning, mean
            re-normalised), or None.
        random_state: seed of k-means and EM.
        reg_covar, max_iter: passed to :class:`~fof_framework.learning.gmr.TimeGMM`.
        estimator: ``"gmr"`` (thesis 7.2.3: time-based GMM and GMR) or ``"aligned"``:
            ``Y_s`` is the per-step mean of the aligned demonstrations and ``Z_s`` their
            spread within ±``window``/2 s of the step (timing and path variation). GMR
            with one component per second rounds the corners of a motion: on the
            teaching simulator's carton demonstrations its mean dips 1.1 cm below every
            demonstration at the grasp (aligned within 0.4 mm there) and the palm
            presses the carton (docs/learning.md). Both are regularised the same way.
        window: the ``"aligned"`` estimator's time window, s.

    Attributes (after :meth:`fit` or :meth:`from_arrays`):
        mean_: ``Y_s``, (N_s, D).
        covariance_: ``Z_s``, (N_s, D, D), regularised, symmetric positive definite.
        raw_covariance_: the GMR covariance before regularisation.
        times_: (N_s,) step times, s (``i / sample_rate``).
        noise_std_: (D,) the noise floor used.
        gmm_: the fitted :class:`TimeGMM` (None from :meth:`from_arrays`).
        n_demonstrations_: I_s (0 from :meth:`from_arrays`).
    """

    def __init__(
        self,
        *,
        n_components: int | None = None,
        components_per_second: float = 1.0,
        sample_rate: float = SAMPLE_RATE,
        noise_std: Mapping[str, float] | ArrayLike | float | None = None,
        relative_ridge: float = 0.1,
        quaternion: slice | None = QUATERNION,
        random_state: int | None = 0,
        reg_covar: float = 1e-6,
        max_iter: int = 100,
        estimator: str = "gmr",
        window: float = 0.5,
    ) -> None:
        self.estimator = estimator
        self.window = window
        self.n_components = n_components
        self.components_per_second = components_per_second
        self.sample_rate = sample_rate
        self.noise_std = noise_std
        self.relative_ridge = relative_ridge
        self.quaternion = quaternion
        self.random_state = random_state
        self.reg_covar = reg_covar
        self.max_iter = max_iter

    # -- learning ------------------------------------------------------------------------

    def fit(self, demonstrations: ArrayLike | Sequence[ArrayLike]) -> Self:
        """Learn ``Y_s`` and ``Z_s`` from the aligned demonstrations of one solution.

        Args:
            demonstrations: I_s ≥ 1 aligned demonstrations of equal length N_s ≥ 2, a list
                of (N_s, D) arrays or one (I_s, N_s, D) array (``SolutionClustering.
                aligned(s)``); D = 15 unless ``noise_std`` is an array of another width.

        Returns:
            self, fitted.

        Raises:
            ValueError: unequal lengths, wrong width, NaN/inf, bad hyperparameters.
        """
        from ..gmr import TimeGMM

        width = None
        if self.noise_std is not None and not isinstance(self.noise_std, Mapping):
            arr = np.asarray(self.noise_std)
            width = int(arr.shape[0]) if arr.ndim == 1 else None
        demos = _stack_equal_length(demonstrations, width)
        d = demos[0].shape[1]
        floor = noise_floor(self.noise_std, d)
        ridge = _check_nonneg(self.relative_ridge, "relative_ridge")
        q_idx = _quaternion_columns(self.quaternion, d)
        if q_idx is not None:
            norms = np.linalg.norm(np.concatenate(demos)[:, q_idx], axis=1)
            if np.any(norms < 1e-9):
                raise ValueError("a demonstration has a zero quaternion")
            demos = consistent_quaternions(demos, self.quaternion)
        n = len(demos[0])
        times = np.arange(n, dtype=np.float64) / float(self.sample_rate)
        self.gmm_: TimeGMM | None = None
        self.n_demonstrations_ = len(demos)
        if self.estimator == "aligned":
            mean, cov = _aligned_moments(demos, self.window, float(self.sample_rate), q_idx)
            self._store(mean, cov, times, floor, ridge)
            return self
        if self.estimator != "gmr":
            raise ValueError(f"estimator must be 'gmr' or 'aligned', got {self.estimator!r}")
        gmm = TimeGMM(
            n_components=self.n_components,
            components_per_second=self.components_per_second,
            sample_rate=self.sample_rate,
            random_state=self.random_state,
            reg_covar=self.reg_covar,
            min_variance=0.0,
            max_iter=self.max_iter,
        ).fit(demos)
        mean, cov = gmm.gmr(times, quaternion=self.quaternion)
        self.gmm_ = gmm
        self._store(mean, cov, times, floor, ridge)
        return self

    @classmethod
    def from_arrays(
        cls,
        mean: ArrayLike,
        covariance: ArrayLike,
        *,
        sample_rate: float = SAMPLE_RATE,
        noise_std: Mapping[str, float] | ArrayLike | float | None = 0.0,
        relative_ridge: float = 0.0,
        quaternion: slice | None = QUATERNION,
    ) -> ProbabilisticAction:
        """An action from a given trajectory and covariances (no learning).

        By default nothing is added to ``covariance`` (``noise_std=0``,
        ``relative_ridge=0``); pass the defaults of the constructor to regularise.

        Args:
            mean: (N, D) mean trajectory ``Y``.
            covariance: (N, D, D) symmetric covariances ``Z`` (or one (D, D) for all
                steps).
            sample_rate: Hz.
            noise_std, relative_ridge, quaternion: as in the constructor; the quaternion
                columns of ``mean`` are normalised.

        Raises:
            ValueError: shapes that do not match, NaN/inf, asymmetric covariances.
        """
        y = np.array(mean, dtype=np.float64)
        if y.ndim != 2 or y.shape[0] < 1 or y.shape[1] < 1:
            raise ValueError(f"mean must have shape (N, D), got {y.shape}")
        n, d = y.shape
        z = np.array(covariance, dtype=np.float64)
        if z.shape == (d, d):
            z = np.broadcast_to(z, (n, d, d)).copy()
        if z.shape != (n, d, d):
            raise ValueError(f"covariance must have shape ({n}, {d}, {d}), got {z.shape}")
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            raise ValueError("mean and covariance must be finite")
        if np.any(np.abs(z - z.transpose(0, 2, 1)) > 1e-9 * max(1.0, float(np.abs(z).max()))):
            raise ValueError("covariance must be symmetric")
        q_idx = _quaternion_columns(quaternion, d)
        if q_idx is not None:
            norm = np.linalg.norm(y[:, q_idx], axis=1, keepdims=True)
            if np.any(norm < 1e-12):
                raise ValueError("mean has a zero quaternion")
            y[:, q_idx] /= norm
        action = cls(
            sample_rate=sample_rate,
            noise_std=noise_std,
            relative_ridge=relative_ridge,
            quaternion=quaternion,
        )
        action.gmm_ = None
        action.n_demonstrations_ = 0
        floor = noise_floor(noise_std, d)
        ridge = _check_nonneg(relative_ridge, "relative_ridge")
        action._store(y, z, np.arange(n, dtype=np.float64) / float(sample_rate), floor, ridge)
        return action

    def _store(
        self,
        mean: FloatArray,
        cov: FloatArray,
        times: FloatArray,
        floor: FloatArray,
        ridge: float,
    ) -> None:
        raw = 0.5 * (cov + cov.transpose(0, 2, 1))
        reg = raw.copy()
        idx = np.arange(raw.shape[1])
        reg[:, idx, idx] += ridge * raw[:, idx, idx] + floor**2
        self.mean_ = mean
        self.raw_covariance_ = raw
        self.covariance_ = reg
        self.times_ = times
        self.noise_std_ = floor

    # -- access --------------------------------------------------------------------------

    def _check_fitted(self) -> None:
        if not hasattr(self, "mean_"):
            raise RuntimeError("ProbabilisticAction is not fitted: call fit() first")

    def __len__(self) -> int:
        self._check_fitted()
        return int(self.mean_.shape[0])

    @property
    def n_samples(self) -> int:
        """N_s, the number of steps of the trajectory."""
        return len(self)

    @property
    def duration(self) -> float:
        """The time of the last step, s."""
        self._check_fitted()
        return float(self.times_[-1])

    def std(self) -> FloatArray:
        """(N_s, D) standard deviation of every channel (the ±σ band of Fig. 7.7)."""
        self._check_fitted()
        return np.sqrt(np.einsum("nii->ni", self.covariance_))

    def block(self, rows: str, cols: str | None = None) -> FloatArray:
        """The sub-matrices ``Z_{rows,cols}(t)`` of Eq. 7.4 for all steps.

        Args:
            rows, cols: block names of :data:`BLOCKS` (``cols`` defaults to ``rows``), e.g.
                ``block("w")`` is ``Z_w,w`` (N_s, 6, 6), ``block("p", "h")`` is ``Z_p,h``.

        Raises:
            ValueError: an unknown block name.
        """
        self._check_fitted()
        for name in (rows, cols):
            if name is not None and name not in BLOCKS:
                raise ValueError(f"unknown block {name!r}: use {list(BLOCKS)}")
        r = BLOCKS[rows]
        c = BLOCKS[rows if cols is None else cols]
        return self.covariance_[:, r, c].copy()
