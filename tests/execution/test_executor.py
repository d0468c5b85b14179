"""Task files run end to end in pybullet DIRECT mode (thesis 8.1.3, Fig. 8.1)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fof_framework.execution.session import open_session
from fof_framework.kb import KnowledgeBase

from ..conftest import REPO, ContactMonitor, far_away, run_fof

pytestmark = pytest.mark.sim

PICK_AND_PLACE = REPO / "tasks" / "pick_and_place.yaml"


def test_pick_and_place_runs_collision_free_and_ends_where_the_kb_says(validated) -> None:
    with open_session(PICK_AND_PLACE) as session:
        monitor = ContactMonitor(session)
        session.executor.on_tick = monitor
        report = session.run()
        assert report.success, report.reason
        assert [s.skill for s in report.steps] == ["pick", "place", "move"]
        assert monitor.unexpected == set()
        kb = session.kb
        assert kb.qname(kb.local_pose("vw:housing_1")[0]) == "vw:hs_place_3"
        expected = kb.world_pose("vw:housing_1")
        actual = session.world.pose_of("vw:housing_1")
        assert np.linalg.norm(actual.position - expected.position) < 0.005
        assert abs(float(actual.quaternion @ expected.quaternion)) > np.cos(np.radians(3) / 2)
        assert "vw:hs_place_1" in [kb.qname(p) for p in kb.free_places("vw:housing_storage")]
        # The move step took its target from the place step's output (wired in the task).
        assert report.steps[1].outputs == {"placed_at": "vw:hs_place_3"}
        tcp = session.robot.state().tcp_pose.position
        above = kb.world_pose("vw:hs_place_3").position + np.array([0.0, 0.0, 0.2])
        assert np.linalg.norm(tcp - above) < 0.005
        validated(kb, "world after pick_and_place")
        assert report.real_time_factor > 1.0
        runs = kb.query("SELECT ?r WHERE { ?r a fof:Execution ; fof:outcome 'success' }")
        assert len(runs) == 1
        assert len(session.executor.samples) > 50
        assert session.executor.samples[0].shape == (15,)


def test_fof_run_writes_report_and_valid_kb(tmp_path: Path) -> None:
    report, saved = tmp_path / "run.json", tmp_path / "after.ttl"
    recording = tmp_path / "run.h5"
    result = run_fof(
        "run",
        str(PICK_AND_PLACE),
        "--report",
        str(report),
        "--save-kb",
        str(saved),
        "--record",
        str(recording),
    )
    assert result.returncode == 0, result.stdout + result.stderr
    data = json.loads(report.read_text())
    assert data["outcome"] == "success" and len(data["steps"]) == 3
    assert data["steps"][0]["primitives"][0]["name"] == "open_gripper"
    kb = KnowledgeBase()
    kb.load(saved)
    assert kb.validate().conforms
    assert kb.qname(kb.local_pose("vw:housing_1")[0]) == "vw:hs_place_3"
    import h5py

    with h5py.File(recording) as handle:
        data = handle["demos/0/data"][()]
        labels = [label.decode() for label in handle["demos/0/labels"][()]]
        assert handle.attrs["sample_rate"] == 50.0
    assert data.shape[1] == 15 and len(labels) == len(data)
    assert labels[0] == "pick" and labels[-1] == "move" and "place" in labels
    np.testing.assert_allclose(np.linalg.norm(data[:, 3:7], axis=1), 1.0, atol=1e-6)
    assert set(np.unique(data[:, 14])) <= {-1.0, 0.0, 1.0}


def _task(tmp_path: Path, steps: str) -> Path:
    workcell = REPO / "ontology" / "workcells" / "variable_workstation.ttl"
    path = tmp_path / "task.yaml"
    path.write_text(f"task: faulty\nworkcell: {workcell}\nsteps:\n{steps}")
    return path


@pytest.mark.slow
def test_a_saved_world_is_the_workcell_of_the_next_run(tmp_path: Path) -> None:
    task = str(REPO / "tasks" / "turn_valve.yaml")
    first, second = tmp_path / "v1.ttl", tmp_path / "sub" / "v2.ttl"
    second.parent.mkdir()
    assert run_fof("run", task, "--save-kb", str(first)).returncode == 0
    # a saved KB is a world of its own, not a task file that names a workcell
    checked = run_fof("validate", str(first))
    assert checked.returncode == 0, checked.stdout + checked.stderr
    result = run_fof("run", task, "--workcell", str(first), "--save-kb", str(second))
    assert result.returncode == 0, result.stdout + result.stderr
    kb = KnowledgeBase()
    kb.load(second)
    runs = kb.query("SELECT ?r WHERE { ?r a fof:Execution ; fof:outcome 'success' }")
    assert len(runs) == 2  # the same task, a second execution of it
    assert Path(kb.design("vw:BoredHousingDesign").geometry.mesh_file).is_file()
    # the world remembers the two quarter turns: a third would pass the valve's limit
    third = run_fof("run", task, "--workcell", str(second))
    assert third.returncode == 1 and "outside its limits" in third.stdout


def test_recording_keeps_consecutive_steps_of_one_skill_apart(tmp_path: Path) -> None:
    task = _task(
        tmp_path,
        "  - skill: move\n    params: {target: vw:fixture, height_offset: 0.25}\n"
        "  - skill: move\n    params: {target: vw:housing_storage, height_offset: 0.25}\n",
    )
    recording = tmp_path / "run.h5"
    result = run_fof("run", str(task), "--record", str(recording))
    assert result.returncode == 0, result.stdout + result.stderr
    stats = run_fof("demo", "stats", str(recording), "--format", "json")
    assert stats.returncode == 0, stats.stderr
    assert json.loads(stats.stdout)["labels"]["move"]["segments"] == 2


def test_grasp_of_a_missing_object_fails_cleanly(tmp_path: Path, validated) -> None:
    task = _task(
        tmp_path,
        "  - skill: pick\n    params: {object: vw:HousingDesign, storage: vw:housing_storage}\n",
    )
    with open_session(task) as session:
        # The KB believes housing_1 is on place 1; in the world someone took it away.
        session.world.set_pose(session.world.body_of("vw:housing_1"), far_away())
        report = session.run()
        assert not report.success
        step = report.steps[0]
        assert step.failed_primitive.startswith("close_gripper")
        assert "closed on nothing: expected vw:housing_1" in step.reason
        kb = session.kb
        assert kb.qname(kb.local_pose("vw:housing_1")[0]) == "vw:hs_place_1"  # rolled back
        validated(kb, "world after a failed pick")


def test_unreachable_target_names_the_target(tmp_path: Path) -> None:
    task = _task(tmp_path, "  - skill: move\n    params: {target: vw:table, height_offset: 2.5}\n")
    with open_session(task) as session:
        report = session.run()
    assert not report.success
    assert "above vw:table" in report.steps[0].reason
    assert report.steps[0].failed_primitive.startswith("planned_motion")


def test_place_errors_stop_the_run_with_a_clear_reason(tmp_path: Path) -> None:
    task = _task(
        tmp_path,
        "  - skill: pick\n    params: {object: vw:HousingDesign, storage: vw:housing_storage}\n"
        "  - skill: place\n    params: {storage: vw:housing_storage, place: vw:hs_place_2}\n",
    )
    result = run_fof("run", str(task))
    assert result.returncode == 1
    assert "vw:hs_place_2 is not a free place of vw:housing_storage" in result.stdout


def test_place_with_nothing_in_hand(tmp_path: Path) -> None:
    task = _task(tmp_path, "  - skill: place\n    params: {storage: vw:housing_storage}\n")
    result = run_fof("run", str(task))
    assert result.returncode == 1 and "vw:gripper holds nothing" in result.stdout


def test_missing_parameter_is_rejected_before_anything_moves(tmp_path: Path) -> None:
    task = _task(tmp_path, "  - skill: place\n    params: {place: vw:hs_place_3}\n")
    result = run_fof("run", str(task))
    assert result.returncode == 1 and "missing required parameter(s) storage" in result.stderr


def test_stop_between_skills_and_resume() -> None:
    with open_session(PICK_AND_PLACE) as session:
        executor = session.executor

        def stop_after_first(step) -> None:
            if step.index == 0:
                executor.request_stop()

        executor.on_step = stop_after_first
        first = session.run()
        assert first.outcome == "stopped" and first.next_step == 1
        assert [s.skill for s in first.steps] == ["pick"]
        assert session.kb.qname(session.kb.held_artifact("vw:gripper")) == "vw:housing_1"
        executor.on_step = None
        rest = executor.run(session.task, start_step=first.next_step)
        assert rest.success, rest.reason
        assert [s.skill for s in rest.steps] == ["place", "move"]
        assert session.kb.validate().conforms


def test_planning_timeout_is_a_clean_skill_failure(tmp_path: Path, validated) -> None:
    # With a 1 µs budget no planner can find a path.
    task = _task(tmp_path, "  - skill: move\n    params: {target: vw:paper, height_offset: 0.1}\n")
    with open_session(task) as session:
        session.motion.timeout = 1e-6
        session.motion.refresh(session.kb)
        before = session.robot.state().joint_positions.copy()
        report = session.run()
        assert not report.success
        assert "no exact solution within" in report.steps[0].reason
        assert "above vw:paper" in report.steps[0].reason
        # A planning failure is never a partial motion.
        assert np.abs(session.robot.state().joint_positions - before).max() < 1e-3
        validated(session.kb, "world after a planning timeout")


VW_PREFIXES = (
    "@prefix fof: <https://w3id.org/fof_framework/ontology#> .\n"
    "@prefix vw: <https://w3id.org/fof_framework/workcells/variable_workstation#> .\n"
)


@pytest.mark.parametrize(
    ("extra", "expected"),
    [
        # a second occupation of place 1, by housing_2 (which also stays on place 2)
        ("vw:occ_extra a fof:Occupation ; fof:ofPlace vw:hs_place_1 .\n"
         "vw:housing_2 fof:causes vw:occ_extra .\n", "hs_place_1"),
        # a second spatial parent of the table that closes a cycle through the robot
        ("vw:table fof:spatialParent vw:robot .\n", "table"),
    ],
    ids=["two artifacts on one place", "extra parent forming a cycle"],
)  # fmt: skip
def test_an_invalid_world_is_refused_before_anything_moves(
    tmp_path: Path, extra: str, expected: str
) -> None:
    extra_file = tmp_path / "extra.ttl"
    extra_file.write_text(VW_PREFIXES + extra)
    report = tmp_path / "run.json"
    result = run_fof("run", str(PICK_AND_PLACE), "--kb", str(extra_file), "--report", str(report))
    assert result.returncode == 1, result.stdout
    assert "violates the shapes" in result.stderr and expected in result.stderr
    assert "success" not in result.stdout and "step 0" not in result.stdout  # nothing ran
    assert "pybullet" not in result.stderr  # not even the simulator was loaded
    assert not report.exists()
    pose = run_fof("pose", "vw:table", "--kb", str(REPO / "ontology" / "workcells"
                   / "variable_workstation.ttl"), "--kb", str(extra_file))  # fmt: skip
    if "cycle" in extra or "spatialParent" in extra:
        assert pose.returncode == 1 and "2 spatial parents" in pose.stderr
