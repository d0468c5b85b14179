"""learned_motion: a learned free motion (MO, GC, GO of thesis 6.2.3) of an exploration task.

The motion was encoded from the demonstrations by a time-based GMM and GMR (Eqs. 6.5–6.6)
and the position and orientation DMPs learned from the GMR trajectory (6.3.2). At run
time it starts where the robot is and ends at its goal in the relation tree, moved with
its anchor's explored contact when it has one (Algorithm 6, lines 5–9). A GC skill then
closes the gripper (and must end holding something), a GO skill opens it.

Expansion: ``dmp_motion`` to the goal, then ``close_gripper`` (GC) or ``open_gripper``
(GO). The KB's belief of what is held does not change: the learned task does not know
which artifact it grasps (the simulation and the robot do).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from fof_framework.kb import KnowledgeBase
from fof_framework.learning.exploration.steps import (
    MODEL_PARAMETERS,
    example_parameters,
    learned_skill,
)
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import Skill, SkillDeclaration, SkillPlan


class LearnedMotion(Skill[SkillPlan]):
    """Move along a learned motion to its (adapted) goal; grip or release at its end."""

    declaration = SkillDeclaration(
        name="learned_motion",
        label="Learned motion",
        comment=(
            "A free motion learned from demonstrations (GMM/GMR and DMPs), from where the "
            "robot is to its goal, which follows the explored objects; a grasp (GC) or a "
            "release (GO) at its end."
        ),
        kb_class="fof:LearnedMotionSkill",
        parameters=MODEL_PARAMETERS,
    )

    def examples(self, kb: KnowledgeBase) -> list[dict[str, Any]]:
        """A small synthetic model on the example workcell (the conformance check)."""
        return [example_parameters(exploration=False)]

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        skill, shift = learned_skill(params, exploration=False)
        goal = skill.goal + shift
        calls = [
            PrimitiveCall(
                "dmp_motion",
                {
                    "model": params["model"],
                    "sha256": params["model_sha256"],
                    "skill": skill.index,
                    "goal": [float(v) for v in goal],
                    "target_name": f"{skill.name} motion",
                },
                "motion",
            )
        ]
        if skill.kind == "GC":
            calls.append(
                PrimitiveCall(
                    "close_gripper",
                    {"expect_object": True, "object_name": f"the object of {skill.name}"},
                    "grip",
                )
            )
        elif skill.kind == "GO":
            calls.append(PrimitiveCall("open_gripper", {}, "release"))
        return SkillPlan(params=params, calls=tuple(calls))
