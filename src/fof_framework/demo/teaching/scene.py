"""The simulated workcell of teaching demonstrations: tools, surfaces, task frames.

A :class:`Scene` is the shipped example workcell (``ontology/workcells/
variable_workstation.ttl``) plus the teaching props of ``ontology/workcells/teaching/``
(hand-held tools, a tiltable ramp, and whatever the skill scripts add), built once and
reused across demonstrations: each demonstration re-poses what it needs and resets the
robot. Tools are KB designs with a lengthwise grasp (thesis Fig. 4.18, 4.3.1); the
teacher hands one to the robot (:meth:`Scene.mount`) and the scripts place the tool's
tip, not the TCP, on the task frame (:meth:`Tool.tcp_for_contact`).

Coordinates: world frame; a *task frame* is a rotation whose z axis is the outward
surface normal (or the mechanism axis) and an origin on the surface.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from ...constants import TEACHING_CONTROL_PERIOD, TEACHING_TIME_STEP
from ...geometry import Pose, matrix_from_quaternion, quaternion_from_matrix
from ...kb import IRI, KnowledgeBase, UnknownEntityError
from ...resources import example_workcell, ontology_dir
from ...sim.panda import HOME, PybulletRobot
from ...sim.world import SimWorld
from .sensor import SensorSetup
from .teacher import FREE_DAMPING, FREE_STIFFNESS, HumanMotion, Move, Teacher

CONTACT_STIFFNESS = np.array([1500.0, 1500.0, 100.0, 60.0, 60.0, 60.0])
"""Impedance in contact, task frame: soft along the normal so that the wrench overlay
sets the normal force."""
CONTACT_DAMPING = np.array([120.0, 120.0, 35.0, 0.8, 0.8, 0.8])
"""Damping in contact (with :data:`CONTACT_STIFFNESS`), task frame."""
DESCENT_STIFFNESS = np.array([1500.0, 1500.0, 300.0, 60.0, 60.0, 60.0])
"""Impedance of the slow final descent onto a surface (the teacher feels for it)."""
DESCENT_DAMPING = np.array([120.0, 120.0, 60.0, 0.8, 0.8, 0.8])
"""Damping of the descent (about critical along the soft normal)."""

DOWN = np.array([1.0, 0.0, 0.0, 0.0])
"""TCP pointing down, fingers closing along world y (the hand's long side along y)."""

TEACHING_PROPS = "teaching"
"""Directory under ``ontology/workcells`` whose ``*.ttl`` files every scene loads."""


# ---------------------------------------------------------------------------- tools


@dataclass(frozen=True)
class Tool:
    """A hand-held tool (or the bare closed fingers) of teaching demonstrations.

    Attributes:
        name: metadata name (``Demonstration.tool``).
        design: KB design IRI (``None`` for the bare fingers).
        reach: distance from the TCP to the tool's end face along the TCP z axis, m.
        half_extents: half size of the end face along the TCP x and y axes, m
            (``radius`` is used instead for round tools).
        radius: radius of a round end face, m (0: not round).
        width: normalised gripper opening while holding the tool.
    """

    name: str
    design: str | None
    reach: float
    half_extents: tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0
    width: float = 0.0

    def tip_offset(self, orientation: NDArray, normal: NDArray) -> NDArray:
        """Vector from the TCP to the tool point that first touches a plane of ``normal``.

        That is the point of the end face furthest along −``normal`` (a rim point when
        the tool is tilted against the surface).
        """
        r = matrix_from_quaternion(orientation)
        axis = r[:, 2]
        offset = self.reach * axis
        down = -np.asarray(normal, dtype=float)
        if self.radius > 0.0:
            lateral = down - float(down @ axis) * axis
            norm = float(np.linalg.norm(lateral))
            if norm > 1e-9:
                offset = offset + self.radius * lateral / norm
        else:
            for i, half in enumerate(self.half_extents):
                offset = offset + half * np.sign(float(down @ r[:, i])) * r[:, i]
        return offset

    def tcp_for_contact(self, point: NDArray, orientation: NDArray, normal: NDArray) -> NDArray:
        """TCP position that puts the tool's first touching point at ``point``."""
        return np.asarray(point, dtype=float) - self.tip_offset(orientation, normal)


FINGERS = Tool("fingers", None, reach=0.0095, half_extents=(0.0146, 0.0105))
"""The bare closed fingers (reach measured: TCP 9.5 mm above a touched surface)."""

TOOLS: dict[str, Tool] = {
    "fingers": FINGERS,
    "bar": Tool("bar", "vw:TeachingBarDesign", reach=0.10, half_extents=(0.01, 0.01), width=0.25),
    "cylinder": Tool("cylinder", "vw:TeachingCylinderDesign", reach=0.105, radius=0.012, width=0.3),
    "short_cylinder": Tool(
        "short_cylinder", "vw:TeachingShortCylinderDesign", reach=0.055, radius=0.009, width=0.225
    ),
    # compliant: the end face sinks in by force / fof:contactStiffness (the reach is the
    # unloaded one)
    "sponge": Tool(
        "sponge", "vw:TeachingSpongeDesign", reach=0.05, half_extents=(0.025, 0.02), width=0.5
    ),
    "pad": Tool("pad", "vw:TeachingPadDesign", reach=0.07, half_extents=(0.02, 0.02), width=0.5),
}
"""Tools of the teaching simulator by name (designs in ``teaching/tools.ttl``)."""

COMPLIANT_TOOLS = ("sponge", "pad")
"""Tools whose surface gives way (a sponge, a rubber pad): only the surface skills use them."""


def get_tool(name: str, allowed: Iterable[str] | None = None) -> Tool:
    """The tool called ``name``; ``ValueError`` naming the choices when unknown/not allowed."""
    choices = tuple(TOOLS if allowed is None else allowed)
    if name not in choices or name not in TOOLS:
        raise ValueError(f"tool {name!r} is not supported here (expected one of {choices})")
    return TOOLS[name]


# ---------------------------------------------------------------------------- frames


def rotation_about(axis: NDArray, angle: float) -> NDArray:
    """Rotation matrix of ``angle`` rad about the unit ``axis`` (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def tool_orientation(
    task: NDArray, yaw: float = 0.0, tilt: float = 0.0, tilt_direction: float = 0.0
) -> NDArray:
    """TCP quaternion pointing into a surface whose task frame rotation is ``task`` (3×3).

    The TCP z axis is −normal, turned by ``yaw`` about the normal and tilted by ``tilt``
    rad (a person never holds a tool exactly perpendicular) towards ``tilt_direction``
    (an angle in the surface plane).
    """
    down = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # 180° about x
    r = task @ rotation_about(np.array([0.0, 0.0, 1.0]), yaw) @ down
    if tilt:
        axis_in_plane = task @ np.array([np.cos(tilt_direction), np.sin(tilt_direction), 0.0])
        r = rotation_about(np.cross(task[:, 2], axis_in_plane), tilt) @ r
    return quaternion_from_matrix(r)


def in_frame(gains: NDArray, rotation: NDArray) -> NDArray:
    """A diagonal 6-vector of task-frame gains as a (6, 6) world matrix (R K Rᵀ per block)."""
    g = np.asarray(gains, dtype=float)
    out = np.zeros((6, 6))
    out[:3, :3] = rotation @ np.diag(g[:3]) @ rotation.T
    out[3:, 3:] = rotation @ np.diag(g[3:]) @ rotation.T
    return out


# ---------------------------------------------------------------------------- scene


@dataclass
class Scene:
    """A simulated workcell to teach in (reused across demonstrations).

    Attributes:
        kb: the knowledge base the world was built from (example workcell + props).
        world, robot: the pybullet world and the robot (50 Hz control, 1 kHz physics).
        tool: the tool in the robot's hand (:data:`FINGERS` when none).
        surface_z: top-face height of the named static surfaces, m.
    """

    kb: KnowledgeBase
    world: SimWorld
    robot: PybulletRobot
    tool: Tool = FINGERS
    surface_z: dict[str, float] = field(default_factory=dict)
    props: dict[str, int] = field(default_factory=dict)
    """pybullet bodies a script made itself (not in the KB), by name."""
    teacher_style: str = "default"
    """Key of :data:`TEACHER_STYLES`: how the simulated person teaches."""
    _tool_bodies: dict[str, int] = field(default_factory=dict)
    _dynamics: dict[int, tuple[float, tuple[float, ...]]] = field(default_factory=dict)

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def body(self, iri: str) -> int:
        """pybullet body of a KB artifact."""
        return self.world.body_of(iri)

    def add_artifact(self, iri: str, design: str, pose: Pose, parent: str = "vw:table") -> int:
        """Add an artifact (pose relative to ``parent``) to the KB and the world.

        Only the new body is created; every other body stays where the simulation has it.
        """
        self.kb.add_artifact(iri, design, parent, pose)
        existing = [*self.world.bodies.values()]
        if self.world.robot_id is not None:
            existing.append(self.world.robot_id)
        self.world.sync_from_kb(exclude=existing)
        return self.world.body_of(iri)

    def set_world_pose(self, iri: str, pose: Pose) -> None:
        """Move an artifact (KB and sim) to a world pose; velocities are zeroed."""
        parent, _ = self.kb.local_pose(iri)
        self.kb.set_pose(iri, parent, self.kb.world_pose(parent).inverse() @ pose)
        self.world.set_pose(self.world.body_of(iri), pose)

    def park(self, iri: str, slot: int = 0) -> None:
        """Put a movable prop aside (beside the table, static) until :meth:`unpark`."""
        body = self._remember_dynamics(iri)
        pb.changeDynamics(body, -1, mass=0.0, physicsClientId=self.world.client)
        self.world.set_pose(body, _parking(slot))

    def unpark(self, iri: str, pose: Pose, mass: float | None = None) -> int:
        """Make a parked prop dynamic again (its design mass, or ``mass`` with the inertia
        scaled to it) and put it at a world ``pose``."""
        body = self._remember_dynamics(iri)
        design_mass, inertia = self._dynamics[body]
        m = design_mass if mass is None else float(mass)
        scaled = [i * m / design_mass for i in inertia]
        pb.changeDynamics(
            body, -1, mass=m, localInertiaDiagonal=scaled, physicsClientId=self.world.client
        )
        self.world.set_pose(body, pose)
        return body

    def _remember_dynamics(self, iri: str) -> int:
        """Body of ``iri``; its design mass and inertia are kept on first sight (a static
        body in pybullet loses its inertia)."""
        body = self.body(iri)
        if body not in self._dynamics:
            info = pb.getDynamicsInfo(body, -1, physicsClientId=self.world.client)
            self._dynamics[body] = (float(info[0]), tuple(info[2]))
        return body

    def tool_body(self, tool: Tool) -> int:
        """The pybullet body of a tool (created on first use, parked off the table)."""
        if tool.design is None:
            raise ValueError("the bare fingers have no body")
        body = self._tool_bodies.get(tool.name)
        if body is None:
            slot = len(self._tool_bodies)
            body = self.add_artifact(_tool_iri(tool), tool.design, _parking(slot), "fof:world")
            self._tool_bodies[tool.name] = body
            self.park(_tool_iri(tool), slot)
        return body

    def grasp_transform(self, tool: Tool) -> Pose:
        """TCP pose relative to the tool frame (the design's first grasp)."""
        assert tool.design is not None
        grasps = self.kb.grasp_set(self.kb.iri(tool.design))
        if not grasps:
            raise ValueError(f"tool design {tool.design} has no grasp")
        return grasps[0].pose

    def mount(self, tool: Tool) -> None:
        """Put ``tool`` into the (reset, closed) hand, parking every other tool.

        Call after the robot has been reset to its start configuration.
        """
        for slot, name in enumerate(self._tool_bodies):
            if name != tool.name:
                self.park(_tool_iri(TOOLS[name]), slot)
        self.tool = tool
        if tool.design is None:
            return
        self.tool_body(tool)
        tcp = self.robot.tcp_pose()
        body = self.unpark(_tool_iri(tool), tcp @ self.grasp_transform(tool).inverse())
        self.robot.hold(body, tool.width)


def design_of(kb: KnowledgeBase, artifact: str) -> IRI:
    """The design ``artifact`` is idealized by.

    Raises:
        UnknownEntityError: ``artifact`` has no design (the scripts only ask for artifacts
            they place, grasp or touch, which all have one).
    """
    design = kb.design_of(artifact)
    if design is None:
        raise UnknownEntityError(f"{artifact} is not idealized by a design")
    return design


def _tool_iri(tool: Tool) -> str:
    return f"vw:teaching_tool_{tool.name}"


def _parking(slot: int) -> Pose:
    """Where props wait: beside the table, out of reach, one slot each."""
    return Pose(np.array([1.2 + 0.15 * slot, 0.8, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))


_SURFACES = {"table": "vw:table", "paper": "vw:paper", "ink_pad": "vw:ink_pad"}


def make_scene(*, time_step: float = TEACHING_TIME_STEP, teacher: str = "default") -> Scene:
    """Load the example workcell and the teaching props, build the world and the robot.

    Args:
        time_step: physics step, s (a divisor of the 20 ms control period).
        teacher: the teaching style (:data:`TEACHER_STYLES`).

    Raises:
        ValueError: an unknown teaching style.
    """
    if teacher not in TEACHER_STYLES:
        raise ValueError(f"unknown teaching style {teacher!r} (one of {', '.join(TEACHER_STYLES)})")
    kb = KnowledgeBase()
    kb.load(example_workcell())
    for path in sorted(Path(ontology_dir(), "workcells", TEACHING_PROPS).glob("*.ttl")):
        kb.load(path)
    world = SimWorld(kb, time_step=time_step)
    try:
        robot = PybulletRobot(world, dt=TEACHING_CONTROL_PERIOD)
    except Exception:
        world.close()
        raise
    surface_z = {}
    for env, iri in _SURFACES.items():
        design = kb.design(design_of(kb, iri))
        surface_z[env] = float(kb.world_pose(iri).position[2]) + design.geometry.half_height()
    scene = Scene(kb, world, robot, surface_z=surface_z, teacher_style=teacher)
    for tool in TOOLS.values():  # every tool exists from the start: a demonstration
        if tool.design is not None:  # must not depend on which ones came before it
            scene.tool_body(tool)
    return scene


# ---------------------------------------------------------------------------- robot start


def start(scene: Scene, tcp: NDArray, orientation: NDArray = DOWN, tool: Tool = FINGERS) -> None:
    """Put the robot with its TCP at ``tcp`` (``tool`` in hand, fingers closed), at rest.

    An inverse-kinematics reset: the teacher has already brought the robot there; all
    that is recorded afterwards is physics.
    """
    robot, c = scene.robot, scene.world.client
    lo, hi = robot.joint_limits()
    robot.reset(HOME, gripper_width=0.0)  # IK from the same seed configuration every time
    for _ in range(2):
        _ik_reset(robot, c, np.asarray(tcp, float), np.asarray(orientation, float), lo, hi)
    scene.mount(tool)
    robot.command_impedance(Pose(tcp, orientation), None, FREE_STIFFNESS, FREE_DAMPING)
    robot.step(15)


def _ik_reset(
    robot: PybulletRobot, c: int, tcp: NDArray, orientation: NDArray, lo: NDArray, hi: NDArray
) -> None:
    flange = tcp - robot.tcp_offset * matrix_from_quaternion(orientation)[:, 2]
    q = pb.calculateInverseKinematics(
        robot.body,
        robot.hand,
        flange.tolist(),
        orientation.tolist(),
        lowerLimits=[*lo, 0.0, 0.0],
        upperLimits=[*hi, 0.04, 0.04],
        jointRanges=[*(hi - lo), 0.04, 0.04],
        restPoses=[*HOME, 0.0, 0.0],
        maxNumIterations=200,
        residualThreshold=1e-6,
        physicsClientId=c,
    )
    robot.reset(np.asarray(q[:7]), gripper_width=0.0)


def set_friction(scene: Scene, body: int, mu: float, link: int = -1) -> None:
    """Set a body's lateral friction coefficient (randomised per demonstration)."""
    pb.changeDynamics(body, link, lateralFriction=float(mu), physicsClientId=scene.world.client)


@dataclass(frozen=True)
class TeacherStyle:
    """How a person teaches: ranges the per-demonstration imperfections are drawn from.

    A second style stands in for "another person" when a recogniser trained on one
    teacher is tested on demonstrations it has never seen (``fof dataset build
    --teacher``).
    """

    speed: tuple[float, float] = (0.8, 1.25)
    tremor: tuple[float, float] = (3e-4, 7e-4)
    hesitation_probability: float = 0.3
    force_drift: float = 0.1
    force_noise: float = 0.015
    sensor_noise: float = 1.0
    """Scale of the wrist sensor's noise (σ_f 0.15–0.25 N, σ_τ 0.015–0.025 Nm at 1)."""
    stiffness: tuple[float, float] = (0.7, 1.4)
    """Range of the factor on the teaching mode's impedance stiffness."""


TEACHER_STYLES: dict[str, TeacherStyle] = {
    "default": TeacherStyle(),
    "brisk": TeacherStyle((1.2, 1.6), (5e-4, 1e-3), 0.1, 0.2, 0.03, 1.5),
    "careful": TeacherStyle((0.6, 0.85), (2e-4, 4e-4), 0.5, 0.05, 0.01, 0.7),
}
"""Teaching styles: the default person, a brisk and shaky one, a slow and careful one."""


def make_teacher(scene: Scene, rng: np.random.Generator) -> Teacher:
    """A teacher with freshly drawn human imperfections, sensor setup
    (:meth:`~.sensor.SensorSetup.draw`) and teaching-mode stiffness (the scene's
    :attr:`Scene.teacher_style`)."""
    style = TEACHER_STYLES[scene.teacher_style]
    human = HumanMotion(
        rng,
        speed=float(rng.uniform(*style.speed)),
        tremor=float(rng.uniform(*style.tremor)),
        hesitation_probability=style.hesitation_probability,
        force_drift=style.force_drift,
        force_noise=style.force_noise,
    )
    sensor = SensorSetup.draw(
        rng,
        force_sigma=style.sensor_noise * float(rng.uniform(0.15, 0.25)),
        torque_sigma=style.sensor_noise * float(rng.uniform(0.015, 0.025)),
    )
    return Teacher(
        scene.world,
        scene.robot,
        rng,
        human=human,
        sensor=sensor,
        stiffness_scale=float(rng.uniform(*style.stiffness)),
        style=scene.teacher_style,
    )


def choose(rng: np.random.Generator, value: str | None, allowed: tuple[str, ...], what: str) -> str:
    """``value`` if allowed, a random choice when ``None``; ``ValueError`` otherwise."""
    if value is None:
        return allowed[int(rng.integers(len(allowed)))]
    if value not in allowed:
        raise ValueError(f"{what} {value!r} is not supported here (expected one of {allowed})")
    return value


def descent(
    rng: np.random.Generator,
    contact_tcp: NDArray,
    normal: NDArray,
    orientation: NDArray,
    task: NDArray,
) -> list[Move]:
    """Free move to 8–12 mm off the contact, a brief stop, then a slow descent along
    −normal feeling for the surface (to 1.5 mm inside it, soft along the normal).

    The stand-off covers the impedance controller's overshoot at the end of a brisk free
    move (up to 5 mm measured in folded arm configurations), so the tool meets the
    surface only during the slow descent (≈ 1 cm/s), never with an impact.
    """
    n = np.asarray(normal, dtype=float)
    near = contact_tcp + float(rng.uniform(0.008, 0.012)) * n
    return [
        Move(near, float(rng.uniform(0.7, 0.9)), label="approach", orientation=orientation),
        Move(near, float(rng.uniform(0.08, 0.15)), label="approach", orientation=orientation),
        Move(
            contact_tcp - 0.0015 * n,
            float(rng.uniform(1.1, 1.4)),
            np.zeros(3),
            in_frame(DESCENT_STIFFNESS, task),
            label="approach",
            damping=in_frame(DESCENT_DAMPING, task),
            orientation=orientation,
        ),
    ]


__all__ = [
    "COMPLIANT_TOOLS",
    "CONTACT_DAMPING",
    "CONTACT_STIFFNESS",
    "DESCENT_DAMPING",
    "DESCENT_STIFFNESS",
    "DOWN",
    "FINGERS",
    "TEACHER_STYLES",
    "TOOLS",
    "Scene",
    "TeacherStyle",
    "Tool",
    "choose",
    "descent",
    "design_of",
    "get_tool",
    "in_frame",
    "make_scene",
    "make_teacher",
    "rotation_about",
    "set_friction",
    "start",
    "tool_orientation",
]
