"""The adaptive box task of thesis 6.4 (Fig. 6.5, 6.6): explore the box staple by touch,
pick the box found, place it at a fixed spot on the table.

The example workcell's 2×2 box staple ``vw:box_staple`` has two columns (staples) along
world x, column 1 at x = −0.20 (places ``vw:p11`` bottom, ``vw:p12`` top) and column 2
at x = −0.10 (``vw:p21``, ``vw:p22``), at y = −0.35; a box (``vw:BoxDesign``) is a 6 cm
cube, level 1 spans z 0.76..0.82, level 2 0.82..0.88.

An *arrangement* (:data:`ARRANGEMENTS`) is written ``"c1c2"``, the number of boxes stacked
in column 1 and column 2 (0, 1 or 2): the thesis' demonstration A (boxes at p11, p21, p22)
is ``"12"``, demonstration B (one box at p11) is ``"10"``. :func:`arrange` sets the
scene's boxes (and its KB) to one.

The demonstration (:func:`box_staple_exploration`, Fig. 6.6): the person, gripper closed
and fingers down, comes down beside the staple on its column-2 side (+x) and moves slowly
along −x at the height of the bottom boxes' centres until the fingertips meet the side of
the first box there (column 2 if it holds a box, else column 1: the bottom row is where a
box is always found, 6.4.2; the fingertips tilted 20–25° towards the staple, see
:data:`TILT`), leans into it (a 10–14 N push held about half a second,
:data:`PUSH_FORCE`, :data:`PUSH_HOLD`: above the 5 N contact threshold of the segmentation
even after the 1 Hz low-pass of 6.2.2), retreats a little, lifts, moves over that column
and descends vertically until the fingers meet the top face of its top box (a second push), lifts a
little, opens the gripper, descends to the box's grasp (``vw:box_grasp_top``), closes,
lifts it clear along the departure path, carries it to :data:`PLACE_POSITION`, sets it
down, opens and retreats up.

The person's other hand steadies the touched column while it is tapped (a 0.1 kg box on
a friction-0.5 support would be shoved off its place by a 6 N tap): its boxes are static
from the start of the recording until the gripper is opened over them, then dynamic
again, so the top one can be picked.

Labels (the whole-task rule of :mod:`.tasks`): ``touch`` for each tap (force ramp-up,
hold, ramp-down; the slow exploration motion before it is ``move``, like the descent
before a ``press``), ``open_gripper`` / ``pick`` / ``place`` while the fingers move, and
``move`` for everything else. ``touch`` is no sequence-file label
(:data:`~fof_framework.demo.io.SEQUENCE_LABELS`): write these demonstrations with
``write_sequence(..., vocabulary=recording_labels())`` (``touch`` is a library skill).

Randomised per demonstration: the teacher's imperfections (speed, tremor, force drift,
sensor noise; :func:`~.scene.make_teacher`), the hand's yaw (±2°) and tilt, the contact
height of the horizontal touch (±8 mm about the bottom boxes' centres) and its lateral
offset (±5 mm), the stand-off beside the staple and the exploration speeds, the spot of
the vertical touch (±5 mm about the column's axis) and the hover height above it, both
tap forces and durations, the grasp (±1.5 mm), the placing (±2 mm about the place),
pauses.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as pb
from numpy.typing import ArrayLike, NDArray

from ...constants import TEACHING_CONTROL_PERIOD
from ...geometry import matrix_from_quaternion, quaternion_multiply
from ...robot import RobotState
from ..model import Demonstration
from .scene import DOWN, FINGERS, Scene, _parking, make_scene, make_teacher
from .skills import TaskFrame, _contact_move
from .storage_touch import tap_moves
from .tasks import (
    _contact,
    _grasp,
    _gripper_phases_end_when_still,
    _guide,
    _Script,
    _start,
    _yawed,
)
from .teacher import Move, Teacher

BOX_DESIGN = "vw:BoxDesign"
BOXES: tuple[str, ...] = ("vw:box_1", "vw:box_2", "vw:box_3", "vw:box_4")
"""The boxes: the workcell's three and a fourth (created when an arrangement needs it)."""

PLACES: dict[tuple[int, int], str] = {
    (1, 1): "vw:p11",
    (1, 2): "vw:p12",
    (2, 1): "vw:p21",
    (2, 2): "vw:p22",
}
"""Staple place by (column, row); row 1 is the bottom level."""

HOME: dict[str, str] = {
    "vw:p11": "vw:box_1",
    "vw:p21": "vw:box_2",
    "vw:p22": "vw:box_3",
    "vw:p12": "vw:box_4",
}
"""Which box :func:`arrange` prefers on a place (the initial KB's; box 4 on p12)."""

ARRANGEMENTS: tuple[str, ...] = ("10", "20", "01", "02", "11", "12", "21", "22")
"""Every physically possible non-empty arrangement, ``"c1c2"``: boxes per column."""

DEMO_A, DEMO_B = "12", "10"
"""The thesis' two demonstrations (6.4.2): boxes at p11, p21, p22; one box at p11."""

PLACE_POSITION = np.array([0.0, -0.28, 0.78])
"""Where the picked box is put down: its centre (world, m) on the table top.

Free: its 6 cm footprint (x −0.03..0.03, y −0.31..−0.25) keeps 2 cm from the staple
plate (x ≤ −0.05), 4 cm from the valve base (y ≤ −0.35, x ≥ 0.02), 8 cm from the fixture
(y ≥ −0.17) and 6 cm from the wooden form (x ≥ 0.11); the open fingers (y ±5 cm about
the box) clear them too. Reachable: 0.64 m horizontally from the robot base at
(−0.60, 0), inside the 0.42–0.66 m the workcell's graspable items lie at, and on the
robot's side of the valve, the carry from the staple never passes over anything."""

BOX_PARKING = 40
"""First parking slot (:func:`~.scene._parking`) of boxes an arrangement leaves out."""

EXPLORE_SPEED = (0.03, 0.05)
"""Speed of the horizontal exploration motion, m/s."""
DESCENT_SPEED = (0.02, 0.035)
"""Speed of the vertical exploration motion, m/s."""
STAND_OFF = (0.025, 0.04)
"""Distance of the hand from the first touched face when it comes down beside the
staple, m (the fingers then keep ≥ 1 cm from the valve base at x ≥ 0.02)."""

TILT = (np.radians(20.0), np.radians(25.0))
"""How far the person tilts the closed fingers towards the staple for the horizontal
touch, rad (about world y, fingertips leading): upright, the hand's body (its front
1.9 cm ahead of the TCP from 3.6 cm above it, where the fingers' front is 1.0–1.1 cm
ahead) would meet the top box of a stacked column before the fingertips meet the bottom
box; tilted by 20–25° the fingertips lead the hand by 8–11 mm (from the collision
meshes), and only they touch (checked on pybullet's contact points)."""

FINGERTIP = np.array([-0.0097, 0.0, 0.0067])
"""Where the closed fingertips meet the side face in the tilted horizontal touch, TCP
frame, m: on the rounded front bottom edge of the fingers (measured: pybullet's contact
points of the tap lie 11.5 mm ahead of and 2.2 mm below the TCP at a 20–25° tilt, the
same in every arrangement)."""

Z = np.array([0.0, 0.0, 1.0])
X = np.array([1.0, 0.0, 0.0])


# ---------------------------------------------------------------------------- arrangement


def columns(arrangement: str) -> tuple[int, int]:
    """Boxes in column 1 and column 2 of an arrangement.

    Raises:
        ValueError: not one of :data:`ARRANGEMENTS`.
    """
    if arrangement not in ARRANGEMENTS:
        raise ValueError(
            f"box arrangement {arrangement!r} is not supported (expected one of {ARRANGEMENTS})"
        )
    return int(arrangement[0]), int(arrangement[1])


def arrange(scene: Scene, arrangement: str) -> dict[str, str]:
    """Put the scene's boxes into ``arrangement`` (KB and simulation); return place → box.

    Every box is first taken off the staple: in the KB it moves to a parking pose beside
    the table (spatial parent ``fof:world``; its occupation ends), in the simulation it is
    parked there (static). Then each place the arrangement fills, bottom level first, gets
    its :data:`HOME` box when that one is in use (box 4 only when all four places are
    filled; it is created then, ``vw:box_4`` of ``vw:BoxDesign``), else the next unused
    box: in the KB it is placed on the place (``kb.place_on``: the place's placement and a
    new occupation), in the simulation it is made dynamic again at that pose, exactly on
    the box below. KB poses, spatial parents and occupations thus match the bodies.

    Raises:
        ValueError: an unknown arrangement.
    """
    kb = scene.kb
    places = filled_places(arrangement)
    if len(places) == 4 and not kb.exists(kb.iri(BOXES[3])):
        scene.add_artifact(BOXES[3], BOX_DESIGN, _parking(BOX_PARKING + 3), "fof:world")
    for slot, box in enumerate(BOXES):
        if kb.exists(kb.iri(box)):
            kb.set_pose(box, "fof:world", _parking(BOX_PARKING + slot))
            scene.park(box, BOX_PARKING + slot)
    assigned = assign_boxes(arrangement, BOXES[: max(3, len(places))])
    for p, box in assigned.items():  # bottom level first
        kb.place_on(box, p)
        scene.unpark(box, kb.world_pose(box))
    return assigned


def filled_places(arrangement: str) -> list[str]:
    """The places an arrangement fills, bottom level first.

    Raises:
        ValueError: an unknown arrangement.
    """
    counts = columns(arrangement)
    return [PLACES[c, r] for r in (1, 2) for c in (1, 2) if r <= counts[c - 1]]


def assign_boxes(arrangement: str, boxes: Sequence[str]) -> dict[str, str]:
    """Which of ``boxes`` goes on each filled place (bottom level first): its
    :data:`HOME` box when that one is among them, else the next unused one.

    Raises:
        ValueError: an unknown arrangement, or fewer boxes than filled places.
    """
    places = filled_places(arrangement)
    if len(boxes) < len(places):
        raise ValueError(f"arrangement {arrangement} needs {len(places)} boxes, got {len(boxes)}")
    assigned = {p: HOME[p] for p in places if HOME[p] in boxes}
    spare = [b for b in boxes if b not in assigned.values()]
    return {p: assigned[p] if p in assigned else spare.pop(0) for p in places}


# ---------------------------------------------------------------------------- the script


@dataclass(frozen=True)
class _Column:
    """The column the person explores: its boxes bottom first, its axis and top face."""

    index: int
    boxes: tuple[str, ...]
    x: float
    y: float
    side_x: float  # x of the bottom box's face towards +x
    centre_z: float  # z of the bottom box's centre
    top_z: float  # z of the top box's top face
    half: float  # half the box size along x


def _explored_column(scene: Scene, occupancy: dict[str, str]) -> _Column:
    """Column 2 if it holds a box, else column 1 (the first met coming along −x)."""
    kb = scene.kb
    index = 2 if PLACES[2, 1] in occupancy else 1
    boxes = tuple(occupancy[PLACES[index, r]] for r in (1, 2) if PLACES[index, r] in occupancy)
    half = 0.5 * np.asarray(kb.design(BOX_DESIGN).geometry.size, dtype=float)
    bottom = kb.world_pose(boxes[0]).position
    top = kb.world_pose(boxes[-1]).position
    return _Column(
        index,
        boxes,
        float(bottom[0]),
        float(bottom[1]),
        float(bottom[0] + half[0]),
        float(bottom[2]),
        float(top[2] + half[2]),
        float(half[0]),
    )


PUSH_FORCE = (10.0, 14.0)
"""Peak force of each touch on a box, N."""

PUSH_HOLD = (0.45, 0.7)
"""How long each touch holds its peak, s.

The thesis' pre-processing low-passes the wrench at 1 Hz before the 5 N threshold
(6.2.2) and averages it over the aligned demonstrations: a brief tap (storage_touch's
6–9 N for 0.1 s) filters down below the threshold, so the person here leans into each
box for about half a second, as in the thesis' experiment (Fig. 6.7)."""


def _tap(
    rng: np.random.Generator,
    contact: NDArray,
    normal: NDArray,
    orientation: NDArray,
    frame: TaskFrame,
) -> tuple[list[Move], float]:
    """A firm touch on a face: a smooth pulse of :data:`PUSH_FORCE` held
    :data:`PUSH_HOLD`, one move per control period, the set point 1 mm inside the face.
    Returns the moves and the peak force."""
    force = float(rng.uniform(*PUSH_FORCE))
    hold = round(float(rng.uniform(*PUSH_HOLD)) / TEACHING_CONTROL_PERIOD)
    moves = tap_moves(contact, normal, orientation, frame, force, 10, hold, 8)
    return moves, force


def _exploration(
    scene: Scene, rng: np.random.Generator, column: _Column, place: NDArray
) -> tuple[_Script, dict, int]:
    """The moves of one demonstration; returns the script, what was drawn and the index
    of the move at whose start the gripper opens over the column (the steadying ends)."""
    o = _yawed(DOWN, float(np.radians(rng.uniform(-2.0, 2.0))))
    s = _start(scene, rng, o)

    # 1. horizontal exploration along −x at the bottom boxes' centre height, a tap
    normal = X  # the touched side face looks back along the approach (+x)
    lateral = np.cross(Z, normal)
    height = float(rng.uniform(-0.008, 0.008))
    offset = float(rng.uniform(-0.005, 0.005))
    face = np.array([column.side_x, column.y + offset, column.centre_z + height])
    frame_h = TaskFrame(np.column_stack([lateral, Z, normal]), face)
    tilt = float(rng.uniform(*TILT))
    o_h = quaternion_multiply(np.array([0.0, np.sin(tilt / 2), 0.0, np.cos(tilt / 2)]), o)
    contact_h = face - matrix_from_quaternion(o_h) @ FINGERTIP
    # beside the staple on the column-2 side, whichever column is touched
    side_2 = float(scene.kb.world_pose(PLACES[2, 1]).position[0]) + column.half
    beside = contact_h + (side_2 - column.side_x + float(rng.uniform(*STAND_OFF))) * normal
    above = beside + float(rng.uniform(0.13, 0.17)) * Z
    s.to(above, float(rng.uniform(1.6, 2.1)), "move")
    s.to(beside, float(rng.uniform(0.9, 1.2)), "move", orientation=o_h)
    s.to(beside, float(rng.uniform(0.15, 0.3)), "move")
    explore = float(rng.uniform(*EXPLORE_SPEED))
    distance = float(beside[0] - contact_h[0])
    s.add(_contact_move(contact_h - 0.0015 * normal, distance / explore, np.zeros(3), "move",
                        o_h, frame_h, soft=True))  # fmt: skip
    tap_h, force_h = _tap(rng, contact_h, normal, o_h, frame_h)
    s.extend(tap_h)

    # 2. back a little, up, over the column, vertical exploration onto its top box, a tap
    back = contact_h + float(rng.uniform(0.02, 0.035)) * normal
    s.to(back, float(rng.uniform(0.4, 0.6)), "move")
    top = np.array([column.x, column.y, column.top_z]) + np.array(
        [*rng.uniform(-0.005, 0.005, 2), 0.0]
    )
    frame_v = TaskFrame(np.eye(3), top)
    contact_v = FINGERS.tcp_for_contact(top, o, Z)
    hover = contact_v + float(rng.uniform(0.03, 0.05)) * Z
    s.to(np.array([*back[:2], hover[2]]), float(rng.uniform(0.6, 0.8)), "move", orientation=o)
    s.to(hover, float(rng.uniform(0.8, 1.1)), "move")
    s.to(hover, float(rng.uniform(0.1, 0.25)), "move")
    descend = float(rng.uniform(*DESCENT_SPEED))
    s.add(_contact_move(contact_v - 0.0015 * Z, float(hover[2] - contact_v[2]) / descend,
                        np.zeros(3), "move", o, frame_v, soft=True))  # fmt: skip
    tap_v, force_v = _tap(rng, contact_v, Z, o, frame_v)
    s.extend(tap_v)

    # 3. a little up, open, down to the top box's grasp, close, lift it clear
    grasp = _grasp(scene, column.boxes[-1])
    s.to(grasp.approach[-1].position, float(rng.uniform(0.5, 0.7)), "move")
    s.pause()
    release = len(s.moves)
    s.grip(grasp.open_width, "open_gripper")
    at = grasp.tcp.position + np.array([*rng.uniform(-0.0015, 0.0015, 2), 0.0])
    s.to(at, float(rng.uniform(0.7, 0.9)), "move")
    s.to(at, float(rng.uniform(0.1, 0.2)), "move")
    s.grip(0.0, "pick")
    for w in grasp.departure:
        s.to(w.position + (at - grasp.tcp.position), float(rng.uniform(0.5, 0.7)), "move")

    # 4. carried to the place, set down, released, the hand away upwards
    reach = float(grasp.tcp.position[2] - scene.kb.world_pose(column.boxes[-1]).position[2])
    spot = np.asarray(place, dtype=float) + np.array([*rng.uniform(-0.002, 0.002, 2), 0.0])
    on_table = spot + reach * Z
    s.to(on_table + float(rng.uniform(0.07, 0.1)) * Z, float(rng.uniform(1.5, 1.9)), "move")
    s.pause()
    s.to(on_table + 0.01 * Z, float(rng.uniform(0.6, 0.8)), "move")
    s.add(_contact(on_table - 0.0015 * Z, float(rng.uniform(1.2, 1.5)), 0.0, "move", o,
                   soft=True))  # fmt: skip
    s.add(_contact(on_table, float(rng.uniform(0.15, 0.25)), 0.0, "move", o))
    s.grip(grasp.open_width, "place")
    s.to(s.position + float(rng.uniform(0.05, 0.08)) * Z, float(rng.uniform(0.6, 0.8)), "move")
    s.to(s.position + float(rng.uniform(0.05, 0.1)) * Z, float(rng.uniform(0.6, 0.9)), "move")
    info = {
        "touched_column": column.index,
        "touched_artifact": column.boxes[0],
        "picked_artifact": column.boxes[-1],
        "touch_forces": [force_h, force_v],
        "tilt": tilt,
        "side_face_x": column.side_x,
        "top_face_z": column.top_z,
        "place": [float(v) for v in place],
    }
    return s, info, release


def _move_starts(teacher: Teacher, moves: Sequence[Move]) -> list[int]:
    """The sample in whose hook each move's gripper command is issued, the schedule of
    :func:`~.tasks._guide` (a move of nominal ``d`` lasts ``max(1, round(d / speed / dt))``
    samples; sample 0 is the state before the first command)."""
    starts, first = [], 1
    for move in moves:
        starts.append(first - 1)
        first += max(1, round(teacher.human.duration(move.duration) / teacher.robot.dt))
    return starts


def box_staple_exploration(
    scene: Scene,
    rng: np.random.Generator,
    *,
    arrangement: str = DEMO_A,
    place: ArrayLike = PLACE_POSITION,
    on_sample: Callable[[int, RobotState], None] | None = None,
) -> Demonstration:
    """One demonstration of the adaptive box task (thesis Fig. 6.6) in ``arrangement``.

    The scene is arranged first (:func:`arrange`). While the demonstration is recorded
    the KB is not updated (the carried box is not attached to the gripper in the KB);
    afterwards it follows the simulation: the picked box's pose is set to where it came
    to rest (spatial parent ``vw:table``, its occupation of the staple place ended). The
    other boxes keep their KB poses (a tap moves them by less than 0.1 mm).

    Args:
        place: where the box is put down, its centre (world, m).
        on_sample: called as ``on_sample(i, state)`` after sample ``i`` is read.

    Returns:
        A demonstration labelled ``box_staple`` with per-sample labels (see the module
        docstring) and the attributes ``task``, ``arrangement``, ``touched_column`` (1 or
        2), ``touched_artifact`` (the bottom box of that column), ``picked_artifact`` (its
        top box), ``touch_forces`` (the two taps' peaks, N), ``side_face_x`` and
        ``top_face_z`` (the touched faces, m), ``place`` and the teacher's draws.

    Raises:
        ValueError: an unknown arrangement.
    """
    occupancy = arrange(scene, arrangement)
    column = _explored_column(scene, occupancy)
    script, info, release = _exploration(scene, rng, column, np.asarray(place, dtype=float))
    kb, client = scene.kb, scene.world.client
    bodies = [scene.body(b) for b in column.boxes]
    dynamics = [pb.getDynamicsInfo(b, -1, physicsClientId=client) for b in bodies]

    def steady(on: bool) -> None:
        for body, info_ in zip(bodies, dynamics, strict=True):
            mass, inertia = (0.0, None) if on else (float(info_[0]), info_[2])
            extra = {} if inertia is None else {"localInertiaDiagonal": inertia}
            pb.changeDynamics(body, -1, mass=mass, physicsClientId=client, **extra)

    teacher = make_teacher(scene, rng)
    release_at = _move_starts(teacher, script.moves)[release]

    def hook(i: int, state: RobotState) -> None:
        if i == release_at:  # the other hand lets go of the column as the gripper opens
            steady(False)
        if on_sample is not None:
            on_sample(i, state)

    attributes = {
        "task": "box_staple",
        "arrangement": arrangement,
        "speed": teacher.human.speed,
        **info,
    }
    steady(True)
    try:
        demo = _guide(teacher, script, attributes=attributes, on_sample=hook)
    finally:
        steady(False)
    picked = column.boxes[-1]
    resting = kb.world_pose("vw:table").inverse() @ scene.world.pose_of(picked)
    kb.set_pose(picked, "vw:table", resting)
    return demo.replace(
        label="box_staple",
        tool="gripper",
        environment="variable_workstation",
        labels=_gripper_phases_end_when_still(demo),
    )


def exploration_demonstrations(
    arrangements: Sequence[str] = (DEMO_A, DEMO_B), seed: int = 0, *, teacher: str = "default"
) -> list[Demonstration]:
    """One :func:`box_staple_exploration` per arrangement, each in a fresh scene; demo
    ``i`` draws from ``SeedSequence([seed, i])``. Default: the thesis' demonstrations A
    (``"12"``) and B (``"10"``). ``teacher``: the teaching style
    (:data:`~.scene.TEACHER_STYLES`)."""
    for arrangement in arrangements:
        columns(arrangement)  # fail before any simulation
    demos = []
    for i, arrangement in enumerate(arrangements):
        rng = np.random.default_rng(np.random.SeedSequence([seed, i]))
        with make_scene(teacher=teacher) as scene:
            demo = box_staple_exploration(scene, rng, arrangement=arrangement)
        attributes = {**demo.attributes, "seed": seed, "index": i}
        attributes["hash"] = f"teaching-sim:box_staple:{arrangement}:{seed}:{i}"
        demos.append(
            demo.replace(name=f"box_staple/{arrangement}/{seed}/{i}", attributes=attributes)
        )
    return demos


__all__ = [
    "ARRANGEMENTS",
    "BOXES",
    "DEMO_A",
    "DEMO_B",
    "PLACES",
    "PLACE_POSITION",
    "arrange",
    "assign_boxes",
    "box_staple_exploration",
    "columns",
    "exploration_demonstrations",
    "filled_places",
]
