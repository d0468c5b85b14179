"""Recognition results in the knowledge base, as a library call (thesis 4.2.5)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fof_framework.kb import KnowledgeBase
from fof_framework.kb.errors import UnknownEntityError, WorldStateError
from fof_framework.recognition.classifier import SkillClassifier
from fof_framework.recognition.pipeline import RecognizedSegment, SkillRecognizer, contact_dataset
from fof_framework.recognition.results import demonstration_iri, record_recognition
from fof_framework.recognition.segmentation import ContactSegment

from .helpers import contact_demo, contact_set

DEMONSTRATIONS = "https://w3id.org/fof_framework/demonstrations/"


@pytest.fixture(scope="module")
def recognizer() -> SkillRecognizer:
    data = contact_dataset(contact_set(6))
    return SkillRecognizer(SkillClassifier().fit(data.X, data.y))


def _two_contacts():
    """A demonstration with two contacts far enough apart to stay two segments."""
    first, second = contact_demo("press", 1), contact_demo("press_and_slide", 2)
    return first.replace(data=np.vstack([first.data, second.data]), name="two")


def test_demonstration_iri_resolves_in_the_kb(kb: KnowledgeBase) -> None:
    assert demonstration_iri("runs/one.h5", 0) == "demo:one/0"
    assert str(kb.iri(demonstration_iri("one.h5", 3))) == DEMONSTRATIONS + "one/3"
    odd = demonstration_iri("/tmp/my demo#2.h5", 1)
    assert odd == "demo:my%20demo%232/1"
    assert str(kb.iri(odd)) == DEMONSTRATIONS + "my%20demo%232/1"
    with pytest.raises(ValueError, match="index"):
        demonstration_iri("one.h5", -1)


def test_records_demonstration_segments_and_scores(kb, recognizer, validated) -> None:
    demo = _two_contacts()
    results = recognizer.recognize(demo)
    assert len(results) == 2
    iri = record_recognition(
        kb, demo, results, data_file="data/two.h5", index=4, accepted=[None, "contour"]
    )
    assert str(iri) == DEMONSTRATIONS + "two/4"
    recorded = kb.recognition_results(iri)
    assert [(r.start, r.end) for r in recorded] == [
        (r.segment.start, r.segment.end) for r in results
    ]
    for stored, result in zip(recorded, results, strict=True):
        assert stored.recognized == result.skill
        assert [s.skill for s in stored.scores] == [skill for skill, _ in result.ranking]
        np.testing.assert_allclose([s.score for s in stored.scores], [v for _, v in result.ranking])
        assert [s.rank for s in stored.scores] == list(range(1, len(result.ranking) + 1))
    assert [r.accepted for r in recorded] == [None, "contour"]
    validated(kb, "the KB with recorded recognition results")
    assert kb.validate().conforms


def test_a_bad_segment_rolls_everything_back(kb, recognizer) -> None:
    demo = contact_demo("press", 3)
    (good,) = recognizer.recognize(demo)
    triples = len(kb)
    past_the_end = dataclasses.replace(good, segment=ContactSegment(good.segment.start, 10_000))
    overlapping = dataclasses.replace(good, segment=ContactSegment(good.segment.start + 1, 140))
    juggling = dataclasses.replace(
        good, segment=ContactSegment(120, 140), ranking=(("juggle", 1.0),)
    )
    for bad, error, message in [
        (past_the_end, ValueError, "exceeds the 150 samples"),
        (overlapping, ValueError, "overlaps"),
        (juggling, UnknownEntityError, "unknown skill 'juggle'"),
    ]:
        with pytest.raises(error, match=message):
            record_recognition(kb, demo, [good, bad], data_file="one.h5", index=0)
        # Neither the demonstration nor the good first segment is left behind.
        assert len(kb) == triples
        assert not kb.exists("demo:one/0")
    record_recognition(kb, demo, [good], data_file="one.h5", index=0)
    assert kb.validate().conforms


def test_refusals_leave_the_kb_unchanged(kb, recognizer) -> None:
    demo = contact_demo("press", 4)
    results = recognizer.recognize(demo)
    with pytest.raises(ValueError, match=r"accepted has 2 entries for 1 recognized segments"):
        record_recognition(kb, demo, results, data_file="one.h5", index=0, accepted=["a", "b"])
    record_recognition(kb, demo, results, data_file="one.h5", index=0, accepted=["press"])
    triples = len(kb)
    with pytest.raises(WorldStateError, match="already exists"):
        record_recognition(kb, demo, results, data_file="one.h5", index=0)
    assert len(kb) == triples
    # An explicit IRI (full, in angle brackets) instead of the one from file and index.
    other = record_recognition(
        kb, demo, results, data_file="one.h5", index=0, iri=f"<{DEMONSTRATIONS}session-7>"
    )
    assert str(other) == DEMONSTRATIONS + "session-7"
    assert kb.recognition_results(other)[0].accepted is None


def test_recognized_segment_needs_its_features() -> None:
    with pytest.raises(TypeError):
        RecognizedSegment(ContactSegment(0, 5), (("press", 1.0),))  # type: ignore[call-arg]
