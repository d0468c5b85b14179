"""The hardware-agnostic robot interface (thesis 8.1, Fig. 8.1 "robot hardware interface").

Skills and primitives talk to a robot only through :class:`RobotInterface`; the pybullet
simulation (:mod:`fof_framework.sim`) is one implementation. The state is what a
kinesthetic demonstration records (thesis Eq. 3.3): TCP pose, wrist wrench, gripper
opening and grasp status.

Conventions:
    * poses are in the world frame; quaternions are (x, y, z, w);
    * ``wrench`` = ``[f_x, f_y, f_z, τ_x, τ_y, τ_z]`` is the wrench the tool exerts on the
      environment, gravity- and payload-compensated, in world axes, with the moment about
      the wrist sensor origin (the hand flange): pressing down on a table reads f_z < 0;
    * ``gripper_width`` is normalised: 0 closed … 1 fully open (Eq. 3.3);
    * ``grasp_status`` is −1 (no object), 0 (fingers moving), 1 (object held).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .geometry import Pose


@dataclass(frozen=True)
class RobotState:
    """One reading of the robot.

    Attributes:
        time: seconds since the robot started.
        joint_positions: arm joint angles (n,), rad.
        joint_velocities: arm joint velocities (n,), rad/s.
        tcp_pose: tool centre point in the world.
        flange_pose: wrist sensor origin (hand flange) in the world.
        wrench: (6,) tool-on-environment wrench, world axes, moment about the flange.
        gripper_width: 0 closed … 1 open.
        grasp_status: −1 no object, 0 moving, 1 object held.
    """

    time: float
    joint_positions: NDArray
    joint_velocities: NDArray
    tcp_pose: Pose
    flange_pose: Pose
    wrench: NDArray
    gripper_width: float
    grasp_status: int

    @property
    def force(self) -> NDArray:
        """Force part of the wrench (3,), N."""
        return self.wrench[:3]

    @property
    def torque(self) -> NDArray:
        """Moment part of the wrench (3,), Nm."""
        return self.wrench[3:]

    def sample(self) -> NDArray:
        """The 15-D demonstration sample ``[p, q_xyzw, f, τ, g, h]`` (thesis Eq. 3.3)."""
        return np.concatenate(
            [
                self.tcp_pose.position,
                self.tcp_pose.quaternion,
                self.wrench,
                [self.gripper_width, float(self.grasp_status)],
            ]
        )


class RobotInterface(ABC):
    """What skills and primitives may ask of a robot.

    Commands set a target that stays active until replaced; :meth:`step` advances the
    control loop by one period :attr:`dt`. A real robot would block in ``step`` for
    ``dt``; the simulation integrates physics for ``dt`` instead.
    """

    dt: float
    """Control period in seconds."""

    @abstractmethod
    def state(self) -> RobotState:
        """The current reading (the wrench averaged over the last control period)."""

    @abstractmethod
    def step(self, periods: int = 1) -> None:
        """Advance the control loop by ``periods`` control periods."""

    @abstractmethod
    def joint_limits(self) -> tuple[NDArray, NDArray]:
        """Lower and upper arm joint limits (n,), rad."""

    @abstractmethod
    def command_joint_positions(self, q: NDArray) -> None:
        """Track joint positions ``q`` (n,) with the joint position controller."""

    @abstractmethod
    def command_impedance(
        self,
        target: Pose,
        wrench: NDArray | None = None,
        stiffness: NDArray | None = None,
        damping: NDArray | None = None,
    ) -> None:
        """Cartesian impedance with wrench overlay in torque mode (thesis Eq. 7.1).

        τ = Jᵀ(K(x_d − x) + w_d − D ẋ) + g(q), with ``target`` = x_d (TCP pose),
        ``wrench`` = w_d (tool on environment, world axes, about the TCP), and diagonal
        ``stiffness`` K (6,) [N/m, Nm/rad] and ``damping`` D (6,).
        """

    @abstractmethod
    def command_gripper(self, width: float, speed: float = 0.1, force: float = 20.0) -> None:
        """Move the fingers to a normalised opening (0 closed … 1 open).

        Args:
            speed: finger speed in m/s.
            force: maximum grasping force in N.
        """
