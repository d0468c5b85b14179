"""Pieces the contact skills share (press, press_and_slide, …): geometry of what the tool
presses with, and the approach-then-search-down start of a contact phase."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..geometry import TOOL_DOWN, Pose
from ..primitive import PrimitiveCall

SEARCH_SPEED = 0.02
"""Speed of a contact search, m/s (slow: the contact spike stays near the threshold)."""

OVERSHOOT = 0.02
"""How far below the expected surface a contact search aims, m."""


def half_height(kb: Any, design: Any) -> float:
    """Half the vertical extent of an upright artifact of ``design`` (0 without a design)."""
    return 0.0 if design is None else kb.design(design).geometry.half_height()


def tool_reach(kb: Any) -> float:
    """How far the held artifact reaches below the TCP (0 when nothing is held), m."""
    gripper = kb.equipped_tool()
    held = kb.held_artifact(gripper)
    if held is None:
        return 0.0
    tcp = kb.world_pose(gripper) @ kb.tcp_transform(gripper)
    bottom = float(kb.world_pose(held).position[2]) - half_height(kb, kb.design_of(held))
    return max(0.0, float(tcp.position[2]) - bottom)


def approach_and_touch_down(
    point: NDArray, name: str, force: float, clearance: float
) -> list[PrimitiveCall]:
    """Planned motion to ``clearance`` above ``point``, then a slow move down until contact.

    The contact threshold is half the force to be applied, at most the thesis' 5 N.
    """
    up = np.array([0.0, 0.0, clearance])
    return [
        PrimitiveCall(
            "planned_motion",
            {"target": Pose(point + up, TOOL_DOWN), "target_name": f"above {name}"},
            "approach",
        ),
        PrimitiveCall(
            "cartesian_move",
            {
                "target": Pose(point - np.array([0.0, 0.0, OVERSHOOT]), TOOL_DOWN),
                "target_name": name,
                "speed": SEARCH_SPEED,
                "stop_on_contact": True,
                "force_threshold": min(5.0, 0.5 * force),
            },
            "contact",
        ),
    ]
