"""Whole-task teaching demonstrations: stamping, assembly, insertion (thesis 5.4.2, Table 5.3).

A simulated teacher guides the robot through a complete task with the gripper buttons a
person would press, and every sample gets a ground-truth label from the sequence
vocabulary (:data:`~fof_framework.demo.io.SEQUENCE_LABELS`). Everything is taken from the
example workcell's KB (``scene.kb``): object frames (``kb.world_pose``), grasp poses,
widths and approach/departure paths (``kb.grasp_set``), placements and surface heights.

Tasks:

* ``stamping`` (Fig. 5.8): pick ``vw:stamp`` from its holder, press it into
  ``vw:ink_pad``, press it onto ``vw:paper``, put it back into the holder, retreat.
* ``assembly`` (Fig. 5.10): pick the glue stick (``vw:GlueStickDesign``, stood behind
  the paper), slide it over the paper (the contact surface), put it back, pick
  ``vw:housing_1`` from the housing storage, set it onto the glued spot and press it on,
  retreat.
* ``insertion`` (thesis 8.2.2, the workcell's ``tasks/pick_and_insert.yaml``): pick a
  motor from ``vw:motor_storage``, bring it over the bore of ``vw:target_housing`` in the
  fixture, insert it by feel (rim down beside the bore, a small spiral search until it
  drops in, push down as deep as the fingers allow), release, retreat.

Variations (the users' strategies of Table 5.3 / 5.4.6; ``None`` draws one at random):

* stamping ``nominal``; ``extra_press`` (the stamp is pressed twice onto the paper: one
  more ``press``); ``press_before_place`` (the stamp is set down forcefully in the holder:
  a ``press`` before the ``place``, as subject 4 of Table 5.3).
* assembly ``nominal`` (subject 1: the object is pressed onto the glue while still held
  and the gripper opened in contact: ``…, move, press, place, move``);
  ``close_before_press`` (subject 5: set down without force, open, move over it, close
  the empty gripper, press it with the closed fingers: ``…, move, place, move,
  close_gripper, move, press, move``); ``two_slides`` (the glue applied in two strokes,
  5.4.6: "multiple sliding interactions").
* insertion ``nominal``; ``press_holding_then_open`` (after the insertion the teacher
  comes down onto the housing top while still holding, presses, then opens the gripper
  in contact: ``move, press`` between ``peg_in_hole`` and ``place``);
  ``close_before_press`` (release without force, move over the motor, close the empty
  gripper, come down and press the motor home with the closed fingers).

Labelling rule (per sample, from the move that produced it; the gripper is commanded at
the first sample of a gripper phase):

* ``move``: free motion: to and along approach/departure waypoints above objects,
  transport with or without the object, the brisk move to the stand-off above a surface
  and the brief stop there, lifting off after a contact, retreat.
  The descent along a grasp's approach path and the slow descent of a held object onto
  its place are free motion too (the thesis' stamping: "move, pick, move, …, move,
  place, move", Table 5.3).
* ``pick`` / ``place``: the robot stands still while the fingers close on the object /
  open and let it go (the grasp status changes); the phase lasts until the fingers have
  stopped (their opening changes by less than :data:`FINGERS_STILL` a sample and the
  grasp status has settled); the teacher's wait after that is ``move``. These are the
  gripper skills of thesis Fig. 5.2a.
* ``open_gripper`` / ``close_gripper``: the same with no object in the hand (the opening
  before a grasp; the empty hand closed to press with the fingers). A command that moves
  nothing (the fingers already there) is ``move``.
* ``press``: a force interaction with a surface: the force ramp-up, the hold and the
  ramp-down (ends when the lift-off starts). The slow descent feeling for the surface
  before it is ``move``: the thesis' press is "the region of large force magnitude"
  (5.4.3), and its skills begin where the contact does.
* ``slide``: the same for a press moved along the surface (the glue stroke).
* ``peg_in_hole``: from the touch beside the bore: the search, the push into the bore and
  the relaxation of the push force.

Randomised per demonstration: the teacher's imperfections (:class:`~.teacher.HumanMotion`:
speed, tremor, force drift/noise), press forces (5–20 N), hold times, pauses, grasp yaw
(stamp), press spots on the ink pad and the paper, the motor picked, the search offset and
path, sensor noise and (when not given) the variation.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...geometry import Pose, quaternion_multiply
from ...robot import RobotState
from ...sim.panda import MAX_OPENING
from ..model import Demonstration
from .scene import (
    CONTACT_DAMPING,
    CONTACT_STIFFNESS,
    DESCENT_DAMPING,
    DESCENT_STIFFNESS,
    FINGERS,
    Scene,
    choose,
    descent,
    design_of,
    make_scene,
    make_teacher,
    start,
)
from .skills import RAMP
from .teacher import Move, Teacher

TASKS: tuple[str, ...] = ("stamping", "assembly", "insertion")
"""Whole tasks the teaching simulator demonstrates."""

VARIATIONS: dict[str, tuple[str, ...]] = {
    "stamping": ("nominal", "extra_press", "press_before_place"),
    "assembly": ("nominal", "close_before_press", "two_slides"),
    "insertion": ("nominal", "press_holding_then_open", "close_before_press"),
}
"""User strategies per task (thesis Table 5.3); see the module docstring."""

STAMP = "vw:stamp"
INK_PAD = "vw:ink_pad"
PAPER = "vw:paper"
MOTORS = ("vw:motor_1", "vw:motor_2")
"""Motors standing in the motor storage (one is picked per demonstration)."""
GLUE_STICK = "vw:glue_stick"
GLUE_STAND = np.array([0.02, 0.29])
"""Where the glue stick stands (x, y), on the table behind the paper."""
GLUED_OBJECT = "vw:housing_1"
TARGET_HOUSING = "vw:target_housing"
INSERT_PLACE = "vw:fixture_insert_place"
BORE_CLEARANCE = 0.0015
"""Radial clearance of the motor in the bore, m (bore radius 16.5 mm, motor 15 mm; the
``vw:BoredHousingDesign`` comment of the workcell)."""
FINGER_MARGIN = 0.004
"""How far the fingertips stay above the housing top while inserting, m."""

PUSH_STIFFNESS = np.array([1500.0, 1500.0, 800.0, 60.0, 60.0, 60.0])
PUSH_DAMPING = np.array([120.0, 120.0, 80.0, 0.8, 0.8, 0.8])
PUSH_LIGHT = 1.5
"""Overlay while the motor is pushed into the bore, N."""
OPEN_MARGIN = 0.02
RAMP_PARKING = 30
"""Parking slot of the teaching ramp during whole-task demonstrations."""
"""The teacher opens the gripper this much wider than the grasp width, m."""
GRIPPER_SPEED = 0.1
"""Finger speed of the gripper button, m/s."""
GRIP_FORCE = 30.0
"""Finger force of a grasp, N."""

Z = np.array([0.0, 0.0, 1.0])


def _yaw_q(yaw: float) -> NDArray:
    return np.array([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])


def _yawed(orientation: NDArray, yaw: float) -> NDArray:
    """``orientation`` turned by ``yaw`` about the world z axis."""
    return quaternion_multiply(_yaw_q(yaw), orientation)


# ---------------------------------------------------------------------------- scripting


@dataclass
class _Script:
    """Moves plus gripper commands issued when a move starts (by move index)."""

    rng: np.random.Generator
    position: NDArray
    orientation: NDArray
    moves: list[Move]
    gripper: dict[int, tuple[float, float]]
    forces: list[tuple[str, float]]
    width: float | None = None  # the last commanded opening (None: not known)

    def add(self, move: Move) -> None:
        self.moves.append(move)
        self.position, self.orientation = move.position, move.orientation

    def extend(self, moves: list[Move]) -> None:
        for move in moves:
            self.add(move)

    def to(
        self, position: NDArray, duration: float, label: str, *, orientation: NDArray | None = None
    ) -> None:
        """Move freely to ``position`` (keeping the current orientation unless given)."""
        o = self.orientation if orientation is None else orientation
        self.add(Move(np.asarray(position, float), duration, label=label, orientation=o))

    def pause(self, label: str = "move", probability: float = 0.3) -> None:
        """A short hesitation (stand still) with some probability."""
        if self.rng.random() < probability:
            self.to(self.position, float(self.rng.uniform(0.1, 0.3)), label)

    def grip(self, width: float, label: str, force: float = GRIP_FORCE) -> None:
        """Press the gripper button: the fingers go to ``width`` (normalised) while the
        robot stands still (until they have stopped, on the object or at ``width``).

        A command to the width the fingers were last sent to moves nothing: its phase is
        labelled ``move`` (no gripper skill can be seen in the data).
        """
        unchanged = self.width is not None and abs(float(width) - self.width) < 1e-9
        self.gripper[len(self.moves)] = (float(width), float(force))
        self.width = float(width)
        self.to(self.position, float(self.rng.uniform(0.85, 1.05)), "move" if unchanged else label)


def _guide(
    teacher: Teacher,
    script: _Script,
    *,
    attributes: dict,
    on_sample: Callable[[int, RobotState], None] | None = None,
) -> Demonstration:
    """Run the script with :meth:`Teacher.guide`, pressing the gripper buttons on time.

    No move hesitates inside the teacher (the script adds its own pauses), so a move of
    nominal duration ``d`` lasts exactly ``max(1, round(d / speed / dt))`` samples and the
    sample at which each move starts is known: the gripper command of move ``j`` is
    issued from the ``on_sample`` hook right before that move's first command.
    """
    robot, dt = teacher.robot, teacher.robot.dt
    moves = [replace(m, hesitate=False) for m in script.moves]
    commands: dict[int, tuple[float, float]] = {}
    first = 1
    for j, move in enumerate(moves):
        if j in script.gripper:
            commands[first - 1] = script.gripper[j]
        first += max(1, round(teacher.human.duration(move.duration) / dt))

    def hook(i: int, state: RobotState) -> None:
        command = commands.get(i)
        if command is not None:
            robot.command_gripper(command[0], GRIPPER_SPEED, command[1])
        if on_sample is not None:
            on_sample(i, state)

    demo = teacher.guide(moves, on_sample=hook, attributes=attributes)
    if len(demo) != first:  # pragma: no cover - guards the schedule above
        raise RuntimeError(f"gripper schedule out of step ({len(demo)} vs {first} samples)")
    return demo


def _contact(
    target: ArrayLike, duration: float, force: float, label: str, o: NDArray, soft: bool = False
) -> Move:
    """A move in contact with a horizontal surface, pushing down with ``force`` N."""
    k, d = (DESCENT_STIFFNESS, DESCENT_DAMPING) if soft else (CONTACT_STIFFNESS, CONTACT_DAMPING)
    return Move(
        np.asarray(target, float), duration, np.array([0.0, 0.0, -force]), k, label=label,
        damping=d, orientation=o,
    )  # fmt: skip


def _press(s: _Script, contact_tcp: NDArray, force: float, *, lift: float | None) -> None:
    """Descend onto the surface below (feeling for it), press ``force`` N, release, lift."""
    rng, o = s.rng, s.orientation
    approach = descent(rng, contact_tcp, Z, o, np.eye(3))
    s.extend([replace(m, label="move") for m in approach])  # feeling for the surface
    s.add(_contact(contact_tcp, float(rng.uniform(0.2, 0.35)), force, "press", o))
    s.add(_contact(contact_tcp, float(rng.uniform(0.4, 0.9)), force, "press", o))
    s.add(_contact(contact_tcp, float(rng.uniform(0.15, 0.3)), 0.0, "press", o))
    s.forces.append(("press", force))
    if lift is not None:
        s.to(contact_tcp + lift * Z, float(rng.uniform(0.35, 0.5)), "move")


@dataclass(frozen=True)
class _Grasp:
    """An object's grasp in the world: TCP pose, normalised widths, paths."""

    tcp: Pose
    width: float
    open_width: float
    approach: tuple[Pose, ...]
    departure: tuple[Pose, ...]
    reach: float  # TCP to the object's bottom face along −z, m


def _grasp(scene: Scene, iri: str) -> _Grasp:
    kb = scene.kb
    design = design_of(kb, iri)
    g = kb.grasp_set(design)[0]
    pose = kb.world_pose(iri)
    tcp = pose @ g.pose
    half = kb.design(design).geometry.half_height()
    width = float(g.width or 0.0)
    return _Grasp(
        tcp,
        width / MAX_OPENING,
        min(1.0, (width + OPEN_MARGIN) / MAX_OPENING),
        tuple(pose @ w for w in g.approach),
        tuple(pose @ w for w in g.departure),
        float(tcp.position[2] - (pose.position[2] - half)),
    )


def _pick(s: _Script, grasp: _Grasp, o: NDArray) -> None:
    """Move over the object, open, descend along the approach path, close, lift."""
    rng = s.rng
    s.to(grasp.approach[0].position, float(rng.uniform(1.6, 2.2)), "move", orientation=o)
    s.pause()
    s.grip(grasp.open_width, "open_gripper")
    for w in grasp.approach[1:]:
        s.to(w.position, float(rng.uniform(0.6, 0.8)), "move")
    s.to(grasp.tcp.position, float(rng.uniform(0.7, 0.9)), "move")
    s.to(grasp.tcp.position, float(rng.uniform(0.1, 0.2)), "move")
    s.grip(0.0, "pick")
    for w in grasp.departure:
        s.to(w.position, float(rng.uniform(0.5, 0.7)), "move")


# ---------------------------------------------------------------------------- stamping


def _surface_spot(
    scene: Scene, rng: np.random.Generator, iri: str, env: str, half: NDArray
) -> NDArray:
    """A random point on a static surface (top face), within ``half`` of its centre."""
    centre = scene.kb.world_pose(iri).position
    xy = centre[:2] + rng.uniform(-half, half)
    return np.array([*xy, scene.surface_z[env]])


def _stamping(scene: Scene, rng: np.random.Generator, variation: str) -> tuple[_Script, dict]:
    grasp = _grasp(scene, STAMP)
    o = _yawed(grasp.tcp.quaternion, float(rng.uniform(-0.3, 0.3)))
    s = _start(scene, rng, o)
    _pick(s, grasp, o)
    travel = float(rng.uniform(0.06, 0.1))
    forces = []
    for iri, env, half in ((INK_PAD, "ink_pad", (0.02, 0.01)), (PAPER, "paper", (0.05, 0.07))):
        spot = _surface_spot(scene, rng, iri, env, np.array(half))
        contact = spot + grasp.reach * Z
        s.to(contact + travel * Z, float(rng.uniform(1.2, 1.6)), "move")
        s.pause()
        f = float(rng.uniform(5.0, 20.0))
        forces.append(f)
        _press(s, contact, f, lift=float(rng.uniform(0.02, 0.04)))
        if env == "paper" and variation == "extra_press":
            f2 = float(rng.uniform(5.0, 20.0))
            forces.append(f2)
            _press(s, contact + np.array([*rng.normal(0.0, 0.002, 2), 0.0]), f2, lift=0.03)
        s.to(s.position + travel * Z, float(rng.uniform(0.4, 0.6)), "move")
    # back to the holder along the grasp's approach path, set it down, release, retreat
    s.to(grasp.approach[0].position, float(rng.uniform(1.4, 1.8)), "move")
    s.pause()
    for w in grasp.approach[1:]:
        s.to(w.position, float(rng.uniform(0.6, 0.8)), "move")
    seat = grasp.tcp.position - 0.0015 * Z
    s.add(_contact(seat, float(rng.uniform(1.3, 1.6)), 0.0, "move", o, soft=True))
    if variation == "press_before_place":
        f = float(rng.uniform(5.0, 15.0))
        forces.append(f)
        s.add(_contact(seat, float(rng.uniform(0.2, 0.35)), f, "press", o))
        s.add(_contact(seat, float(rng.uniform(0.3, 0.6)), f, "press", o))
        s.add(_contact(grasp.tcp.position, float(rng.uniform(0.15, 0.3)), 0.0, "press", o))
        s.forces.append(("press", f))
    else:  # the hand relaxes to where the stamp stands
        s.add(_contact(grasp.tcp.position, float(rng.uniform(0.15, 0.25)), 0.0, "move", o))
    s.grip(grasp.open_width, "place")
    for w in grasp.departure:
        s.to(w.position, float(rng.uniform(0.5, 0.7)), "move")
    s.to(s.position + float(rng.uniform(0.05, 0.1)) * Z, float(rng.uniform(0.6, 0.9)), "move")
    return s, {"press_forces": forces, "holder_tcp": grasp.tcp.position.tolist()}


# ---------------------------------------------------------------------------- assembly


def _glue_stick(scene: Scene) -> None:
    """Stand the glue stick behind the paper (first use in this scene)."""
    if not scene.kb.exists(scene.kb.iri(GLUE_STICK)):
        height = scene.kb.design("vw:GlueStickDesign").geometry.half_height()
        pose = Pose(np.array([*GLUE_STAND, 0.375 + height]), np.array([0.0, 0.0, 0.0, 1.0]))
        scene.add_artifact(GLUE_STICK, "vw:GlueStickDesign", pose)


def _slide(s: _Script, start: NDArray, end: NDArray, force: float) -> None:
    """Descend onto the surface at ``start`` (feeling for it), ramp to ``force`` N, slide
    to ``end`` at a hand's pace, release, lift."""
    rng, o = s.rng, s.orientation
    approach = descent(rng, start, Z, o, np.eye(3))
    s.extend([replace(m, label="move") for m in approach])  # feeling for the surface
    s.add(_contact(start, float(rng.uniform(0.2, 0.3)), force, "slide", o))
    speed = float(rng.uniform(0.05, 0.1))
    s.add(_contact(end, float(np.linalg.norm(end - start)) / speed, force, "slide", o))
    s.add(_contact(end, float(rng.uniform(0.15, 0.25)), 0.0, "slide", o))
    s.forces.append(("slide", force))
    s.to(end + float(rng.uniform(0.02, 0.04)) * Z, float(rng.uniform(0.35, 0.5)), "move")


def _assembly(scene: Scene, rng: np.random.Generator, variation: str) -> tuple[_Script, dict]:
    """Fig. 5.10: glue on the paper with the glue stick, then the housing pressed onto it."""
    _glue_stick(scene)
    kb = scene.kb
    stick = _grasp(scene, GLUE_STICK)
    o = _yawed(stick.tcp.quaternion, float(rng.uniform(-0.3, 0.3)))
    s = _start(scene, rng, o)
    _pick(s, stick, o)
    # the glue strokes on the paper around a spot, each 4-8 cm long
    centre = kb.world_pose(PAPER).position[:2] + np.array([0.0, -0.03])
    spot = centre + rng.uniform(-0.02, 0.02, size=2)
    paper_z = scene.surface_z["paper"]
    forces, lengths = [], []
    for _ in range(2 if variation == "two_slides" else 1):
        heading = float(rng.uniform(0.0, 2 * np.pi))
        length = float(rng.uniform(0.04, 0.08))
        step = 0.5 * length * np.array([np.cos(heading), np.sin(heading)])
        a = np.array([*(spot - step + rng.normal(0, 0.003, 2)), paper_z + stick.reach])
        b = np.array([*(spot + step + rng.normal(0, 0.003, 2)), paper_z + stick.reach])
        s.to(a + float(rng.uniform(0.05, 0.08)) * Z, float(rng.uniform(1.2, 1.6)), "move")
        s.pause()
        f = float(rng.uniform(6.0, 15.0))
        forces.append(f)
        lengths.append(length)
        _slide(s, a, b, f)
    # the stick back onto its stand (place), released, the hand away along the departure
    s.to(stick.approach[0].position, float(rng.uniform(1.2, 1.6)), "move")
    for w in stick.approach[1:]:
        s.to(w.position, float(rng.uniform(0.6, 0.8)), "move")
    seat = stick.tcp.position - 0.0015 * Z
    s.add(_contact(seat, float(rng.uniform(1.2, 1.5)), 0.0, "move", s.orientation, soft=True))
    s.add(_contact(stick.tcp.position, float(rng.uniform(0.15, 0.25)), 0.0, "move",
                   s.orientation))  # fmt: skip
    s.grip(stick.open_width, "place")
    for w in stick.departure:
        s.to(w.position, float(rng.uniform(0.5, 0.7)), "move")
    # the housing: picked from its storage place and set onto the glued spot
    housing = _grasp(scene, GLUED_OBJECT)
    o2 = _yawed(housing.tcp.quaternion, float(rng.uniform(-0.2, 0.2)))
    _pick(s, housing, o2)
    on_glue = np.array([*spot, paper_z + housing.reach])
    # carried high: the straight way passes over the stamp standing in its holder
    high = float(rng.uniform(0.97, 1.02))
    s.to(np.array([*s.position[:2], high]), float(rng.uniform(0.4, 0.6)), "move")
    s.to(np.array([*spot, high]), float(rng.uniform(1.2, 1.6)), "move")
    s.to(on_glue + float(rng.uniform(0.06, 0.09)) * Z, float(rng.uniform(0.6, 0.8)), "move")
    s.pause()
    s.to(on_glue + 0.01 * Z, float(rng.uniform(0.6, 0.8)), "move")
    s.add(_contact(on_glue - 0.0015 * Z, float(rng.uniform(1.2, 1.5)), 0.0, "move", o2,
                   soft=True))  # fmt: skip
    press = float(rng.uniform(8.0, 20.0))
    forces.append(press)
    if variation == "close_before_press":
        # subject 5: set down without force, open, close the empty hand over it, press
        s.add(_contact(on_glue, float(rng.uniform(0.15, 0.25)), 0.0, "move", o2))
        s.grip(housing.open_width, "place")
        s.to(on_glue + float(rng.uniform(0.04, 0.06)) * Z, float(rng.uniform(0.6, 0.8)), "move")
        s.pause()
        s.grip(0.0, "close_gripper")
        top = paper_z + 2.0 * kb.design(design_of(kb, GLUED_OBJECT)).geometry.half_height()
        _press(s, np.array([*spot, top + FINGERS.reach]), press, lift=None)
    else:
        # subject 1: press it on while still holding it, open the hand in contact
        s.add(_contact(on_glue - 0.0015 * Z, float(rng.uniform(0.25, 0.4)), press, "press", o2))
        s.add(_contact(on_glue - 0.0015 * Z, float(rng.uniform(0.4, 0.9)), press, "press", o2))
        s.add(_contact(on_glue, float(rng.uniform(0.15, 0.3)), 0.0, "press", o2))
        s.forces.append(("press", press))
        s.grip(housing.open_width, "place")
    s.to(s.position + float(rng.uniform(0.05, 0.08)) * Z, float(rng.uniform(0.6, 0.8)), "move")
    s.to(s.position + float(rng.uniform(0.05, 0.1)) * Z, float(rng.uniform(0.6, 0.9)), "move")
    return s, {
        "press_forces": forces[-1:],
        "slide_forces": forces[:-1],
        "slide_lengths": lengths,
        "glue_spot": spot.tolist(),
        "object": GLUED_OBJECT,
    }


# ---------------------------------------------------------------------------- insertion


SEARCH_FORCE = (2.5, 5.0)
"""Range of the force of the whole-task insertion's spiral search, N (often below the 5 N
contact threshold: the segmentation then sees no contact, as with a gentle teacher)."""


def _insertion(
    scene: Scene,
    rng: np.random.Generator,
    variation: str,
    search_force: tuple[float, float] = SEARCH_FORCE,
) -> tuple[_Script, dict]:
    kb = scene.kb
    motor = MOTORS[int(rng.integers(len(MOTORS)))]
    grasp = _grasp(scene, motor)
    o = _yawed(grasp.tcp.quaternion, float(np.radians(rng.uniform(-3.0, 3.0))))
    s = _start(scene, rng, o)
    _pick(s, grasp, o)

    # the bore: axis through the insert place, entry at the housing's top face
    design = design_of(kb, motor)
    place = kb.world_pose(INSERT_PLACE)
    housing = kb.world_pose(TARGET_HOUSING)
    standing = kb.world_pose(kb.local_pose(TARGET_HOUSING)[0])  # the fixture place
    top = float(2.0 * housing.position[2] - standing.position[2])
    centre = place.position[:2]
    bottom = float(place.position[2])
    motor_height = 2.0 * float(kb.placement(design, INSERT_PLACE).position[2])

    # rim down beside the bore, then a small spiral search until the motor drops in
    phi = float(rng.uniform(0.0, 2 * np.pi))
    miss = BORE_CLEARANCE + float(rng.uniform(0.001, 0.004))
    first = centre + miss * np.array([np.cos(phi), np.sin(phi)])
    contact = np.array([*first, top + grasp.reach])
    s.to(contact + float(rng.uniform(0.05, 0.08)) * Z, float(rng.uniform(1.4, 1.8)), "move")
    s.pause()
    approach = descent(rng, contact, Z, s.orientation, np.eye(3))
    s.extend([replace(m, label="move") for m in approach])  # feeling for the housing
    f_search = float(rng.uniform(*search_force))
    z_touch = top + grasp.reach - 0.002
    s.add(_contact([*first, z_touch], float(rng.uniform(0.2, 0.3)), f_search, "peg_in_hole",
                   o, soft=True))  # fmt: skip
    vias = int(rng.integers(3, 6))
    turn = float(rng.choice([-1.0, 1.0])) * float(rng.uniform(1.0, 1.6)) * np.pi / vias
    lag = 0.3 * 1.5 * f_search / DESCENT_STIFFNESS[0]
    for k in range(1, vias + 1):
        rho = miss * (1.0 - k / vias)
        angle = phi + k * turn
        xy = centre + rho * np.array([np.cos(angle), np.sin(angle)]) + rng.normal(0, 3e-4, 2)
        if k == vias:
            xy = centre - (lag + 0.001) * np.array([np.cos(phi), np.sin(phi)])
        s.add(_contact([*xy, z_touch], float(rng.uniform(0.15, 0.25)), f_search, "peg_in_hole",
                       o, soft=True))  # fmt: skip
    # push in as deep as the fingers allow (the fingertips stay above the housing top)
    depth = grasp.reach - FINGERS.reach - FINGER_MARGIN
    light = np.array([0.0, 0.0, -PUSH_LIGHT])

    def push(tip_depth: float, duration: float, force: NDArray, label: str = "peg_in_hole") -> Move:
        return Move(np.array([*centre, top - tip_depth + grasp.reach]), duration, force,
                    PUSH_STIFFNESS, label=label, damping=PUSH_DAMPING, orientation=o,
                    regulate=False)  # fmt: skip

    s.add(push(depth - 0.005, float(rng.uniform(0.4, 0.6)), light))
    s.add(push(depth - PUSH_LIGHT / PUSH_STIFFNESS[2], float(rng.uniform(0.3, 0.45)), light))
    s.add(push(depth, float(rng.uniform(0.15, 0.25)), np.zeros(3)))
    forces = []
    if variation == "press_holding_then_open":
        # press on while holding: the fingers come down onto the housing top
        f = float(rng.uniform(5.0, 20.0))
        forces.append(f)
        touch = np.array([*centre, top + FINGERS.reach])
        seat = touch - 0.0015 * Z
        s.add(_contact(seat, float(rng.uniform(0.9, 1.2)), 0.0, "move", o, soft=True))
        s.add(_contact(seat, float(rng.uniform(0.3, 0.45)), f, "press", o))
        s.add(_contact(seat, float(rng.uniform(0.4, 0.8)), f, "press", o))
        s.add(_contact(touch, float(rng.uniform(0.2, 0.3)), 0.0, "press", o))
        s.forces.append(("press", f))
    s.grip(grasp.open_width, "place")
    out = np.array([*centre, top + grasp.reach + float(rng.uniform(0.03, 0.05))])
    s.to(out, float(rng.uniform(0.7, 0.9)), "move")
    if variation == "close_before_press":
        # the released motor stands on the bore bottom: press it home with closed fingers
        s.pause()
        s.grip(0.0, "close_gripper")
        motor_top = bottom + motor_height
        f = float(rng.uniform(5.0, 20.0))
        forces.append(f)
        _press(s, np.array([*centre, motor_top + FINGERS.reach]), f, lift=None)
        s.to(s.position + float(rng.uniform(0.04, 0.06)) * Z, float(rng.uniform(0.5, 0.7)),
             "move")  # fmt: skip
    s.to(s.position + float(rng.uniform(0.05, 0.1)) * Z, float(rng.uniform(0.6, 0.9)), "move")
    return s, {
        "motor": motor,
        "press_forces": forces,
        "search_force": f_search,
        "search_vias": vias,
        "offset": miss,
        "bore_top_z": top,
        "bore_bottom_z": bottom,
        "bore_centre": centre.tolist(),
    }


# ---------------------------------------------------------------------------- entry points


def _start(scene: Scene, rng: np.random.Generator, o: NDArray) -> _Script:
    """Put the robot at a random start above the table (gripper closed) and reset every
    object of the workcell to its KB pose."""
    tcp = np.array([rng.uniform(-0.35, -0.25), rng.uniform(-0.05, 0.05), rng.uniform(1.0, 1.08)])
    scene.robot.command_gripper(0.0)  # the default finger speed and force again
    start(scene, tcp, o)
    scene.world.sync_from_kb()
    # the single-skill demonstrations' ramp is no part of the tasks' workcell, and its
    # edge lies under the fingers' approach to the housing in its storage
    scene.park(RAMP, RAMP_PARKING)
    return _Script(rng, tcp, o, [], {}, [], width=0.0)


_BUILDERS = {"stamping": _stamping, "assembly": _assembly, "insertion": _insertion}


def task_demonstration(
    scene: Scene,
    task: str,
    rng: np.random.Generator,
    *,
    variation: str | None = None,
    on_sample: Callable[[int, RobotState], None] | None = None,
) -> Demonstration:
    """One whole-task demonstration of ``task`` (``variation`` random when ``None``).

    Returns a demonstration with per-sample labels from the sequence vocabulary,
    ``attributes["task"] = task`` and ``attributes["variation"]``, plus what was drawn
    (``press_forces``, N, and task specifics).

    Raises:
        ValueError: unknown task or variation.
    """
    task = choose(rng, task, TASKS, "task")
    variation = choose(rng, variation, VARIATIONS[task], f"{task} variation")
    script, info = _BUILDERS[task](scene, rng, variation)
    head = {"task": task, "variation": variation}
    return _record(scene, rng, script, task, head, info, on_sample)


def insert_demonstration(
    scene: Scene,
    rng: np.random.Generator,
    *,
    search_force: tuple[float, float] = (6.0, 9.0),
) -> Demonstration:
    """One demonstration of inserting a motor into the target housing (thesis 8.2.2).

    The nominal insertion of the whole task (pick a motor, rim down beside the bore,
    spiral search, push in, release, retreat) by a teacher who searches firmly enough for
    the 5 N contact threshold (``search_force``, N): the insert skill is parameterized
    from the first contact by that threshold rule. Labelled ``insert``.
    """
    script, info = _insertion(scene, rng, "nominal", search_force)
    return _record(scene, rng, script, "insert", {"task": "insertion"}, info, None)


def _record(
    scene: Scene,
    rng: np.random.Generator,
    script: _Script,
    label: str,
    head: dict,
    info: dict,
    on_sample: Callable[[int, RobotState], None] | None,
) -> Demonstration:
    teacher = make_teacher(scene, rng)
    attributes = {**head, "speed": teacher.human.speed, **info}
    demo = _guide(teacher, script, attributes=attributes, on_sample=on_sample)
    return demo.replace(
        label=label,
        tool="gripper",
        environment="variable_workstation",
        labels=_gripper_phases_end_when_still(demo),
    )


GRIPPER_LABELS = ("pick", "place", "open_gripper", "close_gripper")
FINGERS_STILL = 0.1e-3 / MAX_OPENING
"""Opening change per sample (normalised) below which the fingers have stopped: 0.1 mm."""


def _gripper_phases_end_when_still(demo: Demonstration) -> list[str | None]:
    """The labels with each gripper phase ending where the fingers stopped (the rest of
    the button-press standstill is ``move``), as the labelling rule says."""
    labels = list(demo.labels or ())
    g, h = demo.gripper, demo.grasp
    for seg in demo.segments:
        if seg.label not in GRIPPER_LABELS:
            continue
        moving = [
            k
            for k in range(seg.start + 1, seg.end)
            if abs(g[k] - g[k - 1]) > FINGERS_STILL or h[k] != h[k - 1]
        ]
        stopped = moving[-1] + 1 if moving else seg.start + 1
        labels[stopped : seg.end] = ["move"] * (seg.end - stopped)
    return labels


def synthesize_tasks(
    task: str,
    n: int,
    seed: int,
    *,
    progress: Callable[[int], None] | None = None,
    variation: str | None = None,
    scene: Scene | None = None,
) -> list[Demonstration]:
    """``n`` seeded whole-task demonstrations (demo ``i`` draws from
    ``SeedSequence([seed, i])``), all in one scene (made and closed here when ``None``)."""
    if task not in TASKS:
        raise ValueError(f"task {task!r} is not supported here (expected one of {TASKS})")
    own = scene is None
    scene = make_scene() if scene is None else scene
    try:
        demos = []
        for i in range(n):
            rng = np.random.default_rng(np.random.SeedSequence([seed, i]))
            demo = task_demonstration(scene, task, rng, variation=variation)
            attributes = {**demo.attributes, "seed": seed, "index": i}
            attributes["hash"] = f"teaching-sim:{task}:{seed}:{i}"
            demos.append(demo.replace(name=f"{task}/{seed}/{i}", attributes=attributes))
            if progress is not None:
                progress(i + 1)
        return demos
    finally:
        if own:
            scene.close()


def synth_task_command(
    task: str,
    n: int,
    seed: int,
    out: Path,
    *,
    variation: str | None = None,
    teacher: str = "default",
) -> None:
    """Synthesise ``n`` whole-task demonstrations of ``task`` (all of ``variation``, or
    random ones) by a person of the teaching style ``teacher``; write a sequence file."""
    from rich.progress import Progress

    from ..io import write_sequence

    with Progress() as progress:
        bar = progress.add_task(f"teaching {task}", total=n)
        with make_scene(teacher=teacher) as scene:
            demos = synthesize_tasks(
                task,
                n,
                seed,
                progress=lambda k: progress.update(bar, completed=k),
                variation=variation,
                scene=scene,
            )
    write_sequence(out, demos)


__all__ = [
    "TASKS",
    "VARIATIONS",
    "insert_demonstration",
    "synth_task_command",
    "synthesize_tasks",
    "task_demonstration",
]
