"""SHACL shapes against their fixtures (thesis Sec. 8.1.4).

``tests/fixtures/shacl/manifest.yaml`` lists, for every named shape of
``ontology/shapes/*.ttl``, fixtures that must conform (complete minimal worlds, which
conform to *all* shapes) and fixtures that must violate it (with the expected focus
node and a substring of the message).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Any

import pytest
import yaml
from rdflib import RDF, RDFS, Graph, URIRef
from rdflib.compare import to_isomorphic

from fof_framework import resources
from fof_framework.kb import KnowledgeBase
from fof_framework.kb.namespaces import SH
from fof_framework.kb.validation import (
    ValidationReport,
    Violation,
    load_shapes,
    validate_graph,
)

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "shacl"
MANIFEST = FIXTURES / "manifest.yaml"

pytestmark = pytest.mark.filterwarnings("ignore:Serializing weird numerical:UserWarning")


@cache
def _manifest() -> dict[str, Any]:
    return yaml.safe_load(MANIFEST.read_text(encoding="utf-8"))


def _expand(name: str) -> str:
    prefix, sep, local = name.partition(":")
    prefixes = _manifest()["prefixes"]
    if sep and prefix in prefixes:
        return prefixes[prefix] + local
    return name


@cache
def _tbox() -> Graph:
    """The TBox with the skill library generated from the shipped skill declarations."""
    return KnowledgeBase().abox(include_builtin=True)


def _load(fixture: str) -> Graph:
    graph = Graph()
    graph += _tbox()
    graph.parse(FIXTURES / fixture, format="turtle")
    return graph


@cache
def _report(fixture: str) -> ValidationReport:
    return validate_graph(_load(fixture))


def _entries() -> list[dict[str, Any]]:
    return list(_manifest()["fixtures"])


def _entry_id(entry: dict[str, Any]) -> str:
    return f"{entry['file'].removesuffix('.ttl')}-{entry['shape'].split(':')[-1]}"


def _named_shapes() -> set[str]:
    shapes = load_shapes()
    return {
        str(node)
        for shape_type in (SH.NodeShape, SH.PropertyShape)
        for node in shapes.subjects(RDF.type, shape_type)
        if isinstance(node, URIRef)
    }


@pytest.mark.parametrize("entry", _entries(), ids=_entry_id)
def test_fixture(entry: dict[str, Any]) -> None:
    report = _report(entry["file"])
    shape = _expand(entry["shape"])
    if entry["expect"] == "conforms":
        assert report.conforms, f"{entry['file']} should conform:\n{report}"
        assert report.violations == ()
        return
    assert entry["expect"] == "violates", entry
    assert not report.conforms
    focus = _expand(entry["focus"])
    matching = [
        v
        for v in report.violations
        if v.focus_node == focus and v.shape == shape and entry["message"] in v.message
    ]
    assert matching, (
        f"{entry['file']}: no violation of {shape} on {focus} with message containing "
        f"{entry['message']!r}; got:\n{report}"
    )


def test_manifest_entries_are_well_formed() -> None:
    for entry in _entries():
        assert (FIXTURES / entry["file"]).is_file(), entry["file"]
        assert entry["expect"] in ("conforms", "violates"), entry
        if entry["expect"] == "violates":
            assert entry.get("focus") and entry.get("message"), entry
    listed = {entry["file"] for entry in _entries()}
    on_disk = {path.name for path in FIXTURES.glob("*.ttl")}
    assert on_disk == listed, f"fixtures not in the manifest: {sorted(on_disk - listed)}"


def test_every_named_shape_has_passing_and_failing_fixtures() -> None:
    shapes = _named_shapes()
    assert len(shapes) >= 15, shapes
    expectations: dict[str, set[str]] = {}
    for entry in _entries():
        expectations.setdefault(_expand(entry["shape"]), set()).add(entry["expect"])
    missing = {
        shape: sorted({"conforms", "violates"} - expectations.get(shape, set()))
        for shape in shapes
        if expectations.get(shape, set()) != {"conforms", "violates"}
    }
    assert not missing, f"shapes lacking fixtures: {missing}"


def test_shapes_are_documented() -> None:
    shapes = load_shapes()
    for iri in _named_shapes():
        node = URIRef(iri)
        assert shapes.value(node, RDFS.label) is not None, f"{iri} has no rdfs:label"
        assert shapes.value(node, RDFS.comment) is not None, f"{iri} has no rdfs:comment"
        for prop in shapes.objects(node, SH.property):
            assert shapes.value(prop, SH.message) is not None, f"property shape of {iri}"
        for sparql in shapes.objects(node, SH.sparql):
            assert shapes.value(sparql, SH.message) is not None, f"SPARQL constraint of {iri}"
            assert shapes.value(sparql, SH.prefixes) is not None, f"SPARQL constraint of {iri}"
        if any(shapes.value(node, p) is not None for p in (SH["or"], SH.xone, SH["class"])):
            assert shapes.value(node, SH.message) is not None, f"{iri} node-level constraint"


def test_validate_graph_does_not_mutate_its_input() -> None:
    graph = _load("fail_tree_cycle.ttl")
    before = to_isomorphic(graph)
    size = len(graph)
    report = validate_graph(graph)
    assert not report.conforms
    assert len(graph) == size
    assert to_isomorphic(graph) == before


def test_violation_fields_are_populated() -> None:
    report = _report("fail_place_duplicate_index.ttl")
    assert report.violations
    named = _named_shapes()
    for violation in report.violations:
        assert isinstance(violation, Violation)
        assert violation.focus_node
        assert violation.constraint.endswith("ConstraintComponent")
        assert violation.shape in named
        assert violation.message and "{$this}" not in violation.message
        assert violation.severity == "Violation"
    duplicates = [v for v in report.violations if "shares fof:placeIndex" in v.message]
    assert [v.focus_node for v in duplicates] == [_expand("ex:place1"), _expand("ex:place2")]
    duplicate = duplicates[1]
    assert _expand("ex:place1") in duplicate.message
    assert duplicate.path == _expand("fof:placeIndex")
    assert duplicate.constraint == "SPARQLConstraintComponent"
    assert duplicate.value == '"1"^^<http://www.w3.org/2001/XMLSchema#integer>'
    core = _report("fail_place_row_zero.ttl").violations
    row = next(v for v in core if v.path == _expand("fof:row"))
    assert row.constraint == "MinInclusiveConstraintComponent"
    assert row.message.startswith("place http://example.org/fixture#place2 ")
    inverse = _report("fail_place_two_storages.ttl").violations
    assert any(v.path == "^" + _expand("fof:hasPlace") for v in inverse)


def test_report_is_sorted_and_readable() -> None:
    report = _report("fail_tree_cycle.ttl")
    keys = [(v.focus_node, v.path or "", v.message) for v in report.violations]
    assert keys == sorted(keys)
    assert validate_graph(_load("fail_tree_cycle.ttl")) == report
    lines = report.lines()
    assert len(lines) == len(report.violations)
    assert any(line.startswith("http://example.org/fixture#table ") for line in lines)
    assert any("fofsh:SpatialTreeShape/SPARQLConstraintComponent: " in line for line in lines)
    assert all(line in str(report) for line in lines)
    assert "conforms" in str(_report("pass_minimal_world.ttl"))


def test_blank_node_focus_is_reported_as_blank_node() -> None:
    graph = _load("pass_minimal_world.ttl")
    graph.update(
        """
        PREFIX fof: <https://w3id.org/fof_framework/ontology#>
        PREFIX ex: <http://example.org/fixture#>
        DELETE { ex:table fof:transform ex:table_pose }
        INSERT { ex:table fof:transform [ fof:x 0.0 ; fof:y 0.0 ; fof:z 0.375 ;
                 fof:qx 0.0 ; fof:qy 0.0 ; fof:qz 0.0 ; fof:qw 2.0 ] }
        WHERE { }
        """
    )
    report = validate_graph(graph)
    (violation,) = report.violations
    assert violation.focus_node.startswith("_:")
    assert "non-unit quaternion" in violation.message


def test_default_shapes_are_cached() -> None:
    assert load_shapes() is load_shapes()
    explicit = load_shapes(resources.shapes_files())
    assert len(explicit) == len(load_shapes())


def test_large_fixture_conforms() -> None:
    report = validate_graph(_load("pass_large_workcell.ttl"))
    assert report.conforms, str(report)


def test_example_workcell_conforms() -> None:
    graph = Graph()
    graph += _tbox()
    graph.parse(resources.example_workcell(), format="turtle")
    report = validate_graph(graph)
    assert report.conforms, str(report)
