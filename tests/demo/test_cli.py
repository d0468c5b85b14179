"""``fof demo plot`` and ``fof demo stats`` through the real entry point; the CLI modules' import
cost and the file options every command shares."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from fof_framework.demo import Demonstration
from fof_framework.demo.io import write_csv, write_kroco, write_sequence
from tests.conftest import run_fof

from .helpers import samples

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    labels = ["move"] * 40 + ["press"] * 40 + ["move"] * 20
    seq = Demonstration(samples(100), labels=labels, attributes={"task": "t"})
    write_sequence(tmp_path / "seq.h5", [seq, seq.slice(0, 60)])
    kroco = [
        Demonstration(samples(50, seed=i), label=lab)
        for i, lab in enumerate(["touch", "press", "press"])
    ]
    write_kroco(tmp_path / "kroco.h5", kroco)
    write_csv(tmp_path / "demo.csv", seq)
    return {
        "sequence": tmp_path / "seq.h5",
        "kroco": tmp_path / "kroco.h5",
        "csv": tmp_path / "demo.csv",
    }


@pytest.mark.parametrize("kind", ["sequence", "kroco", "csv"])
def test_plot_writes_png(files: dict[str, Path], tmp_path: Path, kind: str) -> None:
    out = tmp_path / f"{kind}.png"
    result = run_fof("demo", "plot", str(files[kind]), "--index", "0", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:8] == PNG_MAGIC
    assert out.stat().st_size > 10_000


def test_stats_json_sequence(files: dict[str, Path]) -> None:
    result = run_fof("demo", "stats", str(files["sequence"]), "--format", "json")
    assert result.returncode == 0, result.stderr
    stats = json.loads(result.stdout)
    assert stats["demonstrations"] == 2 and stats["samples"] == 160
    press, move = stats["labels"]["press"], stats["labels"]["move"]
    assert move["segments"] == 3 and move["samples"] == 100
    assert press["segments"] == 2 and press["samples"] == 60
    np.testing.assert_allclose(press["duration"], 60 / 50)
    data = samples(100)
    np.testing.assert_allclose(press["peak_force"], np.linalg.norm(data[40:80, 7:10], axis=1).max())
    share = (np.linalg.norm(data[40:80, 7:10], axis=1) > 5).mean()
    share2 = (np.linalg.norm(data[40:60, 7:10], axis=1) > 5).sum()
    np.testing.assert_allclose(press["share_above_threshold"], (share * 40 + share2) / 60)


def test_stats_kroco_and_table(files: dict[str, Path]) -> None:
    result = run_fof("demo", "stats", str(files["kroco"]), "-f", "json", "--index", "1")
    assert result.returncode == 0, result.stderr
    assert list(json.loads(result.stdout)["labels"]) == ["press"]
    table = run_fof("demo", "stats", str(files["kroco"]))
    assert table.returncode == 0, table.stderr
    assert "press" in table.stdout and "touch" in table.stdout and "peak" in table.stdout
    csv = run_fof("demo", "stats", str(files["csv"]), "-f", "json")
    assert json.loads(csv.stdout)["samples"] == 100


def test_errors_exit_2(files: dict[str, Path], tmp_path: Path) -> None:
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    result = run_fof("demo", "stats", str(bad))
    assert result.returncode == 2 and "not a readable HDF5" in result.stderr
    result = run_fof(
        "demo", "plot", str(files["kroco"]), "--index", "7", "--out", str(tmp_path / "x.png")
    )
    assert result.returncode == 2 and "out of range" in result.stderr
    result = run_fof("demo", "stats", str(files["kroco"]), "--wrench-sign", "3")
    assert result.returncode == 2


HEAVY = ("sklearn", "pybullet", "matplotlib", "h5py", "joblib", "scipy")
"""Modules `fof --help` must not load (issue 9: fast command line)."""


def test_a_bad_demonstration_does_not_block_the_good_ones(files: dict[str, Path]) -> None:
    import h5py

    from fof_framework.cli import app

    kroco = files["kroco"]
    with h5py.File(kroco, "r+") as handle:
        data = handle["data/0"][()]
        data[3, 9] = 1e300
        handle["data/0"][...] = data
    runner = CliRunner()
    stats = runner.invoke(app, ["demo", "stats", str(kroco), "--format", "json"])
    assert stats.exit_code == 0, stats.output
    payload = json.loads(stats.stdout)
    assert payload["demonstrations"] == 2 and payload["skipped"][0]["entry"] == "/data/0"
    assert "skipped" in stats.stderr and "f_z = 1e+300" in stats.stderr
    one = runner.invoke(app, ["demo", "stats", str(kroco), "--index", "2", "--format", "json"])
    assert one.exit_code == 0 and json.loads(one.stdout)["demonstrations"] == 1
    bad = runner.invoke(app, ["demo", "stats", str(kroco), "--index", "0"])
    assert bad.exit_code == 2 and "f_z = 1e+300 at sample 3" in bad.stderr
    check = runner.invoke(app, ["dataset", "check", str(kroco), "--format", "json"])
    assert check.exit_code == 1  # a check names an unreadable entry and fails
    assert json.loads(check.stdout)["unreadable"][0]["entry"] == "/data/0"


def test_cli_modules_import_light() -> None:
    # A fresh interpreter: this one has long imported everything.
    script = (
        "import sys, fof_framework.demo.cli, fof_framework.recognition.cli\n"
        f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    )
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


def test_every_file_command_has_the_same_file_options() -> None:
    import typer

    from fof_framework.cli import app

    root = typer.main.get_command(app)
    paths = [
        ("demo", "stats"), ("demo", "plot"), ("dataset", "check"), ("train",), ("evaluate",),
        ("cv",), ("recognize",), ("retrain",), ("features",),
    ]  # fmt: skip
    for path in paths:
        command = root
        for name in path:
            command = command.commands[name]  # type: ignore[attr-defined]
        options = {p.name: p for p in command.params}
        where = " ".join(path)
        assert options["gripper"].default == "kroco", where
        assert options["wrench_sign"].default == 1, where
        assert options["wrench_sign"].opts == ["--wrench-sign"], where
