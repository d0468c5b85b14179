"""Helpers of the skill tests: expand a skill offline on the example workcell."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

from fof_framework.geometry import Pose
from fof_framework.kb import KnowledgeBase
from fof_framework.primitive import Target, resolve_target
from fof_framework.skill import Skill, SkillPlan, SkillRegistry

Expand = Callable[..., tuple[Skill[Any], SkillPlan]]


@pytest.fixture
def expand(kb: KnowledgeBase) -> Expand:
    """``expand(name, **params) -> (skill, plan)``: defaults from the KB, prefixed names
    (strings with a ':') resolved to IRIs."""

    def run(name: str, **params: Any) -> tuple[Skill[Any], SkillPlan]:
        skill = SkillRegistry.default().skill_class(name)()
        values = kb.parameter_defaults(name)
        values.update(
            {k: kb.iri(v) if isinstance(v, str) and ":" in v else v for k, v in params.items()}
        )
        return skill, skill.expand(values, kb)

    return run


@pytest.fixture
def world(kb: KnowledgeBase) -> Callable[[Target], Pose]:
    """The world pose of a primitive target (a Pose or a FramePose) in the test's KB."""
    return lambda target: resolve_target(kb, target)
