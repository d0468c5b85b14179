"""The adaptive box task of thesis 6.4 (Fig. 6.6): touch the staple horizontally and
vertically, pick the box found, place it at a fixed spot."""

from __future__ import annotations

from itertools import groupby

import numpy as np
import pytest

from fof_framework.constants import HOLDING, MOVING, NO_OBJECT
from fof_framework.demo.teaching.box_staple import (
    ARRANGEMENTS,
    FINGERTIP,
    PLACE_POSITION,
    arrange,
    box_staple_exploration,
    columns,
    exploration_demonstrations,
)
from fof_framework.demo.teaching.scene import FINGERS, make_scene
from fof_framework.geometry import matrix_from_quaternion
from fof_framework.recognition.segmentation import ContactSegmenter

pytestmark = pytest.mark.sim

SEED = 11
COLUMN_X = {1: -0.20, 2: -0.10}
STAPLE_Y = -0.35
HALF = 0.03  # half the box size
PLATE_TOP = 0.76  # the staple plate's top face
TOL = 0.003  # where a contact is found, m

LABELS = ["move", "touch", "move", "touch", "move", "open_gripper", "move", "pick", "move",
          "place", "move"]  # fmt: skip


def expected(arrangement: str) -> tuple[int, float, float]:
    """Touched column, x of its side face towards +x, z of its top face (from the
    geometry, independently of the module)."""
    counts = (int(arrangement[0]), int(arrangement[1]))
    column = 2 if counts[1] else 1
    return column, COLUMN_X[column] + HALF, PLATE_TOP + 2 * HALF * counts[column - 1]


def contacts_before_grasp(demo):
    """(horizontal peak sample, vertical peak sample) of the contacts before the grasp."""
    grasped = int(np.flatnonzero(demo.grasp == HOLDING)[0])
    segments = [s for s in ContactSegmenter().segment(demo) if s.end <= grasped]
    f = np.linalg.norm(demo.force, axis=1)
    return segments, [s.start + int(np.argmax(f[s.slice])) for s in segments]


def collapse(values) -> list:
    return [k for k, _ in groupby(values)]


@pytest.fixture(scope="module")
def sweep():
    """One demonstration per arrangement (one scene), with the picked box's final pose in
    the simulation and the KB, and the sim-vs-KB offset of every other box on the staple."""
    out = {}
    with make_scene() as scene:
        for k, arrangement in enumerate(ARRANGEMENTS):
            rng = np.random.default_rng(np.random.SeedSequence([SEED, k]))
            demo = box_staple_exploration(scene, rng, arrangement=arrangement)
            picked = demo.attributes["picked_artifact"]
            kb = scene.kb
            others = {
                box: float(np.linalg.norm(scene.world.pose_of(box).position
                                          - kb.world_pose(box).position))
                for box in ("vw:box_1", "vw:box_2", "vw:box_3", "vw:box_4")
                if box != picked and kb.exists(kb.iri(box)) and kb.world_pose(box).position[0] < 1
            }  # fmt: skip
            out[arrangement] = (
                demo,
                scene.world.pose_of(picked).position.copy(),
                kb.world_pose(picked).position.copy(),
                kb.qname(kb.local_pose(picked)[0]),
                others,
            )
    return out


def test_arrangements() -> None:
    assert sorted(ARRANGEMENTS) == sorted(["10", "20", "01", "02", "11", "12", "21", "22"])
    assert columns("12") == (1, 2)
    for bad in ("00", "30", "1", "x2"):
        with pytest.raises(ValueError, match="arrangement"):
            columns(bad)


def test_arrange_keeps_the_kb_and_the_bodies_consistent() -> None:
    with make_scene() as scene:
        kb = scene.kb
        assert not kb.exists(kb.iri("vw:box_4"))
        for arrangement in (*ARRANGEMENTS, "10"):  # 22 creates box 4, 10 parks it again
            occupancy = arrange(scene, arrangement)
            counts = columns(arrangement)
            want = {f"vw:p{c}{r}" for c in (1, 2) for r in (1, 2) if r <= counts[c - 1]}
            assert set(occupancy) == want
            assert len(set(occupancy.values())) == len(want)
            free = {kb.qname(p) for p in kb.free_places("vw:box_staple")}
            assert free == {"vw:p11", "vw:p12", "vw:p21", "vw:p22"} - want
            for place, box in occupancy.items():
                column, row = int(place[-2]), int(place[-1])
                centre = np.array([COLUMN_X[column], STAPLE_Y, PLATE_TOP + HALF * (2 * row - 1)])
                assert kb.world_pose(box).position == pytest.approx(centre, abs=1e-9)
                assert scene.world.pose_of(box).position == pytest.approx(centre, abs=1e-6)
                assert [kb.qname(a) for a in kb.artifacts_on(place)] == [box]
            for box in ("vw:box_1", "vw:box_2", "vw:box_3", "vw:box_4"):
                if kb.exists(kb.iri(box)) and box not in occupancy.values():
                    assert kb.world_pose(box).position[0] > 1.0  # parked beside the table
                    sim = scene.world.pose_of(box).position
                    assert sim == pytest.approx(kb.world_pose(box).position, abs=1e-6)
        assert kb.exists(kb.iri("vw:box_4"))
        assert arrange(scene, "12") == {"vw:p11": "vw:box_1", "vw:p21": "vw:box_2",
                                        "vw:p22": "vw:box_3"}  # fmt: skip


@pytest.mark.parametrize("arrangement", ARRANGEMENTS)
def test_demonstration_shape_labels_and_attributes(sweep, arrangement) -> None:
    demo = sweep[arrangement][0]
    assert demo.data.shape == (len(demo), 15)
    assert np.isfinite(demo.data).all()
    assert demo.sample_rate == 50.0
    assert len(demo.labels) == len(demo)
    assert collapse(demo.labels) == LABELS
    a = demo.attributes
    column, side, top = expected(arrangement)
    assert a["task"] == "box_staple"
    assert a["arrangement"] == arrangement
    assert a["touched_column"] == column
    assert a["side_face_x"] == pytest.approx(side)
    assert a["top_face_z"] == pytest.approx(top)
    assert a["place"] == pytest.approx(PLACE_POSITION.tolist())
    assert all(f > 5.0 for f in a["touch_forces"])


@pytest.mark.parametrize("arrangement", ARRANGEMENTS)
def test_two_contacts_before_the_grasp_where_the_column_is(sweep, arrangement) -> None:
    demo = sweep[arrangement][0]
    column, side, top = expected(arrangement)
    segments, (h, v) = contacts_before_grasp(demo)
    assert len(segments) == 2
    assert {"touch"} <= set(demo.labels[segments[0].start : segments[0].end])
    assert {"touch"} <= set(demo.labels[segments[1].start : segments[1].end])
    # horizontal: pushing along −x, the fingertips at the column's side face
    fh = demo.force[h]
    assert fh[0] < -5.0 and abs(fh[0]) > 2 * abs(fh[2])
    tip = demo.position[h] + matrix_from_quaternion(demo.quaternion[h]) @ FINGERTIP
    assert tip[0] == pytest.approx(side, abs=TOL)
    assert tip[1] == pytest.approx(STAPLE_Y, abs=0.01)
    assert PLATE_TOP < tip[2] < PLATE_TOP + 2 * HALF  # on the bottom box
    # vertical: pushing down, the fingertips on the top face over the column
    fv = demo.force[v]
    assert fv[2] < -5.0 and abs(fv[2]) > 2 * np.linalg.norm(fv[:2])
    assert demo.position[v][2] - FINGERS.reach == pytest.approx(top, abs=TOL)
    assert demo.position[v][:2] == pytest.approx([COLUMN_X[column], STAPLE_Y], abs=0.008)


@pytest.mark.parametrize("arrangement", ARRANGEMENTS)
def test_grasped_once_and_released_once(sweep, arrangement) -> None:
    demo = sweep[arrangement][0]
    status = [s for s in demo.grasp if s != MOVING]  # the fingers moving between states
    assert collapse(status) == [NO_OBJECT, HOLDING, NO_OBJECT]
    assert collapse(demo.labels).count("pick") == 1
    assert collapse(demo.labels).count("place") == 1
    held = np.flatnonzero(demo.grasp == HOLDING)
    assert "pick" in demo.labels[held[0] - 3 : held[0] + 1]
    # lifted clear: the box bottom (TCP − 4.5 cm) 3.5 cm over its top face before
    assert demo.position[held, 2].max() > expected(arrangement)[2] + 0.08


@pytest.mark.parametrize("arrangement", ARRANGEMENTS)
def test_box_ends_at_the_place_and_nothing_else_moved(sweep, arrangement) -> None:
    _, sim, kb_pose, parent, others = sweep[arrangement]
    assert np.linalg.norm(sim[:2] - PLACE_POSITION[:2]) < 0.008
    assert sim[2] == pytest.approx(PLACE_POSITION[2], abs=0.003)
    assert kb_pose == pytest.approx(sim, abs=1e-6)  # the KB follows the simulation
    assert parent == "vw:table"
    if sum(columns(arrangement)) > 1:  # the boxes left on the staple were not knocked
        assert len(others) == sum(columns(arrangement)) - 1
        assert max(others.values()) < 0.003
    else:
        assert not others


def test_demo_a_and_b_differ_in_the_touched_column_and_height() -> None:
    a, b = exploration_demonstrations()
    assert (a.attributes["arrangement"], b.attributes["arrangement"]) == ("12", "10")
    assert a.name == "box_staple/12/0/0" and b.name == "box_staple/10/0/1"
    assert a.attributes["touched_column"] == 2 and b.attributes["touched_column"] == 1
    (_, (ha, va)), (_, (hb, vb)) = contacts_before_grasp(a), contacts_before_grasp(b)
    # HE0 (horizontal) finds column 2 in A and column 1 in B: 0.1 m apart in x
    assert a.position[ha][0] - b.position[hb][0] == pytest.approx(0.10, abs=0.006)
    # HE1 (vertical) finds a stack of two in A and a single box in B: 0.06 m apart in z
    assert a.position[va][2] - b.position[vb][2] == pytest.approx(0.06, abs=0.004)
    assert a.position[va][0] - b.position[vb][0] == pytest.approx(0.10, abs=0.015)
    # and the same place at the end
    assert a.position[-1][:2] == pytest.approx(b.position[-1][:2], abs=0.01)


def test_unknown_arrangement_fails_before_simulating() -> None:
    with pytest.raises(ValueError, match="arrangement"):
        exploration_demonstrations(("12", "03"))


@pytest.mark.slow
def test_deterministic() -> None:
    (first,) = exploration_demonstrations(("21",), seed=4)
    (second,) = exploration_demonstrations(("21",), seed=4)
    np.testing.assert_array_equal(first.data, second.data)
    assert first.labels == second.labels
