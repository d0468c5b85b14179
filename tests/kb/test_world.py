"""World-state updates: small all-or-nothing changes that keep the shapes valid."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.geometry import Pose
from fof_framework.kb import FOF, KBError, KnowledgeBase, UnknownEntityError, WorldStateError


def test_pick_then_place_keeps_the_world_valid(kb: KnowledgeBase, validated) -> None:
    (grasp,) = kb.grasp_set("vw:HousingDesign")
    kb.attach_to_gripper("vw:housing_1", "vw:gripper", grasp.pose)
    assert kb.qname(kb.local_pose("vw:housing_1")[0]) == "vw:gripper"
    assert "vw:hs_place_1" in [kb.qname(p) for p in kb.free_places("vw:housing_storage")]
    # The TCP now sits at the grasp pose relative to the object.
    tcp_in_gripper = Pose.from_xyz_quat([0, 0, 0.1034])
    tcp_world = kb.world_pose("vw:gripper") @ tcp_in_gripper
    object_world = kb.world_pose("vw:housing_1")
    assert (object_world.inverse() @ tcp_world).is_close(grasp.pose, atol=1e-9)
    validated(kb, "after attach")

    occupation = kb.place_on("vw:housing_1", "vw:hs_place_5")
    assert kb.qname(kb.local_pose("vw:housing_1")[0]) == "vw:hs_place_5"
    assert kb.relative_pose("vw:housing_1", "vw:hs_place_5").is_close(
        kb.placement("vw:HousingDesign", "vw:hs_place_5")
    )
    assert kb.exists(occupation)
    assert "vw:hs_place_5" not in [kb.qname(p) for p in kb.free_places("vw:housing_storage")]
    validated(kb, "after place")


def test_attach_without_grasp_keeps_world_pose(kb: KnowledgeBase, validated) -> None:
    before = kb.world_pose("vw:stamp")
    kb.attach_to_gripper("vw:stamp", "vw:gripper")
    assert kb.world_pose("vw:stamp").is_close(before, atol=1e-9)
    validated(kb, "after attach")


def test_place_on_occupied_place_fails_and_changes_nothing(kb: KnowledgeBase) -> None:
    before = len(kb)
    with pytest.raises(WorldStateError, match="vw:hs_place_2 is occupied by vw:housing_2"):
        kb.place_on("vw:housing_1", "vw:hs_place_2")
    assert len(kb) == before


def test_place_without_placement_fails(kb: KnowledgeBase) -> None:
    kb.attach_to_gripper("vw:housing_1", "vw:gripper")
    with pytest.raises(WorldStateError, match="no placement for design vw:HousingDesign"):
        kb.place_on("vw:housing_1", "vw:p12")


def test_gripper_holds_one_thing(kb: KnowledgeBase) -> None:
    kb.attach_to_gripper("vw:housing_1", "vw:gripper")
    with pytest.raises(WorldStateError, match="already holds vw:housing_1"):
        kb.attach_to_gripper("vw:housing_2", "vw:gripper")


def test_moving_a_stored_artifact_ends_its_occupation(kb: KnowledgeBase, validated) -> None:
    kb.set_pose("vw:housing_2", "vw:table", Pose.from_xyz_quat([0.2, -0.3, 0.395]))
    assert "vw:hs_place_2" in [kb.qname(p) for p in kb.free_places("vw:housing_storage")]
    np.testing.assert_allclose(kb.world_pose("vw:housing_2").position, [0.2, -0.3, 0.77], atol=1e-9)
    validated(kb, "after move")


def test_add_and_remove_artifacts(kb: KnowledgeBase, validated) -> None:
    kb.add_artifact(
        "vw:housing_9", "vw:HousingDesign", "vw:table", Pose.from_xyz_quat([0.3, 0.0, 0.395])
    )
    kb.place_on("vw:housing_9", "vw:hs_place_3")
    validated(kb, "after add")
    assert [
        kb.qname(s.artifact)
        for s in kb.artifacts_of_design("vw:HousingDesign", "vw:housing_storage")
    ] == [
        "vw:housing_1",
        "vw:housing_2",
        "vw:housing_9",
        "vw:housing_3",
    ]
    kb.remove_artifact("vw:housing_9")
    assert not kb.exists("vw:housing_9")
    assert "vw:hs_place_3" in [kb.qname(p) for p in kb.free_places("vw:housing_storage")]
    validated(kb, "after remove")


def test_add_and_remove_errors(kb: KnowledgeBase) -> None:
    with pytest.raises(WorldStateError, match="already exists"):
        kb.add_artifact("vw:housing_1", "vw:HousingDesign", "vw:table", Pose.identity())
    with pytest.raises(UnknownEntityError, match="not a fof:Design"):
        kb.add_artifact("vw:new", "vw:table", "vw:table", Pose.identity())
    with pytest.raises(WorldStateError, match="spatial parent of"):
        kb.remove_artifact("vw:housing_storage")
    assert kb.is_instance("vw:housing_storage", FOF.Artifact)


def test_robot_tool_and_rollback(kb: KnowledgeBase) -> None:
    assert kb.qname(kb.robot()) == "vw:robot"
    assert kb.qname(kb.equipped_tool()) == "vw:gripper"
    assert kb.tcp_transform("vw:gripper").position[2] == pytest.approx(0.1034)
    assert kb.held_artifact("vw:gripper") is None
    transaction = kb.begin()
    kb.attach_to_gripper("vw:housing_1", "vw:gripper")
    assert kb.qname(kb.held_artifact("vw:gripper")) == "vw:housing_1"
    kb.rollback(transaction)
    assert kb.held_artifact("vw:gripper") is None
    assert kb.qname(kb.local_pose("vw:housing_1")[0]) == "vw:hs_place_1"


def test_nested_transactions(kb: KnowledgeBase) -> None:
    size = len(kb)
    outer = kb.begin()
    kb.attach_to_gripper("vw:housing_1", "vw:gripper")
    inner = kb.begin()
    kb.place_on("vw:housing_1", "vw:hs_place_3")
    kb.commit(inner)
    assert kb.qname(kb.local_pose("vw:housing_1")[0]) == "vw:hs_place_3"
    kb.rollback(outer)
    assert kb.qname(kb.local_pose("vw:housing_1")[0]) == "vw:hs_place_1"
    assert len(kb) == size
    with pytest.raises(KBError, match="not the innermost"):
        first = kb.begin()
        kb.begin()
        kb.commit(first)


def test_every_stored_artifact_sits_at_its_placement(kb: KnowledgeBase) -> None:
    # The example world is consistent: each artifact on a place has that place's
    # placement transform for its design.
    for artifact in kb.artifacts():
        occupation = kb.query(
            "SELECT ?place WHERE { ?a fof:causes ?o . ?o fof:ofPlace ?place }", a=artifact
        ).column("place")
        if not occupation:
            continue
        (place,) = occupation
        expected = kb.placement(kb.design_of(artifact), place)
        assert kb.local_pose(artifact)[1].is_close(expected, atol=1e-9), kb.qname(artifact)


def test_stored_designs_and_artifacts_on_places(kb) -> None:
    stored = {kb.qname(d) for d in kb.stored_designs()}
    assert {"vw:HousingDesign", "vw:MotorDesign", "vw:StampDesign"} <= stored
    assert {kb.qname(d) for d in kb.stored_designs("vw:motor_storage")} == {"vw:MotorDesign"}
    assert [kb.qname(a) for a in kb.artifacts_on("vw:hs_place_1")] == ["vw:housing_1"]
    assert kb.artifacts_on("vw:hs_place_3") == []
    assert kb.qname(kb.storage_of("vw:hs_place_3")) == "vw:housing_storage"
    assert kb.storage_of("vw:housing_1") is None
    kb.attach_to_gripper("vw:stamp", "vw:gripper")
    assert kb.iri("vw:StampDesign") not in kb.stored_designs()  # held, not stored
