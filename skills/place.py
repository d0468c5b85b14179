"""place: put the held artifact on a place using the design-place transform (thesis 8.1.4).

Expansion, with P the place frame, T the placement transform of the held artifact's
design at P, and H the current TCP pose relative to the held artifact:

=================  ===========================================================
planned_motion     collision-free to P ∘ T ∘ approach[0] (grasp-set waypoints)
cartesian_path     P ∘ T ∘ approach[1:], then P ∘ T ∘ H
open_gripper       release
cartesian_path     P ∘ T ∘ departure
=================  ===========================================================

Effect: the artifact gets the place as spatial parent with the placement transform and
an occupation of the place. Output: ``placed_at``.

From one demonstration (θ = f(X), 8.1.1): the KB says what is held at this step; the
place is the free place, with a placement for the held design, where that artifact would
stand nearest to where it was when the grasp status stopped being holding (the TCP
then, the held artifact's grasp; within :data:`MAX_PLACE_DISTANCE`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from fof_framework.geometry import Pose
from fof_framework.kb import IRI, KnowledgeBase, SkillError, WorldStateError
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
from fof_framework.skill_support import grasp_change

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration

MAX_PLACE_DISTANCE = 0.05
"""Largest distance of the released artifact from a place's placement, m."""


@dataclass(frozen=True, kw_only=True)
class PlacePlan(SkillPlan):
    """The held artifact and the free place it goes to."""

    artifact: IRI
    place: IRI


class Place(Skill[PlacePlan]):
    """Place the held artifact on a given place, or the first free place of a storage."""

    declaration = SkillDeclaration(
        name="place",
        label="Place",
        comment=(
            "Put the artifact held by the gripper onto a place of a storage. The pose "
            "comes from the placement transform between the artifact's design and the "
            "place; the place becomes occupied."
        ),
        kb_class="fof:PlaceSkill",
        parameters=(
            ParameterSpec("storage", "fof:StorageDevice", "Into storage", "Storage to place into."),
            ParameterSpec(
                "place",
                "fof:Place",
                "Place",
                "Place of that storage; the free place of lowest index when omitted.",
                required=False,
            ),
            VELOCITY_SCALE,
        ),
        outputs=(OutputSpec("placed_at", "fof:Place", "Place used"),),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> PlacePlan:
        gripper = kb.equipped_tool()
        held = kb.held_artifact(gripper)
        if held is None:
            raise SkillError(f"place: {kb.qname(gripper)} holds nothing")
        design = kb.design_of(held)
        if design is None:
            raise SkillError(f"place: the held {kb.qname(held)} has no design, so no placement")
        storage, place = params["storage"], params.get("place")
        free = kb.free_places(storage)
        if place is None:
            candidates = [p for p in free if _accepts(kb, p, design)]
            if not candidates:
                raise SkillError(
                    f"place: {kb.qname(storage)} has no free place for {kb.qname(design)}"
                )
            place = candidates[0]
        elif place not in free:
            raise SkillError(f"place: {kb.qname(place)} is not a free place of {kb.qname(storage)}")
        placement = kb.placement(design, place)
        tcp_world = kb.world_pose(gripper) @ kb.tcp_transform(gripper)
        tcp_in_object = kb.world_pose(held).inverse() @ tcp_world
        grasps = kb.grasp_set(design)
        approach = [
            FramePose(place, placement @ w, f"approach {i}")
            for i, w in enumerate(grasps[0].approach if grasps else ())
        ]
        departure = [
            FramePose(place, placement @ w, f"departure {i}")
            for i, w in enumerate(grasps[0].departure if grasps else ())
        ]
        release = FramePose(place, placement @ tcp_in_object, "release")
        approach = approach or [release]
        name = f"{kb.qname(held)} on {kb.qname(place)}"
        calls = (
            PrimitiveCall(
                "planned_motion",
                {
                    "target": approach[0],
                    "target_name": f"{name} approach",
                    "velocity_scale": params["velocity_scale"],
                },
                "approach",
            ),
            PrimitiveCall(
                "cartesian_path",
                {"poses": [*approach[1:], release], "target_name": name},
                "descend",
            ),
            PrimitiveCall("open_gripper", {}, "release"),
            PrimitiveCall(
                "cartesian_path",
                {"poses": departure, "target_name": f"{name} departure"},
                "retreat",
            ),
        )
        return PlacePlan(params=params, calls=calls, artifact=held, place=place)

    def effects(
        self, plan: PlacePlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        kb.place_on(plan.artifact, plan.place)
        return {"placed_at": plan.place}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        released = grasp_change(segment, closing=False)
        if released is None:
            raise ParameterizationError(
                "place: the grasp status never stops being holding in the demonstration: "
                "nothing was released"
            )
        gripper = kb.equipped_tool()
        held = kb.held_artifact(gripper)
        design = None if held is None else kb.design_of(held)
        if held is None or design is None:
            raise ParameterizationError(
                "place: the KB holds nothing at this step (the pick comes first), so what "
                "was placed is unknown"
            )
        tcp_in_object = kb.world_pose(held).inverse() @ (
            kb.world_pose(gripper) @ kb.tcp_transform(gripper)
        )
        tcp = Pose(segment.position[released], segment.quaternion[released])
        placed = (tcp @ tcp_in_object.inverse()).position
        nearest: tuple[float, Any] = (float("inf"), None)
        for storage in kb.instances_of("fof:StorageDevice"):
            for place in kb.free_places(storage):
                try:
                    standing = kb.world_pose(place) @ kb.placement(design, place)
                except WorldStateError:
                    continue
                distance = float(np.linalg.norm(standing.position - placed))
                nearest = min(nearest, (distance, (storage, place)), key=lambda n: n[0])
        if nearest[1] is None or nearest[0] > MAX_PLACE_DISTANCE:
            x, y, z = placed
            raise ParameterizationError(
                f"place: no free place of the KB for {kb.qname(design)} within "
                f"{MAX_PLACE_DISTANCE} m of where {kb.qname(held)} was released, "
                f"({x:.3f}, {y:.3f}, {z:.3f}) m"
            )
        storage, place = nearest[1]
        return {"storage": storage, "place": place}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """The held artifact ends on the place expansion chooses (no measurement needed)."""
        return self.effects(self.expand(params, kb), kb, {})


def _accepts(kb: KnowledgeBase, place: IRI, design: IRI) -> bool:
    try:
        kb.placement(design, place)
    except WorldStateError:
        return False
    return True
