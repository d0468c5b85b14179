"""The simulated Franka Panda: a :class:`~fof_framework.robot.RobotInterface` on pybullet.

Frames:
    * flange = the URDF link frame of ``panda_hand`` (identical to the frame of
      ``panda_hand_joint``; pybullet's ``getLinkState`` indices 4/5). This is the wrist
      sensor origin: the moment of the wrench is taken about it.
    * TCP = flange ∘ (``tcp_offset`` along the flange z axis), 0.1034 m by default
      (the KB gripper's ``fof:tcpTransform``), between the fingertips.

Wrist wrench (thesis Eq. 3.3, f and τ): Newton–Euler over the tool, i.e. hand + both
fingers (+ the held payload body), from the contact forces the environment exerts on
it (:func:`~fof_framework.sim.world.contact_force_on_a`: normal force plus both lateral
friction forces). Contacts among hand, fingers and payload are internal and left out.
Gravity and inertia of tool and payload do not enter, so the reading is gravity- and
payload-compensated by construction. The reported value is the negation (tool on
environment), in world axes, moment about the flange origin, averaged over the physics
sub-steps of one control period (an anti-alias filter).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import pybullet as pb
from numpy.typing import ArrayLike, NDArray

from ..constants import HOLDING, MOVING, NO_OBJECT
from ..geometry import Pose, quaternion_conjugate, quaternion_multiply
from ..robot import RobotInterface, RobotState
from .world import GRAVITY, SimWorld, contact_forces

HOME = np.array([0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4])
"""Home configuration (rad), Franka's "ready" pose: TCP above the table pointing down,
fingers closing along the world y axis. It reproduces the KB's ``vw:gripper`` transform
(flange at (-0.293, 0, 1.340), TCP at (-0.293, 0, 1.2369) in the example workcell)."""

ARM_JOINTS = tuple(range(7))
"""pybullet joint indices of the seven arm joints."""

MAX_TORQUE = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
"""Joint torque limits of the Panda, Nm."""

MAX_VELOCITY = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
"""Joint velocity limits of the Panda, rad/s."""

MAX_OPENING = 0.08
"""Maximum finger opening (sum of both finger joints), m."""

DEFAULT_STIFFNESS = np.array([1500.0, 1500.0, 1500.0, 60.0, 60.0, 60.0])
"""Default Cartesian stiffness K of Eq. 7.1 [N/m ×3, Nm/rad ×3]."""

DEFAULT_DAMPING = np.array([60.0, 60.0, 60.0, 0.4, 0.4, 0.4])
"""Default Cartesian damping D of Eq. 7.1 [Ns/m ×3, Nms/rad ×3]."""

JOINT_DAMPING = 0.3
"""Joint-space damping added in torque mode (Nms/rad), suppresses null-space drift."""

_FINGER_SPEED_EPS = 2e-3  # m/s: fingers slower than this count as stopped

FINGER_COUPLING_FORCE = 50.0
"""Largest force of the gear constraint that keeps the two fingers' joints equal, N."""
_POSITION, _IMPEDANCE = "position", "impedance"


class PybulletRobot(RobotInterface):
    """The Panda of a :class:`~fof_framework.sim.world.SimWorld` behind the robot interface.

    Args:
        world: the simulated workcell; its robot body is controlled.
        dt: control period, s; must be a whole multiple of the world's time step
            (default 4 ms = 4 physics sub-steps of 1 ms).
        tcp_offset: TCP distance along the flange z axis, m (KB ``fof:tcpTransform``).
        payload_sensed: the wrist sensor is tared with the empty gripper and feels a
            held object (f_z = +m g at rest in the tool-on-environment convention;
            :meth:`payload_wrench`) — as in thesis 7.2, where a carton's weight is only
            known from the force measurements. Default ``False``: the reading leaves a
            held object's weight and inertia out.
        payload_compensated: the controller carries a held object's weight for the arm
            (the default: the robot knows what it holds). A robot that does not know
            its payload (KB ``fof:payloadCompensated false``) is built with
            ``payload_sensed=True, payload_compensated=False``; the teaching simulator
            senses and compensates (the person carries the weight).
        couple_fingers: drive the two fingers as one, like the Panda hand's gear (KB
            ``fof:coupledFingers`` of the gripper); pybullet's independent finger joints
            otherwise let a squeezed peg slide off-centre while the gripper closes.

    Attributes:
        dt: control period, s.
        substeps: physics steps per control period.
        tcp_offset: TCP distance along the flange z axis, m.
    """

    def __init__(
        self,
        world: SimWorld,
        dt: float = 4e-3,
        tcp_offset: float = 0.1034,
        *,
        payload_sensed: bool = False,
        payload_compensated: bool = True,
        couple_fingers: bool = False,
    ) -> None:
        if world.robot_id is None:
            raise ValueError("the world has no robot (the KB lacks a fof:Robot)")
        self.world = world
        self.body = world.robot_id
        self.client = world.client
        self.substeps = max(1, round(dt / world.time_step))
        if abs(self.substeps * world.time_step - dt) > 1e-9:
            raise ValueError(f"dt = {dt} is not a multiple of the time step {world.time_step}")
        self.dt = self.substeps * world.time_step
        self.tcp_offset = float(tcp_offset)
        links = world.link_index
        self.hand = links["panda_hand"]
        self.fingers = (links["panda_leftfinger"], links["panda_rightfinger"])
        self._movable = [
            j
            for j in range(pb.getNumJoints(self.body, physicsClientId=self.client))
            if pb.getJointInfo(self.body, j, physicsClientId=self.client)[2] != pb.JOINT_FIXED
        ]
        self._finger_cols = [self._movable.index(f) for f in self.fingers]
        self._tool_links = (self.hand, *self.fingers)
        info = [pb.getJointInfo(self.body, j, physicsClientId=self.client) for j in ARM_JOINTS]
        self._lower = np.array([i[8] for i in info])
        self._upper = np.array([i[9] for i in info])
        # hand inertial (COM) frame relative to the hand link frame, for Jacobians/constraints
        dyn = pb.getDynamicsInfo(self.body, self.hand, physicsClientId=self.client)
        self._hand_com_local = (dyn[3], dyn[4])
        self._mode = _POSITION
        self._q_target = HOME.copy()
        self._imp_target: Pose | None = None
        self._imp_wrench = np.zeros(6)
        self._imp_k = DEFAULT_STIFFNESS.copy()
        self._imp_d = DEFAULT_DAMPING.copy()
        self._finger_target = 0.04
        self._finger_force = 20.0
        self._finger_speed = 0.1
        self._friction_grip: int | None = None
        self._constraint: int | None = None
        self._held_link: int | None = None
        self._held: int | None = None
        self._held_mass = 0.0
        self._wrench = np.zeros(6)
        self._state: RobotState | None = None
        self._state_step = -1
        self.substep_hooks: list[Callable[[], None]] = []
        """Called before every physics sub-step."""
        self.fix_grasped_links = True
        """Fix a grasped mechanism handle to the hand (a constraint, finger contacts off)
        or, when ``False``, hold it by the fingers' friction alone (the wrist then feels
        the turning torque through the finger contacts)."""
        self._steps = 0
        self.payload_sensed = bool(payload_sensed)
        self.payload_compensated = bool(payload_compensated)
        self._payload_velocity: tuple[int, NDArray] | None = None
        if couple_fingers:
            gear = pb.createConstraint(
                self.body, self.fingers[0], self.body, self.fingers[1], pb.JOINT_GEAR,
                [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=self.client,
            )  # fmt: skip
            pb.changeConstraint(
                gear, gearRatio=-1.0, erp=0.1, maxForce=FINGER_COUPLING_FORCE,
                physicsClientId=self.client,
            )  # fmt: skip
        self.reset(HOME)

    # ------------------------------------------------------------------ setup

    def reset(self, q: ArrayLike = HOME, gripper_width: float = 1.0) -> None:
        """Set the arm joints to ``q`` (7,) and the fingers to ``gripper_width`` instantly.

        Velocities are zeroed, a held object is released, and the controller holds the
        new configuration (joint position control).
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (7,):
            raise ValueError(f"q must have 7 joint angles, got shape {q.shape}")
        self._release()
        c = self.client
        for j, v in zip(ARM_JOINTS, q, strict=True):
            pb.resetJointState(self.body, j, float(v), 0.0, physicsClientId=c)
        half = float(np.clip(gripper_width, 0.0, 1.0)) * MAX_OPENING / 2
        for f in self.fingers:
            pb.resetJointState(self.body, f, half, 0.0, physicsClientId=c)
        self._finger_target = half
        self._apply_fingers()
        self.command_joint_positions(q)
        self._wrench = self._instant_wrench()
        self._state = None

    def joint_limits(self) -> tuple[NDArray, NDArray]:
        """Lower and upper arm joint limits (7,), rad (from the URDF)."""
        return self._lower.copy(), self._upper.copy()

    # ------------------------------------------------------------------ commands

    def command_joint_positions(self, q: NDArray) -> None:
        """Track ``q`` (7,) with pybullet's position motors (torque and velocity limited).

        The fingers keep their own targets.
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (7,):
            raise ValueError(f"q must have 7 joint angles, got shape {q.shape}")
        self._mode = _POSITION
        self._q_target = np.clip(q, self._lower, self._upper)
        c = self.client
        for j in ARM_JOINTS:
            pb.setJointMotorControl2(
                self.body,
                j,
                pb.POSITION_CONTROL,
                targetPosition=float(self._q_target[j]),
                targetVelocity=0.0,
                force=float(MAX_TORQUE[j]),
                positionGain=0.1,
                velocityGain=1.0,
                maxVelocity=float(MAX_VELOCITY[j]) * 0.5,
                physicsClientId=c,
            )

    def command_impedance(
        self,
        target: Pose,
        wrench: NDArray | None = None,
        stiffness: NDArray | None = None,
        damping: NDArray | None = None,
    ) -> None:
        """Cartesian impedance with wrench overlay in torque mode (thesis Eq. 7.1).

        τ = Jᵀ(K(x_d − x) + w_d − D ẋ) + g(q) − d_j q̇, evaluated at every physics
        sub-step, with J the (6×7) TCP Jacobian, x the TCP pose (orientation error from
        quaternions), g(q) gravity + Coriolis from inverse dynamics (plus the held
        payload's weight), and a small joint damping d_j = :data:`JOINT_DAMPING`.

        Args:
            target: x_d, desired TCP pose in the world.
            wrench: w_d (6,), tool-on-environment wrench in world axes about the TCP;
                zero when ``None``.
            stiffness: K, diagonal (6,) in world axes or a full (6, 6) matrix (e.g. a
                diagonal one expressed in a tilted task frame, R K Rᵀ);
                :data:`DEFAULT_STIFFNESS` when ``None``.
            damping: D, (6,) or (6, 6) like ``stiffness``; :data:`DEFAULT_DAMPING` when
                ``None``.
        """
        self._imp_target = target
        self._imp_wrench = np.zeros(6) if wrench is None else np.asarray(wrench, dtype=float)
        self._imp_k = (
            DEFAULT_STIFFNESS.copy() if stiffness is None else np.asarray(stiffness, float)
        )
        self._imp_d = DEFAULT_DAMPING.copy() if damping is None else np.asarray(damping, float)
        if self._imp_wrench.shape != (6,):
            raise ValueError(f"wrench must have 6 components, got shape {self._imp_wrench.shape}")
        for name, arr in (("stiffness", self._imp_k), ("damping", self._imp_d)):
            if arr.shape not in ((6,), (6, 6)):
                raise ValueError(f"{name} must have shape (6,) or (6, 6), got {arr.shape}")
        if self._mode != _IMPEDANCE:
            # switch the arm's velocity motors off before torque control
            pb.setJointMotorControlArray(
                self.body,
                list(ARM_JOINTS),
                pb.VELOCITY_CONTROL,
                forces=[0.0] * 7,
                physicsClientId=self.client,
            )
            self._mode = _IMPEDANCE

    def command_gripper(self, width: float, speed: float = 0.1, force: float = 20.0) -> None:
        """Drive both finger joints to the same target, opening = ``width`` · 0.08 m.

        Opening beyond the current width releases a held object.

        Args:
            width: normalised opening, 0 closed … 1 open.
            speed: opening speed in m/s (each finger moves at half of it).
            force: maximum force per finger, N.
        """
        half = float(np.clip(width, 0.0, 1.0)) * MAX_OPENING / 2
        current = self._finger_positions().mean()
        if self._held is not None and half > current + 1e-4:
            self._release()
        if half > current + 1e-4:
            self._friction_grip = None
        self._finger_target = half
        self._finger_speed = max(float(speed), 1e-4)
        self._finger_force = max(float(force), 0.0)
        self._apply_fingers()

    def _apply_fingers(self) -> None:
        for f in self.fingers:
            pb.setJointMotorControl2(
                self.body,
                f,
                pb.POSITION_CONTROL,
                targetPosition=self._finger_target,
                force=self._finger_force,
                positionGain=0.2,
                maxVelocity=self._finger_speed / 2,
                physicsClientId=self.client,
            )

    # ------------------------------------------------------------------ stepping

    def step(self, periods: int = 1) -> None:
        """Advance by ``periods`` control periods (``substeps`` physics steps each)."""
        c = self.client
        for _ in range(periods):
            acc = np.zeros(6)
            for _ in range(self.substeps):
                if self._mode == _IMPEDANCE:
                    self._apply_impedance()
                for hook in self.substep_hooks:
                    hook()
                pb.stepSimulation(physicsClientId=c)
                acc += self._instant_wrench()
            self.world.steps += self.substeps
            self._steps += self.substeps
            self._wrench = acc / self.substeps
            self._update_grasp()
        self._state = None

    def _arm_state(self) -> tuple[list[float], list[float]]:
        states = pb.getJointStates(self.body, self._movable, physicsClientId=self.client)
        return [s[0] for s in states], [s[1] for s in states]

    def _apply_impedance(self) -> None:
        """One evaluation of Eq. 7.1 and the TORQUE_CONTROL command."""
        c = self.client
        q, dq = self._arm_state()
        ls = pb.getLinkState(
            self.body,
            self.hand,
            computeLinkVelocity=1,
            computeForwardKinematics=1,
            physicsClientId=c,
        )
        com_pos, com_orn = ls[0], ls[1]
        flange_pos, flange_orn = np.asarray(ls[4]), np.asarray(ls[5])
        r = np.array(pb.getMatrixFromQuaternion(ls[5])).reshape(3, 3)
        tcp = flange_pos + self.tcp_offset * r[:, 2]
        # TCP in the hand's COM frame (calculateJacobian wants COM-local coordinates)
        inv_pos, inv_orn = pb.invertTransform(com_pos, com_orn)
        local, _ = pb.multiplyTransforms(inv_pos, inv_orn, tcp.tolist(), [0, 0, 0, 1])
        zeros = [0.0] * len(q)
        jl, ja = pb.calculateJacobian(self.body, self.hand, local, q, dq, zeros, physicsClientId=c)
        jac = np.vstack([np.asarray(jl)[:, :7], np.asarray(ja)[:, :7]])
        dq7 = np.asarray(dq[:7])
        xdot = jac @ dq7
        target = self._imp_target
        assert target is not None
        e_pos = target.position - tcp
        qd = target.quaternion
        qe = quaternion_multiply(qd, quaternion_conjugate(flange_orn))
        if qe[3] < 0.0:
            qe = -qe
        e_rot = 2.0 * qe[:3]  # small-angle rotation vector of x_d relative to x
        e = np.concatenate([e_pos, e_rot])
        k, d = self._imp_k, self._imp_d
        spring = k @ e if k.ndim == 2 else k * e
        damper = d @ xdot if d.ndim == 2 else d * xdot
        force = spring + self._imp_wrench - damper
        tau_g = np.asarray(pb.calculateInverseDynamics(self.body, q, dq, zeros, physicsClientId=c))
        tau = jac.T @ force + tau_g[:7] - JOINT_DAMPING * dq7
        if self.payload_compensated and self._held is not None and self._held_mass > 0.0:
            pos, _ = pb.getBasePositionAndOrientation(self._held, physicsClientId=c)
            loc, _ = pb.multiplyTransforms(inv_pos, inv_orn, pos, [0, 0, 0, 1])
            jp, _ = pb.calculateJacobian(self.body, self.hand, loc, q, dq, zeros, physicsClientId=c)
            tau += np.asarray(jp)[2, :7] * (self._held_mass * 9.81)
        tau = np.clip(tau, -MAX_TORQUE, MAX_TORQUE)
        pb.setJointMotorControlArray(
            self.body, list(ARM_JOINTS), pb.TORQUE_CONTROL, forces=tau.tolist(), physicsClientId=c
        )

    def _flange(self) -> tuple[NDArray, tuple[float, ...]]:
        ls = pb.getLinkState(
            self.body, self.hand, computeForwardKinematics=1, physicsClientId=self.client
        )
        return np.asarray(ls[4]), ls[5]

    def _tool_contacts(self) -> list[tuple]:
        """Contacts of the environment with hand, fingers and payload (internal ones dropped)."""
        c = self.client
        body = self.body
        held = self._held
        out = []
        for link in self._tool_links:
            for cp in pb.getContactPoints(bodyA=body, linkIndexA=link, physicsClientId=c):
                other = cp[2]
                if other == held or (other == body and cp[4] in self._tool_links):
                    continue
                out.append(cp)
        if held is not None:
            for cp in pb.getContactPoints(bodyA=held, physicsClientId=c):
                if cp[2] == body and cp[4] in self._tool_links:
                    continue
                out.append(cp)
        return out

    def _held_link_wrench(self) -> NDArray:
        """Tool-on-handle wrench (6,) of a held mechanism link, world axes, about the flange.

        The handle is fixed to the hand by a JOINT_FIXED constraint (finger collisions off),
        so no contact sees the interaction; it is read from the constraint's applied
        forces instead (``getConstraintState``, option (a); one call per sub-step).
        Measured against known overlay wrenches on a held, locked valve knob: the first
        three numbers are the force on the hand in world axes, the last three the moment
        on the hand in the handle link's frame axes; the linear rows act at the handle's
        inertial origin shifted by the hand's inertial offset (in hand axes), which
        reproduced the commanded moment to < 0.01 Nm. The handle's weight is carried by
        its joint and does not appear. Accuracy (straight top grasp): holding still < 0.01
        N/Nm, a 10 N push reads 10.0 N. Known gap: while turning a knob held this way the
        joint's friction motor (and the constraint's axial moment) stay ~0 (0.04 Nm read
        for a 1 Nm friction), i.e. pybullet does not resist the turn; not yet resolved.
        """
        c = self.client
        assert self._constraint is not None and self._held is not None
        cs = pb.getConstraintState(self._constraint, physicsClientId=c)
        hand = pb.getLinkState(self.body, self.hand, computeForwardKinematics=1, physicsClientId=c)
        link = pb.getLinkState(
            self._held, self._held_link, computeForwardKinematics=1, physicsClientId=c
        )
        r_hand = np.array(pb.getMatrixFromQuaternion(hand[5])).reshape(3, 3)
        r_link = np.array(pb.getMatrixFromQuaternion(link[1])).reshape(3, 3)
        force = np.asarray(cs[:3])  # environment (handle) on tool, world axes
        moment = r_link @ np.asarray(cs[3:])
        point = np.asarray(link[0]) + r_hand @ np.asarray(self._hand_com_local[0])
        moment = moment + np.cross(point - np.asarray(hand[4]), force)
        return -np.concatenate([force, moment])

    def payload_wrench(self) -> NDArray:
        """The wrench a held object needs to be carried now (6,): tool on environment,
        world axes, moment about the flange; zeros when nothing is held, for a mechanism
        handle and when the sensor does not feel the payload.

        The force m (a − g) at the object's centre of mass (a from the change of its
        velocity over the last physics step, g the gravity vector) and its moment about
        the flange; the object's rotational inertia is left out. Resting on a surface
        while still held, the surface's reaction (a contact of the held body, already in
        the wrench) cancels it.
        """
        body = self._held
        if not self.payload_sensed or body is None or self._held_link is not None:
            self._payload_velocity = None
            return np.zeros(6)
        c = self.client
        position, _ = pb.getBasePositionAndOrientation(body, physicsClientId=c)
        velocity = np.asarray(pb.getBaseVelocity(body, physicsClientId=c)[0], dtype=float)
        previous = self._payload_velocity
        self._payload_velocity = (body, velocity)
        if previous is None or previous[0] != body:
            acceleration = np.zeros(3)
        else:
            acceleration = (velocity - previous[1]) / self.world.time_step
        force = self.world.mass_of(body) * (acceleration - np.array([0.0, 0.0, GRAVITY]))
        origin, _ = self._flange()
        lever = np.asarray(position, dtype=float) - origin
        return np.concatenate([force, np.cross(lever, force)])

    def _instant_wrench(self) -> NDArray:
        """Tool-on-environment wrench now (6,), world axes, moment about the flange.

        Contacts of the tool with the environment, plus, while a mechanism handle is
        held (:meth:`_held_link_wrench`), the wrench the hand exerts on it, plus the
        held payload's when the sensor feels it (:meth:`payload_wrench`).
        """
        if self.payload_sensed:
            return self._contact_wrench() + self.payload_wrench()
        return self._contact_wrench()

    def _contact_wrench(self) -> NDArray:
        contacts = self._tool_contacts()
        held = self._held_link_wrench() if self._held_link is not None else None
        if not contacts:
            return np.zeros(6) if held is None else held
        origin, _ = self._flange()
        forces, points = contact_forces(contacts)  # environment on tool
        r = points - origin
        fx, fy, fz = forces[:, 0], forces[:, 1], forces[:, 2]
        rx, ry, rz = r[:, 0], r[:, 1], r[:, 2]
        f_sum = forces.sum(axis=0)
        m_sum = np.array(
            [(ry * fz - rz * fy).sum(), (rz * fx - rx * fz).sum(), (rx * fy - ry * fx).sum()]
        )
        wrench = -np.concatenate([f_sum, m_sum])
        return wrench if held is None else wrench + held

    def measure_wrench(self) -> NDArray:
        """The instantaneous (unfiltered) tool-on-environment wrench (6,), see the module doc."""
        return self._instant_wrench()

    # ------------------------------------------------------------------ grasping

    def _finger_positions(self) -> NDArray:
        states = pb.getJointStates(self.body, list(self.fingers), physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def _grasp_candidate(self) -> int | None:
        """A body (not the robot) that both fingers press on from the inside, or ``None``."""
        target = self._grasp_target()
        return None if target is None else target[0]

    def _grasp_target(self) -> tuple[int, int] | None:
        """(body, link) that both fingers press on from the inside, or ``None``.

        Only contacts whose normal is within 60° of the closing axis (flange y) count,
        so fingertips resting on a surface are not mistaken for a grasp. The link is −1
        for a body's base, else e.g. the handle link of a revolute mechanism.
        """
        c = self.client
        _, orn = self._flange()
        axis = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 1]
        touched = []
        for f in self.fingers:
            links = {
                (cp[2], cp[4])
                for cp in pb.getContactPoints(bodyA=self.body, linkIndexA=f, physicsClientId=c)
                if cp[2] != self.body and abs(float(np.dot(cp[7], axis))) > 0.5
            }
            touched.append(links)
        common = touched[0] & touched[1]
        return min(common) if common else None

    def _grasp_status(self, finger_velocities: Sequence[float] | None = None) -> int:
        if self._held is not None:
            return HOLDING
        if not self.fix_grasped_links and self._friction_grip_holds():
            return HOLDING
        if finger_velocities is None:
            states = pb.getJointStates(self.body, list(self.fingers), physicsClientId=self.client)
            finger_velocities = [s[1] for s in states]
        if max(abs(v) for v in finger_velocities) > _FINGER_SPEED_EPS:
            return MOVING
        return HOLDING if self._grasp_candidate() is not None else NO_OBJECT

    def _friction_grip_holds(self) -> bool:
        """Whether a handle is held by the fingers' friction alone.

        Like a real gripper's grasp state, the grip latches once the closing fingers stop
        on a body, and holds until the gripper is commanded open or no finger touches that
        body any more (it slipped out). While a handle turns, the finger contacts tilt and
        jitter, so the per-step grasp test alone would drop the status for single samples.
        """
        target = self._grasp_target() if self._fingers_blocked() else None
        if target is not None:
            self._friction_grip = target[0]
        elif self._friction_grip is not None and not self._fingers_touch(self._friction_grip):
            self._friction_grip = None
        return self._friction_grip is not None

    def _fingers_touch(self, body: int) -> bool:
        return any(
            pb.getContactPoints(
                bodyA=self.body, bodyB=body, linkIndexA=f, physicsClientId=self.client
            )
            for f in self.fingers
        )

    def _fingers_blocked(self) -> bool:
        """Whether the fingers are commanded closed but stopped short of their target."""
        return self._finger_target < self._finger_positions().min() - 1e-4

    def _update_grasp(self) -> None:
        """Fix a grasped dynamic body to the hand once the closing fingers stop on it."""
        if self._held is not None:
            return
        states = pb.getJointStates(self.body, list(self.fingers), physicsClientId=self.client)
        if max(abs(s[1]) for s in states) > _FINGER_SPEED_EPS:
            return
        if not self._fingers_blocked():
            return
        target = self._grasp_target()
        if target is None:
            return
        body, link = target
        if link < 0 and self.world.is_static(body):
            return
        if link >= 0 and self.world.link_mass(body, link) <= 0.0:
            return  # a static link: fixing the hand to it would freeze the arm
        if link >= 0 and not self.fix_grasped_links:
            return
        self._attach(body, link)

    def _attach(self, body: int, link: int = -1) -> None:
        """Fix ``body`` (its base, or its movable ``link``, e.g. a mechanism's handle)."""
        c = self.client
        ls = pb.getLinkState(self.body, self.hand, computeForwardKinematics=1, physicsClientId=c)
        inv_pos, inv_orn = pb.invertTransform(ls[0], ls[1])
        if link < 0:
            pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=c)
        else:  # the link's inertial frame (the child frame of a constraint on a link)
            link_state = pb.getLinkState(body, link, computeForwardKinematics=1, physicsClientId=c)
            pos, orn = link_state[0], link_state[1]
        rel_pos, rel_orn = pb.multiplyTransforms(inv_pos, inv_orn, pos, orn)
        self._constraint = pb.createConstraint(
            self.body,
            self.hand,
            body,
            link,
            pb.JOINT_FIXED,
            [0.0, 0.0, 0.0],
            rel_pos,
            [0.0, 0.0, 0.0],
            rel_orn,
            [0.0, 0.0, 0.0, 1.0],
            physicsClientId=c,
        )
        pb.changeConstraint(self._constraint, maxForce=500.0, physicsClientId=c)
        self._held = body
        # a mechanism carries its own handle: no payload gravity compensation for a link
        self._held_mass = self.world.mass_of(body) if link < 0 else 0.0
        if link >= 0:
            # The constraint now carries the link; the squeezing fingers' contacts on a
            # jointed link would add spurious torque about its joint (measured: a 90° turn
            # of a frictionless knob overshot by 40°), so they are off until release.
            self._held_link = link
            self._set_finger_collision(body, link, False)

    def hold(self, body: int, width: float, force: float = 40.0) -> None:
        """Put ``body`` into the closed hand at once (a person handing the robot a tool).

        The fingers are reset to ``width`` (normalised opening, where they touch the
        body), keep squeezing with ``force`` per finger, and the body is fixed to the hand
        at its current pose relative to the flange; its weight is compensated like any
        grasped payload. Place the body between the fingers first.
        """
        self._release()
        half = float(np.clip(width, 0.0, 1.0)) * MAX_OPENING / 2
        for f in self.fingers:
            pb.resetJointState(self.body, f, half, 0.0, physicsClientId=self.client)
        self._finger_target = max(half - 0.002, 0.0)
        self._finger_force = float(force)
        self._apply_fingers()
        self._attach(body)
        self._state = None

    def _set_finger_collision(self, body: int, link: int, enabled: bool) -> None:
        for finger in self.fingers:
            pb.setCollisionFilterPair(
                self.body, body, finger, link, int(enabled), physicsClientId=self.client
            )

    def _release(self) -> None:
        if self._constraint is not None:
            pb.removeConstraint(self._constraint, physicsClientId=self.client)
        if self._held is not None and self._held_link is not None:
            self._set_finger_collision(self._held, self._held_link, True)
        self._held_link = None
        self._constraint = None
        self._held = None
        self._held_mass = 0.0
        self._friction_grip = None

    def held_body(self) -> int | None:
        """Body id of the object fixed to the hand, or ``None``."""
        return self._held

    # ------------------------------------------------------------------ state

    @property
    def time(self) -> float:
        """Seconds of simulated control since this robot was created."""
        return self._steps * self.world.time_step

    def flange_pose(self) -> Pose:
        """Pose of the flange (``panda_hand`` link frame) in the world."""
        pos, orn = self._flange()
        q = np.asarray(orn)
        return Pose(pos, q / math.sqrt(float(q @ q)))

    def tcp_pose(self) -> Pose:
        """Pose of the TCP (flange ∘ ``tcp_offset`` along z) in the world."""
        return self.flange_pose() @ Pose(
            np.array([0.0, 0.0, self.tcp_offset]), np.array([0.0, 0.0, 0.0, 1.0])
        )

    def state(self) -> RobotState:
        """The current reading (thesis Eq. 3.3); cached until the physics steps or a reset.

        ``wrench`` is the average over the sub-steps of the last control period.
        """
        if self._state is not None and self._state_step == self.world.steps:
            return self._state
        c = self.client
        states = pb.getJointStates(self.body, self._movable, physicsClientId=c)
        q = np.array([s[0] for s in states])
        dq = np.array([s[1] for s in states])
        ls = pb.getLinkState(self.body, self.hand, computeForwardKinematics=1, physicsClientId=c)
        quat = np.asarray(ls[5])
        quat /= math.sqrt(float(quat @ quat))
        pos = np.asarray(ls[4])
        z_axis = np.asarray(pb.getMatrixFromQuaternion(ls[5]))[[2, 5, 8]]
        flange = Pose(pos, quat)
        tcp = Pose(pos + self.tcp_offset * z_axis, quat)
        width = float(q[self._finger_cols].sum() / MAX_OPENING)
        self._state = RobotState(
            time=self.time,
            joint_positions=q[:7],
            joint_velocities=dq[:7],
            tcp_pose=tcp,
            flange_pose=flange,
            wrench=self._wrench.copy(),
            gripper_width=min(max(width, 0.0), 1.0),
            grasp_status=self._grasp_status(dq[self._finger_cols].tolist()),
        )
        self._state_step = self.world.steps
        return self._state

    def move_tcp(
        self,
        target: Pose,
        duration: float = 1.0,
        settle: float = 0.2,
        wrench: NDArray | None = None,
        stiffness: NDArray | None = None,
        damping: NDArray | None = None,
    ) -> None:
        """Convenience for tests and scripts: move the TCP to ``target`` by impedance control.

        The impedance target (Eq. 7.1) slides on a straight line from the current TCP
        position to ``target`` in ``duration`` s (orientation: the target's throughout),
        then is held for ``settle`` s.
        """
        start = self.state().tcp_pose.position.copy()
        n = max(1, round(duration / self.dt))
        for i in range(1, n + 1):
            a = i / n
            s = a * a * (3.0 - 2.0 * a)  # smoothstep
            pose = Pose(start + s * (target.position - start), target.quaternion)
            self.command_impedance(pose, wrench, stiffness, damping)
            self.step()
        self.step(max(0, round(settle / self.dt)))
