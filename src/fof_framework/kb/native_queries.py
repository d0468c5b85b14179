"""Index-based implementations of the hot named queries for the in-memory backend.

rdflib's SPARQL engine spends ~50–100 µs per intermediate solution, too slow for the
named queries at 10 000 artifacts (target ≤ 5 ms). These functions answer the same
queries with direct triple-index lookups and return exactly the rows, in exactly the
order, that the SPARQL text in :mod:`fof_framework.kb.queries` defines — the SPARQL stays
the specification (and what a remote endpoint runs); ``tests/test_named_queries.py``
checks both agree on every query and binding.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import Any

from rdflib import Graph, Literal, URIRef
from rdflib.term import Node

from .namespaces import FOF, RDF, RDFS

_Row = tuple[Node | None, ...]
Rows = tuple[tuple[str, ...], list[_Row]]
_Search = Iterator[_Row | None]
_DONE: _Row = (Literal("done"),)
"""Marks a search that finished without a row (a tuple no real row equals)."""


def _index(graph: Graph, place: Node) -> Node | None:
    return graph.value(place, FOF.placeIndex)


def _order_key(*terms: Node | None) -> tuple[Any, ...]:
    # SPARQL ORDER BY: unbound first, then numbers by value, then IRIs by their string.
    key: list[Any] = []
    for term in terms:
        if term is None:
            key.append((0, 0, ""))
        elif isinstance(term, Literal) and isinstance(term.toPython(), int | float):
            key.append((1, term.toPython(), ""))
        else:
            key.append((2, 0, str(term)))
    return tuple(key)


def _occupant(graph: Graph, place: Node) -> list[tuple[Node, Node]]:
    """(occupation, artifact) pairs of a place."""
    pairs: list[tuple[Node, Node]] = []
    for occupation in graph.subjects(FOF.ofPlace, place):
        pairs.extend((occupation, artifact) for artifact in graph.subjects(FOF.causes, occupation))
    return pairs


def artifacts_of_design_in_storage(graph: Graph, b: Mapping[str, Node]) -> Rows:
    rows: list[_Row] = []
    for place in graph.subjects(FOF.placeOf, b["storage"]):
        for _, artifact in _occupant(graph, place):
            if (artifact, FOF.idealizedByDesign, b["design"]) in graph:
                rows.append((artifact, place, _index(graph, place)))
    rows.sort(key=lambda r: _order_key(r[2], r[1]))
    return ("artifact", "place", "index"), rows


def next_artifact_in_storage(graph: Graph, b: Mapping[str, Node]) -> Rows:
    # the places in order first, then the first one holding the design: a full storage
    # answers at its first place instead of after looking at every occupant
    places = [(_index(graph, p), p) for p in graph.subjects(FOF.placeOf, b["storage"])]
    places.sort(key=lambda r: _order_key(r[0], r[1]))
    for index, place in places:
        for _, artifact in _occupant(graph, place):
            if (artifact, FOF.idealizedByDesign, b["design"]) in graph:
                return ("artifact", "place", "index"), [(artifact, place, index)]
    return ("artifact", "place", "index"), []


def artifacts_of_design(graph: Graph, b: Mapping[str, Node]) -> Rows:
    rows: list[tuple[Node | None, ...]] = []
    for artifact in graph.subjects(FOF.idealizedByDesign, b["design"]):
        stored = [
            (artifact, place, storage, _index(graph, place))
            for occupation in graph.objects(artifact, FOF.causes)
            for place in graph.objects(occupation, FOF.ofPlace)
            for storage in graph.objects(place, FOF.placeOf)
        ]
        rows.extend(stored or [(artifact, None, None, None)])
    rows.sort(key=lambda r: _order_key(r[2], r[3], r[0]))
    return ("artifact", "place", "storage", "index"), rows


def _supply_storages(graph: Graph) -> set[Node]:
    """Instances of fof:StorageDevice or its subclasses, fixtures excluded."""
    classes = set(graph.transitive_subjects(RDFS.subClassOf, FOF.StorageDevice))
    storages = {s for cls in classes for s in graph.subjects(RDF.type, cls)}
    return {s for s in storages if (s, RDF.type, FOF.Fixture) not in graph}


def _scan_artifacts(graph: Graph, design: Node, supply: set[Node]) -> _Search:
    """Every stored artifact of the design, then the best (storage, index, place)."""
    rows: list[_Row] = []
    for artifact in graph.subjects(FOF.idealizedByDesign, design):
        for occupation in graph.objects(artifact, FOF.causes):
            for place in graph.objects(occupation, FOF.ofPlace):
                for storage in graph.objects(place, FOF.placeOf):
                    if storage in supply:
                        rows.append((artifact, place, storage, _index(graph, place)))
        yield None
    rows.sort(key=lambda r: _order_key(r[2], r[3], r[1]))
    yield rows[0] if rows else _DONE


def _scan_storages(graph: Graph, design: Node, supply: set[Node]) -> _Search:
    """Storages in IRI order; the first holding an artifact of the design has the answer."""
    for storage in sorted(supply, key=str):
        rows: list[_Row] = []
        for place in graph.subjects(FOF.placeOf, storage):
            for _, artifact in _occupant(graph, place):
                if (artifact, FOF.idealizedByDesign, design) in graph:
                    rows.append((artifact, place, storage, _index(graph, place)))
            yield None
        if rows:
            rows.sort(key=lambda r: _order_key(r[3], r[1]))
            yield rows[0]
            return
    yield _DONE


def next_artifact(graph: Graph, b: Mapping[str, Node]) -> Rows:
    """Two searches run interleaved; the first to finish answers.

    Scanning the design's artifacts costs time proportional to how many there are;
    scanning storages in IRI order stops at the first storage that holds one. Either
    can be far cheaper. The storage scan gets two steps per artifact step (storages of
    one design usually come early), so the pair costs at most three times the cheaper.
    """
    supply = _supply_storages(graph)
    by_storage = _scan_storages(graph, b["design"], supply)
    searches = [_scan_artifacts(graph, b["design"], supply), by_storage, by_storage]
    while True:
        for search in searches:
            row = next(search)
            if row is not None:
                variables = ("artifact", "place", "storage", "index")
                return variables, [] if row is _DONE else [row]


def free_places(graph: Graph, b: Mapping[str, Node]) -> Rows:
    rows: list[_Row] = [
        (place, _index(graph, place))
        for place in graph.subjects(FOF.placeOf, b["storage"])
        if next(graph.subjects(FOF.ofPlace, place), None) is None
    ]
    rows.sort(key=lambda r: _order_key(r[1], r[0]))
    return ("place", "index"), rows


def grasp_set(graph: Graph, b: Mapping[str, Node]) -> Rows:
    rows: list[_Row] = []
    for grasp_set_node in graph.objects(b["design"], FOF.hasGraspSet):
        for grasp in graph.objects(grasp_set_node, FOF.hasGrasp):
            widths: list[Node | None] = [*graph.objects(grasp, FOF.graspWidth)] or [None]
            ways: list[tuple[Node | None, ...]] = [
                (kind, waypoint, seq)
                for kind in (FOF.approachPath, FOF.departurePath)
                for path in graph.objects(grasp, kind)
                for waypoint in graph.objects(path, FOF.hasWaypoint)
                for seq in graph.objects(waypoint, FOF.sequenceIndex)
            ]
            for width in widths:
                rows.extend((grasp, width, *way) for way in ways or [(None, None, None)])
    rows.sort(key=lambda r: _order_key(r[0], r[2], r[4]))
    return ("grasp", "width", "pathKind", "waypoint", "seq"), rows


_SKILL_KINDS = (FOF.ContactSkill, FOF.ManipulationSkill, FOF.Skill)


def skill_library(graph: Graph, b: Mapping[str, Node]) -> Rows:
    rows: list[tuple[Node | None, ...]] = []
    for skill, name in graph.subject_objects(FOF.skillName):
        for kind in graph.objects(skill, RDFS.subClassOf):
            if kind not in _SKILL_KINDS:
                continue
            labels: list[Node | None] = [*graph.objects(skill, RDFS.label)] or [None]
            comments: list[Node | None] = [*graph.objects(skill, RDFS.comment)] or [None]
            params: list[tuple[Node | None, ...]] = []
            for param in graph.objects(skill, FOF.declaresParameter):
                for param_name in graph.objects(param, FOF.parameterName):
                    params.append(
                        (
                            param,
                            param_name,
                            graph.value(param, RDFS.label),
                            graph.value(param, FOF.parameterDatatype),
                            graph.value(param, FOF.parameterRange),
                            graph.value(param, FOF.defaultValue),
                            graph.value(param, FOF.required),
                            graph.value(param, FOF.unit),
                            graph.value(param, FOF.sequenceIndex),
                        )
                    )
            for label in labels:
                for comment in comments:
                    for param_row in params or [(None,) * 9]:
                        rows.append((skill, name, label, comment, kind, *param_row))
    rows.sort(key=lambda r: _order_key(r[1], r[13], r[6]))
    variables = (
        "skill", "name", "label", "comment", "kind", "param", "paramName", "paramLabel",
        "datatype", "range", "default", "required", "unit", "order",
    )  # fmt: skip
    return variables, rows


NATIVE_QUERIES: dict[str, tuple[tuple[str, ...], Callable[[Graph, Mapping[str, Node]], Rows]]] = {
    "artifacts_of_design_in_storage": (("design", "storage"), artifacts_of_design_in_storage),
    "next_artifact_in_storage": (("design", "storage"), next_artifact_in_storage),
    "artifacts_of_design": (("design",), artifacts_of_design),
    "next_artifact": (("design",), next_artifact),
    "free_places": (("storage",), free_places),
    "grasp_set": (("design",), grasp_set),
    "skill_library": ((), skill_library),
}
"""Named query → (the exact set of bound variables it serves, implementation)."""


def run(graph: Graph, name: str, bindings: Mapping[str, Node]) -> Rows | None:
    """Rows of a named query, or ``None`` when no native form serves these bindings."""
    entry = NATIVE_QUERIES.get(name)
    if entry is None or set(entry[0]) != set(bindings):
        return None
    if not all(isinstance(v, URIRef) for v in bindings.values()):
        return None
    return entry[1](graph, bindings)
