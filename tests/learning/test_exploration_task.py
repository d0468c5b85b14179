"""The learned exploration task end to end: teaching-simulator demonstrations of the box
staple (thesis 6.4), the learner, the model file, the task's steps, ``fof learn``, and
runs in pybullet on demonstrated and new arrangements."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fof_framework.demo.io import recording_labels, write_sequence
from fof_framework.kb.taskfiles import load_task, save_task
from fof_framework.learning.exploration.experiment import learn_task, run_arrangement
from fof_framework.learning.exploration.model import ModelFileError, learn_model, load_model
from fof_framework.learning.exploration.steps import task_spec
from fof_framework.tasks import OutputRef

from ..conftest import run_fof

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def demos() -> list[Any]:
    from fof_framework.demo.teaching.box_staple import exploration_demonstrations

    return exploration_demonstrations(("12", "10"), seed=0)


@pytest.fixture(scope="module")
def learned(demos: list[Any], tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any]:
    return learn_task(demos, tmp_path_factory.mktemp("staple"))


@pytest.fixture(scope="module")
def demo_file(demos: list[Any], tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("staple_demos") / "staple.h5"
    write_sequence(path, demos, vocabulary=recording_labels())
    return path


def test_the_thesis_relation_tree_is_learned(learned: tuple[Path, Any]) -> None:
    """Fig. 6.9: the second exploration below the first, the grasp below the second,
    the place and the retreat at the root."""
    _, learner = learned
    names = [s.name for s in learner.skills_]
    assert names == ["HE0", "HE1", "GO2", "GC3", "GO4", "MO5"]
    assert list(learner.relations_.parents_) == [-1, 0, 1, 2, -1, -1]
    he0, he1 = learner.exploration_[0], learner.exploration_[1]
    assert he0.direction_[0] < -0.9  # along −x, the demonstrated exploration
    assert he1.direction_[2] < -0.9  # straight down
    # the key points straddle the exploration line's ends
    assert he0.start_point_[0] > he0.key_points_[:, 0].max()
    assert he0.end_point_[0] < he0.key_points_[:, 0].min()


def test_the_model_file_round_trips_and_is_checked_by_hash(
    learned: tuple[Path, Any], tmp_path: Path
) -> None:
    _, learner = learned
    model = learn_model(learner)
    path = tmp_path / "m.npz"
    sha = model.save(path)
    again = load_model(path, sha)
    assert [s.name for s in again.skills] == [s.name for s in model.skills]
    for a, b in zip(model.skills, again.skills, strict=True):
        np.testing.assert_allclose(a.goal, b.goal)
        if a.position_dmp is not None:
            assert b.position_dmp is not None
            np.testing.assert_allclose(a.position_dmp.rollout(), b.position_dmp.rollout())
    with pytest.raises(ModelFileError, match="SHA-256"):
        load_model(path, "0" * 64)
    path.write_bytes(b"not a model")
    with pytest.raises(ModelFileError, match="not an exploration model"):
        load_model(path)


def test_the_task_wires_every_skill_to_the_exploration_it_moves_with(
    learned: tuple[Path, Any],
) -> None:
    task_file, _ = learned
    spec = load_task(task_file)
    assert [s.skill for s in spec.steps] == ["explore", "explore"] + ["learned_motion"] * 4
    anchors = [s.params.get("anchor_contact") for s in spec.steps]
    assert anchors == [
        None,
        OutputRef(0, "contact_point"),
        OutputRef(1, "contact_point"),
        OutputRef(1, "contact_point"),
        None,
        None,
    ]


def test_the_relation_tree_is_stored_with_the_task_in_the_kb(
    learned: tuple[Path, Any], tmp_path: Path, kb: Any
) -> None:
    """The steps carry the relation tree (fof:SkillRelation in the KB): the parents of
    Fig. 6.9 and translations that compose to every skill's learned goal."""
    task_file, learner = learned
    spec = load_task(task_file)
    relations = [s.relation for s in spec.steps]
    assert all(r is not None for r in relations)
    assert [r.parent for r in relations] == [None, 0, 1, 2, None, None]
    model = learn_model(learner)
    for step, skill in enumerate(model.skills):
        goal, node = np.zeros(3), step
        while node is not None:
            goal += relations[node].translation
            node = relations[node].parent
        np.testing.assert_allclose(goal, skill.goal, atol=1e-9)
    ttl = tmp_path / "staple.ttl"
    save_task(spec, ttl)
    assert load_task(ttl) == spec
    iri = kb.add_task(spec)
    assert kb.read_task(iri) == spec
    assert kb.validate().conforms


@pytest.mark.parametrize("arrangement", ["12", "01", "20"])
def test_the_learned_task_runs_on_demonstrated_and_new_arrangements(
    learned: tuple[Path, Any], arrangement: str
) -> None:
    """12 was demonstrated (demo A); 01 and 20 were not: the touches find the staple
    elsewhere and the grasp follows them."""
    task_file, _ = learned
    run = run_arrangement(task_file, arrangement, seed=0)
    assert run.success, run.reason
    assert run.placed_error is not None and run.placed_error < 0.03
    first, second = (np.array([float(v) for v in c.split()]) for c in run.contacts)
    counts = [int(c) for c in arrangement]
    column = 2 if counts[1] else 1
    face = {1: -0.17, 2: -0.07}[column]  # the +x side face of the column's bottom box
    assert abs(first[0] - face) < 0.02
    top = 0.76 + 0.06 * counts[column - 1]  # the column's top face
    assert 0.0 < second[2] - top < 0.03  # the TCP just above it


def test_an_empty_staple_fails_naming_the_exploration(
    learned: tuple[Path, Any], tmp_path: Path
) -> None:
    from fof_framework.execution.session import open_session
    from fof_framework.learning.exploration.experiment import arrange_world

    task_file, _ = learned

    def empty(kb: Any) -> None:
        arrange_world(kb, "10")
        kb.remove_artifact("vw:box_1")

    with open_session(task_file, prepare=empty) as session:
        report = session.run()
    assert not report.success
    assert "step 0 (explore)" in str(report.reason) and "no contact" in str(report.reason)


def test_fof_learn_exploration_writes_the_task_model_tree_and_plots(
    demo_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "staple_task.yaml"
    plots = tmp_path / "plots"
    plots.mkdir()
    result = run_fof(
        "learn", "exploration", "--demos", str(demo_file), "--out", str(out), "--plots", str(plots)
    )
    assert result.returncode == 0, result.stderr
    assert "HE0" in result.stdout and "GC3" in result.stdout
    assert out.is_file() and out.with_suffix(".npz").is_file()
    assert '"HE0" -> "HE1"' in out.with_suffix(".dot").read_text()
    svg = out.with_suffix(".svg").read_text()
    assert svg.startswith("<svg") and "HE1" in svg and "{O}" in svg
    assert {p.name for p in plots.iterdir()} >= {"fig6_7_segments.png", "fig6_8_relations.png"}
    spec = load_task(out)
    assert spec.steps[0].params["model_sha256"] == load_model_sha(out.with_suffix(".npz"))
    check = run_fof("validate", str(out))
    assert check.returncode == 0, check.stdout + check.stderr


def load_model_sha(path: Path) -> str:
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_fof_learn_exploration_refuses_bad_demonstrations_and_writes_nothing(
    demos: list[Any], demo_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "t.yaml"
    one = run_fof("learn", "exploration", "--demos", str(demo_file), "-i", "0", "--out", str(out))
    assert one.returncode == 1 and "at least two" in one.stderr
    # no contact: the same motions with the wrench zeroed
    quiet = [
        d.replace(
            data=np.column_stack([d.data[:, :7], 0 * d.data[:, 7:13], d.data[:, 13:]]),
            labels=d.labels,
        )
        for d in demos
    ]
    quiet_file = tmp_path / "quiet.h5"
    write_sequence(quiet_file, quiet, vocabulary=recording_labels())
    none = run_fof("learn", "exploration", "--demos", str(quiet_file), "--out", str(out))
    assert none.returncode == 1 and "no haptic exploration" in none.stderr
    # demonstrations of different tasks: the box staple and a stamping
    from fof_framework import scenarios

    mixed_file = tmp_path / "mixed.h5"
    write_sequence(
        mixed_file, [demos[0], scenarios.stamping_demonstration(0)], vocabulary=recording_labels()
    )
    mixed = run_fof("learn", "exploration", "--demos", str(mixed_file), "--out", str(out))
    assert mixed.returncode == 1 and "mixed.h5" in mixed.stderr
    assert not out.exists() and not out.with_suffix(".npz").exists()
    assert not out.with_suffix(".dot").exists()


def test_fof_learn_box_staple_reports_a_table(tmp_path: Path) -> None:
    result = run_fof("learn", "box-staple", "--arrangement", "21", "--seeds", "1", "-f", "json")
    assert result.returncode == 0, result.stdout + result.stderr
    data = json.loads(result.stdout)
    assert data["successes"] == 1 and data["runs"][0]["arrangement"] == "21"
    bad = run_fof("learn", "box-staple", "--arrangement", "30")
    assert bad.returncode == 2


def test_task_spec_names_the_model_by_absolute_path_and_hash(
    learned: tuple[Path, Any], tmp_path: Path
) -> None:
    _, learner = learned
    model = learn_model(learner)
    spec = task_spec(model, tmp_path / "x.npz", "abc", name="t")
    assert all(Path(s.params["model"]).is_absolute() for s in spec.steps)
    assert {s.params["model_sha256"] for s in spec.steps} == {"abc"}


@pytest.mark.slow
def test_every_arrangement_is_solved_from_the_two_thesis_demonstrations() -> None:
    """Thesis 6.4: demo A (12) and demo B (10), then all 8 arrangements (no noise)."""
    from fof_framework.learning.exploration.experiment import run_experiment

    runs = run_experiment(("12", "10"), seeds=(0,))
    assert len(runs) == 8
    assert [r.arrangement for r in runs if not r.success] == [], [r.reason for r in runs]
