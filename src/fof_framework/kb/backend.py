"""Store backends behind :class:`~fof_framework.kb.KnowledgeBase`.

A backend stores triples and answers SPARQL 1.1; the knowledge base never touches the
store directly. The embedded default is an in-memory rdflib graph (``"memory"``).
Further backends (an on-disk store, a remote SPARQL 1.1 endpoint shared by several
workcells) register with :func:`register_backend` and are chosen by name, like rdflib's
store plugins; callers of ``KnowledgeBase`` do not change. See docs/decisions/0002-kb-backends.md.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any

from rdflib import Graph
from rdflib.query import Result
from rdflib.term import Identifier, Node

from .errors import KBError

Triple = tuple[Node, Node, Node]
Pattern = tuple[Node | None, Node | None, Node | None]
Bindings = Mapping[str, Identifier]
"""Values of pre-bound SPARQL variables (IRIs and literals are identifiers)."""


class Backend(ABC):
    """The operations the knowledge base needs from a triple store."""

    name: str = "abstract"

    @abstractmethod
    def triples(self, pattern: Pattern) -> Iterator[Triple]:
        """All triples matching ``pattern`` (``None`` is a wildcard)."""

    def value(self, subject: Node, predicate: Node) -> Node | None:
        """One object of ``(subject, predicate, ?)`` or ``None``."""
        for _, _, obj in self.triples((subject, predicate, None)):
            return obj
        return None

    @abstractmethod
    def apply(self, remove: Iterable[Pattern] = (), add: Iterable[Triple] = ()) -> None:
        """Remove every triple matching each pattern, then add triples, as one change.

        Either all of it happens or, on error, none of it.
        """

    def begin(self) -> Any:
        """Start a transaction; returns a token for :meth:`rollback` / :meth:`commit`.

        Default: a full snapshot (backends with a journal or native transactions do better).
        """
        return self.snapshot()

    def rollback(self, token: Any) -> None:
        """Undo every change since :meth:`begin` returned ``token``."""
        self.apply(remove=[(None, None, None)], add=iter(token))

    def commit(self, token: Any) -> None:  # noqa: B027 (snapshot transactions need no work)
        """Keep the changes since :meth:`begin` returned ``token``."""

    @abstractmethod
    def query(self, sparql: Any, bindings: Bindings) -> Result:
        """Evaluate a SPARQL query (text or prepared) with pre-bound variables."""

    def named_query(
        self, name: str, bindings: Bindings
    ) -> tuple[tuple[str, ...], list[tuple[Node | None, ...]]] | None:
        """Optional fast path for a named query: ``(variables, rows)`` or ``None``.

        ``None`` (the default) makes the KB evaluate the query's SPARQL text instead.
        """
        return None

    @abstractmethod
    def update(self, sparql: str, bindings: Bindings) -> None:
        """Run a SPARQL 1.1 update with pre-bound variables."""

    @abstractmethod
    def snapshot(self) -> Graph:
        """A copy of the whole store as an rdflib graph (for validation and saving)."""

    @abstractmethod
    def __len__(self) -> int:
        """Number of triples."""


class MemoryBackend(Backend):
    """In-memory rdflib graph: the embedded default backend."""

    name = "memory"

    def __init__(self, graph: Graph | None = None) -> None:
        self.graph = graph if graph is not None else Graph()
        # Undo journal of (removed, added) triples, kept while a transaction is open.
        self._journal: list[tuple[list[Triple], list[Triple]]] = []
        self._open: list[int] = []

    def triples(self, pattern: Pattern) -> Iterator[Triple]:
        return self.graph.triples(pattern)

    def value(self, subject: Node, predicate: Node) -> Node | None:
        return self.graph.value(subject, predicate)

    def apply(self, remove: Iterable[Pattern] = (), add: Iterable[Triple] = ()) -> None:
        to_add = list(add)
        removed: list[Triple] = []
        for pattern in remove:
            removed.extend(self.graph.triples(pattern))
        try:
            for triple in removed:
                self.graph.remove(triple)
            for triple in to_add:
                self.graph.add(triple)
            if self._open:
                self._journal.append((removed, [t for t in to_add if t not in removed]))
        except Exception:
            # Roll back: the memory store cannot half-apply a change.
            for triple in to_add:
                self.graph.remove(triple)
            for triple in removed:
                self.graph.add(triple)
            raise

    def begin(self) -> int:
        self._open.append(len(self._journal))
        return len(self._open)

    def rollback(self, token: int) -> None:
        self._close(token)
        mark = self._open.pop()
        while len(self._journal) > mark:
            removed, added = self._journal.pop()
            for triple in added:
                self.graph.remove(triple)
            for triple in removed:
                self.graph.add(triple)

    def commit(self, token: int) -> None:
        self._close(token)
        mark = self._open.pop()
        if not self._open:
            del self._journal[mark:]

    def _close(self, token: int) -> None:
        if token != len(self._open):
            raise KBError(
                f"transaction {token} is not the innermost open one ({len(self._open)} open)"
            )

    def query(self, sparql: Any, bindings: Bindings) -> Result:
        return self.graph.query(sparql, initBindings=dict(bindings))

    def named_query(
        self, name: str, bindings: Bindings
    ) -> tuple[tuple[str, ...], list[tuple[Node | None, ...]]] | None:
        from .native_queries import run

        return run(self.graph, name, bindings)

    def update(self, sparql: str, bindings: Bindings) -> None:
        self.graph.update(sparql, initBindings=dict(bindings))

    def snapshot(self) -> Graph:
        copy = Graph()
        for prefix, namespace in self.graph.namespaces():
            copy.bind(prefix, namespace, override=True)
        for triple in self.graph:
            copy.add(triple)
        return copy

    def __len__(self) -> int:
        return len(self.graph)


_BACKENDS: dict[str, Callable[..., Backend]] = {"memory": MemoryBackend}


def register_backend(name: str, factory: Callable[..., Backend]) -> None:
    """Make a backend available to ``KnowledgeBase(backend=name, **options)``."""
    _BACKENDS[name] = factory


def available_backends() -> list[str]:
    """Names of the registered backends."""
    return sorted(_BACKENDS)


def create_backend(name: str, **options: Any) -> Backend:
    """Instantiate a registered backend by name."""
    try:
        factory = _BACKENDS[name]
    except KeyError:
        raise KBError(
            f"unknown knowledge-base backend {name!r}; available: {', '.join(available_backends())}"
        ) from None
    return factory(**options)
