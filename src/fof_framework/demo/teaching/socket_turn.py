"""Turning with a hand-held tool: a square bar turning a socket, like a socket wrench on a
screw (thesis 4.3.3, "Screw Tightening": a grasped socket-wrench insert tightens an M8
screw) — the *turn* skill demonstrated with a tool instead of the bare fingers.

The socket is a square cup (inner side 20.8 mm, 20 mm deep, 8 mm walls) on a revolute
joint about the vertical axis, standing at the valve's place (the valve waits beside
the table). The teacher lowers the held bar (``bar``, 20 × 20 mm) into it lined up by
eye, presses it onto the bottom (5–10 N along the axis), turns it 30–120° — the bar's
flanks push on the socket's walls, so the wrist feels the turning torque through real
contacts — eases off and pulls it out. The socket's joint friction (a velocity motor,
1–2.5 Nm) acts normally here: no grasp constraint is involved.

The cup is a compound pybullet shape (four walls and a floor) made here, not a KB design:
the KB's geometry kinds (box, cylinder, convex-hulled mesh for movable bodies) cannot
describe a movable hollow part.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pybullet as pb

from ...geometry import Pose, quaternion_from_matrix
from ..model import Demonstration
from .scene import (
    DESCENT_DAMPING,
    DESCENT_STIFFNESS,
    TOOLS,
    Scene,
    in_frame,
    make_teacher,
    rotation_about,
    start,
    tool_orientation,
)
from .teacher import Move

INNER = 0.0208
"""Inner side of the square cup, m (0.8 mm wider than the bar)."""
WALL = 0.008
DEPTH = 0.02
FLOOR = 0.004
BASE_HEIGHT = 0.03
"""The static pedestal the cup turns on, m (its top is the cup's joint plane)."""
_SOCKET = "teaching_socket"


def socket_body(scene: Scene, site: np.ndarray) -> int:
    """The socket multibody (created on first use) placed at ``site`` (x, y) on the table."""
    c = scene.world.client
    table = scene.surface_z["table"]
    base_pose = [float(site[0]), float(site[1]), table + BASE_HEIGHT / 2]
    body = scene.props.get(_SOCKET)
    if body is None:
        half_outer = INNER / 2 + WALL
        shapes, positions = [], []
        for sx, sy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            extents = [WALL / 2, half_outer, DEPTH / 2] if sx else [half_outer, WALL / 2, DEPTH / 2]
            shapes.append(extents)
            offset = INNER / 2 + WALL / 2
            positions.append([sx * offset, sy * offset, FLOOR + DEPTH / 2])
        shapes.append([half_outer, half_outer, FLOOR / 2])
        positions.append([0.0, 0.0, FLOOR / 2])
        cup = pb.createCollisionShapeArray(
            [pb.GEOM_BOX] * len(shapes),
            halfExtents=shapes,
            collisionFramePositions=positions,
            physicsClientId=c,
        )
        cup_visual = pb.createVisualShapeArray(
            [pb.GEOM_BOX] * len(shapes),
            halfExtents=shapes,
            visualFramePositions=positions,
            rgbaColors=[[0.4, 0.4, 0.45, 1.0]] * len(shapes),
            physicsClientId=c,
        )
        base = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=[0.03, 0.03, BASE_HEIGHT / 2], physicsClientId=c
        )
        body = pb.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=base,
            basePosition=base_pose,
            linkMasses=[0.08],
            linkCollisionShapeIndices=[cup],
            linkVisualShapeIndices=[cup_visual],
            linkPositions=[[0.0, 0.0, BASE_HEIGHT / 2]],
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkInertialFramePositions=[[0.0, 0.0, FLOOR + DEPTH / 2]],
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkParentIndices=[0],
            linkJointTypes=[pb.JOINT_REVOLUTE],
            linkJointAxis=[[0.0, 0.0, 1.0]],
            physicsClientId=c,
        )
        pb.changeDynamics(body, 0, lateralFriction=0.6, physicsClientId=c)
        scene.props[_SOCKET] = body
    pb.resetBasePositionAndOrientation(body, base_pose, [0, 0, 0, 1], physicsClientId=c)
    return body


def park_socket(scene: Scene) -> None:
    """Put the socket (if it exists) beside the table, out of the way."""
    body = scene.props.get(_SOCKET)
    if body is not None:
        pb.resetBasePositionAndOrientation(
            body, [1.9, -1.1, 0.05], [0, 0, 0, 1], physicsClientId=scene.world.client
        )


def turn_socket(
    scene: Scene,
    rng: np.random.Generator,
    site: np.ndarray,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Lower the bar into the socket at ``site``, turn it by 30–120°, pull it out."""
    c = scene.world.client
    robot = scene.robot
    tool = TOOLS["bar"]
    site = np.asarray(site, dtype=float) + rng.uniform(-0.01, 0.01, size=2)
    body = socket_body(scene, site)
    theta0 = float(rng.uniform(-np.pi / 4, np.pi / 4))
    friction = float(rng.uniform(1.0, 2.5))
    pb.resetJointState(body, 0, theta0, 0.0, physicsClientId=c)
    pb.setJointMotorControl2(
        body, 0, pb.VELOCITY_CONTROL, targetVelocity=0.0, force=friction, physicsClientId=c
    )
    pb.changeDynamics(body, 0, jointDamping=float(rng.uniform(0.05, 0.3)), physicsClientId=c)
    top = scene.surface_z["table"] + BASE_HEIGHT
    floor = top + FLOOR
    axis = np.array([0.0, 0.0, 1.0])
    # lined up with the cup by eye (±1°), the bar's flats parallel to its walls
    yaw = theta0 + float(np.radians(rng.uniform(-1.0, 1.0)))
    o0 = tool_orientation(np.eye(3), yaw)
    bottom_tcp = tool.tcp_for_contact(np.array([*site, floor]), o0, axis)
    above = bottom_tcp + np.array([0.0, 0.0, DEPTH + float(rng.uniform(0.03, 0.05))])
    start(scene, above, o0, tool)
    teacher = make_teacher(scene, rng)
    human = teacher.human
    task = np.eye(3)
    soft, soft_d = in_frame(DESCENT_STIFFNESS, task), in_frame(DESCENT_DAMPING, task)
    k_r = float(rng.uniform(40.0, 70.0))
    firm = np.array([1500.0, 1500.0, 300.0, k_r, k_r, k_r])
    firm_d = np.array([120.0, 120.0, 60.0, 1.0, 1.0, 1.0])
    push = -float(rng.uniform(5.0, 10.0)) * axis
    entry = bottom_tcp + np.array([0.0, 0.0, DEPTH + 0.008])
    moves = [
        Move(entry, float(rng.uniform(0.6, 0.8)), label="approach", orientation=o0),
        Move(entry, float(rng.uniform(0.1, 0.2)), label="approach", orientation=o0),
        Move(
            bottom_tcp - 0.0015 * axis,
            float(rng.uniform(1.8, 2.2)),
            label="approach",
            stiffness=soft,
            damping=soft_d,
            orientation=o0,
        ),
        Move(bottom_tcp, float(rng.uniform(0.2, 0.3)), push, firm, "turn", firm_d, orientation=o0),
    ]
    magnitude = float(rng.uniform(np.radians(30.0), np.radians(120.0)))
    angle = magnitude * (1.0 if rng.random() < 0.5 else -1.0)
    speed = float(rng.uniform(np.radians(40.0), np.radians(90.0)))
    n_turn = max(10, round(magnitude / speed / robot.dt))
    u = np.arange(1, n_turn + 1) / n_turn
    for s in u * u * u * (10.0 + u * (-15.0 + 6.0 * u)):
        r = rotation_about(axis, float(s) * angle)
        o = quaternion_from_matrix(r @ Pose(bottom_tcp, o0).rotation_matrix)
        moves.append(
            Move(bottom_tcp, robot.dt * human.speed, push, firm, "turn", firm_d, orientation=o)
        )
    o_end = moves[-1].orientation
    moves += [
        Move(
            bottom_tcp, float(rng.uniform(0.15, 0.3)), push, firm, "turn", firm_d, orientation=o_end
        ),
        Move(
            bottom_tcp,
            float(rng.uniform(0.15, 0.25)),
            np.zeros(3),
            firm,
            "turn",
            firm_d,
            orientation=o_end,
        ),
        Move(entry, float(rng.uniform(0.6, 0.8)), label="retreat", orientation=o_end),
        Move(
            entry + np.array([0.0, 0.0, 0.03]),
            float(rng.uniform(0.3, 0.5)),
            label="retreat",
            hesitate=True,
            orientation=o_end,
        ),
    ]
    before = pb.getJointState(body, 0, physicsClientId=c)[0]
    demo = teacher.guide(
        moves,
        label="turn",
        tool=tool.name,
        environment="socket",
        on_sample=on_sample,
        attributes={
            "angle": angle,
            "start_angle": theta0,
            "friction": friction,
            "axial_force": float(np.linalg.norm(push)),
            "stiffness_rot": k_r,
            "speed": human.speed,
        },
    )
    turned = pb.getJointState(body, 0, physicsClientId=c)[0] - before
    park_socket(scene)
    return demo.replace(attributes={**demo.attributes, "turned": float(turned)})


__all__ = ["park_socket", "socket_body", "turn_socket"]
