"""<planned_motion>: collision-free joint-space motion to a TCP pose (thesis 8.1.3)."""

from __future__ import annotations

from fof_framework.primitive import Primitive, Status, Target
from fof_framework.primitive_support import JointFollower, JointTrajectory


class PlannedMotion(Primitive):
    """Plan with OMPL around the KB's collision scene, then follow the path.

    Args:
        target: TCP pose, in the world or relative to a KB frame (resolved at the start).
        target_name: what the target is (named in errors, e.g. "vw:housing_1 approach").
        velocity_scale: fraction of the joint velocity limits, (0, 1].
    """

    name = "planned_motion"
    reads = ("robot joint state", "collision scene")
    writes = ("robot joint positions",)

    def __init__(
        self, target: Target, target_name: str = "target", velocity_scale: float = 0.5
    ) -> None:
        super().__init__(target=target, target_name=target_name, velocity_scale=velocity_scale)
        self._follower: JointFollower | None = None
        self._error: str | None = None

    def initialise(self) -> None:
        from fof_framework.planning import PlanningError, UnreachableError

        start = self.robot.state().joint_positions
        try:
            path = self.motion.planner.plan_to_pose(
                start, self.resolve(self.params["target"]), self.params["target_name"]
            )
        except (PlanningError, UnreachableError) as exc:
            self._error = str(exc)
            return
        trajectory = JointTrajectory.from_path(path, velocity_scale=self.params["velocity_scale"])
        self._follower = JointFollower(trajectory)
        self.outputs["waypoints"] = len(path)
        self.outputs["duration"] = trajectory.duration

    def update(self) -> Status:
        if self._error is not None:
            return self.fail(self._error)
        assert self._follower is not None
        status, reason = self._follower.tick(self.robot)
        return self.fail(reason) if status is Status.FAILURE and reason else status
