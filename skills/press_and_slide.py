"""press_and_slide: keep a normal force while sliding along a surface (thesis Sec. 4.1.3).

The slide is a straight line of ``length`` on the top face of ``target`` (its design's
geometry, upright), centred on the point (``offset_x``, ``offset_y``) of the target's
frame, in the direction ``direction_deg`` measured in the target's x-y plane from its x
axis. S and E are its start and end for the
TCP, raised by the distance from the TCP down to the bottom of a held artifact (as press)
or, with nothing held, by the reach of the closed fingertips below the TCP (1 cm):

=================  ===========================================================
close_gripper      fingers closed (only when nothing is held; they slide on their tips)
planned_motion     collision-free to 5 cm above S, tool pointing down
cartesian_move     down towards 2 cm below S, stop on contact (fails without)
motion_force_path  w_d = [0, 0, -force, 0, 0, 0] (tool on environment): 0.2 s force ramp
                   at S, slide S → E at ``speed``, 0.2 s ramp down at E; soft along z
cartesian_move     probe: down towards 1 cm below E, stop on contact — checks that the
                   tool is still on the surface and measures where the slide ended
cartesian_move     back up to 5 cm above E
=================  ===========================================================

No world-state effect. Outputs: ``max_force`` (largest ‖f‖ while sliding, N) and
``slide_length`` (TCP travel along the slide direction from the first contact at S to the
contact at the end probe, m; the probe fails when the tool lost the surface at E).

From one demonstration (θ = f(X), 8.1.1): the target is the artifact under the contact
(as press), the line runs from the first to the last sample in contact — its centre as
offsets and its direction in the target's frame, so the stroke moves with the target —,
``force`` is the demonstrated force level and ``speed`` the length over the contact time.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from fof_framework.geometry import TOOL_DOWN, Pose
from fof_framework.kb import KnowledgeBase, SkillError
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import (
    SURFACE_OFFSETS,
    OutputSpec,
    ParameterizationError,
    ParameterSpec,
    PrimitiveOutputs,
    Skill,
    SkillDeclaration,
    SkillPlan,
)
from fof_framework.skill_support import (
    FINGERTIP_REACH,
    PROFILE_RATE,
    SEARCH_SPEED,
    approach_and_touch_down,
    demonstrated_speed,
    force_path,
    half_height,
    surface_contact,
    surface_offsets,
    surface_point,
    tool_reach,
)

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration

MIN_SLIDE = 0.01
"""Shortest demonstrated stroke that is a slide, m (a shorter one is a press)."""

CLEARANCE = 0.05
"""Height above the slide of the approach and the retreat, m."""

PROBE_DEPTH = 0.01
"""How far below the surface the end probe may go, m."""

PROBE_THRESHOLD = 0.3
"""Contact force of the end probe, N (the force was ramped down; a light touch)."""

SLIDE_STIFFNESS = (1500.0, 1500.0, 100.0, 150.0, 150.0, 150.0)
"""Impedance while sliding: soft along world z so that the wrench overlay sets the force;
stiffer in rotation than the default (60 Nm/rad), which lets the fingers stick-slip."""


@dataclass(frozen=True, kw_only=True)
class SlidePlan(SkillPlan):
    """The slide's start and end for the TCP and its unit direction (world)."""

    start: NDArray
    end: NDArray
    direction: NDArray


class PressAndSlide(Skill[SlidePlan]):
    """Press on a surface with a normal force and slide along a straight line on it."""

    declaration = SkillDeclaration(
        name="press_and_slide",
        label="Press and slide",
        comment=(
            "Move down onto the top face of a target until contact, then keep the desired "
            "normal force while sliding along a straight line on the face (impedance "
            "control with a wrench overlay), then retreat; e.g. wiping or drawing a line."
        ),
        kb_class="fof:PressAndSlideSkill",
        kind="fof:ContactSkill",
        parameters=(
            ParameterSpec(
                "target", "fof:SpatialThing", "Target", "Surface to slide on (its top face)."
            ),
            ParameterSpec(
                "length",
                "float",
                "Length",
                "Length of the slide, centred on the offsets' point of the target.",
                "m",
                required=False,
                default=0.1,
            ),
            ParameterSpec(
                "direction_deg",
                "float",
                "Direction",
                "Slide direction in the target's x-y plane from its x axis.",
                "deg",
                required=False,
                default=0.0,
            ),
            ParameterSpec(
                "force", "float", "Force", "Normal force.", "N", required=False, default=10.0
            ),
            ParameterSpec(
                "speed", "float", "Speed", "Sliding speed.", "m/s", required=False, default=0.03
            ),
            *SURFACE_OFFSETS,
        ),
        outputs=(
            OutputSpec("max_force", "float", "Maximum force", "Largest ‖f‖ while sliding.", "N"),
            OutputSpec(
                "slide_length", "float", "Slide length", "Measured TCP travel in contact.", "m"
            ),
        ),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SlidePlan:
        force, speed, length = (float(params[k]) for k in ("force", "speed", "length"))
        if force <= 0.0 or speed <= 0.0 or length <= 0.0:
            raise SkillError(
                f"press_and_slide: force, speed and length must be positive "
                f"(got {force} N, {speed} m/s, {length} m)"
            )
        target = params["target"]
        frame = kb.world_pose(target)
        angle = np.radians(float(params["direction_deg"]))
        direction = frame.rotation_matrix @ np.array([np.cos(angle), np.sin(angle), 0.0])
        direction[2] = 0.0
        if np.linalg.norm(direction) < 1e-6:
            raise SkillError(f"press_and_slide: {kb.qname(target)}'s top face is not level")
        direction /= np.linalg.norm(direction)
        held = kb.held_artifact(kb.equipped_tool())
        reach = tool_reach(kb) if held is not None else FINGERTIP_REACH
        z = float(frame.position[2]) + half_height(kb, kb.design_of(target)) + reach
        spot = surface_point(kb, target, params)
        centre = np.array([spot[0], spot[1], z])
        start, end = centre - 0.5 * length * direction, centre + 0.5 * length * direction
        up = np.array([0.0, 0.0, CLEARANCE])
        slide = force_path(start, end, [0.0, 0.0, -force], speed, TOOL_DOWN)
        name = kb.qname(target)
        close = (
            ()
            if held is not None
            else (PrimitiveCall("close_gripper", {"expect_object": False}, "close"),)
        )
        calls = (
            *close,
            *approach_and_touch_down(start, name, force, CLEARANCE),
            PrimitiveCall(
                "motion_force_path",
                {
                    "poses": slide.poses,
                    "wrenches": slide.wrenches,
                    "rate": PROFILE_RATE,
                    "stiffness": SLIDE_STIFFNESS,
                },
                "slide",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": Pose(end - np.array([0.0, 0.0, PROBE_DEPTH]), TOOL_DOWN),
                    "target_name": f"{name} at the end of the slide",
                    "speed": SEARCH_SPEED,
                    "stop_on_contact": True,
                    "force_threshold": PROBE_THRESHOLD,
                },
                "probe",
            ),
            PrimitiveCall(
                "cartesian_move",
                {"target": Pose(end + up, TOOL_DOWN), "target_name": f"above {name}"},
                "retreat",
            ),
        )
        return SlidePlan(params=params, calls=calls, start=start, end=end, direction=direction)

    def effects(
        self, plan: SlidePlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        first = outputs["contact"]["contact_pose"].position
        last = outputs["probe"]["contact_pose"].position
        travel = float((last - first)[:2] @ plan.direction[:2])
        return {
            "max_force": float(outputs["slide"]["max_force"]),
            "slide_length": max(0.0, travel),
        }

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """No world change (the outputs are measured); the checks of expand apply."""
        self.expand(params, kb)
        return {}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        contact = surface_contact(segment, kb, "press_and_slide")
        start = np.asarray(segment.position[contact.first], dtype=float)
        end = np.asarray(segment.position[contact.last], dtype=float)
        stroke = end - start
        stroke[2] = 0.0
        length = float(np.linalg.norm(stroke))
        if length < MIN_SLIDE:
            raise ParameterizationError(
                f"press_and_slide: the contact moved {length * 1e3:.1f} mm, less than a slide "
                f"({MIN_SLIDE * 1e3:.0f} mm); a contact in place is a press"
            )
        local = kb.world_pose(contact.target).rotation_matrix.T @ stroke
        return {
            "target": contact.target,
            "length": round(length, 4),
            "direction_deg": round(float(np.degrees(np.arctan2(local[1], local[0]))), 1),
            "force": round(contact.force, 1),
            "speed": round(
                demonstrated_speed(segment, contact.first, contact.last, length, 0.005, 0.2), 4
            ),
            **surface_offsets(kb, contact.target, 0.5 * (start + end)),
        }
