"""Motion services a primitive receives in ``setup``: kinematics, collision scene, planner."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..kb import KnowledgeBase


@dataclass
class MotionServices:
    """Robot model (pinocchio), collision scene (coal) and planner (OMPL) for one workcell.

    The scene is rebuilt from the KB after every skill (:meth:`refresh`), so planned
    motions always see the world the KB describes, including the artifact in the hand.
    """

    model: Any
    scene: Any
    planner: Any
    seed: int = 0
    timeout: float = 2.0

    @classmethod
    def for_kb(cls, kb: KnowledgeBase, *, seed: int = 0, timeout: float = 2.0) -> MotionServices:
        """Build the services for the KB's robot, tool and world."""
        from ..planning import RobotModel

        robot = kb.robot()
        tcp = kb.tcp_transform(kb.equipped_tool(robot))
        model = RobotModel(base_pose=kb.world_pose(robot), tcp_offset=float(tcp.position[2]))
        services = cls(model=model, scene=None, planner=None, seed=seed, timeout=timeout)
        services.refresh(kb)
        return services

    def refresh(self, kb: KnowledgeBase) -> None:
        """Rebuild the collision scene and the planner from the KB's current world."""
        from ..planning import CollisionScene, MotionPlanner

        self.scene = CollisionScene.from_kb(kb, self.model, robot=kb.robot())
        self.planner = MotionPlanner(self.model, self.scene, seed=self.seed, timeout=self.timeout)
