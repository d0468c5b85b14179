"""Segment → features → classify, and ``fof train | evaluate | cv | recognize``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fof_framework.demo import Demonstration
from fof_framework.demo.io import write_kroco
from fof_framework.recognition.classifier import SkillClassifier
from fof_framework.recognition.features import FEATURE_NAMES, contact_features
from fof_framework.recognition.pipeline import SkillRecognizer, contact_dataset, main_contact
from fof_framework.recognition.segmentation import ContactSegment
from tests.conftest import run_fof

from .helpers import contact_demo, contact_set


def test_contact_dataset_reports_unusable_demonstrations():
    free = np.zeros((80, 15))
    free[:, 6] = 1.0
    free[:, 14] = -1.0
    demos = [*contact_set(3), Demonstration(free, label="press", name="free")]
    data = contact_dataset(demos)
    assert data.X.shape == (6, len(FEATURE_NAMES)) and list(data.y).count("press") == 3
    assert data.problems == [
        (6, "free", "no contact (‖f‖ never above 5.0 N, ‖τ‖ never above 2.0 Nm)")
    ]
    assert data.no_contact_share == pytest.approx(1 / 7)
    assert set(data.tools) == {"t0", "t1"}


def test_main_contact_is_the_largest_impulse():
    d = contact_demo("press", 0)
    graze = ContactSegment(5, 8)
    main = ContactSegment(40, 80)
    assert main_contact(d, [graze, main]) == main


def test_recognizer_ranks_the_skills():
    data = contact_dataset(contact_set())
    clf = SkillClassifier().fit(data.X, data.y)
    demo = contact_demo("press_and_slide", 99)
    (result,) = SkillRecognizer(clf).recognize(demo)
    assert result.skill == "press_and_slide"
    assert [s for s, _ in result.ranking][:2] == ["press_and_slide", "press"]
    assert result.segment.start == pytest.approx(40, abs=1)
    # The feature vector the ranking came from travels with it (memory, KB need no rework).
    np.testing.assert_array_equal(result.z, contact_features(demo.data[result.segment.slice]))
    assert result.ranking == tuple(clf.rank(result.z))
    assert not result.z.flags.writeable


def test_a_calibrated_recognizer_gives_probabilities_and_a_reject_option():
    data = contact_dataset(contact_set())
    plain = SkillClassifier().fit(data.X, data.y)
    calibrated = SkillClassifier(probability=True, random_state=0).fit(data.X, data.y)
    demo = contact_demo("press_and_slide", 99)
    (without,) = SkillRecognizer(plain).recognize(demo)
    assert without.probabilities is None and without.candidates() == ("press_and_slide",)
    (result,) = SkillRecognizer(calibrated).recognize(demo)
    assert result.ranking == without.ranking  # probabilities do not change the suggestion
    assert result.probabilities is not None
    skills = [s for s, _ in result.probabilities]
    values = [p for _, p in result.probabilities]
    assert sorted(skills) == sorted(str(c) for c in calibrated.classes_)
    assert values == sorted(values, reverse=True) and sum(values) == pytest.approx(1.0)
    np.testing.assert_allclose(values, np.sort(calibrated.predict_proba(result.z[None])[0])[::-1])
    assert result.candidates(margin=0.0) == (result.skill,)
    everything = result.candidates(margin=1.0 + 1e-9)
    assert everything == tuple(skills) and result.is_unsure(margin=1.0 + 1e-9)


def test_candidates_are_the_skills_within_the_margin_of_the_best():
    from fof_framework.recognition.pipeline import RecognizedSegment

    ranking = (("press_and_slide", 7.3), ("contour", 6.2), ("press", 5.1))
    segment = ContactSegment(0, 10)
    z = np.zeros(30)
    close = RecognizedSegment(
        segment, ranking, z, (("contour", 0.45), ("press_and_slide", 0.40), ("press", 0.15))
    )
    assert close.candidates() == ("contour", "press_and_slide")
    assert close.is_unsure()
    clear = RecognizedSegment(
        segment, ranking, z, (("press_and_slide", 0.80), ("contour", 0.15), ("press", 0.05))
    )
    assert clear.candidates() == ("press_and_slide",) and not clear.is_unsure()
    assert clear.is_unsure(margin=0.7)


def test_cli_train_evaluate_cv_recognize(tmp_path):
    train, test = tmp_path / "train.h5", tmp_path / "test.h5"
    write_kroco(train, contact_set(12))
    write_kroco(
        test, [contact_demo(k, 100 + s) for k in ("press", "press_and_slide") for s in range(4)]
    )
    model = tmp_path / "m.joblib"
    r = run_fof("train", "--data", str(train), "--out", str(model))
    assert r.returncode == 0, r.stderr
    r = run_fof(
        "evaluate",
        "--model",
        str(model),
        "--data",
        str(test),
        "--format",
        "json",
        "--confusion",
        str(tmp_path / "c.png"),
    )
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout[: r.stdout.rindex("}") + 1])
    assert report["accuracy"] == 1.0 and report["no_contact_share"] == 0.0
    assert (tmp_path / "c.png").stat().st_size > 0
    r = run_fof("cv", "--data", str(train), "--group-by", "tool")
    assert r.returncode == 0, r.stderr
    assert "held out tool" in r.stdout and "accuracy" in r.stdout
    r = run_fof("recognize", str(test), "--index", "5", "--model", str(model))
    assert r.returncode == 0, r.stderr
    assert "→ press_and_slide" in r.stdout
    bad = run_fof("evaluate", "--model", str(train), "--data", str(test))
    assert bad.returncode == 2 and "train.h5" in bad.stderr
    # the same model at another user's: a pickle from elsewhere is not loaded unasked
    elsewhere = {"FOF_TRUST_STORE": str(tmp_path / "other_user" / "trusted.json")}
    r = run_fof("recognize", str(test), "--index", "5", "--model", str(model), env=elsewhere)
    assert r.returncode == 2 and "not a model this user trained or trusted" in r.stderr
    args = ("recognize", str(test), "--index", "5", "--model", str(model), "--trust-model")
    assert run_fof(*args, env=elsewhere).returncode == 0
    again = run_fof("recognize", str(test), "--index", "5", "--model", str(model), env=elsewhere)
    assert again.returncode == 0, again.stderr


def test_bad_demonstrations_are_reported_and_the_rest_evaluated(tmp_path):
    import h5py

    path = tmp_path / "mixed.h5"
    good = [contact_demo(k, 200 + s) for k in ("press", "press_and_slide") for s in range(3)]
    write_kroco(path, good)
    with h5py.File(path, "a") as f:
        nan = np.array(f["data/0"])
        nan[10, 9] = np.nan
        f["data/6"] = nan
        f["data/6"].attrs["label"] = 1
        f["data/7"] = np.zeros((40, 12))
        f["data/7"].attrs["label"] = 1
        f["data/8"] = np.array(f["data/0"])[:1]
        f["data/8"].attrs["label"] = 1
        free = np.array(f["data/0"])
        free[:, 7:13] = 0.0
        f["data/9"] = free
        f["data/9"].attrs["label"] = 1
    train = tmp_path / "train.h5"
    write_kroco(train, contact_set(12))
    model = tmp_path / "m.joblib"
    assert run_fof("train", "--data", str(train), "--out", str(model)).returncode == 0
    r = run_fof("evaluate", "--model", str(model), "--data", str(path), "--format", "json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout[: r.stdout.rindex("}") + 1])
    assert report["demonstrations"] == 10 and report["segments"] == 6
    reasons = " | ".join(s["reason"] for s in report["skipped"])
    assert "NaN" in reasons or "nan" in reasons, reasons
    assert "expected (N, 15)" in reasons and "expected at least 2" in reasons, reasons
    assert "no contact" in reasons
    assert report["no_contact_share"] == pytest.approx(0.1)
    for entry in ("/data/6", "/data/7", "/data/8", "/data/9"):
        assert entry in r.stderr


def test_recognize_feeds_memory_and_kb_and_retrain_uses_them(tmp_path):
    from fof_framework.kb import KnowledgeBase
    from fof_framework.resources import example_workcell

    train, demo_file = tmp_path / "train.h5", tmp_path / "one.h5"
    write_kroco(train, contact_set(12))
    write_kroco(demo_file, [contact_demo("press_and_slide", 300)])
    model, memory, out = tmp_path / "m.joblib", tmp_path / "mem.json", tmp_path / "kb.ttl"
    assert run_fof("train", "--data", str(train), "--out", str(model)).returncode == 0
    r = run_fof(
        "recognize", str(demo_file), "--model", str(model), "--correct", "contour",
        "--memory", str(memory), "--kb", str(example_workcell()), "--save-kb", str(out),
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "[corrected: contour]" in r.stdout and "1 samples" in r.stdout
    kb = KnowledgeBase()
    kb.load(out)
    assert kb.validate().conforms
    (segment,) = kb.recognition_results("demo:one/0")
    assert segment.recognized == "press_and_slide" and segment.accepted == "contour"
    assert [s[0] for s in segment.scores][:1] == ["press_and_slide"] and len(segment.scores) == 2
    again = run_fof("recognize", str(demo_file), "--model", str(model), "--accept",
                    "--memory", str(memory))  # fmt: skip
    assert again.returncode == 0 and "2 samples" in again.stdout
    new_model = tmp_path / "m2.joblib"
    r = run_fof("retrain", "--memory", str(memory), "--data", str(train), "--out", str(new_model))
    assert r.returncode == 0, r.stderr
    assert "24 base + 2 memory samples" in r.stdout
    bad = run_fof("recognize", str(demo_file), "--model", str(model), "--correct", "juggle")
    assert bad.returncode == 2 and "unknown skill 'juggle'" in bad.stderr
    nokb = run_fof("recognize", str(demo_file), "--model", str(model), "--kb", str(out))
    assert nokb.returncode == 2 and "--save-kb" in nokb.stderr


def test_recognize_asks_instead_of_suggesting_when_unsure(tmp_path):
    path = tmp_path / "one.h5"
    write_kroco(path, [contact_demo("press", 3)])
    shown = run_fof("recognize", str(path))
    assert shown.returncode == 0, shown.stderr
    assert "(p 0." in shown.stdout or "(p 1." in shown.stdout
    assert "Platt-scaled probability" in shown.stdout
    memory = tmp_path / "memory.json"
    forced = run_fof(
        "recognize", str(path), "--unsure-margin", "1", "--accept", "--memory", str(memory)
    )
    assert forced.returncode == 0, forced.stderr
    assert "unsure: " in forced.stdout and "[choose: --correct 0=SKILL]" in forced.stdout
    assert "0 samples" in forced.stdout  # --accept takes only the sure segments
    corrected = run_fof(
        "recognize",
        str(path),
        "--unsure-margin",
        "1",
        "--correct",
        "0=press",
        "--memory",
        str(memory),
    )
    assert corrected.returncode == 0, corrected.stderr
    assert "[corrected: press]" in corrected.stdout or "[accepted: press]" in corrected.stdout
    assert "1 samples" in corrected.stdout
