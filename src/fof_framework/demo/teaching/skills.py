"""Single-skill teaching scripts: approach → one contact phase → retreat (KROCO classes).

Each script randomises the task frame on its surface, the force level, the teacher's speed
(:class:`~.teacher.HumanMotion`), the contact duration, the tremor, the surface friction
(``pybullet.changeDynamics``) and the sensor noise, and names ``tool`` and
``environment`` in the metadata. The robot starts each demonstration a few centimetres
above the task frame (an inverse-kinematics reset: the teacher has already brought it
there); everything recorded afterwards is physics.

Surfaces of the shipped workcell (``ontology/workcells/variable_workstation.ttl``): the
table top (z 0.75, in the free strip right of the paper), the paper (z 0.751) and the ink
pad (z 0.765, approached with the hand turned 90° so that it clears the stamp); ``push``
adds a light box (``vw:BoxDesign``, 0.06 m, 0.1 kg) to the KB. Task regions avoid the
hand (0.2 m long along its y axis) hitting neighbouring objects (e.g. the target housing).

Contact is made the way a careful person does: a free move to 5 mm above the surface, a
brief stop, then a slow descent with a soft vertical stiffness; the force is then ramped
in through the wrench overlay and regulated by feel (:class:`~.teacher.Teacher`).
Only the bare closed fingers (``tool="fingers"``) are supported so far.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from ...geometry import Pose
from ...kb import KnowledgeBase
from ...resources import example_workcell
from ...sim.panda import HOME, PybulletRobot
from ...sim.world import SimWorld
from ..io import KROCO_LABELS
from ..model import Demonstration
from .teacher import FREE_DAMPING, FREE_STIFFNESS, HumanMotion, Move, Teacher

TIME_STEP = 1e-3
"""Physics step, s (1 kHz)."""
CONTROL_PERIOD = 0.02
"""Control / recording period, s (50 Hz; the wrench is averaged over 20 sub-steps)."""

TIP_OFFSET = 0.0095
"""TCP height above a surface when the closed fingertips touch it, m (measured)."""
FINGER_HALF_X = 0.0146
"""Half extent of the closed fingers along the flange x axis (world x, tool down), m."""

CONTACT_STIFFNESS = np.array([1500.0, 1500.0, 100.0, 60.0, 60.0, 60.0])
"""Impedance in contact: soft along z so that the wrench overlay sets the normal force."""

TOOLS = ("fingers",)
"""Supported tools (a grasped stamp is not yet supported)."""

DOWN = np.array([1.0, 0.0, 0.0, 0.0])
"""TCP pointing down, fingers closing along world y (the hand's long side along y)."""
DOWN_YAW90 = np.array([np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0])
"""TCP pointing down, turned 90° about world z (the hand's long side along x): used on the
ink pad, where the hand would otherwise hit the stamp standing next to it."""

BOX = "vw:teaching_box"
"""The light box that ``push`` adds to the KB."""
BOX_SIZE = 0.06

# xy ranges (lo, hi) of the task frame per environment, world frame, m
_REGIONS: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "table": ((0.13, 0.19), (-0.04, 0.06)),
    "paper": ((-0.06, 0.06), (0.03, 0.15)),
    "ink_pad": ((-0.22, -0.18), (0.14, 0.16)),
}
_SURFACE_IRI = {"table": "vw:table", "paper": "vw:paper", "ink_pad": "vw:ink_pad"}


@dataclass
class Scene:
    """A simulated workcell to teach in (reused across demonstrations)."""

    kb: KnowledgeBase
    world: SimWorld
    robot: PybulletRobot
    box: int | None = None
    surface_z: dict[str, float] = field(default_factory=dict)

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def make_scene(*, box: bool = False) -> Scene:
    """Load the example workcell (plus the push box), build the world and the robot."""
    kb = KnowledgeBase()
    kb.load(example_workcell())
    if box:
        kb.add_artifact(
            BOX,
            "vw:BoxDesign",
            "vw:table",
            Pose(np.array([-0.39, -0.21, 0.375 + BOX_SIZE / 2]), np.array([0.0, 0.0, 0.0, 1.0])),
        )
    world = SimWorld(kb, time_step=TIME_STEP)
    try:
        robot = PybulletRobot(world, dt=CONTROL_PERIOD)
    except Exception:
        world.close()
        raise
    surface_z = {}
    for env, iri in _SURFACE_IRI.items():
        design = kb.design(kb.design_of(iri))
        surface_z[env] = float(kb.world_pose(iri).position[2]) + design.geometry.half_height()
    return Scene(kb, world, robot, world.body_of(BOX) if box else None, surface_z)


def _start(scene: Scene, tcp: NDArray, orientation: NDArray = DOWN) -> None:
    """Put the robot (fingers closed) with its TCP at ``tcp``, pointing down, at rest."""
    robot, c = scene.robot, scene.world.client
    lo, hi = robot.joint_limits()
    robot.reset(HOME, gripper_width=0.0)  # IK from the same seed configuration every time
    for _ in range(2):
        _ik_reset(robot, c, tcp, orientation, lo, hi)
    robot.command_impedance(Pose(tcp, orientation), None, FREE_STIFFNESS, FREE_DAMPING)
    robot.step(15)


def _ik_reset(
    robot: PybulletRobot, c: int, tcp: NDArray, orientation: NDArray, lo: NDArray, hi: NDArray
) -> None:
    q = pb.calculateInverseKinematics(
        robot.body,
        robot.hand,
        (tcp + np.array([0.0, 0.0, robot.tcp_offset])).tolist(),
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


def _set_friction(scene: Scene, body: int, mu: float) -> None:
    pb.changeDynamics(body, -1, lateralFriction=float(mu), physicsClientId=scene.world.client)


def _task_point(rng: np.random.Generator, env: str) -> NDArray:
    (x0, x1), (y0, y1) = _REGIONS[env]
    return np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])


def _check_tool(tool: str) -> None:
    if tool not in TOOLS:
        raise ValueError(f"tool {tool!r} is not supported (expected one of {', '.join(TOOLS)})")


def _teacher(scene: Scene, rng: np.random.Generator) -> Teacher:
    human = HumanMotion(rng)
    return Teacher(
        scene.world,
        scene.robot,
        rng,
        human=human,
        force_sigma=float(rng.uniform(0.15, 0.25)),
        torque_sigma=float(rng.uniform(0.015, 0.025)),
    )


def _choose(rng: np.random.Generator, env: str | None, allowed: tuple[str, ...]) -> str:
    if env is None:
        return allowed[int(rng.integers(len(allowed)))]
    if env not in allowed:
        raise ValueError(f"environment {env!r} not supported here (expected {allowed})")
    return env


def _down(f: float) -> NDArray:
    return np.array([0.0, 0.0, -f])


DESCENT_STIFFNESS = np.array([1500.0, 1500.0, 300.0, 60.0, 60.0, 60.0])
"""Impedance of the slow final descent onto a surface (the teacher feels for it)."""
DESCENT_DAMPING = np.array([120.0, 120.0, 60.0, 0.8, 0.8, 0.8])
"""Damping of the descent (about critical along the soft z axis)."""
CONTACT_DAMPING = np.array([120.0, 120.0, 35.0, 0.8, 0.8, 0.8])
"""Damping in contact (with :data:`CONTACT_STIFFNESS`)."""


def _descent(rng: np.random.Generator, contact: NDArray, orientation: NDArray = DOWN) -> list[Move]:
    """Free move to 5 mm above the contact, a brief stop, then a slow descent feeling for
    the surface (to 1.5 mm below it, soft along z)."""
    up = np.array([0.0, 0.0, 1.0])
    near = contact + 0.005 * up
    return [
        Move(near, float(rng.uniform(0.45, 0.6)), label="approach", orientation=orientation),
        Move(near, float(rng.uniform(0.08, 0.15)), label="approach", orientation=orientation),
        Move(
            contact - 0.0015 * up,
            float(rng.uniform(1.0, 1.2)),
            np.zeros(3),
            DESCENT_STIFFNESS,
            label="approach",
            damping=DESCENT_DAMPING,
            orientation=orientation,
        ),
    ]


def touch(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str = "fingers",
    environment: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Approach a surface, touch it lightly (1.5–4 N, 0.1–0.3 s) and retreat."""
    _check_tool(tool)
    env = _choose(rng, environment, ("table", "paper", "ink_pad"))
    o = DOWN_YAW90 if env == "ink_pad" else DOWN
    xy = _task_point(rng, env)
    mu = float(rng.uniform(0.4, 0.9))
    _set_friction(scene, scene.world.body_of(_SURFACE_IRI[env]), mu)
    contact = np.array([*xy, scene.surface_z[env] + TIP_OFFSET])
    above = contact + np.array([0.0, 0.0, rng.uniform(0.03, 0.05)])
    _start(scene, above, o)
    force = float(rng.uniform(1.0, 3.0))
    dwell = float(rng.uniform(0.1, 0.25))
    touch_point = contact - np.array([0.0, 0.0, 0.001])
    moves = [
        *_descent(rng, contact, o),
        Move(
            touch_point,
            0.1,
            _down(force),
            DESCENT_STIFFNESS,
            label="touch",
            damping=DESCENT_DAMPING,
            orientation=o,
        ),
        Move(
            touch_point,
            dwell,
            np.zeros(3),
            DESCENT_STIFFNESS,
            label="touch",
            damping=DESCENT_DAMPING,
            orientation=o,
        ),
        Move(above, float(rng.uniform(0.3, 0.45)), label="retreat", hesitate=True, orientation=o),
    ]
    teacher = _teacher(scene, rng)
    return teacher.guide(
        moves,
        label="touch",
        tool=tool,
        environment=env,
        on_sample=on_sample,
        attributes={"force": force, "friction": mu, "speed": teacher.human.speed},
    )


def press(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str = "fingers",
    environment: str | None = None,
    force: float | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Approach a surface, ramp to 5–25 N, hold 0.4–0.9 s, release and retreat."""
    _check_tool(tool)
    env = _choose(rng, environment, ("table", "paper", "ink_pad"))
    o = DOWN_YAW90 if env == "ink_pad" else DOWN
    xy = _task_point(rng, env)
    mu = float(rng.uniform(0.4, 0.9))
    _set_friction(scene, scene.world.body_of(_SURFACE_IRI[env]), mu)
    contact = np.array([*xy, scene.surface_z[env] + TIP_OFFSET])
    above = contact + np.array([0.0, 0.0, rng.uniform(0.03, 0.05)])
    _start(scene, above, o)
    f = float(rng.uniform(5.0, 25.0)) if force is None else float(force)
    hold = float(rng.uniform(0.4, 0.9))
    moves = [
        *_descent(rng, contact, o),
        Move(
            contact,
            float(rng.uniform(0.2, 0.35)),
            _down(f),
            CONTACT_STIFFNESS,
            label="press",
            damping=CONTACT_DAMPING,
            orientation=o,
        ),
        Move(
            contact,
            hold,
            _down(f),
            CONTACT_STIFFNESS,
            label="press",
            damping=CONTACT_DAMPING,
            orientation=o,
        ),
        Move(
            contact,
            float(rng.uniform(0.15, 0.3)),
            np.zeros(3),
            CONTACT_STIFFNESS,
            label="press",
            damping=CONTACT_DAMPING,
            orientation=o,
        ),
        Move(above, float(rng.uniform(0.3, 0.45)), label="retreat", hesitate=True, orientation=o),
    ]
    teacher = _teacher(scene, rng)
    return teacher.guide(
        moves,
        label="press",
        tool=tool,
        environment=env,
        on_sample=on_sample,
        attributes={"force": f, "friction": mu, "speed": teacher.human.speed, "hold": hold},
    )


def press_and_slide(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str = "fingers",
    environment: str | None = None,
    force: float | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Press with 5–15 N and slide 5–15 cm along the surface, then release and retreat."""
    _check_tool(tool)
    env = _choose(rng, environment, ("table", "paper"))
    o = DOWN
    mu = float(rng.uniform(0.3, 0.7))
    _set_friction(scene, scene.world.body_of(_SURFACE_IRI[env]), mu)
    length = float(rng.uniform(0.05, 0.15))
    angle = float(rng.uniform(-0.5, 0.5))
    direction = np.array([np.sin(angle), np.cos(angle), 0.0])  # mostly along +y
    start_xy = _task_point(rng, env)
    if env == "paper":  # keep the slide on the sheet
        start_xy[1] = rng.uniform(0.03, 0.2 - length)
    else:  # the free strip of table right of the paper, y in [-0.09, 0.13]
        direction[0] = abs(direction[0])  # away from the paper
        start_xy[1] = rng.uniform(-0.09, 0.13 - length)
    contact = np.array([*start_xy, scene.surface_z[env] + TIP_OFFSET])
    end = contact + length * direction
    above = contact + np.array([0.0, 0.0, rng.uniform(0.03, 0.05)])
    _start(scene, above, o)
    f = float(rng.uniform(5.0, 15.0)) if force is None else float(force)
    speed = float(rng.uniform(0.06, 0.12))
    label = "press_and_slide"
    moves = [
        *_descent(rng, contact, o),
        Move(
            contact,
            0.25,
            _down(f),
            CONTACT_STIFFNESS,
            label=label,
            damping=CONTACT_DAMPING,
            orientation=o,
        ),
        Move(
            end,
            length / speed,
            _down(f),
            CONTACT_STIFFNESS,
            label=label,
            damping=CONTACT_DAMPING,
            orientation=o,
        ),
        Move(
            end,
            0.2,
            np.zeros(3),
            CONTACT_STIFFNESS,
            label=label,
            damping=CONTACT_DAMPING,
            orientation=o,
        ),
        Move(end + (above - contact), 0.5, label="retreat", hesitate=True),
    ]
    teacher = _teacher(scene, rng)
    return teacher.guide(
        moves,
        label=label,
        tool=tool,
        environment=env,
        on_sample=on_sample,
        attributes={
            "force": f,
            "friction": mu,
            "speed": teacher.human.speed,
            "slide_length": length,
        },
    )


def push(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str = "fingers",
    environment: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Push the light box over the table by its side (3–8 cm along +x) and retreat."""
    _check_tool(tool)
    _choose(rng, environment, ("box",))
    if scene.box is None:
        raise ValueError("push needs a scene with the box (make_scene(box=True))")
    world = scene.world
    table_z = scene.surface_z["table"]
    bx, by = rng.uniform(-0.41, -0.37), rng.uniform(-0.24, -0.18)
    world.set_pose(
        scene.box, Pose(np.array([bx, by, table_z + BOX_SIZE / 2]), np.array([0.0, 0.0, 0.0, 1.0]))
    )
    mu = float(rng.uniform(0.3, 0.7))
    _set_friction(scene, scene.box, mu)
    distance = float(rng.uniform(0.03, 0.08))
    side = bx - BOX_SIZE / 2 - FINGER_HALF_X
    height = table_z + TIP_OFFSET + rng.uniform(0.012, 0.02)
    low = np.array([side - rng.uniform(0.02, 0.03), by + rng.uniform(-0.01, 0.01), height])
    above = low + np.array([0.0, 0.0, rng.uniform(0.06, 0.08)])
    _start(scene, above)
    before = world.pose_of(scene.box).position
    pushed = np.array([side + distance + 0.002, low[1], height])
    speed = float(rng.uniform(0.05, 0.1))
    moves = [
        Move(low, float(rng.uniform(0.5, 0.7)), label="approach", hesitate=True),
        Move(pushed, (pushed[0] - low[0]) / speed, label="push"),
        Move(pushed - np.array([0.02, 0.0, 0.0]), 0.3, label="retreat"),
        Move(pushed - np.array([0.02, 0.0, -0.06]), 0.4, label="retreat"),
    ]
    teacher = _teacher(scene, rng)
    demo = teacher.guide(
        moves,
        label="push",
        tool=tool,
        environment="box",
        on_sample=on_sample,
        attributes={"friction": mu, "speed": teacher.human.speed, "push_distance": distance},
    )
    after = world.pose_of(scene.box).position
    moved = float(np.linalg.norm((after - before)[:2]))
    return demo.replace(attributes={**demo.attributes, "box_displacement": moved})


SKILLS: dict[str, Callable[..., Demonstration]] = {
    "touch": touch,
    "press": press,
    "press_and_slide": press_and_slide,
    "push": push,
}
"""Teaching scripts by KROCO class name."""


def synthesize(
    skill: str,
    n: int,
    seed: int,
    *,
    tool: str = "fingers",
    environment: str | None = None,
    progress: Callable[[int], None] | None = None,
    **params: Any,
) -> list[Demonstration]:
    """``n`` simulated teaching demonstrations of ``skill`` (a KROCO class), seeded.

    One scene serves all ``n`` demonstrations (the robot and objects are reset between
    them); demonstration ``i`` draws from ``SeedSequence(seed).spawn(n)[i]``, so the same
    ``(skill, n, seed)`` gives identical arrays.

    Args:
        environment: surface (``"table"``, ``"paper"``, ``"ink_pad"``, ``"box"``);
            random per demonstration when ``None``.
        progress: called with the number of finished demonstrations.
        params: extra keyword arguments of the script (e.g. ``force``).

    Raises:
        ValueError: unknown skill, unsupported tool or environment.
    """
    if skill not in SKILLS:
        known = ", ".join(s for s in KROCO_LABELS if s in SKILLS)
        raise ValueError(f"no teaching script for {skill!r} (available: {known})")
    _check_tool(tool)
    script = SKILLS[skill]
    demos = []
    with make_scene(box=skill == "push") as scene:
        for i, child in enumerate(np.random.SeedSequence(seed).spawn(n)):
            rng = np.random.default_rng(child)
            demo = script(scene, rng, tool=tool, environment=environment, **params)
            attributes = {**demo.attributes, "seed": seed, "index": i}
            attributes["hash"] = f"teaching-sim:{skill}:{seed}:{i}"
            demos.append(demo.replace(name=f"{skill}/{seed}/{i}", attributes=attributes))
            if progress is not None:
                progress(i + 1)
    return demos


__all__ = [
    "BOX",
    "CONTACT_STIFFNESS",
    "SKILLS",
    "TOOLS",
    "Scene",
    "make_scene",
    "press",
    "press_and_slide",
    "push",
    "synthesize",
    "touch",
]
