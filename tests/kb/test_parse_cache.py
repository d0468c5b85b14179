"""The parse cache gives the same queries and graphs as parsing, and trusts nothing else."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest

from fof_framework.kb import KnowledgeBase, parse_cache, queries
from fof_framework.kb.validation import validate_graph
from fof_framework.resources import example_workcell, ontology_file, shapes_files


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("FOF_CACHE_DIR", str(tmp_path))
    parse_cache.prepare.cache_clear()
    yield tmp_path
    parse_cache.prepare.cache_clear()


def _fixtures() -> list[Path]:
    folder = Path(__file__).resolve().parents[1] / "fixtures" / "shacl"
    return [*sorted(folder.glob("fail_*.ttl"))[:12], folder / "pass_minimal_world.ttl"]


def test_named_queries_and_shapes_come_back_from_the_cache_unchanged(cache: Path) -> None:
    kb = KnowledgeBase()
    kb.load(example_workcell())
    cold = {name: kb.named_query(name, native=False) for name in queries.NAMED_QUERIES
            if name in ("free_places", "skill_library", "instance_of")}  # fmt: skip
    assert any(cache.glob("sparql-*.pickle"))
    parse_cache.prepare.cache_clear()  # a new process: everything from the files
    for path in cache.glob("sparql-*.pickle"):
        assert parse_cache._load(path) is not None, path.name
    warm = {name: kb.named_query(name, native=False) for name in cold}
    assert warm == cold


def test_validation_reports_are_the_same_cold_and_warm(cache: Path) -> None:
    tbox = KnowledgeBase().abox(include_builtin=True)
    graphs = []
    for fixture in _fixtures():
        graph = tbox.__class__()
        graph += tbox
        graph.parse(fixture, format="turtle")
        graphs.append(graph)
    cold = [validate_graph(g) for g in graphs]
    parse_cache.prepare.cache_clear()
    warm = [validate_graph(g) for g in graphs]
    assert warm == cold
    assert sum(not report.conforms for report in cold) == len(graphs) - 1


def test_shipped_turtle_comes_back_with_the_same_triples(cache: Path) -> None:
    for path in [ontology_file(), *shapes_files()]:
        parsed = parse_cache.parse_turtle(path)  # parses and stores
        again = parse_cache.parse_turtle(path)  # from the file
        assert set(again) == set(parsed) and len(again) > 0, path.name
    assert len(list(cache.glob("turtle-*.pickle"))) == 1 + len(shapes_files())


def test_a_corrupt_or_foreign_cache_file_is_ignored(cache: Path) -> None:
    text = queries.with_prefixes(queries.NAMED_QUERIES["free_places"])
    path = cache / parse_cache._key("sparql", text)
    path.write_bytes(b"not a pickle")
    assert parse_cache.prepare(text) is not None  # parsed afresh
    parse_cache.prepare.cache_clear()
    # a pickle that would run a command when loaded
    path.write_bytes(pickle.dumps(print))
    assert parse_cache._unpickle(path) is None
    evil = b"cos\nsystem\n(S'echo owned'\ntR."
    path.write_bytes(evil)
    assert parse_cache._unpickle(path) is None
    assert parse_cache.prepare(text).algebra is not None


def test_the_cache_can_be_switched_off(cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("FOF_NO_CACHE", "1")
    assert parse_cache.cache_dir() is None
    parse_cache.prepare("SELECT ?x WHERE { ?x ?p ?o }")
    assert list(cache.iterdir()) == []
