"""The Python examples of docs/recognition.md run as written (each as a script, in a
scratch directory), like the README's."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from tests.conftest import REPO

BLOCKS = re.findall(
    r"```python\n(.*?)```", (REPO / "docs" / "recognition.md").read_text(), flags=re.S
)


def test_the_page_has_examples() -> None:
    assert len(BLOCKS) >= 6


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_recognition_doc_example_runs(code: str, tmp_path) -> None:
    script = tmp_path / "example.py"
    script.write_text(code)
    result = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path, timeout=300
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip()
