"""The 3D scene of a simulated workcell for the page's viewer (``static/viewer.js``).

:class:`SceneView` reads a :class:`~fof_framework.sim.world.SimWorld` and produces

* :meth:`SceneView.geometry`: every object once, JSON-ready: id, label, kind, world pose
  and its parts (boxes, cylinders, spheres and triangle meshes, each with an offset in
  the object frame and a colour);
* :meth:`SceneView.poses`: only the world poses, cheap enough to send ~10 times a second
  while a task runs.

Objects are the KB artifacts that have a body (id = the artifact's compact name, e.g.
``vw:housing_1``); a body with joints (a revolute mechanism) adds one object per link
that has geometry (``vw:valve/link1``). The robot is one object per link, base included
(``vw:robot/panda_link0`` …), so the viewer only moves rigid objects. The scene::

    {"objects": [{"id": "vw:housing_1", "label": "housing 1",
                  "kind": "artifact" | "robot" | "tool" | "fixture",
                  "group": "vw:housing_1",        # the KB artifact (the robot for its links)
                  "pose": [x, y, z, qx, qy, qz, qw],   # world pose of the object frame
                  "parts": [
                      {"shape": "box", "size": [sx, sy, sz], "offset": pose, "color": rgba},
                      {"shape": "cylinder", "radius": r, "length": l, ...},  # axis local z
                      {"shape": "sphere", "radius": r, ...},
                      {"shape": "mesh", "vertices": [x, y, z, ...], "indices": [i, j, k, ...],
                       ...}]}]}

Parts are centred on their frame; ``offset`` is the part frame in the object frame, mesh
vertices are scaled and in the part frame, colours are RGBA in 0..1. Kinds: ``robot`` for
the robot's links, ``tool`` for fof:Tool bodies, ``fixture`` for workcell furniture
(fof:Table, fof:StorageDevice and so fof:Fixture), ``artifact`` for the rest. Lengths
are rounded to 0.01 mm (vertices 0.1 mm), quaternions to 1e-5.

Frames. An object's pose is its *link frame* (URDF link frame; for an artifact the body
frame, the same as :meth:`SimWorld.pose_of`), never pybullet's centre-of-mass frame:
``getVisualShapeData`` reports the visual origin relative to the link frame (measured:
the Panda's URDF visual origins are zero while its inertial origins are not, and pybullet
reports zero), ``getLinkState``'s ``worldLinkFramePosition/Orientation`` is that frame,
and a base's link frame is its centre-of-mass pose times the inverse base inertial frame.
Collision data (the fallback) are relative to the inertial frame instead, and
``getMeshData`` returns collision vertices already in the inertial frame.

Meshes. pybullet gives no access to the triangles of a *visual* mesh, so the visual mesh
file pybullet itself reports for a loaded visual shape is read (OBJ with its MTL colours,
or binary STL). Nothing else is read: no path comes from a request, the file must be a
regular ``.obj``/``.stl`` file below :data:`MAX_MESH_FILE_BYTES`, and an OBJ's material
library must lie in the OBJ's own folder. When the file cannot be used, the link's
collision shapes are shown instead (primitives, or the convex hull of the collision
vertices pybullet holds). Meshes above ``max_mesh_vertices`` are reduced by vertex
clustering (shape-preserving, unlike dropping triangles), per material colour.

Threads: pybullet clients are not thread-safe, so call :meth:`SceneView.poses` and the
first :meth:`SceneView.geometry` from the thread that steps the world. The cached
geometry is returned as is; do not mutate it.
"""

from __future__ import annotations

import math
import struct
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from ..kb import IRI
from ..sim.world import SimWorld

MAX_MESH_VERTICES = 5000
"""Upper bound of ``max_mesh_vertices`` (vertices of one source mesh)."""

DEFAULT_MESH_VERTICES = 2000
"""Vertices a source mesh is reduced to by default (the example scene stays < 1 MB)."""

MAX_MESH_FILE_BYTES = 64 * 1024 * 1024
"""Mesh files larger than this are not read (the collision geometry is shown)."""

MESH_SUFFIXES = frozenset({".obj", ".stl"})
"""Visual mesh files that are read."""

MESH_CACHE_SIZE = 64
"""Reduced meshes kept between :class:`SceneView` instances (every run builds a new one)."""

_POSE_DIGITS = 5
_VERTEX_DIGITS = 4
_COLOR_DIGITS = 3
_IDENTITY: tuple[tuple[float, float, float], tuple[float, float, float, float]] = (
    (0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 1.0),
)
_DEFAULT_RGBA = (0.7, 0.7, 0.7, 1.0)

Frame = tuple[tuple[float, ...], tuple[float, ...]]
"""(position (3,), quaternion xyzw (4,))."""


def _pose_list(pos: Any, orn: Any) -> list[float]:
    return [round(float(v), _POSE_DIGITS) for v in (*pos, *orn)]


def _color(rgba: Any) -> list[float]:
    return [round(min(1.0, max(0.0, float(c))), _COLOR_DIGITS) for c in rgba]


def _compose(a: Frame, b: Frame) -> Frame:
    pos, orn = pb.multiplyTransforms(a[0], a[1], b[0], b[1])
    return tuple(pos), tuple(orn)


def _is_identity(frame: Frame) -> bool:
    pos, orn = frame
    return max(abs(v) for v in pos) < 1e-12 and abs(abs(orn[3]) - 1.0) < 1e-12


# --------------------------------------------------------------------------- meshes


@dataclass
class _Mesh:
    """Triangles of one colour: vertices (n, 3) float, faces (m, 3) int."""

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    rgba: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)


def _safe_mesh_file(name: str) -> Path | None:
    """The mesh file pybullet reported, when it is one this module reads."""
    if not name or name == "unknown_file":
        return None
    path = Path(name)
    try:
        if path.suffix.lower() not in MESH_SUFFIXES or not path.is_file():
            return None
        if path.stat().st_size > MAX_MESH_FILE_BYTES:
            return None
    except OSError:
        return None
    return path


def _read_mtl(obj: Path, library: str) -> dict[str, tuple[float, float, float, float]]:
    """Diffuse colours (Kd, d) of an OBJ's material library in the OBJ's own folder."""
    folder = obj.parent.resolve()
    path = (folder / library).resolve()
    if path.parent != folder or path.suffix.lower() != ".mtl" or not path.is_file():
        return {}
    if path.stat().st_size > MAX_MESH_FILE_BYTES:
        return {}
    colours: dict[str, tuple[float, float, float, float]] = {}
    name: str | None = None
    kd = (1.0, 1.0, 1.0)
    alpha = 1.0
    for raw in path.read_text(errors="replace").splitlines():
        words = raw.split()
        if not words:
            continue
        if words[0] == "newmtl":
            if name is not None:
                colours[name] = (*kd, alpha)
            name, kd, alpha = " ".join(words[1:]), (1.0, 1.0, 1.0), 1.0
        elif words[0] == "Kd" and len(words) >= 4:
            kd = (float(words[1]), float(words[2]), float(words[3]))
        elif words[0] == "d" and len(words) >= 2:
            alpha = float(words[1])
    if name is not None:
        colours[name] = (*kd, alpha)
    return colours


def _read_obj(path: Path) -> list[_Mesh]:
    """Triangles of an OBJ file, one :class:`_Mesh` per material colour (Kd)."""
    vertices: list[list[float]] = []
    faces: dict[tuple[float, ...], list[list[int]]] = {}
    colours: dict[str, tuple[float, float, float, float]] = {}
    current: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0)
    group = faces.setdefault(current, [])
    for raw in path.read_text(errors="replace").splitlines():
        if raw.startswith("v "):
            words = raw.split()
            vertices.append([float(words[1]), float(words[2]), float(words[3])])
        elif raw.startswith("f "):
            n = len(vertices)
            ids = []
            for word in raw.split()[1:]:
                i = int(word.split("/", 1)[0])
                ids.append(i - 1 if i > 0 else n + i)
            for k in range(1, len(ids) - 1):  # fan-triangulate polygons
                group.append([ids[0], ids[k], ids[k + 1]])
        elif raw.startswith("usemtl"):
            current = colours.get(raw[6:].strip(), (1.0, 1.0, 1.0, 1.0))
            group = faces.setdefault(current, [])
        elif raw.startswith("mtllib"):
            for library in raw.split()[1:]:
                colours.update(_read_mtl(path, library))
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    meshes = []
    for rgba, tris in faces.items():
        if not tris:
            continue
        f = np.asarray(tris, dtype=np.int64)
        f = f[np.all((f >= 0) & (f < len(v)), axis=1)]
        if len(f):
            meshes.append(_Mesh(v, f, (rgba[0], rgba[1], rgba[2], rgba[3])))
    return meshes


def _read_stl(path: Path) -> list[_Mesh]:
    """Triangles of a binary STL file (ASCII STL is not read)."""
    data = path.read_bytes()
    if len(data) < 84:
        return []
    (count,) = struct.unpack_from("<I", data, 80)
    if len(data) < 84 + 50 * count or (data[:5] == b"solid" and len(data) != 84 + 50 * count):
        return []
    record = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    tris = np.frombuffer(data, dtype=record, count=count, offset=84)["v"].astype(float)
    vertices = tris.reshape(-1, 3)
    return [_Mesh(vertices, np.arange(len(vertices), dtype=np.int64).reshape(-1, 3))]


def _compact(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> _Mesh:
    """Only the vertices the faces use, exact duplicates merged, degenerate faces dropped."""
    used, inverse = np.unique(faces.ravel(), return_inverse=True)
    v = vertices[used]
    f = inverse.reshape(-1, 3)
    v, weld = np.unique(v, axis=0, return_inverse=True)
    f = weld.reshape(-1)[f]
    return _Mesh(v, _clean_faces(f))


def _clean_faces(f: NDArray[np.int64]) -> NDArray[np.int64]:
    """Faces without repeated corners or duplicates (first orientation kept)."""
    keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    f = f[keep]
    if not len(f):
        return f.reshape(0, 3)
    _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    return f[np.sort(first)]


def _cluster(v: NDArray[np.float64], cell: float) -> tuple[NDArray[np.int64], int]:
    """Cluster index of every vertex on a grid of ``cell`` m, and the number of clusters."""
    keys = np.floor((v - v.min(axis=0)) / cell).astype(np.int64)
    span = keys.max(axis=0) + 1
    flat = (keys[:, 0] * span[1] + keys[:, 1]) * span[2] + keys[:, 2]
    _, inverse = np.unique(flat, return_inverse=True)
    return inverse.reshape(-1), int(inverse.max()) + 1


def decimate(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], target: int
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A triangle mesh reduced to at most ``target`` vertices by vertex clustering.

    The vertices are binned on a grid whose cell size is bisected until the number of
    occupied cells is the largest not above ``target``; each cell becomes one vertex (the
    mean of its members) and triangles that collapse are dropped. When that leaves no
    triangle (a tiny target), the convex hull of the vertices is returned.

    Args:
        vertices: (n, 3) positions.
        faces: (m, 3) vertex indices.
        target: vertex budget (≥ 4).

    Returns:
        ``(vertices, faces)`` with ``len(vertices) <= target``.
    """
    mesh = _compact(np.asarray(vertices, dtype=float), np.asarray(faces, dtype=np.int64))
    v, f = mesh.vertices, mesh.faces
    target = max(4, int(target))
    if len(v) <= target:
        return v, f
    extent = float(np.ptp(v, axis=0).max()) or 1e-9
    lo, hi = extent * 1e-4, extent * 1.0001  # hi: a single cell
    best: tuple[NDArray[np.int64], int] = _cluster(v, hi)
    for _ in range(24):  # bisection on a log scale
        cell = math.sqrt(lo * hi)
        labels, count = _cluster(v, cell)
        if count <= target:
            hi, best = cell, (labels, count)
        else:
            lo = cell
        if hi / lo < 1.01:
            break
    labels, count = best
    sums = np.zeros((count, 3))
    np.add.at(sums, labels, v)
    centres = sums / np.bincount(labels, minlength=count)[:, None]
    new_faces = _clean_faces(labels[f])
    if not len(new_faces):
        return _hull(v, target)
    reduced = _compact(centres, new_faces)
    return reduced.vertices, reduced.faces


def _hull(v: NDArray[np.float64], target: int) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Convex hull triangles of points (at most ``target`` vertices, subsampled if needed)."""
    from scipy.spatial import ConvexHull, QhullError

    points = np.unique(np.asarray(v, dtype=float), axis=0)
    if len(points) > 4 * target:  # hull vertices of a huge cloud: thin it first
        points = points[np.linspace(0, len(points) - 1, 4 * target).astype(int)]
    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError):
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    mesh = _compact(points, hull.simplices.astype(np.int64))
    if len(mesh.vertices) > target:
        return decimate(mesh.vertices, mesh.faces, target)
    return mesh.vertices, mesh.faces


_MESH_CACHE: dict[tuple[Any, ...], list[_Mesh]] = {}
"""(path, mtime, size, scale, vertex budget) → reduced meshes (never mutated)."""


_MESH_LOCK = threading.Lock()


def clear_mesh_cache() -> None:
    """Forget the reduced meshes (the next :meth:`SceneView.geometry` reads the files)."""
    with _MESH_LOCK:
        _MESH_CACHE.clear()


# --------------------------------------------------------------------------- parts


def _primitive(geometry: int, dims: Any, offset: Frame, rgba: Any) -> list[dict[str, Any]]:
    """Parts of a pybullet primitive shape (visual-data convention of ``dims``)."""
    base: dict[str, Any] = {"offset": _pose_list(*offset), "color": _color(rgba)}
    if geometry == pb.GEOM_BOX:
        return [{"shape": "box", "size": [round(float(d), _POSE_DIGITS) for d in dims[:3]], **base}]
    if geometry == pb.GEOM_SPHERE:
        return [{"shape": "sphere", "radius": round(float(dims[0]), _POSE_DIGITS), **base}]
    if geometry in (pb.GEOM_CYLINDER, pb.GEOM_CAPSULE):
        length, radius = round(float(dims[0]), _POSE_DIGITS), round(float(dims[1]), _POSE_DIGITS)
        parts = [{"shape": "cylinder", "radius": radius, "length": length, **base}]
        if geometry == pb.GEOM_CAPSULE:  # a cylinder with a sphere on each end
            for end in (-0.5, 0.5):
                cap = _compose(offset, ((0.0, 0.0, end * length), (0.0, 0.0, 0.0, 1.0)))
                parts.append(
                    {
                        "shape": "sphere",
                        "radius": radius,
                        "offset": _pose_list(*cap),
                        "color": base["color"],
                    }
                )
        return parts
    return []  # planes (the viewer draws a ground grid) and unknown types


def _mesh_part(mesh: _Mesh, offset: Frame, rgba: Any) -> dict[str, Any]:
    colour = [float(a) * float(b) for a, b in zip(mesh.rgba, rgba, strict=True)]
    return {
        "shape": "mesh",
        "vertices": np.round(mesh.vertices, _VERTEX_DIGITS).ravel().tolist(),
        "indices": mesh.faces.ravel().tolist(),
        "offset": _pose_list(*offset),
        "color": _color(colour),
    }


@dataclass
class _Link:
    """One object of the scene: a body's base (link −1) or one of its links."""

    id: str
    iri: IRI
    body: int
    link: int
    base_to_link: Frame | None = None  # base: inverse inertial frame (None = identity)


@dataclass
class _Body:
    """Pose sources of one body: its base object (if shown) and link objects."""

    iri: IRI
    body: int
    base: _Link | None = None
    links: list[_Link] = field(default_factory=list)


class SceneView:
    """The 3D scene of a :class:`SimWorld` for the page (see the module docstring).

    Args:
        world: the simulated world; its pybullet client must be used from one thread.
        max_mesh_vertices: vertices one mesh of the scene keeps at most (≤
            :data:`MAX_MESH_VERTICES`); bigger meshes are reduced.
    """

    def __init__(self, world: SimWorld, *, max_mesh_vertices: int = DEFAULT_MESH_VERTICES) -> None:
        if not 4 <= max_mesh_vertices <= MAX_MESH_VERTICES:
            raise ValueError(f"max_mesh_vertices must be in 4..{MAX_MESH_VERTICES}")
        self.world = world
        self.max_mesh_vertices = int(max_mesh_vertices)
        self._geometry: dict[str, Any] | None = None
        self._signature: dict[IRI, int] = {}
        self._bodies: list[_Body] = []

    # ------------------------------------------------------------------ public

    @property
    def stale(self) -> bool:
        """Whether the world's bodies changed since :meth:`geometry` was built (bodies
        added or removed by ``SimWorld.sync_from_kb``); :meth:`geometry` then rebuilds."""
        return self._geometry is None or self.world.bodies != self._signature

    def geometry(self) -> dict[str, Any]:
        """The whole scene, JSON-ready: ``{"objects": [...]}`` (schema in the module
        docstring); built on the first call, then cached (the same dict) until the
        world's bodies change."""
        if self._geometry is None or self.stale:
            self._geometry = self._build()
        return self._geometry

    def poses(self) -> dict[str, list[float]]:
        """Object id → ``[x, y, z, qx, qy, qz, qw]`` world pose of its link frame.

        Covers the objects of the last :meth:`geometry` (built now if there is none)
        whose bodies still exist. One pybullet call per body (forward kinematics of all
        links at once).

        Raises:
            pybullet.error: the world's physics client is disconnected (world closed).
        """
        if self._geometry is None:
            self.geometry()
        return self._read_poses()

    # ------------------------------------------------------------------ building

    def _read_poses(self) -> dict[str, list[float]]:
        c = self.world.client
        current = self.world.bodies
        out: dict[str, list[float]] = {}
        for entry in self._bodies:
            if current.get(entry.iri) != entry.body:
                continue  # removed from the world since geometry() was built
            if entry.base is not None:
                pos, orn = pb.getBasePositionAndOrientation(entry.body, physicsClientId=c)
                if entry.base.base_to_link is not None:
                    pos, orn = pb.multiplyTransforms(pos, orn, *entry.base.base_to_link)
                out[entry.base.id] = _pose_list(pos, orn)
            if entry.links:
                states = pb.getLinkStates(
                    entry.body,
                    [link.link for link in entry.links],
                    computeForwardKinematics=True,
                    physicsClientId=c,
                )
                for link, state in zip(entry.links, states, strict=True):
                    out[link.id] = _pose_list(state[4], state[5])
        return out

    def _build(self) -> dict[str, Any]:
        world, kb, c = self.world, self.world.kb, self.world.client
        bodies = world.bodies
        self._signature = dict(bodies)
        self._bodies = []
        objects: list[dict[str, Any]] = []
        for iri in sorted(bodies, key=lambda i: (i != world.robot_iri, kb.qname(i))):
            body = bodies[iri]
            qname = kb.qname(iri)
            label = kb.label(iri) or qname
            is_robot = body == world.robot_id
            kind = self._kind(iri, is_robot)
            visuals: dict[int, list[tuple[Any, ...]]] = {}
            for shape in pb.getVisualShapeData(body, physicsClientId=c):
                visuals.setdefault(shape[1], []).append(shape)
            entry = _Body(iri, body)
            links = [(-1, pb.getBodyInfo(body, physicsClientId=c)[0].decode())]
            for j in range(pb.getNumJoints(body, physicsClientId=c)):
                links.append((j, pb.getJointInfo(body, j, physicsClientId=c)[12].decode()))
            for link, name in links:
                parts = self._parts(body, link, visuals.get(link, []))
                if link == -1 and not is_robot:
                    oid, olabel = qname, label  # the artifact itself, even without parts
                elif not parts:
                    continue  # a frame-only link (flange, grasp target)
                else:
                    oid, olabel = f"{qname}/{name}", f"{label} {name}"
                tracked = _Link(oid, iri, body, link)
                if link == -1:
                    inertial = self._inertial(body, -1)
                    if not _is_identity(inertial):
                        tracked.base_to_link = pb.invertTransform(*inertial)
                    entry.base = tracked
                else:
                    entry.links.append(tracked)
                objects.append(
                    {"id": oid, "label": olabel, "kind": kind, "group": qname, "parts": parts}
                )
            self._bodies.append(entry)
        poses = self._read_poses()
        for obj in objects:
            obj["pose"] = poses[obj["id"]]
        return {"objects": objects}

    def _kind(self, iri: IRI, is_robot: bool) -> str:
        kb = self.world.kb
        if is_robot:
            return "robot"
        if kb.is_instance(iri, "fof:Tool"):
            return "tool"
        if kb.is_instance(iri, "fof:StorageDevice") or kb.is_instance(iri, "fof:Table"):
            return "fixture"  # workcell furniture: tables, storages, fixtures
        return "artifact"

    def _inertial(self, body: int, link: int) -> Frame:
        """Inertial (centre-of-mass) frame of a link in its link frame."""
        info = pb.getDynamicsInfo(body, link, physicsClientId=self.world.client)
        return tuple(info[3]), tuple(info[4])

    def _parts(self, body: int, link: int, visuals: list[tuple[Any, ...]]) -> list[dict[str, Any]]:
        """Parts of one link from its visual shapes, else from its collision shapes."""
        parts: list[dict[str, Any]] = []
        missing = False
        for shape in visuals:
            geometry, dims, name = shape[2], shape[3], shape[4]
            offset: Frame = (tuple(shape[5]), tuple(shape[6]))
            rgba = shape[7]
            if geometry == pb.GEOM_MESH:
                meshes = self._mesh_file(name.decode(errors="replace"), tuple(dims))
                if not meshes:
                    missing = True
                parts.extend(_mesh_part(mesh, offset, rgba) for mesh in meshes)
            else:
                parts.extend(_primitive(geometry, dims, offset, rgba))
        if missing or not visuals:
            rgba = visuals[0][7] if visuals else _DEFAULT_RGBA
            collision = pb.getCollisionShapeData(body, link, physicsClientId=self.world.client)
            parts.extend(self._collision_parts(body, link, rgba, meshes_only=bool(visuals)))
            if not parts and (visuals or collision):
                # e.g. a concave static mesh whose file is gone: pybullet keeps no
                # vertices of it, so show the space it takes
                parts.append(self._bounds_part(body, link, rgba))
        return parts

    def _link_frame(self, body: int, link: int) -> Frame:
        """World pose of a link frame (base: centre of mass times inverse inertial frame)."""
        c = self.world.client
        if link >= 0:
            state = pb.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=c)
            return tuple(state[4]), tuple(state[5])
        com = pb.getBasePositionAndOrientation(body, physicsClientId=c)
        return _compose(
            (tuple(com[0]), tuple(com[1])), pb.invertTransform(*self._inertial(body, -1))
        )

    def _bounds_part(self, body: int, link: int, rgba: Any) -> dict[str, Any]:
        """A box around a link's world AABB, in the link frame (over-approximated)."""
        c = self.world.client
        lo, hi = pb.getAABB(body, link, physicsClientId=c)
        inv = pb.invertTransform(*self._link_frame(body, link))
        corners = np.array(
            [
                pb.multiplyTransforms(inv[0], inv[1], (x, y, z), _IDENTITY[1])[0]
                for x in (lo[0], hi[0])
                for y in (lo[1], hi[1])
                for z in (lo[2], hi[2])
            ]
        )
        low, high = corners.min(axis=0), corners.max(axis=0)
        centre = (tuple((low + high) / 2), _IDENTITY[1])
        return _primitive(pb.GEOM_BOX, tuple(high - low), centre, rgba)[0]

    def _collision_parts(
        self, body: int, link: int, rgba: Any, meshes_only: bool
    ) -> list[dict[str, Any]]:
        """Parts from a link's collision shapes (frames relative to its inertial frame)."""
        c = self.world.client
        inertial = self._inertial(body, link)
        parts: list[dict[str, Any]] = []
        for k, shape in enumerate(pb.getCollisionShapeData(body, link, physicsClientId=c)):
            geometry = shape[2]
            if geometry == pb.GEOM_MESH:
                # vertices come in the inertial frame, collision frame already applied
                count, points = pb.getMeshData(
                    body, link, collisionShapeIndex=k, physicsClientId=c
                )[:2]
                if count < 4:
                    continue
                v, f = _hull(np.asarray(points, dtype=float), self.max_mesh_vertices)
                if len(f):
                    parts.append(_mesh_part(_Mesh(v, f), inertial, rgba))
            elif not meshes_only:
                offset = _compose(inertial, (tuple(shape[5]), tuple(shape[6])))
                dims = shape[3]
                if geometry == pb.GEOM_SPHERE:
                    dims = (dims[0], 0.0, 0.0)
                parts.extend(_primitive(geometry, dims, offset, rgba))
        return parts

    def _mesh_file(self, name: str, scale: tuple[float, ...]) -> list[_Mesh]:
        """The reduced, scaled meshes of a visual mesh file pybullet loaded (cached)."""
        path = _safe_mesh_file(name)
        if path is None:
            return []
        stat = path.stat()
        key = (str(path), stat.st_mtime_ns, stat.st_size, scale, self.max_mesh_vertices)
        with _MESH_LOCK:  # worlds of several threads may build their scenes at once
            meshes = _MESH_CACHE.get(key)
        if meshes is None:
            meshes = self._load_mesh(path, scale)
            with _MESH_LOCK:
                while len(_MESH_CACHE) >= MESH_CACHE_SIZE:
                    _MESH_CACHE.pop(next(iter(_MESH_CACHE)))  # the oldest entry
                _MESH_CACHE[key] = meshes
        return meshes

    def _load_mesh(self, path: Path, scale: tuple[float, ...]) -> list[_Mesh]:
        try:
            meshes = _read_obj(path) if path.suffix.lower() == ".obj" else _read_stl(path)
        except (OSError, ValueError, IndexError, struct.error):
            return []
        factor = np.asarray(scale[:3], dtype=float)
        compact = [(_compact(m.vertices * factor, m.faces), m.rgba) for m in meshes]
        compact = [(m, rgba) for m, rgba in compact if len(m.faces)]
        total = sum(len(m.vertices) for m, _ in compact)
        out = []
        for mesh, rgba in compact:
            # the budget is shared by the colours of one file, in proportion to their size
            budget = max(4, self.max_mesh_vertices * len(mesh.vertices) // max(total, 1))
            v, f = decimate(mesh.vertices, mesh.faces, budget)
            if len(f):
                out.append(_Mesh(v, f, rgba))
        return out
