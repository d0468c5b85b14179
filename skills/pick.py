"""pick: grasp an artifact with its design's grasp set and lift it (thesis 8.2.1).

The artifact is either given (``artifact``, e.g. wired from a touch's ``touched_artifact``)
or the next artifact of a design (``object``: the lowest-index occupied place of the
storage). Expansion (θ_p = f_p(θ), thesis 8.1.3), with O the artifact's pose and G its
design's first grasp:

=================  ===========================================================
open_gripper       open fully
planned_motion     collision-free to O ∘ approach[0]
cartesian_path     O ∘ approach[1:], then the grasp pose O ∘ G
close_gripper      must end holding the artifact (else: "closed on nothing")
cartesian_path     O ∘ departure
=================  ===========================================================

Effect: the artifact is attached to the gripper in the KB (its occupation ends).
Output: ``picked_artifact``.
"""

from fof_framework.kb import SkillError
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import VELOCITY_SCALE, OutputSpec, ParameterSpec, Skill, SkillDeclaration


class Pick(Skill):
    """Pick the next artifact of a design, optionally only from one storage."""

    declaration = SkillDeclaration(
        name="pick",
        label="Pick",
        comment=(
            "Grasp the next artifact of the given design (the occupied place of lowest "
            "index in the storage) using the design's grasp set, approach and departure "
            "paths, and lift it."
        ),
        kb_class="fof:PickSkill",
        parameters=(
            ParameterSpec(
                "object",
                "fof:Design",
                "Object",
                "Design (object type) to pick; the next stored artifact of it is taken.",
                required=False,
            ),
            ParameterSpec(
                "artifact",
                "fof:Artifact",
                "Artifact",
                "A specific artifact to pick (instead of 'object').",
                required=False,
            ),
            ParameterSpec(
                "storage",
                "fof:StorageDevice",
                "From storage",
                "Storage to take the artifact from; any storage when omitted.",
                required=False,
            ),
            VELOCITY_SCALE,
        ),
        outputs=(OutputSpec("picked_artifact", "fof:Artifact", "Picked artifact"),),
    )

    def expand(self, params, kb):
        artifact, design = _choose(kb, params)
        grasps = kb.grasp_set(design)
        if not grasps:
            raise SkillError(f"pick: design {kb.qname(design)} has no grasp")
        grasp = grasps[0]
        self.artifact, self.grasp = artifact, grasp
        obj = kb.world_pose(artifact)
        name = kb.qname(artifact)
        approach = [obj @ w for w in grasp.approach] or [obj @ grasp.pose]
        speed = params["velocity_scale"]
        return [
            PrimitiveCall("open_gripper", {}, "open"),
            PrimitiveCall(
                "planned_motion",
                {"target": approach[0], "target_name": f"{name} approach", "velocity_scale": speed},
                "approach",
            ),
            PrimitiveCall(
                "cartesian_path",
                {"poses": [*approach[1:], obj @ grasp.pose], "target_name": f"{name} grasp"},
                "descend",
            ),
            PrimitiveCall("close_gripper", {"object_name": name}, "grasp"),
            PrimitiveCall(
                "cartesian_path",
                {"poses": [obj @ w for w in grasp.departure], "target_name": f"{name} departure"},
                "lift",
            ),
        ]

    def effects(self, params, kb, outputs):
        kb.attach_to_gripper(self.artifact, kb.equipped_tool(), self.grasp.pose)
        return {"picked_artifact": self.artifact}


def _choose(kb, params):
    """The artifact to pick and its design, from ``artifact`` or ``object`` (+ ``storage``)."""
    artifact, design, storage = params.get("artifact"), params.get("object"), params.get("storage")
    if artifact is not None:
        if design is not None:
            raise SkillError("pick: give either 'artifact' or 'object', not both")
        artifact_design = kb.design_of(artifact)
        if artifact_design is None:
            raise SkillError(f"pick: {kb.qname(artifact)} has no design, so no grasp")
        held = kb.held_artifact(kb.equipped_tool())
        if held == artifact:
            raise SkillError(f"pick: {kb.qname(artifact)} is already in the gripper")
        return artifact, artifact_design
    if design is None:
        raise SkillError("pick: needs 'object' (a design) or 'artifact'")
    stored = kb.next_artifact(design, storage)
    if stored is None:
        where = f" in {kb.qname(storage)}" if storage is not None else ""
        raise SkillError(f"pick: no stored artifact of {kb.qname(design)}{where}")
    return stored.artifact, design
