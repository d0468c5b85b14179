"""Writing files atomically, with the permissions a Unix tool gives them.

Every file fof_framework writes (KBs, task files, reports, demonstrations, models, feature
sets, the long-term memory) goes through :func:`atomic_write`: the content is written to a
temporary file in the target's directory, flushed to disk, and renamed over the target,
so a crash or a full disk leaves either the old file or the new one, never a truncated
one. The new file gets the mode ``open()`` would give it (``0o666`` less the umask), or
the mode of the file it replaces; ``mkstemp`` alone would make every output private.
"""

from __future__ import annotations

import contextlib
import enum
import errno
import os
import stat
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Final, Literal


def _umask() -> int:
    # The umask can only be read by setting it; set it straight back.
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@dataclass(frozen=True)
class FileState:
    """What identifies one version of a file: inode, size and modification time."""

    inode: int
    size: int
    mtime_ns: int


def file_state(path: str | os.PathLike[str]) -> FileState | None:
    """The current :class:`FileState` of ``path`` (``None`` when there is no such file)."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        return None
    return FileState(info.st_ino, info.st_size, info.st_mtime_ns)


class OutputChangedError(OSError):
    """The target was created or changed by someone else while the command worked."""


class Unchecked(enum.Enum):
    """Type of :data:`UNCHECKED`, the default of ``unchanged_since``."""

    UNCHECKED = "unchecked"


UNCHECKED: Final = Unchecked.UNCHECKED
"""Default of ``unchanged_since``: replace the target whatever happened to it."""

#: What ``unchanged_since`` accepts.
ExpectedState = FileState | None | Literal[Unchecked.UNCHECKED]


def atomic_write(
    path: str | os.PathLike[str],
    write: Callable[[str], object],
    *,
    unchanged_since: ExpectedState = UNCHECKED,
) -> Path:
    """Write a file through ``write(temporary path)``, then rename it over ``path``.

    Args:
        path: the target; its directory must exist (a missing one is an error, not
            created silently in a place the user did not mean).
        write: writes the whole content to the path it is given (it may open it by name,
            as h5py and numpy do).
        unchanged_since: the :func:`file_state` of the target when the command started
            (``None``: it did not exist). If the target is different now, another process
            wrote it in the meantime and nothing is replaced, instead of the last writer
            silently winning.

    Returns:
        The target path.

    Raises:
        OutputChangedError: the target changed since ``unchanged_since``.
        OSError: the directory is missing or not writable, or the write failed; the
            target is then untouched.
    """
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    mode = stat.S_IMODE(target.stat().st_mode) if target.exists() else 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=directory)
    os.close(fd)
    try:
        write(tmp)
        with open(tmp, "rb+") as handle:  # the writer may have closed it without a sync
            os.fsync(handle.fileno())
        os.chmod(tmp, mode)
        if unchanged_since is not UNCHECKED and file_state(target) != unchanged_since:
            what = "was created" if unchanged_since is None else "changed"
            raise OutputChangedError(
                errno.EEXIST,
                f"{target} {what} while this command ran (another process wrote it?); "
                "not overwritten",
            )
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return target


def atomic_write_bytes(
    path: str | os.PathLike[str], data: bytes, *, unchanged_since: ExpectedState = UNCHECKED
) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_write`)."""
    return atomic_write(
        path, lambda tmp: Path(tmp).write_bytes(data), unchanged_since=unchanged_since
    )


def atomic_write_text(
    path: str | os.PathLike[str], text: str, *, unchanged_since: ExpectedState = UNCHECKED
) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (see :func:`atomic_write`)."""
    return atomic_write(
        path,
        lambda tmp: Path(tmp).write_text(text, encoding="utf-8"),
        unchanged_since=unchanged_since,
    )


class OutputPathError(ValueError):
    """An output path that cannot be written (checked before the work that fills it)."""


def check_output(
    path: str | os.PathLike[str], *, suffixes: tuple[str, ...] = (), option: str = "output"
) -> Path:
    """Check that ``path`` can be written, before a command spends time producing it.

    The folder must exist and accept a new file (probed by creating and removing a
    temporary one, which also catches read-only and virtual file systems such as
    ``/proc``), the path must not be a folder, and its suffix must be one of
    ``suffixes`` (when given).

    Args:
        option: how the command names the path (``"--out"``), for the message.

    Raises:
        OutputPathError: naming the option, the path and what is wrong.
    """
    target = Path(path)
    where = f"{option} {target}"
    if target.is_dir():
        raise OutputPathError(f"{where} is a folder; give a file name")
    if suffixes and target.suffix.lower() not in suffixes:
        raise OutputPathError(f"{where}: expected a {' or '.join(suffixes)} file")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise OutputPathError(f"{where}: folder {folder} does not exist")
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".probe", dir=folder)
    except OSError as exc:
        raise OutputPathError(f"{where}: cannot write in {folder} ({exc.strerror})") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe)
    return target
