"""Collision scene of the robot and the workcell: coal shapes checked through pinocchio.

Robot links use the convex hulls of the URDF collision meshes, built with
``coal.Convex.convexHull(points, False, None)`` (the same hulls Bullet uses for
non-static meshes). ``BVHModel.buildConvexRepresentation()`` is *not* used: it keeps
every vertex and yields wrong hulls (``panda_link6`` off by up to 5 cm).

Every KB artifact with a design becomes a static world object at its KB world pose:
box → ``coal.Box(full extents)``, cylinder → ``coal.Cylinder(radius, height)`` (axis z),
mesh → convex hull of the mesh vertices. Objects are named by their KB qname
(``"vw:table"``), links by their URDF link name (``"panda_link3"``).

Checked pairs (precomputed once per change of the scene; the loop runs in
C++ in ``pinocchio.computeCollisions`` / ``computeDistances``):

* self: every link pair except a link and its parent link (nearest ancestor link with
  geometry: link_i–link_i+1, link7–hand, hand–fingers), pairs rigidly fixed to the same
  joint (hand, fingers and link7 in the reduced model: their relative pose never changes),
  and pairs that collide in the home configuration :data:`~.model.Q_HOME` (listed in
  :attr:`CollisionScene.home_excluded`; empty for the pybullet Panda);
* robot vs. world: all links vs. all objects, except the object the robot base stands on
  (its KB spatial parent, ``vw:table``), which may touch ``panda_link0`` only;
* held object (:meth:`CollisionScene.attach`): vs. every link except hand and fingers,
  and vs. every world object except the given ``allowed`` list;
* pairs passed to :meth:`set_allowed` / :meth:`allow_contact` are skipped.

All distances are in metres; the internal frame is the robot base frame.
"""

from __future__ import annotations

import functools
import weakref
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import coal
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..geometry import Pose
from .model import Q_HOME, RobotModel, se3_from_pose

_LINK_GEOMETRY: weakref.WeakKeyDictionary[RobotModel, Any] = weakref.WeakKeyDictionary()
"""Link hulls per robot model (see :meth:`CollisionScene._robot_geometry`)."""

GRIPPER_LINKS = ("panda_hand", "panda_leftfinger", "panda_rightfinger")
"""Links that may touch a grasp target / held object."""


def convex_hull(points: ArrayLike) -> coal.ConvexBase:
    """Convex hull (coal, via qhull) of points of shape (n, 3), metres."""
    arr = np.asarray(points, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 3 or len(arr) < 4:
        raise ValueError(f"convex hull needs an (n >= 4, 3) point array, got {arr.shape}")
    vec = coal.StdVec_Vec3s()
    for p in arr:
        vec.append(p)
    return coal.Convex.convexHull(vec, False, None)


def mesh_hull(path: str | Path, scale: float = 1.0) -> coal.ConvexBase:
    """Convex hull of the vertices of a mesh file (any format assimp reads).

    Cached per (file, scale, modification time, size): scenes rebuilt from the KB share
    the hull instead of reloading the mesh.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"mesh file not found: {path}")
    stat = path.stat()
    return _mesh_hull(str(path.resolve()), float(scale), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=128)
def _mesh_hull(path: str, scale: float, _mtime_ns: int, _size: int) -> coal.ConvexBase:
    bvh = coal.MeshLoader().load(path, np.full(3, scale))
    return convex_hull(np.asarray(bvh.vertices()))


def coal_geometry(geometry: Any) -> coal.CollisionGeometry:
    """coal shape for a KB :class:`~fof_framework.kb.Geometry` (or a coal geometry as is)."""
    if isinstance(geometry, coal.CollisionGeometry):
        return geometry
    kind = getattr(geometry, "kind", None)
    if kind == "box":
        return coal.Box(*(float(s) for s in geometry.size))
    if kind == "cylinder":
        return coal.Cylinder(float(geometry.radius), float(geometry.height))
    if kind == "mesh":
        return mesh_hull(geometry.mesh_file, geometry.mesh_scale)
    raise ValueError(f"unsupported geometry {geometry!r}: expected box, cylinder or mesh")


@dataclass
class _Object:
    name: str
    geometry: coal.CollisionGeometry
    pose: Pose  # world pose


@dataclass
class _Attached:
    name: str
    geometry: coal.CollisionGeometry
    pose_in_tcp: Pose
    allowed: frozenset[str]


class CollisionScene:
    """Robot links + static world objects (+ an optional held object), checked with coal.

    Args:
        model: the robot.
        objects: world objects as ``(name, geometry, world_pose)``; geometry is a KB
            ``Geometry`` or a coal shape.
        support: name of the object the robot base stands on (may touch ``panda_link0``).
        allowed: extra name pairs to skip.
    """

    def __init__(
        self,
        model: RobotModel,
        objects: Iterable[tuple[str, Any, Pose]] = (),
        *,
        support: str | None = None,
        allowed: Iterable[tuple[str, str]] = (),
    ) -> None:
        self.model = model
        self.support = support
        self._kb: Any = None
        self._objects: dict[str, _Object] = {}
        self._parts: set[str] = set()  # mechanism handles "<qname>/handle" (from_kb)
        for name, geometry, pose in objects:
            self.add_object(name, geometry, pose, rebuild=False)
        self._allowed: set[frozenset[str]] = {frozenset(p) for p in allowed}
        self._attached: _Attached | None = None
        self._links = self._robot_geometry()
        self._link_names = [name for name, *_ in self._links]
        self.home_excluded: list[tuple[str, str]] = []
        self._margin = np.nan
        self._rebuild()
        self.home_excluded = [
            p
            for p in self._colliding(Q_HOME, 0.0)
            if p[0] in self._link_names and p[1] in self._link_names
        ]
        if self.home_excluded:
            self._rebuild()

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_kb(cls, kb: Any, model: RobotModel, *, robot: str | None = None) -> CollisionScene:
        """Scene of every KB artifact with a design, at its KB world pose.

        The robot is ``robot`` or the first ``fof:Robot`` artifact; its KB spatial parent
        becomes the support (touching ``panda_link0`` allowed). Artifacts whose frame
        hangs below the robot (held by the gripper) are attached to the hand instead.
        """
        artifacts = kb.artifacts()
        if robot is None:
            robots = [a for a in artifacts if kb.is_instance(a, "fof:Robot")]
            robot_iri = robots[0] if robots else None
        else:
            robot_iri = kb.iri(robot)
        support = None
        if robot_iri is not None:
            support = kb.qname(kb.local_pose(robot_iri)[0])
        scene = cls(model, support=support)
        scene._kb = kb
        held: list[tuple[str, Any, Pose]] = []
        for a in artifacts:
            design = kb.design_of(a)
            if design is None:
                continue
            geometry = coal_geometry(kb.design(design).geometry)
            name = kb.qname(a)
            if robot_iri is not None and _below(kb, a, robot_iri):
                gripper = kb.local_pose(a)[0]
                in_flange = kb.relative_pose(a, gripper)
                to_tcp = Pose.from_xyz_quat([0.0, 0.0, -model.tcp_offset])
                held.append((name, geometry, to_tcp @ in_flange))
                continue
            scene.add_object(name, geometry, kb.world_pose(a), rebuild=False)
            if kb.is_instance(a, "fof:RevoluteMechanism"):  # the handle at its current angle
                info = kb.mechanism(a)
                handle = coal_geometry(kb.design(info.handle_design).geometry)
                scene.add_object(f"{name}/handle", handle, kb.handle_pose(a), rebuild=False)
                scene._parts.add(f"{name}/handle")
        scene._rebuild()
        for name, geometry, pose in held[:1]:
            scene.attach(name, geometry, pose)
        return scene

    def _robot_geometry(self) -> list[tuple[str, int, int, pin.SE3, coal.ConvexBase]]:
        """(link name, parent joint, parent frame, placement, hull) per URDF collision geometry.

        The hulls depend on the robot model only: they are computed once per
        :class:`RobotModel` and shared by its scenes (the executor rebuilds the scene
        after every skill).
        """
        cached = _LINK_GEOMETRY.get(self.model)
        if cached is None:
            cached = _LINK_GEOMETRY[self.model] = self._link_hulls()
        return [(n, j, f, placement.copy(), hull) for n, j, f, placement, hull in cached]

    def _link_hulls(self) -> list[tuple[str, int, int, pin.SE3, coal.ConvexBase]]:
        model = self.model.model
        out: list[tuple[str, int, int, pin.SE3, coal.ConvexBase]] = []
        for go in self.model.collision_model.geometryObjects:
            link = model.frames[go.parentFrame].name
            geom = go.geometry
            if isinstance(geom, coal.BVHModelBase):
                # pinocchio already applied the URDF mesh scale to the vertices
                hull: Any = convex_hull(np.asarray(geom.vertices()))
            else:
                hull = geom
            name = link if all(n != link for n, *_ in out) else go.name
            out.append((name, go.parentJoint, go.parentFrame, go.placement.copy(), hull))
        return out

    def _parent_link(self) -> dict[str, str | None]:
        """Nearest ancestor link with geometry, per link (URDF tree)."""
        model = self.model.model
        with_geometry = {model.frames[f].name for _, _, f, _, _ in self._links}
        parents: dict[str, str | None] = {}
        for name, _, frame, _, _ in self._links:
            f = model.frames[frame].parentFrame
            parent = None
            seen: set[int] = set()
            while f not in seen:
                seen.add(f)
                fname = model.frames[f].name
                if fname in with_geometry and model.frames[f].type == pin.FrameType.BODY:
                    parent = fname
                    break
                f = model.frames[f].parentFrame
            parents[name] = parent
        return parents

    def add_object(self, name: str, geometry: Any, pose: Pose, *, rebuild: bool = True) -> None:
        """Add (or replace) a static world object at world ``pose``."""
        self._objects[name] = _Object(name, coal_geometry(geometry), pose)
        if rebuild:
            self._rebuild()

    def remove_object(self, name: str) -> None:
        """Remove a world object; KeyError if absent."""
        name = self._name(name)
        if name not in self._objects:
            raise KeyError(f"no world object {name!r}; have {sorted(self._objects)}")
        del self._objects[name]
        self._parts.discard(name)
        self._rebuild()

    @property
    def object_names(self) -> list[str]:
        """Names of the world objects, sorted (mechanism handles: :attr:`part_names`)."""
        return sorted(n for n in self._objects if n not in self._parts)

    @property
    def part_names(self) -> list[str]:
        """Names of the mechanism handles ``"<qname>/handle"`` (also checked), sorted."""
        return sorted(n for n in self._objects if n in self._parts)

    @property
    def link_names(self) -> list[str]:
        """Names of the robot links with collision geometry."""
        return list(self._link_names)

    def object_pose(self, name: str) -> Pose:
        """World pose of a world object."""
        return self._objects[self._name(name)].pose

    def objects_near(self, point: ArrayLike, radius: float) -> list[str]:
        """World objects (and handles) closer than ``radius`` (m) to a world point, by name."""
        sphere = coal.Sphere(1e-4)
        at = coal.Transform3s(np.eye(3), np.asarray(point, dtype=float))
        request = coal.DistanceRequest()
        near = []
        for name, obj in sorted(self._objects.items()):
            result = coal.DistanceResult()
            pose = obj.pose
            placement = coal.Transform3s(pose.rotation_matrix, np.asarray(pose.position))
            if coal.distance(sphere, at, obj.geometry, placement, request, result) < radius:
                near.append(name)
        return near

    def _name(self, entity: Any) -> str:
        text = str(entity)
        if text in self._objects or text in self._link_names:
            return text
        if self._kb is not None:
            try:
                return str(self._kb.qname(self._kb.iri(entity)))
            except Exception:
                return text
        return text

    # ------------------------------------------------------------------ allowed contacts
    def set_allowed(self, pairs: Iterable[tuple[str, str]]) -> None:
        """Replace the set of name pairs that may touch (links, objects, held object)."""
        self._allowed = {frozenset((self._name(a), self._name(b))) for a, b in pairs}
        self._rebuild()

    def allow_contact(self, artifact: Any, links: Sequence[str] = GRIPPER_LINKS) -> None:
        """Let ``links`` (default hand + fingers) and the held object touch ``artifact``."""
        name = self._name(artifact)
        for link in links:
            self._allowed.add(frozenset((link, name)))
        if self._attached is not None:
            self._allowed.add(frozenset((self._attached.name, name)))
        self._rebuild()

    def clear_allowed(self) -> None:
        """Forget every allowed pair."""
        self._allowed.clear()
        self._rebuild()

    @property
    def allowed(self) -> set[frozenset[str]]:
        """Currently allowed name pairs."""
        return set(self._allowed)

    # ------------------------------------------------------------------ held object
    def attach(
        self,
        artifact_iri: Any,
        geometry: Any,
        pose_in_tcp: Pose,
        allowed: Iterable[Any] = (),
    ) -> None:
        """Attach a held object to the hand.

        Args:
            artifact_iri: name / IRI of the object (its KB qname is used when known); a
                world object of the same name is removed (it now moves with the hand).
            geometry: KB Geometry or coal shape.
            pose_in_tcp: pose of the object frame in the TCP frame.
            allowed: world objects the held object may touch (e.g. its storage place).
        """
        if self._attached is not None:
            raise RuntimeError(
                f"already holding {self._attached.name}; detach() before attaching {artifact_iri}"
            )
        name = self._name(artifact_iri)
        self._objects.pop(name, None)
        self._attached = _Attached(
            name, coal_geometry(geometry), pose_in_tcp, frozenset(self._name(a) for a in allowed)
        )
        self._rebuild()

    def detach(self, world_pose: Pose | None = None) -> str | None:
        """Release the held object; with ``world_pose`` it becomes a world object there.

        Returns the name of the released object (``None`` if nothing was held).
        """
        held = self._attached
        self._attached = None
        if held is not None and world_pose is not None:
            self._objects[held.name] = _Object(held.name, held.geometry, world_pose)
        self._rebuild()
        return None if held is None else held.name

    @property
    def attached(self) -> str | None:
        """Name of the held object, if any."""
        return None if self._attached is None else self._attached.name

    # ------------------------------------------------------------------ pair set
    def _rebuild(self) -> None:
        """Recreate the pinocchio GeometryModel/Data and the precomputed pair list."""
        model = self.model
        gm = pin.GeometryModel()
        names: list[str] = []
        for name, joint, frame, placement, hull in self._links:
            gm.addGeometryObject(pin.GeometryObject(name, joint, frame, placement, hull))
            names.append(name)
        n_links = len(names)
        attached_idx = None
        if self._attached is not None:
            tcp = model.model.frames[model.tcp_id]
            placement = tcp.placement * se3_from_pose(self._attached.pose_in_tcp)
            gm.addGeometryObject(
                pin.GeometryObject(
                    self._attached.name,
                    tcp.parentJoint,
                    model.tcp_id,
                    placement,
                    self._attached.geometry,
                )
            )
            attached_idx = len(names)
            names.append(self._attached.name)
        base_inv = model.base.inverse()
        first_obj = len(names)
        for obj in self._objects.values():
            placement = base_inv * se3_from_pose(obj.pose)
            gm.addGeometryObject(pin.GeometryObject(obj.name, 0, 0, placement, obj.geometry))
            names.append(obj.name)

        parents = self._parent_link()
        joints = [j for _, j, _, _, _ in self._links]
        home = {frozenset(p) for p in self.home_excluded}
        pairs: list[tuple[int, int]] = []
        for i in range(n_links):
            for j in range(i + 1, n_links):
                a, b = names[i], names[j]
                if parents.get(a) == b or parents.get(b) == a or joints[i] == joints[j]:
                    continue
                if frozenset((a, b)) in home or frozenset((a, b)) in self._allowed:
                    continue
                pairs.append((i, j))
        for i in range(n_links):
            for k in range(first_obj, len(names)):
                a, b = names[i], names[k]
                if b == self.support and a != self._link_names[0]:
                    pass  # the support is checked against every link but link0
                elif b == self.support:
                    continue
                if frozenset((a, b)) in self._allowed:
                    continue
                pairs.append((i, k))
        if attached_idx is not None:
            held = self._attached
            assert held is not None
            for i in range(n_links):
                if names[i] in GRIPPER_LINKS or frozenset((names[i], held.name)) in self._allowed:
                    continue
                pairs.append((i, attached_idx))
            for k in range(first_obj, len(names)):
                if names[k] in held.allowed or frozenset((names[k], held.name)) in self._allowed:
                    continue
                pairs.append((attached_idx, k))
        for i, j in pairs:
            gm.addCollisionPair(pin.CollisionPair(i, j))
        self._broadphase = None  # drop the manager before the models it points to
        gd = pin.GeometryData(gm)
        for req in gd.distanceRequests:
            if hasattr(req, "enable_signed_distance"):
                req.enable_signed_distance = True
        self._gm = gm
        self._gd = gd
        self._names = names
        self._pairs = pairs
        self._margin = np.nan
        self._broadphase = _broadphase(model.model, gm, gd)

    @property
    def pairs(self) -> list[tuple[str, str]]:
        """Checked pairs by name (self pairs, robot–world, held object)."""
        return [(self._names[i], self._names[j]) for i, j in self._pairs]

    # ------------------------------------------------------------------ queries
    def _set_margin(self, margin: float) -> None:
        if margin != self._margin:
            for req in self._gd.collisionRequests:
                req.security_margin = float(margin)
            self._margin = margin

    def is_valid(self, q: ArrayLike, margin: float = 0.01) -> bool:
        """True if no checked pair is closer than ``margin`` (m) at ``q`` (7,) rad.

        Joint limits are not checked here (the planner's state space enforces them).
        Pairs whose world AABBs, each inflated by half the margin, do not overlap are
        skipped (conservative: same answer as :meth:`is_valid_exact`, several times faster).
        """
        if self._margin != margin:
            self._set_margin(margin)
        if self._broadphase is None:
            return not pin.computeCollisions(
                self.model.model, self.model.data, self._gm, self._gd, np.asarray(q, float), True
            )
        return not pin.computeCollisions(
            self.model.model, self.model.data, self._broadphase, np.asarray(q, float), True
        )

    def is_valid_exact(self, q: ArrayLike, margin: float = 0.01) -> bool:
        """:meth:`is_valid` without the AABB pre-filter: every checked pair goes to coal."""
        if self._margin != margin:
            self._set_margin(margin)
        return not pin.computeCollisions(
            self.model.model, self.model.data, self._gm, self._gd, np.asarray(q, float), True
        )

    def distance(self, q: ArrayLike) -> float:
        """Minimum signed distance (m) over the checked pairs at ``q``; < 0 = penetration."""
        if not self._pairs:
            return float("inf")
        idx = pin.computeDistances(
            self.model.model, self.model.data, self._gm, self._gd, np.asarray(q, float)
        )
        return float(self._gd.distanceResults[idx].min_distance)

    def distances(self, q: ArrayLike) -> dict[tuple[str, str], float]:
        """Signed distance (m) of every checked pair at ``q``."""
        pin.computeDistances(
            self.model.model, self.model.data, self._gm, self._gd, np.asarray(q, float)
        )
        return {
            (self._names[i], self._names[j]): float(self._gd.distanceResults[k].min_distance)
            for k, (i, j) in enumerate(self._pairs)
        }

    def _colliding(self, q: ArrayLike, margin: float) -> list[tuple[str, str]]:
        self._set_margin(margin)
        pin.computeCollisions(
            self.model.model, self.model.data, self._gm, self._gd, np.asarray(q, float), False
        )
        return [
            (self._names[i], self._names[j])
            for k, (i, j) in enumerate(self._pairs)
            if self._gd.collisionResults[k].isCollision()
        ]

    def collisions(self, q: ArrayLike, margin: float = 0.0) -> list[tuple[str, str]]:
        """Pairs ``(name_a, name_b)`` closer than ``margin`` (m) at ``q`` (link names / qnames)."""
        return self._colliding(self.model.check_q(q), margin)

    def world_placements(self, q: ArrayLike) -> dict[str, Pose]:
        """World pose of every geometry (links, held object, objects) at ``q``."""
        pin.updateGeometryPlacements(
            self.model.model, self.model.data, self._gm, self._gd, np.asarray(q, float)
        )
        from .model import pose_from_se3

        return {
            name: pose_from_se3(self.model.base * self._gd.oMg[k])
            for k, name in enumerate(self._names)
        }


def _broadphase(model: pin.Model, gm: pin.GeometryModel, gd: pin.GeometryData) -> Any:
    """pinocchio's naive broadphase over ``gm``'s collision pairs, or ``None``.

    Each object's world AABB (the exact world box of its rotated local AABB) is inflated
    by ``(security_margin + break_distance) / 2`` of its pairs on every update, so a pair
    is skipped only when its objects are farther apart than the margin: conservative.
    The manager treats a geometry with an empty local AABB as inactive (it would never be
    checked), so such a scene keeps the exact all-pairs check (``None``).
    """
    if not gm.collisionPairs:
        return None
    for go in gm.geometryObjects:
        geom = go.geometry
        geom.computeLocalAABB()
        if not geom.aabb_local.volume() > 0.0 or not np.isfinite(geom.aabb_radius):
            return None
    return pin.BroadPhaseManager_NaiveCollisionManager(model, gm, gd)


def _below(kb: Any, entity: Any, ancestor: Any) -> bool:
    """True if ``ancestor`` is in the spatial-parent chain of ``entity``."""
    node = entity
    for _ in range(64):
        try:
            parent, _pose = kb.local_pose(node)
        except Exception:
            return False
        if parent == ancestor:
            return True
        if parent == node:
            return False
        node = parent
    return False


__all__ = [
    "GRIPPER_LINKS",
    "CollisionScene",
    "coal_geometry",
    "convex_hull",
    "mesh_hull",
]
