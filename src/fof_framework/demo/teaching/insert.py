"""Teaching script *insert*: peg in hole, with the small searches people make.

Thesis 4.1.3 (insert skill) and the KROCO dataset (4.3.1, 4.3.3: a cylinder of diameter
24 mm and length 125 mm and a new one of 18 mm and 75 mm, tight fit, hole depths 50 mm
and 25 mm). The robot holds the peg (the peg *is* the tool, grasp status 1 throughout);
the teacher brings it above the hole with a lateral offset of 1-4 mm beyond the fit,
feels for the top face beside the hole (contact), slides the peg in a small spiral
towards the hole, pressing lightly, then wiggles it in short strokes through the centre
(now and then lifting it a little and setting it down again) until it drops in, pushes
it down to the bottom (or as deep as the fingers allow), presses, releases the force and
pulls it out. Everything after the first touch is generated move by move while the
teacher executes it (:class:`~.contour.GeneratedMoves`): the teacher feels the drop and
how far the peg has gone, and the push-in set point leads the peg by a few millimetres
at most (slowly for the last ones), so a jam does not end in a slam.

Pegs: the teaching tools of ``ontology/workcells/teaching/tools.ttl`` (they are the KROCO
pegs): ``cylinder`` (d 24 mm, l 125 mm), ``short_cylinder`` (d 18 mm, l 75 mm) and the
square ``bar`` (20 mm x 20 mm, l 120 mm, lined up with the hole by eye, ±0.5°).
Environments: ``deep_block`` (hole depth 50 mm) and ``shallow_block`` (25 mm), each four
static walls on the table (``teaching/insert.ttl``) in table area D (x -0.5..-0.3,
y -0.45..-0.32); per demonstration the walls are re-posed so that the square hole is
0.5-1.5 mm (for the square bar 0.8-1.5 mm) wider than the peg, the block is shifted by
up to 5 mm and turned by up to 15°. Randomised besides: offset and its direction, search
path, forces, friction, speed, tremor, noise.

Attributes record what the simulator measured: ``depth_reached`` (the deepest the peg's
tip got below the hole's top face, m) and ``depth_final`` (at the end of the insert
phase), besides the hole, clearance, forces, friction and search counts.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from ...constants import TEACHING_CONTROL_PERIOD
from ...geometry import Pose, matrix_from_quaternion, quaternion_multiply
from ...robot import RobotState
from ..model import Demonstration
from .contour import GeneratedMoves
from .scene import (
    DESCENT_DAMPING,
    DESCENT_STIFFNESS,
    DOWN,
    Scene,
    choose,
    descent,
    get_tool,
    make_teacher,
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
ENVIRONMENTS: tuple[str, ...] = ("deep_block", "shallow_block")
"""Environments this script supports."""

WALL_THICKNESS = 0.02
"""Thickness of a hole wall, m (walls are 0.07 m long)."""
BLOCKS = {
    "deep_block": ("vw:teaching_hole_deep_wall_", np.array([-0.445, -0.385]), 0.05),
    "shallow_block": ("vw:teaching_hole_shallow_wall_", np.array([-0.355, -0.385]), 0.025),
}
"""Per environment: wall IRI prefix, nominal hole centre (world x, y), depth."""
FINGER_REACH = 0.0095
"""How far the fingertips reach beyond the TCP, m (they must stay above the block)."""

SEARCH_STIFFNESS = DESCENT_STIFFNESS
SEARCH_DAMPING = DESCENT_DAMPING
PUSH_STIFFNESS = np.array([400.0, 400.0, 1500.0, 25.0, 25.0, 25.0])
"""Impedance while pushing the peg in: compliant sideways and in rotation (the hand lets
the hole guide the peg; a stiff wrist wedges it), so the lean against the wall
(``lean_force``) is what presses the peg on it."""
PUSH_DAMPING = np.array([60.0, 60.0, 120.0, 0.5, 0.5, 0.5])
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


def _yaw_q(yaw: float) -> NDArray:
    return np.array([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])


def _pose_block(scene: Scene, env: str, centre: NDArray, yaw: float, side: float) -> None:
    """Re-pose the four walls of ``env`` around a square hole of ``side`` at ``centre``."""
    prefix, _, depth = BLOCKS[env]
    c, s = np.cos(yaw), np.sin(yaw)
    ex, ey = np.array([c, s]), np.array([-s, c])
    d = side / 2 + WALL_THICKNESS / 2
    z = TABLE_Z + depth / 2
    for name, offset, extra in (
        ("px", d * ex, 0.0),
        ("nx", -d * ex, 0.0),
        ("py", d * ey, np.pi / 2),
        ("ny", -d * ey, np.pi / 2),
    ):
        xy = centre + offset
        scene.set_world_pose(prefix + name, Pose(np.array([*xy, z]), _yaw_q(yaw + extra)))


def insert(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Insert a held peg into a hole of a static block, searching for it by feel."""
    tool_name = choose(rng, tool, TOOLS, "tool")
    env = choose(rng, environment, ENVIRONMENTS, "environment")
    peg = get_tool(tool_name, TOOLS)
    prefix, nominal, depth = BLOCKS[env]
    width = 2.0 * (peg.radius if peg.radius > 0.0 else peg.half_extents[0])
    # the square peg is lined up with the hole only by eye (±0.5°): it needs >= 0.8 mm
    clearance = float(rng.uniform(0.0005 if peg.radius > 0.0 else 0.0008, 0.0015))
    side = width + clearance
    centre = nominal + rng.uniform(-0.005, 0.005, size=2)
    block_yaw = float(rng.uniform(-0.26, 0.26))
    _pose_block(scene, env, centre, block_yaw, side)
    # Bullet multiplies the two bodies' coefficients: the walls get mu / (the peg's)
    mu = float(rng.uniform(0.15, 0.35))
    peg_mu = pb.getDynamicsInfo(scene.tool_body(peg), -1, physicsClientId=scene.world.client)[1]
    for name in ("px", "nx", "py", "ny"):
        set_friction(scene, scene.body(prefix + name), mu / max(peg_mu, 1e-3))
    top = TABLE_Z + depth

    # hand yaw: a square peg is lined up with the hole (by eye, ±0.5°), a round one anyhow
    if peg.radius > 0.0:
        yaw = float(rng.uniform(-0.26, 0.26))
    else:
        yaw = block_yaw + float(np.radians(rng.uniform(-0.5, 0.5)))
    o = quaternion_multiply(_yaw_q(yaw), DOWN)

    # where the teacher first puts the peg down: beside the hole, rim on the top face
    phi = float(rng.uniform(0.0, 2 * np.pi))
    miss = clearance / 2 + float(rng.uniform(0.001, 0.004))
    if peg.radius <= 0.0:  # along a hole diagonal the square peg fits only if centred
        miss *= np.sqrt(2.0)
    first = centre + miss * np.array([np.cos(phi), np.sin(phi)])
    contact = np.array([*first, top + peg.reach])
    above = contact + np.array([0.0, 0.0, rng.uniform(0.03, 0.05)])
    body = scene.tool_body(peg)
    start(scene, above, o, peg)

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

    def search_move(xy: NDArray, duration: float, z: float) -> Move:
        return Move(
            np.array([*xy, z]),
            duration,
            np.array([0.0, 0.0, -f_search]),
            SEARCH_STIFFNESS,
            label="insert",
            damping=SEARCH_DAMPING,
            orientation=o,
        )

    z_touch = top + peg.reach - 0.002
    head = [*descent(rng, contact, np.array([0.0, 0.0, 1.0]), o, np.eye(3))]
    head.append(search_move(first, float(rng.uniform(0.2, 0.3)), z_touch))

    # everything after the touch is decided by feel, move by move: the hand feels the
    # peg drop (the TCP sinks below the touch height) and how far it has gone in
    max_depth = peg.reach - FINGER_REACH - 0.012
    bottom = depth <= max_depth
    final = depth if bottom else max_depth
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
    out_z = top + peg.reach + float(rng.uniform(0.015, 0.025))
    out_time = float(rng.uniform(0.6, 0.8))
    away_offset = np.array([*rng.normal(0.0, 0.01, size=2), rng.uniform(0.02, 0.04)])
    away_time = float(rng.uniform(0.3, 0.45))
    robot = scene.robot
    felt = {"strokes": 0, "dropped_at_via": -1}

    def tip_depth() -> float:
        return float(top + peg.reach - robot.tcp_pose().position[2])

    def push_move(tip: float, duration: float, force: NDArray, regulate: bool) -> Move:
        return Move(
            np.array([*centre, top - tip + peg.reach]),
            duration,
            force,
            PUSH_STIFFNESS,
            label="insert",
            damping=PUSH_DAMPING,
            orientation=o,
            regulate=regulate,
        )

    def tail() -> Iterator[Move]:
        # the search: a small spiral around the felt position closing on the hole (the
        # last via point beyond the centre by the friction lag: the teacher pushes on
        # until the peg drops), then short wiggle strokes through the centre in turning
        # directions until it drops
        for k in range(1, vias + 1):
            if tip_depth() > DROP:
                felt["dropped_at_via"] = k - 1
                break
            rho = miss * (1.0 - k / vias)
            angle = phi + k * turn
            xy = centre + rho * np.array([np.cos(angle), np.sin(angle)]) + via_noise[k - 1]
            if k == vias:
                xy = centre - (lag + 0.001) * np.array([np.cos(phi), np.sin(phi)])
            yield search_move(xy, float(via_times[k - 1]), z_touch)
        alpha = alpha0
        correction = np.zeros(2)
        for k in range(MAX_STROKES):
            if tip_depth() > DROP:
                break
            felt["strokes"] = k + 1
            if k % 4 == 3:  # lift a little, re-centre by eye, set it down again
                aim = centre + correction
                yield Move(
                    np.array([*aim, z_touch + 0.004]),
                    float(stroke_times[k]),
                    np.zeros(3),
                    SEARCH_STIFFNESS,
                    label="insert",
                    damping=SEARCH_DAMPING,
                    orientation=o,
                )
                # the teacher sees where the peg's tip hangs and corrects the hand by that
                tcp = robot.tcp_pose()
                tip = tcp.position + peg.reach * matrix_from_quaternion(tcp.quaternion)[:, 2]
                correction += np.clip(centre - tip[:2], -0.002, 0.002)
                yield search_move(centre + correction, float(stroke_times[k]) + 0.05, z_touch)
                continue
            xy = centre + correction
            xy = xy + (-1.0) ** k * amplitudes[k] * np.array([np.cos(alpha), np.sin(alpha)])
            yield search_move(xy, float(stroke_times[k]), z_touch)
            alpha += step
        # push in: the set point leads the peg by a few millimetres at most (a person
        # pushes, but not blindly), slowing down for the last ones
        light = np.array(
            [lean * np.cos(lean_direction), lean * np.sin(lean_direction), -PUSH_LIGHT]
        )
        set_point = max(tip_depth(), 0.0)
        for _ in range(round(MAX_PUSH_TIME / TEACHING_CONTROL_PERIOD)):
            now = tip_depth()
            if set_point >= seat and now >= final - 0.001:
                break
            near = now > final - SLOW_ZONE or set_point > final - SLOW_ZONE
            v, ahead = (v_slow, NEAR_LEAD) if near else (v_fast, lead)
            set_point = min(set_point + v * speed * TEACHING_CONTROL_PERIOD, now + ahead, seat)
            yield push_move(set_point, TEACHING_CONTROL_PERIOD, light, False)
        if bottom and tip_depth() > final - 0.002:  # press on the floor
            press = np.array([0.0, 0.0, -push_force])
            yield push_move(seat, press_times[0], press, True)
            yield push_move(seat, press_times[1], press, True)
        else:  # as deep as it goes: hold it there
            yield push_move(min(tip_depth(), final), press_times[1], light, False)
        # release: the force goes, the hand relaxes to where the peg is
        yield push_move(min(tip_depth(), final), release_time, np.zeros(3), False)
        out = np.array([*centre, out_z])
        yield Move(out, out_time, label="retreat", orientation=o)
        yield Move(out + away_offset, away_time, label="retreat", hesitate=True, orientation=o)

    # measure the peg's tip in the simulator every sample
    c = scene.world.client
    half = PEG_LENGTH[tool_name] / 2
    tips: list[float] = []

    def measure(i: int, state: RobotState) -> None:
        pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=c)
        axis = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
        tips.append(float(pos[2] - half * axis[2]))  # the peg's -z end is its tip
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
    tip = np.array(tips)
    seg = [s for s in demo.segments if s.label == "insert"]
    depth_final = float(top - tip[seg[-1].end - 1]) if seg else 0.0
    return demo.replace(
        attributes={
            "depth_reached": float(top - tip.min()),
            "depth_final": depth_final,
            "hole_depth": depth,
            "hole_top_z": top,
            "hole_centre": centre.tolist(),
            "hole_side": side,
            "clearance": clearance,
            "block_yaw": block_yaw,
            "offset": miss,
            "search_vias": vias if felt["dropped_at_via"] < 0 else felt["dropped_at_via"],
            "search_strokes": felt["strokes"],
            "search_force": f_search,
            "lean_force": lean,
            "push_force": push_force,
            "to_bottom": bottom,
            "friction": mu,
            "speed": speed,
            "reach": peg.reach,
        }
    )


__all__ = ["ENVIRONMENTS", "TOOLS", "insert"]
