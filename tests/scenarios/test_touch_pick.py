"""The touch + pick experiment of thesis 8.2.1 on every fill pattern of the storage."""

from __future__ import annotations

import json

import pytest

from fof_framework.scenarios import (
    BELIEVED,
    ScenarioError,
    check_pattern,
    fill_patterns,
    run_touch_pick,
    touch_demonstration,
    touch_pick_task,
)

from ..conftest import run_fof

pytestmark = pytest.mark.sim


def test_there_are_31_fill_patterns_with_a_housing() -> None:
    patterns = fill_patterns()
    assert len(patterns) == len(set(patterns)) == 31
    assert "00000" not in patterns and "11111" in patterns


@pytest.mark.parametrize("bad", ["00000", "1011", "10a10", "101101"])
def test_bad_fill_patterns_are_rejected(bad: str) -> None:
    with pytest.raises(ScenarioError, match="fill pattern"):
        check_pattern(bad)


def test_the_task_holds_the_parameterized_touch_between_hand_added_steps() -> None:
    task = touch_pick_task(touch_demonstration(0))
    assert [s.skill for s in task.steps] == ["equip_device", "touch", "pick"]
    assert task.steps[0].origin is None and task.steps[2].origin is None
    touch = task.steps[1]
    assert touch.origin is not None and touch.origin.label  # it was demonstrated
    assert touch.params["storage"].endswith("#housing_storage")


def _run_all(seed: int, from_end: bool) -> None:
    task = touch_pick_task(touch_demonstration(seed, from_end=from_end))
    assert task.steps[1].params["reverse"] is from_end
    result = run_touch_pick(task)
    failures = [(r.pattern, r.reason) for r in result.results if not r.success]
    assert failures == []
    assert result.successes == 31
    # the expectation is not trivial: different patterns need different housings
    assert {r.expected for r in result.results} == set(BELIEVED)


def test_forward_touch_finds_the_first_real_housing_on_every_fill_pattern() -> None:
    _run_all(seed=0, from_end=False)


@pytest.mark.slow
def test_backward_touch_finds_the_first_real_housing_on_every_fill_pattern() -> None:
    _run_all(seed=1, from_end=True)


def test_the_cli_runs_the_scenario_and_saves_the_task(tmp_path) -> None:
    task = tmp_path / "touch_pick.yaml"
    done = run_fof(
        "scenario", "touch_pick", "-p", "00110", "--format", "json", "--save-task", str(task)
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["successes"] == report["runs"] == 1
    assert report["results"][0]["picked"] == "vw:housing_4"
    assert "demonstration:" in task.read_text()
    shown = run_fof("task", "show", str(task))
    assert shown.returncode == 0, shown.stderr


def test_the_cli_rejects_an_unknown_scenario_and_a_bad_pattern() -> None:
    done = run_fof("scenario", "touch_and_go")
    assert done.returncode == 2 and "unknown scenario 'touch_and_go'" in done.stderr
    done = run_fof("scenario", "touch_pick", "-p", "00000")
    assert done.returncode == 2 and "fill pattern '00000'" in done.stderr


def test_the_cli_runs_the_scenario_on_a_demonstration_file(tmp_path) -> None:
    from fof_framework.demo.io import write_kroco

    demo_file = tmp_path / "touch.h5"
    write_kroco(demo_file, [touch_demonstration(2, from_end=True)])
    done = run_fof("scenario", "touch_pick", "--demo", str(demo_file), "-p", "11010", "-f", "json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["results"][0]["picked"] == "vw:housing_3"  # from the end: place 4 first
    assert f"file: {demo_file}" in report["task"]
    missing = run_fof("scenario", "touch_pick", "--demo", str(tmp_path / "none.h5"))
    assert missing.returncode == 2 and "none.h5" in missing.stderr
