"""From a demonstration to a validated skill instance (thesis 8.1, Fig. 8.1)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.teaching.scene import make_scene
from fof_framework.demo.teaching.storage_touch import storage_touch
from fof_framework.kb import KnowledgeBase, SkillError
from fof_framework.parameterization import (
    NEEDS_HELD_OBJECT,
    skill_of_label,
    steps_from_demonstration,
)
from fof_framework.recognition.pipeline import RecognizedSegment
from fof_framework.recognition.segmentation import ContactSegmenter
from fof_framework.resources import example_workcell
from fof_framework.skill import ParameterizationError
from fof_framework.skill_support import first_contact
from fof_framework.tasks import Ref, StepSpec, TaskSpec, parse_task_yaml, task_to_yaml

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def touch_demo():
    with make_scene() as scene:
        return storage_touch(scene, np.random.default_rng(4))


@pytest.fixture()
def kb() -> KnowledgeBase:
    kb = KnowledgeBase()
    kb.load(example_workcell())
    return kb


class RankingRecognizer:
    """The real contact segmentation with a fixed skill ranking (the fallback rules)."""

    def __init__(self, *ranking: tuple[str, float]) -> None:
        self.ranking = ranking

    def recognize(self, demo):
        return [
            RecognizedSegment(segment, self.ranking, np.zeros(3))
            for segment in ContactSegmenter().segment(demo)
        ]


def test_a_touch_demonstration_becomes_a_validated_touch_step(touch_demo, kb) -> None:
    (result,) = steps_from_demonstration(touch_demo, kb, file="touches.h5", index=4)
    step = result.step
    assert step.skill == "touch"
    assert step.params["storage"] == Ref(str(kb.iri("vw:housing_storage")))
    assert step.params["object"] == Ref(str(kb.iri("vw:HousingDesign")))
    origin = step.origin
    assert origin is not None and (origin.file, origin.index) == ("touches.h5", 4)
    assert origin.start <= first_contact(touch_demo) < origin.end
    assert len(origin.ranked()) == 8 and "touch" in origin.ranked()
    assert all(r.skill in NEEDS_HELD_OBJECT for r in result.rejected)  # fingers were empty
    assert kb.validate_steps([step]).conforms
    # θ_p = f_p(θ): what the executor will run, in this world
    assert result.expansion_problem is None
    assert [c.label for c in result.primitives] == [
        "close",
        "approach",
        "descend",
        "explore",
        "retreat",
    ]
    # the step with its provenance survives the task file and the KB
    spec = TaskSpec("demonstrated_touch", (step,))
    assert parse_task_yaml(task_to_yaml(spec), kb.skill_registry) == spec
    assert kb.read_task(kb.add_task(spec)) == spec


def test_a_candidate_the_world_rules_out_falls_back_to_the_next(touch_demo, kb) -> None:
    recognizer = RankingRecognizer(("peg_in_hole", 3.0), ("place", 2.0), ("touch", 1.0))
    (result,) = steps_from_demonstration(touch_demo, kb, recognizer=recognizer)
    assert result.step.skill == "touch"
    assert [r.skill for r in result.rejected] == ["insert", "place"]
    assert all("needs a held object" in r.reason for r in result.rejected)
    assert result.step.origin.label == "peg_in_hole"  # what the recognizer said, kept
    assert result.step.origin.ranked() == ["insert", "place", "touch"]


def test_a_skill_without_a_mapping_says_so_and_the_next_is_tried(touch_demo, kb) -> None:
    recognizer = RankingRecognizer(("equip_device", 2.0), ("touch", 1.0))
    (result,) = steps_from_demonstration(touch_demo, kb, recognizer=recognizer)
    assert result.step.skill == "touch"
    assert "declares no parameterization" in result.rejected[0].reason


def test_when_nothing_parameterizes_every_reason_is_listed(touch_demo, kb) -> None:
    recognizer = RankingRecognizer(("insert", 2.0), ("equip_device", 1.0), ("turn", 0.5))
    with pytest.raises(ParameterizationError) as error:
        steps_from_demonstration(touch_demo, kb, recognizer=recognizer)
    message = str(error.value)
    assert "could not be parameterized as any ranked skill" in message
    assert "insert: nothing is held" in message
    assert "equip_device: skill 'equip_device' declares no" in message
    assert "turn: turn: no revolute mechanism" in message


def test_the_persons_choice_of_skill_overrides_the_ranking(touch_demo, kb) -> None:
    (chosen,) = steps_from_demonstration(touch_demo, kb, skill="press")
    assert chosen.step.skill == "press"  # the person's choice, though touch ranks higher
    assert {"press", "touch"} <= set(chosen.step.origin.ranked())  # the ranking is kept
    with pytest.raises(ParameterizationError, match="equip_device: skill 'equip_device'"):
        steps_from_demonstration(touch_demo, kb, skill="equip_device")
    with pytest.raises(ParameterizationError, match="knead"):
        steps_from_demonstration(touch_demo, kb, skill="knead")


def test_a_demonstration_without_contact_is_rejected(touch_demo, kb) -> None:
    free = touch_demo.slice(0, first_contact(touch_demo) - 5)
    with pytest.raises(ParameterizationError, match="no contact"):
        steps_from_demonstration(free, kb)


def test_sequence_labels_name_library_skills() -> None:
    assert skill_of_label("slide") == "press_and_slide"
    assert skill_of_label("peg_in_hole") == "insert"
    assert skill_of_label("user") == "hand_over"
    assert skill_of_label("touch") == "touch"


def test_validate_steps_checks_the_world_without_changing_the_kb(kb) -> None:
    before = len(kb)
    wrong = StepSpec(
        "touch",
        {
            "storage": Ref(str(kb.iri("vw:HousingDesign"))),
            "object": Ref(str(kb.iri("vw:HousingDesign"))),
        },
    )
    with pytest.raises(SkillError, match="storage"):
        kb.validate_steps([wrong])
    assert len(kb) == before
