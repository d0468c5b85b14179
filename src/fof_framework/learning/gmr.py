"""Time-based Gaussian mixture model and Gaussian mixture regression (thesis 3.2, 7.2.3).

A :class:`TimeGMM` encodes one or several demonstrations of D channels together with
their time in a single mixture over ``[t, x_1 … x_D]`` (thesis Eq. 3.4, 6.5, 7.3: the
demonstrations are stacked, the same time vector next to each). Expectation maximisation
(scikit-learn's :class:`~sklearn.mixture.GaussianMixture`, full covariances, k-means
initialisation as in thesis 7.3.2) fits the mixture; the number of components is
proportional to the duration (thesis 3.2: ``N_g ∝ N λ / f_s``; 7.2.3: ``N_G = N_s / f_s``,
one component per second).

Gaussian mixture regression (:meth:`TimeGMM.gmr`) conditions the mixture on time and
returns the generalised trajectory ``Y`` (N, D) and its covariances ``Z`` (N, D, D)
(thesis Eq. 3.5, 3.6, 7.4). With component ``k`` partitioned into the time (``t``) and
output (``o``) blocks,

* ``h_k(t) ∝ π_k N(t; μ_t,k, σ²_t,k)`` (responsibilities, computed with log-sum-exp),
* ``m_k(t) = μ_o,k + Σ_ot,k / σ²_t,k (t − μ_t,k)`` (conditional means),
* ``C_k = Σ_oo,k − Σ_ot,k Σ_to,k / σ²_t,k`` (conditional covariances),
* ``Y(t) = Σ_k h_k m_k(t)`` and ``Z(t) = Σ_k h_k (C_k + (m_k − Y)(m_k − Y)ᵀ)``, the mean
  and covariance of the conditional mixture (law of total covariance; the same as the
  ``gmr`` package's ``GMM.condition(...).to_mvn()``).

The gains ``Σ_ot,k / σ²_t,k``, offsets and ``C_k`` are computed once after fitting, so
a query is a handful of vectorised array operations (about 3 ms for 1 000 steps, 10
components and 15 outputs on the 2-core reference machine;
``benchmarks/bench_learning_gmr.py``).

Time is in seconds (the thesis uses the sample index ``u = 1 … N``; GMR is invariant to
that affine change of the input). Quaternion columns are regressed in Euclidean space and
only the mean is re-normalised on request (thesis 3.2, 7.2.3).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from contextlib import AbstractContextManager
from typing import Self

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.exceptions import NotFittedError
from sklearn.mixture import GaussianMixture
from threadpoolctl import ThreadpoolController, threadpool_limits

from ..constants import SAMPLE_RATE

__all__ = ["TimeGMM"]

_threadpools: ThreadpoolController | None = None


def _one_blas_thread() -> AbstractContextManager[object]:
    """Context: BLAS on one thread (GMR's products are small; see :meth:`TimeGMM.gmr`)."""
    global _threadpools
    if _threadpools is None:
        _threadpools = ThreadpoolController()
    return _threadpools.limit(limits=1, user_api="blas")


_LOG_2PI = math.log(2.0 * math.pi)
_LOG_NEGLIGIBLE = -230.0
"""Responsibilities below ``exp(-230) ≈ 1e-100`` of the largest one count as 0."""


def _check_positive(value: float, name: str, *, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        raise ValueError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return v


def _as_trajectories(
    trajectories: ArrayLike | Sequence[ArrayLike],
    times: ArrayLike | Sequence[ArrayLike] | None,
    sample_rate: float,
) -> tuple[list[NDArray[np.float64]], list[NDArray[np.float64]]]:
    """Validated lists of (n_i, d) trajectories and their (n_i,) times."""
    if isinstance(trajectories, np.ndarray) and trajectories.ndim == 2:
        trajs = [np.asarray(trajectories, dtype=float)]
    elif isinstance(trajectories, list | tuple):
        if not trajectories:
            raise ValueError("trajectories is empty")
        first = np.asarray(trajectories[0], dtype=float)
        if first.ndim == 1 and all(np.ndim(x) == 0 for x in trajectories[0]):  # one (n, d) list
            trajs = [np.asarray(trajectories, dtype=float)]
        else:
            trajs = [np.asarray(x, dtype=float) for x in trajectories]
    else:
        trajs = [np.asarray(trajectories, dtype=float)]
    width = trajs[0].shape[1] if trajs[0].ndim == 2 else None
    for i, x in enumerate(trajs):
        if x.ndim != 2 or x.shape[1] < 1:
            raise ValueError(f"trajectory {i} must be 2-D (n, d) with d >= 1, got {x.shape}")
        if x.shape[1] != width:
            raise ValueError(f"trajectory {i} has {x.shape[1]} columns, trajectory 0 has {width}")
        if x.shape[0] < 2:
            raise ValueError(f"trajectory {i} needs at least 2 samples, got {x.shape[0]}")
        if not np.all(np.isfinite(x)):
            raise ValueError(f"trajectory {i} contains NaN or inf")
    if times is None:
        ts = [np.arange(len(x), dtype=float) / sample_rate for x in trajs]
    else:
        if isinstance(times, list | tuple) and times and np.ndim(times[0]) == 1:
            ts = [np.asarray(t, dtype=float) for t in times]
            if len(ts) != len(trajs):
                raise ValueError(f"{len(ts)} time vectors for {len(trajs)} trajectories")
        else:
            shared = np.asarray(times, dtype=float)
            if shared.ndim != 1:
                raise ValueError(f"times must be 1-D (n,) or a list of them, got {shared.shape}")
            ts = [shared] * len(trajs)
        for i, (t, x) in enumerate(zip(ts, trajs, strict=True)):
            if t.shape != (len(x),):
                raise ValueError(
                    f"times of trajectory {i} must have shape ({len(x)},), got {t.shape}"
                )
            if not np.all(np.isfinite(t)):
                raise ValueError(f"times of trajectory {i} contain NaN or inf")
    return trajs, ts


class TimeGMM:
    """Time-based GMM with Gaussian mixture regression (thesis 3.2, 6.3.2, 7.2.3).

    Args:
        n_components: number of Gaussian components; ``None``: proportional to the
            duration, ``max(1, round(components_per_second · T))`` with ``T`` the time span
            of the training data in seconds (at most one per training sample).
        components_per_second: λ of thesis 3.2 (``N_g ∝ N λ / f_s``); the default 1.0 is
            thesis 7.2.3's ``N_G = N_s / f_s``.
        sample_rate: Hz; the time of sample ``i`` of a trajectory is ``i / sample_rate``
            when :meth:`fit` gets no ``times``.
        random_state: seed of the k-means initialisation and EM (reproducible fits).
        reg_covar: regularisation in standardised units: the columns (time included) are
            z-scored before EM (a constant column is only centred) and scikit-learn adds
            ``reg_covar`` to the diagonal of every component covariance, so in data units
            component ``k`` gets ``reg_covar · s_j²`` on column ``j``, ``s_j`` that column's
            standard deviation over all samples (1 for a constant column). It is relative,
            so metres, newtons and unitless columns are regularised alike.
        min_variance: absolute floor, in data units, added after EM to the output diagonal
            of every component covariance: float or (D,) per output column. The GMR
            covariance of every output column is then at least ``min_variance`` (the
            conditional covariances are ``C_k + diag(min_variance)``), so a channel that is
            (nearly) constant, such as the grasp status during a free motion, cannot make
            ``Z(t)`` singular.
        max_iter, tol: EM iterations and convergence threshold (scikit-learn's).

    Attributes:
        n_components_: number of components K.
        n_outputs_: number of output columns D.
        weights_: (K,) mixture weights π_k.
        means_: (K, 1 + D) component means, column 0 is time (s).
        covariances_: (K, 1 + D, 1 + D) component covariances, data units.
        time_range_: (2,) smallest and largest training time, s.
        converged_, n_iter_, lower_bound_: EM diagnostics (``None`` for
            :meth:`from_parameters`).
    """

    def __init__(
        self,
        n_components: int | None = None,
        components_per_second: float = 1.0,
        sample_rate: float = SAMPLE_RATE,
        random_state: int | None = 0,
        reg_covar: float = 1e-6,
        min_variance: float | ArrayLike = 1e-10,
        max_iter: int = 100,
        tol: float = 1e-3,
    ) -> None:
        self.n_components = n_components
        self.components_per_second = components_per_second
        self.sample_rate = sample_rate
        self.random_state = random_state
        self.reg_covar = reg_covar
        self.min_variance = min_variance
        self.max_iter = max_iter
        self.tol = tol

    # -- fitting ------------------------------------------------------------------------

    def _check_hyperparameters(self) -> None:
        if self.n_components is not None and (
            isinstance(self.n_components, bool)
            or not isinstance(self.n_components, int | np.integer)
            or self.n_components < 1
        ):
            raise ValueError(
                f"n_components must be None or an integer >= 1, got {self.n_components!r}"
            )
        _check_positive(self.components_per_second, "components_per_second")
        _check_positive(self.sample_rate, "sample_rate")
        _check_positive(self.reg_covar, "reg_covar", allow_zero=True)
        _check_positive(self.tol, "tol")
        if (
            isinstance(self.max_iter, bool)
            or not isinstance(self.max_iter, int | np.integer)
            or self.max_iter < 1
        ):
            raise ValueError(f"max_iter must be an integer >= 1, got {self.max_iter!r}")

    def _min_variance(self, d: int) -> NDArray[np.float64]:
        floor = np.asarray(self.min_variance, dtype=float)
        if floor.ndim == 0:
            floor = np.full(d, float(floor))
        if floor.shape != (d,):
            raise ValueError(
                f"min_variance must be a float or have shape ({d},), got {floor.shape}"
            )
        if not np.all(np.isfinite(floor)) or np.any(floor < 0.0):
            raise ValueError("min_variance must be finite and >= 0")
        return floor

    def fit(
        self,
        trajectories: ArrayLike | Sequence[ArrayLike],
        times: ArrayLike | Sequence[ArrayLike] | None = None,
    ) -> Self:
        """Fit the mixture on stacked ``[t, x]`` samples (thesis Eq. 3.4, 7.3).

        Args:
            trajectories: one (n, D) array or a list of (n_i, D) arrays (the same D),
                e.g. demonstrations resampled to a common length (:func:`.signal.resample`).
            times: the samples' times in s: ``None`` (``i / sample_rate`` for each
                trajectory, the thesis' repeated time vector), one (n,) array shared by
                all trajectories, or a list of (n_i,) arrays.

        Returns:
            self, fitted.

        Raises:
            ValueError: bad shapes, NaN/inf, fewer samples than components, invalid
                hyperparameters.
        """
        self._check_hyperparameters()
        trajs, ts = _as_trajectories(trajectories, times, float(self.sample_rate))
        d = trajs[0].shape[1]
        floor = self._min_variance(d)
        t = np.concatenate(ts)
        data = np.column_stack([t, np.concatenate(trajs)])
        n = data.shape[0]
        span = float(t.max() - t.min())
        if self.n_components is None:
            k = min(n, max(1, round(float(self.components_per_second) * span)))
        else:
            k = int(self.n_components)
            if k > n:
                raise ValueError(f"n_components={k} exceeds the {n} training samples")
        if span <= 0.0 and k > 1:
            raise ValueError("all training times are equal: time cannot separate components")
        center = data.mean(axis=0)
        std = data.std(axis=0)
        scale = np.where(std > 0.0, std, 1.0)
        z = (data - center) / scale
        gm = GaussianMixture(
            n_components=k,
            covariance_type="full",
            init_params="kmeans",
            reg_covar=float(self.reg_covar),
            random_state=self.random_state,
            max_iter=int(self.max_iter),
            tol=float(self.tol),
        )
        # One thread for BLAS and OpenMP: the problems are small (thousands of samples × 16
        # columns), threads only add overhead, and k-means' idle OpenMP workers spin on
        # the cores for a while afterwards and slow down the next numpy calls (measured on
        # the 2-core reference machine: a GMR query right after a fit took 8 ms, not 1).
        with threadpool_limits(limits=1), warnings.catch_warnings():
            # k-means warns when it finds fewer distinct clusters than asked for; EM still
            # runs (repeated identical demonstrations are a legitimate input).
            warnings.filterwarnings("ignore", message="Number of distinct clusters")
            gm.fit(z)
        means = gm.means_ * scale + center
        covariances = gm.covariances_ * scale[:, None] * scale[None, :]
        covariances[:, 1:, 1:] += np.diag(floor)
        self._set_parameters(gm.weights_, means, covariances)
        self.converged_: bool | None = bool(gm.converged_)
        self.n_iter_: int | None = int(gm.n_iter_)
        self.lower_bound_: float | None = float(gm.lower_bound_)
        self.time_range_ = np.array([t.min(), t.max()])
        return self

    @classmethod
    def from_parameters(
        cls, weights: ArrayLike, means: ArrayLike, covariances: ArrayLike, **hyperparameters: object
    ) -> TimeGMM:
        """A fitted model from given mixture parameters (column 0 is time).

        Args:
            weights: (K,) non-negative weights (normalised to sum 1).
            means: (K, 1 + D).
            covariances: (K, 1 + D, 1 + D) symmetric positive definite.
            hyperparameters: passed to the constructor (only descriptive here).

        Raises:
            ValueError: shapes that do not match, non-finite values, covariances that are
                not symmetric positive definite, weights that do not sum to > 0.
        """
        model = cls(**hyperparameters)  # type: ignore[arg-type]
        model._set_parameters(
            np.asarray(weights, dtype=float),
            np.asarray(means, dtype=float),
            np.asarray(covariances, dtype=float),
        )
        model.converged_ = None
        model.n_iter_ = None
        model.lower_bound_ = None
        model.time_range_ = np.array([model.means_[:, 0].min(), model.means_[:, 0].max()])
        return model

    def _set_parameters(
        self,
        weights: NDArray[np.float64],
        means: NDArray[np.float64],
        covariances: NDArray[np.float64],
    ) -> None:
        if weights.ndim != 1 or weights.size < 1:
            raise ValueError(f"weights must have shape (K,), got {weights.shape}")
        k = weights.size
        if means.ndim != 2 or means.shape[0] != k or means.shape[1] < 2:
            raise ValueError(f"means must have shape ({k}, 1 + D) with D >= 1, got {means.shape}")
        f = means.shape[1]
        if covariances.shape != (k, f, f):
            raise ValueError(
                f"covariances must have shape ({k}, {f}, {f}), got {covariances.shape}"
            )
        for name, arr in (("weights", weights), ("means", means), ("covariances", covariances)):
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} contain NaN or inf")
        if np.any(weights < 0.0) or weights.sum() <= 0.0:
            raise ValueError("weights must be >= 0 with a positive sum")
        asym = np.abs(covariances - covariances.transpose(0, 2, 1)).max(axis=(1, 2))
        if np.any(asym > 1e-8 * np.abs(covariances).max(axis=(1, 2))):
            raise ValueError("covariances must be symmetric")
        try:
            np.linalg.cholesky(covariances)
        except np.linalg.LinAlgError:
            raise ValueError("covariances must be positive definite") from None
        self.weights_ = weights / weights.sum()
        self.means_ = means.copy()
        self.covariances_ = 0.5 * (covariances + covariances.transpose(0, 2, 1))
        self.n_components_ = k
        self.n_outputs_ = f - 1
        self._prepare()

    def _prepare(self) -> None:
        """Per-component conditioning on time, computed once (see the module docstring)."""
        cov = self.covariances_
        mu_t = self.means_[:, 0]
        var_t = cov[:, 0, 0]
        cross = cov[:, 1:, 0]  # Σ_ot, (K, D)
        gain = cross / var_t[:, None]  # (K, D)
        cond = cov[:, 1:, 1:] - cross[:, :, None] * gain[:, None, :]
        cond = 0.5 * (cond + cond.transpose(0, 2, 1))
        with np.errstate(divide="ignore"):
            log_weights = np.log(self.weights_)
        self._mu_t = mu_t
        self._half_prec_t = 0.5 / var_t
        self._log_norm = log_weights - 0.5 * (_LOG_2PI + np.log(var_t))
        self._gain = gain
        self._offset = self.means_[:, 1:] - gain * mu_t[:, None]  # m_k(t) = offset + gain·t
        d = self.n_outputs_
        self._cond_flat = cond.reshape(self.n_components_, d * d)
        self.conditional_covariances_ = cond

    # -- regression ---------------------------------------------------------------------

    def _check_fitted(self) -> None:
        if not hasattr(self, "weights_"):
            raise NotFittedError("TimeGMM is not fitted: call fit() or from_parameters() first")

    @staticmethod
    def _as_times(t: ArrayLike) -> NDArray[np.float64]:
        arr = np.asarray(t, dtype=float)
        if arr.ndim == 0:
            arr = arr.reshape(1)
        if arr.ndim != 1:
            raise ValueError(f"t must be a 1-D array of times (N,), got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError("t contains NaN or inf")
        return arr

    def responsibilities(self, t: ArrayLike) -> NDArray[np.float64]:
        """h_k(t): posterior of each component given the time, (N, K), rows sum to 1.

        Computed in log space with log-sum-exp, so times far from every component still
        give finite responsibilities (the nearest component in Mahalanobis distance wins).
        """
        self._check_fitted()
        tt = self._as_times(t)
        log_p = self._log_norm - (tt[:, None] - self._mu_t) ** 2 * self._half_prec_t
        log_p -= log_p.max(axis=1, keepdims=True)
        # Negligible responsibilities are set to 0: exp() of very negative numbers yields
        # subnormal floats, and arithmetic on those is ~100× slower on x86.
        h = np.where(log_p > _LOG_NEGLIGIBLE, np.exp(log_p), 0.0)
        h /= h.sum(axis=1, keepdims=True)
        return h

    def predict(self, t: ArrayLike, *, quaternion: slice | None = None) -> NDArray[np.float64]:
        """GMR mean ``Y`` only (N, D); cheaper than :meth:`gmr`. See :meth:`gmr`."""
        h = self.responsibilities(t)
        tt = self._as_times(t)
        with _one_blas_thread():
            mean = h @ self._offset + tt[:, None] * (h @ self._gain)
        return self._normalise(mean, quaternion)

    def gmr(
        self, t: ArrayLike, *, quaternion: slice | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Gaussian mixture regression of the outputs given time (thesis 3.2, Eq. 3.5-3.6, 7.4).

        Fully vectorised over the queries: per step only the responsibilities and the
        conditional means change, the gains and conditional covariances are precomputed.
        The products run on one BLAS thread: they are small, and waking BLAS worker
        threads on a loaded 2-core machine costs more (milliseconds) than the work.

        Args:
            t: (N,) query times, s (a scalar is one query).
            quaternion: output columns holding a quaternion, e.g. ``slice(3, 7)`` for the
                15-column sample; those 4 columns of the mean are re-normalised to unit
                length (thesis 3.2), the covariance is left in the Euclidean embedding.

        Returns:
            ``(Y, Z)``: mean (N, D) and covariance (N, D, D), symmetric positive
            semi-definite by construction (a weighted sum of the conditional covariances
            and of outer products), every variance >= ``min_variance``.
        """
        h = self.responsibilities(t)
        tt = self._as_times(t)
        n, k, d = tt.size, self.n_components_, self.n_outputs_
        with _one_blas_thread():
            mean = h @ self._offset + tt[:, None] * (h @ self._gain)
            # deviations of the component means from the mixture mean, weighted by sqrt(h)
            dev = self._offset[None, :, :] + tt[:, None, None] * self._gain[None, :, :]
            dev -= mean[:, None, :]
            dev *= np.sqrt(h)[:, :, None]
            cov = (h @ self._cond_flat).reshape(n, d, d)
            if k > 1:
                cov += np.matmul(dev.transpose(0, 2, 1), dev)
        cov += cov.transpose(0, 2, 1)
        cov *= 0.5
        return self._normalise(mean, quaternion), cov

    def _normalise(
        self, mean: NDArray[np.float64], quaternion: slice | None
    ) -> NDArray[np.float64]:
        if quaternion is None:
            return mean
        if not isinstance(quaternion, slice):
            raise ValueError(f"quaternion must be a slice of 4 output columns, got {quaternion!r}")
        idx = np.arange(self.n_outputs_)[quaternion]
        if idx.size != 4:
            raise ValueError(
                f"quaternion {quaternion!r} selects {idx.size} of the "
                f"{self.n_outputs_} output columns, not 4"
            )
        q = mean[:, idx]
        norm = np.linalg.norm(q, axis=1, keepdims=True)
        mean[:, idx] = q / np.where(norm > 0.0, norm, 1.0)
        return mean
