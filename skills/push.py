"""push: shift an object lying on the table over the table by its side (thesis Sec. 4.1.3).

d = (cos θ, sin θ, 0) is the push direction (θ = ``direction_deg``, a rotation about world
z). The TCP points down with the closed fingers' front face (the tool x axis) towards d,
at a third of the object's height above its bottom (at least 1.5 cm, so that the
fingertips stay clear of the table). C is the expected contact: the TCP when the finger
front touches the object's side (half the object's extent along d plus the finger
front offset before its centre):

=================  ===========================================================
close_gripper      fingers closed (nothing expected between them)
planned_motion     collision-free to 6 cm above the pre-push pose C − 3 cm · d
cartesian_move     down to the pre-push pose
cartesian_move     along d towards C + 2 cm · d, stop on contact (fails without)
cartesian_move     push on along d to C + ``distance`` · d (the object slides along)
cartesian_move     retreat: 3 cm back along −d and 5 cm up
=================  ===========================================================

Effect: the skill has no vision; the sim (the world) is the truth and the KB follows the
measurement. The pushed distance is the TCP travel along d from the contact to the end of
the push; the object's KB pose is translated by it along d, its spatial parent kept
(kb.set_pose). Output: ``pushed_distance`` (m).

From one demonstration (θ = f(X), 8.1.1): the object is the movable artifact whose side
the fingers touched first (its footprint nearest to the TCP at the first contact),
``direction_deg`` and ``distance`` the TCP travel in contact, ``speed`` that travel over
the contact time.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from fof_framework.geometry import Pose
from fof_framework.kb import IRI, KnowledgeBase, SkillError
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import (
    OutputSpec,
    ParameterizationError,
    ParameterSpec,
    PrimitiveOutputs,
    Skill,
    SkillDeclaration,
    SkillPlan,
)
from fof_framework.skill_support import (
    FINGER_FRONT,
    MIN_SIDE_TCP_HEIGHT,
    SEARCH_OVERSHOOT,
    artifact_beside,
    demonstrated_speed,
    half_extent,
    required_contact,
    tool_facing,
    vertical_extent,
)

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration

MIN_PUSH = 0.005
"""Shortest demonstrated travel in contact that is a push, m."""


START_CLEARANCE = 0.03
"""Gap between the finger front and the object's side at the pre-push pose, m."""

APPROACH_CLEARANCE = 0.06
"""Height above the pre-push pose of the planned approach, m."""

RETREAT = (0.03, 0.05)
"""Retreat back along −d and up, m."""

MAX_SEARCH_SPEED = 0.03
"""Fastest approach to the object's side, m/s (a faster touch would shove it)."""


def extent(kb: KnowledgeBase, artifact: IRI, direction: NDArray) -> tuple[float, float]:
    """``(half extent along direction, height)`` of an upright artifact from its design."""
    design = kb.design_of(artifact)
    if design is None:
        raise SkillError(f"push: {kb.qname(artifact)} has no design (unknown size)")
    geometry = kb.design(design).geometry
    if geometry.kind not in ("box", "cylinder"):
        raise SkillError(f"push: {kb.qname(artifact)} needs box or cylinder geometry")
    axes = kb.world_pose(artifact).rotation_matrix
    return half_extent(geometry, axes, direction), vertical_extent(geometry, axes)


@dataclass(frozen=True, kw_only=True)
class PushPlan(SkillPlan):
    """The unit push direction d (world) and the expected TCP contact position."""

    direction: NDArray
    expected_contact: NDArray


class Push(Skill[PushPlan]):
    """Shift an object over the table by pushing its side with the closed fingers."""

    declaration = SkillDeclaration(
        name="push",
        label="Push",
        comment=(
            "Shift an object lying on the table by its side: approach beside it, move "
            "towards it until a light contact, push on by the distance, retreat; the "
            "object's KB pose follows the measured push."
        ),
        kb_class="fof:PushSkill",
        kind="fof:ContactSkill",
        parameters=(
            ParameterSpec("object", "fof:Artifact", "Object", "The object to push."),
            ParameterSpec(
                "distance",
                "float",
                "Distance",
                "How far to push the object.",
                "m",
                required=False,
                default=0.05,
            ),
            ParameterSpec(
                "direction_deg",
                "float",
                "Direction",
                "Push direction, rotation about world z from world x.",
                "deg",
                required=False,
                default=0.0,
            ),
            ParameterSpec(
                "speed", "float", "Speed", "Pushing speed.", "m/s", required=False, default=0.03
            ),
            ParameterSpec(
                "force_threshold",
                "float",
                "Force threshold",
                "Contact force that ends the approach (a light object slides below 1 N).",
                "N",
                required=False,
                default=0.3,
            ),
        ),
        outputs=(OutputSpec("pushed_distance", "float", "Pushed distance", "Measured push.", "m"),),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> PushPlan:
        distance, speed = float(params["distance"]), float(params["speed"])
        if distance <= 0.0 or speed <= 0.0:
            raise SkillError(
                f"push: distance and speed must be positive (got {distance} m, {speed} m/s)"
            )
        artifact = params["object"]
        name = kb.qname(artifact)
        if kb.held_artifact(kb.equipped_tool()) is not None:
            raise SkillError(f"push: the gripper holds an object; it cannot push {name}")
        angle = np.radians(float(params["direction_deg"]))
        d = np.array([np.cos(angle), np.sin(angle), 0.0])
        centre = kb.world_pose(artifact).position
        half, height = extent(kb, artifact, d)
        bottom = float(centre[2]) - 0.5 * height
        z = bottom + max(height / 3.0, MIN_SIDE_TCP_HEIGHT)
        contact = np.array([centre[0], centre[1], z]) - (half + FINGER_FRONT) * d
        pre = contact - START_CLEARANCE * d
        q = tool_facing(d)
        up = np.array([0.0, 0.0, APPROACH_CLEARANCE])
        end = contact + distance * d
        back = end - RETREAT[0] * d + np.array([0.0, 0.0, RETREAT[1]])
        calls = (
            PrimitiveCall("close_gripper", {"expect_object": False}, "close"),
            PrimitiveCall(
                "planned_motion",
                {"target": Pose(pre + up, q), "target_name": f"above the side of {name}"},
                "approach",
            ),
            PrimitiveCall(
                "cartesian_move",
                {"target": Pose(pre, q), "target_name": f"beside {name}"},
                "descend",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": Pose(contact + SEARCH_OVERSHOOT * d, q),
                    "target_name": f"the side of {name}",
                    "speed": min(speed, MAX_SEARCH_SPEED),
                    "stop_on_contact": True,
                    "force_threshold": params["force_threshold"],
                },
                "contact",
            ),
            PrimitiveCall(
                "cartesian_move",
                {"target": Pose(end, q), "target_name": f"{name} pushed", "speed": speed},
                "push",
            ),
            PrimitiveCall(
                "cartesian_move", {"target": Pose(back, q), "target_name": "retreat"}, "retreat"
            ),
        )
        return PushPlan(params=params, calls=calls, direction=d, expected_contact=contact)

    def effects(
        self, plan: PushPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        artifact = plan.params["object"]
        first = outputs["contact"]["contact_pose"].position
        last = outputs["push"]["final_pose"].position
        pushed = max(0.0, float((last - first) @ plan.direction))
        parent, _ = kb.local_pose(artifact)
        world = kb.world_pose(artifact)
        moved = Pose(world.position + pushed * plan.direction, world.quaternion)
        kb.set_pose(artifact, parent, kb.world_pose(parent).inverse() @ moved)
        return {"pushed_distance": pushed}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        first, last = required_contact(segment, "push", "a push moves the object in contact")
        point = np.asarray(segment.position[first], dtype=float)
        artifact = artifact_beside(kb, point, movable=True)
        if artifact is None:
            x, y, z = point
            raise ParameterizationError(
                f"push: no movable artifact of the KB beside the first contact at ({x:.3f}, "
                f"{y:.3f}, {z:.3f}) m (within 0.05 m)"
            )
        travel = np.asarray(segment.position[last] - segment.position[first], dtype=float)
        travel[2] = 0.0
        distance = float(np.linalg.norm(travel))
        if distance < MIN_PUSH:
            raise ParameterizationError(
                f"push: the contact moved {distance * 1e3:.1f} mm; a push moves the object "
                f"at least {MIN_PUSH * 1e3:.0f} mm"
            )
        return {
            "object": artifact,
            "distance": round(distance, 4),
            "direction_deg": round(float(np.degrees(np.arctan2(travel[1], travel[0]))), 1),
            "speed": round(demonstrated_speed(segment, first, last, distance, 0.005, 0.1), 4),
        }

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """The object is shifted by the commanded ``distance`` along the push direction
        (the run measures the real one, which the output reports)."""
        plan = self.expand(params, kb)
        artifact = plan.params["object"]
        parent, _ = kb.local_pose(artifact)
        world = kb.world_pose(artifact)
        moved = Pose(
            world.position + float(plan.params["distance"]) * plan.direction, world.quaternion
        )
        kb.set_pose(artifact, parent, kb.world_pose(parent).inverse() @ moved)
        return {}
