"""The knowledge base: ontology, world model, skill library and tasks (thesis 8.1.4).

:class:`KnowledgeBase` is the only entry point other modules use to read or change the
world. It owns a store :mod:`backend <fof_framework.kb.backend>`, resolves frames through
``fof:spatialParent`` chains, runs named queries with bound variables, applies world-state
updates as small all-or-nothing changes, and validates against the SHACL shapes.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from rdflib import BNode, Graph, Literal, URIRef
from rdflib.query import Result
from rdflib.term import Node

from ..constants import SAMPLE_RATE
from ..geometry import Pose
from ..resources import ontology_dir, ontology_file
from ..tasks import Ref
from . import queries
from .backend import Backend, Pattern, Triple, create_backend
from .errors import (
    CyclicFrameError,
    DanglingParentError,
    FrameError,
    KBError,
    KBParseError,
    KBQueryError,
    UnknownEntityError,
    UnknownPrefixError,
    WorldStateError,
)
from .namespaces import FOF, OWL, PREFIXES, RDF, RDFS
from .serializer import serializer_format
from .sparql_eval import install as _install_bgp_ordering

_install_bgp_ordering()

_FORMATS = {
    ".ttl": "turtle",
    ".turtle": "turtle",
    ".nt": "nt",
    ".n3": "n3",
    ".rdf": "xml",
    ".owl": "xml",
    ".xml": "xml",
    ".jsonld": "json-ld",
    ".json": "json-ld",
    ".trig": "trig",
    ".nq": "nquads",
}
_TRANSFORM_KEYS = (FOF.x, FOF.y, FOF.z, FOF.qx, FOF.qy, FOF.qz, FOF.qw)
_MAX_CHAIN = 10_000


def guess_format(path: str | Path) -> str:
    """rdflib format name from a file extension; Turtle when unknown."""
    return _FORMATS.get(Path(path).suffix.lower(), "turtle")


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


@dataclass(frozen=True)
class StoredArtifact:
    """An artifact with the place and storage it occupies (``None`` when not stored)."""

    artifact: URIRef
    place: URIRef | None
    storage: URIRef | None
    place_index: int | None


@dataclass(frozen=True)
class Grasp:
    """One grasp of a design: TCP pose, opening and paths, all relative to the object."""

    iri: URIRef
    pose: Pose
    width: float | None
    approach: tuple[Pose, ...]
    departure: tuple[Pose, ...]


@dataclass(frozen=True)
class Geometry:
    """Shape of a design, centred on the artifact frame (cylinder axis = z), in metres.

    ``kind`` is ``"box"`` (``size`` = full extents x, y, z), ``"cylinder"`` (``radius``,
    ``height``) or ``"mesh"`` (``mesh_file`` resolved against the TTL's directory when
    relative, ``mesh_scale``).
    """

    kind: str
    size: tuple[float, float, float] | None = None
    radius: float | None = None
    height: float | None = None
    mesh_file: str | None = None
    mesh_scale: float = 1.0

    def half_height(self) -> float:
        """Half the extent along the frame's z axis (0 for meshes: not known here)."""
        if self.kind == "box" and self.size is not None:
            return 0.5 * float(self.size[2])
        if self.kind == "cylinder" and self.height is not None:
            return 0.5 * float(self.height)
        return 0.0


@dataclass(frozen=True)
class DesignInfo:
    """Physical properties of a design: geometry, mass (0 = static), friction, colour."""

    iri: URIRef
    geometry: Geometry
    mass: float
    friction: float | None
    rgba: tuple[float, float, float, float] | None


@dataclass(frozen=True)
class MechanismInfo:
    """A revolute mechanism (knob, lever, screw): its handle turns about ``axis``.

    ``axis`` is a unit vector in the artifact frame; the handle frame sits ``handle_offset``
    m along it from the artifact frame, turned by ``position`` rad about it.
    """

    iri: URIRef
    handle_design: URIRef
    axis: tuple[float, float, float]
    handle_offset: float
    position: float
    lower: float
    upper: float
    friction: float


@dataclass(frozen=True)
class TaskStep:
    """A skill instance of a task: its IRI, position, skill name and label."""

    iri: URIRef
    index: int
    skill: str
    label: str | None


@dataclass(frozen=True)
class FrameNode:
    """An entity of the frame tree with its local pose and children."""

    iri: URIRef
    label: str | None
    kind: URIRef | None
    local: Pose | None
    children: tuple[FrameNode, ...]


def _to_node(value: Any) -> Node:
    """A bound-variable value as an RDF term: IRIs must already be URIRefs."""
    if isinstance(value, Node):
        return value
    if isinstance(value, bool | int | float | str):
        return Literal(value)
    raise KBQueryError(f"cannot bind a value of type {type(value).__name__}: {value!r}")


def _python(node: Node | None) -> Any:
    return node.toPython() if isinstance(node, Literal) else node


class KnowledgeBase:
    """RDF knowledge base with frames, named queries, world-state updates and validation.

    Args:
        backend: name of a registered store backend (``"memory"`` by default) or a
            :class:`~fof_framework.kb.backend.Backend` instance.
        ontology: load the fof TBox (``fof.ttl`` and the CORA alignment).
        skills: export a skill library into the KB (``True``: the default registry;
            or a :class:`~fof_framework.skill.SkillRegistry`; ``False``: none).
        backend_options: passed to the backend factory.

    Examples:
        >>> from fof_framework.resources import example_workcell
        >>> kb = KnowledgeBase()
        >>> kb.load(example_workcell())
        >>> kb.world_pose("vw:table").position.round(3).tolist()
        [0.0, 0.0, 0.375]
    """

    def __init__(
        self,
        backend: str | Backend = "memory",
        *,
        ontology: bool = True,
        skills: Any = True,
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
        self._skill_registry: Any = None
        if ontology:
            self._load_builtin(ontology_file())
            for path in sorted((ontology_dir() / "alignment").glob("*.ttl")):
                self._load_builtin(path)
        if skills is not False:
            from ..skill import SkillRegistry

            registry = SkillRegistry.default() if skills is True else skills
            self.export_skill_library(registry)

    # ------------------------------------------------------------------ files

    def _parse(self, source: str | Path, fmt: str | None, data: str | None = None) -> Graph:
        graph = Graph()
        name = str(source)
        try:
            if data is not None:
                graph.parse(data=data, format=fmt or "turtle")
            else:
                path = Path(source)
                if not path.is_file():
                    raise KBParseError(name, "no such file")
                graph.parse(path, format=fmt or guess_format(path))
        except KBParseError:
            raise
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
        self, path: str | Path, *, format: str | None = None, include_builtin: bool = False
    ) -> None:
        """Write the KB atomically: a temporary file next to ``path`` is renamed over it.

        A crash mid-save leaves either the old file or the new one, never a truncated one.
        """
        target = Path(path)
        text = self.abox(include_builtin=include_builtin).serialize(
            format=serializer_format(format or guess_format(target))
        )
        atomic_write_text(target, text)

    # ------------------------------------------------------------------ IRIs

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
        """Whether ``entity`` is an instance of ``cls`` or of one of its subclasses."""
        result = self.backend.query(
            queries.prepared("instance_of"), {"entity": self.iri(entity), "class": self.iri(cls)}
        )
        return bool(result.askAnswer)

    def types(self, entity: str | URIRef) -> list[URIRef]:
        """Asserted ``rdf:type`` classes of an entity."""
        return [
            o
            for _, _, o in self.backend.triples((self.iri(entity), RDF.type, None))
            if isinstance(o, URIRef)
        ]

    # ------------------------------------------------------------------ SPARQL

    def query(self, sparql: str, **bindings: Any) -> QueryResult:
        """Run a SPARQL SELECT/ASK with pre-bound variables.

        Bindings are RDF terms (``URIRef`` for IRIs; Python scalars become literals) and
        are never pasted into the query text. The KB's prefixes are declared for you.

        Examples:
            >>> kb = KnowledgeBase(skills=False)
            >>> kb.query("ASK { ?c rdfs:subClassOf fof:SpatialThing }", c=FOF.Artifact).boolean
            True

        Raises:
            KBQueryError: a syntax error or an evaluation failure.
        """
        header = "\n".join(
            f"PREFIX {p}: <{ns}>"
            for p, ns in self._prefixes.items()
            if f"{p}:" in sparql and f"PREFIX {p}:" not in sparql
        )
        try:
            result = self.backend.query(
                f"{header}\n{sparql}", {k: _to_node(v) for k, v in bindings.items()}
            )
        except KBError:
            raise
        except Exception as exc:
            raise KBQueryError(f"SPARQL error: {exc}") from exc
        return self._wrap(result)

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
        rows = tuple(tuple(row) for row in result)  # type: ignore[arg-type]
        return QueryResult(variables, rows)

    # ------------------------------------------------------------------ named queries

    def artifacts_of_design(
        self, design: str | URIRef, storage: str | URIRef | None = None
    ) -> list[StoredArtifact]:
        """Artifacts of a design, optionally only those stored in ``storage``, in place order."""
        design_iri = self._require(design, FOF.Design)
        if storage is None:
            rows = self.named_query("artifacts_of_design", design=design_iri)
            return [
                StoredArtifact(r["artifact"], r["place"], r["storage"], _python(r["index"]))
                for r in rows  # type: ignore[arg-type]
            ]
        storage_iri = self._require(storage, FOF.StorageDevice)
        rows = self.named_query(
            "artifacts_of_design_in_storage", design=design_iri, storage=storage_iri
        )
        return [
            StoredArtifact(r["artifact"], r["place"], storage_iri, _python(r["index"]))  # type: ignore[arg-type]
            for r in rows
        ]

    def places(self, storage: str | URIRef) -> list[URIRef]:
        """All places of a storage, by place index (places without one last, by IRI)."""
        storage_iri = self._require(storage, FOF.StorageDevice)

        def order(place: Node) -> tuple[int, float, str]:
            index = self.backend.value(place, FOF.placeIndex)
            return (0, float(index), str(place)) if index is not None else (1, 0.0, str(place))  # type: ignore[arg-type]

        found = [p for p, _, _ in self.backend.triples((None, FOF.placeOf, storage_iri))]
        return sorted((p for p in found if isinstance(p, URIRef)), key=order)

    def free_places(self, storage: str | URIRef) -> list[URIRef]:
        """Places of a storage without an occupation, in place order."""
        rows = self.named_query("free_places", storage=self._require(storage, FOF.StorageDevice))
        return [r["place"] for r in rows]  # type: ignore[misc]

    def next_artifact(
        self, design: str | URIRef, storage: str | URIRef | None = None
    ) -> StoredArtifact | None:
        """The stored artifact of a design on the lowest-index place (``None`` if none)."""
        design_iri = self._require(design, FOF.Design)
        if storage is None:
            rows = list(self.named_query("next_artifact", design=design_iri))
        else:
            storage_iri = self._require(storage, FOF.StorageDevice)
            rows = [
                {**r, "storage": storage_iri}
                for r in self.named_query(
                    "next_artifact_in_storage", design=design_iri, storage=storage_iri
                )
            ]
        if not rows:
            return None
        r = rows[0]
        return StoredArtifact(r["artifact"], r["place"], r["storage"], _python(r["index"]))  # type: ignore[arg-type]

    def grasp_set(self, design: str | URIRef) -> list[Grasp]:
        """Grasps of a design with approach and departure paths (relative to the object)."""
        design_iri = self._require(design, FOF.Design)
        grasps: dict[URIRef, dict[str, Any]] = {}
        for row in self.named_query("grasp_set", design=design_iri):
            grasp = row["grasp"]
            entry = grasps.setdefault(
                grasp, {"width": row["width"], "approach": {}, "departure": {}}
            )  # type: ignore[index]
            if row["waypoint"] is not None:
                kind = "approach" if row["pathKind"] == FOF.approachPath else "departure"
                entry[kind][int(row["seq"].toPython())] = row["waypoint"]  # type: ignore[union-attr]
        result = []
        for grasp, entry in grasps.items():
            pose = self._transform_of(grasp, FOF.transform)
            result.append(
                Grasp(
                    iri=grasp,
                    pose=pose,
                    width=None if entry["width"] is None else float(entry["width"]),
                    approach=tuple(
                        self._transform_of(w, FOF.transform)
                        for _, w in sorted(entry["approach"].items())
                    ),
                    departure=tuple(
                        self._transform_of(w, FOF.transform)
                        for _, w in sorted(entry["departure"].items())
                    ),
                )
            )
        return result

    def design(self, design: str | URIRef) -> DesignInfo:
        """Geometry, mass, friction and colour of a design (for simulation and collision).

        Raises:
            UnknownEntityError: not a design.
            KBError: the design lacks geometry or mass, or has malformed values.
        """
        iri = self._require(design, FOF.Design)
        geometry_node = self.backend.value(iri, FOF.hasGeometry)
        if geometry_node is None:
            raise KBError(f"{self.qname(iri)} has no fof:hasGeometry")

        def number(node: Node, prop: URIRef, default: float | None = None) -> float:
            return self._number(node, prop, owner=iri, default=default)

        kinds = set(self.types(geometry_node))
        if FOF.Box in kinds:
            geometry = Geometry(
                "box",
                size=(
                    number(geometry_node, FOF.sizeX),
                    number(geometry_node, FOF.sizeY),
                    number(geometry_node, FOF.sizeZ),
                ),
            )
        elif FOF.Cylinder in kinds:
            geometry = Geometry(
                "cylinder",
                radius=number(geometry_node, FOF.radius),
                height=number(geometry_node, FOF.height),
            )
        elif FOF.Mesh in kinds:
            mesh = self.backend.value(geometry_node, FOF.meshFile)
            if mesh is None:
                raise KBError(f"{self.qname(iri)}: mesh geometry lacks fof:meshFile")
            mesh_path = Path(str(mesh))
            if not mesh_path.is_absolute() and geometry_node in self._file_base:
                mesh_path = self._file_base[geometry_node] / mesh_path
            geometry = Geometry(
                "mesh",
                mesh_file=str(mesh_path),
                mesh_scale=number(geometry_node, FOF.meshScale, 1.0),
            )
        else:
            raise KBError(
                f"{self.qname(iri)}: geometry must be a fof:Box, fof:Cylinder or fof:Mesh"
            )
        mass = self.backend.value(iri, FOF.mass)
        if mass is None:
            raise KBError(f"{self.qname(iri)} has no fof:mass")
        friction = self.backend.value(iri, FOF.friction)
        rgba_text = self.backend.value(iri, FOF.rgba)
        rgba = None
        if rgba_text is not None:
            parts = str(rgba_text).split()
            if len(parts) != 4:
                raise KBError(
                    f"{self.qname(iri)}: fof:rgba {rgba_text!s} must be four numbers 'r g b a'"
                )
            rgba = tuple(float(v) for v in parts)  # type: ignore[assignment]
        return DesignInfo(
            iri=iri,
            geometry=geometry,
            mass=float(mass),  # type: ignore[arg-type]
            friction=None if friction is None else float(friction),  # type: ignore[arg-type]
            rgba=rgba,  # type: ignore[arg-type]
        )

    def robot(self) -> URIRef:
        """The workcell's robot (exactly one fof:Robot is expected)."""
        robots = sorted(
            (s for s, _, _ in self.backend.triples((None, RDF.type, FOF.Robot))), key=str
        )
        if len(robots) != 1:
            found = ", ".join(self.qname(r) for r in robots) or "none"
            raise UnknownEntityError(f"expected exactly one fof:Robot in the KB, found {found}")
        return robots[0]  # type: ignore[return-value]

    def robot_urdf(self, robot: str | URIRef | None = None) -> str | None:
        """The robot's kinematic model (``fof:urdf``: a path or a pybullet_data name)."""
        value = self.backend.value(self.robot() if robot is None else self.iri(robot), FOF.urdf)
        return None if value is None else str(value)

    def equipped_tool(self, robot: str | URIRef | None = None) -> URIRef:
        """The tool mounted on the robot (``fof:equippedWith``)."""
        robot_iri = self.robot() if robot is None else self.iri(robot)
        tool = self.backend.value(robot_iri, FOF.equippedWith)
        if not isinstance(tool, URIRef):
            raise UnknownEntityError(f"{self.qname(robot_iri)} is not equipped with a tool")
        return tool

    def tcp_transform(self, tool: str | URIRef) -> Pose:
        """Tool centre point relative to the tool frame (identity when not modelled)."""
        tool_iri = self.iri(tool)
        node = self.backend.value(tool_iri, FOF.tcpTransform)
        return Pose.identity() if node is None else self._read_transform(node, tool_iri)

    def held_artifact(self, tool: str | URIRef) -> URIRef | None:
        """The artifact whose spatial parent is the tool, if any."""
        tool_iri = self.iri(tool)
        for child, _, _ in self.backend.triples((None, FOF.spatialParent, tool_iri)):
            if isinstance(child, URIRef) and self.is_instance(child, FOF.Artifact):
                return child
        return None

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

    def mechanism(self, artifact: str | URIRef) -> MechanismInfo:
        """The joint of a revolute mechanism.

        Raises:
            UnknownEntityError: not a fof:RevoluteMechanism.
            KBError: a missing or malformed joint property.
        """
        iri = self._require(artifact, FOF.RevoluteMechanism)

        def number(prop: URIRef, default: float | None = None) -> float:
            return self._number(iri, prop, owner=iri, default=default)

        handle = self.backend.value(iri, FOF.handleDesign)
        if not isinstance(handle, URIRef):
            raise KBError(f"{self.qname(iri)} lacks fof:handleDesign")
        axis = np.array([number(FOF.axisX), number(FOF.axisY), number(FOF.axisZ)])
        norm = float(np.linalg.norm(axis))
        if not np.isfinite(norm) or abs(norm - 1.0) > 1e-6:
            raise KBError(f"{self.qname(iri)}: joint axis {axis.tolist()} is not a unit vector")
        return MechanismInfo(
            iri=iri,
            handle_design=handle,
            axis=(float(axis[0]), float(axis[1]), float(axis[2])),
            handle_offset=number(FOF.handleOffset, 0.0),
            position=number(FOF.jointPosition, 0.0),
            lower=number(FOF.jointLowerLimit),
            upper=number(FOF.jointUpperLimit),
            friction=number(FOF.jointFriction, 0.0),
        )

    def handle_pose(self, mechanism: str | URIRef, angle: float | None = None) -> Pose:
        """World pose of a revolute mechanism's handle frame.

        base ∘ (offset along the axis) ∘ (rotation by ``angle`` about the axis); ``angle``
        is the KB's ``fof:jointPosition`` when omitted.
        """
        info = self.mechanism(mechanism)
        axis = np.asarray(info.axis, dtype=float)
        theta = info.position if angle is None else float(angle)
        quaternion = np.array([*(np.sin(theta / 2) * axis), np.cos(theta / 2)])
        return self.world_pose(info.iri) @ Pose(axis * info.handle_offset, quaternion)

    def set_joint_position(self, artifact: str | URIRef, position: float) -> None:
        """Record a mechanism's new angle (rad); it must lie within the joint limits."""
        info = self.mechanism(artifact)
        if not info.lower - 1e-9 <= position <= info.upper + 1e-9:
            raise WorldStateError(
                f"{self.qname(info.iri)}: angle {position:.4f} rad outside its limits "
                f"[{info.lower:.4f}, {info.upper:.4f}]"
            )
        self.backend.apply(
            remove=[(info.iri, FOF.jointPosition, None)],
            add=[(info.iri, FOF.jointPosition, Literal(float(position)))],
        )
        self._invalidate()

    def design_of(self, artifact: str | URIRef) -> URIRef | None:
        """The design an artifact is idealized by (``None`` for robots and tools)."""
        value = self.backend.value(self.iri(artifact), FOF.idealizedByDesign)
        return value if isinstance(value, URIRef) else None

    def artifacts(self) -> list[URIRef]:
        """All artifacts (instances of fof:Artifact or a subclass), sorted by IRI."""
        classes = {FOF.Artifact}
        frontier = [FOF.Artifact]
        while frontier:  # subclasses of fof:Artifact, transitively
            cls = frontier.pop()
            for sub_class, _, _ in self.backend.triples((None, RDFS.subClassOf, cls)):
                if sub_class not in classes:
                    classes.add(sub_class)  # type: ignore[arg-type]
                    frontier.append(sub_class)  # type: ignore[arg-type]
        found = {s for cls in classes for s, _, _ in self.backend.triples((None, RDF.type, cls))}
        return sorted((a for a in found if isinstance(a, URIRef)), key=str)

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
            return float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise KBError(
                f"{self.qname(owner)}: {self.qname(prop)} = {value!r} is not a number"
            ) from None

    def _require(self, entity: str | URIRef, cls: URIRef) -> URIRef:
        iri = self.iri(entity)
        if not self.is_instance(iri, cls):
            raise UnknownEntityError(f"{self.qname(iri)} is not a {self.qname(cls)} in the KB")
        return iri

    # ------------------------------------------------------------------ frames

    def _invalidate(self) -> None:
        self._world_cache.clear()
        self._local_cache.clear()

    def _read_transform(self, node: Node, owner: Node) -> Pose:
        values = []
        for key in _TRANSFORM_KEYS:
            value = self.backend.value(node, key)
            if value is None:
                raise FrameError(f"{self.qname(owner)}: transform lacks {self.qname(key)}")
            try:
                values.append(float(value))  # type: ignore[arg-type]
            except (TypeError, ValueError):
                raise FrameError(
                    f"{self.qname(owner)}: transform {self.qname(key)} = {value!r} is not a number"
                ) from None
        try:
            return Pose.from_xyz_quat(values[:3], values[3:])
        except ValueError as exc:
            raise FrameError(f"{self.qname(owner)}: invalid transform: {exc}") from exc

    def _transform_of(self, entity: Node, predicate: URIRef) -> Pose:
        node = self.backend.value(entity, predicate)
        if node is None:
            raise FrameError(f"{self.qname(entity)} has no {self.qname(predicate)}")
        return self._read_transform(node, entity)

    def local_pose(self, entity: str | URIRef) -> tuple[URIRef, Pose]:
        """``(spatial parent, pose relative to it)`` of an entity."""
        iri = self.iri(entity)
        cached = self._local_cache.get(iri)
        if cached is not None:
            return cached
        parent = self.backend.value(iri, FOF.spatialParent)
        if parent is None:
            if not self.exists(iri):
                raise UnknownEntityError(f"{self.qname(iri)} is not in the knowledge base")
            raise FrameError(f"{self.qname(iri)} has no fof:spatialParent")
        if not isinstance(parent, URIRef):
            raise FrameError(f"{self.qname(iri)}: spatial parent must be an IRI, got {parent!r}")
        entry = (parent, self._transform_of(iri, FOF.transform))
        self._local_cache[iri] = entry
        return entry

    def world_pose(self, entity: str | URIRef) -> Pose:
        """Pose of an entity in the world frame, through its ``spatialParent`` chain.

        Results are cached until the next write.

        Raises:
            CyclicFrameError: the chain loops (the message lists it).
            DanglingParentError: the chain ends at an entity that is not in the KB or
                has no parent and is not ``fof:world``.
        """
        iri = self.iri(entity)
        cached = self._world_cache.get(iri)
        if cached is not None:
            return cached
        chain: list[URIRef] = []
        seen: set[URIRef] = set()
        node = iri
        pose_in_world: Pose | None = None
        while node != FOF.world:
            hit = self._world_cache.get(node)
            if hit is not None:
                pose_in_world = hit
                break
            if node in seen:
                cycle = [*chain[chain.index(node) :], node]
                raise CyclicFrameError([self.qname(n) for n in cycle])
            if len(chain) > _MAX_CHAIN:
                raise FrameError(f"{self.qname(iri)}: spatialParent chain longer than {_MAX_CHAIN}")
            seen.add(node)
            chain.append(node)
            if node != iri and self.backend.value(node, FOF.spatialParent) is None:
                child = chain[-2]
                reason = (
                    "is not in the knowledge base"
                    if not self.exists(node)
                    else "has no spatial parent and is not fof:world"
                )
                raise DanglingParentError(self.qname(child), self.qname(node), reason)
            node = self.local_pose(node)[0]
        if pose_in_world is None:
            pose_in_world = Pose.identity()
            self._world_cache[FOF.world] = pose_in_world
        # Compose from the root down and cache every prefix of the chain.
        for member in reversed(chain):
            pose_in_world = pose_in_world @ self.local_pose(member)[1]
            self._world_cache[member] = pose_in_world
        return self._world_cache[iri] if chain else pose_in_world

    def relative_pose(self, entity: str | URIRef, relative_to: str | URIRef) -> Pose:
        """Pose of ``entity`` expressed in the frame of ``relative_to``."""
        return self.world_pose(relative_to).inverse() @ self.world_pose(entity)

    def set_pose(self, entity: str | URIRef, parent: str | URIRef, pose: Pose) -> None:
        """Give an entity a new spatial parent and a pose relative to it.

        Moving a stored artifact off its place ends its occupation.

        Raises:
            UnknownEntityError: the entity or the parent is not in the KB.
            CyclicFrameError: the parent is the entity or one of its descendants.
        """
        iri, parent_iri = self.iri(entity), self.iri(parent)
        self._check_new_parent(iri, parent_iri)
        remove: list[Pattern] = self._pose_removal(iri)
        occupation = self.backend.value(iri, FOF.causes)
        if occupation is not None and self.backend.value(occupation, FOF.ofPlace) != parent_iri:
            remove += self._occupation_removal(iri)
        self.backend.apply(remove=remove, add=self._pose_triples(iri, parent_iri, pose))
        self._invalidate()

    def _check_new_parent(self, iri: URIRef, parent_iri: URIRef) -> None:
        if not self.exists(iri):
            raise UnknownEntityError(f"{self.qname(iri)} is not in the knowledge base")
        if parent_iri != FOF.world and not self.exists(parent_iri):
            raise UnknownEntityError(
                f"spatial parent {self.qname(parent_iri)} of {self.qname(iri)} is not in the KB"
            )
        node: Node | None = parent_iri
        steps = 0
        while node is not None and node != FOF.world and steps <= _MAX_CHAIN:
            if node == iri:
                raise CyclicFrameError(
                    [self.qname(iri), self.qname(parent_iri), "...", self.qname(iri)]
                )
            node = self.backend.value(node, FOF.spatialParent)
            steps += 1

    def _pose_removal(self, iri: URIRef) -> list[Pattern]:
        remove: list[Pattern] = [(iri, FOF.spatialParent, None), (iri, FOF.transform, None)]
        old = self.backend.value(iri, FOF.transform)
        if isinstance(old, BNode | URIRef):
            remove.append((old, None, None))
        return remove

    def _occupation_removal(self, iri: URIRef) -> list[Pattern]:
        occupation = self.backend.value(iri, FOF.causes)
        if occupation is None:
            return []
        return [(iri, FOF.causes, None), (occupation, None, None), (None, None, occupation)]

    @staticmethod
    def _pose_triples(iri: URIRef, parent: URIRef, pose: Pose) -> list[Triple]:
        node = BNode()
        triples: list[Triple] = [
            (iri, FOF.spatialParent, parent),
            (iri, FOF.transform, node),
            (node, RDF.type, FOF.Transform),
        ]
        values = [*pose.position.tolist(), *pose.quaternion.tolist()]
        triples += [
            (node, key, Literal(float(v))) for key, v in zip(_TRANSFORM_KEYS, values, strict=True)
        ]
        return triples

    def frame_tree(self, root: str | URIRef = FOF.world) -> FrameNode:
        """The spatialParent tree below ``root`` (children sorted by IRI)."""
        children: dict[Node, list[URIRef]] = {}
        for child, _, parent in self.backend.triples((None, FOF.spatialParent, None)):
            children.setdefault(parent, []).append(child)  # type: ignore[arg-type]

        def build(node: URIRef, seen: frozenset[URIRef]) -> FrameNode:
            if node in seen:
                raise CyclicFrameError([self.qname(n) for n in seen] + [self.qname(node)])
            local = None if node == FOF.world else self.local_pose(node)[1]
            # Show the most telling type: one of ours before owl:NamedIndividual & co.
            kinds = sorted(self.types(node), key=lambda t: (not str(t).startswith(FOF), str(t)))
            kind = kinds[0] if kinds else None
            kids = tuple(build(c, seen | {node}) for c in sorted(children.get(node, []), key=str))
            return FrameNode(node, self.label(node), kind, local, kids)

        return build(self.iri(root), frozenset())

    # ------------------------------------------------------------------ world state

    def attach_to_gripper(
        self, artifact: str | URIRef, gripper: str | URIRef, grasp: Pose | None = None
    ) -> None:
        """The gripper takes an artifact: its occupation ends, the gripper becomes its parent.

        Args:
            grasp: TCP pose relative to the object (a grasp of its design). The artifact's
                pose relative to the gripper is then ``tcp @ grasp⁻¹``. When omitted the
                artifact keeps its current world pose.
        """
        artifact_iri = self._require(artifact, FOF.Artifact)
        gripper_iri = self._require(gripper, FOF.Tool)
        if self.backend.value(artifact_iri, FOF.spatialParent) == gripper_iri:
            raise WorldStateError(
                f"{self.qname(artifact_iri)} is already held by {self.qname(gripper_iri)}"
            )
        held = self.held_artifact(gripper_iri)
        if held is not None:
            raise WorldStateError(
                f"{self.qname(gripper_iri)} already holds {self.qname(held)}; place it first"
            )
        if grasp is None:
            relative = self.relative_pose(artifact_iri, gripper_iri)
        else:
            tcp_node = self.backend.value(gripper_iri, FOF.tcpTransform)
            tcp = (
                Pose.identity() if tcp_node is None else self._read_transform(tcp_node, gripper_iri)
            )
            relative = tcp @ grasp.inverse()
        self._check_new_parent(artifact_iri, gripper_iri)
        remove = self._pose_removal(artifact_iri) + self._occupation_removal(artifact_iri)
        self.backend.apply(
            remove=remove, add=self._pose_triples(artifact_iri, gripper_iri, relative)
        )
        self._invalidate()

    def placement(self, design: str | URIRef, place: str | URIRef) -> Pose:
        """The transform between a design and a place (artifact pose relative to the place)."""
        design_iri, place_iri = self.iri(design), self._require(place, FOF.Place)
        for _, _, placement in self.backend.triples((place_iri, FOF.hasPlacement, None)):
            if self.backend.value(placement, FOF.forDesign) == design_iri:
                return self._transform_of(placement, FOF.transform)
        raise WorldStateError(
            f"{self.qname(place_iri)} has no placement for design {self.qname(design_iri)}"
        )

    def place_on(self, artifact: str | URIRef, place: str | URIRef) -> URIRef:
        """Put an artifact on a free place: new parent, placement transform, new occupation.

        Returns:
            The IRI of the new occupation.

        Raises:
            WorldStateError: the place is occupied, or has no placement for the design.
        """
        artifact_iri = self._require(artifact, FOF.Artifact)
        place_iri = self._require(place, FOF.Place)
        for occupation, _, _ in self.backend.triples((None, FOF.ofPlace, place_iri)):
            occupant = next(
                (s for s, _, _ in self.backend.triples((None, FOF.causes, occupation))), None
            )
            raise WorldStateError(
                f"{self.qname(place_iri)} is occupied by {self.qname(occupant)}; "
                "choose a free place"
            )
        design = self.backend.value(artifact_iri, FOF.idealizedByDesign)
        if design is None:
            raise WorldStateError(f"{self.qname(artifact_iri)} has no design; cannot place it")
        pose = self.placement(design, place_iri)  # type: ignore[arg-type]
        self._check_new_parent(artifact_iri, place_iri)
        occupation = URIRef(f"{artifact_iri}_occupation")
        remove = self._pose_removal(artifact_iri) + self._occupation_removal(artifact_iri)
        add = [
            *self._pose_triples(artifact_iri, place_iri, pose),
            (artifact_iri, FOF.causes, occupation),
            (occupation, RDF.type, FOF.Occupation),
            (occupation, FOF.ofPlace, place_iri),
            (occupation, RDFS.label, Literal(f"occupation of {self.qname(place_iri)}")),
        ]
        self.backend.apply(remove=remove, add=add)
        self._invalidate()
        return occupation

    def add_artifact(
        self,
        artifact: str | URIRef,
        design: str | URIRef,
        parent: str | URIRef,
        pose: Pose,
        *,
        label: str | None = None,
    ) -> URIRef:
        """Create an artifact of a design at a pose relative to ``parent``.

        To put it into storage, pass a place as parent and then call :meth:`place_on`,
        or add it anywhere and place it.
        """
        iri = self.iri(artifact)
        if self.exists(iri):
            raise WorldStateError(f"{self.qname(iri)} already exists")
        design_iri = self._require(design, FOF.Design)
        parent_iri = self.iri(parent)
        if parent_iri != FOF.world and not self.exists(parent_iri):
            raise UnknownEntityError(f"spatial parent {self.qname(parent_iri)} is not in the KB")
        add: list[Triple] = [
            (iri, RDF.type, FOF.Artifact),
            (iri, RDF.type, OWL.NamedIndividual),
            (iri, FOF.idealizedByDesign, design_iri),
            (iri, RDFS.label, Literal(label or self.qname(iri))),
            *self._pose_triples(iri, parent_iri, pose),
        ]
        self.backend.apply(add=add)
        self._invalidate()
        return iri

    def remove_artifact(self, artifact: str | URIRef) -> None:
        """Delete an artifact, its transform and its occupation.

        Raises:
            WorldStateError: other entities have the artifact as spatial parent.
        """
        iri = self._require(artifact, FOF.Artifact)
        children = [s for s, _, _ in self.backend.triples((None, FOF.spatialParent, iri))]
        if children:
            raise WorldStateError(
                f"cannot remove {self.qname(iri)}: it is the spatial parent of "
                f"{', '.join(self.qname(c) for c in children)}"
            )
        remove = (
            self._pose_removal(iri)
            + self._occupation_removal(iri)
            + [(iri, None, None), (None, None, iri)]
        )
        self.backend.apply(remove=remove)
        self._invalidate()

    # ------------------------------------------------------------------ skills and tasks

    def export_skill_library(self, registry: Any) -> None:
        """Write skill declarations into the KB (class, label, parameters, outputs)."""
        from .library import described_class_patterns, skill_library_triples

        self._skill_registry = registry
        graph = Graph()
        for triple in skill_library_triples(self, registry):
            graph.add(triple)
        replaced = described_class_patterns(self, registry)
        self.backend.apply(remove=replaced, add=iter(graph))
        for pattern in replaced:
            self._builtin.remove(pattern)
        for triple in graph:
            self._builtin.add(triple)
        self._invalidate()

    @property
    def skill_registry(self) -> Any:
        """The skill library exported into this KB."""
        if self._skill_registry is None:
            from ..skill import SkillRegistry

            self._skill_registry = SkillRegistry()
        return self._skill_registry

    def add_task(self, spec: Any, *, check_world: bool = True) -> URIRef:
        """Add a task (a :class:`~fof_framework.tasks.TaskSpec`) with all its skill instances.

        Every step is checked against its skill declaration and, with ``check_world``,
        against the current world (IRI values must name existing individuals of the
        parameter's class). Nothing is written if any step is invalid.
        """
        from .library import task_triples

        iri, triples = task_triples(self, spec, check_world=check_world)
        self.backend.apply(add=triples)
        self._invalidate()
        return iri

    def add_skill_instance(
        self,
        task: str | URIRef,
        skill: str,
        params: Mapping[str, Any],
        *,
        label: str | None = None,
    ) -> URIRef:
        """Append a skill instance to an existing task.

        Raises:
            SkillError: unknown skill, unknown/missing parameters, wrong types, or IRI
                values that do not name an individual of the declared class.
        """
        from .library import skill_instance_triples

        task_iri = self._require(task, FOF.Task)
        earlier = [s.skill for s in self.read_task(task_iri).steps]
        step, triples = skill_instance_triples(
            self, task_iri, len(earlier), skill, params, label, earlier=earlier
        )
        self.backend.apply(add=triples)
        self._invalidate()
        return step

    def read_task(self, task: str | URIRef) -> Any:
        """The task as a :class:`~fof_framework.tasks.TaskSpec` (inverse of :meth:`add_task`)."""
        from .library import read_task

        return read_task(self, self._require(task, FOF.Task))

    def task_steps(self, task: str | URIRef) -> list[TaskStep]:
        """The skill instances of a task in step order."""
        rows = self.named_query("task_steps", task=self._require(task, FOF.Task))
        return [
            TaskStep(
                row["step"],  # type: ignore[arg-type]
                int(_python(row["index"])),
                str(row["name"]),
                None if row["label"] is None else str(row["label"]),
            )
            for row in rows
        ]

    def record_execution(self, task: str | URIRef, report: Mapping[str, Any]) -> URIRef:
        """Store an execution trace of a task (see :mod:`fof_framework.execution`)."""
        from .library import execution_triples

        run, triples = execution_triples(self, self._require(task, FOF.Task), report)
        self.backend.apply(add=triples)
        self._invalidate()
        return run

    def skill_parameters(self, step: str | URIRef) -> dict[str, Any]:
        """Parameter values of a skill instance with the declaration's defaults filled in.

        IRI values are ``URIRef``, literals Python values, and values wired from an earlier
        step's output :class:`~fof_framework.tasks.OutputRef` (the executor resolves them).
        """
        from .library import parameter_value

        step_iri = self._require(step, FOF.Skill)
        explicit = {
            str(r["name"]): parameter_value(r)
            for r in self.named_query("step_parameters", step=step_iri)
        }
        name = None
        for cls in self.types(step_iri):
            value = self.backend.value(cls, FOF.skillName)
            if value is not None:
                name = str(value)
        if name is None:
            raise UnknownEntityError(f"{self.qname(step_iri)} is not an instance of a known skill")
        params = self.parameter_defaults(name)
        for key, value in explicit.items():
            params[key] = URIRef(value) if isinstance(value, Ref) else value
        return params

    def parameter_defaults(self, skill: str) -> dict[str, Any]:
        """Default values of a skill type's optional parameters, as the KB declares them.

        They come from the exported skill library, so they are the values SPARQL and the
        editor see.
        """
        return {
            str(row["name"]): _python(row["default"])
            for row in self.named_query("parameter_defaults", skillName=skill)
        }

    def instances_of(self, cls: str | URIRef) -> list[URIRef]:
        """Individuals of a class or of one of its subclasses, sorted by IRI."""
        rows = self.query(
            "SELECT DISTINCT ?x WHERE { ?x a/rdfs:subClassOf* ?class . FILTER(isIRI(?x)) }",
            **{"class": self.iri(cls)},
        )
        return sorted((r["x"] for r in rows if isinstance(r["x"], URIRef)), key=str)

    def set_skill_outputs(self, step: str | URIRef, outputs: Mapping[str, Any]) -> None:
        """Record the outputs an executed skill instance produced (replacing earlier ones)."""
        step_iri = self._require(step, FOF.Skill)
        remove: list[Pattern] = [(step_iri, FOF.hasOutput, None)]
        for _, _, old in self.backend.triples((step_iri, FOF.hasOutput, None)):
            remove.append((old, None, None))
        add: list[Triple] = []
        for name, value in sorted(outputs.items()):
            node = URIRef(f"{step_iri}_output_{name}")
            add += [
                (step_iri, FOF.hasOutput, node),
                (node, RDF.type, FOF.Output),
                (node, FOF.parameterName, Literal(name)),
                (node, FOF.value, value if isinstance(value, URIRef) else Literal(value)),
            ]
        self.backend.apply(remove=remove, add=add)
        self._invalidate()

    def skill_outputs(self, step: str | URIRef) -> dict[str, Any]:
        """Outputs recorded for a skill instance (IRIs as ``URIRef``, literals as Python values)."""
        outputs: dict[str, Any] = {}
        for _, _, node in self.backend.triples((self.iri(step), FOF.hasOutput, None)):
            name = self.backend.value(node, FOF.parameterName)
            value = self.backend.value(node, FOF.value)
            if name is not None and value is not None:
                outputs[str(name)] = value.toPython() if isinstance(value, Literal) else value
        return outputs

    def tasks(self) -> list[URIRef]:
        """IRIs of all tasks in the KB."""
        return sorted(
            (
                s
                for s, _, _ in self.backend.triples((None, RDF.type, FOF.Task))
                if isinstance(s, URIRef)
            ),
            key=str,
        )

    def unimplemented_skill_types(self) -> list[str]:
        """Names of skill types the KB declares (``fof:skillName``) that no skill implements.

        E.g. a thesis skill type the ontology names before the library has it; a task
        step of such a type cannot be added.
        """
        implemented = set(self.skill_registry.names())
        declared = {str(name) for _, _, name in self.backend.triples((None, FOF.skillName, None))}
        return sorted(declared - implemented)

    def skill_library(self) -> list[dict[str, Any]]:
        """Skill types in the KB with their parameters (the named query ``skill_library``)."""
        skills: dict[URIRef, dict[str, Any]] = {}
        for row in self.named_query("skill_library"):
            entry = skills.setdefault(
                row["skill"],  # type: ignore[arg-type]
                {
                    "iri": row["skill"],
                    "name": str(row["name"]),
                    "label": None if row["label"] is None else str(row["label"]),
                    "comment": None if row["comment"] is None else str(row["comment"]),
                    "kind": row["kind"],
                    "parameters": {},
                },
            )
            if row["param"] is not None:
                entry["parameters"][str(row["paramName"])] = {
                    "label": None if row["paramLabel"] is None else str(row["paramLabel"]),
                    "type": row["datatype"] if row["range"] is None else row["range"],
                    "default": _python(row["default"]),
                    "required": bool(_python(row["required"])),
                    "unit": None if row["unit"] is None else str(row["unit"]),
                }
        return sorted(skills.values(), key=lambda s: s["name"])

    # ------------------------------------------------------------------ recognition results

    def add_demonstration(
        self,
        iri: str | URIRef,
        *,
        data_file: str,
        index: int,
        num_samples: int,
        sample_rate: float = SAMPLE_RATE,
        label: str | None = None,
    ) -> URIRef:
        """Record a demonstration whose skills are recognized (thesis 4.2.5).

        Args:
            iri: IRI of the new ``fof:Demonstration`` (full or prefixed).
            data_file: file holding the N x 15 samples (thesis Eq. 3.3).
            index: index (>= 0) of the demonstration within ``data_file``.
            num_samples: number of samples N (>= 1).
            sample_rate: samples per second (50 Hz in the thesis).
            label: ``rdfs:label``; by default derived from file and index.

        Raises:
            WorldStateError: ``iri`` is already in the KB.
            ValueError: an out-of-range argument.
        """
        from .recognition import demonstration_triples

        demo = self.iri(iri)
        triples = demonstration_triples(
            self,
            demo,
            data_file=data_file,
            index=index,
            num_samples=num_samples,
            sample_rate=sample_rate,
            label=label,
        )
        self.backend.apply(add=triples)
        self._invalidate()
        return demo

    def add_segment(
        self,
        demonstration: str | URIRef,
        start: int,
        end: int,
        scores: Sequence[tuple[str, float]],
        *,
        accepted: str | None = None,
    ) -> URIRef:
        """Record a contact segment with the classifier's ranked scores (thesis 4.2.5).

        Args:
            demonstration: a ``fof:Demonstration`` of the KB.
            start: first sample (inclusive, >= 0).
            end: last sample (exclusive, ``start < end <= numSamples``).
            scores: ``(skill name, decision score)`` of the skill types, best first;
                the position gives ``fof:rank`` (1-based) and the first skill becomes
                ``fof:recognizedSkill``. Skill names are the library's (``"touch"``...);
                skill class IRIs (``"fof:TouchSkill"``) are accepted too.
            accepted: skill the user already accepted or corrected to, if any.

        Returns:
            The segment IRI, ``<demonstration>_segment_<k>`` for the k-th segment added.

        Raises:
            UnknownEntityError: not a demonstration, or an unknown skill name (the
                message lists the known skills).
            ValueError: bad ``start``/``end`` (also: overlapping an existing segment),
                empty, non-finite, unordered or duplicate scores.
        """
        from .recognition import segment_triples

        demo = self._require(demonstration, FOF.Demonstration)
        segment, triples = segment_triples(self, demo, start, end, scores, accepted)
        self.backend.apply(add=triples)
        self._invalidate()
        return segment

    def set_accepted_skill(self, segment: str | URIRef, skill: str | None) -> None:
        """Record the user's accept/correct of a segment's skill (thesis 4.2.5).

        Replaces any earlier ``fof:acceptedSkill``; ``None`` clears it.

        Raises:
            UnknownEntityError: not a segment, or an unknown skill name.
        """
        from .recognition import accepted_skill_change

        segment_iri = self._require(segment, FOF.Segment)
        remove, add = accepted_skill_change(self, segment_iri, skill)
        self.backend.apply(remove=remove, add=add)
        self._invalidate()

    def recognition_results(self, demonstration: str | URIRef) -> list[Any]:
        """Recognition results of a demonstration, one per segment in start order.

        Returns:
            :class:`~fof_framework.kb.recognition.SegmentResult` s (iri, start, end,
            recognized, accepted, scores as ``(skill, score, rank)`` best first); skills
            are skill names (thesis 4.2.5).
        """
        from .recognition import recognition_results

        return recognition_results(self, self._require(demonstration, FOF.Demonstration))

    # ------------------------------------------------------------------ validation

    def validate(self) -> Any:
        """Validate the whole KB against the SHACL shapes.

        Returns:
            A :class:`~fof_framework.kb.validation.ValidationReport`.
        """
        from .validation import validate_graph

        return validate_graph(self.backend.snapshot())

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


@lru_cache(maxsize=16)
def _parsed_builtin(path: Path) -> Graph:
    """Shipped ontology files, parsed once per process (treat as read-only)."""
    graph = Graph()
    graph.parse(path, format=guess_format(path))
    return graph


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same directory + rename."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    directory.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        if path.exists():
            shutil.copymode(path, tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


__all__ = [
    "FrameNode",
    "Grasp",
    "KnowledgeBase",
    "QueryResult",
    "StoredArtifact",
    "atomic_write_text",
    "guess_format",
]
