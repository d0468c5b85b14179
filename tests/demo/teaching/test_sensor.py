"""The wrist sensor setup of the teaching simulator (issue 11): numpy only."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fof_framework.demo.model import FORCE, GRASP, QUATERNION, TORQUE
from fof_framework.demo.teaching.dataset import MIXED, _chunk_teacher
from fof_framework.demo.teaching.scene import TEACHER_STYLES
from fof_framework.demo.teaching.sensor import SensorSetup
from fof_framework.geometry import matrix_from_quaternion
from fof_framework.sim.world import GRAVITY


def _samples(n: int = 200, turning: bool = True) -> np.ndarray:
    """A hand turning about world x by up to 90° with a constant exact wrench."""
    data = np.zeros((n, 15))
    angle = np.linspace(0.0, np.pi / 2 if turning else 0.0, n)
    data[:, QUATERNION] = np.column_stack(
        [np.sin(angle / 2), np.zeros(n), np.zeros(n), np.cos(angle / 2)]
    )
    data[:, 0] = np.linspace(0.0, 0.1, n)
    data[:, FORCE] = [0.0, 0.0, -10.0]
    data[:, GRASP] = np.where(np.arange(n) < n // 2, -1.0, 1.0)
    return data


def test_noise_only_adds_white_noise_of_the_given_size():
    data = _samples()
    out = SensorSetup.noise_only(0.2, 0.02).apply(data, np.random.default_rng(0))
    noise = out[:, FORCE] - data[:, FORCE]
    assert noise.std() == pytest.approx(0.2, rel=0.15)
    assert abs(noise.mean()) < 0.05
    assert np.array_equal(out[:, :7], data[:, :7])  # poses untouched without jitter


def test_a_bias_in_the_sensor_frame_turns_with_the_hand():
    data = _samples()
    setup = SensorSetup(force_sigma=0.0, torque_sigma=0.0, force_bias=np.array([0.0, 0.0, 1.0]))
    out = setup.apply(data, np.random.default_rng(0))
    error = out[:, FORCE] - data[:, FORCE]
    assert np.allclose(error[0], [0.0, 0.0, 1.0])
    # after 90° about x the sensor's z axis points along world −y
    assert np.allclose(error[-1], matrix_from_quaternion(data[-1, QUATERNION])[:, 2])
    assert np.allclose(error[-1], [0.0, -1.0, 0.0], atol=1e-9)


def test_drift_grows_linearly_with_time():
    data = _samples(turning=False)
    setup = SensorSetup(force_sigma=0.0, torque_sigma=0.0, force_drift=np.array([0.1, 0.0, 0.0]))
    error = setup.apply(data, np.random.default_rng(0))[:, FORCE] - data[:, FORCE]
    assert np.allclose(error[:, 0], 0.1 * np.arange(len(data)) / 50.0)


def test_a_tared_payload_error_vanishes_at_the_first_orientation_only():
    data = _samples()
    setup = SensorSetup(
        force_sigma=0.0,
        torque_sigma=0.0,
        payload_mass_error=0.05,
        payload_com=np.array([0.0, 0.0, 0.1]),
        tared=True,
    )
    out = setup.apply(data, np.random.default_rng(0))
    torque_error = out[:, TORQUE] - data[:, TORQUE]
    assert np.allclose(torque_error[0], 0.0)
    # turned 90°: the 0.1 m lever is horizontal, the moment of δm g is 0.1 · 0.05 · g
    assert np.linalg.norm(torque_error[-1]) == pytest.approx(0.1 * 0.05 * -GRAVITY, rel=1e-6)
    assert np.allclose(out[:, FORCE], data[:, FORCE])  # the weight itself was tared away
    untared = SensorSetup(
        force_sigma=0.0, torque_sigma=0.0, payload_mass_error=0.05, tared=False
    ).apply(data, np.random.default_rng(0))
    assert np.allclose(untared[:, FORCE] - data[:, FORCE], [0.0, 0.0, 0.05 * GRAVITY])


def test_the_low_pass_filter_keeps_a_constant_and_damps_fast_noise():
    data = _samples(turning=False)
    rng = np.random.default_rng(1)
    data[:, FORCE] += rng.normal(0.0, 1.0, size=(len(data), 3))
    setup = SensorSetup(force_sigma=0.0, torque_sigma=0.0, cutoff_hz=4.0)
    out = setup.apply(data, np.random.default_rng(0))
    assert out[:, FORCE][:, 2].mean() == pytest.approx(data[:, FORCE][:, 2].mean(), abs=0.2)
    assert out[:, FORCE].std(axis=0).max() < 0.6 * data[:, FORCE].std(axis=0).min()


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.integers(3, 80))
def test_any_drawn_setup_keeps_the_samples_valid(seed, n):
    data = _samples(n)
    rng = np.random.default_rng(seed)
    setup = SensorSetup.draw(rng, force_sigma=0.2, torque_sigma=0.02)
    out = setup.apply(data, rng)
    assert out.shape == data.shape and np.isfinite(out).all()
    assert np.allclose(np.linalg.norm(out[:, QUATERNION], axis=1), 1.0)
    assert set(np.unique(out[:, GRASP])) <= {-1.0, 1.0}
    # a working setup: the errors stay well below the 5 N contact threshold
    assert np.abs(out[:, FORCE] - data[:, FORCE]).max() < 5.0
    assert set(setup.attributes) >= {"sensor_cutoff_hz", "sensor_tared", "sensor_jitter_s"}


def test_mixed_teaching_takes_every_style_for_every_skill():
    styles = {
        (skill, _chunk_teacher(MIXED, skill, start))
        for skill in ("touch", "insert")
        for start in range(0, 30, 10)
    }
    assert {s for _, s in styles} == set(TEACHER_STYLES)
    assert {s for k, s in styles if k == "insert"} == set(TEACHER_STYLES)
    assert _chunk_teacher("brisk", "touch", 20) == "brisk"
