"""Single-skill teaching scripts on surfaces: touch, press, press and slide, push.

Each script makes one KROCO-style demonstration (thesis 4.3.1): approach → one labelled
contact phase → retreat. Per demonstration it randomises the tool (bare fingers or a
grasped bar / cylinder, :data:`~.scene.TOOLS`), the surface and the task frame on it
(position, the tool's yaw and a small tilt, and for the ramp an inclination of 10–35°
about a random horizontal axis), the force, the teacher's speed and imperfections
(:class:`~.teacher.HumanMotion`), the contact duration, the friction and the sensor
noise; ``tool`` and ``environment`` are named in the metadata.

Surfaces: the table top (in the free strip right of the paper), the paper, the ink pad
(with the hand turned 90° so that it clears the stamp) and the ramp
(``ontology/workcells/teaching/surfaces.ttl``). ``push`` shifts a light box or a housing
(``vw:BoxDesign`` / ``vw:HousingDesign``) over the table by its side.

Contact is made the way a careful person does (:func:`~.scene.descent`): a free move to
5 mm off the surface, a brief stop, a slow descent with a soft normal stiffness; the force
is then ramped in through the wrench overlay and regulated by feel.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...geometry import Pose, matrix_from_quaternion, quaternion_from_matrix
from ..model import Demonstration
from .scene import (
    CONTACT_DAMPING,
    CONTACT_STIFFNESS,
    DESCENT_DAMPING,
    DESCENT_STIFFNESS,
    Scene,
    Tool,
    choose,
    descent,
    get_tool,
    in_frame,
    make_teacher,
    rotation_about,
    set_friction,
    start,
    tool_orientation,
)
from .scene import TOOLS as ALL_TOOLS
from .teacher import Move, Teacher

SURFACE_TOOLS = tuple(ALL_TOOLS)
"""Tools of the surface scripts (all of them)."""
SURFACES = ("table", "paper", "ink_pad", "ramp")
"""Surfaces of touch and press."""
SLIDE_SURFACES = ("table", "paper", "ramp")
"""Surfaces large enough to slide on."""
PUSH_OBJECTS = ("box", "housing")
"""Objects ``push`` shifts."""

RAMP = "vw:teaching_ramp"
RAMP_CENTRE = np.array([-0.36, 0.26, 0.815])
"""World position of the ramp's centre (the pivot of its random inclination)."""
RAMP_HALF = 0.07
RAMP_THICKNESS = 0.01


@dataclass(frozen=True)
class TaskFrame:
    """A contact location: ``rotation`` (3×3, z = outward normal) and ``origin`` on it."""

    rotation: NDArray
    origin: NDArray

    @property
    def normal(self) -> NDArray:
        return self.rotation[:, 2]

    def point(self, u: float, v: float) -> NDArray:
        """The surface point at (u, v) in the frame's x-y plane."""
        return self.origin + u * self.rotation[:, 0] + v * self.rotation[:, 1]


# xy ranges (lo, hi) of the task frame per flat surface, world frame, m
_REGIONS: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "table": ((0.13, 0.19), (-0.04, 0.06)),
    "paper": ((-0.06, 0.06), (0.03, 0.15)),
    "ink_pad": ((-0.22, -0.18), (0.14, 0.16)),
}
# (centre, half range) of the tool's yaw about the normal per surface, rad
_YAW = {"table": (0.0, 0.5), "paper": (0.0, 0.8), "ink_pad": (np.pi / 2, 0.25), "ramp": (0.0, 0.5)}
_SURFACE_IRI = {"table": "vw:table", "paper": "vw:paper", "ink_pad": "vw:ink_pad", "ramp": RAMP}


def surface_frame(
    scene: Scene, rng: np.random.Generator, env: str, margin: float = 0.0
) -> TaskFrame:
    """A random task frame on surface ``env``; re-poses (and tilts) the ramp for it.

    The frame's x-y axes span the surface; ``margin`` keeps the origin that far from the
    ramp's edges (a slide needs room).
    """
    if env == "ramp":
        inclination = float(rng.uniform(np.radians(10.0), np.radians(35.0)))
        # the plate faces away from the robot or sideways (normal x ≥ 0): a surface facing
        # the robot this close to its base would need a wrist folded beyond joint 4's limit
        heading = float(rng.uniform(0.0, np.pi))
        axis = np.array([np.cos(heading), np.sin(heading), 0.0])
        r = rotation_about(axis, inclination)
        scene.set_world_pose(RAMP, Pose(RAMP_CENTRE, quaternion_from_matrix(r)))
        lim = RAMP_HALF - 0.02 - margin
        u, v = rng.uniform(-lim, lim, size=2)
        origin = RAMP_CENTRE + r @ np.array([u, v, RAMP_THICKNESS / 2])
        return TaskFrame(r, origin)
    (x0, x1), (y0, y1) = _REGIONS[env]
    origin = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), scene.surface_z[env]])
    return TaskFrame(np.eye(3), origin)


def _pose_tool(rng: np.random.Generator, env: str, frame: TaskFrame) -> NDArray:
    """The teacher's tool orientation on a surface: random yaw and a small tilt."""
    centre, half = _YAW[env]
    yaw = centre + float(rng.uniform(-half, half))
    tilt = float(rng.uniform(0.0, np.radians(12.0)))
    return tool_orientation(frame.rotation, yaw, tilt, float(rng.uniform(0.0, 2 * np.pi)))


def _prepare(
    scene: Scene, rng: np.random.Generator, tool: str | None, env: str, frame: TaskFrame
) -> tuple[Tool, NDArray, NDArray, NDArray, float]:
    """Tool, orientation, contact TCP and start TCP for a contact at ``frame.origin``;
    starts the robot there and sets the surface friction. Returns also the friction."""
    t = get_tool(choose(rng, tool, SURFACE_TOOLS, "tool"), SURFACE_TOOLS)
    o = _pose_tool(rng, env, frame)
    contact = t.tcp_for_contact(frame.origin, o, frame.normal)
    above = contact + float(rng.uniform(0.03, 0.05)) * frame.normal
    mu = float(rng.uniform(0.3, 0.9) if env != "ramp" else rng.uniform(0.2, 0.5))
    set_friction(scene, scene.body(_SURFACE_IRI[env]), mu)
    start(scene, above, o, t)
    return t, o, contact, above, mu


def _contact_move(
    target: NDArray,
    duration: float,
    force: NDArray,
    label: str,
    orientation: NDArray,
    frame: TaskFrame,
    *,
    soft: bool = False,
) -> Move:
    stiffness, damping = (
        (DESCENT_STIFFNESS, DESCENT_DAMPING) if soft else (CONTACT_STIFFNESS, CONTACT_DAMPING)
    )
    return Move(
        target,
        duration,
        force,
        in_frame(stiffness, frame.rotation),
        label=label,
        damping=in_frame(damping, frame.rotation),
        orientation=orientation,
    )


def touch(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Approach a surface, tap it briefly (a 6–10 N peak for 0.1–0.2 s) and retreat.

    A touch is a slight, brief contact (thesis 4.1.3); it has to rise over the 5 N
    contact threshold of the segmentation (4.2.2) to be a contact at all, as the KROCO
    touches do (Fig. 4.14), so the teacher taps rather than strokes.
    """
    env = choose(rng, environment, SURFACES, "environment")
    frame = surface_frame(scene, rng, env)
    t, o, contact, above, mu = _prepare(scene, rng, tool, env, frame)
    n = frame.normal
    force = float(rng.uniform(6.0, 10.0))
    dwell = float(rng.uniform(0.05, 0.15))
    touch_point = contact - 0.001 * n
    moves = [
        *descent(rng, contact, n, o, frame.rotation),
        _contact_move(touch_point, 0.1, -force * n, "touch", o, frame, soft=True),
        _contact_move(touch_point, dwell, -force * n, "touch", o, frame, soft=True),
        _contact_move(touch_point, 0.08, np.zeros(3), "touch", o, frame, soft=True),
        Move(above, float(rng.uniform(0.3, 0.45)), label="retreat", hesitate=True, orientation=o),
    ]
    teacher = make_teacher(scene, rng)
    return teacher.guide(
        moves,
        label="touch",
        tool=t.name,
        environment=env,
        on_sample=on_sample,
        attributes=_attributes(teacher, frame, force=force, friction=mu),
    )


def press(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    force: float | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Approach a surface, ramp to 8–25 N along its normal, hold 0.4–0.9 s, release."""
    env = choose(rng, environment, SURFACES, "environment")
    frame = surface_frame(scene, rng, env)
    t, o, contact, above, mu = _prepare(scene, rng, tool, env, frame)
    n = frame.normal
    f = float(rng.uniform(8.0, 25.0)) if force is None else float(force)
    hold = float(rng.uniform(0.4, 0.9))
    moves = [
        *descent(rng, contact, n, o, frame.rotation),
        _contact_move(contact, float(rng.uniform(0.2, 0.35)), -f * n, "press", o, frame),
        _contact_move(contact, hold, -f * n, "press", o, frame),
        _contact_move(contact, float(rng.uniform(0.15, 0.3)), np.zeros(3), "press", o, frame),
        Move(above, float(rng.uniform(0.3, 0.45)), label="retreat", hesitate=True, orientation=o),
    ]
    teacher = make_teacher(scene, rng)
    return teacher.guide(
        moves,
        label="press",
        tool=t.name,
        environment=env,
        on_sample=on_sample,
        attributes=_attributes(teacher, frame, force=f, friction=mu, hold=hold),
    )


def press_and_slide(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    force: float | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Press with 5–15 N and slide 4–15 cm along the surface, then release and retreat."""
    env = choose(rng, environment, SLIDE_SURFACES, "environment")
    if env == "ramp":
        length = float(rng.uniform(0.04, 0.08))
        frame = surface_frame(scene, rng, env, margin=length / 2)
        angle = float(rng.uniform(0.0, 2 * np.pi))
        direction = frame.rotation @ np.array([np.cos(angle), np.sin(angle), 0.0])
        frame = TaskFrame(frame.rotation, frame.origin - 0.5 * length * direction)
    else:
        length = float(rng.uniform(0.05, 0.15))
        frame = surface_frame(scene, rng, env)
        angle = float(rng.uniform(-0.5, 0.5))
        direction = np.array([np.sin(angle), np.cos(angle), 0.0])  # mostly along +y
        origin = frame.origin.copy()
        if env == "paper":  # keep the slide on the sheet
            origin[1] = rng.uniform(0.03, 0.2 - length)
        else:  # the free strip of table right of the paper, y in [-0.09, 0.13]
            direction[0] = abs(direction[0])  # away from the paper
            origin[1] = rng.uniform(-0.09, 0.13 - length)
        frame = TaskFrame(frame.rotation, origin)
    t, o, contact, above, mu = _prepare(scene, rng, tool, env, frame)
    mu = float(rng.uniform(0.3, 0.7)) if env != "ramp" else mu
    set_friction(scene, scene.body(_SURFACE_IRI[env]), mu)
    n = frame.normal
    end = contact + length * direction
    f = float(rng.uniform(5.0, 15.0)) if force is None else float(force)
    speed = float(rng.uniform(0.06, 0.12))
    label = "press_and_slide"
    moves = [
        *descent(rng, contact, n, o, frame.rotation),
        _contact_move(contact, 0.25, -f * n, label, o, frame),
        _contact_move(end, length / speed, -f * n, label, o, frame),
        _contact_move(end, 0.2, np.zeros(3), label, o, frame),
        Move(end + (above - contact), 0.5, label="retreat", hesitate=True, orientation=o),
    ]
    teacher = make_teacher(scene, rng)
    return teacher.guide(
        moves,
        label=label,
        tool=t.name,
        environment=env,
        on_sample=on_sample,
        attributes=_attributes(teacher, frame, force=f, friction=mu, slide_length=length),
    )


_PUSH_DESIGNS = {"box": ("vw:BoxDesign", 0.06, 0.06), "housing": ("vw:HousingDesign", 0.05, 0.04)}


def _push_object(scene: Scene, env: str, pose: Pose, mass: float) -> int:
    """Bring the object ``env`` to ``pose`` (world) with ``mass``, parking the others."""
    for slot, name in enumerate(PUSH_OBJECTS):
        if name != env:
            scene.park(f"vw:teaching_push_{name}", 10 + slot)
    return scene.unpark(f"vw:teaching_push_{env}", pose, mass)


def push(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Push a box or a housing over the table by its side (3–8 cm along +x), retreat."""
    env = choose(rng, environment, PUSH_OBJECTS, "environment")
    t = get_tool(choose(rng, tool, SURFACE_TOOLS, "tool"), SURFACE_TOOLS)
    world = scene.world
    table_z = scene.surface_z["table"]
    _, size, height = _PUSH_DESIGNS[env]
    # 35–45 cm in front of the base: nearer, a tool held this low folds the elbow to joint
    # 4's limit and the hand hangs centimetres above its set point
    bx, by = rng.uniform(-0.27, -0.23), rng.uniform(-0.01, 0.03)
    yaw = float(rng.uniform(-0.2, 0.2))
    box_quat = np.array([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])
    # a loaded box / a housing with parts inside: heavy enough that pushing it takes a
    # firm hand (μ m g ≈ 6–20 N), as in the KROCO push demonstrations. Bullet multiplies
    # the two bodies' coefficients, so the table's is set to 1 and the object's is μ.
    mass = float(rng.uniform(1.5, 3.0))
    pose = Pose(np.array([bx, by, table_z + height / 2]), box_quat)
    body = _push_object(scene, env, pose, mass)
    mu = float(rng.uniform(0.4, 0.7))
    set_friction(scene, body, mu)
    set_friction(scene, scene.body("vw:table"), 1.0)
    distance = float(rng.uniform(0.03, 0.08))
    # the tool leans back, its end leading: pushed high up on its side, a loaded box tips
    # over its front edge (μ h > w / 2) instead of sliding (measured: 6 mm of a 38 mm push)
    yaw_tool, tilt = float(rng.uniform(-0.3, 0.3)), float(rng.uniform(0, 0.15))
    o = tool_orientation(np.eye(3), yaw_tool, tilt, tilt_direction=np.pi)
    # the tool's end 1.2–2 cm above the table, its side against the object's -x face
    # the tool's +x-most point along the part that meets the object (end … 7 cm up)
    lateral = t.tip_offset(o, np.array([-1.0, 0.0, 0.0]))
    axis_x = float(matrix_from_quaternion(o)[0, 2])
    lateral[0] = max(lateral[0], lateral[0] - 0.07 * axis_x)
    tip = t.tip_offset(o, np.array([0.0, 0.0, 1.0]))
    height_tcp = table_z + rng.uniform(0.012, 0.02) - tip[2]
    side = bx - size / 2 - lateral[0]
    low = np.array([side - rng.uniform(0.02, 0.03), by + rng.uniform(-0.01, 0.01), height_tcp])
    above = low + np.array([0.0, 0.0, rng.uniform(0.06, 0.08)])
    start(scene, above, o, t)
    before = world.pose_of(body).position
    pushed = np.array([side + distance + 0.002, low[1], height_tcp])
    speed = float(rng.uniform(0.05, 0.1))
    moves = [
        Move(low, float(rng.uniform(0.5, 0.7)), label="approach", hesitate=True, orientation=o),
        Move(pushed, (pushed[0] - low[0]) / speed, label="push", orientation=o),
        Move(pushed - np.array([0.02, 0.0, 0.0]), 0.3, label="retreat", orientation=o),
        Move(pushed - np.array([0.02, 0.0, -0.06]), 0.4, label="retreat", orientation=o),
    ]
    teacher = make_teacher(scene, rng)
    demo = teacher.guide(
        moves,
        label="push",
        tool=t.name,
        environment=env,
        on_sample=on_sample,
        attributes={
            "friction": mu,
            "mass": mass,
            "speed": teacher.human.speed,
            "push_distance": distance,
        },
    )
    after = world.pose_of(body).position
    moved = float(np.linalg.norm((after - before)[:2]))
    return demo.replace(attributes={**demo.attributes, "object_displacement": moved})


def _attributes(teacher: Teacher, frame: TaskFrame, **values: float) -> dict[str, float]:
    n = frame.normal
    inclination = float(np.degrees(np.arccos(np.clip(n[2], -1.0, 1.0))))
    return {
        **values,
        "speed": teacher.human.speed,
        "inclination_deg": inclination,
        "normal_x": float(n[0]),
        "normal_y": float(n[1]),
        "normal_z": float(n[2]),
    }


__all__ = [
    "PUSH_OBJECTS",
    "SLIDE_SURFACES",
    "SURFACES",
    "SURFACE_TOOLS",
    "TaskFrame",
    "press",
    "press_and_slide",
    "push",
    "surface_frame",
    "touch",
]
