"""The Demonstration data model: validation, resampling, kinematics helpers."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from fof_framework.demo import Demonstration, DemonstrationError, Segment
from fof_framework.demo.kinematics import (
    angular_velocity,
    force_norm,
    linear_velocity,
    torque_norm,
)

from .helpers import rotation_z, samples


def test_properties_and_read_only() -> None:
    data = samples(60)
    demo = Demonstration(data, name="d", tool="bar", environment="table", label="press")
    assert len(demo) == 60
    assert demo.position.shape == (60, 3)
    assert demo.quaternion.shape == (60, 4)
    assert demo.force.shape == demo.torque.shape == (60, 3)
    assert demo.gripper.shape == demo.grasp.shape == demo.times.shape == (60,)
    np.testing.assert_allclose(demo.times[1], 0.02)
    np.testing.assert_allclose(demo.force, data[:, 7:10])
    with pytest.raises(ValueError):
        demo.data[0, 0] = 1.0
    with pytest.raises(ValueError):
        demo.position[0, 0] = 1.0
    with pytest.raises(TypeError):
        demo.attributes["x"] = 1  # type: ignore[index]
    assert demo.segments == (Segment(0, 60, "press"),)
    assert demo.labels == ("press",) * 60


def test_segments_slice_and_segment_data() -> None:
    labels = ["move"] * 20 + ["press"] * 30 + ["move"] * 10
    demo = Demonstration(samples(60), labels=labels)
    assert demo.segments == (
        Segment(0, 20, "move"),
        Segment(20, 50, "press"),
        Segment(50, 60, "move"),
    )
    part = demo.segment_data(demo.segments[1])
    assert len(part) == 30 and part.label == "press"
    np.testing.assert_array_equal(part.data, demo.data[20:50])
    np.testing.assert_allclose(part.times[0], 20 / 50)
    sl = demo.slice(10, 30)
    assert sl.segments == (Segment(0, 10, "move"), Segment(10, 20, "press"))
    explicit = Demonstration(samples(60), segments=[Segment(5, 15, "touch")])
    assert explicit.labels[4] is None and explicit.labels[5] == "touch"
    assert explicit.slice(10, 40).segments == (Segment(0, 5, "touch"),)
    with pytest.raises(DemonstrationError, match="slice"):
        demo.slice(50, 70)


@pytest.mark.parametrize(
    ("mutate", "match"),
    [
        (lambda d: d[:, :14], r"shape \(N, 15\)"),
        (lambda d: d[0], r"shape \(N, 15\)"),
        (lambda d: d[:1], "at least 2"),
        (lambda d: _set(d, 3, 8, np.nan), "non-finite.*column f_y"),
        (lambda d: _set(d, 3, 0, np.inf), "non-finite"),
        (lambda d: _set(d, 5, 6, 2.0), "quaternion at sample 5"),
        (lambda d: _set(d, 7, 14, 0.5), "grasp status h = 0.5 at sample 7"),
        (lambda d: _set(d, 7, 14, 2.0), "grasp status"),
        (lambda d: _set(d, 4, 13, 1.5), "gripper opening g = 1.5 at sample 4"),
        (lambda d: _set(d, 4, 13, -0.1), "gripper opening"),
        (lambda d: _set(d, 6, 7, 1e300), r"f_x = 1e\+300 at sample 6 is outside ±100000"),
        (lambda d: _set(d, 2, 12, -2e5), r"tau_z = -200000 at sample 2 is outside"),
        (lambda d: _set(d, 9, 1, 5e3), r"p_y = 5000 at sample 9 is outside ±1000 m"),
    ],
)
def test_validation_errors(mutate, match) -> None:
    with pytest.raises(DemonstrationError, match=match) as info:
        Demonstration(mutate(samples(20)), name="demo-x")
    assert "demo-x" in str(info.value)
    assert isinstance(info.value, ValueError)


def _set(d: np.ndarray, row: int, col: int, value: float) -> np.ndarray:
    d = d.copy()
    d[row, col] = value
    return d


def test_min_samples_parameter() -> None:
    with pytest.raises(DemonstrationError, match="at least 10"):
        Demonstration(samples(5), min_samples=10)
    assert len(Demonstration(samples(1), min_samples=1)) == 1


def test_label_and_segment_errors() -> None:
    with pytest.raises(DemonstrationError, match="3 per-sample labels for 20"):
        Demonstration(samples(20), labels=["a"] * 3)
    with pytest.raises(DemonstrationError, match="exceeds"):
        Demonstration(samples(20), segments=[Segment(10, 25, "a")])
    with pytest.raises(DemonstrationError, match="start < end"):
        Segment(5, 5, "a")


def test_quaternion_renormalisation() -> None:
    data = samples(20)
    data[:, 3:7] *= 1.0 + 5e-4  # within tolerance: silent
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        demo = Demonstration(data)
    np.testing.assert_allclose(np.linalg.norm(demo.quaternion, axis=1), 1.0)
    data[3, 3:7] *= 1.05
    with pytest.warns(UserWarning, match="renormalised 1 quaternion"):
        demo = Demonstration(data)
    np.testing.assert_allclose(np.linalg.norm(demo.quaternion, axis=1), 1.0)


def test_timestamps_must_increase() -> None:
    t = np.arange(20) / 50.0
    t[10] = t[9]
    with pytest.raises(DemonstrationError, match="not strictly increasing at sample 10"):
        Demonstration.from_timestamps(samples(20), t, name="ts")
    with pytest.raises(DemonstrationError, match="timestamps for"):
        Demonstration.from_timestamps(samples(20), np.arange(5.0))


def test_resample_100_to_50_hz_halves() -> None:
    data = samples(200, rate=100.0)
    labels = ["move"] * 100 + ["press"] * 100
    demo = Demonstration(data, sample_rate=100.0, labels=labels).resample(50.0)
    assert len(demo) == 100 and demo.sample_rate == 50.0
    np.testing.assert_allclose(np.linalg.norm(demo.quaternion, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(demo.position, data[::2, :3], atol=1e-12)
    np.testing.assert_allclose(demo.quaternion, data[::2, 3:7], atol=1e-9)
    assert demo.labels == tuple(labels[::2])
    assert set(np.unique(demo.grasp)) <= {-1.0, 0.0, 1.0}


def test_resample_from_irregular_timestamps() -> None:
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.005, 0.03, size=300))
    data = np.zeros((300, 15))
    data[:, 0] = 2.0 * t  # linear: interpolation is exact
    data[:, 3:7] = rotation_z(0.8 * t)
    data[:, 13] = 1.0
    data[:, 14] = -1.0
    demo = Demonstration.from_timestamps(data, t, labels=["move"] * 300)
    assert demo.sample_rate == 50.0
    np.testing.assert_allclose(np.diff(demo.times), 0.02)
    np.testing.assert_allclose(demo.position[:, 0], 2.0 * demo.times, atol=1e-9)
    np.testing.assert_allclose(demo.quaternion, rotation_z(0.8 * demo.times), atol=1e-9)
    assert len(demo) == int((t[-1] - t[0]) * 50 + 1e-6) + 1


def test_resample_keeps_explicit_segments() -> None:
    demo = Demonstration(samples(200), sample_rate=100.0, segments=[Segment(50, 150, "press")])
    assert demo.resample(50.0).segments == (Segment(25, 75, "press"),)


def test_linear_velocity_constant() -> None:
    t = np.arange(50) / 50.0
    v = np.array([0.1, -0.2, 0.05])
    p = np.array([0.3, 0.0, 0.5]) + t[:, None] * v
    np.testing.assert_allclose(linear_velocity(p, 50.0), np.tile(v, (50, 1)), atol=1e-12)
    with pytest.raises(ValueError, match="shape"):
        linear_velocity(np.zeros((5, 2)))


@pytest.mark.parametrize("rate", [0.5, -2.0, 3.0])
def test_angular_velocity_about_z(rate: float) -> None:
    t = np.arange(100) / 50.0
    q = rotation_z(0.3 + rate * t)
    q[::3] *= -1.0  # sign flips are the same rotation
    omega = angular_velocity(q, 50.0)
    np.testing.assert_allclose(omega, np.tile([0.0, 0.0, rate], (100, 1)), atol=1e-9)


def test_angular_velocity_tilted_axis_world_frame() -> None:
    from fof_framework.geometry import quaternion_multiply

    t = np.arange(30) / 50.0
    base = np.array([np.sin(0.4), 0.0, 0.0, np.cos(0.4)])  # 0.8 rad about x
    # q(t) = R_z(rate t) ⊗ base: world-frame rotation about z
    q = np.array([quaternion_multiply(qz, base) for qz in rotation_z(1.5 * t)])
    np.testing.assert_allclose(angular_velocity(q, 50.0), np.tile([0, 0, 1.5], (30, 1)), atol=1e-9)


def test_norms() -> None:
    f = np.array([[3.0, 4.0, 0.0], [0.0, 0.0, -2.0]])
    np.testing.assert_allclose(force_norm(f), [5.0, 2.0])
    np.testing.assert_allclose(torque_norm(f), [5.0, 2.0])
    data = samples(10)
    np.testing.assert_allclose(force_norm(data), np.linalg.norm(data[:, 7:10], axis=1))
    np.testing.assert_allclose(torque_norm(data), np.linalg.norm(data[:, 10:13], axis=1))
    with pytest.raises(ValueError):
        force_norm(np.zeros(3))
