"""Skill recognition from demonstrations (thesis Sec. 4.2): contact segmentation, the 30
contact features of Table 4.1, the SVM classifier with its model files, evaluation and
long-term memory, the end-to-end pipeline and the record of its results in the knowledge
base (docs/recognition.md).

The names below are imported on first use (PEP 562 ``__getattr__``): importing a submodule
such as :mod:`fof_framework.recognition.cli` runs this file, and the ``fof`` command line
must start without loading scikit-learn or scipy (issue 9, "fast CLI").
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy_exports import lazy_exports

if TYPE_CHECKING:
    from fof_framework.recognition.classifier import DEFAULT_GAMMA, SkillClassifier
    from fof_framework.recognition.evaluation import (
        ClassificationReport,
        CVResult,
        cross_validate,
        grid_search,
    )
    from fof_framework.recognition.features import (
        FEATURE_NAMES,
        FEATURE_VERSION,
        MIN_SAMPLES,
        ZPC_DEADBAND_ABS,
        ZPC_DEADBAND_REL,
        SegmentTooShort,
        contact_features,
        feature_matrix,
    )
    from fof_framework.recognition.memory import LongTermMemory, MemoryFormatError, retrain
    from fof_framework.recognition.model_file import (
        ModelFormatError,
        load_model,
        read_header,
        save_model,
    )
    from fof_framework.recognition.pipeline import (
        ContactDataset,
        RecognizedSegment,
        SkillRecognizer,
        contact_dataset,
        main_contact,
    )
    from fof_framework.recognition.results import record_recognition
    from fof_framework.recognition.segmentation import (
        ContactSegment,
        ContactSegmenter,
        StreamingSegmenter,
        gap_samples,
        segment_norms,
    )

_EXPORTS: dict[str, str] = {
    "DEFAULT_GAMMA": "classifier",
    "SkillClassifier": "classifier",
    "CVResult": "evaluation",
    "ClassificationReport": "evaluation",
    "cross_validate": "evaluation",
    "grid_search": "evaluation",
    "FEATURE_NAMES": "features",
    "FEATURE_VERSION": "features",
    "MIN_SAMPLES": "features",
    "ZPC_DEADBAND_ABS": "features",
    "ZPC_DEADBAND_REL": "features",
    "SegmentTooShort": "features",
    "contact_features": "features",
    "feature_matrix": "features",
    "LongTermMemory": "memory",
    "MemoryFormatError": "memory",
    "retrain": "memory",
    "ModelFormatError": "model_file",
    "load_model": "model_file",
    "read_header": "model_file",
    "save_model": "model_file",
    "ContactDataset": "pipeline",
    "RecognizedSegment": "pipeline",
    "SkillRecognizer": "pipeline",
    "contact_dataset": "pipeline",
    "main_contact": "pipeline",
    "record_recognition": "results",
    "ContactSegment": "segmentation",
    "ContactSegmenter": "segmentation",
    "StreamingSegmenter": "segmentation",
    "gap_samples": "segmentation",
    "segment_norms": "segmentation",
}
"""Exported name → the submodule that defines it."""

__all__ = [
    "DEFAULT_GAMMA",
    "FEATURE_NAMES",
    "FEATURE_VERSION",
    "MIN_SAMPLES",
    "ZPC_DEADBAND_ABS",
    "ZPC_DEADBAND_REL",
    "CVResult",
    "ClassificationReport",
    "ContactDataset",
    "ContactSegment",
    "ContactSegmenter",
    "LongTermMemory",
    "MemoryFormatError",
    "ModelFormatError",
    "RecognizedSegment",
    "SegmentTooShort",
    "SkillClassifier",
    "SkillRecognizer",
    "StreamingSegmenter",
    "contact_dataset",
    "contact_features",
    "cross_validate",
    "feature_matrix",
    "gap_samples",
    "grid_search",
    "load_model",
    "main_contact",
    "read_header",
    "record_recognition",
    "retrain",
    "save_model",
    "segment_norms",
]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
