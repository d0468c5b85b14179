"""Motion planning for the Panda: kinematics (pinocchio), collision (coal), planning (OMPL).

* :class:`RobotModel` — FK / Jacobian / IK of the 7-DoF arm at its world base pose;
* :class:`CollisionScene` — robot links + KB artifacts, fast validity / distance checks;
* :class:`MotionPlanner` — OMPL joint-space planning with a dense re-check of the path;
* :class:`MotionServices` — the three for one workcell, as primitives receive them.
"""

from __future__ import annotations

from .collision import GRIPPER_LINKS, CollisionScene
from .model import ARM_JOINTS, Q_HOME, RobotModel, UnreachableError
from .planner import PLANNERS, MotionPlanner, PlanningError
from .services import MotionServices

__all__ = [
    "ARM_JOINTS",
    "GRIPPER_LINKS",
    "PLANNERS",
    "Q_HOME",
    "CollisionScene",
    "MotionPlanner",
    "MotionServices",
    "PlanningError",
    "RobotModel",
    "UnreachableError",
]
