"""Fixtures of the web editor's tests: an app on a temporary workspace, a demonstration
file, and (for the browser tests) a real ``fof serve`` and Debian's Chromium."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from fof_framework.resources import ontology_dir
from fof_framework.web.browser import CHROMIUM_ARGS, system_chromium

FULL_STORAGE = ontology_dir() / "workcells" / "scenarios" / "full_housing_storage.ttl"


@pytest.fixture(scope="session")
def touch_demo_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A KROCO file with one touch on the housing storage from the teaching simulator."""
    from fof_framework import scenarios
    from fof_framework.demo.io import write_kroco

    path = tmp_path_factory.mktemp("demos") / "touch0.h5"
    write_kroco(path, [scenarios.touch_demonstration(0)])
    return path


@pytest.fixture
def client(tmp_path: Path) -> Iterator[object]:
    """A test client of a new task in a new workspace (example workcell, all housings)."""
    from fastapi.testclient import TestClient

    from fof_framework.web.app import ServerConfig, create_app

    config = ServerConfig(
        workspace=tmp_path / "ws",
        task=tmp_path / "ws" / "task.yaml",
        kb_files=(FULL_STORAGE,),
        max_upload_bytes=2 * 1024 * 1024,
    )
    (tmp_path / "ws").mkdir()
    with TestClient(create_app(config)) as test_client:
        yield test_client


# ---------------------------------------------------------------------- browser


def find_chromium() -> tuple[str | None, str]:
    """Debian's Chromium (``FOF_CHROMIUM`` overrides), installing it with apt-get when
    missing and allowed; ``(path, why not)``."""
    given = os.environ.get("FOF_CHROMIUM")
    found = system_chromium()
    if found:
        return found, ""
    if given:
        return None, f"FOF_CHROMIUM={given} not found"
    apt = shutil.which("apt-get")
    if apt is None or os.geteuid() != 0 or os.environ.get("FOF_INSTALL_CHROMIUM") == "0":
        return None, "Chromium is not installed and cannot be installed here (no root apt-get)"
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    install = [apt, "install", "-y", "-q", "chromium"]
    done = subprocess.run(install, capture_output=True, text=True, timeout=900, env=env)
    if done.returncode != 0:  # stale or missing package lists on a fresh machine
        subprocess.run([apt, "update", "-q"], capture_output=True, timeout=600, env=env)
        done = subprocess.run(install, capture_output=True, text=True, timeout=900, env=env)
    found = shutil.which("chromium")
    if found:
        return found, ""
    return None, f"apt-get install chromium failed: {done.stderr.strip()[-300:]}"


@pytest.fixture(scope="session")
def chromium() -> str:
    """The Chromium executable, or a visible skip saying why there is none."""
    path, why = find_chromium()
    if path is None:
        pytest.skip(f"browser tests need Chromium: {why}")
    return path


@pytest.fixture(scope="session")
def browser(chromium: str) -> Iterator[object]:
    """Playwright's Chromium driver on Debian's Chromium (no Playwright browser download)."""
    playwright_api = pytest.importorskip("playwright.sync_api")
    with playwright_api.sync_playwright() as p:
        launched = p.chromium.launch(executable_path=chromium, args=list(CHROMIUM_ARGS))
        yield launched
        launched.close()


class ServeProcess:
    """A ``fof serve`` subprocess on a free port of 127.0.0.1."""

    def __init__(self, workspace: Path, *extra: str) -> None:
        self.workspace = workspace
        workspace.mkdir(parents=True, exist_ok=True)
        command = [sys.executable, "-m", "fof_framework", "serve", "--workspace", str(workspace)]
        self.process = subprocess.Popen(
            [*command, "--port", "0", "--kb", str(FULL_STORAGE), *extra],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self.output: list[str] = []
        self.url = ""
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self.output.append(line)
            match = re.search(r"at (http://127\.0\.0\.1:\d+/)", line)
            if match:
                self.url = match.group(1)
                break
        if not self.url:
            self.process.wait(10)
            raise RuntimeError("fof serve did not start:\n" + "".join(self.output))
        # keep draining its output so that it never blocks on a full pipe
        threading.Thread(target=self._drain, daemon=True).start()

    def _drain(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self.output.append(line)

    def stop(self) -> None:
        self.process.terminate()
        try:
            self.process.wait(20)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait(10)


@pytest.fixture
def serve(tmp_path: Path) -> Iterator[ServeProcess]:
    """``fof serve`` on a new workspace (the touch-and-pick world: all housings believed)."""
    server = ServeProcess(tmp_path / "workspace")
    try:
        yield server
    finally:
        server.stop()
