"""<motion_force_path>: track TCP poses and desired wrenches over time (thesis Eq. 7.1)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from fof_framework.geometry import Pose
from fof_framework.primitive import Primitive, Status


class MotionForcePath(Primitive):
    """Track a time series of TCP poses with a wrench overlay (impedance control, Eq. 7.1).

    Sample ``i`` is commanded at ``i / rate`` s; positions and wrenches are interpolated
    linearly between samples (orientation: the earlier sample's). The primitive succeeds
    after the last sample; the controller then keeps holding the last pose with the last
    wrench, so the last wrench sample should normally be zero.

    Args:
        poses: N TCP poses in the world (the impedance set points x_d).
        wrenches: (N, 6) desired wrenches w_d, tool on environment, world axes
            (pressing down with 10 N: ``[0, 0, -10, 0, 0, 0]``).
        rate: sampling rate of ``poses`` and ``wrenches``, Hz.
        stiffness: diagonal stiffness K (6,); the controller default when omitted.

    Outputs:
        max_force: largest measured ‖f‖ during the path, N; final_wrench: last reading.
    """

    name = "motion_force_path"
    reads = ("robot TCP pose", "wrist wrench")
    writes = ("impedance set point", "commanded wrench")
    timeout = 120.0

    def __init__(
        self,
        poses: Sequence[Pose],
        wrenches: ArrayLike,
        rate: float = 100.0,
        stiffness: Sequence[float] | None = None,
    ) -> None:
        poses = tuple(poses)
        wrench_array = np.asarray(wrenches, dtype=float)
        if not poses:
            raise ValueError("motion_force_path: needs at least one pose")
        if wrench_array.shape != (len(poses), 6):
            raise ValueError(
                f"motion_force_path: wrenches must be ({len(poses)}, 6), got {wrench_array.shape}"
            )
        if rate <= 0.0:
            raise ValueError(f"motion_force_path: rate must be positive, got {rate}")
        k = None if stiffness is None else np.asarray(stiffness, dtype=float)
        if k is not None and k.shape != (6,):
            raise ValueError(f"motion_force_path: stiffness must have 6 values, got {k.shape}")
        super().__init__(poses=poses, wrenches=wrench_array, rate=float(rate), stiffness=k)
        self._elapsed = 0.0
        self._max_force = 0.0

    @property
    def duration(self) -> float:
        """Seconds from the first to the last sample."""
        return (len(self.params["poses"]) - 1) / self.params["rate"]

    def sample(self, t: float) -> tuple[Pose, np.ndarray]:
        """Set point and desired wrench at time ``t`` (clamped to the ends)."""
        poses, wrenches = self.params["poses"], self.params["wrenches"]
        x = min(max(t * self.params["rate"], 0.0), len(poses) - 1.0)
        i = min(int(np.floor(x)), len(poses) - 1)
        j = min(i + 1, len(poses) - 1)
        a = x - i
        position = (1 - a) * poses[i].position + a * poses[j].position
        wrench = (1 - a) * wrenches[i] + a * wrenches[j]
        return Pose(position, poses[i].quaternion), wrench

    def initialise(self) -> None:
        self.outputs["max_force"] = 0.0

    def update(self) -> Status:
        pose, wrench = self.sample(self._elapsed)
        self.robot.command_impedance(pose, wrench, self.params["stiffness"])
        state = self.robot.state()
        self._max_force = max(self._max_force, float(np.linalg.norm(state.wrench[:3])))
        self.outputs["max_force"] = self._max_force
        self.outputs["final_wrench"] = np.asarray(state.wrench, dtype=float).copy()
        self._elapsed += self.robot.dt
        return Status.RUNNING if self._elapsed <= self.duration else Status.SUCCESS

    def terminate(self, status: Status) -> None:
        # hold the last set point without a wrench overlay (a sane resting mode)
        if self._elapsed > 0.0:
            pose, _ = self.sample(self.duration)
            self.robot.command_impedance(pose, None, self.params["stiffness"])


__all__ = ["MotionForcePath"]
