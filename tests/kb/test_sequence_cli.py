"""``fof sequence``: show and edit recognized tasks in a KB file (issue 12).

The commands run in this process (typer's runner), except for one ``fof`` process that
undoes an edit made before it.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from fof_framework.cli import app
from fof_framework.kb import KnowledgeBase

from ..conftest import run_fof

SHA = "9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08"
SKILLS = [
    {"start": 0, "end": 100, "label": "move", "scores": {"move": 1.5, "press": -0.25}},
    {"start": 100, "end": 160, "label": "close_gripper", "state": "symbolic"},
    {"start": 160, "end": 300, "label": "press", "scores": {"press": 0.75}},
    {"start": 300, "end": 400, "label": "move", "state": "preliminary"},
]


@pytest.fixture
def kb_file(tmp_path: Path) -> Path:
    kb = KnowledgeBase()
    kb.add_recognized_task(
        "stamping", SKILLS, data_file="stamping.h5", data_sha256=SHA, num_samples=400
    )
    path = tmp_path / "kb.ttl"
    kb.save(path)
    return path


def _fof(*args: str | Path):
    result = CliRunner().invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})
    assert isinstance(result.exception, SystemExit | None), result.exception  # no traceback
    return result


def _labels(path: Path, task: str = "stamping") -> list[tuple[int, int, str]]:
    kb = KnowledgeBase()
    kb.load(path)
    return [(s.start, s.end, s.label) for s in kb.recognized_skills(task)]


def test_show_lists_the_tasks_and_one_tasks_skills(kb_file: Path) -> None:
    listed = _fof("sequence", "show", kb_file)
    assert listed.exit_code == 0, listed.output
    assert "stamping" in listed.stdout and "stamping.h5 #0" in listed.stdout
    shown = _fof("sequence", "show", kb_file, "stamping")
    assert shown.exit_code == 0, shown.output
    expected = ("close_gripper", "2.00–3.20", "move 1.5", "symbolic", "preliminary", "400 samples")
    for text in expected:
        assert text in shown.stdout, text
    data = json.loads(_fof("sequence", "show", kb_file, "stamping", "--format", "json").stdout)
    assert data["task"]["name"] == "stamping" and data["task"]["data_sha256"] == SHA
    assert [(s["start"], s["end"], s["label"]) for s in data["skills"]] == [
        (0, 100, "move"),
        (100, 160, "close_gripper"),
        (160, 300, "press"),
        (300, 400, "move"),
    ]
    assert data["skills"][2]["end_seconds"] == 6.0
    tasks = json.loads(_fof("sequence", "show", kb_file, "--format", "json").stdout)["tasks"]
    assert [t["name"] for t in tasks] == ["stamping"]


def test_edits_write_the_file_and_undo_takes_them_back(kb_file: Path) -> None:
    original = _labels(kb_file)
    steps = [
        (("relabel", "stamping", "2", "slide"), "edit 0: relabel skill 2 from press to slide"),
        (("split", "stamping", "2", "200", "--label", "contour"), "edit 1: split skill 2"),
        (("merge", "stamping", "0", "--label", "pick"), "edit 2: merge skills 0"),
        (("delete", "stamping", "1", "--into", "next"), "edit 3: delete skill 1"),
    ]
    for args, said in steps:
        result = _fof("sequence", *args[:1], kb_file, *args[1:])
        assert result.exit_code == 0, result.output
        assert said in result.stdout and f"wrote {kb_file}" in result.stdout
    assert _labels(kb_file) == [(0, 160, "pick"), (160, 300, "contour"), (300, 400, "move")]
    history = _fof("sequence", "history", kb_file, "stamping")
    assert history.exit_code == 0 and "relabel skill 2 from press to slide" in history.stdout
    for _ in steps:
        assert _fof("sequence", "undo", kb_file, "stamping").exit_code == 0
    assert _labels(kb_file) == original
    again = _fof("sequence", "redo", kb_file, "stamping", "--format", "json")
    assert again.exit_code == 0, again.output
    data = json.loads(again.stdout)
    assert data["action"] == "redo" and data["edit"]["kind"] == "relabel"
    assert data["skills"][2]["label"] == "slide" and data["skills"][2]["edited"] is True
    edits = json.loads(_fof("sequence", "history", kb_file, "stamping", "-f", "json").stdout)
    assert [e["undone"] for e in edits["edits"]] == [False, True, True, True]


@pytest.mark.parametrize(
    ("args", "phrase"),
    [
        (("relabel", "stamping", "7", "move"), "task 'stamping': there is no skill 7"),
        (("relabel", "stamping", "1", "fly"), "task 'stamping', skill 1: unknown skill label"),
        (("relabel", "nope", "1", "move"), "no recognized task 'nope'"),
        (("split", "stamping", "1", "100"), "task 'stamping', skill 1: cannot split"),
        (("merge", "stamping", "3"), "task 'stamping', skill 3: is the last skill"),
        (("undo", "stamping"), "task 'stamping' has no edit to undo"),
        (("redo", "stamping"), "has no undone edit to redo"),
    ],
)
def test_a_refused_edit_exits_1_names_file_task_and_index_and_writes_nothing(
    kb_file: Path, args: tuple[str, ...], phrase: str
) -> None:
    before = kb_file.read_bytes()
    mtime = kb_file.stat().st_mtime_ns
    result = _fof("sequence", args[0], kb_file, *args[1:])
    assert result.exit_code == 1, result.output
    assert f"{kb_file}: " in result.stderr and phrase in " ".join(result.stderr.split())
    assert kb_file.read_bytes() == before and kb_file.stat().st_mtime_ns == mtime


@pytest.mark.parametrize(
    ("args", "phrase"),
    [
        (("show", "{missing}"), "no such file"),
        (("relabel", "{malformed}", "stamping", "0", "pick"), "malformed RDF"),
        (("show", "{kb}", "--format", "yaml"), "--format must be text or json"),
        (("delete", "{kb}", "stamping", "0", "--into", "up"), "--into must be previous or next"),
    ],
)
def test_unreadable_input_and_bad_usage_exit_2(
    kb_file: Path, tmp_path: Path, args: tuple[str, ...], phrase: str
) -> None:
    malformed = tmp_path / "bad.ttl"
    malformed.write_text("@prefix fof: <https://w3id.org/fof_framework/ontology#> .\nfof:a fof:b\n")
    paths = {"{missing}": tmp_path / "none.ttl", "{malformed}": malformed, "{kb}": kb_file}
    before = kb_file.read_bytes()
    result = _fof("sequence", *(str(paths.get(a, a)) for a in args))
    assert result.exit_code == 2, result.output
    assert phrase in result.stderr
    if args[1] in paths:
        assert str(paths[args[1]]) in result.stderr or args[1] == "{kb}"
    assert kb_file.read_bytes() == before


def test_a_file_without_recognized_tasks(tmp_path: Path) -> None:
    empty = tmp_path / "empty.ttl"
    empty.write_text("")
    result = _fof("sequence", "show", empty)
    assert result.exit_code == 0 and "no recognized tasks" in result.stdout


def test_an_edit_is_undone_by_a_later_process(kb_file: Path) -> None:
    """The undo runs in a process of its own: the history lives in the file."""
    edited = _fof("sequence", "relabel", kb_file, "stamping", "0", "pick")
    assert edited.exit_code == 0, edited.output
    assert _labels(kb_file)[0] == (0, 100, "pick")
    undone = run_fof("sequence", "undo", str(kb_file), "stamping")
    assert undone.returncode == 0, undone.stderr
    assert "undid edit 0: relabel skill 0 from move to pick" in undone.stdout
    assert _labels(kb_file)[0] == (0, 100, "move")


def test_help_has_examples() -> None:
    assert (
        "fof sequence split kb.ttl stamping 2 410 --label slide"
        in _fof("sequence", "--help").stdout
    )
    for command in ("show", "relabel", "delete", "merge", "split", "undo", "redo", "history"):
        text = _fof("sequence", command, "--help").stdout
        assert f"fof sequence {command} kb.ttl" in text, command
    assert "sequence" in _fof("--help").stdout
