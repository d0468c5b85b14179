"""hand_over: hand the held object to a person who pulls it (thesis Sec. 4.1.3).

The robot holds the object where it is; the person takes it by pulling or touching it:

=================  ===========================================================
wait_for_pull      hold the TCP pose (impedance) until the external force exceeds
                   ``pull_threshold`` (fails after ``timeout`` s: nobody pulled)
open_gripper       release the object
cartesian_move     back 5 cm along the tool's −z axis (away from the object)
=================  ===========================================================

Effect: the object has left the workcell with the person, so it is removed from the KB
(kb.remove_artifact: its pose, its parent link to the gripper, its occupation). The KB
has no person to attach it to, and it cannot know where the person puts it. Output:
``pull_force`` (the detected external force, N).

From one demonstration (θ = f(X), 8.1.1): the object must be held at the contact;
``pull_threshold`` is half the peak pull the person demonstrated, at least the 5 N
contact threshold (a pull below it is not told from the object's own weight and noise).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from fof_framework.constants import FORCE_THRESHOLD, HOLDING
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
from fof_framework.skill_support import free_place_under, grasp_change, required_contact

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration


RETREAT = 0.05
"""Retreat along the tool's −z axis after the release, m."""


@dataclass(frozen=True, kw_only=True)
class HandOverPlan(SkillPlan):
    """The artifact that leaves the workcell with the person."""

    artifact: IRI


class HandOver(Skill[HandOverPlan]):
    """Hold the grasped object until a person pulls it, then release it and back off."""

    declaration = SkillDeclaration(
        name="hand_over",
        label="Hand over",
        comment=(
            "Hand the held object to a person: hold it until a pull or touch above the "
            "threshold is felt, open the gripper and back off; the object leaves the "
            "workcell (it is removed from the KB)."
        ),
        kb_class="fof:HandOverSkill",
        kind="fof:ContactSkill",
        parameters=(
            ParameterSpec(
                "pull_threshold",
                "float",
                "Pull threshold",
                "External force that counts as the person taking the object.",
                "N",
                required=False,
                default=FORCE_THRESHOLD,
            ),
            ParameterSpec(
                "timeout",
                "float",
                "Timeout",
                "How long to wait for the person.",
                "s",
                required=False,
                default=30.0,
            ),
        ),
        outputs=(OutputSpec("pull_force", "float", "Pull force", "Detected force.", "N"),),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> HandOverPlan:
        gripper = kb.equipped_tool()
        held = kb.held_artifact(gripper)
        if held is None:
            raise SkillError(f"hand_over: {kb.qname(gripper)} holds nothing to hand over")
        threshold, timeout = float(params["pull_threshold"]), float(params["timeout"])
        if threshold <= 0.0 or timeout <= 0.0:
            raise SkillError(
                f"hand_over: pull_threshold and timeout must be positive "
                f"(got {threshold} N, {timeout} s)"
            )
        tcp = kb.world_pose(gripper) @ kb.tcp_transform(gripper)
        back = tcp @ Pose(np.array([0.0, 0.0, -RETREAT]), np.array([0.0, 0.0, 0.0, 1.0]))
        calls = (
            PrimitiveCall("wait_for_pull", {"threshold": threshold, "timeout": timeout}, "wait"),
            PrimitiveCall("open_gripper", {}, "release"),
            PrimitiveCall(
                "cartesian_move",
                {"target": back, "target_name": f"back from {kb.qname(held)}"},
                "retreat",
            ),
        )
        return HandOverPlan(params=params, calls=calls, artifact=held)

    def effects(
        self, plan: HandOverPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        kb.remove_artifact(plan.artifact)
        return {"pull_force": float(outputs["wait"]["pull_force"])}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        first, last = required_contact(
            segment, "hand_over", "the person's pull is what a hand-over waits for"
        )
        if float(segment.grasp[first]) != HOLDING:
            raise ParameterizationError(
                "hand_over: nothing is held at the contact; a hand-over gives a held object"
            )
        released = grasp_change(segment, closing=False)
        place = None if released is None else free_place_under(kb, segment.position[released])
        if place is not None:
            raise ParameterizationError(
                f"hand_over: the object is released over the free place {kb.qname(place)} "
                "and stays there; a hand-over gives it to a person (an insert or a place "
                "puts it on a place)"
            )
        peak = float(np.linalg.norm(segment.force[first : last + 1], axis=1).max())
        return {"pull_threshold": round(max(FORCE_THRESHOLD, 0.5 * peak), 1)}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """The held artifact leaves the workcell; the pull force is measured, not known."""
        kb.remove_artifact(self.expand(params, kb).artifact)
        return {}
