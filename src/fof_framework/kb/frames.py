"""Frames: every spatial thing has a pose relative to its ``fof:spatialParent``.

World poses are resolved through the parent chain and cached until the next write;
moving an entity checks that the new parent does not close a cycle.
"""

from __future__ import annotations

from dataclasses import dataclass

from rdflib import BNode, Literal, URIRef
from rdflib.term import Node

from ..geometry import Pose
from .backend import Pattern, Triple
from .core import KBCore, _python
from .errors import CyclicFrameError, DanglingParentError, FrameError, UnknownEntityError
from .namespaces import FOF, RDF

_TRANSFORM_KEYS = (FOF.x, FOF.y, FOF.z, FOF.qx, FOF.qy, FOF.qz, FOF.qw)
_MAX_CHAIN = 10_000


@dataclass(frozen=True)
class FrameNode:
    """An entity of the frame tree with its local pose and children."""

    iri: URIRef
    label: str | None
    kind: URIRef | None
    local: Pose | None
    children: tuple[FrameNode, ...]


class Frames(KBCore):
    """Poses through ``fof:spatialParent`` chains (part of
    :class:`~fof_framework.kb.KnowledgeBase`)."""

    def _read_transform(self, node: Node, owner: Node) -> Pose:
        values = []
        for key in _TRANSFORM_KEYS:
            value = self.backend.value(node, key)
            if value is None:
                raise FrameError(f"{self.qname(owner)}: transform lacks {self.qname(key)}")
            try:
                values.append(float(_python(value)))
            except (TypeError, ValueError):
                raise FrameError(
                    f"{self.qname(owner)}: transform {self.qname(key)} = {value!r} is not a number"
                ) from None
        try:
            return Pose.from_xyz_quat(values[:3], values[3:])
        except ValueError as exc:
            raise FrameError(f"{self.qname(owner)}: invalid transform: {exc}") from exc

    def _transform_of(self, entity: Node, predicate: URIRef) -> Pose:
        nodes = [o for _, _, o in self.backend.triples((entity, predicate, None))]
        if not nodes:
            raise FrameError(f"{self.qname(entity)} has no {self.qname(predicate)}")
        if len(nodes) > 1:
            raise FrameError(
                f"{self.qname(entity)} has {len(nodes)} values of {self.qname(predicate)}; "
                "a pose has exactly one"
            )
        return self._read_transform(nodes[0], entity)

    def local_pose(self, entity: str | URIRef) -> tuple[URIRef, Pose]:
        """``(spatial parent, pose relative to it)`` of an entity."""
        iri = self.iri(entity)
        cached = self._local_cache.get(iri)
        if cached is not None:
            return cached
        parents = [o for _, _, o in self.backend.triples((iri, FOF.spatialParent, None))]
        if not parents:
            if not self.exists(iri):
                raise UnknownEntityError(f"{self.qname(iri)} is not in the knowledge base")
            raise FrameError(f"{self.qname(iri)} has no fof:spatialParent")
        if len(parents) > 1:
            # Picking one would put the entity somewhere arbitrary (the shapes refuse it too).
            named = ", ".join(sorted(self.qname(p) for p in parents))
            raise FrameError(
                f"{self.qname(iri)} has {len(parents)} spatial parents ({named}); "
                "a frame has exactly one"
            )
        parent = parents[0]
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
            if isinstance(child, URIRef):
                children.setdefault(parent, []).append(child)

        def build(node: URIRef, seen: frozenset[URIRef]) -> FrameNode:
            if node in seen:
                raise CyclicFrameError([self.qname(n) for n in seen] + [self.qname(node)])
            local = None if node == FOF.world else self.local_pose(node)[1]
            # Show the most telling type: one of ours before owl:NamedIndividual & co.
            kinds = sorted(self.types(node), key=lambda t: (not str(t).startswith(FOF), str(t)))
            kind = kinds[0] if kinds else None
            kids = tuple(build(c, seen | {node}) for c in sorted(children.get(node, []), key=str))
            return FrameNode(node, self.label(node), kind, local, kids)

        tree = build(self.iri(root), frozenset())
        if self.iri(root) == FOF.world:
            # Entities with a parent that never reach the world (a cycle, a dangling
            # parent) are not in the tree: resolving one names what is wrong.
            placed: set[URIRef] = set()
            stack = [tree]
            while stack:
                node = stack.pop()
                placed.add(node.iri)
                stack.extend(node.children)
            stray = sorted({c for kids in children.values() for c in kids} - placed, key=str)
            for child in stray:
                self.world_pose(child)
        return tree
