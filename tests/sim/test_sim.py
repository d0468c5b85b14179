"""pybullet simulation: scene from the KB, wrist wrench, gripper, impedance (Eq. 7.1)."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from fof_framework.constants import HOLDING, MOVING, NO_OBJECT, SAMPLE_WIDTH
from fof_framework.geometry import Pose
from fof_framework.kb import KnowledgeBase
from fof_framework.kb.namespaces import FOF
from fof_framework.sim import HOME, MAX_OPENING, PybulletRobot, SimWorld

pytestmark = pytest.mark.sim

PRESS_SPOT = np.array([-0.3, 0.0])  # free table top (no object within 0.07 m)
TABLE_TOP = 0.75
SOFT_Z = np.array([1500.0, 1500.0, 0.0, 60.0, 60.0, 60.0])  # no spring along z: pure force


@pytest.fixture
def world(kb: KnowledgeBase):
    with SimWorld(kb) as w:
        yield w


@pytest.fixture
def robot(world: SimWorld) -> PybulletRobot:
    return PybulletRobot(world)


def _down(robot: PybulletRobot) -> np.ndarray:
    return np.array(robot.state().tcp_pose.quaternion)


def _free_body_check(world: SimWorld, robot: PybulletRobot, env: int) -> np.ndarray:
    """Tool-on-environment wrench from the environment body's side of the contacts."""
    origin = robot.state().flange_pose.position
    force = np.zeros(3)
    moment = np.zeros(3)
    tool = robot.held_body()
    for other in (robot.body, tool):
        if other is None:
            continue
        for c in world.contacts(env, other):  # force_on_a = force on the environment
            if other == robot.body and c.link_b not in (robot.hand, *robot.fingers):
                continue
            force += c.force_on_a
            moment += np.cross(c.position_on_b - origin, c.force_on_a)
    return np.concatenate([force, moment])


# ---------------------------------------------------------------------- scene


def test_every_designed_artifact_is_a_body_at_its_kb_pose(kb: KnowledgeBase, world: SimWorld):
    designed = [
        a
        for a in kb.artifacts()
        if kb.design_of(a) is not None and not kb.is_instance(a, FOF.Robot)
    ]
    assert len(designed) >= 15
    for artifact in designed:
        body = world.body_of(artifact)
        assert world.artifact_of(body) == artifact
        expected = kb.world_pose(artifact)
        got = world.pose_of(artifact)
        assert np.abs(got.position - expected.position).max() <= 1e-6, kb.qname(artifact)
        assert got.is_close(expected, atol=1e-6), kb.qname(artifact)
        design = kb.design(kb.design_of(artifact))
        assert world.mass_of(body) == pytest.approx(design.mass)
        assert world.is_static(body) == (design.mass == 0.0)
        dyn = pb.getDynamicsInfo(body, -1, physicsClientId=world.client)
        assert dyn[1] == pytest.approx(design.friction)
        assert dyn[6] == 0.0 and dyn[7] == 0.0  # rolling, spinning friction off
    assert world.mass_of(world.body_of("vw:table")) == 0.0


def test_robot_base_at_kb_pose_and_home_matches_gripper_frame(kb: KnowledgeBase, world):
    assert world.robot_iri == kb.iri("vw:robot")
    base = world.pose_of("vw:robot")
    assert np.abs(base.position - kb.world_pose("vw:robot").position).max() <= 1e-6
    robot = PybulletRobot(world)
    state = robot.state()
    # HOME reproduces the KB's flange pose of the gripper (home configuration)
    assert state.flange_pose.is_close(kb.world_pose("vw:gripper"), atol=1e-3)
    offset = state.flange_pose.inverse() @ state.tcp_pose
    assert np.allclose(offset.position, [0.0, 0.0, 0.1034], atol=1e-9)
    assert state.sample().shape == (SAMPLE_WIDTH,)
    assert state.gripper_width == pytest.approx(1.0, abs=1e-6)
    assert state.grasp_status == NO_OBJECT


def test_placeholder_inertias_are_replaced(world: SimWorld):
    for link in range(pb.getNumJoints(world.robot_id, physicsClientId=world.client)):
        inertia = pb.getDynamicsInfo(world.robot_id, link, physicsClientId=world.client)[2]
        assert max(inertia) < 0.05


def test_objects_resting_on_surfaces_stay_put(kb: KnowledgeBase, world: SimWorld):
    PybulletRobot(world)  # the arm holds its home pose meanwhile
    start = {a: world.pose_of(a).position for a in world.bodies}
    world.step(1000)  # 1 s
    for artifact, position in start.items():
        drift = np.linalg.norm(world.pose_of(artifact).position - position)
        assert drift < 1e-3, f"{kb.qname(artifact)} drifted {drift * 1e3:.2f} mm"


def test_sync_from_kb_replaces_bodies(kb: KnowledgeBase, world: SimWorld):
    body = world.body_of("vw:box_1")
    world.set_pose(body, Pose.from_xyz_quat([0.5, 0.3, 1.0]))
    world.step(10)
    world.sync_from_kb()
    assert (
        np.abs(world.pose_of("vw:box_1").position - kb.world_pose("vw:box_1").position).max() < 1e-9
    )


def test_worlds_are_independent(kb: KnowledgeBase):
    with SimWorld(kb) as a, SimWorld(kb) as b:
        assert a.client != b.client
        a.set_pose(a.body_of("vw:housing_1"), Pose.from_xyz_quat([0.3, 0.0, 1.2]))
        a.step(100)
        b.step(100)
        assert a.pose_of("vw:housing_1").position[2] < 1.2
        assert (
            np.linalg.norm(
                b.pose_of("vw:housing_1").position - kb.world_pose("vw:housing_1").position
            )
            < 1e-3
        )
    assert not a._connected and not b._connected


# ---------------------------------------------------------------------- wrench


def test_free_motion_wrench_is_zero(robot: PybulletRobot):
    start = robot.state().tcp_pose
    target = Pose(start.position + np.array([0.05, -0.05, -0.05]), start.quaternion)
    robot.command_impedance(target)
    for _ in range(200):
        robot.step()
        w = robot.state().wrench
        assert np.linalg.norm(w[:3]) < 0.5 and np.linalg.norm(w[3:]) < 0.2


def test_pressing_on_the_table_reads_minus_10_newton(world: SimWorld, robot: PybulletRobot):
    down = _down(robot)
    robot.command_gripper(0.0)
    robot.move_tcp(Pose(np.array([*PRESS_SPOT, 0.80]), down), duration=1.2)
    assert np.linalg.norm(robot.state().wrench) < 1e-9  # no contact yet
    robot.command_impedance(
        Pose(np.array([*PRESS_SPOT, 0.70]), down),
        wrench=np.array([0.0, 0.0, -10.0, 0.0, 0.0, 0.0]),
        stiffness=SOFT_Z,
    )
    robot.step(400)
    wrench = robot.state().wrench
    assert wrench[2] < 0.0
    assert wrench[2] == pytest.approx(-10.0, abs=1.0)
    table = world.body_of("vw:table")
    check = _free_body_check(world, robot, table)
    assert np.abs(robot.measure_wrench() - check).max() <= 1e-3
    assert abs(check[2] + 10.0) < 1.0


def test_wrench_matches_the_free_body_of_a_pressed_box(world: SimWorld, robot: PybulletRobot):
    """Independent check: the box's equilibrium F_tool→box = −(F_support→box + m g)."""
    down = _down(robot)
    robot.command_gripper(0.0)
    box = world.body_of("vw:box_1")
    top = world.pose_of(box).position
    robot.move_tcp(Pose(top + np.array([0.0, 0.0, 0.06]), down), duration=1.2)
    robot.command_impedance(
        Pose(top, down), wrench=np.array([0.0, 0.0, -10.0, 0.0, 0.0, 0.0]), stiffness=SOFT_Z
    )
    robot.step(400)
    support = sum(
        (c.force_on_a for c in world.contacts(box) if c.body_b != robot.body), np.zeros(3)
    )
    weight = np.array([0.0, 0.0, -9.81 * world.mass_of(box)])
    tool_on_box = -(support + weight)
    assert np.abs(robot.measure_wrench()[:3] - tool_on_box).max() <= 1e-3
    assert robot.state().force[2] == pytest.approx(-10.0, abs=1.0)


# ---------------------------------------------------------------------- gripper


def test_gripper_open_close(robot: PybulletRobot):
    assert robot.state().gripper_width == pytest.approx(1.0, abs=1e-3)
    robot.command_gripper(0.0, speed=0.1)
    robot.step(10)
    assert robot.state().grasp_status == MOVING
    robot.step(300)
    state = robot.state()
    assert state.gripper_width < 0.02
    assert state.grasp_status == NO_OBJECT
    robot.command_gripper(1.0, speed=0.2)
    robot.step(200)
    assert robot.state().gripper_width == pytest.approx(1.0, abs=0.01)


def _pick_housing(kb: KnowledgeBase, robot: PybulletRobot, name: str = "vw:housing_1") -> Pose:
    grasp = kb.world_pose(name) @ kb.grasp_set(kb.design_of(name))[0].pose
    above = Pose(grasp.position + np.array([0.0, 0.0, 0.1]), grasp.quaternion)
    robot.move_tcp(above, duration=1.2)
    robot.move_tcp(grasp, duration=0.6)
    robot.command_gripper(0.0, speed=0.1, force=20.0)
    robot.step(150)
    return above


def test_grasp_housing_payload_compensation_and_contact(
    kb: KnowledgeBase, world: SimWorld, robot: PybulletRobot
):
    housing = world.body_of("vw:housing_1")
    above = _pick_housing(kb, robot)
    state = robot.state()
    assert state.grasp_status == HOLDING
    assert robot.held_body() == housing
    width = kb.design(kb.design_of("vw:housing_1")).geometry.size[1]
    assert state.gripper_width == pytest.approx(width / MAX_OPENING, abs=0.03)
    # lift and hold still: payload weight is compensated
    z0 = world.pose_of(housing).position[2]
    robot.move_tcp(above, duration=0.6, settle=0.3)
    assert world.pose_of(housing).position[2] > z0 + 0.09
    state = robot.state()
    assert state.grasp_status == HOLDING
    assert np.linalg.norm(state.force) < 0.5
    # press the held housing on the table: the contact reaches the sensor
    spot = Pose(np.array([*PRESS_SPOT, TABLE_TOP + 0.06]), above.quaternion)
    robot.move_tcp(spot, duration=1.0)
    robot.command_impedance(
        Pose(spot.position - np.array([0.0, 0.0, 0.1]), spot.quaternion),
        wrench=np.array([0.0, 0.0, -5.0, 0.0, 0.0, 0.0]),
        stiffness=SOFT_Z,
    )
    robot.step(500)
    wrench = robot.state().wrench
    assert wrench[2] == pytest.approx(-5.0, abs=1.0)
    check = _free_body_check(world, robot, world.body_of("vw:table"))
    assert np.abs(robot.measure_wrench() - check).max() <= 1e-3
    # opening releases the housing
    robot.command_gripper(1.0)
    assert robot.held_body() is None
    robot.step(100)
    assert robot.state().grasp_status == NO_OBJECT


# ---------------------------------------------------------------------- control


def test_impedance_converges_to_a_target_5cm_away(robot: PybulletRobot):
    start = robot.state().tcp_pose
    target = Pose(start.position + np.array([0.03, 0.03, -0.0283]), start.quaternion)
    assert np.linalg.norm(target.position - start.position) == pytest.approx(0.05, abs=1e-3)
    robot.command_impedance(target)
    robot.step(round(2.0 / robot.dt))
    state = robot.state()
    assert np.linalg.norm(state.tcp_pose.position - target.position) < 3e-3
    assert (
        state.tcp_pose.is_close(target, atol=1e-2)
        or abs(float(state.tcp_pose.quaternion @ target.quaternion)) > 0.999
    )


def test_joint_position_control_and_reset(robot: PybulletRobot):
    lower, upper = robot.joint_limits()
    assert lower.shape == upper.shape == (7,)
    q = HOME + np.array([0.2, 0.1, -0.1, 0.2, 0.1, -0.2, 0.3])
    robot.command_gripper(0.5)
    robot.command_joint_positions(q)
    robot.step(round(2.0 / robot.dt))
    state = robot.state()
    assert np.abs(state.joint_positions - q).max() < 1e-2
    assert state.gripper_width == pytest.approx(0.5, abs=0.01)  # fingers keep their target
    robot.reset(HOME)
    assert np.allclose(robot.state().joint_positions, HOME, atol=1e-9)
    assert robot.dt == pytest.approx(4e-3) and robot.substeps == 4
