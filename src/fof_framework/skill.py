"""Skill declarations and the skill registry (thesis 8.1.1–8.1.3).

A skill is declared once, in one file under ``skills/``: its name, a human label, typed
parameters with defaults and the knowledge-base class each ranges over, and its outputs.
The declaration is plain data (no RDF here): :mod:`fof_framework.kb` exports it into the
knowledge base so that SPARQL and the editor can list the skill library, and validates
skill instances against it. A skill's behaviour (expansion into primitives,
θ_p = f_p(θ), and parameterisation from a demonstration, θ = f(X)) is added to the same
class by the executor work.

Parameter types are either a literal type (``"float"``, ``"int"``, ``"str"``, ``"bool"``)
or a knowledge-base class given as a prefixed name (``"fof:Design"``); a value of a
class-typed parameter must be an individual of that class in the current world.
"""

from __future__ import annotations

import re
from abc import ABC, abstractmethod
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from . import plugins
from .primitive import PrimitiveCall

LITERAL_TYPES: dict[str, type] = {"float": float, "int": int, "str": str, "bool": bool}
"""Literal parameter types and the Python type of their values."""

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")

SKILL_PATH_ENV = "FOF_SKILL_PATH"
SKILL_ENTRY_POINTS = "fof_framework.skills"


@dataclass(frozen=True)
class ParameterSpec:
    """One typed parameter of a skill.

    Attributes:
        name: short name used in task files (``snake_case``).
        type: ``"float" | "int" | "str" | "bool"`` or a KB class as a prefixed name.
        label: human label shown by the editor.
        comment: what the parameter means, with its unit.
        required: whether every skill instance must give a value.
        default: value used when an optional parameter is omitted (literal types only).
    """

    name: str
    type: str
    label: str
    comment: str = ""
    required: bool = True
    default: Any = None

    def __post_init__(self) -> None:
        if not _NAME.match(self.name):
            raise ValueError(f"parameter name {self.name!r} must be snake_case")
        if self.type not in LITERAL_TYPES and ":" not in self.type:
            raise ValueError(
                f"parameter {self.name!r}: type {self.type!r} must be one of "
                f"{sorted(LITERAL_TYPES)} or a KB class as a prefixed name like 'fof:Design'"
            )
        if self.required and self.default is not None:
            raise ValueError(f"parameter {self.name!r}: a required parameter takes no default")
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
        if not _NAME.match(self.name):
            raise ValueError(f"skill name {self.name!r} must be snake_case")
        names = [p.name for p in self.parameters]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"skill {self.name!r} declares parameters twice: {duplicates}")

    def parameter(self, name: str) -> ParameterSpec:
        """The parameter called ``name``; ``KeyError`` lists the declared ones."""
        for spec in self.parameters:
            if spec.name == name:
                return spec
        raise KeyError(
            f"skill {self.name!r} has no parameter {name!r}; "
            f"declared: {', '.join(p.name for p in self.parameters) or 'none'}"
        )


def check_literal(spec: ParameterSpec, value: Any) -> Any:
    """Return ``value`` converted to the parameter's literal type, or raise ``TypeError``.

    ints are accepted for floats; bools are not accepted as numbers.
    """
    expected = LITERAL_TYPES[spec.type]
    if expected is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if expected in (int, float) and isinstance(value, bool):
        raise TypeError(f"parameter {spec.name!r} expects {spec.type}, got a boolean {value!r}")
    if not isinstance(value, expected):
        raise TypeError(
            f"parameter {spec.name!r} expects {spec.type}, got {type(value).__name__} {value!r}"
        )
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


class Skill(ABC):
    """Base class of every skill in a skill library.

    Subclasses set :attr:`declaration` and implement :meth:`expand`.
    """

    declaration: ClassVar[SkillDeclaration]

    @abstractmethod
    def expand(self, params: Mapping[str, Any], kb: Any) -> list[PrimitiveCall]:
        """The primitives this skill runs, configured for the current world (θ_p = f_p(θ)).

        Called when the skill starts, so frames come from the KB as it is then.

        Args:
            params: parameter values with defaults filled in; IRI values as ``URIRef``.
            kb: the :class:`~fof_framework.kb.KnowledgeBase`.

        Raises:
            SkillError: the parameters do not fit the world (e.g. nothing to pick).
        """

    def effects(
        self, params: Mapping[str, Any], kb: Any, outputs: Mapping[str, Any]
    ) -> dict[str, Any]:
        """World-state changes after all primitives succeeded; returns the skill's outputs.

        ``outputs`` holds each primitive's outputs by primitive label. Default: none.
        """
        return {}


class SkillRegistry(plugins.Registry[Skill]):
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

    def name_of(self, item: type[Skill], origin: str) -> str:
        declaration = getattr(item, "declaration", None)
        if not isinstance(declaration, SkillDeclaration):
            raise plugins.PluginError(
                f"{origin}: skill class {item.__name__} has no SkillDeclaration 'declaration'"
            )
        return declaration.name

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

    def skill_class(self, name: str) -> type[Skill]:
        """The Python class implementing skill ``name``."""
        return self.item(name)

    def __iter__(self) -> Iterator[SkillDeclaration]:
        return (self.get(name) for name in self.names())


_DEFAULT: SkillRegistry | None = None
