"""Skill recognition from demonstrations (thesis Sec. 4.2): contact segmentation, the 30
contact features of Table 4.1, the SVM classifier with its long-term memory, and the
end-to-end pipeline (docs/recognition.md)."""

from fof_framework.recognition.classifier import (
    DEFAULT_GAMMA,
    ClassificationReport,
    CVResult,
    ModelFormatError,
    SkillClassifier,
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
from fof_framework.recognition.pipeline import (
    ContactDataset,
    RecognizedSegment,
    SkillRecognizer,
    contact_dataset,
    main_contact,
)
from fof_framework.recognition.segmentation import (
    ContactSegment,
    ContactSegmenter,
    StreamingSegmenter,
    gap_samples,
    segment_norms,
)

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
    "main_contact",
    "retrain",
    "segment_norms",
]
