"""Time parameterisation of joint paths (used by the motion primitives)."""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

PANDA_MAX_JOINT_VELOCITY = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
"""Franka Panda joint velocity limits, rad/s."""


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Piecewise-linear joint trajectory through ``waypoints`` (N, n) at ``times`` (N,).

    Each segment lasts as long as its slowest joint needs at ``velocity_scale`` of its
    limit, with a smooth (cosine) velocity profile per segment so the controller is not
    kicked at the corners.
    """

    waypoints: NDArray
    times: NDArray

    @classmethod
    def from_path(
        cls,
        path: NDArray,
        *,
        velocity_scale: float = 0.5,
        max_velocity: NDArray = PANDA_MAX_JOINT_VELOCITY,
        min_segment_time: float = 0.01,
    ) -> JointTrajectory:
        """Time-parameterise a joint path (N, n).

        Raises:
            ValueError: empty path, wrong width, or a velocity scale outside (0, 1].
        """
        waypoints = np.atleast_2d(np.asarray(path, dtype=float))
        if waypoints.shape[0] < 1 or waypoints.shape[1] != len(max_velocity):
            raise ValueError(f"joint path must be (N, {len(max_velocity)}), got {waypoints.shape}")
        if not 0.0 < velocity_scale <= 1.0:
            raise ValueError(f"velocity_scale must be in (0, 1], got {velocity_scale}")
        # A cosine profile peaks at pi/2 times its mean speed: budget for it.
        speed = max_velocity * velocity_scale / (np.pi / 2)
        steps = np.abs(np.diff(waypoints, axis=0))
        durations = np.maximum((steps / speed).max(axis=1, initial=0.0), min_segment_time)
        times = np.concatenate([[0.0], np.cumsum(durations)])
        return cls(waypoints, times)

    @cached_property
    def times_list(self) -> list[float]:
        """The knot times as a Python list (bisect on it is cheaper than numpy per sample)."""
        return self.times.tolist()

    @property
    def duration(self) -> float:
        """Total time in seconds."""
        return float(self.times[-1])

    def sample(self, t: float) -> NDArray:
        """Joint positions at time ``t`` (clamped to the ends)."""
        if t <= 0.0 or len(self.times) == 1:
            return self.waypoints[0].copy()
        if t >= self.times[-1]:
            return self.waypoints[-1].copy()
        i = bisect.bisect_right(self.times_list, t) - 1
        span = self.times[i + 1] - self.times[i]
        s = (t - self.times[i]) / span
        blend = 0.5 - 0.5 * np.cos(np.pi * s)
        return self.waypoints[i] + blend * (self.waypoints[i + 1] - self.waypoints[i])
