"""Whole-task teaching demonstrations (stamping, assembly, insertion; thesis 5.4.2, Table 5.3)."""

from __future__ import annotations

from itertools import groupby
from pathlib import Path

import numpy as np
import pytest

from fof_framework.demo.io import SEQUENCE_LABELS, read_sequence, write_sequence
from fof_framework.demo.teaching.scene import make_scene
from fof_framework.demo.teaching.tasks import VARIATIONS, synthesize_tasks, task_demonstration

pytestmark = pytest.mark.sim

SEED = 3

NOMINAL = {
    "stamping": [
        "move", "open_gripper", "move", "pick", "move", "press", "move", "press", "move",
        "place", "move",
    ],
    "assembly": [
        "move", "open_gripper", "move", "pick", "move", "slide", "move", "place", "move",
        "open_gripper", "move", "pick", "move", "press", "place", "move",
    ],
    "insertion": [
        "move", "open_gripper", "move", "pick", "move", "peg_in_hole", "place", "move",
    ],
}  # fmt: skip


def collapse(labels) -> list[str]:
    return [k for k, _ in groupby(labels)]


@pytest.fixture(scope="module")
def runs():
    """Every (task, variation) demonstration once, plus the final object poses.

    The nominal insertion comes first, in the fresh scene (the determinism reference).
    """
    out = {}
    with make_scene() as scene:
        for task in ("insertion", "stamping", "assembly"):
            for variation in VARIATIONS[task]:
                rng = np.random.default_rng(np.random.SeedSequence([SEED, 0]))
                demo = task_demonstration(scene, task, rng, variation=variation)
                objects = ["vw:stamp", "vw:motor_1", "vw:motor_2", "vw:housing_1"]
                if task == "assembly":
                    objects.append("vw:glue_stick")
                poses = {iri: scene.world.pose_of(iri).position.copy() for iri in objects}
                out[task, variation] = (demo, poses)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("task", list(NOMINAL))
def test_nominal_label_order_and_grasp(runs, task) -> None:
    demo, _ = runs[task, "nominal"]
    labels = demo.labels
    assert all(label in SEQUENCE_LABELS for label in labels)
    assert collapse(labels) == NOMINAL[task]
    assert demo.attributes["task"] == task
    # held from the end of each grasp to the next release
    segs = demo.segments
    h = demo.grasp
    closes = [s for s in segs if s.label == "pick"]
    for closed in closes:
        opened = next(s for s in segs if s.label == "place" and s.start > closed.end)
        assert h[closed.end - 1] == 1
        assert np.all(h[closed.end : opened.start] == 1)
    assert h[-1] == -1  # released at the end
    assert np.all(h[: closes[0].start] <= 0)


@pytest.mark.slow
def test_stamping_press_forces_and_the_stamp_back_in_its_holder(runs) -> None:
    demo, poses = runs["stamping", "nominal"]
    presses = [s for s in demo.segments if s.label == "press"]
    commanded = demo.attributes["press_forces"]
    assert len(presses) == len(commanded) == 2
    f = np.linalg.norm(demo.force, axis=1)
    for seg, fc in zip(presses, commanded, strict=True):
        assert 0.75 * fc <= f[seg.start : seg.end].max() <= 1.25 * fc, (fc, seg)
        assert 5.0 <= fc <= 20.0
    # outside the contact phases the forces stay small
    free = [s for s in demo.segments if s.label == "move"]
    assert max(f[s.start : s.end].max() for s in free) < 3.0
    holder = np.array([-0.2, 0.25, 0.81])  # the stamp's KB pose in the holder
    assert np.linalg.norm(poses["vw:stamp"] - holder) < 0.01


@pytest.mark.slow
def test_assembly_glues_the_housing_onto_the_paper(runs) -> None:
    demo, poses = runs["assembly", "nominal"]
    a = demo.attributes
    f = np.linalg.norm(demo.force, axis=1)
    lab = np.array(demo.labels, dtype=object)
    (fs,) = a["slide_forces"]
    assert 0.75 * fs <= f[lab == "slide"].max() <= 1.3 * fs
    (fp,) = a["press_forces"]
    assert 0.75 * fp <= f[lab == "press"].max() <= 1.25 * fp
    assert np.linalg.norm(poses["vw:housing_1"][:2] - np.array(a["glue_spot"])) < 0.01
    assert poses["vw:housing_1"][2] == pytest.approx(0.751 + 0.02, abs=0.003)  # on the paper
    assert np.linalg.norm(poses["vw:glue_stick"] - np.array([0.02, 0.29, 0.79])) < 0.01
    assert np.linalg.norm(poses["vw:stamp"] - np.array([-0.2, 0.25, 0.81])) < 0.01


@pytest.mark.slow
def test_insertion_motor_ends_inside_the_housing(runs) -> None:
    demo, poses = runs["insertion", "nominal"]
    a = demo.attributes
    motor = poses[a["motor"]]
    half = 0.025  # motor half height
    assert np.linalg.norm(motor[:2] - np.array(a["bore_centre"])) < 0.003
    assert motor[2] - half < a["bore_top_z"] - 0.01  # its bottom well inside the bore
    assert motor[2] - half > a["bore_bottom_z"] - 0.002
    seg = next(s for s in demo.segments if s.label == "peg_in_hole")
    f = np.linalg.norm(demo.force, axis=1)[seg.start : seg.end]
    assert 1.0 < f.max() < 15.0  # felt contact, no jamming


EXPECTED = {
    ("stamping", "extra_press"): lambda n: [*n[:8], "move", "press", *n[8:]],
    ("stamping", "press_before_place"): lambda n: [*n[:9], "press", *n[9:]],
    ("assembly", "close_before_press"): lambda n: [
        *n[:13],
        "place",
        "move",
        "close_gripper",
        "move",
        "press",
        "move",
    ],
    ("assembly", "two_slides"): lambda n: [*n[:6], "move", "slide", *n[6:]],
    ("insertion", "press_holding_then_open"): lambda n: [*n[:6], "move", "press", *n[6:]],
    ("insertion", "close_before_press"): lambda n: [*n, "close_gripper", "move", "press", "move"],
}


@pytest.mark.slow
@pytest.mark.parametrize("key", list(EXPECTED), ids="/".join)
def test_variation_changes_the_label_sequence(runs, key) -> None:
    task, _ = key
    demo, poses = runs[key]
    assert collapse(demo.labels) == EXPECTED[key](NOMINAL[task])
    assert demo.attributes["variation"] == key[1]
    f = np.linalg.norm(demo.force, axis=1)
    presses = [s for s in demo.segments if s.label == "press"]
    for seg, fc in zip(presses[-1:], demo.attributes["press_forces"][-1:], strict=True):
        assert 0.75 * fc <= f[seg.start : seg.end].max() <= 1.25 * fc, (fc, seg)
    if task == "insertion":
        a = demo.attributes
        assert poses[a["motor"]][2] - 0.025 < a["bore_top_z"] - 0.01
    if task == "assembly":
        assert np.linalg.norm(poses["vw:housing_1"][:2] - demo.attributes["glue_spot"]) < 0.01


def test_every_variation_is_covered() -> None:
    assert {(t, v) for t, vs in VARIATIONS.items() for v in vs if v != "nominal"} == set(EXPECTED)


@pytest.mark.slow
def test_determinism_and_sequence_round_trip(runs, tmp_path: Path) -> None:
    demos = synthesize_tasks("insertion", 1, SEED, variation="nominal")
    again = synthesize_tasks("insertion", 1, SEED, variation="nominal")
    assert np.array_equal(demos[0].data, again[0].data)
    assert demos[0].labels == again[0].labels
    reference, _ = runs["insertion", "nominal"]  # the same demonstration in a used scene
    assert collapse(reference.labels) == collapse(demos[0].labels)
    stamping, _ = runs["stamping", "nominal"]
    path = tmp_path / "tasks.h5"
    write_sequence(path, [demos[0], stamping])
    back = read_sequence(path)
    assert [d.attributes["task"] for d in back] == ["insertion", "stamping"]
    assert back[0].labels == demos[0].labels and back[1].labels == stamping.labels
    assert np.allclose(back[1].data, stamping.data)


def test_unknown_task_or_variation_is_rejected() -> None:
    with pytest.raises(ValueError, match="task"):
        synthesize_tasks("juggling", 1, 0)
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="variation"):
        task_demonstration(None, "stamping", rng, variation="sideways")  # type: ignore[arg-type]


def test_fof_demo_synth_task_writes_a_sequence_file(tmp_path) -> None:
    from fof_framework.demo.io import read_sequence
    from tests.conftest import run_fof

    out = tmp_path / "stamping.h5"
    result = run_fof("demo", "synth-task", "--task", "stamping", "--n", "1", "--out", str(out))
    assert result.returncode == 0, result.stderr
    (demo,) = read_sequence(out)
    assert demo.labels is not None and "press" in set(demo.labels)
    bad = run_fof("demo", "synth-task", "--task", "juggling", "--out", str(out))
    assert bad.returncode == 2 and "unknown task 'juggling'" in bad.stderr
