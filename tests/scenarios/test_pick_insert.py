"""The pick + insert experiment of thesis 8.2.2: one demonstration, new target poses."""

from __future__ import annotations

import pytest

from fof_framework.editor import EditorError
from fof_framework.scenarios import (
    DEPTH_TOLERANCE,
    NEW_FIXTURE_POSES,
    OTHER_INSERT_PLACE,
    insert_demonstration,
    path_depth,
    pick_insert_task,
    retargeted_insert,
    run_pick_insert,
)

from ..conftest import far_away

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def demonstrated():
    demo, depth = insert_demonstration(2)
    return pick_insert_task(demo), depth


def test_the_task_holds_the_parameterized_insert_after_hand_added_steps(demonstrated) -> None:
    task, depth = demonstrated
    assert abs(depth) < 0.001  # the demonstrated motor ended on the bore bottom
    assert [s.skill for s in task.steps] == ["equip_device", "pick", "insert"]
    insert = task.steps[2]
    assert insert.origin is not None
    assert insert.params["place"].endswith("#fixture_insert_place")
    assert "demonstrated_path" in insert.params


def test_the_motor_is_inserted_where_demonstrated_and_at_new_fixture_poses(demonstrated) -> None:
    task, depth = demonstrated
    result = run_pick_insert(task, depth)
    assert len(result.results) == 1 + len(NEW_FIXTURE_POSES) + 1 >= 5
    assert result.results[-1].pose == f"{OTHER_INSERT_PLACE} (another housing)"
    assert [(r.pose, r.reason) for r in result.results if not r.success] == []
    assert 0.0 < path_depth(task) < 0.03  # released in the bore, above its bottom
    for r in result.results:
        assert abs(r.final_depth - depth) <= DEPTH_TOLERANCE
        assert 0.0 < r.release_depth < 0.03


def test_without_the_housing_in_the_world_the_check_fails(demonstrated) -> None:
    task, depth = demonstrated

    def take_the_housing_away(session) -> None:
        session.world.set_pose(session.world.body_of("vw:target_housing"), far_away())

    (result,) = run_pick_insert(
        task, depth, [None], world_change=take_the_housing_away, other_target=False
    ).results
    assert not result.success
    assert "not inserted" in result.reason  # it fell onto the fixture plate


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 3, 4])
def test_other_demonstrations_transfer_to_the_new_poses(seed: int) -> None:
    demo, depth = insert_demonstration(seed)
    result = run_pick_insert(pick_insert_task(demo), depth)
    assert [(r.pose, r.reason) for r in result.results if not r.success] == []


def test_the_editor_refuses_a_place_the_motor_does_not_fit(demonstrated) -> None:
    task, _ = demonstrated
    retargeted = retargeted_insert(task, OTHER_INSERT_PLACE)
    insert = next(s for s in retargeted.steps if s.skill == "insert")
    assert insert.params["place"].endswith("#fixture_2_insert_place")
    assert insert.params["demonstrated_path"] == task.steps[2].params["demonstrated_path"]
    with pytest.raises(EditorError, match="step 2 \\(insert\\), parameter 'place'"):
        retargeted_insert(task, "vw:hs_place_3")  # a housing place: no placement for a motor


def test_the_primitives_of_the_insert_are_those_of_the_world_at_its_step() -> None:
    from fof_framework.kb import KnowledgeBase
    from fof_framework.parameterization import steps_from_demonstration
    from fof_framework.resources import example_workcell

    demo, _ = insert_demonstration(0)
    kb = KnowledgeBase()
    kb.load(example_workcell())
    (alone,) = steps_from_demonstration(demo, kb)  # the KB holds nothing here
    assert alone.primitives == () and "holds nothing to insert" in alone.expansion_problem
    kb.attach_to_gripper("vw:motor_1", "vw:gripper")  # as after the pick by hand
    (after_pick,) = steps_from_demonstration(demo, kb)
    assert after_pick.expansion_problem is None
    assert [c.label for c in after_pick.primitives] == ["approach", "insert", "release", "depart"]


def test_a_whole_insertion_demonstration_becomes_pick_and_insert() -> None:
    """Read as a whole task, the release after the insertion is the insert's own."""
    from fof_framework.kb import KnowledgeBase
    from fof_framework.parameterization import is_whole_task, steps_from_sequence
    from fof_framework.resources import example_workcell

    demo, _ = insert_demonstration(1)
    kb = KnowledgeBase()
    kb.load(example_workcell())
    assert is_whole_task(demo)
    steps = steps_from_sequence(demo, kb)
    assert [s.step.skill for s in steps] == ["pick", "insert"]
    assert steps[1].step.params["place"].endswith("#fixture_insert_place")
    assert steps[1].expansion_problem is None  # the anticipated pick holds the motor
