"""Compliant tools and a curved surface (issue 11): sponge and pad presses, slides over
the drum.

Measured from the recorded data of seeded demonstrations: how far the TCP sinks per
newton (the compliance the KB states through ``fof:contactStiffness``), and, on the drum,
that the slide keeps contact while the force the wrist feels turns with the surface.
"""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.model import FORCE, POSITION, Demonstration
from fof_framework.demo.teaching import demonstration
from fof_framework.demo.teaching.quality import label_span, physics_checks
from fof_framework.demo.teaching.scene import COMPLIANT_TOOLS
from fof_framework.demo.teaching.skills import (
    DRUM,
    DRUM_CENTRE,
    DRUM_RADIUS,
    PUSH_TOOLS,
    SLIDE_SURFACES,
    SURFACE_TOOLS,
)
from fof_framework.demo.teaching.synthesis import check_request
from tests.demo.teaching.test_skills import scene  # noqa: F401  (module-scoped fixture)

pytestmark = pytest.mark.sim

SEED = 13


def _sinking(demo: Demonstration) -> float:
    """How far the TCP goes down per newton of force while the tool presses, m/N (the
    slope of a line fitted to TCP height against ‖f‖ above 3 N)."""
    f = np.linalg.norm(demo.data[:, FORCE], axis=1)
    pressing = f > 3.0
    slope = np.polyfit(f[pressing], demo.data[pressing, POSITION][:, 2], 1)[0]
    return float(-slope)


def test_compliant_tools_are_for_the_surface_skills_only() -> None:
    assert set(COMPLIANT_TOOLS) <= set(SURFACE_TOOLS)
    assert not set(COMPLIANT_TOOLS) & set(PUSH_TOOLS)
    with pytest.raises(ValueError, match="tool 'sponge' is not supported"):
        check_request("push", "sponge")
    with pytest.raises(ValueError, match="tool 'sponge' is not supported"):
        check_request("insert", "sponge")


def test_a_sponge_gives_way_a_pad_a_little_a_cylinder_not(scene) -> None:  # noqa: F811
    sink = {
        tool: _sinking(
            demonstration(scene, "press", SEED, 0, tool=tool, environment="table", style="slow")
        )
        for tool in ("sponge", "pad", "cylinder")
    }
    # measured 0.64, 0.086 and 0.001 mm/N
    assert 0.4e-3 < sink["sponge"] < 1.2e-3, sink
    assert 0.05e-3 < sink["pad"] < 0.3e-3, sink
    assert sink["cylinder"] < 0.02e-3, sink


@pytest.fixture(scope="module")
def drum_slides(scene):  # noqa: F811
    """Slides over the drum with a rigid and a compliant tool, and a slide on the paper
    made right after one (the drum must be out of its way)."""
    demos = [
        demonstration(scene, "press_and_slide", SEED, i, environment="drum", tool=tool, path=path)
        for i, (tool, path) in enumerate((("cylinder", "line"), ("sponge", "circle")))
    ]
    after = demonstration(scene, "press_and_slide", SEED, 2, environment="paper", path="line")
    return demos, after, scene.world.pose_of(DRUM).position


def test_the_drum_is_a_slide_surface() -> None:
    assert "drum" in SLIDE_SURFACES
    with pytest.raises(ValueError, match="environment 'drum' is not supported"):
        check_request("press", environment="drum")


def test_slides_over_the_drum_keep_contact_and_follow_its_curve(drum_slides) -> None:
    demos, _, _ = drum_slides
    for result in physics_checks(demos):
        assert result.passed == result.checked, (result.name, result.failures, result.worst)
    for demo in demos:
        assert demo.environment == "drum"
        assert demo.attributes["family"].startswith("press_and_slide:")
        span = label_span(demo, "press_and_slide")
        assert span is not None
        f = demo.data[span, FORCE]
        pressing = np.linalg.norm(f, axis=1) > 5.0
        # measured 0.86 and 0.88: the rest is the force ramping in and out
        assert pressing.mean() > 0.7, f"{demo.tool}: pressing {pressing.mean():.2f}"
        # the tool presses into the drum, towards its axis: the force points against the
        # direction from the axis centre to the TCP (which also has a part along the axis,
        # ≤ 5 cm of ≥ 15 cm), and the TCP stays outside the drum
        p = demo.data[span, POSITION][pressing]
        out = p - DRUM_CENTRE
        f_in = f[pressing]
        cos = -np.einsum("ij,ij->i", f_in, out) / (
            np.linalg.norm(f_in, axis=1) * np.linalg.norm(out, axis=1)
        )
        assert np.median(cos) > 0.8, demo.tool
        # the force's direction turns with the surface along the way
        units = f_in / np.linalg.norm(f_in, axis=1, keepdims=True)
        spread = np.degrees(np.arccos(np.clip(units @ np.median(units, axis=0), -1, 1)))
        assert spread.max() > 3.0, demo.tool
        assert np.all(np.linalg.norm(out, axis=1) > DRUM_RADIUS), demo.tool


def test_the_drum_is_parked_after_its_slide(drum_slides) -> None:
    _, after, drum_position = drum_slides
    assert np.linalg.norm(drum_position[:2] - DRUM_CENTRE[:2]) > 1.0
    for result in physics_checks([after]):
        assert result.passed == result.checked, (result.name, result.failures, result.worst)
