"""The ``fof`` command through its real entry point (a subprocess)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from fof_framework.resources import example_workcell

from .conftest import REPO, run_fof

WORKCELL = str(example_workcell())
TASK = str(REPO / "tasks" / "pick_and_place_housing.yaml")


def test_help_has_examples() -> None:
    result = run_fof("--help")
    assert result.returncode == 0
    assert "Examples" in result.stdout
    for command in ("validate", "query", "pose", "frames", "skills", "task", "example"):
        assert command in result.stdout
    assert "fof pose vw:housing_1" in run_fof("pose", "--help").stdout


def test_example_main_job() -> None:
    result = run_fof("example")
    assert result.returncode == 0, result.stderr
    assert "conforms" in result.stdout
    assert "vw:housing_1" in result.stdout and "pick" in result.stdout
    # From a checkout, the task shown is the checkout's own file, not the installed copy.
    assert "fof run tasks/pick_and_place.yaml" in result.stdout, result.stdout


def test_example_on_another_workcell_says_why_it_does_not_run(tmp_path: Path) -> None:
    result = run_fof("example", "--workcell", WORKCELL, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "not run" in result.stdout and f"--workcell {WORKCELL}" in result.stdout
    assert "success" not in result.stdout


def test_validate_conforming_and_violating(tmp_path: Path) -> None:
    ok = run_fof("validate", WORKCELL, TASK)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    broken = tmp_path / "broken.ttl"
    broken.write_text(
        Path(WORKCELL).read_text()
        + "\nvw:housing_1 fof:spatialParent vw:hs_place_5 .\n"  # a second parent
    )
    bad = run_fof("validate", str(broken))
    assert bad.returncode == 1
    assert "vw:housing_1" in bad.stdout or "housing_1" in bad.stdout
    as_json = json.loads(run_fof("validate", str(broken), "--format", "json").stdout)
    assert as_json["conforms"] is False and as_json["violations"]


def test_validate_malformed_input_exits_2_with_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.ttl"
    bad.write_text("@prefix ex: <http://e/> .\nex:a ex:b .\n")
    result = run_fof("validate", str(bad))
    assert result.returncode == 2
    assert f"{bad}:2" in result.stderr
    missing = run_fof("validate", str(tmp_path / "missing.ttl"))
    assert missing.returncode == 2 and "no such file" in missing.stderr
    yaml_bad = tmp_path / "t.yaml"
    yaml_bad.write_text("task: t\nsteps: [\n")
    assert run_fof("validate", str(yaml_bad)).returncode == 2


def test_validate_task_with_missing_parameter_exits_1(tmp_path: Path) -> None:
    task = tmp_path / "t.yaml"
    task.write_text("task: t\nsteps:\n  - skill: place\n")
    result = run_fof("validate", WORKCELL, str(task))
    assert result.returncode == 1
    assert "missing required parameter(s) storage" in result.stderr
    assert f"{task}:3" in result.stderr


def test_query_formats() -> None:
    sparql = "SELECT ?a WHERE { ?a fof:idealizedByDesign vw:HousingDesign } ORDER BY ?a"
    table = run_fof("query", sparql)
    assert table.returncode == 0 and "vw:housing_1" in table.stdout and "3 row(s)" in table.stdout
    csv_out = run_fof("query", sparql, "--kb", WORKCELL, "--format", "csv").stdout.splitlines()
    assert csv_out[0] == "a" and len(csv_out) == 4
    data = json.loads(run_fof("query", sparql, "--format", "json").stdout)
    assert data["head"]["vars"] == ["a"]
    assert data["results"]["bindings"][0]["a"]["type"] == "uri"
    ask = run_fof("query", "ASK { vw:hs_place_3 a fof:Place }")
    assert ask.stdout.strip() == "true"


def test_query_syntax_error_exits_2() -> None:
    result = run_fof("query", "SELEC ?x WHERE { ?x ?p ?o }")
    assert result.returncode == 2 and "SPARQL syntax error at line 1, column 1" in result.stderr


def test_pose_text_and_json() -> None:
    data = json.loads(run_fof("pose", "vw:housing_1", "--format", "json").stdout)
    assert data["position"] == pytest.approx([-0.31, 0.38, 0.79])
    assert data["quaternion"] == pytest.approx([0, 0, 0, 1])
    full = run_fof(
        "pose",
        "<https://w3id.org/fof_framework/workcells/variable_workstation#housing_1>",
        "--relative-to",
        "vw:hs_place_1",
        "--format",
        "json",
    )
    assert json.loads(full.stdout)["position"] == pytest.approx([0, 0, 0.02])
    assert "position" in run_fof("pose", "vw:housing_1").stdout


def test_pose_errors() -> None:
    unknown = run_fof("pose", "vw:ghost")
    assert unknown.returncode == 1 and "vw:ghost" in unknown.stderr
    prefix = run_fof("pose", "zz:ghost")
    assert prefix.returncode == 2 and "unknown prefix 'zz'" in prefix.stderr


def test_pose_of_cyclic_chain_exits_1(tmp_path: Path) -> None:
    cyclic = tmp_path / "cycle.ttl"
    t = "[ fof:x 0.0 ; fof:y 0.0 ; fof:z 0.0 ; fof:qx 0.0 ; fof:qy 0.0 ; fof:qz 0.0 ; fof:qw 1.0 ]"
    cyclic.write_text(
        "@prefix fof: <https://w3id.org/fof_framework/ontology#> .\n@prefix ex: <http://e/> .\n"
        f"ex:a fof:spatialParent ex:b ; fof:transform {t} .\n"
        f"ex:b fof:spatialParent ex:a ; fof:transform {t} .\n"
    )
    result = run_fof("pose", "ex:a", "--kb", str(cyclic))
    assert result.returncode == 1 and "cycle" in result.stderr and "ex:b" in result.stderr
    assert run_fof("validate", str(cyclic)).returncode == 1
    # the frame tree names the cycle instead of printing fof:world alone
    frames = run_fof("frames", "--kb", str(cyclic))
    assert frames.returncode == 1 and "spatialParent cycle: ex:a -> ex:b -> ex:a" in frames.stderr


def test_frames_and_skills() -> None:
    tree = run_fof("frames", "--kb", WORKCELL)
    assert tree.returncode == 0
    assert "fof:world" in tree.stdout and "vw:hs_place_1" in tree.stdout
    skills = run_fof("skills")
    assert skills.returncode == 0 and "velocity_scale" in skills.stdout
    assert "declared in the ontology, not implemented: haptic_exploration" in skills.stdout
    assert "force: float [N] = 10.0" in skills.stdout  # units from the declaration
    one = run_fof("skills", "pick")
    assert "object" in one.stdout and "fof:Design" in one.stdout
    assert run_fof("skills", "fly").returncode == 1
    ttl = run_fof("skills", "--format", "ttl")
    assert ttl.returncode == 0 and 'fof:skillName "press"' in ttl.stdout


BROKEN_SKILL = """
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import Skill, SkillDeclaration, SkillPlan


class Sloppy(Skill[SkillPlan]):
    \"\"\"Calls a primitive without the target it needs.\"\"\"

    declaration = SkillDeclaration("sloppy", "Sloppy", "Broken on purpose.", "fof:SloppySkill")

    def expand(self, params, kb):
        return SkillPlan(params=params, calls=(PrimitiveCall("cartesian_move", {"speed": 1}),))
"""


def test_skills_check_runs_the_contract(tmp_path: Path) -> None:
    good = run_fof("skills", "move", "--check")
    assert good.returncode == 0, good.stderr
    assert "move" in good.stdout and "primitive planned_motion: conforms" in good.stdout
    (tmp_path / "sloppy.py").write_text(BROKEN_SKILL)
    bad = run_fof("skills", "sloppy", "--check", "--skill-dir", str(tmp_path))
    assert bad.returncode == 1
    assert "cannot be built from the plan's parameters" in bad.stdout
    unknown = run_fof("skills", "juggle", "--check")
    assert unknown.returncode == 1 and "unknown skill 'juggle'" in unknown.stderr


def test_task_show_and_convert(tmp_path: Path) -> None:
    show = run_fof("task", "show", TASK)
    assert show.returncode == 0 and "vw:HousingDesign" in show.stdout
    ttl = tmp_path / "sub" / "task.ttl"
    ttl.parent.mkdir()
    assert run_fof("task", "convert", TASK, str(ttl)).returncode == 0
    back = tmp_path / "task.yaml"
    assert run_fof("task", "convert", str(ttl), str(back)).returncode == 0
    # The workcell path was rebased and still resolves.
    assert run_fof("task", "show", str(back)).returncode == 0


def test_task_convert_of_bad_input_writes_nothing(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("task: t\nsteps:\n  - skill: fly\n")
    target = tmp_path / "out.ttl"
    result = run_fof("task", "convert", str(bad), str(target))
    assert result.returncode == 1 and "unknown skill 'fly'" in result.stderr
    assert not target.exists()


HEAVY = ("sklearn", "pybullet", "matplotlib", "h5py", "joblib", "pinocchio", "ompl")
"""Libraries neither `fof --help` nor `fof validate` may load (docs/benchmarks.md)."""


def _loaded_by(argv: list[str], candidates: tuple[str, ...]) -> tuple[int, list[str]]:
    """Run ``fof ARGV`` in a fresh interpreter: its exit code and which candidates it loaded."""
    script = (
        "import json, sys\n"
        "from fof_framework.cli import main\n"
        f"sys.argv = ['fof', *{argv!r}]\n"
        "try:\n"
        "    main()\n"
        "except SystemExit as stop:\n"
        "    code = stop.code or 0\n"
        "else:\n"
        "    code = 0\n"
        f"print(json.dumps([code, sorted(m for m in {candidates!r} if m in sys.modules)]))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300, cwd=REPO
    )
    assert result.returncode == 0, result.stderr
    code, loaded = json.loads(result.stdout.strip().splitlines()[-1])
    return code, loaded


def test_help_and_validate_import_no_heavy_library() -> None:
    assert _loaded_by(["--help"], (*HEAVY, "rdflib", "pyshacl", "numpy")) == (0, [])
    workcell = str(REPO / "ontology" / "workcells" / "variable_workstation.ttl")
    assert _loaded_by(["validate", workcell], HEAVY) == (0, [])


TASK_FILES = sorted(p for p in (REPO / "tasks").iterdir() if p.suffix in (".yaml", ".ttl"))


@pytest.mark.parametrize("task", TASK_FILES, ids=lambda p: p.name)
def test_validate_of_a_task_file_alone_loads_its_workcell(task: Path) -> None:
    result = run_fof("validate", str(task))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "conforms" in result.stdout


def test_validate_of_a_ttl_task_names_a_missing_workcell_and_a_nan(tmp_path: Path) -> None:
    text = (REPO / "tasks" / "pick_and_place_housing.ttl").read_text()
    moved = tmp_path / "task.ttl"
    moved.write_text(text.replace("../ontology/workcells/variable_workstation.ttl", "cell.ttl"))
    result = run_fof("validate", str(moved))
    assert result.returncode == 2
    assert str(moved) in result.stderr and "workcell file not found" in result.stderr
    moved.write_text(text)  # its ../ontology/… now leads outside the task's folder
    result = run_fof("validate", str(moved))
    assert result.returncode == 2 and "outside the workspace" in result.stderr

    workcell = REPO / "ontology" / "workcells" / "variable_workstation.ttl"
    nan_task = tmp_path / "nan.ttl"
    nan_task.write_text(
        text.replace("../ontology/workcells/variable_workstation.ttl", str(workcell)).replace(
            "fof:value 3e-01", 'fof:value "NaN"^^xsd:double'
        )
    )
    result = run_fof("validate", str(nan_task))
    assert result.returncode == 1
    assert "'velocity_scale' has the value nan; expected a finite number" in result.stdout


def test_help_texts_keep_their_brackets() -> None:
    """Rich markup eats ``[x, y, z]`` in help texts unless it is escaped (``\\[``)."""
    import re

    from typer.main import get_command
    from typer.testing import CliRunner

    from fof_framework.cli import app

    def commands(group: Any, path: list[str]) -> Any:
        for name, sub in getattr(group, "commands", {}).items():
            if hasattr(sub, "commands"):
                yield from commands(sub, [*path, name])
            else:
                yield [*path, name], sub

    lost = []
    for path, command in commands(get_command(app), []):
        rendered = CliRunner().invoke(app, [*path, "--help"], env={"COLUMNS": "300"}).stdout
        flat = " ".join(rendered.split())
        texts = [command.help or "", *(getattr(p, "help", None) or "" for p in command.params)]
        for text in texts:
            for bracketed in re.findall(r"(?<!\\)\[[^\]]*\]", text):
                if " ".join(bracketed.split()) not in flat:
                    lost.append((" ".join(path), bracketed))
    assert not lost


@pytest.mark.parametrize(
    "args",
    [
        ("validate", WORKCELL, "--format", "json"),
        ("query", "SELECT (COUNT(*) AS ?n) WHERE { ?s ?p ?o }", "--format", "json"),
        ("pose", "vw:housing_1", "--format", "json"),
        ("demo", "stats", "{kroco}", "--format", "json"),
        ("dataset", "check", "{kroco}", "--format", "json"),
    ],
    ids=lambda args: " ".join(args[:2]),
)
def test_json_output_is_only_json_even_with_messages(tmp_path: Path, args: tuple[str, ...]) -> None:
    """With ``--format json`` stdout holds one JSON document; notes go to stderr."""
    import h5py
    import numpy as np

    from fof_framework.demo import Demonstration
    from fof_framework.demo.io import write_kroco

    from .demo.helpers import samples

    kroco = tmp_path / "k.h5"
    write_kroco(kroco, [Demonstration(samples(80), label="press")] * 2)
    with h5py.File(kroco, "r+") as handle:  # one bad entry: a "skipped" note on stderr
        handle["data"]["1"][5, 7] = np.nan
    result = run_fof(*(a.replace("{kroco}", str(kroco)) for a in args))
    assert result.returncode in (0, 1), result.stderr
    json.loads(result.stdout)
    if "{kroco}" in args:
        assert "skipped" in result.stderr
