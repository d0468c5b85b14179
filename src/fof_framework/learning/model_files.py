"""Model files named by their SHA-256 (decision 0010): one reader for every learned model.

A task step names its model file and the file's SHA-256; a skill refuses a file whose
content changed since the task was learned. The parsed model is cached by content.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["ModelFileError", "read_checked", "sha256_of"]


class ModelFileError(ValueError):
    """A model file that is missing, malformed, or not the one the task names."""


def sha256_of(data: bytes) -> str:
    """The hex SHA-256 of a model file's content."""
    return hashlib.sha256(data).hexdigest()


def read_checked(path: str | Path, sha256: str | None, what: str) -> tuple[bytes, str]:
    """The content of the model file ``path`` and its digest, checked against ``sha256``.

    Args:
        what: the kind of model, for messages (``"exploration model"``).

    Raises:
        ModelFileError: no such file, or another content than ``sha256`` names.
    """
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise ModelFileError(f"{what} {path}: {exc.strerror or exc}") from None
    digest = sha256_of(data)
    if sha256 is not None and digest != sha256:
        raise ModelFileError(
            f"{what} {path} has SHA-256 {digest[:12]}…, the task expects "
            f"{sha256[:12]}…: the file was replaced or changed since the task was learned"
        )
    return data, digest
