"""Offline expansion of press_and_slide, push, contour and hand_over (no simulation)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.geometry import Pose
from fof_framework.kb import SkillError
from fof_framework.skill_support import FORCE_RAMP_TIME, PROFILE_RATE


def test_press_and_slide_slides_on_the_paper(expand) -> None:
    _, plan = expand("press_and_slide", target="vw:paper", length=0.1)
    calls = plan.calls
    assert [c.name for c in calls] == [
        "close_gripper",
        "planned_motion",
        "cartesian_move",
        "motion_force_path",
        "cartesian_move",
        "cartesian_move",
    ]
    assert calls[2].params["stop_on_contact"] and calls[4].params["stop_on_contact"]
    path = calls[3].params
    wrenches = np.asarray(path["wrenches"])
    ramp = round(FORCE_RAMP_TIME * PROFILE_RATE) + 1
    assert wrenches[ramp:-ramp, 2] == pytest.approx(-10.0)
    assert wrenches[0, 2] == 0.0 and wrenches[-1, 2] == 0.0
    start, end = path["poses"][0].position, path["poses"][-1].position
    np.testing.assert_allclose(end - start, [0.1, 0.0, 0.0], atol=1e-9)
    assert start[2] == pytest.approx(0.751 + 0.01)  # paper top + fingertip reach


def test_push_approaches_beside_the_object(kb, expand) -> None:
    _, plan = expand("push", object="vw:box_1", distance=0.05, direction_deg=90.0)
    calls = plan.calls
    np.testing.assert_allclose(plan.direction, [0.0, 1.0, 0.0], atol=1e-12)
    assert [c.name for c in calls] == ["close_gripper", "planned_motion"] + ["cartesian_move"] * 4
    box = kb.world_pose("vw:box_1").position
    contact, push = calls[3].params, calls[4].params["target"].position
    assert contact["stop_on_contact"] and contact["force_threshold"] < 1.0
    pre = calls[2].params["target"].position
    assert pre[1] < box[1] - 0.03 - 0.019 and abs(pre[0] - box[0]) < 1e-9  # beside, -y
    assert pre[2] == pytest.approx(box[2] - 0.03 + 0.02)  # a third of the 6 cm height
    assert push[1] - contact["target"].position[1] == pytest.approx(0.03)
    # the fingers' front (tool x) points along the push direction
    tool_x = Pose(pre, calls[2].params["target"].quaternion).rotation_matrix[:, 0]
    np.testing.assert_allclose(tool_x, [0.0, 1.0, 0.0], atol=1e-9)


def test_contour_follows_the_chosen_face(expand) -> None:
    _, plan = expand("contour", target="vw:housing_storage", edge="-y")
    calls = plan.calls
    assert [c.name for c in calls][-2:] == ["motion_force_path", "cartesian_move"]
    # the closed fingers' front (tool x) faces the -y face: the normal is -y
    tool_x = calls[4].params["poses"][0].rotation_matrix[:, 0]
    np.testing.assert_allclose(tool_x, [0.0, 1.0, 0.0], atol=1e-9)
    poses = calls[4].params["poses"]
    start, end = poses[0].position, poses[-1].position
    assert end[0] - start[0] == pytest.approx(0.4 - 0.03)
    assert start[1] == pytest.approx(0.38 - 0.05 - 0.019)
    assert 0.76 <= start[2] < 0.77  # beside the 0.75..0.77 plate
    wrenches = np.asarray(calls[4].params["wrenches"])
    assert wrenches[:, 1].max() == pytest.approx(5.0) and wrenches[-1, 1] == 0.0
    assert calls[4].params["stiffness"][1] < 100.0  # soft along the normal


def test_contour_rejects_bad_edges_and_flat_targets(expand) -> None:
    with pytest.raises(SkillError, match="edge must be one of"):
        expand("contour", target="vw:fixture", edge="z")
    with pytest.raises(SkillError, match="fingers cannot touch its side"):
        expand("contour", target="vw:paper", edge="+x")


def test_hand_over_needs_a_held_object(kb, expand) -> None:
    with pytest.raises(SkillError, match="holds nothing"):
        expand("hand_over")
    kb.attach_to_gripper("vw:housing_1", "vw:gripper")
    _, plan = expand("hand_over", pull_threshold=4.0, timeout=10.0)
    calls = plan.calls
    assert kb.qname(plan.artifact) == "vw:housing_1"
    assert [c.name for c in calls] == ["wait_for_pull", "open_gripper", "cartesian_move"]
    assert calls[0].params == {"threshold": 4.0, "timeout": 10.0}
    tcp = kb.world_pose("vw:gripper") @ kb.tcp_transform("vw:gripper")
    back = calls[2].params["target"].position
    assert back[2] - tcp.position[2] == pytest.approx(0.05)  # tool points down: back = up
