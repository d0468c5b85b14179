"""Teaching script of the turn skill: grasp a handle, rotate it about its axis, release.

KROCO-style (thesis 4.1.3, 4.3.1: "The turn skill was demonstrated on lever rotations"):
approach → ``turn`` → retreat. The teacher brings the open hand onto the handle of a
revolute mechanism and closes it there (g drops, h goes 0 → 1 in the data), or the
handle is already in the closed hand when the recording starts; the hand is then turned
by 30–120° (levers 30–70°) about the mechanism axis — the TCP follows the circular arc
about the axis and its orientation rotates with the handle — held briefly, opened and
withdrawn along the grasp's approach direction.

Mechanisms (``environment``): ``valve`` (the example workcell's knob, vertical axis),
``knob`` (a larger, stiffer knob, vertical axis) and ``lever`` (an arm turning about the
horizontal world x axis, grasped 5.5–8 cm from the pivot), the latter two in
``ontology/workcells/teaching/turn.ttl``. Randomised per demonstration: the mechanism's
start angle and joint friction, the turning angle, direction and speed, the grasp point
(yaw about a knob, radius and end of the lever arm, depth), the grasping force, the
impedance and the teacher's imperfections.

Only the bare fingers turn (``TOOLS``). The achieved rotation is read from the simulated
joint (``attributes["turned"]``, rad, signed like ``attributes["angle"]``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from ...geometry import Pose, quaternion_from_matrix
from ...sim.panda import PybulletRobot
from ..model import Demonstration
from .scene import FINGERS, Scene, choose, make_teacher, rotation_about, start
from .socket_turn import turn_socket
from .teacher import Move

TOOLS: tuple[str, ...] = ("fingers", "bar")
"""Tools of ``turn`` (the handle is grasped with the bare fingers)."""

MECHANISMS = {"valve": "vw:valve", "knob": "vw:teaching_knob", "lever": "vw:teaching_lever"}
"""KB mechanism of each environment."""

ENVIRONMENTS: tuple[str, ...] = (*MECHANISMS, "socket")
ENVIRONMENT_TOOL = {"valve": "fingers", "knob": "fingers", "lever": "fingers", "socket": "bar"}
"""The tool each environment is turned with (the socket by a held bar, :mod:`.socket_turn`)."""
ENVIRONMENT_WEIGHTS = {"valve": 0.15, "knob": 0.15, "lever": 0.4, "socket": 0.3}
"""How often each mechanism is drawn. Levers dominate, as in KROCO: a fingertip grip on
a 3–4 cm knob transmits at most ≈ 1 Nm before it slips (measured), below the 2 Nm
contact threshold, so knob turns are often not segmented as contacts at all."""
"""Environments of ``turn``."""

VALVE = "vw:valve"
SITE = np.array([0.05, -0.38])
"""The valve's place (x, y): the knob or the lever stand there while they are taught."""
_PARK = Pose(np.array([1.7, -1.1, 0.765]), np.array([0.0, 0.0, 0.0, 1.0]))
"""Where the valve waits beside the table (out of reach) while another mechanism is used."""
_HEIGHT = {"knob": 0.76, "lever": 0.86}
"""World height of the knob's base / the lever's pivot at the site, m."""

_FRICTION = {"valve": (0.2, 0.6), "knob": (0.2, 0.6), "lever": (0.2, 0.8)}
"""Joint friction range per mechanism, Nm."""
_DAMPING = {"valve": (0.05, 0.2), "knob": (0.05, 0.2), "lever": (0.2, 1.0)}
"""Viscous joint damping range per mechanism, Nm·s/rad."""
_OPENING = {"valve": 0.6, "knob": 0.72, "lever": 0.5}
"""Normalised gripper opening of the approach (clears the handle by ≈ 5–9 mm)."""

TURN_STIFFNESS = (700.0, 1200.0, 25.0, 45.0)
"""Ranges of the teacher's translational (N/m) and rotational (Nm/rad) stiffness while
turning (moderate: the handle's path is dictated by the joint)."""

_YAW_LIMIT = np.radians(80.0)
"""Knobs: the TCP yaw stays within ±80° of :data:`~.scene.DOWN` (wrist range)."""
_LEVER_RANGE = (-1.0, 0.35)
"""Lever: range of the arm angle, rad (clear of the table; at the upper end the tool
points 20° back towards the robot, at the lower end 57° away from it)."""


def _handle_pose(scene: Scene, body: int) -> Pose:
    c = scene.world.client
    ls = pb.getLinkState(body, 0, computeForwardKinematics=1, physicsClientId=c)
    return Pose(np.asarray(ls[4]), np.asarray(ls[5]))


def _reset_joint(scene: Scene, body: int, angle: float, friction: float, damping: float) -> None:
    """Joint at ``angle`` with Coulomb friction (a velocity motor) and viscous damping."""
    c = scene.world.client
    pb.resetJointState(body, 0, float(angle), 0.0, physicsClientId=c)
    pb.setJointMotorControl2(
        body, 0, pb.VELOCITY_CONTROL, targetVelocity=0.0, force=float(friction), physicsClientId=c
    )
    pb.changeDynamics(body, 0, jointDamping=float(damping), physicsClientId=c)


def _arc(pivot: NDArray, axis: NDArray, tcp: Pose, angle: float) -> Pose:
    """``tcp`` rotated by ``angle`` about the line through ``pivot`` along ``axis``."""
    r = rotation_about(axis, angle)
    position = pivot + r @ (tcp.position - pivot)
    return Pose(position, quaternion_from_matrix(r @ tcp.rotation_matrix))


def turn(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Grasp a knob or lever handle (or lower a held bar into a socket), turn it by
    30–120° about its axis, release, retreat."""
    # The hand holds the handle by friction, as a person's does: a fixed grasp constraint
    # would hide the turning torque from the wrist sensor (Bullet's joint friction motor
    # does not act through it; measured 0.04 Nm read against 1 Nm).
    scene.robot.fix_grasped_links = False
    try:
        return _turn_at_site(scene, rng, tool, environment, on_sample)
    finally:
        scene.robot.fix_grasped_links = True


def _turn_at_site(
    scene: Scene,
    rng: np.random.Generator,
    tool: str | None,
    environment: str | None,
    on_sample: Callable[..., None] | None,
) -> Demonstration:
    if tool is not None:
        choose(rng, tool, TOOLS, "tool")
    candidates = [e for e in ENVIRONMENTS if tool is None or ENVIRONMENT_TOOL[e] == tool]
    if environment is None:  # KROCO's turns are lever rotations (thesis 4.3.1)
        weights = np.array([ENVIRONMENT_WEIGHTS[e] for e in candidates])
        env = str(rng.choice(candidates, p=weights / weights.sum()))
    else:
        env = choose(rng, environment, tuple(candidates), "environment")
    tool_name = ENVIRONMENT_TOOL[env]
    if env == "socket":
        valve_home = scene.kb.world_pose(VALVE)
        scene.set_world_pose(VALVE, _PARK)
        try:
            return turn_socket(scene, rng, SITE, on_sample)
        finally:
            scene.set_world_pose(VALVE, valve_home)
    iri = MECHANISMS[env]
    kb = scene.kb
    body = scene.body(iri)
    if env == "valve":
        return _turn(scene, rng, tool_name, env, iri, body, on_sample)
    valve_home = kb.world_pose(VALVE)
    home = kb.world_pose(iri)
    scene.set_world_pose(VALVE, _PARK)
    yaw = float(rng.uniform(-0.25, 0.25))
    r = rotation_about(np.array([0.0, 0.0, 1.0]), yaw)
    centre = np.append(SITE + rng.uniform(-0.015, 0.015, size=2), _HEIGHT[env])
    if env == "lever":  # the pivot at the site, the bracket behind it
        centre = centre - r @ np.array([kb.mechanism(iri).handle_offset, 0.0, 0.0])
    scene.set_world_pose(iri, Pose(centre, quaternion_from_matrix(r)))
    try:
        demo = _turn(scene, rng, tool_name, env, iri, body, on_sample)
    finally:
        scene.set_world_pose(iri, home)
        scene.set_world_pose(VALVE, valve_home)
    return demo.replace(attributes={**demo.attributes, "site_yaw": yaw, "site": centre.tolist()})


def _turn(
    scene: Scene,
    rng: np.random.Generator,
    tool_name: str,
    env: str,
    iri: str,
    body: int,
    on_sample: Callable[..., None] | None,
) -> Demonstration:
    kb, world, robot = scene.kb, scene.world, scene.robot
    info = kb.mechanism(iri)
    base = world.pose_of(body)
    axis = base.rotation_matrix @ np.asarray(info.axis, dtype=float)
    grasp = kb.grasp_set(info.handle_design)[0]
    direction = 1.0 if rng.random() < 0.5 else -1.0

    # --- the mechanism's start angle, the turn and the grasp on the handle
    if env == "lever":
        magnitude = float(rng.uniform(np.radians(30.0), np.radians(70.0)))
        lo, hi = _LEVER_RANGE
        lo = lo if direction > 0 else lo + magnitude
        theta0 = float(rng.uniform(lo, lo + hi - _LEVER_RANGE[0] - magnitude))
        radius = float(rng.uniform(0.055, 0.08))
        end = 1.0 if rng.random() < 0.5 else -1.0
        yaw = 0.0 if end > 0 else np.pi  # the hand faces along the arm
        offset = np.array([0.0, end * radius, float(rng.uniform(-0.002, 0.002))])
        grasp_point = {"radius": radius, "end": end}
    else:
        magnitude = float(rng.uniform(np.radians(30.0), np.radians(120.0)))
        tcp_yaw = float(rng.uniform(-_YAW_LIMIT, _YAW_LIMIT - magnitude))
        tcp_yaw = tcp_yaw if direction > 0 else -tcp_yaw
        theta0 = float(rng.uniform(-1.5, 1.5))
        yaw = tcp_yaw - theta0
        handle = kb.design(info.handle_design)
        depth = float(rng.uniform(0.006, 0.014))  # TCP below the knob's top face
        offset = np.array([0.0, 0.0, handle.geometry.half_height() - depth])
        grasp_point = {"depth": depth}
    angle = direction * magnitude
    friction = float(rng.uniform(*_FRICTION[env]))
    joint_damping = float(rng.uniform(*_DAMPING[env]))
    _reset_joint(scene, body, theta0, friction, joint_damping)
    handle_pose = _handle_pose(scene, body)
    pivot = handle_pose.position.copy()
    g_rot = rotation_about(np.array([0.0, 0.0, 1.0]), yaw) @ grasp.pose.rotation_matrix
    grasp_tcp = handle_pose @ Pose(offset, quaternion_from_matrix(g_rot))
    o0 = grasp_tcp.quaternion
    approach_dir = grasp_tcp.rotation_matrix[:, 2]  # TCP z: into the handle
    lateral = rng.normal(0.0, 0.0015, size=3)
    lateral -= float(lateral @ approach_dir) * approach_dir
    target = grasp_tcp.position + lateral
    pre = target - float(rng.uniform(0.05, 0.07)) * approach_dir

    # --- the teacher and the moves (durations in the teacher's time)
    teacher = make_teacher(scene, rng)
    human = teacher.human
    dt = robot.dt
    pregrasped = bool(rng.random() < 0.35)
    opening = _OPENING[env] + float(rng.uniform(-0.03, 0.05))
    squeeze = float(rng.uniform(20.0, 40.0))
    finger_speed = float(rng.uniform(0.08, 0.15))
    k_t, k_r = float(rng.uniform(*TURN_STIFFNESS[:2])), float(rng.uniform(*TURN_STIFFNESS[2:]))
    stiffness = np.array([k_t] * 3 + [k_r] * 3)
    damping = np.array([2.0 * np.sqrt(k_t * 4.0)] * 3 + [0.8] * 3)
    speed = float(rng.uniform(np.radians(45.0), np.radians(100.0)))  # mean, rad/s
    turn_time = max(magnitude / speed, 0.5) * human.speed  # nominal: 1 step per via point
    n_turn = max(2, round(turn_time / human.speed / dt))

    moves: list[Move] = []
    if pregrasped:  # the teacher closed the hand on the handle before the recording
        start(scene, pre, o0, FINGERS)
        _open(robot, pre, o0, opening)
        robot.command_impedance(Pose(target, o0), None, *_free())
        robot.step(35)
        robot.command_gripper(0.0, finger_speed, squeeze)
        for _ in range(40):
            robot.step()
            if robot.held_body() is not None:
                break
        _stop_fingers(robot, squeeze)
        robot.step(5)
        moves.append(Move(target, float(rng.uniform(0.2, 0.4)), label="approach", orientation=o0))
        close_before = None
    else:
        tcp0 = pre - np.array([0.0, 0.0, -1.0]) * float(rng.uniform(0.03, 0.06))
        tcp0 = tcp0 + np.append(rng.uniform(-0.02, 0.02, size=2), 0.0)
        start(scene, tcp0, o0, FINGERS)
        _open(robot, tcp0, o0, opening)
        moves += [
            Move(pre, float(rng.uniform(0.6, 0.9)), label="approach", orientation=o0),
            Move(target, float(rng.uniform(0.6, 0.8)), label="approach", orientation=o0),
        ]
        close_before = len(moves)
        moves.append(Move(target, float(rng.uniform(0.7, 0.9)), label="approach", orientation=o0))
    # a person turning a knob presses it onto its seat (5–10 N along the axis, into the
    # mechanism); the fingers' grip alone carries only ≈ 1 Nm, below the 2 Nm threshold
    axial = -float(rng.uniform(5.0, 10.0)) * axis if env != "lever" else np.zeros(3)
    # the turn: one via point per control period on the arc (minimum-jerk in the angle)
    u = np.arange(1, n_turn + 1) / n_turn
    s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
    start_tcp = Pose(target, o0)
    turn_first = len(moves)
    for si in s:
        p = _arc(pivot, axis, start_tcp, float(si) * angle)
        moves.append(
            Move(
                p.position,
                dt * human.speed,
                axial,
                stiffness=stiffness,
                damping=damping,
                label="turn",
                orientation=p.quaternion,
            )
        )
    end_tcp = _arc(pivot, axis, start_tcp, angle)
    moves.append(
        Move(
            end_tcp.position,
            float(rng.uniform(0.15, 0.35)),
            np.zeros(3),  # the push eases off while the hand holds still
            stiffness=stiffness,
            damping=damping,
            label="turn",
            orientation=end_tcp.quaternion,
        )
    )
    open_before = len(moves)
    moves.append(
        Move(
            end_tcp.position,
            float(rng.uniform(0.4, 0.6)),
            stiffness=stiffness,
            damping=damping,
            label="retreat",
            orientation=end_tcp.quaternion,
        )
    )
    back = end_tcp.position - float(rng.uniform(0.05, 0.07)) * end_tcp.rotation_matrix[:, 2]
    moves.append(
        Move(back, float(rng.uniform(0.5, 0.7)), label="retreat", orientation=end_tcp.quaternion)
    )
    moves.append(
        Move(
            back + np.array([0.0, 0.0, float(rng.uniform(0.03, 0.06))]),
            float(rng.uniform(0.3, 0.5)),
            label="retreat",
            hesitate=True,
            orientation=end_tcp.quaternion,
        )
    )

    # sample index after which each event's command is issued (no hesitation before them)
    steps = [max(1, round(human.duration(m.duration) / dt)) for m in moves]
    bounds = np.concatenate([[0], np.cumsum(steps)])
    close_at = None if close_before is None else int(bounds[close_before])
    open_at = int(bounds[open_before])
    turn_from, turn_to = int(bounds[turn_first]), int(bounds[open_before])
    angles: dict[str, float] = {}
    stopped = [pregrasped]
    before = world.joint_angle(iri)

    def hook(i: int, state: object) -> None:
        if i == close_at:
            robot.command_gripper(0.0, finger_speed, squeeze)
        if not stopped[0] and robot.held_body() is not None:
            _stop_fingers(robot, squeeze)
            stopped[0] = True
        if i == turn_from:
            angles["start"] = world.joint_angle(iri)
        if i == turn_to:
            angles["end"] = world.joint_angle(iri)
        if i == open_at:
            robot.command_gripper(opening, finger_speed)
        if on_sample is not None:
            on_sample(i, state)

    demo = teacher.guide(
        moves,
        label="turn",
        tool=tool_name,
        environment=env,
        on_sample=hook,
        attributes={
            "mechanism": iri,
            "axis": axis.tolist(),
            "pivot": pivot.tolist(),
            "angle": angle,
            "start_angle": theta0,
            "friction": friction,
            "joint_damping": joint_damping,
            "axial_force": float(np.linalg.norm(axial)),
            "pregrasped": pregrasped,
            "grasp_yaw": float(yaw),
            **grasp_point,
            "grasp_force": squeeze,
            "stiffness": [k_t, k_r],
            "angular_speed": speed,
            "speed": human.speed,
            "tremor": human.tremor,
        },
    )
    turned = angles["end"] - angles["start"]
    return demo.replace(
        attributes={
            **demo.attributes,
            "turned": turned,
            "turned_total": world.joint_angle(iri) - before,
        }
    )


def _stop_fingers(robot: PybulletRobot, force: float) -> None:
    """Hold the fingers where they stopped on the handle (a real gripper stops at the
    object; the fingers' collisions with a fixed handle are off, see ``PybulletRobot``)."""
    robot.command_gripper(max(robot.state().gripper_width - 0.01, 0.0), 0.05, force)


def _open(robot: PybulletRobot, tcp: NDArray, orientation: NDArray, opening: float) -> None:
    """Open the hand at rest at ``tcp`` (set-up before the recording)."""
    robot.reset(robot.state().joint_positions, gripper_width=opening)
    robot.command_gripper(opening)
    robot.command_impedance(Pose(tcp, orientation), None, *_free())
    robot.step(10)


def _free() -> tuple[NDArray, NDArray]:
    from .teacher import FREE_DAMPING, FREE_STIFFNESS

    return FREE_STIFFNESS, FREE_DAMPING


__all__ = ["ENVIRONMENTS", "MECHANISMS", "TOOLS", "turn"]
