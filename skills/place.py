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
"""

from fof_framework.kb import SkillError, WorldStateError
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import VELOCITY_SCALE, OutputSpec, ParameterSpec, Skill, SkillDeclaration


class Place(Skill):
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

    def expand(self, params, kb):
        gripper = kb.equipped_tool()
        held = kb.held_artifact(gripper)
        if held is None:
            raise SkillError(f"place: {kb.qname(gripper)} holds nothing")
        design = kb.design_of(held)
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
        target = kb.world_pose(place) @ kb.placement(design, place)
        tcp_world = kb.world_pose(gripper) @ kb.tcp_transform(gripper)
        tcp_in_object = kb.world_pose(held).inverse() @ tcp_world
        grasps = kb.grasp_set(design)
        approach = [target @ w for w in grasps[0].approach] if grasps else []
        departure = [target @ w for w in grasps[0].departure] if grasps else []
        if not approach:
            approach = [target @ tcp_in_object]
        self.artifact, self.place = held, place
        name = f"{kb.qname(held)} on {kb.qname(place)}"
        return [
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
                {"poses": [*approach[1:], target @ tcp_in_object], "target_name": name},
                "descend",
            ),
            PrimitiveCall("open_gripper", {}, "release"),
            PrimitiveCall(
                "cartesian_path",
                {"poses": departure, "target_name": f"{name} departure"},
                "retreat",
            ),
        ]

    def effects(self, params, kb, outputs):
        kb.place_on(self.artifact, self.place)
        return {"placed_at": self.place}


def _accepts(kb, place, design) -> bool:
    try:
        kb.placement(design, place)
    except WorldStateError:
        return False
    return True
