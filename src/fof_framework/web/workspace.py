"""The folder the web editor may write to and read from (uploads, task files).

Everything the page names by path — a task to save or open, an uploaded demonstration —
is resolved inside one workspace folder chosen when the server starts; a path that
leaves it (``..``, an absolute path elsewhere, a symbolic link pointing out) is refused
with :class:`WorkspacePathError`. Uploads have a size limit.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

TASK_SUFFIXES = (".yaml", ".yml", ".ttl")
"""Task file forms the page saves and opens (YAML, or RDF as Turtle)."""

DEMO_SUFFIXES = (".h5", ".hdf5")
"""Demonstration files the page accepts (KROCO or sequence layout)."""

MAX_UPLOAD_BYTES = 64 * 1024 * 1024
"""Largest demonstration upload (64 MiB: about 20 minutes of 50 Hz samples per file × 100)."""

_SAFE_NAME = re.compile(r"[^A-Za-z0-9._-]+")


class WorkspacePathError(ValueError):
    """A path the web editor refuses: outside the workspace, or of the wrong kind."""


class Workspace:
    """A folder for the files of one editing session.

    Args:
        root: the folder (created if missing).
        max_upload_bytes: largest accepted upload.
    """

    def __init__(self, root: str | os.PathLike[str], *, max_upload_bytes: int = MAX_UPLOAD_BYTES):
        self.root = Path(root).resolve()
        self.root.mkdir(parents=True, exist_ok=True)
        self.max_upload_bytes = int(max_upload_bytes)

    @property
    def uploads(self) -> Path:
        """Where uploaded and recorded demonstrations are kept."""
        folder = self.root / "demonstrations"
        folder.mkdir(exist_ok=True)
        return folder

    def resolve(self, relative: str, *, suffixes: tuple[str, ...]) -> Path:
        """The workspace file ``relative`` names.

        Raises:
            WorkspacePathError: empty, outside the workspace, or another extension.
        """
        text = str(relative).strip()
        if not text or "\x00" in text:
            raise WorkspacePathError("give a file name inside the workspace, e.g. task.yaml")
        candidate = Path(text)
        path = (candidate if candidate.is_absolute() else self.root / candidate).resolve()
        if path != self.root and self.root not in path.parents:
            raise WorkspacePathError(
                f"{text!r} is outside the workspace {self.root}; the editor reads and writes "
                "only files inside it"
            )
        if path.suffix.lower() not in suffixes:
            raise WorkspacePathError(f"{text!r}: expected a file ending in {', '.join(suffixes)}")
        return path

    def relative(self, path: Path) -> str:
        """``path`` as the page shows it (relative to the workspace when inside)."""
        try:
            return path.resolve().relative_to(self.root).as_posix()
        except ValueError:
            return str(path)

    def task_files(self) -> list[str]:
        """The task files in the workspace (relative paths, sorted)."""
        generated = (self.root / "runs", self.root / "demonstrations")
        found = [
            p
            for p in self.root.rglob("*")
            if p.suffix.lower() in TASK_SUFFIXES
            and p.is_file()
            and not p.name.startswith(".")
            and not any(folder in p.parents for folder in generated)
        ]
        return sorted(self.relative(p) for p in found)

    def upload_path(self, filename: str) -> Path:
        """A new file in :attr:`uploads` for an upload called ``filename`` (never replaces one).

        Raises:
            WorkspacePathError: not an HDF5 file name.
        """
        name = _SAFE_NAME.sub("_", Path(filename or "").name).strip("._") or "demonstration.h5"
        if Path(name).suffix.lower() not in DEMO_SUFFIXES:
            raise WorkspacePathError(
                f"{filename!r}: expected an HDF5 demonstration file ({', '.join(DEMO_SUFFIXES)})"
            )
        stem, suffix = Path(name).stem, Path(name).suffix
        path, n = self.uploads / name, 1
        while path.exists():
            n += 1
            path = self.uploads / f"{stem}-{n}{suffix}"
        return path
