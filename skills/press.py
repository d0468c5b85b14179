"""press: press on the top face of a frame with a desired force (thesis Fig. 5.8, Sec. 5.4.2).

P is the pressing point for the TCP: above the point (``offset_x``, ``offset_y``) of the
target's frame on its top face (its design's geometry, upright) by ``height_offset``,
raised by the distance from the TCP down to the bottom of the held artifact (the stamp's
rubber face), so that the held artifact meets the face:

=================  ===========================================================
planned_motion     collision-free to 5 cm above P, tool pointing down
cartesian_move     down towards 2 cm below P, stop on contact (fails without)
motion_force_path  hold w_d = [0, 0, -force, 0, 0, 0] (tool on environment) at P for
                   ``hold_time`` s, with 0.2 s force ramps and a soft vertical stiffness
cartesian_move     back up to 5 cm above P
=================  ===========================================================

No world-state effect. Output: ``max_force`` (largest measured ‖f‖ while pressing, N).

From one demonstration (θ = f(X), 8.1.1): the target is the artifact whose top face lies
under the TCP at the peak force (the highest one below it, the held tool in between),
the offsets put P where the teacher pressed, ``force`` is the demonstrated force level
(median ‖f‖ of the samples at 80 % of the peak or more) and ``hold_time`` how long it
stayed there, less the two force ramps.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from fof_framework.geometry import TOOL_DOWN, Pose
from fof_framework.kb import IRI, KnowledgeBase, SkillError
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import (
    SURFACE_OFFSETS,
    OutputSpec,
    ParameterSpec,
    PrimitiveOutputs,
    Skill,
    SkillDeclaration,
    SkillPlan,
)
from fof_framework.skill_support import (
    FORCE_RAMP_TIME,
    PROFILE_RATE,
    approach_and_touch_down,
    force_profile,
    half_height,
    plateau_time,
    surface_contact,
    surface_offsets,
    surface_point,
    tool_reach,
)

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration

CLEARANCE = 0.05
"""Height above the pressing point of the approach and the retreat, m."""

PRESS_STIFFNESS = (1500.0, 1500.0, 100.0, 60.0, 60.0, 60.0)
"""Impedance while pressing: soft along world z so that the wrench overlay sets the force."""


def top_face(kb: KnowledgeBase, target: IRI) -> float:
    """World z of the top face of ``target`` (its frame height when it has no design)."""
    frame = kb.world_pose(target)
    return float(frame.position[2]) + half_height(kb, kb.design_of(target))


class Press(Skill[SkillPlan]):
    """Press on the top face of a target frame with a desired force for a while."""

    declaration = SkillDeclaration(
        name="press",
        label="Press",
        comment=(
            "Approach the top face of a target from above, move down until contact and "
            "press with the desired force for the hold time (impedance control with a "
            "wrench overlay), then retreat; e.g. a stamp onto an ink pad or paper."
        ),
        kb_class="fof:PressSkill",
        kind="fof:ContactSkill",
        parameters=(
            ParameterSpec(
                "target", "fof:SpatialThing", "Target", "Frame to press on (its top face)."
            ),
            ParameterSpec(
                "force", "float", "Force", "Pressing force.", "N", required=False, default=10.0
            ),
            ParameterSpec(
                "hold_time",
                "float",
                "Hold time",
                "How long the force is held.",
                "s",
                required=False,
                default=0.5,
            ),
            ParameterSpec(
                "height_offset",
                "float",
                "Height offset",
                "Pressing point above the target's top face.",
                "m",
                required=False,
                default=0.0,
            ),
            *SURFACE_OFFSETS,
        ),
        outputs=(OutputSpec("max_force", "float", "Maximum force", "Largest ‖f‖ reached.", "N"),),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        force, hold_time = float(params["force"]), float(params["hold_time"])
        if force <= 0.0 or hold_time < 0.0:
            raise SkillError(
                f"press: force must be positive and hold_time non-negative "
                f"(got {force} N, {hold_time} s)"
            )
        target = params["target"]
        spot = surface_point(kb, target, params)
        z = top_face(kb, target) + params["height_offset"] + tool_reach(kb)
        press = np.array([spot[0], spot[1], z])
        above = press + np.array([0.0, 0.0, CLEARANCE])
        wrenches = force_profile([0.0, 0.0, -force], hold_time)
        name = kb.qname(target)
        calls = (
            *approach_and_touch_down(press, name, force, CLEARANCE),
            PrimitiveCall(
                "motion_force_path",
                {
                    "poses": [Pose(press, TOOL_DOWN)] * len(wrenches),
                    "wrenches": wrenches,
                    "rate": PROFILE_RATE,
                    "stiffness": PRESS_STIFFNESS,
                },
                "press",
            ),
            PrimitiveCall(
                "cartesian_move",
                {"target": Pose(above, TOOL_DOWN), "target_name": f"above {name}"},
                "retreat",
            ),
        )
        return SkillPlan(params=params, calls=calls)

    def effects(
        self, plan: SkillPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        return {"max_force": float(outputs["press"]["max_force"])}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """No world change (the outputs are measured); the checks of expand apply."""
        self.expand(params, kb)
        return {}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        contact = surface_contact(segment, kb, "press")
        hold = plateau_time(segment, contact.first, contact.last) - 2 * FORCE_RAMP_TIME
        return {
            "target": contact.target,
            "force": round(contact.force, 1),
            "hold_time": round(max(0.1, hold), 2),
            **surface_offsets(kb, contact.target, contact.point),
        }
