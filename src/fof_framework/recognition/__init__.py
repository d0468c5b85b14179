"""Skill recognition from demonstrations (thesis Sec. 4.2): contact segmentation, features."""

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
from fof_framework.recognition.segmentation import (
    ContactSegment,
    ContactSegmenter,
    StreamingSegmenter,
    gap_samples,
    segment_norms,
)

__all__ = [
    "FEATURE_NAMES",
    "FEATURE_VERSION",
    "MIN_SAMPLES",
    "ZPC_DEADBAND_ABS",
    "ZPC_DEADBAND_REL",
    "ContactSegment",
    "ContactSegmenter",
    "SegmentTooShort",
    "StreamingSegmenter",
    "contact_features",
    "feature_matrix",
    "gap_samples",
    "segment_norms",
]
