"""Every command, every kind of bad input file: exit 2, the file and the problem named,
no traceback (issue 10).

Each row is (command line with ``{bad}`` for the input under test, the kind of input the
command expects). Each kind of input gets the same bad files: missing, a folder, a
device (``/dev/null``), empty, not UTF-8, and a file of another kind. The commands run in
this process (typer's runner), so the table stays cheap enough for the default tier.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from .conftest import REPO

TASK = str(REPO / "tasks" / "turn_valve.yaml")
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n" + bytes(56)

# (command, kind of input); "{bad}" is replaced by the bad file, "{tmp}" by a folder
COMMANDS: list[tuple[tuple[str, ...], str]] = [
    (("validate", "{bad}"), "rdf"),
    (("frames", "--kb", "{bad}"), "rdf"),
    (("pose", "vw:housing_1", "--kb", "{bad}"), "rdf"),
    (("query", "ASK { ?s ?p ?o }", "--kb", "{bad}"), "rdf"),
    (("run", TASK, "--workcell", "{bad}"), "rdf"),
    (("run", TASK, "--kb", "{bad}"), "rdf"),
    (("validate", "{bad}"), "yaml"),
    (("task", "show", "{bad}"), "yaml"),
    (("task", "convert", "{bad}", "{tmp}/out.ttl"), "yaml"),
    (("run", "{bad}"), "yaml"),
    (("query", "@{bad}"), "sparql"),
    (("demo", "stats", "{bad}"), "hdf5"),
    (("demo", "plot", "{bad}", "--out", "{tmp}/x.png"), "hdf5"),
    (("dataset", "check", "{bad}"), "hdf5"),
    (("train", "--data", "{bad}", "--out", "{tmp}/m.joblib"), "hdf5"),
    (("evaluate", "--data", "{bad}"), "hdf5"),
    (("cv", "--data", "{bad}"), "hdf5"),
    (("features", "--data", "{bad}"), "hdf5"),
    (("recognize", "{bad}"), "hdf5"),
    (("recognize", "{tmp}/any.h5", "--model", "{bad}"), "model"),
    (("evaluate", "--model", "{bad}", "--data", "{tmp}/any.h5"), "model"),
    (("retrain", "--memory", "{bad}", "--out", "{tmp}/m.joblib"), "memory"),
]

SUFFIX = {
    "rdf": ".ttl",
    "yaml": ".yaml",
    "sparql": ".rq",
    "hdf5": ".h5",
    "model": ".joblib",
    "memory": ".json",
}
TEXT_KINDS = {"rdf", "yaml", "sparql", "memory"}

# (name of the bad input, expected phrase for text kinds, for binary kinds); None: the
# input is acceptable for that kind (an empty Turtle file is an empty graph)
BAD_INPUTS: dict[str, tuple[str | None, str | None]] = {
    "missing": ("no such file", "no such file"),
    "folder": ("is a folder; expected a file", "is a folder; expected a file"),
    "device": ("is a character device; expected a file", "is a character device"),
    "empty": ("empty", "is empty"),
    "latin1": ("is not UTF-8 text (byte 0xe9 at line 2", None),
    "other_kind": ("is not UTF-8 text (byte 0x89 at line 1", "not a"),
}


def _make(tmp_path: Path, bad: str, kind: str) -> Path:
    path = tmp_path / f"{bad}{SUFFIX[kind]}"
    if bad == "folder":
        path.mkdir()
    elif bad == "device":
        return Path("/dev/null")
    elif bad == "empty":
        path.write_bytes(b"")
    elif bad == "latin1":
        path.write_bytes(b"# plain\n# caf\xe9 au lait\n")
    elif bad == "other_kind":
        path.write_bytes(HDF5_SIGNATURE if kind in TEXT_KINDS else b"# some text\n" * 8)
    return path


def _cases():
    for command, kind in COMMANDS:
        for bad, (text_phrase, binary_phrase) in BAD_INPUTS.items():
            phrase = text_phrase if kind in TEXT_KINDS else binary_phrase
            if phrase is None or (bad == "empty" and kind == "rdf"):
                continue
            name = f"{' '.join(command[:2])}-{kind}-{bad}"
            yield pytest.param(command, kind, bad, phrase, id=name)


@pytest.mark.parametrize(("command", "kind", "bad", "phrase"), list(_cases()))
def test_bad_input_is_named_without_a_traceback(
    tmp_path: Path, command: tuple[str, ...], kind: str, bad: str, phrase: str
) -> None:
    from fof_framework.cli import app

    path = _make(tmp_path, bad, kind)
    args = [a.replace("{bad}", str(path)).replace("{tmp}", str(tmp_path)) for a in command]
    result = CliRunner().invoke(app, args)
    assert isinstance(result.exception, SystemExit), result.exception  # no traceback
    assert result.exit_code == 2, result.output
    assert str(path) in result.stderr, result.stderr
    assert phrase in result.stderr, result.stderr


def test_gui_without_a_display_is_refused_before_anything_runs(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from fof_framework.cli import app

    monkeypatch.delenv("DISPLAY", raising=False)
    result = CliRunner().invoke(app, ["run", TASK, "--gui"])
    assert isinstance(result.exception, SystemExit), result.exception
    assert result.exit_code == 2
    assert "--gui needs a display: DISPLAY is not set" in result.stderr
