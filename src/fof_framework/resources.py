"""Locate the shipped data directories (ontology, skills, primitives, tasks).

In a wheel install these directories are packaged under ``fof_framework/_shipped/``
(see ``[tool.hatch.build.targets.wheel.force-include]`` in ``pyproject.toml``); in a
source checkout or an editable install they are the top-level directories of the
repository. Callers never need to know which.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent
_SHIPPED_NAMES = ("ontology", "skills", "primitives", "tasks")


@cache
def shipped_dir(name: str) -> Path:
    """Return the directory of the shipped resource ``name``.

    Raises:
        ValueError: ``name`` is not one of the shipped resources.
        FileNotFoundError: neither the packaged nor the source-tree copy exists.
    """
    if name not in _SHIPPED_NAMES:
        raise ValueError(f"unknown shipped resource {name!r}; expected one of {_SHIPPED_NAMES}")
    for candidate in (_PACKAGE_DIR / "_shipped" / name, _PACKAGE_DIR.parents[1] / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(
        f"shipped resource directory {name!r} not found under {_PACKAGE_DIR / '_shipped'} "
        f"or {_PACKAGE_DIR.parents[1]}; is fof_framework installed correctly?"
    )


def ontology_dir() -> Path:
    """Directory holding ``fof.ttl``, ``alignment/``, ``shapes/`` and ``workcells/``."""
    return shipped_dir("ontology")


def ontology_file() -> Path:
    """The TBox ``fof.ttl``."""
    return ontology_dir() / "fof.ttl"


def shapes_files() -> list[Path]:
    """All SHACL shape files, sorted by name."""
    return sorted((ontology_dir() / "shapes").glob("*.ttl"))


def example_workcell() -> Path:
    """The shipped example workcell (thesis Fig. 8.2b, variable workstation)."""
    return ontology_dir() / "workcells" / "variable_workstation.ttl"
