"""The planning and execution benchmark scripts keep running (tiny sizes, no timing asserts)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def _run(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(REPO / "benchmarks" / script), *args],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=REPO,
    )


def test_bench_planning_runs_small() -> None:
    result = _run("bench_planning.py", "--repeat", "2", "--samples", "20")
    assert result.returncode == 0, result.stderr
    assert "RRTConnect pick approach" in result.stdout
    assert "is_valid_exact" in result.stdout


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
