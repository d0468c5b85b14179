"""Demonstrate → recognize → parameterize → edit → run, through the command line."""

from __future__ import annotations

import json

import pytest

from fof_framework.demo.io import write_kroco, write_sequence
from fof_framework.scenarios import stamping_demonstration, touch_demonstration
from fof_framework.skill_support import first_contact

from ..conftest import REPO, run_fof

pytestmark = pytest.mark.sim

WORKCELL = REPO / "ontology" / "workcells" / "variable_workstation.ttl"


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    folder = tmp_path_factory.mktemp("demos")
    touch = touch_demonstration(3)
    write_kroco(folder / "touch.h5", [touch])
    free = touch.slice(0, first_contact(touch) - 5).replace(label="touch")
    write_kroco(folder / "no_contact.h5", [free])
    write_sequence(folder / "stamping.h5", [stamping_demonstration(6)])
    return folder


def _ok(*args: str):
    done = run_fof(*args)
    assert done.returncode == 0, done.stdout + done.stderr
    return done


def test_a_demonstrated_touch_between_hand_added_steps_runs(demos, tmp_path) -> None:
    task = tmp_path / "find_and_take.yaml"
    _ok("task", "new", "find_and_take", "--workcell", str(WORKCELL), "--out", str(task))
    _ok("task", "add", str(task), "equip_device", "-p", "tool=vw:gripper")
    added = _ok("task", "add-demo", str(task), str(demos / "touch.h5"))
    assert "added steps 1" in added.stdout
    assert "step 1: touch from samples" in added.stdout and "ranked" in added.stdout
    _ok("task", "add", str(task), "pick", "-p", "artifact={from_step: 1, output: touched_artifact}")
    text = task.read_text()
    assert "skill: touch" in text and "demonstration:" in text and "alternatives:" in text
    options = json.loads(_ok("task", "options", str(task), "2", "artifact", "-f", "json").stdout)
    assert options["resolved"] == "vw:housing_1"  # what the KB believes the touch finds
    ran = _ok("run", str(task))
    assert "success: 3 skill(s)" in ran.stdout


def test_a_demonstrated_whole_task_becomes_its_skill_sequence(demos, tmp_path) -> None:
    task = tmp_path / "stamping.yaml"
    _ok("task", "new", "stamping_again", "--workcell", str(WORKCELL), "--out", str(task))
    _ok("task", "add", str(task), "equip_device", "-p", "tool=vw:gripper")
    _ok("task", "add-demo", str(task), str(demos / "stamping.h5"))
    text = task.read_text()
    skills = [
        line.split(":", 1)[1].strip() for line in text.splitlines() if line.startswith("- skill:")
    ]
    assert skills == ["equip_device", "pick", "press", "press", "place"]
    assert text.count("demonstration:") == 4
    _ok("task", "check", str(task))


def test_a_demonstration_without_contact_is_refused_and_the_file_kept(demos, tmp_path) -> None:
    task = tmp_path / "refused.yaml"
    _ok("task", "new", "refused", "--workcell", str(WORKCELL), "--out", str(task))
    before = task.read_bytes()
    done = run_fof("task", "add-demo", str(task), str(demos / "no_contact.h5"))
    assert done.returncode == 1, done.stdout + done.stderr
    assert "no contact" in done.stderr
    assert task.read_bytes() == before
    done = run_fof("task", "add-demo", str(task), str(demos / "touch.h5"), "--skill", "knead")
    assert done.returncode == 1 and "knead" in done.stderr
    assert task.read_bytes() == before
