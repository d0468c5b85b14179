"""contour: follow a side face of a box keeping a force normal to it (thesis Sec. 4.1.3).

``edge`` names the vertical side face of the target's box geometry (its frame's ±x or ±y
side); n is its outward normal and t the tangent (the box's y axis for ±x, x for ±y). The
TCP points down with the closed fingers' front (the tool x axis) along −n, beside the
face at its mid-height, but at least 1.5 cm above the box's bottom so that the fingertips
stay clear of the table. S and E lie 1.5 cm inside the face's ends, the finger front on
the face:

=================  ===========================================================
close_gripper      fingers closed (nothing expected between them)
planned_motion     collision-free to 6 cm above S + 3 cm · n
cartesian_move     down to S + 3 cm · n
cartesian_move     along −n towards S − 1 cm · n, stop on contact (fails without)
motion_force_path  w_d = −force · n (tool on environment, into the face): 0.2 s ramp
                   at S, follow the face S → E at ``speed``, 0.2 s ramp down at E; soft
                   along the world axis nearest to n
cartesian_move     retreat: 3 cm out along n and 5 cm up
=================  ===========================================================

This is a contour along a known straight edge: the path comes from the KB geometry, the
force normal to it is held by the impedance controller's wrench overlay. No world-state
effect. Output: ``max_force`` (largest ‖f‖ while following, N).

From one demonstration (θ = f(X), 8.1.1): the target is the box artifact whose side the
fingers touched first (its footprint nearest to the TCP at the first contact), the edge
the face of it the TCP was outside of, ``force`` the demonstrated force level and
``speed`` the path length in contact over the contact time.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from fof_framework.geometry import Pose
from fof_framework.kb import KnowledgeBase, SkillError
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
    FINGERTIP_REACH,
    MIN_SIDE_TCP_HEIGHT,
    PROFILE_RATE,
    SEARCH_SPEED,
    artifact_beside,
    demonstrated_speed,
    force_level,
    force_path,
    required_contact,
    tool_facing,
)

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration


EDGES = {"+x": (0, 1.0), "-x": (0, -1.0), "+y": (1, 1.0), "-y": (1, -1.0)}
"""Edge name → (box axis of the face normal, sign)."""

END_MARGIN = 0.015
"""Distance of the start and end of the path from the face's ends, m."""

STANDOFF = 0.03
"""Distance from the face of the approach and the retreat, m."""

APPROACH_CLEARANCE = 0.06
"""Height above the standoff pose of the planned approach, m."""

SOFT = 50.0
"""Stiffness along the normal, N/m: the wrench overlay sets the force."""


class Contour(Skill[SkillPlan]):
    """Follow a vertical side face of a box keeping a horizontal force normal to it."""

    declaration = SkillDeclaration(
        name="contour",
        label="Contour",
        comment=(
            "Follow a side face of a box-shaped target from one end to the other while "
            "pressing against it with a force normal to the face (impedance control with "
            "a wrench overlay); the path comes from the target's KB geometry."
        ),
        kb_class="fof:ContourSkill",
        kind="fof:ContactSkill",
        parameters=(
            ParameterSpec("target", "fof:Artifact", "Target", "Box-shaped artifact to follow."),
            ParameterSpec(
                "edge",
                "str",
                "Edge",
                "Side face of the target's frame: '+x', '-x', '+y' or '-y'.",
                required=False,
                default="-x",
            ),
            ParameterSpec(
                "force", "float", "Force", "Normal force.", "N", required=False, default=5.0
            ),
            ParameterSpec(
                "speed", "float", "Speed", "Following speed.", "m/s", required=False, default=0.03
            ),
        ),
        outputs=(OutputSpec("max_force", "float", "Maximum force", "Largest ‖f‖.", "N"),),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        target, edge = params["target"], str(params["edge"])
        name = kb.qname(target)
        force, speed = float(params["force"]), float(params["speed"])
        if force <= 0.0 or speed <= 0.0:
            raise SkillError(f"contour: force and speed must be positive (got {force}, {speed})")
        if edge not in EDGES:
            raise SkillError(f"contour: edge must be one of {', '.join(EDGES)}, got {edge!r}")
        design = kb.design_of(target)
        geometry = None if design is None else kb.design(design).geometry
        if geometry is None or geometry.kind != "box":
            raise SkillError(f"contour: {name} needs box geometry")
        if kb.held_artifact(kb.equipped_tool()) is not None:
            raise SkillError(f"contour: the gripper holds an object; it cannot follow {name}")
        size = np.array([float(v) for v in geometry.size])
        frame = kb.world_pose(target)
        axes = frame.rotation_matrix
        if abs(float(axes[2, 2])) < 0.99:
            raise SkillError(f"contour: {name} is not upright; its side faces are not vertical")
        axis, sign = EDGES[edge]
        other = 1 - axis
        normal = sign * axes[:, axis]
        normal[2] = 0.0
        normal /= np.linalg.norm(normal)
        tangent = axes[:, other].copy()
        tangent[2] = 0.0
        tangent /= np.linalg.norm(tangent)
        half_length = 0.5 * size[other] - END_MARGIN
        if half_length <= 0.0:
            raise SkillError(f"contour: the {edge} face of {name} is too short to follow")
        bottom = float(frame.position[2]) - 0.5 * size[2]
        z = bottom + max(0.5 * size[2], MIN_SIDE_TCP_HEIGHT)
        if z >= bottom + size[2]:
            raise SkillError(
                f"contour: {name} is {size[2]:.3f} m high; the fingers cannot touch its side "
                f"above the {MIN_SIDE_TCP_HEIGHT - FINGERTIP_REACH:.3f} m fingertip clearance"
            )
        face = frame.position + 0.5 * size[axis] * normal
        face = np.array([face[0], face[1], z]) + FINGER_FRONT * normal
        start, end = face - half_length * tangent, face + half_length * tangent
        q = tool_facing(-normal)
        out = STANDOFF * normal
        up = np.array([0.0, 0.0, APPROACH_CLEARANCE])
        stiffness = [1500.0, 1500.0, 1500.0, 150.0, 150.0, 150.0]
        stiffness[int(np.argmax(np.abs(normal[:2])))] = SOFT
        follow = force_path(start, end, -force * normal, speed, q)
        calls = (
            PrimitiveCall("close_gripper", {"expect_object": False}, "close"),
            PrimitiveCall(
                "planned_motion",
                {"target": Pose(start + out + up, q), "target_name": f"beside {name} {edge}"},
                "approach",
            ),
            PrimitiveCall(
                "cartesian_move",
                {"target": Pose(start + out, q), "target_name": f"beside {name} {edge}"},
                "descend",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": Pose(start - 0.01 * normal, q),
                    "target_name": f"the {edge} face of {name}",
                    "speed": SEARCH_SPEED,
                    "stop_on_contact": True,
                    "force_threshold": min(2.0, 0.5 * force),
                },
                "contact",
            ),
            PrimitiveCall(
                "motion_force_path",
                {
                    "poses": follow.poses,
                    "wrenches": follow.wrenches,
                    "rate": PROFILE_RATE,
                    "stiffness": stiffness,
                },
                "follow",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": Pose(end + out + np.array([0.0, 0.0, 0.05]), q),
                    "target_name": "retreat",
                },
                "retreat",
            ),
        )
        return SkillPlan(params=params, calls=calls)

    def effects(
        self, plan: SkillPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        return {"max_force": float(outputs["follow"]["max_force"])}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        first, last = required_contact(segment, "contour", "a contour follows an edge in contact")
        point = np.asarray(segment.position[first], dtype=float)
        target = artifact_beside(kb, point)
        design = None if target is None else kb.design_of(target)
        if target is None or design is None or kb.design(design).geometry.kind != "box":
            x, y, z = point
            raise ParameterizationError(
                f"contour: no box artifact of the KB beside the first contact at ({x:.3f}, "
                f"{y:.3f}, {z:.3f}) m (within 0.05 m): a contour follows a box's side"
            )
        size = np.asarray(kb.design(design).geometry.size, dtype=float)
        local = (kb.world_pose(target).inverse() @ Pose(point, segment.quaternion[first])).position
        axis = int(np.argmax(np.abs(local[:2]) - 0.5 * size[:2]))
        edge = f"{'+' if local[axis] > 0 else '-'}{'xy'[axis]}"
        path = np.diff(segment.position[first : last + 1], axis=0)
        length = float(np.linalg.norm(path, axis=1).sum())
        return {
            "target": target,
            "edge": edge,
            "force": round(force_level(segment, first, last), 1),
            "speed": round(demonstrated_speed(segment, first, last, length, 0.005, 0.2), 4),
        }

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """No world change (the outputs are measured); the checks of expand apply."""
        self.expand(params, kb)
        return {}
