"""Every benchmark script keeps running (tiny sizes; timings are their output, not asserted)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _run(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(REPO / "benchmarks" / script), *args],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=REPO,
        # A wide terminal for the scripts that size their tables to it (bench_validation).
        env={**os.environ, "COLUMNS": "300"},
    )


def test_bench_kb_runs_on_a_small_world() -> None:
    result = _run("bench_kb.py", "--artifacts", "200", "--repeat", "3")
    assert result.returncode == 0, result.stderr
    assert "world_pose depth 5, cached" in result.stdout


def test_bench_editor_runs_on_a_small_world() -> None:
    result = _run("bench_editor.py", "--artifacts", "200", "--steps", "6", "--repeat", "2")
    assert result.returncode == 0, result.stderr
    assert "options(step 6, pick.object)" in result.stdout


def test_bench_recognition_runs() -> None:
    result = _run("bench_recognition.py", "--repeat", "3")
    assert result.returncode == 0, result.stderr
    assert "streaming segmentation" in result.stdout and "train SVM" in result.stdout


def test_bench_planning_runs_small() -> None:
    result = _run("bench_planning.py", "--repeat", "2", "--samples", "20")
    assert result.returncode == 0, result.stderr
    assert "RRTConnect pick approach" in result.stdout
    assert "is_valid_exact" in result.stdout


@pytest.mark.sim
def test_bench_execution_runs_the_default_task_once() -> None:
    result = _run("bench_execution.py", "--repeat", "1", "--profile", "5")
    assert result.returncode == 0, result.stderr
    for text in ("pick_and_place.yaml", "planned_motion", "simulation", "planning", "RTF"):
        assert text in result.stdout, text
    assert "run failure" not in result.stdout


def test_bench_execution_names_a_missing_task(tmp_path: Path) -> None:
    result = _run("bench_execution.py", str(tmp_path / "stamping.yaml"), "--repeat", "1")
    assert result.returncode == 2
    assert "does not exist" in result.stdout


@pytest.mark.sim
def test_bench_teaching_runs_one_demonstration() -> None:
    result = _run("bench_teaching.py", "--repeat", "1", "--skills", "touch")
    assert result.returncode == 0, result.stderr
    assert "touch, one demonstration" in result.stdout


def test_bench_teaching_names_an_unknown_skill() -> None:
    result = _run("bench_teaching.py", "--skills", "juggle")
    assert result.returncode == 2
    assert "unknown skill(s) ['juggle']" in result.stderr


def test_bench_validation_runs_small() -> None:
    result = _run(
        "bench_validation.py",
        "--steps",
        "40",
        "--artifacts",
        "200",
        "--repeat",
        "1",
        "--reference",
    )
    assert result.returncode == 0, result.stderr
    assert "validate task, 40 steps" in result.stdout and "pySHACL alone" in result.stdout


def _family_file(path: Path, per_kind: int, families: int) -> Path:
    """Synthetic presses and slides, their family ``kind:i`` for i < ``families``."""
    from fof_framework.demo.io import write_kroco
    from tests.recognition.helpers import contact_demo

    demos = [
        contact_demo(kind, s).replace(attributes={"family": f"{kind}:{s % families}"})
        for kind in ("press", "press_and_slide")
        for s in range(per_kind)
    ]
    write_kroco(path, demos)
    return path


def test_compare_feature_sets_runs_on_a_small_file(tmp_path: Path) -> None:
    test = _family_file(tmp_path / "t.h5", 3, 1)
    result = _run("compare_feature_sets.py", "--test", str(test))
    assert result.returncode == 0, result.stderr
    assert "default_features compressed" in result.stdout and "press:0" in result.stdout


def test_reject_on_held_out_families_runs_on_a_small_file(tmp_path: Path) -> None:
    data = _family_file(tmp_path / "t.h5", 8, 2)
    result = _run("reject_on_held_out_families.py", "--data", str(data))
    assert result.returncode == 0, result.stderr
    assert "16 segments held out by family" in result.stdout
    assert "errors asked" in result.stdout and "0.20" in result.stdout


def test_window_recognition_runs_on_small_files(tmp_path: Path) -> None:
    from fof_framework.demo.io import write_sequence
    from tests.recognition.test_window_features import _task

    write_sequence(tmp_path / "train.h5", [_task(s) for s in range(3)])
    write_sequence(tmp_path / "test.h5", [_task(9)])
    result = _run(
        "window_recognition.py",
        "--train",
        str(tmp_path / "train.h5"),
        "--test",
        str(tmp_path / "test.h5"),
    )
    assert result.returncode == 0, result.stderr
    assert "trained on" in result.stdout and result.stdout.strip().splitlines()[-1].startswith(
        "all"
    )


def test_sequence_benchmarks_run_on_small_files(tmp_path: Path) -> None:
    from fof_framework.demo.io import write_sequence
    from tests.recognition.helpers import whole_task

    train, test = tmp_path / "train.h5", tmp_path / "test.h5"
    write_sequence(train, [whole_task(s) for s in range(4)])
    write_sequence(test, [whole_task(s) for s in (40, 41)])
    model = tmp_path / "seq.joblib"
    from tests.conftest import run_fof

    assert run_fof("train-sequence", "--data", str(train), "--out", str(model)).returncode == 0
    result = _run("sequence_recognition.py", "--model", str(model), str(test))
    assert result.returncode == 0, result.stderr
    assert "test.h5" in result.stdout and "combined" in result.stdout
    result = _run("sequence_throughput.py", str(test), "--model", str(model), "--seconds", "5")
    assert result.returncode == 0, result.stderr
    assert "samples/s" in result.stdout


@pytest.mark.sim
def test_bench_parameterization_runs() -> None:
    result = _run("bench_parameterization.py", "--repeat", "2")
    assert result.returncode == 0, result.stderr
    for text in ("touch.parameterize", "insert.parameterize", "steps_from_sequence"):
        assert text in result.stdout, text


@pytest.mark.sim
def test_bench_web_scene_runs() -> None:
    result = _run("bench_web_scene.py", "--repeat", "3")
    assert result.returncode == 0, result.stderr
    assert "poses" in result.stdout


def test_bench_monitoring_runs_small() -> None:
    result = _run("bench_monitoring.py", "--seconds", "3", "--demos", "2", "--repeat", "2")
    assert result.returncode == 0, result.stderr
    assert "Monitor.step (numba), per step" in result.stdout
    assert "closest_state" in result.stdout
