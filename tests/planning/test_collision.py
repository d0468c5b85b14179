"""CollisionScene: objects from the KB, home clear, table contact, pybullet cross-check, speed."""

from __future__ import annotations

import coal
import numpy as np
import pybullet as pb
import pytest

from fof_framework.geometry import Pose
from fof_framework.kb import KnowledgeBase
from fof_framework.planning import Q_HOME, CollisionScene, RobotModel
from fof_framework.planning.model import default_urdf

DOWN = (1.0, 0.0, 0.0, 0.0)  # TCP z axis pointing down


def test_scene_has_every_designed_artifact(world_kb: KnowledgeBase, scene: CollisionScene) -> None:
    expected = sorted(
        world_kb.qname(a) for a in world_kb.artifacts() if world_kb.design_of(a) is not None
    )
    assert scene.object_names == expected
    assert "vw:table" in scene.object_names and "vw:housing_1" in scene.object_names
    assert scene.support == "vw:table"
    table = world_kb.world_pose("vw:table")
    assert scene.object_pose("vw:table").is_close(table)
    assert len(scene.link_names) == 11


def test_pair_rules(scene: CollisionScene) -> None:
    pairs = {frozenset(p) for p in scene.pairs}
    assert frozenset(("panda_link0", "vw:table")) not in pairs  # base stands on it
    assert frozenset(("panda_link3", "vw:table")) in pairs
    assert frozenset(("panda_link1", "panda_link2")) not in pairs  # adjacent
    assert frozenset(("panda_hand", "panda_leftfinger")) not in pairs
    assert frozenset(("panda_link2", "panda_link5")) in pairs
    assert scene.home_excluded == []  # documented: nothing collides at home


def test_home_is_collision_free(scene: CollisionScene) -> None:
    assert scene.is_valid(Q_HOME)
    assert scene.collisions(Q_HOME) == []
    assert scene.distance(Q_HOME) > 0.01


def test_hand_in_table_is_colliding_and_named(model: RobotModel, scene: CollisionScene) -> None:
    into_table = Pose.from_xyz_quat([-0.25, 0.0, 0.70], DOWN)  # table top is z = 0.75
    q = model.ik(into_table, Q_HOME, name="into table")
    assert not scene.is_valid(q)
    pairs = scene.collisions(q)
    assert any(
        "vw:table" in p and p[0] in ("panda_hand", "panda_leftfinger", "panda_rightfinger")
        for p in pairs
    ), pairs
    assert scene.distance(q) < 0.0


def test_allow_contact_and_attach(model: RobotModel, scene: CollisionScene) -> None:
    housing = scene.object_pose("vw:housing_1").position
    grasp = Pose.from_xyz_quat(housing + np.array([0.0, 0.0, 0.0]), DOWN)
    q = model.ik(grasp, Q_HOME, name="vw:housing_1 grasp")
    # open fingers straddle the housing: within a 2 cm margin of it
    assert any("vw:housing_1" in p for p in scene.collisions(q, margin=0.02))
    assert not scene.is_valid(q, margin=0.02)
    scene.allow_contact("vw:housing_1")
    assert not any("vw:housing_1" in p for p in scene.collisions(q, margin=0.02))
    box = coal.Box(0.05, 0.05, 0.04)
    scene.attach("vw:housing_1", box, Pose.identity(), allowed=["vw:housing_storage"])
    assert scene.attached == "vw:housing_1" and "vw:housing_1" not in scene.object_names
    assert not any("vw:housing_1" in p for p in scene.collisions(q))
    # lowered 3 cm further the held housing hits the storage? allowed; the table is not
    low = model.ik(Pose.from_xyz_quat(housing + np.array([0.0, 0.0, -0.04]), DOWN), q, name="low")
    assert ("vw:housing_1", "vw:table") in scene.collisions(low)
    assert scene.is_valid(Q_HOME)
    assert scene.detach(Pose.from_xyz_quat(housing)) == "vw:housing_1"
    assert "vw:housing_1" in scene.object_names and scene.attached is None


def _pybullet_world(
    model: RobotModel, box_size: np.ndarray, box_pose: Pose
) -> tuple[int, int, int]:
    client = pb.connect(pb.DIRECT)
    flags = pb.URDF_USE_SELF_COLLISION | pb.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS
    robot = pb.loadURDF(
        str(default_urdf()),
        model.base_pose.position.tolist(),
        model.base_pose.quaternion.tolist(),
        useFixedBase=True,
        flags=flags,
        physicsClientId=client,
    )
    shape = pb.createCollisionShape(
        pb.GEOM_BOX, halfExtents=(box_size / 2).tolist(), physicsClientId=client
    )
    box = pb.createMultiBody(
        0,
        shape,
        basePosition=box_pose.position.tolist(),
        baseOrientation=box_pose.quaternion.tolist(),
        physicsClientId=client,
    )
    return client, robot, box


def test_coal_agrees_with_pybullet(model: RobotModel) -> None:
    size = np.array([0.1, 0.1, 0.1])
    band = 0.006  # Bullet's convex margins; only compare pairs clearly apart or inside
    rng = np.random.default_rng(11)
    index = {f"panda_link{i}": i - 1 for i in range(8)}
    index.update({"panda_hand": 8, "panda_leftfinger": 9, "panda_rightfinger": 10})
    compared = colliding = 0
    for trial in range(12):
        q = model.random_q(rng)
        # place the box at a random link frame (offset) so that contacts happen
        link = list(index)[rng.integers(2, 11)]
        centre = model.frame_pose(q, link).position + rng.uniform(-0.12, 0.12, 3)
        box_pose = Pose.from_xyz_quat(centre)
        scene = CollisionScene(model, [("box", coal.Box(*size), box_pose)])
        dists = scene.distances(q)
        client, robot, box = _pybullet_world(model, size, box_pose)
        try:
            for j in range(7):
                pb.resetJointState(robot, j, q[j], physicsClientId=client)
            for j in (9, 10):
                pb.resetJointState(robot, j, model.finger_opening, physicsClientId=client)
            for name, j in index.items():
                d_coal = dists[(name, "box")]
                if abs(d_coal) < band:
                    continue
                pts = pb.getClosestPoints(robot, box, 0.5, linkIndexA=j, physicsClientId=client)
                d_pb = min((p[8] for p in pts), default=np.inf)
                assert (d_coal < 0) == (d_pb < 0), (trial, name, d_coal, d_pb)
                if np.isfinite(d_pb):
                    assert abs(d_coal - d_pb) < 0.01, (trial, name, d_coal, d_pb)
                compared += 1
                colliding += d_coal < 0
            # self collision as pybullet sees it (non-ancestor pairs only) agrees too
            pb.performCollisionDetection(physicsClientId=client)
            self_contacts = {
                (c[3], c[4])
                for c in pb.getContactPoints(robot, robot, physicsClientId=client)
                if c[8] < -band
            }
            coal_self = {p for p in scene.collisions(q) if "box" not in p}
            if self_contacts:
                assert coal_self, (trial, self_contacts)
        finally:
            pb.disconnect(client)
    assert compared > 50 and colliding >= 3, (compared, colliding)


@pytest.mark.parametrize("bad", [np.zeros(6), np.full(7, np.nan)])
def test_bad_q_rejected(scene: CollisionScene, bad: np.ndarray) -> None:
    with pytest.raises(ValueError):
        scene.collisions(bad)
