"""fof task new|add|options|check|edit end to end (the real `fof` entry point)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fof_framework.tasks import load_task_yaml

from ..conftest import REPO, run_fof

WORKCELL = REPO / "ontology" / "workcells" / "variable_workstation.ttl"


@pytest.fixture
def task(tmp_path: Path) -> Path:
    """A task file in a folder of the repository's tree (its workcell path stays inside)."""
    path = tmp_path / "sort.yaml"
    result = run_fof("task", "new", "sort", "--workcell", str(WORKCELL), "--out", str(path))
    assert result.returncode == 0, result.stderr
    return path


def fof(tmp_path: Path, *args: str):
    """``fof`` letting the task in ``tmp_path`` name the repository's workcell."""
    return run_fof("--allow-path", str(REPO), *args)


def test_new_add_options_edit_check(task: Path, tmp_path: Path) -> None:
    spec = load_task_yaml(task)
    assert spec.name == "sort" and spec.steps == () and spec.workcell is not None
    add = fof(
        tmp_path,
        "task",
        "add",
        str(task),
        "pick",
        "-p",
        "object=vw:HousingDesign",
        "-p",
        "storage=vw:housing_storage",
    )
    assert add.returncode == 0, add.stderr
    assert "added step 0 (pick)" in add.stdout
    options = fof(
        tmp_path, "task", "options", str(task), "1", "place", "--skill", "place", "--format", "json"
    )
    assert options.returncode == 0, options.stderr
    data = json.loads(options.stdout)
    assert data["values"] == ["vw:hs_place_1", "vw:hs_place_3", "vw:hs_place_5"]
    assert {"from_step": 0, "output": "picked_artifact"} not in data["references"]  # a place
    table = fof(tmp_path, "task", "options", str(task), "1", "place", "--skill", "place")
    assert "housing storage place 3" in table.stdout
    add = fof(
        tmp_path,
        "task",
        "add",
        str(task),
        "place",
        "-p",
        "storage=vw:housing_storage",
        "-p",
        "place=vw:hs_place_3",
    )
    assert add.returncode == 0, add.stderr
    add = fof(
        tmp_path,
        "task",
        "add",
        str(task),
        "move",
        "-p",
        "target={from_step: 1, output: placed_at}",
        "-p",
        "height_offset=0.2",
    )
    assert add.returncode == 0, add.stderr
    for edit in (
        ["set", "1", "velocity_scale=0.3"],
        ["duplicate", "2"],
        ["move", "3", "2"],
        ["delete", "3"],
        ["label", "0", "Take one"],
    ):
        result = fof(tmp_path, "task", "edit", str(task), *edit)
        assert result.returncode == 0, (edit, result.stderr)
    spec = load_task_yaml(task)
    assert [s.skill for s in spec.steps] == ["pick", "place", "move"]
    assert spec.steps[0].label == "Take one" and spec.steps[1].params["velocity_scale"] == 0.3
    check = fof(tmp_path, "task", "check", str(task))
    assert check.returncode == 0, check.stderr
    assert "fit their world" in check.stdout


@pytest.mark.parametrize(
    ("args", "code", "words"),
    [
        (
            ["edit", "{t}", "set", "1", "place=vw:hs_place_2"],
            1,
            ["step 1 (place)", "parameter 'place'", "vw:hs_place_2", "valid values: vw:hs_place_1"],
        ),
        (["edit", "{t}", "set", "1", "velocity_scale=fast"], 1, ["velocity_scale", "float"]),
        (["edit", "{t}", "set", "7", "velocity_scale=0.2"], 1, ["there is no step 7"]),
        (["edit", "{t}", "set", "1", "no-equals-sign"], 2, ["expected NAME=VALUE"]),
        (["edit", "{t}", "delete", "1"], 1, ["step 2 (move)", "output 'placed_at'"]),
        (["edit", "{t}", "relabel", "1", "juggle"], 1, ["juggle"]),
        (
            ["add", "{t}", "pick", "-p", "object=vw:BoxDesign", "--at", "1"],
            1,
            ["step 1 (pick)", "holds vw:housing_1"],
        ),
        (
            ["add", "{t}", "place", "-p", "storage=vw:housing_storage", "--at", "0"],
            1,
            ["step 0 (place)", "holds nothing"],
        ),
        (["options", "{t}", "9", "place"], 1, ["there is no step 9"]),
    ],
)
def test_bad_input_leaves_the_file_byte_identical(
    task: Path, tmp_path: Path, args: list[str], code: int, words: list[str]
) -> None:
    for add in (
        ["pick", "-p", "object=vw:HousingDesign", "-p", "storage=vw:housing_storage"],
        ["place", "-p", "storage=vw:housing_storage", "-p", "place=vw:hs_place_3"],
        ["move", "-p", "target={from_step: 1, output: placed_at}"],
    ):
        assert fof(tmp_path, "task", "add", str(task), *add).returncode == 0
    before = task.read_bytes()
    result = fof(tmp_path, "task", *[a.replace("{t}", str(task)) for a in args])
    assert result.returncode == code, result.stdout + result.stderr
    for word in words:
        assert word in result.stderr, (word, result.stderr)
    if args[0] != "options":
        assert str(task) in result.stderr or "NAME=VALUE" in result.stderr
    assert task.read_bytes() == before


def test_new_refuses_to_overwrite_and_help_has_examples(task: Path, tmp_path: Path) -> None:
    result = fof(tmp_path, "task", "new", "sort", "--workcell", str(WORKCELL), "--out", str(task))
    assert result.returncode == 2 and "--force" in result.stderr
    for command in (
        ["new"],
        ["add"],
        ["add-demo"],
        ["options"],
        ["check"],
        ["edit"],
        ["edit", "x", "set"],
    ):
        help_text = run_fof("task", *command, "--help").stdout
        assert "Example" in help_text, command


def test_a_task_without_workcell_is_refused(tmp_path: Path) -> None:
    bare = tmp_path / "bare.yaml"
    bare.write_text("task: bare\nsteps: []\n")
    result = fof(tmp_path, "task", "add", str(bare), "move", "-p", "target=vw:table")
    assert result.returncode == 1 and "names no workcell" in result.stderr
    assert bare.read_text() == "task: bare\nsteps: []\n"
