"""RDF form of the skill library, skill instances and tasks.

Skill declarations (:mod:`fof_framework.skill`) become parameter-declaration nodes on the
skill class; tasks (:mod:`fof_framework.tasks`) become ``fof:Task`` individuals whose
``fof:hasStep`` skill instances are totally ordered by ``fof:stepIndex``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from rdflib import Graph, Literal, URIRef
from rdflib.term import Node

from ..skill import LITERAL_TYPES, SkillDeclaration, check_literal
from ..tasks import (
    DemonstrationOrigin,
    OutputRef,
    RankedSkill,
    Ref,
    SkillRelation,
    StepSpec,
    TaskSpec,
)
from .backend import Pattern, Triple
from .core import KBCore, _python, _uri
from .errors import SkillError, UnknownEntityError, UnknownPrefixError
from .namespaces import FOF, OWL, RDF, RDFS, TASK, XSD

LITERAL_DATATYPES: dict[str, URIRef] = {
    "float": XSD.double,
    "int": XSD.integer,
    "str": XSD.string,
    "bool": XSD.boolean,
}
_TYPE_OF_DATATYPE = {v: k for k, v in LITERAL_DATATYPES.items()}
assert set(LITERAL_DATATYPES) == set(LITERAL_TYPES)


def _literal(type_name: str, value: Any) -> Literal:
    return Literal(value, datatype=LITERAL_DATATYPES[type_name])


def declaration_node(skill_class: URIRef, kind: str, name: str) -> URIRef:
    """IRI of a parameter or output declaration node of a skill class."""
    return URIRef(f"{skill_class}-{kind}-{name}")


def skill_library_triples(kb: SkillLibrary, registry: Any) -> Iterator[Triple]:
    """Triples declaring every skill of ``registry`` and its parameters and outputs."""
    for declaration in registry:
        skill_class = kb.iri(declaration.kb_class)
        yield from _class_triples(kb, skill_class, declaration)
        for order, spec in enumerate(declaration.parameters):
            node = declaration_node(skill_class, "parameter", spec.name)
            yield skill_class, FOF.declaresParameter, node
            yield node, RDF.type, FOF.ParameterDeclaration
            yield node, FOF.parameterName, Literal(spec.name)
            yield node, RDFS.label, Literal(spec.label)
            if spec.comment:
                yield node, RDFS.comment, Literal(spec.comment)
            yield node, FOF.required, Literal(spec.required)
            yield node, FOF.sequenceIndex, Literal(order)
            if spec.unit:
                yield node, FOF.unit, Literal(spec.unit)
            if spec.is_literal:
                yield node, FOF.parameterDatatype, LITERAL_DATATYPES[spec.type]
                if spec.default is not None:
                    yield node, FOF.defaultValue, _literal(spec.type, spec.default)
            else:
                yield node, FOF.parameterRange, kb.iri(spec.type)
        for order, output in enumerate(declaration.outputs):
            node = declaration_node(skill_class, "output", output.name)
            yield skill_class, FOF.declaresOutput, node
            yield node, RDF.type, FOF.OutputDeclaration
            yield node, FOF.parameterName, Literal(output.name)
            yield node, RDFS.label, Literal(output.label)
            yield node, FOF.sequenceIndex, Literal(order)
            if output.comment:
                yield node, RDFS.comment, Literal(output.comment)
            if output.unit:
                yield node, FOF.unit, Literal(output.unit)
            if output.type in LITERAL_DATATYPES:
                yield node, FOF.parameterDatatype, LITERAL_DATATYPES[output.type]
            else:
                yield node, FOF.parameterRange, kb.iri(output.type)


def _class_triples(
    kb: SkillLibrary, skill_class: URIRef, declaration: SkillDeclaration
) -> Iterator[Triple]:
    # The declaration is the one source of a skill type's description: label and comment
    # come from it (replace_described_classes drops any a loaded ontology carried).
    named = kb.backend.value(skill_class, FOF.skillName)
    if named is not None and str(named) != declaration.name:
        raise SkillError(
            f"skill {declaration.name!r} uses class {kb.qname(skill_class)}, whose "
            f"fof:skillName is {named!s}"
        )
    yield skill_class, RDF.type, OWL.Class
    yield skill_class, RDFS.subClassOf, kb.iri(declaration.kind)
    yield skill_class, FOF.skillName, Literal(declaration.name)
    yield skill_class, RDFS.label, Literal(declaration.label, lang="en")
    yield skill_class, RDFS.comment, Literal(declaration.comment, lang="en")


def described_class_patterns(kb: SkillLibrary, registry: Any) -> list[Pattern]:
    """Labels and comments a loaded ontology gave the skill classes ``registry`` declares.

    They are removed before the library is exported, so that a skill type is described
    by its declaration only (an ontology that also describes it is overridden).
    """
    patterns: list[Pattern] = []
    for declaration in registry:
        skill_class = kb.iri(declaration.kb_class)
        patterns += [(skill_class, RDFS.label, None), (skill_class, RDFS.comment, None)]
    return patterns


def _step_iri(task: URIRef, index: int) -> URIRef:
    base = str(task)
    if "#" in base:
        return URIRef(base.split("#", 1)[0] + f"#step{index}")
    return URIRef(f"{base}/step{index}")


def task_iri(name: str) -> URIRef:
    """IRI of the task called ``name``: ``https://w3id.org/fof_framework/tasks/<name>#task``."""
    return URIRef(f"{TASK}{name}#task")


def task_name(iri: URIRef) -> str:
    """Inverse of :func:`task_iri` (the local name for tasks outside the task namespace)."""
    text = str(iri)
    if text.startswith(str(TASK)) and text.endswith("#task"):
        return text[len(str(TASK)) : -len("#task")]
    return text.rstrip("/#").rsplit("#", 1)[-1].rsplit("/", 1)[-1]


def _value_node(
    kb: SkillLibrary, declaration: SkillDeclaration, name: str, value: Any, check_world: bool
) -> Node:
    try:
        spec = declaration.parameter(name)
    except KeyError as exc:
        raise SkillError(exc.args[0]) from None
    if spec.is_literal:
        if isinstance(value, Ref):
            raise SkillError(
                f"skill {declaration.name!r}: parameter {name!r} expects a {spec.type}, "
                f"got IRI {value}"
            )
        try:
            return _literal(spec.type, check_literal(spec, value))
        except TypeError as exc:
            raise SkillError(f"skill {declaration.name!r}: {exc}") from None
    if isinstance(value, URIRef):
        iri = value
    elif isinstance(value, str):
        try:
            iri = URIRef(value) if isinstance(value, Ref) else kb.iri(value)
        except UnknownPrefixError as exc:
            raise SkillError(f"skill {declaration.name!r}: parameter {name!r}: {exc}") from None
    else:
        raise SkillError(
            f"skill {declaration.name!r}: parameter {name!r} expects an IRI of a {spec.type}, "
            f"got {type(value).__name__} {value!r}"
        )
    if check_world and not kb.is_instance(iri, kb.iri(spec.type)):
        known = "is not in the knowledge base" if not kb.exists(iri) else f"is not a {spec.type}"
        raise SkillError(
            f"skill {declaration.name!r}: parameter {name!r} = {kb.qname(iri)} {known}; "
            f"expected an individual of {spec.type}"
        )
    return iri


def skill_instance_triples(
    kb: SkillLibrary,
    task: URIRef,
    index: int,
    skill: str,
    params: Mapping[str, Any],
    label: str | None,
    *,
    check_world: bool = True,
    earlier: Sequence[str] = (),
    origin: DemonstrationOrigin | None = None,
    relation: SkillRelation | None = None,
) -> tuple[URIRef, list[Triple]]:
    """Triples of one skill instance (step ``index`` of ``task``), validated.

    ``earlier`` names the skills of steps 0..index-1 (for output references); ``origin``
    is the demonstration the step came from (:func:`origin_triples`); ``relation`` its
    edge in a learned task's relation tree (:func:`relation_triples`).
    """
    try:
        declaration = kb.skill_registry.get(skill)
    except KeyError as exc:
        raise SkillError(exc.args[0]) from None
    missing = [p.name for p in declaration.parameters if p.required and p.name not in params]
    if missing:
        raise SkillError(
            f"skill {skill!r}: missing required parameter(s) {', '.join(missing)}; declared: "
            + ", ".join(f"{p.name} ({p.type})" for p in declaration.parameters)
        )
    step = _step_iri(task, index)
    triples: list[Triple] = [
        (task, FOF.hasStep, step),
        (step, RDF.type, kb.iri(declaration.kb_class)),
        (step, RDF.type, OWL.NamedIndividual),
        (step, FOF.stepIndex, Literal(index)),
    ]
    if label is not None:
        triples.append((step, RDFS.label, Literal(label)))
    for name, value in sorted(params.items()):
        parameter = URIRef(f"{step}_{name}")
        triples += [
            (step, FOF.hasParameter, parameter),
            (parameter, RDF.type, FOF.Parameter),
            (parameter, FOF.parameterName, Literal(name)),
        ]
        if isinstance(value, OutputRef):
            _check_output_ref(kb, declaration, name, value, index, earlier)
            reference = URIRef(f"{parameter}_source")
            triples += [
                (parameter, FOF.fromOutput, reference),
                (reference, RDF.type, FOF.OutputReference),
                (reference, FOF.ofStep, _step_iri(task, value.step)),
                (reference, FOF.outputName, Literal(value.output)),
            ]
        else:
            node = _value_node(kb, declaration, name, value, check_world)
            triples.append((parameter, FOF.value, node))
    if origin is not None:
        triples += origin_triples(kb, step, origin)
    if relation is not None:
        triples += relation_triples(task, index, step, relation)
    return step, triples


def relation_triples(
    task: URIRef, index: int, step: URIRef, relation: SkillRelation
) -> list[Triple]:
    """Triples of a step's edge in a relation tree (thesis 6.3.1, Algorithm 5)::

        :step3 fof:hasRelation :step3_relation .
        :step3_relation a fof:SkillRelation ; fof:relationParent :step1 ;
            fof:relationX 0.0 ; fof:relationY 0.1 ; fof:relationZ 0.05 .

    Without ``fof:relationParent`` the step is relative to the world origin {O}.

    Raises:
        SkillError: the parent is not an earlier step (Eq. 6.4 is causal).
    """
    if relation.parent is not None and not relation.parent < index:
        raise SkillError(
            f"relation parent must be an earlier step (0..{index - 1}), got {relation.parent}"
        )
    node = URIRef(f"{step}_relation")
    x, y, z = relation.translation
    triples: list[Triple] = [
        (step, FOF.hasRelation, node),
        (node, RDF.type, FOF.SkillRelation),
        (node, FOF.relationX, Literal(x)),
        (node, FOF.relationY, Literal(y)),
        (node, FOF.relationZ, Literal(z)),
    ]
    if relation.parent is not None:
        triples.append((node, FOF.relationParent, _step_iri(task, relation.parent)))
    return triples


def read_relation(kb: SkillLibrary, step: Node) -> SkillRelation | None:
    """The relation-tree edge of a step (inverse of :func:`relation_triples`), if any."""
    node = kb.backend.value(step, FOF.hasRelation)
    if node is None:
        return None
    where = f"step {kb.qname(step)}: relation {kb.qname(node)}"
    parent_step = kb.backend.value(node, FOF.relationParent)
    parent = None
    if parent_step is not None:
        parent = _python(kb.backend.value(parent_step, FOF.stepIndex))
        if not isinstance(parent, int):
            raise SkillError(f"{where}: fof:relationParent {kb.qname(parent_step)} is not a step")
    x, y, z = (
        _python(kb.backend.value(node, p)) for p in (FOF.relationX, FOF.relationY, FOF.relationZ)
    )
    try:
        return SkillRelation(parent, (x, y, z))
    except ValueError as exc:
        raise SkillError(f"{where}: {exc} (fof:relationX, fof:relationY, fof:relationZ)") from None


def origin_triples(kb: SkillLibrary, step: URIRef, origin: DemonstrationOrigin) -> list[Triple]:
    """Triples of a step's demonstration origin (thesis 8.1)::

        :step0 fof:hasOrigin :step0_origin .
        :step0_origin a fof:DemonstrationOrigin ; fof:originFile "demo.h5" ;
            fof:originIndex 3 ; fof:originStart 120 ; fof:originEnd 480 ;
            fof:originLabel "touch" ; fof:originEdited false ;
            fof:hasAlternative :step0_origin_alternative_1 .
        :step0_origin_alternative_1 a fof:SkillScore ; fof:forSkill fof:TouchSkill ;
            fof:score 1.25 ; fof:rank 1 .

    Alternatives are skill scores like those of the recognition (:mod:`.recognition`):
    the skill class of each, its decision score and its 1-based rank.
    """
    node = URIRef(f"{step}_origin")
    triples: list[Triple] = [
        (step, FOF.hasOrigin, node),
        (node, RDF.type, FOF.DemonstrationOrigin),
        (node, FOF.originFile, Literal(origin.file)),
        (node, FOF.originIndex, Literal(origin.index)),
        (node, FOF.originStart, Literal(origin.start)),
        (node, FOF.originEnd, Literal(origin.end)),
        (node, FOF.originLabel, Literal(origin.label)),
        (node, FOF.originEdited, Literal(origin.edited)),
    ]
    for rank, alternative in enumerate(origin.alternatives, start=1):
        try:
            skill_class = kb.iri(kb.skill_registry.get(alternative.skill).kb_class)
        except KeyError as exc:
            raise SkillError(f"demonstration alternative {rank}: {exc.args[0]}") from None
        score = URIRef(f"{node}_alternative_{rank}")
        triples += [
            (node, FOF.hasAlternative, score),
            (score, RDF.type, FOF.SkillScore),
            (score, FOF.forSkill, skill_class),
            (score, FOF.score, Literal(alternative.score)),
            (score, FOF.rank, Literal(rank)),
        ]
    return triples


def read_origin(kb: SkillLibrary, step: Node) -> DemonstrationOrigin | None:
    """The demonstration origin of a step (inverse of :func:`origin_triples`), if any."""
    node = kb.backend.value(step, FOF.hasOrigin)
    if node is None:
        return None
    where = f"step {kb.qname(step)}: origin {kb.qname(node)}"

    def value(predicate: URIRef) -> Any:
        found = kb.backend.value(node, predicate)
        if found is None:
            raise SkillError(f"{where} lacks {kb.qname(predicate)}")
        return _python(found)

    ranked: list[tuple[int, RankedSkill]] = []
    for _, _, score in kb.backend.triples((node, FOF.hasAlternative, None)):
        skill_class = kb.backend.value(score, FOF.forSkill)
        name = None if skill_class is None else kb.backend.value(skill_class, FOF.skillName)
        rank, number = (_python(kb.backend.value(score, p)) for p in (FOF.rank, FOF.score))
        if name is None or not isinstance(rank, int) or number is None:
            raise SkillError(
                f"{where}: alternative {kb.qname(score)} needs a fof:forSkill of a known skill "
                "type, an integer fof:rank and a fof:score"
            )
        try:
            ranked.append((rank, RankedSkill(str(name), number)))
        except ValueError as exc:
            raise SkillError(f"{where}: {exc}") from None
    ranked.sort(key=lambda item: item[0])
    if [rank for rank, _ in ranked] != list(range(1, len(ranked) + 1)):
        raise SkillError(f"{where}: alternative ranks must be 1..{len(ranked)} without gaps")
    try:
        return DemonstrationOrigin(
            file=str(value(FOF.originFile)),
            index=value(FOF.originIndex),
            start=value(FOF.originStart),
            end=value(FOF.originEnd),
            label=str(value(FOF.originLabel)),
            alternatives=tuple(a for _, a in ranked),
            edited=bool(value(FOF.originEdited)),
        )
    except ValueError as exc:
        raise SkillError(f"{where}: {exc}") from None


def _check_output_ref(
    kb: SkillLibrary,
    declaration: SkillDeclaration,
    name: str,
    ref: OutputRef,
    index: int,
    earlier: Sequence[str],
) -> None:
    """An output reference must name a declared output of an earlier step, of a fitting type."""
    try:
        spec = declaration.parameter(name)
    except KeyError as exc:
        raise SkillError(exc.args[0]) from None
    if not 0 <= ref.step < min(index, len(earlier)):
        raise SkillError(
            f"skill {declaration.name!r}: parameter {name!r} takes an output of step {ref.step}, "
            f"which is not an earlier step (this is step {index})"
        )
    producer = kb.skill_registry.get(earlier[ref.step])
    outputs = {o.name: o for o in producer.outputs}
    if ref.output not in outputs:
        raise SkillError(
            f"skill {declaration.name!r}: parameter {name!r} takes output {ref.output!r} of "
            f"step {ref.step} ({producer.name}), which declares: {', '.join(outputs) or 'none'}"
        )
    produced = outputs[ref.output].type
    if spec.is_literal or produced in LITERAL_DATATYPES:
        if produced != spec.type:
            raise SkillError(
                f"skill {declaration.name!r}: parameter {name!r} expects a {spec.type}, but "
                f"output {ref.output!r} of step {ref.step} is a {produced}"
            )
        return
    compatible = kb.query(
        "ASK { ?produced rdfs:subClassOf* ?expected }",
        produced=kb.iri(produced),
        expected=kb.iri(spec.type),
    ).boolean
    if not compatible:
        raise SkillError(
            f"skill {declaration.name!r}: parameter {name!r} expects a {spec.type}, but "
            f"output {ref.output!r} of step {ref.step} is a {produced}"
        )


def task_triples(
    kb: SkillLibrary, spec: TaskSpec, *, check_world: bool = True
) -> tuple[URIRef, list[Triple]]:
    """Triples of a whole task; raises :class:`SkillError` naming the failing step."""
    iri = task_iri(spec.name)
    if any(True for _ in kb.backend.triples((iri, None, None))):
        raise SkillError(f"task {kb.qname(iri)} already exists in the knowledge base")
    triples: list[Triple] = [(iri, RDF.type, FOF.Task), (iri, RDF.type, OWL.NamedIndividual)]
    for key, predicate in (
        ("label", RDFS.label),
        ("comment", RDFS.comment),
        ("workcell", FOF.workcellFile),
    ):
        value = getattr(spec, key)
        if value is not None:
            triples.append((iri, predicate, Literal(value)))
    # Every step's name list, not a slice per step: _check_output_ref bounds references
    # by the step index, and slicing made long tasks quadratic.
    skill_names = [s.skill for s in spec.steps]
    for index, step in enumerate(spec.steps):
        try:
            _, step_triples = skill_instance_triples(
                kb,
                iri,
                index,
                step.skill,
                step.params,
                step.label,
                check_world=check_world,
                earlier=skill_names,
                origin=step.origin,
                relation=step.relation,
            )
        except SkillError as exc:
            raise SkillError(f"task {spec.name!r}, step {index}: {exc}") from None
        triples += step_triples
    return iri, triples


def read_task(kb: SkillLibrary, iri: URIRef) -> TaskSpec:
    """The :class:`TaskSpec` of a task in the KB."""
    steps = []
    for expected, row in enumerate(kb.named_query("task_steps", task=iri)):
        index = int(_python(row["index"]))
        if index != expected:
            raise SkillError(
                f"task {kb.qname(iri)}: step indices must be 0..n-1 without gaps, "
                f"found {index} where {expected} was expected"
            )
        params: dict[str, Any] = {}
        for param in kb.named_query("step_parameters", step=row["step"]):
            params[str(param["name"])] = parameter_value(param)
        label = row["label"]
        assert row["step"] is not None  # step_list binds ?step on every row
        steps.append(
            StepSpec(
                str(row["name"]),
                params,
                None if label is None else str(label),
                read_origin(kb, row["step"]),
                read_relation(kb, row["step"]),
            )
        )

    def text(predicate: URIRef) -> str | None:
        value = kb.backend.value(iri, predicate)
        return None if value is None else str(value)

    declared = sum(1 for _ in kb.backend.triples((iri, FOF.hasStep, None)))
    if declared != len(steps):
        raise SkillError(
            f"task {kb.qname(iri)} has {declared} steps but only {len(steps)} carry a "
            "fof:stepIndex and a known skill type"
        )
    return TaskSpec(
        name=task_name(iri),
        steps=tuple(steps),
        label=text(RDFS.label),
        comment=text(RDFS.comment),
        workcell=text(FOF.workcellFile),
    )


def parameter_value(row: Mapping[str, Any]) -> Any:
    """A row of the ``step_parameters`` query as a task value (Ref, OutputRef or literal)."""
    value = row["value"]
    if value is None and row["fromIndex"] is not None:
        return OutputRef(int(row["fromIndex"].toPython()), str(row["output"]))
    if isinstance(value, URIRef):
        return Ref(str(value))
    if value is None:
        raise SkillError(f"parameter {row['name']} has neither fof:value nor fof:fromOutput")
    return value.toPython()


def python_type_of_datatype(datatype: URIRef) -> str | None:
    """Literal type name (``"float"``…) of an XSD datatype, if it is one we use."""
    return _TYPE_OF_DATATYPE.get(datatype)


def execution_triples(
    kb: SkillLibrary, task: URIRef, report: Mapping[str, Any]
) -> tuple[URIRef, list[Triple]]:
    """Triples of an execution trace (``report`` as produced by the executor)."""
    base = str(task).split("#", 1)[0]
    count = sum(1 for _ in kb.backend.triples((None, FOF.ofTask, task)))
    run = URIRef(f"{base}#run{count}")
    triples: list[Triple] = [
        (run, RDF.type, FOF.Execution),
        (run, FOF.ofTask, task),
        (run, FOF.outcome, Literal(report["outcome"])),
        (run, FOF.startTime, Literal(float(report["start_time"]))),
        (run, FOF.endTime, Literal(float(report["end_time"]))),
    ]
    if report.get("reason"):
        triples.append((run, FOF.reason, Literal(report["reason"])))
    for i, step in enumerate(report["steps"]):
        node = URIRef(f"{run}_skill{i}")
        triples += [
            (run, FOF.hasSkillExecution, node),
            (node, RDF.type, FOF.SkillExecution),
            (node, FOF.sequenceIndex, Literal(i)),
            (node, FOF.executedStep, URIRef(step["step"])),
            (node, FOF.outcome, Literal(step["outcome"])),
            (node, FOF.startTime, Literal(float(step["start_time"]))),
            (node, FOF.endTime, Literal(float(step["end_time"]))),
        ]
        if step.get("reason"):
            triples.append((node, FOF.reason, Literal(step["reason"])))
        if step.get("failed_primitive"):
            triples.append((node, FOF.failedPrimitive, Literal(step["failed_primitive"])))
    return run, triples


@dataclass(frozen=True)
class TaskStep:
    """A skill instance of a task: its IRI, position, skill name and label."""

    iri: URIRef
    index: int
    skill: str
    label: str | None


class SkillLibrary(KBCore):
    """The skill library, tasks of skill instances, their outputs and execution traces
    (part of :class:`~fof_framework.kb.KnowledgeBase`)."""

    _skill_registry: Any = None
    _library_graph: Graph | None = None

    def skill_library_text(self, format: str = "turtle") -> str:
        """The skill classes generated from the declarations, serialised (``fof skills
        --format ttl``): what ontology tools need to see the library's skill types."""
        graph = self._library_graph if self._library_graph is not None else Graph()
        return graph.serialize(format=format)

    def export_skill_library(self, registry: Any) -> None:
        """Write skill declarations into the KB (class, label, parameters, outputs)."""
        from .library import described_class_patterns, skill_library_triples

        self._skill_registry = registry
        graph = Graph()
        for prefix, namespace in self._prefixes.items():
            graph.bind(prefix, namespace, override=True)
        for triple in skill_library_triples(self, registry):
            graph.add(triple)
        self._library_graph = graph
        replaced = described_class_patterns(self, registry)
        self.backend.apply(remove=replaced, add=iter(graph))
        for pattern in replaced:
            self._builtin.remove(pattern)
        for triple in graph:
            self._builtin.add(triple)
        self._invalidate()

    @property
    def skill_registry(self) -> Any:
        """The skill library exported into this KB."""
        if self._skill_registry is None:
            from ..skill import SkillRegistry

            self._skill_registry = SkillRegistry()
        return self._skill_registry

    def add_task(self, spec: Any, *, check_world: bool = True) -> URIRef:
        """Add a task (a :class:`~fof_framework.tasks.TaskSpec`) with all its skill instances.

        Every step is checked against its skill declaration and, with ``check_world``,
        against the current world (IRI values must name existing individuals of the
        parameter's class). Nothing is written if any step is invalid.

        A KB saved after a run holds its task; adding the same task again (same steps)
        returns the task already there, so that a re-run adds a new execution to it.

        Raises:
            SkillError: an invalid step, or another task of the same name in the KB.
        """
        from .library import task_triples

        iri = task_iri(spec.name)
        if self.backend.value(iri, RDF.type) is not None:
            existing = read_task(self, iri)
            if existing.steps == tuple(spec.steps):
                return iri
            differs = next(
                (
                    i
                    for i, (a, b) in enumerate(zip(existing.steps, spec.steps, strict=False))
                    if a != b
                ),
                min(len(existing.steps), len(spec.steps)),
            )
            raise SkillError(
                f"task {self.qname(iri)} already exists in the knowledge base with other "
                f"steps (they differ from step {differs} on); rename one of the two tasks"
            )
        iri, triples = task_triples(self, spec, check_world=check_world)
        self.backend.apply(add=triples)
        self._invalidate()
        return iri

    def add_skill_instance(
        self,
        task: str | URIRef,
        skill: str,
        params: Mapping[str, Any],
        *,
        label: str | None = None,
        origin: Any = None,
        relation: Any = None,
    ) -> URIRef:
        """Append a skill instance to an existing task (``origin``: its
        :class:`~fof_framework.tasks.DemonstrationOrigin`, if it was demonstrated;
        ``relation``: its :class:`~fof_framework.tasks.SkillRelation`, if it was learned).

        Raises:
            SkillError: unknown skill, unknown/missing parameters, wrong types, or IRI
                values that do not name an individual of the declared class.
        """
        from .library import skill_instance_triples

        task_iri = self._require(task, FOF.Task)
        earlier = [s.skill for s in self.read_task(task_iri).steps]
        step, triples = skill_instance_triples(
            self,
            task_iri,
            len(earlier),
            skill,
            params,
            label,
            earlier=earlier,
            origin=origin,
            relation=relation,
        )
        self.backend.apply(add=triples)
        self._invalidate()
        return step

    def read_task(self, task: str | URIRef) -> Any:
        """The task as a :class:`~fof_framework.tasks.TaskSpec` (inverse of :meth:`add_task`)."""
        from .library import read_task

        return read_task(self, self._require(task, FOF.Task))

    def validate_steps(self, steps: Sequence[StepSpec], *, name: str = "unsaved") -> Any:
        """SHACL validation of skill instances before they are stored (issue 13).

        The steps become a task ``name`` in a scratch graph (the KB is not changed) with
        the schema they are checked with: the class hierarchy, the skill names, the
        parameter and output declarations of their skills and the types of their IRI
        values; validated against the skill and task shapes. World checks (IRI values
        naming individuals of the declared class) come first, as in :meth:`add_task`.

        Returns:
            A :class:`~fof_framework.kb.validation.ValidationReport`.

        Raises:
            SkillError: a step does not fit its declaration or the world.
        """
        from .sequence import _superclasses, _task_shapes
        from .validation import validate_graph

        spec = TaskSpec(name, tuple(steps))
        _, triples = task_triples(self, spec, check_world=True)
        data = Graph()
        for triple in triples:
            data.add(triple)
        for triple in self.backend.triples((None, RDFS.subClassOf, None)):
            data.add(triple)
        for triple in self.backend.triples((None, FOF.skillName, None)):
            data.add(triple)
        typed = {o for s, p, o in triples if p == RDF.type}
        for cls in _superclasses(self, typed):
            for kind in (FOF.declaresParameter, FOF.declaresOutput):
                for _, _, declared in self.backend.triples((cls, kind, None)):
                    data.add((cls, kind, declared))
                    for triple in self.backend.triples((declared, None, None)):
                        data.add(triple)
        for _, predicate, value in triples:
            if predicate == FOF.value and isinstance(value, URIRef):
                for triple in self.backend.triples((value, RDF.type, None)):
                    data.add(triple)
        return validate_graph(data, _task_shapes())

    def task_steps(self, task: str | URIRef) -> list[TaskStep]:
        """The skill instances of a task in step order."""
        rows = self.named_query("task_steps", task=self._require(task, FOF.Task))
        return [
            TaskStep(
                _uri(row["step"], "a task step"),
                int(_python(row["index"])),
                str(row["name"]),
                None if row["label"] is None else str(row["label"]),
            )
            for row in rows
        ]

    def record_execution(self, task: str | URIRef, report: Mapping[str, Any]) -> URIRef:
        """Store an execution trace of a task (see :mod:`fof_framework.execution`)."""
        from .library import execution_triples

        run, triples = execution_triples(self, self._require(task, FOF.Task), report)
        self.backend.apply(add=triples)
        self._invalidate()
        return run

    def skill_parameters(self, step: str | URIRef) -> dict[str, Any]:
        """Parameter values of a skill instance with the declaration's defaults filled in.

        IRI values are ``URIRef``, literals Python values, and values wired from an earlier
        step's output :class:`~fof_framework.tasks.OutputRef` (the executor resolves them).
        """
        from .library import parameter_value

        step_iri = self._require(step, FOF.Skill)
        explicit = {
            str(r["name"]): parameter_value(r)
            for r in self.named_query("step_parameters", step=step_iri)
        }
        name = None
        for cls in self.types(step_iri):
            value = self.backend.value(cls, FOF.skillName)
            if value is not None:
                name = str(value)
        if name is None:
            raise UnknownEntityError(f"{self.qname(step_iri)} is not an instance of a known skill")
        params = self.parameter_defaults(name)
        for key, value in explicit.items():
            params[key] = URIRef(value) if isinstance(value, Ref) else value
        return params

    def parameter_defaults(self, skill: str) -> dict[str, Any]:
        """Default values of a skill type's optional parameters, as the KB declares them.

        They come from the exported skill library, so they are the values SPARQL and the
        editor see.
        """
        return {
            str(row["name"]): _python(row["default"])
            for row in self.named_query("parameter_defaults", skillName=skill)
        }

    def set_skill_outputs(self, step: str | URIRef, outputs: Mapping[str, Any]) -> None:
        """Record the outputs an executed skill instance produced (replacing earlier ones)."""
        step_iri = self._require(step, FOF.Skill)
        remove: list[Pattern] = [(step_iri, FOF.hasOutput, None)]
        for _, _, old in self.backend.triples((step_iri, FOF.hasOutput, None)):
            remove.append((old, None, None))
        add: list[Triple] = []
        for name, value in sorted(outputs.items()):
            node = URIRef(f"{step_iri}_output_{name}")
            add += [
                (step_iri, FOF.hasOutput, node),
                (node, RDF.type, FOF.Output),
                (node, FOF.parameterName, Literal(name)),
                (node, FOF.value, value if isinstance(value, URIRef) else Literal(value)),
            ]
        self.backend.apply(remove=remove, add=add)
        self._invalidate()

    def skill_outputs(self, step: str | URIRef) -> dict[str, Any]:
        """Outputs recorded for a skill instance (IRIs as ``URIRef``, literals as Python values)."""
        outputs: dict[str, Any] = {}
        for _, _, node in self.backend.triples((self.iri(step), FOF.hasOutput, None)):
            name = self.backend.value(node, FOF.parameterName)
            value = self.backend.value(node, FOF.value)
            if name is not None and value is not None:
                outputs[str(name)] = value.toPython() if isinstance(value, Literal) else value
        return outputs

    def tasks(self) -> list[URIRef]:
        """IRIs of all tasks in the KB."""
        return sorted(
            (
                s
                for s, _, _ in self.backend.triples((None, RDF.type, FOF.Task))
                if isinstance(s, URIRef)
            ),
            key=str,
        )

    def unimplemented_skill_types(self) -> list[str]:
        """Names of skill types the KB declares (``fof:skillName``) that no skill implements.

        E.g. a thesis skill type the ontology names before the library has it; a task
        step of such a type cannot be added.
        """
        implemented = set(self.skill_registry.names())
        declared = {str(name) for _, _, name in self.backend.triples((None, FOF.skillName, None))}
        return sorted(declared - implemented)

    def skill_library(self) -> list[dict[str, Any]]:
        """Skill types in the KB with their parameters (the named query ``skill_library``)."""
        skills: dict[URIRef, dict[str, Any]] = {}
        for row in self.named_query("skill_library"):
            entry = skills.setdefault(
                _uri(row["skill"], "a skill type"),
                {
                    "iri": row["skill"],
                    "name": str(row["name"]),
                    "label": None if row["label"] is None else str(row["label"]),
                    "comment": None if row["comment"] is None else str(row["comment"]),
                    "kind": row["kind"],
                    "parameters": {},
                },
            )
            if row["param"] is not None:
                entry["parameters"][str(row["paramName"])] = {
                    "label": None if row["paramLabel"] is None else str(row["paramLabel"]),
                    "type": row["datatype"] if row["range"] is None else row["range"],
                    "default": _python(row["default"]),
                    "required": bool(_python(row["required"])),
                    "unit": None if row["unit"] is None else str(row["unit"]),
                }
        return sorted(skills.values(), key=lambda s: s["name"])
