"""DOT and SVG drawings of small directed acyclic graphs (task graphs, relation trees)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fof_framework.graph_render import Edge, Node, layers, to_dot, to_svg

NODES = [
    Node("start", "S", "start"),
    Node("d1", "D1", "decision"),
    Node("end", "E", "end"),
    Node("extra", 'a "quoted" <node>'),
]
EDGES = [
    Edge("start", "d1", "take box"),
    Edge("d1", "end", "to shelf"),
    Edge("d1", "extra", "smaller box"),
    Edge("extra", "end"),
]
SVG = "{http://www.w3.org/2000/svg}"


def test_layers_are_longest_paths_from_the_sources() -> None:
    assert layers(NODES, EDGES) == {"start": 0, "d1": 1, "extra": 2, "end": 3}


def test_the_svg_is_well_formed_and_names_every_node_and_edge() -> None:
    root = ET.fromstring(to_svg(NODES, EDGES, title="task graph"))
    texts = ["".join(t.itertext()) for t in root.iter(f"{SVG}text")]
    for label in ("S", "D1", "E", 'a "quoted" <node>', "take box", "smaller box", "task graph"):
        assert label in texts
    assert len(list(root.iter(f"{SVG}line"))) == len(EDGES)


def test_the_dot_text_quotes_labels() -> None:
    dot = to_dot(NODES, EDGES, name="g")
    assert dot.startswith('digraph "g" {')
    assert '"extra" [label="a \\"quoted\\" <node>", shape=box, style=rounded];' in dot
    assert '"d1" -> "extra" [label="smaller box"];' in dot


@pytest.mark.parametrize(
    ("nodes", "edges", "message"),
    [
        (NODES, [*EDGES, Edge("end", "start")], "cycle"),
        (NODES, [Edge("start", "nowhere")], "no node 'nowhere'"),
        ([Node("a"), Node("a")], [], "unique"),
        ([Node("a", kind="hexagon")], [], "kind"),
    ],
)
def test_bad_graphs_are_refused(nodes, edges, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        to_svg(nodes, edges)


@given(st.lists(st.tuples(st.integers(0, 7), st.integers(0, 7)), max_size=20))
def test_every_edge_of_a_dag_goes_to_a_later_layer(pairs) -> None:
    nodes = [Node(str(i)) for i in range(8)]
    edges = [Edge(str(a), str(b)) for a, b in pairs if a < b]  # acyclic by construction
    layer = layers(nodes, edges)
    assert all(layer[e.target] > layer[e.source] for e in edges)
    ET.fromstring(to_svg(nodes, edges))
