"""Skill relations and the relation tree (thesis 6.3.1, Eqs. 6.1–6.4, Algorithm 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fof_framework.learning.exploration import (
    ROOT,
    RelationTree,
    build_relation_tree,
    relation_distances,
    relation_matrix,
    select_parents,
)

from .exploration_box import GRASP_BELOW_TOP, LAYOUT_A, LAYOUT_B, PLACE, fitted_learner

coordinates = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)


@st.composite
def key_point_sets(draw: st.DrawFn) -> np.ndarray:
    n_r = draw(st.integers(1, 6))
    trials = draw(st.integers(2, 5))
    return draw(arrays(np.float64, (n_r, trials, 3), elements=coordinates))


@st.composite
def trees(draw: st.DrawFn) -> RelationTree:
    n = draw(st.integers(1, 7))
    parents = [ROOT] + [draw(st.sampled_from([ROOT, *range(m)])) for m in range(1, n)]
    t = draw(arrays(np.float64, (n, 3), elements=coordinates))
    return RelationTree.from_translations(parents, t)


# -- Eqs. 6.1-6.4 ----------------------------------------------------------------------


def test_relation_distances_by_hand() -> None:
    k = np.array(
        [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]],  # skill 0 moves in x
            [[0.0, 0.0, 1.0], [1.0, 0.0, 2.0]],  # skill 1: x with skill 0, z on its own
        ]
    )
    v = relation_distances(k)
    # sample variance of two values a, b: (a - b)^2 / 2
    np.testing.assert_allclose(v[0, 0], math.sqrt(0.5 / 3))  # Eq. 6.2: x varies
    np.testing.assert_allclose(v[1, 0], math.sqrt(0.5 / 3))  # Eq. 6.1: only z of K1 - K0
    np.testing.assert_allclose(v[1, 1], math.sqrt(1.0 / 3))  # x and z vary
    parents = select_parents(v)
    assert parents.tolist() == [ROOT, 0]  # Eq. 6.4: V(1, 0) < V(1, 1)
    np.testing.assert_array_equal(relation_matrix(parents), [[1, 0], [1, 0]])
    np.testing.assert_array_equal(relation_matrix([ROOT, ROOT]), [[1, 0], [0, 1]])
    np.testing.assert_array_equal(relation_matrix([ROOT, 0, 1]), [[1, 0, 0], [1, 0, 0], [0, 1, 0]])


@settings(max_examples=60, deadline=None)
@given(key_point_sets())
def test_relation_distances_are_symmetric_and_non_negative(k: np.ndarray) -> None:
    v = relation_distances(k)
    assert v.shape == (len(k), len(k))
    np.testing.assert_array_equal(v, v.T)
    assert (v >= 0).all()
    # the diagonal is the spread around the origin (Eq. 6.2)
    np.testing.assert_allclose(np.diag(v), np.sqrt(k.var(axis=1, ddof=1).mean(axis=1)))


@settings(max_examples=60, deadline=None)
@given(key_point_sets(), st.data())
def test_relations_ignore_a_motion_every_skill_shares(k: np.ndarray, data: st.DataObject) -> None:
    """Moving all skills of a trial by the same offset keeps V off the diagonal (Eq. 6.1)."""
    shift = data.draw(arrays(np.float64, (k.shape[1], 3), elements=coordinates))
    v, moved = relation_distances(k), relation_distances(k + shift[None])
    off = ~np.eye(len(k), dtype=bool)
    np.testing.assert_allclose(moved[off], v[off], atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(key_point_sets())
def test_parents_are_causal_and_the_first_skill_is_at_root(k: np.ndarray) -> None:
    v = relation_distances(k)
    parents = select_parents(v, tie_tolerance=0.0)
    assert parents[0] == ROOT
    for m, p in enumerate(parents):
        assert p == ROOT or 0 <= p < m
        chosen = v[m, m] if p == ROOT else v[m, p]
        assert chosen <= v[m, : m + 1].min() + 1e-12  # Eq. 6.4's minimum
    r = relation_matrix(parents)
    assert (r.sum(axis=1) == 1).all() and not np.triu(r, 1).any()


def test_ties_go_to_the_root() -> None:
    # two goals fixed in the world: V(1, 0) = V(1, 1) = 0
    k = np.array([[[1.0, 0, 0], [1.0, 0, 0]], [[2.0, 0, 0], [2.0, 0, 0]]])
    assert select_parents(relation_distances(k)).tolist() == [ROOT, ROOT]
    # ... and within the tolerance
    v = np.array([[0.0, 0.0], [0.0105, 0.011]])
    assert select_parents(v, tie_tolerance=1e-3).tolist() == [ROOT, ROOT]
    assert select_parents(v, tie_tolerance=0.0).tolist() == [ROOT, 0]


def test_bad_relation_input_is_named() -> None:
    with pytest.raises(ValueError, match="need I >= 2"):
        relation_distances(np.zeros((2, 1, 3)))
    with pytest.raises(ValueError, match=r"shape \(N_r, I, 3\)"):
        relation_distances(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="square"):
        select_parents(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"skill 1 has parent 1.*causal"):
        relation_matrix([ROOT, 1])


# -- the box task --------------------------------------------------------------------


def test_the_box_task_relations() -> None:
    rel = fitted_learner().relations_
    assert rel.labels_ == ("HE0", "HE1", "GC2", "GO3", "MO4")
    # HE0 first: root; HE1 explores from HE0's contact; the grasp follows HE1; the place
    # and home poses are fixed in the world
    assert rel.parents_.tolist() == [ROOT, 0, 1, ROOT, ROOT]
    np.testing.assert_array_equal(
        rel.relation_matrix_,
        [
            [1, 0, 0, 0, 0],
            [1, 0, 0, 0, 0],
            [0, 1, 0, 0, 0],
            [0, 0, 0, 1, 0],
            [0, 0, 0, 0, 1],
        ],
    )
    v = rel.distances_
    # why HE1 follows HE0: relative to HE0 its goal varies in z only (the 0.1 m of a box),
    # in the world also in x (the column)
    assert v[1, 0] < v[1, 1]
    np.testing.assert_allclose(v[1, 1], math.sqrt((0.1**2 / 2 + 0.1**2 / 2) / 3), rtol=0.25)
    assert v[2, 1] < 0.25 * min(v[2, 0], v[2, 2])  # the grasp is fixed relative to HE1


def test_the_box_tree_translations() -> None:
    learner = fitted_learner()
    tree, k = learner.tree_, learner.relations_.key_points_
    np.testing.assert_allclose(tree.translation(ROOT, "HE0"), k[0].mean(axis=0))
    np.testing.assert_allclose(
        tree.translation("HE0", "HE1"), k[1].mean(axis=0) - k[0].mean(axis=0)
    )
    np.testing.assert_allclose(
        tree.translation("HE0", "HE1"),
        [
            (LAYOUT_A.column + LAYOUT_B.column - LAYOUT_A.face - LAYOUT_B.face) / 2,
            0.0,
            (LAYOUT_A.top + LAYOUT_B.top) / 2 - 0.05,
        ],
        atol=0.02,
    )
    np.testing.assert_allclose(tree.translation("HE1", "GC2"), [0, 0, -GRASP_BELOW_TOP], atol=0.02)
    np.testing.assert_allclose(tree.translation(ROOT, "GO3"), PLACE, atol=0.005)
    # the learned tree reproduces the mean demonstrated goals
    np.testing.assert_allclose(tree.world_goals(), k.mean(axis=1), atol=1e-12)
    with pytest.raises(ValueError, match="HE0 is not the parent of GC2"):
        tree.translation("HE0", "GC2")


def test_algorithm_5_moves_children_into_their_parents_frame() -> None:
    rel = fitted_learner().relations_
    moved = rel.transformed_key_points_
    # HE1 relative to HE0: the column offset is gone, the height of the staple remains
    assert np.ptp(moved[1, :, 0]) < 0.005
    assert np.ptp(moved[1, :, 2]) > 0.08
    # the grasp relative to HE1 (demonstrated HE1 key points, not HE0's added back)
    assert np.ptp(moved[2, :, 0]) < 0.001
    # the position data moved with the key points, per trial
    for r in range(5):
        pos = rel.transformed_positions_[r]
        np.testing.assert_allclose(pos[:, -1], moved[r])
    np.testing.assert_array_equal(moved[0], rel.key_points_[0])  # a root child stays


@settings(max_examples=60, deadline=None)
@given(key_point_sets(), st.data())
def test_the_learned_tree_reproduces_the_mean_goals(k: np.ndarray, data: st.DataObject) -> None:
    parents = [ROOT] + [data.draw(st.sampled_from([ROOT, *range(m)])) for m in range(1, len(k))]
    tree, moved, _ = build_relation_tree(k, parents)
    np.testing.assert_allclose(tree.world_goals(), k.mean(axis=1), atol=1e-9)
    # Algorithm 5 line 5 is the same with the transformed key points (mean T = 0)
    for c, p in enumerate(parents):
        if p != ROOT:
            np.testing.assert_allclose(
                tree.translation(p, c), (moved[c] - k[p]).mean(axis=0), atol=1e-9
            )
            # the child's spread relative to the parent is what remains
            np.testing.assert_allclose(
                moved[c] - moved[c].mean(0), (k[c] - k[p]) - (k[c] - k[p]).mean(0), atol=1e-9
            )


# -- the tree ------------------------------------------------------------------------


@settings(max_examples=80, deadline=None)
@given(trees(), st.data())
def test_translations_compose(tree: RelationTree, data: st.DataObject) -> None:
    for c in range(len(tree)):
        p = tree.parent_of(c)
        np.testing.assert_allclose(
            tree.world_goal(c), tree.world_goal(p) + tree.translation(p, c), atol=1e-12
        )
    child = data.draw(st.integers(0, len(tree) - 1))
    new = data.draw(arrays(np.float64, (3,), elements=coordinates))
    before = tree.world_goals()
    delta = new - tree.translation(tree.parent_of(child), child)
    tree.update(child, new)
    after = tree.world_goals()
    moved = {child, *tree.descendants(child)}
    for s in range(len(tree)):
        expected = before[s] + delta if s in moved else before[s]
        np.testing.assert_allclose(after[s], expected, atol=1e-9)


def test_tree_queries() -> None:
    tree = RelationTree.from_translations(
        [ROOT, 0, 1, ROOT],
        [[1, 0, 0], [0, 1, 0], [0, 0, 1], [5, 5, 5]],
        ["HE0", "HE1", "GC2", "GO3"],
    )
    assert tree.children() == (0, 3)
    assert tree.children("HE0") == (1,)
    assert tree.descendants("HE0") == (1, 2)
    assert tree.path("GC2") == (0, 1, 2)
    assert tree.parent_of("GC2") == 1 and tree.parent_of(0) == ROOT
    np.testing.assert_array_equal(tree.world_goal("GC2"), [1, 1, 1])
    np.testing.assert_array_equal(tree.world_goal(ROOT), [0, 0, 0])
    edges = [(p, c) for p, c, _ in tree]
    assert edges == [(ROOT, 0), (0, 1), (1, 2), (ROOT, 3)]
    copy = tree.copy()
    copy.update("HE0", [2, 0, 0])
    np.testing.assert_array_equal(tree.world_goal("GC2"), [1, 1, 1])  # the original stays
    np.testing.assert_array_equal(copy.world_goal("GC2"), [2, 1, 1])
    with pytest.raises(ValueError, match="no skill 'MO9'"):
        tree.index("MO9")
    with pytest.raises(ValueError, match="3 finite numbers"):
        tree.update("HE0", [1.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="must be ROOT"):
        RelationTree.from_translations([ROOT, 2, ROOT], np.zeros((3, 3)))


def test_the_dot_rendering_of_fig_6_9() -> None:
    dot = fitted_learner().to_dot()
    assert dot.startswith('digraph "relation_tree" {')
    for edge in ('"root" -> "HE0"', '"HE0" -> "HE1"', '"HE1" -> "GC2"', '"root" -> "GO3"'):
        assert edge in dot
    assert '"root" -> "MO4"' in dot
    assert dot.count("->") == 5
    label = RelationTree.from_translations([ROOT], [[0.1, -0.25, 1.0]], ['a "b"']).to_dot()
    assert '"root" -> "a \\"b\\"" [label="(0.100, -0.250, 1.000)"];' in label
