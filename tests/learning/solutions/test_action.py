"""The probabilistic action of a solution (learning/solutions/action.py, thesis 7.2.3)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.constants import SAMPLE_RATE
from fof_framework.demo.model import FORCE, GRASP, GRIPPER, POSITION, QUATERNION
from fof_framework.learning.solutions.action import (
    BLOCKS,
    SENSOR_NOISE_STD,
    ProbabilisticAction,
    noise_floor,
)
from fof_framework.learning.solutions.monitor import MahalanobisFactors, Monitor

from .test_clustering import KINDS, carton_demo

FZ = FORCE.stop - 1


@pytest.fixture(scope="module")
def demos() -> list[np.ndarray]:
    rng = np.random.default_rng(11)
    return [carton_demo("full", rng) for _ in range(4)]


@pytest.fixture(scope="module")
def action(demos: list[np.ndarray]) -> ProbabilisticAction:
    return ProbabilisticAction().fit(demos)


def test_shapes_and_the_thesis_number_of_components(action: ProbabilisticAction) -> None:
    n = 300  # 6 s at 50 Hz
    assert action.mean_.shape == (n, 15)
    assert action.covariance_.shape == (n, 15, 15)
    assert len(action) == action.n_samples == n
    assert action.n_demonstrations_ == 4
    assert action.gmm_ is not None
    assert action.gmm_.n_components_ == 6  # N_G = N_s / f_s (7.2.3): one per second
    np.testing.assert_allclose(action.times_, np.arange(n) / SAMPLE_RATE)
    assert action.duration == pytest.approx((n - 1) / SAMPLE_RATE)


def test_the_mean_follows_the_generating_curve(action: ProbabilisticAction) -> None:
    truth = carton_demo("full")
    err = action.mean_ - truth
    # one component per second smooths the min-jerk motion a little, within its own band
    assert np.sqrt(np.mean(err[:, POSITION] ** 2)) < 0.015
    assert np.max(np.abs(err) / action.std()) < 3.0
    # the carried weight (10 N) in the middle of the transport
    middle = slice(200, 260)
    np.testing.assert_allclose(action.mean_[middle, FZ], KINDS["full"][0], atol=0.5)
    np.testing.assert_allclose(action.mean_[:60, FZ], 0.0, atol=0.3)


def test_more_components_follow_it_closer(demos: list[np.ndarray]) -> None:
    fine = ProbabilisticAction(components_per_second=4.0).fit(demos)
    coarse_rms = np.sqrt(
        np.mean((ProbabilisticAction().fit(demos).mean_ - carton_demo("full"))[:, :3] ** 2)
    )
    fine_rms = np.sqrt(np.mean((fine.mean_ - carton_demo("full"))[:, :3] ** 2))
    assert fine.gmm_ is not None and fine.gmm_.n_components_ == 24
    assert fine_rms < 0.006 and fine_rms < coarse_rms


def test_covariances_are_regularised_and_positive_definite(action: ProbabilisticAction) -> None:
    z = action.covariance_
    np.testing.assert_allclose(z, z.transpose(0, 2, 1))
    np.linalg.cholesky(z)  # raises when a step is not positive definite
    floor = noise_floor()
    raw = np.einsum("nii->ni", action.raw_covariance_)
    diag = np.einsum("nii->ni", z)
    np.testing.assert_allclose(diag, 1.1 * raw + floor**2, rtol=1e-12)
    assert np.all(diag >= floor**2)
    np.testing.assert_allclose(action.noise_std_, floor)


def test_a_constant_grasp_status_cannot_explode_the_distance() -> None:
    rng = np.random.default_rng(3)
    demos = [carton_demo("full", rng) for _ in range(3)]
    for d in demos:  # a free motion: nothing grasped, the gripper stays open
        d[:, GRASP] = -1.0
        d[:, GRIPPER] = 1.0
        d[:, FZ] = 0.0
    action = ProbabilisticAction().fit(demos)
    raw = action.raw_covariance_
    assert raw[:, GRASP, GRASP].max() < 1e-4 and raw[:, GRIPPER, GRIPPER].max() < 1e-4
    assert action.covariance_[:, GRASP, GRASP].min() >= SENSOR_NOISE_STD["h"] ** 2
    # an execution whose gripper reads 2 % of the stroke less open than in the teaching
    run = action.mean_.copy()
    run[:, GRIPPER] -= 0.02
    dist = MahalanobisFactors.from_action(action).distances(run)
    assert dist["g"].max() < 2.5 and dist["h"].max() < 1e-9 and dist.total.max() < 2.5
    assert Monitor(action).scan(run) is None
    # without the floors the same offset is an "anomaly" far beyond ε = 6
    bare = ProbabilisticAction.from_arrays(action.mean_, action.raw_covariance_)
    assert MahalanobisFactors.from_action(bare).distances(run)["g"].min() > 15.0
    event = Monitor(bare).scan(run)
    assert event is not None and event.exceeded == ("g",)
    # a real change of the status (the gripper starts moving) is still far above ε
    moving = action.mean_.copy()
    moving[:, GRASP] = 0.0
    assert MahalanobisFactors.from_action(action).distances(moving)["h"].min() > 9.0


def test_quaternion_signs_do_not_cancel_in_the_mean() -> None:
    rng = np.random.default_rng(8)
    angle = np.linspace(0.0, 1.2, 300)
    q = np.column_stack([np.cos(angle / 2), np.sin(angle / 2), np.zeros(300), np.zeros(300)])
    demos = []
    for k in range(4):
        d = carton_demo("empty", rng)
        d[:, QUATERNION] = q + rng.normal(0.0, 1e-3, q.shape)
        if k % 2:
            d[:, QUATERNION] *= -1.0  # same rotations, other hemisphere
        if k == 2:
            d[150:, QUATERNION] *= -1.0  # a sign jump in the middle
        demos.append(d)
    action = ProbabilisticAction().fit(demos)
    mean_q = action.mean_[:, QUATERNION]
    np.testing.assert_allclose(np.linalg.norm(mean_q, axis=1), 1.0, atol=1e-12)
    assert np.min(np.abs(np.sum(mean_q * q, axis=1))) > 0.999
    # the sign of the first sample of the first demonstration
    assert float(mean_q[0] @ q[0]) > 0.0


def test_blocks_of_eq_7_4(action: ProbabilisticAction) -> None:
    assert set(BLOCKS) == {"p", "o", "w", "g", "h"}
    assert action.block("w").shape == (300, 6, 6)
    assert action.block("p", "h").shape == (300, 3, 1)
    np.testing.assert_allclose(action.block("p"), action.covariance_[:, :3, :3])
    np.testing.assert_allclose(action.block("o", "w"), action.covariance_[:, 3:7, 7:13])
    with pytest.raises(ValueError, match="unknown block 'x'"):
        action.block("x")


def test_from_arrays_regularises_as_documented() -> None:
    rng = np.random.default_rng(1)
    a = rng.normal(size=(5, 15, 15))
    cov = a @ a.transpose(0, 2, 1)
    mean = rng.normal(size=(5, 15))
    plain = ProbabilisticAction.from_arrays(mean, cov)
    np.testing.assert_allclose(plain.covariance_, cov)
    np.testing.assert_allclose(np.linalg.norm(plain.mean_[:, QUATERNION], axis=1), 1.0)
    reg = ProbabilisticAction.from_arrays(mean, cov, noise_std=0.1, relative_ridge=0.5)
    idx = np.arange(15)
    np.testing.assert_allclose(reg.covariance_[:, idx, idx], 1.5 * cov[:, idx, idx] + 0.01)
    off = ~np.eye(15, dtype=bool)
    np.testing.assert_allclose(reg.covariance_[:, off], cov[:, off])
    one = ProbabilisticAction.from_arrays(mean, cov[0])  # one covariance for all steps
    assert one.covariance_.shape == (5, 15, 15)
    assert one.gmm_ is None and one.n_demonstrations_ == 0


def test_noise_floor_groups() -> None:
    floor = noise_floor({"f": 2.0})
    assert floor[7] == floor[8] == floor[9] == 2.0
    assert floor[0] == SENSOR_NOISE_STD["p"] and floor[14] == SENSOR_NOISE_STD["h"]
    np.testing.assert_allclose(noise_floor(0.5), 0.5)
    with pytest.raises(ValueError, match=r"unknown noise group\(s\) \['force'\]"):
        noise_floor({"force": 1.0})
    with pytest.raises(ValueError, match="finite and >= 0"):
        noise_floor(-1.0)
    with pytest.raises(ValueError, match="shape"):
        noise_floor(np.ones(3))


def test_bad_input(demos: list[np.ndarray]) -> None:
    with pytest.raises(ValueError, match=r"aligned to one length, got lengths \[200, 300\]"):
        ProbabilisticAction().fit([demos[0], demos[1][:200]])
    with pytest.raises(ValueError, match="demonstration 1 has 14 columns, expected 15"):
        ProbabilisticAction().fit([demos[0], demos[1][:, :14]])
    nan = demos[0].copy()
    nan[3, 2] = np.inf
    with pytest.raises(ValueError, match="contains NaN or inf"):
        ProbabilisticAction().fit([nan])
    with pytest.raises(ValueError, match="relative_ridge must be finite and >= 0"):
        ProbabilisticAction(relative_ridge=-0.1).fit(demos)
    with pytest.raises(ValueError, match="mean must have shape"):
        ProbabilisticAction.from_arrays(np.zeros(15), np.eye(15))
    with pytest.raises(ValueError, match="covariance must be symmetric"):
        ProbabilisticAction.from_arrays(np.ones((2, 15)), np.triu(np.ones((15, 15))))
    with pytest.raises(RuntimeError, match="not fitted"):
        len(ProbabilisticAction())


def test_one_aligned_array_of_a_cluster(demos: list[np.ndarray]) -> None:
    stacked = np.stack(demos[:2])
    action = ProbabilisticAction().fit(stacked)
    assert action.n_demonstrations_ == 2 and action.mean_.shape == (300, 15)
    single = ProbabilisticAction().fit(demos[0])  # one demonstration is a solution too
    assert single.n_demonstrations_ == 1
    np.linalg.cholesky(single.covariance_)
