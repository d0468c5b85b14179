"""Joint trajectories respect the velocity limits and hit their waypoints."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fof_framework.primitive_support import PANDA_MAX_JOINT_VELOCITY, JointTrajectory

angles = st.lists(st.floats(-2.5, 2.5, allow_nan=False), min_size=7, max_size=7)


@given(st.lists(angles, min_size=2, max_size=6), st.floats(0.05, 1.0))
@settings(max_examples=50, deadline=None)
def test_velocity_limits_and_waypoints(path: list[list[float]], scale: float) -> None:
    trajectory = JointTrajectory.from_path(np.array(path), velocity_scale=scale)
    for t, q in zip(trajectory.times, trajectory.waypoints, strict=True):
        np.testing.assert_allclose(trajectory.sample(float(t)), q, atol=1e-9)
    dt = 1e-3
    samples = np.array([trajectory.sample(t) for t in np.arange(0.0, trajectory.duration, dt)])
    if len(samples) > 1:
        velocity = np.abs(np.diff(samples, axis=0)) / dt
        assert (velocity <= PANDA_MAX_JOINT_VELOCITY * scale * 1.01 + 1e-6).all()


def test_bad_input() -> None:
    with pytest.raises(ValueError, match=r"\(N, 7\)"):
        JointTrajectory.from_path(np.zeros((3, 6)))
    with pytest.raises(ValueError, match="velocity_scale"):
        JointTrajectory.from_path(np.zeros((3, 7)), velocity_scale=0.0)
