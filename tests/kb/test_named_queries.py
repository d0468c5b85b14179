"""The fast index-based named queries return exactly what their SPARQL text defines."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from fof_framework.kb import KnowledgeBase, sparql_eval
from fof_framework.kb.native_queries import NATIVE_QUERIES

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from synthetic_workcell import generate


def _bindings(kb: KnowledgeBase, needed: tuple[str, ...]) -> list[dict]:
    designs = kb.query("SELECT ?d WHERE { ?d a fof:Design }").column("d")
    storages = kb.query("SELECT ?s WHERE { ?s a/rdfs:subClassOf* fof:StorageDevice }").column("s")
    if needed == ():
        return [{}]
    if needed == ("design",):
        return [{"design": d} for d in designs]
    if needed == ("storage",):
        return [{"storage": s} for s in storages]
    return [{"design": d, "storage": s} for d in designs for s in storages]


@pytest.fixture(scope="module")
def worlds() -> list[KnowledgeBase]:
    from fof_framework.resources import example_workcell

    example = KnowledgeBase()
    example.load(example_workcell())
    generated = KnowledgeBase()
    generated.load_data(generate(storages=3, places=7, designs=2))
    return [example, generated]


@pytest.mark.parametrize("name", sorted(NATIVE_QUERIES))
def test_native_rows_equal_sparql_rows(name: str, worlds: list[KnowledgeBase]) -> None:
    checked = 0
    for kb in worlds:
        for bindings in _bindings(kb, NATIVE_QUERIES[name][0]):
            native = kb.named_query(name, **bindings)
            sparql = kb.named_query(name, native=False, **bindings)
            assert native.variables == sparql.variables
            assert native.rows == sparql.rows, (name, bindings)
            checked += 1
    assert checked > 0


def test_bgp_reordering_does_not_change_results(worlds: list[KnowledgeBase]) -> None:
    kb = worlds[1]
    text = (
        "SELECT ?a ?p WHERE { ?a fof:causes ?o . ?o fof:ofPlace ?p . ?a fof:idealizedByDesign ?d ."
        " ?p fof:placeOf ?s } ORDER BY ?a"
    )
    bindings = {"d": kb.iri("gen:Design1"), "s": kb.iri("gen:storage2")}
    reordered = kb.query(text, **bindings).rows
    sparql_eval.uninstall()
    try:
        plain = kb.query(text, **bindings).rows
    finally:
        sparql_eval.install()
    assert reordered == plain and len(plain) > 0
