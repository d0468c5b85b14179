"""Model files named by their SHA-256 (decision 0010): one reader for every learned model.

A task step names its model file and the file's SHA-256; a skill refuses a file whose
content changed since the task was learned. The parsed model is cached by content.
"""

from __future__ import annotations

import hashlib
import io
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["ModelFileError", "npz_bytes", "read_checked", "read_npz", "sha256_of", "write_model"]


class ModelFileError(ValueError):
    """A model file that is missing, malformed, or not the one the task names."""


def sha256_of(data: bytes) -> str:
    """The hex SHA-256 of a model file's content."""
    return hashlib.sha256(data).hexdigest()


def write_model(path: str | Path, data: bytes) -> str:
    """Write a model file atomically; return the SHA-256 the task names it by."""
    from ..files import atomic_write_bytes

    atomic_write_bytes(Path(path), data)
    return sha256_of(data)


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


def npz_bytes(meta: Mapping[str, Any], arrays: Mapping[str, Any]) -> bytes:
    """An ``.npz`` (no pickles) of ``arrays`` plus ``meta`` as sorted JSON (deterministic
    for the same content, so the SHA-256 names the model)."""
    content = {k: np.asarray(v) for k, v in arrays.items()}
    content["meta"] = np.array(json.dumps(meta, sort_keys=True))
    buffer = io.BytesIO()
    np.savez(buffer, **content)  # type: ignore[arg-type]
    return buffer.getvalue()


def read_npz(data: bytes, name: str, what: str, fmt: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(meta, arrays)`` of an ``.npz`` written by :func:`npz_bytes` whose
    ``meta["format"]`` is ``fmt``.

    Raises:
        ModelFileError: not such a file (the message names ``name`` and ``what``).
    """
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            meta = json.loads(str(npz["meta"]))
            arrays = {k: npz[k] for k in npz.files if k != "meta"}
    except (OSError, ValueError, KeyError) as exc:
        raise ModelFileError(f"{name}: not {what} ({exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != fmt:
        found = meta.get("format") if isinstance(meta, dict) else None
        raise ModelFileError(f"{name}: format {found!r}, expected {fmt!r}")
    return meta, arrays
