"""The motion services a primitive receives in ``setup``: kinematics, collision scene, planner."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..kb import KnowledgeBase
from .collision import CollisionScene
from .model import RobotModel
from .planner import MotionPlanner


@dataclass
class MotionServices:
    """Robot model (pinocchio), collision scene (coal) and planner (OMPL) for one workcell.

    The scene is rebuilt from the KB after every skill (:meth:`refresh`), so planned
    motions always see the world the KB describes, including the artifact in the hand.

    Attributes:
        model: kinematics of the KB's robot with its tool's TCP.
        scene: the KB's artifacts as collision objects.
        planner: OMPL planning in ``scene``.
        seed: planner seed (reproducible plans).
        timeout: planning time limit per query, s.
    """

    model: RobotModel
    seed: int = 0
    timeout: float = 2.0
    scene: CollisionScene = field(init=False)
    planner: MotionPlanner = field(init=False)

    @classmethod
    def for_kb(cls, kb: KnowledgeBase, *, seed: int = 0, timeout: float = 2.0) -> MotionServices:
        """Build the services for the KB's robot, tool and world."""
        robot = kb.robot()
        tcp = kb.tcp_transform(kb.equipped_tool(robot))
        model = RobotModel(base_pose=kb.world_pose(robot), tcp_offset=float(tcp.position[2]))
        services = cls(model=model, seed=seed, timeout=timeout)
        services.refresh(kb)
        return services

    def refresh(self, kb: KnowledgeBase) -> None:
        """Rebuild the collision scene and the planner from the KB's current world."""
        self.scene = CollisionScene.from_kb(kb, self.model, robot=kb.robot())
        self.planner = MotionPlanner(self.model, self.scene, seed=self.seed, timeout=self.timeout)
