"""Common segmentation and skill recognition (thesis 6.2.2–6.2.3, Algorithm 4, Fig. 6.3)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fof_framework.demo.model import FORCE, GRIPPER, POSITION
from fof_framework.learning.exploration import (
    DemonstrationPreprocessor,
    ExplorationTaskLearner,
    GripperEvent,
    SegmentationError,
    TaskSegment,
    TaskSegmenter,
    gripper_events,
    segments_to_skills,
)
from fof_framework.recognition.segmentation import ContactSegmenter

from .exploration_box import (
    GRASP_BELOW_TOP,
    LAYOUT_A,
    LAYOUT_B,
    PLACE,
    box_demos,
    demonstration,
    fitted_learner,
)


def test_the_box_task_is_segmented_into_he_he_gc_go_mo() -> None:
    seg = fitted_learner().segmenter_
    assert [s.label for s in seg.segments_] == ["NC", "IC", "NC", "IC", "GC", "GO", "NC"]
    assert [s.name for s in seg.skills_] == ["HE0", "HE1", "GC2", "GO3", "MO4"]
    # the segments tile the medoid axis
    n = seg.preprocessor_.n_samples_
    bounds = [(s.start, s.end) for s in seg.segments_]
    assert bounds[0][0] == 0 and bounds[-1][1] == n
    assert all(a[1] == b[0] for a, b in itertools.pairwise(bounds))
    # each S_s holds the I trials' samples of its span
    for s in seg.segments_:
        assert s.data.shape == (2, len(s), 15)


def test_he_skills_stack_the_nc_and_ic_data() -> None:
    seg = fitted_learner().segmenter_
    he0, he1 = seg.skills_[:2]
    nc, ic = seg.segments_[0], seg.segments_[1]
    assert (he0.start, he0.end, he0.contact_start) == (nc.start, ic.end, len(nc))
    np.testing.assert_array_equal(he0.data, np.concatenate([nc.data, ic.data], axis=1))
    assert he1.start == ic.end
    # contact begins at contact_start: the IC part holds the touch, the NC part does not
    for he in (he0, he1):
        f = np.linalg.norm(he.data[:, :, FORCE], axis=2)
        assert f[:, he.contact_start :].max() > 15.0
        assert f[:, : he.contact_start].mean(axis=0).max() <= 5.0
    assert all(s.contact_start is None for s in seg.skills_[2:])


def test_the_key_points_are_where_the_demonstrations_acted() -> None:
    skills = fitted_learner().skills_
    he0, he1, gc, go, mo = (s.key_points for s in skills)
    # the end of the contact, just after the touch released: the 1 Hz filter smears it
    # into the retreat (more since the samples standing still in contact are kept)
    np.testing.assert_allclose(he0[:, 0], [LAYOUT_A.face, LAYOUT_B.face], atol=0.02)
    np.testing.assert_allclose(he1[:, 2], [LAYOUT_A.top, LAYOUT_B.top], atol=0.025)
    grasp_z = np.array([LAYOUT_A.top, LAYOUT_B.top]) - GRASP_BELOW_TOP
    np.testing.assert_allclose(gc[:, [0, 2]].T, [[0.5, 0.4], grasp_z], atol=0.002)
    np.testing.assert_allclose(go, [PLACE, PLACE], atol=0.005)
    np.testing.assert_allclose(mo, [[0.8, 0.0, 0.3]] * 2, atol=0.001)


def test_gripper_events_are_mapped_through_the_warping_paths() -> None:
    seg = fitted_learner().segmenter_
    pre = seg.preprocessor_
    assert seg.gripper_kinds_ == ("GC", "GO")
    for i, events in enumerate(seg.gripper_events_):
        assert [e.kind for e in events] == ["GC", "GO"]
        mapped = [pre.to_medoid_index(i, e.index) for e in events]
        assert mapped == seg.gripper_indices_[i].tolist()
    expected = np.round(seg.gripper_indices_.mean(axis=0)).astype(int)
    np.testing.assert_array_equal(seg.mean_gripper_indices_, expected)
    gc, go = seg.segments_[4], seg.segments_[5]
    # the GC (GO) segment ends with the sample at which the gripper was actuated
    assert gc.end == seg.mean_gripper_indices_[0] + 1
    assert go.end == seg.mean_gripper_indices_[1] + 1
    # open before the GC event, closed on the object after it
    assert (gc.data[:, -1, GRIPPER] == 1.0).all() and (go.data[:, 0, GRIPPER] < 0.6).all()


def test_gripper_events_hysteresis() -> None:
    g = np.r_[np.ones(10), np.linspace(1.0, 0.4, 6), np.full(10, 0.4), np.linspace(0.4, 1.0, 4)]
    g[3] = 0.97  # jitter below the hysteresis is no event
    # the last sample at the extreme before the fingers move (linspace repeats it)
    assert gripper_events(g) == [GripperEvent("GC", 10), GripperEvent("GO", 26)]
    # a jump (the idle samples in between removed) is an event just the same
    assert gripper_events(np.r_[np.ones(5), np.full(5, 0.5)]) == [GripperEvent("GC", 4)]
    assert gripper_events(np.ones(20)) == []
    assert gripper_events(np.zeros((0,))) == []


def test_different_gripper_actions_are_different_tasks() -> None:
    a = demonstration(LAYOUT_A, seed=1)
    b = demonstration(LAYOUT_B, seed=2, place=False)  # never opens the gripper
    with pytest.raises(SegmentationError, match=r"different tasks.*\(GC, GO\).*trial 1 has \(GC\)"):
        TaskSegmenter().fit([a, b])


def test_a_trial_without_the_touch_has_no_common_segmentation() -> None:
    a = demonstration(LAYOUT_A, seed=1)
    b = demonstration(LAYOUT_B, seed=2, touch=False)
    with pytest.raises(SegmentationError, match=r"trial 1 is not in contact.*different tasks"):
        TaskSegmenter().fit([a, b])


def test_no_contact_at_all_is_a_task_without_exploration() -> None:
    demos = [
        demonstration(LAYOUT_A, seed=1, touch=False),
        demonstration(LAYOUT_B, seed=2, touch=False),
    ]
    seg = TaskSegmenter().fit(demos)
    assert [s.kind for s in seg.skills_] == ["GC", "GO", "MO"]
    # ... which the exploration learner rejects by default, saying why
    with pytest.raises(ValueError, match=r"no haptic exploration \(HE\) skill.*5 N / 2 Nm"):
        ExplorationTaskLearner().fit(demos)
    learner = ExplorationTaskLearner(require_exploration=False).fit(demos)
    assert learner.exploration_ == {}
    assert [s.kind for s in learner.task_skills_] == ["GC", "GO", "MO"]


def test_the_contact_thresholds_come_from_the_contact_segmenter() -> None:
    # thresholds above the 30 N touches: no contact, only the gripper skills remain
    strict = ContactSegmenter(force_threshold=50.0, torque_threshold=50.0)
    seg = TaskSegmenter(contact_segmenter=strict).fit(list(box_demos()))
    assert [s.kind for s in seg.skills_] == ["GC", "GO", "MO"]


def test_a_fitted_preprocessor_can_be_passed() -> None:
    pre = fitted_learner().segmenter_.preprocessor_
    seg = TaskSegmenter().fit(pre)
    assert seg.preprocessor_ is pre
    assert [s.name for s in seg.skills_] == ["HE0", "HE1", "GC2", "GO3", "MO4"]
    with pytest.raises(ValueError, match="not fitted"):
        TaskSegmenter().fit(DemonstrationPreprocessor())


def _segment(label: str, start: int, end: int) -> TaskSegment:
    data = np.zeros((2, end - start, 15))
    data[:, :, POSITION] = np.arange(start, end)[None, :, None]
    return TaskSegment(label, start, end, data)  # type: ignore[arg-type]


def test_the_mapping_of_fig_6_3() -> None:
    segments = [
        _segment("NC", 0, 5),
        _segment("IC", 5, 8),
        _segment("GC", 8, 12),
        _segment("NC", 12, 15),
        _segment("IC", 15, 17),
        _segment("GO", 17, 20),
        _segment("NC", 20, 25),
    ]
    skills = segments_to_skills(segments)
    assert [(s.name, s.start, s.end) for s in skills] == [
        ("HE0", 0, 8),
        ("GC1", 8, 12),
        ("HE2", 12, 17),
        ("GO3", 17, 20),
        ("MO4", 20, 25),
    ]
    assert skills[0].contact_start == 5 and skills[2].contact_start == 3
    np.testing.assert_array_equal(skills[0].key_points, [[7, 7, 7]] * 2)
    # N_r <= N_s
    assert len(skills) <= len(segments)


def test_contact_without_free_motion_before_it_is_rejected() -> None:
    with pytest.raises(SegmentationError, match="at the start of the demonstrations"):
        segments_to_skills([_segment("IC", 0, 4), _segment("NC", 4, 9)])
    with pytest.raises(SegmentationError, match="right after a gripper action"):
        segments_to_skills([_segment("GC", 0, 4), _segment("IC", 4, 9)])


def test_a_gripper_action_inside_a_contact_is_rejected() -> None:
    # closing the gripper while pressing on the box top
    a = demonstration(LAYOUT_A, seed=1)
    b = demonstration(LAYOUT_B, seed=2)
    for demo in (a, b):
        f = np.linalg.norm(demo[:, FORCE], axis=1)
        touch = np.flatnonzero(f > 20.0)
        second = touch[touch > touch[0] + 100]  # the vertical touch
        mid = second[len(second) // 2]
        demo[mid:, GRIPPER] = np.minimum(demo[mid:, GRIPPER], 0.5)
    with pytest.raises(SegmentationError, match="inside the contact segment"):
        TaskSegmenter().fit([a, b])


def test_a_creeping_grasp_reading_does_not_delay_the_event() -> None:
    # closed on an object at 0.755, the reading creeps up by 0.5 mm before the release
    g = np.r_[np.ones(5), np.linspace(1.0, 0.755, 5), np.linspace(0.755, 0.7605, 30), [0.9, 1.0]]
    events = gripper_events(g)
    assert [e.kind for e in events] == ["GC", "GO"]
    assert events[1].index == 39  # the last crept sample, not where the minimum was
