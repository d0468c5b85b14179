"""Task graphs (thesis 7.3, Fig. 7.17) in the KB and drawn by ``fof task graph``."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from rdflib import Graph

from fof_framework.kb import KBError, KnowledgeBase
from fof_framework.kb.task_graphs import (
    GraphAction,
    GraphState,
    TaskGraphRecord,
    read_task_graph,
    task_graph_triples,
)

from ..conftest import run_fof

SORTING = TaskGraphRecord(
    "box_sorting",
    (
        GraphState("start", "start", "start"),
        GraphState("d1", "decision", "box size?"),
        GraphState("end", "end", "end"),
    ),
    (
        GraphAction("a0", "d1", "end", "nominal box to shelf"),
        GraphAction("a1", "d1", "end", "smaller box to bin"),
        GraphAction("take", "start", "d1", "take the box"),
    ),
)


def test_a_task_graph_round_trips_through_the_kb_and_validates(kb: KnowledgeBase) -> None:
    iri, triples = task_graph_triples(SORTING)
    kb.backend.apply(add=triples)
    assert read_task_graph(kb, iri) == SORTING
    assert kb.validate().conforms


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"actions": (*SORTING.actions[:2], GraphAction("back", "end", "start"))}, "outgoing"),
        (
            {"actions": (*SORTING.actions, GraphAction("loop", "end", "d1"))},
            "cycle",
        ),
        ({"states": (*SORTING.states, GraphState("s2", "start"))}, "exactly one start"),
        ({"states": (*SORTING.states, GraphState("d2", "decision"))}, "no outgoing action"),
        ({"actions": (GraphAction("x", "start", "nowhere"),)}, "no state 'nowhere'"),
        ({"states": (*SORTING.states, GraphState("d1", "decision"))}, "unique"),
        ({"states": (*SORTING.states, GraphState("end2", "end"))}, r"\['end2'\] unreachable"),
    ],
)
def test_bad_graphs_are_refused_before_anything_is_written(change, message: str) -> None:
    with pytest.raises(KBError, match=message):
        task_graph_triples(dataclasses.replace(SORTING, **change))


def test_fof_task_graph_draws_svg_and_dot(tmp_path: Path) -> None:
    _, triples = task_graph_triples(SORTING)
    graph = Graph()
    for triple in triples:
        graph.add(triple)
    source = tmp_path / "sorting.ttl"
    source.write_text(graph.serialize(format="turtle"), encoding="utf-8")
    svg = tmp_path / "sorting.svg"
    result = run_fof("task", "graph", str(source), "--out", str(svg))
    assert result.returncode == 0, result.stderr
    text = svg.read_text()
    assert text.startswith("<svg") and "smaller box to bin" in text and "box size?" in text
    dot = tmp_path / "sorting.dot"
    assert run_fof("task", "graph", str(source), "--out", str(dot)).returncode == 0
    assert '"d1" -> "end" [label="nominal box to shelf"];' in dot.read_text()
    bad = run_fof("task", "graph", str(source), "--out", str(tmp_path / "g.png"))
    assert bad.returncode == 2 and ".svg" in bad.stderr
    empty = tmp_path / "empty.ttl"
    empty.write_text("", encoding="utf-8")
    none = run_fof("task", "graph", str(empty), "--out", str(svg))
    assert none.returncode == 1 and "expected one fof:TaskGraph" in none.stderr
