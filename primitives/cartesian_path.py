"""<cartesian_path>: straight TCP segments through poses, e.g. approach and departure paths."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fof_framework.geometry import Pose, slerp
from fof_framework.primitive import Primitive, Status, Target
from fof_framework.primitive_support import JointFollower, JointTrajectory


def interpolate(a: Pose, b: Pose, step: float) -> list[Pose]:
    """Poses from ``a`` (exclusive) to ``b`` (inclusive), at most ``step`` m apart, slerped."""
    distance = float(np.linalg.norm(b.position - a.position))
    qa, qb = a.quaternion, b.quaternion
    if float(qa @ qb) < 0.0:
        qb = -qb
    angle = 2.0 * float(np.arccos(np.clip(abs(float(qa @ qb)), -1.0, 1.0)))
    n = max(1, int(np.ceil(max(distance / step, angle / 0.05))))
    poses = []
    for i in range(1, n + 1):
        s = i / n
        q = slerp(qa, qb, s)
        poses.append(Pose(a.position + s * (b.position - a.position), q))
    return poses


class CartesianPath(Primitive):
    """Move the TCP along straight lines through ``poses`` (world frame).

    Joint targets come from IK seeded along the path, so the motion stays continuous; it
    is not collision-checked (approach and departure paths lead into contact by design).

    Args:
        poses: TCP poses, in the world or relative to KB frames (resolved at the start).
        target_name: named in errors.
        step: Cartesian interpolation step in metres.
        velocity_scale: fraction of the joint velocity limits.
    """

    name = "cartesian_path"
    reads = ("robot joint state",)
    writes = ("robot joint positions",)

    def __init__(
        self,
        poses: Sequence[Target],
        target_name: str = "path",
        step: float = 0.005,
        velocity_scale: float = 0.2,
    ) -> None:
        super().__init__(
            poses=tuple(poses), target_name=target_name, step=step, velocity_scale=velocity_scale
        )
        self._follower: JointFollower | None = None
        self._error: str | None = None

    def initialise(self) -> None:
        from fof_framework.planning import UnreachableError

        model = self.motion.model
        q = self.robot.state().joint_positions
        current = model.tcp(q)
        joints = [q]
        for index, target in enumerate(self.resolve_all(self.params["poses"])):
            for pose in interpolate(current, target, self.params["step"]):
                try:
                    q_next = model.ik(
                        pose, joints[-1], name=f"{self.params['target_name']} #{index}", restarts=0
                    )
                except UnreachableError as exc:
                    self._error = str(exc)
                    return
                if np.abs(q_next - joints[-1]).max() > 0.3:
                    self._error = (
                        f"{self.params['target_name']} #{index}: the straight line needs a "
                        "joint jump (near a singularity or joint limit)"
                    )
                    return
                joints.append(q_next)
            current = target
        trajectory = JointTrajectory.from_path(
            np.array(joints), velocity_scale=self.params["velocity_scale"]
        )
        self._follower = JointFollower(trajectory)

    def update(self) -> Status:
        if self._error is not None:
            return self.fail(self._error)
        assert self._follower is not None
        status, reason = self._follower.tick(self.robot)
        return self.fail(reason) if status is Status.FAILURE and reason else status


__all__ = ["CartesianPath", "interpolate"]
