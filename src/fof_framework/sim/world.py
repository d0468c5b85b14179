"""The pybullet scene built from the knowledge base (thesis 8.1, Fig. 8.1 "simulation").

:class:`SimWorld` reads the world only through :class:`~fof_framework.kb.KnowledgeBase`
methods (``artifacts``, ``design_of``, ``design``, ``world_pose``, ``is_instance``,
``query``) and creates one pybullet body per artifact that has a design, plus the robot
from its URDF. Every world owns its own physics client, so several worlds can live in
one process without interfering.

Contact forces: :func:`contact_force_on_a` turns a pybullet contact point into the force
that body A receives, including both lateral friction components. pybullet flips the
contact normal to the queried body but reports the friction directions in its internal
pair order; the internal order is recovered from the handedness of
``(normal, lateralFrictionDir1, lateralFrictionDir2)``, which Bullet builds right-handed
around the internal normal (measured: a box pushed by a known external force on a table
reads the applied force to 1e-3 N from either side of the pair).
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import math
import os
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as pb
import pybullet_data
from numpy.typing import NDArray

from ..geometry import Pose
from ..kb import IRI, KnowledgeBase

GRAVITY = -9.81
"""Gravity along the world z axis, m/s²."""

DEFAULT_URDF = "franka_panda/panda.urdf"
"""Robot model used when the KB's robot has no ``fof:urdf`` (a pybullet_data name)."""

ROBOT_URDF_FLAGS = (
    pb.URDF_USE_SELF_COLLISION
    | pb.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS
    | pb.URDF_USE_INERTIA_FROM_FILE
)
"""Flags for loading the robot URDF."""

# Plausible inertias for the pybullet_data Panda, whose URDF carries the placeholder
# 0.1 kg·m² on every link (even the massless flange and grasp-target links). Each link
# is approximated by a solid box of the given full extents (m) in its inertial frame;
# I = m/12 (b² + c², a² + c², a² + b²). Massless links get a negligible inertia.
_PANDA_LINK_BOXES: dict[str, tuple[float, float, float]] = {
    "panda_link1": (0.11, 0.14, 0.22),
    "panda_link2": (0.11, 0.22, 0.14),
    "panda_link3": (0.11, 0.11, 0.20),
    "panda_link4": (0.11, 0.14, 0.14),
    "panda_link5": (0.11, 0.16, 0.25),
    "panda_link6": (0.14, 0.11, 0.09),
    "panda_link7": (0.10, 0.10, 0.05),
    "panda_hand": (0.06, 0.20, 0.07),
    "panda_leftfinger": (0.02, 0.02, 0.05),
    "panda_rightfinger": (0.02, 0.02, 0.05),
}
_MASSLESS_INERTIA = 1e-6


def box_inertia(mass: float, size: Iterable[float]) -> tuple[float, float, float]:
    """Principal inertia (kg·m²) of a solid box of ``mass`` (kg) and full ``size`` (m)."""
    a, b, c = size
    return (mass / 12 * (b * b + c * c), mass / 12 * (a * a + c * c), mass / 12 * (a * a + b * b))


def contact_force_on_a(cp: tuple[Any, ...]) -> NDArray:
    """Force (3,) in world axes that body A of a pybullet contact point receives, N.

    ``normalForce · contactNormalOnB`` plus both lateral friction forces; the friction
    part is flipped when pybullet swapped the pair for the query (detected from the
    handedness of normal and friction directions, see the module docstring).

    Args:
        cp: one tuple of ``pybullet.getContactPoints``.
    """
    n = cp[7]
    d1 = cp[11]
    d2 = cp[13]
    f = cp[9]
    f1 = cp[10]
    f2 = cp[12]
    # handedness s = (n × d1) · d2: +1 in pybullet's internal order, −1 when swapped.
    s = (
        (n[1] * d1[2] - n[2] * d1[1]) * d2[0]
        + (n[2] * d1[0] - n[0] * d1[2]) * d2[1]
        + (n[0] * d1[1] - n[1] * d1[0]) * d2[2]
    )
    sign = 1.0 if s >= 0.0 else -1.0
    return np.array(
        [
            f * n[0] + sign * (f1 * d1[0] + f2 * d2[0]),
            f * n[1] + sign * (f1 * d1[1] + f2 * d2[1]),
            f * n[2] + sign * (f1 * d1[2] + f2 * d2[2]),
        ]
    )


def contact_forces(cps: list[tuple[Any, ...]]) -> tuple[NDArray, NDArray]:
    """Vectorised :func:`contact_force_on_a` over contact points.

    Returns:
        ``(forces, points)``: forces (N, 3) on body A and the points on A (N, 3), world.
    """
    if not cps:
        return np.zeros((0, 3)), np.zeros((0, 3))
    rows = np.array([(*cp[5], *cp[7], *cp[11], *cp[13], cp[9], cp[10], cp[12]) for cp in cps])
    pts, n, d1, d2 = rows[:, 0:3], rows[:, 3:6], rows[:, 6:9], rows[:, 9:12]
    f, f1, f2 = rows[:, 12:13], rows[:, 13:14], rows[:, 14:15]
    nx, ny, nz = n[:, 0], n[:, 1], n[:, 2]
    ax, ay, az = d1[:, 0], d1[:, 1], d1[:, 2]
    s = (
        (ny * az - nz * ay) * d2[:, 0]
        + (nz * ax - nx * az) * d2[:, 1]
        + (nx * ay - ny * ax) * d2[:, 2]
    )
    sign = np.where(s >= 0.0, 1.0, -1.0)[:, None]
    return f * n + sign * (f1 * d1 + f2 * d2), pts


@dataclass(frozen=True)
class Contact:
    """One contact point between bodies A and B.

    Attributes:
        body_a, link_a, body_b, link_b: pybullet body ids and link indices (−1 = base).
        position_on_a, position_on_b: contact points (3,) in the world, m.
        normal_on_b: unit normal (3,) on B pointing towards A.
        distance: signed distance (negative = penetration), m.
        normal_force: N (≥ 0).
        force_on_a: total force (3,) B exerts on A (normal + friction), world axes, N.
    """

    body_a: int
    link_a: int
    body_b: int
    link_b: int
    position_on_a: NDArray
    position_on_b: NDArray
    normal_on_b: NDArray
    distance: float
    normal_force: float
    force_on_a: NDArray


def display_problem() -> str | None:
    """Why pybullet's GUI cannot open here (``None`` when it can, as far as we can tell).

    On Linux the GUI needs an X server; pybullet calls ``exit(1)`` when it cannot reach
    one, so the connection is tried first with Xlib itself. Other platforms are not checked.
    """
    if not sys.platform.startswith("linux"):
        return None
    display = os.environ.get("DISPLAY")
    if not display:
        return "DISPLAY is not set (run headless, without --gui, or use xvfb-run)"
    library = ctypes.util.find_library("X11")
    if library is None:
        return None  # cannot probe; let pybullet try
    xlib = ctypes.CDLL(library)
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    handle = xlib.XOpenDisplay(display.encode())
    if not handle:
        return f"cannot connect to the X server at DISPLAY={display}"
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    xlib.XCloseDisplay(handle)
    return None


class SimWorld:
    """A pybullet scene of the KB's workcell.

    Args:
        kb: knowledge base holding the workcell (read only).
        gui: open the pybullet GUI instead of the headless DIRECT mode.
        time_step: physics time step, s.

    Attributes:
        kb: the knowledge base.
        client: this world's pybullet physics client id.
        time_step: physics time step, s.
        robot_id: body id of the robot (``None`` when the KB has no fof:Robot).
        robot_iri: IRI of the robot (``None`` when none).
        steps: physics steps taken so far.
    """

    def __init__(self, kb: KnowledgeBase, gui: bool = False, time_step: float = 1e-3) -> None:
        self.kb = kb
        self.time_step = float(time_step)
        if gui:
            problem = display_problem()
            if problem is not None:
                # pybullet would end the whole process (exit 1) instead of raising.
                raise RuntimeError(f"the pybullet GUI needs a display: {problem}")
        self.client: int = pb.connect(pb.GUI if gui else pb.DIRECT)
        if self.client < 0:
            raise RuntimeError("could not connect to pybullet")
        self._connected = True
        self.steps = 0
        c = self.client
        pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        pb.setGravity(0.0, 0.0, GRAVITY, physicsClientId=c)
        pb.setTimeStep(self.time_step, physicsClientId=c)
        self._body_of: dict[IRI, int] = {}
        self._artifact_of: dict[int, IRI] = {}
        self._mass: dict[int, float] = {}
        self._inertial_cache: dict[int, Any] = {}
        self.robot_id: int | None = None
        self.robot_iri: IRI | None = None
        self.link_index: dict[str, int] = {}
        """Link name → link index of the robot."""
        for artifact in kb.artifacts():
            if kb.is_instance(artifact, "fof:Robot"):
                if self.robot_id is None:
                    self._load_robot(artifact)
                continue
            if kb.design_of(artifact) is not None:
                self._create_body(artifact)

    # ------------------------------------------------------------------ building

    def _shapes(self, design: Any) -> tuple[int, int]:
        """(collision shape, visual shape) of a design's geometry."""
        c = self.client
        geom = design.geometry
        rgba = list(design.rgba) if design.rgba is not None else [0.7, 0.7, 0.7, 1.0]
        if geom.kind == "box":
            assert geom.size is not None
            half = [s / 2 for s in geom.size]
            col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
            vis = pb.createVisualShape(
                pb.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=c
            )
        elif geom.kind == "cylinder":
            col = pb.createCollisionShape(
                pb.GEOM_CYLINDER, radius=geom.radius, height=geom.height, physicsClientId=c
            )
            vis = pb.createVisualShape(
                pb.GEOM_CYLINDER,
                radius=geom.radius,
                length=geom.height,
                rgbaColor=rgba,
                physicsClientId=c,
            )
        elif geom.kind == "mesh":
            assert geom.mesh_file is not None
            mesh_file = self.mesh_path(geom.mesh_file)
            scale = [geom.mesh_scale] * 3
            # A static mesh keeps its concave triangles (a bore stays open, thesis 8.2.2);
            # a movable one is a convex hull (Bullet cannot simulate moving trimeshes).
            concave = {"flags": pb.GEOM_FORCE_CONCAVE_TRIMESH} if design.mass <= 0.0 else {}
            col = pb.createCollisionShape(
                pb.GEOM_MESH, fileName=mesh_file, meshScale=scale, physicsClientId=c, **concave
            )
            vis = pb.createVisualShape(
                pb.GEOM_MESH,
                fileName=mesh_file,
                meshScale=scale,
                rgbaColor=rgba,
                physicsClientId=c,
            )
        else:  # pragma: no cover - KnowledgeBase.design only returns the three kinds
            raise ValueError(f"unsupported geometry kind {geom.kind!r}")
        return col, vis

    def _create_body(self, artifact: IRI) -> int:
        c = self.client
        design_iri = self.kb.design_of(artifact)
        assert design_iri is not None
        design = self.kb.design(design_iri)
        geom = design.geometry
        if self.kb.is_instance(artifact, "fof:RevoluteMechanism"):
            return self._create_mechanism(artifact, design)
        col, vis = self._shapes(design)
        if col < 0:
            raise RuntimeError(f"pybullet could not create the shape of {self.kb.qname(artifact)}")
        pose = self.kb.world_pose(artifact)
        body = pb.createMultiBody(
            baseMass=design.mass,
            baseCollisionShapeIndex=col,
            baseVisualShapeIndex=vis,
            basePosition=pose.position.tolist(),
            baseOrientation=pose.quaternion.tolist(),
            physicsClientId=c,
        )
        kwargs: dict[str, Any] = {"spinningFriction": 0.0, "rollingFriction": 0.0}
        if design.friction is not None:
            kwargs["lateralFriction"] = design.friction
        if design.contact_stiffness is not None:
            # a compliant surface: Bullet's soft contact (its constraint mixing makes the
            # stiffness measured in contact higher than stated; docs/teaching.md)
            kwargs["contactStiffness"] = design.contact_stiffness
            kwargs["contactDamping"] = design.contact_damping
        if geom.kind == "mesh" and design.mass <= 0.0:
            # Bullet's default 1 mm margin would close sub-millimetre clearances
            kwargs["collisionMargin"] = 0.0
        pb.changeDynamics(body, -1, physicsClientId=c, **kwargs)
        self._register(artifact, body)
        self._mass[body] = design.mass
        return body

    def _create_mechanism(self, artifact: IRI, design: Any) -> int:
        """A fof:RevoluteMechanism as one multibody: static base + revolute handle link.

        The base is the artifact's design (mass 0); link 0 is the handle design's geometry
        and mass, jointed about the unit axis at ``handle_offset`` along it, starting at
        ``jointPosition`` within the joint limits. Joint friction is emulated by a
        velocity motor with target velocity 0 and maximum force ``jointFriction`` (Nm).
        """
        c = self.client
        info = self.kb.mechanism(artifact)
        handle = self.kb.design(info.handle_design)
        base_col, base_vis = self._shapes(design)
        handle_col, handle_vis = self._shapes(handle)
        if base_col < 0 or handle_col < 0:
            raise RuntimeError(f"pybullet could not create the shape of {self.kb.qname(artifact)}")
        axis = [float(a) for a in info.axis]
        pose = self.kb.world_pose(artifact)
        body = pb.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=base_col,
            baseVisualShapeIndex=base_vis,
            basePosition=pose.position.tolist(),
            baseOrientation=pose.quaternion.tolist(),
            linkMasses=[max(float(handle.mass), 1e-3)],
            linkCollisionShapeIndices=[handle_col],
            linkVisualShapeIndices=[handle_vis],
            linkPositions=[[a * info.handle_offset for a in axis]],
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkInertialFramePositions=[[0.0, 0.0, 0.0]],
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkParentIndices=[0],
            linkJointTypes=[pb.JOINT_REVOLUTE],
            linkJointAxis=[axis],
            physicsClientId=c,
        )
        for link, d in ((-1, design), (0, handle)):
            kwargs: dict[str, Any] = {"spinningFriction": 0.0, "rollingFriction": 0.0}
            if d.friction is not None:
                kwargs["lateralFriction"] = d.friction
            pb.changeDynamics(body, link, physicsClientId=c, **kwargs)
        pb.changeDynamics(
            body,
            0,
            jointLowerLimit=info.lower,
            jointUpperLimit=info.upper,
            linearDamping=0.0,
            angularDamping=0.0,
            physicsClientId=c,
        )
        pb.resetJointState(body, 0, info.position, 0.0, physicsClientId=c)
        pb.setJointMotorControl2(
            body,
            0,
            pb.VELOCITY_CONTROL,
            targetVelocity=0.0,
            force=max(0.0, info.friction),
            physicsClientId=c,
        )
        self._register(artifact, body)
        self._mass[body] = 0.0
        return body

    def joint_angle(self, iri: str | IRI) -> float:
        """Current angle of a revolute mechanism's handle in the simulation, rad."""
        body = self.body_of(iri)
        if pb.getNumJoints(body, physicsClientId=self.client) < 1:
            raise KeyError(f"{self.kb.qname(self.kb.iri(iri))} is not a mechanism")
        return float(pb.getJointState(body, 0, physicsClientId=self.client)[0])

    def link_mass(self, body: int, link: int) -> float:
        """Mass of a link of a body (link −1 = base), kg."""
        return float(pb.getDynamicsInfo(body, link, physicsClientId=self.client)[0])

    @staticmethod
    def mesh_path(mesh_file: str) -> str:
        """A ``fof:meshFile`` as :meth:`KnowledgeBase.design` resolved it (absolute, in the
        workspace), checked to exist. Raises ``FileNotFoundError`` naming the path."""
        if not Path(mesh_file).is_file():
            raise FileNotFoundError(f"mesh file {mesh_file} not found")
        return mesh_file

    def _register(self, artifact: IRI, body: int) -> None:
        self._body_of[artifact] = body
        self._artifact_of[body] = artifact

    def _robot_urdf(self, robot: IRI) -> str:
        return self.kb.robot_urdf(robot) or DEFAULT_URDF

    def _load_robot(self, robot: IRI) -> None:
        c = self.client
        pose = self.kb.world_pose(robot)
        urdf = self._robot_urdf(robot)
        for source in self.kb.sources:  # a relative path next to the TTL wins
            candidate = Path(source).parent / urdf
            if candidate.is_file():
                urdf = str(candidate)
                break
        body = pb.loadURDF(
            urdf,
            basePosition=pose.position.tolist(),
            baseOrientation=pose.quaternion.tolist(),
            useFixedBase=True,
            flags=ROBOT_URDF_FLAGS,
            physicsClientId=c,
        )
        self.robot_id = body
        self.robot_iri = robot
        self._register(robot, body)
        self._mass[body] = 0.0
        names = {}
        for j in range(pb.getNumJoints(body, physicsClientId=c)):
            info = pb.getJointInfo(body, j, physicsClientId=c)
            names[info[12].decode()] = j
            mass = pb.getDynamicsInfo(body, j, physicsClientId=c)[0]
            box = _PANDA_LINK_BOXES.get(info[12].decode())
            if box is not None and mass > 0:
                inertia = box_inertia(mass, box)
            elif mass <= 0:
                inertia = (_MASSLESS_INERTIA,) * 3
            else:
                continue
            pb.changeDynamics(body, j, localInertiaDiagonal=inertia, physicsClientId=c)
        if "panda_leftfinger" in names and "panda_rightfinger" in names:
            pb.setCollisionFilterPair(
                body,
                body,
                names["panda_leftfinger"],
                names["panda_rightfinger"],
                0,
                physicsClientId=c,
            )
        self.link_index = names

    # ------------------------------------------------------------------ queries

    def body_of(self, iri: str | IRI) -> int:
        """pybullet body id of an artifact (or the robot).

        Raises:
            KeyError: the artifact has no body.
        """
        key = self.kb.iri(iri)
        try:
            return self._body_of[key]
        except KeyError:
            raise KeyError(f"{self.kb.qname(key)} has no body in the simulation") from None

    def artifact_of(self, body: int) -> IRI | None:
        """Artifact IRI of a body id (``None`` for bodies not from the KB)."""
        return self._artifact_of.get(body)

    @property
    def bodies(self) -> dict[IRI, int]:
        """Artifact IRI → body id of every body built from the KB (including the robot)."""
        return dict(self._body_of)

    def mass_of(self, body: int) -> float:
        """Base mass of a body, kg (0 = static)."""
        return float(pb.getDynamicsInfo(body, -1, physicsClientId=self.client)[0])

    def is_static(self, body: int) -> bool:
        """Whether a body is static (mass 0 / fixed base)."""
        return self._mass.get(body, self.mass_of(body)) <= 0.0

    def _inertial(self, body: int) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
        """Base inertial frame in the base link frame, ``None`` when it is the identity."""
        if body not in self._inertial_cache:
            dyn = pb.getDynamicsInfo(body, -1, physicsClientId=self.client)
            pos, orn = dyn[3], dyn[4]
            identity = max(abs(v) for v in pos) < 1e-12 and abs(abs(orn[3]) - 1.0) < 1e-12
            self._inertial_cache[body] = None if identity else (pos, orn)
        return self._inertial_cache[body]

    def pose_of(self, iri: str | IRI | int) -> Pose:
        """World pose of an artifact's body frame (or of a body id), from pybullet.

        pybullet reports the base's centre-of-mass frame; this is converted back to the
        body (URDF base link / artifact) frame, so it compares with ``kb.world_pose``.
        """
        body = iri if isinstance(iri, int) else self.body_of(iri)
        pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=self.client)
        inertial = self._inertial(body)
        if inertial is not None:
            inv_pos, inv_orn = pb.invertTransform(*inertial)
            pos, orn = pb.multiplyTransforms(pos, orn, inv_pos, inv_orn)
        q = np.asarray(orn, dtype=float)
        return Pose(np.asarray(pos, dtype=float), q / math.sqrt(float(q @ q)))

    def set_pose(self, body: int, pose: Pose) -> None:
        """Teleport a body (its body frame) to ``pose`` and zero its velocity."""
        c = self.client
        pos, orn = pose.position.tolist(), pose.quaternion.tolist()
        inertial = self._inertial(body)
        if inertial is not None:
            pos, orn = pb.multiplyTransforms(pos, orn, *inertial)
        pb.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=c)
        pb.resetBaseVelocity(body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=c)

    def sync_from_kb(self, exclude: Iterable[int] = ()) -> None:
        """Re-place every body at its KB world pose (velocities zeroed).

        Artifacts added to the KB since get a body; bodies of artifacts no longer in
        the KB are removed.

        Args:
            exclude: body ids to leave where they are (e.g. the body the gripper holds).
        """
        skip = set(exclude)
        current = set()
        for artifact in self.kb.artifacts():
            if self.kb.is_instance(artifact, "fof:Robot"):
                if artifact == self.robot_iri and self.robot_id not in skip:
                    self.set_pose_fixed_base(self.kb.world_pose(artifact))
                current.add(artifact)
                continue
            if self.kb.design_of(artifact) is None:
                continue
            current.add(artifact)
            body = self._body_of.get(artifact)
            if body is None:
                self._create_body(artifact)
            elif body not in skip:
                self.set_pose(body, self.kb.world_pose(artifact))
        for artifact in [a for a in self._body_of if a not in current]:
            body = self._body_of.pop(artifact)
            self._artifact_of.pop(body, None)
            self._mass.pop(body, None)
            self._inertial_cache.pop(body, None)
            pb.removeBody(body, physicsClientId=self.client)

    def set_pose_fixed_base(self, pose: Pose) -> None:
        """Move the robot base to ``pose``."""
        if self.robot_id is not None:
            self.set_pose(self.robot_id, pose)

    def contacts(
        self, body_a: int, body_b: int | None = None, link_a: int | None = None
    ) -> list[Contact]:
        """Contact points of ``body_a`` (optionally only with ``body_b`` / on ``link_a``).

        Forces are those that B exerts on A (see :func:`contact_force_on_a`).
        """
        kwargs: dict[str, Any] = {"bodyA": body_a, "physicsClientId": self.client}
        if body_b is not None:
            kwargs["bodyB"] = body_b
        if link_a is not None:
            kwargs["linkIndexA"] = link_a
        return [
            Contact(
                body_a=cp[1],
                link_a=cp[3],
                body_b=cp[2],
                link_b=cp[4],
                position_on_a=np.asarray(cp[5]),
                position_on_b=np.asarray(cp[6]),
                normal_on_b=np.asarray(cp[7]),
                distance=cp[8],
                normal_force=cp[9],
                force_on_a=contact_force_on_a(cp),
            )
            for cp in pb.getContactPoints(**kwargs)
        ]

    # ------------------------------------------------------------------ stepping

    def step(self, n: int = 1) -> None:
        """Advance the physics by ``n`` time steps (no robot control; see PybulletRobot)."""
        c = self.client
        for _ in range(n):
            pb.stepSimulation(physicsClientId=c)
        self.steps += n

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self.steps * self.time_step

    def close(self) -> None:
        """Disconnect the physics client (idempotent)."""
        if self._connected:
            self._connected = False
            with contextlib.suppress(pb.error):  # already gone
                pb.disconnect(physicsClientId=self.client)

    def __enter__(self) -> SimWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        with contextlib.suppress(Exception):
            self.close()
