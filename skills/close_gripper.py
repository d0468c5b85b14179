"""close_gripper: close the fingers (a logic skill of thesis Fig. 5.2a).

Expansion: one ``close_gripper`` primitive; with ``expect_object`` it fails when the
fingers close on nothing. The KB's belief of what the gripper holds changes only through
pick, which knows the artifact and its grasp; closing the fingers alone does not tell
which artifact is between them, so this skill has no world-state effect. Output:
``holding`` (whether the fingers stopped on an object, grasp status 1).

From one demonstration (θ = f(X), 8.1.1): ``expect_object`` is whether the grasp status
is holding at the end of the segment.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from fof_framework.constants import HOLDING
from fof_framework.kb import KnowledgeBase
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import (
    OutputSpec,
    ParameterSpec,
    PrimitiveOutputs,
    Skill,
    SkillDeclaration,
    SkillPlan,
)

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration


class CloseGripper(Skill[SkillPlan]):
    """Close the gripper, optionally requiring that it ends holding something."""

    declaration = SkillDeclaration(
        name="close_gripper",
        label="Close gripper",
        comment=(
            "Close the gripper until the fingers stop. To grasp a known artifact use "
            "pick, which also records the grasp in the KB."
        ),
        kb_class="fof:CloseGripperSkill",
        parameters=(
            ParameterSpec(
                "expect_object",
                "bool",
                "Expect an object",
                "Fail when the fingers close on nothing.",
                required=False,
                default=False,
            ),
        ),
        outputs=(
            OutputSpec("holding", "bool", "Holding", "Whether the fingers stopped on an object."),
        ),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        call = PrimitiveCall(
            "close_gripper", {"expect_object": bool(params["expect_object"])}, "close"
        )
        return SkillPlan(params=params, calls=(call,))

    def effects(
        self, plan: SkillPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        return {"holding": outputs["close"]["grasp_status"] == HOLDING}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        return {"expect_object": bool(float(segment.grasp[-1]) == HOLDING)}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """No world change (the outputs are measured); the checks of expand apply."""
        self.expand(params, kb)
        return {}
