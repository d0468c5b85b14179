"""Contact primitives and skills in pybullet DIRECT mode: cartesian_move, touch, press."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fof_framework.execution.session import open_session
from fof_framework.geometry import Pose
from fof_framework.primitive import PrimitiveCall

from ..conftest import REPO, ContactMonitor, far_away

pytestmark = pytest.mark.sim

TOOL_DOWN = np.array([1.0, 0.0, 0.0, 0.0])
WORKCELL = REPO / "ontology" / "workcells" / "variable_workstation.ttl"
FREE_SPOT = np.array([-0.3, -0.27])
"""A free spot of the table top (z = 0.75) within reach."""


def _task(tmp_path: Path, steps: str) -> Path:
    path = tmp_path / "task.yaml"
    path.write_text(f"task: contact\nworkcell: {WORKCELL}\nsteps:\n{steps}")
    return path


def _run(session, name: str, **params):
    record, primitive = session.executor.run_primitive(PrimitiveCall(name, params))
    return record, primitive


@pytest.fixture(scope="module")
def table_session():
    with open_session(REPO / "tasks" / "pick_and_place.yaml") as session:
        record, _ = _run(session, "close_gripper", expect_object=False)
        assert record.outcome == "success"
        above = Pose(np.array([*FREE_SPOT, 0.80]), TOOL_DOWN)
        record, _ = _run(session, "planned_motion", target=above)
        assert record.outcome == "success", record.reason
        yield session


def test_cartesian_move_stops_at_the_table_with_the_threshold_force(table_session) -> None:
    session = table_session
    below = Pose(np.array([*FREE_SPOT, 0.70]), TOOL_DOWN)
    record, move = _run(
        session,
        "cartesian_move",
        target=below,
        target_name="table",
        speed=0.005,
        stop_on_contact=True,
    )
    assert record.outcome == "success", record.reason
    contact, wrench = move.outputs["contact_pose"], move.outputs["contact_wrench"]
    force = float(np.linalg.norm(wrench[:3]))
    assert 5.0 < force < 6.5  # the thesis threshold, one control tick of overshoot
    assert wrench[2] < 0.0  # pressing down: tool on environment reads f_z < 0
    # the closed fingertips reach ~1 cm below the TCP: stopped right at the table top
    assert 0.755 < contact.position[2] < 0.765
    session.robot.step(60)  # holds where it stopped
    state = session.robot.state()
    assert np.linalg.norm(state.tcp_pose.position - contact.position) < 0.003
    assert np.linalg.norm(state.wrench[:3]) < 5.0
    up = Pose(np.array([*FREE_SPOT, 0.80]), TOOL_DOWN)
    record, _ = _run(session, "cartesian_move", target=up, target_name="up")
    assert record.outcome == "success", record.reason
    assert abs(session.robot.state().tcp_pose.position[2] - 0.80) < 0.004


def test_cartesian_move_without_contact_fails_naming_the_target(table_session) -> None:
    air = Pose(np.array([*FREE_SPOT, 0.79]), TOOL_DOWN)
    record, move = _run(
        table_session, "cartesian_move", target=air, target_name="mid-air", stop_on_contact=True
    )
    assert record.outcome == "failure"
    assert record.reason == "no contact along the path to mid-air"
    assert move.outputs["contact_pose"] is None


def test_press_on_paper_reaches_the_force(tmp_path: Path) -> None:
    task = _task(
        tmp_path,
        "  - skill: press\n    params: {target: vw:paper, force: 10.0, hold_time: 0.5}\n",
    )
    with open_session(task) as session:
        report = session.run()
    assert report.success, report.reason
    assert float(report.steps[0].outputs["max_force"]) == pytest.approx(10.0, rel=0.2)


def test_touch_corrects_the_believed_place(tmp_path: Path, validated) -> None:
    """KB: housing_1 on place 1, place 2 free. World: place 1 empty, a housing on place 2."""
    task = _task(
        tmp_path,
        "  - skill: touch\n    params: {storage: vw:housing_storage, object: vw:HousingDesign,"
        " force_threshold: 0.3}\n",
    )
    with open_session(task) as session:
        kb, world = session.kb, session.world
        real = world.body_of("vw:housing_2")
        world.set_pose(world.body_of("vw:housing_1"), far_away())
        kb.remove_artifact("vw:housing_2")  # the KB does not know about it ...
        session.motion.refresh(kb)
        report = session.run()
        assert report.success, report.reason
        step = report.steps[0]
        assert step.outputs["touched_artifact"] == "vw:housing_1"
        # ... and now believes housing_1 is where the real housing is
        assert kb.qname(kb.local_pose("vw:housing_1")[0]) == "vw:hs_place_2"
        believed = kb.world_pose("vw:housing_1").position
        assert np.linalg.norm(believed - world.pose_of(real).position) < 0.005
        contact = np.array([float(v) for v in step.outputs["contact_point"].split()])
        assert contact[0] < world.pose_of(real).position[0] - 0.025  # in front of it
        validated(kb, "world after touch")


def test_touch_and_pick_takes_the_real_next_housing(validated) -> None:
    with open_session(REPO / "tasks" / "touch_and_pick.yaml") as session:
        kb, world = session.kb, session.world
        # the KB believes housing_1 is on place 1; in the world someone took it away
        world.set_pose(world.body_of("vw:housing_1"), far_away())
        monitor = ContactMonitor(session)
        session.executor.on_tick = monitor
        report = session.run()
        assert report.success, report.reason
        assert [s.skill for s in report.steps] == ["touch", "pick", "place"]
        assert monitor.unexpected == set()
        assert report.steps[0].outputs["touched_artifact"] == "vw:housing_2"
        assert report.steps[1].outputs["picked_artifact"] == "vw:housing_2"
        assert not kb.exists("vw:housing_1")  # not where it was believed; location unknown
        assert kb.qname(kb.local_pose("vw:housing_2")[0]) == "vw:hs_place_5"
        expected = kb.world_pose("vw:housing_2").position
        assert np.linalg.norm(world.pose_of("vw:housing_2").position - expected) < 0.005
        validated(kb, "world after touch_and_pick")


def test_stamping_runs(validated) -> None:
    with open_session(REPO / "tasks" / "stamping.yaml") as session:
        monitor = ContactMonitor(session)
        session.executor.on_tick = monitor
        report = session.run()
        assert report.success, report.reason
        assert [s.skill for s in report.steps] == ["pick", "press", "press", "place"]
        assert monitor.unexpected == set()
        for step in report.steps[1:3]:
            assert float(step.outputs["max_force"]) == pytest.approx(10.0, rel=0.2)
        kb = session.kb
        assert kb.qname(kb.local_pose("vw:stamp")[0]) == "vw:stamp_holder_place"
        expected = kb.world_pose("vw:stamp").position
        assert np.linalg.norm(session.world.pose_of("vw:stamp").position - expected) < 0.005
        validated(kb, "world after stamping")
        assert report.real_time_factor > 1.0
