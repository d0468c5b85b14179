"""Offline expansion of the contact skills touch and press (no simulation)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.kb import SkillError


def _horizontal_distance_to_line(point, centroid, direction) -> float:
    offset = point - centroid
    perpendicular = offset - (offset @ direction) * direction
    return float(np.linalg.norm(perpendicular[:2]))


def test_touch_line_runs_through_the_storage_places(kb, expand) -> None:
    _, plan = expand("touch", storage="vw:housing_storage", object="vw:HousingDesign")
    calls = plan.calls
    assert [c.name for c in calls] == [
        "close_gripper",
        "planned_motion",
        "cartesian_move",
        "cartesian_move",
        "cartesian_move",
    ]
    assert calls[0].params["expect_object"] is False
    centroid, direction, height = plan.line.centroid, plan.line.direction, plan.height
    assert np.linalg.norm(direction) == pytest.approx(1.0)
    first = kb.world_pose("vw:hs_place_1").position
    last = kb.world_pose("vw:hs_place_5").position
    assert float(direction @ (last - first)) > 0.0  # from the first place to the last
    for place in (first, last):
        assert _horizontal_distance_to_line(place, centroid, direction) < 1e-3
    # the line lies at the height of a housing's centre (place + placement)
    centre = kb.world_pose("vw:hs_place_1") @ kb.placement("vw:HousingDesign", "vw:hs_place_1")
    assert height == pytest.approx(centre.position[2])
    explore = calls[3].params
    assert explore["stop_on_contact"] is True and explore["speed"] == pytest.approx(0.03)
    start, end = calls[2].params["target"].position, explore["target"].position
    assert start[2] == pytest.approx(height) and end[2] == pytest.approx(height)
    # starts before the first place (clear of a housing on it), ends past the last
    assert float(direction @ (first - start)) > 0.025 + 0.011
    assert float(direction @ (end - last)) > 0.0
    assert calls[1].params["target"].position[2] > height + 0.05  # approach from above


def test_touch_maps_contacts_to_places(kb, expand) -> None:
    _, plan = expand("touch", storage="vw:housing_storage", object="vw:HousingDesign")
    place_2 = kb.world_pose("vw:hs_place_2").position
    # TCP 1.1 cm (finger) + 2.5 cm (half housing) before the housing centre
    contact = place_2 - np.array([0.036, 0.0, 0.0])
    index, place = plan.touched_place(contact)
    assert kb.qname(place) == "vw:hs_place_2" and index == 1


def test_touch_needs_a_storage_with_places(expand) -> None:
    with pytest.raises(SkillError, match="at least two places"):
        expand("touch", storage="vw:stamp_holder", object="vw:StampDesign")


@pytest.mark.parametrize(("target", "top"), [("vw:paper", 0.751), ("vw:ink_pad", 0.765)])
def test_press_targets_above_the_top_face(kb, expand, target: str, top: float) -> None:
    _, plan = expand("press", target=target, height_offset=0.002)
    calls = plan.calls
    assert [c.name for c in calls] == [
        "planned_motion",
        "cartesian_move",
        "motion_force_path",
        "cartesian_move",
    ]
    frame = kb.world_pose(target).position
    approach = calls[0].params["target"].position
    press = calls[2].params["poses"][0].position
    np.testing.assert_allclose(press[:2], frame[:2], atol=1e-9)
    assert press[2] == pytest.approx(top + 0.002)  # empty hand: the TCP meets the face
    assert approach[2] == pytest.approx(press[2] + 0.05)
    assert calls[1].params["stop_on_contact"] is True
    assert calls[1].params["target"].position[2] < press[2]
    wrenches = calls[2].params["wrenches"]
    assert wrenches.shape == (len(calls[2].params["poses"]), 6)
    assert wrenches[:, 2].min() == pytest.approx(-10.0) and wrenches[-1, 2] == 0.0
    assert calls[3].params["target"].position[2] == pytest.approx(approach[2])


def test_press_accounts_for_the_held_stamp(kb, expand) -> None:
    grasp = kb.grasp_set("vw:StampDesign")[0]
    kb.attach_to_gripper("vw:stamp", kb.equipped_tool(), grasp.pose)
    _, plan = expand("press", target="vw:paper")
    press = plan.calls[2].params["poses"][0].position
    # TCP 2.5 cm above the stamp centre, rubber face 4 cm below it
    assert press[2] == pytest.approx(0.751 + 0.065, abs=1e-6)
