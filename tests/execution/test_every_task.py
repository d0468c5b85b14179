"""Every shipped task file runs headless to success and leaves a valid KB."""

from __future__ import annotations

from pathlib import Path

import pytest

from fof_framework.execution.session import open_session

from ..conftest import REPO, ContactMonitor

pytestmark = pytest.mark.sim

TASK_FILES = sorted(p for p in (REPO / "tasks").iterdir() if p.suffix in (".yaml", ".yml", ".ttl"))


@pytest.mark.parametrize("path", TASK_FILES, ids=lambda p: p.name)
def test_task_runs(path: Path, validated) -> None:
    with open_session(path) as session:
        monitor = ContactMonitor(session)
        session.executor.on_tick = monitor
        report = session.run()
        assert report.success, report.reason
        assert monitor.unexpected == set(), monitor.unexpected
        validated(session.kb, f"world after {path.name}")
