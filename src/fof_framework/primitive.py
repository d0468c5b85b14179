"""The primitive abstraction and its registry (thesis 8.1.3).

A primitive is an atomic robot function a skill expands into. Its lifecycle follows
py_trees' behaviours:

``__init__(**params)``
    Cheap: store the primitive parameters θ_p. Touches no robot, motion service or KB,
    so a skill can be expanded and inspected offline.
``setup(robot, kb, motion)``
    Receive the resources: the robot backend (:class:`~fof_framework.robot.RobotInterface`),
    the knowledge base and the motion services (robot model, collision scene, planner:
    :class:`~fof_framework.planning.MotionServices`). Runs once before the first tick.
``initialise()``
    Runs on the first tick: resolve targets given relative to KB frames
    (:class:`FramePose`, :meth:`Primitive.resolve`) in the world as the KB holds it now,
    plan.
``update() -> Status``
    One control tick; returns RUNNING until it succeeds or fails.
``terminate(status)``
    Runs once when the primitive stops (success, failure, or pre-emption): leave the
    robot in a safe mode.

Each primitive says which world state it ``reads`` and ``writes``. World-state changes in
the KB belong to the skill's effects, which run only when all primitives succeeded.
"""

from __future__ import annotations

import enum
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

from . import plugins
from .geometry import Pose

if TYPE_CHECKING:
    from .kb import KnowledgeBase
    from .planning import MotionServices
    from .robot import RobotInterface

PRIMITIVE_PATH_ENV = "FOF_PRIMITIVE_PATH"
PRIMITIVE_ENTRY_POINTS = "fof_framework.primitives"


class Status(enum.Enum):
    """Result of one tick."""

    RUNNING = "running"
    SUCCESS = "success"
    FAILURE = "failure"


@dataclass(frozen=True)
class FramePose:
    """A pose given relative to a frame of the KB: world pose = frame's world pose ∘ ``pose``.

    Primitives resolve it when they start (:meth:`Primitive.resolve`), through the frame's
    ``fof:spatialParent`` chain as the KB holds it then, so an expansion names the KB
    frames it depends on (``vw:housing_1 ∘ grasp``) instead of bare world coordinates.

    Attributes:
        frame: the KB entity (an IRI, or a prefixed name the KB resolves).
        pose: the pose in that frame (identity: the frame itself).
        name: what the pose is, for messages (``"grasp"``, ``"approach 1"``).
    """

    frame: str
    pose: Pose = field(default_factory=Pose.identity)
    name: str = ""

    def __str__(self) -> str:
        return f"{self.frame} ∘ {self.name or 'pose'}"


Target = Pose | FramePose
"""A target pose of a primitive: in the world, or relative to a KB frame."""


def resolve_target(kb: KnowledgeBase, target: Target) -> Pose:
    """World pose of a target: a :class:`FramePose` through the KB's frames as they are now."""
    if isinstance(target, FramePose):
        return kb.world_pose(target.frame) @ target.pose
    return target


@dataclass(frozen=True)
class PrimitiveCall:
    """A configured primitive as data: its name and θ_p (thesis 8.1.3, θ_p = f_p(θ)).

    Skills expand into calls, so an expansion can be inspected, printed and tested
    without a robot; the executor instantiates them from the primitive registry.
    """

    name: str
    params: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""


class Primitive:
    """Base class of every primitive. Subclasses set :attr:`name` and override the hooks.

    Attributes:
        params: θ_p as given to the constructor.
        outputs: values the primitive produced (e.g. a contact point), read by the skill.
        failure_reason: why :meth:`update` returned FAILURE.
        timeout: seconds of robot time after which the executor fails the primitive.
        robot, kb, motion: the resources, set by :meth:`setup`.
    """

    name: ClassVar[str]
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()
    timeout: float = 60.0

    robot: RobotInterface
    kb: KnowledgeBase
    motion: MotionServices

    def __init__(self, **params: Any) -> None:
        self.params = params
        self.outputs: dict[str, Any] = {}
        self.failure_reason: str | None = None

    def setup(self, robot: RobotInterface, kb: KnowledgeBase, motion: MotionServices) -> None:
        """Receive the robot backend, the knowledge base and the motion services."""
        self.robot, self.kb, self.motion = robot, kb, motion

    def initialise(self) -> None:
        """First-tick work (resolve KB frames, plan). Default: nothing."""

    def update(self) -> Status:
        """One tick. Subclasses must override; the base primitive succeeds immediately."""
        return Status.SUCCESS

    def terminate(self, status: Status) -> None:
        """Leave the robot in a safe mode. Default: nothing."""

    def fail(self, reason: str) -> Status:
        """Record why the primitive failed and return :attr:`Status.FAILURE`."""
        self.failure_reason = reason
        return Status.FAILURE

    def resolve(self, target: Target) -> Pose:
        """World pose of a target (:func:`resolve_target` in the primitive's KB)."""
        return resolve_target(self.kb, target)

    def resolve_all(self, targets: Sequence[Target]) -> list[Pose]:
        """:meth:`resolve` of every target, in order."""
        return [self.resolve(t) for t in targets]

    @staticmethod
    def describe(target: Target, default: str = "target") -> str:
        """A target for messages: the frame and pose name of a :class:`FramePose`."""
        return str(target) if isinstance(target, FramePose) else default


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
        if not isinstance(name, str) or not plugins.is_snake_case(name):
            raise plugins.PluginError(
                f"{origin}: primitive class {item.__name__} needs a snake_case 'name'"
            )
        return name

    def get(self, name: str) -> type[Primitive]:
        """Primitive class ``name``; :class:`KeyError` lists the known primitives."""
        return self.item(name)

    def __iter__(self) -> Iterator[type[Primitive]]:
        return (self.item(name) for name in self.names())
