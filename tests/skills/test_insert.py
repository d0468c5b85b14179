"""Offline expansion of the insert skill (thesis Sec. 8.2.2; no simulation)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.kb import SkillError

PLACE = "vw:fixture_insert_place"


def _hold(kb, artifact: str, design: str) -> None:
    (grasp,) = kb.grasp_set(design)
    kb.attach_to_gripper(artifact, kb.equipped_tool(), grasp.pose)


def test_insert_expands_into_the_primitives_of_8_2_2(kb, expand, world) -> None:
    _hold(kb, "vw:motor_1", "vw:MotorDesign")
    _, plan = expand("insert", place=PLACE)
    calls = plan.calls
    assert kb.qname(plan.artifact) == "vw:motor_1" and kb.qname(plan.place) == PLACE
    assert [c.name for c in calls] == [
        "planned_motion",
        "cartesian_move",
        "motion_force_path",
        "open_gripper",
        "cartesian_move",
    ]
    contact, force_path, depart = calls[1].params, calls[2].params, calls[4].params
    assert contact["stop_on_contact"] and contact["speed"] == pytest.approx(0.01)
    final = world(contact["target"])  # the contact search aims at the final pose
    # the final TCP pose puts the motor on the placement at the bore bottom
    (grasp,) = kb.grasp_set("vw:MotorDesign")
    expected = kb.world_pose(PLACE) @ kb.placement("vw:MotorDesign", PLACE) @ grasp.pose
    np.testing.assert_allclose(final.position, expected.position, atol=1e-9)
    wrenches = np.asarray(force_path["wrenches"])
    assert wrenches[:, 2].min() == pytest.approx(-10.0)
    np.testing.assert_allclose(wrenches[[0, -1]], 0.0)  # ramped up and back down
    np.testing.assert_allclose(wrenches[:, [0, 1, 3, 4, 5]], 0.0, atol=1e-12)
    assert all(np.allclose(p.position, final.position) for p in force_path["poses"])
    # departure: 8 cm opposite to the insertion direction (up)
    departure = world(depart["target"]).position
    np.testing.assert_allclose(departure - final.position, [0, 0, 0.08], atol=1e-9)
    assert not depart.get("stop_on_contact", False)


def test_pre_insertion_pose_lies_on_the_bore_axis_above_the_entry(kb, expand, world) -> None:
    _hold(kb, "vw:motor_1", "vw:MotorDesign")
    _, plan = expand("insert", place=PLACE)
    calls = plan.calls
    pre = world(calls[0].params["target"])
    final = world(calls[1].params["target"])
    place = kb.world_pose(PLACE)
    axis = place.rotation_matrix[:, 2]
    offset = pre.position - place.position
    assert np.linalg.norm(offset - (offset @ axis) * axis) < 1e-9  # on the bore axis
    # motor bottom 3 cm above the entry; default depth = the motor's length (0.05 m)
    (grasp,) = kb.grasp_set("vw:MotorDesign")
    motor_bottom = (pre @ grasp.pose.inverse()).position[2] - 0.025
    assert motor_bottom - place.position[2] == pytest.approx(0.05 + 0.03)
    np.testing.assert_allclose(pre.quaternion, final.quaternion)
    # the entry lies above the top face of the housing (bore depth 0.03 m)
    housing_top = kb.world_pose("vw:target_housing").position[2] + 0.02
    assert motor_bottom - 0.03 >= housing_top - 1e-9
    _, shallow = expand("insert", place=PLACE, depth=0.03, force=5.0)
    shallow_pre = world(shallow.calls[0].params["target"])
    assert shallow_pre.position[2] == pytest.approx(pre.position[2] - 0.02)
    assert shallow.calls[1].params["force_threshold"] == pytest.approx(2.5)


def test_insert_with_nothing_held_names_the_place(expand) -> None:
    with pytest.raises(SkillError, match=f"insert into {PLACE}: vw:gripper holds nothing"):
        expand("insert", place=PLACE)


def test_insert_of_the_wrong_design_names_design_and_place(kb, expand) -> None:
    _hold(kb, "vw:housing_1", "vw:HousingDesign")
    with pytest.raises(SkillError, match=f"{PLACE} has no placement for vw:HousingDesign"):
        expand("insert", place=PLACE)


def test_insert_into_an_occupied_place_fails(kb, expand) -> None:
    _hold(kb, "vw:motor_1", "vw:MotorDesign")
    kb.place_on("vw:motor_2", PLACE)
    with pytest.raises(SkillError, match=f"{PLACE} is occupied"):
        expand("insert", place=PLACE)
