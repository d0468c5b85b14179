"""Task graphs in the KB (thesis 7.3, Fig. 7.17): start, decision states and end as
nodes, actions as edges.

A task graph is a ``fof:TaskGraph`` (a ``fof:Task``) with its nodes
(``fof:hasDecisionState``, each a ``fof:DecisionState`` with a ``fof:stateKind`` start,
decision or end) and its actions (``fof:hasAction``, each a ``fof:Action`` from one state to
another, optionally naming the skill instances it runs by ``fof:actionStep``)::

    :graph a fof:TaskGraph ; fof:hasDecisionState :graph_start , :graph_d1 , :graph_end ;
        fof:hasAction :graph_take .
    :graph_start a fof:DecisionState ; fof:stateKind "start" ; rdfs:label "start" .
    :graph_take a fof:Action ; fof:fromState :graph_start ; fof:toState :graph_d1 ;
        rdfs:label "take the box" .

``fofsh:TaskGraphShape`` checks one start, an end, no cycle and no dead end. This module
writes and reads the graph (:class:`TaskGraphRecord`) and draws it
(:func:`fof_framework.graph_render.to_svg`).
"""

from __future__ import annotations

from dataclasses import dataclass

from rdflib import Literal, URIRef

from ..graph_render import Edge, Node, layers
from .backend import Triple
from .core import KBCore
from .errors import KBError
from .namespaces import FOF, OWL, RDF, RDFS, TASK

__all__ = [
    "GraphAction",
    "GraphState",
    "TaskGraphRecord",
    "read_task_graph",
    "task_graph_triples",
    "task_graphs",
]


@dataclass(frozen=True)
class GraphState:
    """A node: identifier (letters, digits, ``_``, ``-``), kind (start/decision/end), label."""

    id: str
    kind: str
    label: str = ""


@dataclass(frozen=True)
class GraphAction:
    """An edge: identifier, the states it joins, a label."""

    id: str
    source: str
    target: str
    label: str = ""


@dataclass(frozen=True)
class TaskGraphRecord:
    """A task graph: name, states and actions (see the module docstring)."""

    name: str
    states: tuple[GraphState, ...]
    actions: tuple[GraphAction, ...]

    def check(self) -> None:
        """The rules of ``fofsh:TaskGraphShape`` before anything is written.

        Raises:
            KBError: duplicate or malformed identifiers, an unknown kind or state, not
                exactly one start, no end, a cycle, a state without outgoing actions, an
                end with outgoing actions, an end unreachable from the start.
        """
        ids = [s.id for s in self.states] + [a.id for a in self.actions]
        bad = [i for i in ids if not i or not all(c.isalnum() or c in "_-" for c in i)]
        if bad or len(set(ids)) != len(ids):
            raise KBError(
                f"task graph {self.name!r}: state and action identifiers must be unique and "
                f"use letters, digits, '_' and '-'; got {sorted(ids)}"
            )
        kinds = {s.id: s.kind for s in self.states}
        unknown = sorted(k for k in kinds.values() if k not in ("start", "decision", "end"))
        if unknown:
            raise KBError(f"task graph {self.name!r}: unknown state kinds {unknown}")
        starts = [s for s, k in kinds.items() if k == "start"]
        if len(starts) != 1 or "end" not in kinds.values():
            raise KBError(
                f"task graph {self.name!r} needs exactly one start state and an end state; "
                f"has {len(starts)} start(s)"
            )
        for action in self.actions:
            for end in (action.source, action.target):
                if end not in kinds:
                    raise KBError(
                        f"task graph {self.name!r}: action {action.id!r}: no state {end!r}"
                    )
        try:
            layers(self.nodes(), self.edges())
        except ValueError as exc:
            raise KBError(f"task graph {self.name!r}: {exc}") from None
        sources = {a.source for a in self.actions}
        dead = sorted(s for s, k in kinds.items() if k != "end" and s not in sources)
        if dead:
            raise KBError(
                f"task graph {self.name!r}: state(s) {dead} have no outgoing action; only an "
                "end state may end the graph"
            )
        leaving = sorted(s for s, k in kinds.items() if k == "end" and s in sources)
        if leaving:
            raise KBError(f"task graph {self.name!r}: end node(s) {leaving} have outgoing actions")
        reached, frontier = {starts[0]}, [starts[0]]
        while frontier:
            state = frontier.pop()
            for action in self.actions:
                if action.source == state and action.target not in reached:
                    reached.add(action.target)
                    frontier.append(action.target)
        unreachable = sorted(s for s, k in kinds.items() if k == "end" and s not in reached)
        if unreachable:
            raise KBError(
                f"task graph {self.name!r}: end node(s) {unreachable} unreachable from the start"
            )

    def nodes(self) -> list[Node]:
        """The states as drawing nodes."""
        return [Node(s.id, s.label or s.id, s.kind) for s in self.states]

    def edges(self) -> list[Edge]:
        """The actions as drawing edges."""
        return [Edge(a.source, a.target, a.label or a.id) for a in self.actions]


def _iri(name: str, local: str | None = None) -> URIRef:
    return URIRef(f"{TASK}{name}#{local or 'task'}")


def task_graph_triples(graph: TaskGraphRecord) -> tuple[URIRef, list[Triple]]:
    """The triples of a task graph (checked first, :meth:`TaskGraphRecord.check`)."""
    graph.check()
    iri = _iri(graph.name)
    triples: list[Triple] = [
        (iri, RDF.type, FOF.TaskGraph),
        (iri, RDF.type, OWL.NamedIndividual),
        (iri, RDFS.label, Literal(graph.name)),
    ]
    for state in graph.states:
        node = _iri(graph.name, f"state_{state.id}")
        triples += [
            (iri, FOF.hasDecisionState, node),
            (node, RDF.type, FOF.DecisionState),
            (node, FOF.stateKind, Literal(state.kind)),
            (node, RDFS.label, Literal(state.label or state.id)),
        ]
    for action in graph.actions:
        node = _iri(graph.name, f"action_{action.id}")
        triples += [
            (iri, FOF.hasAction, node),
            (node, RDF.type, FOF.Action),
            (node, FOF.fromState, _iri(graph.name, f"state_{action.source}")),
            (node, FOF.toState, _iri(graph.name, f"state_{action.target}")),
            (node, RDFS.label, Literal(action.label or action.id)),
        ]
    return iri, triples


def task_graphs(kb: KBCore) -> list[URIRef]:
    """The task graphs (``fof:TaskGraph``) in the KB, sorted by IRI."""
    found = {s for s, _, _ in kb.backend.triples((None, RDF.type, FOF.TaskGraph))}
    return sorted((s for s in found if isinstance(s, URIRef)), key=str)


def read_task_graph(kb: KBCore, iri: URIRef) -> TaskGraphRecord:
    """The task graph ``iri`` of the KB (inverse of :func:`task_graph_triples`).

    Raises:
        KBError: not a task graph, or a state or action without its kind or states.
    """
    if not any(True for _ in kb.backend.triples((iri, RDF.type, FOF.TaskGraph))):
        raise KBError(f"{kb.qname(iri)} is not a fof:TaskGraph")

    def local(node: object) -> str:
        text = str(node).rsplit("#", 1)[-1].rsplit("/", 1)[-1]
        for prefix in ("state_", "action_"):
            text = text.removeprefix(prefix)
        return text

    def label(node: object, default: str) -> str:
        found = kb.backend.value(node, RDFS.label)  # type: ignore[arg-type]
        return default if found is None else str(found)

    states = []
    for _, _, node in kb.backend.triples((iri, FOF.hasDecisionState, None)):
        kind = kb.backend.value(node, FOF.stateKind)
        if kind is None:
            raise KBError(f"decision state {kb.qname(node)} lacks fof:stateKind")
        states.append(GraphState(local(node), str(kind), label(node, local(node))))
    actions = []
    for _, _, node in kb.backend.triples((iri, FOF.hasAction, None)):
        source, target = (kb.backend.value(node, p) for p in (FOF.fromState, FOF.toState))
        if source is None or target is None:
            raise KBError(f"action {kb.qname(node)} needs fof:fromState and fof:toState")
        actions.append(GraphAction(local(node), local(source), local(target), label(node, "")))
    name = str(iri).split("#", 1)[0].rsplit("/", 1)[-1]
    order = {"start": 0, "decision": 1, "end": 2}
    states.sort(key=lambda s: (order.get(s.kind, 3), s.id))
    actions.sort(key=lambda a: a.id)
    return TaskGraphRecord(name, tuple(states), tuple(actions))
