"""Small directed acyclic graphs as Graphviz DOT text and as stand-alone SVG.

Task graphs (thesis 7.3, Fig. 7.17h: start, decision states, end; actions as labelled
edges) and relation trees (Fig. 6.9) are drawn without Graphviz: the SVG is laid out
here in layers by longest path from the sources, so `fof task graph … --out g.svg`
needs no system package. The DOT text renders the same graph with Graphviz where it is
installed (``dot -Tpdf g.dot``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from xml.sax.saxutils import escape

__all__ = ["Edge", "Node", "layers", "to_dot", "to_svg"]

KINDS = ("start", "decision", "end", "node")
"""Node kinds: start (filled circle), decision (diamond), end (double circle), node (box)."""


@dataclass(frozen=True)
class Node:
    """A node: identifier, label and kind (:data:`KINDS`)."""

    id: str
    label: str = ""
    kind: str = "node"


@dataclass(frozen=True)
class Edge:
    """A directed edge with an optional label."""

    source: str
    target: str
    label: str = ""


def _check(nodes: Sequence[Node], edges: Sequence[Edge]) -> dict[str, Node]:
    by_id = {n.id: n for n in nodes}
    if len(by_id) != len(nodes):
        raise ValueError("node identifiers must be unique")
    for node in nodes:
        if node.kind not in KINDS:
            raise ValueError(f"node {node.id!r}: kind {node.kind!r} is not one of {KINDS}")
    for edge in edges:
        for end in (edge.source, edge.target):
            if end not in by_id:
                raise ValueError(f"edge {edge.source!r} -> {edge.target!r}: no node {end!r}")
    return by_id


def layers(nodes: Sequence[Node], edges: Sequence[Edge]) -> dict[str, int]:
    """The layer of every node: its longest path from a source.

    Raises:
        ValueError: unknown nodes in an edge, or a cycle.
    """
    _check(nodes, edges)
    incoming = {n.id: 0 for n in nodes}
    for edge in edges:
        incoming[edge.target] += 1
    layer = {n.id: 0 for n in nodes}
    ready = [n.id for n in nodes if incoming[n.id] == 0]
    seen = 0
    while ready:
        node = ready.pop(0)
        seen += 1
        for edge in edges:
            if edge.source == node:
                layer[edge.target] = max(layer[edge.target], layer[node] + 1)
                incoming[edge.target] -= 1
                if incoming[edge.target] == 0:
                    ready.append(edge.target)
    if seen != len(nodes):
        raise ValueError("the graph has a cycle; only acyclic graphs are drawn")
    return layer


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(nodes: Sequence[Node], edges: Sequence[Edge], *, name: str = "graph") -> str:
    """Graphviz DOT text of the graph (left to right)."""
    _check(nodes, edges)
    shapes = {
        "start": "shape=circle, style=filled, fillcolor=black, fontcolor=white",
        "decision": "shape=diamond",
        "end": "shape=doublecircle",
        "node": "shape=box, style=rounded",
    }
    lines = [f"digraph {_quote(name)} {{", "  rankdir=LR;"]
    for node in nodes:
        lines.append(
            f"  {_quote(node.id)} [label={_quote(node.label or node.id)}, {shapes[node.kind]}];"
        )
    for edge in edges:
        label = f" [label={_quote(edge.label)}]" if edge.label else ""
        lines.append(f"  {_quote(edge.source)} -> {_quote(edge.target)}{label};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def to_svg(nodes: Sequence[Node], edges: Sequence[Edge], *, title: str = "") -> str:
    """A stand-alone SVG of the graph: layers left to right, edges with arrowheads and
    labels at their middle.

    Raises:
        ValueError: unknown nodes in an edge, or a cycle.
    """
    layer = layers(nodes, edges)
    column: dict[int, list[str]] = {}
    for node in nodes:
        column.setdefault(layer[node.id], []).append(node.id)
    dx, dy, margin = 200.0, 90.0, 60.0
    top = 30.0 if title else 0.0
    rows = max((len(c) for c in column.values()), default=1)
    position = {}
    for depth, ids in column.items():
        for row, node_id in enumerate(ids):
            offset = (rows - len(ids)) * dy / 2
            position[node_id] = (margin + depth * dx, top + margin + offset + row * dy)
    width = margin * 2 + dx * max(column, default=0) + 80
    height = top + margin * 2 + dy * (rows - 1)
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
        f'viewBox="0 0 {width:.0f} {height:.0f}" font-family="sans-serif" font-size="12">',
        '<defs><marker id="arrow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="8" '
        'markerHeight="8" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z"/></marker>'
        "</defs>",
    ]
    if title:
        out.append(f'<text x="{margin:.0f}" y="20" font-size="14">{escape(title)}</text>')
    radius = 22.0
    for edge in edges:
        (x1, y1), (x2, y2) = position[edge.source], position[edge.target]
        length = max(((x2 - x1) ** 2 + (y2 - y1) ** 2) ** 0.5, 1e-9)
        ux, uy = (x2 - x1) / length, (y2 - y1) / length
        out.append(
            f'<line x1="{x1 + ux * radius:.1f}" y1="{y1 + uy * radius:.1f}" '
            f'x2="{x2 - ux * radius:.1f}" y2="{y2 - uy * radius:.1f}" stroke="black" '
            'marker-end="url(#arrow)"/>'
        )
        if edge.label:
            out.append(
                f'<text x="{(x1 + x2) / 2:.1f}" y="{(y1 + y2) / 2 - 6:.1f}" '
                f'text-anchor="middle" fill="#5b4a9e">{escape(edge.label)}</text>'
            )
    for node in nodes:
        x, y = position[node.id]
        label = escape(node.label or node.id)
        if node.kind == "start":
            out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{radius}" fill="black"/>')
            out.append(
                f'<text x="{x:.1f}" y="{y + 4:.1f}" text-anchor="middle" '
                f'fill="white">{label}</text>'
            )
            continue
        if node.kind == "end":
            out.append(
                f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{radius}" fill="white" stroke="black"/>'
            )
            out.append(
                f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{radius - 4}" fill="none" stroke="black"/>'
            )
        elif node.kind == "decision":
            r = radius + 4
            points = (
                f"{x:.1f},{y - r:.1f} {x + r:.1f},{y:.1f} {x:.1f},{y + r:.1f} {x - r:.1f},{y:.1f}"
            )
            out.append(f'<polygon points="{points}" fill="#fff7d6" stroke="black"/>')
        else:
            out.append(
                f'<rect x="{x - 40:.1f}" y="{y - 16:.1f}" width="80" height="32" rx="8" '
                'fill="#eef4ff" stroke="black"/>'
            )
        out.append(f'<text x="{x:.1f}" y="{y + 4:.1f}" text-anchor="middle">{label}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"
