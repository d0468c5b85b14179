"""insert: insert the held artifact into the fit of a target along the place axis (thesis 8.2.2).

P is the insertion place frame (e.g. the bottom of a bore, z axis along the bore axis,
pointing out of the hole), T the placement transform of the held artifact's design at P
and H the current TCP pose relative to the held artifact, so F = P ∘ T ∘ H is the final
TCP pose. The insertion direction is −z of P; the entry lies ``depth`` above F along the
axis (default: twice T's offset along the axis, i.e. the held artifact's full length when
it stands on P — the deepest insertion a grasp from outside the hole allows):

=================  ===========================================================
planned_motion     collision-free to the pre-insertion pose, 3 cm above the entry
                   (TCP such that the held artifact is aligned with the place axis)
cartesian_move     along −axis towards F at ``speed``, stop on the first contact
                   (the first-contact frame of 8.2.2; fails without contact)
motion_force_path  set point on the axis at F with w_d = [0, 0, −force, 0, 0, 0] (tool
                   on environment) ramped up, held, ramped down; soft along the axis
open_gripper       release
cartesian_move     depart 8 cm along +axis (opposite to the insertion direction)
=================  ===========================================================

Effect: the artifact is placed on P (``kb.place_on``). Outputs: ``inserted_at`` (the
place) and ``max_force`` (largest measured ‖f‖ while inserting, N).
"""

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from fof_framework.constants import FORCE_THRESHOLD
from fof_framework.kb import IRI, KnowledgeBase, SkillError, WorldStateError
from fof_framework.primitive import FramePose, PrimitiveCall
from fof_framework.skill import (
    VELOCITY_SCALE,
    OutputSpec,
    ParameterSpec,
    PrimitiveOutputs,
    Skill,
    SkillDeclaration,
    SkillPlan,
)
from fof_framework.skill_support import PROFILE_RATE, force_profile, shifted

PRE_INSERTION = 0.03
"""Distance of the pre-insertion pose above the entry along the place axis, m."""

DEPARTURE = 0.08
"""Length of the departure opposite to the insertion direction, m."""

HOLD_TIME = 0.5
"""Seconds the full insertion force is held at the final depth."""

INSERT_STIFFNESS = (1500.0, 1500.0, 100.0, 60.0, 60.0, 60.0)
"""Impedance while inserting: soft along world z so that the wrench overlay sets the force."""


@dataclass(frozen=True, kw_only=True)
class InsertPlan(SkillPlan):
    """The held artifact and the insertion place it ends on."""

    artifact: IRI
    place: IRI


class Insert(Skill[InsertPlan]):
    """Insert the held artifact into a place (e.g. a bore) with force (peg in hole)."""

    declaration = SkillDeclaration(
        name="insert",
        label="Insert",
        comment=(
            "Insert the held artifact into the fit of a target object (peg in hole): move "
            "collision-free above the insertion place aligned with its axis, move along the "
            "axis until the first contact, push to the final depth with the desired force "
            "(impedance control with a wrench overlay), release and depart opposite to the "
            "insertion direction. The artifact ends on the insertion place."
        ),
        kb_class="fof:InsertSkill",
        kind="fof:ContactSkill",
        parameters=(
            ParameterSpec(
                "place",
                "fof:Place",
                "Insertion place",
                "Place to insert into; its frame is the final position (e.g. a bore bottom), "
                "its z axis the insertion axis pointing out of the hole.",
            ),
            ParameterSpec(
                "force", "float", "Force", "Insertion force.", "N", required=False, default=10.0
            ),
            ParameterSpec(
                "depth",
                "float",
                "Depth",
                "Insertion depth from the entry to the final pose along the axis; when "
                "omitted twice the placement's offset along the axis.",
                "m",
                required=False,
            ),
            ParameterSpec(
                "speed",
                "float",
                "Speed",
                "Speed of the motion until the first contact.",
                "m/s",
                required=False,
                default=0.01,
            ),
            VELOCITY_SCALE,
        ),
        outputs=(
            OutputSpec("inserted_at", "fof:Place", "Insertion place"),
            OutputSpec("max_force", "float", "Maximum force", "Largest ‖f‖ reached.", "N"),
        ),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> InsertPlan:
        place = params["place"]
        where = kb.qname(place)
        force, speed = float(params["force"]), float(params["speed"])
        if force <= 0.0 or speed <= 0.0:
            raise SkillError(
                f"insert into {where}: force and speed must be positive "
                f"(got {force} N, {speed} m/s)"
            )
        gripper = kb.equipped_tool()
        held = kb.held_artifact(gripper)
        if held is None:
            raise SkillError(
                f"insert into {where}: {kb.qname(gripper)} holds nothing to insert "
                "(pick the artifact first)"
            )
        design = kb.design_of(held)
        if design is None:
            raise SkillError(f"insert into {where}: the held {kb.qname(held)} has no design")
        try:
            placement = kb.placement(design, place)
        except WorldStateError:
            raise SkillError(
                f"insert into {where}: the held {kb.qname(held)} ({kb.qname(design)}) "
                f"does not fit, {where} has no placement for {kb.qname(design)}"
            ) from None
        storage = kb.local_pose(place)[0]
        if place not in kb.free_places(storage):
            raise SkillError(f"insert into {where}: {where} is occupied")
        frame = kb.world_pose(place)
        axis = frame.rotation_matrix @ np.array([0.0, 0.0, 1.0])  # out of the hole
        depth = params.get("depth")
        depth = 2.0 * float(placement.position[2]) if depth is None else float(depth)
        if depth <= 0.0:
            raise SkillError(f"insert into {where}: depth must be positive (got {depth} m)")
        tcp_world = kb.world_pose(gripper) @ kb.tcp_transform(gripper)
        tcp_in_object = kb.world_pose(held).inverse() @ tcp_world
        final_in_place = placement @ tcp_in_object
        final = frame @ final_in_place
        # The pre-insertion pose and the departure lie on the place's z axis above the final
        # pose: as poses in the place frame they are shifted along its z.
        pre = FramePose(place, shifted(final_in_place, [0, 0, depth + PRE_INSERTION]), "entry")
        departure = FramePose(place, shifted(final_in_place, [0, 0, DEPARTURE]), "departure")
        wrenches = force_profile(-force * axis, HOLD_TIME)  # along the insertion direction
        name = f"{kb.qname(held)} into {where}"
        calls = (
            PrimitiveCall(
                "planned_motion",
                {
                    "target": pre,
                    "target_name": f"{name} pre-insertion",
                    "velocity_scale": params["velocity_scale"],
                },
                "approach",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": FramePose(place, final_in_place, "final"),
                    "target_name": name,
                    "speed": speed,
                    "stop_on_contact": True,
                    "force_threshold": min(FORCE_THRESHOLD, 0.5 * force),
                },
                "contact",
            ),
            PrimitiveCall(
                "motion_force_path",
                {
                    "poses": [final] * len(wrenches),
                    "wrenches": wrenches,
                    "rate": PROFILE_RATE,
                    "stiffness": INSERT_STIFFNESS,
                },
                "insert",
            ),
            PrimitiveCall("open_gripper", {}, "release"),
            PrimitiveCall(
                "cartesian_move",
                {"target": departure, "target_name": f"{name} departure"},
                "depart",
            ),
        )
        return InsertPlan(params=params, calls=calls, artifact=held, place=place)

    def effects(
        self, plan: InsertPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        kb.place_on(plan.artifact, plan.place)
        return {"inserted_at": plan.place, "max_force": float(outputs["insert"]["max_force"])}
