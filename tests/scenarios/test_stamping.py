"""A whole demonstrated task becomes parameterized steps and runs on a moved paper."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.geometry import Pose
from fof_framework.kb import KnowledgeBase
from fof_framework.parameterization import is_whole_task, steps_from_sequence
from fof_framework.resources import example_workcell
from fof_framework.scenarios import (
    NEW_PAPER_POSES,
    run_stamping,
    stamping_demonstration,
    stamping_task,
)
from fof_framework.skill import ParameterizationError, SkillRegistry

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def demo():
    return stamping_demonstration(5)


@pytest.fixture()
def kb() -> KnowledgeBase:
    kb = KnowledgeBase()
    kb.load(example_workcell())
    return kb


def test_the_sequence_becomes_pick_press_press_place_in_kb_frames(demo, kb) -> None:
    assert is_whole_task(demo)
    before = len(kb)
    steps = steps_from_sequence(demo, kb, file="stamping.h5", index=0)
    assert len(kb) == before and kb.held_artifact("vw:gripper") is None  # given back
    assert [s.step.skill for s in steps] == ["pick", "press", "press", "place"]
    pick, ink, paper, place = (s.step.params for s in steps)
    q = kb.qname
    assert (q(kb.iri(pick["object"])), q(kb.iri(pick["storage"]))) == (
        "vw:StampDesign",
        "vw:stamp_holder",
    )
    assert q(kb.iri(ink["target"])) == "vw:ink_pad" and q(kb.iri(paper["target"])) == "vw:paper"
    assert q(kb.iri(place["place"])) == "vw:stamp_holder_place"
    forces = demo.attributes["press_forces"]
    assert ink["force"] == pytest.approx(forces[0], rel=0.3)
    assert paper["force"] == pytest.approx(forces[1], rel=0.3)
    for s in steps:
        origin = s.step.origin
        assert origin.file == "stamping.h5" and origin.start < origin.end
        assert len(s.context) >= origin.end - origin.start  # what the mapping saw
    assert kb.validate_steps([s.step for s in steps]).conforms


def test_a_place_without_a_pick_before_it_says_what_is_missing(demo, kb) -> None:
    released = int(np.flatnonzero(demo.grasp == 1.0)[-1])
    tail = demo.slice(released - 200, len(demo))  # holding from the first sample on
    with pytest.raises(ParameterizationError, match="place: the KB holds nothing at this step"):
        steps_from_sequence(tail, kb)


def test_gripper_and_move_mappings(demo, kb) -> None:
    registry = SkillRegistry.default()
    closing = demo.slice(200, 240)
    assert registry.skill_class("close_gripper")().parameterize(closing, kb) == {
        "expect_object": True
    }
    assert registry.skill_class("open_gripper")().parameterize(closing, kb) == {}
    end = demo.slice(len(demo) - 60, len(demo))
    move = registry.skill_class("move")().parameterize(end, kb)
    target = kb.world_pose(move["target"]).position
    assert np.hypot(*(target[:2] - demo.position[-1][:2])) < 0.2
    assert move["height_offset"] == pytest.approx(demo.position[-1][2] - target[2], abs=1e-3)
    with pytest.raises(ParameterizationError, match="pick: the grasp status never"):
        registry.skill_class("pick")().parameterize(end, kb)


def test_the_stamp_lands_on_the_demonstrated_spot_of_the_moved_paper(demo) -> None:
    task = stamping_task(demo)
    assert [s.skill for s in task.steps] == [
        "equip_device",
        "pick",
        "press",
        "press",
        "place",
        "move",
    ]
    assert task.steps[0].origin is None and task.steps[-1].origin is None
    result = run_stamping(task)
    assert len(result.results) == 1 + len(NEW_PAPER_POSES)
    assert [(r.pose, r.reason) for r in result.results if not r.success] == []


def test_a_paper_that_is_not_where_the_kb_says_fails_the_check(demo) -> None:
    task = stamping_task(demo)

    def shift_the_paper(session) -> None:
        world = session.world
        body = world.body_of("vw:paper")
        pose = world.pose_of("vw:paper")
        world.set_pose(body, Pose(pose.position + np.array([0.03, 0.0, 0.0]), pose.quaternion))

    (result,) = run_stamping(task, [None], world_change=shift_the_paper).results
    assert not result.success and "from the demonstrated spot" in result.reason


@pytest.mark.slow
def test_another_demonstration_transfers_to_the_moved_paper() -> None:
    result = run_stamping(stamping_task(stamping_demonstration(6)))
    assert [(r.pose, r.reason) for r in result.results if not r.success] == []
