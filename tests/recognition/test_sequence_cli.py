"""``fof train-sequence | recognize-sequence | evaluate-sequence``, model and feature files,
training data from whole-task and KROCO files (issue 12)."""

from __future__ import annotations

import json
from itertools import pairwise
from pathlib import Path

import h5py
import numpy as np
import pytest

from fof_framework.demo.io import write_kroco, write_sequence
from fof_framework.demo.model import Demonstration
from fof_framework.recognition.model_file import ModelFormatError, save_model
from fof_framework.recognition.sequence import SequenceRecognizer
from fof_framework.recognition.sequence.defaults import (
    SequenceFeatures,
    load_sequence_features,
    load_sequence_model,
    save_sequence_features,
    save_sequence_model,
)
from fof_framework.recognition.sequence.training import read_training_demonstrations

from ..conftest import run_fof
from .helpers import contact_demo, whole_task


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("sequences")
    train, test = root / "train.h5", root / "test.h5"
    write_sequence(train, [whole_task(seed) for seed in range(6)])
    write_sequence(test, [whole_task(seed) for seed in (200, 201)])
    model = root / "seq.joblib"
    result = run_fof("train-sequence", "--data", str(train), "--out", str(model))
    assert result.returncode == 0, result.stderr
    return {"root": root, "train": train, "test": test, "model": model}


def test_train_sequence_writes_a_model_with_its_provenance(files) -> None:
    recognizer = load_sequence_model(files["model"])
    assert set(recognizer.classes) == {"move", "press", "slide"}
    (entry,) = recognizer.training["files"]
    assert entry["name"] == "train.h5" and len(entry["sha256"]) == 64
    assert entry["demonstrations"] == 6


def test_recognize_sequence_lists_the_skills_as_json(files) -> None:
    result = run_fof(
        "recognize-sequence", str(files["test"]), "--index", "1", "--model", str(files["model"]),
        "--format", "json",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    segments = report["segments"]
    assert segments[0]["start"] == 0 and segments[-1]["end"] == report["samples"]
    assert all(a["end"] == b["start"] for a, b in pairwise(segments))
    assert {s["state"] for s in segments} == {"consolidated"}
    assert set(segments[0]) == {"start", "end", "label", "scores", "state"}
    assert "pick" in [s["label"] for s in segments]


def test_online_and_batch_agree_from_the_command_line(files) -> None:
    args = ("recognize-sequence", str(files["test"]), "--model", str(files["model"]), "-f", "json")
    batch = json.loads(run_fof(*args).stdout)
    online = json.loads(run_fof(*args, "--online").stdout)
    assert online["segments"] == batch["segments"]
    assert online["mode"] == "online" and online["updates"] > 0


def test_recognize_sequence_plots_and_records_the_task(files, tmp_path) -> None:
    plot, compare, kb = tmp_path / "seq.png", tmp_path / "cmp.png", tmp_path / "task.ttl"
    result = run_fof(
        "recognize-sequence", str(files["test"]), "--model", str(files["model"]),
        "--plot", str(plot), "--compare", str(compare), "--save-kb", str(kb),
        "--task-name", "demo_task",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert compare.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "consolidated" in result.stdout
    shown = run_fof("sequence", "show", str(kb), "demo_task")
    assert shown.returncode == 0, shown.stderr
    assert "pick" in shown.stdout


def test_evaluate_sequence_reports_f1_accuracy_and_each_demonstration(files, tmp_path) -> None:
    confusion = tmp_path / "confusion.png"
    result = run_fof(
        "evaluate-sequence", "--data", str(files["test"]), "--model", str(files["model"]),
        "--format", "json", "--confusion", str(confusion),
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert {"f1", "accuracy", "per_demo", "confusion", "over_segmentation"} <= set(report)
    assert len(report["per_demo"]) == 2
    assert report["accuracy"] > 0.8 and report["f1"] > 0.7
    assert confusion.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = run_fof(
        "evaluate-sequence", "--data", str(files["test"]), "--model", str(files["model"])
    )
    assert "ground truth:" in text.stdout and "recognized:" in text.stdout


def test_demo_plot_shades_the_recognized_sequence(files, tmp_path) -> None:
    for flag in ("--recognized", "--approaches"):
        out = tmp_path / f"{flag[2:]}.png"
        result = run_fof(
            "demo", "plot", str(files["test"]), flag, "--model", str(files["model"]),
            "--out", str(out),
        )  # fmt: skip
        assert result.returncode == 0, result.stderr
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ----------------------------------------------------------------------- bad input


def test_a_training_file_with_an_unknown_label_is_refused_naming_it(tmp_path) -> None:
    demo = whole_task(1)
    labels = list(demo.labels)
    labels[40:60] = ["wave"] * 20
    path = tmp_path / "odd.h5"
    write_sequence(path, [demo.replace(labels=labels)], vocabulary=None)
    with pytest.raises(ValueError, match=r"odd\.h5, demonstration 0.*sample 40.*'wave'"):
        read_training_demonstrations([path])
    out = tmp_path / "m.joblib"
    result = run_fof("train-sequence", "--data", str(path), "--out", str(out))
    assert result.returncode == 2 and "'wave'" in result.stderr
    assert not out.exists()


def test_kroco_files_give_their_contacts_and_leave_out_classes_without_a_counterpart(
    tmp_path,
) -> None:
    demos = [contact_demo("press", s) for s in range(3)] + [contact_demo("press_and_slide", 9)]
    touch = contact_demo("press", 7)
    path = tmp_path / "kroco.h5"
    labelled = []
    for demo in [*demos, touch]:
        kind = "touch" if demo is touch else demo.label
        n = len(demo)
        labels = ["approach"] * 40 + [kind] * (n - 60) + ["retreat"] * 20
        labelled.append(demo.replace(label=kind, labels=labels))
    write_kroco(path, labelled)
    data = read_training_demonstrations([path])
    assert len(data.demonstrations) == 4
    assert data.files[str(path)]["left_out"] == {"touch": 1}
    assert {x for d in data.demonstrations for x in d.labels} == {"move", "press", "slide"}
    fewer = read_training_demonstrations([path], kroco_left_out=["press_and_slide"])
    assert fewer.files[str(path)]["left_out"] == {"press_and_slide": 1, "touch": 1}
    with pytest.raises(ValueError, match="not KROCO classes"):
        read_training_demonstrations([path], kroco_left_out=["slide"])


def test_a_contact_classifier_file_is_no_sequence_model(tmp_path) -> None:
    from fof_framework.recognition.classifier import SkillClassifier

    from .helpers import blobs

    X, y, _ = blobs(n_features=33)
    path = save_model(SkillClassifier().fit(X, y), tmp_path / "contact.joblib")
    with pytest.raises(ModelFormatError, match="expected format 'fof-sequence-recognizer'"):
        load_sequence_model(path)


def test_a_model_of_other_features_is_refused(tmp_path, monkeypatch) -> None:
    import fof_framework.recognition.sequence.defaults as defaults

    recognizer = SequenceRecognizer().fit([whole_task(s) for s in range(3)])
    monkeypatch.setattr(defaults, "SEQUENCE_FEATURE_VERSION", "table5.1-v0")
    old = save_sequence_model(recognizer, tmp_path / "old.joblib")
    monkeypatch.undo()
    with pytest.raises(ModelFormatError, match=r"expected feature_version 'table5\.1-v1'"):
        load_sequence_model(old)
    result = run_fof("recognize-sequence", str(tmp_path / "x.h5"), "--model", str(old))
    assert result.returncode == 2


def test_feature_files_round_trip_and_refuse_another_version(tmp_path) -> None:
    demos = [whole_task(s) for s in range(3)]
    features = SequenceFeatures.from_demonstrations(demos, provenance={"made": "test"})
    path = save_sequence_features(tmp_path / "f.npz", features)
    back = load_sequence_features(path)
    assert back.provenance == {"made": "test"}
    np.testing.assert_allclose(back.Xs, features.Xs, rtol=1e-6)
    data = whole_task(50)
    assert [s.label for s in back.recognizer().recognize(data)] == [
        s.label for s in features.recognizer().recognize(data)
    ]
    with h5py.File(tmp_path / "not.npz", "w"):
        pass
    with pytest.raises(ModelFormatError, match="not a sequence feature file"):
        load_sequence_features(tmp_path / "not.npz")
    stale = dict(np.load(path, allow_pickle=False))
    stale["feature_version"] = np.array("table5.1-v0")
    np.savez(tmp_path / "stale.npz", **stale)
    with pytest.raises(ModelFormatError, match="fof train-sequence --features-out"):
        load_sequence_features(tmp_path / "stale.npz")


def test_recognize_sequence_names_the_bad_sample(files, tmp_path) -> None:
    demo = whole_task(3)
    data = np.array(demo.data)
    data[0:5, 14] = 0  # fine
    bad = tmp_path / "short.h5"
    write_sequence(bad, [Demonstration(data[:12], labels=list(demo.labels[:12]))])
    result = run_fof("recognize-sequence", str(bad), "--model", str(files["model"]))
    assert result.returncode == 2
    assert "shorter than one recognition window" in result.stderr


@pytest.mark.sim
@pytest.mark.slow
def test_teach_streams_the_growing_task_and_saves_it(tmp_path) -> None:
    kb = tmp_path / "stamping_task.ttl"
    result = run_fof("teach", "--task", "stamping", "--seed", "2", "--no-tty", "--save-kb", str(kb))
    assert result.returncode == 0, result.stderr
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    changes, done = lines[:-1], lines[-1]
    assert done["done"] is True and done["kb"] == str(kb)
    assert Path(done["demo"]).exists()
    states = [{s["state"] for s in c["skills"]} for c in changes]
    assert any("preliminary" in s for s in states) and any("consolidated" in s for s in states)
    times = [c["t"] for c in changes]
    assert times == sorted(times)
    shown = run_fof("sequence", "show", str(kb), "stamping_2", "--format", "json")
    assert shown.returncode == 0, shown.stderr
    assert "press" in shown.stdout and "pick" in shown.stdout


def test_recordings_with_executor_skill_names_are_mapped(tmp_path) -> None:
    demo = whole_task(4)
    executor = {"slide": "press_and_slide", "press": "press", "move": "move"}
    labels = [executor.get(x, x) for x in demo.labels]
    path = tmp_path / "recording.h5"
    write_sequence(path, [demo.replace(labels=labels)], vocabulary=None)
    (mapped,) = read_training_demonstrations([path]).demonstrations
    assert list(mapped.labels) == list(demo.labels)  # press_and_slide → slide
    result = run_fof("evaluate-sequence", "--data", str(path), "--format", "json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["per_demo"][0]["truth_sequence"] == [
        s.label for s in demo.segments
    ]
