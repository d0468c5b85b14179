"""Reading input files with clear errors, and writing files atomically.

Inputs: :func:`input_problem` says why a path cannot be read as an input file (missing,
a folder, a device such as ``/dev/null``, empty, too large) and :func:`read_text` reads a
UTF-8 text input with those checks, so that every reader names the same problems the
same way.

Outputs, with the permissions a Unix tool gives them.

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
from typing import Any, Final, Literal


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


class InputFileError(ValueError):
    """An input path that cannot be read; the message names the path and the problem."""


def max_text_input_bytes() -> int:
    """The bound on text inputs: ``FOF_MAX_INPUT_MB``, else ``MAX_TEXT_INPUT_BYTES``."""
    from .constants import MAX_TEXT_INPUT_BYTES

    value = os.environ.get("FOF_MAX_INPUT_MB")
    if not value:
        return MAX_TEXT_INPUT_BYTES
    try:
        return int(float(value) * 1024 * 1024)
    except ValueError:
        raise InputFileError(f"FOF_MAX_INPUT_MB={value!r}: expected a number of MB") from None


def input_problem(
    path: str | os.PathLike[str],
    *,
    max_bytes: int | None = None,
    allow_pipe: bool = False,
    allow_empty: bool = False,
) -> str | None:
    """Why ``path`` cannot be read as an input file, or ``None`` when it can.

    Args:
        max_bytes: refuse regular files larger than this.
        allow_pipe: accept a FIFO (e.g. ``<(command)`` in a shell) for streamed text.
        allow_empty: accept an empty file (an empty Turtle file is a valid, empty graph;
            an empty HDF5 or model file is not a file of that kind).
    """
    try:
        info = os.stat(path)
    except FileNotFoundError:
        return "no such file"
    except NotADirectoryError:
        return "no such file (a folder on the path is a file)"
    except PermissionError:
        return "permission denied"
    except OSError as exc:
        return f"cannot be read ({exc.strerror or exc})"
    if stat.S_ISDIR(info.st_mode):
        return "is a folder; expected a file"
    if stat.S_ISFIFO(info.st_mode) and allow_pipe:
        return None
    if not stat.S_ISREG(info.st_mode):
        kind = "a character device" if stat.S_ISCHR(info.st_mode) else "not a regular file"
        return f"is {kind}; expected a file"
    if info.st_size == 0 and not allow_empty:
        return "is empty"
    if max_bytes is not None and info.st_size > max_bytes:
        return (
            f"is {info.st_size / 2**20:.1f} MB, more than the {max_bytes / 2**20:.0f} MB "
            "read by default (set FOF_MAX_INPUT_MB to read it)"
        )
    return None


def check_input(path: str | os.PathLike[str], **checks: Any) -> Path:
    """``path`` as a :class:`Path` if it can be read (see :func:`input_problem`).

    Raises:
        InputFileError: ``"<path>: <problem>"``.
    """
    problem = input_problem(path, **checks)
    if problem is not None:
        raise InputFileError(f"{path}: {problem}")
    return Path(path)


def read_text(path: str | os.PathLike[str], *, what: str = "file") -> str:
    """A UTF-8 text input (at most :func:`max_text_input_bytes`), checked as :func:`check_input`.

    Args:
        what: what the file is, for the message (``"SPARQL file"``).

    Raises:
        InputFileError: naming the path and the problem (not UTF-8: the byte offset).
    """
    limit = max_text_input_bytes()
    problem = input_problem(path, max_bytes=limit, allow_pipe=True, allow_empty=True)
    if problem is not None:
        raise InputFileError(f"{path}: {problem}")
    try:
        with open(path, "rb") as handle:
            data = handle.read(limit + 1)
    except OSError as exc:
        raise InputFileError(f"{path}: cannot read {what} ({exc.strerror or exc})") from None
    if len(data) > limit:
        raise InputFileError(f"{path}: more than the {limit / 2**20:.0f} MB read by default")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{path}: {not_utf8(data, exc, what)}") from None


def not_utf8(data: bytes, error: UnicodeDecodeError, what: str = "file") -> str:
    """The message for text that is not UTF-8: where the first bad byte is."""
    line = data[: error.start].count(b"\n") + 1
    return (
        f"{what} is not UTF-8 text (byte 0x{data[error.start]:02x} at line {line}, offset "
        f"{error.start}); save it as UTF-8"
    )
