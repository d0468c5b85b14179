"""The Python examples of the README and of docs/*.md run as written.

Each page runs in a scratch directory, its blocks in order. A block preceded by
``<!-- file: PATH -->`` is written to PATH (a skill or primitive library file the later
blocks use); every other block runs as a script and must print something. A ``print``
line that ends in ``# prints: <text>`` must print that text.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import REPO

PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
BLOCK = re.compile(r"(?:<!-- file: (?P<file>[^ ]+) -->\n)?```python\n(?P<code>.*?)```", re.S)
EXPECTED = re.compile(r"^\s*print\(.*\)\s+# prints: (?P<text>.+)$", re.M)


def _blocks(page: Path) -> list[tuple[str | None, str]]:
    return [(m["file"], m["code"]) for m in BLOCK.finditer(page.read_text(encoding="utf-8"))]


DOCUMENTED = [p for p in PAGES if _blocks(p)]


def test_the_pages_with_examples_are_found() -> None:
    names = {p.name for p in DOCUMENTED}
    assert {"README.md", "extending.md", "recognition.md"} <= names


@pytest.mark.sim
@pytest.mark.parametrize("page", DOCUMENTED, ids=[p.name for p in DOCUMENTED])
def test_examples_run(page: Path, tmp_path: Path) -> None:
    for number, (file, code) in enumerate(_blocks(page)):
        if file is not None:
            target = tmp_path / file
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(code, encoding="utf-8")
            continue
        script = tmp_path / f"block{number}.py"
        script.write_text(code, encoding="utf-8")
        result = subprocess.run(
            [sys.executable, str(script)],
            capture_output=True,
            text=True,
            cwd=tmp_path,
            timeout=600,
        )
        where = f"{page.name} block {number}"
        assert result.returncode == 0, f"{where}:\n{result.stderr}"
        assert result.stdout.strip(), f"{where} printed nothing"
        for expected in EXPECTED.finditer(code):
            assert expected["text"].strip() in result.stdout, (where, expected["text"])
