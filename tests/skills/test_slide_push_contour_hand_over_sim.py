"""press_and_slide, push, contour and hand_over in pybullet DIRECT mode (thesis 4.1.3)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

from fof_framework.execution.session import open_session

from ..conftest import REPO

pytestmark = pytest.mark.sim

WORKCELL = REPO / "ontology" / "workcells" / "variable_workstation.ttl"
RAMP_TICKS = 48
"""Control ticks of the 0.2 s force ramps at 240 Hz (left out of the force checks)."""

BOX_TTL = """@prefix vw: <https://w3id.org/fof_framework/workcells/variable_workstation#> .
@prefix fof: <https://w3id.org/fof_framework/ontology#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
vw:push_box a fof:Artifact ;
    rdfs:label "box to push"@en ;
    fof:idealizedByDesign vw:BoxDesign ;
    fof:partOfWorkcell vw:workcell ;
    fof:spatialParent vw:table ;
    fof:transform [ a fof:Transform ;
          fof:x -0.36e0 ; fof:y -0.25e0 ; fof:z 0.405e0 ;
          fof:qx 0.0e0 ; fof:qy 0.0e0 ; fof:qz 0.0e0 ; fof:qw 1.0e0 ] .
"""
"""A light box (0.1 kg) lying on a free spot of the table, beside the motor storage."""


def _task(tmp_path: Path, steps: str) -> Path:
    path = tmp_path / "task.yaml"
    path.write_text(f"task: contact\nworkcell: {WORKCELL}\nsteps:\n{steps}")
    return path


def _wrench_log(session, label: str) -> list[np.ndarray]:
    log: list[np.ndarray] = []

    def tick(call) -> None:
        if call.label == label:
            log.append(np.asarray(session.robot.state().wrench, dtype=float).copy())

    session.executor.on_tick = tick
    return log


def test_press_and_slide_keeps_the_normal_force_on_the_paper(tmp_path: Path) -> None:
    task = _task(
        tmp_path,
        "  - skill: press_and_slide\n"
        "    params: {target: vw:paper, force: 10.0, length: 0.1, direction_deg: 0.0}\n",
    )
    with open_session(task) as session:
        log = _wrench_log(session, "slide")
        report = session.run()
    assert report.success, report.reason
    fz = np.array(log)[RAMP_TICKS:-RAMP_TICKS, 2]
    assert len(fz) > 700  # 0.1 m at 0.03 m/s
    assert np.all(fz < 0.0)  # pressing down
    assert np.all(np.abs(fz) > 7.0) and np.all(np.abs(fz) < 13.0)  # ±30 % of 10 N
    outputs = report.steps[0].outputs
    assert float(outputs["slide_length"]) >= 0.08
    assert float(outputs["max_force"]) > 10.0


def test_push_shifts_a_light_box_and_the_kb_follows(tmp_path: Path, validated) -> None:
    ttl = tmp_path / "push_box.ttl"
    ttl.write_text(BOX_TTL)
    task = _task(
        tmp_path,
        "  - skill: push\n    params: {object: vw:push_box, distance: 0.05, direction_deg: 0.0}\n",
    )
    with open_session(task, kb_files=[ttl]) as session:
        kb, world = session.kb, session.world
        before = world.pose_of("vw:push_box").position
        believed = kb.world_pose("vw:push_box").position
        report = session.run()
        assert report.success, report.reason
        after = world.pose_of("vw:push_box").position
        moved = after - before
        assert moved[0] == pytest.approx(0.05, abs=0.01)  # by the distance along +x
        assert abs(moved[1]) < 0.005
        pushed = float(report.steps[0].outputs["pushed_distance"])
        assert pushed == pytest.approx(0.05, abs=0.01)
        assert kb.qname(kb.local_pose("vw:push_box")[0]) == "vw:table"  # parent kept
        now = kb.world_pose("vw:push_box").position
        np.testing.assert_allclose(now - believed, [pushed, 0.0, 0.0], atol=1e-9)
        assert np.linalg.norm(now - after) < 0.005  # the KB matches the world
        validated(kb, "world after push")


def test_contour_follows_the_housing_storage_side_with_the_normal_force(tmp_path: Path) -> None:
    task = _task(
        tmp_path,
        "  - skill: contour\n    params: {target: vw:housing_storage, edge: '-y', force: 5.0}\n",
    )
    with open_session(task) as session:
        log = _wrench_log(session, "follow")
        report = session.run()
    assert report.success, report.reason
    wrenches = np.array(log)[RAMP_TICKS:-RAMP_TICKS]
    assert len(wrenches) > 800  # 0.37 m at 0.03 m/s
    normal = wrenches[:, 1]  # the -y face: the tool pushes along +y
    assert np.all(normal > 2.5) and np.all(normal < 7.5)  # ±50 % of 5 N
    assert float(report.steps[0].outputs["max_force"]) < 10.0


def _hand_over_task(tmp_path: Path, timeout: float) -> Path:
    return _task(
        tmp_path,
        "  - skill: pick\n    params: {object: vw:HousingDesign, storage: vw:housing_storage}\n"
        f"  - skill: hand_over\n    params: {{pull_threshold: 5.0, timeout: {timeout}}}\n",
    )


def test_hand_over_releases_when_a_person_pulls(tmp_path: Path, validated) -> None:
    with open_session(_hand_over_task(tmp_path, 5.0)) as session:
        robot, world = session.robot, session.world
        started: list[float] = []

        def person(call) -> None:
            if call.name != "wait_for_pull":
                return
            now = robot.state().time
            started.append(now)
            held = robot.held_body()
            if held is not None and now - started[0] > 0.5:  # pulls after 0.5 s
                position, _ = pb.getBasePositionAndOrientation(held, physicsClientId=world.client)
                pb.applyExternalForce(
                    held,
                    -1,
                    [10.0, 0.0, 0.0],
                    position,
                    pb.WORLD_FRAME,
                    physicsClientId=world.client,
                )

        session.executor.on_tick = person
        report = session.run()
        assert report.success, report.reason
        assert [s.skill for s in report.steps] == ["pick", "hand_over"]
        assert 5.0 < float(report.steps[1].outputs["pull_force"]) < 15.0
        waited = started[-1] - started[0]
        assert 0.5 < waited < 1.5  # released soon after the pull, not at the timeout
        assert robot.held_body() is None
        kb = session.kb
        assert not kb.exists("vw:housing_1")  # handed out of the workcell
        assert kb.held_artifact("vw:gripper") is None
        validated(kb, "world after hand_over")


def test_hand_over_without_a_pull_times_out(tmp_path: Path) -> None:
    with open_session(_hand_over_task(tmp_path, 0.5)) as session:
        report = session.run()
        assert not report.success
        step = report.steps[1]
        assert step.failed_primitive.startswith("wait_for_pull")
        assert "nobody pulled" in step.reason and "0.5 s" in step.reason
        assert session.robot.held_body() is not None  # still holding it
        assert session.kb.qname(session.kb.held_artifact("vw:gripper")) == "vw:housing_1"
