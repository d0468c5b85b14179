"""The primitive abstraction and its registry (thesis 8.1.3).

A primitive is an atomic robot function a skill expands into. Its lifecycle follows
py_trees' behaviours:

``__init__(**params)``
    Cheap: store the primitive parameters θ_p. Touches no robot, planner or KB, so a
    skill can be expanded and inspected offline.
``setup(robot, kb, planner)``
    Receive the resources. Runs once before the first tick.
``initialise()``
    Runs on the first tick: query frames from the KB, plan.
``update() -> Status``
    One control tick; returns RUNNING until it succeeds or fails.
``terminate(status)``
    Runs once when the primitive stops (success, failure, or pre-emption): write
    effects (artifact poses, occupations) back to the KB.

Each primitive says which world state it ``reads`` and ``writes``.
"""

from __future__ import annotations

import enum
import re
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, ClassVar

from . import plugins
from .resources import shipped_dir

PRIMITIVE_PATH_ENV = "FOF_PRIMITIVE_PATH"
PRIMITIVE_ENTRY_POINTS = "fof_framework.primitives"
_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


class Status(enum.Enum):
    """Result of one tick."""

    RUNNING = "running"
    SUCCESS = "success"
    FAILURE = "failure"


class Primitive:
    """Base class of every primitive. Subclasses set :attr:`name` and override the hooks."""

    name: ClassVar[str]
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()

    def __init__(self, **params: Any) -> None:
        self.params = params
        self.failure_reason: str | None = None
        self.robot: Any = None
        self.kb: Any = None
        self.planner: Any = None

    def setup(self, robot: Any, kb: Any, planner: Any = None) -> None:
        """Receive the robot backend, the knowledge base and the motion planner."""
        self.robot, self.kb, self.planner = robot, kb, planner

    def initialise(self) -> None:
        """First-tick work (queries, planning). Default: nothing."""

    def update(self) -> Status:
        """One tick. Subclasses must override; the base primitive succeeds immediately."""
        return Status.SUCCESS

    def terminate(self, status: Status) -> None:
        """Clean-up and world-state effects. Default: nothing."""

    def fail(self, reason: str) -> Status:
        """Record why the primitive failed and return :attr:`Status.FAILURE`."""
        self.failure_reason = reason
        return Status.FAILURE


class PrimitiveRegistry:
    """Primitive classes by name, discovered like the skill library."""

    def __init__(self, primitives: Iterable[type[Primitive]] = ()) -> None:
        self._primitives: dict[str, type[Primitive]] = {}
        self._origins: dict[str, str] = {}
        for primitive in primitives:
            self.register(primitive)

    def register(self, primitive: type[Primitive], origin: str = "<code>") -> None:
        """Add a primitive class; a second one with the same name is an error."""
        name = getattr(primitive, "name", None)
        if not isinstance(name, str) or not _NAME.match(name):
            raise plugins.PluginError(
                f"{origin}: primitive class {primitive.__name__} needs a snake_case 'name'"
            )
        if name in self._primitives:
            raise plugins.PluginError(
                f"primitive {name!r} defined twice: in {self._origins[name]} and in {origin}"
            )
        self._primitives[name] = primitive
        self._origins[name] = origin

    @classmethod
    def discover(
        cls, extra_dirs: Iterable[Path] = (), *, include_shipped: bool = True
    ) -> PrimitiveRegistry:
        """Shipped ``primitives/``, ``$FOF_PRIMITIVE_PATH``, ``extra_dirs``, entry points."""
        directories = [shipped_dir("primitives")] if include_shipped else []
        directories += plugins.env_paths(PRIMITIVE_PATH_ENV) + [Path(d) for d in extra_dirs]
        registry = cls()
        for primitive, origin in plugins.discover(
            Primitive,
            prefix="primitive",
            directories=directories,
            entry_point_group=PRIMITIVE_ENTRY_POINTS,
        ):
            registry.register(primitive, origin)
        return registry

    def get(self, name: str) -> type[Primitive]:
        """Primitive class ``name``; :class:`KeyError` lists the known primitives."""
        try:
            return self._primitives[name]
        except KeyError:
            known = ", ".join(sorted(self._primitives)) or "none"
            raise KeyError(f"unknown primitive {name!r}; known primitives: {known}") from None

    def __contains__(self, name: object) -> bool:
        return name in self._primitives

    def __iter__(self) -> Iterator[type[Primitive]]:
        return (self._primitives[n] for n in sorted(self._primitives))

    def __len__(self) -> int:
        return len(self._primitives)
