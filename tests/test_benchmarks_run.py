"""The benchmark script keeps running (tiny sizes, no timing assertions)."""

from __future__ import annotations

import subprocess
import sys

from .conftest import REPO


def test_bench_kb_runs_on_a_small_world() -> None:
    result = subprocess.run(
        [
            sys.executable,
            str(REPO / "benchmarks" / "bench_kb.py"),
            "--artifacts",
            "200",
            "--repeat",
            "3",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=REPO,
    )
    assert result.returncode == 0, result.stderr
    assert "world_pose depth 5, cached" in result.stdout


def test_bench_recognition_runs() -> None:
    result = subprocess.run(
        [sys.executable, str(REPO / "benchmarks" / "bench_recognition.py"), "--repeat", "3"],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=REPO,
    )
    assert result.returncode == 0, result.stderr
    assert "streaming segmentation" in result.stdout and "train SVM" in result.stdout
