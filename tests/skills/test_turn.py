"""Offline expansion of the turn skill (no simulation)."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from fof_framework.kb import SkillError


def test_turn_expands_to_grasp_rotate_release(kb, expand, world) -> None:
    _, plan = expand("turn", mechanism="vw:valve", angle=math.pi / 2)
    calls = plan.calls
    assert plan.old_position == pytest.approx(0.0) and plan.angle == pytest.approx(math.pi / 2)
    assert [c.name for c in calls] == [
        "open_gripper",
        "planned_motion",
        "cartesian_path",
        "close_gripper",
        "motion_force_path",
        "open_gripper",
        "cartesian_path",
    ]
    handle = kb.handle_pose("vw:valve")
    grasp = world(calls[2].params["poses"][-1])
    assert np.allclose(grasp.position, handle.position + np.array([0.0, 0.0, 0.01]))
    assert world(calls[1].params["target"]).position[2] > grasp.position[2] + 0.05
    turn = calls[4].params
    poses, wrenches = turn["poses"], turn["wrenches"]
    assert np.all(wrenches == 0.0)
    assert turn["stiffness"][3:] == pytest.approx([150.0] * 3)
    # 0.5 rad/s at 100 Hz: π/2 takes ~3.1 s
    assert len(poses) == pytest.approx(math.pi / 2 / 0.5 * 100 + 1 + 30, abs=2)


def test_rotated_poses_keep_the_tcp_on_a_circle_about_the_axis(kb, expand) -> None:
    skill, plan = expand("turn", mechanism="vw:valve", angle=math.pi / 2)
    poses = plan.calls[4].params["poses"]
    pivot = kb.handle_pose("vw:valve").position
    axis = kb.world_pose("vw:valve").rotation_matrix @ np.asarray(kb.mechanism("vw:valve").axis)
    radii, heights = [], []
    for pose in poses:
        offset = pose.position - pivot
        heights.append(float(offset @ axis))
        radii.append(float(np.linalg.norm(offset - (offset @ axis) * axis)))
    assert np.ptp(radii) < 1e-9 and np.ptp(heights) < 1e-9
    # the TCP's x axis turns by the commanded angle about the joint axis
    x0, x1 = poses[0].rotation_matrix[:, 0], poses[-1].rotation_matrix[:, 0]
    assert math.atan2(float(np.cross(x0, x1) @ axis), float(x0 @ x1)) == pytest.approx(math.pi / 2)
    # an off-axis grasp point stays on its circle too
    rotation_about = sys.modules[type(skill).__module__].rotation_about

    point = pivot + np.array([0.03, 0.0, 0.01])
    for phi in np.linspace(0.0, math.pi, 7):
        moved = rotation_about(pivot, axis, phi).transform_point(point)
        assert np.linalg.norm((moved - pivot)[:2]) == pytest.approx(0.03)
        assert moved[2] == pytest.approx(point[2])


def test_departure_follows_the_turned_handle(expand, world) -> None:
    _, plan = expand("turn", mechanism="vw:valve", angle=math.pi / 2)
    turned = plan.calls[4].params["poses"][-1]
    depart = [world(t) for t in plan.calls[6].params["poses"]]
    assert abs(float(depart[0].quaternion @ turned.quaternion)) == pytest.approx(1.0, abs=1e-6)
    assert depart[-1].position[2] > turned.position[2] + 0.05


def test_turn_beyond_the_limits_is_rejected(expand) -> None:
    with pytest.raises(SkillError, match=r"vw:valve.*outside its limits"):
        expand("turn", mechanism="vw:valve", angle=4.0)
    with pytest.raises(SkillError, match="outside its limits"):
        expand("turn", mechanism="vw:valve", angle=-3.5)


def test_collision_scene_holds_the_handle_at_its_angle(kb) -> None:
    from fof_framework.planning import CollisionScene, RobotModel

    kb.set_joint_position("vw:valve", 1.0)
    scene = CollisionScene.from_kb(kb, RobotModel(base_pose=kb.world_pose("vw:robot")))
    assert scene.part_names == ["vw:valve/handle"]
    assert "vw:valve" in scene.object_names
    pose = scene.object_pose("vw:valve/handle")
    assert pose.is_close(kb.handle_pose("vw:valve"), atol=1e-9)
    assert pose.position[2] == pytest.approx(kb.world_pose("vw:valve").position[2] + 0.035)
    assert 2 * math.atan2(pose.quaternion[2], pose.quaternion[3]) == pytest.approx(1.0)
