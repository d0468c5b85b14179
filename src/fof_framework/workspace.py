"""What fof_framework may reach besides the files it is given: the workspace policy.

Files name other files (a task its workcell, a workcell its meshes, a JSON-LD document its
``@context``, an HDF5 file its external links) and queries and ontologies name remote
resources (SPARQL ``SERVICE`` and ``FROM``, ``owl:imports``). Followed blindly, a task
file from elsewhere could make ``fof`` read ``/etc/shadow`` and quote it in an error, or
make a request to any server. So, by default:

* a reference made *inside* a file may only reach the **workspace**: the folder of the
  file that makes it (and its subfolders), the current working directory, and the
  installed resources (``ontology/``, ``tasks/``, … of the package);
* nothing goes to the **network**.

Paths given on the command line or to the Python API are the user's own choice and are
not restricted. ``fof --allow-path DIR`` (repeatable; or ``FOF_ALLOW_PATHS``, separated
by ``os.pathsep``) adds folders to the workspace; ``fof --allow-network`` (or
``FOF_ALLOW_NETWORK=1``) allows network access. The policy is process-wide:
:func:`current_policy` / :func:`set_policy`.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path


class WorkspaceError(ValueError):
    """A reference that would leave the workspace or reach the network."""


@dataclass(frozen=True)
class AccessPolicy:
    """What references inside files may reach (see the module docstring).

    Attributes:
        allow_network: let SPARQL ``SERVICE``/``FROM``, remote JSON-LD contexts and
            ``owl:imports`` go to the network.
        allowed_roots: folders added to the workspace.
    """

    allow_network: bool = False
    allowed_roots: tuple[Path, ...] = field(default_factory=tuple)


_policy: AccessPolicy | None = None


def _from_environment() -> AccessPolicy:
    roots = tuple(
        Path(p).expanduser().resolve()
        for p in os.environ.get("FOF_ALLOW_PATHS", "").split(os.pathsep)
        if p
    )
    network = os.environ.get("FOF_ALLOW_NETWORK", "").strip().lower() in ("1", "true", "yes")
    return AccessPolicy(allow_network=network, allowed_roots=roots)


def current_policy() -> AccessPolicy:
    """The policy in force: the one set by :func:`set_policy`, else from the environment."""
    return _policy if _policy is not None else _from_environment()


def set_policy(policy: AccessPolicy | None) -> None:
    """Set the process-wide policy (``None``: back to the environment's)."""
    global _policy
    _policy = policy


@contextmanager
def policy(policy: AccessPolicy) -> Iterator[AccessPolicy]:
    """Use ``policy`` inside a ``with`` block (tests, embedding applications)."""
    global _policy
    before = _policy
    _policy = policy
    try:
        yield policy
    finally:
        _policy = before


def _resource_roots() -> list[Path]:
    from .resources import shipped_dir

    roots = []
    for name in ("ontology", "skills", "primitives", "tasks"):
        try:
            roots.append(shipped_dir(name).resolve())
        except FileNotFoundError:
            continue
    return roots


def workspace_roots(base: str | os.PathLike[str] | None) -> list[Path]:
    """The folders a reference made by a file in folder ``base`` may reach."""
    roots = [] if base is None else [Path(base).resolve()]
    roots += [Path.cwd().resolve(), *_resource_roots(), *current_policy().allowed_roots]
    return roots


def check_reference(
    target: str | os.PathLike[str], *, base: str | os.PathLike[str] | None, what: str
) -> Path:
    """Resolve a path written inside a file and check that it stays in the workspace.

    Args:
        target: the path as written (relative paths are relative to ``base``).
        base: the folder of the file that makes the reference (``None``: none; relative
            paths are then relative to the working directory).
        what: what the reference is, for the message (``"workcell"``, ``"mesh file"``).

    Returns:
        The resolved absolute path (symbolic links followed, so a link cannot smuggle a
        path out).

    Raises:
        WorkspaceError: naming the reference, where it leads and how to allow it. The
            target is not opened, so nothing of its content can leak into a message.
    """
    written = Path(target)
    folder = Path(base) if base is not None else Path.cwd()
    resolved = (written if written.is_absolute() else folder / written).resolve()
    roots = workspace_roots(base)
    if any(resolved.is_relative_to(root) for root in roots):
        return resolved
    raise WorkspaceError(
        f"{what} {str(target)!r} leads to {resolved}, outside the workspace (the folder "
        f"{folder.resolve()}, the working directory and the installed resources); not "
        f"read. Allow it with: fof --allow-path {resolved.parent} … (or FOF_ALLOW_PATHS)"
    )


def check_network(what: str) -> None:
    """Refuse network access for ``what`` unless the policy allows it.

    Raises:
        WorkspaceError: ``what`` and how to allow it.
    """
    if not current_policy().allow_network:
        raise WorkspaceError(
            f"{what} would reach the network; refused (fof works offline by default). "
            "Allow it with: fof --allow-network … (or FOF_ALLOW_NETWORK=1)"
        )


__all__ = [
    "AccessPolicy",
    "WorkspaceError",
    "check_network",
    "check_reference",
    "current_policy",
    "policy",
    "set_policy",
    "workspace_roots",
]
