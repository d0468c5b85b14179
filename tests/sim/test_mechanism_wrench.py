"""The simulated wrist sensor sees the wrench on a held mechanism handle (vw:valve)."""

from __future__ import annotations

import math

import numpy as np
import pybullet as pb
import pytest

from fof_framework.geometry import Pose, quaternion_from_matrix
from fof_framework.kb import KnowledgeBase
from fof_framework.sim import PybulletRobot, SimWorld

from ..conftest import REPO

pytestmark = pytest.mark.sim

WORKCELL = REPO / "ontology" / "workcells" / "variable_workstation.ttl"


def _grasp_valve(friction: float) -> tuple[SimWorld, PybulletRobot, int, Pose]:
    """A robot that has grasped the valve knob from the top; joint friction in Nm."""
    kb = KnowledgeBase()
    kb.load(WORKCELL)
    world = SimWorld(kb)
    robot = PybulletRobot(world, dt=4e-3)
    body, c = world.body_of("vw:valve"), world.client
    pb.setJointMotorControl2(
        body, 0, pb.VELOCITY_CONTROL, targetVelocity=0.0, force=friction, physicsClientId=c
    )
    top = np.asarray(pb.getLinkState(body, 0, computeForwardKinematics=1, physicsClientId=c)[4])
    handle = kb.design(kb.mechanism("vw:valve").handle_design)
    tcp = top + np.array([0.0, 0.0, handle.geometry.half_height() - 0.01])
    down = robot.state().tcp_pose.quaternion
    robot.command_gripper(0.6)
    robot.move_tcp(Pose(tcp + np.array([0.0, 0.0, 0.08]), down), 1.0, 0.2)
    robot.move_tcp(Pose(tcp, down), 0.8, 0.3)
    robot.command_gripper(0.0, 0.1, 30.0)
    for _ in range(200):
        robot.step()
        if robot.held_body() is not None:
            break
    assert robot.held_body() == body
    robot.command_gripper(max(robot.state().gripper_width - 0.01, 0.0), 0.05, 30.0)
    robot.step(25)
    return world, robot, body, robot.state().tcp_pose


def test_holding_the_knob_still_reads_zero() -> None:
    _, robot, _, tcp = _grasp_valve(1.0)
    robot.command_impedance(tcp)
    robot.step(100)
    w = robot.state().wrench
    assert np.linalg.norm(w[:3]) < 0.5
    assert np.linalg.norm(w[3:]) < 0.1


def test_pressing_down_on_the_knob_reads_the_push() -> None:
    _, robot, _, tcp = _grasp_valve(1.0)
    robot.command_impedance(tcp, np.array([0.0, 0.0, -10.0, 0.0, 0.0, 0.0]))
    robot.step(150)
    w = robot.state().wrench
    assert w[2] == pytest.approx(-10.0, rel=0.15)
    assert np.linalg.norm(w[:2]) < 1.0


@pytest.mark.xfail(
    strict=True,
    reason="held through the grasp constraint, pybullet's joint friction motor does not resist "
    "(0.04 Nm read); the teaching simulator therefore holds handles by friction",
)
def test_turning_against_joint_friction_reads_the_friction_torque() -> None:
    friction = 1.0
    world, robot, _, tcp = _grasp_valve(friction)
    r0 = tcp.rotation_matrix
    angle, n = 0.6, 500  # 0.6 rad in 2 s
    torques = []
    for i in range(1, n + 1):
        a = angle * i / n
        rz = np.array(
            [[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0, 0, 1]]
        )
        robot.command_impedance(Pose(tcp.position, quaternion_from_matrix(rz @ r0)))
        robot.step()
        if n // 4 < i < 3 * n // 4:
            torques.append(robot.state().wrench[5])
    assert world.joint_angle("vw:valve") > 0.3
    assert np.median(np.abs(torques)) == pytest.approx(friction, rel=0.3)
