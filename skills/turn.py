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

From one demonstration (θ = f(X), 8.1.1): the mechanism is the one whose handle is
nearest to the TCP at the first contact (within :data:`MAX_HANDLE_DISTANCE`), ``angle``
the TCP's rotation about the mechanism's axis from the first to the last sample in
contact, ``speed`` that angle over the contact time.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from fof_framework.geometry import Pose, matrix_from_quaternion
from fof_framework.kb import KnowledgeBase, SkillError
from fof_framework.primitive import FramePose, PrimitiveCall
from fof_framework.skill import (
    VELOCITY_SCALE,
    OutputSpec,
    ParameterizationError,
    ParameterSpec,
    PrimitiveOutputs,
    Skill,
    SkillDeclaration,
    SkillPlan,
)
from fof_framework.skill_support import PROFILE_RATE, demonstrated_speed, required_contact

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration

MAX_HANDLE_DISTANCE = 0.05
"""Largest distance of the first contact from a handle for a turn of its mechanism, m."""

MIN_TURN = 0.05
"""Smallest demonstrated rotation that is a turn, rad (3°)."""


HOLD_TIME = 0.3
"""Seconds the final pose is held so that the impedance controller settles."""

TURN_STIFFNESS = (2000.0, 2000.0, 2000.0, 150.0, 150.0, 150.0)
"""Impedance while turning: stiff in translation (the TCP stays on its circle) and
150 Nm/rad in rotation, i.e. about 1.3 mrad lag against a 0.2 Nm joint friction."""


@dataclass(frozen=True, kw_only=True)
class TurnPlan(SkillPlan):
    """The mechanism's angle before the turn and the commanded relative angle (rad)."""

    old_position: float
    angle: float


def rotation_about(point: NDArray, axis: NDArray, angle: float) -> Pose:
    """Rotation by ``angle`` (rad) about the unit ``axis`` through ``point`` (world)."""
    q = np.array([*(np.sin(angle / 2) * axis), np.cos(angle / 2)])
    identity = np.array([0.0, 0.0, 0.0, 1.0])
    return Pose(point, identity) @ Pose(np.zeros(3), q) @ Pose(-point, identity)


def turning_poses(grasp: Pose, point: NDArray, axis: NDArray, angle: float, n: int) -> list[Pose]:
    """``n`` TCP poses R(φ) ∘ grasp for φ evenly from 0 to ``angle``."""
    return [rotation_about(point, axis, phi) @ grasp for phi in np.linspace(0.0, angle, n)]


class Turn(Skill[TurnPlan]):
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
            ParameterSpec("angle", "float", "Angle", "Relative turn about the joint axis.", "rad"),
            ParameterSpec(
                "speed",
                "float",
                "Speed",
                "Turning speed.",
                "rad/s",
                required=False,
                default=0.5,
            ),
            VELOCITY_SCALE,
        ),
        outputs=(
            OutputSpec("turned_angle", "float", "Turned angle", "Commanded relative turn.", "rad"),
        ),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> TurnPlan:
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
        handle = kb.handle_pose(mechanism)
        base = kb.world_pose(mechanism)
        axis = base.rotation_matrix @ np.asarray(info.axis, dtype=float)
        grasp_pose = handle @ grasp.pose
        n = max(2, int(np.ceil(abs(angle) / speed * PROFILE_RATE)) + 1)
        poses = turning_poses(grasp_pose, handle.position, axis, angle, n)
        poses += [poses[-1]] * max(1, round(HOLD_TIME * PROFILE_RATE))
        # The handle frames before and after the turn, relative to the mechanism's frame,
        # so that the grasp and departure paths name the KB frame they hang on.
        handle_now = base.inverse() @ handle
        handle_after = base.inverse() @ kb.handle_pose(mechanism, target)

        def on_handle(handle_frame: Pose, ways: Sequence[Pose], what: str) -> list[FramePose]:
            return [
                FramePose(mechanism, handle_frame @ w, f"handle {what} {i}")
                for i, w in enumerate(ways)
            ]

        grasp_target = FramePose(mechanism, handle_now @ grasp.pose, "handle grasp")
        approach = on_handle(handle_now, grasp.approach, "approach") or [grasp_target]
        departure = on_handle(handle_after, grasp.departure, "departure") or [
            FramePose(mechanism, handle_after @ grasp.pose, "handle grasp after the turn")
        ]
        handle_name = f"{name}/handle"
        calls = (
            PrimitiveCall("open_gripper", {}, "open"),
            PrimitiveCall(
                "planned_motion",
                {
                    "target": approach[0],
                    "target_name": f"{handle_name} approach",
                    "velocity_scale": params["velocity_scale"],
                },
                "approach",
            ),
            PrimitiveCall(
                "cartesian_path",
                {"poses": [*approach[1:], grasp_target], "target_name": f"{handle_name} grasp"},
                "descend",
            ),
            PrimitiveCall("close_gripper", {"object_name": handle_name}, "grasp"),
            PrimitiveCall(
                "motion_force_path",
                {
                    "poses": poses,
                    "wrenches": np.zeros((len(poses), 6)),
                    "rate": PROFILE_RATE,
                    "stiffness": TURN_STIFFNESS,
                },
                "turn",
            ),
            PrimitiveCall("open_gripper", {}, "release"),
            PrimitiveCall(
                "cartesian_path",
                {"poses": departure, "target_name": f"{handle_name} departure"},
                "depart",
            ),
        )
        return TurnPlan(params=params, calls=calls, old_position=info.position, angle=angle)

    def effects(
        self, plan: TurnPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        kb.set_joint_position(plan.params["mechanism"], plan.old_position + plan.angle)
        return {"turned_angle": float(plan.angle)}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        first, last = required_contact(segment, "turn", "a turn holds the handle in contact")
        point = np.asarray(segment.position[first], dtype=float)
        nearest: tuple[float, Any] = (float("inf"), None)
        for mechanism in kb.instances_of("fof:RevoluteMechanism"):
            distance = float(np.linalg.norm(kb.handle_pose(mechanism).position - point))
            nearest = min(nearest, (distance, mechanism), key=lambda n: n[0])
        if nearest[1] is None or nearest[0] > MAX_HANDLE_DISTANCE:
            raise ParameterizationError(
                f"turn: no revolute mechanism of the KB has its handle within "
                f"{MAX_HANDLE_DISTANCE} m of the first contact"
            )
        mechanism = nearest[1]
        info = kb.mechanism(mechanism)
        axis = kb.world_pose(mechanism).rotation_matrix @ np.asarray(info.axis, dtype=float)
        start = matrix_from_quaternion(segment.quaternion[first])
        end = matrix_from_quaternion(segment.quaternion[last])
        turned = end @ start.T
        sine = 0.5 * np.array(
            [turned[2, 1] - turned[1, 2], turned[0, 2] - turned[2, 0], turned[1, 0] - turned[0, 1]]
        )
        angle = float(np.arctan2(sine @ axis, 0.5 * (np.trace(turned) - 1.0)))
        if abs(angle) < MIN_TURN:
            raise ParameterizationError(
                f"turn: the TCP turned {np.degrees(angle):.1f}° about the axis of "
                f"{kb.qname(mechanism)}; a turn needs at least {np.degrees(MIN_TURN):.0f}°"
            )
        return {
            "mechanism": mechanism,
            "angle": round(angle, 4),
            "speed": round(demonstrated_speed(segment, first, last, abs(angle), 0.1, 2.0), 3),
        }

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """The joint ends at the commanded angle (the effects write the commanded one too)."""
        return self.effects(self.expand(params, kb), kb, {})
