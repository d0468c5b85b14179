"""Discrete dynamic movement primitives for position and orientation (thesis 6.3.2).

The thesis encodes the free motions (MO, GO, GC) as DMPs learned from the GMR trajectory
of several demonstrations, for position and for orientation as quaternions with the
quaternion logarithmic and exponential maps (the thesis' reference [202]; implemented here
after Ude et al. 2014), with adaptable start and goal (6.3.2 "Motion Encoding", 6.3.3
Algorithm 6).

Formulation (Ijspeert et al. 2013, with the conventions of the ``movement_primitives``
package, so that both learn the same weights; the classes' docstrings quantify how the
rollouts differ):

* canonical system ``z(t) = exp(−α_z t / τ)``, τ the duration; ``α_z = ln 100`` by default
  so that ``z(τ) = 0.01``;
* forcing term ``f(z) = z · Σ_i ψ_i(z) w_i / Σ_i ψ_i(z)`` with Gaussian basis functions
  ``ψ_i(z) = exp(−h_i (z − c_i)²)``, centres ``c_i = z(i τ / (N − 1))`` (equally spaced in
  time) and widths such that neighbouring basis functions cross at ``overlap`` (0.8):
  ``h_i = −ln(overlap) / (c_{i+1} − c_i)²`` (the last one repeats the previous width);
* position: ``τ² ÿ = α_y (β_y (g − y) − τ ẏ) + f(z)``;
* orientation (Ude et al. 2014): ``τ² ω̇ = α_y (β_y 2 log(g ∗ q̄) − τ ω) + f(z)``,
  ``q̇ = ½ ω ∗ q`` with the world-frame angular velocity ω;
* optionally (``smooth_scaling``, Pastor et al. 2009) ``− α_y β_y (g − y_0) z`` inside the
  spring term, which removes the acceleration jump at the start when the goal moves.

The forcing term is not scaled by ``g − y_0``: a new start or goal keeps the demonstrated
shape and the spring absorbs the offset, which stays well-behaved when a coordinate of the
demonstration starts and ends at the same value (a division by ``g − y_0 ≈ 0`` otherwise).

Learning (``fit``) computes the target forcing values from the demonstration's
derivatives (``numpy.gradient``; the final velocity and acceleration are taken as 0) and
solves for the weights by (ridge-regularised) linear least squares over all samples at
once. Rollouts integrate with the classical Runge-Kutta scheme (RK4) at the output step:
for the position DMP the RK4 map of the linear system is applied as a linear recurrence
(``scipy.signal.lfilter``, no Python loop); the orientation DMP integrates
``(2 log(g ∗ q̄), ω)`` with RK4, using the inverse right Jacobian of SO(3).

Quaternions are (x, y, z, w), as everywhere in fof_framework.
"""

from __future__ import annotations

import math
from typing import Self

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import lfilter
from sklearn.exceptions import NotFittedError

__all__ = [
    "OrientationDMP",
    "PositionDMP",
    "angular_velocities",
    "quaternion_exp",
    "quaternion_log",
    "quaternion_multiply",
    "sign_continuous",
]

_UNIT_TOLERANCE = 0.1
"""``| |q| − 1 |`` above this is an error (same as the demonstration model); below it
quaternions are renormalised."""


# -- quaternion helpers (x, y, z, w), vectorised over leading axes ----------------------


def quaternion_multiply(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product ``a ∗ b`` of quaternions (…, 4) in (x, y, z, w) order (broadcasts)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def _conjugate(q: NDArray[np.float64]) -> NDArray[np.float64]:
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def quaternion_log(q: ArrayLike) -> NDArray[np.float64]:
    """Logarithmic map of unit quaternions (…, 4) xyzw to (…, 3) (Ude et al. 2014).

    ``log(q) = arccos(w) v / |v|`` for ``q = (v, w)``, of the representative with
    ``w >= 0`` (q and −q are the same rotation), so ``|log q| <= π/2`` and ``2 log q`` is
    the shortest rotation vector (axis × angle, angle in [0, π]). ``log(1) = 0``.
    """
    q = np.asarray(q, dtype=float)
    q = np.where(q[..., 3:4] < 0.0, -q, q)
    v = q[..., :3]
    s = np.linalg.norm(v, axis=-1)
    w = q[..., 3]
    small = s < 1e-12
    # atan2 is accurate near 0 and π; for |v| -> 0, atan2(s, w) / s -> 1 / w
    factor = np.where(
        small, 1.0 / np.where(small, w, 1.0), np.arctan2(s, w) / np.where(small, 1.0, s)
    )
    return v * factor[..., None]


def quaternion_exp(r: ArrayLike) -> NDArray[np.float64]:
    """Exponential map (…, 3) -> unit quaternions (…, 4) xyzw (Ude et al. 2014).

    ``exp(r) = (sin|r| r / |r|, cos|r|)``, ``exp(0) = (0, 0, 0, 1)``; the inverse of
    :func:`quaternion_log` for ``|r| < π/2``. A rotation vector φ is ``exp(φ / 2)``.
    """
    r = np.asarray(r, dtype=float)
    theta = np.linalg.norm(r, axis=-1)
    sinc = np.sinc(theta / np.pi)  # sin(θ)/θ, 1 at θ = 0
    return np.concatenate([r * sinc[..., None], np.cos(theta)[..., None]], axis=-1)


def sign_continuous(q: ArrayLike) -> NDArray[np.float64]:
    """Quaternion series (n, 4) with signs flipped so that consecutive samples have dot >= 0.

    The first sample keeps its sign. q and −q are the same rotation; a sign-continuous
    series is needed for differences, interpolation and plots.
    """
    q = np.array(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4:
        raise ValueError(f"quaternions must have shape (n, 4), got {q.shape}")
    if len(q) < 2:
        return q
    flips = np.sum(q[1:] * q[:-1], axis=1) < 0.0
    sign = np.concatenate([[1.0], np.where(np.cumsum(flips) % 2 == 1, -1.0, 1.0)])
    return q * sign[:, None]


def angular_velocities(q: ArrayLike, t: ArrayLike) -> NDArray[np.float64]:
    """World-frame angular velocities (n, 3), rad/s, of a quaternion series (n, 4) at times (n,).

    Central differences ``2 log(q_{i+1} ∗ q̄_{i−1}) / (t_{i+1} − t_{i−1})``, one-sided at the
    ends (as ``pytransform3d.rotations.quaternion_gradient``, with the actual time steps).
    """
    qq = np.asarray(q, dtype=float)
    tt = np.asarray(t, dtype=float)
    n = len(qq)
    if n < 2:
        raise ValueError("angular_velocities needs at least 2 samples")
    nxt = np.concatenate([np.arange(1, n), [n - 1]])
    prv = np.concatenate([[0], np.arange(0, n - 1)])
    rel = quaternion_multiply(qq[nxt], _conjugate(qq[prv]))
    return 2.0 * quaternion_log(rel) / (tt[nxt] - tt[prv])[:, None]


def _as_unit_quaternions(q: ArrayLike, what: str) -> NDArray[np.float64]:
    arr = np.array(q, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 4:
        raise ValueError(f"{what} must have 4 components (x, y, z, w), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} contains NaN or inf")
    norm = np.linalg.norm(arr, axis=-1, keepdims=True)
    if np.any(np.abs(norm - 1.0) > _UNIT_TOLERANCE):
        raise ValueError(
            f"{what} is not a unit quaternion (x, y, z, w): |q| deviates from 1 by more "
            f"than {_UNIT_TOLERANCE:g}"
        )
    return arr / norm


# -- shared DMP machinery -----------------------------------------------------------------


def _as_time(t: ArrayLike | float, n: int) -> NDArray[np.float64]:
    """Times (n,) from t: a scalar step dt > 0 or an (n,) strictly increasing array."""
    arr = np.asarray(t, dtype=float)
    if arr.ndim == 0:
        dt = float(arr)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be a positive number of seconds, got {t!r}")
        return np.arange(n, dtype=float) * dt
    if arr.shape != (n,):
        raise ValueError(f"t must be a step dt or times of shape ({n},), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("t contains NaN or inf")
    if np.any(np.diff(arr) <= 0.0):
        raise ValueError("t must be strictly increasing")
    return arr - arr[0]


class _DMP:
    """Hyperparameters, basis functions and weight fitting shared by both DMPs."""

    weights_: NDArray[np.float64]
    centers_: NDArray[np.float64]
    widths_: NDArray[np.float64]
    start_: NDArray[np.float64]
    goal_: NDArray[np.float64]
    duration_: float
    dt_: float
    n_dims_: int

    def __init__(
        self,
        n_basis: int = 30,
        alpha_y: float = 25.0,
        beta_y: float | None = None,
        alpha_z: float = math.log(100.0),
        overlap: float = 0.8,
        regularization: float = 0.0,
        smooth_scaling: bool = False,
    ) -> None:
        self.n_basis = n_basis
        self.alpha_y = alpha_y
        self.beta_y = beta_y
        self.alpha_z = alpha_z
        self.overlap = overlap
        self.regularization = regularization
        self.smooth_scaling = smooth_scaling

    def _check_hyperparameters(self) -> None:
        if (
            isinstance(self.n_basis, bool)
            or not isinstance(self.n_basis, int | np.integer)
            or self.n_basis < 2
        ):
            raise ValueError(f"n_basis must be an integer >= 2, got {self.n_basis!r}")
        for name in ("alpha_y", "alpha_z"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if self.beta_y is not None and not (
            isinstance(self.beta_y, int | float) and math.isfinite(self.beta_y) and self.beta_y > 0
        ):
            raise ValueError(f"beta_y must be None (alpha_y / 4) or positive, got {self.beta_y!r}")
        if not (isinstance(self.overlap, int | float) and 0.0 < self.overlap < 1.0):
            raise ValueError(f"overlap must lie in (0, 1), got {self.overlap!r}")
        if not (isinstance(self.regularization, int | float) and self.regularization >= 0.0):
            raise ValueError(f"regularization must be >= 0, got {self.regularization!r}")

    @property
    def _beta(self) -> float:
        """β_y; None means critical damping of the spring, α_y / 4."""
        return float(self.alpha_y) / 4.0 if self.beta_y is None else float(self.beta_y)

    def _init_basis(self) -> None:
        n = int(self.n_basis)
        self.centers_ = np.exp(-float(self.alpha_z) * np.arange(n) / (n - 1))
        widths = -math.log(float(self.overlap)) / np.diff(self.centers_) ** 2
        self.widths_ = np.append(widths, widths[-1])

    def _features(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """Design matrix (n, n_basis): ``z ψ_i(z) / Σ ψ(z)``."""
        psi = np.exp(-self.widths_ * (z[:, None] - self.centers_) ** 2)
        return z[:, None] * psi / psi.sum(axis=1, keepdims=True)

    def _phase(self, t: NDArray[np.float64], tau: float) -> NDArray[np.float64]:
        return np.exp(-float(self.alpha_z) * t / tau)

    def _solve_weights(self, z: NDArray[np.float64], forces: NDArray[np.float64]) -> None:
        x = self._features(z)
        lam = float(self.regularization)
        if lam > 0.0:
            weights = np.linalg.solve(x.T @ x + lam * np.eye(x.shape[1]), x.T @ forces)
        else:
            weights = np.linalg.lstsq(x, forces, rcond=None)[0]
        self.weights_ = np.asarray(weights, dtype=float)

    def _forcing(self, z: NDArray[np.float64]) -> NDArray[np.float64]:
        """f(z) (n, dims)."""
        return self._features(z) @ self.weights_

    def _check_fitted(self) -> None:
        if not hasattr(self, "weights_"):
            raise NotFittedError(f"{type(self).__name__} is not fitted: call fit() first")

    def rollout_times(
        self, duration: float | None = None, dt: float | None = None
    ) -> NDArray[np.float64]:
        """The time grid (n,) of :meth:`rollout` (s, from 0 to ``duration`` inclusive).

        ``n = max(2, round(duration / dt) + 1)`` samples evenly spaced over ``[0, duration]``
        (the step is adjusted so the last sample falls on ``duration``).
        """
        self._check_fitted()
        tau = self.duration_ if duration is None else float(duration)
        step = self.dt_ if dt is None else float(dt)
        if not (math.isfinite(tau) and tau > 0.0):
            raise ValueError(f"duration must be a positive number of seconds, got {duration!r}")
        if not (math.isfinite(step) and step > 0.0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        n = max(2, round(tau / step) + 1)
        return np.linspace(0.0, tau, n)


class PositionDMP(_DMP):
    """Discrete DMP of a (n, d) position trajectory, typically d = 3 (thesis 6.3.2).

    ``τ² ÿ = α_y (β_y (g − y) − τ ẏ) + f(z)`` (module docstring). Learned weights
    reproduce the demonstration; :meth:`rollout` adapts start, goal and duration.

    Args:
        n_basis: number of Gaussian basis functions N per dimension (>= 2).
        alpha_y: spring gain α_y of the transformation system.
        beta_y: damper ratio β_y; ``None`` is critical damping ``α_y / 4``.
        alpha_z: decay of the canonical system; ``z(τ) = exp(−α_z)`` (0.01 by default).
        overlap: value at which neighbouring basis functions cross, in (0, 1).
        regularization: ridge coefficient λ of the weight regression (0: least squares).
        smooth_scaling: subtract ``α_y β_y (g − y_0) z`` (Pastor et al. 2009).

    Attributes:
        weights_: (n_basis, d) forcing-term weights.
        start_, goal_: (d,) demonstrated start and goal.
        duration_: demonstrated duration τ, s. dt_: its mean time step, s.
        centers_, widths_: (n_basis,) basis functions in phase space.

    Compared with ``movement_primitives.dmp.DMP`` 0.9.1 (same ``n_basis`` = their
    ``n_weights_per_dim``, ``alpha_y``, ``beta_y``, ``dt``; tests/learning/test_dmp.py):
    the same equations, basis placement and target forces, so the weights agree to
    rounding (~1e-11 relative). The rollouts differ by the integration:

    * their Euler integration (``int_dt`` sub-steps) converges to this RK4 rollout as
      O(int_dt): 3e-4 m at their default 1 ms, 3e-5 m at 0.1 ms on a 3 s, 0.5 m motion
      (the test checks 1e-4 m at 0.1 ms);
    * their RK4 step from t_k to t_{k+1} evaluates the forcing term at t_{k+1},
      t_{k+1} + h/2 and t_{k+2}, one step ahead, which shifts the trajectory by ~5 mm on
      that motion; with the forcing term shifted the same way this class reproduces their
      RK4 rollout to 1e-10 m, so the difference is only that time shift.
    """

    def fit(self, t: ArrayLike | float, y: ArrayLike) -> Self:
        """Learn the weights from one demonstration.

        Args:
            t: times (n,) (strictly increasing, s) or the sample step dt, s.
            y: (n, d) positions, n >= 3 (a (n,) array is one dimension).

        Returns:
            self, fitted.

        Raises:
            ValueError: bad shapes, NaN/inf, times not increasing, invalid hyperparameters.
        """
        self._check_hyperparameters()
        yy = np.array(y, dtype=float)
        if yy.ndim == 1:
            yy = yy[:, None]
        if yy.ndim != 2 or yy.shape[1] < 1:
            raise ValueError(f"y must have shape (n, d), got {np.shape(y)}")
        if yy.shape[0] < 3:
            raise ValueError(f"y needs at least 3 samples, got {yy.shape[0]}")
        if not np.all(np.isfinite(yy)):
            raise ValueError("y contains NaN or inf")
        tt = _as_time(t, yy.shape[0])
        tau = float(tt[-1])
        self._init_basis()
        yd = np.gradient(yy, tt, axis=0)
        yd[-1] = 0.0
        ydd = np.gradient(yd, tt, axis=0)
        ydd[-1] = 0.0
        a, b = float(self.alpha_y), self._beta
        start, goal = yy[0].copy(), yy[-1].copy()
        z = self._phase(tt, tau)
        forces = tau**2 * ydd - a * (b * (goal - yy) - tau * yd)
        if self.smooth_scaling:
            forces += a * b * (goal - start) * z[:, None]
        self._solve_weights(z, forces)
        self.start_, self.goal_ = start, goal
        self.duration_ = tau
        self.dt_ = tau / (len(tt) - 1)
        self.n_dims_ = yy.shape[1]
        return self

    def rollout(
        self,
        start: ArrayLike | None = None,
        goal: ArrayLike | None = None,
        duration: float | None = None,
        dt: float | None = None,
    ) -> NDArray[np.float64]:
        """Integrate the DMP from ``start`` to ``goal`` (thesis 6.3.3, Algorithm 6).

        Args:
            start, goal: (d,) positions; default the demonstrated ones.
            duration: τ, s (time scaling); default the demonstrated duration.
            dt: output step, s; default the demonstration's step. See
                :meth:`rollout_times` for the grid.

        Returns:
            (n, d) positions at :meth:`rollout_times`, starting at rest at ``start``.
        """
        self._check_fitted()
        times = self.rollout_times(duration, dt)
        d = self.n_dims_
        y0 = self.start_ if start is None else _as_vector(start, d, "start")
        g = self.goal_ if goal is None else _as_vector(goal, d, "goal")
        tau = float(times[-1])
        h = float(times[1] - times[0])
        a, b = float(self.alpha_y), self._beta
        # forcing at the RK4 stage times t_k and t_k + h/2
        t_all = np.linspace(0.0, tau, 2 * len(times) - 1)
        z = self._phase(t_all, tau)
        f = self._forcing(z)
        if self.smooth_scaling:
            f = f - a * b * (g - y0) * z[:, None]
        f /= tau**2
        # RK4 of s' = A s + [0, f/τ²], s = [y − g, ẏ], as s_{k+1} = P s_k + u_k
        m = h * np.array([[0.0, 1.0], [-a * b / tau**2, -a / tau]])
        eye = np.eye(2)
        m2 = m @ m
        m3 = m2 @ m
        p = eye + m + m2 / 2.0 + m3 / 6.0 + m2 @ m2 / 24.0
        g0 = (h / 6.0) * (eye + m + m2 / 2.0 + m3 / 4.0)[:, 1]
        g_half = (h / 6.0) * (4.0 * eye + 2.0 * m + m2 / 2.0)[:, 1]
        g1 = (h / 6.0) * eye[:, 1]
        f0, fh, f1 = f[0:-1:2], f[1::2], f[2::2]  # (n - 1, d) each
        u = f0[:, None, :] * g0[:, None] + fh[:, None, :] * g_half[:, None]
        u += f1[:, None, :] * g1[:, None]  # (n - 1, 2, d)
        # s_k = Σ_{j<=k} P^{k−j} w_j with w_0 = s_0, w_k = u_{k−1}: an IIR filter
        w = np.empty((len(times), 2, d))
        w[0, 0] = y0 - g
        w[0, 1] = 0.0
        w[1:] = u
        den = [1.0, -(p[0, 0] + p[1, 1]), p[0, 0] * p[1, 1] - p[0, 1] * p[1, 0]]
        pos = lfilter([1.0, -p[1, 1]], den, w[:, 0], axis=0)
        pos += lfilter([0.0, p[0, 1]], den, w[:, 1], axis=0)
        out = np.asarray(pos + g, dtype=float)
        out[0] = y0  # exactly, not (y0 − g) + g
        return out


def _as_vector(v: ArrayLike, d: int, what: str) -> NDArray[np.float64]:
    arr = np.asarray(v, dtype=float).reshape(-1)
    if arr.shape != (d,):
        raise ValueError(f"{what} must have {d} components, got shape {np.shape(v)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} contains NaN or inf")
    return arr


class OrientationDMP(_DMP):
    """Quaternion DMP after Ude et al. 2014 (thesis 6.3.2), quaternions (x, y, z, w).

    ``τ² ω̇ = α_y (β_y 2 log(g ∗ q̄) − τ ω) + f(z)``, ``q̇ = ½ ω ∗ q`` (module docstring):
    no Euler angles; the outputs are unit quaternions by construction, sign-continuous,
    and the first one has the sign of ``start``.

    Args: as :class:`PositionDMP` (the forcing term has 3 dimensions, the angular
    acceleration).

    Attributes:
        weights_: (n_basis, 3) forcing-term weights.
        start_, goal_: (4,) demonstrated start and goal orientation.
        duration_, dt_, centers_, widths_: as :class:`PositionDMP`.

    Compared with ``movement_primitives.dmp.CartesianDMP`` 0.9.1 (its quaternions are
    w, x, y, z; tests/learning/test_dmp.py): the same target forces, so the weights agree
    to rounding; the integration differs. ``movement_primitives`` takes explicit Euler
    steps of ``int_dt`` on the quaternion, this class RK4 at the output step on
    ``(2 log(g ∗ q̄), ω)``. Their result converges to this one as O(int_dt): 1.1e-3 rad at
    their default 1 ms, 1.1e-4 rad at 0.1 ms on a 3 s, 1.2 rad motion (the test checks
    3e-4 rad at 0.1 ms).

    Limitation (as in Ude et al. 2014 and ``movement_primitives``): ``2 log(g ∗ q̄)`` is the
    shortest rotation to the goal, so a demonstration whose orientation is ever more than
    π away from its goal has a jump in its target forces and is not reproduced well.
    """

    def fit(self, t: ArrayLike | float, q: ArrayLike) -> Self:
        """Learn the weights from one demonstrated orientation trajectory.

        Args:
            t: times (n,) (strictly increasing, s) or the sample step dt, s.
            q: (n, 4) unit quaternions (x, y, z, w), n >= 3; signs may flip between
                samples (made continuous first); norms within 0.1 of 1 are renormalised.

        Returns:
            self, fitted.

        Raises:
            ValueError: bad shapes, NaN/inf, non-unit quaternions, times not increasing.
        """
        self._check_hyperparameters()
        qq = _as_unit_quaternions(q, "q")
        if qq.ndim != 2:
            raise ValueError(f"q must have shape (n, 4), got {qq.shape}")
        if qq.shape[0] < 3:
            raise ValueError(f"q needs at least 3 samples, got {qq.shape[0]}")
        qq = sign_continuous(qq)
        tt = _as_time(t, qq.shape[0])
        tau = float(tt[-1])
        self._init_basis()
        omega = angular_velocities(qq, tt)
        omega[-1] = 0.0
        omega_d = np.gradient(omega, tt, axis=0)
        omega_d[-1] = 0.0
        a, b = float(self.alpha_y), self._beta
        start, goal = qq[0].copy(), qq[-1].copy()
        err = 2.0 * quaternion_log(quaternion_multiply(goal, _conjugate(qq)))
        z = self._phase(tt, tau)
        forces = tau**2 * omega_d - a * (b * err - tau * omega)
        if self.smooth_scaling:
            forces += a * b * err[0] * z[:, None]
        self._solve_weights(z, forces)
        self.start_, self.goal_ = start, goal
        self.duration_ = tau
        self.dt_ = tau / (len(tt) - 1)
        self.n_dims_ = 3
        return self

    def rollout(
        self,
        start: ArrayLike | None = None,
        goal: ArrayLike | None = None,
        duration: float | None = None,
        dt: float | None = None,
    ) -> NDArray[np.float64]:
        """Integrate the orientation DMP from ``start`` to ``goal`` (thesis 6.3.3).

        Args:
            start, goal: (4,) unit quaternions (x, y, z, w); default the demonstrated ones.
            duration: τ, s; default the demonstrated duration.
            dt: output step, s; default the demonstration's (:meth:`rollout_times`).

        Returns:
            (n, 4) unit quaternions (x, y, z, w), sign-continuous, the first on the sign
            of ``start``, starting at rest.
        """
        self._check_fitted()
        times = self.rollout_times(duration, dt)
        q0 = self.start_ if start is None else _as_unit_quaternions(start, "start").reshape(-1)
        g = self.goal_ if goal is None else _as_unit_quaternions(goal, "goal").reshape(-1)
        if q0.shape != (4,) or g.shape != (4,):
            raise ValueError("start and goal must be single quaternions (4,)")
        tau = float(times[-1])
        h = float(times[1] - times[0])
        a, b = float(self.alpha_y), self._beta
        t_all = np.linspace(0.0, tau, 2 * len(times) - 1)
        z = self._phase(t_all, tau)
        e0 = 2.0 * quaternion_log(quaternion_multiply(g, _conjugate(q0)))
        f = self._forcing(z)
        if self.smooth_scaling:
            f = f - a * b * e0 * z[:, None]
        f /= tau**2
        errors = _integrate_orientation(e0, f.tolist(), h, a * b / tau**2, a / tau, len(times))
        # q = r̄ ∗ g with r = exp(e / 2) = g ∗ q̄
        r = quaternion_exp(0.5 * errors)
        out = quaternion_multiply(_conjugate(r), g)
        out /= np.linalg.norm(out, axis=1, keepdims=True)
        if float(out[0] @ q0) < 0.0:
            out = -out
        return sign_continuous(out)


def _integrate_orientation(
    e0: NDArray[np.float64], f: list[list[float]], h: float, k: float, c: float, n: int
) -> NDArray[np.float64]:
    """RK4 of ``ė = −J_r⁻¹(e) ω``, ``ω̇ = k e − c ω + f`` from (e0, 0); returns e (n, 3).

    ``e = 2 log(g ∗ q̄)`` is the rotation vector from the current orientation to the goal;
    ``f[2 i]`` is the scaled forcing at step i, ``f[2 i + 1]`` at its midpoint. Plain floats:
    for 3-vectors they are several times faster than numpy calls. After each step e is
    wrapped back to the shorter rotation (|e| <= π) so the spring pulls the short way.
    """
    ex, ey, ez = (float(v) for v in e0)
    wx = wy = wz = 0.0
    out = np.empty((n, 3))
    out[0] = (ex, ey, ez)
    half = 0.5 * h
    sixth = h / 6.0

    def deriv(
        ex: float, ey: float, ez: float, wx: float, wy: float, wz: float, fv: list[float]
    ) -> tuple[float, float, float, float, float, float]:
        # J_r⁻¹(e) ω = ω + ½ e × ω + β(θ) e × (e × ω); ė = −J_r⁻¹(e) ω
        th2 = ex * ex + ey * ey + ez * ez
        if th2 < 1e-8:
            beta = 1.0 / 12.0 + th2 / 720.0
        else:
            th = math.sqrt(th2)
            beta = 1.0 / th2 - (1.0 + math.cos(th)) / (2.0 * th * math.sin(th))
        cx = ey * wz - ez * wy
        cy = ez * wx - ex * wz
        cz = ex * wy - ey * wx
        ccx = ey * cz - ez * cy
        ccy = ez * cx - ex * cz
        ccz = ex * cy - ey * cx
        return (
            -(wx + 0.5 * cx + beta * ccx),
            -(wy + 0.5 * cy + beta * ccy),
            -(wz + 0.5 * cz + beta * ccz),
            k * ex - c * wx + fv[0],
            k * ey - c * wy + fv[1],
            k * ez - c * wz + fv[2],
        )

    for i in range(n - 1):
        fa, fm, fb = f[2 * i], f[2 * i + 1], f[2 * i + 2]
        k1 = deriv(ex, ey, ez, wx, wy, wz, fa)
        k2 = deriv(
            ex + half * k1[0],
            ey + half * k1[1],
            ez + half * k1[2],
            wx + half * k1[3],
            wy + half * k1[4],
            wz + half * k1[5],
            fm,
        )
        k3 = deriv(
            ex + half * k2[0],
            ey + half * k2[1],
            ez + half * k2[2],
            wx + half * k2[3],
            wy + half * k2[4],
            wz + half * k2[5],
            fm,
        )
        k4 = deriv(
            ex + h * k3[0],
            ey + h * k3[1],
            ez + h * k3[2],
            wx + h * k3[3],
            wy + h * k3[4],
            wz + h * k3[5],
            fb,
        )
        ex += sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        ey += sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        ez += sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
        wx += sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
        wy += sixth * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])
        wz += sixth * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5])
        th = math.sqrt(ex * ex + ey * ey + ez * ez)
        if th > math.pi:  # the same rotation the short way round
            s = 1.0 - 2.0 * math.pi / th
            ex, ey, ez = ex * s, ey * s, ez * s
        out[i + 1] = (ex, ey, ez)
    return out
