"""equip_device: make a tool the robot's active device (thesis 8.2.1, step 2).

Expansion: none when the tool is already mounted (the simulated Panda carries its hand
permanently). Mounting a different tool needs a tool changer, which the shipped robot
backend does not have: the skill then fails with that reason instead of pretending.
"""

from collections.abc import Mapping
from typing import Any

from fof_framework.kb import KnowledgeBase, SkillError
from fof_framework.skill import ParameterSpec, Skill, SkillDeclaration, SkillPlan


class EquipDevice(Skill[SkillPlan]):
    """Declare which tool the following skills use."""

    declaration = SkillDeclaration(
        name="equip_device",
        label="Equip device",
        comment="Attach a tool to the robot flange; later skills use its TCP and grasps.",
        kb_class="fof:EquipDeviceSkill",
        parameters=(ParameterSpec("tool", "fof:Tool", "Tool", "The tool to use."),),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        mounted = kb.equipped_tool()
        if params["tool"] != mounted:
            raise SkillError(
                f"equip_device: {kb.qname(params['tool'])} cannot be mounted: the robot carries "
                f"{kb.qname(mounted)} and has no tool changer"
            )
        return SkillPlan(params=params, calls=())

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """No world change: only the mounted tool can be equipped (checked as in expand)."""
        self.expand(params, kb)
        return {}
