"""Skill recognition end to end (thesis Fig. 4.13): segment → features → classify.

:func:`contact_dataset` turns labelled single-skill demonstrations into the feature matrix
Z (m × 33) and labels y* of thesis 4.3.2, reporting — not hiding — demonstrations that
give no usable contact segment. :class:`SkillRecognizer` bundles a segmenter and a
trained :class:`~.classifier.SkillClassifier` for new demonstrations;
:func:`~.results.record_recognition` records what it found in the knowledge base.

Which contact segment represents a single-skill demonstration: the one with the largest
contact impulse Σ‖f‖·Δt. A demonstration often has a few brief extra contacts (a graze
on the approach, a bump on release); the skill's own contact is the one that carries the
force longest, which is also how a person would point at "the" contact in a plot.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..constants import UNSURE_MARGIN
from ..demo.model import FORCE, Demonstration
from .classifier import SkillClassifier
from .features import FEATURE_NAMES, MIN_SAMPLES, SegmentTooShort, contact_features
from .segmentation import ContactSegment, ContactSegmenter


def main_contact(demo: Demonstration, segments: Sequence[ContactSegment]) -> ContactSegment:
    """The segment with the largest contact impulse (see the module docstring)."""
    force = np.linalg.norm(demo.data[:, FORCE], axis=1)
    return max(segments, key=lambda s: float(force[s.slice].sum()))


@dataclass
class ContactDataset:
    """Features of the usable demonstrations plus what went wrong with the others.

    Attributes:
        X: feature matrix (m × 33), y: labels (m,), tools/environments: metadata (m,),
        index: position of each row's demonstration in the input, segments: the contact
        segment used per row, problems: (input index, demonstration name, message),
        attributes: each row's demonstration attributes (e.g. the teaching simulator's
        ``family`` and ``teacher``).
    """

    X: NDArray
    y: NDArray
    tools: NDArray
    environments: NDArray
    index: NDArray
    segments: list[ContactSegment] = field(default_factory=list)
    problems: list[tuple[int, str, str]] = field(default_factory=list)
    total: int = 0
    attributes: list[Mapping[str, Any]] = field(default_factory=list)

    def group_values(self, key: str) -> NDArray:
        """One group id per row: the tool, the environment or attribute ``key`` as text
        (``""`` where a demonstration lacks it)."""
        if key == "tool":
            return self.tools
        if key == "environment":
            return self.environments
        values = [a.get(key) for a in self.attributes]
        if len(values) != len(self.y):
            raise ValueError(f"the dataset has no attributes to group by {key!r}")
        return np.array(["" if v is None else str(v) for v in values], dtype=object)

    @property
    def no_contact_share(self) -> float:
        """Share of demonstrations in which no contact segment was found."""
        missing = sum(1 for p in self.problems if p[2].startswith("no contact"))
        return missing / self.total if self.total else 0.0


def contact_dataset(
    demos: Iterable[Demonstration],
    segmenter: ContactSegmenter | None = None,
) -> ContactDataset:
    """Segment each demonstration, take its main contact, compute its 33 features.

    Demonstrations without a label, without contact, or with a main contact shorter
    than :data:`~.features.MIN_SAMPLES` are listed in ``problems`` and skipped.
    """
    segmenter = segmenter or ContactSegmenter()
    rows, labels, tools, envs, index, used = [], [], [], [], [], []
    attributes: list[Mapping[str, Any]] = []
    problems: list[tuple[int, str, str]] = []
    total = 0
    for i, demo in enumerate(demos):
        total += 1
        name = demo.name or f"#{i}"
        try:
            segments = segmenter.segment(demo)
            if not segments:
                raise SegmentTooShort(
                    f"no contact (‖f‖ never above {segmenter.force_threshold} N, ‖τ‖ never "
                    f"above {segmenter.torque_threshold} Nm)"
                )
            seg = main_contact(demo, segments)
            if len(seg) < MIN_SAMPLES:
                raise SegmentTooShort(
                    f"contact of {len(seg)} samples; features need at least {MIN_SAMPLES}"
                )
            z = contact_features(demo.data[seg.slice], sample_rate=demo.sample_rate)
        except ValueError as err:
            message = str(err)
            if message.startswith("no contact"):
                problems.append((i, name, message))
            else:
                problems.append((i, name, f"unusable: {message}"))
            continue
        if demo.label is None:
            problems.append((i, name, "unusable: the demonstration has no skill label"))
            continue
        rows.append(z)
        labels.append(demo.label)
        tools.append(demo.tool or "")
        envs.append(demo.environment or "")
        index.append(i)
        used.append(seg)
        attributes.append(demo.attributes)
    features = np.array(rows) if rows else np.zeros((0, len(FEATURE_NAMES)))
    return ContactDataset(
        features,
        np.array(labels, dtype=object),
        np.array(tools, dtype=object),
        np.array(envs, dtype=object),
        np.array(index, dtype=int),
        used,
        problems,
        total,
        attributes,
    )


@dataclass(frozen=True)
class RecognizedSegment:
    """One contact segment of a demonstration with the skills ranked by score (Fig. 4.17).

    Attributes:
        segment: the contact segment (Algorithm 4).
        ranking: ``(skill, decision score)`` of every trained skill, best first.
        z: the segment's feature vector (Table 4.1) the ranking was computed from
            (read-only); the long-term memory stores it with the user's label (4.2.5).
        probabilities: ``(skill, Platt-scaled probability)``, most probable first, when
            the classifier was trained with ``probability=True``; else ``None``.
    """

    segment: ContactSegment
    ranking: tuple[tuple[str, float], ...]
    z: NDArray[np.float64] = field(compare=False, repr=False)
    probabilities: tuple[tuple[str, float], ...] | None = None

    @property
    def skill(self) -> str:
        """The suggested skill: the first of the ranking."""
        return self.ranking[0][0]

    def candidates(self, margin: float = UNSURE_MARGIN) -> tuple[str, ...]:
        """The skills the person should choose from: the suggested skill alone, or, when
        other skills' probabilities are within ``margin`` of the best one's (the reject
        option), all of those, most probable first. Without probabilities: the skill."""
        if not self.probabilities:
            return (self.skill,)
        best = self.probabilities[0][1]
        close = tuple(skill for skill, p in self.probabilities if best - p < margin)
        return close if len(close) > 1 else (self.skill,)

    def is_unsure(self, margin: float = UNSURE_MARGIN) -> bool:
        """True when :meth:`candidates` holds more than one skill."""
        return len(self.candidates(margin)) > 1


class SkillRecognizer:
    """Segment a demonstration and classify every contact segment (thesis 4.2.2–4.2.4).

    Args:
        classifier: a fitted :class:`~.classifier.SkillClassifier`.
        segmenter: the contact segmenter (thesis defaults when ``None``).
    """

    def __init__(
        self, classifier: SkillClassifier, segmenter: ContactSegmenter | None = None
    ) -> None:
        self.classifier = classifier
        self.segmenter = segmenter or ContactSegmenter()

    def recognize(self, demo: Demonstration) -> list[RecognizedSegment]:
        """Ranked skills of every contact segment long enough for the features."""
        out = []
        for seg in self.segmenter.segment(demo):
            if len(seg) < MIN_SAMPLES:
                continue
            z = contact_features(demo.data[seg.slice], sample_rate=demo.sample_rate)
            z.setflags(write=False)  # shared with whoever keeps the result (memory, KB)
            out.append(
                RecognizedSegment(seg, tuple(self.classifier.rank(z)), z, self._probabilities(z))
            )
        return out

    def _probabilities(self, z: NDArray[np.float64]) -> tuple[tuple[str, float], ...] | None:
        if not getattr(self.classifier, "probability", False):
            return None
        if getattr(self.classifier, "calibrator_", None) is None:
            return None  # fitted without probability, the flag set afterwards
        p = self.classifier.predict_proba(z[None])[0]
        names = [str(c) for c in self.classifier.classes_]
        order = np.argsort(-p, kind="stable")
        return tuple((names[i], float(p[i])) for i in order)


__all__ = [
    "ContactDataset",
    "RecognizedSegment",
    "SkillRecognizer",
    "contact_dataset",
    "main_contact",
]
