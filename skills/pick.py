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

From one demonstration (θ = f(X), 8.1.1): the artifact is the one whose grasp pose
(artifact ∘ grasp) is nearest to the TCP where the grasp status becomes holding (within
:data:`MAX_GRASP_DISTANCE`); stored on a place, the step picks the next artifact of its
design from its storage (``object``, ``storage``) — what a re-run of the task finds
there —, else that artifact.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from fof_framework.geometry import Pose
from fof_framework.kb import IRI, Grasp, KnowledgeBase, SkillError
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

MAX_GRASP_DISTANCE = 0.05
"""Largest distance of the TCP at the grasp from an artifact's grasp pose, m."""

MAX_GRASP_REACH = 0.5
"""Artifacts farther than this from the TCP at the grasp are not looked at, m (no grasp
pose lies that far from its artifact's frame)."""


@dataclass(frozen=True, kw_only=True)
class PickPlan(SkillPlan):
    """The artifact to pick and the grasp of its design that the plan uses."""

    artifact: IRI
    grasp: Grasp


class Pick(Skill[PickPlan]):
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

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> PickPlan:
        artifact, design = _choose(kb, params)
        grasps = kb.grasp_set(design)
        if not grasps:
            raise SkillError(f"pick: design {kb.qname(design)} has no grasp")
        grasp = grasps[0]
        name = kb.qname(artifact)

        def on_object(pose: Pose, what: str) -> FramePose:
            return FramePose(artifact, pose, what)

        approach = [on_object(w, f"approach {i}") for i, w in enumerate(grasp.approach)]
        approach = approach or [on_object(grasp.pose, "grasp")]
        departure = [on_object(w, f"departure {i}") for i, w in enumerate(grasp.departure)]
        calls = (
            PrimitiveCall("open_gripper", {}, "open"),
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
                {
                    "poses": [*approach[1:], on_object(grasp.pose, "grasp")],
                    "target_name": f"{name} grasp",
                },
                "descend",
            ),
            PrimitiveCall("close_gripper", {"object_name": name}, "grasp"),
            PrimitiveCall(
                "cartesian_path", {"poses": departure, "target_name": f"{name} departure"}, "lift"
            ),
        )
        return PickPlan(params=params, calls=calls, artifact=artifact, grasp=grasp)

    def effects(
        self, plan: PickPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        kb.attach_to_gripper(plan.artifact, kb.equipped_tool(), plan.grasp.pose)
        return {"picked_artifact": plan.artifact}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        closed = grasp_change(segment, closing=True)
        if closed is None:
            raise ParameterizationError(
                "pick: the grasp status never becomes holding in the demonstration: no "
                "object was grasped"
            )
        tcp = Pose(segment.position[closed], segment.quaternion[closed])
        held = kb.held_artifact(kb.equipped_tool())
        nearest: tuple[float, IRI | None] = (float("inf"), None)
        grasps: dict[IRI, list[Grasp]] = {}
        for artifact in kb.artifacts():
            design = kb.design_of(artifact)
            if design is None or artifact == held:
                continue
            frame = kb.world_pose(artifact)
            if float(np.linalg.norm(frame.position - tcp.position)) > MAX_GRASP_REACH:
                continue
            if design not in grasps:
                grasps[design] = kb.grasp_set(design)
            for grasp in grasps[design]:
                distance = float(np.linalg.norm((frame @ grasp.pose).position - tcp.position))
                nearest = min(nearest, (distance, artifact), key=lambda n: n[0])
        found = nearest[1]
        if found is None or nearest[0] > MAX_GRASP_DISTANCE:
            x, y, z = tcp.position
            raise ParameterizationError(
                f"pick: no artifact of the KB has a grasp within {MAX_GRASP_DISTANCE} m of "
                f"where the gripper closed, ({x:.3f}, {y:.3f}, {z:.3f}) m"
            )
        artifact = found
        parent = kb.local_pose(artifact)[0]
        storage = kb.storage_of(parent)
        design = kb.design_of(artifact)
        if storage is not None and design is not None:
            return {"object": design, "storage": storage}
        return {"artifact": artifact}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """The artifact expansion chooses ends in the gripper (the effects need no
        measurement, so they are the anticipation)."""
        return self.effects(self.expand(params, kb), kb, {})


def _choose(kb: KnowledgeBase, params: Mapping[str, Any]) -> tuple[IRI, IRI]:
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
