"""World state: artifacts, designs, grasp sets, storages, places, occupations, mechanisms.

Reading the workcell (what is where, what can be grasped how, which places are free)
and changing it as small all-or-nothing updates: attach to the gripper, place, move,
add, remove, turn a mechanism.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from rdflib import Literal, URIRef
from rdflib.term import Node

from ..geometry import Pose
from ..workspace import WorkspaceError, check_reference
from .backend import Triple
from .core import _python, _uri, _uri_or_none
from .errors import KBError, UnknownEntityError, WorldStateError
from .frames import Frames
from .namespaces import FOF, OWL, RDF, RDFS


@dataclass(frozen=True)
class StoredArtifact:
    """An artifact with the place and storage it occupies (``None`` when not stored)."""

    artifact: URIRef
    place: URIRef | None
    storage: URIRef | None
    place_index: int | None


def _stored(row: dict[str, Node | None]) -> StoredArtifact:
    """A row with ``artifact``, ``place``, ``storage`` and ``index`` as a StoredArtifact."""
    return StoredArtifact(
        _uri(row["artifact"], "an artifact"),
        _uri_or_none(row["place"], "a place"),
        _uri_or_none(row["storage"], "a storage"),
        _python(row["index"]),
    )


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
    """Physical properties of a design: geometry, mass (0 = static), friction, colour and,
    for a compliant surface (a sponge, a rubber pad), its contact stiffness (N/m) and
    damping (N s/m); ``None`` = rigid."""

    iri: URIRef
    geometry: Geometry
    mass: float
    friction: float | None
    rgba: tuple[float, float, float, float] | None
    contact_stiffness: float | None = None
    contact_damping: float | None = None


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


class WorldState(Frames):
    """The workcell's contents and their updates (part of
    :class:`~fof_framework.kb.KnowledgeBase`)."""

    def artifacts_of_design(
        self, design: str | URIRef, storage: str | URIRef | None = None
    ) -> list[StoredArtifact]:
        """Artifacts of a design, optionally only those stored in ``storage``, in place order."""
        design_iri = self._require(design, FOF.Design)
        if storage is None:
            rows = self.named_query("artifacts_of_design", design=design_iri)
            return [_stored(r) for r in rows]
        storage_iri = self._require(storage, FOF.StorageDevice)
        rows = self.named_query(
            "artifacts_of_design_in_storage", design=design_iri, storage=storage_iri
        )
        return [_stored({**r, "storage": storage_iri}) for r in rows]

    def places(self, storage: str | URIRef) -> list[URIRef]:
        """All places of a storage, by place index (places without one last, by IRI)."""
        storage_iri = self._require(storage, FOF.StorageDevice)

        def order(place: Node) -> tuple[int, float, str]:
            index = _python(self.backend.value(place, FOF.placeIndex))
            return (0, float(index), str(place)) if index is not None else (1, 0.0, str(place))

        found = [p for p, _, _ in self.backend.triples((None, FOF.placeOf, storage_iri))]
        return sorted((p for p in found if isinstance(p, URIRef)), key=order)

    def stored_designs(self, storage: str | URIRef | None = None) -> set[URIRef]:
        """Designs of which an artifact occupies a place (of ``storage``), in one pass
        over the occupations (the editor asks it for every design option)."""
        places = None if storage is None else set(self.places(storage))
        designs: set[URIRef] = set()
        for occupation, _, place in self.backend.triples((None, FOF.ofPlace, None)):
            if places is not None and place not in places:
                continue
            for artifact, _, _ in self.backend.triples((None, FOF.causes, occupation)):
                design = self.backend.value(artifact, FOF.idealizedByDesign)
                if isinstance(design, URIRef):
                    designs.add(design)
        return designs

    def artifacts_on(self, place: str | URIRef) -> list[URIRef]:
        """Artifacts whose spatial parent is ``place`` (what the KB believes on it)."""
        iri = self.iri(place)
        return sorted(
            (
                child
                for child, _, _ in self.backend.triples((None, FOF.spatialParent, iri))
                if isinstance(child, URIRef) and self.is_instance(child, FOF.Artifact)
            ),
            key=str,
        )

    def storage_of(self, place: str | URIRef) -> URIRef | None:
        """The storage device a place belongs to (``fof:placeOf``), if any."""
        value = self.backend.value(self.iri(place), FOF.placeOf)
        return value if isinstance(value, URIRef) else None

    def free_places(self, storage: str | URIRef) -> list[URIRef]:
        """Places of a storage without an occupation, in place order."""
        rows = self.named_query("free_places", storage=self._require(storage, FOF.StorageDevice))
        return [_uri(r["place"], "a place") for r in rows]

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
        return _stored(rows[0])

    def grasp_set(self, design: str | URIRef) -> list[Grasp]:
        """Grasps of a design with approach and departure paths (relative to the object)."""
        design_iri = self._require(design, FOF.Design)
        grasps: dict[URIRef, dict[str, Any]] = {}
        for row in self.named_query("grasp_set", design=design_iri):
            grasp = _uri(row["grasp"], "a grasp")
            entry = grasps.setdefault(
                grasp, {"width": row["width"], "approach": {}, "departure": {}}
            )
            if row["waypoint"] is not None:
                kind = "approach" if row["pathKind"] == FOF.approachPath else "departure"
                entry[kind][int(_python(row["seq"]))] = row["waypoint"]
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
            # The file that declared the mesh is where a relative path starts, and the
            # workspace is where any path must end (a workcell is a file from elsewhere).
            try:
                mesh_path = check_reference(
                    str(mesh), base=self._file_base.get(geometry_node), what="mesh file"
                )
            except WorkspaceError as exc:
                raise KBError(f"{self.qname(iri)}: {exc}") from None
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
        compliance = [
            None if self.backend.value(iri, p) is None else self._number(iri, p, owner=iri)
            for p in (FOF.contactStiffness, FOF.contactDamping)
        ]
        if (compliance[0] is None) != (compliance[1] is None):
            raise KBError(
                f"{self.qname(iri)}: fof:contactStiffness and fof:contactDamping must be "
                "stated together (a compliant surface needs both)"
            )
        rgba_text = self.backend.value(iri, FOF.rgba)
        rgba: tuple[float, float, float, float] | None = None
        if rgba_text is not None:
            parts = str(rgba_text).split()
            if len(parts) != 4:
                raise KBError(
                    f"{self.qname(iri)}: fof:rgba {rgba_text!s} must be four numbers 'r g b a'"
                )
            r, g, b, a = (float(v) for v in parts)
            rgba = (r, g, b, a)
        return DesignInfo(
            iri=iri,
            geometry=geometry,
            mass=self._number(iri, FOF.mass, owner=iri),
            friction=None if friction is None else self._number(iri, FOF.friction, owner=iri),
            rgba=rgba,
            contact_stiffness=compliance[0],
            contact_damping=compliance[1],
        )

    def robot(self) -> URIRef:
        """The workcell's robot (exactly one fof:Robot is expected)."""
        robots = sorted(
            (s for s, _, _ in self.backend.triples((None, RDF.type, FOF.Robot))), key=str
        )
        if len(robots) != 1:
            found = ", ".join(self.qname(r) for r in robots) or "none"
            raise UnknownEntityError(f"expected exactly one fof:Robot in the KB, found {found}")
        return _uri(robots[0], "the robot")

    def robot_urdf(self, robot: str | URIRef | None = None) -> str | None:
        """The robot's kinematic model (``fof:urdf``: a path or a pybullet_data name)."""
        value = self.backend.value(self.robot() if robot is None else self.iri(robot), FOF.urdf)
        return None if value is None else str(value)

    def robot_options(self, robot: str | URIRef | None = None) -> dict[str, bool]:
        """How the robot feels and carries what it holds, and its gripper's fingers:
        ``payload_compensated`` (``fof:payloadCompensated`` of the robot, default true)
        and ``couple_fingers`` (``fof:coupledFingers`` of its gripper, default false)."""
        robot_iri = self.robot() if robot is None else self.iri(robot)
        compensated = self.backend.value(robot_iri, FOF.payloadCompensated)
        gripper = self.backend.value(robot_iri, FOF.equippedWith)
        coupled = None if gripper is None else self.backend.value(gripper, FOF.coupledFingers)
        return {
            "payload_compensated": True if compensated is None else bool(_python(compensated)),
            "couple_fingers": False if coupled is None else bool(_python(coupled)),
        }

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
                if isinstance(sub_class, URIRef) and sub_class not in classes:
                    classes.add(sub_class)
                    frontier.append(sub_class)
        found = {s for cls in classes for s, _, _ in self.backend.triples((None, RDF.type, cls))}
        return sorted((a for a in found if isinstance(a, URIRef)), key=str)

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
        design = self.design_of(artifact_iri)
        if design is None:
            raise WorldStateError(f"{self.qname(artifact_iri)} has no design; cannot place it")
        pose = self.placement(design, place_iri)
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
