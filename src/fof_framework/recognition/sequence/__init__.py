"""Whole-task demonstrations to skill sequences (thesis ch. 5).

* :mod:`.symbolic` — the symbolic recognition of the logic skills (Algorithm 1);
* :mod:`.sequence_features`, :mod:`.windowed` — the sliding-window features (Sec. 5.2.3,
  Table 5.1) and the window SVM (Algorithm 2);
* :mod:`.combined` — the segments pool, the segment SVM's scores, greedy insertion and
  finalisation (Sec. 5.2.4);
* :mod:`.recognizer` — :class:`SequenceRecognizer`, both SVMs and the symbolic rules,
  trained and run in batch; :mod:`.online` — Algorithm 3's streaming recognizer;
* :mod:`.result` — :class:`RecognizedSkill`, the output of every stage.

The names below are imported on first use (PEP 562 ``__getattr__``), as in
:mod:`fof_framework.recognition`: ``fof --help`` imports :mod:`.cli`, which runs this file,
and must not load scikit-learn.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ...lazy_exports import lazy_exports

if TYPE_CHECKING:
    from fof_framework.recognition.sequence.combined import (
        MIN_SKILL_SECONDS,
        combine,
        combine_region,
        merge_short,
        segments_pool,
    )
    from fof_framework.recognition.sequence.online import (
        OnlineSequenceRecognizer,
        SequenceUpdate,
    )
    from fof_framework.recognition.sequence.recognizer import (
        SequenceRecognizer,
        training_segments,
    )
    from fof_framework.recognition.sequence.result import (
        CONSOLIDATION_STATES,
        ConsolidationState,
        RecognizedSkill,
    )
    from fof_framework.recognition.sequence.sequence_features import (
        ADDED_FEATURES,
        SIGNALS,
        STATISTICS,
        WINDOW_FEATURE_NAMES,
        WINDOW_SECONDS,
        segment_features,
        signal_norms,
        window_features,
    )
    from fof_framework.recognition.sequence.symbolic import (
        GRIPPER_SKILLS,
        GRIPPER_STEP,
        LOGIC_SKILLS,
        SymbolicRecognizer,
        symbolic_segments,
    )
    from fof_framework.recognition.sequence.windowed import (
        CLASSIFIED_SKILLS,
        WINDOW_C,
        WINDOW_GAMMA,
        WINDOW_STRIDE,
        WindowRecognizer,
        label_runs,
        training_windows,
    )

_EXPORTS: dict[str, str] = {
    "ADDED_FEATURES": "sequence_features",
    "CLASSIFIED_SKILLS": "windowed",
    "CONSOLIDATION_STATES": "result",
    "ConsolidationState": "result",
    "GRIPPER_SKILLS": "symbolic",
    "GRIPPER_STEP": "symbolic",
    "LOGIC_SKILLS": "symbolic",
    "MIN_SKILL_SECONDS": "combined",
    "OnlineSequenceRecognizer": "online",
    "RecognizedSkill": "result",
    "SIGNALS": "sequence_features",
    "STATISTICS": "sequence_features",
    "SequenceRecognizer": "recognizer",
    "SequenceUpdate": "online",
    "SymbolicRecognizer": "symbolic",
    "WINDOW_C": "windowed",
    "WINDOW_FEATURE_NAMES": "sequence_features",
    "WINDOW_GAMMA": "windowed",
    "WINDOW_STRIDE": "windowed",
    "WINDOW_SECONDS": "sequence_features",
    "WindowRecognizer": "windowed",
    "combine": "combined",
    "combine_region": "combined",
    "label_runs": "windowed",
    "merge_short": "combined",
    "segment_features": "sequence_features",
    "segments_pool": "combined",
    "signal_norms": "sequence_features",
    "symbolic_segments": "symbolic",
    "training_segments": "recognizer",
    "training_windows": "windowed",
    "window_features": "sequence_features",
}

__all__ = [
    "ADDED_FEATURES",
    "CLASSIFIED_SKILLS",
    "CONSOLIDATION_STATES",
    "GRIPPER_SKILLS",
    "GRIPPER_STEP",
    "LOGIC_SKILLS",
    "MIN_SKILL_SECONDS",
    "SIGNALS",
    "STATISTICS",
    "WINDOW_C",
    "WINDOW_FEATURE_NAMES",
    "WINDOW_GAMMA",
    "WINDOW_SECONDS",
    "WINDOW_STRIDE",
    "ConsolidationState",
    "OnlineSequenceRecognizer",
    "RecognizedSkill",
    "SequenceRecognizer",
    "SequenceUpdate",
    "SymbolicRecognizer",
    "WindowRecognizer",
    "combine",
    "combine_region",
    "label_runs",
    "merge_short",
    "segment_features",
    "segments_pool",
    "signal_norms",
    "symbolic_segments",
    "training_segments",
    "training_windows",
    "window_features",
]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
