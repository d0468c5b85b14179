"""Task files: the human-friendly YAML form of a task (its RDF form lives in the KB).

A task is an ordered list of skill instances with parameters (thesis 8.1.2, offline
skill-based programming). The YAML form::

    task: pick_and_place_housing          # name: letters, digits, _ and -
    label: Move a housing to a free place # optional
    comment: ...                          # optional
    workcell: ../ontology/workcells/variable_workstation.ttl   # optional, relative to this file
    prefixes: {ex: "http://example.org/"} # optional, extra prefixes for IRI values
    steps:
      - skill: pick                       # a skill of the library (`fof skills`)
        label: Take the next housing      # optional
        params:
          object: vw:HousingDesign        # IRI values as prefixed names or <full IRIs>
          velocity_scale: 0.3             # literal values as YAML scalars
        demonstration:                    # optional: the step was programmed by demonstration
          file: demos/touch.h5            #   data file, as given when the step was added
          index: 3                        #   demonstration index in that file
          start: 120                      #   first sample of the segment (inclusive)
          end: 480                        #   end sample (exclusive), > start
          label: touch                    #   the label the recognizer gave the segment
          alternatives:                   #   optional: ranked skills of the library, best first
            - {skill: touch, score: 1.25}
            - {skill: press, score: -0.5}
          edited: false                   #   optional: a person changed the step since
        relation:                         # optional: the step's edge in a relation tree
          parent: 2                       #   an earlier step; omitted: the world origin {O}
          translation: [0.0, 0.1, 0.05]   #   parent's goal -> this step's goal, metres

A ``demonstration:`` entry is the step's :class:`DemonstrationOrigin` (its provenance, thesis
8.1: PbD gives (s, X), the parameterization θ = f(X)); steps added by hand (OSP, 8.1.2) have
none. It is kept through every conversion and edit, and lets an editor replace the step's
skill by one of the ranked alternatives (:meth:`fof_framework.editor.TaskEditor.relabel`).
A ``relation:`` entry is the step's :class:`SkillRelation`, its edge in the relation tree of
a task learned from several demonstrations (thesis 6.3.1, Algorithm 5).

The YAML form is converted losslessly to and from the TTL form by
:func:`fof_framework.kb.KnowledgeBase.add_task` and
:meth:`~fof_framework.kb.KnowledgeBase.read_task`. Parsing uses ``yaml.safe_load`` semantics
only; errors name the file, the line and the expected form.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .skill import LITERAL_TYPES, ParameterSpec, SkillRegistry, check_literal, short_repr
from .vocabulary import PREFIXES

TASK_KEYS = {"task", "label", "comment", "workcell", "prefixes", "steps"}
STEP_KEYS = {"skill", "label", "params", "demonstration", "relation"}
RELATION_KEYS = {"parent", "translation"}
ORIGIN_KEYS = {"file", "index", "start", "end", "label", "alternatives", "edited"}
ALTERNATIVE_KEYS = {"skill", "score"}
_TASK_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")


class TaskFileError(ValueError):
    """A task file is malformed or does not fit the skill library."""

    def __init__(
        self, path: str, message: str, line: int | None = None, *, malformed: bool = False
    ) -> None:
        self.path = path
        self.line = line
        self.reason = message
        self.malformed = malformed  # unreadable / not YAML, as opposed to a schema error
        where = f"{path}:{line}" if line is not None else path
        super().__init__(f"{where}: {message}")


class Ref(str):
    """A full IRI as a parameter value (as opposed to a string literal)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return f"Ref({str(self)!r})"


@dataclass(frozen=True)
class OutputRef:
    """A parameter value taken at run time from output ``output`` of step ``step``.

    YAML: ``{from_step: 0, output: picked_artifact}``.
    """

    step: int
    output: str


@dataclass(frozen=True)
class RankedSkill:
    """A skill of the library the recognizer scored for a demonstrated segment."""

    skill: str
    score: float

    def __post_init__(self) -> None:
        if not isinstance(self.skill, str) or not self.skill:
            raise ValueError(f"a ranked skill needs a skill name, got {short_repr(self.skill)}")
        if isinstance(self.score, bool) or not isinstance(self.score, int | float):
            raise ValueError(
                f"ranked skill {self.skill!r}: score must be a number, got {short_repr(self.score)}"
            )
        if not math.isfinite(self.score):
            raise ValueError(f"ranked skill {self.skill!r}: score must be finite, got {self.score}")
        object.__setattr__(self, "score", float(self.score))


@dataclass(frozen=True)
class DemonstrationOrigin:
    """Where a step came from when it was programmed by demonstration (thesis 8.1).

    Attributes:
        file: the demonstration's data file, as given when the step was added.
        index: index of the demonstration in that file (>= 0).
        start: first sample of the segment (inclusive, >= 0).
        end: end of the segment (exclusive, > start).
        label: the label the recognizer gave the segment (e.g. ``touch``, ``slide``).
        alternatives: skills of the library with their decision scores, best first (rank
            1 first); the step's skill may be replaced by one of them.
        edited: whether a person changed the step (skill or parameters) since.
    """

    file: str
    index: int
    start: int
    end: int
    label: str
    alternatives: tuple[RankedSkill, ...] = ()
    edited: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "alternatives", tuple(self.alternatives))
        for name in ("file", "label"):
            value = getattr(self, name)
            if not isinstance(value, str) or not value:
                raise ValueError(
                    f"demonstration: {name} must be a non-empty string, got {short_repr(value)}"
                )
        for name in ("index", "start", "end"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(
                    f"demonstration: {name} must be an integer >= 0, got {short_repr(value)}"
                )
        if self.end <= self.start:
            raise ValueError(
                f"demonstration: end ({self.end}, exclusive) must be after start ({self.start})"
            )
        if not isinstance(self.edited, bool):
            raise ValueError(f"demonstration: edited must be a boolean, got {self.edited!r}")
        skills = [a.skill for a in self.alternatives]
        twice = sorted({s for s in skills if skills.count(s) > 1})
        if twice:
            raise ValueError(f"demonstration: alternatives name {twice} more than once")

    def ranked(self) -> list[str]:
        """The alternative skills' names, best first."""
        return [a.skill for a in self.alternatives]


@dataclass(frozen=True)
class SkillRelation:
    """A step's edge in the relation tree of a learned task (thesis 6.3.1, Algorithm 5).

    Attributes:
        parent: index of the parent step, an earlier one (Eq. 6.4 is causal); ``None``:
            the step is relative to the world origin {O}.
        translation: the parent→child translation ₚtᶜ (metres): the mean over the
            demonstrations of the step's goal minus its parent's goal (for {O}: the
            step's mean goal). Relations are translations only; a learned step's
            orientation is its own.
    """

    parent: int | None
    translation: tuple[float, float, float]

    def __post_init__(self) -> None:
        parent = self.parent
        if parent is not None and (
            isinstance(parent, bool) or not isinstance(parent, int) or parent < 0
        ):
            raise ValueError(
                f"relation: parent must be a step index >= 0 or omitted, got {short_repr(parent)}"
            )
        values = tuple(self.translation) if isinstance(self.translation, list | tuple) else ()
        if len(values) != 3 or not all(
            isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
            for v in values
        ):
            raise ValueError(
                "relation: translation must be three finite numbers [x, y, z] in metres, "
                f"got {short_repr(self.translation)}"
            )
        object.__setattr__(self, "translation", tuple(float(v) for v in values))

    def moved(self, offset: int) -> SkillRelation:
        """The relation with its parent index shifted by ``offset`` (steps inserted before)."""
        if self.parent is None or not offset:
            return self
        return SkillRelation(self.parent + offset, self.translation)


@dataclass(frozen=True)
class StepSpec:
    """One skill instance: skill name, explicit parameter values, optional label, and,
    for a step programmed by demonstration, its :class:`DemonstrationOrigin`; for a step
    of a task learned from several demonstrations, its :class:`SkillRelation`."""

    skill: str
    params: Mapping[str, Any] = field(default_factory=dict)
    label: str | None = None
    origin: DemonstrationOrigin | None = None
    relation: SkillRelation | None = None


@dataclass(frozen=True)
class TaskSpec:
    """A task: name, ordered steps, optional label/comment/workcell and extra prefixes."""

    name: str
    steps: tuple[StepSpec, ...]
    label: str | None = None
    comment: str | None = None
    workcell: str | None = None
    prefixes: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not _TASK_NAME.match(self.name):
            raise ValueError(
                f"task name {self.name!r} must start with a letter and contain only "
                "letters, digits, '_' and '-'"
            )


# --------------------------------------------------------------------- YAML parsing


class _LineLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """SafeLoader (libyaml's parser where PyYAML has it: 5x faster on long tasks) that
    remembers the line of every mapping key and sequence item.

    It also reads ``1e1`` and ``-2E-3`` as floats, as YAML 1.2 and every person does;
    YAML 1.1 (PyYAML's default) wants a dot in the mantissa and would read a string.
    """


_YAML12_EXPONENT_FLOAT = re.compile(
    r"^[-+]?(?:[0-9][0-9_]*|[0-9][0-9_]*\.[0-9_]*|\.[0-9_]+)[eE][-+]?[0-9]+$"
)
"""Floats YAML 1.2 reads that YAML 1.1 does not (no dot in the mantissa: ``1e1``)."""

_LineLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", _YAML12_EXPONENT_FLOAT, list("-+0123456789.")
)


def _line_of(node: yaml.Node) -> int:
    return node.start_mark.line + 1


MAX_YAML_NODES = 1_000_000
"""Most YAML nodes a task file may expand to (aliases counted at every use): a 5 000-step
task has about 75 000; ``&a [*b, *b, …]`` chains ("billion laughs") reach billions."""


def _compose(text: str, path: str) -> yaml.Node | None:
    try:
        root = yaml.compose(text, Loader=_LineLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise TaskFileError(path, f"malformed YAML: {problem}", line, malformed=True) from None
    if root is not None:
        expanded = _expanded_size(root)
        if expanded < 0:
            raise TaskFileError(
                path, "a YAML alias refers to a node that contains it (recursive)", malformed=True
            )
        if expanded > MAX_YAML_NODES:
            raise TaskFileError(
                path,
                f"YAML aliases expand to {expanded:.3g} nodes, more than {MAX_YAML_NODES:,} "
                "(an alias bomb?); a task file needs no aliases",
                malformed=True,
            )
    return root


def _expanded_size(root: yaml.Node) -> int:
    """Nodes of the document with every alias expanded, counted in linear time (shared
    nodes are sized once); −1 for a recursive alias (``&a [*a]``), which never ends."""
    sizes: dict[int, int] = {}
    open_nodes: set[int] = set()  # on the current path: meeting one again is a cycle
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:  # post-order without recursion: deep documents do not overflow
        node, children_done = stack.pop()
        children = _children(node)
        if children_done:
            open_nodes.discard(id(node))
            sizes[id(node)] = 1 + sum(sizes[id(child)] for child in children)
            continue
        if id(node) in sizes:
            continue
        if id(node) in open_nodes:
            return -1
        open_nodes.add(id(node))
        stack.append((node, True))
        stack.extend((child, False) for child in children if id(child) not in sizes)
    return sizes[id(root)]


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        return [item for pair in node.value for item in pair]
    return []


def _construct(node: yaml.Node) -> Any:
    try:
        return _LineLoader("").construct_object(node, deep=True)
    except ValueError as exc:  # e.g. an integer beyond Python's 4 300-digit limit
        raise yaml.constructor.ConstructorError(
            None, None, f"cannot read this value ({exc})", node.start_mark
        ) from None


def _mapping(node: yaml.Node, path: str, what: str) -> dict[str, tuple[yaml.Node, yaml.Node]]:
    if not isinstance(node, yaml.MappingNode):
        raise TaskFileError(path, f"{what} must be a mapping (key: value)", _line_of(node))
    result: dict[str, tuple[yaml.Node, yaml.Node]] = {}
    for key_node, value_node in node.value:
        key = _construct(key_node)
        if not isinstance(key, str):
            raise TaskFileError(
                path, f"{what}: keys must be strings, got {short_repr(key)}", _line_of(key_node)
            )
        if key in result:
            raise TaskFileError(path, f"{what}: duplicate key {key!r}", _line_of(key_node))
        result[key] = (key_node, value_node)
    return result


def _check_keys(
    entries: dict[str, tuple[yaml.Node, yaml.Node]], allowed: set[str], path: str, what: str
) -> None:
    for key, (key_node, _) in entries.items():
        if key not in allowed:
            raise TaskFileError(
                path,
                f"{what}: unknown key {key!r}; expected one of {', '.join(sorted(allowed))}",
                _line_of(key_node),
            )


def _scalar_str(node: yaml.Node, path: str, what: str) -> str:
    value = _construct(node)
    if not isinstance(value, str):
        raise TaskFileError(
            path, f"{what} must be a string, got {short_repr(value)}", _line_of(node)
        )
    return value


def expand_iri(text: str, prefixes: Mapping[str, str]) -> str:
    """Full IRI of ``<iri>`` or ``prefix:local``; ``ValueError`` names unknown prefixes."""
    text = text.strip()
    if text.startswith("<") and text.endswith(">"):
        return text[1:-1]
    prefix, sep, local = text.partition(":")
    if sep and prefix in prefixes:
        return prefixes[prefix] + local
    if sep and (local.startswith("//") or prefix in ("urn", "tag", "file")):
        return text
    raise ValueError(
        f"{text!r} is not an IRI: write a prefixed name with one of the prefixes "
        f"{', '.join(sorted(prefixes))} or a full IRI in <angle brackets>"
    )


def compact_iri(iri: str, prefixes: Mapping[str, str]) -> str:
    """Prefixed name of an IRI when a prefix fits, else ``<iri>``."""
    best = max(
        ((p, ns) for p, ns in prefixes.items() if iri.startswith(ns) and len(iri) > len(ns)),
        key=lambda item: len(item[1]),
        default=None,
    )
    if best is not None:
        local = iri[len(best[1]) :]
        if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.-]*", local) and not local.endswith("."):
            return f"{best[0]}:{local}"
    return f"<{iri}>"


def used_prefixes(steps: tuple[StepSpec, ...], prefixes: Mapping[str, str]) -> dict[str, str]:
    """The prefixes some IRI value of ``steps`` starts with (unused ones carry nothing)."""
    values = [v for step in steps for v in step.params.values() if isinstance(v, Ref)]
    return {
        prefix: namespace
        for prefix, namespace in sorted(prefixes.items())
        if any(v.startswith(namespace) for v in values)
    }


def default_prefixes() -> dict[str, str]:
    """Prefixes every task file may use without declaring them."""
    return dict(PREFIXES)


def _output_ref(
    spec: ParameterSpec,
    raw: dict[str, Any],
    index: int,
    previous: list[StepSpec],
    registry: SkillRegistry,
) -> OutputRef:
    if set(raw) != {"from_step", "output"}:
        raise TypeError(
            f"parameter {spec.name!r}: an output reference is {{from_step: <earlier step index>, "
            f"output: <name>}}, got keys {sorted(raw)}"
        )
    step, output = raw["from_step"], raw["output"]
    if not isinstance(step, int) or isinstance(step, bool) or not 0 <= step < index:
        raise TypeError(
            f"parameter {spec.name!r}: from_step must be the index of an earlier step "
            f"(0..{index - 1}), got {short_repr(step)}"
        )
    outputs = registry.get(previous[step].skill).outputs
    declared = {o.name: o for o in outputs}
    if output not in declared:
        raise TypeError(
            f"parameter {spec.name!r}: step {step} ({previous[step].skill}) has no output "
            f"{output!r}; its outputs: {', '.join(declared) or 'none'}"
        )
    if spec.is_literal != (declared[output].type in LITERAL_TYPES):
        raise TypeError(
            f"parameter {spec.name!r} expects {spec.type}, but output {output!r} of step {step} "
            f"is a {declared[output].type}"
        )
    return OutputRef(step, output)


def _parameter_value(spec: ParameterSpec, raw: Any, prefixes: Mapping[str, str]) -> Any:
    if spec.is_literal:
        return check_literal(spec, raw)
    if not isinstance(raw, str):
        raise TypeError(
            f"parameter {spec.name!r} expects an IRI of a {spec.type} (prefixed name or "
            f"<full IRI>), got {type(raw).__name__} {short_repr(raw)}"
        )
    try:
        return Ref(expand_iri(raw, prefixes))
    except ValueError as exc:
        raise TypeError(f"parameter {spec.name!r}: {exc}") from None


def parse_task_yaml(text: str, registry: SkillRegistry, *, path: str = "<string>") -> TaskSpec:
    """Parse and check the YAML form of a task against the skill library.

    Raises:
        TaskFileError: malformed YAML, unknown keys or skills, missing or extra
            parameters, wrong value types; with the line where the problem is.
    """
    try:
        return _parse_task(text, registry, path)
    except yaml.YAMLError as exc:  # e.g. a tag safe_load refuses (!!python/object)
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise TaskFileError(path, f"malformed YAML: {problem}", line, malformed=True) from None


def _parse_task(text: str, registry: SkillRegistry, path: str) -> TaskSpec:
    root = _compose(text, path)
    if root is None:
        raise TaskFileError(
            path, "empty task file; expected a mapping with 'task' and 'steps'", malformed=True
        )
    top = _mapping(root, path, "task file")
    _check_keys(top, TASK_KEYS, path, "task file")
    for required in ("task", "steps"):
        if required not in top:
            raise TaskFileError(path, f"missing required key {required!r}", _line_of(root))
    name_node = top["task"][1]
    name = _scalar_str(name_node, path, "'task'")
    if not _TASK_NAME.match(name):
        raise TaskFileError(
            path, f"task name {name!r} must match {_TASK_NAME.pattern}", _line_of(name_node)
        )
    optional = {
        key: _scalar_str(top[key][1], path, f"{key!r}")
        for key in ("label", "comment", "workcell")
        if key in top
    }
    prefixes = default_prefixes()
    extra_prefixes: dict[str, str] = {}
    if "prefixes" in top:
        for key, (key_node, value_node) in _mapping(top["prefixes"][1], path, "'prefixes'").items():
            extra_prefixes[key] = _scalar_str(value_node, path, f"prefix {key!r}")
            if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_-]*", key):
                raise TaskFileError(path, f"invalid prefix name {key!r}", _line_of(key_node))
        prefixes.update(extra_prefixes)
    steps_node = top["steps"][1]
    if not isinstance(steps_node, yaml.SequenceNode):
        raise TaskFileError(path, "'steps' must be a list of steps", _line_of(steps_node))
    steps: list[StepSpec] = []
    for i, node in enumerate(steps_node.value):
        steps.append(_parse_step(node, i, registry, prefixes, path, steps))
    return TaskSpec(
        name=name,
        steps=tuple(steps),
        label=optional.get("label"),
        comment=optional.get("comment"),
        workcell=optional.get("workcell"),
        prefixes=used_prefixes(tuple(steps), extra_prefixes),
    )


def _parse_step(
    node: yaml.Node,
    index: int,
    registry: SkillRegistry,
    prefixes: Mapping[str, str],
    path: str,
    previous: list[StepSpec],
) -> StepSpec:
    what = f"step {index}"
    entries = _mapping(node, path, what)
    _check_keys(entries, STEP_KEYS, path, what)
    if "skill" not in entries:
        raise TaskFileError(path, f"{what}: missing required key 'skill'", _line_of(node))
    skill_node = entries["skill"][1]
    skill = _scalar_str(skill_node, path, f"{what}: 'skill'")
    try:
        declaration = registry.get(skill)
    except KeyError as exc:
        raise TaskFileError(path, f"{what}: {exc.args[0]}", _line_of(skill_node)) from None
    params: dict[str, Any] = {}
    if "params" in entries:
        params_node = entries["params"][1]
        if not (isinstance(params_node, yaml.ScalarNode) and _construct(params_node) is None):
            for key, (key_node, value_node) in _mapping(
                params_node, path, f"{what}: 'params'"
            ).items():
                try:
                    spec = declaration.parameter(key)
                except KeyError as exc:
                    raise TaskFileError(
                        path, f"{what}: {exc.args[0]}", _line_of(key_node)
                    ) from None
                try:
                    raw = _construct(value_node)
                    params[key] = (
                        _output_ref(spec, raw, index, previous, registry)
                        if isinstance(raw, dict)
                        else _parameter_value(spec, raw, prefixes)
                    )
                except TypeError as exc:
                    raise TaskFileError(
                        path, f"{what} ({skill}): {exc}", _line_of(value_node)
                    ) from None
    missing = [p.name for p in declaration.parameters if p.required and p.name not in params]
    if missing:
        raise TaskFileError(
            path,
            f"{what} ({skill}): missing required parameter(s) {', '.join(missing)}; "
            f"see `fof skills {skill}`",
            _line_of(node),
        )
    label = (
        _scalar_str(entries["label"][1], path, f"{what}: 'label'") if "label" in entries else None
    )
    origin = (
        _parse_origin(entries["demonstration"][1], registry, path, f"{what} ({skill})")
        if "demonstration" in entries
        else None
    )
    relation = (
        _parse_relation(entries["relation"][1], index, path, f"{what} ({skill})")
        if "relation" in entries
        else None
    )
    return StepSpec(skill=skill, params=params, label=label, origin=origin, relation=relation)


def _parse_relation(node: yaml.Node, index: int, path: str, what: str) -> SkillRelation:
    """The ``relation:`` mapping of step ``index``: its parent must be an earlier step."""
    where = f"{what}: 'relation'"
    entries = _mapping(node, path, where)
    _check_keys(entries, RELATION_KEYS, path, where)
    if "translation" not in entries:
        raise TaskFileError(
            path,
            f"{where}: missing required key 'translation' ([x, y, z] in metres)",
            _line_of(node),
        )
    parent = _construct(entries["parent"][1]) if "parent" in entries else None
    if parent is not None and (
        isinstance(parent, bool) or not isinstance(parent, int) or not 0 <= parent < index
    ):
        raise TaskFileError(
            path,
            f"{where}: 'parent' must be an earlier step (0..{index - 1}) or omitted for the "
            f"world origin, got {short_repr(parent)}",
            _line_of(entries["parent"][1]),
        )
    try:
        return SkillRelation(parent, _construct(entries["translation"][1]))
    except ValueError as exc:
        raise TaskFileError(path, f"{what}: {exc}", _line_of(entries["translation"][1])) from None


def _parse_origin(
    node: yaml.Node, registry: SkillRegistry, path: str, what: str
) -> DemonstrationOrigin:
    """The ``demonstration:`` mapping of a step."""
    where = f"{what}: 'demonstration'"
    entries = _mapping(node, path, where)
    _check_keys(entries, ORIGIN_KEYS, path, where)
    missing = sorted({"file", "index", "start", "end", "label"} - set(entries))
    if missing:
        raise TaskFileError(
            path, f"{where}: missing required key(s) {', '.join(missing)}", _line_of(node)
        )
    values: dict[str, Any] = {}
    for key in ("file", "label"):
        values[key] = _scalar_str(entries[key][1], path, f"{where}: {key!r}")
    for key in ("index", "start", "end"):
        value = _construct(entries[key][1])
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise TaskFileError(
                path,
                f"{where}: {key!r} must be an integer >= 0, got {short_repr(value)}",
                _line_of(entries[key][1]),
            )
        values[key] = value
    if "edited" in entries:
        edited = _construct(entries["edited"][1])
        if not isinstance(edited, bool):
            raise TaskFileError(
                path,
                f"{where}: 'edited' must be true or false, got {short_repr(edited)}",
                _line_of(entries["edited"][1]),
            )
        values["edited"] = edited
    alternatives: list[RankedSkill] = []
    if "alternatives" in entries:
        list_node = entries["alternatives"][1]
        if not isinstance(list_node, yaml.SequenceNode):
            raise TaskFileError(
                path,
                f"{where}: 'alternatives' must be a list of {{skill: <name>, score: <number>}}",
                _line_of(list_node),
            )
        for rank, item in enumerate(list_node.value, start=1):
            alt_what = f"{where}: alternative {rank}"
            alt = _mapping(item, path, alt_what)
            _check_keys(alt, ALTERNATIVE_KEYS, path, alt_what)
            if set(alt) != ALTERNATIVE_KEYS:
                raise TaskFileError(
                    path, f"{alt_what}: expected {{skill: <name>, score: <number>}}", _line_of(item)
                )
            name = _scalar_str(alt["skill"][1], path, f"{alt_what}: 'skill'")
            try:
                registry.get(name)
            except KeyError as exc:
                raise TaskFileError(
                    path, f"{alt_what}: {exc.args[0]}", _line_of(alt["skill"][1])
                ) from None
            try:
                alternatives.append(RankedSkill(name, _construct(alt["score"][1])))
            except ValueError as exc:
                raise TaskFileError(path, f"{alt_what}: {exc}", _line_of(alt["score"][1])) from None
    try:
        return DemonstrationOrigin(alternatives=tuple(alternatives), **values)
    except ValueError as exc:
        raise TaskFileError(path, f"{what}: {exc}", _line_of(node)) from None


def load_task_yaml(path: str | Path, registry: SkillRegistry | None = None) -> TaskSpec:
    """Read a YAML task file (see :func:`parse_task_yaml`)."""
    from .files import InputFileError, read_text

    try:
        text = read_text(path, what="task file")
    except InputFileError as exc:
        reason = str(exc).removeprefix(f"{path}: ")
        raise TaskFileError(str(path), reason, malformed=True) from None
    return parse_task_yaml(text, registry or SkillRegistry.default(), path=str(path))


def _yaml_value(value: Any, prefixes: Mapping[str, str]) -> Any:
    if isinstance(value, Ref):
        return compact_iri(value, prefixes)
    if isinstance(value, OutputRef):
        return {"from_step": value.step, "output": value.output}
    return value


def task_to_yaml(spec: TaskSpec) -> str:
    """The YAML form of a task (parameters in declaration-independent, sorted order)."""
    prefixes = {**default_prefixes(), **spec.prefixes}
    data: dict[str, Any] = {"task": spec.name}
    for key in ("label", "comment", "workcell"):
        value = getattr(spec, key)
        if value is not None:
            data[key] = value
    if spec.prefixes:
        data["prefixes"] = dict(sorted(spec.prefixes.items()))
    steps = []
    for step in spec.steps:
        entry: dict[str, Any] = {"skill": step.skill}
        if step.label is not None:
            entry["label"] = step.label
        if step.params:
            entry["params"] = {k: _yaml_value(v, prefixes) for k, v in sorted(step.params.items())}
        if step.origin is not None:
            entry["demonstration"] = origin_to_dict(step.origin)
        if step.relation is not None:
            entry["relation"] = relation_to_dict(step.relation)
        steps.append(entry)
    data["steps"] = steps
    return yaml.dump(data, Dumper=_TaskDumper, sort_keys=False, allow_unicode=True, width=100)


def relation_to_dict(relation: SkillRelation) -> dict[str, Any]:
    """The ``relation:`` mapping of a step (also its JSON form)."""
    data: dict[str, Any] = {} if relation.parent is None else {"parent": relation.parent}
    data["translation"] = list(relation.translation)
    return data


def origin_to_dict(origin: DemonstrationOrigin) -> dict[str, Any]:
    """The ``demonstration:`` mapping of a step (also the JSON form of the CLI)."""
    data: dict[str, Any] = {
        "file": origin.file,
        "index": origin.index,
        "start": origin.start,
        "end": origin.end,
        "label": origin.label,
    }
    if origin.alternatives:
        data["alternatives"] = [{"skill": a.skill, "score": a.score} for a in origin.alternatives]
    data["edited"] = origin.edited
    return data


class _TaskDumper(yaml.SafeDumper):
    """SafeDumper that double-quotes strings YAML would otherwise read back differently."""


def _represent_str(dumper: yaml.SafeDumper, text: str) -> yaml.ScalarNode:
    # YAML folds NEL, LS, PS and CR into line feeds (and plain scalars into spaces):
    # double quotes escape them, so every string survives the round trip.
    if any(c in text for c in "\x85\u2028\u2029\r") or text != text.strip():
        return dumper.represent_scalar("tag:yaml.org,2002:str", text, style='"')
    return dumper.represent_str(text)


# The dumper must know every plain scalar the loader reads as a number, so that such a
# string ("0E0") is written quoted and read back as the string it is.
_TaskDumper.add_implicit_resolver(
    "tag:yaml.org,2002:float", _YAML12_EXPONENT_FLOAT, list("-+0123456789.")
)
_TaskDumper.add_representer(str, _represent_str)
_TaskDumper.add_representer(Ref, _represent_str)
