"""Position and quaternion DMPs (learning/dmp.py, thesis 6.3.2; Ude et al. 2014)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.exceptions import NotFittedError

from fof_framework.geometry import quaternion_multiply as quaternion_multiply_one
from fof_framework.learning.dmp import (
    OrientationDMP,
    PositionDMP,
    angular_velocities,
    quaternion_exp,
    quaternion_log,
    quaternion_multiply,
    sign_continuous,
)

DT = 0.02
DURATION = 3.0


def _times(duration: float = DURATION, dt: float = DT) -> np.ndarray:
    return np.linspace(0.0, duration, round(duration / dt) + 1)


def _minimum_jerk(s: np.ndarray) -> np.ndarray:
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def _positions(t: np.ndarray) -> np.ndarray:
    """A pick-like approach that starts and ends at rest."""
    s = t / t[-1]
    mj = _minimum_jerk(s)
    return np.column_stack([0.4 * mj, -0.2 * mj, 0.3 + 0.15 * np.sin(np.pi * s) ** 2 - 0.25 * mj])


def _orientations(t: np.ndarray) -> np.ndarray:
    """Tool down, turned 1.2 rad about z and tilted up to 0.3 rad about x on the way."""
    s = t / t[-1]
    rv = 1.2 * _minimum_jerk(s)[:, None] * np.array([0.0, 0.0, 1.0])
    rv += 0.3 * (np.sin(np.pi * s) ** 2)[:, None] * np.array([1.0, 0.0, 0.0])
    return quaternion_multiply(quaternion_exp(rv / 2), np.array([1.0, 0.0, 0.0, 0.0]))


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation angle between unit quaternions (rows), rad."""
    return 2.0 * np.arccos(np.clip(np.abs(np.sum(a * b, axis=-1)), 0.0, 1.0))


def _rmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)))


# -- quaternion maps -------------------------------------------------------------------------

unit_quaternions = (
    st.lists(st.floats(-1, 1), min_size=4, max_size=4)
    .filter(lambda v: np.linalg.norm(v) > 0.1)
    .map(lambda v: np.asarray(v) / np.linalg.norm(v))
)
small_vectors = (
    st.lists(st.floats(-0.9, 0.9), min_size=3, max_size=3)
    .map(np.asarray)
    .filter(lambda v: np.linalg.norm(v) < 0.99 * math.pi / 2)
)


@settings(max_examples=200, deadline=None)
@given(q=unit_quaternions)
def test_exp_of_log_is_the_quaternion_up_to_sign(q: np.ndarray) -> None:
    back = quaternion_exp(quaternion_log(q))
    np.testing.assert_allclose(back, q if q[3] >= 0 else -q, atol=1e-12)
    assert np.linalg.norm(quaternion_log(q)) <= math.pi / 2 + 1e-12


@settings(max_examples=200, deadline=None)
@given(r=small_vectors)
def test_log_of_exp_is_the_vector(r: np.ndarray) -> None:
    q = quaternion_exp(r)
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(quaternion_log(q), r, atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(a=unit_quaternions, b=unit_quaternions)
def test_multiply_is_the_hamilton_product_of_geometry(a: np.ndarray, b: np.ndarray) -> None:
    np.testing.assert_allclose(quaternion_multiply(a, b), quaternion_multiply_one(a, b), atol=1e-14)


def test_log_and_exp_near_identity_and_vectorised() -> None:
    np.testing.assert_array_equal(quaternion_log([0.0, 0.0, 0.0, 1.0]), [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(quaternion_exp([0.0, 0.0, 0.0]), [0.0, 0.0, 0.0, 1.0])
    tiny = quaternion_exp([1e-14, 0.0, 0.0])
    np.testing.assert_allclose(quaternion_log(tiny), [1e-14, 0.0, 0.0], rtol=1e-12)
    batch = np.zeros((2, 3, 3))
    batch[1, 2] = [0.1, 0.2, 0.3]
    q = quaternion_exp(batch)
    assert q.shape == (2, 3, 4)
    np.testing.assert_allclose(quaternion_log(q), batch, atol=1e-15)
    # 2 log is the rotation vector: 90° about z
    half = math.pi / 4
    assert 2 * quaternion_log([0.0, 0.0, math.sin(half), math.cos(half)])[2] == pytest.approx(
        math.pi / 2
    )


def test_angular_velocities_of_a_constant_rotation() -> None:
    t = _times(2.0)
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    q = quaternion_exp(0.5 * (0.7 * t)[:, None] * axis)  # 0.7 rad/s about the axis
    np.testing.assert_allclose(
        angular_velocities(q, t), np.tile(0.7 * axis, (len(t), 1)), atol=1e-9
    )


def test_sign_continuous_flips_only_where_needed() -> None:
    q = _orientations(_times())
    flipped = q.copy()
    flipped[10:20] *= -1.0
    flipped[40:] *= -1.0
    np.testing.assert_allclose(sign_continuous(flipped), q)


# -- PositionDMP -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def demo() -> tuple[np.ndarray, np.ndarray]:
    t = _times()
    return t, _positions(t)


def test_position_dmp_reproduces_the_demonstration(demo: tuple[np.ndarray, np.ndarray]) -> None:
    t, y = demo
    dmp = PositionDMP().fit(t, y)
    out = dmp.rollout()
    assert out.shape == y.shape
    np.testing.assert_allclose(dmp.rollout_times(), t)
    assert _rmse(out, y) < 2e-4  # m
    np.testing.assert_array_equal(out[0], y[0])
    assert np.abs(out[-1] - y[-1]).max() < 2e-4
    assert dmp.weights_.shape == (30, 3)


def test_position_dmp_reaches_a_new_goal_from_a_new_start(
    demo: tuple[np.ndarray, np.ndarray],
) -> None:
    t, y = demo
    dmp = PositionDMP().fit(t, y)
    start = y[0] + np.array([0.02, -0.03, 0.01])
    goal = y[-1] + np.array([0.1, 0.1, -0.05])
    out = dmp.rollout(start=start, goal=goal)
    np.testing.assert_array_equal(out[0], start)
    assert np.abs(out[-1] - goal).max() < 1e-3
    # the shape is kept: the deviation from the demonstration stays a smooth blend
    assert np.abs(out - y).max() < 0.2
    assert np.all(np.isfinite(out))


def test_position_dmp_scales_in_time(demo: tuple[np.ndarray, np.ndarray]) -> None:
    t, y = demo
    dmp = PositionDMP().fit(t, y)
    slow = dmp.rollout(duration=2 * DURATION)
    assert len(slow) == 2 * len(t) - 1
    assert _rmse(slow[::2], y) < 2e-4
    coarse = dmp.rollout(dt=0.1)
    np.testing.assert_allclose(dmp.rollout_times(dt=0.1), np.linspace(0, DURATION, 31))
    assert _rmse(coarse, y[::5]) < 1e-3


def test_position_dmp_fit_with_a_step_equals_fit_with_times(
    demo: tuple[np.ndarray, np.ndarray],
) -> None:
    t, y = demo
    a = PositionDMP().fit(t + 5.0, y)  # time origin is irrelevant
    b = PositionDMP().fit(DT, y)
    np.testing.assert_allclose(a.weights_, b.weights_, rtol=1e-9, atol=1e-9)
    assert a.duration_ == pytest.approx(DURATION)
    one_d = PositionDMP().fit(t, y[:, 2])
    np.testing.assert_allclose(one_d.rollout()[:, 0], b.rollout()[:, 2], atol=1e-12)


def test_position_dmp_options(demo: tuple[np.ndarray, np.ndarray]) -> None:
    t, y = demo
    smooth = PositionDMP(smooth_scaling=True).fit(t, y)
    assert _rmse(smooth.rollout(), y) < 2e-4
    ridge = PositionDMP(regularization=1e-6).fit(t, y)
    assert _rmse(ridge.rollout(), y) < 5e-4
    few = PositionDMP(n_basis=5, alpha_y=20.0, beta_y=5.0).fit(t, y)
    assert _rmse(few.rollout(), y) < 5e-3


def _reference_rk4(dmp: PositionDMP, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Textbook RK4 of τ² ÿ = α(β(g − y) − τ ẏ) + f(z(t)), one step at a time."""
    times = dmp.rollout_times()
    tau, h = times[-1], times[1] - times[0]
    a, b = dmp.alpha_y, dmp.alpha_y / 4.0

    def acc(y: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        z = np.exp(-dmp.alpha_z * t / tau)
        f = dmp._features(np.array([z]))[0] @ dmp.weights_
        return (a * (b * (goal - y) - tau * v) + f) / tau**2

    y, v = start.astype(float), np.zeros_like(start, dtype=float)
    out = [y.copy()]
    for t in times[:-1]:
        k1y, k1v = v, acc(y, v, t)
        k2y, k2v = v + h / 2 * k1v, acc(y + h / 2 * k1y, v + h / 2 * k1v, t + h / 2)
        k3y, k3v = v + h / 2 * k2v, acc(y + h / 2 * k2y, v + h / 2 * k2v, t + h / 2)
        k4y, k4v = v + h * k3v, acc(y + h * k3y, v + h * k3v, t + h)
        y = y + h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y)
        v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        out.append(y.copy())
    return np.array(out)


def test_position_rollout_is_rk4(demo: tuple[np.ndarray, np.ndarray]) -> None:
    t, y = demo
    dmp = PositionDMP(n_basis=12).fit(t, y)
    goal = y[-1] + 0.05
    np.testing.assert_allclose(dmp.rollout(goal=goal), _reference_rk4(dmp, y[0], goal), atol=1e-12)


def test_position_dmp_rejects_bad_input(demo: tuple[np.ndarray, np.ndarray]) -> None:
    t, y = demo
    with pytest.raises(NotFittedError):
        PositionDMP().rollout()
    with pytest.raises(ValueError, match="shape"):
        PositionDMP().fit(t[:-1], y)
    with pytest.raises(ValueError, match="increasing"):
        PositionDMP().fit(t[::-1], y)
    with pytest.raises(ValueError, match="dt"):
        PositionDMP().fit(0.0, y)
    with pytest.raises(ValueError, match="NaN"):
        PositionDMP().fit(t, np.full_like(y, np.nan))
    with pytest.raises(ValueError, match="at least 3"):
        PositionDMP().fit(DT, y[:2])
    with pytest.raises(ValueError, match="n_basis"):
        PositionDMP(n_basis=1).fit(t, y)
    with pytest.raises(ValueError, match="overlap"):
        PositionDMP(overlap=1.0).fit(t, y)
    dmp = PositionDMP().fit(t, y)
    with pytest.raises(ValueError, match="goal must have 3"):
        dmp.rollout(goal=[0.0, 1.0])
    with pytest.raises(ValueError, match="duration"):
        dmp.rollout(duration=-1.0)


# -- OrientationDMP ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def qdemo() -> tuple[np.ndarray, np.ndarray]:
    t = _times()
    return t, _orientations(t)


def test_orientation_dmp_reproduces_the_demonstration(
    qdemo: tuple[np.ndarray, np.ndarray],
) -> None:
    t, q = qdemo
    out = OrientationDMP().fit(t, q).rollout()
    assert out.shape == q.shape
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-12)
    assert np.all(np.sum(out[1:] * out[:-1], axis=1) > 0.0)  # sign-continuous
    assert _angle(out, q).max() < 2e-3  # rad
    np.testing.assert_allclose(out[0], q[0], atol=1e-12)


def test_orientation_dmp_adapts_start_and_goal(qdemo: tuple[np.ndarray, np.ndarray]) -> None:
    t, q = qdemo
    dmp = OrientationDMP().fit(t, q)
    turn = quaternion_exp(np.array([0.0, 0.2, 0.25]))  # ~0.64 rad
    start = quaternion_multiply(quaternion_exp(np.array([0.1, 0.0, 0.0])), q[0])
    goal = quaternion_multiply(turn, q[-1])
    out = dmp.rollout(start=start, goal=goal)
    np.testing.assert_allclose(out[0], start, atol=1e-12)
    assert _angle(out[-1], goal) < 2e-3
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-12)
    # a start given with the other sign: the output follows that sign
    flipped = dmp.rollout(start=-start, goal=goal)
    np.testing.assert_allclose(flipped, -out, atol=1e-12)


def test_orientation_dmp_ignores_sign_flips_in_the_demonstration(
    qdemo: tuple[np.ndarray, np.ndarray],
) -> None:
    t, q = qdemo
    flipped = q.copy()
    flipped[30:90] *= -1.0
    a = OrientationDMP().fit(t, q)
    b = OrientationDMP().fit(t, flipped)
    np.testing.assert_allclose(a.weights_, b.weights_, atol=1e-9)


def test_orientation_dmp_scales_in_time(qdemo: tuple[np.ndarray, np.ndarray]) -> None:
    t, q = qdemo
    out = OrientationDMP().fit(t, q).rollout(duration=2 * DURATION)
    assert len(out) == 2 * len(t) - 1
    assert _angle(out[::2], q).max() < 2e-3


def test_orientation_dmp_rejects_bad_input(qdemo: tuple[np.ndarray, np.ndarray]) -> None:
    t, q = qdemo
    with pytest.raises(ValueError, match="unit quaternion"):
        OrientationDMP().fit(t, 2.0 * q)
    with pytest.raises(ValueError, match="4 components"):
        OrientationDMP().fit(t, q[:, :3])
    with pytest.raises(NotFittedError):
        OrientationDMP().rollout()
    dmp = OrientationDMP().fit(t, q)
    with pytest.raises(ValueError, match="unit quaternion"):
        dmp.rollout(goal=[0.0, 0.0, 0.0, 0.5])


# -- movement_primitives comparison ------------------------------------------------------


def _movement_primitives() -> Any:
    pytest.importorskip("pytransform3d")
    return pytest.importorskip("movement_primitives.dmp")


def test_position_dmp_matches_movement_primitives(demo: tuple[np.ndarray, np.ndarray]) -> None:
    """Same weights; same trajectory as their Euler integration as its step shrinks.

    movement_primitives (0.9.1) evaluates the forcing term of its RK4 step from t_k to
    t_{k+1} at t_{k+1}, t_{k+1} + h/2 and t_{k+2} (one step ahead), which shifts its RK4
    rollout by up to ~5 mm here; its Euler integration (int_dt sub-steps) evaluates the
    forcing at the right time and converges to our RK4 rollout as O(int_dt). Emulating
    their one-step-ahead forcing reproduces their RK4 rollout to rounding.
    """
    mp = _movement_primitives()
    t, y = demo
    ours = PositionDMP(n_basis=10).fit(t, y)
    theirs = mp.DMP(n_dims=3, execution_time=DURATION, dt=DT, n_weights_per_dim=10, int_dt=1e-4)
    theirs.imitate(t, y)
    np.testing.assert_allclose(ours.weights_, theirs.forcing_term.weights_.T, rtol=1e-8, atol=1e-8)
    start, goal = y[0] + 0.01, y[-1] + np.array([0.05, -0.05, 0.02])
    theirs.configure(start_y=start, goal_y=goal)
    _, euler = theirs.open_loop(step_function="euler-cython")
    n = len(t)
    assert np.abs(ours.rollout(start=start, goal=goal) - euler[:n]).max() < 1e-4  # m

    class OneStepAhead(PositionDMP):
        def _forcing(self, z: np.ndarray) -> np.ndarray:
            return super()._forcing(z * np.exp(-self.alpha_z * DT / DURATION))

    shifted = OneStepAhead(n_basis=10).fit(t, y).rollout(start=start, goal=goal)
    _, rk4 = theirs.open_loop(step_function="rk4-cython")
    np.testing.assert_allclose(shifted, rk4[:n], atol=1e-10)


def test_orientation_dmp_matches_movement_primitives(
    qdemo: tuple[np.ndarray, np.ndarray],
) -> None:
    """Same weights; trajectory within 3e-4 rad of theirs at int_dt = 0.1 ms.

    Their Euler integration on the quaternion converges to our RK4 rollout as O(int_dt):
    ~1.3e-3 rad at their default 1 ms, ~1.3e-4 rad at 0.1 ms on this 3 s, 1.2 rad motion.
    Their quaternions are (w, x, y, z).
    """
    mp = _movement_primitives()
    t, q = qdemo
    p = _positions(t)
    ours = OrientationDMP(n_basis=10).fit(t, q)
    theirs = mp.CartesianDMP(execution_time=DURATION, dt=DT, n_weights_per_dim=10, int_dt=1e-4)
    theirs.imitate(t, np.hstack([p, q[:, [3, 0, 1, 2]]]))
    np.testing.assert_allclose(
        ours.weights_, theirs.forcing_term_rot.weights_.T, rtol=1e-8, atol=1e-8
    )
    goal = quaternion_multiply(quaternion_exp(np.array([0.0, 0.2, 0.25])), q[-1])
    theirs.configure(
        start_y=np.hstack([p[0], q[0, [3, 0, 1, 2]]]), goal_y=np.hstack([p[-1], goal[[3, 0, 1, 2]]])
    )
    _, out = theirs.open_loop()
    theirs_q = out[: len(t), [4, 5, 6, 3]]
    assert _angle(ours.rollout(goal=goal), theirs_q).max() < 3e-4
