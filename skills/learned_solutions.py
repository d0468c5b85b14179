"""learned_solutions: a conditional task learned from a batch of demonstrations (thesis 7.2).

Sequential batch programming: a person demonstrated every way the task may have to be
solved (a full carton goes left, an empty one right) without labelling the
demonstrations; they were clustered into S solutions and each learned as a probabilistic
action over the full 15-D state (``fof learn solutions``). At run time the nominal
solution is executed by the impedance controller with wrench overlay (Eq. 7.1) and
monitored by the Mahalanobis distance to the learned state (Eq. 7.2); when it stays above
ε for e steps, the robot switches to the closest state of another solution (Eqs.
7.5–7.7, Algorithm 7), and stops with an error when none is left.

Expansion: one ``execute_solutions`` primitive. Outputs: ``solution`` (the solution that
finished the task) and ``switches``. The KB's belief of where things are does not change:
the pool does not know which artifact it moves (the simulation and the robot do).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from fof_framework.kb import KnowledgeBase
from fof_framework.learning.solutions.steps import (
    SOLUTION_OUTPUTS,
    SOLUTION_PARAMETERS,
    example_parameters,
    solutions_of,
)
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import PrimitiveOutputs, Skill, SkillDeclaration, SkillPlan


class LearnedSolutions(Skill[SkillPlan]):
    """Execute the learned solutions, monitored, switching on anomalies (Algorithm 7)."""

    declaration = SkillDeclaration(
        name="learned_solutions",
        label="Learned solutions",
        comment=(
            "A conditional task learned from a batch of demonstrations: run the nominal "
            "solution, watch the forces, grasp and pose against the learned ones and switch "
            "to another solution when they differ (thesis 7.2)."
        ),
        kb_class="fof:LearnedSolutionsSkill",
        kind="fof:ContactSkill",
        parameters=SOLUTION_PARAMETERS,
        outputs=SOLUTION_OUTPUTS,
    )

    def examples(self, kb: KnowledgeBase) -> list[dict[str, Any]]:
        """A small synthetic pool on the example workcell (the conformance check)."""
        return [example_parameters()]

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        solutions_of(params)  # a missing or changed model fails here, before the robot moves
        names = ("model", "model_sha256", "monitoring", "threshold", "consecutive", "nominal")
        call = PrimitiveCall(
            "execute_solutions", {name: params[name] for name in names if name in params}, "run"
        )
        return SkillPlan(params=params, calls=(call,))

    def effects(
        self, plan: SkillPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        run = outputs["run"]
        return {"solution": str(run["solution"]), "switches": int(run["switches"])}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """No world change the KB knows of; which solution finishes is measured."""
        self.expand(params, kb)
        return {}
