"""The combined and the online skill-sequence recognition (thesis 5.2.4, 5.2.5)."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fof_framework.demo.model import Demonstration, Segment
from fof_framework.recognition.sequence import (
    OnlineSequenceRecognizer,
    RecognizedSkill,
    SequenceRecognizer,
    merge_short,
    segments_pool,
)
from fof_framework.recognition.sequence.combined import regions

from .helpers import SYNTHETIC_TASK, whole_task


@pytest.fixture(scope="module")
def recognizer() -> SequenceRecognizer:
    return SequenceRecognizer().fit([whole_task(seed) for seed in range(6)])


def _labels(skills) -> np.ndarray:
    return np.concatenate([[s.label] * len(s) for s in skills])


def _tiles(skills, n: int) -> bool:
    return (
        skills[0].start == 0
        and skills[-1].end == n
        and all(a.end == b.start for a, b in pairwise(skills))
    )


def _stream(recognizer, data) -> tuple[OnlineSequenceRecognizer, list]:
    online = recognizer.stream()
    updates = []
    for row in data:
        updates += online.push(row)
    updates += online.finish()
    return online, updates


# ----------------------------------------------------------------------- segments pool


def test_the_pool_holds_both_sources_their_splits_and_concatenations() -> None:
    symbolic = [Segment(0, 10, "move"), Segment(10, 20, "contact"), Segment(20, 30, "move")]
    data_driven = [
        Segment(0, 12, "move"),
        Segment(12, 18, "press"),
        Segment(18, 25, "slide"),
        Segment(25, 30, "move"),
    ]
    pool = {(c.start, c.end) for c in segments_pool(symbolic, data_driven, 0, 30)}
    assert {(0, 10), (10, 20), (20, 30), (0, 12), (12, 18), (18, 25), (25, 30)} <= pool
    assert {(10, 12), (12, 20), (18, 20), (20, 25), (0, 10)} <= pool  # rule 1: split parts
    assert (12, 25) in pool  # rule 2: press and slide joined
    # rule 2 joins contact skills only: a move and its neighbour are never one candidate
    assert not {(0, 20), (10, 30), (0, 18), (18, 30), (0, 30)} & pool


def test_no_candidate_reaches_outside_its_region() -> None:
    symbolic = [Segment(0, 40, "move"), Segment(40, 50, "pick"), Segment(50, 90, "move")]
    data_driven = [Segment(0, 45, "move"), Segment(45, 90, "press")]
    for lo, hi in regions(90, [symbolic[1]]):
        for c in segments_pool(symbolic, data_driven, lo, hi):
            assert lo <= c.start < c.end <= hi
    assert regions(90, [symbolic[1]]) == [(0, 40), (50, 90)]


def test_short_skills_are_split_into_their_neighbours() -> None:
    segs = [Segment(0, 30, "move"), Segment(30, 36, "press"), Segment(36, 80, "slide")]
    assert merge_short(segs, 20) == [Segment(0, 33, "move"), Segment(33, 80, "slide")]
    # at the ends of a region a short skill goes wholly to its one neighbour
    segs = [Segment(0, 5, "press"), Segment(5, 60, "move")]
    assert merge_short(segs, 20) == [Segment(0, 60, "move")]
    # equal neighbours join, a region of one short skill keeps it
    assert merge_short([Segment(0, 30, "move"), Segment(30, 50, "move")], 20) == [
        Segment(0, 50, "move")
    ]
    assert merge_short([Segment(0, 5, "press")], 20) == [Segment(0, 5, "press")]


# ----------------------------------------------------------------------- batch


def test_held_out_tasks_are_recognized_in_order(recognizer) -> None:
    matches, accuracies = 0, []
    for seed in range(100, 106):
        demo = whole_task(seed)
        found = recognizer.recognize(demo)
        assert _tiles(found, len(demo))
        assert all(s.state == "consolidated" for s in found)
        matches += [s.label for s in found] == list(SYNTHETIC_TASK)
        accuracies.append(np.mean(_labels(found) == np.array(demo.labels)))
    assert matches >= 4, matches
    assert np.mean(accuracies) > 0.85, accuracies


def test_gripper_skills_come_from_the_symbolic_stage_without_scores(recognizer) -> None:
    demo = whole_task(7)
    found = recognizer.recognize(demo)
    for skill in found:
        if skill.label in ("pick", "place", "open_gripper", "close_gripper"):
            assert skill.scores == {}
        else:
            assert set(skill.scores) == set(recognizer.classes)
            ranked = sorted(skill.scores, key=skill.scores.__getitem__, reverse=True)
            # the best score, or the best but move inside a contact (combined.CONTACT_SHARE)
            assert skill.label == ranked[0] or (ranked[0] == "move" and skill.label == ranked[1])


def test_a_demonstration_of_only_move_gives_one_move(recognizer) -> None:
    demo = whole_task(3, plan=("move", "move", "move"))
    found = recognizer.recognize(demo)
    assert [(s.start, s.end, s.label) for s in found] == [(0, len(demo), "move")]


def test_a_gripper_event_at_the_first_sample_is_a_skill_from_sample_0(recognizer) -> None:
    demo = whole_task(4, plan=("open_gripper", "move", "press", "move"))
    found = recognizer.recognize(demo)
    assert found[0].label == "open_gripper" and found[0].start == 0
    assert _tiles(found, len(demo))
    online, _ = _stream(recognizer, demo.data)
    assert list(online.sequence) == found


def test_a_grasp_still_running_at_the_last_sample_is_not_a_skill(recognizer) -> None:
    demo = whole_task(5, plan=("move", "press", "move"))
    closing = np.array(demo.data)
    closing[-4:, 13] = np.linspace(0.8, 0.5, 4)  # the fingers start closing at the end
    closing[-4:, 14] = 0
    found = recognizer.recognize(closing)
    assert _tiles(found, len(closing))
    assert found[-1].label not in ("pick", "close_gripper")


def test_too_short_demonstrations_are_refused(recognizer) -> None:
    with pytest.raises(ValueError, match="shorter than one recognition window"):
        recognizer.recognize(whole_task(1).data[:10])


# ----------------------------------------------------------------------- online


plans = st.lists(
    st.sampled_from(["move", "press", "slide", "pick", "place", "open_gripper"]),
    min_size=2,
    max_size=7,
).map(tuple)


@settings(
    max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(seed=st.integers(0, 10_000), plan=plans)
def test_streaming_ends_with_the_batch_sequence(recognizer, seed, plan) -> None:
    demo = whole_task(seed, plan=("move", *plan))
    online, updates = _stream(recognizer, demo.data)
    assert list(online.sequence) == recognizer.recognize(demo)
    # the updates, applied in order, rebuild the sequence
    shown: list[RecognizedSkill] = []
    for update in updates:
        shown[update.first :] = update.skills
    assert tuple(shown) == online.sequence


def test_consolidation_states_evolve_as_in_fig_5_4(recognizer) -> None:
    demo = whole_task(11)
    online = recognizer.stream()
    seen_states: list[set[str]] = []
    pick_end = next(s.end for s in demo.segments if s.label == "pick")
    for i, row in enumerate(demo.data):
        online.push(row)
        states = {s.state for s in online.sequence}
        seen_states.append(states)
        if i == pick_end + 5:
            consolidated = [s for s in online.sequence if s.state == "consolidated"]
            assert consolidated and consolidated[-1].label == "pick"
            assert all(s.state != "consolidated" for s in online.sequence[len(consolidated) :])
    assert any("preliminary" in s for s in seen_states)
    assert any("symbolic" in s for s in seen_states)
    online.finish()
    assert {s.state for s in online.sequence} == {"consolidated"}


def test_memory_holds_the_samples_since_the_last_gripper_skill(recognizer) -> None:
    def peak(repeats: int) -> int:
        demo = whole_task(
            2, plan=("move", *(("pick", "move", "press", "move", "place", "move") * repeats))
        )
        online, most = recognizer.stream(), 0
        for row in demo.data:
            online.push(row)
            most = max(most, online.buffered_samples)
        return most

    short, long = peak(2), peak(8)
    assert long <= short + 100  # not 4x: flat in the demonstration length


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda r: r[:14], "expected 15 values"),
        (lambda r: np.where(np.arange(15) == 8, np.nan, r), "NaN or inf in column 8"),
        (lambda r: np.where(np.arange(15) == 13, 1.5, r), "outside \\[0, 1\\]"),
        (lambda r: np.where(np.arange(15) == 14, 0.5, r), "not in \\{-1, 0, 1\\}"),
    ],
)
def test_bad_samples_are_refused_and_change_nothing(recognizer, change, message) -> None:
    demo = whole_task(9)
    online, _ = recognizer.stream(), None
    for row in demo.data[:50]:
        online.push(row)
    before = online.sequence
    with pytest.raises(ValueError, match=f"sample 50: .*{message}"):
        online.push(change(np.array(demo.data[50])))
    assert online.samples_seen == 50 and online.sequence == before
    for row in demo.data[50:]:
        online.push(row)
    online.finish()
    assert list(online.sequence) == recognizer.recognize(demo)


def test_bad_demonstrations_are_refused_naming_the_sample(recognizer) -> None:
    data = np.array(whole_task(9).data)
    data[30, 9] = np.inf
    with pytest.raises(ValueError, match="30"):
        recognizer.recognize(data)
    with pytest.raises(ValueError, match="15"):
        recognizer.recognize(data[:, :12])


def test_push_after_finish_is_an_error(recognizer) -> None:
    online, _ = _stream(recognizer, whole_task(1).data)
    with pytest.raises(RuntimeError, match="finished"):
        online.push(whole_task(1).data[0])


def test_fit_needs_two_classified_skills() -> None:
    demo = whole_task(1, plan=("move", "pick", "move"))
    only_move = Demonstration(demo.data, labels=["move"] * len(demo))
    with pytest.raises(ValueError, match="at least two skill classes"):
        SequenceRecognizer().fit([only_move])


def test_a_press_far_harder_than_any_trained_one_is_no_move(recognizer) -> None:
    demo = whole_task(21, plan=("move", "press", "move"))
    data = np.array(demo.data)
    press = next(s for s in demo.segments if s.label == "press")
    data[press.start : press.end, 7:13] *= 6.0  # ~60-120 N where training saw 8-20 N
    found = recognizer.recognize(data)
    inside = [s for s in found if s.start < press.end and s.end > press.start and len(s) > 10]
    assert any(s.label != "move" for s in inside), found


@pytest.mark.parametrize("n_classes", [2, 3, 5])
def test_the_matrix_form_of_the_svm_decides_as_libsvm_does(n_classes) -> None:
    from fof_framework.recognition.sequence import WindowRecognizer

    rng = np.random.default_rng(n_classes)
    X = rng.normal(size=(60 * n_classes, 35)) + np.repeat(np.arange(n_classes), 60)[:, None]
    y = np.repeat([f"c{k}" for k in range(n_classes)], 60).astype(object)
    svm = WindowRecognizer().fit(X, y)
    test = rng.normal(size=(300, 35)) * 2.0 + rng.uniform(0, n_classes, (300, 1))
    scaled = svm.scaler_.transform(test)
    np.testing.assert_array_equal(svm.predict(test), svm.svc_.predict(scaled))
    reference = svm.svc_.decision_function(scaled).reshape(len(test), -1)
    if n_classes == 2:
        reference = -reference  # scikit-learn's sign for two classes
    np.testing.assert_allclose(svm._pairwise(scaled), reference, atol=1e-9)
