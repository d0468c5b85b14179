"""Skills expand into configured primitives offline, from the KB alone (θ_p = f_p(θ))."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.kb import KnowledgeBase, SkillError
from fof_framework.primitive import FramePose


def test_pick_expansion_follows_the_grasp_set(kb: KnowledgeBase, expand, world) -> None:
    _, plan = expand("pick", object="vw:HousingDesign", storage="vw:housing_storage")
    calls = plan.calls
    assert [c.name for c in calls] == [
        "open_gripper",
        "planned_motion",
        "cartesian_path",
        "close_gripper",
        "cartesian_path",
    ]
    assert kb.qname(plan.artifact) == "vw:housing_1"  # the next one: lowest place index
    housing = kb.world_pose("vw:housing_1")
    (grasp,) = kb.grasp_set("vw:HousingDesign")
    grasp_target = calls[2].params["poses"][-1]
    # targets name the KB frame they hang on: the housing, resolved when the motion starts
    assert isinstance(grasp_target, FramePose) and grasp_target.frame == plan.artifact
    grasp_pose = world(grasp_target)
    assert grasp_pose.is_close(housing @ grasp.pose)
    approach = world(calls[1].params["target"])
    assert approach.position[2] > grasp_pose.position[2]
    assert "vw:housing_1" in calls[1].params["target_name"]


def test_pick_effect_attaches_the_artifact(kb: KnowledgeBase, validated, expand) -> None:
    pick, plan = expand("pick", object="vw:HousingDesign", storage="vw:housing_storage")
    outputs = pick.effects(plan, kb, {})
    assert kb.qname(outputs["picked_artifact"]) == "vw:housing_1"
    assert kb.qname(kb.held_artifact("vw:gripper")) == "vw:housing_1"
    validated(kb, "after pick effects")
    place, plan = expand("place", storage="vw:housing_storage")
    assert kb.qname(plan.place) == "vw:hs_place_1"  # the first free place is the one just emptied
    assert [c.name for c in plan.calls] == [
        "planned_motion",
        "cartesian_path",
        "open_gripper",
        "cartesian_path",
    ]
    place.effects(plan, kb, {})
    validated(kb, "after place effects")


def test_one_skill_expands_many_instances_and_keeps_no_state(kb, expand) -> None:
    pick, first = expand("pick", artifact="vw:housing_3")
    second = pick.expand({**first.params, "artifact": kb.iri("vw:housing_2")}, kb)
    assert kb.qname(first.artifact) == "vw:housing_3"  # the first plan is not overwritten
    assert kb.qname(second.artifact) == "vw:housing_2"
    assert vars(pick) == {}


def test_pick_and_place_errors(kb: KnowledgeBase, expand) -> None:
    with pytest.raises(SkillError, match="no stored artifact of vw:HousingDesign in vw:box_staple"):
        expand("pick", object="vw:HousingDesign", storage="vw:box_staple")
    with pytest.raises(SkillError, match="vw:gripper holds nothing"):
        expand("place", storage="vw:housing_storage")
    kb.attach_to_gripper("vw:housing_1", "vw:gripper")
    with pytest.raises(SkillError, match="vw:hs_place_2 is not a free place"):
        expand("place", storage="vw:housing_storage", place="vw:hs_place_2")
    with pytest.raises(SkillError, match="no free place for vw:HousingDesign"):
        expand("place", storage="vw:motor_storage")


def test_move_targets_above_the_frame(kb: KnowledgeBase, expand) -> None:
    _, plan = expand("move", target="vw:housing_storage", height_offset=0.25)
    (call,) = plan.calls
    target = call.params["target"]
    np.testing.assert_allclose(
        target.position, kb.world_pose("vw:housing_storage").position + np.array([0, 0, 0.25])
    )
    np.testing.assert_allclose(target.rotation_matrix @ [0, 0, 1], [0, 0, -1], atol=1e-12)


def test_equip_device(kb: KnowledgeBase, expand) -> None:
    _, plan = expand("equip_device", tool="vw:gripper")
    assert plan.calls == ()
    kb.load_data(
        "@prefix fof: <https://w3id.org/fof_framework/ontology#> .\n"
        "@prefix vw: <https://w3id.org/fof_framework/workcells/variable_workstation#> .\n"
        "vw:robotiq a fof:Gripper ."
    )
    with pytest.raises(
        SkillError, match="vw:robotiq cannot be mounted: the robot carries vw:gripper"
    ):
        expand("equip_device", tool="vw:robotiq")


def test_pick_a_given_artifact(kb: KnowledgeBase, expand) -> None:
    _, plan = expand("pick", artifact="vw:housing_3")
    assert kb.qname(plan.artifact) == "vw:housing_3"
    assert "vw:housing_3" in plan.calls[1].params["target_name"]
    with pytest.raises(SkillError, match="needs 'object' \\(a design\\) or 'artifact'"):
        expand("pick")
    with pytest.raises(SkillError, match="either 'artifact' or 'object'"):
        expand("pick", artifact="vw:housing_3", object="vw:HousingDesign")
