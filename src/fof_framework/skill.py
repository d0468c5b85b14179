"""The skill contract and the skill registry (thesis 8.1.1–8.1.3).

A skill is written once, in one file under ``skills/``, and that file holds all of it:

``declaration``
    A :class:`SkillDeclaration`: name, label, comment, the KB class, typed parameters
    with defaults and units, and outputs. It is plain data and the single source of the
    skill library: :mod:`fof_framework.kb` generates the skill classes of the KB from it
    (SPARQL and the editor read them there) and validates skill instances against it.
``expand(params, kb) -> plan``
    θ_p = f_p(θ) (8.1.3): the primitive calls the skill runs in the current world, plus
    whatever its effects will need, returned as a :class:`SkillPlan` value. A skill keeps
    no state between calls: one instance may expand any number of skill instances.
``effects(plan, kb, outputs) -> outputs``
    After every primitive of the plan succeeded: the world-state changes in the KB and
    the skill's declared outputs, from the plan and the primitives' outputs.
``parameterize(segment, kb) -> params``
    θ = f(X) (8.1.1): the skill's parameters from a demonstration segment and the KB.
    Skills that cannot be learnt from a demonstration keep the base method, which raises
    :class:`NotParameterizableError`; :meth:`Skill.parameterizable` tells which.
``anticipate(params, kb) -> outputs``
    For offline programming (8.1.2): the world change a skill instance is expected to
    make, applied to a KB that stands for the world before the step, without a robot.
    The editor (:mod:`fof_framework.editor`) chains it over the earlier steps of a task
    to offer only parameter values valid at a step. :meth:`Skill.anticipates` tells
    which skills declare one.

Parameter types are either a literal type (``"float"``, ``"int"``, ``"str"``, ``"bool"``)
or a knowledge-base class given as a prefixed name (``"fof:Design"``); a value of a
class-typed parameter must be an individual of that class in the current world. Skill
code sees such values as IRIs (:data:`fof_framework.kb.IRI`) and asks the KB about them.
"""

from __future__ import annotations

import math
import reprlib
from abc import ABC, abstractmethod
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, Generic, TypeVar

from . import plugins
from .primitive import PrimitiveCall

if TYPE_CHECKING:
    from .demo.model import Demonstration
    from .kb import KnowledgeBase

LITERAL_TYPES: dict[str, type] = {"float": float, "int": int, "str": str, "bool": bool}
"""Literal parameter types and the Python type of their values."""

SKILL_PATH_ENV = "FOF_SKILL_PATH"
SKILL_ENTRY_POINTS = "fof_framework.skills"


@dataclass(frozen=True)
class ParameterSpec:
    """One typed parameter of a skill.

    Attributes:
        name: short name used in task files (``snake_case``).
        type: ``"float" | "int" | "str" | "bool"`` or a KB class as a prefixed name.
        label: human label shown by the editor.
        comment: what the parameter means (the unit goes into ``unit``).
        unit: unit of a numeric value (``"N"``, ``"m/s"``, ``"rad"``…); empty when none.
        required: whether every skill instance must give a value.
        default: value used when an optional parameter is omitted (literal types only).
    """

    name: str
    type: str
    label: str
    comment: str = ""
    unit: str = ""
    required: bool = True
    default: Any = None

    def __post_init__(self) -> None:
        if not plugins.is_snake_case(self.name):
            raise ValueError(f"parameter name {self.name!r} must be snake_case")
        if self.type not in LITERAL_TYPES and ":" not in self.type:
            raise ValueError(
                f"parameter {self.name!r}: type {self.type!r} must be one of "
                f"{sorted(LITERAL_TYPES)} or a KB class as a prefixed name like 'fof:Design'"
            )
        if self.required and self.default is not None:
            raise ValueError(f"parameter {self.name!r}: a required parameter takes no default")
        if self.unit and self.type not in ("float", "int"):
            raise ValueError(f"parameter {self.name!r}: only numeric parameters have a unit")
        if self.default is not None:
            if not self.is_literal:
                raise ValueError(f"parameter {self.name!r}: only literal parameters take defaults")
            check_literal(self, self.default)

    @property
    def is_literal(self) -> bool:
        """True for literal-valued parameters, False for KB-individual-valued ones."""
        return self.type in LITERAL_TYPES


@dataclass(frozen=True)
class OutputSpec:
    """A value a skill produces for later skills (e.g. the picked artifact)."""

    name: str
    type: str
    label: str
    comment: str = ""
    unit: str = ""

    def __post_init__(self) -> None:
        if not plugins.is_snake_case(self.name):
            raise ValueError(f"output name {self.name!r} must be snake_case")
        if self.type not in LITERAL_TYPES and ":" not in self.type:
            raise ValueError(
                f"output {self.name!r}: type {self.type!r} must be one of "
                f"{sorted(LITERAL_TYPES)} or a KB class as a prefixed name"
            )


@dataclass(frozen=True)
class SkillDeclaration:
    """Name, label, parameters and outputs of a skill type.

    Attributes:
        name: short name (``pick``), used in task files and on the CLI.
        label: human label.
        comment: one-paragraph description.
        kb_class: the skill class in the KB as a prefixed name (``fof:PickSkill``).
        kind: parent class in the KB (``fof:ContactSkill`` or ``fof:ManipulationSkill``).
    """

    name: str
    label: str
    comment: str
    kb_class: str
    kind: str = "fof:ManipulationSkill"
    parameters: tuple[ParameterSpec, ...] = ()
    outputs: tuple[OutputSpec, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        if not plugins.is_snake_case(self.name):
            raise ValueError(f"skill name {self.name!r} must be snake_case")
        for what, names in (
            ("parameters", [p.name for p in self.parameters]),
            ("outputs", [o.name for o in self.outputs]),
        ):
            duplicates = sorted({n for n in names if names.count(n) > 1})
            if duplicates:
                raise ValueError(f"skill {self.name!r} declares {what} twice: {duplicates}")

    def parameter(self, name: str) -> ParameterSpec:
        """The parameter called ``name``; ``KeyError`` lists the declared ones."""
        for spec in self.parameters:
            if spec.name == name:
                return spec
        raise KeyError(
            f"skill {self.name!r} has no parameter {name!r}; "
            f"declared: {', '.join(p.name for p in self.parameters) or 'none'}"
        )


def short_repr(value: Any, limit: int = 80) -> str:
    """``repr(value)`` cut to ``limit`` characters, computed in bounded time.

    Error messages quote values from files; a value built from YAML aliases can be
    billions of elements long, and a plain ``repr`` of it would fill the memory.
    """
    shortener = reprlib.Repr()
    shortener.maxlevel = 3
    shortener.maxlist = shortener.maxtuple = shortener.maxdict = shortener.maxset = 6
    shortener.maxstring = shortener.maxother = shortener.maxlong = limit
    try:
        text = shortener.repr(value)
    except ValueError:  # an int beyond Python's digit limit for str()
        text = f"<{type(value).__name__} too large to show>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_literal(spec: ParameterSpec, value: Any) -> Any:
    """Return ``value`` converted to the parameter's literal type, or raise ``TypeError``.

    ints are accepted for floats; bools are not accepted as numbers; NaN and ±infinity are
    not numbers a skill can use (a force of NaN would crash the controller mid-task).
    """
    expected = LITERAL_TYPES[spec.type]
    if expected is float and isinstance(value, int) and not isinstance(value, bool):
        try:
            return float(value)
        except OverflowError:
            raise TypeError(
                f"parameter {spec.name!r} expects a finite number, got an integer of "
                f"{len(str(abs(value)))} digits"
            ) from None
    if expected in (int, float) and isinstance(value, bool):
        raise TypeError(f"parameter {spec.name!r} expects {spec.type}, got a boolean {value!r}")
    if not isinstance(value, expected):
        raise TypeError(
            f"parameter {spec.name!r} expects {spec.type}, got {type(value).__name__} "
            f"{short_repr(value)}"
        )
    if isinstance(value, float) and not math.isfinite(value):
        raise TypeError(f"parameter {spec.name!r} expects a finite number, got {value!r}")
    return value


VELOCITY_SCALE = ParameterSpec(
    "velocity_scale",
    "float",
    "Velocity scale",
    "Fraction of the maximum joint velocity, in (0, 1].",
    required=False,
    default=0.5,
)
"""The speed parameter every motion skill shares."""

SURFACE_OFFSETS = (
    ParameterSpec(
        "offset_x",
        "float",
        "Offset x",
        "Where on the target's top face, along the target frame's x axis from its origin.",
        "m",
        required=False,
        default=0.0,
    ),
    ParameterSpec(
        "offset_y",
        "float",
        "Offset y",
        "Where on the target's top face, along the target frame's y axis from its origin.",
        "m",
        required=False,
        default=0.0,
    ),
)
"""The point on a target's top face of the surface skills (press, press_and_slide), in
the target's frame, so that a demonstrated spot (thesis 8.1.1) stays on the target when
the target moves."""


@dataclass(frozen=True, kw_only=True)
class SkillPlan:
    """What :meth:`Skill.expand` returns: the primitive calls and what the effects need.

    A skill whose effects need more than its parameters and the primitives' outputs (the
    grasp it chose, the place it aimed at…) subclasses this as a frozen, keyword-only
    dataclass with those fields, so that the contract between ``expand`` and ``effects``
    is written down and type-checked instead of hidden in attributes of the skill.

    Attributes:
        params: the parameter values the skill was expanded with (defaults filled in).
        calls: the primitives in execution order (θ_p as data; see
            :class:`~fof_framework.primitive.PrimitiveCall`).
    """

    params: Mapping[str, Any]
    calls: tuple[PrimitiveCall, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "calls", tuple(self.calls))
        labels = [c.label or c.name for c in self.calls]
        duplicates = sorted({n for n in labels if labels.count(n) > 1})
        if duplicates:
            # the effects read primitive outputs by label: two calls with one label clash
            raise ValueError(f"plan has two primitive calls labelled {duplicates}")

    def call(self, label: str) -> PrimitiveCall:
        """The call with ``label``; ``KeyError`` lists the labels."""
        for call in self.calls:
            if (call.label or call.name) == label:
                return call
        raise KeyError(
            f"no primitive call labelled {label!r}; labels: "
            f"{', '.join(c.label or c.name for c in self.calls) or 'none'}"
        )

    @property
    def labels(self) -> tuple[str, ...]:
        """The calls' labels in order (the keys of the outputs :meth:`Skill.effects` gets)."""
        return tuple(c.label or c.name for c in self.calls)


PrimitiveOutputs = Mapping[str, Mapping[str, Any]]
"""The outputs of a plan's primitives by call label: ``outputs["explore"]["contact_pose"]``."""

PlanT = TypeVar("PlanT", bound=SkillPlan)


class NotParameterizableError(Exception):
    """A skill has no parameterization from a demonstration (θ = f(X), thesis 8.1.1)."""


class ParameterizationError(ValueError):
    """A skill's parameters cannot be derived from this demonstration segment and KB.

    The message names the skill and what is missing (no contact in the segment, no
    storage or target near the demonstrated contact, …).
    """


class Skill(ABC, Generic[PlanT]):
    """Base class of every skill of a skill library: see the module docstring.

    Subclasses set :attr:`declaration` and implement :meth:`expand`; they override
    :meth:`effects` when the skill changes the world or has outputs, and
    :meth:`parameterize` when it can be learnt from a demonstration. Skills are
    stateless: the executor may reuse one instance for every skill instance.
    """

    declaration: ClassVar[SkillDeclaration]

    @abstractmethod
    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> PlanT:
        """The plan for the current world: primitive calls (θ_p = f_p(θ), thesis 8.1.3).

        Called when the skill starts, so frames come from the KB as it is then. Must not
        change the KB or the skill (the conformance check verifies both).

        Args:
            params: parameter values with defaults filled in; IRI values as
                :data:`~fof_framework.kb.IRI`.
            kb: the knowledge base.

        Raises:
            SkillError: the parameters do not fit the world (e.g. nothing to pick).
        """

    def effects(self, plan: PlanT, kb: KnowledgeBase, outputs: PrimitiveOutputs) -> dict[str, Any]:
        """World-state changes after every primitive of ``plan`` succeeded; the outputs.

        Args:
            plan: what :meth:`expand` returned.
            kb: the knowledge base, inside the skill's transaction.
            outputs: each primitive's outputs by call label.

        Returns:
            The skill's declared outputs by name. Default: none, and no change.
        """
        return {}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        """θ = f(X) (thesis 8.1.1): parameters from a demonstration segment and the KB.

        Returns the skill's declared parameters (IRI values as
        :data:`~fof_framework.kb.IRI`), expressed relative to KB frames (the touched
        storage, the target artifact, the place) wherever a KB frame exists. The result
        must expand in the KB it was derived from; the executor's θ_p = f_p(θ) is then
        :meth:`expand` as for a hand-written instance.

        Raises:
            ParameterizationError: this segment does not determine the parameters (no
                contact where one is needed, nothing in the KB near the demonstration).
            NotParameterizableError: always, in the base class: the skill declares no
                mapping from a demonstration to its parameters.
        """
        raise NotParameterizableError(
            f"skill {self.declaration.name!r} declares no parameterization from a "
            "demonstration (thesis 8.1.1); give its parameters explicitly"
        )

    @classmethod
    def parameterizable(cls) -> bool:
        """Whether the skill overrides :meth:`parameterize`."""
        return cls.parameterize is not Skill.parameterize

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """The expected world change of a skill instance, before anything runs (thesis 8.1.2).

        Offline skill-based programming shows "only parameter values that are valid in
        the current world state", i.e. in the world as the earlier steps of the task will
        leave it. The editor gets that world by anticipating step after step on the KB
        (inside transactions it rolls back): this method checks that the instance fits
        the world ``kb`` describes and makes in ``kb`` the change the skill's
        :meth:`effects` would make if every primitive succeeded as planned, using the
        same KB calls (pick: ``kb.attach_to_gripper``, place: ``kb.place_on``, …).

        A skill that overrides :meth:`effects` should override this too; when it does
        not (:meth:`anticipates` is False), the editor knows that the world after such a
        step is only approximate. Skills whose effects only measure (``max_force``)
        override it to say so, returning ``{}``.

        Args:
            params: parameter values with defaults filled in; IRI values as
                :data:`~fof_framework.kb.IRI`.
            kb: a KB standing for the world before the step; the method may change it.

        Returns:
            The declared outputs whose values are known before the run (pick's
            ``picked_artifact``); measured outputs are left out. Default: no change, ``{}``.

        Raises:
            SkillError: the instance does not fit this world (nothing to pick, the place
                is taken) — the same reasons :meth:`expand` would give.
        """
        return {}

    def examples(self, kb: KnowledgeBase) -> list[dict[str, Any]]:
        """Parameter sets to try this skill with in ``kb`` (``fof skills --check``).

        The conformance check finds parameters itself from the workcell's individuals
        and the declared defaults; a skill whose parameters no workcell holds (a learned
        skill's model file) returns a working set here. Default: none.
        """
        return []

    @classmethod
    def anticipates(cls) -> bool:
        """Whether the skill overrides :meth:`anticipate`."""
        return cls.anticipate is not Skill.anticipate

    @classmethod
    def changes_world(cls) -> bool:
        """Whether the skill overrides :meth:`effects` (it may change the world or has
        outputs), i.e. whether a default :meth:`anticipate` may miss a world change."""
        return cls.effects is not Skill.effects


class SkillRegistry(plugins.Registry[Skill[Any]]):
    """The skill library: skill declarations by name, discovered from directories.

    Sources: the shipped ``skills/``, ``$FOF_SKILL_PATH``, extra directories and the
    ``fof_framework.skills`` entry points (see :mod:`fof_framework.plugins`).

    Examples:
        >>> library = SkillRegistry.default()
        >>> library.get("pick").parameter("object").type
        'fof:Design'
    """

    kind = "skill"
    base = Skill
    shipped = "skills"
    path_env = SKILL_PATH_ENV
    entry_point_group = SKILL_ENTRY_POINTS

    def name_of(self, item: type[Skill[Any]], origin: str) -> str:
        declaration = getattr(item, "declaration", None)
        if not isinstance(declaration, SkillDeclaration):
            raise plugins.PluginError(
                f"{origin}: skill class {item.__name__} has no SkillDeclaration 'declaration'"
            )
        return declaration.name

    def declares(self, item: type[Skill[Any]]) -> bool:
        return isinstance(getattr(item, "declaration", None), SkillDeclaration)

    @classmethod
    def default(cls) -> SkillRegistry:
        """The registry of the current environment (cached per process)."""
        global _DEFAULT
        if _DEFAULT is None:
            _DEFAULT = cls.discover()
        return _DEFAULT

    def get(self, name: str) -> SkillDeclaration:
        """Declaration of skill ``name``; :class:`KeyError` lists the known skills."""
        return self.item(name).declaration

    def skill_class(self, name: str) -> type[Skill[Any]]:
        """The Python class implementing skill ``name``."""
        return self.item(name)

    def __iter__(self) -> Iterator[SkillDeclaration]:
        return (self.get(name) for name in self.names())


_DEFAULT: SkillRegistry | None = None
