"""Single-skill teaching scripts on surfaces: touch, press, press and slide, push.

Each script makes one KROCO-style demonstration (thesis 4.3.1): approach → one labelled
contact phase → retreat. Per demonstration it randomises the tool (bare fingers or a
grasped bar / cylinder, :data:`~.scene.TOOLS`), the surface and the task frame on it
(position, the tool's yaw and a small tilt, and for the ramp an inclination of 10–35°
about a random horizontal axis), the force, the teacher's speed and imperfections
(:class:`~.teacher.HumanMotion`), the contact duration, the friction and the sensor
noise; ``tool`` and ``environment`` are named in the metadata.

A recogniser trained on one way of doing a skill misreads the others (issue 11: wiping
circles on a plate read as ``contour``), so each surface skill also varies *how* it is
done, its *variant*, chosen per demonstration or fixed by a keyword:

* ``touch(style=...)`` (:data:`TOUCH_STYLES`): ``tap`` straight onto the surface,
  ``glancing``, a tap while the hand moves 1–2 cm sideways, or ``probe``, the force built
  up slowly and let go at once;
* ``press(style=...)`` (:data:`PRESS_STYLES`): ``ramp`` (force ramped in over 0.2–0.35 s),
  ``slow`` (over 0.8–1.5 s, released slowly), ``impact`` (a stiff descent that hits the
  surface at speed, the force overshooting before it settles) and ``repeated`` (2–3 presses
  without leaving the surface, eased to 1.5–2 N between them);
* ``press_and_slide(path=...)`` (:data:`SLIDE_PATHS`): the tool slides along a ``line``,
  a ``zigzag`` (3–6 legs), an ``arc`` (60–180°), a wiping ``circle`` (1 or 1.5 turns,
  radius 1.5–4 cm), an outward ``spiral`` (1.5–2.5 turns) or 2–4 back-and-forth
  ``strokes``, in the surface plane, with the same normal force throughout.

Every demonstration records the variant (``style`` / ``path``) and its *family*
``"<skill>:<variant>"`` (``push``: ``"push:<object>"``), the unit a leave-one-family-out
evaluation holds out.

Surfaces: the table top (in the free strip right of the paper), the paper, the ink pad
(with the hand turned 90° so that it clears the stamp), the ramp and, for slides, the
curved drum (``ontology/workcells/teaching/surfaces.ttl``). Tools: every one of
:data:`~.scene.TOOLS`, the compliant sponge and pad too, except for push. ``push``
shifts a light box or a housing (``vw:BoxDesign`` / ``vw:HousingDesign``) over the table
by its side.

Contact is made the way a careful person does (:func:`~.scene.descent`): a free move to
5 mm off the surface, a brief stop, a slow descent with a soft normal stiffness; the force
is then ramped in through the wrench overlay and regulated by feel. The impact press is
the one exception, made on purpose.

Curved paths and the glancing tap are followed through a via point per control period
(:func:`_follow`): the teacher interpolates minimum-jerk between via points, i.e. comes
to rest at each one, and a person wiping a circle does not stop every centimetre.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...geometry import Pose, matrix_from_quaternion, quaternion_from_matrix
from ...sim.world import GRAVITY
from ..model import Demonstration
from .scene import (
    COMPLIANT_TOOLS,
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
from .teacher import FREE_STIFFNESS, Move, Teacher, minimum_jerk

SURFACE_TOOLS = tuple(ALL_TOOLS)
"""Tools of touch, press and press and slide (all of them, the compliant sponge and pad too)."""
PUSH_TOOLS = tuple(t for t in ALL_TOOLS if t not in COMPLIANT_TOOLS)
"""Tools of push (the rigid ones: a sponge folds against a box's side)."""
SURFACES = ("table", "paper", "ink_pad", "ramp")
"""Surfaces of touch and press."""
SLIDE_SURFACES = ("table", "paper", "ramp", "drum")
"""Surfaces large enough to slide on."""
PUSH_OBJECTS = ("box", "housing")
"""Objects ``push`` shifts."""

TOUCH_STYLES = ("tap", "glancing", "probe")
"""Ways of touching: straight onto the surface, while moving sideways, or slowly (feeling
for the surface and leaving at once)."""
PRESS_STYLES = ("ramp", "slow", "impact", "repeated")
"""Ways of pressing: force ramped in briskly or slowly, hitting the surface, repeatedly."""
SLIDE_PATHS = ("line", "zigzag", "arc", "circle", "spiral", "strokes")
"""Shapes of the slide path in the surface plane."""

RAMP = "vw:teaching_ramp"
RAMP_CENTRE = np.array([-0.36, 0.26, 0.815])
DRUM = "vw:teaching_drum"
DRUM_RADIUS = 0.10
"""Radius of the curved surface (``teaching/surfaces.ttl``), m."""
DRUM_CENTRE = np.array([0.0, 0.1, 0.72])
"""World position of the drum's axis centre while a slide uses it: over the paper, its
crown 7 cm above the table (where the ramp stands, 35 cm from the robot's base, a tool
pointing down at the crown's height is at the edge of the arm's reach), m."""
DRUM_FORCE_MIN = 8.0
"""Least normal force of a slide over the drum, N (elsewhere 5 N)."""
DRUM_TOOL_TURN = 0.5
"""Fraction of the surface normal's turn the teacher turns the tool by along a slide over
the drum (1 would keep the tool normal to the surface: the wrist's lag behind a turn that
fast lifts a long tool's tip off or jams it in; 0 would keep the hand still)."""
_PARKED_DRUM = Pose(np.array([1.6, 1.2, 0.2]), np.array([np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)]))
"""World position of the ramp's centre (the pivot of its random inclination)."""
RAMP_HALF = 0.07
RAMP_THICKNESS = 0.01

SLIDE_SPEED = (0.04, 0.12)
"""Range of the path speed of a slide (nominal, before the teacher's speed factor), m/s."""
SLIDE_DURATION_MAX = 4.0
"""Longest slide along its path (nominal), s: a long wiping path is wiped faster."""
LEG_DURATION_MIN = 0.25
"""Shortest straight leg of a slide (nominal), s: nobody scrubs faster than about 2 Hz."""
CURVE_DURATION_MIN = 1.0
"""Shortest curved slide (nominal), s: a 5 cm arc is drawn, not flicked."""
CRUISE_RAMP = 0.25
"""Time the hand takes to get up to speed along a curved path (and to slow down), s."""
GLANCE_LENGTH = (0.01, 0.02)
"""Sideways travel of the hand during a glancing touch, m."""
PROBE_RISE = (0.25, 0.4)
"""Time a probing touch takes to build its force up, s (a tap: 0.1 s)."""
PROBE_FALL = (0.15, 0.25)
"""… and to let it go again, s, without dwelling at the peak."""
RELEASE_FORCE = (1.5, 2.0)
"""Normal force a repeated press eases to between its presses (the tool stays on), N."""
IMPACT_SPEED = (0.012, 0.016)
"""Speed of the hand when an impact press hits the surface, m/s. The careful descent
arrives at almost none; faster than this, Bullet's rigid contact makes the impulse alone
read 20–55 N in one 50 Hz sample (measured at 2.6–4 cm/s; from 1.75 cm/s on the
bare fingers overshoot the commanded peak by 20–35 %)."""
IMPACT_OVERSHOOT = (1.3, 1.6)
"""Peak of the force an impact press pushes with right after hitting, × the held force."""
IMPACT_STIFFNESS = np.array([1500.0, 1500.0, 1000.0, 60.0, 60.0, 60.0])
"""Impedance of the impact press's quick descent, task frame: a stiff arm, so that the
hand follows the set point closely (lag ≈ 0.1 s × speed) and the contact time is known."""
IMPACT_DAMPING = np.array([120.0, 120.0, 110.0, 0.8, 0.8, 0.8])
"""Damping of the impact descent (about critical along the normal)."""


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


@dataclass(frozen=True)
class Drum:
    """The curved surface: a horizontal cylinder; surface coordinates (u, v) = (along the
    axis from ``centre``, arc length across it from the crown)."""

    centre: NDArray
    axis: NDArray
    radius: float = DRUM_RADIUS

    def frame(self, uv: NDArray) -> TaskFrame:
        """The task frame at (u, v): x along the axis, y along the arc, z the normal."""
        up = np.array([0.0, 0.0, 1.0])
        across = np.cross(up, self.axis)
        phi = float(uv[1]) / self.radius
        normal = np.sin(phi) * across + np.cos(phi) * up
        tangent = np.cross(normal, self.axis)
        rotation = np.column_stack([self.axis, tangent, normal])
        return TaskFrame(rotation, self.centre + float(uv[0]) * self.axis + self.radius * normal)


def place_drum(scene: Scene, rng: np.random.Generator | None) -> Drum | None:
    """Pose the drum over the paper, its axis turned randomly about the vertical;
    ``rng=None`` parks it beside the table instead."""
    if rng is None:
        scene.set_world_pose(DRUM, _PARKED_DRUM)
        return None
    heading = float(rng.uniform(0.0, np.pi))
    axis = np.array([np.cos(heading), np.sin(heading), 0.0])
    up = np.array([0.0, 0.0, 1.0])
    body = np.column_stack([up, np.cross(axis, up), axis])  # the cylinder's z along the axis
    scene.set_world_pose(DRUM, Pose(DRUM_CENTRE, quaternion_from_matrix(body)))
    return Drum(DRUM_CENTRE.copy(), axis)


# xy ranges (lo, hi) of the task frame per flat surface, world frame, m. The table's ends
# at x = 0.175, about 0.775 m from the robot's base: beyond, the arm stretched this low
# trails its set point by 5–25 mm (measured with every tool, at rest on the table)
_REGIONS: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "table": ((0.13, 0.175), (-0.04, 0.06)),
    "paper": ((-0.06, 0.06), (0.03, 0.15)),
    "ink_pad": ((-0.22, -0.18), (0.14, 0.16)),
}
# (u, v) ranges (lo, hi) a slide path's contact points stay in: world x-y on the flat
# surfaces, ramp plate coordinates about its centre (2 cm in from its edges). The table's
# is the strip right of the paper within the reach of a tool held this low (≈ 0.775 m
# from the base, see _REGIONS; at y < −0.06 the TCP misses by 3–8 mm, at y = 0.13 by 5);
# the paper's the sheet 2.5 cm in from its long edges and clear of the fixture.
_SLIDE_REGIONS: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "table": ((0.13, 0.17), (-0.06, 0.11)),
    "paper": ((-0.08, 0.08), (0.03, 0.2)),
    "ramp": ((-(RAMP_HALF - 0.02), RAMP_HALF - 0.02), (-(RAMP_HALF - 0.02), RAMP_HALF - 0.02)),
    # 3 cm in from the drum's ends; ±23° of arc about the crown
    "drum": ((-0.05, 0.05), (-0.04, 0.04)),
}
_SMALL_SLIDE_SURFACES = ("ramp", "drum")
"""Surfaces whose slide region is about 10 cm square (paths drawn smaller)."""
# (centre, half range) of the tool's yaw about the normal per surface, rad
_YAW = {
    "table": (0.0, 0.5),
    "paper": (0.0, 0.8),
    "ink_pad": (np.pi / 2, 0.25),
    "ramp": (0.0, 0.5),
    "drum": (0.0, 0.5),
}
_SURFACE_IRI = {
    "table": "vw:table",
    "paper": "vw:paper",
    "ink_pad": "vw:ink_pad",
    "ramp": RAMP,
    "drum": DRUM,
}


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
    regulate: bool = True,
    gains: tuple[NDArray, NDArray] | None = None,
) -> Move:
    """A move in contact: compliant along the normal, the overlay pushing with ``force``.

    ``soft`` uses the descent's stiffer normal (a light touch), ``gains`` any other
    (stiffness, damping) pair of task-frame gains.
    """
    if gains is None:
        gains = (
            (DESCENT_STIFFNESS, DESCENT_DAMPING) if soft else (CONTACT_STIFFNESS, CONTACT_DAMPING)
        )
    stiffness, damping = gains
    return Move(
        target,
        duration,
        force,
        in_frame(stiffness, frame.rotation),
        label=label,
        damping=in_frame(damping, frame.rotation),
        orientation=orientation,
        regulate=regulate,
    )


def _smoothstep(x: NDArray) -> NDArray:
    """3x² − 2x³ on [0, 1] (clipped): a ramp with zero slope at both ends."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _cruise_progress(samples: int, ramp: int) -> NDArray:
    """Progress 0 → 1 along a path at samples 1 … ``samples``: a steady pace reached over
    the first ``ramp`` samples and given up over the last ``ramp`` (a hand wiping)."""
    k = np.arange(1, samples + 1) - 0.5
    ramp = max(1, ramp)
    pace = np.minimum(_smoothstep(k / ramp), _smoothstep((samples - k) / ramp))
    progress = np.cumsum(pace)
    return progress / progress[-1]


def _follow(
    teacher: Teacher,
    tcps: NDArray,
    forces: NDArray,
    labels: list[str],
    orientation: NDArray,
    frame: TaskFrame,
    *,
    soft: bool = False,
    regulate: bool = True,
    gains: tuple[NDArray, NDArray] | None = None,
) -> list[Move]:
    """Moves that put the set point at ``tcps[k]`` (and the overlay at ``forces[k]``) in
    control period ``k``: a continuous hand motion instead of the rest-to-rest segments
    of separate via points. The keywords are those of :func:`_contact_move`.

    Each move lasts one control period of the teacher's actual time (the teacher divides
    nominal durations by its speed factor).
    """
    nominal = teacher.robot.dt * teacher.human.speed
    return [
        _contact_move(
            p, nominal, f, label, orientation, frame, soft=soft, regulate=regulate, gains=gains
        )
        for p, f, label in zip(tcps, forces, labels, strict=True)
    ]


def _samples(teacher: Teacher, nominal: float) -> int:
    """Control periods a motion of ``nominal`` seconds takes this teacher."""
    return max(1, round(teacher.human.duration(nominal) / teacher.robot.dt))


def _variant(skill: str, key: str, variant: str) -> dict[str, str]:
    """The variant attributes: ``key`` = ``variant`` and its ``family``."""
    return {key: variant, "family": f"{skill}:{variant}"}


# ---------------------------------------------------------------------------- touch


def touch(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    style: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Approach a surface, tap it briefly (a 6–10 N peak for 0.1–0.2 s) and retreat.

    A touch is a slight, brief contact (thesis 4.1.3); it has to rise over the 5 N
    contact threshold of the segmentation (4.2.2) to be a contact at all, as the KROCO
    touches do (Fig. 4.14), so the teacher taps rather than strokes. A ``glancing`` touch
    (:data:`TOUCH_STYLES`) taps with 7–10 N while the hand travels 1–2 cm sideways
    (minimum-jerk over the tap, so it is at full speed when the force peaks; the tool,
    held by friction, drags behind). A ``probe`` is a careful person's touch: the force
    builds up slowly (:data:`PROBE_RISE`) to a 6–9 N peak and is let go at once
    (:data:`PROBE_FALL`), without a dwell.
    """
    env = choose(rng, environment, SURFACES, "environment")
    style = choose(rng, style, TOUCH_STYLES, "style")
    glance = float(rng.uniform(*GLANCE_LENGTH)) if style == "glancing" else 0.0
    frame = surface_frame(scene, rng, env, margin=glance / 2)
    sideways = np.zeros(3)
    if style == "glancing":
        if env == "ink_pad":  # along the pad's long side (x), not towards the stamp
            heading = float(rng.uniform(-0.3, 0.3) + np.pi * rng.integers(2))
        else:
            heading = float(rng.uniform(0.0, 2 * np.pi))
        sideways = frame.rotation @ np.array([np.cos(heading), np.sin(heading), 0.0])
    frame = TaskFrame(frame.rotation, frame.origin - 0.5 * glance * sideways)
    t, o, contact, above, mu = _prepare(scene, rng, tool, env, frame)
    n = frame.normal
    # a glancing tool dragged over the surface presses less than it is pushed with
    # (measured: down to 80 % of the set point), and must still pass the 5 N threshold
    force = float(
        rng.uniform(6.0, 10.0)
        if style == "tap"
        else rng.uniform(7.0, 10.0)
        if style == "glancing"
        else rng.uniform(6.0, 9.0)
    )
    dwell = float(rng.uniform(0.05, 0.15))
    touch_point = contact - 0.001 * n
    teacher = make_teacher(scene, rng)
    rise_time = 0.1
    if style == "tap":
        tap = [
            _contact_move(touch_point, 0.1, -force * n, "touch", o, frame, soft=True),
            _contact_move(touch_point, dwell, -force * n, "touch", o, frame, soft=True),
            _contact_move(touch_point, 0.08, np.zeros(3), "touch", o, frame, soft=True),
        ]
        end = contact
    else:
        durations = (0.1, dwell, 0.08)
        if style == "probe":
            rise_time = float(rng.uniform(*PROBE_RISE))
            durations = (rise_time, 0.0, float(rng.uniform(*PROBE_FALL)))
        rise, hold, fall = (_samples(teacher, d) for d in durations)
        total = rise + hold + fall
        k = np.arange(1, total + 1)
        pulse = np.minimum(_smoothstep(k / rise), _smoothstep((total - k) / fall))
        travel = glance * minimum_jerk(k / total)
        tcps = touch_point + travel[:, None] * sideways
        # too brief to be regulated by feel (reaction ≈ 0.3 s): the hand just pushes
        tap = _follow(
            teacher,
            tcps,
            -force * pulse[:, None] * n,
            ["touch"] * total,
            o,
            frame,
            soft=True,
            regulate=False,
        )
        end = contact + glance * sideways
    moves = [
        *descent(rng, contact, n, o, frame.rotation),
        *tap,
        Move(
            end + (above - contact),
            float(rng.uniform(0.3, 0.45)),
            label="retreat",
            hesitate=True,
            orientation=o,
        ),
    ]
    return teacher.guide(
        moves,
        label="touch",
        tool=t.name,
        environment=env,
        on_sample=on_sample,
        attributes={
            **_attributes(
                teacher, frame, force=force, friction=mu, glance_length=glance, rise=rise_time
            ),
            **_variant("touch", "style", style),
        },
    )


# ---------------------------------------------------------------------------- press


def press(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    force: float | None = None,
    style: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Approach a surface, press with 8–25 N along its normal, hold 0.4–0.9 s, release.

    ``style`` (:data:`PRESS_STYLES`, random when ``None``): ``ramp`` ramps the force in
    over 0.2–0.35 s and out over 0.15–0.3 s; ``slow`` over 0.8–1.5 s and 0.5–0.9 s;
    ``impact`` comes down stiffly at a steady 1.2–1.6 cm/s, hits the surface and pushes
    1.3–1.6 × the held force at once (within 0.04–0.08 s) before easing to it;
    ``repeated`` presses 2–3 times (the later ones 85–100 % of the first, each held
    0.15–0.4 s), easing to 1.5–2 N between presses without lifting the tool.

    The ``force`` attribute is the largest normal force commanded, what the press-peak
    check of :mod:`.quality` compares the felt peak with: for an impact its overshoot,
    the force held being ``hold_force`` (= ``force`` for the other styles).
    """
    env = choose(rng, environment, SURFACES, "environment")
    style = choose(rng, style, PRESS_STYLES, "style")
    frame = surface_frame(scene, rng, env)
    t, o, contact, above, mu = _prepare(scene, rng, tool, env, frame)
    n = frame.normal
    f = float(rng.uniform(8.0, 25.0)) if force is None else float(force)
    hold = float(rng.uniform(0.4, 0.9))
    teacher = make_teacher(scene, rng)
    peak = f
    extra: dict[str, float] = {}
    if style in ("ramp", "slow"):
        # (force in, force out) durations, s
        rise, release = ((0.2, 0.35), (0.15, 0.3)) if style == "ramp" else ((0.8, 1.5), (0.5, 0.9))
        approach = descent(rng, contact, n, o, frame.rotation)
        pressing = [
            _contact_move(contact, float(rng.uniform(*rise)), -f * n, "press", o, frame),
            _contact_move(contact, hold, -f * n, "press", o, frame),
            _contact_move(contact, float(rng.uniform(*release)), np.zeros(3), "press", o, frame),
        ]
    elif style == "repeated":
        approach = descent(rng, contact, n, o, frame.rotation)
        pressing, hold, extra = _repeated_presses(rng, contact, n, o, frame, f)
    else:
        approach, pressing, peak, extra = _impact_press(rng, teacher, contact, n, o, frame, f, hold)
    moves = [
        *approach,
        *pressing,
        Move(above, float(rng.uniform(0.3, 0.45)), label="retreat", hesitate=True, orientation=o),
    ]
    return teacher.guide(
        moves,
        label="press",
        tool=t.name,
        environment=env,
        on_sample=on_sample,
        attributes={
            **_attributes(teacher, frame, force=peak, hold_force=f, friction=mu, hold=hold),
            **extra,
            **_variant("press", "style", style),
        },
    )


def _repeated_presses(
    rng: np.random.Generator,
    contact: NDArray,
    n: NDArray,
    o: NDArray,
    frame: TaskFrame,
    f: float,
) -> tuple[list[Move], float, dict[str, float]]:
    """Contact moves of 2–3 presses, the largest with ``f``, eased to 1.5–2 N between
    them; also the total hold time and the attributes (``presses``, ``release_force``)."""
    count = int(rng.integers(2, 4))
    levels = rng.uniform(0.85, 1.0, size=count)
    levels[0] = 1.0  # the first press is the firmest: later ones are a little lazier
    eased = float(rng.uniform(*RELEASE_FORCE))
    moves: list[Move] = []
    total_hold = 0.0
    for i, level in enumerate(levels):
        hold = float(rng.uniform(0.15, 0.4))
        total_hold += hold
        pushing = -level * f * n
        moves += [
            _contact_move(contact, float(rng.uniform(0.15, 0.3)), pushing, "press", o, frame),
            _contact_move(contact, hold, pushing, "press", o, frame),
        ]
        if i < count - 1:
            resting = -eased * n
            moves += [
                _contact_move(contact, float(rng.uniform(0.15, 0.3)), resting, "press", o, frame),
                _contact_move(contact, float(rng.uniform(0.05, 0.2)), resting, "press", o, frame),
            ]
    moves.append(
        _contact_move(contact, float(rng.uniform(0.15, 0.3)), np.zeros(3), "press", o, frame)
    )
    return moves, total_hold, {"presses": float(count), "release_force": eased}


def _impact_press(
    rng: np.random.Generator,
    teacher: Teacher,
    contact: NDArray,
    n: NDArray,
    o: NDArray,
    frame: TaskFrame,
    f: float,
    hold: float,
) -> tuple[list[Move], list[Move], float, dict[str, float]]:
    """An impact press: approach and contact moves, the peak force commanded and the
    attributes (``impact_speed``, ``overshoot``).

    A free move to 1.5–2.5 cm off the surface and a brief stop; then the hand comes down
    at a steady 1.2–1.6 cm/s (:data:`IMPACT_SPEED`, whatever the teacher's speed factor:
    the impulse grows with it) with a stiff arm, its set point to 2 mm inside the
    surface, which stops it. The overlay starts as the tool arrives and jumps to
    1.3–1.6 × the held force within 0.04–0.08 s, easing to it over 0.2–0.3 s: the force
    peaks, then settles. The press label starts where the set point reaches the surface.
    """
    dt = teacher.robot.dt
    height = float(rng.uniform(0.015, 0.025))
    speed = float(rng.uniform(*IMPACT_SPEED))
    overshoot = float(rng.uniform(*IMPACT_OVERSHOOT))
    high = contact + height * n
    depth = 0.002
    approach = [
        Move(high, float(rng.uniform(0.7, 0.9)), label="approach", orientation=o),
        Move(high, float(rng.uniform(0.08, 0.15)), label="approach", orientation=o),
    ]
    # a steady descent at `speed` after a smooth start over 0.1 s, stopped by the surface
    start_up = max(1, round(0.1 / dt))
    travel = height + depth
    samples = round(travel / (speed * dt) + start_up / 2)
    k = np.arange(1, samples + 1)
    # distance covered: the smoothstep speed-up covers half its duration's worth
    pace = _smoothstep(k / start_up)
    covered = np.minimum(np.cumsum(pace) * speed * dt, travel)
    tcps = high - covered[:, None] * n
    # the press starts where the set point reaches the surface; the stiff hand lags it by
    # ≈ 0.11 s × speed (2 mm), so the tool arrives about 0.1 s later, as the overlay starts
    labels = ["press" if c >= height else "approach" for c in covered]
    strike = _follow(
        teacher,
        tcps,
        np.zeros((samples, 3)),
        labels,
        o,
        frame,
        gains=(IMPACT_STIFFNESS, IMPACT_DAMPING),
    )
    peak = overshoot * f
    pressing = [
        *strike,
        _contact_move(contact, float(rng.uniform(0.04, 0.08)), -peak * n, "press", o, frame),
        _contact_move(contact, float(rng.uniform(0.2, 0.3)), -f * n, "press", o, frame),
        _contact_move(contact, hold, -f * n, "press", o, frame),
        _contact_move(contact, float(rng.uniform(0.15, 0.3)), np.zeros(3), "press", o, frame),
    ]
    return approach, pressing, peak, {"impact_speed": speed, "overshoot": overshoot}


# ---------------------------------------------------------------------------- slide


@dataclass(frozen=True)
class SlidePath:
    """A slide path in the surface plane: task-frame (u, v) coordinates, m.

    ``legs`` are polylines followed one after the other, each from rest to rest: a leg of
    two points is a straight stroke (the hand slows down at its end, as at a reversal),
    a longer one a curve sampled at equal steps of its natural parameter (arc length or
    a spiral's angle), followed at a steady pace. Consecutive legs share their end points.
    """

    shape: str
    legs: tuple[NDArray, ...]

    @property
    def points(self) -> NDArray:
        """All the path's points in order, (N, 2)."""
        return np.vstack([self.legs[0][:1], *(leg[1:] for leg in self.legs)])

    @property
    def length(self) -> float:
        """Total length along the path, m."""
        return float(sum(_polyline_length(leg) for leg in self.legs))

    def mapped(self, transform: Callable[[NDArray], NDArray]) -> SlidePath:
        """The path with ``transform`` applied to every leg's (N, 2) points."""
        return SlidePath(self.shape, tuple(transform(leg) for leg in self.legs))


def _polyline_length(points: NDArray) -> float:
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def _curve(phi: NDArray, radius: NDArray | float) -> NDArray:
    """Points at angles ``phi`` of a curve of ``radius`` (per angle) that starts at the
    origin heading along +u and turns left about (0, radius[0])."""
    r = np.broadcast_to(np.asarray(radius, dtype=float), phi.shape)
    return np.column_stack([r * np.sin(phi), r[0] - r * np.cos(phi)])


def _path_legs(rng: np.random.Generator, shape: str, on_ramp: bool) -> tuple[NDArray, ...]:
    """The legs of a ``shape`` path in a local frame: from the origin, mainly along +u.

    The sizes fit the slide region of the surface (the ramp's is 10 cm square); what does
    not fit is scaled down by :func:`_place_path`.
    """
    length = float(rng.uniform(0.04, 0.08) if on_ramp else rng.uniform(0.05, 0.15))
    if shape == "line":
        return (np.array([[0.0, 0.0], [length, 0.0]]),)
    if shape == "zigzag":
        legs = int(rng.integers(3, 7))
        amplitude = float(rng.uniform(0.012, 0.025) if on_ramp else rng.uniform(0.015, 0.03))
        pitch = float(rng.uniform(0.008, 0.015) if on_ramp else rng.uniform(0.012, 0.025))
        corners = np.column_stack(
            [pitch * np.arange(legs + 1), amplitude * (np.arange(legs + 1) % 2)]
        )
        return tuple(corners[i : i + 2] for i in range(legs))
    if shape == "strokes":
        strokes = int(rng.integers(2, 5))
        stroke = float(rng.uniform(0.03, 0.07) if on_ramp else rng.uniform(0.04, 0.1))
        gap = float(rng.uniform(0.008, 0.015))
        out = []
        for i in range(strokes):
            u0, u1 = (0.0, stroke) if i % 2 == 0 else (stroke, 0.0)
            out.append(np.array([[u0, i * gap], [u1, i * gap]]))
            if i < strokes - 1:  # shift over for the next stroke, the tool kept down
                out.append(np.array([[u1, i * gap], [u1, (i + 1) * gap]]))
        return tuple(out)
    step = np.radians(1.0)
    if shape == "arc":
        sweep = float(rng.uniform(np.radians(60.0), np.pi))
        radius = float(rng.uniform(0.025, 0.04) if on_ramp else rng.uniform(0.03, 0.07))
        phi = np.linspace(0.0, sweep, max(2, round(sweep / step)) + 1)
        return (_curve(phi, radius),)
    if shape == "circle":
        turns = 1.0 if rng.random() < 0.5 else 1.5
        phi = np.linspace(0.0, 2 * np.pi * turns, round(2 * np.pi * turns / step) + 1)
        return (_curve(phi, float(rng.uniform(0.015, 0.04))),)
    if shape == "spiral":  # Archimedean, outward, at a steady angular pace (faster outside)
        turns = float(rng.uniform(1.5, 2.5))
        inner, outer = float(rng.uniform(0.003, 0.008)), float(rng.uniform(0.025, 0.045))
        phi = np.linspace(0.0, 2 * np.pi * turns, round(2 * np.pi * turns / step) + 1)
        radius = inner + (outer - inner) * phi / phi[-1]
        return (np.column_stack([radius * np.cos(phi), radius * np.sin(phi)]),)
    raise ValueError(f"path {shape!r} is not supported here (expected one of {SLIDE_PATHS})")


def slide_path(rng: np.random.Generator, shape: str, env: str) -> tuple[SlidePath, float]:
    """A random ``shape`` path placed in the slide region of surface ``env``, and the
    scale it was shrunk by to fit there (1: as drawn).

    Heading and handedness are random; a ``line`` on the table or the paper runs mostly
    along +y (within ±0.5 rad), as the slides always have.
    """
    on_ramp = env in _SMALL_SLIDE_SURFACES
    path = SlidePath(shape, _path_legs(rng, shape, on_ramp))
    if rng.random() < 0.5:  # mirrored: turns right, zigzags to the other side
        path = path.mapped(lambda p: p * np.array([1.0, -1.0]))
    region = np.array(_SLIDE_REGIONS[env])
    if shape == "line" and not on_ramp:  # ±0.25 rad on the table: its strip is narrow
        heading = np.pi / 2 + float(rng.uniform(-0.5, 0.5) * (0.5 if env == "table" else 1.0))
        return _place_path(rng, _turned(path, heading), region)
    heading = float(rng.uniform(0.0, 2 * np.pi))
    # a person turns a path that does not fit the room: the first heading in steps of
    # 22.5° from the random one at which it fits, else the one it fits best at
    turns = [_turned(path, heading + step * np.pi / 8) for step in range(8)]
    scales = [_fitting_scale(p, region) for p in turns]
    best = next((i for i, scale in enumerate(scales) if scale >= 1.0), int(np.argmax(scales)))
    return _place_path(rng, turns[best], region)


def _turned(path: SlidePath, angle: float) -> SlidePath:
    c, s = np.cos(angle), np.sin(angle)
    rotation = np.array([[c, -s], [s, c]])
    return path.mapped(lambda p: p @ rotation.T)


def _fitting_scale(path: SlidePath, region: NDArray) -> float:
    """The largest scale (≤ 1) at which ``path`` fits into ``region``."""
    points = path.points
    size = np.maximum(points.max(axis=0) - points.min(axis=0), 1e-9)
    return float(min(1.0, *((region[:, 1] - region[:, 0]) / size)))


def _place_path(
    rng: np.random.Generator, path: SlidePath, region: NDArray
) -> tuple[SlidePath, float]:
    """``path`` shifted to a random place inside ``region`` ((u lo, hi), (v lo, hi)),
    shrunk first if it does not fit; also the scale applied."""
    scale = _fitting_scale(path, region)
    points = scale * path.points
    lo, hi = points.min(axis=0), points.max(axis=0)
    slack = np.maximum(region[:, 1] - region[:, 0] - (hi - lo), 0.0)  # ≥ 0 up to rounding
    shift = region[:, 0] - lo + rng.random(2) * slack
    return path.mapped(lambda p: scale * p + shift), scale


def _slide_plane(scene: Scene, rng: np.random.Generator, env: str) -> TaskFrame:
    """The frame the slide region of ``env`` is given in (re-posing the ramp): world x-y
    at the surface's height, or the ramp's plate about its centre."""
    if env == "ramp":
        rotation = surface_frame(scene, rng, env).rotation
        return TaskFrame(rotation, RAMP_CENTRE + rotation @ np.array([0, 0, RAMP_THICKNESS / 2]))
    return TaskFrame(np.eye(3), np.array([0.0, 0.0, scene.surface_z[env]]))


def press_and_slide(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    force: float | None = None,
    path: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Press with 5–15 N, slide along a path on the surface, release and retreat.

    ``path`` (:data:`SLIDE_PATHS`, random when ``None``); sizes on the table and the
    paper (on the ramp's 10 cm square):

    * ``line``: 5–15 cm (4–8 cm), mostly along +y on the flat surfaces;
    * ``zigzag``: 3–6 legs, 1.5–3 cm (1.2–2.5 cm) to the side and 1.2–2.5 cm
      (0.8–1.5 cm) on per leg, the hand slowing down at each corner;
    * ``arc``: 60–180° of radius 3–7 cm (2.5–4 cm);
    * ``circle``: 1 or 1.5 turns of radius 1.5–4 cm, wiping at a steady pace;
    * ``spiral``: outward, from a radius of 3–8 mm to 2.5–4.5 cm in 1.5–2.5 turns, at a
      steady angular pace;
    * ``strokes``: 2–4 strokes of 4–10 cm (3–7 cm) back and forth, the tool shifted
      0.8–1.5 cm sideways between them.

    Heading and handedness are random; the path lies inside the surface's slide region,
    turned (and if need be shrunk, ``path_scale``) to fit the table's narrow strip within
    reach. The path speed is 4–12 cm/s (``path_speed``; faster when the path would take
    longer than 4 s, a curve taking at least 1 s); the normal force is the same along
    the whole path. ``slide_length`` records the path's total length.
    """
    env = choose(rng, environment, SLIDE_SURFACES, "environment")
    shape = choose(rng, path, SLIDE_PATHS, "path")
    drum = place_drum(scene, rng) if env == "drum" else None
    plane = _slide_plane(scene, rng, env) if drum is None else drum.frame(np.zeros(2))
    route, scale = slide_path(rng, shape, env)
    start_uv = route.legs[0][0]
    frame = (
        TaskFrame(plane.rotation, plane.point(*start_uv)) if drum is None else drum.frame(start_uv)
    )
    t, o, contact, above, mu = _prepare(scene, rng, tool, env, frame)
    if drum is not None:  # the end face's centre on the surface, as along the slide
        face_centre = frame.origin - t.reach * matrix_from_quaternion(o)[:, 2]
        above, contact = above + (face_centre - contact), face_centre
    mu = float(rng.uniform(0.3, 0.7)) if env != "ramp" else mu
    set_friction(scene, scene.body(_SURFACE_IRI[env]), mu)
    n = frame.normal
    # on the drum a person presses harder: at 5–7 N a rigid tool's force on the curve
    # dropped below the 5 N contact threshold for up to a third of the slide (measured)
    low = DRUM_FORCE_MIN if drum is not None else 5.0
    f = float(rng.uniform(low, 15.0)) if force is None else float(force)
    length = route.length
    speed = max(float(rng.uniform(*SLIDE_SPEED)), length / SLIDE_DURATION_MAX)
    teacher = make_teacher(scene, rng)
    label = "press_and_slide"
    pushing = -f * n

    def tcp(uv: NDArray) -> NDArray:
        """TCP that puts the tool's contact point at surface points ``uv`` (N, 2)."""
        offset = np.atleast_2d(uv) - start_uv
        return contact + offset @ plane.rotation[:, :2].T

    sliding: list[Move] = []
    for leg in route.legs:
        duration = _polyline_length(leg) / speed
        if drum is not None:
            sliding += _follow_drum(teacher, drum, leg, duration, t, o, frame, f, label)
            continue
        if len(leg) == 2:
            duration = max(duration, LEG_DURATION_MIN)
            sliding.append(_contact_move(tcp(leg[1])[0], duration, pushing, label, o, frame))
            continue
        samples = _samples(teacher, max(duration, CURVE_DURATION_MIN))
        progress = _cruise_progress(samples, _samples(teacher, CRUISE_RAMP))
        along = np.arange(len(leg))
        at = progress * (len(leg) - 1)
        uv = np.column_stack([np.interp(at, along, leg[:, i]) for i in range(2)])
        forces = np.tile(pushing, (samples, 1))
        sliding += _follow(teacher, tcp(uv), forces, [label] * samples, o, frame)
    end, end_o, end_frame = tcp(route.legs[-1][-1])[0], o, frame
    if sliding and drum is not None:
        end, end_o = sliding[-1].position, sliding[-1].orientation
        end_frame = drum.frame(route.legs[-1][-1])
    lift = float(np.linalg.norm(above - contact)) * end_frame.normal
    moves = [
        *descent(rng, contact, n, o, frame.rotation),
        _contact_move(contact, 0.25, pushing, label, o, frame),
        *sliding,
        _contact_move(end, 0.2, np.zeros(3), label, end_o, end_frame),
        Move(end + lift, 0.5, label="retreat", hesitate=True, orientation=end_o),
    ]
    try:
        return teacher.guide(
            moves,
            label=label,
            tool=t.name,
            environment=env,
            on_sample=on_sample,
            attributes={
                **_attributes(
                    teacher,
                    frame,
                    force=f,
                    friction=mu,
                    slide_length=length,
                    path_speed=speed,
                    path_scale=scale,
                ),
                **_variant("press_and_slide", "path", shape),
            },
        )
    finally:
        if drum is not None:  # it stands over the paper: out of every other script's way
            place_drum(scene, None)


def _turn_between(a: NDArray, b: NDArray, fraction: float) -> NDArray:
    """``fraction`` of the rotation that turns unit vector ``a`` onto ``b`` (3×3)."""
    axis = np.cross(a, b)
    sin = float(np.linalg.norm(axis))
    if sin < 1e-12:
        return np.eye(3)
    angle = float(np.arctan2(sin, float(a @ b)))
    return rotation_about(axis / sin, fraction * angle)


def _follow_drum(
    teacher: Teacher,
    drum: Drum,
    leg: NDArray,
    duration: float,
    tool: Tool,
    orientation: NDArray,
    start: TaskFrame,
    force: float,
    label: str,
) -> list[Move]:
    """One leg of a slide over the drum, a move per control period: the contact point
    follows the leg's surface points, the hand turns the tool by :data:`DRUM_TOOL_TURN`
    of the normal's turn (a person wiping a curved surface turns the tool partly with
    it) and the overlay presses along the local normal. A straight leg (two points) goes
    rest to rest (minimum jerk), a curve at a cruising pace, as on the flat surfaces."""
    if len(leg) == 2:
        samples = _samples(teacher, max(duration, LEG_DURATION_MIN))
        progress = minimum_jerk(np.arange(1, samples + 1) / samples)
    else:
        samples = _samples(teacher, max(duration, CURVE_DURATION_MIN))
        progress = _cruise_progress(samples, _samples(teacher, CRUISE_RAMP))
    at = progress * (len(leg) - 1)
    along = np.arange(len(leg))
    uv = np.column_stack([np.interp(at, along, leg[:, i]) for i in range(2)])
    nominal = teacher.robot.dt * teacher.human.speed
    held = matrix_from_quaternion(orientation)
    moves = []
    for point in uv:
        local = drum.frame(point)
        turn = _turn_between(start.normal, local.normal, DRUM_TOOL_TURN)
        o = quaternion_from_matrix(turn @ held)
        # the end face's centre on the surface: on a convex surface a flat face touches
        # near its centre, not at the rim a plane tilted the same way would meet
        target = local.origin - tool.reach * matrix_from_quaternion(o)[:, 2]
        moves.append(_contact_move(target, nominal, -force * local.normal, label, o, local))
    return moves


# ---------------------------------------------------------------------------- push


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
    t = get_tool(choose(rng, tool, PUSH_TOOLS, "tool"), PUSH_TOOLS)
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
    teacher = make_teacher(scene, rng)
    # the hand leads the tool by the spring's deflection under the friction it pushes
    # against (μ m g / k): a person pushes on until the object has moved, so the hand goes
    # that much further (without it a heavy box on a soft teaching mode moved 15 of 31 mm)
    lead = mu * mass * -GRAVITY / (FREE_STIFFNESS[0] * teacher.stiffness_scale)
    pushed = np.array([side + distance + 0.002 + lead, low[1], height_tcp])
    speed = float(rng.uniform(0.05, 0.1))
    moves = [
        Move(low, float(rng.uniform(0.5, 0.7)), label="approach", hesitate=True, orientation=o),
        Move(pushed, (pushed[0] - low[0]) / speed, label="push", orientation=o),
        Move(pushed - np.array([0.02 + lead, 0.0, 0.0]), 0.3, label="retreat", orientation=o),
        Move(pushed - np.array([0.02 + lead, 0.0, -0.06]), 0.4, label="retreat", orientation=o),
    ]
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
            "hand_lead": lead,
            # the object is the variant: a box and a housing slide (and tip) differently
            "family": f"push:{env}",
        },
    )
    after = world.pose_of(body).position
    moved = float(np.linalg.norm((after - before)[:2]))
    return demo.replace(attributes={**demo.attributes, "object_displacement": moved})


def _attributes(teacher: Teacher, frame: TaskFrame, **values: float) -> dict[str, float]:
    """The metadata of a surface demonstration: ``values``, the teacher's speed factor
    and the surface's inclination and normal (what :mod:`.quality` measures along)."""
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
    "PRESS_STYLES",
    "PUSH_OBJECTS",
    "PUSH_TOOLS",
    "SLIDE_PATHS",
    "SLIDE_SURFACES",
    "SURFACES",
    "SURFACE_TOOLS",
    "TOUCH_STYLES",
    "Drum",
    "SlidePath",
    "TaskFrame",
    "place_drum",
    "press",
    "press_and_slide",
    "push",
    "slide_path",
    "surface_frame",
    "touch",
]
