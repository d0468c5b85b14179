"""θ = f(X) of the contact skills on teaching-simulator demonstrations (thesis 8.1.1).

The teaching scene puts its props where each demonstration needs them; the KB here is
told where (as a person modelling the workcell would), then each skill's mapping must
find the demonstrated object in the KB and the demonstrated force, path or angle."""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np
import pytest

from fof_framework.demo.teaching import demonstration, make_scene
from fof_framework.skill import ParameterizationError, SkillRegistry
from fof_framework.skill_support import surface_point

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def scene():
    with make_scene() as scene:
        yield scene


@contextmanager
def _kb_follows_the_props(scene):
    """Record where the demonstration puts props; afterwards the KB has them there."""
    moved = {}
    world = scene.world
    original = world.set_pose

    def record(body, pose):
        original(body, pose)
        artifact = world.artifact_of(body)
        if artifact is not None and "teaching_tool" not in str(artifact):  # in the hand
            moved[artifact] = pose

    world.set_pose = record
    try:
        yield
    finally:
        del world.set_pose
    kb = scene.kb
    for artifact, pose in moved.items():
        parent = kb.local_pose(artifact)[0]
        kb.set_pose(artifact, parent, kb.world_pose(parent).inverse() @ pose)


def _demo(scene, skill: str, index: int):
    with _kb_follows_the_props(scene):
        return demonstration(scene, skill, 0, index)


def _parameterize(scene, skill: str, demo):
    return SkillRegistry.default().skill_class(skill)().parameterize(demo, scene.kb)


@pytest.mark.parametrize("index", [1, 2, 3])
def test_press_finds_the_pressed_artifact_and_the_force(scene, index: int) -> None:
    demo = _demo(scene, "press", index)
    params = _parameterize(scene, "press", demo)
    assert scene.kb.qname(params["target"]) == f"vw:{demo.environment}"
    assert params["force"] == pytest.approx(demo.attributes["force"], rel=0.25)
    assert params["hold_time"] > 0.0
    # the offsets put the press where the teacher pressed, relative to the target
    peak = int(np.argmax(np.linalg.norm(demo.force, axis=1)))
    spot = surface_point(scene.kb, params["target"], params)
    assert np.hypot(*(spot[:2] - demo.position[peak][:2])) < 0.001


@pytest.mark.parametrize("index", [0, 1])
def test_press_and_slide_takes_the_stroke_relative_to_the_surface(scene, index: int) -> None:
    demo = _demo(scene, "press_and_slide", index)
    params = _parameterize(scene, "press_and_slide", demo)
    assert scene.kb.qname(params["target"]) == f"vw:{demo.environment}"
    assert params["force"] == pytest.approx(demo.attributes["force"], rel=0.3)
    assert 0.01 <= params["length"] <= demo.attributes["slide_length"] + 0.01
    assert -180.0 <= params["direction_deg"] <= 180.0 and params["speed"] > 0.0


def test_push_finds_the_object_distance_and_direction(scene) -> None:
    demo = _demo(scene, "push", 1)
    params = _parameterize(scene, "push", demo)
    assert scene.kb.qname(params["object"]) == f"vw:teaching_push_{demo.environment}"
    assert params["distance"] == pytest.approx(demo.attributes["push_distance"], abs=0.015)
    assert abs(params["direction_deg"]) < 20.0  # pushed along +x


def test_turn_finds_the_mechanism_and_the_angle(scene) -> None:
    demo = _demo(scene, "turn", 2)  # the teaching knob stands on the workcell's valve
    params = _parameterize(scene, "turn", demo)
    assert scene.kb.qname(params["mechanism"]) == "vw:valve"
    assert abs(params["angle"]) == pytest.approx(abs(demo.attributes["turned"]), abs=0.15)


def test_contour_finds_the_box_and_its_face(scene) -> None:
    demo = _demo(scene, "contour", 2)
    params = _parameterize(scene, "contour", demo)
    assert scene.kb.design(scene.kb.design_of(params["target"])).geometry.kind == "box"
    assert params["edge"] in {"+x", "-x", "+y", "-y"}
    assert params["force"] == pytest.approx(demo.attributes["force"], rel=0.3)


def test_hand_over_waits_for_half_the_demonstrated_pull(scene) -> None:
    demo = _demo(scene, "hand_over", 0)
    params = _parameterize(scene, "hand_over", demo)
    peak = float(np.linalg.norm(demo.force, axis=1).max())
    assert params["pull_threshold"] == pytest.approx(max(5.0, 0.5 * peak), abs=0.1)


@pytest.mark.parametrize("skill", ["press", "press_and_slide", "contour", "push", "turn"])
def test_a_segment_without_contact_names_the_skill(scene, skill: str) -> None:
    demo = _demo(scene, skill, 1)
    quiet = demo.slice(0, 10)
    with pytest.raises(ParameterizationError, match=f"^{skill}: the demonstration has no contact"):
        _parameterize(scene, skill, quiet)


def test_a_press_over_nothing_of_the_kb_is_rejected(scene) -> None:
    demo = _demo(scene, "press", 1)
    data = np.array(demo.data)
    data[:, 0] += 2.0  # two metres beside the table
    with pytest.raises(ParameterizationError, match="press: no artifact of the KB has its top"):
        _parameterize(scene, "press", demo.replace(data=data))


def test_a_hand_over_needs_a_held_object(scene) -> None:
    demo = _demo(scene, "hand_over", 0)
    data = np.array(demo.data)
    data[:, 14] = 0.0
    with pytest.raises(ParameterizationError, match="nothing is held"):
        _parameterize(scene, "hand_over", demo.replace(data=data))
