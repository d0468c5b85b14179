"""Simulated kinesthetic teaching: physics sanity measured from the recorded data."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.constants import FORCE_THRESHOLD
from fof_framework.demo.io import read_kroco, write_kroco
from fof_framework.demo.model import FORCE, Demonstration
from fof_framework.demo.teaching import TOOLS, demonstration, make_scene, minimum_jerk, synthesize
from fof_framework.demo.teaching.cli_hooks import synth_command
from fof_framework.demo.teaching.quality import label_span, physics_checks
from fof_framework.demo.teaching.skills import (
    PUSH_OBJECTS,
    PUSH_TOOLS,
    SLIDE_SURFACES,
    SURFACES,
    press,
    surface_frame,
)

pytestmark = pytest.mark.sim


def test_minimum_jerk_profile():
    u = np.linspace(0, 1, 11)
    s = minimum_jerk(u)
    assert s[0] == 0 and s[-1] == pytest.approx(1.0) and s[5] == pytest.approx(0.5)
    assert np.all(np.diff(s) >= 0)


@pytest.fixture(scope="module")
def scene():
    with make_scene() as sc:
        yield sc


@pytest.fixture(scope="module")
def demos(scene):
    """Every surface script, every tool and surface at least once."""
    out: dict[str, list[Demonstration]] = {"touch": [], "press": [], "press_and_slide": []}
    for i, tool in enumerate(TOOLS):
        touched, pressed = SURFACES[i % len(SURFACES)], SURFACES[-1 - i % len(SURFACES)]
        out["touch"].append(demonstration(scene, "touch", 3, i, tool=tool, environment=touched))
        out["press"].append(demonstration(scene, "press", 3, i, tool=tool, environment=pressed))
        env = SLIDE_SURFACES[i % len(SLIDE_SURFACES)]
        out["press_and_slide"].append(
            demonstration(scene, "press_and_slide", 3, i, tool=tool, environment=env)
        )
    out["push"] = [
        demonstration(scene, "push", 3, i, tool=tool, environment=PUSH_OBJECTS[i % 2])
        for i, tool in enumerate(PUSH_TOOLS)
    ]
    return out


def _passes(demos: list[Demonstration], check: str) -> None:
    """Every demonstration passes the physics check ``check`` of ``fof dataset check``."""
    (result,) = [r for r in physics_checks(demos) if r.name == check]
    assert result.checked == len(demos), result
    assert result.passed == result.checked, (result.failures, result.worst)


def test_press_peak_within_20_percent(demos):
    _passes(demos["press"], "press peak error")


def test_tools_are_held_and_named(demos):
    for ds in demos.values():
        for d in ds:
            held = d.data[:, 14]
            if d.tool == "fingers":
                assert np.all(held == -1)
            else:
                assert np.all(held == 1) and np.all(d.data[:, 13] > 0.1), d.tool
    assert {d.tool for d in demos["press"]} == set(TOOLS)
    assert {d.environment for d in demos["press"]} == set(SURFACES)


def test_ramp_inclination_is_random_and_bounded(scene):
    normals = []
    for seed in range(5):
        frame = surface_frame(scene, np.random.default_rng(seed), "ramp")
        normals.append(frame.normal)
        angle = np.degrees(np.arccos(frame.normal[2]))
        assert 10.0 <= angle <= 35.0
    assert np.ptp(np.array(normals)[:, :2], axis=0).max() > 0.1


def test_touch_light_and_brief(demos):
    _passes(demos["touch"], "touch peak ‖f‖ [N]")
    for d in demos["touch"]:  # and over the contact threshold
        assert np.linalg.norm(d.data[:, FORCE], axis=1).max() > FORCE_THRESHOLD


def test_press_and_slide_keeps_contact(demos):
    _passes(demos["press_and_slide"], "slide lift-off [s]")
    _passes(demos["press_and_slide"], "slide force error")


def test_push_moves_the_object_with_a_firm_hand(demos):
    _passes(demos["push"], "push displacement [m]")
    for d in demos["push"]:
        pushing = label_span(d, "push")
        assert np.linalg.norm(d.data[pushing, FORCE], axis=1).max() > FORCE_THRESHOLD


def test_no_force_spikes(demos):
    _passes([d for ds in demos.values() for d in ds], "peak ‖f‖ [N]")


@pytest.mark.parametrize("tool", ["fingers", "cylinder"])
def test_static_press_matches_contact_forces(scene, tool, monkeypatch):
    # the physics, not the sensor: an ideal sensor but for white noise (no bias, drift,
    # payload error, filter or jitter, which tests/demo/teaching/test_sensor.py covers)
    from fof_framework.demo.teaching import scene as scene_module
    from fof_framework.demo.teaching.sensor import SensorSetup

    monkeypatch.setattr(
        scene_module.SensorSetup,
        "draw",
        lambda rng, *, force_sigma, torque_sigma: SensorSetup.noise_only(force_sigma, torque_sigma),
    )
    contact_sum = {}
    robot = scene.robot

    def log(i, state):
        held = robot.held_body()
        if held is None:
            cps = [
                c
                for link in robot.fingers
                for c in scene.world.contacts(robot.body, link_a=link)
                if c.body_b != robot.body
            ]
        else:
            cps = [c for c in scene.world.contacts(held) if c.body_b != robot.body]
        if cps and np.linalg.norm(state.joint_velocities) < 0.01:
            # tool on environment = minus the environment's force on the tool
            contact_sum[i] = -np.sum([c.force_on_a for c in cps], axis=0)

    demo = press(
        scene,
        np.random.default_rng(0),
        tool=tool,
        environment="paper",
        force=15.0,
        style="ramp",  # one held press: the other styles hold shorter or not at all
        on_sample=log,
    )
    static = [i for i, f in contact_sum.items() if f[2] < -10.0]
    assert len(static) > 10
    errors = [np.abs(demo.data[i, FORCE] - contact_sum[i]).max() for i in static]
    # the record averages the sub-steps of a period, the contact sum is its last sub-step:
    # they agree closely, but a held tool's contact may chatter for a sample (measured: one
    # sample of 14 read 3.4 N apart)
    assert np.percentile(errors, 90) < 1.0
    assert max(errors) < 4.0


def test_synth_command_writes_kroco(tmp_path):
    out = tmp_path / "touch.h5"
    synth_command("touch", 1, 5, out)
    (demo,) = read_kroco(out)
    assert demo.label == "touch" and demo.tool in TOOLS


def test_unknown_skill_tool_and_environment():
    with pytest.raises(ValueError, match="no teaching script"):
        synthesize("juggle", 1, 0)
    with pytest.raises(ValueError, match="not supported"):
        synthesize("press", 1, 0, tool="stamp")
    with pytest.raises(ValueError, match="environment 'ink_pad' is not supported"):
        synthesize("press_and_slide", 1, 0, environment="ink_pad")


@pytest.mark.slow
def test_seed_determinism_and_roundtrip(demos, tmp_path):
    once, again = synthesize("press", 2, 3), synthesize("press", 2, 3)
    for a, b in zip(once, again, strict=True):
        np.testing.assert_array_equal(a.data, b.data)
    assert once[0].tool != once[1].tool or once[0].environment != once[1].environment
    # the random choices of a demonstration do not depend on the ones before it
    alone = demonstration(make_scene(), "press", 3, 1)
    assert alone.attributes == {**once[1].attributes}
    assert (alone.tool, alone.environment) == (once[1].tool, once[1].environment)
    everything = [d for ds in demos.values() for d in ds]
    for d in everything:
        assert d.source == "teaching-sim" and d.tool in TOOLS and d.environment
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
    from tests.conftest import run_fof

    out = tmp_path / "touch.h5"
    result = run_fof(
        "demo", "synth", "--skill", "touch", "--n", "2", "--seed", "3", "--out", str(out)
    )
    assert result.returncode == 0, result.stderr
    demos = read_kroco(out)
    assert len(demos) == 2 and all(d.label == "touch" for d in demos)
    bad = run_fof("demo", "synth", "--skill", "fly", "--out", str(tmp_path / "x.h5"))
    assert bad.returncode == 2 and "no teaching script for 'fly'" in bad.stderr


@pytest.mark.sim
def test_fof_demo_synth_makes_the_family_asked_for(tmp_path) -> None:
    from tests.conftest import run_fof

    out = tmp_path / "probe.h5"
    args = ("demo", "synth", "--skill", "touch", "--variant", "probe", "--n", "2")
    result = run_fof(*args, "--tool", "sponge", "--out", str(out))
    assert result.returncode == 0, result.stderr
    demos = read_kroco(out)
    assert [d.attributes["family"] for d in demos] == ["touch:probe"] * 2
    assert {d.tool for d in demos} == {"sponge"}
    x = str(tmp_path / "x.h5")
    bad = run_fof("demo", "synth", "--skill", "touch", "--variant", "wobble", "--out", x)
    assert bad.returncode == 2 and "variant 'wobble' is not supported" in bad.stderr
    assert "probe" in bad.stderr
    bad = run_fof("demo", "synth", "--skill", "contour", "--variant", "hexagon", "--out", x)
    assert bad.returncode == 2 and "choose it with the environment" in bad.stderr
    assert "hexagon" in bad.stderr
    assert not (tmp_path / "x.h5").exists()


def test_teaching_styles_change_the_person_not_the_task():
    from fof_framework.demo.teaching.scene import TEACHER_STYLES, make_teacher

    with pytest.raises(ValueError, match="unknown teaching style 'sloppy'"):
        make_scene(teacher="sloppy")
    with make_scene(teacher="brisk") as scene:
        speeds = [make_teacher(scene, np.random.default_rng(i)).human.speed for i in range(20)]
        lo, hi = TEACHER_STYLES["brisk"].speed
        assert lo <= min(speeds) and max(speeds) <= hi
        demo = demonstration(scene, "press", 1, 0)
        assert demo.attributes["speed"] >= lo
