"""turn: grasp the handle of a revolute mechanism and turn it about its joint axis.

H = the handle frame at the current KB angle (base ∘ offset along the axis ∘ rotation by
``fof:jointPosition``), G = the handle design's first grasp, R(φ) = rotation by φ about
the joint axis (world axes) through H's origin:

=================  ===========================================================
open_gripper       open fully
planned_motion     collision-free to H ∘ approach[0]
cartesian_path     H ∘ approach[1:], then the grasp pose H ∘ G
close_gripper      must end holding the handle (else: "closed on nothing")
motion_force_path  R(φ) ∘ H ∘ G for φ from 0 to ``angle`` at ``speed`` (then held for
                   HOLD_TIME s), wrenches zero, rotational stiffness TURN_STIFFNESS
open_gripper       release the handle
cartesian_path     H' ∘ departure, H' = the handle frame at the new angle
=================  ===========================================================

Fails at expansion (SkillError) when the target angle lies outside the joint limits.
Effect: ``fof:jointPosition`` ← old + ``angle``. The commanded angle is written, not a
measured one: the KB has no sensor for the joint, so a slipping grasp would go unnoticed.
Output: ``turned_angle`` (the commanded relative turn, rad).
"""

import numpy as np

from fof_framework.geometry import Pose
from fof_framework.kb import SkillError
from fof_framework.planning.collision import handle_pose
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import VELOCITY_SCALE, OutputSpec, ParameterSpec, Skill, SkillDeclaration

RATE = 100.0
"""Sampling rate of the turning path, Hz."""

HOLD_TIME = 0.3
"""Seconds the final pose is held so that the impedance controller settles."""

TURN_STIFFNESS = (2000.0, 2000.0, 2000.0, 150.0, 150.0, 150.0)
"""Impedance while turning: stiff in translation (the TCP stays on its circle) and
150 Nm/rad in rotation, i.e. about 1.3 mrad lag against a 0.2 Nm joint friction."""


def rotation_about(point: np.ndarray, axis: np.ndarray, angle: float) -> Pose:
    """Rotation by ``angle`` (rad) about the unit ``axis`` through ``point`` (world)."""
    q = np.array([*(np.sin(angle / 2) * axis), np.cos(angle / 2)])
    identity = np.array([0.0, 0.0, 0.0, 1.0])
    return Pose(point, identity) @ Pose(np.zeros(3), q) @ Pose(-point, identity)


def turning_poses(grasp: Pose, point: np.ndarray, axis: np.ndarray, angle: float, n: int):
    """``n`` TCP poses R(φ) ∘ grasp for φ evenly from 0 to ``angle``."""
    return [rotation_about(point, axis, phi) @ grasp for phi in np.linspace(0.0, angle, n)]


class Turn(Skill):
    """Grasp a mechanism's handle and turn it by a relative angle about its axis."""

    declaration = SkillDeclaration(
        name="turn",
        label="Turn",
        comment=(
            "Grasp the handle of a revolute mechanism (knob, lever, valve) with its grasp "
            "set, turn it by the given angle about the joint axis (impedance control "
            "along a rotated path), release it and depart."
        ),
        kb_class="fof:TurnSkill",
        kind="fof:ContactSkill",
        parameters=(
            ParameterSpec(
                "mechanism", "fof:RevoluteMechanism", "Mechanism", "Knob, lever or valve."
            ),
            ParameterSpec("angle", "float", "Angle", "Relative turn about the joint axis, rad."),
            ParameterSpec(
                "speed",
                "float",
                "Speed",
                "Turning speed, rad/s.",
                required=False,
                default=0.5,
            ),
            VELOCITY_SCALE,
        ),
        outputs=(
            OutputSpec("turned_angle", "float", "Turned angle", "Commanded relative turn, rad."),
        ),
    )

    def expand(self, params, kb):
        mechanism = params["mechanism"]
        angle, speed = float(params["angle"]), float(params["speed"])
        name = kb.qname(mechanism)
        if speed <= 0.0:
            raise SkillError(f"turn: speed must be positive (got {speed} rad/s)")
        info = kb.mechanism(mechanism)
        target = info.position + angle
        if not info.lower - 1e-9 <= target <= info.upper + 1e-9:
            raise SkillError(
                f"turn: turning {name} by {angle:.4f} rad from {info.position:.4f} rad would "
                f"reach {target:.4f} rad, outside its limits [{info.lower:.4f}, {info.upper:.4f}]"
            )
        grasps = kb.grasp_set(info.handle_design)
        if not grasps:
            raise SkillError(f"turn: handle design {kb.qname(info.handle_design)} has no grasp")
        grasp = grasps[0]
        handle = handle_pose(kb, mechanism)
        base = kb.world_pose(mechanism)
        axis = base.rotation_matrix @ np.asarray(info.axis, dtype=float)
        grasp_pose = handle @ grasp.pose
        n = max(2, int(np.ceil(abs(angle) / speed * RATE)) + 1)
        poses = turning_poses(grasp_pose, handle.position, axis, angle, n)
        poses += [poses[-1]] * max(1, round(HOLD_TIME * RATE))
        after = handle_pose(kb, mechanism, target)
        approach = [handle @ w for w in grasp.approach] or [grasp_pose]
        velocity = params["velocity_scale"]
        self.old_position, self.angle, self.axis = info.position, angle, axis
        self.pivot = handle.position
        handle_name = f"{name}/handle"
        return [
            PrimitiveCall("open_gripper", {}, "open"),
            PrimitiveCall(
                "planned_motion",
                {
                    "target": approach[0],
                    "target_name": f"{handle_name} approach",
                    "velocity_scale": velocity,
                },
                "approach",
            ),
            PrimitiveCall(
                "cartesian_path",
                {"poses": [*approach[1:], grasp_pose], "target_name": f"{handle_name} grasp"},
                "descend",
            ),
            PrimitiveCall("close_gripper", {"object_name": handle_name}, "grasp"),
            PrimitiveCall(
                "motion_force_path",
                {
                    "poses": poses,
                    "wrenches": np.zeros((len(poses), 6)),
                    "rate": RATE,
                    "stiffness": TURN_STIFFNESS,
                },
                "turn",
            ),
            PrimitiveCall("open_gripper", {}, "release"),
            PrimitiveCall(
                "cartesian_path",
                {
                    "poses": [after @ w for w in grasp.departure] or [after @ grasp.pose],
                    "target_name": f"{handle_name} departure",
                },
                "depart",
            ),
        ]

    def effects(self, params, kb, outputs):
        kb.set_joint_position(params["mechanism"], self.old_position + self.angle)
        return {"turned_angle": float(self.angle)}
