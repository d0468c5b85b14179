"""Teaching scripts contour and insert: physics sanity measured from the recorded data."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.model import FORCE, POSITION, Demonstration
from fof_framework.demo.teaching import make_scene
from fof_framework.demo.teaching.contour import ENVIRONMENTS as CONTOUR_ENVS
from fof_framework.demo.teaching.contour import TOOLS as CONTOUR_TOOLS
from fof_framework.demo.teaching.contour import contour
from fof_framework.demo.teaching.insert import ENVIRONMENTS as INSERT_ENVS
from fof_framework.demo.teaching.insert import TOOLS as INSERT_TOOLS
from fof_framework.demo.teaching.insert import insert
from fof_framework.demo.teaching.quality import label_span, longest_run

pytestmark = pytest.mark.sim

RATE = 50.0
CONTOUR_CASES = [
    ("wood_form", "cylinder", 1),
    ("wood_form", "short_cylinder", 2),
    ("box_corner", "cylinder", 3),
    ("box_corner", "short_cylinder", 4),
    ("ellipse", "cylinder", 5),
    ("hexagon", "cylinder", 6),
    ("hexagon", "short_cylinder", 7),
    ("ring_inside", "cylinder", 8),
]
INSERT_CASES = [
    ("deep_block", "cylinder", 1),
    ("deep_block", "bar", 2),
    ("shallow_block", "short_cylinder", 3),
    ("shallow_block", "bar", 4),
]


@pytest.fixture(scope="module")
def scene():
    with make_scene() as s:
        yield s


@pytest.fixture(scope="module")
def demos(scene):
    """The demonstrations, the first insert case first (the determinism test repeats it on
    a fresh scene)."""
    out: dict[str, list] = {"contour": [], "insert": []}
    runs = [("insert", INSERT_CASES[0])] + [("contour", c) for c in CONTOUR_CASES]
    runs += [("insert", c) for c in INSERT_CASES[1:]]
    for script, (env, tool, seed) in runs:
        fn = contour if script == "contour" else insert
        out[script].append(fn(scene, np.random.default_rng(seed), tool=tool, environment=env))
    return out


def _segment(demo: Demonstration, label: str) -> slice:
    span = label_span(demo, label)
    assert span is not None, f"no {label} segment"
    return span


def test_metadata_and_labels(demos):
    for d, (env, tool, _) in zip(demos["contour"], CONTOUR_CASES, strict=True):
        assert (d.label, d.environment, d.tool) == ("contour", env, tool)
        assert d.segments[0].label == "approach"
        assert d.segments[-1].label == "retreat"
        assert "contour" in {s.label for s in d.segments}
    for d, (env, tool, _) in zip(demos["insert"], INSERT_CASES, strict=True):
        assert (d.label, d.environment, d.tool) == ("insert", env, tool)
        assert {s.label for s in d.segments} == {"approach", "insert", "retreat"}
    assert set(CONTOUR_ENVS) >= {"wood_form", "box_corner", "ellipse"} and len(CONTOUR_TOOLS) >= 2
    assert len(INSERT_ENVS) >= 2 and len(INSERT_TOOLS) >= 2


def test_no_force_spikes(demos):
    for d in demos["contour"] + demos["insert"]:
        assert np.linalg.norm(d.data[:, FORCE], axis=1).max() < 100.0


def _follow(d: Demonstration) -> tuple[slice, np.ndarray]:
    """The steady part of the contour phase: from the force first reaching half the set
    point to its last sample above half."""
    seg = _segment(d, "contour")
    f = d.data[seg, FORCE]
    norm = np.linalg.norm(f, axis=1)
    above = np.flatnonzero(norm > 0.5 * d.attributes["force"])
    return slice(seg.start + above[0], seg.start + above[-1] + 1), norm[above[0] : above[-1] + 1]


def test_contour_keeps_a_steady_normal_force(demos):
    for d in demos["contour"]:
        window, norm = _follow(d)
        target = d.attributes["force"]
        assert 3.0 <= target <= 12.0
        assert window.stop - window.start > RATE  # at least a second of following
        assert 0.7 * target <= np.median(norm) <= 1.3 * target, (np.median(norm), target)
        assert np.percentile(norm, 95) < 2.0 * target + 2.0
        assert longest_run(norm < 1.0) / RATE <= 0.15  # no contact loss


def test_contour_force_direction_rotates_with_the_wall(demos):
    for d, (env, _, _) in zip(demos["contour"], CONTOUR_CASES, strict=True):
        window, norm = _follow(d)
        f = d.data[window, FORCE][norm > 0.5 * d.attributes["force"]]  # direction well defined
        angle = np.degrees(np.unwrap(np.arctan2(-f[:, 1], -f[:, 0])))  # the outward normal
        turned = angle[-5:].mean() - angle[:5].mean()
        assert abs(turned - d.attributes["turn"]) <= 30.0, (turned, d.attributes["turn"])
        if env == "box_corner":
            assert abs(abs(turned) - 90.0) <= 30.0
        elif env == "hexagon":  # 60° at each of its corners
            assert abs(abs(turned) - 60.0 * d.attributes["corners"]) <= 30.0
        elif env == "ring_inside":  # a concave wall: the tool presses outward, off the axis
            centre = np.array(d.attributes["centre"])
            radial = d.data[window, POSITION][norm > 0.5 * d.attributes["force"], :2] - centre
            assert np.median(np.einsum("ij,ij->i", f[:, :2], radial)) > 0.0
        else:
            assert 60.0 - 30.0 <= abs(d.attributes["turn"]) <= 150.0


def test_insert_goes_in_after_a_search(demos):
    for d in demos["insert"]:
        a = d.attributes
        assert a["depth_reached"] > 0.005, a  # deeper than the hole entry (from the sim)
        assert a["depth_final"] > 0.005
        assert 0.0003 <= a["clearance"] <= 0.002  # tight 0.3-0.8 mm or loose 0.8-2 mm
        assert np.all(d.data[:, 14] == 1)  # the peg is held throughout
        norm = np.linalg.norm(d.data[:, FORCE], axis=1)
        assert norm.max() < 60.0
        # the peg drops when the TCP sinks below the height at which the tip touches
        seg = _segment(d, "insert")
        entry = a["hole_top_z"] + a["reach"]
        z = d.data[seg, 2]
        dropped = np.flatnonzero(z < entry - 0.003)
        assert dropped.size, "never dropped in"
        before = d.data[seg.start : seg.start + dropped[0], FORCE]
        # a direct or tilted insert need not touch the top, nor one onto a chamfer
        if a["search"] == "spiral" and not a["chamfered"]:
            assert (np.abs(before[:, 2]) > 1.0).sum() >= 3  # touched the top face first


@pytest.mark.slow
def test_deterministic_on_a_fresh_scene(demos):
    """Same seed on a fresh scene, the first demonstration there as in the module scene."""
    env, tool, seed = INSERT_CASES[0]
    with make_scene() as fresh:
        again = insert(fresh, np.random.default_rng(seed), tool=tool, environment=env)
    np.testing.assert_array_equal(again.data, demos["insert"][0].data)
    assert again.attributes == demos["insert"][0].attributes
    env, tool, seed = CONTOUR_CASES[0]
    with make_scene() as fresh:
        a = contour(fresh, np.random.default_rng(seed), tool=tool, environment=env)
    with make_scene() as fresh:
        b = contour(fresh, np.random.default_rng(seed), tool=tool, environment=env)
    np.testing.assert_array_equal(a.data, b.data)
    assert a.attributes == b.attributes


def test_unknown_tool_or_environment_is_rejected(scene):
    with pytest.raises(ValueError, match="tool"):
        contour(scene, np.random.default_rng(0), tool="hammer")
    with pytest.raises(ValueError, match="environment"):
        insert(scene, np.random.default_rng(0), environment="nowhere")
