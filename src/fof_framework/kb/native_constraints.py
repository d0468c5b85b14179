"""Native evaluation of the SHACL-SPARQL constraints whose focus nodes grow with a task
or a workcell (thesis Sec. 8.1.4 integrity constraints; docs/decisions/0006).

pySHACL evaluates a SHACL-SPARQL constraint once per focus node, and rdflib's SPARQL
engine needs several milliseconds for each of these small queries. The skill-instance
and task shapes have one focus node per step, and the task constraints compare every
step with every other one, so a 5 000-step task took minutes to validate; the spatial,
transform, place and occupation shapes have one per frame, transform, place or
occupation of a workcell; the segment, skill-score and recognized-skill shapes one per
segment, score or step of a recognized task, whose tiling constraints compare every step
with every other one. This module evaluates exactly those constraints in Python, in time
linear in the size of the graph (the score pairs of one segment are compared pairwise;
a segment has a score per skill type).

The shapes files stay the definition. Each evaluator here is registered under the
digest of the ``sh:select`` text it implements; a constraint whose text differs (an
edited shapes file, a user's shapes graph) has no evaluator and pySHACL runs it as
before. Every evaluator yields the solutions of its query (one mapping of variable name
to RDF term per row) with rdflib's semantics of ``STR``, ``=``, ``<``, arithmetic and
``DATATYPE`` (see the helpers below), and :func:`fof_framework.kb.validation.validate_graph`
turns the rows into results the way pySHACL does. ``tests/kb/test_native_constraints.py``
checks that the reports are equal with and without the evaluators on every SHACL
fixture and on randomly generated tasks and worlds, ``tests/kb/test_sequence_tasks.py``
on the recognized-task fixtures and random recognized tasks (design decision in
``docs/decisions/0006-native-shacl-constraints.md``).
"""

from __future__ import annotations

import hashlib
import re
from collections import defaultdict
from collections.abc import Callable, Iterable, Iterator
from decimal import Decimal, InvalidOperation
from types import SimpleNamespace

from rdflib import RDF, RDFS, XSD, Graph, Literal, URIRef
from rdflib.plugins.sparql.operators import XSD_DTs, numeric
from rdflib.plugins.sparql.sparql import SPARQLError
from rdflib.term import Node

from .namespaces import FOF

__all__ = ["GraphIndex", "Row", "Solver", "query_digest", "solver_for"]

Row = dict[str, Node]
"""One solution of a constraint's SELECT query: variable name (without ``?``) to term."""

Solver = Callable[["GraphIndex", Iterable[Node]], Iterator[Row]]
"""Evaluates one constraint for the given focus nodes (``$this``) on an indexed graph."""

_SHAPES = "https://w3id.org/fof_framework/shapes#"
_F = SimpleNamespace(
    **{
        name: FOF[name]
        for name in (
            "Skill",
            "WorldFrame",
            "causes",
            "declaresOutput",
            "declaresParameter",
            "demonstratedBy",
            "editIndex",
            "endSample",
            "forSkill",
            "fromDemonstration",
            "fromOutput",
            "acceptedSkill",
            "hasEdit",
            "hasParameter",
            "hasPlace",
            "hasScore",
            "hasSegment",
            "hasStep",
            "numSamples",
            "ofPlace",
            "ofStep",
            "outputName",
            "parameterDatatype",
            "parameterName",
            "parameterRange",
            "placeIndex",
            "placeOf",
            "qw",
            "qx",
            "qy",
            "qz",
            "rank",
            "recognizedSkill",
            "required",
            "skillName",
            "skillType",
            "spatialParent",
            "startSample",
            "stepIndex",
            "transform",
            "undone",
            "value",
            "world",
        )
    }
)
"""The fof: terms the evaluators use (rdflib's Namespace attribute lookup is slow)."""
_TRUE = Literal(True)
_FALSE = Literal(False)
_NUMERIC_FILTER_TYPES = (XSD.double, XSD.float, XSD.decimal, XSD.integer)


def query_digest(select_text: str) -> str:
    """SHA-256 of a ``sh:select`` text with runs of white space collapsed."""
    normalized = re.sub(r"\s+", " ", select_text).strip()
    return hashlib.sha256(normalized.encode("utf-8")).hexdigest()


# ----------------------------------------------------------- rdflib's SPARQL semantics


def _str(node: Node) -> str:
    """``STR(?x)``: rdflib returns the lexical form or IRI, and a blank node's id."""
    return str(node)


def _equal(left: Node, right: Node) -> bool:
    """``FILTER (?a = ?b)``: ``Literal.eq``; a type error makes the filter false."""
    try:
        result = left.eq(right)  # type: ignore[attr-defined]
    except (TypeError, SPARQLError):
        return False
    return result is not NotImplemented and bool(result)


def _less(left: Node, right: Node) -> bool:
    """``FILTER (?a < ?b)`` as rdflib's RelationalExpression evaluates it."""
    if not isinstance(left, Literal) or not isinstance(right, Literal):
        return False
    if (
        left.datatype is not None
        and left.datatype not in XSD_DTs
        and right.datatype is not None
        and right.datatype not in XSD_DTs
    ):
        return False
    try:
        result = left.__lt__(right)
    except (TypeError, SPARQLError):
        return False
    return result is not NotImplemented and bool(result)


_RELATIONS: dict[str, Callable[[Literal, Literal], object]] = {
    "<": lambda x, y: x.__lt__(y),
    ">": lambda x, y: x.__gt__(y),
    ">=": lambda x, y: x.__ge__(y),
}


def _compare(op: str, left: Node, right: Node) -> bool:
    """``FILTER (?a op ?b)`` for ``<``, ``>``, ``>=`` as rdflib's RelationalExpression
    evaluates it (literals only; two non-XSD datatypes or incomparable values: false)."""
    if not isinstance(left, Literal) or not isinstance(right, Literal):
        return False
    if (
        left.datatype is not None
        and left.datatype not in XSD_DTs
        and right.datatype is not None
        and right.datatype not in XSD_DTs
    ):
        return False
    try:
        result = _RELATIONS[op](left, right)
    except (TypeError, SPARQLError):
        return False
    return result is not NotImplemented and bool(result)


def _times_one(node: Node) -> float | None:
    """``?x * 1.0e0`` (rdflib: Decimal of the value, then float); ``None`` on error."""
    try:
        return float(Decimal(numeric(node))) * 1.0  # type: ignore[arg-type]
    except (SPARQLError, InvalidOperation, ZeroDivisionError, TypeError, ValueError):
        return None


def _datatype(node: Node) -> URIRef | None:
    """``DATATYPE(?x)``; ``None`` where rdflib raises (IRIs, blank nodes)."""
    if not isinstance(node, Literal):
        return None
    if node.language:
        return RDF.langString
    return node.datatype if node.datatype else XSD.string


class GraphIndex:
    """Lookups on the data graph shared by the evaluators of one validation.

    Each predicate's ``subject -> objects`` table is built on first use in one pass over
    its triples (rdflib's per-call ``objects()`` was most of the evaluators' time);
    objects keep the store's order with duplicates removed, like a SPARQL solution set.
    The graph must not change while the index is in use.
    """

    def __init__(self, graph: Graph) -> None:
        self.graph = graph
        self._tables: dict[Node, dict[Node, list[Node]]] = {}
        self.memo: dict[str, object] = {}
        """Whole-graph results an evaluator computes once (e.g. the spatial tree)."""
        self._inverse_tables: dict[Node, dict[Node, list[Node]]] = {}
        self._supers: dict[Node, frozenset[Node]] = {}
        self._classes: dict[Node, frozenset[Node]] = {}
        self._named: dict[Node, list[tuple[Node, Node]]] = {}
        self._declarations: dict[Node, tuple[tuple[Node, Node], ...]] = {}

    def table(self, predicate: URIRef) -> dict[Node, list[Node]]:
        table = self._tables.get(predicate)
        if table is None:
            grouped: dict[Node, dict[Node, None]] = defaultdict(dict)
            for subject, obj in self.graph.subject_objects(predicate):
                grouped[subject][obj] = None
            table = self._tables[predicate] = {s: list(objs) for s, objs in grouped.items()}
        return table

    def objects(self, subject: Node, predicate: URIRef) -> list[Node]:
        return self.table(predicate).get(subject, [])

    def subjects(self, predicate: URIRef, obj: Node) -> list[Node]:
        inverse = self._inverse_tables.get(predicate)
        if inverse is None:
            grouped: dict[Node, list[Node]] = defaultdict(list)
            for subject, objects in self.table(predicate).items():
                for target in objects:
                    grouped[target].append(subject)
            inverse = self._inverse_tables[predicate] = dict(grouped)
        return inverse.get(obj, [])

    def has(self, subject: Node, predicate: URIRef, obj: Node) -> bool:
        return obj in self.table(predicate).get(subject, ())

    def superclasses(self, cls: Node) -> frozenset[Node]:
        """``rdfs:subClassOf*`` from ``cls`` (``cls`` included)."""
        known = self._supers.get(cls)
        if known is None:
            seen = {cls}
            frontier = [cls]
            while frontier:
                current = frontier.pop()
                for parent in self.objects(current, RDFS.subClassOf):
                    if parent not in seen:
                        seen.add(parent)
                        frontier.append(parent)
            known = self._supers[cls] = frozenset(seen)
        return known

    def classes(self, node: Node) -> frozenset[Node]:
        """``?node rdf:type/rdfs:subClassOf* ?class``."""
        known = self._classes.get(node)
        if known is None:
            found: set[Node] = set()
            for direct in self.objects(node, RDF.type):
                found |= self.superclasses(direct)
            known = self._classes[node] = frozenset(found)
        return known

    def declarations(self, node: Node) -> tuple[tuple[Node, Node], ...]:
        """``(?class, ?declaration)`` with ``?node rdf:type/rdfs:subClassOf* ?class .
        ?class fof:declaresParameter ?declaration``."""
        known = self._declarations.get(node)
        if known is None:
            known = self._declarations[node] = tuple(
                (cls, declaration)
                for cls in self.classes(node)
                for declaration in self.objects(cls, _F.declaresParameter)
            )
        return known

    def named_parameters(self, skill: Node) -> list[tuple[Node, Node]]:
        """``$this fof:hasParameter ?parameter . ?parameter fof:parameterName ?name``."""
        known = self._named.get(skill)
        if known is None:
            known = self._named[skill] = [
                (parameter, name)
                for parameter in self.objects(skill, _F.hasParameter)
                for name in self.objects(parameter, _F.parameterName)
            ]
        return known


_HAS_PARAMETER = _F.hasParameter


# --------------------------------------------------------- fofsh:SkillInstanceShape


def _required_missing(index: GraphIndex, this: Node) -> Iterator[Row]:
    given = {_str(name) for _parameter, name in index.named_parameters(this)}
    for cls, declaration in index.declarations(this):
        if not any(_equal(flag, _TRUE) for flag in index.objects(declaration, _F.required)):
            continue
        for name in index.objects(declaration, _F.parameterName):
            if _str(name) not in given:
                yield {"this": this, "path": _HAS_PARAMETER, "name": name, "class": cls}


def _undeclared_name(index: GraphIndex, this: Node) -> Iterator[Row]:
    declared = {
        _str(name)
        for _cls, declaration in index.declarations(this)
        for name in index.objects(declaration, _F.parameterName)
    }
    for _parameter, name in index.named_parameters(this):
        if _str(name) not in declared:
            yield {"this": this, "path": _HAS_PARAMETER, "name": name}


def _produced_earlier(index: GraphIndex, this: Node, ref: Node) -> bool:
    """The FILTER NOT EXISTS group of the output-reference constraint, for one ``?ref``."""
    tasks = index.subjects(_F.hasStep, this)
    mine = index.objects(this, _F.stepIndex)
    for producer in index.objects(ref, _F.ofStep):
        if not any(index.has(task, _F.hasStep, producer) for task in tasks):
            continue
        theirs = index.objects(producer, _F.stepIndex)
        if not any(_less(their, my) for their in theirs for my in mine):
            continue
        outputs = {
            _str(name)
            for cls in index.classes(producer)
            for declaration in index.objects(cls, _F.declaresOutput)
            for name in index.objects(declaration, _F.parameterName)
        }
        if any(_str(name) in outputs for name in index.objects(ref, _F.outputName)):
            return True
    return False


def _unknown_output(index: GraphIndex, this: Node) -> Iterator[Row]:
    for parameter, name in index.named_parameters(this):
        for ref in index.objects(parameter, _F.fromOutput):
            if _produced_earlier(index, this, ref):
                continue
            producers: list[Node | None] = [*index.objects(ref, _F.ofStep)] or [None]
            outputs: list[Node | None] = [*index.objects(ref, _F.outputName)] or [None]
            for producer in producers:
                for output in outputs:
                    row: Row = {"this": this, "name": name}
                    if output is not None:
                        row["output"] = output
                    if producer is not None:
                        row["from"] = producer
                    yield row


def _value_count(index: GraphIndex, this: Node) -> Iterator[Row]:
    for parameter, name in index.named_parameters(this):
        values = {
            *index.objects(parameter, _F.value),
            *index.objects(parameter, _F.fromOutput),
        }
        if len(values) != 1:
            yield {"this": this, "name": name, "count": Literal(len(values))}


def _declared(index: GraphIndex, this: Node, name: Node, predicate: URIRef) -> Iterator[Node]:
    """Objects of ``predicate`` on the declarations of ``this``'s types named like ``name``."""
    for _cls, declaration in index.declarations(this):
        if any(_str(d) == _str(name) for d in index.objects(declaration, _F.parameterName)):
            yield from index.objects(declaration, predicate)


def _values(index: GraphIndex, this: Node) -> Iterator[tuple[Node, Node]]:
    """``(?name, ?value)`` of the parameters of ``this``."""
    for parameter, name in index.named_parameters(this):
        for value in index.objects(parameter, _F.value):
            yield name, value


def _wrong_datatype(index: GraphIndex, this: Node) -> Iterator[Row]:
    for name, value in _values(index, this):
        actual = _datatype(value) or RDFS.Resource
        for datatype in _declared(index, this, name, _F.parameterDatatype):
            widened = datatype == XSD.double and actual in (XSD.integer, XSD.decimal, XSD.float)
            if actual != datatype and not widened:
                yield {"this": this, "name": name, "value": value, "datatype": datatype}


def _not_finite(index: GraphIndex, this: Node) -> Iterator[Row]:
    for name, value in _values(index, this):
        if _datatype(value) not in _NUMERIC_FILTER_TYPES:
            continue
        number = _times_one(value)
        if number is None or not (-1.0e300 < number < 1.0e300):
            yield {"this": this, "name": name, "value": value}


def _out_of_range(index: GraphIndex, this: Node) -> Iterator[Row]:
    for name, value in _values(index, this):
        for range_class in _declared(index, this, name, _F.parameterRange):
            if range_class not in index.classes(value):
                yield {"this": this, "name": name, "value": value, "range": range_class}


def _duplicate_name(index: GraphIndex, this: Node) -> Iterator[Row]:
    by_text: dict[str, set[Node]] = defaultdict(set)
    named = index.named_parameters(this)
    for parameter, name in named:
        by_text[_str(name)].add(parameter)
    for _parameter, name in named:
        if len(by_text[_str(name)]) > 1:
            yield {"this": this, "path": _HAS_PARAMETER, "name": name}


# ------------------------------------------------------------------ fofsh:TaskShape


def _step_indices(index: GraphIndex, task: Node) -> list[tuple[Node, Node]]:
    return [
        (step, value)
        for step in index.objects(task, _F.hasStep)
        for value in index.objects(step, _F.stepIndex)
    ]


def _duplicate_index(index: GraphIndex, this: Node) -> Iterator[Row]:
    steps_by_index: dict[Node, set[Node]] = defaultdict(set)
    for step, value in _step_indices(index, this):
        steps_by_index[value].add(step)
    for value, steps in steps_by_index.items():
        if len(steps) > 1:
            yield {"this": this, "value": value}


def _index_gap(index: GraphIndex, this: Node) -> Iterator[Row]:
    entries = [(step, value, _times_one(value)) for step, value in _step_indices(index, this)]
    present = {number for _step, _value, number in entries if number is not None}
    for step, value, number in entries:
        if number is not None and number > 0.0 and (number - 1.0) not in present:
            yield {"this": this, "step": step, "value": value}


# ----------------------------------------------------- spatial.ttl (frames and trees)


def _spatial_tree(index: GraphIndex) -> tuple[frozenset[Node], frozenset[Node]]:
    """``(reaches_world, on_cycle)`` over all ``fof:spatialParent`` links, in one pass:
    the nodes with ``fof:spatialParent* fof:world`` (a search from the world along the
    inverse links) and those with ``$this fof:spatialParent+ $this`` (nodes of a
    strongly connected component with a link inside it; Tarjan, iterative)."""
    known = index.memo.get("spatial_tree")
    if known is not None:
        return known  # type: ignore[return-value]
    parents = index.table(_F.spatialParent)
    world = _F.world
    reaches = {world}
    frontier = [world]
    while frontier:
        node = frontier.pop()
        for child in index.subjects(_F.spatialParent, node):
            if child not in reaches:
                reaches.add(child)
                frontier.append(child)
    on_cycle: set[Node] = set()
    order: dict[Node, int] = {}
    low: dict[Node, int] = {}
    stack: list[Node] = []
    on_stack: set[Node] = set()
    for root in parents:
        if root in order:
            continue
        work: list[tuple[Node, int]] = [(root, 0)]
        while work:
            node, position = work.pop()
            if position == 0:
                order[node] = low[node] = len(order)
                stack.append(node)
                on_stack.add(node)
            successors = parents.get(node, [])
            if position < len(successors):
                work.append((node, position + 1))
                successor = successors[position]
                if successor not in order:
                    work.append((successor, 0))
                elif successor in on_stack:
                    low[node] = min(low[node], order[successor])
                continue
            if work:
                parent_node = work[-1][0]
                low[parent_node] = min(low[parent_node], low[node])
            if low[node] == order[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1 or node in parents.get(node, []):
                    on_cycle.update(component)
    result = (frozenset(reaches), frozenset(on_cycle))
    index.memo["spatial_tree"] = result
    return result


def _is_world_frame(index: GraphIndex, node: Node) -> bool:
    return _F.WorldFrame in index.classes(node)


def _missing_parent(index: GraphIndex, this: Node) -> Iterator[Row]:
    if not index.objects(this, _F.spatialParent) and not _is_world_frame(index, this):
        yield {"this": this, "path": _F.spatialParent}


def _missing_transform(index: GraphIndex, this: Node) -> Iterator[Row]:
    if not index.objects(this, _F.transform) and not _is_world_frame(index, this):
        yield {"this": this, "path": _F.transform}


def _second_world(index: GraphIndex, this: Node) -> Iterator[Row]:
    if this != _F.world:
        yield {"this": this}


def _on_cycle(index: GraphIndex, this: Node) -> Iterator[Row]:
    if this in _spatial_tree(index)[1]:
        yield {"this": this}


def _dangling(index: GraphIndex, this: Node) -> Iterator[Row]:
    reaches, on_cycle = _spatial_tree(index)
    if index.objects(this, _F.spatialParent) and this not in reaches and this not in on_cycle:
        yield {"this": this}


def _non_unit_quaternion(index: GraphIndex, this: Node) -> Iterator[Row]:
    components = [index.objects(this, p) for p in (_F.qx, _F.qy, _F.qz, _F.qw)]
    for qx in components[0]:
        for qy in components[1]:
            for qz in components[2]:
                for qw in components[3]:
                    numbers = [_times_one(q) for q in (qx, qy, qz, qw)]
                    squares = [n * n for n in numbers if n is not None]
                    if len(squares) < 4:
                        continue  # an unbound ?a ... ?d: no ?norm, the FILTER fails
                    norm = squares[0] + squares[1] + squares[2] + squares[3]
                    if norm == norm and norm < 1.0e300 and abs(norm - 1.0) > 1.0e-6:
                        yield {"this": this, "norm": Literal(norm, datatype=XSD.double)}


# ------------------------------------------------- storage.ttl (places, occupations)


def _place_not_listed_back(index: GraphIndex, this: Node) -> Iterator[Row]:
    for storage in index.subjects(_F.hasPlace, this):
        if not index.has(this, _F.placeOf, storage):
            yield {"this": this, "storage": storage}


def _place_not_in_storage_frame(index: GraphIndex, this: Node) -> Iterator[Row]:
    for storage in index.objects(this, _F.placeOf):
        if not index.has(this, _F.spatialParent, storage):
            yield {"this": this, "storage": storage, "path": _F.spatialParent}


def _places_by_index(index: GraphIndex) -> dict[tuple[Node, Node], list[Node]]:
    """``(storage, placeIndex value) -> places``, built once per validation."""
    known = index.memo.get("places_by_index")
    if known is None:
        grouped: dict[tuple[Node, Node], list[Node]] = defaultdict(list)
        for place, storages in index.table(_F.placeOf).items():
            for storage in storages:
                for value in index.objects(place, _F.placeIndex):
                    grouped[(storage, value)].append(place)
        known = index.memo["places_by_index"] = dict(grouped)
    return known  # type: ignore[return-value]


def _shared_place_index(index: GraphIndex, this: Node) -> Iterator[Row]:
    grouped = _places_by_index(index)
    for storage in index.objects(this, _F.placeOf):
        for value in index.objects(this, _F.placeIndex):
            for other in grouped.get((storage, value), []):
                if other != this:
                    yield {
                        "this": this,
                        "path": _F.placeIndex,
                        "value": value,
                        "other": other,
                        "storage": storage,
                    }


def _place_occupied_twice(index: GraphIndex, this: Node) -> Iterator[Row]:
    for place in index.objects(this, _F.ofPlace):
        for other in index.subjects(_F.ofPlace, place):
            if other != this:
                yield {"this": this, "path": _F.ofPlace, "place": place, "other": other}


def _occupant_elsewhere(index: GraphIndex, this: Node) -> Iterator[Row]:
    for artifact in index.subjects(_F.causes, this):
        for place in index.objects(this, _F.ofPlace):
            if not index.has(artifact, _F.spatialParent, place):
                yield {"this": this, "artifact": artifact, "place": place}


# ------------------------------------------ recognition.ttl (segments and skill scores)


def _is_skill_type(index: GraphIndex, value: Node) -> bool:
    """``?value rdfs:subClassOf+ fof:Skill ; fof:skillName ?name``."""
    if not index.objects(value, _F.skillName):
        return False
    return any(
        _F.Skill in index.superclasses(parent) for parent in index.objects(value, RDFS.subClassOf)
    )


def _segment_reversed(index: GraphIndex, this: Node) -> Iterator[Row]:
    for start in index.objects(this, _F.startSample):
        for end in index.objects(this, _F.endSample):
            if _compare(">=", start, end):
                yield {"this": this, "start": start, "end": end, "path": _F.endSample}


def _segment_beyond_demonstration(index: GraphIndex, this: Node) -> Iterator[Row]:
    for demo in index.subjects(_F.hasSegment, this):
        for total in index.objects(demo, _F.numSamples):
            for end in index.objects(this, _F.endSample):
                if _compare(">", end, total):
                    yield {
                        "this": this,
                        "end": end,
                        "total": total,
                        "demo": demo,
                        "path": _F.endSample,
                    }


def _segment_skill_not_a_type(index: GraphIndex, this: Node) -> Iterator[Row]:
    for path in (_F.recognizedSkill, _F.acceptedSkill):
        for value in index.objects(this, path):
            if not _is_skill_type(index, value):
                yield {"this": this, "path": path, "value": value}


def _scores_share_rank_or_skill(index: GraphIndex, this: Node) -> Iterator[Row]:
    scores = index.objects(this, _F.hasScore)
    for a in scores:
        for b in scores:
            if not _less(Literal(_str(a)), Literal(_str(b))):
                continue
            same_rank = any(
                _equal(rank, other)
                for rank in index.objects(a, _F.rank)
                for other in index.objects(b, _F.rank)
            )
            same_skill = any(index.has(b, _F.forSkill, s) for s in index.objects(a, _F.forSkill))
            if same_rank or same_skill:
                yield {"this": this, "a": a, "b": b, "path": _F.hasScore}


def _score_skill_not_a_type(index: GraphIndex, this: Node) -> Iterator[Row]:
    for value in index.objects(this, _F.forSkill):
        if not _is_skill_type(index, value):
            yield {"this": this, "path": _F.forSkill, "value": value}


# ----------------------------------------- sequences.ttl (recognized tasks and skills)


def _numbered_steps(index: GraphIndex, task: Node) -> list[tuple[Node, float | None]]:
    """``(?step, ?index * 1.0e0)`` of the task's steps (``None``: an ill-typed index)."""
    return [(step, _times_one(value)) for step, value in _step_indices(index, task)]


def _segment_values(index: GraphIndex, step: Node, predicate: URIRef) -> list[Node]:
    """``?step fof:demonstratedBy ?segment . ?segment <predicate> ?value``."""
    return [
        value
        for segment in index.objects(step, _F.demonstratedBy)
        for value in index.objects(segment, predicate)
    ]


def _first_not_at_zero(index: GraphIndex, this: Node) -> Iterator[Row]:
    for step, number in _numbered_steps(index, this):
        if number != 0.0:
            continue
        for start in _segment_values(index, step, _F.startSample):
            start_number = _times_one(start)
            if start_number is not None and start_number != 0.0:
                yield {"this": this, "step": step, "start": start}


def _steps_not_adjacent(index: GraphIndex, this: Node) -> Iterator[Row]:
    numbered = _numbered_steps(index, this)
    by_number: dict[float, list[Node]] = defaultdict(list)
    for step, number in numbered:
        if number is not None:
            by_number[number].append(step)
    for step, number in numbered:
        if number is None:
            continue
        starts = _segment_values(index, step, _F.startSample)
        for previous in by_number.get(number - 1.0, []):
            for end in _segment_values(index, previous, _F.endSample):
                end_number = _times_one(end)
                for start in starts:
                    start_number = _times_one(start)
                    if (
                        end_number is not None
                        and start_number is not None
                        and end_number != start_number
                    ):
                        yield {
                            "this": this,
                            "step": step,
                            "start": start,
                            "previous": previous,
                            "end": end,
                        }


def _last_not_at_end(index: GraphIndex, this: Node) -> Iterator[Row]:
    numbered = _numbered_steps(index, this)
    numbers = [number for _step, number in numbered if number is not None]
    for step, number in numbered:
        if number is not None and any(other > number for other in numbers):
            continue
        for demo in index.objects(this, _F.fromDemonstration):
            for total in index.objects(demo, _F.numSamples):
                total_number = _times_one(total)
                for end in _segment_values(index, step, _F.endSample):
                    end_number = _times_one(end)
                    if (
                        end_number is not None
                        and total_number is not None
                        and end_number != total_number
                    ):
                        yield {"this": this, "step": step, "end": end, "total": total, "demo": demo}


def _duplicate_edit_index(index: GraphIndex, this: Node) -> Iterator[Row]:
    edits_by_index: dict[Node, set[Node]] = defaultdict(set)
    for edit in index.objects(this, _F.hasEdit):
        for value in index.objects(edit, _F.editIndex):
            edits_by_index[value].add(edit)
    for value, edits in edits_by_index.items():
        if len(edits) > 1:
            yield {"this": this, "value": value}


def _kept_after_undone(index: GraphIndex, this: Node) -> Iterator[Row]:
    edits = index.objects(this, _F.hasEdit)
    for undone in edits:
        if not index.has(undone, _F.undone, _TRUE):
            continue
        for kept in edits:
            if not index.has(kept, _F.undone, _FALSE):
                continue
            for undone_index in index.objects(undone, _F.editIndex):
                for kept_index in index.objects(kept, _F.editIndex):
                    a, b = _times_one(kept_index), _times_one(undone_index)
                    if a is not None and b is not None and a > b:
                        yield {"this": this, "undone": undone, "kept": kept}


def _other_demonstration(index: GraphIndex, this: Node) -> Iterator[Row]:
    for task in index.subjects(_F.hasStep, this):
        for demo in index.objects(task, _F.fromDemonstration):
            for value in index.objects(this, _F.fromDemonstration):
                if value != demo:
                    yield {
                        "this": this,
                        "path": _F.fromDemonstration,
                        "value": value,
                        "task": task,
                        "demo": demo,
                    }


def _segment_outside_demonstration(index: GraphIndex, this: Node) -> Iterator[Row]:
    for demo in index.objects(this, _F.fromDemonstration):
        for segment in index.objects(this, _F.demonstratedBy):
            for total in index.objects(demo, _F.numSamples):
                for start in index.objects(segment, _F.startSample):
                    for end in index.objects(segment, _F.endSample):
                        end_number, total_number = _times_one(end), _times_one(total)
                        if end_number is None or total_number is None:
                            continue
                        if end_number > total_number:
                            yield {
                                "this": this,
                                "path": _F.demonstratedBy,
                                "start": start,
                                "end": end,
                                "total": total,
                                "demo": demo,
                            }


def _typed_as_another_skill(index: GraphIndex, this: Node) -> Iterator[Row]:
    for value in index.objects(this, RDF.type):
        if not index.objects(value, _F.skillName):
            continue
        for skill_type in index.objects(this, _F.skillType):
            if value != skill_type:
                yield {"this": this, "path": RDF.type, "value": value, "type": skill_type}


# ----------------------------------------------------------------------- registry


def _per_focus(evaluate: Callable[[GraphIndex, Node], Iterator[Row]]) -> Solver:
    def solve(index: GraphIndex, focus_nodes: Iterable[Node]) -> Iterator[Row]:
        for this in focus_nodes:
            yield from evaluate(index, this)

    solve.__name__ = evaluate.__name__.lstrip("_")
    solve.__doc__ = evaluate.__doc__
    return solve


_SOLVERS: dict[tuple[str, str], Solver] = {}
"""(shape IRI, first 16 hex digits of :func:`query_digest` of the select text) -> evaluator."""

# Digests of the sh:select texts in ontology/shapes/skills.ttl, tasks.ttl, spatial.ttl,
# storage.ttl, recognition.ttl and sequences.ttl; a test fails when a shapes file changes
# without its evaluator being checked again.
_REGISTERED: tuple[tuple[str, str, Callable[[GraphIndex, Node], Iterator[Row]]], ...] = (
    ("SkillInstanceShape", "3e078d45f2cf49c5", _required_missing),
    ("SkillInstanceShape", "db3ae12eb155c190", _undeclared_name),
    ("SkillInstanceShape", "5cf0fa3ebf5c83f2", _unknown_output),
    ("SkillInstanceShape", "8208f5aa35b55db7", _value_count),
    ("SkillInstanceShape", "7e712946c6a92764", _wrong_datatype),
    ("SkillInstanceShape", "7d8b021a2a6ec8c7", _not_finite),
    ("SkillInstanceShape", "df0056ff7e1fdf8f", _out_of_range),
    ("SkillInstanceShape", "ce09c65d12b3f431", _duplicate_name),
    ("TaskShape", "e2e18fc1cc44e941", _duplicate_index),
    ("TaskShape", "6a0972a228dfa676", _index_gap),
    ("SpatialThingShape", "28778c20687ecf4b", _missing_parent),
    ("SpatialThingShape", "f97c3fc4c27ff585", _missing_transform),
    ("WorldFrameShape", "8df48ba56a5a6413", _second_world),
    ("SpatialTreeShape", "704a894cb58ab2f8", _on_cycle),
    ("SpatialTreeShape", "6c3c451493e022d0", _dangling),
    ("TransformShape", "aeae8805a6952381", _non_unit_quaternion),
    ("PlaceShape", "cccf0e96209a11ad", _place_not_listed_back),
    ("PlaceShape", "54c9e4492fc69ca6", _place_not_in_storage_frame),
    ("PlaceShape", "2b0c95e1f031b927", _shared_place_index),
    ("OccupationShape", "f15aee3305d3493e", _place_occupied_twice),
    ("OccupationShape", "39a173337e989b73", _occupant_elsewhere),
    ("SegmentShape", "a597156f6b797ce1", _segment_reversed),
    ("SegmentShape", "8b77991bf7af588a", _segment_beyond_demonstration),
    ("SegmentShape", "b7c4535a009b9f9c", _segment_skill_not_a_type),
    ("SegmentShape", "258651da36b650e3", _scores_share_rank_or_skill),
    ("SkillScoreShape", "aedddc83b4f3a3ee", _score_skill_not_a_type),
    ("RecognizedTaskShape", "de49e978c5e9c9e1", _first_not_at_zero),
    ("RecognizedTaskShape", "ba413678da71dd5e", _steps_not_adjacent),
    ("RecognizedTaskShape", "11f55ef364f28747", _last_not_at_end),
    ("RecognizedTaskShape", "db1197ba52f84dab", _duplicate_edit_index),
    ("RecognizedTaskShape", "afcf6e6e44d9d492", _kept_after_undone),
    ("RecognizedSkillInstanceShape", "94a77b8bb660609c", _other_demonstration),
    ("RecognizedSkillInstanceShape", "b06448191606b16c", _segment_outside_demonstration),
    ("RecognizedSkillInstanceShape", "c04caab8ad54b688", _typed_as_another_skill),
)
for _shape, _prefix, _evaluate in _REGISTERED:
    _SOLVERS[(_SHAPES + _shape, _prefix)] = _per_focus(_evaluate)


def solver_for(shape: Node, select_text: str) -> Solver | None:
    """The native evaluator of this shape's constraint, or ``None`` (pySHACL runs it)."""
    return _SOLVERS.get((str(shape), query_digest(select_text)[:16]))
