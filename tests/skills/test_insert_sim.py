"""Motor insertion into the bored target housing (thesis Sec. 8.2.2) in pybullet DIRECT."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fof_framework.execution.session import open_session

from ..conftest import REPO, ContactMonitor

pytestmark = pytest.mark.sim

PICK_AND_INSERT = REPO / "tasks" / "pick_and_insert.yaml"
PLACE = "vw:fixture_insert_place"


def test_pick_and_insert_ends_with_the_motor_in_the_bore(validated) -> None:
    with open_session(PICK_AND_INSERT) as session:
        monitor = ContactMonitor(session)
        session.executor.on_tick = monitor
        report = session.run()
        assert report.success, report.reason
        assert [s.skill for s in report.steps] == ["pick", "insert", "move"]
        assert monitor.unexpected == set()
        insert = report.steps[1]
        assert [p.name for p in insert.primitives] == [
            "planned_motion",
            "cartesian_move",
            "motion_force_path",
            "open_gripper",
            "cartesian_move",
        ]
        assert insert.outputs["inserted_at"] == PLACE
        assert 5.0 < float(insert.outputs["max_force"]) < 30.0
        kb = session.kb
        assert kb.qname(kb.local_pose("vw:motor_1")[0]) == PLACE
        assert PLACE not in [kb.qname(p) for p in kb.free_places("vw:fixture")]
        expected = kb.world_pose("vw:motor_1")
        actual = session.world.pose_of("vw:motor_1")
        error = actual.position - expected.position
        assert np.linalg.norm(error[:2]) < 0.003, error
        assert abs(error[2]) < 0.005, error
        assert abs(float(actual.quaternion @ expected.quaternion)) > np.cos(np.radians(5) / 2)
        # the motor is really inside the bore: its bottom below the housing's top face
        housing_top = session.world.pose_of("vw:target_housing").position[2] + 0.02
        assert actual.position[2] - 0.025 < housing_top - 0.025
        validated(kb, "world after pick_and_insert")


def test_insert_with_an_empty_gripper_fails_naming_the_place(tmp_path: Path, validated) -> None:
    workcell = REPO / "ontology" / "workcells" / "variable_workstation.ttl"
    task = tmp_path / "task.yaml"
    task.write_text(
        f"task: faulty\nworkcell: {workcell}\nsteps:\n"
        f"  - skill: insert\n    params: {{place: {PLACE}}}\n"
    )
    with open_session(task) as session:
        report = session.run()
        assert not report.success
        reason = report.steps[0].reason
        assert f"insert into {PLACE}: vw:gripper holds nothing" in reason
        assert not report.steps[0].primitives  # nothing moved
        validated(session.kb, "world after a failed insert")
