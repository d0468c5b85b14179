"""Skill-recognition results in the knowledge base (thesis 4.2.5)."""

from __future__ import annotations

from pathlib import Path

import pytest
from rdflib import URIRef

from fof_framework.demo.io import KROCO_LABELS
from fof_framework.kb import KnowledgeBase
from fof_framework.kb.errors import UnknownEntityError, WorldStateError
from fof_framework.kb.namespaces import FOF
from fof_framework.kb.recognition import RankedScore, SegmentResult

DEMO = "http://example.org/demos#demo3"
CONTACT_SKILLS = KROCO_LABELS


@pytest.fixture(scope="module")
def base_kb() -> KnowledgeBase:
    return KnowledgeBase()


@pytest.fixture
def kb() -> KnowledgeBase:
    return KnowledgeBase()


def _scores(best: str, offset: float = 0.0) -> list[tuple[str, float]]:
    """Decision scores of all 8 contact skills, best first, ``best`` ranked first."""
    others = [s for s in CONTACT_SKILLS if s != best]
    return [(best, 2.0 + offset)] + [(s, 1.0 - 0.5 * i + offset) for i, s in enumerate(others)]


def _fill(kb: KnowledgeBase) -> tuple[URIRef, URIRef, URIRef]:
    demo = kb.add_demonstration(
        DEMO, data_file="demos/teaching.npz", index=3, num_samples=600, label="third demo"
    )
    # added out of order: results come back in start order
    late = kb.add_segment(demo, 300, 450, _scores("turn", -1.0), accepted="turn")
    early = kb.add_segment(demo, 20, 140, _scores("press"))
    return demo, early, late


def test_round_trip(kb: KnowledgeBase) -> None:
    demo, early, late = _fill(kb)
    assert demo == URIRef(DEMO)
    assert early == URIRef(f"{DEMO}_segment_1")
    assert late == URIRef(f"{DEMO}_segment_0")
    assert kb.is_instance(demo, FOF.Demonstration)
    assert kb.label(demo) == "third demo"
    assert kb.backend.value(demo, FOF.sampleRate).toPython() == 50.0
    results = kb.recognition_results(demo)
    assert [r.iri for r in results] == [early, late]
    first, second = results
    assert isinstance(first, SegmentResult)
    assert (first.start, first.end, first.recognized, first.accepted) == (20, 140, "press", None)
    assert (second.start, second.end, second.recognized, second.accepted) == (
        300,
        450,
        "turn",
        "turn",
    )
    assert first.scores == tuple(
        RankedScore(skill, score, rank)
        for rank, (skill, score) in enumerate(_scores("press"), start=1)
    )
    assert [s.rank for s in second.scores] == list(range(1, 9))
    assert {s.skill for s in second.scores} == set(CONTACT_SKILLS)
    assert second.scores[0] == ("turn", 1.0, 1)
    # the skills are the library's classes
    assert kb.backend.value(early, FOF.recognizedSkill) == FOF.PressSkill


def test_skill_class_iris_are_accepted(kb: KnowledgeBase) -> None:
    demo = kb.add_demonstration(DEMO, data_file="d.npz", index=0, num_samples=10)
    segment = kb.add_segment(demo, 0, 10, [("fof:InsertSkill", 0.3), ("touch", 0.1)])
    (result,) = kb.recognition_results(demo)
    assert result.iri == segment
    assert result.recognized == "insert"


def test_validate_conforms_after_adds(kb: KnowledgeBase) -> None:
    _, early, _ = _fill(kb)
    kb.set_accepted_skill(early, "touch")
    report = kb.validate()
    assert report.conforms, str(report)


def test_unknown_skill_is_rejected(kb: KnowledgeBase) -> None:
    demo = kb.add_demonstration(DEMO, data_file="d.npz", index=0, num_samples=100)
    size = len(kb)
    with pytest.raises(UnknownEntityError, match=r"unknown skill 'wiggle'.*press_and_slide"):
        kb.add_segment(demo, 0, 10, [("press", 1.0), ("wiggle", 0.5)])
    with pytest.raises(UnknownEntityError, match="unknown skill 'wiggle'"):
        kb.add_segment(demo, 0, 10, [("press", 1.0)], accepted="wiggle")
    assert len(kb) == size  # nothing written
    segment = kb.add_segment(demo, 0, 10, [("press", 1.0)])
    with pytest.raises(UnknownEntityError, match="unknown skill 'wiggle'"):
        kb.set_accepted_skill(segment, "wiggle")
    with pytest.raises(UnknownEntityError, match="not a fof:Demonstration"):
        kb.add_segment("http://example.org/demos#nothing", 0, 10, [("press", 1.0)])
    with pytest.raises(UnknownEntityError, match="not a fof:Segment"):
        kb.set_accepted_skill(demo, "press")


@pytest.mark.parametrize(
    ("start", "end", "message"),
    [
        (10, 10, "must be < end"),
        (20, 10, "must be < end"),
        (-1, 10, "start must be an integer >= 0"),
        (0, 101, "exceeds the 100 samples"),
        (1.5, 10, "start must be an integer"),
        (40, 60, "overlaps"),
    ],
)
def test_bad_start_end_is_rejected(
    base_kb: KnowledgeBase, start: object, end: object, message: str
) -> None:
    kb = base_kb
    token = kb.begin()
    try:
        demo = kb.add_demonstration(DEMO, data_file="d.npz", index=0, num_samples=100)
        kb.add_segment(demo, 50, 70, [("push", 1.0)])
        size = len(kb)
        with pytest.raises(ValueError, match=message):
            kb.add_segment(demo, start, end, [("press", 1.0)])  # type: ignore[arg-type]
        assert len(kb) == size
    finally:
        kb.rollback(token)


def test_bad_scores_and_demonstrations_are_rejected(kb: KnowledgeBase) -> None:
    demo = kb.add_demonstration(DEMO, data_file="d.npz", index=0, num_samples=100)
    with pytest.raises(ValueError, match="at least one skill"):
        kb.add_segment(demo, 0, 10, [])
    with pytest.raises(ValueError, match="best first"):
        kb.add_segment(demo, 0, 10, [("press", 1.0), ("touch", 2.0)])
    with pytest.raises(ValueError, match="not finite"):
        kb.add_segment(demo, 0, 10, [("press", float("nan"))])
    with pytest.raises(ValueError, match="scored twice"):
        kb.add_segment(demo, 0, 10, [("press", 1.0), ("fof:PressSkill", 0.0)])
    with pytest.raises(WorldStateError, match="already exists"):
        kb.add_demonstration(DEMO, data_file="d.npz", index=0, num_samples=100)
    for kwargs in (
        {"index": -1, "num_samples": 10},
        {"index": 0, "num_samples": 0},
        {"index": 0, "num_samples": 10, "sample_rate": 0.0},
        {"index": 0, "num_samples": 10, "sample_rate": float("inf")},
    ):
        with pytest.raises(ValueError):
            kb.add_demonstration("http://example.org/demos#x", data_file="d.npz", **kwargs)
    assert not kb.exists("http://example.org/demos#x")


def test_accept_and_correct_replace_the_previous_accepted_skill(kb: KnowledgeBase) -> None:
    demo, early, late = _fill(kb)
    kb.set_accepted_skill(early, "press")  # accept the proposal
    assert kb.recognition_results(demo)[0].accepted == "press"
    kb.set_accepted_skill(early, "press_and_slide")  # correct it
    first, second = kb.recognition_results(demo)
    assert first.accepted == "press_and_slide"
    assert first.recognized == "press"  # the classifier's proposal is kept
    assert list(kb.backend.triples((early, FOF.acceptedSkill, None))) == [
        (early, FOF.acceptedSkill, FOF.PressAndSlideSkill)
    ]
    assert second.accepted == "turn"  # other segments untouched
    kb.set_accepted_skill(late, None)
    assert kb.recognition_results(demo)[1].accepted is None
    assert kb.validate().conforms


def test_rollback_undoes_recognition_writes(kb: KnowledgeBase) -> None:
    demo = kb.add_demonstration(DEMO, data_file="d.npz", index=0, num_samples=100)
    token = kb.begin()
    segment = kb.add_segment(demo, 0, 10, [("press", 1.0)])
    kb.set_accepted_skill(segment, "touch")
    kb.rollback(token)
    assert kb.recognition_results(demo) == []


def test_save_and_reload_keep_everything(kb: KnowledgeBase, tmp_path: Path) -> None:
    demo, early, _ = _fill(kb)
    kb.set_accepted_skill(early, "contour")
    expected = kb.recognition_results(demo)
    path = tmp_path / "recognition.ttl"
    kb.save(path)
    reloaded = KnowledgeBase()
    reloaded.load(path)
    assert reloaded.recognition_results(demo) == expected
    for prop, value in (
        (FOF.dataFile, "demos/teaching.npz"),
        (FOF.demoIndex, 3),
        (FOF.numSamples, 600),
        (FOF.sampleRate, 50.0),
    ):
        assert reloaded.backend.value(URIRef(DEMO), prop).toPython() == value
    assert reloaded.validate().conforms
    # new segments continue the numbering after a reload
    added = reloaded.add_segment(demo, 500, 600, _scores("hand_over"))
    assert added == URIRef(f"{DEMO}_segment_2")
