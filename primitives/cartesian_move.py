"""<cartesian_move>: linear TCP motion by impedance control, optionally until contact.

The thesis' exploration primitive (8.2.1): the impedance set point (Eq. 7.1) slides on a
straight line from the current TCP pose to the target at a constant speed, one set point
per control tick; with ``stop_on_contact`` the motion ends at the first tick whose wrist
wrench exceeds a force or torque threshold (thesis: 5 N, 2 Nm).
"""

from __future__ import annotations

import numpy as np

from fof_framework.constants import FORCE_THRESHOLD, TORQUE_THRESHOLD
from fof_framework.geometry import Pose, slerp
from fof_framework.primitive import Primitive, Status, Target

SETTLE_TIME = 1.5
"""Seconds the TCP may take after the set point arrived to come within the tolerance."""

CONTACT_SETTLE_TIME = 0.2
"""Seconds a contact may still be detected after the set point arrived (stop_on_contact)."""

TOLERANCE = 0.004
"""Position error (m) at which the target counts as reached."""

RAMP_TIME = 0.15
"""Seconds of acceleration and deceleration of the set point (smooth start and stop)."""


class CartesianMove(Primitive):
    """Move the TCP on a straight line to ``target`` with the Cartesian impedance controller.

    The set point moves at ``speed`` (with short smooth ramps); orientation is slerped from
    the start to the target orientation. On contact (‖f‖ > ``force_threshold`` or
    ‖τ‖ > ``torque_threshold``) the motion stops: the set point is put at the TCP pose
    of the first contact and held, and the primitive succeeds. With ``stop_on_contact``
    reaching the target without contact is a failure ("no contact along the path to
    <target_name>"); without it, contacts are ignored and the primitive succeeds once the
    TCP is within 4 mm of the target. Afterwards the controller holds the final set
    point (impedance mode), so the robot stays put until the next primitive commands it.

    Args:
        target: TCP pose, in the world or relative to a KB frame (resolved at the start).
        target_name: named in errors.
        speed: set point speed, m/s.
        stop_on_contact: stop and succeed at the first contact; fail without one.
        force_threshold: contact force threshold, N.
        torque_threshold: contact torque threshold, Nm.

    Outputs:
        contact_pose: TCP pose at the first contact (``None`` without contact);
        contact_wrench: the wrench (6,) measured then; final_pose: TCP pose at the end.
    """

    name = "cartesian_move"
    reads = ("robot TCP pose", "wrist wrench")
    writes = ("impedance set point",)
    timeout = 60.0

    def __init__(
        self,
        target: Target,
        target_name: str = "target",
        speed: float = 0.05,
        stop_on_contact: bool = False,
        force_threshold: float = FORCE_THRESHOLD,
        torque_threshold: float = TORQUE_THRESHOLD,
    ) -> None:
        super().__init__(
            target=target,
            target_name=target_name,
            speed=speed,
            stop_on_contact=stop_on_contact,
            force_threshold=force_threshold,
            torque_threshold=torque_threshold,
        )
        if speed <= 0.0:
            raise ValueError(f"cartesian_move: speed must be positive, got {speed}")
        self._start: Pose | None = None
        self._target: Pose | None = None
        self._duration = self._cruise = self._ramp = 0.0
        self._elapsed = 0.0
        self._hold: Pose | None = None

    def initialise(self) -> None:
        self._start = self.robot.state().tcp_pose
        self._target = self.resolve(self.params["target"])
        distance = float(np.linalg.norm(self._target.position - self._start.position))
        self._cruise = distance / self.params["speed"]
        self._ramp = min(RAMP_TIME, self._cruise)
        self._duration = self._cruise + self._ramp
        self.outputs["contact_pose"] = None
        self.outputs["contact_wrench"] = None

    def _set_point(self, t: float) -> Pose:
        """Set point at time ``t``: constant speed with linear ramps of RAMP_TIME."""
        assert self._start is not None and self._target is not None
        target, total, ramp, cruise = self._target, self._duration, self._ramp, self._cruise
        if cruise <= 0.0:
            return target
        t = min(max(t, 0.0), total)
        # velocity profile: ramp up over `ramp`, cruise, ramp down over `ramp`;
        # the area equals cruise * v, so s = travelled / (cruise * v) ∈ [0, 1]
        if t < ramp:
            travelled = 0.5 * t * t / ramp
        elif t <= total - ramp:
            travelled = 0.5 * ramp + (t - ramp)
        else:
            rest = total - t
            travelled = cruise - 0.5 * rest * rest / ramp
        s = min(max(travelled / cruise, 0.0), 1.0)
        position = self._start.position + s * (target.position - self._start.position)
        return Pose(position, slerp(self._start.quaternion, target.quaternion, s))

    def _in_contact(self, wrench: np.ndarray) -> bool:
        return bool(
            np.linalg.norm(wrench[:3]) > self.params["force_threshold"]
            or np.linalg.norm(wrench[3:]) > self.params["torque_threshold"]
        )

    def update(self) -> Status:
        state = self.robot.state()
        if self._hold is not None:  # already stopped (not reached: update ends on stop)
            self.robot.command_impedance(self._hold)
            return Status.SUCCESS
        if self.params["stop_on_contact"] and self._in_contact(state.wrench):
            self._hold = state.tcp_pose
            self.outputs["contact_pose"] = state.tcp_pose
            self.outputs["contact_wrench"] = np.asarray(state.wrench, dtype=float).copy()
            self.outputs["final_pose"] = state.tcp_pose
            self.robot.command_impedance(self._hold)
            return Status.SUCCESS
        self._elapsed += self.robot.dt
        set_point = self._set_point(self._elapsed)
        self.robot.command_impedance(set_point)
        if self._elapsed < self._duration:
            return Status.RUNNING
        after = self._elapsed - self._duration
        name = self.params["target_name"]
        if self.params["stop_on_contact"]:
            if after < CONTACT_SETTLE_TIME:
                return Status.RUNNING
            return self.fail(f"no contact along the path to {name}")
        assert self._target is not None
        error = float(np.linalg.norm(self._target.position - state.tcp_pose.position))
        if error <= TOLERANCE:
            self.outputs["final_pose"] = state.tcp_pose
            return Status.SUCCESS
        if after > SETTLE_TIME:
            return self.fail(
                f"did not reach {name}: TCP {1000 * error:.1f} mm away after "
                f"{SETTLE_TIME} s (blocked by contact?)"
            )
        return Status.RUNNING

    def terminate(self, status: Status) -> None:
        # leave the robot holding where it is (the impedance set point stays active)
        if status is not Status.SUCCESS and hasattr(self, "robot"):
            self.robot.command_impedance(self.robot.state().tcp_pose)


__all__ = ["CartesianMove"]
