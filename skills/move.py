"""move: collision-free motion of the tool centre point above a frame of the world.

Expansion: one ``planned_motion`` to the target frame's position raised by
``height_offset`` along world z, with the tool pointing down.
"""

from collections.abc import Mapping
from typing import Any

import numpy as np

from fof_framework.geometry import TOOL_DOWN, Pose
from fof_framework.kb import KnowledgeBase
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import VELOCITY_SCALE, ParameterSpec, Skill, SkillDeclaration, SkillPlan


class Move(Skill[SkillPlan]):
    """Move the TCP above a target frame of the knowledge base."""

    declaration = SkillDeclaration(
        name="move",
        label="Move",
        comment=(
            "Planned, collision-free motion that brings the tool centre point to the "
            "target frame, raised by a height offset along the world z axis."
        ),
        kb_class="fof:MoveSkill",
        parameters=(
            ParameterSpec(
                "target", "fof:SpatialThing", "Target", "Frame to move to (any spatial thing)."
            ),
            ParameterSpec(
                "height_offset",
                "float",
                "Height offset",
                "Offset above the target along world z.",
                unit="m",
                required=False,
                default=0.1,
            ),
            VELOCITY_SCALE,
        ),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        # The tool points down whatever the target frame's orientation: the target is a
        # point above the frame, not the frame itself, so this is a world pose.
        frame = kb.world_pose(params["target"])
        target = Pose(frame.position + np.array([0.0, 0.0, params["height_offset"]]), TOOL_DOWN)
        call = PrimitiveCall(
            "planned_motion",
            {
                "target": target,
                "target_name": f"above {kb.qname(params['target'])}",
                "velocity_scale": params["velocity_scale"],
            },
            "move",
        )
        return SkillPlan(params=params, calls=(call,))

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """No world change; the checks of expand apply."""
        self.expand(params, kb)
        return {}
