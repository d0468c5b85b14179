"""Metrics of whole-task skill-sequence recognition (thesis Eqs. 5.3, 5.4, Fig. 5.5, Table 5.3)."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fof_framework.demo.io import KROCO_LABELS, SEQUENCE_LABELS
from fof_framework.demo.model import Segment
from fof_framework.recognition.sequence.metrics import (
    EXECUTOR_TO_SEQUENCE,
    KROCO_TO_SEQUENCE,
    UNRECOGNIZED,
    BoundaryScore,
    boundary_f1,
    confusion_matrix,
    evaluate_sequences,
    map_labels,
    sample_accuracy,
    segmentation_points,
)
from fof_framework.recognition.sequence.result import RecognizedSkill

SKILLS_DIR = Path(__file__).resolve().parents[2] / "skills"


def tiling(*spec: tuple[str, int]) -> list[Segment]:
    """Contiguous segments from (label, length) pairs."""
    segments, start = [], 0
    for label, length in spec:
        segments.append(Segment(start, start + length, label))
        start += length
    return segments


# -- segmentation points ---------------------------------------------------------------


def test_segmentation_points_are_starts_after_the_first_in_time_order():
    segs = tiling(("move", 10), ("press", 5), ("move", 7))
    assert segmentation_points(segs).tolist() == [10, 15]
    assert segmentation_points(list(reversed(segs))).tolist() == [10, 15]
    assert segmentation_points(segs[:1]).tolist() == []
    assert segmentation_points([]).tolist() == []
    recognized = [RecognizedSkill(0, 4, "move"), RecognizedSkill(6, 9, "pick")]
    assert segmentation_points(recognized).tolist() == [6]


def test_overlapping_segments_are_rejected_naming_both():
    with pytest.raises(ValueError, match=r"overlap: 'move' \[0, 10\) and 'press' \[8, 12\)"):
        segmentation_points([Segment(8, 12, "press"), Segment(0, 10, "move")])


# -- Eq. 5.3 -----------------------------------------------------------------------------


def test_boundary_f1_perfect_and_shifted():
    perfect = boundary_f1([10, 50], [10, 50], tolerance=3)
    assert (perfect.tp, perfect.fp, perfect.fn, perfect.f1) == (2, 0, 0, 1.0)
    within = boundary_f1([10, 50], [13, 47], tolerance=3)
    assert (within.tp, within.f1) == (2, 1.0)
    outside = boundary_f1([10, 50], [14, 50], tolerance=3)
    assert (outside.tp, outside.fp, outside.fn) == (1, 1, 1)
    assert outside.f1 == pytest.approx(2 / 4)
    assert (outside.precision, outside.recall) == (0.5, 0.5)


def test_boundary_f1_matches_one_to_one():
    score = boundary_f1([20], [19, 21], tolerance=2)
    assert (score.tp, score.fp, score.fn) == (1, 1, 0)
    assert score.f1 == pytest.approx(2 / 3)
    # The greedy choice must not waste a found point that only the second truth point can use.
    score = boundary_f1([10, 14], [12, 16], tolerance=2)
    assert (score.tp, score.fp, score.fn) == (2, 0, 0)


def test_boundary_f1_without_points():
    assert boundary_f1([], [], tolerance=5) == BoundaryScore(0, 0, 0)
    assert boundary_f1([], [], tolerance=5).f1 == 1.0
    missed = boundary_f1([10], [], tolerance=5)
    assert (missed.fn, missed.precision, missed.recall, missed.f1) == (1, 1.0, 0.0, 0.0)
    spurious = boundary_f1([], [10], tolerance=5)
    assert (spurious.fp, spurious.precision, spurious.recall, spurious.f1) == (1, 0.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="non-negative"):
        boundary_f1([1], [1], tolerance=-1)


def brute_force_matches(truth: list[int], found: list[int], tolerance: int) -> int:
    """Largest one-to-one matching by trying every injection of found into truth."""
    for k in range(min(len(truth), len(found)), 0, -1):
        for t_sub in itertools.combinations(truth, k):
            for f_perm in itertools.permutations(found, k):
                if all(abs(t - f) <= tolerance for t, f in zip(t_sub, f_perm, strict=True)):
                    return k
    return 0


points = st.lists(st.integers(0, 30), max_size=5)


@settings(max_examples=150, deadline=None)
@given(truth=points, found=points, tolerance=st.integers(0, 6))
def test_boundary_f1_is_a_maximum_matching(truth, found, tolerance):
    score = boundary_f1(truth, found, tolerance=tolerance)
    assert score.tp == brute_force_matches(truth, found, tolerance)
    assert score.tp + score.fp == len(found)
    assert score.tp + score.fn == len(truth)
    denominator = 2 * score.tp + score.fp + score.fn
    assert score.f1 == (2 * score.tp / denominator if denominator else 1.0)


# -- Eq. 5.4 and Fig. 5.5 -------------------------------------------------------------------


def test_sample_accuracy():
    assert (
        sample_accuracy(["move", "press", "press", "move"], ["move", "press", "move", None]) == 0.5
    )
    # Samples without ground truth are not scored.
    assert sample_accuracy([None, "move"], ["press", "move"]) == 1.0
    assert np.isnan(sample_accuracy([None], ["move"]))
    with pytest.raises(ValueError, match="3 ground-truth labels but 2 recognized"):
        sample_accuracy(["move"] * 3, ["move"] * 2)


def test_confusion_rows_are_ground_truth_and_sum_to_one():
    truth = ["move"] * 4 + ["slide"] * 4 + ["contact"] * 2
    found = ["move", "move", "move", "slide"] + ["slide", "contour", "contour", None] + ["move"] * 2
    cm = confusion_matrix(truth, found)
    assert cm.labels == ("move", "slide", "contour", "contact", UNRECOGNIZED)
    assert cm.counts.dtype.kind == "i"
    assert cm.counts.sum() == len(truth)
    assert cm.counts[0].tolist() == [3, 1, 0, 0, 0]
    assert cm.counts[1].tolist() == [0, 1, 2, 0, 1]
    present = cm.counts.sum(axis=1) > 0
    np.testing.assert_allclose(cm.fractions[present].sum(axis=1), 1.0)
    np.testing.assert_allclose(cm.fractions[~present], 0.0)
    assert cm.accuracy == pytest.approx(4 / 10)


def test_confusion_with_given_labels():
    cm = confusion_matrix(["press"], ["press"], labels=SEQUENCE_LABELS)
    assert cm.labels == SEQUENCE_LABELS
    assert cm.counts[SEQUENCE_LABELS.index("press")].sum() == 1
    with pytest.raises(ValueError, match=r"\['contact'\] occur"):
        confusion_matrix(["contact"], ["move"], labels=["move"])


# -- whole evaluation -------------------------------------------------------------------


@pytest.fixture(scope="module")
def evaluation():
    stamping = tiling(("move", 50), ("pick", 20), ("move", 30), ("press", 20), ("move", 30))
    recognized = [
        RecognizedSkill(0, 52, "move"),
        RecognizedSkill(52, 70, "pick"),
        RecognizedSkill(70, 100, "move"),
        RecognizedSkill(100, 110, "press"),
        RecognizedSkill(110, 120, "slide"),
        RecognizedSkill(120, 150, "move"),
    ]
    assembly = tiling(("move", 40), ("slide", 40), ("move", 20))
    found = tiling(("move", 45), ("slide", 40))  # the last 15 samples recognized as nothing
    return evaluate_sequences(
        [
            ("stamping", 150, 50.0, stamping, recognized),
            ("assembly", 100, 50.0, assembly, found),
        ],
        tolerance_seconds=0.1,
    )


def test_evaluation_pools_over_demonstrations(evaluation):
    stamping, assembly = evaluation.per_demo
    assert stamping.tolerance_samples == 5
    # Found 52, 70, 100, 110, 120 against 50, 70, 100, 120: one extra point at 110.
    assert (stamping.boundaries.tp, stamping.boundaries.fp, stamping.boundaries.fn) == (4, 1, 0)
    assert stamping.accuracy == pytest.approx((150 - 2 - 10) / 150)
    assert stamping.extra_skills == 1
    assert not stamping.sequence_matches
    # Found 45 against 40, 80 (45 is within 5 of 40; the boundary at 80 has no partner).
    assert (assembly.boundaries.tp, assembly.boundaries.fp, assembly.boundaries.fn) == (1, 0, 1)
    assert assembly.accuracy == pytest.approx((100 - 5 - 5 - 15) / 100)
    assert assembly.extra_skills == -1
    assert (evaluation.boundaries.tp, evaluation.boundaries.fp, evaluation.boundaries.fn) == (
        5,
        1,
        1,
    )
    assert evaluation.f1 == pytest.approx(10 / 12)
    assert evaluation.accuracy == pytest.approx((138 + 75) / 250)
    assert evaluation.mean_extra_skills == 0.0
    assert evaluation.mean_absolute_extra_skills == 1.0
    assert evaluation.confusion.counts.sum() == 250


def test_evaluation_json_keys(evaluation):
    data = json.loads(json.dumps(evaluation.to_dict(), allow_nan=False))
    assert {"f1", "accuracy", "precision", "recall", "tolerance", "over_segmentation"} <= set(data)
    assert data["tolerance"] == {"seconds": 0.1, "samples": [5]}
    assert set(data["confusion"]) == {"labels", "counts", "fractions"}
    assert data["confusion"]["labels"][-1] == UNRECOGNIZED
    first = data["per_demo"][0]
    assert {"name", "f1", "accuracy", "extra_skills", "truth_sequence"} <= set(first)
    assert first["recognized_sequence"] == ["move", "pick", "move", "press", "slide", "move"]
    assert first["sequence_matches"] is False


def test_evaluation_text_report(evaluation):
    text = evaluation.to_text()
    assert "F1 0.833" in text
    assert "ground truth: move, pick, move, press, move" in text
    assert "recognized:   move, pick, move, press, slide, move" in text
    assert "stamping: ✗" in text
    row = next(line for line in text.splitlines() if line.startswith("press "))
    assert "0.50" in row
    perfect = evaluate_sequences([("ok", 10, 50.0, tiling(("move", 10)), tiling(("move", 10)))])
    assert "ok: ✓" in perfect.to_text()
    assert perfect.f1 == 1.0


def test_evaluation_plots_png(evaluation, tmp_path):
    out = evaluation.plot_confusion(tmp_path / "figs" / "confusion.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_evaluation_rejects_bad_input():
    truth = tiling(("move", 10))
    with pytest.raises(ValueError, match="no demonstrations"):
        evaluate_sequences([])
    with pytest.raises(ValueError, match=r"'d1': recognized: segment 'move' \[0, 12\) ends after"):
        evaluate_sequences([("d1", 10, 50.0, truth, tiling(("move", 12)))])
    with pytest.raises(ValueError, match="'d2': ground truth: segments overlap"):
        evaluate_sequences([("d2", 10, 50.0, [*truth, Segment(5, 8, "press")], truth)])


# -- label vocabularies -------------------------------------------------------------------


def test_map_labels_passes_vocabulary_and_translates():
    labels = ["move", None, "insert", "hand_over", "press_and_slide", "pick"]
    assert map_labels(labels, table=EXECUTOR_TO_SEQUENCE, where="run.h5") == [
        "move",
        None,
        "peg_in_hole",
        "user",
        "slide",
        "pick",
    ]


def test_map_labels_error_names_location_sample_and_label():
    labels = ["move", "move", "touch", "touch"]
    with pytest.raises(ValueError) as error:
        map_labels(labels, table=EXECUTOR_TO_SEQUENCE, where="run.h5, demonstration 3")
    message = str(error.value)
    assert message.startswith("run.h5, demonstration 3: sample 2 has label 'touch'")
    assert "peg_in_hole" in message and "insert" in message


def test_tables_map_into_the_sequence_vocabulary():
    assert set(EXECUTOR_TO_SEQUENCE.values()) <= set(SEQUENCE_LABELS)
    assert set(KROCO_TO_SEQUENCE.values()) <= set(SEQUENCE_LABELS)
    assert set(KROCO_LABELS) - set(KROCO_TO_SEQUENCE) == {"touch", "turn", "push"}
    # A new library skill must be given a counterpart here or be left out deliberately.
    library = {p.stem for p in SKILLS_DIR.glob("*.py")}
    assert set(EXECUTOR_TO_SEQUENCE) <= library
    # skills of learned tasks (ch. 6, 7.2), not recognized
    learned = {"explore", "learned_motion", "learned_solutions"}
    unmapped = {"equip_device", "push", "touch", "turn"} | learned
    assert library - set(EXECUTOR_TO_SEQUENCE) == unmapped
