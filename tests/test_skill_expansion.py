"""Skills expand into configured primitives offline, from the KB alone (θ_p = f_p(θ))."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.kb import KnowledgeBase, SkillError
from fof_framework.primitive import PrimitiveRegistry
from fof_framework.skill import SkillRegistry


def _expand(kb: KnowledgeBase, skill: str, **params):
    registry = SkillRegistry.default()
    declaration = registry.get(skill)
    values = {p.name: p.default for p in declaration.parameters if p.default is not None}
    values.update({k: kb.iri(v) if isinstance(v, str) else v for k, v in params.items()})
    instance = registry.skill_class(skill)()
    return instance, instance.expand(values, kb)


def test_every_call_names_a_registered_primitive(kb: KnowledgeBase) -> None:
    primitives = PrimitiveRegistry.discover()
    _, calls = _expand(kb, "pick", object="vw:HousingDesign", storage="vw:housing_storage")
    for call in calls:
        assert call.name in primitives


def test_pick_expansion_follows_the_grasp_set(kb: KnowledgeBase) -> None:
    skill, calls = _expand(kb, "pick", object="vw:HousingDesign", storage="vw:housing_storage")
    assert [c.name for c in calls] == [
        "open_gripper",
        "planned_motion",
        "cartesian_path",
        "close_gripper",
        "cartesian_path",
    ]
    assert kb.qname(skill.artifact) == "vw:housing_1"  # the next one: lowest place index
    housing = kb.world_pose("vw:housing_1")
    (grasp,) = kb.grasp_set("vw:HousingDesign")
    grasp_pose = calls[2].params["poses"][-1]
    assert grasp_pose.is_close(housing @ grasp.pose)
    approach = calls[1].params["target"]
    assert approach.position[2] > grasp_pose.position[2]
    assert "vw:housing_1" in calls[1].params["target_name"]


def test_pick_effect_attaches_the_artifact(kb: KnowledgeBase, validated) -> None:
    skill, _ = _expand(kb, "pick", object="vw:HousingDesign", storage="vw:housing_storage")
    outputs = skill.effects({}, kb, {})
    assert kb.qname(outputs["picked_artifact"]) == "vw:housing_1"
    assert kb.qname(kb.held_artifact("vw:gripper")) == "vw:housing_1"
    validated(kb, "after pick effects")
    place, calls = _expand(kb, "place", storage="vw:housing_storage")
    assert kb.qname(place.place) == "vw:hs_place_1"  # the first free place is the one just emptied
    assert [c.name for c in calls] == [
        "planned_motion",
        "cartesian_path",
        "open_gripper",
        "cartesian_path",
    ]
    place.effects({}, kb, {})
    validated(kb, "after place effects")


def test_pick_and_place_errors(kb: KnowledgeBase) -> None:
    with pytest.raises(SkillError, match="no stored artifact of vw:HousingDesign in vw:box_staple"):
        _expand(kb, "pick", object="vw:HousingDesign", storage="vw:box_staple")
    with pytest.raises(SkillError, match="vw:gripper holds nothing"):
        _expand(kb, "place", storage="vw:housing_storage")
    kb.attach_to_gripper("vw:housing_1", "vw:gripper")
    with pytest.raises(SkillError, match="vw:hs_place_2 is not a free place"):
        _expand(kb, "place", storage="vw:housing_storage", place="vw:hs_place_2")
    with pytest.raises(SkillError, match="no free place for vw:HousingDesign"):
        _expand(kb, "place", storage="vw:motor_storage")


def test_move_targets_above_the_frame(kb: KnowledgeBase) -> None:
    _, (call,) = _expand(kb, "move", target="vw:housing_storage", height_offset=0.25)
    target = call.params["target"]
    np.testing.assert_allclose(
        target.position, kb.world_pose("vw:housing_storage").position + np.array([0, 0, 0.25])
    )
    np.testing.assert_allclose(target.rotation_matrix @ [0, 0, 1], [0, 0, -1], atol=1e-12)


def test_equip_device(kb: KnowledgeBase) -> None:
    _, calls = _expand(kb, "equip_device", tool="vw:gripper")
    assert calls == []
    kb.load_data(
        "@prefix fof: <https://w3id.org/fof_framework/ontology#> .\n"
        "@prefix vw: <https://w3id.org/fof_framework/workcells/variable_workstation#> .\n"
        "vw:robotiq a fof:Gripper ."
    )
    with pytest.raises(
        SkillError, match="vw:robotiq cannot be mounted: the robot carries vw:gripper"
    ):
        _expand(kb, "equip_device", tool="vw:robotiq")


def test_pick_a_given_artifact(kb: KnowledgeBase) -> None:
    skill, calls = _expand(kb, "pick", artifact="vw:housing_3")
    assert kb.qname(skill.artifact) == "vw:housing_3"
    assert "vw:housing_3" in calls[1].params["target_name"]
    with pytest.raises(SkillError, match="needs 'object' \\(a design\\) or 'artifact'"):
        _expand(kb, "pick")
    with pytest.raises(SkillError, match="either 'artifact' or 'object'"):
        _expand(kb, "pick", artifact="vw:housing_3", object="vw:HousingDesign")
