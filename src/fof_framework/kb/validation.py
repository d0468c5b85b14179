"""SHACL validation of the knowledge base (thesis Sec. 8.1.4).

The integrity constraints of the Factory-of-the-Future knowledge base (spatial tree
rooted at ``fof:world``, unit-quaternion transforms, designs with geometry and grasp sets,
places, occupations, skill parameters, totally ordered tasks) are SHACL shapes in
``ontology/shapes/*.ttl``. :func:`validate_graph` runs them with pySHACL and turns the
SHACL results graph into a sorted, immutable :class:`ValidationReport`.

Validation runs without inference (``inference="none"``): class membership comes from
``sh:targetClass`` / ``sh:class`` semantics (which follow ``rdfs:subClassOf`` in the data
graph) and from ``rdf:type/rdfs:subClassOf*`` in the SHACL-SPARQL constraints, so the data
graph must contain the TBox ``fof.ttl``.

Performance: pySHACL runs a SHACL-SPARQL constraint once per focus node and hands rdflib
the query *text* each time; rdflib re-parses it on every call (about 15 ms). The data
graph is therefore copied into a graph whose ``query`` method parses each distinct query
text only once (:class:`_PreparedQueryGraph`), which makes a full workcell validate in a
fraction of a second. The copy also guarantees that the caller's graph is never touched.
Evaluating the small queries is still several milliseconds each, once per focus node:
the SPARQL constraints of the shapes whose focus nodes grow with a task or a workcell
run as native evaluators instead (:mod:`.native_constraints`, same report, decision
0006), taken out of the shapes graph pySHACL gets and turned into results here the way
pySHACL's ``SPARQLConstraintComponent`` builds them.

Robustness: rdflib parses ``"NaN"^^xsd:decimal`` to ``Decimal("NaN")``, and pySHACL's
range constraints (``sh:minInclusive`` ...) then raise ``decimal.InvalidOperation``
instead of reporting a violation. Such literals (non-finite ``xsd:decimal`` values are
ill-typed in XSD anyway) are left out of the validated copy and reported as violations
of the pseudo shape ``fofsh:IllTypedLiteralCheck`` (not in the shapes files).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from decimal import Decimal
from functools import lru_cache
from pathlib import Path
from typing import Any

import pyshacl
import rdflib
from rdflib import RDF, BNode, Graph, Literal, URIRef
from rdflib.collection import Collection
from rdflib.plugins.sparql.sparql import Query
from rdflib.term import Identifier, Node

from .. import resources
from . import parse_cache
from .namespaces import PREFIXES, SH
from .native_constraints import GraphIndex, Solver, solver_for

__all__ = ["ValidationReport", "Violation", "load_shapes", "validate_graph"]

_SHAPES_NS = rdflib.Namespace("https://w3id.org/fof_framework/shapes#")
"""Namespace of the named shapes in ``ontology/shapes/*.ttl`` (prefix ``fofsh:``)."""

_ILL_TYPED_LITERAL_SHAPE = str(_SHAPES_NS.IllTypedLiteralCheck)
"""Shape IRI reported for literals that pySHACL cannot compare (see module docstring)."""

_PLACEHOLDER = re.compile(r"\{[?$](this|value|path)\}")
_COMPACT_PREFIXES: tuple[tuple[str, str], ...] = tuple(
    sorted(
        ((str(ns), prefix) for prefix, ns in {**PREFIXES, "fofsh": _SHAPES_NS}.items()),
        key=lambda item: -len(item[0]),
    )
)


@dataclass(frozen=True)
class Violation:
    """One SHACL validation result.

    Attributes:
        focus_node: the focus node: an IRI as a plain string, a blank node as ``_:id``
            (the id of the blank node in the validated graph), a literal in N3.
        path: the result path as an IRI string (``^IRI`` for an inverse path, ``a/b`` for
            a sequence), or ``None`` for node-level constraints without a path.
        constraint: local name of the constraint component, e.g.
            ``"MinCountConstraintComponent"`` or ``"SPARQLConstraintComponent"``.
        shape: IRI of the source shape; for an anonymous property shape the IRI of the
            named shape it belongs to.
        message: the ``sh:resultMessage`` (several are joined with ``"; "``), with
            ``{$this}``, ``{$value}`` and ``{$path}`` filled in, or a generated message.
        severity: ``"Violation"``, ``"Warning"`` or ``"Info"``.
        value: the offending value node (same formatting as ``focus_node``), if any.
    """

    focus_node: str
    path: str | None
    constraint: str
    shape: str
    message: str
    severity: str
    value: str | None = None


def _line(violation: Violation) -> str:
    """One readable line: ``<focus> [<path>] <shape>/<constraint>: <message>``."""
    path = f" [{_compact(violation.path)}]" if violation.path else ""
    return (
        f"{_compact(violation.focus_node)}{path} {_compact(violation.shape)}/"
        f"{violation.constraint}: {violation.message}"
    )


@dataclass(frozen=True)
class ValidationReport:
    """Outcome of :func:`validate_graph`: conformance flag and the sorted violations."""

    conforms: bool
    violations: tuple[Violation, ...]

    def lines(self) -> list[str]:
        """One readable line per violation: ``<focus> [<path>] <shape>/<constraint>: <message>``.

        IRIs in the known namespaces (``fof:``, ``vw:``, ``fofsh:`` ...) are shortened to
        prefixed names; the ``[<path>]`` part is left out when the result has no path.
        """
        return [_line(violation) for violation in self.violations]

    def __str__(self) -> str:
        if self.conforms and not self.violations:
            return "Validation: the graph conforms to all shapes."
        count = len(self.violations)
        header = f"Validation: {count} result{'s' if count != 1 else ''}"
        return "\n".join([header + ":", *("  " + line for line in self.lines())])


# ---------------------------------------------------------------------------- shapes


def load_shapes(paths: Iterable[Path] | None = None) -> Graph:
    """Load SHACL shapes into one graph.

    Args:
        paths: Turtle files to load; ``None`` loads every shipped shapes file
            (:func:`fof_framework.resources.shapes_files`).

    Returns:
        The shapes graph. The default graph is parsed once and cached; treat it as
        read-only (copy it before adding shapes).
    """
    if paths is None:
        return _default_shapes()
    return _parse_shapes(tuple(Path(p) for p in paths))


@lru_cache(maxsize=1)
def _default_shapes() -> Graph:
    return _parse_shapes(tuple(resources.shapes_files()))


def _parse_shapes(paths: tuple[Path, ...]) -> Graph:
    graph = Graph()
    for path in paths:
        graph += parse_cache.parse_turtle(path)
    return graph


# ------------------------------------------------------------------------ validation


class _PreparedQueryGraph(Graph):
    """Graph whose ``query`` parses each distinct SPARQL text once (see module docstring)."""

    def query(
        self,
        query_object: str | Query,
        processor: Any = "sparql",
        result: Any = "sparql",
        initNs: Mapping[str, Any] | None = None,  # noqa: N803 (rdflib's signature)
        initBindings: Mapping[str, Identifier] | None = None,  # noqa: N803
        use_store_provided: bool = True,
        **kwargs: Any,
    ) -> Any:
        if isinstance(query_object, str) and not initNs:
            query_object = _prepare(query_object)
        return super().query(
            query_object, processor, result, initNs, initBindings, use_store_provided, **kwargs
        )


def _prepare(text: str) -> Query:
    return parse_cache.prepare(text)


def _is_uncomparable(node: Node) -> bool:
    """True for literals pySHACL's range constraints crash on (NaN/INF ``xsd:decimal``)."""
    return (
        isinstance(node, Literal) and isinstance(node.value, Decimal) and not node.value.is_finite()
    )


def validate_graph(
    data: Graph | Iterable[tuple[Node, Node, Node]],
    shapes: Graph | None = None,
    *,
    native: bool = True,
    progress: Callable[[str], None] | None = None,
) -> ValidationReport:
    """Validate a knowledge-base graph against the SHACL shapes (thesis Sec. 8.1.4).

    Args:
        data: TBox (``fof.ttl``) plus ABox in one graph, or its triples. It is not
            modified (the triples are read once, into the graph pySHACL works on).
        shapes: shapes graph; default :func:`load_shapes` ``()``.
        native: evaluate the SHACL-SPARQL constraints that have a native evaluator
            (:mod:`fof_framework.kb.native_constraints`: skill instances, tasks, frames,
            transforms, places, occupations) in Python instead of through pySHACL; same
            report, linear in the size of tasks and workcells. ``False`` runs every
            constraint through pySHACL (the reference the evaluators are tested against).
        progress: called with a line saying what is being checked now.

    Returns:
        The report; violations sorted by focus node, path, message (then shape,
        constraint, value), so equal inputs give equal reports.
    """
    shapes_graph = load_shapes() if shapes is None else shapes
    work = _PreparedQueryGraph()
    pre_violations: list[Violation] = []
    triples = data.triples((None, None, None)) if isinstance(data, Graph) else data
    valid: list[tuple[Node, Node, Node, Graph]] = []
    for s, p, o in triples:
        if _is_uncomparable(o):
            pre_violations.append(
                Violation(
                    focus_node=_format(s),
                    path=str(p),
                    constraint="DatatypeConstraintComponent",
                    shape=_ILL_TYPED_LITERAL_SHAPE,
                    message=(
                        f"{_format(s)} has the ill-typed literal {o.n3()} for {p}; "
                        "xsd:decimal values must be finite numbers"
                    ),
                    severity="Violation",
                    value=_format(o),
                )
            )
            continue
        valid.append((s, p, o, work))
    work.addN(valid)
    # pySHACL adds a few RDFS triples (owl:Class rdfs:subClassOf rdfs:Class ...) to the
    # shapes graph it is given; validate against a copy so that the cached default graph
    # and caller-supplied graphs stay untouched.
    shapes_copy = Graph()
    shapes_copy += shapes_graph
    natives = _take_native_constraints(shapes_copy) if native else []
    if progress is not None:
        progress(f"validating {len(work):,} triples against the SHACL shapes")
    conforms, results, _text = pyshacl.validate(
        work,
        shacl_graph=shapes_copy,
        inference="none",
        abort_on_first=False,
        allow_infos=False,
        allow_warnings=False,
        meta_shacl=False,
        advanced=False,
        js=False,
        debug=False,
    )
    assert isinstance(results, Graph)
    violations = pre_violations + _read_results(results, shapes_graph, work)
    if progress is not None and natives:
        progress(f"checking the task and world constraints of {len(work):,} triples")
    index = GraphIndex(work)
    native_violations = [v for c in natives for v in c.violations(work, index)]
    violations += native_violations
    violations.sort(
        key=lambda v: (v.focus_node, v.path or "", v.message, v.shape, v.constraint, v.value or "")
    )
    return ValidationReport(
        conforms=bool(conforms) and not pre_violations and not native_violations,
        violations=tuple(violations),
    )


# ------------------------------------------------------------ native constraints

_SHAPE_REFERENCES = (
    SH.node,
    SH.property,
    SH.qualifiedValueShape,
    SH["not"],
    RDF.first,
)
"""Predicates through which a shape is used inside another shape (sh:and/or/xone lists
reference their members with rdf:first)."""


@dataclass(frozen=True)
class _NativeConstraint:
    """A SHACL-SPARQL constraint taken out of pySHACL's hands (see native_constraints)."""

    shape: URIRef
    constraint: Node
    solve: Solver
    messages: tuple[Literal, ...]
    shape_messages: tuple[Literal, ...]
    severity: str
    shapes: Graph

    def violations(self, data: Graph, index: GraphIndex) -> list[Violation]:
        """The results pySHACL would report, built the same way from the query's rows
        (``SPARQLConstraintComponent._evaluate_sparql_constraint``)."""
        rows_by_focus: dict[Node, list[tuple[Any, ...]]] = {}
        for row in self.solve(index, _focus_nodes(self.shapes, self.shape, data)):
            bound = dict(row)
            this = bound.pop("this")
            path = bound.pop("path", None)
            value = bound.pop("value", None)
            key = (this, path, value, tuple(sorted(bound.items())))
            seen = rows_by_focus.setdefault(this, [])
            if key not in seen:
                seen.append(key)
        found = []
        for keys in rows_by_focus.values():
            for this, path, value, extra in keys:
                value = this if value is None else value
                fields: dict[str, Node] = {**dict(extra), "this": this, "value": value}
                if path is not None:
                    fields["path"] = path
                templates = [m for m in self.messages if m not in self.shape_messages]
                texts = sorted(
                    {_substitute(str(m), fields) for m in (*templates, *self.shape_messages)}
                )
                focus_text = _format(this)
                value_text = _format(value)
                path_text = _format(path) if path is not None else None
                message = _message(
                    texts, "SPARQLConstraintComponent", this, data, value_text, path_text
                )
                found.append(
                    Violation(
                        focus_node=focus_text,
                        path=path_text,
                        constraint="SPARQLConstraintComponent",
                        shape=str(self.shape),
                        message=message,
                        severity=self.severity,
                        value=value_text,
                    )
                )
        return found


def _substitute(template: str, fields: Mapping[str, Node]) -> str:
    """pySHACL's message substitution: ``{?var}`` / ``{$var}`` -> ``str(term)``."""
    for name, term in fields.items():
        text = str(term)
        template = template.replace("{?" + name + "}", text).replace("{$" + name + "}", text)
    return template


def _take_native_constraints(shapes: Graph) -> list[_NativeConstraint]:
    """Remove the constraints with a native evaluator from ``shapes`` and return them.

    Only constraints of named node shapes that are not used inside other shapes, have
    plain targets (no SPARQL targets, no implicit class targets) and are not
    deactivated qualify; everything else stays with pySHACL.
    """
    taken = []
    for shape, constraint in list(shapes.subject_objects(SH.sparql)):
        if not isinstance(shape, URIRef) or (shape, RDF.type, SH.NodeShape) not in shapes:
            continue
        if any((None, predicate, shape) in shapes for predicate in _SHAPE_REFERENCES):
            continue
        if shapes.value(shape, SH.target) is not None or any(
            (shape, RDF.type, cls) in shapes for cls in (rdflib.RDFS.Class, rdflib.OWL.Class)
        ):
            continue
        if _is_true(shapes.value(shape, SH.deactivated)) or _is_true(
            shapes.value(constraint, SH.deactivated)
        ):
            continue
        select = shapes.value(constraint, SH.select)
        solve = solver_for(shape, str(select)) if select is not None else None
        if solve is None:
            continue
        severity = shapes.value(shape, SH.severity)
        taken.append(
            _NativeConstraint(
                shape=shape,
                constraint=constraint,
                solve=solve,
                messages=tuple(_literals(shapes.objects(constraint, SH.message))),
                shape_messages=tuple(_literals(shapes.objects(shape, SH.message))),
                severity=_local_name(severity) if severity is not None else "Violation",
                shapes=shapes,
            )
        )
        shapes.remove((shape, SH.sparql, constraint))
    return taken


def _literals(nodes: Iterable[Node]) -> Iterator[Literal]:
    return (node for node in nodes if isinstance(node, Literal))


def _is_true(node: Node | None) -> bool:
    return isinstance(node, Literal) and node.value is True


def _focus_nodes(shapes: Graph, shape: URIRef, data: Graph) -> list[Node]:
    """Focus nodes of ``shape`` as pySHACL's ``Shape.focus_nodes`` finds them."""
    found: set[Node] = set(shapes.objects(shape, SH.targetNode))
    for target_class in shapes.objects(shape, SH.targetClass):
        for cls in {target_class, *data.transitive_subjects(rdflib.RDFS.subClassOf, target_class)}:
            found.update(data.subjects(RDF.type, cls))
    for predicate in shapes.objects(shape, SH.targetSubjectsOf):
        found.update(s for s, _o in data.subject_objects(predicate))
    for predicate in shapes.objects(shape, SH.targetObjectsOf):
        found.update(o for _s, o in data.subject_objects(predicate))
    return sorted(found, key=_format)


# ------------------------------------------------------------------- result parsing


def _anchor(data: Graph, node: Node, depth: int = 4) -> str | None:
    """Where a blank node hangs: ``"<iri> <property>"`` of the nearest named subject."""
    path: list[str] = []
    current = node
    for _ in range(depth):
        link = next(data.subject_predicates(current), None)
        if link is None:
            return None
        subject, predicate = link
        path.insert(0, _compact(str(predicate)))
        if isinstance(subject, URIRef):
            return f"{_compact(str(subject))} {'/'.join(path)}"
        current = subject
    return None


def _read_results(results: Graph, shapes: Graph, data: Graph) -> list[Violation]:
    owners: dict[Node, str] = {}
    violations = []
    for result in set(results.subjects(RDF.type, SH.ValidationResult)):
        focus = results.value(result, SH.focusNode)
        value = results.value(result, SH.value)
        path_node = results.value(result, SH.resultPath)
        component = results.value(result, SH.sourceConstraintComponent)
        shape_node = results.value(result, SH.sourceShape)
        severity = results.value(result, SH.resultSeverity)
        focus_text = _format(focus) if focus is not None else ""
        value_text = _format(value) if value is not None else None
        path_text = _format_path(results, path_node) if path_node is not None else None
        constraint = _local_name(component) if component is not None else "UnknownConstraint"
        if shape_node is None:
            shape_text = ""
        elif shape_node in owners:
            shape_text = owners[shape_node]
        else:
            shape_text = owners[shape_node] = _owner_shape(shapes, shape_node)
        messages = sorted({str(m) for m in results.objects(result, SH.resultMessage)})
        message = _message(messages, constraint, focus, data, value_text, path_text)
        violations.append(
            Violation(
                focus_node=focus_text,
                path=path_text,
                constraint=constraint,
                shape=shape_text,
                message=message,
                severity=_local_name(severity) if severity is not None else "Violation",
                value=value_text,
            )
        )
    return violations


def _message(
    messages: list[str],
    constraint: str,
    focus: Node | None,
    data: Graph,
    value_text: str | None,
    path_text: str | None,
) -> str:
    """The result's messages joined (or a generic one), placeholders filled, and for a
    blank focus node where it hangs: transforms and geometries mean nothing to a user
    by their blank-node id."""
    focus_text = _format(focus) if focus is not None else ""
    message = "; ".join(messages) if messages else _generic_message(constraint, value_text)
    message = _fill_placeholders(message, focus_text, value_text, path_text)
    if isinstance(focus, BNode):
        anchor = _anchor(data, focus)
        if anchor is not None:
            message = f"{message} (the {anchor})"
    return message


def _format(node: Node) -> str:
    if isinstance(node, URIRef):
        return str(node)
    if isinstance(node, BNode | Literal):
        return node.n3()
    return str(node)


def _format_path(graph: Graph, path: Node) -> str:
    """SHACL property path as text: IRI, ``^IRI``, ``a/b``, ``a*`` ..."""
    if isinstance(path, URIRef):
        return str(path)
    inverse = graph.value(path, SH.inversePath)
    if inverse is not None:
        return "^" + _format_path(graph, inverse)
    for predicate, suffix in (
        (SH.zeroOrMorePath, "*"),
        (SH.oneOrMorePath, "+"),
        (SH.zeroOrOnePath, "?"),
    ):
        inner = graph.value(path, predicate)
        if inner is not None:
            return f"({_format_path(graph, inner)}){suffix}"
    alternatives = graph.value(path, SH.alternativePath)
    if alternatives is not None:
        items = Collection(graph, alternatives)
        return "(" + "|".join(_format_path(graph, item) for item in items) + ")"
    if graph.value(path, RDF.first) is not None:
        items = Collection(graph, path)
        return "/".join(_format_path(graph, item) for item in items)
    return _format(path)


def _owner_shape(shapes: Graph, shape: Node) -> str:
    """IRI of ``shape`` or of the nearest named shape that contains it."""
    if isinstance(shape, URIRef):
        return str(shape)
    seen = {shape}
    frontier = [shape]
    while frontier:
        following = []
        for node in frontier:
            for subject in shapes.subjects(None, node):
                if subject in seen:
                    continue
                if isinstance(subject, URIRef):
                    return str(subject)
                seen.add(subject)
                following.append(subject)
        frontier = following
    label = shapes.value(shape, rdflib.RDFS.label)
    return str(label) if label is not None else _format(shape)


def _local_name(iri: Node) -> str:
    text = str(iri)
    return re.split(r"[#/]", text)[-1] or text


def _generic_message(constraint: str, value: str | None) -> str:
    name = constraint.removesuffix("ConstraintComponent")
    return f"violates {name}" + (f" (value {value})" if value is not None else "")


def _fill_placeholders(message: str, focus: str, value: str | None, path: str | None) -> str:
    replacements = {"this": focus, "value": value, "path": path}

    def substitute(match: re.Match[str]) -> str:
        text = replacements[match.group(1)]
        return text if text is not None else match.group(0)

    return _PLACEHOLDER.sub(substitute, message)


def _compact(text: str | None) -> str:
    """Prefixed name for IRIs in the known namespaces (for :meth:`ValidationReport.lines`)."""
    if not text:
        return ""
    for namespace, prefix in _COMPACT_PREFIXES:
        if text.startswith(namespace) and len(text) > len(namespace):
            return f"{prefix}:{text[len(namespace) :]}"
    return text
