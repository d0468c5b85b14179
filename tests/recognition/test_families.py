"""Leave-one-family-out evaluation and the correction experiment (issue 11)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fof_framework.demo import Demonstration
from fof_framework.demo.io import write_kroco
from fof_framework.recognition.evaluation import hold_out_families
from fof_framework.recognition.pipeline import contact_dataset
from tests.conftest import run_fof

from .helpers import contact_demo


def _families(seed: int = 0):
    """Two classes; class b has a family 'b:far' that lies off b's other family towards a
    (so that, unseen, it is read as a), and each class has a second, typical family."""
    rng = np.random.default_rng(seed)
    blocks = {
        ("a", "a:one"): (0.0, 0.0),
        ("a", "a:two"): (0.0, 1.0),
        ("b", "b:near"): (6.0, 0.0),
        ("b", "b:far"): (1.6, -0.8),
    }
    X, y, fam = [], [], []
    for (label, family), centre in blocks.items():
        X.append(np.asarray(centre) + rng.normal(0.0, 0.3, size=(20, 2)))
        y += [label] * 20
        fam += [family] * 20
    return np.vstack(X), np.array(y, dtype=object), np.array(fam, dtype=object)


def test_each_family_is_tested_on_a_model_that_never_saw_it():
    X, y, fam = _families()
    # plain min-max: the blobs' geometry is linear
    result = hold_out_families(X, y, fam, corrections=(), labels=["a", "b"], compress=False)
    by_family = {r.family: r for r in result.results}
    assert set(by_family) == {"a:one", "a:two", "b:near", "b:far"}
    assert by_family["b:far"].accuracy < 0.5  # unseen, it looks like a
    assert by_family["b:far"].confused_with == "a"
    assert result.worst.family == "b:far"
    assert result.worst_accuracy() == by_family["b:far"].accuracy
    assert all(r.n == 20 for r in result.results)


def test_corrections_of_a_held_out_family_help_and_are_measured_on_the_rest():
    X, y, fam = _families()
    result = hold_out_families(
        X, y, fam, corrections=(1, 5), repeats=3, labels=["a", "b"], compress=False
    )
    far = next(r for r in result.results if r.family == "b:far")
    assert set(far.corrected) == {1, 5}
    assert far.corrected[5] > far.accuracy + 0.3
    assert result.pooled_accuracy(5) >= result.pooled_accuracy(0)
    text = result.to_text()
    assert "+5 corr." in text and "worst" in text and "(b:far)" in text
    summary = result.to_dict()
    assert summary["worst"] == "b:far" and summary["pooled_accuracy"]["5"] > 0.9


def test_samples_without_a_family_always_train_and_a_lone_family_is_skipped():
    X, y, fam = _families()
    fam = fam.copy()
    fam[y == "a"] = ""  # class a's samples carry no family: never held out
    fam[y == "b"] = "b:all"  # the only family of b: holding it out removes the class
    result = hold_out_families(X, y, fam, corrections=(), labels=["a", "b"])
    assert result.results == []
    assert result.notes == ["b:all: not held out, the only family of b"]
    with pytest.raises(ValueError, match="no family"):
        result.worst  # noqa: B018 - the property raises


def test_bad_arguments_are_refused():
    X, y, fam = _families()
    with pytest.raises(ValueError, match="differ in length"):
        hold_out_families(X, y, fam[:-1])
    with pytest.raises(ValueError, match="positive"):
        hold_out_families(X, y, fam, corrections=(0,))


def test_contact_dataset_groups_by_any_attribute():
    demos = [contact_demo("press", s) for s in range(3)]
    demos[0] = demos[0].replace(attributes={"family": "press:slow", "teacher": "brisk"})
    demos[1] = demos[1].replace(attributes={"family": "press:impact"})
    data = contact_dataset(demos)
    assert list(data.group_values("family")) == ["press:slow", "press:impact", ""]
    assert list(data.group_values("teacher")) == ["brisk", "", ""]
    assert list(data.group_values("tool")) == list(data.tools)


def _family_file(tmp_path):
    demos = []
    for kind in ("press", "press_and_slide"):
        for s in range(16):
            family = f"{kind}:{'x' if s % 2 else 'y'}"
            demo = contact_demo(kind, 300 + s)
            demos.append(demo.replace(attributes={"family": family}))
    path = tmp_path / "families.h5"
    write_kroco(path, demos)
    return path


def test_cli_holds_out_families_with_corrections(tmp_path):
    path = _family_file(tmp_path)
    args = ("cv", "--data", str(path), "--group-by", "family", "--corrections", "1,3")
    r = run_fof(*args)
    assert r.returncode == 0, r.stderr
    for family in ("press:x", "press:y", "press_and_slide:x", "press_and_slide:y"):
        assert family in r.stdout
    assert "+3 corr." in r.stdout and "worst" in r.stdout
    r = run_fof(*args, "--repeats", "2", "--format", "json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report["group_by"] == "family" and len(report["families"]) == 4
    assert set(report["worst_accuracy"]) == {"0", "1", "3"}


def test_cli_says_what_is_wrong_with_a_grouping(tmp_path):
    path = _family_file(tmp_path)
    r = run_fof("cv", "--data", str(path), "--group-by", "hole")
    assert r.returncode == 2
    assert "no demonstration has the attribute 'hole'" in r.stderr and "family" in r.stderr
    r = run_fof("cv", "--data", str(path), "--group-by", "family", "--corrections", "1,x")
    assert r.returncode == 2 and "positive integers" in r.stderr
    r = run_fof("cv", "--data", str(path), "--corrections", "3")
    assert r.returncode == 2 and "--group-by" in r.stderr


def test_a_stored_feature_set_keeps_families_and_provenance(tmp_path):
    import hashlib

    from fof_framework.recognition.defaults import load_features

    path = _family_file(tmp_path)
    out = tmp_path / "features.npz"
    r = run_fof("features", "--data", str(path), "--out", str(out))
    assert r.returncode == 0, r.stderr
    stored = load_features(out)
    assert sorted(set(stored.families)) == sorted(
        f"{k}:{v}" for k in ("press", "press_and_slide") for v in "xy"
    )
    facts = stored.provenance
    assert facts["data"] == "families.h5" and facts["segments"] == len(stored.y)
    assert facts["data_sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert facts["families"] == 4 and facts["fof_framework"]


def test_reject_option_counts_what_would_be_asked():
    from fof_framework.recognition.evaluation import reject_option

    proba = np.array([[0.9, 0.1], [0.55, 0.45], [0.3, 0.7], [0.48, 0.52]])
    truth = ["a", "a", "a", "b"]
    guess = ["a", "a", "b", "b"]  # the third is wrong and confident
    narrow, wide = reject_option(proba, truth, guess, [0.05, 0.5])
    assert narrow == {
        "margin": 0.05,
        "unsure_share": 0.25,
        "sure_accuracy": 2 / 3,
        "errors_caught": 0.0,
    }
    assert wide["unsure_share"] == 0.75 and wide["errors_caught"] == 1.0
    assert wide["sure_accuracy"] == 1.0
    (clean,) = reject_option(proba[:2], truth[:2], guess[:2], [0.2])
    assert clean["errors_caught"] is None
    with pytest.raises(ValueError, match="one row per label"):
        reject_option(proba[:3], truth, guess, [0.2])


def test_evaluate_reports_the_reject_option_of_the_default_model(tmp_path):
    path = _family_file(tmp_path)
    r = run_fof("evaluate", "--data", str(path), "--unsure-margin", "0.25")
    assert r.returncode == 0, r.stderr
    assert "unsure at margin 0.25: asks about" in r.stdout
    r = run_fof("evaluate", "--data", str(path), "--format", "json")
    report = json.loads(r.stdout)
    assert [row["margin"] for row in report["reject_option"]] == [0.1, 0.2, 0.3]


def test_evaluate_breaks_the_accuracy_down_by_family(tmp_path):
    path = _family_file(tmp_path)
    r = run_fof("evaluate", "--data", str(path), "--by", "family")
    assert r.returncode == 0, r.stderr
    assert "family press_and_slide:x" in r.stdout and "worst family:" in r.stdout
    r = run_fof("evaluate", "--data", str(path), "--by", "family", "--format", "json")
    report = json.loads(r.stdout)
    assert report["by"] == "family" and report["group_accuracy"]["press:x"]["n"] == 8
    r = run_fof("evaluate", "--data", str(path), "--by", "hole")
    assert r.returncode == 2 and "no demonstration has 'hole'" in r.stderr


def _sideways_or_down(kind: str, seed: int) -> Demonstration:
    """A slide along x pressing down (press and slide) or sideways (contour), with the tool
    pointing down: the same norms of motion and wrench, so Table 4.1 cannot tell them
    apart; only the force's angle to the tool axis differs."""
    rng = np.random.default_rng(seed)
    n = 150
    data = np.zeros((n, 15))
    data[:, 3] = 1.0  # TCP z pointing down (180° about x)
    data[:, 14] = -1.0
    contact = slice(40, 40 + int(rng.integers(40, 70)))
    steps = np.zeros(n)
    steps[contact] = rng.uniform(0.001, 0.002)
    data[:, 0] = np.cumsum(steps)
    data[contact, 9 if kind == "press_and_slide" else 8] = -rng.uniform(8.0, 20.0)
    return Demonstration(data, label=kind, tool="t", environment="e", name=f"{kind}{seed}")


def test_cli_cross_validates_with_table_4_1_alone_as_an_ablation(tmp_path):
    demos = [_sideways_or_down(k, s) for k in ("press_and_slide", "contour") for s in range(10)]
    path = tmp_path / "sideways.h5"
    write_kroco(path, demos)
    accuracy = {}
    for columns in ("all", "table4.1"):
        r = run_fof("cv", "--data", str(path), "--features", columns, "--format", "json")
        assert r.returncode == 0, r.stderr
        accuracy[columns] = json.loads(r.stdout)["pooled_accuracy"]
    assert accuracy["all"] == 1.0
    assert accuracy["table4.1"] <= 0.75
    r = run_fof("cv", "--data", str(path), "--features", "table5")
    assert r.returncode == 2
