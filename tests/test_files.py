"""Atomic writes keep the old file on failure and give new files the umask's permissions."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from fof_framework.files import (
    OutputChangedError,
    atomic_write,
    atomic_write_bytes,
    atomic_write_text,
    file_state,
)


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


@pytest.mark.parametrize(("umask", "expected"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_a_new_file_gets_the_mode_open_would_give_it(
    tmp_path: Path, umask: int, expected: int
) -> None:
    old = os.umask(umask)
    try:
        path = atomic_write_text(tmp_path / "out.ttl", "text")
    finally:
        os.umask(old)
    assert path.read_text() == "text" and _mode(path) == expected


def test_a_replaced_file_keeps_its_mode(tmp_path: Path) -> None:
    path = tmp_path / "report.json"
    path.write_text("old")
    path.chmod(0o640)
    atomic_write_bytes(path, b"new")
    assert path.read_bytes() == b"new" and _mode(path) == 0o640


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    path = tmp_path / "kb.ttl"
    path.write_text("old")

    def broken(tmp: str) -> None:
        Path(tmp).write_text("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        atomic_write(path, broken)
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kb.ttl"]


def test_a_missing_directory_is_an_error_not_created(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        atomic_write_text(tmp_path / "nodir" / "x.ttl", "text")
    assert not (tmp_path / "nodir").exists()


def test_a_target_written_by_someone_else_meanwhile_is_not_replaced(tmp_path: Path) -> None:
    target = tmp_path / "kb.ttl"
    started = file_state(target)  # the command starts: no file yet
    assert started is None
    target.write_text("the other run's world")  # another process saves first
    with pytest.raises(OutputChangedError, match="was created while this command ran"):
        atomic_write_text(target, "this run's world", unchanged_since=started)
    assert target.read_text() == "the other run's world"
    assert [p.name for p in tmp_path.iterdir()] == ["kb.ttl"]

    started = file_state(target)
    atomic_write_text(target, "mine", unchanged_since=started)  # nobody else: replaced
    assert target.read_text() == "mine"
    started = file_state(target)
    os.utime(target, ns=(0, 0))
    with pytest.raises(OutputChangedError, match="changed while this command ran"):
        atomic_write_text(target, "again", unchanged_since=started)
