"""Joint-trajectory following shared by the motion primitives."""

from __future__ import annotations

import numpy as np

from ..primitive import Status
from ..robot import RobotInterface
from .trajectory import JointTrajectory


class JointFollower:
    """Feeds a :class:`JointTrajectory` to the joint position controller tick by tick.

    Succeeds once the trajectory has ended and every joint is within ``tolerance`` rad of
    the final waypoint; fails if that does not happen within ``settle_time`` seconds.
    """

    def __init__(
        self, trajectory: JointTrajectory, *, tolerance: float = 5e-3, settle_time: float = 1.5
    ) -> None:
        self.trajectory = trajectory
        self.tolerance = tolerance
        self.settle_time = settle_time
        self.elapsed = 0.0

    def tick(self, robot: RobotInterface) -> tuple[Status, str | None]:
        """Command the next set point; return the status and, on failure, the reason."""
        self.elapsed += robot.dt
        robot.command_joint_positions(self.trajectory.sample(self.elapsed))
        if self.elapsed < self.trajectory.duration:
            return Status.RUNNING, None
        error = float(np.abs(robot.state().joint_positions - self.trajectory.waypoints[-1]).max())
        if error <= self.tolerance:
            return Status.SUCCESS, None
        if self.elapsed > self.trajectory.duration + self.settle_time:
            return Status.FAILURE, (
                f"did not reach the end of the path: joint error {error:.4f} rad after "
                f"{self.settle_time} s of settling (blocked by contact?)"
            )
        return Status.RUNNING, None
