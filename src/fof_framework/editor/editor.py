"""The skill-sequence editor (offline skill-based programming, thesis 8.1.2).

:class:`TaskEditor` holds a task (:class:`~fof_framework.tasks.TaskSpec`) and the KB of its
workcell. It lists the skill library, says which values a parameter may take *in the world
before that step* (:meth:`TaskEditor.options`), and edits the task: insert, append, move,
delete, duplicate steps, set parameters, relabel, with undo and redo of every edit. It
checks the task against the world (:meth:`TaskEditor.validate`) and saves it as YAML or
TTL, atomically. The command line (``fof task add|options|edit``) and a web page are
front ends to it.

What is checked when:

* :meth:`~TaskEditor.set_param`, :meth:`~TaskEditor.insert`, :meth:`~TaskEditor.append`
  and :meth:`~TaskEditor.relabel` refuse a value that is not valid at its step
  (:class:`EditorError`, naming step, skill and parameter and listing the valid values);
  the task is then unchanged.
* :meth:`~TaskEditor.move`, :meth:`~TaskEditor.delete` and :meth:`~TaskEditor.duplicate`
  renumber output references and refuse only an edit that would leave a reference
  pointing at a later (or deleted) step. Whether the steps still fit the world after
  such an edit (a place moved before its pick) is what :meth:`~TaskEditor.validate` says.

The editor anticipates the world on the KB it is given, inside transactions it rolls
back (:mod:`fof_framework.editor.world`): while it is open the KB belongs to it. Use it as
a context manager, or call :meth:`TaskEditor.close`.
"""

from __future__ import annotations

import dataclasses
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypedDict

from ..kb.errors import KBError
from ..skill import SkillDeclaration, SkillRegistry, check_literal, short_repr
from ..tasks import OutputRef, Ref, SkillRelation, StepSpec, TaskSpec, compact_iri
from .options import OptionFinder, Options
from .world import AnticipatedWorld

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

SHOWN_VALUES = 12
"""Most valid values an error message lists."""


class EditorError(ValueError):
    """An edit that does not fit the task or the world; the task is unchanged.

    Attributes:
        step: the step index concerned (``None`` for the whole task).
        skill: that step's skill.
        parameter: the parameter concerned, if any.
    """

    def __init__(
        self,
        message: str,
        *,
        step: int | None = None,
        skill: str | None = None,
        parameter: str | None = None,
    ) -> None:
        self.step, self.skill, self.parameter = step, skill, parameter
        self.reason = message
        where = []
        if step is not None:
            where.append(f"step {step}" + (f" ({skill})" if skill else ""))
        if parameter is not None:
            where.append(f"parameter {parameter!r}")
        super().__init__(f"{', '.join(where)}: {message}" if where else message)


@dataclass(frozen=True)
class Problem:
    """One way a task does not fit: the step, its skill, the parameter (if one) and why."""

    step: int | None
    skill: str
    parameter: str | None
    message: str

    def __str__(self) -> str:
        if self.step is None:
            return self.message
        where = f"step {self.step} ({self.skill})"
        if self.parameter is not None:
            where += f", parameter {self.parameter!r}"
        return f"{where}: {self.message}"


@dataclass(frozen=True)
class Validation:
    """What :meth:`TaskEditor.validate` found.

    Attributes:
        problems: steps that do not fit (the task would fail there).
        warnings: where the check is only approximate (world after a measured effect).
        shacl: the SHACL report text when asked for and not conforming (else ``""``).
    """

    problems: tuple[Problem, ...]
    warnings: tuple[str, ...] = ()
    shacl: str = ""

    @property
    def ok(self) -> bool:
        """True when no step is known not to fit and SHACL found nothing."""
        return not self.problems and not self.shacl

    def __str__(self) -> str:
        lines = [str(p) for p in self.problems] + [f"warning: {w}" for w in self.warnings]
        if self.shacl:
            lines.append(self.shacl)
        return "\n".join(lines) or "the task fits its world"


@dataclass(frozen=True)
class Edit:
    """One undoable edit: what it did, the task before and after, the first step it changed."""

    description: str
    before: TaskSpec
    after: TaskSpec
    first: int


class TaskEditor:
    """Edit a task against the world of its workcell (see the module docstring).

    Args:
        kb: the KB with the task's workcell (and the skill library); the editor
            anticipates the world on it inside transactions it rolls back.
        task: the task to edit.
        registry: the skill library (default: the KB's).
        path: the file the task was read from (relative workcell paths are relative to
            it); :meth:`save` writes there by default.

    Examples:
        >>> from fof_framework.kb import KnowledgeBase
        >>> from fof_framework.resources import example_workcell
        >>> kb = KnowledgeBase()
        >>> kb.load(example_workcell())
        >>> editor = TaskEditor(kb, TaskSpec("demo", ()))
        >>> editor.append("pick", {"object": "vw:HousingDesign", "storage": "vw:housing_storage"})
        0
        >>> [kb.qname(v) for v in editor.options(1, "place", skill="place").values]
        ['vw:hs_place_3', 'vw:hs_place_5']
        >>> editor.undo()
        'append pick as step 0'
    """

    def __init__(
        self,
        kb: KnowledgeBase,
        task: TaskSpec,
        *,
        registry: SkillRegistry | None = None,
        path: str | os.PathLike[str] | None = None,
    ) -> None:
        self.kb = kb
        self.registry: SkillRegistry = registry or kb.skill_registry
        self.path = None if path is None else Path(path)
        self._task = task
        self._undo: list[Edit] = []
        self._redo: list[Edit] = []
        self._world = AnticipatedWorld(kb, self.registry)
        self._finder = OptionFinder(self._world, self.registry)
        self._cache: dict[tuple[Any, ...], Options] = {}
        for i, step in enumerate(task.steps):
            self._declaration(step.skill, i)

    # ------------------------------------------------------------------ basics

    @classmethod
    def open(
        cls, path: str | os.PathLike[str], *, registry: SkillRegistry | None = None
    ) -> TaskEditor:
        """An editor for a task file (YAML or RDF), on a KB of the workcell it names.

        Raises:
            TaskFileError: the file cannot be read, or its workcell is missing.
        """
        from ..kb.taskfiles import load_task, world_for_task

        spec = load_task(Path(path), registry)
        kb = world_for_task(spec, Path(path), registry)
        return cls(kb, spec, registry=registry or kb.skill_registry, path=path)

    @property
    def task(self) -> TaskSpec:
        """The task as edited so far."""
        return self._task

    @property
    def steps(self) -> tuple[StepSpec, ...]:
        """The task's steps."""
        return self._task.steps

    def skills(self) -> list[SkillDeclaration]:
        """The skill library: each skill's declaration with its parameter specs, by name."""
        return list(self.registry)

    def close(self) -> None:
        """Roll back every anticipation: the KB is as it was given."""
        self._world.close()
        self._cache.clear()

    def __enter__(self) -> TaskEditor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def show(self, value: Any) -> str:
        """A parameter value as text: IRIs as prefixed names, references as ``step.output``."""
        if isinstance(value, OutputRef):
            return f"{{from_step: {value.step}, output: {value.output}}}"
        if isinstance(value, Ref):
            return compact_iri(value, {**self.kb.prefixes, **self._task.prefixes})
        return repr(value) if isinstance(value, str) else str(value)

    # ----------------------------------------------------------------- options

    def options(self, step: int, parameter: str, *, skill: str | None = None) -> Options:
        """The values ``parameter`` of step ``step`` may take in the world before the step.

        Args:
            step: a step index; ``len(task.steps)`` (or any index, with ``skill``) asks
                about a step about to be inserted there.
            skill: the skill of that new step; ``None`` for the existing step's skill.

        Raises:
            EditorError: no such step, skill or parameter.
        """
        target = self._target(step, skill)
        declaration = self._declaration(target.skill, step)
        try:
            declaration.parameter(parameter)
        except KeyError as exc:
            raise EditorError(exc.args[0], step=step, skill=target.skill) from None
        key = (step, skill is not None, target.skill, parameter, _frozen(target.params))
        cached = self._cache.get(key)
        if cached is None:
            cached = self._finder.options(self.steps, step, target, parameter)
            self._cache[key] = cached
        return cached

    def _target(self, step: int, skill: str | None) -> StepSpec:
        count = len(self.steps)
        if isinstance(step, bool) or not isinstance(step, int):
            raise EditorError(f"a step index is an integer, got {short_repr(step)}")
        if skill is not None:
            if not 0 <= step <= count:
                raise EditorError(
                    f"a new step can go at 0..{count} (the task has {count} steps), not at {step}"
                )
            self._declaration(skill, step)
            return StepSpec(skill)
        if not 0 <= step < count:
            raise EditorError(self._no_step(step))
        return self.steps[step]

    def _no_step(self, step: int) -> str:
        count = len(self.steps)
        have = f"steps 0..{count - 1}" if count else "no steps yet"
        return f"task {self._task.name!r} has {have}; there is no step {step}"

    def _declaration(self, skill: str, step: int | None = None) -> SkillDeclaration:
        try:
            return self.registry.get(skill)
        except KeyError as exc:
            raise EditorError(exc.args[0], step=step) from None

    # ------------------------------------------------------------ value checks

    def _value(self, index: int, skill: str, name: str, value: Any) -> Any:
        """``value`` as a task value of parameter ``name`` (type checks only)."""
        declaration = self._declaration(skill, index)
        try:
            spec = declaration.parameter(name)
        except KeyError as exc:
            raise EditorError(exc.args[0], step=index, skill=skill) from None
        if isinstance(value, Mapping) and set(value) == {"from_step", "output"}:
            value = OutputRef(value["from_step"], value["output"])
        if isinstance(value, OutputRef):
            self._check_reference(index, skill, name, value)
            return value
        if spec.is_literal:
            try:
                return check_literal(spec, value)
            except TypeError as exc:
                raise EditorError(str(exc), step=index, skill=skill, parameter=name) from None
        if not isinstance(value, str):
            raise EditorError(
                f"expects an IRI of a {spec.type} (prefixed name or <full IRI>), got "
                f"{type(value).__name__} {short_repr(value)}",
                step=index,
                skill=skill,
                parameter=name,
            )
        if isinstance(value, Ref):
            return value
        try:
            return Ref(str(self.kb.iri(value)))
        except KBError as exc:
            raise EditorError(str(exc), step=index, skill=skill, parameter=name) from None

    def _check_reference(self, index: int, skill: str, name: str, ref: OutputRef) -> None:
        spec = self._declaration(skill, index).parameter(name)
        where = _Where(step=index, skill=skill, parameter=name)
        if isinstance(ref.step, bool) or not isinstance(ref.step, int):
            raise EditorError(
                f"from_step must be a step index, got {short_repr(ref.step)}", **where
            )
        if not 0 <= ref.step < index:
            raise EditorError(
                f"takes an output of step {ref.step}, which is not an earlier step "
                f"(earlier steps: {f'0..{index - 1}' if index else 'none'})",
                **where,
            )
        fitting = self._finder.references(self.steps[:index], spec)
        if ref not in fitting:
            producer = self.registry.get(self.steps[ref.step].skill)
            outputs = ", ".join(f"{o.name} ({o.type})" for o in producer.outputs) or "none"
            raise EditorError(
                f"output {ref.output!r} of step {ref.step} ({producer.name}) does not fit a "
                f"{spec.type}; that step's outputs: {outputs}",
                **where,
            )

    def _check_world(self, steps: Sequence[StepSpec], index: int, step: StepSpec) -> None:
        """Refuse IRI values not valid before step ``index`` and a step that does not fit.

        ``steps`` is the task with ``step`` at ``index`` (or about to be inserted there).
        """
        declaration = self._declaration(step.skill, index)
        missing = [
            p.name for p in declaration.parameters if p.required and p.name not in step.params
        ]
        if missing:
            raise EditorError(
                f"missing required parameter(s) {', '.join(missing)}; declared: "
                + ", ".join(f"{p.name} ({p.type})" for p in declaration.parameters),
                step=index,
                skill=step.skill,
            )
        if self._world.approximate(steps, index) is not None:
            return  # the world there is a guess: class membership is checked by validate()
        problem = self._world.trial(steps, index, step)
        if problem is not None:
            raise EditorError(
                f"the step does not fit the world before it: {problem}",
                step=index,
                skill=step.skill,
            )
        for name, value in step.params.items():
            if not isinstance(value, Ref):
                continue
            options = self._finder.options(steps, index, step, name)
            if value not in options.values:
                raise EditorError(
                    f"{self.show(value)} is not valid in the world before this step; "
                    + self._valid_list(options),
                    step=index,
                    skill=step.skill,
                    parameter=name,
                )

    def _valid_list(self, options: Options) -> str:
        shown = [self.show(v) for v in options.values[:SHOWN_VALUES]]
        more = len(options.values) - len(shown)
        refs = [self.show(r) for r in options.references]
        text = "valid values: " + (", ".join(shown) if shown else "none")
        if more > 0:
            text += f" … ({more} more; see `fof task options`)"
        if refs:
            text += "; or an earlier step's output: " + ", ".join(refs)
        return text

    # ------------------------------------------------------------------- edits

    def _commit(self, description: str, steps: Sequence[StepSpec], first: int) -> None:
        after = dataclasses.replace(self._task, steps=tuple(steps))
        self._do(Edit(description, self._task, after, first))
        self._redo.clear()

    def _do(self, edit: Edit) -> None:
        self._task = edit.after
        self._undo.append(edit)
        self._changed(edit.first)

    def _changed(self, first: int) -> None:
        self._world.invalidate(first)
        self._cache = {k: v for k, v in self._cache.items() if k[0] < first}

    def insert(
        self,
        index: int,
        skill: str,
        params: Mapping[str, Any] | None = None,
        *,
        label: str | None = None,
    ) -> int:
        """Insert a step of ``skill`` at ``index``; its values must be valid there.

        Output references of the steps after it are renumbered. Returns ``index``.
        """
        count = len(self.steps)
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index <= count:
            raise EditorError(
                f"a new step can go at 0..{count} (the task has {count} steps), not at {index}"
            )
        self._declaration(skill, index)
        values = {k: self._value(index, skill, k, v) for k, v in (params or {}).items()}
        step = StepSpec(skill, values, label)
        steps = self._reorder([*range(index), step, *range(index, count)])
        self._check_world(steps, index, step)
        self._commit(f"insert {skill} as step {index}", steps, index)
        return index

    def append(
        self, skill: str, params: Mapping[str, Any] | None = None, *, label: str | None = None
    ) -> int:
        """Append a step of ``skill``; returns its index (see :meth:`insert`)."""
        index = len(self.steps)
        self.insert(index, skill, params, label=label)
        self._undo[-1] = dataclasses.replace(
            self._undo[-1], description=f"append {skill} as step {index}"
        )
        return index

    def delete(self, index: int) -> StepSpec:
        """Delete step ``index``; refused while a later step takes one of its outputs."""
        step = self.step(index)
        order = [i for i in range(len(self.steps)) if i != index]
        steps = self._reorder(order)
        self._commit(f"delete step {index} ({step.skill})", steps, index)
        return step

    def move(self, index: int, to: int) -> None:
        """Move step ``index`` to position ``to`` (the others keep their order)."""
        step = self.step(index)
        count = len(self.steps)
        if isinstance(to, bool) or not isinstance(to, int) or not 0 <= to < count:
            raise EditorError(f"steps can move to 0..{count - 1}, not to {to}", step=index)
        if to == index:
            raise EditorError(f"step {index} is at {to} already; nothing to move", step=index)
        order = [i for i in range(count) if i != index]
        order.insert(to, index)
        self._commit(
            f"move step {index} ({step.skill}) to {to}", self._reorder(order), min(index, to)
        )

    def duplicate(self, index: int) -> int:
        """Insert a copy of step ``index`` after it; returns the copy's index."""
        step = self.step(index)
        count = len(self.steps)
        copy = dataclasses.replace(step)
        steps = self._reorder([*range(index + 1), copy, *range(index + 1, count)])
        self._commit(f"duplicate step {index} ({step.skill})", steps, index + 1)
        return index + 1

    def set_param(self, index: int, name: str, value: Any) -> None:
        """Set (``value`` not ``None``) or remove (``None``) a parameter of step ``index``.

        Refused with an :class:`EditorError` naming step, skill and parameter and
        listing the valid values when the value is not valid at that step.
        """
        step = self.step(index)
        spec = self._parameter(index, step.skill, name)
        params = dict(step.params)
        if value is None:
            if spec.required:
                raise EditorError(
                    "is required; it can be changed, not removed",
                    step=index,
                    skill=step.skill,
                    parameter=name,
                )
            if name not in params:
                raise EditorError("is not set", step=index, skill=step.skill, parameter=name)
            del params[name]
            description = f"unset {name} of step {index} ({step.skill})"
        else:
            params[name] = self._value(index, step.skill, name, value)
            description = f"set {name} of step {index} ({step.skill}) to {self.show(params[name])}"
        new = _edited(dataclasses.replace(step, params=params))
        if new == step:
            raise EditorError(
                f"is {self.show(params.get(name))} already; nothing to change",
                step=index,
                skill=step.skill,
                parameter=name,
            )
        steps = [*self.steps[:index], new, *self.steps[index + 1 :]]
        if value is not None:
            self._check_value(steps, index, new, name, step)
        self._commit(description, steps, index)

    def _check_value(
        self, steps: Sequence[StepSpec], index: int, new: StepSpec, name: str, old: StepSpec
    ) -> None:
        """The new value of ``name`` is valid at the step, and the step still fits (unless
        it did not fit before either: then the value is not to blame)."""
        value = new.params[name]
        if self._world.approximate(steps, index) is not None:
            return
        problem = self._world.trial(steps, index, new)
        if problem is not None and self._world.trial(self.steps, index, old) is None:
            options = self._finder.options(steps, index, new, name)
            raise EditorError(
                f"{self.show(value)} does not fit the world before this step: {problem}; "
                + self._valid_list(options),
                step=index,
                skill=new.skill,
                parameter=name,
            )
        if isinstance(value, Ref):
            options = self._finder.options(steps, index, new, name)
            if value not in options.values:
                raise EditorError(
                    f"{self.show(value)} is not valid in the world before this step; "
                    + self._valid_list(options),
                    step=index,
                    skill=new.skill,
                    parameter=name,
                )

    def set_label(self, index: int, label: str | None) -> None:
        """Give step ``index`` another human label (``None`` removes it)."""
        step = self.step(index)
        if label == step.label:
            raise EditorError(f"has the label {label!r} already", step=index, skill=step.skill)
        steps = [
            *self.steps[:index],
            dataclasses.replace(step, label=label),
            *self.steps[index + 1 :],
        ]
        self._commit(f"label step {index} ({step.skill}) {label!r}", steps, index)

    def relabel(self, index: int, skill: str, params: Mapping[str, Any] | None = None) -> None:
        """Replace the skill of step ``index`` by ``skill`` (e.g. a ranked alternative of a
        demonstrated step, :attr:`~fof_framework.tasks.DemonstrationOrigin.alternatives`).

        Parameters of the old skill that the new one declares with the same type are
        kept, the others dropped; ``params`` adds or overrides values. The result must be
        valid at the step, as for :meth:`insert`.
        """
        step = self.step(index)
        if skill == step.skill:
            raise EditorError(f"is a {skill} step already; nothing to relabel", step=index)
        declaration = self._declaration(skill, index)
        old = self.registry.get(step.skill)
        kept: dict[str, Any] = {}
        for spec in declaration.parameters:
            if spec.name in step.params:
                try:
                    if old.parameter(spec.name).type == spec.type:
                        kept[spec.name] = step.params[spec.name]
                except KeyError:
                    pass
        for name, value in (params or {}).items():
            kept[name] = self._value(index, skill, name, value)
        new = _edited(dataclasses.replace(step, skill=skill, params=kept))
        steps = [*self.steps[:index], new, *self.steps[index + 1 :]]
        for name, value in kept.items():
            if isinstance(value, OutputRef):
                self._check_reference(index, skill, name, value)
        self._check_wiring(steps, index + 1)  # later steps may take the old skill's outputs
        self._check_world(steps, index, new)
        self._commit(f"relabel step {index} from {step.skill} to {skill}", steps, index)

    def _check_wiring(self, steps: Sequence[StepSpec], start: int) -> None:
        """Every output reference of steps ``start``… names a fitting earlier output."""
        for j in range(start, len(steps)):
            step = steps[j]
            declaration = self.registry.get(step.skill)
            for name, value in step.params.items():
                if not isinstance(value, OutputRef):
                    continue
                spec = declaration.parameter(name)
                if value not in self._finder.references(steps[:j], spec):
                    producer = steps[value.step].skill if value.step < j else "?"
                    raise EditorError(
                        f"takes output {value.output!r} of step {value.step}, which a "
                        f"{producer} step does not give (as a {spec.type})",
                        step=j,
                        skill=step.skill,
                        parameter=name,
                    )

    def add_from_demonstration(
        self,
        demo: Any,
        *,
        file: str | None = None,
        index: int | None = None,
        position: int | None = None,
        whole_task: bool | None = None,
        skill: str | None = None,
    ) -> list[int]:
        """Insert the steps a demonstration gives (programming by demonstration, 8.1.1).

        A single-skill demonstration is segmented, recognised and parameterized by
        :func:`fof_framework.parameterization.steps_from_demonstration` (``skill``: the
        person's choice instead of the recognizer's), a whole task (``whole_task``;
        default: when the grasp status changes in it, :func:`~fof_framework.
        parameterization.is_whole_task`) by :func:`~fof_framework.parameterization.
        steps_from_sequence`, in the world before ``position`` (default: the end). The
        steps (each with its :class:`~fof_framework.tasks.DemonstrationOrigin` and ranked
        alternatives) are inserted there as one undoable edit. Output references among
        them are taken as relative to the first of them and renumbered. Returns the new
        steps' indices.

        Raises:
            EditorError: a bad position, or the demonstration does not parameterize (the
                message lists why for every skill tried); the task is unchanged.
        """
        from ..parameterization import (
            is_whole_task,
            steps_from_demonstration,
            steps_from_sequence,
        )
        from ..skill import ParameterizationError

        count = len(self.steps)
        at = count if position is None else position
        if isinstance(at, bool) or not isinstance(at, int) or not 0 <= at <= count:
            raise EditorError(
                f"demonstrated steps can go at 0..{count} (the task has {count} steps), not at {at}"
            )
        self._world.at(self.steps, at)
        sequence = is_whole_task(demo) if whole_task is None else whole_task
        if sequence and skill is not None:
            raise EditorError(
                f"a skill ({skill!r}) can be chosen for a single-skill demonstration only; "
                "this one is read as a whole task"
            )
        try:
            if sequence:
                found = steps_from_sequence(demo, self.kb, file=file, index=index)
            else:
                found = steps_from_demonstration(demo, self.kb, file=file, index=index, skill=skill)
        except ParameterizationError as exc:
            raise EditorError(str(exc)) from None
        new_steps = [_shifted(p.step, at) for p in found]
        if not new_steps:
            raise EditorError("the demonstration gave no steps")
        order: list[int | StepSpec] = [*range(at), *new_steps, *range(at, count)]
        steps = self._reorder(order)
        where = (
            f"{file}" + (f" #{index}" if index is not None else "") if file else "a demonstration"
        )
        self._commit(f"add {len(new_steps)} step(s) from {where} at {at}", steps, at)
        return list(range(at, at + len(new_steps)))

    def step(self, index: int) -> StepSpec:
        """Step ``index``; an :class:`EditorError` says which steps there are."""
        if (
            isinstance(index, bool)
            or not isinstance(index, int)
            or not 0 <= index < len(self.steps)
        ):
            raise EditorError(self._no_step(index))
        return self.steps[index]

    def _parameter(self, index: int, skill: str, name: str) -> Any:
        try:
            return self._declaration(skill, index).parameter(name)
        except KeyError as exc:
            raise EditorError(exc.args[0], step=index, skill=skill) from None

    def _reorder(self, order: Sequence[int | StepSpec]) -> list[StepSpec]:
        """The steps in a new order: ``order`` names old indices (an old step may appear
        twice: the second is a copy) or new steps. Output references are renumbered; one
        that would point at a later or deleted step refuses the edit. Relation-tree
        parents (:class:`~fof_framework.tasks.SkillRelation`) are renumbered too; a step
        whose parent is deleted hangs from its grandparent with the composed translation
        (the tree stays a tree), and a parent moved behind its child refuses the edit."""
        old = list(self.steps)
        position: dict[int, int] = {}
        for new_index, item in enumerate(order):
            if isinstance(item, int) and item not in position:
                position[item] = new_index
        result: list[StepSpec] = []
        for new_index, item in enumerate(order):
            if not isinstance(item, int):
                result.append(item)
                continue
            step = old[item]
            params = dict(step.params)
            for name, value in step.params.items():
                if not isinstance(value, OutputRef):
                    continue
                target = position.get(value.step)
                if target is None or target >= new_index:
                    why = "deleted" if target is None else f"at {target}, not before it"
                    raise EditorError(
                        f"takes output {value.output!r} of step {value.step}, which would be "
                        f"{why}; set the parameter to another value first",
                        step=item,
                        skill=step.skill,
                        parameter=name,
                    )
                params[name] = OutputRef(target, value.output)
            relation = _renumbered_relation(old, item, new_index, position, step.skill)
            if params != dict(step.params) or relation != step.relation:
                step = dataclasses.replace(step, params=params, relation=relation)
            result.append(step)
        for new_index, step in enumerate(result):  # new steps take earlier outputs only
            if isinstance(order[new_index], int):
                continue
            for name, value in step.params.items():
                if isinstance(value, OutputRef) and not 0 <= value.step < new_index:
                    raise EditorError(
                        f"takes an output of step {value.step}, which is not an earlier step",
                        step=new_index,
                        skill=step.skill,
                        parameter=name,
                    )
        return result

    # ------------------------------------------------------------------- undo

    @property
    def history(self) -> list[str]:
        """Descriptions of the edits that :meth:`undo` can take back, oldest first."""
        return [e.description for e in self._undo]

    def can_undo(self) -> bool:
        """Whether there is an edit to undo."""
        return bool(self._undo)

    def can_redo(self) -> bool:
        """Whether there is an undone edit to redo."""
        return bool(self._redo)

    def undo(self) -> str:
        """Take back the last edit; returns its description."""
        if not self._undo:
            raise EditorError("nothing to undo")
        edit = self._undo.pop()
        self._task = edit.before
        self._redo.append(edit)
        self._changed(edit.first)
        return edit.description

    def redo(self) -> str:
        """Do the last undone edit again; returns its description."""
        if not self._redo:
            raise EditorError("nothing to redo")
        self._do(self._redo.pop())
        return self._undo[-1].description

    # ------------------------------------------------------------- validation

    def validate(self, *, shacl: bool = False) -> Validation:
        """Check the whole task against the world, step by step.

        Every step is checked against its declaration and the KB's classes by
        :meth:`~fof_framework.kb.KnowledgeBase.add_task` (in a transaction rolled back),
        then against the world anticipated before it (its skill's
        :meth:`~fof_framework.skill.Skill.anticipate`). With ``shacl`` the KB holding the
        task is also validated against the SHACL shapes (``ontology/shapes/``; seconds).
        """
        problems: list[Problem] = []
        warnings: list[str] = []
        shacl_text = ""
        self._world.at(self.steps, 0)
        token = self.kb.begin()
        try:
            spec = self._unique_name(self._task)
            try:
                self.kb.add_task(spec, check_world=True)
            except KBError as exc:
                problems.append(self._problem_of(str(exc).replace(spec.name, self._task.name)))
            else:
                if shacl:
                    report = self.kb.validate()
                    if not report.conforms:
                        shacl_text = str(report)
        finally:
            self.kb.rollback(token)
        seen: set[str] = set()
        for i, step in enumerate(self.steps):
            applied = self._world.step(self.steps, i)
            approximate = self._world.approximate(self.steps, i)
            if applied.error is not None and approximate is None:
                problems.append(Problem(i, step.skill, None, applied.error))
            if approximate is not None and approximate not in seen:
                seen.add(approximate)
                warnings.append(f"from step {i} on the check is approximate: {approximate}")
        return Validation(tuple(problems), tuple(warnings), shacl_text)

    def _unique_name(self, spec: TaskSpec) -> TaskSpec:
        """The task under a name no task of the KB has (the KB may hold this task)."""
        from ..kb.taskfiles import task_iri_of

        taken = set(self.kb.tasks())
        candidate, n = spec, 0
        while task_iri_of(candidate) in taken:
            n += 1
            candidate = dataclasses.replace(spec, name=f"{spec.name}-check{n}")
        return candidate

    def _problem_of(self, message: str) -> Problem:
        # "task 'x', step 3: skill 'pick': parameter 'object' = vw:box is not a fof:Design"
        match = re.search(r"step (\d+): (?:skill '([^']+)': )?(?:parameter '([^']+)')?", message)
        if match:
            index = int(match.group(1))
            skill = match.group(2) or (self.steps[index].skill if index < len(self.steps) else "")
            text = message.split(f"step {index}: ", 1)[-1]
            return Problem(index, skill, match.group(3), text)
        return Problem(None, "", None, message)

    # ------------------------------------------------------------------ saving

    def to_yaml(self) -> str:
        """The task's YAML form (:func:`fof_framework.tasks.task_to_yaml`)."""
        from ..tasks import task_to_yaml

        return task_to_yaml(self._task)

    def save(self, path: str | os.PathLike[str] | None = None, **write: Any) -> Path:
        """Write the task atomically, as YAML or TTL by the extension (``fof task convert``).

        A relative workcell path is rewritten for the new location. ``write`` goes to
        :func:`~fof_framework.files.atomic_write_text` (e.g. ``unchanged_since``).
        """
        from ..files import atomic_write_text
        from ..kb import KnowledgeBase
        from ..kb.taskfiles import is_yaml, rebase_workcell, task_text

        target = Path(path) if path is not None else self.path
        if target is None:
            raise EditorError("the task was not read from a file; give a path to save it to")
        spec = self._task
        if self.path is not None:
            spec = rebase_workcell(spec, self.path, target)
        kb = None if is_yaml(target) else KnowledgeBase(skills=self.registry)
        atomic_write_text(target, task_text(spec, target, kb), **write)
        return target


class _Where(TypedDict):
    step: int
    skill: str
    parameter: str


def _frozen(params: Mapping[str, Any]) -> tuple[tuple[str, Any], ...]:
    return tuple(sorted(params.items()))


def _edited(step: StepSpec) -> StepSpec:
    """The step, its demonstration origin (if any) marked as edited by a person."""
    if step.origin is None or step.origin.edited:
        return step
    return dataclasses.replace(step, origin=dataclasses.replace(step.origin, edited=True))


def _renumbered_relation(
    old: Sequence[StepSpec], item: int, new_index: int, position: Mapping[int, int], skill: str
) -> SkillRelation | None:
    """Old step ``item``'s relation in the new order (see :meth:`TaskEditor._reorder`)."""
    relation = old[item].relation
    if relation is None or relation.parent is None:
        return relation
    translation = relation.translation
    parent: int | None = relation.parent
    while parent is not None and parent not in position:  # deleted: compose with its edge
        edge = old[parent].relation
        if edge is None:
            break
        translation = (
            translation[0] + edge.translation[0],
            translation[1] + edge.translation[1],
            translation[2] + edge.translation[2],
        )
        parent = edge.parent
    if parent is not None and parent not in position:
        raise EditorError(
            f"hangs from step {relation.parent} in the relation tree, which would be deleted "
            "and has no relation to hand the step on to",
            step=item,
            skill=skill,
        )
    target = None if parent is None else position[parent]
    if target is not None and target >= new_index:
        raise EditorError(
            f"hangs from step {relation.parent} in the relation tree, which would be at "
            f"{target}, not before it (a parent precedes its child, thesis Eq. 6.4)",
            step=item,
            skill=skill,
        )
    return SkillRelation(target, translation)


def _shifted(step: StepSpec, offset: int) -> StepSpec:
    """A step whose output references and relation parent count from ``offset``."""
    if not offset:
        return step
    params = {
        k: OutputRef(v.step + offset, v.output) if isinstance(v, OutputRef) else v
        for k, v in step.params.items()
    }
    relation = None if step.relation is None else step.relation.moved(offset)
    return dataclasses.replace(step, params=params, relation=relation)


__all__ = ["Edit", "EditorError", "Problem", "TaskEditor", "Validation"]
