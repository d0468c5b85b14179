"""Shared fixtures. Every world the tests use is SHACL-validated here before use."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fof_framework.kb import KnowledgeBase
from fof_framework.resources import example_workcell

REPO = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures"


def _validated(kb: KnowledgeBase, what: str) -> KnowledgeBase:
    report = kb.validate()
    assert report.conforms, f"test fixture {what} violates the shapes:\n{report}"
    return kb


@pytest.fixture(scope="session")
def example_kb_validated() -> None:
    """Validate the shipped example workcell once per session."""
    kb = KnowledgeBase()
    kb.load(example_workcell())
    _validated(kb, str(example_workcell()))


@pytest.fixture
def kb(example_kb_validated: None) -> KnowledgeBase:
    """A fresh KB holding the (validated) example workcell."""
    kb = KnowledgeBase()
    kb.load(example_workcell())
    return kb


@pytest.fixture
def validated():
    """Call to assert a KB conforms (used after world-state updates)."""
    return _validated


def run_fof(
    *args: str, input: str | None = None, cwd: Path | None = None
) -> subprocess.CompletedProcess:
    """Run the real ``fof`` entry point (the installed console script when present)."""
    exe = shutil.which("fof", path=str(Path(sys.executable).parent)) or shutil.which("fof")
    command = [exe] if exe else [sys.executable, "-m", "fof_framework"]
    env = {**os.environ, "COLUMNS": "200", "NO_COLOR": "1", "TERM": "dumb"}
    return subprocess.run(
        [*command, *args],
        capture_output=True,
        text=True,
        input=input,
        cwd=cwd or REPO,
        env=env,
        timeout=120,
    )
