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
from collections.abc import Iterator
from typing import Any, ClassVar

from . import plugins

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


class PrimitiveRegistry(plugins.Registry[Primitive]):
    """Primitive classes by name, discovered like the skill library.

    Sources: the shipped ``primitives/``, ``$FOF_PRIMITIVE_PATH``, extra directories and
    the ``fof_framework.primitives`` entry points.
    """

    kind = "primitive"
    base = Primitive
    shipped = "primitives"
    path_env = PRIMITIVE_PATH_ENV
    entry_point_group = PRIMITIVE_ENTRY_POINTS

    def name_of(self, item: type[Primitive], origin: str) -> str:
        name = getattr(item, "name", None)
        if not isinstance(name, str) or not _NAME.match(name):
            raise plugins.PluginError(
                f"{origin}: primitive class {item.__name__} needs a snake_case 'name'"
            )
        return name

    def get(self, name: str) -> type[Primitive]:
        """Primitive class ``name``; :class:`KeyError` lists the known primitives."""
        return self.item(name)

    def __iter__(self) -> Iterator[type[Primitive]]:
        return (self.item(name) for name in self.names())
