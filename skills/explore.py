"""explore: a learned haptic exploration (HE) skill (thesis 6.3.2–6.3.3, Algorithm 6).

The skill of an exploration task learned from demonstrations (``fof learn exploration``):
approach the exploration region, then move along the extended exploration path from
x_sp towards x_ep until the first contact, and report the contact point. Its line was
learned in its parent's frame (Algorithm 5); when an earlier exploration (its *anchor*,
``anchor_contact``) found its object elsewhere than demonstrated, the whole line moves
with it (Algorithm 6, line 4). Reaching x_ep without contact fails the task: the object
is outside the explored region (thesis 6.5.1).

Expansion: ``close_gripper`` (the demonstrations explore with closed fingers, as touch
does), ``planned_motion`` (collision-free) to above x_sp, straight down to x_sp,
``cartesian_move`` to x_ep stopping on contact, and back along the line to x_sp (the way
it came, free of what it touched). Output: ``contact_point`` ("x y z", m). The
demonstrated approach path (P_AP of 6.3.2, kept in the model) is not followed: it led
past objects where they stood in the demonstrations, which the planner knows better
where they stand now.

The contact threshold defaults to 0.3 N, not the 5 N of the segmentation: a free-standing
box of 0.1 kg slides at about 0.5 N, so the robot must stop at a lighter touch than the
person (who steadies what they touch) used — as touch does (8.2.1).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from fof_framework.geometry import Pose
from fof_framework.kb import KnowledgeBase
from fof_framework.learning.exploration.steps import (
    MODEL_PARAMETERS,
    example_parameters,
    learned_skill,
)
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import (
    OutputSpec,
    ParameterSpec,
    PrimitiveOutputs,
    Skill,
    SkillDeclaration,
    SkillPlan,
)

CLEARANCE = 0.06
"""Height above the approach's first waypoint the planned motion goes to, m."""


class Explore(Skill[SkillPlan]):
    """Explore along a learned line until contact (thesis 6.3.2)."""

    declaration = SkillDeclaration(
        name="explore",
        label="Explore (learned)",
        comment=(
            "Haptic exploration learned from demonstrations: approach the learned "
            "exploration region, move along the exploration line until the first contact "
            "and report where it was; later skills of the task move with it."
        ),
        kb_class="fof:ExploreSkill",
        kind="fof:ContactSkill",
        parameters=(
            *MODEL_PARAMETERS,
            ParameterSpec(
                "speed", "float", "Speed", "Exploration speed.", "m/s", required=False, default=0.02
            ),
            ParameterSpec(
                "force_threshold",
                "float",
                "Force threshold",
                "Contact force that ends the exploration (see the module docstring).",
                "N",
                required=False,
                default=0.3,
            ),
        ),
        outputs=(
            OutputSpec("contact_point", "str", "Contact point", "TCP at contact, 'x y z', m."),
        ),
    )

    def examples(self, kb: KnowledgeBase) -> list[dict[str, Any]]:
        """A small synthetic model on the example workcell (the conformance check)."""
        return [example_parameters(exploration=True)]

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        skill, shift = learned_skill(params, exploration=True)
        assert skill.approach is not None and skill.end_point is not None
        assert skill.start_point is not None
        q = skill.orientation
        start = skill.start_point + shift
        end = skill.end_point + shift
        name = skill.name
        calls = (
            # the person explored with closed fingers; the contact point is the fingertips'
            PrimitiveCall("close_gripper", {"expect_object": False}, "close"),
            PrimitiveCall(
                "planned_motion",
                {
                    "target": Pose(start + np.array([0.0, 0.0, CLEARANCE]), q),
                    "target_name": f"{name} approach",
                },
                "approach",
            ),
            PrimitiveCall(
                "cartesian_move",
                {"target": Pose(start, q), "target_name": f"{name} exploration start x_sp"},
                "descend",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": Pose(end, q),
                    "target_name": f"{name} exploration end x_ep",
                    "speed": params["speed"],
                    "stop_on_contact": True,
                    "force_threshold": params["force_threshold"],
                },
                "explore",
            ),
            PrimitiveCall(
                "cartesian_move",
                {"target": Pose(start, q), "target_name": f"{name} retreat to x_sp"},
                "retreat",
            ),
        )
        return SkillPlan(params=params, calls=calls)

    def effects(
        self, plan: SkillPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        x, y, z = (float(v) for v in outputs["explore"]["contact_pose"].position)
        return {"contact_point": f"{x:.4f} {y:.4f} {z:.4f}"}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """No world change; the contact point is measured."""
        self.expand(params, kb)
        return {}
