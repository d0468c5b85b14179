"""open_gripper: open the fingers fully (a logic skill of thesis Fig. 5.2a).

Expansion: one ``open_gripper`` primitive. A gripper that holds an artifact in the KB is
not opened: the artifact would fall where the KB cannot know, so the skill fails at
expansion and names the skills that release an object to a known place (place, insert,
hand_over). No world-state effect, no outputs.

From one demonstration (θ = f(X), 8.1.1): the skill has no parameters; any segment is
one.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from fof_framework.kb import KnowledgeBase, SkillError
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import (
    Skill,
    SkillDeclaration,
    SkillPlan,
)

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration


class OpenGripper(Skill[SkillPlan]):
    """Open the empty gripper."""

    declaration = SkillDeclaration(
        name="open_gripper",
        label="Open gripper",
        comment=(
            "Open the gripper fully. Refused while the gripper holds an artifact: place, "
            "insert or hand it over instead, so that the KB knows where it goes."
        ),
        kb_class="fof:OpenGripperSkill",
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        gripper = kb.equipped_tool()
        held = kb.held_artifact(gripper)
        if held is not None:
            raise SkillError(
                f"open_gripper: {kb.qname(gripper)} holds {kb.qname(held)}; opening would drop "
                "it where the KB cannot follow. Use place, insert or hand_over to release it."
            )
        return SkillPlan(params=params, calls=(PrimitiveCall("open_gripper", {}, "open"),))

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        return {}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """No world change; the checks of expand apply."""
        self.expand(params, kb)
        return {}
