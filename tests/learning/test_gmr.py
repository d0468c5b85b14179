"""Time-based GMM and Gaussian mixture regression (learning/gmr.py, thesis 3.2, 7.2.3)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from fof_framework.demo.model import GRASP, QUATERNION
from fof_framework.learning.gmr import TimeGMM

REPO = Path(__file__).resolve().parents[2]
RATE = 50.0


def _demos(count: int = 3, seconds: float = 6.0, seed: int = 0) -> list[np.ndarray]:
    """Noisy 15-column demonstrations (thesis Eq. 3.3) of one free motion."""
    rng = np.random.default_rng(seed)
    n = round(seconds * RATE) + 1
    s = np.linspace(0.0, 1.0, n)
    out = []
    for _ in range(count):
        x = np.zeros((n, 15))
        x[:, 0] = 0.4 * s + 0.05 * np.sin(2 * np.pi * s)
        x[:, 1] = -0.2 * s
        x[:, 2] = 0.3 + 0.1 * np.sin(np.pi * s)
        half = 0.4 * s
        x[:, 3], x[:, 4] = np.cos(half), np.sin(half)
        x[:, 7:13] = rng.normal(0.0, 0.2, (n, 6))
        x[:, 13] = 1.0
        x[:, GRASP] = -1.0  # constant: no object during the free motion
        x[:, :3] += rng.normal(0.0, 2e-3, (n, 3))
        out.append(x)
    return out


@pytest.fixture(scope="module")
def fitted() -> TimeGMM:
    return TimeGMM().fit(_demos())


def _closed_form(mean: np.ndarray, cov: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, ...]:
    gain = cov[1:, 0] / cov[0, 0]
    y = mean[1:] + (t[:, None] - mean[0]) * gain
    z = cov[1:, 1:] - np.outer(cov[1:, 0], cov[0, 1:]) / cov[0, 0]
    return y, np.broadcast_to(z, (len(t), *z.shape))


def test_one_component_is_the_conditional_gaussian() -> None:
    rng = np.random.default_rng(4)
    a = rng.normal(size=(5, 5))
    cov = a @ a.T + 0.1 * np.eye(5)
    mean = rng.normal(size=5)
    model = TimeGMM.from_parameters([1.0], mean[None], cov[None])
    t = np.linspace(-3.0, 3.0, 13)
    y, z = model.gmr(t)
    y_ref, z_ref = _closed_form(mean, cov, t)
    np.testing.assert_allclose(y, y_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(z, z_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(model.predict(t), y_ref, rtol=1e-12, atol=1e-12)


def test_a_fitted_single_component_is_the_sample_gaussian() -> None:
    rng = np.random.default_rng(5)
    t = np.arange(200) / RATE
    x = np.column_stack([2.0 * t + rng.normal(0, 0.1, 200), rng.normal(0, 1.0, 200)])
    model = TimeGMM(n_components=1, reg_covar=0.0, min_variance=0.0).fit(x)
    data = np.column_stack([t, x])
    np.testing.assert_allclose(model.means_[0], data.mean(axis=0), atol=1e-12)
    np.testing.assert_allclose(model.covariances_[0], np.cov(data.T, bias=True), atol=1e-10)
    y, _ = model.gmr(t)
    assert np.sqrt(np.mean((y[:, 0] - 2.0 * t) ** 2)) < 0.05  # the regression line


def test_a_sine_is_reproduced_from_noisy_demonstrations() -> None:
    rng = np.random.default_rng(6)
    t = np.arange(251) / RATE  # 5 s: 5 components by default
    truth = np.sin(2 * np.pi * 0.2 * t)
    demos = [(truth + rng.normal(0, 0.05, t.size))[:, None] for _ in range(4)]
    model = TimeGMM(components_per_second=2.0).fit(demos)
    assert model.n_components_ == 10
    y, z = model.gmr(t)
    assert np.sqrt(np.mean((y[:, 0] - truth) ** 2)) < 0.03
    # the regressed variance is about the demonstrations' noise variance (0.05²)
    assert 0.3 * 0.05**2 < np.median(z[:, 0, 0]) < 3.0 * 0.05**2


def test_components_are_proportional_to_the_duration() -> None:
    demos = _demos(count=2, seconds=6.0)
    assert TimeGMM().fit(demos).n_components_ == 6  # thesis 7.2.3: N_G = N_s / f_s
    assert TimeGMM(components_per_second=0.5).fit(demos).n_components_ == 3
    assert TimeGMM(n_components=4).fit(demos).n_components_ == 4
    short = np.zeros((3, 1)) + np.arange(3)[:, None]
    assert TimeGMM(components_per_second=1000.0).fit(short).n_components_ == 3  # ≤ samples


def test_gmr_covariances_are_symmetric_positive_definite(fitted: TimeGMM) -> None:
    t = np.linspace(fitted.time_range_[0], fitted.time_range_[1], 400)
    y, z = fitted.gmr(t)
    assert y.shape == (400, 15) and z.shape == (400, 15, 15)
    np.testing.assert_array_equal(z, z.transpose(0, 2, 1))
    eig = np.linalg.eigvalsh(z)
    assert eig.min() > 0.0
    np.linalg.cholesky(z)  # no step is singular
    # the constant grasp status: its mean is exact and its variance is regularised
    np.testing.assert_allclose(y[:, GRASP], -1.0, atol=1e-9)
    assert np.all(z[:, GRASP, GRASP] >= fitted.min_variance)
    assert np.all(z[:, GRASP, GRASP] < 1e-5)


def test_min_variance_is_a_per_column_floor() -> None:
    demos = _demos(count=2)
    floor = np.full(15, 1e-10)
    floor[GRASP] = 1e-4
    model = TimeGMM(min_variance=floor).fit(demos)
    _, z = model.gmr(np.linspace(0.0, 6.0, 50))
    assert np.all(z[:, GRASP, GRASP] >= 1e-4)
    with pytest.raises(ValueError, match="min_variance"):
        TimeGMM(min_variance=np.ones(3)).fit(demos)


def test_responsibilities_are_finite_far_from_the_data(fitted: TimeGMM) -> None:
    h = fitted.responsibilities([-1e6, 0.0, 3.0, 1e6])
    assert np.all(np.isfinite(h))
    np.testing.assert_allclose(h.sum(axis=1), 1.0)
    y, z = fitted.gmr([1e6])
    assert np.all(np.isfinite(y)) and np.all(np.isfinite(z))


def test_scalar_query_quaternion_normalisation_and_predict(fitted: TimeGMM) -> None:
    y, z = fitted.gmr(2.0)
    assert y.shape == (1, 15) and z.shape == (1, 15, 15)
    t = np.linspace(0.0, 6.0, 30)
    yq = fitted.predict(t, quaternion=QUATERNION)
    np.testing.assert_allclose(np.linalg.norm(yq[:, QUATERNION], axis=1), 1.0)
    np.testing.assert_allclose(fitted.predict(t), fitted.gmr(t)[0], rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="not 4"):
        fitted.predict(t, quaternion=slice(3, 6))


def test_fit_is_reproducible_and_accepts_times() -> None:
    demos = _demos(count=2)
    a = TimeGMM(random_state=3).fit(demos)
    b = TimeGMM(random_state=3).fit(demos)
    np.testing.assert_array_equal(a.means_, b.means_)
    times = np.arange(len(demos[0])) / RATE
    c = TimeGMM(random_state=3).fit(demos, times)
    np.testing.assert_allclose(c.means_, a.means_)
    d = TimeGMM(random_state=3).fit(demos, [times, times])
    np.testing.assert_allclose(d.means_, a.means_)
    assert a.converged_ and a.n_iter_ >= 1
    np.testing.assert_allclose(a.time_range_, [0.0, times[-1]])


def test_fit_accepts_demonstrations_of_different_lengths() -> None:
    demos = _demos(count=1, seconds=6.0) + _demos(count=1, seconds=5.0, seed=1)
    model = TimeGMM().fit(demos)
    assert model.n_components_ == 6 and model.n_outputs_ == 15


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (([np.zeros((10, 2)), np.zeros((10, 3))],), "columns"),
        ((np.zeros(10),), "2-D"),
        ((np.full((10, 2), np.nan),), "NaN"),
        ((np.zeros((1, 2)),), "at least 2"),
        ((np.zeros((10, 2)), np.arange(9.0)), "shape"),
        ((np.zeros((10, 2)), [np.arange(10.0)] * 2), "time vectors"),
        (([],), "empty"),
    ],
)
def test_fit_rejects_bad_data(args: tuple, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        TimeGMM(n_components=1).fit(*args)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n_components": 0}, "n_components"),
        ({"n_components": 50}, "exceeds"),
        ({"components_per_second": 0.0}, "components_per_second"),
        ({"reg_covar": -1.0}, "reg_covar"),
        ({"sample_rate": 0.0}, "sample_rate"),
        ({"max_iter": 0}, "max_iter"),
    ],
)
def test_fit_rejects_bad_hyperparameters(kwargs: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        TimeGMM(**kwargs).fit(np.random.default_rng(0).normal(size=(20, 2)))


def test_unfitted_and_invalid_parameters() -> None:
    with pytest.raises(NotFittedError):
        TimeGMM().gmr([0.0])
    with pytest.raises(ValueError, match="positive definite"):
        TimeGMM.from_parameters([1.0], np.zeros((1, 3)), -np.eye(3)[None])
    with pytest.raises(ValueError, match="symmetric"):
        TimeGMM.from_parameters([1.0], np.zeros((1, 2)), np.array([[[1.0, 0.5], [0.0, 1.0]]]))
    with pytest.raises(ValueError, match="shape"):
        TimeGMM.from_parameters([0.5, 0.5], np.zeros((1, 3)), np.eye(3)[None])
    model = TimeGMM.from_parameters([1.0], np.zeros((1, 2)), np.eye(2)[None])
    with pytest.raises(ValueError, match="1-D"):
        model.gmr(np.zeros((2, 2)))


def test_same_mean_and_covariance_as_the_gmr_package(fitted: TimeGMM) -> None:
    gmr = pytest.importorskip("gmr")
    ref = gmr.GMM(
        n_components=fitted.n_components_,
        priors=fitted.weights_,
        means=fitted.means_,
        covariances=fitted.covariances_,
    )
    t = np.linspace(-0.5, 6.5, 120)  # also a little outside the data
    y, z = fitted.gmr(t)
    np.testing.assert_allclose(y, ref.predict(np.array([0]), t[:, None]), rtol=1e-9, atol=1e-10)
    for i in range(0, len(t), 7):
        mvn = ref.condition(np.array([0]), np.array([t[i]])).to_mvn()
        np.testing.assert_allclose(y[i], mvn.mean, rtol=1e-9, atol=1e-10)
        np.testing.assert_allclose(z[i], mvn.covariance, rtol=1e-9, atol=1e-12)


def test_benchmark_script_runs() -> None:
    result = subprocess.run(
        [
            sys.executable,
            str(REPO / "benchmarks" / "bench_learning_gmr.py"),
            "--repeat",
            "1",
            "--steps",
            "50",
            "--components",
            "3",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=REPO,
        env=None,
    )
    assert result.returncode == 0, result.stderr
    assert "ours (mean + cov)" in result.stdout
    assert "PositionDMP.rollout" in result.stdout
