"""Insert from one demonstration (thesis 8.2.2): the demonstrated path relative to the place."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fof_framework.demo.teaching.scene import make_scene
from fof_framework.demo.teaching.tasks import insert_demonstration
from fof_framework.geometry import Pose
from fof_framework.kb import KnowledgeBase, SkillError
from fof_framework.resources import example_workcell
from fof_framework.skill import ParameterizationError, SkillRegistry
from fof_framework.skill_support import decode_path, encode_path, first_contact

pytestmark = pytest.mark.sim

GRASP = 14


@pytest.fixture(scope="module")
def demo():
    with make_scene() as scene:
        return insert_demonstration(scene, np.random.default_rng(2))


@pytest.fixture()
def kb() -> KnowledgeBase:
    kb = KnowledgeBase()
    kb.load(example_workcell())
    return kb


def _insert():
    return SkillRegistry.default().skill_class("insert")()


def _with_defaults(params):
    """The values the executor expands with: declared defaults filled in."""
    declaration = SkillRegistry.default().get("insert")
    defaults = {p.name: p.default for p in declaration.parameters if p.default is not None}
    return {**defaults, **params}


def test_the_target_and_the_path_come_from_the_demonstration_and_the_kb(demo, kb) -> None:
    params = _insert().parameterize(demo, kb)
    assert kb.qname(params["place"]) == "vw:fixture_insert_place"
    assert params["path_rate"] == demo.sample_rate
    poses, wrenches = decode_path(params["demonstrated_path"], "test")
    contact = first_contact(demo)
    released = contact + int(np.flatnonzero(demo.grasp[contact:] != 1.0)[0])
    assert len(poses) == len(wrenches) == released - contact
    # relative to the place: the place of the workcell is not turned, so only shifted
    place = kb.world_pose("vw:fixture_insert_place")
    assert np.allclose(poses[0].position + place.position, demo.position[contact], atol=1e-4)
    assert np.allclose(wrenches[:, :3], demo.force[contact:released], atol=1e-3)
    # the motor ends in the bore: the last TCP pose on the bore axis, above the bottom
    x, y, z = poses[-1].position
    assert np.hypot(x, y) < 0.003 and 0.0 < z < 0.06


def test_the_path_follows_a_turned_target(demo, kb) -> None:
    params = _insert().parameterize(demo, kb)
    parent, fixture = kb.local_pose("vw:fixture")
    turn = Pose.from_xyz_quat(
        fixture.position + np.array([0.05, -0.05, 0.0]), [0, 0, np.sin(0.4), np.cos(0.4)]
    )
    kb.set_pose("vw:fixture", parent, turn)
    kb.attach_to_gripper("vw:motor_1", kb.equipped_tool())
    plan = _insert().expand(_with_defaults(params), kb)
    assert plan.labels == ("approach", "insert", "release", "depart")
    place = kb.world_pose("vw:fixture_insert_place")
    relative, _ = decode_path(params["demonstrated_path"], "test")
    path = plan.call("insert").params["poses"]
    end = path[-1]
    expected = place @ relative[-1]
    assert np.allclose(end.position, expected.position, atol=1e-9)
    assert np.allclose(end.rotation_matrix, expected.rotation_matrix, atol=1e-9)
    assert np.allclose(plan.call("insert").params["wrenches"][-1], 0.0)  # ramped down


def test_a_demonstration_without_contact_is_rejected(demo, kb) -> None:
    with pytest.raises(ParameterizationError, match="insert: the demonstration has no contact"):
        _insert().parameterize(demo.slice(0, first_contact(demo) - 3), kb)


def test_an_insertion_without_a_held_object_is_rejected(demo, kb) -> None:
    data = np.array(demo.data)
    data[:, GRASP] = 0.0
    with pytest.raises(ParameterizationError, match="nothing is held at the first contact"):
        _insert().parameterize(demo.replace(data=data), kb)


def test_a_demonstration_far_from_any_free_place_is_rejected(demo, kb) -> None:
    data = np.array(demo.data)
    data[:, 0] += 0.3
    with pytest.raises(ParameterizationError, match="no free place of the KB has its axis"):
        _insert().parameterize(demo.replace(data=data), kb)


def test_an_occupied_insertion_place_is_no_target(demo, kb) -> None:
    kb.place_on("vw:motor_2", "vw:fixture_insert_place")
    with pytest.raises(ParameterizationError, match="no free place"):
        _insert().parameterize(demo, kb)


def test_a_malformed_path_is_a_skill_error_naming_the_parameter(kb) -> None:
    kb.attach_to_gripper("vw:motor_1", kb.equipped_tool())
    params = {
        "place": kb.iri("vw:fixture_insert_place"),
        "demonstrated_path": "0 0 0.05 0 0 0 1 0 0 -5 0 0 0; 0 0 0.04 0 0 0 1 0 0",
    }
    with pytest.raises(SkillError, match=r"sample 1 needs 13 finite numbers.*demonstrated_path"):
        _insert().expand(_with_defaults(params), kb)


unit = st.floats(-1.0, 1.0, allow_nan=False)


@given(
    st.lists(
        st.tuples(
            st.tuples(unit, unit, unit),
            st.tuples(unit, unit, unit, unit).filter(lambda q: np.linalg.norm(q) > 0.1),
            st.tuples(*[st.floats(-100, 100, allow_nan=False)] * 6),
        ),
        min_size=1,
        max_size=20,
    )
)
@settings(max_examples=60, deadline=None)
def test_paths_survive_encoding(samples) -> None:
    poses = [Pose.from_xyz_quat(p, np.array(q) / np.linalg.norm(q)) for p, q, _ in samples]
    wrenches = np.array([w for _, _, w in samples])
    decoded, back = decode_path(encode_path(poses, wrenches), "test")
    assert len(decoded) == len(poses)
    for a, b in zip(decoded, poses, strict=True):
        assert np.allclose(a.position, b.position, atol=1e-4)
        assert np.allclose(a.rotation_matrix, b.rotation_matrix, atol=1e-3)
    assert np.allclose(back, wrenches, rtol=1e-4, atol=1e-4)


def test_an_insertion_is_neither_a_press_nor_a_hand_over(demo, kb) -> None:
    """The SVM may rank press or hand_over above insert (issue 11's domain gap); the
    mappings see that the motor stays in the bore."""
    registry = SkillRegistry.default()
    with pytest.raises(ParameterizationError, match="released after it and stays behind"):
        registry.skill_class("press")().parameterize(demo, kb)
    with pytest.raises(
        ParameterizationError, match="released over the free place vw:fixture_insert_place"
    ):
        registry.skill_class("hand_over")().parameterize(demo, kb)
