"""Adaptive task execution, Algorithm 6 (thesis 6.3.3), against a toy box world."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fof_framework.learning.exploration import (
    ROOT,
    AdaptiveExecutor,
    ExplorationFailed,
    RelationTree,
    TaskSkill,
    plan_goals,
)

from .exploration_box import GRASP_BELOW_TOP, HOME, LAYOUT_A, LAYOUT_B, PLACE, fitted_learner

BOX = 0.1


def boxes(*locations: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """AABBs of boxes at p<column><row> (column 1 at x = 0.4, column 2 at x = 0.5)."""
    out = []
    for loc in locations:
        col, row = int(loc[1]), int(loc[2])
        centre = np.array([0.3 + BOX * col, 0.0, BOX * (row - 0.5)])
        out.append((centre - BOX / 2, centre + BOX / 2))
    return out


def first_hit(a: np.ndarray, b: np.ndarray, world: list) -> np.ndarray | None:
    """The first point of segment a → b inside a box (slab method), or None."""
    d = b - a
    best = None
    for lo, hi in world:
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (lo - a) / d, (hi - a) / d
        t1 = np.where(d == 0, np.where((a >= lo) & (a <= hi), -np.inf, np.inf), t1)
        t2 = np.where(d == 0, np.where((a >= lo) & (a <= hi), np.inf, -np.inf), t2)
        enter = np.max(np.minimum(t1, t2))
        leave = np.min(np.maximum(t1, t2))
        if enter <= leave and 0.0 <= enter <= 1.0 and (best is None or enter < best):
            best = enter
    return None if best is None else a + best * d


class ToyCell:
    """execute()/robot_position() for Algorithm 6: HE skills explore their EEP line."""

    def __init__(self, world: list, k_e: dict[int, tuple[float, np.ndarray]]) -> None:
        self.world = world
        self.k_e = k_e  # skill index -> (k_e, e)
        self.position = HOME.copy()
        self.calls: list[tuple[str, np.ndarray, np.ndarray]] = []

    def execute(self, skill: TaskSkill, start: np.ndarray, goal: np.ndarray) -> np.ndarray | None:
        self.calls.append((skill.name, start, goal))
        if skill.kind != "HE":
            self.position = goal
            return None
        k_e, e = self.k_e[skill.index]
        contact = first_hit(goal - 2 * k_e * e, goal, self.world)  # x_sp → x_ep, shifted
        self.position = goal if contact is None else contact
        return contact

    def robot_position(self) -> np.ndarray:
        return self.position


def _cell(*locations: str) -> ToyCell:
    learner = fitted_learner()
    k_e = {i: (he.k_e_, he.direction_) for i, he in learner.exploration_.items()}
    return ToyCell(boxes(*locations), k_e)


def test_the_learned_plan_goes_to_the_mean_demonstrated_goals() -> None:
    learner = fitted_learner()
    goals = plan_goals(learner.tree_, learner.task_skills_)
    k = learner.relations_.key_points_.mean(axis=1)
    np.testing.assert_allclose(goals[0], learner.exploration_[0].end_point_)  # HE0 at root
    np.testing.assert_allclose(goals[1], learner.exploration_[1].end_point_)  # μ_p - μ_p
    for r in (2, 3, 4):
        np.testing.assert_allclose(goals[r], k[r])


@pytest.mark.parametrize(
    ("locations", "grasp"),
    [
        (("p11", "p21", "p22"), [0.5, 0.0, LAYOUT_A.top - GRASP_BELOW_TOP]),  # demo A
        (("p11",), [0.4, 0.0, LAYOUT_B.top - GRASP_BELOW_TOP]),  # demo B
        (("p11", "p12", "p21"), [0.5, 0.0, 0.1 - GRASP_BELOW_TOP]),  # unseen, Fig. 6.11
        (("p11", "p12"), [0.4, 0.0, 0.2 - GRASP_BELOW_TOP]),  # unseen
    ],
)
def test_the_pick_follows_the_explored_boxes(locations: tuple[str, ...], grasp: list) -> None:
    learner = fitted_learner()
    cell = _cell(*locations)
    result = learner.executor().run(cell.execute, cell.robot_position)
    steps = result.steps
    assert [s.skill.name for s in steps] == ["HE0", "HE1", "GC2", "GO3", "MO4"]
    he0, he1, gc, go, mo = steps
    assert he0.contact is not None and he1.contact is not None
    # the contacts are on the boxes: the bottom row's face, the column's top
    assert he0.contact[0] == pytest.approx(max(0.3 + BOX * int(x[1]) for x in locations) + 0.05)
    # lines 12-13: the tree follows the contacts
    tree = result.tree
    assert tree is not None
    np.testing.assert_allclose(tree.world_goal("HE0"), he0.contact)
    np.testing.assert_allclose(tree.world_goal("HE1"), he1.contact)
    # line 4: HE1 explores relative to HE0's contact
    mu0 = learner.tree_.world_goal("HE0")
    np.testing.assert_allclose(he1.goal, he0.contact - mu0 + learner.exploration_[1].end_point_)
    # line 6: the grasp is relative to HE1's contact, so it lands on the box found
    np.testing.assert_allclose(gc.goal, he1.contact + learner.tree_.translation("HE1", "GC2"))
    np.testing.assert_allclose(gc.goal, grasp, atol=0.015)
    # the place and home poses are fixed
    np.testing.assert_allclose(go.goal, PLACE, atol=0.005)
    np.testing.assert_allclose(mo.goal, HOME, atol=0.005)
    # x_s is where the robot is when the skill starts
    np.testing.assert_allclose(gc.start, he1.contact)
    np.testing.assert_allclose(go.start, gc.goal)
    # the learned tree is not changed by a run
    np.testing.assert_allclose(learner.tree_.world_goal("HE0"), mu0)


def test_dependent_goals_move_by_the_contact_translation() -> None:
    learner = fitted_learner()
    nominal = plan_goals(learner.tree_, learner.task_skills_)
    cell = _cell("p11", "p12", "p21")
    result = learner.executor().run(cell.execute, cell.robot_position)
    he0, he1, gc, go, mo = result.steps
    assert he0.contact is not None and he1.contact is not None
    shift0 = he0.contact - learner.tree_.world_goal("HE0")
    np.testing.assert_allclose(he1.goal, nominal[1] + shift0)
    shift1 = he1.contact - learner.tree_.world_goal("HE1")
    np.testing.assert_allclose(gc.goal, nominal[2] + shift1)
    np.testing.assert_allclose(go.goal, nominal[3])
    np.testing.assert_allclose(mo.goal, nominal[4])


def test_an_exploration_without_contact_fails_naming_the_skill() -> None:
    learner = fitted_learner()
    cell = _cell()  # no boxes at all
    with pytest.raises(ExplorationFailed, match="HE0 reached its exploration end point") as info:
        learner.executor().run(cell.execute, cell.robot_position)
    assert info.value.skill.name == "HE0"
    np.testing.assert_allclose(info.value.goal, learner.exploration_[0].end_point_)
    assert [s.skill.name for s in info.value.result.steps] == ["HE0"]
    # a thin wall the horizontal touch finds, with nothing below the vertical exploration
    wall = (np.array([0.54, -0.05, 0.0]), np.array([0.55, 0.05, 0.06]))
    cell = ToyCell([wall], {i: (he.k_e_, he.direction_) for i, he in learner.exploration_.items()})
    with pytest.raises(ExplorationFailed, match="HE1 reached") as info:
        learner.executor().run(cell.execute, cell.robot_position)
    steps = info.value.result.steps
    assert [s.skill.name for s in steps] == ["HE0", "HE1"]
    assert steps[0].contact is not None and steps[1].contact is None


def test_the_literal_reference_of_line_4() -> None:
    tree = RelationTree.from_translations([ROOT, 0], [[1.0, 0, 0], [0, 0, 1.0]], ["HE0", "HE1"])
    x_ep = np.array([1.0, 0.0, 0.5])
    skills = [
        TaskSkill(0, "HE", "HE0", np.array([2.0, 0, 0])),
        TaskSkill(1, "HE", "HE1", x_ep, reference=np.array([0.9, 0.0, 0.0])),  # P_out(1)
    ]
    goals = plan_goals(tree, skills)
    np.testing.assert_allclose(goals[1], tree.world_goal(0) + x_ep - [0.9, 0, 0])
    default = plan_goals(tree, [skills[0], TaskSkill(1, "HE", "HE1", x_ep)])
    np.testing.assert_allclose(default[1], x_ep)  # μ_p - μ_p: as learned


def test_bad_execution_input_is_named() -> None:
    tree = RelationTree.from_translations([ROOT, 0], np.zeros((2, 3)), ["MO0", "GC1"])
    with pytest.raises(ValueError, match="an HE skill needs its exploration_end"):
        TaskSkill(0, "HE", "HE0")
    with pytest.raises(ValueError, match="unknown skill kind"):
        TaskSkill(0, "XX", "XX0")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="sequence order"):
        AdaptiveExecutor(tree, [TaskSkill(1, "GC", "GC1"), TaskSkill(0, "MO", "MO0")])
    with pytest.raises(ValueError, match="out of range"):
        AdaptiveExecutor(tree, [TaskSkill(5, "GC", "GC5")])
    executor = AdaptiveExecutor(tree, [TaskSkill(0, "MO", "MO0")])
    with pytest.raises(ValueError, match=r"robot_position\(\) must be 3 finite numbers"):
        executor.run(lambda *_: None, lambda: [0.0, 0.0])


@st.composite
def task_with_one_exploration(draw: st.DrawFn) -> tuple[RelationTree, list[TaskSkill], int]:
    n = draw(st.integers(1, 7))
    parents = [ROOT] + [draw(st.sampled_from([ROOT, *range(m)])) for m in range(1, n)]
    coords = st.floats(-1.0, 1.0, allow_nan=False)
    tree = RelationTree.from_translations(
        parents, draw(arrays(np.float64, (n, 3), elements=coords))
    )
    h = draw(st.integers(0, n - 1))
    x_ep = draw(arrays(np.float64, (3,), elements=coords))
    skills = [
        TaskSkill(i, "HE", f"S{i}", x_ep) if i == h else TaskSkill(i, "MO", f"S{i}")
        for i in range(n)
    ]
    return tree, skills, h


@settings(max_examples=80, deadline=None)
@given(task_with_one_exploration(), arrays(np.float64, (3,), elements=st.floats(-1.0, 1.0)))
def test_a_contact_moves_exactly_the_skills_below_it(
    task: tuple[RelationTree, list[TaskSkill], int], contact: np.ndarray
) -> None:
    tree, skills, h = task
    learned = tree.world_goals()
    result = AdaptiveExecutor(tree, skills).run(
        lambda skill, start, goal: contact if skill.kind == "HE" else None,
        lambda: np.zeros(3),
    )
    below = set(tree.descendants(h))
    delta = contact - learned[h]
    for step in result.steps:
        i = step.skill.index
        if i == h:
            np.testing.assert_allclose(step.goal, skills[h].exploration_end, atol=1e-12)
        elif i in below:
            np.testing.assert_allclose(step.goal, learned[i] + delta, atol=1e-9)
        else:
            np.testing.assert_allclose(step.goal, learned[i], atol=1e-12)
    assert result.tree is not None
    np.testing.assert_allclose(result.tree.world_goal(h), contact, atol=1e-12)
    np.testing.assert_allclose(tree.world_goals(), learned)  # the learned tree stays
