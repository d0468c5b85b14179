"""RDF form of demonstrations and skill-recognition results (thesis Sec. 4.2, 4.2.5).

A ``fof:Demonstration`` (an N x 15 time series stored in ``fof:dataFile``) has contact
``fof:Segment`` s (``fof:startSample`` inclusive, ``fof:endSample`` exclusive). Each segment
carries the decision score of every skill type the classifier knows (``fof:hasScore``
``fof:SkillScore`` nodes with ``fof:forSkill``, ``fof:score`` and the 1-based ``fof:rank``),
the skill type ranked first (``fof:recognizedSkill``) and, once the user accepted or
corrected the proposal (thesis 4.2.5), ``fof:acceptedSkill``. Skill types are the skill
classes of the library (``fof:TouchSkill`` ...), identified by their ``fof:skillName``.

IRIs are derived from the demonstration IRI: segment ``k`` (in insertion order) is
``<demo>_segment_<k>``, its score of rank ``r`` is ``<demo>_segment_<k>_score_<r>``.

The functions here only build and read triples; :class:`~fof_framework.kb.KnowledgeBase`
delegates to them and writes through its backend.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

from rdflib import Literal, URIRef
from rdflib.term import Node

from ..constants import SAMPLE_RATE
from .backend import Pattern, Triple
from .core import KBCore, _uri
from .errors import KBError, UnknownEntityError, WorldStateError
from .namespaces import FOF, OWL, RDF, RDFS

__all__ = [
    "RankedScore",
    "SegmentResult",
    "accepted_skill_change",
    "demonstration_triples",
    "recognition_results",
    "score_triples",
    "segment_triples",
    "skill_types",
]


class RankedScore(NamedTuple):
    """Decision score of one skill type for a segment (``rank`` 1 = best)."""

    skill: str
    score: float
    rank: int


@dataclass(frozen=True)
class SegmentResult:
    """Recognition result of one segment of a demonstration (thesis 4.2.5).

    Attributes:
        iri: the ``fof:Segment``.
        start: first sample (inclusive).
        end: last sample (exclusive).
        recognized: skill name the classifier ranked first (``None`` if not recorded).
        accepted: skill name the user accepted or corrected to (``None``: not yet).
        scores: ``(skill, score, rank)`` of every skill type, best first.
    """

    iri: URIRef
    start: int
    end: int
    recognized: str | None
    accepted: str | None
    scores: tuple[RankedScore, ...]


# ---------------------------------------------------------------------- skill types


def _is_skill_class(kb: RecognitionResults, cls: Node) -> bool:
    """Whether ``cls`` is ``rdfs:subClassOf+ fof:Skill``."""
    seen: set[Node] = set()
    frontier = [cls]
    while frontier:
        node = frontier.pop()
        for _, _, parent in kb.backend.triples((node, RDFS.subClassOf, None)):
            if parent == FOF.Skill:
                return True
            if parent not in seen:
                seen.add(parent)
                frontier.append(parent)
    return False


def skill_types(kb: RecognitionResults) -> dict[str, URIRef]:
    """Skill name → skill class of every skill type in the KB (classes with fof:skillName)."""
    found: dict[str, URIRef] = {}
    for cls, _, name in kb.backend.triples((None, FOF.skillName, None)):
        if isinstance(cls, URIRef) and _is_skill_class(kb, cls):
            found.setdefault(str(name), cls)
    return dict(sorted(found.items()))


def _skill_class(kb: RecognitionResults, skill: str | URIRef, known: dict[str, URIRef]) -> URIRef:
    """Resolve a skill name (``"touch"``) or skill class IRI (``fof:TouchSkill``)."""
    if isinstance(skill, str) and not isinstance(skill, URIRef) and skill in known:
        return known[skill]
    if isinstance(skill, URIRef) or (isinstance(skill, str) and ":" in skill):
        iri = kb.iri(skill)
        if iri in known.values():
            return iri
    raise UnknownEntityError(
        f"unknown skill {str(skill)!r}; known skills: {', '.join(known) or '(none)'}"
    )


def _skill_name(kb: RecognitionResults, cls: Node | None) -> str | None:
    if cls is None:
        return None
    name = kb.backend.value(cls, FOF.skillName)
    return str(name) if name is not None else kb.qname(cls)


# ---------------------------------------------------------------------- writing


def _check_int(name: str, value: int, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return value


def demonstration_triples(
    kb: RecognitionResults,
    iri: URIRef,
    *,
    data_file: str,
    index: int,
    num_samples: int,
    sample_rate: float,
    label: str | None,
) -> list[Triple]:
    """Triples of a new ``fof:Demonstration`` (checked; ``iri`` must not exist yet)."""
    if kb.exists(iri):
        raise WorldStateError(f"{kb.qname(iri)} already exists")
    if not isinstance(data_file, str) or not data_file:
        raise ValueError(f"data_file must be a non-empty string, got {data_file!r}")
    _check_int("index", index, 0)
    _check_int("num_samples", num_samples, 1)
    rate = float(sample_rate)
    if not math.isfinite(rate) or rate <= 0:
        raise ValueError(f"sample_rate must be a positive finite number, got {sample_rate!r}")
    return [
        (iri, RDF.type, FOF.Demonstration),
        (iri, RDF.type, OWL.NamedIndividual),
        (iri, RDFS.label, Literal(label or f"demonstration {index} of {data_file}")),
        (iri, FOF.dataFile, Literal(data_file)),
        (iri, FOF.demoIndex, Literal(index)),
        (iri, FOF.numSamples, Literal(num_samples)),
        (iri, FOF.sampleRate, Literal(rate)),
    ]


def _integer(kb: RecognitionResults, subject: Node, prop: URIRef) -> int:
    """An integer property of ``subject``; missing or non-integer is a :class:`KBError`."""
    value = kb.backend.value(subject, prop)
    if not isinstance(value, Literal):
        raise KBError(f"{kb.qname(subject)} lacks {kb.qname(prop)}")
    try:
        return int(value.toPython())
    except (TypeError, ValueError):
        raise KBError(
            f"{kb.qname(subject)}: {kb.qname(prop)} = {value!r} is not an integer"
        ) from None


def _segment_bounds(kb: RecognitionResults, segment: Node) -> tuple[int, int]:
    return _integer(kb, segment, FOF.startSample), _integer(kb, segment, FOF.endSample)


def segment_triples(
    kb: RecognitionResults,
    demonstration: URIRef,
    start: int,
    end: int,
    scores: Sequence[tuple[str, float]],
    accepted: str | URIRef | None,
) -> tuple[URIRef, list[Triple]]:
    """The next segment of ``demonstration`` and its triples (IRIs as in the module docstring).

    Raises:
        ValueError: ``start``/``end`` not integers with ``0 <= start < end <= numSamples``,
            a range overlapping an existing segment, no scores, a non-finite score, scores
            not ordered best first, or a skill scored twice.
        UnknownEntityError: a skill name that is not a skill type of the KB.
    """
    _check_int("start", start, 0)
    _check_int("end", end, 0)
    if start >= end:
        raise ValueError(f"segment start {start} must be < end {end}")
    total = _integer(kb, demonstration, FOF.numSamples)
    if end > total:
        raise ValueError(
            f"segment end {end} exceeds the {total} samples of {kb.qname(demonstration)}"
        )
    existing = [s for _, _, s in kb.backend.triples((demonstration, FOF.hasSegment, None))]
    for other in existing:
        other_start, other_end = _segment_bounds(kb, other)
        if start < other_end and other_start < end:
            raise ValueError(
                f"segment [{start}, {end}) overlaps {kb.qname(other)} "
                f"[{other_start}, {other_end}) of {kb.qname(demonstration)}"
            )
    if not scores:
        raise ValueError("a segment needs the decision score of at least one skill")
    known = skill_types(kb)
    ranked: list[tuple[URIRef, float]] = []
    previous = math.inf
    for name, value in scores:
        cls = _skill_class(kb, name, known)
        number = float(value)
        if not math.isfinite(number):
            raise ValueError(f"score of skill {name!r} is not finite: {value!r}")
        if number > previous:
            raise ValueError(
                f"scores must be ordered best first; {name!r} scores {number} after {previous}"
            )
        if any(cls == seen for seen, _ in ranked):
            raise ValueError(f"skill {name!r} is scored twice")
        previous = number
        ranked.append((cls, number))
    accepted_cls = None if accepted is None else _skill_class(kb, accepted, known)

    k = len(existing)
    segment = URIRef(f"{demonstration}_segment_{k}")
    while kb.exists(segment):  # a removed segment left a gap; never reuse an IRI in use
        k += 1
        segment = URIRef(f"{demonstration}_segment_{k}")
    triples: list[Triple] = [
        (demonstration, FOF.hasSegment, segment),
        (segment, RDF.type, FOF.Segment),
        (segment, RDF.type, OWL.NamedIndividual),
        (segment, RDFS.label, Literal(f"segment [{start}, {end}) of {kb.qname(demonstration)}")),
        (segment, FOF.startSample, Literal(start)),
        (segment, FOF.endSample, Literal(end)),
        (segment, FOF.recognizedSkill, ranked[0][0]),
    ]
    if accepted_cls is not None:
        triples.append((segment, FOF.acceptedSkill, accepted_cls))
    for rank, (cls, number) in enumerate(ranked, start=1):
        triples += score_triples(segment, rank, cls, number)
    return segment, triples


def score_triples(segment: URIRef, rank: int, skill_class: Node, score: float) -> list[Triple]:
    """The ``fof:SkillScore`` of rank ``rank`` (1 = best) of a segment:
    ``<segment>_score_<rank>`` with its skill type and decision score."""
    node = URIRef(f"{segment}_score_{rank}")
    return [
        (segment, FOF.hasScore, node),
        (node, RDF.type, FOF.SkillScore),
        (node, FOF.forSkill, skill_class),
        (node, FOF.score, Literal(score)),
        (node, FOF.rank, Literal(rank)),
    ]


def accepted_skill_change(
    kb: RecognitionResults, segment: URIRef, skill: str | URIRef | None
) -> tuple[list[Pattern], list[Triple]]:
    """``(remove, add)`` replacing the segment's fof:acceptedSkill (``None`` clears it)."""
    remove: list[Pattern] = [(segment, FOF.acceptedSkill, None)]
    if skill is None:
        return remove, []
    return remove, [(segment, FOF.acceptedSkill, _skill_class(kb, skill, skill_types(kb)))]


# ---------------------------------------------------------------------- reading


def recognition_results(kb: RecognitionResults, demonstration: URIRef) -> list[SegmentResult]:
    """The segments of a demonstration in start order with their scores, best first."""
    results = []
    for _, _, segment in kb.backend.triples((demonstration, FOF.hasSegment, None)):
        start, end = _segment_bounds(kb, segment)
        scores = []
        for _, _, node in kb.backend.triples((segment, FOF.hasScore, None)):
            scores.append(
                RankedScore(
                    skill=_skill_name(kb, kb.backend.value(node, FOF.forSkill)) or "",
                    score=kb._number(node, FOF.score, owner=segment),
                    rank=_integer(kb, node, FOF.rank),
                )
            )
        results.append(
            SegmentResult(
                iri=_uri(segment, "a segment"),
                start=start,
                end=end,
                recognized=_skill_name(kb, kb.backend.value(segment, FOF.recognizedSkill)),
                accepted=_skill_name(kb, kb.backend.value(segment, FOF.acceptedSkill)),
                scores=tuple(sorted(scores, key=lambda s: (s.rank, s.skill))),
            )
        )
    return sorted(results, key=lambda r: (r.start, r.end, str(r.iri)))


class RecognitionResults(KBCore):
    """Demonstrations and their recognized segments in the KB (thesis 4.2.5; part of
    :class:`~fof_framework.kb.KnowledgeBase`)."""

    def add_demonstration(
        self,
        iri: str | URIRef,
        *,
        data_file: str,
        index: int,
        num_samples: int,
        sample_rate: float = SAMPLE_RATE,
        label: str | None = None,
    ) -> URIRef:
        """Record a demonstration whose skills are recognized (thesis 4.2.5).

        Args:
            iri: IRI of the new ``fof:Demonstration`` (full or prefixed).
            data_file: file holding the N x 15 samples (thesis Eq. 3.3).
            index: index (>= 0) of the demonstration within ``data_file``.
            num_samples: number of samples N (>= 1).
            sample_rate: samples per second (50 Hz in the thesis).
            label: ``rdfs:label``; by default derived from file and index.

        Raises:
            WorldStateError: ``iri`` is already in the KB.
            ValueError: an out-of-range argument.
        """
        from .recognition import demonstration_triples

        demo = self.iri(iri)
        triples = demonstration_triples(
            self,
            demo,
            data_file=data_file,
            index=index,
            num_samples=num_samples,
            sample_rate=sample_rate,
            label=label,
        )
        self.backend.apply(add=triples)
        self._invalidate()
        return demo

    def add_segment(
        self,
        demonstration: str | URIRef,
        start: int,
        end: int,
        scores: Sequence[tuple[str, float]],
        *,
        accepted: str | None = None,
    ) -> URIRef:
        """Record a contact segment with the classifier's ranked scores (thesis 4.2.5).

        Args:
            demonstration: a ``fof:Demonstration`` of the KB.
            start: first sample (inclusive, >= 0).
            end: last sample (exclusive, ``start < end <= numSamples``).
            scores: ``(skill name, decision score)`` of the skill types, best first;
                the position gives ``fof:rank`` (1-based) and the first skill becomes
                ``fof:recognizedSkill``. Skill names are the library's (``"touch"``...);
                skill class IRIs (``"fof:TouchSkill"``) are accepted too.
            accepted: skill the user already accepted or corrected to, if any.

        Returns:
            The segment IRI, ``<demonstration>_segment_<k>`` for the k-th segment added.

        Raises:
            UnknownEntityError: not a demonstration, or an unknown skill name (the
                message lists the known skills).
            ValueError: bad ``start``/``end`` (also: overlapping an existing segment),
                empty, non-finite, unordered or duplicate scores.
        """
        from .recognition import segment_triples

        demo = self._require(demonstration, FOF.Demonstration)
        segment, triples = segment_triples(self, demo, start, end, scores, accepted)
        self.backend.apply(add=triples)
        self._invalidate()
        return segment

    def set_accepted_skill(self, segment: str | URIRef, skill: str | None) -> None:
        """Record the user's accept/correct of a segment's skill (thesis 4.2.5).

        Replaces any earlier ``fof:acceptedSkill``; ``None`` clears it.

        Raises:
            UnknownEntityError: not a segment, or an unknown skill name.
        """
        from .recognition import accepted_skill_change

        segment_iri = self._require(segment, FOF.Segment)
        remove, add = accepted_skill_change(self, segment_iri, skill)
        self.backend.apply(remove=remove, add=add)
        self._invalidate()

    def recognition_results(self, demonstration: str | URIRef) -> list[Any]:
        """Recognition results of a demonstration, one per segment in start order.

        Returns:
            :class:`~fof_framework.kb.recognition.SegmentResult` s (iri, start, end,
            recognized, accepted, scores as ``(skill, score, rank)`` best first); skills
            are skill names (thesis 4.2.5).
        """
        from .recognition import recognition_results

        return recognition_results(self, self._require(demonstration, FOF.Demonstration))
