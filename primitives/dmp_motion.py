"""<dmp_motion>: a learned free motion, the DMPs of thesis 6.3.2 from where the TCP is.

At its start the primitive reads the TCP pose and rolls out the skill's position and
orientation DMPs from there to the goal it is given (Algorithm 6, lines 8–9: x_s is the
robot's position, x_g the goal the relation tree gives), then follows the rolled-out poses
like ``cartesian_path`` (IK along the path, not collision-checked: the motion is the one
the person demonstrated, moved with the explored objects).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fof_framework.geometry import Pose
from fof_framework.learning.exploration.steps import ModelFileError, load_model
from fof_framework.primitive_support import PoseFollower

WAYPOINT_SPACING = 0.01
"""Rolled-out samples closer than this (m) to the previous waypoint are skipped."""


class DmpMotion(PoseFollower):
    """Follow the rollout of learned skill ``skill`` of ``model`` to ``goal``.

    Args:
        model: the exploration model file; ``sha256``: its expected hash.
        skill: the skill's index in the model.
        goal: x_g (3,) in the world, m.
        goal_orientation: (x, y, z, w); default the learned goal orientation.
        target_name: named in errors.
        step: Cartesian interpolation step in metres.
        velocity_scale: fraction of the joint velocity limits.
    """

    name = "dmp_motion"
    reads = ("robot joint state", "exploration model file")
    writes = ("robot joint positions",)

    def __init__(
        self,
        model: str,
        sha256: str,
        skill: int,
        goal: Sequence[float],
        goal_orientation: Sequence[float] | None = None,
        target_name: str = "learned motion",
        step: float = 0.005,
        velocity_scale: float = 0.2,
    ) -> None:
        super().__init__(
            model=model,
            sha256=sha256,
            skill=int(skill),
            goal=tuple(float(v) for v in goal),
            goal_orientation=None if goal_orientation is None else tuple(goal_orientation),
            target_name=target_name,
            step=step,
            velocity_scale=velocity_scale,
        )

    def poses(self) -> list[Pose]:
        try:
            learned = load_model(self.params["model"], self.params["sha256"])
            skill = learned.skills[self.params["skill"]]
        except (ModelFileError, IndexError) as exc:
            self._error = f"{self.params['target_name']}: {exc}"
            return []
        if skill.position_dmp is None or skill.orientation_dmp is None:
            self._error = f"{self.params['target_name']}: {skill.name} has no learned motion"
            return []
        start = self.motion.model.tcp(self.robot.state().joint_positions)
        goal_q = self.params["goal_orientation"] or tuple(skill.orientation)
        positions = skill.position_dmp.rollout(start=start.position, goal=self.params["goal"])
        quaternions = skill.orientation_dmp.rollout(start=start.quaternion, goal=goal_q)
        poses, last = [], start.position
        for p, o in zip(positions, quaternions, strict=True):
            if np.linalg.norm(p - last) >= WAYPOINT_SPACING:
                poses.append(Pose(p, o))
                last = p
        poses.append(Pose(positions[-1], quaternions[-1]))
        return poses


__all__ = ["DmpMotion"]
