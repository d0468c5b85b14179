"""Simulated kinesthetic teaching: physics sanity measured from the recorded data."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.io import read_kroco, write_kroco
from fof_framework.demo.model import FORCE, Demonstration
from fof_framework.demo.teaching import make_scene, minimum_jerk, synthesize
from fof_framework.demo.teaching.cli_hooks import synth_command
from fof_framework.demo.teaching.skills import press

pytestmark = pytest.mark.sim


def test_minimum_jerk_profile():
    u = np.linspace(0, 1, 11)
    s = minimum_jerk(u)
    assert s[0] == 0 and s[-1] == pytest.approx(1.0) and s[5] == pytest.approx(0.5)
    assert np.all(np.diff(s) >= 0)


@pytest.fixture(scope="module")
def demos():
    return {
        "touch": synthesize("touch", 3, 3),
        "press": synthesize("press", 3, 3),
        "press_and_slide": synthesize("press_and_slide", 3, 3),
        "push": synthesize("push", 2, 3),
    }


def _contact(demo: Demonstration, label: str) -> slice:
    segs = [s for s in demo.segments if s.label == label]
    return slice(segs[0].start, segs[-1].end)


def test_press_peak_within_20_percent(demos):
    for d in demos["press"]:
        peak = -d.data[_contact(d, "press"), 9].min()
        assert abs(peak - d.attributes["force"]) <= 0.2 * d.attributes["force"], peak


def test_touch_light_and_brief(demos):
    for d in demos["touch"]:
        norm = np.linalg.norm(d.data[:, FORCE], axis=1)
        assert norm.max() < 10.0
        assert (norm > 1.0).sum() / d.sample_rate < 0.5


def test_press_and_slide_keeps_contact(demos):
    for d in demos["press_and_slide"]:
        segs = [s for s in d.segments if s.label == "press_and_slide"]
        fz = -d.data[segs[0].start + 15 : segs[0].end - 12, 9]  # slide phase
        lifted = fz < 1.0
        run = max(
            (len(r) for r in "".join("1" if x else "0" for x in lifted).split("0")), default=0
        )
        assert run / d.sample_rate <= 0.1
        assert np.median(fz) == pytest.approx(d.attributes["force"], rel=0.25)


def test_push_moves_box(demos):
    for d in demos["push"]:
        assert d.attributes["box_displacement"] >= 0.02


def test_no_force_spikes(demos):
    for ds in demos.values():
        for d in ds:
            assert np.linalg.norm(d.data[:, FORCE], axis=1).max() < 100.0


def test_static_press_matches_contact_forces():
    contact_sum = {}
    with make_scene() as scene:
        robot = scene.robot

        def log(i, state):
            cps = [
                c
                for link in robot.fingers
                for c in scene.world.contacts(robot.body, link_a=link)
                if c.body_b != robot.body
            ]
            if cps and np.linalg.norm(state.joint_velocities) < 0.01:
                # tool on environment = minus the environment's force on the fingers
                contact_sum[i] = -np.sum([c.force_on_a for c in cps], axis=0)

        demo = press(
            scene, np.random.default_rng(0), environment="paper", force=15.0, on_sample=log
        )
    static = [i for i, f in contact_sum.items() if f[2] < -10.0]
    assert len(static) > 10
    errors = [np.abs(demo.data[i, FORCE] - contact_sum[i]).max() for i in static]
    assert max(errors) < 1.0


def test_synth_command_writes_kroco(tmp_path):
    out = tmp_path / "touch.h5"
    synth_command("touch", 1, 5, out)
    (demo,) = read_kroco(out)
    assert demo.label == "touch" and demo.tool == "fingers"


def test_unknown_skill_and_tool():
    with pytest.raises(ValueError, match="no teaching script"):
        synthesize("insert", 1, 0)
    with pytest.raises(ValueError, match="not supported"):
        synthesize("press", 1, 0, tool="stamp")


def test_seed_determinism_and_roundtrip(demos, tmp_path):
    again = synthesize("press", 3, 3)
    for a, b in zip(demos["press"], again, strict=True):
        np.testing.assert_array_equal(a.data, b.data)
    everything = [d for ds in demos.values() for d in ds]
    for d in everything:
        assert d.source == "teaching-sim" and d.tool == "fingers" and d.environment
        assert d.sample_rate == 50.0 and len(d.segments) == 3
        Demonstration(d.data, label=d.label, segments=d.segments)
    path = tmp_path / "teach.h5"
    write_kroco(path, everything)
    back = read_kroco(path)
    assert [d.label for d in back] == [d.label for d in everything]
    for a, b in zip(everything, back, strict=True):
        np.testing.assert_allclose(a.data, b.data, atol=1e-12)
        assert (a.tool, a.environment) == (b.tool, b.environment)


@pytest.mark.sim
def test_fof_demo_synth_writes_a_kroco_file(tmp_path) -> None:
    from fof_framework.demo.io import read_kroco

    from ..conftest import run_fof

    out = tmp_path / "touch.h5"
    result = run_fof(
        "demo", "synth", "--skill", "touch", "--n", "2", "--seed", "3", "--out", str(out)
    )
    assert result.returncode == 0, result.stderr
    demos = read_kroco(out)
    assert len(demos) == 2 and all(d.label == "touch" for d in demos)
    bad = run_fof("demo", "synth", "--skill", "fly", "--out", str(tmp_path / "x.h5"))
    assert bad.returncode == 2 and "unknown teaching skill 'fly'" in bad.stderr
