"""RDF form of tasks recognized in whole-task demonstrations and of their undoable edits
(thesis ch. 5, Fig. 5.4; issue 12, "Results become a task in the KB").

The sequence recognizer turns a whole-task demonstration into an ordered list of skills
(:class:`~fof_framework.recognition.sequence.result.RecognizedSkill`: samples
``[start, end)``, a label of :data:`~fof_framework.demo.io.SEQUENCE_LABELS`, decision
scores, a consolidation state). Here that list becomes a task of the KB:

* a ``fof:RecognizedTask`` (also a ``fof:Task``, ``task:<name>#task``) with
  ``fof:fromDemonstration`` its ``fof:Demonstration`` (data file, index, number of
  samples, sample rate and ``fof:dataSha256``, the SHA-256 of the data file);
* its steps (``fof:hasStep``, ordered by ``fof:stepIndex`` as in every task) are
  ``fof:RecognizedSkillInstance`` s, each with ``fof:skillType`` (the skill class of its
  label, :data:`SEQUENCE_SKILLS`), ``fof:consolidationState``, ``fof:editedByUser``,
  ``fof:fromDemonstration`` (the task's demonstration) and ``fof:demonstratedBy`` its
  ``fof:Segment`` (``fof:startSample`` inclusive, ``fof:endSample`` exclusive) with the
  decision scores as ``fof:SkillScore`` s (skill, score, rank 1 = best) as in
  :mod:`.recognition`;
* every edit is a ``fof:SequenceEdit`` of the task (``fof:hasEdit``; ``fof:editIndex``,
  ``fof:editKind``, ``fof:editTime``, ``rdfs:label`` saying what it did,
  ``fof:skillsBefore`` / ``fof:skillsAfter`` and ``fof:undone``).

The segments tile the demonstration: the first starts at sample 0, each next one where
the one before it ends, the last ends at ``fof:numSamples``. ``ontology/shapes/
sequences.ttl`` states all of it; every write is checked against the shapes (SHACL of the
task's own triples, :meth:`RecognizedTasks.validate_recognized_task`) and undone when it
does not conform.

Design decisions:

* **Not yet parameterized.** A recognized step knows its skill type and segment but has
  no parameters (θ = f(X) is the parameterization's job, thesis 8.1.1). Typed by its
  skill class (``a fof:PressSkill``), ``fofsh:SkillInstanceShape`` would demand the type's
  required parameters. So the step is an instance of ``fof:RecognizedSkillInstance``
  (a subclass of ``fof:Skill``: a task step like any other) and its type is the annotation
  ``fof:skillType``. Parameterizing adds ``rdf:type <skill type>`` and the
  ``fof:hasParameter`` values to the *same* individual: it is then an executable step
  (the ``task_steps`` query finds it by its type) and ``fofsh:SkillInstanceShape`` checks
  its parameters; ``fofsh:RecognizedSkillInstanceShape`` checks that the type is the
  recognized one. Edits are for before that: they refuse a task with a parameterized step.
* **Segments are not the demonstration's fof:hasSegment.** Those are the contact segments
  of the per-segment recognition (thesis 4.2.5), which must not overlap; several
  recognized tasks of one demonstration (a re-run, another model) each have their own
  tiling. The step's segment hangs off the step (``fof:demonstratedBy``) and the step
  names its demonstration itself.
* **History as snapshots in the KB.** An edit stores the task's whole skill list before
  and after it as compact JSON text (``[{"start", "end", "label", "scores", "state",
  "edited"}, …]``, sorted keys). A list of tens of skills is a few kilobytes, undo and
  redo are one rewrite of the steps, and the history lives in the KB file, so that
  ``fof sequence undo`` works in a later process. Undo takes back the latest edit in
  force and marks it ``fof:undone``; redo re-applies the earliest undone one; a new edit
  discards the undone ones (a linear history). Undo and redo refuse when the task no
  longer holds the skills the edit left (it was changed outside the history).
* **Edited skills.** A person's edit is final, like consolidation: an edited skill has
  state ``consolidated`` and ``fof:editedByUser true``. A relabel keeps the scores; an
  edit that changes a skill's bounds (delete, merge, split) drops them, since they were
  the classifier's for the old bounds.
* **Delete.** The deleted skill's samples go to its previous neighbour (``into="next"``:
  the next one); the first skill's go to the next one and the last's to the previous
  one, whichever was asked. The only skill of a task cannot be deleted.

IRIs derive from the task IRI: step ``i`` is ``task:<name>#step<i>`` (as in every task),
its segment ``…#step<i>_segment``, its score of rank ``r`` ``…#step<i>_segment_score_<r>``,
edit ``k`` ``…#edit<k>``, and a demonstration the caller does not name
``…#demonstration``. Steps are rewritten on every edit, so their IRIs follow the index.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from functools import lru_cache
from numbers import Integral, Real
from types import MappingProxyType
from typing import Any, Literal, NamedTuple

from rdflib import Graph, URIRef
from rdflib import Literal as RDFLiteral
from rdflib.term import Node

from ..constants import SAMPLE_RATE
from ..demo.io import SEQUENCE_SKILLS
from .backend import Pattern, Triple
from .core import KBCore
from .errors import InvalidWorldError, KBError, SequenceError, UnknownEntityError
from .library import _step_iri, task_iri, task_name
from .namespaces import FOF, OWL, RDF, RDFS
from .recognition import (
    RecognitionResults,
    _skill_name,
    demonstration_triples,
    score_triples,
    skill_types,
)
from .recognition import _integer as _integer_property

__all__ = [
    "CONSOLIDATION_STATES",
    "EDIT_KINDS",
    "SEQUENCE_SKILLS",
    "RecognizedStep",
    "RecognizedTaskInfo",
    "RecognizedTasks",
    "SequenceEdit",
    "canonical_label",
]

_LABEL_OF_SKILL: Mapping[str, str] = MappingProxyType({v: k for k, v in SEQUENCE_SKILLS.items()})
assert len(_LABEL_OF_SKILL) == len(SEQUENCE_SKILLS), "SEQUENCE_SKILLS must be one-to-one"

ConsolidationState = Literal["preliminary", "symbolic", "consolidated"]
CONSOLIDATION_STATES: tuple[ConsolidationState, ...] = ("preliminary", "symbolic", "consolidated")
"""The states of Fig. 5.4 (those of :mod:`fof_framework.recognition.sequence.result`):
preliminary (the window classifier's label while a contact runs), symbolic (ended by the
symbolic recognition), consolidated (the combined recognition has run over it)."""

EditKind = Literal["relabel", "delete", "merge", "split"]
EDIT_KINDS: tuple[EditKind, ...] = ("relabel", "delete", "merge", "split")
"""The edits of a recognized task (``fof:editKind``)."""

_SHA256 = re.compile(r"^[0-9a-fA-F]{64}$")
_SHAPES_FILES = ("recognition.ttl", "sequences.ttl", "skills.ttl", "tasks.ttl")
"""The shapes a recognized task's triples can meet (the spatial, object and storage
shapes target nothing of it)."""


# ---------------------------------------------------------------------- records


@dataclass(frozen=True)
class RecognizedStep:
    """One recognized skill of a task as the KB holds it.

    Attributes:
        index: position in the task (``fof:stepIndex``).
        start: first sample (inclusive).
        end: last sample (exclusive).
        label: sequence label (``move``, ``press``, ``peg_in_hole`` …).
        skill: the library skill of the label (:data:`SEQUENCE_SKILLS`).
        scores: decision score per sequence label (or skill name, for a skill outside the
            sequence vocabulary); empty when the label came without scores or an edit
            changed the bounds.
        state: consolidation state (:data:`CONSOLIDATION_STATES`).
        edited: whether a person relabelled it or changed its bounds.
        iri: the ``fof:RecognizedSkillInstance`` (where parameters will attach).
        segment: its ``fof:Segment``.
    """

    index: int
    start: int
    end: int
    label: str
    skill: str
    scores: Mapping[str, float]
    state: str
    edited: bool
    iri: URIRef
    segment: URIRef

    def __len__(self) -> int:
        return self.end - self.start

    @property
    def best(self) -> tuple[str, float] | None:
        """The best-scoring label and its score (``None`` without scores)."""
        if not self.scores:
            return None
        return max(self.scores.items(), key=lambda item: (item[1], item[0]))

    def to_dict(self) -> dict[str, Any]:
        """JSON form; ``start``, ``end``, ``label``, ``scores`` and ``state`` as in
        ``RecognizedSkill.to_dict`` (so ``RecognizedSkill.from_dict`` reads it)."""
        return {
            "index": self.index,
            "start": self.start,
            "end": self.end,
            "label": self.label,
            "skill": self.skill,
            "scores": dict(self.scores),
            "state": self.state,
            "edited": self.edited,
            "iri": str(self.iri),
        }


@dataclass(frozen=True)
class SequenceEdit:
    """One edit of a recognized task's history.

    Attributes:
        index: position in the history (``fof:editIndex``, 0 first).
        kind: ``relabel``, ``delete``, ``merge`` or ``split``.
        description: what it did, e.g. ``"relabel skill 2 from press to slide"``.
        undone: whether it was undone.
        time: when it was made (ISO 8601, UTC), if recorded.
        iri: the ``fof:SequenceEdit``.
    """

    index: int
    kind: str
    description: str
    undone: bool
    time: str | None
    iri: URIRef

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {
            "index": self.index,
            "kind": self.kind,
            "description": self.description,
            "undone": self.undone,
            "time": self.time,
            "iri": str(self.iri),
        }


@dataclass(frozen=True)
class RecognizedTaskInfo:
    """A recognized task and its demonstration.

    Attributes:
        iri: the ``fof:RecognizedTask``.
        name: task name (the local part of ``task:<name>#task``).
        label: its ``rdfs:label``, if any.
        demonstration: the ``fof:Demonstration``.
        data_file: the demonstration's data file.
        data_sha256: SHA-256 of the data file.
        demo_index: index of the demonstration in the file.
        num_samples: samples N of the demonstration.
        sample_rate: samples per second.
        steps: number of recognized skills.
        edits: number of edits in force (that undo can take back).
        undone: number of undone edits (that redo can re-apply).
    """

    iri: URIRef
    name: str
    label: str | None
    demonstration: URIRef
    data_file: str
    data_sha256: str | None
    demo_index: int
    num_samples: int
    sample_rate: float
    steps: int
    edits: int
    undone: int

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {
            "iri": str(self.iri),
            "name": self.name,
            "label": self.label,
            "demonstration": str(self.demonstration),
            "data_file": self.data_file,
            "data_sha256": self.data_sha256,
            "demo_index": self.demo_index,
            "num_samples": self.num_samples,
            "sample_rate": self.sample_rate,
            "steps": self.steps,
            "edits": self.edits,
            "undone": self.undone,
        }


class _Skill(NamedTuple):
    """A skill of the record: what the edits work on and the history stores."""

    start: int
    end: int
    label: str
    scores: tuple[tuple[str, float], ...] = ()  # sorted by key
    state: str = "consolidated"
    edited: bool = False

    def edited_as(self, start: int, end: int, label: str, *, keep_scores: bool) -> _Skill:
        """This skill after a person's edit (consolidated and marked edited)."""
        scores = self.scores if keep_scores else ()
        return _Skill(start, end, label, scores, "consolidated", True)


@dataclass(frozen=True)
class _Edit:
    """An edit as computed from the skills before it."""

    kind: EditKind
    description: str
    after: tuple[_Skill, ...]
    before: tuple[_Skill, ...] = ()


# ---------------------------------------------------------------------- input checks


def canonical_label(label: str, where: str = "") -> str:
    """The sequence label of ``label``: a sequence label itself, or the library skill it
    maps to (``"insert"`` → ``"peg_in_hole"``).

    Raises:
        SequenceError: any other name (the message lists the vocabulary).
    """
    if isinstance(label, str):
        if label in SEQUENCE_SKILLS:
            return label
        if label in _LABEL_OF_SKILL:
            return _LABEL_OF_SKILL[label]
    prefix = f"{where}: " if where else ""
    raise SequenceError(
        f"{prefix}unknown skill label {label!r}; expected one of the sequence labels "
        f"{', '.join(SEQUENCE_SKILLS)} (or the skills they stand for: "
        f"{', '.join(f'{k} = {v}' for k, v in SEQUENCE_SKILLS.items() if k != v)})"
    )


def _integer(value: Any, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise SequenceError(f"{what} must be an integer, got {value!r}")
    return int(value)


def _get(item: Any, key: str, default: Any, what: str) -> Any:
    value = item.get(key, default) if isinstance(item, Mapping) else getattr(item, key, default)
    if value is _MISSING:
        raise SequenceError(f"{what} has no {key!r}")
    return value


_MISSING = object()


def _as_skill(item: Any, what: str) -> _Skill:
    """A recognized skill (a ``RecognizedSkill``, or a mapping of its ``to_dict`` form)."""
    start = _integer(_get(item, "start", _MISSING, what), f"{what}: start")
    end = _integer(_get(item, "end", _MISSING, what), f"{what}: end")
    if not 0 <= start < end:
        raise SequenceError(f"{what}: samples [{start}, {end}) must satisfy 0 <= start < end")
    label = canonical_label(_get(item, "label", _MISSING, what), what)
    state = _get(item, "state", "consolidated", what)
    if state not in CONSOLIDATION_STATES:
        raise SequenceError(
            f"{what}: consolidation state {state!r}; expected one of "
            f"{', '.join(CONSOLIDATION_STATES)}"
        )
    raw_scores = _get(item, "scores", None, what) or {}
    if not isinstance(raw_scores, Mapping):
        raise SequenceError(f"{what}: scores must map labels to numbers, got {raw_scores!r}")
    scores: dict[str, float] = {}
    for key, value in raw_scores.items():
        if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
            raise SequenceError(f"{what}: the score of {key!r} is not a finite number: {value!r}")
        name = _LABEL_OF_SKILL.get(key, key) if isinstance(key, str) else key
        if name in scores:
            raise SequenceError(f"{what}: {key!r} is scored twice")
        scores[str(name)] = float(value)
    edited = _get(item, "edited", False, what)
    return _Skill(start, end, label, tuple(sorted(scores.items())), state, bool(edited))


def _check_tiling(skills: Sequence[_Skill], num_samples: int, where: str) -> None:
    """The skills cover samples 0..num_samples in order, without gaps or overlaps."""
    if not skills:
        raise SequenceError(f"{where}: a recognized task needs at least one skill")
    expected = 0
    for number, skill in enumerate(skills):
        if skill.start != expected:
            before = "the demonstration starts" if number == 0 else f"skill {number - 1} ends"
            kind = "a gap" if skill.start > expected else "an overlap"
            raise SequenceError(
                f"{where}: skill {number} ({skill.label}) starts at sample {skill.start}, but "
                f"{before} at sample {expected} ({kind}); the skills must tile the "
                f"demonstration's samples 0..{num_samples} without gaps or overlaps"
            )
        expected = skill.end
    if expected != num_samples:
        raise SequenceError(
            f"{where}: the last skill ({len(skills) - 1}, {skills[-1].label}) ends at sample "
            f"{expected}, but the demonstration has {num_samples} samples; the skills must "
            f"tile its samples 0..{num_samples}"
        )


def _check_index(skills: Sequence[_Skill], index: Any, where: str) -> int:
    number = _integer(index, f"{where}: the skill index")
    if not 0 <= number < len(skills):
        raise SequenceError(
            f"{where}: there is no skill {number}; the task has {len(skills)} "
            f"skill(s), indices 0..{len(skills) - 1}"
        )
    return number


def _same_skills(a: Sequence[_Skill], b: Sequence[_Skill]) -> bool:
    """Equal records; scores equal to 1e-6 relative (a file written by another Turtle
    serializer may round the doubles to six digits, as rdflib's plain one does)."""
    if len(a) != len(b):
        return False
    for x, y in zip(a, b, strict=True):
        if x._replace(scores=()) != y._replace(scores=()):
            return False
        if [k for k, _ in x.scores] != [k for k, _ in y.scores]:
            return False
        for (_, u), (_, v) in zip(x.scores, y.scores, strict=True):
            if not math.isclose(u, v, rel_tol=1e-6, abs_tol=1e-12):
                return False
    return True


def _bounds(skill: _Skill) -> str:
    return f"{skill.label} [{skill.start}, {skill.end})"


# ---------------------------------------------------------------------- edits (pure)


def relabel(skills: Sequence[_Skill], index: int, label: str, where: str) -> _Edit:
    """Skill ``index`` labelled ``label`` (its scores kept)."""
    i = _check_index(skills, index, where)
    new_label = canonical_label(label, f"{where}, skill {i}")
    old = skills[i]
    if new_label == old.label:
        raise SequenceError(f"{where}, skill {i}: is {old.label} already; nothing to relabel")
    after = list(skills)
    after[i] = old.edited_as(old.start, old.end, new_label, keep_scores=True)
    return _Edit("relabel", f"relabel skill {i} from {old.label} to {new_label}", tuple(after))


def delete(
    skills: Sequence[_Skill], index: int, into: Literal["previous", "next"], where: str
) -> _Edit:
    """Skill ``index`` removed; its samples go to the previous (or next) skill."""
    i = _check_index(skills, index, where)
    if into not in ("previous", "next"):
        raise SequenceError(f"{where}: into must be 'previous' or 'next', got {into!r}")
    if len(skills) == 1:
        raise SequenceError(
            f"{where}, skill 0: is the task's only skill; a recognized task needs at least one"
        )
    target = i - 1 if (into == "previous" and i > 0) or i == len(skills) - 1 else i + 1
    old, taker = skills[i], skills[target]
    grown = taker.edited_as(
        min(old.start, taker.start), max(old.end, taker.end), taker.label, keep_scores=False
    )
    after = [s for number, s in enumerate(skills) if number not in (i, target)]
    after.insert(min(i, target), grown)
    return _Edit(
        "delete",
        f"delete skill {i} ({_bounds(old)}); skill {target} ({taker.label}) takes its samples",
        tuple(after),
    )


def merge(skills: Sequence[_Skill], index: int, label: str | None, where: str) -> _Edit:
    """Skills ``index`` and ``index + 1`` as one (the first one's label unless given)."""
    i = _check_index(skills, index, where)
    if i == len(skills) - 1:
        raise SequenceError(
            f"{where}, skill {i}: is the last skill; merge joins skill INDEX with INDEX + 1, "
            f"so INDEX must be 0..{len(skills) - 2}"
        )
    first, second = skills[i], skills[i + 1]
    new_label = first.label if label is None else canonical_label(label, f"{where}, skill {i}")
    joined = first.edited_as(first.start, second.end, new_label, keep_scores=False)
    after = (*skills[:i], joined, *skills[i + 2 :])
    return _Edit(
        "merge",
        f"merge skills {i} ({_bounds(first)}) and {i + 1} ({_bounds(second)}) into "
        f"{_bounds(joined)}",
        after,
    )


def split(
    skills: Sequence[_Skill], index: int, at_sample: int, label: str | None, where: str
) -> _Edit:
    """Skill ``index`` cut at ``at_sample``; the second part is ``label`` (default: the same)."""
    i = _check_index(skills, index, where)
    old = skills[i]
    at = _integer(at_sample, f"{where}, skill {i}: the split sample")
    if not old.start < at < old.end:
        raise SequenceError(
            f"{where}, skill {i}: cannot split {_bounds(old)} at sample {at}; the split "
            f"sample must lie strictly inside, {old.start + 1}..{old.end - 1}"
            if old.end - old.start > 1
            else f"{where}, skill {i}: {_bounds(old)} is one sample long; it cannot be split"
        )
    second_label = old.label if label is None else canonical_label(label, f"{where}, skill {i}")
    first = old.edited_as(old.start, at, old.label, keep_scores=False)
    second = old.edited_as(at, old.end, second_label, keep_scores=False)
    after = (*skills[:i], first, second, *skills[i + 1 :])
    return _Edit(
        "split",
        f"split skill {i} ({_bounds(old)}) at sample {at} into {_bounds(first)} and "
        f"{_bounds(second)}",
        after,
    )


# ---------------------------------------------------------------------- JSON snapshots


def _to_json(skills: Sequence[_Skill]) -> str:
    return json.dumps(
        [
            {
                "start": s.start,
                "end": s.end,
                "label": s.label,
                "scores": dict(s.scores),
                "state": s.state,
                "edited": s.edited,
            }
            for s in skills
        ],
        sort_keys=True,
        separators=(",", ":"),
    )


def _from_json(text: str, where: str) -> tuple[_Skill, ...]:
    try:
        items = json.loads(text)
        if not isinstance(items, list):
            raise TypeError("not a list")
        return tuple(_as_skill(item, f"{where}, skill {n}") for n, item in enumerate(items))
    except (ValueError, TypeError, KeyError, AttributeError) as exc:
        raise KBError(f"{where}: the stored skills are not readable: {exc}") from None


# ---------------------------------------------------------------------- the mixin


def _local(task: URIRef, local: str) -> URIRef:
    """``<task base>#<local>`` (``<task>/<local>`` for a task IRI without a fragment)."""
    base = str(task)
    if "#" in base:
        return URIRef(base.split("#", 1)[0] + f"#{local}")
    return URIRef(f"{base}/{local}")


def _superclasses(kb: KBCore, classes: set[Node]) -> set[Node]:
    """``rdfs:subClassOf*`` of ``classes`` (included)."""
    found = set(classes)
    frontier = list(classes)
    while frontier:
        for _, _, parent in kb.backend.triples((frontier.pop(), RDFS.subClassOf, None)):
            if parent not in found:
                found.add(parent)
                frontier.append(parent)
    return found


@lru_cache(maxsize=1)
def _task_shapes() -> Graph:
    """The shapes a recognized task is validated against (parsed once; read-only)."""
    from .. import resources
    from .validation import load_shapes

    return load_shapes([p for p in resources.shapes_files() if p.name in _SHAPES_FILES])


class RecognizedTasks(RecognitionResults):
    """Tasks recognized in whole-task demonstrations and their undoable edits (issue 12;
    part of :class:`~fof_framework.kb.KnowledgeBase`). See :mod:`fof_framework.kb.sequence`.

    Builds on :class:`~fof_framework.kb.recognition.RecognitionResults`: the demonstration,
    segments and skill scores are those of the per-segment recognition."""

    # ------------------------------------------------------------------ helpers

    def _recognized_task(self, task: str | URIRef) -> URIRef:
        """The IRI of a recognized task given by name (``stamping``) or IRI."""
        if isinstance(task, URIRef):
            iri = task
        elif isinstance(task, str) and ":" not in task and "<" not in task:
            iri = task_iri(task)
        else:
            iri = self.iri(task)
        if not self.is_instance(iri, FOF.RecognizedTask):
            known = ", ".join(task_name(t) for t in self.recognized_tasks()) or "(none)"
            raise UnknownEntityError(
                f"no recognized task {task_name(iri)!r} ({self.qname(iri)}) in the KB; "
                f"recognized tasks: {known}"
            )
        return iri

    def _where(self, task: URIRef) -> str:
        return f"task {task_name(task)!r}"

    def _label_of(self, cls: Node | None, owner: Node) -> tuple[str, str]:
        """``(sequence label, skill name)`` of a step's skill type."""
        name = _skill_name(self, cls)
        if name is None or name not in _LABEL_OF_SKILL:
            raise KBError(
                f"{self.qname(owner)}: fof:skillType {self.qname(cls) or '(none)'} is not a "
                f"skill of the sequence vocabulary ({', '.join(SEQUENCE_SKILLS.values())})"
            )
        return _LABEL_OF_SKILL[name], name

    def _int(self, subject: Node, prop: URIRef) -> int:
        """An integer property; missing or not an integer is a :class:`KBError`."""
        return _integer_property(self, subject, prop)

    def _steps(self, task: URIRef) -> list[Node]:
        return [s for _, _, s in self.backend.triples((task, FOF.hasStep, None))]

    def _record_triples(
        self, task: URIRef, demo: URIRef, skills: Sequence[_Skill], where: str
    ) -> list[Triple]:
        """Triples of the steps, segments and scores of ``skills``."""
        types = skill_types(self)
        name = task_name(task)
        triples: list[Triple] = []
        for index, skill in enumerate(skills):
            skill_class = types.get(SEQUENCE_SKILLS[skill.label])
            if skill_class is None:
                raise SequenceError(
                    f"{where}, skill {index}: the KB has no skill "
                    f"{SEQUENCE_SKILLS[skill.label]!r} for the label {skill.label!r}"
                )
            step = _step_iri(task, index)
            segment = URIRef(f"{step}_segment")
            triples += [
                (task, FOF.hasStep, step),
                (step, RDF.type, FOF.RecognizedSkillInstance),
                (step, RDF.type, OWL.NamedIndividual),
                (step, FOF.stepIndex, RDFLiteral(index)),
                (step, FOF.skillType, skill_class),
                (step, FOF.consolidationState, RDFLiteral(skill.state)),
                (step, FOF.editedByUser, RDFLiteral(skill.edited)),
                (step, FOF.fromDemonstration, demo),
                (step, FOF.demonstratedBy, segment),
                (segment, RDF.type, FOF.Segment),
                (segment, RDFS.label, RDFLiteral(f"{_bounds(skill)} of task {name}")),
                (segment, FOF.startSample, RDFLiteral(skill.start)),
                (segment, FOF.endSample, RDFLiteral(skill.end)),
            ]
            ranked = sorted(skill.scores, key=lambda item: (-item[1], item[0]))
            for rank, (key, value) in enumerate(ranked, start=1):
                scored = types.get(SEQUENCE_SKILLS.get(key, key))
                if scored is None:
                    raise SequenceError(
                        f"{where}, skill {index}: the score of {key!r} is for no skill type of "
                        f"the KB; expected a sequence label ({', '.join(SEQUENCE_SKILLS)}) or a "
                        "skill name"
                    )
                triples += score_triples(segment, rank, scored, value)
        return triples

    def _record_patterns(self, task: URIRef) -> list[Pattern]:
        """Patterns removing the task's steps with their segments and scores."""
        patterns: list[Pattern] = [(task, FOF.hasStep, None)]
        for step in self._steps(task):
            patterns.append((step, None, None))
            for _, _, segment in self.backend.triples((step, FOF.demonstratedBy, None)):
                patterns.append((segment, None, None))
                for _, _, score in self.backend.triples((segment, FOF.hasScore, None)):
                    patterns.append((score, None, None))
        return patterns

    def _read_steps(self, task: URIRef) -> list[RecognizedStep]:
        steps = []
        for step in self._steps(task):
            if not isinstance(step, URIRef):
                raise KBError(f"{self.qname(task)} has a step that is not an IRI: {step!r}")
            segment = self.backend.value(step, FOF.demonstratedBy)
            if not isinstance(segment, URIRef):
                raise KBError(f"{self.qname(step)} lacks fof:demonstratedBy (its segment)")
            label, skill = self._label_of(self.backend.value(step, FOF.skillType), step)
            scores: dict[str, float] = {}
            for _, _, node in self.backend.triples((segment, FOF.hasScore, None)):
                name = _skill_name(self, self.backend.value(node, FOF.forSkill)) or ""
                scores[_LABEL_OF_SKILL.get(name, name)] = self._number(
                    node, FOF.score, owner=segment
                )
            state = self.backend.value(step, FOF.consolidationState)
            edited = self.backend.value(step, FOF.editedByUser)
            steps.append(
                RecognizedStep(
                    index=self._int(step, FOF.stepIndex),
                    start=self._int(segment, FOF.startSample),
                    end=self._int(segment, FOF.endSample),
                    label=label,
                    skill=skill,
                    scores=MappingProxyType(dict(sorted(scores.items()))),
                    state=str(state) if state is not None else "",
                    edited=isinstance(edited, RDFLiteral) and edited.toPython() is True,
                    iri=step,
                    segment=segment,
                )
            )
        steps.sort(key=lambda s: (s.index, str(s.iri)))
        if [s.index for s in steps] != list(range(len(steps))):
            raise KBError(
                f"{self.qname(task)}: step indices {[s.index for s in steps]} are not 0..n-1"
            )
        return steps

    def _edits(self, task: URIRef) -> list[tuple[SequenceEdit, Node]]:
        """The task's edits in history order, each with its node."""
        edits = []
        for _, _, node in self.backend.triples((task, FOF.hasEdit, None)):
            if not isinstance(node, URIRef):
                raise KBError(f"{self.qname(task)} has an edit that is not an IRI: {node!r}")
            undone = self.backend.value(node, FOF.undone)
            time = self.backend.value(node, FOF.editTime)
            edits.append(
                (
                    SequenceEdit(
                        index=self._int(node, FOF.editIndex),
                        kind=str(self.backend.value(node, FOF.editKind) or ""),
                        description=self.label(node) or "",
                        undone=isinstance(undone, RDFLiteral) and undone.toPython() is True,
                        time=None if time is None else str(time),
                        iri=node,
                    ),
                    node,
                )
            )
        return sorted(edits, key=lambda item: item[0].index)

    def _snapshot(self, edit: Node, prop: URIRef) -> tuple[_Skill, ...]:
        text = self.backend.value(edit, prop)
        if text is None:
            raise KBError(f"{self.qname(edit)} lacks {self.qname(prop)}")
        return _from_json(str(text), f"{self.qname(edit)} {self.qname(prop)}")

    def _demonstration(self, task: URIRef) -> URIRef:
        demo = self.backend.value(task, FOF.fromDemonstration)
        if not isinstance(demo, URIRef):
            raise KBError(f"{self.qname(task)} lacks fof:fromDemonstration")
        return demo

    def _editable(self, task: URIRef) -> tuple[tuple[_Skill, ...], str]:
        """The task's skills and its name for messages; refuses a parameterized task."""
        where = self._where(task)
        steps = self._read_steps(task)
        for step in steps:
            typed = any(
                self.backend.value(cls, FOF.skillName) is not None for cls in self.types(step.iri)
            )
            if typed or self.backend.value(step.iri, FOF.hasParameter) is not None:
                raise SequenceError(
                    f"{where}, skill {step.index}: {self.qname(step.iri)} is parameterized "
                    "already; a recognized task is edited before its skills are parameterized"
                )
        skills = tuple(
            _Skill(s.start, s.end, s.label, tuple(s.scores.items()), s.state, s.edited)
            for s in steps
        )
        return skills, where

    def _task_triples(self, task: URIRef) -> Iterator[Triple]:
        """What :meth:`validate_recognized_task` validates: the triples of the task, its
        steps, segments, scores, parameters and edits, of its demonstration (without the
        demonstration's contact segments), and the schema they are checked with (every
        ``rdfs:subClassOf`` and ``fof:skillName``; the parameter and output declarations
        of the skill types its steps are instances of, the types of parameter values)."""
        seen: set[Node] = set()

        def about(node: Node) -> Iterator[Triple]:
            if node not in seen:
                seen.add(node)
                yield from self.backend.triples((node, None, None))

        yield from self.backend.triples((None, RDFS.subClassOf, None))
        yield from self.backend.triples((None, FOF.skillName, None))
        yield from about(task)
        typed: set[Node] = set()
        for step in self._steps(task):
            yield from about(step)
            typed.update(self.types(step))
            for _, _, segment in self.backend.triples((step, FOF.demonstratedBy, None)):
                yield from about(segment)
                for _, _, score in self.backend.triples((segment, FOF.hasScore, None)):
                    yield from about(score)
            for _, _, parameter in self.backend.triples((step, FOF.hasParameter, None)):
                yield from about(parameter)
                for _, _, ref in self.backend.triples((parameter, FOF.fromOutput, None)):
                    yield from about(ref)
                for _, _, value in self.backend.triples((parameter, FOF.value, None)):
                    yield from self.backend.triples((value, RDF.type, None))
        for cls in _superclasses(self, typed):
            for kind in (FOF.declaresParameter, FOF.declaresOutput):
                for triple in self.backend.triples((cls, kind, None)):
                    yield triple
                    yield from about(triple[2])
        for _, _, edit in self.backend.triples((task, FOF.hasEdit, None)):
            yield from about(edit)
        for demo in {o for _, _, o in self.backend.triples((task, FOF.fromDemonstration, None))}:
            if demo not in seen:
                seen.add(demo)
                for triple in self.backend.triples((demo, None, None)):
                    if triple[1] != FOF.hasSegment:
                        yield triple

    def _write_checked(self, task: URIRef, remove: list[Pattern], add: list[Triple]) -> None:
        """Apply the change, validate the task, keep it only if it conforms.

        Only the difference is written: the triples ``remove`` matches that ``add`` does
        not hold again, and those of ``add`` not there yet (an edit rewrites every step,
        but most of them come out as they were).
        """
        removed = {triple for pattern in remove for triple in self.backend.triples(pattern)}
        added = dict.fromkeys(add)
        token = self.begin()
        try:
            self.backend.apply(
                remove=[t for t in removed if t not in added],
                add=[t for t in added if t not in removed],
            )
            self._invalidate()
            report = self.validate_recognized_task(task)
            if not report.conforms:
                raise InvalidWorldError(f"recognized task {self.qname(task)}", report.lines())
        except BaseException:
            self.rollback(token)
            raise
        self.commit(token)

    def _record_edit(self, task: URIRef, edit: _Edit) -> SequenceEdit:
        """Write an edit: the new skills and its history node; undone edits are dropped."""
        demo = self._demonstration(task)
        num_samples = self._int(demo, FOF.numSamples)
        where = self._where(task)
        _check_tiling(edit.after, num_samples, where)
        remove = self._record_patterns(task)
        in_force = 0
        for entry, node in self._edits(task):
            if entry.undone:
                remove += [(task, FOF.hasEdit, node), (node, None, None)]
            else:
                in_force += 1
        node = _local(task, f"edit{in_force}")
        now = datetime.now(UTC).replace(microsecond=0)
        add = [
            *self._record_triples(task, demo, edit.after, where),
            (task, FOF.hasEdit, node),
            (node, RDF.type, FOF.SequenceEdit),
            (node, FOF.editIndex, RDFLiteral(in_force)),
            (node, FOF.editKind, RDFLiteral(edit.kind)),
            (node, RDFS.label, RDFLiteral(edit.description)),
            (node, FOF.editTime, RDFLiteral(now)),
            (node, FOF.skillsBefore, RDFLiteral(_to_json(edit.before))),
            (node, FOF.skillsAfter, RDFLiteral(_to_json(edit.after))),
            (node, FOF.undone, RDFLiteral(False)),
        ]
        self._write_checked(task, remove, add)
        return SequenceEdit(in_force, edit.kind, edit.description, False, now.isoformat(), node)

    def _edit(
        self, task: str | URIRef, make: Callable[[tuple[_Skill, ...], str], _Edit]
    ) -> SequenceEdit:
        iri = self._recognized_task(task)
        skills, where = self._editable(iri)
        edit: _Edit = make(skills, where)
        return self._record_edit(iri, _Edit(edit.kind, edit.description, edit.after, skills))

    # ------------------------------------------------------------------ creating

    def add_recognized_task(
        self,
        name: str,
        skills: Sequence[Any],
        *,
        data_file: str,
        data_sha256: str,
        num_samples: int,
        index: int = 0,
        sample_rate: float = SAMPLE_RATE,
        demonstration: str | URIRef | None = None,
        label: str | None = None,
    ) -> URIRef:
        """Record a recognized skill sequence as the task ``name`` (issue 12).

        Args:
            name: task name (letters, digits, ``_`` and ``-``; starts with a letter); the
                task is ``task:<name>#task``.
            skills: the recognized skills in order: ``RecognizedSkill`` s (``start``,
                ``end``, ``label``, ``scores``, ``state``) or mappings of that form. They
                must tile the demonstration's samples ``0..num_samples``. Labels are
                sequence labels (or the skill names of :data:`SEQUENCE_SKILLS`); score keys
                sequence labels or skill names.
            data_file: the file holding the demonstration.
            data_sha256: SHA-256 of ``data_file`` (64 hexadecimal digits).
            num_samples: samples N of the demonstration.
            index: index of the demonstration in ``data_file``.
            sample_rate: samples per second.
            demonstration: IRI of the ``fof:Demonstration``; an existing one must have
                the same data file, index and number of samples (and hash, if it has one;
                it gets ``data_sha256`` otherwise) and keeps its sample rate; default
                ``task:<name>#demonstration``, created.
            label: ``rdfs:label`` of the task.

        Returns:
            The task IRI.

        Raises:
            SequenceError: a bad name, hash or skill, skills that do not tile the
                demonstration, a task of that name already in the KB, or a demonstration
                that does not match.
            InvalidWorldError: the record violates the shapes (nothing is written).
        """
        from ..tasks import TaskSpec

        try:
            TaskSpec(name=name, steps=())
        except (ValueError, TypeError) as exc:
            raise SequenceError(str(exc)) from None
        task = task_iri(name)
        where = f"task {name!r}"
        if self.exists(task):
            raise SequenceError(f"{where} already exists in the KB; choose another name")
        if not isinstance(data_sha256, str) or not _SHA256.match(data_sha256):
            raise SequenceError(
                f"{where}: data_sha256 must be the SHA-256 of {data_file!r} as 64 hexadecimal "
                f"digits, got {data_sha256!r}"
            )
        digest = data_sha256.lower()
        total = _integer(num_samples, f"{where}: num_samples")
        records = tuple(_as_skill(s, f"{where}, skill {n}") for n, s in enumerate(skills))
        _check_tiling(records, total, where)
        demo = _local(task, "demonstration") if demonstration is None else self.iri(demonstration)
        triples: list[Triple] = []
        if self.exists(demo):
            self._check_demonstration(
                demo, where, data_file=data_file, index=index, num_samples=total, digest=digest
            )
            if self.backend.value(demo, FOF.dataSha256) is None:
                triples.append((demo, FOF.dataSha256, RDFLiteral(digest)))
        else:
            try:
                triples += demonstration_triples(
                    self,
                    demo,
                    data_file=data_file,
                    index=index,
                    num_samples=total,
                    sample_rate=sample_rate,
                    label=None,
                )
            except ValueError as exc:
                raise SequenceError(f"{where}: {exc}") from None
            triples.append((demo, FOF.dataSha256, RDFLiteral(digest)))
        triples += [
            (task, RDF.type, FOF.Task),
            (task, RDF.type, FOF.RecognizedTask),
            (task, RDF.type, OWL.NamedIndividual),
            (task, RDFS.label, RDFLiteral(label or f"recognized in {data_file} #{index}")),
            (task, FOF.fromDemonstration, demo),
        ]
        triples += self._record_triples(task, demo, records, where)
        self._write_checked(task, [], triples)
        return task

    def _check_demonstration(
        self, demo: URIRef, where: str, *, data_file: str, index: int, num_samples: int, digest: str
    ) -> None:
        if not self.is_instance(demo, FOF.Demonstration):
            raise SequenceError(f"{where}: {self.qname(demo)} is in the KB but not a demonstration")
        stored = {
            "data file": str(self.backend.value(demo, FOF.dataFile)),
            "index": self._int(demo, FOF.demoIndex),
            "number of samples": self._int(demo, FOF.numSamples),
        }
        given = {"data file": data_file, "index": index, "number of samples": num_samples}
        sha = self.backend.value(demo, FOF.dataSha256)
        if sha is not None:
            stored["SHA-256"], given["SHA-256"] = str(sha), digest
        differ = [k for k in given if given[k] != stored[k]]
        if differ:
            raise SequenceError(
                f"{where}: demonstration {self.qname(demo)} has another "
                + ", ".join(f"{k} ({stored[k]!r}, not {given[k]!r})" for k in differ)
            )

    # ------------------------------------------------------------------ reading

    def recognized_tasks(self) -> list[URIRef]:
        """IRIs of the recognized tasks in the KB, sorted."""
        return sorted(
            (
                s
                for s, _, _ in self.backend.triples((None, RDF.type, FOF.RecognizedTask))
                if isinstance(s, URIRef)
            ),
            key=str,
        )

    def recognized_task_info(self, task: str | URIRef) -> RecognizedTaskInfo:
        """A recognized task (by name or IRI) with its demonstration and history counts.

        Raises:
            UnknownEntityError: no recognized task of that name (the message lists them).
        """
        iri = self._recognized_task(task)
        demo = self._demonstration(iri)
        edits = [e for e, _ in self._edits(iri)]
        sha = self.backend.value(demo, FOF.dataSha256)
        return RecognizedTaskInfo(
            iri=iri,
            name=task_name(iri),
            label=self.label(iri),
            demonstration=demo,
            data_file=str(self.backend.value(demo, FOF.dataFile) or ""),
            data_sha256=None if sha is None else str(sha),
            demo_index=self._int(demo, FOF.demoIndex),
            num_samples=self._int(demo, FOF.numSamples),
            sample_rate=self._number(demo, FOF.sampleRate, owner=demo, default=SAMPLE_RATE),
            steps=len(self._steps(iri)),
            edits=sum(not e.undone for e in edits),
            undone=sum(e.undone for e in edits),
        )

    def recognized_skills(self, task: str | URIRef) -> list[RecognizedStep]:
        """The recognized skills of a task in step order (start, end, label, scores, state,
        whether edited, and the step IRI where parameters attach).

        Raises:
            UnknownEntityError: no recognized task of that name.
        """
        return self._read_steps(self._recognized_task(task))

    def edit_history(self, task: str | URIRef) -> list[SequenceEdit]:
        """The edits of a recognized task, oldest first (undone ones flagged)."""
        return [edit for edit, _ in self._edits(self._recognized_task(task))]

    def validate_recognized_task(self, task: str | URIRef) -> Any:
        """SHACL validation of one recognized task: its triples (task, steps, segments,
        scores, parameters, edits, its demonstration) with the class hierarchy and the
        skill types they need, against the recognition, sequence, skill and task shapes.
        Other content of the KB (a workcell, other tasks) is not looked at, so that its
        state does not block an edit.

        Returns:
            A :class:`~fof_framework.kb.validation.ValidationReport`.
        """
        from .validation import validate_graph

        iri = self._recognized_task(task)
        return validate_graph(self._task_triples(iri), _task_shapes())

    # ------------------------------------------------------------------ edits

    def relabel_skill(self, task: str | URIRef, index: int, label: str) -> SequenceEdit:
        """Give skill ``index`` another label (a sequence label or its skill's name).

        The skill keeps its bounds and scores and becomes ``consolidated`` and edited.

        Raises:
            UnknownEntityError: no recognized task of that name.
            SequenceError: no skill ``index``, an unknown label, the label it has already,
                or a parameterized task; nothing is changed.
        """
        return self._edit(task, lambda skills, where: relabel(skills, index, label, where))

    def delete_skill(
        self, task: str | URIRef, index: int, *, into: Literal["previous", "next"] = "previous"
    ) -> SequenceEdit:
        """Remove skill ``index``; its samples go to the previous skill (``into="next"``:
        the next one; the first skill's always go to the next, the last's to the previous).

        The skill that takes them loses its scores (they were for its old bounds) and
        becomes ``consolidated`` and edited.

        Raises:
            SequenceError: no skill ``index``, the task's only skill, or a parameterized task.
        """
        return self._edit(task, lambda skills, where: delete(skills, index, into, where))

    def merge_skills(
        self, task: str | URIRef, index: int, *, label: str | None = None
    ) -> SequenceEdit:
        """Join skills ``index`` and ``index + 1`` into one, labelled as the first unless
        ``label`` is given (without scores, ``consolidated``, edited).

        Raises:
            SequenceError: ``index`` not in ``0..n-2``, an unknown label, or a
                parameterized task.
        """
        return self._edit(task, lambda skills, where: merge(skills, index, label, where))

    def split_skill(
        self, task: str | URIRef, index: int, at_sample: int, *, label: str | None = None
    ) -> SequenceEdit:
        """Cut skill ``index`` at ``at_sample`` (strictly inside it) into ``[start, at)``
        with its label and ``[at, end)`` labelled ``label`` (default: the same label); both
        without scores, ``consolidated``, edited.

        Raises:
            SequenceError: no skill ``index``, a split sample not strictly inside it, an
                unknown label, or a parameterized task.
        """
        return self._edit(task, lambda skills, where: split(skills, index, at_sample, label, where))

    def undo(self, task: str | URIRef) -> SequenceEdit:
        """Take back the latest edit in force: the skills it found come back.

        Returns:
            The undone edit.

        Raises:
            SequenceError: nothing to undo, a parameterized task, or a task changed
                outside the edit history since that edit.
        """
        iri = self._recognized_task(task)
        current, where = self._editable(iri)
        in_force = [(e, n) for e, n in self._edits(iri) if not e.undone]
        if not in_force:
            raise SequenceError(f"{where} has no edit to undo")
        edit, node = in_force[-1]
        if not _same_skills(current, self._snapshot(node, FOF.skillsAfter)):
            raise SequenceError(
                f"{where} was changed outside its edit history since edit {edit.index} "
                f"({edit.description}); undo would lose that change"
            )
        self._restore(iri, node, self._snapshot(node, FOF.skillsBefore), undone=True)
        return SequenceEdit(edit.index, edit.kind, edit.description, True, edit.time, edit.iri)

    def redo(self, task: str | URIRef) -> SequenceEdit:
        """Re-apply the earliest undone edit.

        Returns:
            The re-applied edit.

        Raises:
            SequenceError: nothing to redo, a parameterized task, or a task changed since
                the undo.
        """
        iri = self._recognized_task(task)
        current, where = self._editable(iri)
        undone = [(e, n) for e, n in self._edits(iri) if e.undone]
        if not undone:
            raise SequenceError(f"{where} has no undone edit to redo")
        edit, node = undone[0]
        if not _same_skills(current, self._snapshot(node, FOF.skillsBefore)):
            raise SequenceError(
                f"{where} was changed outside its edit history since edit {edit.index} "
                f"({edit.description}) was undone; redo would lose that change"
            )
        self._restore(iri, node, self._snapshot(node, FOF.skillsAfter), undone=False)
        return SequenceEdit(edit.index, edit.kind, edit.description, False, edit.time, edit.iri)

    def _restore(
        self, task: URIRef, edit: Node, skills: tuple[_Skill, ...], *, undone: bool
    ) -> None:
        demo = self._demonstration(task)
        where = self._where(task)
        _check_tiling(skills, self._int(demo, FOF.numSamples), where)
        remove = [*self._record_patterns(task), (edit, FOF.undone, None)]
        add = [
            *self._record_triples(task, demo, skills, where),
            (edit, FOF.undone, RDFLiteral(undone)),
        ]
        self._write_checked(task, remove, add)
