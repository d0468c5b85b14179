"""Discovery of skill and primitive libraries.

A library is a directory of Python files (one skill or primitive per file). Three
sources are searched, in this order, and later definitions of the same name are an
error rather than a silent override:

1. the shipped library (``skills/`` or ``primitives/`` of the distribution);
2. directories listed in an environment variable (``FOF_SKILL_PATH`` /
   ``FOF_PRIMITIVE_PATH``, separated by ``os.pathsep``) or passed explicitly;
3. installed packages that declare an entry point in the group
   ``fof_framework.skills`` / ``fof_framework.primitives`` pointing at a module or
   package; every class of the right base type defined there is registered.
"""

from __future__ import annotations

import importlib.util
import inspect
import os
import re
import sys
from collections.abc import Iterable, Iterator
from importlib.metadata import entry_points
from pathlib import Path
from types import ModuleType
from typing import ClassVar, Generic, Self, TypeVar

T = TypeVar("T")

_SNAKE_CASE = re.compile(r"^[a-z][a-z0-9_]*$")


def is_snake_case(name: object) -> bool:
    """Whether ``name`` is a valid skill, primitive, parameter or output name."""
    return isinstance(name, str) and bool(_SNAKE_CASE.match(name))


class PluginError(Exception):
    """A library file could not be imported, or two definitions share a name."""


def _module_name(prefix: str, path: Path) -> str:
    digest = abs(hash(str(path.resolve()))) % 10**8
    return f"_fof_{prefix}_{path.stem}_{digest}"


def import_file(path: Path, prefix: str) -> ModuleType:
    """Import one Python file as a uniquely named module."""
    name = _module_name(prefix, path)
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise PluginError(f"{path}: cannot be imported as a Python module")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:
        del sys.modules[name]
        raise PluginError(f"{path}: import failed: {type(exc).__name__}: {exc}") from exc
    return module


def classes_in(module: ModuleType, base: type[T]) -> Iterator[type[T]]:
    """Public subclasses of ``base`` defined in ``module`` (not merely imported).

    Abstract classes are included: the registry tells a base class meant for others
    (skipped) from a library class that forgot to implement a method (an error).
    """
    for _, obj in inspect.getmembers(module, inspect.isclass):
        if (
            issubclass(obj, base)
            and obj is not base
            and obj.__module__ == module.__name__
            and not obj.__name__.startswith("_")
        ):
            yield obj


def missing_methods(cls: type) -> list[str]:
    """Names of the abstract methods ``cls`` leaves unimplemented (sorted)."""
    return sorted(getattr(cls, "__abstractmethods__", ()))


def library_files(directory: Path) -> list[Path]:
    """Python files of a library directory, excluding private ones (``_*.py``)."""
    if not directory.is_dir():
        raise PluginError(f"library directory {directory} does not exist")
    return sorted(p for p in directory.glob("*.py") if not p.name.startswith("_"))


def env_paths(variable: str) -> list[Path]:
    """Directories listed in environment variable ``variable``."""
    raw = os.environ.get(variable, "")
    return [Path(p).expanduser() for p in raw.split(os.pathsep) if p.strip()]


def discover(
    base: type[T],
    *,
    prefix: str,
    directories: Iterable[Path],
    entry_point_group: str | None,
) -> list[tuple[type[T], str]]:
    """Find every subclass of ``base`` in the directories and entry points.

    Returns:
        ``(class, origin)`` pairs, where origin names the file or entry point.
    """
    found: list[tuple[type[T], str]] = []
    for directory in directories:
        for path in library_files(Path(directory)):
            module = import_file(path, prefix)
            found.extend((cls, str(path)) for cls in classes_in(module, base))
    if entry_point_group:
        for ep in entry_points(group=entry_point_group):
            try:
                module = ep.load()
            except Exception as exc:
                raise PluginError(
                    f"entry point {ep.name!r} ({ep.value}) in group {entry_point_group}: "
                    f"{type(exc).__name__}: {exc}"
                ) from exc
            if not isinstance(module, ModuleType):
                raise PluginError(
                    f"entry point {ep.name!r} in group {entry_point_group} must name a module"
                )
            origin = f"entry point {ep.name} ({ep.value})"
            found.extend((cls, origin) for cls in classes_in(module, base))
            module_path = getattr(module, "__path__", None)
            if module_path:
                for directory in module_path:
                    for path in library_files(Path(directory)):
                        sub = import_file(path, prefix)
                        found.extend((cls, str(path)) for cls in classes_in(sub, base))
    return found


class Registry(Generic[T]):
    """Library classes by name, discovered from directories and entry points.

    Subclasses say what they hold (``base``), where to look (``shipped``, ``path_env``,
    ``entry_point_group``) and how a class is named (:meth:`name_of`).
    """

    kind: ClassVar[str] = "item"
    base: ClassVar[type]
    shipped: ClassVar[str]
    path_env: ClassVar[str]
    entry_point_group: ClassVar[str]

    def __init__(self, items: Iterable[type[T]] = ()) -> None:
        self._items: dict[str, type[T]] = {}
        self._origins: dict[str, str] = {}
        for item in items:
            self.register(item)

    def name_of(self, item: type[T], origin: str) -> str:
        """The name a class registers under; raise :class:`PluginError` when it has none."""
        raise PluginError(f"{origin}: {type(self).__name__} cannot name {item.__name__}")

    def declares(self, item: type[T]) -> bool:
        """Whether a class carries what registration needs (its name or declaration).

        An abstract class that does is a library class with a method missing (an error);
        one that does not is a base class for others (skipped during discovery).
        """
        return False

    def register(self, item: type[T], origin: str = "<code>") -> None:
        """Add a class; a second one with the same name is an error naming both origins.

        Raises:
            PluginError: no name, an abstract method left unimplemented, or a name
                already taken.
        """
        missing = missing_methods(item)
        if missing:
            raise PluginError(
                f"{origin}: {self.kind} class {item.__name__} is abstract: it does not "
                f"implement {', '.join(f'{m}()' for m in missing)}"
            )
        name = self.name_of(item, origin)
        if name in self._items:
            raise PluginError(
                f"{self.kind} {name!r} defined twice: in {self._origins[name]} and in {origin}"
            )
        self._items[name] = item
        self._origins[name] = origin

    @classmethod
    def discover(cls, extra_dirs: Iterable[Path] = (), *, include_shipped: bool = True) -> Self:
        """The shipped library, ``$<path_env>``, ``extra_dirs`` and the entry points."""
        from .resources import shipped_dir

        directories = [shipped_dir(cls.shipped)] if include_shipped else []
        directories += env_paths(cls.path_env) + [Path(d) for d in extra_dirs]
        registry = cls()
        found: list[tuple[type[T], str]] = discover(
            cls.base,
            prefix=cls.kind,
            directories=directories,
            entry_point_group=cls.entry_point_group,
        )
        for item, origin in found:
            if missing_methods(item) and not registry.declares(item):
                continue  # an abstract base class for other library classes
            registry.register(item, origin)
        return registry

    def item(self, name: str) -> type[T]:
        """The class called ``name``; :class:`KeyError` lists the known names."""
        try:
            return self._items[name]
        except KeyError:
            known = ", ".join(sorted(self._items)) or "none"
            raise KeyError(f"unknown {self.kind} {name!r}; known {self.kind}s: {known}") from None

    def origin(self, name: str) -> str:
        """File or entry point the class came from."""
        self.item(name)
        return self._origins[name]

    def names(self) -> list[str]:
        """Registered names, sorted."""
        return sorted(self._items)

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def __len__(self) -> int:
        return len(self._items)
