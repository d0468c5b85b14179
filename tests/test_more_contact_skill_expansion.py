"""Offline expansion of press_and_slide, push, contour and hand_over (no simulation)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.geometry import Pose
from fof_framework.kb import SkillError
from fof_framework.primitive import PrimitiveRegistry, check_primitive
from fof_framework.skill import SkillRegistry


def _expand(kb, name: str, **params):
    registry = SkillRegistry.default()
    skill = registry.skill_class(name)()
    declaration = registry.get(name)
    values = {p.name: p.default for p in declaration.parameters if p.default is not None}
    values.update(
        {k: kb.iri(v) if isinstance(v, str) and ":" in v else v for k, v in params.items()}
    )
    return skill, skill.expand(values, kb)


def test_press_and_slide_slides_on_the_paper(kb) -> None:
    skill, calls = _expand(kb, "press_and_slide", target="vw:paper", length=0.1)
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
    assert wrenches[skill.sliding, 2] == pytest.approx(-10.0)
    assert wrenches[0, 2] == 0.0 and wrenches[-1, 2] == 0.0
    start, end = path["poses"][0].position, path["poses"][-1].position
    np.testing.assert_allclose(end - start, [0.1, 0.0, 0.0], atol=1e-9)
    assert start[2] == pytest.approx(0.751 + 0.01)  # paper top + fingertip reach


def test_push_approaches_beside_the_object(kb) -> None:
    _, calls = _expand(kb, "push", object="vw:box_1", distance=0.05, direction_deg=90.0)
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


def test_contour_follows_the_chosen_face(kb) -> None:
    skill, calls = _expand(kb, "contour", target="vw:housing_storage", edge="-y")
    assert [c.name for c in calls][-2:] == ["motion_force_path", "cartesian_move"]
    np.testing.assert_allclose(skill.normal, [0.0, -1.0, 0.0], atol=1e-9)
    poses = calls[4].params["poses"]
    start, end = poses[0].position, poses[-1].position
    assert end[0] - start[0] == pytest.approx(0.4 - 0.03)
    assert start[1] == pytest.approx(0.38 - 0.05 - 0.019)
    assert 0.76 <= start[2] < 0.77  # beside the 0.75..0.77 plate
    wrenches = np.asarray(calls[4].params["wrenches"])
    assert wrenches[:, 1].max() == pytest.approx(5.0) and wrenches[-1, 1] == 0.0
    assert calls[4].params["stiffness"][1] < 100.0  # soft along the normal


def test_contour_rejects_bad_edges_and_flat_targets(kb) -> None:
    with pytest.raises(SkillError, match="edge must be one of"):
        _expand(kb, "contour", target="vw:fixture", edge="z")
    with pytest.raises(SkillError, match="fingers cannot touch its side"):
        _expand(kb, "contour", target="vw:paper", edge="+x")


def test_hand_over_needs_a_held_object(kb) -> None:
    with pytest.raises(SkillError, match="holds nothing"):
        _expand(kb, "hand_over")
    kb.attach_to_gripper("vw:housing_1", "vw:gripper")
    _, calls = _expand(kb, "hand_over", pull_threshold=4.0, timeout=10.0)
    assert [c.name for c in calls] == ["wait_for_pull", "open_gripper", "cartesian_move"]
    assert calls[0].params == {"threshold": 4.0, "timeout": 10.0}
    tcp = kb.world_pose("vw:gripper") @ kb.tcp_transform("vw:gripper")
    back = calls[2].params["target"].position
    assert back[2] - tcp.position[2] == pytest.approx(0.05)  # tool points down: back = up


def test_wait_for_pull_conforms() -> None:
    assert check_primitive(PrimitiveRegistry.discover().get("wait_for_pull")) == []
