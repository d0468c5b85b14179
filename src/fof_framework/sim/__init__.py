"""pybullet simulation of the workcell (thesis 8.1, Fig. 8.1).

:class:`SimWorld` builds the scene from the knowledge base; :class:`PybulletRobot`
implements :class:`~fof_framework.robot.RobotInterface` for the simulated Franka Panda
(joint position control, Cartesian impedance of thesis Eq. 7.1, parallel gripper, and
the state of thesis Eq. 3.3 with a contact-based wrist wrench).

Examples:
    >>> from fof_framework.kb import KnowledgeBase
    >>> from fof_framework.resources import example_workcell
    >>> kb = KnowledgeBase(); kb.load(example_workcell())
    >>> with SimWorld(kb) as world:  # doctest: +SKIP
    ...     robot = PybulletRobot(world)
    ...     robot.step(10)
    ...     robot.state().tcp_pose
"""

from .panda import DEFAULT_DAMPING, DEFAULT_STIFFNESS, HOME, MAX_OPENING, PybulletRobot
from .world import Contact, SimWorld, contact_force_on_a, contact_forces

__all__ = [
    "DEFAULT_DAMPING",
    "DEFAULT_STIFFNESS",
    "HOME",
    "MAX_OPENING",
    "Contact",
    "PybulletRobot",
    "SimWorld",
    "contact_force_on_a",
    "contact_forces",
]
