"""Teaching the conditional tasks of sequential batch programming (thesis 7.2.5).

Section 7.2 learns a *solution pool* from a batch of unlabelled demonstrations: the
demonstrations are clustered (7.2.2), each cluster becomes a GMM/GMR trajectory over the
15-D state ``[p, q, f, τ, g, h]`` (7.2.3), and at run time a Mahalanobis monitor switches
to the closest alternative when the state leaves the current solution's bounds (7.2.4).
This module is the teaching side of the three experiments of 7.2.5, in the workcell
``ontology/workcells/sbp_workstation.ttl`` (:func:`sbp_workcell`):

* **monitoring, peg-in-hole** (Fig. 7.6): :func:`peg_insert_demonstrations` — the person
  picks the peg from its stand, carries it over the hole block, lines it up by eye (the
  bore has 1 mm radial clearance), lets it slide down the bore to the bottom with a light
  push (a few newtons), releases it and retreats. ``obstacle=True`` runs the same motion
  with the obstacle standing in the bore (Fig. 7.6d): the peg stops 2 cm short and the
  push set point, which goes on to the bore bottom, presses it onto the obstacle (the
  undetected failure of Fig. 7.8).
* **weight-based sorting** (Fig. 7.10): :func:`carton_demonstrations` — pick the carton
  at the pick location, lift it (the wrist sensor feels its weight, 0.85 kg full, 0.15 kg
  empty: 6.9 N apart), a short hold, carry it to the box of its kind (full: the left box,
  ``sbp:full_bin``; empty: the right box, ``sbp:empty_bin``), set it down, release,
  retreat. Both kinds share the start, the pick and the lift, so that a robot replaying
  the ``full_carton`` solution with an empty carton deviates only in force during the
  lift (Fig. 7.12).
* **switching with multiple alternatives** (Fig. 7.13): :func:`alternatives_demonstrations`
  — the same with an empty box (0.15 kg), a full box (0.85 kg, both the carton designs)
  and the profile (0.70 kg, lying flat: its grasp is 0.12 m lower than a box's, so a box
  solution closes the gripper on air over it, Fig. 7.15) at the same pick location, each
  delivered to its own target (the two boxes, the profile tray).

:func:`arrange_sbp_world` sets a KB up for one execution run (which object is at the pick
location, the obstacle in the hole or not, small position and mass noise), through the
KB's world-update API, and :func:`apply_sbp_masses` gives the simulation the drawn masses
(the KB has no per-artifact mass; see :class:`SbpArrangement`).

The wrist sensor: the thesis' force-torque sensor is tared for the gripper only, so a held
object's weight is measured (that is how full and empty cartons differ). The simulator's
:class:`~fof_framework.sim.panda.PybulletRobot` reports a payload-compensated wrench by
construction (a grasped body's weight and inertia never enter it); the scenes here use
:class:`PayloadSensingRobot`, which adds the held body's gravity and inertia, m (a − g),
at its centre of mass to the contact wrench. A held object then reads f_z = +m g in the
tool-on-environment convention of :mod:`fof_framework.demo.model` (the hand holds it up;
set down on a surface, the surface's reaction cancels it). An execution run must use the
same sensor to compare with these demonstrations.

Person variation (per demonstration, all from ``SeedSequence([seed, i])``): the teaching
style's speed, tremor, force drift, sensor setup and teaching-mode stiffness
(:func:`~.scene.make_teacher`), the start pose, the hand's yaw (±2°), the grasp spot
(±1.5 mm), the lift and carry heights (±2 cm), how long the person holds the lifted
object (0.3–0.6 s), the set-down spot (±3 mm), the retreat, pauses; for the peg the
visual line-up error (σ 0.15 mm), the push force (1.5–2.5 N) and the descent speed.

Labels per sample (the whole-task rule of :mod:`.tasks`): ``open_gripper`` / ``pick`` /
``place`` while the fingers move, ``peg_in_hole`` from the start of the slide down the
bore to the relaxation of the push, ``move`` for everything else. The demonstration's
``label`` is the thesis' solution name (``peg_insert``, ``full_carton``,
``empty_carton``, ``empty_box``, ``full_box``, ``profile``), also in ``attributes["kind"]``
— ground truth for checking a clustering, never needed by the learning.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from ...constants import HOLDING, TEACHING_CONTROL_PERIOD, TEACHING_TIME_STEP
from ...geometry import Pose
from ...kb import KnowledgeBase
from ...resources import ontology_dir
from ...robot import RobotState
from ...sim.panda import PybulletRobot
from ...sim.world import SimWorld
from ..model import Demonstration
from .scene import TEACHER_STYLES, Scene, make_teacher, start
from .tasks import (
    GRIPPER_SPEED,
    _contact,
    _Grasp,
    _grasp,
    _gripper_phases_end_when_still,
    _Script,
    _yawed,
)
from .teacher import Move, Teacher

# ---------------------------------------------------------------------------- the workcell

ENVIRONMENT = "sbp_workstation"
"""``Demonstration.environment`` of the demonstrations here."""

PEG = "sbp:peg"
OBSTACLE = "sbp:obstacle"
HOLE_BLOCK = "sbp:hole_block"
HOLE_PLACE = "sbp:hole_place"
"""Place on the bore bottom: the inserted peg, or the obstacle in the hole (Fig. 7.6d)."""
PEG_STAND_PLACE = "sbp:peg_stand_place"
OBSTACLE_TRAY_PLACE = "sbp:obstacle_tray_place"
PICK_PLACE = "sbp:pick_place"
"""The fixed pick location of the sorting experiments (Fig. 7.10a, 7.13)."""
FULL_BIN_PLACE = "sbp:full_bin_place"
EMPTY_BIN_PLACE = "sbp:empty_bin_place"
PROFILE_PLACE = "sbp:profile_place"
SUPPLY_PLACES = ("sbp:supply_1", "sbp:supply_2", "sbp:supply_3")

FULL_CARTON, EMPTY_CARTON, PROFILE = "sbp:full_carton", "sbp:empty_carton", "sbp:profile"
DESIGNS: dict[str, str] = {
    FULL_CARTON: "sbp:FullCartonDesign",
    EMPTY_CARTON: "sbp:EmptyCartonDesign",
    PROFILE: "sbp:ProfileDesign",
    PEG: "sbp:PegDesign",
    OBSTACLE: "sbp:ObstacleDesign",
}
"""Design of each movable artifact (masses 0.85, 0.15, 0.70, 0.1, 0.02 kg)."""

SUPPLY: dict[str, str] = {
    EMPTY_CARTON: "sbp:supply_1",
    PROFILE: "sbp:supply_2",
    FULL_CARTON: "sbp:supply_3",
}
"""Where each pick-location object waits while another one is at the pick location."""

OBJECT: dict[str, str] = {
    "full_carton": FULL_CARTON,
    "empty_carton": EMPTY_CARTON,
    "full_box": FULL_CARTON,
    "empty_box": EMPTY_CARTON,
    "profile": PROFILE,
}
"""The artifact at the pick location for each solution (the boxes of Fig. 7.13 are the
carton designs: same geometry, different mass)."""

TARGET: dict[str, str] = {
    "full_carton": FULL_BIN_PLACE,
    "empty_carton": EMPTY_BIN_PLACE,
    "full_box": FULL_BIN_PLACE,
    "empty_box": EMPTY_BIN_PLACE,
    "profile": PROFILE_PLACE,
}
"""Where each solution delivers its object (full: left box, empty: right box)."""

CARTON_KINDS: tuple[str, ...] = ("full", "empty")
"""Kinds of :func:`carton_demonstrations` (solutions ``full_carton``, ``empty_carton``)."""
ALTERNATIVE_KINDS: tuple[str, ...] = ("empty_box", "full_box", "profile")
"""Kinds of :func:`alternatives_demonstrations` (thesis Fig. 7.13, S = 3)."""
DEFAULT_CARTONS: tuple[str, ...] = ("full", "empty", "full", "empty", "full", "empty")
"""Three demonstrations of each kind (thesis 7.2.5: "three demonstrations each")."""
DEFAULT_ALTERNATIVES: tuple[str, ...] = (
    "full_box", "profile", "empty_box", "empty_box", "full_box",
    "profile", "profile", "empty_box", "full_box",
)  # fmt: skip
"""Nine demonstrations, three per solution, in a fixed random arrival order (Fig. 7.13)."""

CASES: tuple[str, ...] = (
    "peg", "full", "empty", "full_carton", "empty_carton", "full_box", "empty_box", "profile",
)  # fmt: skip
"""World cases of :func:`arrange_sbp_world`: the peg-in-hole world (nothing at the pick
location) or the object at the pick location."""

OBSTACLE_HEIGHT = 0.02
"""Height of the obstacle, m (``sbp:ObstacleDesign``): it stops the peg that much short."""
BORE_DEPTH = 0.03
"""Depth of the hole block's bore below its top face, m."""

_CARTON_KIND = {"full": "full_carton", "empty": "empty_carton"}


def sbp_workcell() -> Path:
    """The workcell file of the 7.2.5 experiments (``ontology/workcells/sbp_workstation.ttl``)."""
    return ontology_dir() / "workcells" / "sbp_workstation.ttl"


# ---------------------------------------------------------------------------- the sensor


def PayloadSensingRobot(  # noqa: N802 (a robot factory, used like a class)
    world: SimWorld,
    dt: float = 4e-3,
    tcp_offset: float = 0.1034,
    *,
    sense_payload: bool = True,
    couple_fingers: bool = True,
) -> PybulletRobot:
    """The simulated Panda of the teaching scenes of 7.2.5: its wrist sensor feels what
    the hand holds (tared with the empty gripper, f_z = +m g at rest), the person carries
    the weight (the controller compensates it) and the fingers are coupled like the real
    hand's (:class:`~fof_framework.sim.panda.PybulletRobot`'s options)."""
    return PybulletRobot(
        world,
        dt,
        tcp_offset,
        payload_sensed=sense_payload,
        payload_compensated=True,
        couple_fingers=couple_fingers,
    )


# ---------------------------------------------------------------------------- the scene


def make_sbp_scene(*, teacher: str = "default", time_step: float = TEACHING_TIME_STEP) -> Scene:
    """The 7.2.5 workcell as a teaching :class:`~.scene.Scene` (pybullet DIRECT), the
    robot a :class:`PayloadSensingRobot` at 50 Hz control.

    Args:
        teacher: the teaching style (:data:`~.scene.TEACHER_STYLES`).
        time_step: physics step, s (a divisor of the 20 ms control period).

    Raises:
        ValueError: an unknown teaching style.
    """
    if teacher not in TEACHER_STYLES:
        raise ValueError(f"unknown teaching style {teacher!r} (one of {', '.join(TEACHER_STYLES)})")
    kb = KnowledgeBase()
    kb.load(sbp_workcell())
    world = SimWorld(kb, time_step=time_step)
    try:
        robot = PayloadSensingRobot(world, dt=TEACHING_CONTROL_PERIOD)
    except Exception:
        world.close()
        raise
    table = kb.design("sbp:TableDesign").geometry.half_height()
    surface_z = {"table": float(kb.world_pose("sbp:table").position[2]) + table}
    return Scene(kb, world, robot, surface_z=surface_z, teacher_style=teacher)


# ---------------------------------------------------------------------------- the world


@dataclass(frozen=True)
class SbpArrangement:
    """What :func:`arrange_sbp_world` set up.

    Attributes:
        case: the normalised case (``"peg"`` or a solution name of :data:`OBJECT`).
        picked: the artifact at the pick location (``None`` in the peg case).
        obstacle: whether the obstacle stands in the hole.
        offset: the horizontal shift (x, y) of the object at the pick location (of the
            peg on its stand in the peg case) from its place, m.
        masses: artifact → mass for the simulation, kg (the design masses, or the drawn
            ones): the KB keeps the design masses, :func:`apply_sbp_masses` sets these.
    """

    case: str
    picked: str | None
    obstacle: bool
    offset: tuple[float, float]
    masses: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {
            "case": self.case,
            "picked": self.picked,
            "obstacle": self.obstacle,
            "offset": list(self.offset),
            "masses": dict(self.masses),
        }


def _case(case: str) -> str:
    if case not in CASES:
        raise ValueError(f"unknown case {case!r} (expected one of {', '.join(CASES)})")
    return _CARTON_KIND.get(case, case)


def arrange_sbp_world(
    kb: KnowledgeBase,
    case: str,
    rng: np.random.Generator | None = None,
    *,
    obstacle: bool = False,
    mass_spread: float = 0.10,
    position_spread: float = 0.003,
    peg_spread: float = 0.0005,
) -> SbpArrangement:
    """Set the KB's world up for one run of a 7.2.5 experiment; return what was set.

    Every movable object first goes home: the peg onto its stand, the obstacle onto its
    tray (or into the hole with ``obstacle``), the cartons and the profile onto their
    supply places (:data:`SUPPLY`). Then the case's object goes onto the pick location:
    the full or the empty carton (``"full"`` / ``"full_carton"`` / ``"full_box"``, …),
    the profile, or nothing (``"peg"``). Only the world-update API is used (``set_pose``
    off the places, then ``place_on``), so the KB stays SHACL-valid: poses, spatial
    parents and occupations agree.

    With ``rng``: the object at the pick location is shifted horizontally on its place by
    up to ``position_spread`` (the peg on its stand by ``peg_spread``: with 1 mm radial
    clearance a learned insertion replays its line-up, and a peg held off-centre by more
    than that misses the bore) and its mass (the peg's in the peg case) is drawn within
    ±``mass_spread`` of the design's. The KB has no per-artifact mass (mass is a design
    property): the drawn masses are returned in :attr:`SbpArrangement.masses` for
    :func:`apply_sbp_masses` to put into the simulation once it is built.

    Args:
        kb: a KB holding the workcell (:func:`sbp_workcell`), in any arrangement.
        case: one of :data:`CASES`.
        obstacle: put the obstacle into the hole (Fig. 7.6d); with any case.

    Raises:
        ValueError: an unknown case or a negative spread.
    """
    kind = _case(case)
    if min(mass_spread, position_spread, peg_spread) < 0.0:
        raise ValueError("spreads must be >= 0")
    # 1. everything off its place (ends the occupations), 2. everything home
    movable = [PEG, OBSTACLE, FULL_CARTON, EMPTY_CARTON, PROFILE]
    for k, artifact in enumerate(movable):
        kb.set_pose(artifact, "fof:world", Pose.from_xyz_quat([2.0 + 0.2 * k, 2.0, 0.5]))
    kb.place_on(PEG, PEG_STAND_PLACE)
    kb.place_on(OBSTACLE, HOLE_PLACE if obstacle else OBSTACLE_TRAY_PLACE)
    picked = None if kind == "peg" else OBJECT[kind]
    for artifact, home in SUPPLY.items():
        kb.place_on(artifact, PICK_PLACE if artifact == picked else home)
    moved = PEG if picked is None else picked
    masses = {a: float(kb.design(DESIGNS[a]).mass) for a in movable}
    offset = np.zeros(2)
    if rng is not None:
        spread = peg_spread if picked is None else position_spread
        offset = rng.uniform(-spread, spread, size=2)
        parent, local = kb.local_pose(moved)
        kb.set_pose(
            moved, parent, Pose(local.position + np.array([*offset, 0.0]), local.quaternion)
        )
        masses[moved] *= float(rng.uniform(1.0 - mass_spread, 1.0 + mass_spread))
    return SbpArrangement(
        kind, picked, bool(obstacle), (float(offset[0]), float(offset[1])), masses
    )


def apply_sbp_masses(world: SimWorld, arrangement: SbpArrangement) -> None:
    """Give the simulation's bodies the arrangement's masses (the inertia scaled with the
    mass); call after the world is built from the arranged KB and before anything is
    grasped (a grasp reads the held mass when it is made).

    An obstacle in the hole is jammed there (made static): pushed by the peg with 20 N
    and more, the small free body otherwise tunnels through the bore's thin mesh wall in
    a third of the runs, which no real hole allows."""
    c = world.client
    if arrangement.obstacle:
        pb.changeDynamics(world.body_of(OBSTACLE), -1, mass=0.0, physicsClientId=c)
    for artifact, mass in arrangement.masses.items():
        if arrangement.obstacle and artifact == OBSTACLE:
            continue
        body = world.body_of(artifact)
        info = pb.getDynamicsInfo(body, -1, physicsClientId=c)
        current = float(info[0])
        if current <= 0.0 or abs(current - mass) < 1e-12:
            continue
        inertia = [float(i) * mass / current for i in info[2]]
        pb.changeDynamics(body, -1, mass=mass, localInertiaDiagonal=inertia, physicsClientId=c)


# ---------------------------------------------------------------------------- recording

_Command = tuple[float, float] | None
"""A gripper command issued when a move starts: (normalised width, force), or none."""


class _LiveMoves:
    """The moves :meth:`Teacher.guide` executes: a fixed head, then a tail generated
    while it runs (each tail move computed after the previous one was executed, from the
    simulation: what the person sees). The gripper button of a move is pressed right
    before the move's first command, as :func:`~.tasks._guide` does."""

    def __init__(
        self,
        robot: PybulletRobot,
        head: _Script,
        tail: Callable[[], Iterator[tuple[Move, _Command]]] | None = None,
    ) -> None:
        self.robot, self.head, self.tail = robot, head, tail

    def __bool__(self) -> bool:
        return True

    def __getitem__(self, index: int) -> Move:
        if index != 0:
            raise IndexError("only the first move is known in advance")
        return self.head.moves[0]

    def _press(self, command: _Command) -> None:
        if command is not None:
            self.robot.command_gripper(command[0], GRIPPER_SPEED, command[1])

    def __iter__(self) -> Iterator[Move]:
        for j, move in enumerate(self.head.moves):
            self._press(self.head.gripper.get(j))
            yield replace(move, hesitate=False)
        if self.tail is not None:
            for move, command in self.tail():
                self._press(command)
                yield replace(move, hesitate=False)


def _new_moves(s: _Script, done: int) -> Iterator[tuple[Move, _Command]]:
    """The moves of ``s`` from index ``done`` on, with their gripper commands."""
    for j in range(done, len(s.moves)):
        yield s.moves[j], s.gripper.get(j)


def _start(scene: Scene, rng: np.random.Generator, o: NDArray) -> _Script:
    """The robot at a random start above the table (gripper closed, at rest), every body
    at its KB pose (:func:`~.tasks._start` without the example workcell's props)."""
    tcp = np.array([rng.uniform(-0.35, -0.25), rng.uniform(-0.05, 0.05), rng.uniform(1.0, 1.08)])
    scene.robot.command_gripper(0.0)
    start(scene, tcp, o)
    scene.world.sync_from_kb()
    return _Script(rng, tcp, o, [], {}, [], width=0.0)


def _pick(s: _Script, grasp: _Grasp, o: NDArray) -> NDArray:
    """Over the object, open, down its approach path to the grasp (±1.5 mm), close, up
    its departure path; returns the offset of the grasp spot from the nominal one."""
    rng = s.rng
    spot = np.array([*rng.uniform(-0.0015, 0.0015, 2), 0.0])
    s.to(grasp.approach[0].position + spot, float(rng.uniform(1.6, 2.2)), "move", orientation=o)
    s.pause()
    s.grip(grasp.open_width, "open_gripper")
    for w in grasp.approach[1:]:
        s.to(w.position + spot, float(rng.uniform(0.6, 0.8)), "move")
    s.to(grasp.tcp.position + spot, float(rng.uniform(0.7, 0.9)), "move")
    s.to(grasp.tcp.position + spot, float(rng.uniform(0.1, 0.2)), "move")
    s.grip(0.0, "pick")
    for w in grasp.departure:
        s.to(w.position + spot, float(rng.uniform(0.5, 0.7)), "move")
    return spot


def _record(
    scene: Scene,
    rng: np.random.Generator,
    moves: _LiveMoves,
    label: str,
    attributes: dict[str, Any],
    on_sample: Callable[[int, RobotState], None] | None,
) -> Demonstration:
    teacher: Teacher = make_teacher(scene, rng)
    attributes = {**attributes, "kind": label, "speed": teacher.human.speed}
    demo = teacher.guide(moves, attributes=attributes, on_sample=on_sample)
    return demo.replace(
        label=label,
        tool="gripper",
        environment=ENVIRONMENT,
        labels=_gripper_phases_end_when_still(demo),
    )


# ---------------------------------------------------------------------------- peg in hole

PUSH_FORCE = (1.5, 2.5)
"""Overlay of the light push down the bore, N (thesis 7.2.5: "only small external forces
were expected between the peg and hole")."""
INSERT_STIFFNESS = np.array([500.0, 500.0, 800.0, 60.0, 60.0, 60.0])
"""Teaching-mode impedance while the peg goes down the bore: soft sideways (the bore
guides the peg), moderately soft along it."""
INSERT_DAMPING = np.array([60.0, 60.0, 80.0, 0.8, 0.8, 0.8])
LINE_UP_ERROR = 0.00015
"""σ of the person's visual line-up of the peg over the bore, m (per axis)."""
LOOK = 10
"""Samples (0.2 s) over which the person sees where the peg's tip hangs before lining it
up (a person does not judge from one glimpse of a swinging hand)."""
ENTERED = 0.0015
"""Depth of the tip below the block's top face from which the peg is in the bore, m."""
SEARCH_STEP = (0.0003, 0.0005)
"""Growth of the radius per move of the small spiral the person feels along when the
peg sits on the rim (starting at one step), m."""
MAX_SEARCH = 10
"""Most search moves before the person pushes on regardless."""
SEARCH_FORCE = 1.0
"""Push while feeling along the rim, N (light, so that the peg slides over it)."""
SEARCH_STIFFNESS = np.array([1500.0, 1500.0, 800.0, 60.0, 60.0, 60.0])
"""Impedance of the search: firm sideways (the peg follows the hand over the rim)."""
SEARCH_DAMPING = np.array([120.0, 120.0, 80.0, 0.8, 0.8, 0.8])
BORE_RADIUS = 0.0165
"""Radius of the hole block's bore, m (``sbp:HoleBlockDesign``)."""
Z = np.array([0.0, 0.0, 1.0])


@dataclass
class _PegWatch:
    """What the simulation shows of the peg while it is inserted (the person's eyes and
    the recorded depth)."""

    client: int
    body: int
    half_height: float
    centre: NDArray
    top: float
    tips: list[NDArray] = field(default_factory=list)
    deepest: float = 0.0

    def tip(self) -> NDArray:
        return _peg_tip(self.client, self.body, self.half_height)

    def depth(self) -> float | None:
        """Depth of the tip below the block's top face, m (``None``: not over the bore)."""
        tip = self.tip()
        if float(np.linalg.norm(tip[:2] - self.centre)) > BORE_RADIUS:
            return None
        return self.top - float(tip[2])

    def sample(self, held: bool) -> None:
        self.tips.append(self.tip())
        del self.tips[:-LOOK]
        d = self.depth() if held else None
        if d is not None:
            self.deepest = max(self.deepest, d)


def peg_insert_demonstration(
    scene: Scene,
    rng: np.random.Generator,
    *,
    obstacle: bool = False,
    on_sample: Callable[[int, RobotState], None] | None = None,
) -> Demonstration:
    """One demonstration of the peg-in-hole task of thesis 7.2.5 (Fig. 7.6).

    The world is arranged first (:func:`arrange_sbp_world`, case ``"peg"``, the
    obstacle in the hole with ``obstacle``; no noise). The person picks the peg from its
    stand, carries it over the hole block (tip 4–7 cm above the block), comes down to
    4–6 mm above the mouth and looks: the peg is lined up with the bore from where its
    tip was seen over the last :data:`LOOK` samples (σ :data:`LINE_UP_ERROR`). The peg
    goes into the mouth (soft sideways, :data:`INSERT_STIFFNESS`); if it sits on the rim
    (the tremor of a shaky hand can be as large as the 1 mm clearance) the person feels
    along a small spiral until it drops in (:data:`SEARCH_STEP`, at most
    :data:`MAX_SEARCH` moves). It then slides down the bore to a set point 1.5 mm below
    the bore bottom with a light push (:data:`PUSH_FORCE`), the last 4.5 mm slowly;
    the person holds, relaxes, opens the gripper and retreats upwards. The motion does
    not depend on the obstacle: with it the peg stops 2 cm short and the set point
    presses it onto the obstacle (the undetected failure of Fig. 7.8).

    Returns:
        A demonstration labelled ``peg_insert`` with the attributes ``task``
        (``"sbp_peg_insert"``), ``obstacle``, ``depth_reached`` (the deepest the peg's
        tip got below the block's top face while the peg was held, m), ``depth_final``
        (at the end of the push; ``None`` if the tip was not over the bore),
        ``push_force`` (N), ``line_up`` (the correction made, m), ``search_moves`` and
        the teacher's draws.
    """
    arrange_sbp_world(scene.kb, "peg", obstacle=obstacle)
    kb = scene.kb
    grasp = _grasp(scene, PEG)
    o = _yawed(grasp.tcp.quaternion, float(np.radians(rng.uniform(-2.0, 2.0))))
    s = _start(scene, rng, o)
    _pick(s, grasp, o)

    bore = kb.world_pose(HOLE_PLACE).position  # on the bore bottom, on its axis
    top = float(bore[2]) + BORE_DEPTH
    reach = grasp.reach  # TCP above the peg's tip
    centre = np.asarray(bore[:2], dtype=float)
    above = np.array([*centre, top + reach + float(rng.uniform(0.04, 0.07))])
    s.to(np.array([*s.position[:2], above[2]]), float(rng.uniform(0.4, 0.6)), "move")
    s.to(above, float(rng.uniform(1.3, 1.7)), "move")
    s.pause()
    hover = np.array([*centre, top + reach + float(rng.uniform(0.004, 0.006))])
    s.to(hover, float(rng.uniform(0.8, 1.0)), "move")
    s.to(hover, float(rng.uniform(0.5, 0.8)), "move")  # the person looks

    watch = _PegWatch(
        scene.world.client, scene.body(PEG), kb.design(DESIGNS[PEG]).geometry.half_height(),
        centre, top,
    )  # fmt: skip
    push = float(rng.uniform(*PUSH_FORCE))
    down = np.array([0.0, 0.0, -push])
    info: dict[str, Any] = {"push_force": push, "search_moves": 0}

    def insert(target: NDArray, duration: float, force: NDArray = down) -> Move:
        return Move(target, duration, force, INSERT_STIFFNESS, label="peg_in_hole",
                    damping=INSERT_DAMPING, orientation=o, regulate=False)  # fmt: skip

    def feel(target: NDArray, duration: float) -> Move:
        return Move(target, duration, np.array([0.0, 0.0, -SEARCH_FORCE]), SEARCH_STIFFNESS,
                    label="peg_in_hole", damping=SEARCH_DAMPING, orientation=o,
                    regulate=False)  # fmt: skip

    def tail() -> Iterator[tuple[Move, _Command]]:
        # line up: where the tip was seen against the bore's axis
        seen = np.mean(watch.tips, axis=0)[:2] + rng.normal(0.0, LINE_UP_ERROR, 2)
        correction = centre - seen
        info["line_up"] = [float(v) for v in correction]
        lined = hover + np.array([*correction, 0.0])
        done = len(s.moves)
        s.to(lined, float(rng.uniform(0.5, 0.7)), "move")
        s.to(lined, float(rng.uniform(0.3, 0.45)), "move")
        mouth = np.array([*lined[:2], top + reach - 0.003])
        s.add(insert(mouth, float(rng.uniform(0.7, 0.9))))
        yield from _new_moves(s, done)
        # on the rim? feel along a small spiral until the peg drops in
        step = float(rng.uniform(*SEARCH_STEP))
        phase, turn = float(rng.uniform(0.0, 2 * np.pi)), float(rng.choice([-1.0, 1.0]))
        for k in range(MAX_SEARCH):
            d = watch.depth()
            if d is not None and d > ENTERED:
                break
            angle = phase + turn * k * np.pi / 3
            spot = mouth + (k + 1) * step * np.array([np.cos(angle), np.sin(angle), 0.0])
            info["search_moves"] = k + 1
            s.add(feel(spot, float(rng.uniform(0.25, 0.35))))
            yield s.moves[-1], None
        done = len(s.moves)
        bottom = np.array([*s.position[:2], float(bore[2]) + reach - 0.0015])
        s.add(insert(bottom + 0.003 * Z, float(rng.uniform(1.1, 1.4))))
        s.add(insert(bottom, float(rng.uniform(0.6, 0.9))))  # slowly onto the bottom
        s.add(insert(bottom, float(rng.uniform(0.4, 0.7))))
        s.add(insert(bottom + 0.0015 * Z, float(rng.uniform(0.2, 0.3)), np.zeros(3)))
        yield from _new_moves(s, done)
        done = len(s.moves)
        info["depth_final"] = watch.depth()
        s.grip(grasp.open_width, "place")
        s.to(s.position + float(rng.uniform(0.04, 0.06)) * Z, float(rng.uniform(0.6, 0.8)), "move")
        s.to(s.position + float(rng.uniform(0.05, 0.1)) * Z, float(rng.uniform(0.6, 0.9)), "move")
        yield from _new_moves(s, done)

    def measure(i: int, state: RobotState) -> None:
        watch.sample(state.grasp_status == HOLDING)
        if on_sample is not None:
            on_sample(i, state)

    attributes = {"task": "sbp_peg_insert", "obstacle": bool(obstacle)}
    demo = _record(scene, rng, _LiveMoves(scene.robot, s, tail), "peg_insert", attributes, measure)
    return demo.replace(attributes={**demo.attributes, **info, "depth_reached": watch.deepest})


def peg_depth(world: SimWorld, kb: KnowledgeBase) -> float | None:
    """How deep the peg's tip is in the bore now (below the block's top face, m); ``None``
    when the tip is not over the bore (the measure of an inserted peg, Fig. 7.6)."""
    bore = kb.world_pose(HOLE_PLACE).position
    half = kb.design(DESIGNS[PEG]).geometry.half_height()
    tip = _peg_tip(world.client, world.body_of(PEG), half)
    if float(np.linalg.norm(tip[:2] - bore[:2])) > BORE_RADIUS:
        return None
    return float(bore[2]) + BORE_DEPTH - float(tip[2])


def _peg_tip(client: int, body: int, half_height: float) -> NDArray:
    """World position of the centre of the peg's bottom face (its frame's −z end)."""
    position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=client)
    axis = np.asarray(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)[:, 2]
    return np.asarray(position) - half_height * axis


def peg_insert_demonstrations(
    n: int = 4, seed: int = 0, teacher: str = "default", *, obstacle: bool = False
) -> list[Demonstration]:
    """``n`` demonstrations of the peg-in-hole task (thesis 7.2.5, Fig. 7.6: "the user
    provided four demonstrations"), each in a fresh headless scene; demo ``i`` draws from
    ``SeedSequence([seed, i])`` (and does not depend on the others). ``obstacle``: the
    same motion with the obstacle in the bore (Fig. 7.6d, 7.8). See
    :func:`peg_insert_demonstration`.

    Raises:
        ValueError: ``n`` < 1 or an unknown teaching style.
    """
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    tag = "peg_insert_obstacle" if obstacle else "peg_insert"
    demos = []
    for i in range(n):
        with make_sbp_scene(teacher=teacher) as scene:
            demo = peg_insert_demonstration(scene, _rng(seed, i), obstacle=obstacle)
        demos.append(_named(demo, tag, seed, i))
    return demos


# ---------------------------------------------------------------------------- sorting

CARRY_HEIGHT = (1.03, 1.07)
"""TCP height of the carry between the pick location and the targets, m (a carton hangs
0.14 m below the TCP: it clears the boxes' walls, 0.81 m, by 8 cm or more)."""
LIFT_HOLD = (0.3, 0.6)
"""How long the person holds the object after the lift, s (the lift of Fig. 7.10d)."""
PLACE_SPREAD = 0.003
"""Set-down spot around the target place, m (±, per axis)."""


def delivery_demonstration(
    scene: Scene,
    rng: np.random.Generator,
    kind: str,
    *,
    on_sample: Callable[[int, RobotState], None] | None = None,
) -> Demonstration:
    """One pick-and-deliver demonstration of the sorting experiments (thesis 7.2.5,
    Fig. 7.10 and 7.13) for the solution ``kind`` (a key of :data:`OBJECT`).

    The world is arranged first (:func:`arrange_sbp_world`, the kind's object at the pick
    location, nominal poses and masses). The person comes from the start over the object,
    opens the gripper, goes down its grasp's approach path, closes the gripper (``pick``),
    lifts it along the departure path, holds it a moment (:data:`LIFT_HOLD`), lifts on
    to the carry height, carries it over its target (:data:`TARGET`), comes down to 1 cm
    above the set-down, sets it down feeling for the floor, releases it and retreats
    upwards. The start, pick and lift depend on the object only (full and empty cartons:
    the same), the carry on the target.

    Returns:
        A demonstration labelled ``kind`` with the attributes ``task``
        (``"sbp_sorting"``), ``kind``, ``object``, ``target``, ``mass`` (kg, the
        simulated body's), ``grasp_offset`` and ``place_offset`` (m), ``carry_height``
        and ``lift_height`` (TCP, m) and the teacher's draws.

    Raises:
        ValueError: an unknown kind.
    """
    if kind not in OBJECT:
        raise ValueError(f"unknown solution {kind!r} (expected one of {', '.join(OBJECT)})")
    arrange_sbp_world(scene.kb, kind)
    kb, artifact = scene.kb, OBJECT[kind]
    grasp = _grasp(scene, artifact)
    o = _yawed(grasp.tcp.quaternion, float(np.radians(rng.uniform(-2.0, 2.0))))
    s = _start(scene, rng, o)
    spot = _pick(s, grasp, o)
    hold = float(rng.uniform(*LIFT_HOLD))
    s.to(s.position, hold, "move")  # the person feels the weight
    lift = float(rng.uniform(*CARRY_HEIGHT))
    s.to(np.array([*s.position[:2], lift]), float(rng.uniform(0.5, 0.7)), "move")

    place = TARGET[kind]
    design = DESIGNS[artifact]
    stored = kb.world_pose(place) @ kb.placement(design, place)
    set_down = (stored @ kb.grasp_set(design)[0].pose).position
    offset = np.array([*rng.uniform(-PLACE_SPREAD, PLACE_SPREAD, 2), 0.0])
    on_floor = set_down + offset
    carry = float(rng.uniform(*CARRY_HEIGHT))
    s.to(np.array([*on_floor[:2], carry]), float(rng.uniform(1.5, 1.9)), "move")
    s.pause()
    s.to(on_floor + 0.01 * Z, float(rng.uniform(0.9, 1.2)), "move")
    s.add(_contact(on_floor - 0.0015 * Z, float(rng.uniform(1.2, 1.5)), 0.0, "move", o, soft=True))
    s.add(_contact(on_floor, float(rng.uniform(0.15, 0.25)), 0.0, "move", o))
    s.grip(grasp.open_width, "place")
    s.to(s.position + float(rng.uniform(0.05, 0.08)) * Z, float(rng.uniform(0.6, 0.8)), "move")
    s.to(s.position + float(rng.uniform(0.05, 0.1)) * Z, float(rng.uniform(0.6, 0.9)), "move")
    attributes = {
        "task": "sbp_sorting",
        "object": artifact,
        "target": place,
        "mass": scene.world.mass_of(scene.body(artifact)),
        "grasp_offset": [float(v) for v in spot[:2]],
        "place_offset": [float(v) for v in offset[:2]],
        "lift_hold": hold,
        "lift_height": lift,
        "carry_height": carry,
    }
    return _record(scene, rng, _LiveMoves(scene.robot, s), kind, attributes, on_sample)


def _deliveries(solutions: Sequence[str], seed: int, teacher: str, tag: str) -> list[Demonstration]:
    demos = []
    for i, kind in enumerate(solutions):
        with make_sbp_scene(teacher=teacher) as scene:
            demo = delivery_demonstration(scene, _rng(seed, i), kind)
        demos.append(_named(demo, f"{tag}/{kind}", seed, i))
    return demos


def carton_demonstrations(
    kinds: Sequence[str] = DEFAULT_CARTONS, seed: int = 0, teacher: str = "default"
) -> list[Demonstration]:
    """The batch of the weight-based sorting (thesis 7.2.5, Fig. 7.10): one
    :func:`delivery_demonstration` per entry of ``kinds`` (``"full"`` → solution
    ``full_carton``, ``"empty"`` → ``empty_carton``), in the given order, each in a fresh
    headless scene; demo ``i`` draws from ``SeedSequence([seed, i])``.

    Raises:
        ValueError: an unknown kind or teaching style.
    """
    for kind in kinds:
        if kind not in CARTON_KINDS:
            raise ValueError(f"unknown carton kind {kind!r} (expected one of {CARTON_KINDS})")
    return _deliveries([_CARTON_KIND[k] for k in kinds], seed, teacher, "sbp_sorting")


def alternatives_demonstrations(
    kinds: Sequence[str] = DEFAULT_ALTERNATIVES, seed: int = 0, teacher: str = "default"
) -> list[Demonstration]:
    """The batch of the switching experiment with three alternatives (thesis 7.2.5,
    Fig. 7.13, S = 3): one :func:`delivery_demonstration` per entry of ``kinds``
    (:data:`ALTERNATIVE_KINDS`: empty box 0.15 kg, full box 0.85 kg, profile 0.70 kg, all
    at the same pick location), in the given order, each in a fresh headless scene; demo
    ``i`` draws from ``SeedSequence([seed, i])``.

    Raises:
        ValueError: an unknown kind or teaching style.
    """
    for kind in kinds:
        if kind not in ALTERNATIVE_KINDS:
            raise ValueError(f"unknown kind {kind!r} (expected one of {ALTERNATIVE_KINDS})")
    return _deliveries(list(kinds), seed, teacher, "sbp_alternatives")


# ---------------------------------------------------------------------------- helpers


def _rng(seed: int, i: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, i]))


def _named(demo: Demonstration, tag: str, seed: int, i: int) -> Demonstration:
    attributes = {**demo.attributes, "seed": seed, "index": i}
    attributes["hash"] = f"teaching-sim:{tag}:{seed}:{i}"
    return demo.replace(name=f"{tag}/{seed}/{i}", attributes=attributes)


def carrying(demo: Demonstration, *, above: float = 0.05) -> NDArray[np.bool_]:
    """Samples in which the object is held and lifted: grasp status holding and the TCP
    more than ``above`` m over where the gripper closed (the transport phase)."""
    held = demo.grasp == HOLDING
    if not held.any():
        return held
    z0 = float(demo.position[int(np.flatnonzero(held)[0]), 2])
    return held & (demo.position[:, 2] > z0 + above)


__all__ = [
    "ALTERNATIVE_KINDS",
    "CARTON_KINDS",
    "CASES",
    "DEFAULT_ALTERNATIVES",
    "DEFAULT_CARTONS",
    "DESIGNS",
    "EMPTY_BIN_PLACE",
    "EMPTY_CARTON",
    "ENVIRONMENT",
    "FULL_BIN_PLACE",
    "FULL_CARTON",
    "HOLE_BLOCK",
    "HOLE_PLACE",
    "OBJECT",
    "OBSTACLE",
    "OBSTACLE_TRAY_PLACE",
    "PEG",
    "PEG_STAND_PLACE",
    "PICK_PLACE",
    "PROFILE",
    "PROFILE_PLACE",
    "SUPPLY",
    "SUPPLY_PLACES",
    "TARGET",
    "PayloadSensingRobot",
    "SbpArrangement",
    "alternatives_demonstrations",
    "apply_sbp_masses",
    "arrange_sbp_world",
    "carrying",
    "carton_demonstrations",
    "delivery_demonstration",
    "make_sbp_scene",
    "peg_depth",
    "peg_insert_demonstration",
    "peg_insert_demonstrations",
    "sbp_workcell",
]
