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
    """A teaching script and what it can be asked for.

    ``variants`` are the ways of doing the skill the script's keyword ``variant_keyword``
    selects (family ``<skill>:<variant>``); scripts without one name their family after
    the environment.
    """

    run: Callable[..., Demonstration]
    tools: tuple[str, ...]
    environments: tuple[str, ...]
    variant_keyword: str | None = None
    variants: tuple[str, ...] = ()


SCRIPTS: dict[str, Script] = {
    "touch": Script(
        skills.touch, skills.SURFACE_TOOLS, skills.SURFACES, "style", skills.TOUCH_STYLES
    ),
    "press": Script(
        skills.press, skills.SURFACE_TOOLS, skills.SURFACES, "style", skills.PRESS_STYLES
    ),
    "press_and_slide": Script(
        skills.press_and_slide,
        skills.SURFACE_TOOLS,
        skills.SLIDE_SURFACES,
        "path",
        skills.SLIDE_PATHS,
    ),
    "contour": Script(contour.contour, contour.TOOLS, contour.ENVIRONMENTS),
    "insert": Script(insert.insert, insert.TOOLS, insert.ENVIRONMENTS, "family", insert.VARIANTS),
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


def check_request(
    skill: str,
    tool: str | None = None,
    environment: str | None = None,
    variant: str | None = None,
) -> Script:
    """The script of ``skill`` if it supports ``tool``, ``environment`` and ``variant``
    (``None``: any); ``ValueError`` naming the choices otherwise."""
    spec = script(skill)
    if variant is not None and variant not in spec.variants:
        if not spec.variants:
            raise ValueError(
                f"{skill}: the way of doing it is its environment; choose it with the "
                f"environment (one of {spec.environments}), not a variant"
            )
        raise ValueError(
            f"{skill}: variant {variant!r} is not supported (expected one of {spec.variants})"
        )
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
    variant: str | None = None,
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
        variant: fix the way of doing the skill (``Script.variants``: a touch or press
            style, a slide path, an insert variant).
        progress: called with the number of finished demonstrations.
        scene: a scene to reuse (made and closed here when ``None``).
        params: extra keyword arguments of the script (e.g. ``force``).

    Raises:
        ValueError: unknown skill, unsupported tool, environment or variant.
    """
    spec = check_request(skill, tool, environment, variant)
    if variant is not None and spec.variant_keyword is not None:
        params = {**params, spec.variant_keyword: variant}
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
