"""RobotModel: FK against pybullet, Jacobian, IK round trips and unreachable targets."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from fof_framework.geometry import Pose
from fof_framework.planning import Q_HOME, RobotModel, UnreachableError
from fof_framework.planning.model import default_urdf


def test_fk_matches_pybullet_link_frames() -> None:
    base = Pose.from_xyz_quat([-0.6, 0.1, 0.75], [0.0, 0.0, np.sin(0.3), np.cos(0.3)])
    model = RobotModel(base_pose=base)
    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(
            str(default_urdf()),
            base.position.tolist(),
            base.quaternion.tolist(),
            useFixedBase=True,
            physicsClientId=client,
        )
        links = {
            pb.getJointInfo(body, j, physicsClientId=client)[12].decode(): j
            for j in range(pb.getNumJoints(body, physicsClientId=client))
        }
        rng = np.random.default_rng(7)
        for _ in range(10):
            q = model.random_q(rng)
            for j in range(7):
                pb.resetJointState(body, j, q[j], physicsClientId=client)
            for finger in ("panda_leftfinger", "panda_rightfinger"):
                pb.resetJointState(
                    body, links[finger], model.finger_opening, physicsClientId=client
                )
            for link, j in links.items():
                state = pb.getLinkState(
                    body, j, computeForwardKinematics=True, physicsClientId=client
                )
                pose = model.frame_pose(q, link)
                assert np.linalg.norm(np.array(state[4]) - pose.position) <= 1e-6, link
                rot = np.array(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
                assert np.abs(rot - pose.rotation_matrix).max() <= 1e-6, link
            flange = pb.getLinkState(
                body, links["panda_hand"], computeForwardKinematics=True, physicsClientId=client
            )
            assert np.allclose(model.fk(q).position, flange[4], atol=1e-6)
    finally:
        pb.disconnect(client)


def test_tcp_is_offset_along_flange_z(model: RobotModel) -> None:
    flange, tcp = model.fk(Q_HOME), model.tcp(Q_HOME)
    expected = flange.position + flange.rotation_matrix[:, 2] * 0.1034
    assert np.allclose(tcp.position, expected, atol=1e-9)
    assert tcp.position[2] < flange.position[2]  # home points down


def test_jacobian_matches_finite_differences(model: RobotModel) -> None:
    q = Q_HOME + 0.1
    jac = model.jacobian(q)
    assert jac.shape == (6, 7)
    eps = 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = eps
        dv = (model.tcp(q + dq).position - model.tcp(q - dq).position) / (2 * eps)
        assert np.allclose(jac[:3, i], dv, atol=1e-5)


def test_joint_limits(model: RobotModel) -> None:
    lower, upper = model.joint_limits()
    assert lower.shape == upper.shape == (7,)
    assert np.all(lower < upper)
    assert upper[3] == pytest.approx(0.0)


def test_ik_round_trip_random_reachable_poses(model: RobotModel) -> None:
    rng = np.random.default_rng(3)
    for k in range(20):
        target = model.tcp(model.random_q(rng))
        q = model.ik(target, rng=k)
        assert model.within_limits(q)
        reached = model.tcp(q)
        assert np.linalg.norm(reached.position - target.position) <= 1e-4
        rel = reached.inverse() @ target
        angle = 2 * np.arccos(min(1.0, abs(rel.quaternion[3])))
        assert angle <= 1e-3


def test_ik_flange_frame_and_determinism(model: RobotModel) -> None:
    target = model.fk(Q_HOME + np.array([0.2, 0.1, -0.1, 0.2, 0.1, -0.2, 0.3]))
    a = model.ik(target, frame="flange", rng=1, q0=np.zeros(7))
    b = model.ik(target, frame="flange", rng=1, q0=np.zeros(7))
    assert np.array_equal(a, b)
    assert np.linalg.norm(model.fk(a).position - target.position) <= 1e-4


def test_ik_unreachable_names_target_and_residual(model: RobotModel) -> None:
    far = Pose.from_xyz_quat(model.base_pose.position + np.array([2.0, 0.0, 0.0]))
    with pytest.raises(UnreachableError) as info:
        model.ik(far, name="vw:housing_1 grasp", restarts=3)
    message = str(info.value)
    assert "vw:housing_1 grasp" in message and "residual" in message
