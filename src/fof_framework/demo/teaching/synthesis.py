"""Seeded synthesis of single-skill teaching demonstrations (``fof demo synth``).

:data:`SCRIPTS` maps each KROCO class (thesis 4.3.1) to its teaching script; every script
has the signature ``script(scene, rng, *, tool=None, environment=None, on_sample=None)``
and declares the tools and environments it supports.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..io import KROCO_LABELS
from ..model import Demonstration
from . import contour, hand_over, insert, skills, turn
from .scene import Scene, make_scene


@dataclass(frozen=True)
class Script:
    """A teaching script and what it can be asked for."""

    run: Callable[..., Demonstration]
    tools: tuple[str, ...]
    environments: tuple[str, ...]


SCRIPTS: dict[str, Script] = {
    "touch": Script(skills.touch, skills.SURFACE_TOOLS, skills.SURFACES),
    "press": Script(skills.press, skills.SURFACE_TOOLS, skills.SURFACES),
    "press_and_slide": Script(skills.press_and_slide, skills.SURFACE_TOOLS, skills.SLIDE_SURFACES),
    "contour": Script(contour.contour, contour.TOOLS, contour.ENVIRONMENTS),
    "insert": Script(insert.insert, insert.TOOLS, insert.ENVIRONMENTS),
    "hand_over": Script(hand_over.hand_over, hand_over.TOOLS, hand_over.ENVIRONMENTS),
    "turn": Script(turn.turn, turn.TOOLS, turn.ENVIRONMENTS),
    "push": Script(skills.push, skills.PUSH_TOOLS, skills.PUSH_OBJECTS),
}
"""Teaching scripts by KROCO class name."""


def script(skill: str) -> Script:
    """The script of ``skill``; ``ValueError`` listing the available ones when unknown."""
    if skill not in SCRIPTS:
        known = ", ".join(s for s in KROCO_LABELS if s in SCRIPTS)
        raise ValueError(f"no teaching script for {skill!r} (available: {known})")
    return SCRIPTS[skill]


def check_request(skill: str, tool: str | None = None, environment: str | None = None) -> Script:
    """The script of ``skill`` if it supports ``tool`` and ``environment`` (``None``: any);
    ``ValueError`` naming the choices otherwise."""
    spec = script(skill)
    if tool is not None and tool not in spec.tools:
        raise ValueError(f"{skill}: tool {tool!r} is not supported (expected one of {spec.tools})")
    if environment is not None and environment not in spec.environments:
        raise ValueError(
            f"{skill}: environment {environment!r} is not supported "
            f"(expected one of {spec.environments})"
        )
    return spec


def demonstration(
    scene: Scene,
    skill: str,
    seed: int,
    index: int,
    *,
    tool: str | None = None,
    environment: str | None = None,
    **params: Any,
) -> Demonstration:
    """Demonstration ``index`` of the seeded series ``(skill, seed)``.

    It draws from ``SeedSequence([seed, crc32(skill), index])``: the skills' series are
    independent and the random choices of demonstration ``index`` do not depend on the
    others. The recorded numbers also depend slightly on the scene's history (Bullet
    warm-starts its contact solver; measured: forces up to 1 N apart for the same
    demonstration made first in a fresh scene or after another one), so bitwise
    reproduction needs the same sequence of calls — as :func:`synthesize` and
    :func:`~.dataset.build_dataset` (a fresh scene per fixed chunk) make.
    """
    rng = np.random.default_rng(np.random.SeedSequence([seed, zlib.crc32(skill.encode()), index]))
    demo = script(skill).run(scene, rng, tool=tool, environment=environment, **params)
    # one way of doing the skill (a path shape, a hole type, …) that a leave-one-family-out
    # evaluation holds out; the scripts name it, else the environment stands for it
    family = demo.attributes.get("family") or f"{skill}:{demo.environment or 'any'}"
    attributes = {**demo.attributes, "family": family, "seed": seed, "index": index}
    attributes["hash"] = f"teaching-sim:{skill}:{seed}:{index}"
    return demo.replace(name=f"{skill}/{seed}/{index}", attributes=attributes)


def synthesize(
    skill: str,
    n: int,
    seed: int,
    *,
    tool: str | None = None,
    environment: str | None = None,
    progress: Callable[[int], None] | None = None,
    scene: Scene | None = None,
    **params: Any,
) -> list[Demonstration]:
    """``n`` simulated teaching demonstrations of ``skill`` (a KROCO class), seeded.

    One scene serves all of them (the robot and the props are reset between them); the
    same ``(skill, n, seed)`` gives identical arrays.

    Args:
        tool, environment: fix the tool / environment (random per demonstration when
            ``None``); see :data:`SCRIPTS` for the choices.
        progress: called with the number of finished demonstrations.
        scene: a scene to reuse (made and closed here when ``None``).
        params: extra keyword arguments of the script (e.g. ``force``).

    Raises:
        ValueError: unknown skill, unsupported tool or environment.
    """
    check_request(skill, tool, environment)
    own = scene is None
    scene = make_scene() if scene is None else scene
    try:
        demos = []
        for i in range(n):
            demos.append(
                demonstration(scene, skill, seed, i, tool=tool, environment=environment, **params)
            )
            if progress is not None:
                progress(i + 1)
        return demos
    finally:
        if own:
            scene.close()


__all__ = ["SCRIPTS", "Script", "check_request", "demonstration", "script", "synthesize"]
