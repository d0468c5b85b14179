"""move: collision-free motion of the tool centre point above a frame of the world.

Expansion: one ``planned_motion`` to the target frame's position raised by
``height_offset`` along world z, with the tool pointing down.

From one demonstration (θ = f(X), 8.1.1): the target is the KB frame (an artifact or a
place) nearest, horizontally, to where the TCP ended; ``height_offset`` the TCP's height
above it then.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from fof_framework.geometry import TOOL_DOWN, Pose
from fof_framework.kb import KnowledgeBase
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import (
    VELOCITY_SCALE,
    ParameterizationError,
    ParameterSpec,
    Skill,
    SkillDeclaration,
    SkillPlan,
)

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration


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

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        end = np.asarray(segment.position[-1], dtype=float)
        frames = [*kb.artifacts(), *kb.instances_of("fof:Place")]
        nearest: tuple[float, Any] = (float("inf"), None)
        for frame in frames:
            if frame == kb.equipped_tool() or frame == kb.robot():
                continue
            position = kb.world_pose(frame).position
            distance = float(np.hypot(*(position[:2] - end[:2])))
            if position[2] < end[2]:
                nearest = min(nearest, (distance, frame), key=lambda n: n[0])
        if nearest[1] is None:
            raise ParameterizationError("move: the KB has no frame below the demonstrated end")
        height = float(end[2] - kb.world_pose(nearest[1]).position[2])
        return {"target": nearest[1], "height_offset": round(height, 3)}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """No world change; the checks of expand apply."""
        self.expand(params, kb)
        return {}
