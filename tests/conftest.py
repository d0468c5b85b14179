"""Shared fixtures. Every world the tests use is SHACL-validated here before use."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from fof_framework.kb import KnowledgeBase
from fof_framework.resources import example_workcell

REPO = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures"


@pytest.fixture(scope="session", autouse=True)
def _own_parse_cache(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Tests use a parse cache of their own (kb/parse_cache.py), not the user's."""
    # (a run with FOF_CACHE_DIR set uses that one: running twice tests a warm cache)
    os.environ.setdefault("FOF_CACHE_DIR", str(tmp_path_factory.mktemp("fof_cache")))
    # models the tests train are trusted in a store of their own, not the user's
    os.environ["FOF_TRUST_STORE"] = str(tmp_path_factory.mktemp("trust") / "trusted.json")


@pytest.fixture(autouse=True)
def _fresh_workspace_policy() -> Iterator[None]:
    """The workspace policy a test (or an in-process ``fof --allow-path``) sets ends with it."""
    from fof_framework.workspace import set_policy

    yield
    set_policy(None)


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
    *args: str,
    input: str | None = None,
    cwd: Path | None = None,
    env: dict[str, str] | None = None,
) -> subprocess.CompletedProcess:
    """Run the real ``fof`` entry point (the installed console script when present).

    ``env`` adds to (or overrides) the test process's environment.
    """
    exe = shutil.which("fof", path=str(Path(sys.executable).parent)) or shutil.which("fof")
    command = [exe] if exe else [sys.executable, "-m", "fof_framework"]
    env = {**os.environ, "COLUMNS": "200", "NO_COLOR": "1", "TERM": "dumb", **(env or {})}
    return subprocess.run(
        [*command, *args],
        capture_output=True,
        text=True,
        input=input,
        cwd=cwd or REPO,
        env=env,
        timeout=120,
    )


# ------------------------------------------------------------------ pybullet sessions


class ContactMonitor:
    """Records unexpected contacts of the robot and the held object during planned motions."""

    def __init__(self, session) -> None:
        self.session = session
        self.unexpected: set[tuple[str, str]] = set()

    def __call__(self, call) -> None:
        if call.name != "planned_motion":
            return
        world, robot = self.session.world, self.session.robot
        table = world.body_of("vw:table")
        held = robot.held_body()
        for contact in world.contacts(world.robot_id):
            if contact.body_b == held or (contact.body_b == table and contact.link_a <= 0):
                continue  # fingers on the held object; the robot base on its table
            self.unexpected.add((f"robot link {contact.link_a}", self._name(contact.body_b)))
        if held is not None:
            for contact in world.contacts(held):
                if contact.body_b != world.robot_id:
                    self.unexpected.add(("held object", self._name(contact.body_b)))

    def _name(self, body: int) -> str:
        artifact = self.session.world.artifact_of(body)
        return self.session.kb.qname(artifact) if artifact is not None else str(body)


def far_away():
    """A pose far outside the workcell (to move an artifact out of the robot's reach)."""
    from fof_framework.geometry import Pose

    return Pose.from_xyz_quat([3.0, 3.0, 0.02])
