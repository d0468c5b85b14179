"""Learning adaptive exploration tasks from demonstrations (thesis Sec. 6.2–6.3).

* :mod:`.preprocess` — idle removal, 1 Hz low-pass, DTW alignment to the medoid (6.2.2);
* :mod:`.segments` — IC/NC and gripper segmentation, the skill mapping of Fig. 6.3;
* :mod:`.relations` — key points, relation distances (Eqs. 6.1–6.4), relation tree
  (Algorithm 5) and its DOT rendering (Fig. 6.9);
* :mod:`.he` — the haptic exploration skill's path (6.3.2);
* :mod:`.execution` — adaptive task execution (Algorithm 6) as pure logic;
* :mod:`.learner` — all of it in one estimator;
* :mod:`.model` — the learned task as a model file (motions: GMM/GMR, DMPs);
* :mod:`.steps` — the learned task as skill instances (``explore``, ``learned_motion``);
* :mod:`.cli` — ``fof learn exploration``.

The names below are imported on first use: registering ``fof learn`` loads neither
scikit-learn nor numba.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ...lazy_exports import lazy_exports

if TYPE_CHECKING:
    from .execution import (
        AdaptiveExecutor,
        ExecutedSkill,
        ExecutionResult,
        ExplorationFailed,
        TaskSkill,
        plan_goals,
    )
    from .he import (
        HESkillLearner,
        average_quaternions,
        exploration_direction,
        max_contact_forces,
    )
    from .learner import (
        ExplorationTaskLearner,
    )
    from .model import (
        LearnedSkill,
        LearnedTask,
        ModelFileError,
        learn_model,
        load_model,
    )
    from .preprocess import (
        DemonstrationPreprocessor,
        as_trials,
        idle_mask,
        remove_idle,
    )
    from .relations import (
        ROOT,
        RelationTree,
        SkillRelationLearner,
        build_relation_tree,
        key_points,
        relation_distances,
        relation_matrix,
        select_parents,
    )
    from .segments import (
        GripperEvent,
        SegmentationError,
        SegmentedSkill,
        TaskSegment,
        TaskSegmenter,
        gripper_events,
        segments_to_skills,
    )
    from .steps import (
        task_spec,
    )

_LAZY: dict[str, str] = {
    "AdaptiveExecutor": "execution",
    "ExecutedSkill": "execution",
    "ExecutionResult": "execution",
    "ExplorationFailed": "execution",
    "TaskSkill": "execution",
    "plan_goals": "execution",
    "HESkillLearner": "he",
    "average_quaternions": "he",
    "exploration_direction": "he",
    "max_contact_forces": "he",
    "ExplorationTaskLearner": "learner",
    "DemonstrationPreprocessor": "preprocess",
    "as_trials": "preprocess",
    "idle_mask": "preprocess",
    "remove_idle": "preprocess",
    "ROOT": "relations",
    "RelationTree": "relations",
    "SkillRelationLearner": "relations",
    "build_relation_tree": "relations",
    "key_points": "relations",
    "relation_distances": "relations",
    "relation_matrix": "relations",
    "select_parents": "relations",
    "GripperEvent": "segments",
    "SegmentationError": "segments",
    "SegmentedSkill": "segments",
    "TaskSegment": "segments",
    "TaskSegmenter": "segments",
    "gripper_events": "segments",
    "segments_to_skills": "segments",
    "LearnedSkill": "model",
    "LearnedTask": "model",
    "ModelFileError": "model",
    "learn_model": "model",
    "load_model": "model",
    "task_spec": "steps",
}

__getattr__, __dir__ = lazy_exports(__name__, _LAZY)

__all__ = [
    "ROOT",
    "AdaptiveExecutor",
    "DemonstrationPreprocessor",
    "ExecutedSkill",
    "ExecutionResult",
    "ExplorationFailed",
    "ExplorationTaskLearner",
    "GripperEvent",
    "HESkillLearner",
    "LearnedSkill",
    "LearnedTask",
    "ModelFileError",
    "RelationTree",
    "SegmentationError",
    "SegmentedSkill",
    "SkillRelationLearner",
    "TaskSegment",
    "TaskSegmenter",
    "TaskSkill",
    "as_trials",
    "average_quaternions",
    "build_relation_tree",
    "exploration_direction",
    "gripper_events",
    "idle_mask",
    "key_points",
    "learn_model",
    "load_model",
    "max_contact_forces",
    "plan_goals",
    "relation_distances",
    "relation_matrix",
    "remove_idle",
    "segments_to_skills",
    "select_parents",
    "task_spec",
]
