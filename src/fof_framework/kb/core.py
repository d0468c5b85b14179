"""The store-facing core of the knowledge base: files, IRIs, SPARQL, transactions, SHACL.

:class:`KBCore` owns the store :mod:`backend <fof_framework.kb.backend>`; the other parts
of :class:`~fof_framework.kb.KnowledgeBase` (frames, world state, skill library and
tasks, recognition results) build on it. Nothing outside :mod:`fof_framework.kb` uses it
directly.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.query import Result
from rdflib.term import Identifier, Node

from ..files import (
    UNCHECKED,
    ExpectedState,
    atomic_write_text,
    input_problem,
    max_text_input_bytes,
    not_utf8,
)
from ..geometry import Pose
from ..resources import ontology_dir, ontology_file
from ..vocabulary import RDF_FORMATS
from . import parse_cache, queries
from .backend import Backend, create_backend
from .errors import KBError, KBParseError, KBQueryError, UnknownEntityError, UnknownPrefixError
from .namespaces import FOF, PREFIXES, RDF, RDFS
from .serializer import serializer_format
from .sparql_eval import install as _install_bgp_ordering

_install_bgp_ordering()


def guess_format(path: str | Path) -> str:
    """rdflib format name from a file extension; Turtle when unknown."""
    return RDF_FORMATS.get(Path(path).suffix.lower(), "turtle")


@dataclass(frozen=True)
class QueryResult:
    """Rows of a SELECT (``variables`` + ``rows``) or the answer of an ASK (``boolean``)."""

    variables: tuple[str, ...]
    rows: tuple[tuple[Node | None, ...], ...]
    boolean: bool | None = None

    def __iter__(self) -> Iterator[dict[str, Node | None]]:
        return (dict(zip(self.variables, row, strict=True)) for row in self.rows)

    def __len__(self) -> int:
        return len(self.rows)

    def column(self, variable: str) -> list[Node | None]:
        """All values of one variable."""
        i = self.variables.index(variable)
        return [row[i] for row in self.rows]

    def to_json(self) -> dict[str, Any]:
        """The result in the SPARQL 1.1 Query Results JSON format."""
        if self.boolean is not None:
            return {"head": {}, "boolean": self.boolean}
        bindings = [
            {
                var: _json_term(val)
                for var, val in zip(self.variables, row, strict=True)
                if val is not None
            }
            for row in self.rows
        ]
        return {"head": {"vars": list(self.variables)}, "results": {"bindings": bindings}}

    def text_rows(self, qname: Any = str) -> list[list[str]]:
        """Rows as text: IRIs through ``qname`` (e.g. ``kb.qname``), literals as their
        lexical form, unbound values as the empty string."""
        return [
            ["" if v is None else qname(v) if isinstance(v, URIRef) else str(v) for v in row]
            for row in self.rows
        ]


def _json_term(value: Node) -> dict[str, str]:
    """One RDF term in the SPARQL 1.1 JSON results format."""
    if isinstance(value, URIRef):
        return {"type": "uri", "value": str(value)}
    if isinstance(value, BNode):
        return {"type": "bnode", "value": str(value)}
    term: dict[str, str] = {"type": "literal", "value": str(value)}
    if isinstance(value, Literal) and value.language:
        term["xml:lang"] = value.language
    elif isinstance(value, Literal) and value.datatype:
        term["datatype"] = str(value.datatype)
    return term


def _to_node(value: Any) -> Identifier:
    """A bound-variable value as an RDF term: IRIs must already be URIRefs."""
    if isinstance(value, Identifier):
        return value
    if isinstance(value, bool | int | float | str):
        return Literal(value)
    raise KBQueryError(f"cannot bind a value of type {type(value).__name__}: {value!r}")


def _python(node: Node | None) -> Any:
    return node.toPython() if isinstance(node, Literal) else node


def _uri(node: Node | None, what: str = "value") -> URIRef:
    """``node`` as an IRI; a blank node or literal where an IRI belongs is a KB error."""
    if not isinstance(node, URIRef):
        raise KBError(f"expected an IRI as {what}, found {node!r}")
    return node


def _uri_or_none(node: Node | None, what: str = "value") -> URIRef | None:
    return None if node is None else _uri(node, what)


class KBCore:
    """Store, files, IRIs, SPARQL, transactions and validation (see the module docstring).

    Args:
        backend: name of a registered store backend (``"memory"`` by default) or a
            :class:`~fof_framework.kb.backend.Backend` instance.
        ontology: load the fof TBox (``fof.ttl`` and the CORA alignment).
        backend_options: passed to the backend factory.
    """

    def __init__(
        self,
        backend: str | Backend = "memory",
        *,
        ontology: bool = True,
        **backend_options: Any,
    ) -> None:
        self.backend: Backend = (
            create_backend(backend, **backend_options) if isinstance(backend, str) else backend
        )
        self._builtin = Graph()  # TBox + exported skill library: not written by save()
        self._prefixes: dict[str, str] = {p: str(ns) for p, ns in PREFIXES.items()}
        self._world_cache: dict[URIRef, Pose] = {}
        self._local_cache: dict[URIRef, tuple[URIRef, Pose]] = {}
        self.sources: list[str] = []
        # Directory of the file each mesh geometry came from: relative fof:meshFile
        # paths are relative to it.
        self._file_base: dict[Node, Path] = {}
        self._task_workcells: dict[str, list[str]] = {}
        if ontology:
            self._load_builtin(ontology_file())
            for path in sorted((ontology_dir() / "alignment").glob("*.ttl")):
                self._load_builtin(path)

    def _parse(self, source: str | Path, fmt: str | None, data: str | None = None) -> Graph:
        graph = Graph()
        name = str(source)
        try:
            if data is not None:
                if fmt == "json-ld":
                    _check_jsonld_contexts(data, None, name)
                graph.parse(data=data, format=fmt or "turtle")
            else:
                path = Path(source)
                problem = input_problem(path, max_bytes=max_text_input_bytes(), allow_empty=True)
                if problem is not None:
                    raise KBParseError(name, problem)
                chosen = fmt or guess_format(path)
                if chosen == "json-ld":
                    _check_jsonld_contexts(path.read_bytes(), path.parent, name)
                graph.parse(path, format=chosen)
        except KBParseError:
            raise
        except UnicodeDecodeError as exc:
            raw = data.encode() if data is not None else Path(source).read_bytes()
            bad_line = raw[: exc.start].count(b"\n") + 1
            raise KBParseError(name, not_utf8(raw, exc, "RDF file"), bad_line) from None
        except SyntaxError as exc:  # rdflib's BadSyntax; .lines is 0-based
            line = getattr(exc, "lines", None)
            reason = getattr(exc, "_why", None) or str(exc)
            line = None if line is None else line + 1
            raise KBParseError(name, f"malformed RDF: {reason}", line) from None
        except Exception as exc:  # rdflib's parsers raise many unrelated exception types
            line = getattr(exc, "lineno", None) or getattr(exc, "line", None)
            raise KBParseError(name, f"malformed RDF: {type(exc).__name__}: {exc}", line) from exc
        return graph

    def _load_builtin(self, path: Path) -> None:
        graph = _parsed_builtin(path)
        self._merge(graph)
        for triple in graph:
            self._builtin.add(triple)

    def _merge(self, graph: Graph) -> None:
        for prefix, namespace in graph.namespaces():
            if prefix and prefix not in self._prefixes:
                self._prefixes[prefix] = str(namespace)
        self.backend.apply(add=iter(graph))
        self._invalidate()

    def load(self, source: str | Path, *, format: str | None = None) -> None:
        """Parse a file (any rdflib format, by extension) and merge it into the KB.

        The file is parsed completely before anything is added, so a malformed file
        leaves the KB unchanged.

        Raises:
            KBParseError: unreadable or malformed input; names the file and line.
        """
        graph = self._parse(source, format)
        self._merge(graph)
        self.sources.append(str(source))
        base = Path(source).resolve().parent
        for geometry, _, _ in graph.triples((None, FOF.meshFile, None)):
            self._file_base[geometry] = base
        workcells = [str(w) for _, _, w in graph.triples((None, FOF.workcellFile, None))]
        # A KB saved after a run names its task's workcell too, but is a world itself.
        if workcells and (None, RDF.type, FOF.Workcell) not in graph:
            self._task_workcells[str(source)] = workcells

    def task_workcells(self, source: str | Path) -> list[str] | None:
        """The workcell files a loaded RDF file's tasks name (``fof:workcellFile``).

        Paths as written: relative ones are relative to the file's folder, as for YAML
        tasks (:func:`~fof_framework.kb.taskfiles.workspace_reference` resolves and checks
        them). ``None`` when the file holds no task that names a workcell, i.e. when it is
        a world of its own.
        """
        return self._task_workcells.get(str(source))

    def load_data(self, data: str, *, format: str = "turtle", name: str = "<string>") -> None:
        """Parse RDF text and merge it (see :meth:`load`)."""
        self._merge(self._parse(name, format, data))

    def abox(self, *, include_builtin: bool = False) -> Graph:
        """The KB's content as a graph; without the TBox and skill library by default."""
        graph = self.backend.snapshot()
        if not include_builtin:
            for triple in self._builtin:
                graph.remove(triple)
        for prefix, namespace in self._prefixes.items():
            graph.bind(prefix, namespace, override=True)
        return graph

    def save(
        self,
        path: str | Path,
        *,
        format: str | None = None,
        include_builtin: bool = False,
        unchanged_since: ExpectedState = UNCHECKED,
    ) -> None:
        """Write the KB atomically: a temporary file next to ``path`` is renamed over it.

        A crash mid-save leaves either the old file or the new one, never a truncated one.
        Relative ``fof:meshFile`` paths are rewritten relative to the new file's folder, so
        that the saved KB loads as a workcell from wherever it is written.

        Args:
            unchanged_since: see :func:`fof_framework.files.atomic_write` (refuse to
                replace a file another process wrote since the command started).
        """
        target = Path(path)
        graph = self.abox(include_builtin=include_builtin)
        folder = target.resolve().parent
        for geometry, _, mesh in list(graph.triples((None, FOF.meshFile, None))):
            if geometry in self._file_base and not Path(str(mesh)).is_absolute():
                moved = os.path.relpath(self._file_base[geometry] / str(mesh), folder)
                graph.set((geometry, FOF.meshFile, Literal(Path(moved).as_posix())))
        text = graph.serialize(format=serializer_format(format or guess_format(target)))
        atomic_write_text(target, text, unchanged_since=unchanged_since)

    @property
    def prefixes(self) -> dict[str, str]:
        """Prefix → namespace map accepted by :meth:`iri`."""
        return dict(self._prefixes)

    def iri(self, name: str | URIRef) -> URIRef:
        """Resolve a full IRI (``<...>`` or ``scheme:...``) or a prefixed name (``vw:table``).

        Raises:
            UnknownPrefixError: a prefixed name with an unknown prefix.
        """
        if isinstance(name, URIRef):
            return name
        text = str(name).strip()
        if text.startswith("<") and text.endswith(">"):
            return URIRef(text[1:-1])
        prefix, sep, local = text.partition(":")
        if not sep:
            raise UnknownPrefixError(
                f"{text!r} is neither a full IRI nor a prefixed name (prefix:local)"
            )
        if prefix in self._prefixes:
            return URIRef(self._prefixes[prefix] + local)
        if local.startswith("//") or prefix in ("urn", "http", "https", "file", "tag"):
            return URIRef(text)
        raise UnknownPrefixError(
            f"unknown prefix {prefix!r} in {text!r}; known prefixes: "
            f"{', '.join(sorted(self._prefixes))}"
        )

    def qname(self, node: Node | None) -> str:
        """Shortest prefixed name of an IRI (the IRI itself when no prefix fits)."""
        if node is None:
            return ""
        if not isinstance(node, URIRef):
            return str(node)
        text = str(node)
        best = ""
        best_prefix = ""
        for prefix, namespace in self._prefixes.items():
            if text.startswith(namespace) and len(namespace) > len(best):
                local = text[len(namespace) :]
                if local and all(c.isalnum() or c in "_-." for c in local):
                    best, best_prefix = namespace, prefix
        return f"{best_prefix}:{text[len(best) :]}" if best else text

    def label(self, entity: Node) -> str | None:
        """``rdfs:label`` of an entity, if any."""
        value = self.backend.value(entity, RDFS.label)
        return None if value is None else str(value)

    def exists(self, entity: str | URIRef) -> bool:
        """Whether any triple has the entity as subject."""
        iri = self.iri(entity)
        return any(True for _ in self.backend.triples((iri, None, None)))

    def is_instance(self, entity: str | URIRef, cls: str | URIRef) -> bool:
        """Whether ``entity`` is an instance of ``cls`` or of one of its subclasses.

        ``ASK { ?entity a/rdfs:subClassOf* ?class }`` (the named query ``instance_of``),
        walked on the triples: the skills' checks ask it hundreds of times per edit."""
        target = self.iri(cls)
        frontier: list[Node] = [
            o for _, _, o in self.backend.triples((self.iri(entity), RDF.type, None))
        ]
        seen = set(frontier)
        while frontier:
            node = frontier.pop()
            if node == target:
                return True
            for _, _, parent in self.backend.triples((node, RDFS.subClassOf, None)):
                if parent not in seen:
                    seen.add(parent)
                    frontier.append(parent)
        return False

    def types(self, entity: str | Node) -> list[URIRef]:
        """Asserted ``rdf:type`` classes of an entity (an IRI, prefixed name or blank node)."""
        node = entity if isinstance(entity, BNode | URIRef) else self.iri(str(entity))
        return [
            o for _, _, o in self.backend.triples((node, RDF.type, None)) if isinstance(o, URIRef)
        ]

    def instances_of(self, cls: str | URIRef) -> list[URIRef]:
        """Individuals of a class or of one of its subclasses, sorted by IRI.

        The same as ``SELECT DISTINCT ?x { ?x a/rdfs:subClassOf* ?class }`` (IRIs only),
        read from the triples directly: the parameterization asks it per demonstrated
        segment, and parsing the query each time cost more than the answer."""
        root: Node = self.iri(cls)
        classes: set[Node] = {root}
        frontier: list[Node] = [root]
        while frontier:
            for sub_class, _, _ in self.backend.triples((None, RDFS.subClassOf, frontier.pop())):
                if sub_class not in classes:
                    classes.add(sub_class)
                    frontier.append(sub_class)
        found = {
            s
            for c in classes
            for s, _, _ in self.backend.triples((None, RDF.type, c))
            if isinstance(s, URIRef)
        }
        return sorted(found, key=str)

    def query(self, sparql: str, **bindings: Any) -> QueryResult:
        """Run a SPARQL SELECT/ASK with pre-bound variables.

        Bindings are RDF terms (``URIRef`` for IRIs; Python scalars become literals) and
        are never pasted into the query text. The KB's prefixes are declared for you.

        Examples:
            >>> kb = KnowledgeBase(skills=False)
            >>> kb.query("ASK { ?c rdfs:subClassOf fof:SpatialThing }", c=FOF.Artifact).boolean
            True

        Raises:
            KBQueryError: a syntax error (with the line and column in ``sparql``) or an
                evaluation failure (e.g. an invalid regular expression).
        """
        header = "".join(
            f"PREFIX {p}: <{ns}>\n"
            for p, ns in self._prefixes.items()
            if f"{p}:" in sparql and f"PREFIX {p}:" not in sparql
        )
        if _MAY_REACH_OUT.search(sparql):
            _check_remote_parts(header + sparql)
        try:
            # rdflib evaluates lazily: errors of the evaluation surface while the rows
            # are read, so reading them belongs inside the try.
            return self._wrap(
                self.backend.query(header + sparql, {k: _to_node(v) for k, v in bindings.items()})
            )
        except KBError:
            raise
        except Exception as exc:
            raise KBQueryError(_sparql_error(exc, sparql, header.count("\n"))) from exc

    def named_query(self, name: str, *, native: bool = True, **bindings: Any) -> QueryResult:
        """Run one of :data:`~fof_framework.kb.queries.NAMED_QUERIES` with bound variables.

        Args:
            native: let the backend answer from its indexes when it has a fast path for
                this query (same rows, same order); ``False`` forces the SPARQL text.
        """
        if name not in queries.NAMED_QUERIES:
            raise KBQueryError(
                f"unknown named query {name!r}; known: {', '.join(sorted(queries.NAMED_QUERIES))}"
            )
        nodes = {k: _to_node(v) for k, v in bindings.items()}
        if native:
            fast = self.backend.named_query(name, nodes)
            if fast is not None:
                return QueryResult(fast[0], tuple(fast[1]))
        return self._wrap(self.backend.query(queries.prepared(name), nodes))

    @staticmethod
    def _wrap(result: Result) -> QueryResult:
        if result.type == "ASK":
            return QueryResult((), (), bool(result.askAnswer))
        if result.type != "SELECT":
            raise KBQueryError(f"only SELECT and ASK queries are supported, got {result.type}")
        variables = tuple(str(v) for v in (result.vars or ()))
        rows = tuple(tuple(row) for row in result if isinstance(row, tuple))
        return QueryResult(variables, rows)

    def begin(self) -> Any:
        """Open a transaction (e.g. one skill); end it with :meth:`commit` or :meth:`rollback`.

        Transactions nest; every write in between is undone by :meth:`rollback`.
        """
        return self.backend.begin()

    def commit(self, token: Any) -> None:
        """Keep the writes of the transaction ``token``."""
        self.backend.commit(token)

    def rollback(self, token: Any) -> None:
        """Undo the writes of the transaction ``token`` (a failed skill leaves no trace)."""
        self.backend.rollback(token)
        self._invalidate()

    def _number(
        self, node: Node, prop: URIRef, *, owner: Node, default: float | None = None
    ) -> float:
        """A numeric property; a missing one is ``default`` or an error naming ``owner``."""
        value = self.backend.value(node, prop)
        if value is None:
            if default is None:
                raise KBError(f"{self.qname(owner)} lacks {self.qname(prop)}")
            return default
        try:
            return float(_python(value))
        except (TypeError, ValueError):
            raise KBError(
                f"{self.qname(owner)}: {self.qname(prop)} = {value!r} is not a number"
            ) from None

    def _require(self, entity: str | URIRef, cls: URIRef) -> URIRef:
        iri = self.iri(entity)
        if not self.is_instance(iri, cls):
            raise UnknownEntityError(f"{self.qname(iri)} is not a {self.qname(cls)} in the KB")
        return iri

    def _invalidate(self) -> None:
        self._world_cache.clear()
        self._local_cache.clear()

    def validate(self, *, progress: Callable[[str], None] | None = None) -> Any:
        """Validate the whole KB against the SHACL shapes.

        Args:
            progress: called with a line saying what is being checked now (for a
                spinner; validation of a long task takes seconds).

        Returns:
            A :class:`~fof_framework.kb.validation.ValidationReport`.
        """
        from .validation import validate_graph

        return validate_graph(self.backend.triples((None, None, None)), progress=progress)

    def check_consistency(self, *, java: str | None = None) -> tuple[bool, str]:
        """OWL consistency of the KB with owlready2's HermiT reasoner.

        Returns:
            ``(consistent, message)``.

        Raises:
            ReasonerUnavailableError: no Java runtime (HermiT needs ``java`` on PATH).
        """
        from .reasoning import check_consistency

        return check_consistency(self.backend.snapshot(), java=java)

    def __len__(self) -> int:
        return len(self.backend)


def _check_jsonld_contexts(text: str | bytes, base: Path | None, name: str) -> None:
    """Refuse JSON-LD contexts that rdflib would fetch from elsewhere: remote ones unless
    the network is allowed, local ones outside the workspace (:mod:`..workspace`)."""
    import json
    from urllib.parse import unquote, urlparse

    from ..workspace import WorkspaceError, check_network, check_reference

    try:
        document = json.loads(text)
    except (ValueError, UnicodeDecodeError):
        return  # not JSON: the parser reports it

    def references(node: Any) -> Iterator[str]:
        if isinstance(node, dict):
            for key, value in node.items():
                if key in ("@context", "@import"):
                    for item in value if isinstance(value, list) else [value]:
                        if isinstance(item, str):
                            yield item
                yield from references(value)
        elif isinstance(node, list):
            for value in node:
                yield from references(value)

    for reference in references(document):
        url = urlparse(reference)
        try:
            if url.scheme in ("http", "https"):
                check_network(f"JSON-LD @context <{reference}>")
            else:
                local = unquote(url.path) if url.scheme == "file" else reference
                check_reference(local, base=base, what="JSON-LD @context")
        except WorkspaceError as exc:
            raise KBParseError(name, str(exc)) from None


_MAY_REACH_OUT = re.compile(r"(?i)\b(SERVICE|FROM)\b")


def _check_remote_parts(text: str) -> None:
    """Refuse ``SERVICE`` (a request to another endpoint) and ``FROM`` / ``FROM NAMED``
    (rdflib loads those graphs from their IRIs) unless the workspace policy allows the
    network (:mod:`fof_framework.workspace`)."""
    from rdflib.plugins.sparql.parser import parseQuery
    from rdflib.plugins.sparql.parserutils import CompValue

    from ..workspace import WorkspaceError, check_network

    try:
        parsed = parseQuery(text)
    except Exception:
        return  # a syntax error: the query call reports it with its position

    def parts(node: Any) -> Iterator[tuple[str, Any]]:
        if isinstance(node, CompValue):
            yield node.name, node
            for value in node.values():
                yield from parts(value)
        elif isinstance(node, list | tuple) or type(node).__name__ == "ParseResults":
            for value in node:
                yield from parts(value)

    for name, node in parts(parsed):
        try:
            if name == "ServiceGraphPattern":
                check_network(f"SPARQL SERVICE <{node.get('term')}>")
            elif name == "DatasetClause":
                graph = node.get("default") or node.get("named")
                check_network(f"SPARQL FROM <{graph}> (rdflib loads the graph from its IRI)")
        except WorkspaceError as exc:
            raise KBQueryError(str(exc)) from None


def _sparql_error(exc: Exception, sparql: str, header_lines: int) -> str:
    """A message for a failed query; syntax errors point into the user's own text."""
    if isinstance(exc, re.error):
        return (
            f"SPARQL evaluation error: invalid regular expression {exc.pattern!r} in REGEX "
            f"({exc.msg} at position {exc.pos})"
        )
    line, column = getattr(exc, "lineno", None), getattr(exc, "col", None)
    if not (isinstance(line, int) and isinstance(column, int)) or line <= header_lines:
        return f"SPARQL error: {type(exc).__name__}: {exc}"
    line -= header_lines
    lines = sparql.splitlines() or [""]
    text = lines[min(line, len(lines)) - 1]
    reason = getattr(exc, "msg", None) or str(exc)
    return (
        f"SPARQL syntax error at line {line}, column {column}: {reason}\n"
        f"  {text}\n  {' ' * (column - 1)}^"
    )


@lru_cache(maxsize=16)
def _parsed_builtin(path: Path) -> Graph:
    """Shipped ontology files, parsed once per process (treat as read-only)."""
    if guess_format(path) == "turtle":
        return parse_cache.parse_turtle(path)
    graph = Graph()
    graph.parse(path, format=guess_format(path))
    return graph
