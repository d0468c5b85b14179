"""The layers stay visible: no import cycles, RDF only in kb/, libraries use public seams."""

from __future__ import annotations

import ast
import pkgutil
import subprocess
import sys
from pathlib import Path

import fof_framework

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src" / "fof_framework"

MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(fof_framework.__path__, prefix="fof_framework.")
    if not m.name.endswith("__main__")  # runs the CLI
)

# What a skill file or a primitive file may import from fof_framework: the contracts and
# their support modules, the KB's public names, geometry and the shared constants. Not
# the executor, the planner's internals or the simulator.
SKILL_IMPORTS = {
    "fof_framework.constants",
    # the demonstration data model (numpy only): what Skill.parameterize reads (θ = f(X))
    "fof_framework.demo.model",
    "fof_framework.geometry",
    "fof_framework.kb",
    "fof_framework.primitive",
    "fof_framework.skill",
    "fof_framework.skill_support",
    # learned skills (thesis ch. 6, 7.2) read their model through one seam per method
    "fof_framework.learning.exploration.steps",
    "fof_framework.learning.solutions.steps",
}
PRIMITIVE_IMPORTS = {
    "fof_framework.constants",
    "fof_framework.geometry",
    "fof_framework.planning",  # its public errors (PlanningError, UnreachableError)
    "fof_framework.primitive",
    "fof_framework.primitive_support",
    "fof_framework.learning.exploration.steps",  # dmp_motion rolls out a learned DMP
    "fof_framework.learning.solutions.steps",  # execute_solutions runs Algorithm 7
}
# Names of fof_framework.kb that are RDF vocabulary, not the KB's API.
RDF_NAMES = {"FOF", "VW", "DEMO", "CORA", "TASK", "PREFIXES", "RDF", "RDFS", "OWL", "XSD", "SH"}


def test_every_module_imports_first_in_a_fresh_interpreter() -> None:
    """Each module imported before any other of the package (an import cycle shows here).

    One interpreter for all: before each import every fof_framework module is dropped, so
    each is imported first, as in a fresh interpreter; third-party modules stay loaded.
    """
    script = (
        "import importlib, sys\n"
        f"modules = {MODULES!r}\n"
        "failed = []\n"
        "for name in modules:\n"
        "    for loaded in [m for m in sys.modules if m.split('.')[0] == 'fof_framework']:\n"
        "        del sys.modules[loaded]\n"
        "    try:\n"
        "        importlib.import_module(name)\n"
        "    except Exception as exc:\n"
        "        failed.append(f'{name}: {type(exc).__name__}: {exc}')\n"
        "print('\\n'.join(failed))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "", result.stdout
    assert "fof_framework.tasks" in MODULES and "fof_framework.kb.core" in MODULES


def test_the_issue_example_of_a_cycle_imports() -> None:
    result = subprocess.run(
        [sys.executable, "-c", "from fof_framework.tasks import TaskSpec"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr


def _imports(path: Path) -> list[tuple[str, list[str], int]]:
    """``(module, imported names, line)`` of every import in a file, relative ones resolved."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = ""
    if SRC in path.parents:
        package = ".".join(("fof_framework", *path.relative_to(SRC).parent.parts))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(alias.name, [], node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join([*base, module] if module else base)
            found.append((module, [a.name for a in node.names], node.lineno))
    return found


def _python_files(directory: Path) -> list[Path]:
    return sorted(p for p in directory.rglob("*.py") if "__pycache__" not in p.parts)


def test_rdf_terms_live_only_in_kb() -> None:
    offenders = []
    for path in (
        _python_files(SRC) + _python_files(REPO / "skills") + _python_files(REPO / "primitives")
    ):
        if SRC / "kb" in path.parents:
            continue
        for module, names, line in _imports(path):
            rdf = module.split(".")[0] in ("rdflib", "pyshacl", "owlready2")
            vocabulary = module.startswith("fof_framework.kb") and RDF_NAMES & set(names)
            if rdf or vocabulary or module == "fof_framework.kb.namespaces":
                offenders.append(f"{path.relative_to(REPO)}:{line}: {module} {names}")
    assert offenders == []


def _check_library(directory: Path, allowed: set[str]) -> list[str]:
    offenders = []
    for path in _python_files(directory):
        for module, _, line in _imports(path):
            if module.split(".")[0] == "fof_framework" and module not in allowed:
                offenders.append(f"{path.relative_to(REPO)}:{line}: imports {module}")
    return offenders


def test_skills_use_only_the_skill_contract_the_kb_and_their_support_module() -> None:
    assert _check_library(REPO / "skills", SKILL_IMPORTS) == []


def test_primitives_use_only_the_primitive_contract_and_their_support_module() -> None:
    assert _check_library(REPO / "primitives", PRIMITIVE_IMPORTS) == []
