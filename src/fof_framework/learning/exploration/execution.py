"""Adaptive task execution, Algorithm 6 of thesis Sec. 6.3.3, as pure logic (no simulator).

For r = 1 … N_r with parent p of r in the relation tree:

* lines 3–7, the goal: an HE skill explores relative to its parent,
  x_g = get_trafo(O, p) + P_r^out(N) − P_r^out(1); every other skill goes to its tree goal,
  x_g = get_trafo(O, r);
* line 8–9: x_s = the robot's position, ``execute(skill, x_s, x_g)``;
* lines 10–13, after an HE skill: the contact point x_c gives the new parent→child
  translation ₚtᶜ = x_c − get_trafo(O, p), stored in the tree, so every skill relative to
  r (and to its descendants) follows the explored contact.

The HE goal is computed as x_g = get_trafo(O, p) − μ_p + x_ep (μ_p: the parent's goal in
the *learned* tree — its mean key point; the origin for a root child; x_ep the HE's
exploration end point, learned in the parent's frame of Algorithm 5). The thesis writes the
offset as P^out(N) − P^out(1): the HE data starts where the parent ended, at its key point,
so P^out(1) ≈ μ_p and the two agree; but for a root child the literal formula would yield a
displacement instead of a position, and for a child executed later than right after its
parent P^out(1) is not the parent's goal at all. :attr:`TaskSkill.reference` can pass
P^out(1) to get the literal formula.

An HE skill that reaches x_ep without contact (``execute`` returns ``None``) ends the run
with :class:`ExplorationFailed`, naming the skill (thesis 6.5.1: an object outside the
exploration region is not found).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .relations import RelationTree
from .segments import SkillKind

__all__ = [
    "AdaptiveExecutor",
    "ExecutedSkill",
    "ExecutionResult",
    "ExplorationFailed",
    "TaskSkill",
    "plan_goals",
]


def _vector(value: ArrayLike, what: str) -> NDArray[np.float64]:
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise ValueError(f"{what} must be 3 finite numbers (x, y, z), got {value!r}")
    return arr


@dataclass(frozen=True, eq=False)
class TaskSkill:
    """What Algorithm 6 needs of a learned skill.

    Attributes:
        index: r, the skill's node in the relation tree.
        kind: HE, GC, GO or MO.
        name: its label (``HE0`` …).
        exploration_end: HE only: x_ep (3,) in the parent's frame of Algorithm 5
            (``HESkillLearner.end_point_``).
        reference: HE only, optional: the point the offset to x_ep is taken from. ``None``
            (default) uses the parent's learned goal μ_p (the origin for a root child);
            pass P^out(1) for the literal formula of line 4.
    """

    index: int
    kind: SkillKind
    name: str
    exploration_end: NDArray[np.float64] | None = None
    reference: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("HE", "GC", "GO", "MO"):
            raise ValueError(f"{self.name}: unknown skill kind {self.kind!r} (HE, GC, GO, MO)")
        if self.kind == "HE":
            if self.exploration_end is None:
                raise ValueError(f"{self.name}: an HE skill needs its exploration_end x_ep")
            object.__setattr__(
                self, "exploration_end", _vector(self.exploration_end, f"{self.name} x_ep")
            )
        if self.reference is not None:
            object.__setattr__(self, "reference", _vector(self.reference, f"{self.name} reference"))


class ExplorationFailed(RuntimeError):  # noqa: N818 - reads as what happened
    """An HE skill reached its exploration end point x_ep without contact."""

    def __init__(self, skill: TaskSkill, goal: NDArray[np.float64], result: ExecutionResult):
        self.skill = skill
        self.goal = goal
        self.result = result
        where = ", ".join(f"{x:.4g}" for x in goal)
        super().__init__(
            f"haptic exploration {skill.name} reached its exploration end point x_ep = "
            f"({where}) without contact: the object is outside the explored region (thesis "
            "6.5.1) or missing"
        )


@dataclass(frozen=True, eq=False)
class ExecutedSkill:
    """One step of Algorithm 6: skill, start x_s, goal x_g and (HE) contact x_c."""

    skill: TaskSkill
    start: NDArray[np.float64]
    goal: NDArray[np.float64]
    contact: NDArray[np.float64] | None = None


@dataclass(eq=False)
class ExecutionResult:
    """The executed steps and the adapted relation tree."""

    steps: list[ExecutedSkill] = field(default_factory=list)
    tree: RelationTree | None = None


def _goal(skill: TaskSkill, tree: RelationTree, learned: RelationTree) -> NDArray[np.float64]:
    """x_g of Algorithm 6, lines 3–7 (see the module docstring for the HE offset)."""
    if skill.kind != "HE":
        return tree.world_goal(skill.index)  # line 6
    parent = tree.parent_of(skill.index)
    assert skill.exploration_end is not None  # checked by TaskSkill
    reference = skill.reference if skill.reference is not None else learned.world_goal(parent)
    return tree.world_goal(parent) + skill.exploration_end - reference  # line 4


def _check_skills(tree: RelationTree, skills: Sequence[TaskSkill]) -> list[TaskSkill]:
    items = list(skills)
    for s in items:
        tree.index(s.index)  # raises for a skill the tree does not have
    order = [s.index for s in items]
    if order != sorted(order) or len(set(order)) != len(order):
        raise ValueError(
            f"skills must be given in sequence order, each once (Algorithm 6 runs r = 1 … "
            f"N_r); got the indices {order}"
        )
    return items


def plan_goals(tree: RelationTree, skills: Sequence[TaskSkill]) -> list[NDArray[np.float64]]:
    """The goals x_g of Algorithm 6 lines 3–7 for the tree as it is (no execution).

    With the learned tree this is the nominal plan: every HE contact as demonstrated on
    average.
    """
    items = _check_skills(tree, skills)
    return [_goal(s, tree, tree) for s in items]


class AdaptiveExecutor:
    """Algorithm 6: run the skills in order, adapting the relation tree by HE contacts.

    Args:
        tree: the learned relation tree (not modified: each run adapts a copy).
        skills: the skills in sequence order (:class:`TaskSkill`).
    """

    def __init__(self, tree: RelationTree, skills: Sequence[TaskSkill]) -> None:
        self.tree = tree
        self.skills = _check_skills(tree, skills)

    def run(
        self,
        execute: Callable[[TaskSkill, NDArray[np.float64], NDArray[np.float64]], ArrayLike | None],
        robot_position: Callable[[], ArrayLike],
    ) -> ExecutionResult:
        """Execute the task.

        Args:
            execute: ``execute(skill, x_s, x_g)`` runs one skill from x_s to x_g and
                returns, for an HE skill, the contact point x_c, or ``None`` if it reached
                x_g = x_ep without contact (other skills' return values are ignored).
            robot_position: the robot's current TCP position (3,) (get_robot_pos).

        Returns:
            The steps and the adapted tree.

        Raises:
            ExplorationFailed: an HE skill found no contact (``.result`` holds the steps
                up to and including it).
        """
        tree = self.tree.copy()
        result = ExecutionResult(tree=tree)
        for skill in self.skills:  # line 1
            parent = tree.parent_of(skill.index)  # line 2
            goal = _goal(skill, tree, self.tree)  # lines 3-7
            start = _vector(robot_position(), "robot_position()")  # line 8
            outcome = execute(skill, start.copy(), goal.copy())  # line 9
            if skill.kind != "HE":  # line 10
                result.steps.append(ExecutedSkill(skill, start, goal))
                continue
            if outcome is None:
                result.steps.append(ExecutedSkill(skill, start, goal))
                raise ExplorationFailed(skill, goal, result)
            contact = _vector(outcome, f"contact point of {skill.name}")  # line 11
            tree.update(skill.index, contact - tree.world_goal(parent))  # lines 12-13
            result.steps.append(ExecutedSkill(skill, start, goal, contact))
        return result
