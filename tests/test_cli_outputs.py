"""Output paths are checked before the work, and a late write failure loses nothing else."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from .conftest import REPO, run_fof

TASK = str(REPO / "tasks" / "pick_and_place.yaml")
WORKCELL = str(REPO / "ontology" / "workcells" / "variable_workstation.ttl")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["run", TASK, "--report", "/proc/r.json", "--save-kb", "{tmp}/ok.ttl"],
         "--report /proc/r.json: cannot write in /proc"),
        (["run", TASK, "--record", "{tmp}/nodir/r.h5"], "folder {tmp}/nodir does not exist"),
        (["run", TASK, "--save-kb", "{tmp}/world.png"], "--save-kb {tmp}/world.png: expected a"),
        (["dataset", "build", "--per-class", "1", "--out", "{tmp}/nodir/x.h5", "-j", "1"],
         "--out {tmp}/nodir/x.h5: folder {tmp}/nodir does not exist"),
        (["demo", "synth", "--skill", "touch", "--n", "1", "--out", "{tmp}/nodir/x.h5"],
         "folder {tmp}/nodir does not exist"),
        (["demo", "synth-task", "--task", "stamping", "--out", "{tmp}"], "is a folder"),
        (["train", "--data", "{tmp}/missing.h5", "--out", "/proc/m.joblib"],
         "--out /proc/m.joblib: cannot write in /proc"),
        (["train", "--data", "{tmp}/missing.h5", "--out", "{tmp}/model.txt"],
         "expected a .joblib file"),
        (["evaluate", "--data", "{tmp}/missing.h5", "--confusion", "/proc/c.png"],
         "--confusion /proc/c.png: cannot write in /proc"),
        (["task", "convert", TASK, "{tmp}/nodir/t.ttl"], "folder {tmp}/nodir does not exist"),
        (["recognize", "{tmp}/d.h5", "--kb", "{tmp}/a.ttl", "--save-kb", "{tmp}/a.ttl"],
         "is the --kb input"),
        (["retrain", "--memory", "{tmp}/typo.json", "--out", "{tmp}/m.joblib"],
         "--memory {tmp}/typo.json: no such file"),
    ],
    ids=lambda value: value[0] if isinstance(value, list) else None,
)  # fmt: skip
def test_a_bad_output_path_is_refused_before_the_work(
    tmp_path: Path, args: list[str], message: str
) -> None:
    (tmp_path / "a.ttl").write_text("")
    (tmp_path / "d.h5").write_text("")
    result = run_fof(*[a.replace("{tmp}", str(tmp_path)) for a in args])
    assert result.returncode == 2, result.stdout + result.stderr
    assert message.replace("{tmp}", str(tmp_path)) in result.stderr
    assert "Traceback" not in result.stderr
    assert "success" not in result.stdout  # nothing ran
    assert not (tmp_path / "ok.ttl").exists()


@pytest.mark.sim
def test_a_failed_late_write_still_writes_the_others(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from typer.testing import CliRunner

    from fof_framework import files
    from fof_framework.cli import app

    real = files.atomic_write_text

    def full_disk(path, text):  # the report cannot be written, the KB can
        if str(path).endswith(".json"):
            raise OSError(28, "No space left on device")
        return real(path, text)

    monkeypatch.setattr(files, "atomic_write_text", full_disk)
    report, kb = tmp_path / "r.json", tmp_path / "after.ttl"
    result = CliRunner().invoke(app, ["run", TASK, "--report", str(report), "--save-kb", str(kb)])
    assert result.exit_code == 2, result.output
    assert "not written: --report" in result.output and "No space left" in result.output
    assert kb.is_file() and not report.exists()


@pytest.mark.sim
def test_a_failed_run_writes_its_report_but_not_its_kb(tmp_path: Path) -> None:
    broken = tmp_path / "broken.yaml"
    broken.write_text(
        f"task: broken\nworkcell: {WORKCELL}\nsteps:\n"
        "  - skill: place\n    params: {storage: vw:housing_storage}\n"
    )
    report, kb, record = tmp_path / "r.json", tmp_path / "after.ttl", tmp_path / "r.h5"
    result = run_fof(
        "run", str(broken), "--report", str(report), "--save-kb", str(kb), "--record", str(record)
    )
    assert result.returncode == 1
    assert report.is_file() and '"outcome": "failure"' in report.read_text()
    assert not kb.exists() and "not written: --save-kb" in result.stderr
    # the run stopped before the robot moved: nothing to record, and no traceback
    assert not record.exists() and "not written: --record" in result.stderr
    assert "Traceback" not in result.stdout + result.stderr


@pytest.mark.sim
def test_step_lines_do_not_land_on_the_spinner_in_a_terminal(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """stdout and stderr share a terminal: the spinner is taken down for each step line."""
    import io
    import re

    from rich.console import Console

    from fof_framework import cli

    terminal = io.StringIO()
    for name, stderr in (("out", False), ("err", True)):
        console = Console(
            file=terminal, force_terminal=True, width=200, stderr=stderr, highlight=False
        )
        monkeypatch.setattr(cli, name, console)
    result = CliRunner().invoke(cli.app, ["run", str(REPO / "tasks" / "pick_and_place.yaml")])
    assert result.exit_code == 0, result.output
    plain = re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", terminal.getvalue())
    step_lines = [line for line in re.split(r"[\r\n]", plain) if " step " in line]
    assert len(step_lines) == 3, plain
    for line in step_lines:
        assert line.startswith("success"), f"a step line shares the spinner's line: {line!r}"
