"""Whole-task demonstrations to skill sequences (thesis ch. 5), being built (issue 12).

So far: the features of the data-driven sliding-window recognition
(:mod:`.window_features`, Sec. 5.2.3 and Table 5.1) and its classifier and segmentation
(:mod:`.windowed`, Algorithm 2); the symbolic recognition of the logic skills
(:mod:`.symbolic`, Algorithm 1).
"""

from .symbolic import (
    GRIPPER_SKILLS,
    GRIPPER_STEP,
    LOGIC_SKILLS,
    SymbolicRecognizer,
    symbolic_segments,
)
from .window_features import (
    ADDED_FEATURES,
    SIGNALS,
    STATISTICS,
    WINDOW_FEATURE_NAMES,
    WINDOW_SECONDS,
    segment_features,
    signal_norms,
    window_features,
)
from .windowed import (
    CLASSIFIED_SKILLS,
    WINDOW_C,
    WINDOW_GAMMA,
    WindowRecognizer,
    label_runs,
    training_windows,
)

__all__ = [
    "ADDED_FEATURES",
    "CLASSIFIED_SKILLS",
    "GRIPPER_SKILLS",
    "GRIPPER_STEP",
    "LOGIC_SKILLS",
    "SIGNALS",
    "STATISTICS",
    "WINDOW_C",
    "WINDOW_FEATURE_NAMES",
    "WINDOW_GAMMA",
    "WINDOW_SECONDS",
    "SymbolicRecognizer",
    "WindowRecognizer",
    "label_runs",
    "segment_features",
    "signal_norms",
    "symbolic_segments",
    "training_windows",
    "window_features",
]
