"""The turn skill in pybullet DIRECT mode: vw:valve turned by a quarter turn."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from fof_framework.execution.session import open_session

from ..conftest import REPO, ContactMonitor

pytestmark = pytest.mark.sim

WORKCELL = REPO / "ontology" / "workcells" / "variable_workstation.ttl"


def _task(tmp_path: Path, angle: float) -> Path:
    path = tmp_path / "turn.yaml"
    path.write_text(
        f"task: turn\nworkcell: {WORKCELL}\nsteps:\n"
        f"  - skill: turn\n    params: {{mechanism: vw:valve, angle: {angle!r}}}\n"
    )
    return path


class ValveMonitor(ContactMonitor):
    """ContactMonitor that treats the valve (the turn target) as expected for the fingers."""

    def __call__(self, call) -> None:
        before = set(self.unexpected)
        super().__call__(call)
        for pair in self.unexpected - before:
            if pair[1] == "vw:valve" and pair[0] in self.finger_links:
                self.unexpected.discard(pair)

    @property
    def finger_links(self) -> set[str]:
        robot = self.session.robot
        return {f"robot link {link}" for link in (robot.hand, *robot.fingers)}


def test_turning_the_valve_a_quarter_turn(tmp_path: Path, validated) -> None:
    with open_session(_task(tmp_path, math.pi / 2)) as session:
        before = session.world.joint_angle("vw:valve")
        assert before == pytest.approx(0.0, abs=1e-6)
        monitor = ValveMonitor(session)
        session.executor.on_tick = monitor
        report = session.run()
        assert report.success, report.reason
        turned = session.world.joint_angle("vw:valve") - before
        assert turned == pytest.approx(math.pi / 2, abs=0.1)
        assert float(report.steps[0].outputs["turned_angle"]) == pytest.approx(math.pi / 2)
        assert session.kb.mechanism("vw:valve").position == pytest.approx(math.pi / 2)
        assert session.robot.held_body() is None  # released
        assert monitor.unexpected == set()
        validated(session.kb, "world after turning the valve")


def test_turn_beyond_the_limits_fails_at_expansion(tmp_path: Path) -> None:
    with open_session(_task(tmp_path, 4.0)) as session:
        report = session.run()
        assert not report.success
        assert "outside its limits" in report.reason and "vw:valve" in report.reason
        assert session.world.joint_angle("vw:valve") == pytest.approx(0.0, abs=1e-6)
        assert session.kb.mechanism("vw:valve").position == pytest.approx(0.0)
