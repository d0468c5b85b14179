"""Mahalanobis monitoring and anomaly events (learning/solutions/monitor.py, 7.2.4-7.2.5)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fof_framework.demo.model import FORCE, GRASP, POSITION, QUATERNION
from fof_framework.learning.solutions import monitor as monitor_module
from fof_framework.learning.solutions.action import ProbabilisticAction
from fof_framework.learning.solutions.monitor import (
    DEFAULT_CONSECUTIVE,
    DEFAULT_THRESHOLD,
    MODALITIES,
    AnomalyEvent,
    MahalanobisFactors,
    Monitor,
    mahalanobis,
)

from .test_clustering import carton_demo

FZ = FORCE.stop - 1


@pytest.fixture(params=["numba", "numpy"])
def backend(request: pytest.FixtureRequest) -> Iterator[str]:
    """Monitors created in a test with this fixture use each kernel in turn."""
    if request.param == "numba":
        if monitor_module.backend() != "numba":
            pytest.skip("numba is not importable")
        yield "numba"
    else:
        with monitor_module._numpy_fallback():
            assert monitor_module.backend() == "numpy"
            yield "numpy"


@pytest.fixture(scope="module")
def action() -> ProbabilisticAction:
    rng = np.random.default_rng(21)
    return ProbabilisticAction().fit([carton_demo("full", rng) for _ in range(4)])


@pytest.fixture(scope="module")
def nominal_run() -> np.ndarray:
    """A new execution of the same solution: other offsets, other sensor noise."""
    return carton_demo("full", np.random.default_rng(99))


def _random_model(seed: int, n: int = 6, d: int = 15) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, d, d))
    cov = a @ a.transpose(0, 2, 1) / d + 0.05 * np.eye(d)
    mean = rng.normal(size=(n, d))
    mean[:, QUATERNION] /= np.linalg.norm(mean[:, QUATERNION], axis=1, keepdims=True)
    return mean, cov


def test_the_thesis_defaults() -> None:
    assert DEFAULT_THRESHOLD == 6.0  # ε of 7.2.5
    assert DEFAULT_CONSECUTIVE == 30  # e of 7.3.4, 0.6 s at 50 Hz
    assert list(MODALITIES) == ["p", "o", "f", "tau", "g", "h"]


def test_distances_are_eq_7_2_and_its_blocks(backend: str) -> None:
    mean, cov = _random_model(4)
    factors = MahalanobisFactors(mean, cov, quaternion=None)
    monitor = Monitor(factors, threshold=1e6)
    rng = np.random.default_rng(5)
    for t in range(len(mean)):
        x = mean[t] + rng.normal(size=15)
        assert monitor.step(x, t) is None
        got = monitor.last_distances
        assert got[0] == pytest.approx(mahalanobis(x, mean[t], cov[t]), rel=1e-10)
        for g, name in enumerate(factors.names, start=1):
            idx = factors.columns[name]
            want = mahalanobis(x[idx], mean[t, idx], cov[t][np.ix_(idx, idx)])
            assert got[g] == pytest.approx(want, rel=1e-10), name
        offline = factors.distances(x, [t])
        assert offline.total[0] == pytest.approx(got[0], rel=1e-12)
        assert offline["f"][0] == pytest.approx(got[1 + factors.names.index("f")], rel=1e-12)


def test_the_vectorised_distances_equal_the_steps(
    backend: str, action: ProbabilisticAction, nominal_run: np.ndarray
) -> None:
    monitor = Monitor(action, threshold=1e6)
    offline = monitor.distances(nominal_run)
    for t in range(0, len(nominal_run), 7):
        monitor.step(nominal_run[t], t)
        np.testing.assert_allclose(monitor.last_distances[0], offline.total[t], rtol=1e-10)
        for g, name in enumerate(monitor.factors.names, start=1):
            np.testing.assert_allclose(monitor.last_distances[g], offline[name][t], rtol=1e-10)
    assert offline["M"] is offline.total
    np.testing.assert_array_equal(offline.indices, np.arange(len(nominal_run)))


def test_nominal_noise_raises_no_anomaly(
    backend: str, action: ProbabilisticAction, nominal_run: np.ndarray
) -> None:
    monitor = Monitor(action)
    assert monitor.scan(nominal_run) is None
    assert monitor.distances(nominal_run).total.max() < DEFAULT_THRESHOLD


@pytest.mark.parametrize("onset", [40, 100, 250])
def test_an_injected_force_raises_an_event_after_exactly_e_steps(
    backend: str, action: ProbabilisticAction, nominal_run: np.ndarray, onset: int
) -> None:
    run = nominal_run.copy()
    run[onset:, FZ] -= 6.0  # an unexpected 6 N push from this step on
    monitor = Monitor(action, solution="full")
    events = []
    for t, x in enumerate(run):
        event = monitor.step(x, t)
        if event is not None:
            events.append(event)
            break
    assert len(events) == 1
    event = events[0]
    e = DEFAULT_CONSECUTIVE
    assert event.index == onset + e - 1
    assert event.onset_index == onset
    assert event.time == pytest.approx((onset + e - 1) / 50.0)
    np.testing.assert_array_equal(event.state, run[onset + e - 1])
    np.testing.assert_array_equal(event.commanded, action.mean_[onset + e - 1])
    assert not event.state.flags.writeable
    assert event.triggered_by == ("M",)
    assert "f" in event.exceeded and "p" not in event.exceeded
    assert event.dominant == "f"
    assert event.distance > DEFAULT_THRESHOLD
    assert event.modality_distances["f"] > DEFAULT_THRESHOLD
    assert event.solution == "full"
    assert isinstance(event, AnomalyEvent)


def test_a_run_shorter_than_e_is_ignored_and_gaps_restart(
    backend: str, action: ProbabilisticAction, nominal_run: np.ndarray
) -> None:
    e = 5
    run = nominal_run.copy()
    run[50:54, FZ] -= 8.0  # 4 steps: one too few
    run[60:70, FZ] -= 8.0
    monitor = Monitor(action, consecutive=e)
    fired = [t for t in range(80) if monitor.step(run[t], t) is not None]
    assert fired == [64, 69]  # the count restarts after an event: again e steps later
    # steps are consecutive only when their indices are
    monitor.reset()
    for t in range(60, 63):
        assert monitor.step(run[t], t) is None
    assert monitor.count == 3
    assert monitor.step(run[65], 65) is None  # a gap: counts as the first step of a run
    assert monitor.count == 1


def test_per_modality_thresholds(
    backend: str, action: ProbabilisticAction, nominal_run: np.ndarray
) -> None:
    pushed = nominal_run.copy()
    pushed[100:, FZ] -= 6.0
    moved = nominal_run.copy()
    moved[100:, POSITION.start] += 0.05  # 5 cm off in x
    forces_only = Monitor(action, threshold=None, modality_thresholds={"f": 6.0}, consecutive=10)
    assert forces_only.scan(moved) is None
    event = forces_only.scan(pushed)
    assert event is not None and event.index == 109 and event.triggered_by == ("f",)
    both = Monitor(action, modality_thresholds={"p": 1e9}, consecutive=10)
    event = both.scan(moved)
    assert event is not None and event.triggered_by == ("M",)
    assert "p" not in event.exceeded  # judged against its own (huge) threshold


def test_a_missing_object_shows_in_the_grasp_status(
    backend: str, action: ProbabilisticAction, nominal_run: np.ndarray
) -> None:
    run = nominal_run.copy()
    held = run[:, GRASP] > 0.5
    run[held, GRASP] = -1.0  # the gripper closed on nothing
    run[held, FORCE] = 0.0
    event = Monitor(action).scan(run)
    assert event is not None
    # soon after the grasp: the GMR smooths the status step, so its variance is large there
    assert 0 <= event.onset_index - int(np.argmax(held)) <= 10
    assert "h" in event.exceeded and event.dominant == "h"


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), t=st.integers(0, 5))
def test_the_distance_of_the_mean_is_zero(seed: int, t: int) -> None:
    mean, cov = _random_model(seed)
    monitor = Monitor(MahalanobisFactors(mean, cov), threshold=1.0, consecutive=1)
    assert monitor.step(mean[t], t) is None
    np.testing.assert_array_equal(monitor.last_distances, 0.0)
    assert monitor.factors.squared_to_all(mean[t])[t] == 0.0


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    t=st.integers(0, 5),
    scale=st.floats(-20.0, 20.0, allow_nan=False),
)
def test_the_distance_scales_with_the_deviation(seed: int, t: int, scale: float) -> None:
    mean, cov = _random_model(seed)
    factors = MahalanobisFactors(mean, cov, quaternion=None)
    delta = np.random.default_rng(seed).normal(size=15)
    one = factors.distances(mean[t] + delta, [t])
    many = factors.distances(mean[t] + scale * delta, [t])
    np.testing.assert_allclose(many.total, abs(scale) * one.total, rtol=1e-9, atol=1e-12)
    for name in factors.names:
        np.testing.assert_allclose(many[name], abs(scale) * one[name], rtol=1e-9, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), t=st.integers(0, 5))
def test_the_quaternion_sign_does_not_matter(seed: int, t: int) -> None:
    mean, cov = _random_model(seed)
    factors = MahalanobisFactors(mean, cov)
    x = mean[t] + 0.1 * np.random.default_rng(seed).normal(size=15)
    flipped = x.copy()
    flipped[QUATERNION] *= -1.0
    a, b = factors.distances(x, [t]), factors.distances(flipped, [t])
    assert a.total[0] == pytest.approx(b.total[0], rel=1e-12)
    monitor = Monitor(factors, threshold=1e9)
    monitor.step(flipped, t)
    assert monitor.last_distances[0] == pytest.approx(a.total[0], rel=1e-10)


def test_squared_to_all_is_eq_7_5_per_step() -> None:
    mean, cov = _random_model(7)
    factors = MahalanobisFactors(mean, cov, quaternion=None)
    x = np.random.default_rng(8).normal(size=15)
    want = [mahalanobis(x, mean[t], cov[t]) ** 2 for t in range(len(mean))]
    np.testing.assert_allclose(factors.squared_to_all(x), want, rtol=1e-10)


# ---------------------------------------------------------------------------------------
# bad input


def test_bad_states_and_indices(action: ProbabilisticAction) -> None:
    monitor = Monitor(action)
    with pytest.raises(ValueError, match=r"state must have shape \(15,\), got \(14,\)"):
        monitor.step(np.zeros(14), 0)
    with pytest.raises(ValueError, match="index 300 is outside the trajectory"):
        monitor.step(action.mean_[0], 300)
    with pytest.raises(ValueError, match="index -1 is outside the trajectory"):
        monitor.step(action.mean_[0], -1)
    nan = action.mean_[3].copy()
    nan[9] = np.nan
    with pytest.raises(ValueError, match="state contains NaN or inf"):
        monitor.step(nan, 3)
    with pytest.raises(ValueError, match="states contain NaN or inf"):
        monitor.distances(nan[None])
    with pytest.raises(ValueError, match="give indices"):
        monitor.distances(np.zeros((301, 15)))


def test_bad_parameters(action: ProbabilisticAction) -> None:
    with pytest.raises(ValueError, match=r"consecutive \(e\) must be an integer >= 1"):
        Monitor(action, consecutive=0)
    with pytest.raises(ValueError, match="threshold must be a finite number > 0"):
        Monitor(action, threshold=-1.0)
    with pytest.raises(ValueError, match="unknown modality 'force'"):
        Monitor(action, modality_thresholds={"force": 3.0})
    with pytest.raises(ValueError, match="nothing to monitor"):
        Monitor(action, threshold=None)
    with pytest.raises(ValueError, match="'M' names D_M"):
        MahalanobisFactors.from_action(action, modalities={"M": slice(0, 3)})
    with pytest.raises(ValueError, match=r"columns .* are not within"):
        MahalanobisFactors.from_action(action, modalities={"x": [14, 15]})


def test_a_covariance_that_is_not_positive_definite_is_named() -> None:
    mean, cov = _random_model(2)
    cov[3] = np.diag(np.r_[np.ones(14), -1.0])
    with pytest.raises(ValueError, match="covariance Z at step 3 is not positive definite"):
        MahalanobisFactors(mean, cov)
