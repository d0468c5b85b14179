"""Touch from one demonstration (thesis 8.2.1): θ = f(X) on teaching-simulator touches."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.teaching.scene import make_scene
from fof_framework.demo.teaching.storage_touch import storage_touch
from fof_framework.kb import KnowledgeBase
from fof_framework.resources import example_workcell
from fof_framework.skill import ParameterizationError, SkillRegistry
from fof_framework.skill_support import first_contact
from fof_framework.tasks import Ref, StepSpec, TaskSpec

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def touches():
    """A forward touch of the first housing and a backward one of the last (other seeds)."""
    with make_scene() as scene:
        forward = storage_touch(scene, np.random.default_rng(0))
        backward = storage_touch(scene, np.random.default_rng(1), from_end=True)
    return forward, backward


@pytest.fixture()
def workcell_kb() -> KnowledgeBase:
    kb = KnowledgeBase()
    kb.load(example_workcell())
    return kb


def _touch(kb: KnowledgeBase):
    return SkillRegistry.default().skill_class("touch")()


def _contact(demo) -> np.ndarray:
    index = first_contact(demo)
    assert index is not None
    return np.asarray(demo.position[index])


def _explored_segment(kb: KnowledgeBase, params) -> tuple[np.ndarray, np.ndarray]:
    plan = _touch(kb).expand({"speed": 0.02, "force_threshold": 5.0, **params}, kb)
    start = plan.call("descend").params["target"].position
    end = plan.call("explore").params["target"].position
    return start, end


def _distance_to_segment(point: np.ndarray, start: np.ndarray, end: np.ndarray) -> float:
    d = end - start
    t = float(np.clip((point - start) @ d / (d @ d), 0.0, 1.0))
    return float(np.linalg.norm(point - (start + t * d)))


def test_the_storage_and_design_come_from_the_kb(touches, workcell_kb) -> None:
    forward, _ = touches
    params = _touch(workcell_kb).parameterize(forward, workcell_kb)
    assert workcell_kb.qname(params["storage"]) == "vw:housing_storage"
    assert workcell_kb.qname(params["object"]) == "vw:HousingDesign"
    assert params["reverse"] is False
    assert abs(params["lateral_offset"]) < 0.01  # the teacher's ±5 mm, not world coordinates
    assert abs(params["approach_height"]) < 0.015


@pytest.mark.parametrize("which", [0, 1], ids=["forward", "from_end"])
def test_the_exploration_line_passes_through_the_demonstrated_contact(
    touches, workcell_kb, which: int
) -> None:
    demo = touches[which]
    params = _touch(workcell_kb).parameterize(demo, workcell_kb)
    assert params["reverse"] is bool(which)
    start, end = _explored_segment(workcell_kb, params)
    contact = _contact(demo)
    assert _distance_to_segment(contact, start, end) < 0.005
    motion = end - start
    approach = contact - np.asarray(demo.position[0])
    assert float(motion[:2] @ approach[:2]) > 0.0  # explored the way the teacher moved


def test_the_parameterized_touch_validates_as_a_task_step(touches, workcell_kb) -> None:
    params = _touch(workcell_kb).parameterize(touches[1], workcell_kb)
    values = {k: Ref(str(v)) if k in ("storage", "object") else v for k, v in params.items()}
    task = workcell_kb.add_task(TaskSpec("touched", (StepSpec("touch", values),)))
    assert workcell_kb.validate().conforms
    assert workcell_kb.read_task(task).steps[0].params == values


def test_a_demonstration_without_contact_is_rejected(touches, workcell_kb) -> None:
    demo = touches[0]
    index = first_contact(demo)
    assert index is not None and index > 10
    with pytest.raises(ParameterizationError, match="touch: the demonstration has no contact"):
        _touch(workcell_kb).parameterize(demo.slice(0, index - 5), workcell_kb)


def test_a_contact_far_from_every_storage_is_rejected(touches, workcell_kb) -> None:
    demo = touches[0]
    data = np.array(demo.data)
    data[:, 1] += 0.25  # the same touch a quarter metre beside the row
    with pytest.raises(ParameterizationError, match="from the place line of the nearest storage"):
        _touch(workcell_kb).parameterize(demo.replace(data=data), workcell_kb)


def test_an_empty_storage_names_the_missing_design(touches, workcell_kb) -> None:
    for stored in list(
        workcell_kb.artifacts_of_design(
            workcell_kb.iri("vw:HousingDesign"), workcell_kb.iri("vw:housing_storage")
        )
    ):
        workcell_kb.remove_artifact(stored.artifact)
    with pytest.raises(ParameterizationError, match="the design to locate is unknown"):
        _touch(workcell_kb).parameterize(touches[0], workcell_kb)
