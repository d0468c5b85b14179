"""Parses that survive the process: shipped queries and RDF files are parsed once per machine.

rdflib parses a SPARQL text with pyparsing, about 30 ms per query here; the SHACL shapes
hold 14 SPARQL-based constraints and the KB 11 named queries, so every ``fof`` command
that validates or queries would spend half a second parsing the same texts again, and a
little more parsing the shipped TBox and shapes (Turtle). The parsed algebra of a query,
or the triples of a shipped file, are stored in a cache directory, keyed by a hash of the
text, the rdflib version and :data:`FORMAT`; a later process reads them in a few
milliseconds.

Only fixed inputs go through the cache (named queries, shape constraints, the files under
``ontology/`` that the KB and the validator load themselves): user queries (``fof
query``) and the user's files are parsed each time. The cache files are pickles read with
a restricted unpickler that builds nothing but rdflib terms, the algebra's node classes
and plain containers, and resolves operator functions only inside
``rdflib.plugins.sparql``: a file that asks for anything else is refused and the input
parsed afresh. A missing, stale, corrupt or unwritable cache only costs the parse time.

Location: ``$FOF_CACHE_DIR``, else ``$XDG_CACHE_HOME/fof_framework``, else
``~/.cache/fof_framework``; ``FOF_NO_CACHE=1`` turns the cache off.
"""

from __future__ import annotations

import contextlib
import copyreg
import hashlib
import importlib
import io
import os
import pickle
import tempfile
from functools import lru_cache
from pathlib import Path
from types import MethodType
from typing import Any

import rdflib
from rdflib import Graph
from rdflib.plugins.sparql import prepareQuery
from rdflib.plugins.sparql.parserutils import CompValue, Expr
from rdflib.plugins.sparql.sparql import Prologue, Query

FORMAT = 1
"""Version of the cache file layout (part of the key)."""

_OPERATOR_MODULES = ("rdflib.plugins.sparql.",)
"""Where the functions of expression nodes may come from."""

_TERM_MODULES = ("rdflib.term", "rdflib.paths", "rdflib.plugins.sparql.", "decimal", "datetime")
"""Where the classes of a parsed query's values may come from."""


def cache_dir() -> Path | None:
    """The cache directory, or ``None`` when the cache is off."""
    if os.environ.get("FOF_NO_CACHE"):
        return None
    explicit = os.environ.get("FOF_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "fof_framework"


def _key(kind: str, text: str) -> str:
    digest = hashlib.sha256(f"{FORMAT}\n{rdflib.__version__}\n{text}".encode()).hexdigest()
    return f"{kind}-{digest[:32]}.pickle"


def _rebuild_node(
    cls: type, name: str, items: list[tuple[Any, Any]], state: dict[str, Any], evalfn: Any
) -> CompValue:
    """Inverse of :func:`_reduce_node`: an algebra node without calling its ``__init__``."""
    if not issubclass(cls, CompValue):
        raise pickle.UnpicklingError(f"not an algebra node: {cls!r}")
    node = cls.__new__(cls)
    dict.update(node, items)
    node.__dict__.update(state)
    node.name = name
    if evalfn is not None:
        module_name, qualname = evalfn
        if not module_name.startswith(_OPERATOR_MODULES):
            raise pickle.UnpicklingError(f"operator from outside rdflib's SPARQL: {module_name}")
        function: Any = importlib.import_module(module_name)
        for part in qualname.split("."):
            function = getattr(function, part)
        node._evalfn = MethodType(function, node)
    return node


def _shared_node(module_name: str, name: str) -> CompValue:
    """A node rdflib keeps as a module attribute (``operators.TrueFilter``)."""
    if not module_name.startswith(_OPERATOR_MODULES):
        raise pickle.UnpicklingError(f"node from outside rdflib's SPARQL: {module_name}")
    node = getattr(importlib.import_module(module_name), name)
    if not isinstance(node, CompValue):
        raise pickle.UnpicklingError(f"{module_name}.{name} is not an algebra node")
    return node


@lru_cache(maxsize=1)
def _shared_nodes() -> dict[int, tuple[str, str]]:
    from rdflib.plugins.sparql import algebra, operators

    return {
        id(node): (module.__name__, name)
        for module in (operators, algebra)
        for name, node in vars(module).items()
        if isinstance(node, CompValue)
    }


def _reduce_node(node: CompValue) -> tuple[Any, ...]:
    # CompValue's __init__ needs a name and Expr binds its operator to itself, so neither
    # pickles by default: store the name, the items, the plain state and where the
    # operator function lives. Nodes rdflib shares as module attributes are referred to
    # by name; an operator without a name (a lambda) makes the query uncacheable.
    shared = _shared_nodes().get(id(node))
    if shared is not None:
        return (_shared_node, shared)
    state = {k: v for k, v in node.__dict__.items() if k not in ("name", "_evalfn")}
    bound = getattr(node, "_evalfn", None)
    evalfn = None
    if bound is not None:
        function = bound.__func__
        if "<" in function.__qualname__:
            raise pickle.PicklingError(f"operator {function.__qualname__} has no name")
        evalfn = (function.__module__, function.__qualname__)
    return (_rebuild_node, (type(node), node.name, list(node.items()), state, evalfn))


_DISPATCH: dict[type, Any] = {**copyreg.dispatch_table, CompValue: _reduce_node, Expr: _reduce_node}
"""How the pickler reduces the algebra's nodes (and everything copyreg knows)."""


def _pickler(buffer: io.BytesIO) -> pickle.Pickler:
    pickler = pickle.Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL)
    pickler.dispatch_table = _DISPATCH
    return pickler


class _RestrictedUnpickler(pickle.Unpickler):
    """Builds rdflib terms, algebra nodes and containers; refuses anything else."""

    _BUILTINS = frozenset({"list", "dict", "tuple", "set", "frozenset", "bool", "int", "float"})

    def find_class(self, module: str, name: str) -> Any:
        if module == __name__ and name in ("_rebuild_node", "_shared_node"):
            return _rebuild_node if name == "_rebuild_node" else _shared_node
        if module == "builtins" and name in self._BUILTINS:
            return super().find_class(module, name)
        if module == "collections" and name == "OrderedDict":
            return super().find_class(module, name)
        if module.startswith(_TERM_MODULES):
            found = super().find_class(module, name)
            if isinstance(found, type):
                return found
        raise pickle.UnpicklingError(f"refused {module}.{name} in a SPARQL cache file")


def _unpickle(path: Path) -> Any:
    """The content of a cache file, or ``None`` when it is missing, corrupt or refused."""
    try:
        return _RestrictedUnpickler(io.BytesIO(path.read_bytes())).load()
    except Exception:  # missing, corrupt, stale or refused: parse afresh and overwrite
        return None


def _load(path: Path) -> Query | None:
    content = _unpickle(path)
    if not isinstance(content, tuple) or len(content) != 3:
        return None
    algebra, base, namespaces = content
    prologue = Prologue()
    prologue.base = base
    for prefix, namespace in namespaces:
        prologue.bind(prefix, namespace)
    return Query(prologue, algebra)


def _store_query(path: Path, query: Query) -> None:
    namespaces = [(p, str(ns)) for p, ns in query.prologue.namespace_manager.namespaces()]
    _store(path, (query.algebra, query.prologue.base, namespaces))


def _store(path: Path, content: Any) -> None:
    buffer = io.BytesIO()
    try:
        _pickler(buffer).dump(content)
    except pickle.PicklingError:
        return  # holds a nameless operator: parsed every time, like a user's query
    with contextlib.suppress(OSError):  # a read-only cache only costs the parse next time
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as handle:
                handle.write(buffer.getvalue())
            os.replace(tmp, path)
        finally:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


@lru_cache(maxsize=1024)
def prepare(text: str) -> Query:
    """The parsed form of a fixed SPARQL text, from the cache when it is there."""
    directory = cache_dir()
    if directory is None:
        return prepareQuery(text)
    path = directory / _key("sparql", text)
    cached = _load(path)
    if cached is not None:
        return cached
    query = prepareQuery(text)
    _store_query(path, query)
    return query


def parse_turtle(path: Path) -> Graph:
    """A shipped Turtle file as a graph, from the cache when it is there."""
    text = path.read_text(encoding="utf-8")
    directory = cache_dir()
    cache = None if directory is None else directory / _key("turtle", text)
    content = None if cache is None else _unpickle(cache)
    graph = Graph()
    if isinstance(content, tuple) and len(content) == 2:
        namespaces, triples = content
        for prefix, namespace in namespaces:
            graph.bind(prefix, namespace, override=True)
        graph.addN((s, p, o, graph) for s, p, o in triples)
        return graph
    graph.parse(data=text, format="turtle", publicID=path.resolve().as_uri())
    if cache is not None:
        namespaces = [(p, str(ns)) for p, ns in graph.namespaces()]
        _store(cache, (namespaces, list(graph)))
    return graph
