"""Conditional tasks learned from teaching-simulator batches and run in pybullet (thesis
7.2.5): the monitoring experiment (peg in hole, with and without an obstacle) and weight
sorting (full and empty cartons), a few runs each; the full experiments (≥ 20 runs) are
in the slow tier."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from fof_framework.learning.solutions.experiment import learn_experiment, run_case

from ...conftest import run_fof

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def weight(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any]:
    task_file, learned, _ = learn_experiment("weight", tmp_path_factory.mktemp("weight"))
    return task_file, learned


@pytest.fixture(scope="module")
def peg(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any]:
    task_file, learned, _ = learn_experiment("monitoring", tmp_path_factory.mktemp("peg"))
    return task_file, learned


def test_the_batch_of_cartons_clusters_by_weight(weight: tuple[Path, Any]) -> None:
    _, learned = weight
    assert learned.names == ("full_carton", "empty_carton")
    assert [s.demonstrations for s in learned.pool] == [(0, 2, 4), (1, 3, 5)]


@pytest.mark.parametrize("case", ["full_carton", "empty_carton"])
def test_each_carton_ends_in_its_box(weight: tuple[Path, Any], case: str, tmp_path: Path) -> None:
    """Figs. 7.11–7.12: the nominal solution when it fits, a switch at the lift when the
    carton weighs other than the nominal solution's."""
    task_file, learned = weight
    plot = tmp_path / "run.png"
    run = run_case(task_file, learned, "weight", case, seed=3, plot=plot)
    assert run.correct, run
    assert run.status == "finished" and run.solutions[-1] == case
    if learned.nominal_solution != case:
        assert run.solutions == (learned.nominal_solution, case) and len(run.anomalies) == 1
    else:
        assert run.anomalies == ()
    assert plot.is_file()


def test_an_obstacle_in_the_hole_stops_the_monitored_robot_only(peg: tuple[Path, Any]) -> None:
    """Figs. 7.7–7.9: nominal passes, the obstacle stops the monitored run at the anomaly
    and the unmonitored one pushes on to the end of the motion."""
    task_file, learned = peg
    nominal = run_case(task_file, learned, "monitoring", "nominal", seed=5)
    assert nominal.correct and nominal.outcome == "inserted" and nominal.anomalies == ()
    stopped = run_case(task_file, learned, "monitoring", "obstacle", seed=5)
    assert stopped.status == "stop_on_error" and stopped.anomalies, stopped
    assert "anomaly in solution 'peg_in_hole'" in stopped.reason
    blind = run_case(task_file, learned, "monitoring", "obstacle_unmonitored", seed=5)
    assert blind.status == "finished" and blind.anomalies == () and not blind.monitoring
    assert blind.outcome == "not inserted"


def test_fof_run_executes_a_learned_conditional_task(weight: tuple[Path, Any]) -> None:
    task_file, _ = weight
    result = run_fof("run", str(task_file))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "learned_solutions" in result.stdout


@pytest.mark.slow
@pytest.mark.parametrize("experiment", ["monitoring", "weight", "alternatives"])
def test_the_experiments_of_7_2_5_are_correct_in_every_run(experiment: str) -> None:
    from fof_framework.learning.solutions.experiment import run_experiment

    runs = run_experiment(experiment, runs=20)
    wrong = [(r.case, r.seed, r.status, r.outcome, r.reason) for r in runs if not r.correct]
    assert not wrong
