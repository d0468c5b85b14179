"""Learning an adaptive exploration task from I ≥ 2 demonstrations (thesis Sec. 6.2–6.3).

:class:`ExplorationTaskLearner` chains the steps: pre-processing and common segmentation
(:class:`~.segments.TaskSegmenter`, Sec. 6.2.2–6.2.3), skill relations and the relation
tree (:class:`~.relations.SkillRelationLearner`, Sec. 6.3.1, Algorithm 5), the exploration
motion of every HE skill (:class:`~.he.HESkillLearner`, Sec. 6.3.2, on the data already
moved into its parent's frame), and hands out an :class:`~.execution.AdaptiveExecutor`
(Algorithm 6). The motion encoding of the free skills (GMR/DMP, Eqs. 6.5–6.6) is not part
of it: their (transformed) data are in ``relations_.transformed_positions_``.

A demonstration set without any contact yields no HE skill. The segmentation accepts that
(a plain pick-and-place is a valid task), but this learner is for *exploration* tasks and
by default (``require_exploration=True``) rejects it with the largest averaged and
per-trial forces, which tells a too-light touch from contacts that the averaging lost.
"""

# sklearn naming (X for the data handed to fit) is kept on purpose.
# ruff: noqa: N803

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from sklearn.base import BaseEstimator, clone

from fof_framework.demo.model import FORCE, POSITION, TORQUE, Demonstration
from fof_framework.recognition.segmentation import ContactSegmenter

from .execution import AdaptiveExecutor, TaskSkill
from .he import HESkillLearner
from .preprocess import DemonstrationPreprocessor
from .relations import DEFAULT_TIE_TOLERANCE, SkillRelationLearner
from .segments import GRIPPER_CHANGE, TaskSegmenter

__all__ = ["ExplorationTaskLearner"]


class ExplorationTaskLearner(BaseEstimator):
    """Thesis Sec. 6.2–6.3: an adaptive task of MO, HE, GC, GO skills and their relations.

    Args:
        preprocessor: :class:`DemonstrationPreprocessor` (default parameters if ``None``).
        contact_segmenter: Algorithm 4 thresholds (``ContactSegmenter()`` if ``None``).
        gripper_change: see :func:`~.segments.gripper_events`.
        tie_tolerance: see :func:`~.relations.select_parents`.
        exploration: :class:`HESkillLearner` template for every HE skill.
        require_exploration: raise when the demonstrations contain no HE skill.

    Attributes:
        segmenter_: the fitted :class:`TaskSegmenter` (``segmenter_.preprocessor_`` holds
            the pre-processing).
        skills_: the recognized skills R (:class:`~.segments.SegmentedSkill`).
        relations_: the fitted :class:`SkillRelationLearner`.
        tree_: the learned :class:`~.relations.RelationTree`.
        exploration_: skill index → fitted :class:`HESkillLearner`, one per HE skill.
        task_skills_: the :class:`TaskSkill` sequence for Algorithm 6.
    """

    def __init__(
        self,
        preprocessor: DemonstrationPreprocessor | None = None,
        contact_segmenter: ContactSegmenter | None = None,
        gripper_change: float = GRIPPER_CHANGE,
        tie_tolerance: float = DEFAULT_TIE_TOLERANCE,
        exploration: HESkillLearner | None = None,
        require_exploration: bool = True,
    ) -> None:
        self.preprocessor = preprocessor
        self.contact_segmenter = contact_segmenter
        self.gripper_change = gripper_change
        self.tie_tolerance = tie_tolerance
        self.exploration = exploration
        self.require_exploration = require_exploration

    def fit(self, X: Sequence[ArrayLike | Demonstration], y: Any = None) -> ExplorationTaskLearner:
        """Learn the task from the I ≥ 2 trials ``X``; ``y`` is ignored. Returns ``self``.

        Raises:
            ValueError: fewer than two trials or malformed ones; no common segmentation
                (:class:`~.segments.SegmentationError`); no contact at all while
                ``require_exploration``; an HE skill whose contacts do not spread.
        """
        segmenter = TaskSegmenter(
            preprocessor=self.preprocessor,
            contact_segmenter=self.contact_segmenter,
            gripper_change=self.gripper_change,
        ).fit(X)
        skills = segmenter.skills_
        if self.require_exploration and not any(s.kind == "HE" for s in skills):
            raise ValueError(self._no_contact_message(segmenter))
        relations = SkillRelationLearner(tie_tolerance=self.tie_tolerance).fit(skills)
        positions = relations.transformed_positions_
        assert positions is not None  # fit passes the skills' positions
        template = self.exploration if self.exploration is not None else HESkillLearner()
        exploration: dict[int, HESkillLearner] = {}
        task_skills: list[TaskSkill] = []
        for skill in skills:
            if skill.kind != "HE":
                task_skills.append(TaskSkill(skill.index, skill.kind, skill.name))
                continue
            data = skill.data.copy()
            data[:, :, POSITION] = positions[skill.index]
            learner = clone(template).fit(data, contact_start=skill.contact_start, name=skill.name)
            exploration[skill.index] = learner
            task_skills.append(TaskSkill(skill.index, "HE", skill.name, learner.end_point_))
        self.segmenter_ = segmenter
        self.skills_ = skills
        self.relations_ = relations
        self.tree_ = relations.tree_
        self.exploration_ = exploration
        self.task_skills_ = task_skills
        return self

    @staticmethod
    def _no_contact_message(segmenter: TaskSegmenter) -> str:
        pre = segmenter.preprocessor_
        averaged = float(np.linalg.norm(pre.force_mean_, axis=1).max())
        trials = [float(np.linalg.norm(t[:, FORCE], axis=1).max()) for t in pre.trials_]
        torques = [float(np.linalg.norm(t[:, TORQUE], axis=1).max()) for t in pre.trials_]
        cs = segmenter.contact_segmenter or ContactSegmenter()
        per_trial = ", ".join(
            f"trial {i}: {f:.3g} N / {t:.3g} Nm"
            for i, (f, t) in enumerate(zip(trials, torques, strict=True))
        )
        return (
            "no haptic exploration (HE) skill: the averaged wrench never exceeds the contact "
            f"thresholds {cs.force_threshold:g} N / {cs.torque_threshold:g} Nm (largest "
            f"averaged |F_m| = {averaged:.3g} N; filtered per-trial maxima {per_trial}); an "
            "exploration task needs a touch in every demonstration "
            "(require_exploration=False accepts tasks without contact)"
        )

    def executor(self) -> AdaptiveExecutor:
        """An :class:`AdaptiveExecutor` over the learned tree and skills (Algorithm 6)."""
        return AdaptiveExecutor(self.tree_, self.task_skills_)

    def to_dot(self) -> str:
        """The learned relation tree in Graphviz DOT (thesis Fig. 6.9)."""
        return self.tree_.to_dot()
