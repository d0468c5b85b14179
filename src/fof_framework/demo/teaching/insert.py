"""Teaching script *insert*: peg in hole, the ways people do it.

Thesis 4.1.3 (insert skill) and the KROCO dataset (4.3.1, 4.3.3: a cylinder of diameter
24 mm and length 125 mm and a new one of 18 mm and 75 mm, tight fit, hole depths 50 mm
and 25 mm). The robot holds the peg (the peg *is* the tool, grasp status 1 throughout).
Issue 11: a recogniser trained on one way of inserting (square sharp holes, always a
search) misread every insert of an independent simulator, so the holes and the ways in
vary here. A demonstration is one of four *families* (``attributes["family"]``, each
drawn with the same chance, see :data:`FAMILIES`):

* ``insert:search_sharp`` — the KROCO way: the teacher brings the peg above a sharp-edged
  hole with a lateral offset of 1-4 mm beyond the fit, feels for the top face beside the
  hole (contact), slides the peg in a small spiral towards the hole, pressing lightly,
  then wiggles it in short strokes through the centre (now and then lifting it a little
  and setting it down again) until it drops in;
* ``insert:search_chamfered`` — the same into a chamfered hole: the rim lands on the
  chamfer or just beyond it, and the chamfer ends the search early;
* ``insert:direct`` — the peg is lined up with the hole by eye (within the clearance, or
  the chamfer) and goes straight in, no search;
* ``insert:tilted`` — the peg comes in tilted by 3-8°, its lowest rim set on the hole's
  edge (or chamfer), and is straightened up while it is pushed in.

In every family the peg is then pushed down to the bottom (or as deep as the fingers
allow), pressed, released and pulled out. Everything after the first touch is generated
move by move while the teacher executes it (:class:`~.contour.GeneratedMoves`): the
teacher feels the drop and how far the peg has gone, and the push-in set point leads the
peg by a few millimetres at most (slowly for the last ones), so a jam does not end in a
slam.

Pegs: the teaching tools of ``ontology/workcells/teaching/tools.ttl`` (the KROCO pegs):
``cylinder`` (d 24 mm, l 125 mm), ``short_cylinder`` (d 18 mm, l 75 mm) and the square
``bar`` (20 mm x 20 mm, l 120 mm, lined up with the hole by eye, ±0.5°). The bar goes
into square holes only; a cylinder into a round hole or a square one (equally often).

Holes (:data:`BLOCKS`): static boxes on the table (``teaching/insert.ttl``) in table area
D (x -0.5..-0.3, y -0.45..-0.32), the table top the hole floor: ``deep_block`` and
``shallow_block`` are square holes 35-50 mm and 20-35 mm deep, ``round_block`` a round
one (a 12-gon bore) 20-50 mm deep, the depth drawn continuously (the walls are sunk into
the table so that their top is at it). Per demonstration: sharp or chamfered entry (a
1.6-2.8 mm chamfer inclined 30-60°), a tight (0.3-0.8 mm; the square bar 0.8-1 mm) or
loose (0.8-2 mm) fit, the block shifted by up to 5 mm and turned by up to 15°, and in a
quarter of the demonstrations a tilted hole (its axis 5-12° off vertical, at most 35 mm
deep; the peg follows the axis). Randomised besides: offset and its direction, search
path, tilt, forces, friction, speed, tremor, noise.

Attributes record what the simulator measured: ``depth_reached`` (the deepest the peg's
tip got below the hole's top face along the hole axis, m) and ``depth_final`` (at the end
of the insert phase), besides the family and its variables (``hole``, ``chamfered``,
``chamfer_width``, ``hole_depth``, ``fit``, ``clearance``, ``search``, ``approach_tilt``,
``hole_tilt``), forces, friction and search counts.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from ...constants import TEACHING_CONTROL_PERIOD
from ...geometry import Pose, matrix_from_quaternion, quaternion_from_matrix
from ...robot import RobotState
from ..model import Demonstration
from .contour import GeneratedMoves
from .scene import (
    DESCENT_DAMPING,
    DESCENT_STIFFNESS,
    DOWN,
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
)
from .teacher import Move

TABLE_Z = 0.75
"""Table top (the floor of every hole), world z, m."""

TOOLS: tuple[str, ...] = ("cylinder", "short_cylinder", "bar")
"""Tools (the pegs) this script supports: the KROCO cylinders and the square bar."""
PEG_LENGTH = {"cylinder": 0.125, "short_cylinder": 0.075, "bar": 0.12}
"""Length of each peg, m (the grasp is 0.02 m below its top face)."""
ENVIRONMENTS: tuple[str, ...] = ("deep_block", "shallow_block", "round_block")
"""Environments this script supports (the hole blocks of :data:`BLOCKS`)."""


@dataclass(frozen=True)
class Block:
    """A hole block as an environment: its hole's shape, place and depth range."""

    hole: str
    """``"square"`` or ``"round"`` (a key of :data:`HOLE_WALLS`)."""
    centre: tuple[float, float]
    """Nominal hole centre, world x, y, m."""
    depth: tuple[float, float]
    """Range of the hole depth (its top face above the table), m."""


BLOCKS: dict[str, Block] = {
    "deep_block": Block("square", (-0.445, -0.385), (0.035, 0.05)),
    "shallow_block": Block("square", (-0.355, -0.385), (0.02, 0.035)),
    "round_block": Block("round", (-0.40, -0.385), (0.02, 0.05)),
}
"""The environments: square holes deep and shallow, a round hole of any depth."""
HOLE_WALLS = {"square": 4, "round": 12}
"""Walls around each hole shape (a 12-gon bore is within 3.5 % of a circle)."""
PART_PREFIX = "vw:teaching_{hole}_hole_{part}_"
"""IRI prefix of the parts of a hole block (``liner``, ``cap``, ``chamfer``) + index."""
WALL_THICKNESS = 0.02
"""Thickness of a hole wall, m (walls are 0.07 m long)."""
WALL_HEIGHT = 0.05
"""Height of a hole wall, m (the deepest hole)."""
CHAMFER_WIDTH = 0.0032
"""Width of a chamfer board up its incline, m: the chamfer is this wide along its face."""
CHAMFER_THICKNESS = 0.003
"""Thickness of a chamfer board, m."""
CHAMFER_ANGLE = (np.radians(30.0), np.radians(60.0))
"""Range of the chamfer's inclination to the top face (1.6-2.8 mm wide and deep)."""
CONTACT_MARGIN = 0.0005
"""How much wider than the nominal bore the walls are set, m: Bullet makes contact about
this far outside a box's faces (measured with ray tests: a 20 mm wall answers over
21 mm), so a nominal clearance would be half a millimetre tighter in the physics; a
centred square bar with 1.3 mm nominal play stuck on the top face without it."""
STOW_Z = 0.45
"""Height of the parts not in use, world z, m: inside the static table, touching nothing."""

VARIANTS: tuple[str, ...] = ("search_sharp", "search_chamfered", "direct", "tilted")
"""The ways of inserting (see the module docstring); the family is ``insert:<variant>``."""
FAMILIES: tuple[str, ...] = tuple(f"insert:{v}" for v in VARIANTS)
"""Family labels (``attributes["family"]``): four, so that each of about 50 random
demonstrations gets about 12 (an evaluation holds one out at a time)."""
CLEARANCE = {"tight": (0.0003, 0.0008), "loose": (0.0008, 0.002)}
"""Ranges of the diametral clearance of a tight and a loose fit, m."""
BAR_TIGHT = (0.0008, 0.001)
"""Tight fit of the square bar, m: lined up only by eye (±0.5°) it needs >= 0.8 mm."""
HOLE_TILT = (np.radians(5.0), np.radians(12.0))
"""Range of a tilted hole's axis off vertical, rad."""
TILTED_HOLE_SHARE = 0.25
"""Share of the demonstrations with a tilted hole."""
TILTED_HOLE_DEPTH = 0.035
"""Deepest tilted hole, m: the tilted 0.05 m walls must still reach into the table."""
APPROACH_TILT = (np.radians(3.0), np.radians(8.0))
"""Range of the peg's tilt against the hole axis in a tilted approach, rad."""
FINGER_REACH = 0.0095
"""How far the fingertips reach beyond the TCP, m (they must stay above the block)."""

SEARCH_STIFFNESS = DESCENT_STIFFNESS
SEARCH_DAMPING = DESCENT_DAMPING
PUSH_STIFFNESS = np.array([400.0, 400.0, 1500.0, 25.0, 25.0, 25.0])
"""Impedance while pushing the peg in, hole frame: compliant sideways and in rotation (the
hand lets the hole guide the peg; a stiff wrist wedges it), so the lean against the wall
(``lean_force``) is what presses the peg on it."""
PUSH_DAMPING = np.array([60.0, 60.0, 120.0, 0.5, 0.5, 0.5])
STRAIGHTEN_STIFFNESS = np.array([1000.0, 1000.0, 300.0, 30.0, 30.0, 30.0])
"""Impedance while a tilted peg is straightened up on the hole's edge: soft in rotation
and along the axis, so the edge and the wrist share the turn."""
STRAIGHTEN_DAMPING = np.array([100.0, 100.0, 60.0, 0.6, 0.6, 0.6])
MAX_STROKES = 16
"""Wiggle strokes the teacher makes at most before pushing anyway."""
MAX_PUSH_TIME = 4.0
"""Longest push-in, s."""
DROP = 0.0015
"""How far the peg must sink below the touch height to count as dropped in, m."""
SLOW_ZONE = 0.012
"""Last part of the push-in done slowly, m."""
NEAR_LEAD = 0.0015
"""How far the set point leads the peg in the slow zone, m."""
PUSH_LIGHT = 3.0
"""Overlay while the peg is pushed in (before it is pressed on the floor), N."""
ENTERED = 0.002
"""Depth below the bore's entry (below the chamfer) from which the teacher pushes the peg
in compliantly, leaning on the wall, m; above it the hand keeps the peg over the bore."""
STALL = 15
"""Control periods without 0.5 mm of progress in the mouth after which the teacher looks
and nudges the peg towards the bore (0.3 s)."""
STALL_PROGRESS = 5e-4
"""Progress below which the push-in counts as stalled, m."""
NUDGE = 0.001
"""Largest nudge, m."""
MAX_NUDGES = 8
"""Nudges the teacher makes at most before pushing on regardless."""
BACK_OFF = 0.002
"""How far the teacher backs off before a nudge, m."""


def _rz(angle: float) -> NDArray:
    return rotation_about(np.array([0.0, 0.0, 1.0]), angle)


_DOWN_MATRIX = matrix_from_quaternion(DOWN)


@dataclass(frozen=True)
class Hole:
    """A posed hole: the frame at its top-face centre, z its axis out of the bore.

    Attributes:
        origin: where the axis crosses the top face, world, m.
        rotation: the hole frame (3×3, world); column 2 is the axis (up, out).
        half_width: half the bore's width across flats, m.
        chamfer: (width, depth) of the chamfer, m ((0, 0): sharp).
    """

    origin: NDArray
    rotation: NDArray
    half_width: float
    chamfer: tuple[float, float]

    @property
    def axis(self) -> NDArray:
        return self.rotation[:, 2]

    def world(self, local: NDArray) -> NDArray:
        """A point of the hole frame in the world."""
        return self.origin + self.rotation @ np.asarray(local, dtype=float)

    def local(self, point: NDArray) -> NDArray:
        """A world point in the hole frame."""
        return self.rotation.T @ (np.asarray(point, dtype=float) - self.origin)

    def surface_depth(self, overhang: float) -> float:
        """Depth below the top face of the surface ``overhang`` beyond the bore's edge."""
        width, depth = self.chamfer
        if overhang >= width or width <= 0.0:
            return 0.0
        return depth * (1.0 - max(overhang, 0.0) / width)


def _part(hole: str, part: str, k: int) -> str:
    return PART_PREFIX.format(hole=hole, part=part) + str(k)


def _stow_block(scene: Scene, hole: str, centre: NDArray) -> None:
    """Put every part of the ``hole`` block inside the table (out of the way)."""
    pose = Pose(np.array([*centre, STOW_Z]), np.array([0.0, 0.0, 0.0, 1.0]))
    for part in ("liner", "cap", "chamfer"):
        for k in range(HOLE_WALLS[hole]):
            scene.set_world_pose(_part(hole, part, k), pose)


def _pose_block(scene: Scene, shape: str, hole: Hole, chamfer_angle: float) -> None:
    """Re-pose the walls (and chamfer boards) of ``shape`` around the bore of ``hole``.

    Cap walls carry the top face, liner walls the bore below the chamfer; a chamfer board
    closes the step between them with its top face (a sharp hole: caps and liners at the
    same place, the boards stowed). Walls of neighbouring sides overlap outside the bore.
    """
    width, depth = hole.chamfer
    half = hole.half_width + CONTACT_MARGIN
    for k in range(HOLE_WALLS[shape]):
        angle = 2 * np.pi * k / HOLE_WALLS[shape]
        out = np.array([np.cos(angle), np.sin(angle), 0.0])
        turn = hole.rotation @ _rz(angle)
        q = quaternion_from_matrix(turn)
        cap = (half + width + WALL_THICKNESS / 2) * out - np.array([0, 0, WALL_HEIGHT / 2])
        liner = (half + WALL_THICKNESS / 2) * out - np.array([0, 0, depth + WALL_HEIGHT / 2])
        scene.set_world_pose(_part(shape, "cap", k), Pose(hole.world(cap), q))
        scene.set_world_pose(_part(shape, "liner", k), Pose(hole.world(liner), q))
        board = _part(shape, "chamfer", k)
        if width <= 0.0:
            scene.set_world_pose(board, Pose(np.array([*hole.origin[:2], STOW_Z]), q))
            continue
        # the board's top face runs from the bore's edge (depth below the top) up to the
        # cap's inner edge: tilt the board about its long side
        local = _rz(angle) @ rotation_about(np.array([0.0, 1.0, 0.0]), -chamfer_angle)
        face = (half + width / 2) * out - np.array([0.0, 0.0, depth / 2])
        centre = face - CHAMFER_THICKNESS / 2 * local[:, 2]
        pose = Pose(hole.world(centre), quaternion_from_matrix(hole.rotation @ local))
        scene.set_world_pose(board, pose)


def _peg_half_width(peg: Tool) -> float:
    return peg.radius if peg.radius > 0.0 else peg.half_extents[0]


def _choose_variant(rng: np.random.Generator, family: str | None) -> str:
    if family is not None and family.startswith("insert:"):
        family = family.removeprefix("insert:")
    return choose(rng, family, VARIANTS, "family")


def _choose_environment(rng: np.random.Generator, environment: str | None, peg: Tool) -> str:
    """A block that fits the peg: square holes for the square bar, a cylinder into a round
    or a square hole equally often."""
    if environment is not None:
        env = choose(rng, environment, ENVIRONMENTS, "environment")
        if peg.radius <= 0.0 and BLOCKS[env].hole != "square":
            raise ValueError(f"environment {env!r} has a round hole: the square bar does not fit")
        return env
    if peg.radius > 0.0 and rng.random() < 0.5:
        return "round_block"
    return choose(rng, None, ("deep_block", "shallow_block"), "environment")


def insert(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    on_sample: Callable[..., None] | None = None,
    family: str | None = None,
    fit: str | None = None,
    tilted_hole: bool | None = None,
) -> Demonstration:
    """Insert a held peg into a hole of a static block, one of the :data:`FAMILIES`' ways.

    Args:
        family: the variant (``"direct"`` or ``"insert:direct"``, see :data:`VARIANTS`);
            random when ``None``.
        fit: ``"tight"`` or ``"loose"`` (:data:`CLEARANCE`); random when ``None``.
        tilted_hole: whether the hole's axis is tilted; random (a quarter) when ``None``.

    Raises:
        ValueError: an unknown tool, environment, family or fit, or the square bar and a
            round hole.
    """
    tool_name = choose(rng, tool, TOOLS, "tool")
    peg = get_tool(tool_name, TOOLS)
    variant = _choose_variant(rng, family)
    env = _choose_environment(rng, environment, peg)
    fit = choose(rng, fit, tuple(CLEARANCE), "fit")
    block = BLOCKS[env]
    shape = block.hole
    search = {"search_sharp": "spiral", "search_chamfered": "spiral"}.get(variant, variant)
    if variant == "search_sharp":
        chamfered = False
    elif variant == "search_chamfered":
        chamfered = True
    else:
        chamfered = bool(rng.random() < 0.5)
    if tilted_hole is None:
        tilted_hole = bool(rng.random() < TILTED_HOLE_SHARE)

    r_peg = _peg_half_width(peg)
    low, high = BAR_TIGHT if peg.radius <= 0.0 and fit == "tight" else CLEARANCE[fit]
    clearance = float(rng.uniform(low, high))
    half = r_peg + clearance / 2
    shallowest, deepest = block.depth
    if tilted_hole:
        deepest = min(deepest, TILTED_HOLE_DEPTH)
        shallowest = min(shallowest, deepest)
    hole_depth = float(rng.uniform(shallowest, deepest))
    chamfer_angle = float(rng.uniform(*CHAMFER_ANGLE)) if chamfered else 0.0
    chamfer = (
        (CHAMFER_WIDTH * np.cos(chamfer_angle), CHAMFER_WIDTH * np.sin(chamfer_angle))
        if chamfered
        else (0.0, 0.0)
    )
    centre = np.asarray(block.centre) + rng.uniform(-0.005, 0.005, size=2)
    block_yaw = float(rng.uniform(-0.26, 0.26))
    hole_tilt = float(rng.uniform(*HOLE_TILT)) if tilted_hole else 0.0
    tilt_towards = float(rng.uniform(0.0, 2 * np.pi))
    tilt_axis = np.array([-np.sin(tilt_towards), np.cos(tilt_towards), 0.0])
    frame = rotation_about(tilt_axis, hole_tilt) @ _rz(block_yaw)
    hole = Hole(np.array([*centre, TABLE_Z + hole_depth]), frame, half, chamfer)
    _pose_block(scene, shape, hole, chamfer_angle)
    for other in HOLE_WALLS:
        if other != shape:
            _stow_block(scene, other, centre)
    # Bullet multiplies the two bodies' coefficients: the walls get mu / (the peg's)
    mu = float(rng.uniform(0.15, 0.35))
    peg_mu = pb.getDynamicsInfo(scene.tool_body(peg), -1, physicsClientId=scene.world.client)[1]
    for part in ("liner", "cap", "chamfer"):
        for k in range(HOLE_WALLS[shape]):
            set_friction(scene, scene.body(_part(shape, part, k)), mu / max(peg_mu, 1e-3))

    # hand yaw (in the hole frame): a square peg is lined up with the hole (by eye,
    # ±0.5°), a round one anyhow
    if peg.radius > 0.0:
        yaw = float(rng.uniform(-0.26, 0.26))
    else:
        yaw = float(np.radians(rng.uniform(-0.5, 0.5)))
    upright = frame @ _rz(yaw) @ _DOWN_MATRIX
    o = quaternion_from_matrix(upright)
    axis = hole.axis
    task_search = in_frame(SEARCH_STIFFNESS, frame), in_frame(SEARCH_DAMPING, frame)
    task_push = in_frame(PUSH_STIFFNESS, frame), in_frame(PUSH_DAMPING, frame)

    def tcp_at(xy: NDArray, tip: float) -> NDArray:
        """TCP of the upright peg with its tip centre at ``xy`` (hole frame), ``tip`` deep."""
        return hole.world(np.array([xy[0], xy[1], peg.reach - tip]))

    def down(force: float) -> NDArray:
        return -force * axis

    teacher = make_teacher(scene, rng)
    speed = teacher.human.speed
    f_search = float(rng.uniform(6.0, 12.0))
    # sliding in, the teacher leans the peg against one wall of the bore (nobody holds it
    # dead centre), so the peg rubs down the wall instead of falling through the clearance
    lean = float(rng.uniform(6.0, 9.0))
    lean_direction = float(rng.uniform(0.0, 2 * np.pi))
    f_push = float(rng.uniform(5.0, 15.0))
    # static friction lag of the sliding peg (the felt-force correction adds up to 50 %)
    lag = mu * 1.5 * f_search / SEARCH_STIFFNESS[0]

    def search_move(xy: NDArray, duration: float, tip: float) -> Move:
        return Move(
            tcp_at(xy, tip),
            duration,
            down(f_search),
            task_search[0],
            label="insert",
            damping=task_search[1],
            orientation=o,
        )

    # where the teacher first puts the peg down, by family
    phi = float(rng.uniform(0.0, 2 * np.pi))
    miss = 0.0
    approach_tilt = 0.0
    aim = np.zeros(2)
    touch_tip = 0.002  # the search presses 2 mm below the touched face
    if search == "spiral":  # beside the hole: rim on the top face, or on the chamfer
        miss = clearance / 2 + float(rng.uniform(0.001, 0.004))
        if peg.radius <= 0.0:  # along a hole diagonal the square peg fits only if centred
            miss *= np.sqrt(2.0)
        first = miss * np.array([np.cos(phi), np.sin(phi)])
        landing = hole.surface_depth(miss - clearance / 2)
        touch_tip += landing
        contact = tcp_at(first, landing)
        head = [*descent(rng, contact, axis, o, frame)]
        head.append(search_move(first, float(rng.uniform(0.2, 0.3)), touch_tip))
        start_o = o
        start_at = contact + float(rng.uniform(0.03, 0.05)) * axis
    elif search == "direct":  # lined up by eye: within the clearance or the chamfer
        slack = clearance / 2 + (0.7 * chamfer[0] if chamfered else 0.0)
        aim = float(rng.uniform(0.2, 0.6) * slack) * np.array([np.cos(phi), np.sin(phi)])
        near = tcp_at(aim, -float(rng.uniform(0.008, 0.012)))
        head = [
            Move(near, float(rng.uniform(0.7, 0.9)), label="approach", orientation=o),
            Move(near, float(rng.uniform(0.1, 0.25)), label="approach", orientation=o),
        ]
        start_o = o
        start_at = near + float(rng.uniform(0.03, 0.05)) * axis
    else:  # tilted: the lowest rim on the edge (or the chamfer), the rest over the hole
        approach_tilt = float(rng.uniform(*APPROACH_TILT))
        towards = phi if peg.radius > 0.0 else yaw + np.pi / 2 * int(rng.integers(4))
        swing = np.array([-np.sin(towards), np.cos(towards), 0.0])
        tilted = frame @ rotation_about(swing, approach_tilt) @ _rz(yaw) @ _DOWN_MATRIX
        start_o = quaternion_from_matrix(tilted)
        lowest = frame.T @ peg.tip_offset(start_o, axis)  # TCP -> lowest point, hole frame
        tip_centre = frame.T @ (peg.reach * tilted[:, 2])
        side = lowest[:2] - tip_centre[:2]
        side /= max(float(np.linalg.norm(side)), 1e-9)
        overhang = float(rng.uniform(0.0003, 0.0012))
        target = np.array([*((half + overhang) * side), -hole.surface_depth(overhang)])
        contact = hole.world(target - lowest)
        head = [*descent(rng, contact, axis, start_o, frame)]
        start_at = contact + float(rng.uniform(0.03, 0.05)) * axis
    body = scene.tool_body(peg)
    start(scene, start_at, start_o, peg)

    # everything after the touch is decided by feel, move by move: the hand feels the
    # peg drop (the TCP sinks below the touch height) and how far it has gone in
    max_depth = peg.reach - FINGER_REACH - 0.012
    # the table is the floor: along a tilted axis the peg's lowest rim meets it first
    floor = (hole_depth - r_peg * np.sqrt(2.0) * np.sin(hole_tilt)) / np.cos(hole_tilt)
    bottom = floor <= max_depth
    final = floor if bottom else max_depth
    push_force = f_push if bottom else PUSH_LIGHT
    seat = final + (0.001 if bottom else 0.0)
    vias = int(rng.integers(3, 6))
    turn = float(rng.choice([-1.0, 1.0])) * float(rng.uniform(1.0, 1.6)) * np.pi / vias
    via_noise = rng.normal(0.0, 0.0003, size=(vias, 2))
    via_times = rng.uniform(0.15, 0.25, size=vias)
    alpha0 = phi + np.pi + float(rng.uniform(0.8, 1.4))
    step = float(rng.choice([-1.0, 1.0])) * float(rng.uniform(0.9, 1.4))
    amplitudes = lag + rng.uniform(0.0008, 0.0015, size=MAX_STROKES)
    stroke_times = rng.uniform(0.12, 0.2, size=MAX_STROKES)
    v_fast = float(rng.uniform(0.03, 0.05))
    v_slow = float(rng.uniform(0.01, 0.02))
    lead = float(rng.uniform(0.003, 0.004))
    press_times = (float(rng.uniform(0.2, 0.3)), float(rng.uniform(0.2, 0.45)))
    release_time = float(rng.uniform(0.15, 0.25))
    straighten_time = float(rng.uniform(0.5, 0.9))
    out_tip = -float(rng.uniform(0.015, 0.025))
    out_time = float(rng.uniform(0.6, 0.8))
    away_offset = np.array([*rng.normal(0.0, 0.01, size=2), rng.uniform(0.02, 0.04)])
    away_time = float(rng.uniform(0.3, 0.45))
    robot = scene.robot
    felt = {"strokes": 0, "dropped_at_via": -1, "nudges": 0}
    entry = chamfer[1]  # the bore proper starts below the chamfer

    c = scene.world.client
    peg_half = PEG_LENGTH[tool_name] / 2

    def peg_tip() -> NDArray:
        """Centre of the peg's end face in the simulator (what the teacher sees), world."""
        pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=c)
        peg_axis = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
        return np.asarray(pos) - peg_half * peg_axis  # the peg's -z end is its tip

    def tip_depth() -> float:
        """How deep the tip centre of the peg in the hand is along the axis (felt)."""
        tcp = robot.tcp_pose()
        tip = tcp.position + peg.reach * matrix_from_quaternion(tcp.quaternion)[:, 2]
        return float(-hole.local(tip)[2])

    def push_move(tip: float, duration: float, force: NDArray, regulate: bool) -> Move:
        now = tip_depth()
        stiffness, damping = task_push if now > entry + ENTERED else task_search
        return Move(
            tcp_at(aim, tip),
            duration,
            force,
            stiffness,
            # the insert starts when the peg (or its set point) is at the mouth: the soft
            # axis lets the peg run ahead of the set point
            label="insert" if max(tip, now) > -0.003 else "approach",
            damping=damping,
            orientation=o,
            regulate=regulate,
        )

    # dropped in: below where the peg touched and below the chamfer (in the bore proper)
    dropped_below = max(touch_tip - 0.002, entry) + DROP

    def spiral() -> Iterator[Move]:
        # a small spiral around the felt position closing on the hole (the last via
        # point beyond the centre by the friction lag: the teacher pushes on until the
        # peg drops), then short wiggle strokes through the centre in turning directions
        # until it drops
        for k in range(1, vias + 1):
            if tip_depth() > dropped_below:
                felt["dropped_at_via"] = k - 1
                break
            rho = miss * (1.0 - k / vias)
            angle = phi + k * turn
            xy = rho * np.array([np.cos(angle), np.sin(angle)]) + via_noise[k - 1]
            if k == vias:
                xy = -(lag + 0.001) * np.array([np.cos(phi), np.sin(phi)])
            yield search_move(xy, float(via_times[k - 1]), touch_tip)
        alpha = alpha0
        correction = np.zeros(2)
        for k in range(MAX_STROKES):
            if tip_depth() > dropped_below:
                break
            felt["strokes"] = k + 1
            if k % 4 == 3:  # lift a little, re-centre by eye, set it down again
                yield Move(
                    tcp_at(correction, touch_tip - 0.004),
                    float(stroke_times[k]),
                    np.zeros(3),
                    task_search[0],
                    label="insert",
                    damping=task_search[1],
                    orientation=o,
                )
                # the teacher sees where the peg's tip hangs and corrects the hand by that
                tcp = robot.tcp_pose()
                tip = tcp.position + peg.reach * matrix_from_quaternion(tcp.quaternion)[:, 2]
                correction += np.clip(-hole.local(tip)[:2], -0.002, 0.002)
                yield search_move(correction, float(stroke_times[k]) + 0.05, touch_tip)
                continue
            xy = correction + (-1.0) ** k * amplitudes[k] * np.array([np.cos(alpha), np.sin(alpha)])
            yield search_move(xy, float(stroke_times[k]), touch_tip)
            alpha += step

    def straighten() -> Iterator[Move]:
        # press the rim on the edge, then turn the peg upright over the centre while
        # pushing: the edge guides the rest of the end face into the bore
        yield Move(
            robot.tcp_pose().position - 0.002 * axis,
            float(rng.uniform(0.15, 0.25)),
            down(f_search),
            task_search[0],
            label="insert",
            damping=task_search[1],
            orientation=start_o,
        )
        yield Move(
            tcp_at(aim, max(tip_depth(), 0.0) + 0.003),
            straighten_time,
            down(0.7 * f_search),
            in_frame(STRAIGHTEN_STIFFNESS, frame),
            label="insert",
            damping=in_frame(STRAIGHTEN_DAMPING, frame),
            orientation=o,
        )

    def tail() -> Iterator[Move]:
        if search == "spiral":
            yield from spiral()
        elif search == "tilted":
            yield from straighten()
        # push in: the set point leads the peg by a few millimetres at most (a person
        # pushes, but not blindly), slowly in the mouth of the bore and for the last ones;
        # the lean on the bore wall only once the peg is in the bore proper
        light = np.array([lean * np.cos(lean_direction), lean * np.sin(lean_direction), 0.0])
        light = frame @ light + down(PUSH_LIGHT)
        set_point = max(tip_depth(), 0.0) if search != "direct" else tip_depth()
        progress = [tip_depth()]
        for _ in range(round(MAX_PUSH_TIME / TEACHING_CONTROL_PERIOD)):
            now = tip_depth()
            if set_point >= seat and now >= final - 0.001:
                break
            progress.append(now)
            stalled = len(progress) > STALL and now - progress[-STALL] < STALL_PROGRESS
            if stalled and now < final - 0.003 and felt["nudges"] < MAX_NUDGES:
                # hanging on the edge or wedged: the teacher sees where the tip is, backs
                # off a little and nudges it over the bore (a wiggle search by eye)
                aim[:] = aim + np.clip(-hole.local(peg_tip())[:2], -NUDGE, NUDGE)
                felt["nudges"] += 1
                progress.clear()
                set_point = now - BACK_OFF
                yield push_move(set_point, 0.1, down(PUSH_LIGHT), False)
                continue
            mouth = now < entry + ENTERED
            if mouth:
                v, ahead = v_slow, lead
            elif now > final - SLOW_ZONE or set_point > final - SLOW_ZONE:
                v, ahead = v_slow, NEAR_LEAD
            else:
                v, ahead = v_fast, lead
            set_point = min(set_point + v * speed * TEACHING_CONTROL_PERIOD, now + ahead, seat)
            force = down(PUSH_LIGHT) if mouth else light
            yield push_move(set_point, TEACHING_CONTROL_PERIOD, force, False)
        if bottom and tip_depth() > final - 0.002:  # press on the floor
            yield push_move(seat, press_times[0], down(push_force), True)
            yield push_move(seat, press_times[1], down(push_force), True)
        else:  # as deep as it goes: hold it there
            yield push_move(min(tip_depth(), final), press_times[1], light, False)
        # release: the force goes, the hand relaxes to where the peg is
        yield push_move(min(tip_depth(), final), release_time, np.zeros(3), False)
        out = tcp_at(aim, out_tip)
        yield Move(out, out_time, label="retreat", orientation=o)
        away = out + away_offset
        yield Move(away, away_time, label="retreat", hesitate=True, orientation=o)

    # measure the peg's tip in the simulator every sample
    tips: list[float] = []

    def measure(i: int, state: RobotState) -> None:
        tips.append(float(-hole.local(peg_tip())[2]))
        if on_sample is not None:
            on_sample(i, state)

    demo = teacher.guide(
        GeneratedMoves(head, tail),
        label="insert",
        tool=tool_name,
        environment=env,
        on_sample=measure,
        attributes={},
    )
    depths = np.array(tips)
    seg = [s for s in demo.segments if s.label == "insert"]
    depth_final = float(depths[seg[-1].end - 1]) if seg else 0.0
    searched = vias if felt["dropped_at_via"] < 0 else felt["dropped_at_via"]
    if search != "spiral":
        searched = 0
    return demo.replace(
        attributes={
            **demo.attributes,  # the teacher's: physics rate, sensor setup, style
            "family": f"insert:{variant}",
            "hole": shape,
            "chamfered": chamfered,
            "chamfer_width": chamfer[0],
            "chamfer_depth": chamfer[1],
            "search": search,
            "fit": fit,
            "approach_tilt": approach_tilt,
            "hole_tilt": hole_tilt,
            "hole_axis": axis.tolist(),
            "depth_reached": float(depths.max()),
            "depth_final": depth_final,
            "hole_depth": hole_depth,
            "hole_top_z": float(hole.origin[2]),
            "hole_centre": centre.tolist(),
            "hole_side": 2 * half,
            "clearance": clearance,
            "block_yaw": block_yaw,
            "offset": miss,
            "search_vias": searched,
            "search_strokes": felt["strokes"],
            "nudges": felt["nudges"],
            "search_force": f_search,
            "lean_force": lean,
            "push_force": push_force,
            "to_bottom": bool(bottom),
            "friction": mu,
            "speed": speed,
            "reach": peg.reach,
        }
    )


__all__ = ["BLOCKS", "ENVIRONMENTS", "FAMILIES", "TOOLS", "VARIANTS", "insert"]
