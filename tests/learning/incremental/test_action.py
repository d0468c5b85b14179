"""One action from one demonstration and the robot's repetition (thesis 7.3.3-7.3.4).

The synthetic trials defined here are shared by the other test files of this package: a
box picked at ``PICK``, lifted and placed at a goal (the sorting task of thesis 7.3.6).
The box's ``weight`` pulls on the wrist (f_z) once it is grasped, its ``size`` is the
gripper finger distance while it is held; ``warp`` bends the time axis so that a human
demonstration and a robot repetition differ in timing.
"""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.model import FORCE, GRASP, GRIPPER, POSITION, QUATERNION
from fof_framework.learning.incremental.action import IncrementalAction, modality_columns
from fof_framework.learning.solutions.monitor import MODALITIES

FZ = FORCE.stop - 1
START = np.array([0.3, 0.0, 0.3])
PICK = np.array([0.45, 0.0, 0.05])
GOAL_A = np.array([0.5, 0.3, 0.15])
GOAL_B = np.array([0.5, -0.3, 0.15])
N = 250
"""Samples of a trial (5 s at 50 Hz)."""
GRASP_AT = (0.40, 0.46)
"""Fractions of a trial between which the gripper closes."""


def _smooth(s: np.ndarray, a: float, b: float) -> np.ndarray:
    u = np.clip((s - a) / (b - a), 0.0, 1.0)
    return 10 * u**3 - 15 * u**4 + 6 * u**5


def box_trial(
    rng: np.random.Generator | None,
    *,
    weight: float = 10.0,
    size: float = 0.6,
    goal: np.ndarray = GOAL_A,
    n: int = N,
    warp: float = 0.0,
    offset: float = 1e-3,
) -> np.ndarray:
    """One 15-column trial (thesis Eq. 3.3); ``rng=None``: noise-free.

    ``offset`` is the standard deviation of a constant position offset of the whole
    trial (where the person put the box); the sensors add white position noise, low-passed
    force noise and gripper noise.
    """
    s = np.linspace(0.0, 1.0, n)
    s = s + warp * s * (1.0 - s)
    x = np.zeros((n, 15))
    x[:, POSITION] = (
        START
        + _smooth(s, 0.0, 0.35)[:, None] * (PICK - START)
        + _smooth(s, 0.55, 1.0)[:, None] * (goal - PICK)
    )
    x[:, QUATERNION] = [1.0, 0.0, 0.0, 0.0]
    closing = _smooth(s, *GRASP_AT)
    x[:, GRIPPER] = 1.0 - (1.0 - size) * closing
    x[:, GRASP] = np.where(s < GRASP_AT[0], -1.0, np.where(s < GRASP_AT[1], 0.0, 1.0))
    x[:, FZ] = -weight * _smooth(s, 0.47, 0.55)
    if rng is not None:
        x[:, POSITION] += rng.normal(0.0, offset, 3) + rng.normal(0.0, 3e-4, (n, 3))
        kernel = np.ones(9) / 9.0
        for c in range(FORCE.start, FORCE.stop):
            x[:, c] += np.convolve(rng.normal(0.0, 0.3, n + 8), kernel, mode="valid")
        x[:, GRIPPER] += rng.normal(0.0, 2e-3, n)
    return x


def trials(seed: int, **kw: object) -> tuple[np.ndarray, np.ndarray]:
    """A human demonstration and a robot repetition (other timing, other noise)."""
    rng = np.random.default_rng(seed)
    demo = box_trial(rng, **kw)  # type: ignore[arg-type]
    rep = box_trial(rng, warp=0.08, n=N + 7, **kw)  # type: ignore[arg-type]
    return demo, rep


@pytest.fixture(scope="module")
def fitted() -> IncrementalAction:
    return IncrementalAction().fit(*trials(1))


def execution(seed: int, **kw: object) -> np.ndarray:
    """A robot execution: it tracks the learned path (no placement offset), the sensors
    measure the box it meets."""
    return box_trial(np.random.default_rng(seed), offset=0.0, **kw)  # type: ignore[arg-type]


def _eq_7_9(action: IncrementalAction) -> list[dict[str, float]]:
    """Eq. 7.9 computed directly from Y_s, Z_s and the aligned trials."""
    y, z = action.mean_, action.covariance_
    out = []
    for trial in action.aligned_:
        row = {}
        for m in MODALITIES:
            cols = modality_columns(m)
            diff = trial[:, cols] - y[:, cols]
            zm = z[:, cols[:, None], cols[None, :]]
            d2 = np.einsum("ni,ni->n", diff, np.linalg.solve(zm, diff[..., None])[..., 0])
            row[m] = float(np.sqrt(d2).max())
        out.append(row)
    return out


def test_thresholds_follow_eqs_7_9_and_7_10(fitted: IncrementalAction) -> None:
    maxima = _eq_7_9(fitted)
    assert len(maxima) == 2  # d ∈ {U, R}
    for m in MODALITIES:
        for d in range(2):
            assert fitted.max_distances_[d][m] == pytest.approx(maxima[d][m], rel=1e-9, abs=1e-9)
        expected = max(fitted.min_threshold, max(row[m] for row in maxima))  # Eq. 7.10
        assert fitted.thresholds_[m] == pytest.approx(expected, rel=1e-9)
    # the constant orientation has D̃ ≈ 0: the floor applies; force and gripper vary
    assert maxima[0]["o"] < 1e-6
    assert fitted.thresholds_["o"] == fitted.min_threshold
    assert fitted.thresholds_["f"] > fitted.min_threshold
    assert fitted.thresholds_["g"] > fitted.min_threshold


def test_min_threshold_is_a_floor_only() -> None:
    demo, rep = trials(1)
    low = IncrementalAction(min_threshold=1e-3).fit(demo, rep)
    high = IncrementalAction(min_threshold=50.0).fit(demo, rep)
    assert low.thresholds_["o"] == pytest.approx(1e-3)
    assert low.thresholds_["f"] == pytest.approx(max(d["f"] for d in _eq_7_9(low)))
    assert all(v == 50.0 for v in high.thresholds_.values())


def test_repetition_is_aligned_to_the_demonstration(fitted: IncrementalAction) -> None:
    demo, rep = trials(1)
    assert len(rep) != len(demo)
    assert len(fitted) == len(demo)
    assert [a.shape for a in fitted.aligned_] == [demo.shape, demo.shape]
    np.testing.assert_allclose(fitted.aligned_[0], demo)
    # DTW removes a timing difference: the aligned repetition's gripper closes with the
    # demonstration's, a merely resampled one does not
    slow = box_trial(np.random.default_rng(2), warp=-0.4, n=N + 40)
    aligned = IncrementalAction().fit(demo, slow).aligned_[1]
    naive = np.interp(np.linspace(0, len(slow) - 1, N), np.arange(len(slow)), slow[:, GRIPPER])
    err_dtw = np.abs(aligned[:, GRIPPER] - demo[:, GRIPPER]).mean()
    err_naive = np.abs(naive - demo[:, GRIPPER]).mean()
    assert err_dtw < 0.5 * err_naive


def test_nominal_executions_raise_no_anomaly(fitted: IncrementalAction) -> None:
    monitor = fitted.monitor()
    for seed in range(100, 105):
        assert monitor.scan(execution(seed)) is None


@pytest.mark.parametrize(
    ("condition", "modality"),
    [({"weight": 3.0}, "f"), ({"size": 0.4}, "g")],
)
def test_other_box_raises_an_anomaly_in_its_modality(
    fitted: IncrementalAction, condition: dict[str, float], modality: str
) -> None:
    event = fitted.monitor("s1").scan(execution(7, **condition))
    assert event is not None
    assert modality in event.triggered_by
    assert event.solution == "s1"
    assert event.index - event.onset_index + 1 == fitted.consecutive


@pytest.mark.parametrize("e", [30, 5])
def test_anomaly_after_exactly_e_consecutive_steps(e: int) -> None:
    action = IncrementalAction(consecutive=e).fit(*trials(2))
    assert action.monitor().consecutive == e
    k0 = 60
    x = np.array(action.mean_)
    x[k0:, GRIPPER] -= 0.3  # a gripper deviation far above ε_g from step k0 on
    monitor = action.monitor()
    events = [monitor.step(x[k], k) for k in range(len(x))]
    fired = [k for k, ev in enumerate(events) if ev is not None]
    assert fired[0] == k0 + e - 1
    first = events[fired[0]]
    assert first is not None
    assert first.onset_index == k0
    assert first.triggered_by == ("g",)
    # e − 1 steps above the threshold are not enough
    y = np.array(action.mean_)
    y[k0 : k0 + e - 1, GRIPPER] -= 0.3
    assert action.monitor().scan(y) is None


def test_total_distance_is_not_monitored(fitted: IncrementalAction) -> None:
    monitor = fitted.monitor()
    assert monitor.threshold is None
    assert dict(monitor.modality_thresholds) == dict(fitted.thresholds_)


def test_split_keeps_steps_and_relearns_thresholds(fitted: IncrementalAction) -> None:
    head, tail = fitted.split(100)
    assert (len(head), len(tail)) == (100, len(fitted) - 100)
    np.testing.assert_allclose(head.aligned_[0], fitted.aligned_[0][:100])
    np.testing.assert_allclose(tail.aligned_[1], fitted.aligned_[1][100:])
    for part in (head, tail):
        for d, row in enumerate(_eq_7_9(part)):
            for m, v in row.items():
                assert part.max_distances_[d][m] == pytest.approx(v, rel=1e-9, abs=1e-9)
    with pytest.raises(ValueError, match="each part needs"):
        fitted.split(1)
    with pytest.raises(ValueError, match="each part needs"):
        fitted.split(len(fitted) - 1)


def test_first_state_of_a_modality(fitted: IncrementalAction) -> None:
    np.testing.assert_allclose(fitted.first_state("g"), fitted.mean_[0, [GRIPPER]])
    np.testing.assert_allclose(fitted.first_state("p"), fitted.mean_[0, POSITION])
    with pytest.raises(ValueError, match="unknown modality"):
        fitted.first_state("x")


def test_gmr_estimator_fits_too() -> None:
    action = IncrementalAction(estimator="gmr").fit(*trials(3))
    assert action.model_.gmm_ is not None
    assert action.mean_.shape == (N, 15)
    assert set(action.thresholds_) == set(MODALITIES)


def test_without_repetition_the_demonstration_alone() -> None:
    demo, _ = trials(4)
    action = IncrementalAction().fit(demo)
    assert len(action.aligned_) == 1
    np.testing.assert_allclose(action.mean_[:, GRASP], demo[:, GRASP])


def test_bad_input() -> None:
    demo, rep = trials(5)
    with pytest.raises(ValueError, match="columns"):
        IncrementalAction().fit(demo[:, :14], rep)
    bad = rep.copy()
    bad[3, 2] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        IncrementalAction().fit(demo, bad)
    with pytest.raises(ValueError, match="consecutive"):
        IncrementalAction(consecutive=0).fit(demo, rep)
    with pytest.raises(ValueError, match="min_threshold"):
        IncrementalAction(min_threshold=0.0).fit(demo, rep)
    with pytest.raises(ValueError, match="length"):
        IncrementalAction().fit(demo, rep, align=False)
    with pytest.raises(RuntimeError, match="not fitted"):
        IncrementalAction().monitor()
