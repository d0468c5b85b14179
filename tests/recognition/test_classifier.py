"""SkillClassifier, evaluation helpers and model persistence (thesis 4.2.4) on synthetic blobs."""

from __future__ import annotations

import json
import pickle
import sys
import types

import joblib
import numpy as np
import pytest
from sklearn.base import clone

from fof_framework.demo.io import KROCO_LABELS
from fof_framework.recognition.classifier import (
    DEFAULT_GAMMA,
    FORMAT,
    ClassificationReport,
    ModelFormatError,
    SkillClassifier,
    cross_validate,
    grid_search,
)

FV = "test-features-1"


def blobs(n_per_class: int = 15, n_features: int = 30, spread: float = 0.5, seed: int = 0):
    """Eight well-separated Gaussian blobs, one per KROCO label."""
    rng = np.random.default_rng(seed)
    centers = rng.normal(0.0, 5.0, size=(len(KROCO_LABELS), n_features))
    X = np.vstack([c + rng.normal(0.0, spread, (n_per_class, n_features)) for c in centers])
    y = np.repeat(np.array(KROCO_LABELS, dtype=object), n_per_class)
    return X, y, centers


@pytest.fixture(scope="module")
def data():
    return blobs()


@pytest.fixture(scope="module")
def fitted(data):
    X, y, _ = data
    return SkillClassifier().fit(X, y)


def test_fit_predict_separable(data, fitted):
    X, y, centers = data
    assert fitted.score(X, y) == pytest.approx(1.0)
    assert list(fitted.predict(centers)) == list(KROCO_LABELS)
    assert tuple(fitted.classes_) == KROCO_LABELS
    assert fitted.n_features_in_ == 30
    assert fitted.training_info_["class_counts"]["push"] == 15


def test_params_defaults_and_clone():
    clf = SkillClassifier()
    assert clf.C == 100.0
    assert clf.gamma == DEFAULT_GAMMA == 0.01  # thesis Table 5.2
    assert clf.probability is False
    assert clf.get_params() == {
        "C": 100.0,
        "gamma": 0.01,
        "probability": False,
        "labels": None,
        "random_state": 0,
    }
    c2 = clone(SkillClassifier(C=3.0, labels=("a", "b")))
    assert c2.C == 3.0 and c2.labels == ("a", "b")
    c2.set_params(gamma=0.1)
    assert c2.gamma == 0.1
    # A light subset of sklearn's estimator checks (the full suite assumes integer labels).
    from sklearn.utils.estimator_checks import (
        check_get_params_invariance,
        check_no_attributes_set_in_init,
        check_parameters_default_constructible,
    )

    check_get_params_invariance("SkillClassifier", clf)
    check_no_attributes_set_in_init("SkillClassifier", clf)
    check_parameters_default_constructible("SkillClassifier", clf)


def test_rank_consistent_with_decision_function_and_predict(data, fitted):
    X, _, _ = data
    rng = np.random.default_rng(1)
    # Points between blobs make the ranking non-trivial.
    Z = np.vstack([X[:5], 0.5 * (X[:10] + X[-10:]) + rng.normal(0, 0.1, (10, 30))])
    d = fitted.decision_function(Z)
    pred = fitted.predict(Z)
    for z, row, p, ranked in zip(Z, d, pred, fitted.rank_batch(Z), strict=True):
        assert [lab for lab, _ in ranked] == [fitted.classes_[i] for i in np.argsort(-row)]
        assert ranked[0][0] == p
        single = fitted.rank(z)  # one row: the same numbers up to rounding of the matmul
        assert [lab for lab, _ in single] == [lab for lab, _ in ranked]
        np.testing.assert_allclose([v for _, v in single], [v for _, v in ranked], atol=1e-12)
        scores = [s for _, s in ranked]
        assert scores == sorted(scores, reverse=True)
        assert len(ranked) == 8
    assert fitted.rank(Z[:1]) == fitted.rank(Z[0])
    with pytest.raises(ValueError, match="rank_batch"):
        fitted.rank(Z[:2])


def test_numpy_decision_function_equals_libsvm(data, fitted):
    X, y, _ = data
    reference = fitted.svc_.decision_function(fitted.scaler_.transform(X))
    np.testing.assert_allclose(fitted.decision_function(X), reference, rtol=0, atol=1e-9)
    two = np.isin(y, ["press", "touch"])
    binary = SkillClassifier().fit(X[two], y[two])
    reference = binary.svc_.decision_function(binary.scaler_.transform(X[two]))
    np.testing.assert_allclose(binary.decision_function(X[two]), reference, rtol=0, atol=1e-9)


def test_predict_proba_only_with_probability(data, fitted):
    X, y, _ = data
    assert not hasattr(fitted, "predict_proba")
    with pytest.raises(AttributeError, match="probability=True"):
        fitted.predict_proba(X[:2])
    clf = SkillClassifier(probability=True).fit(X, y)
    proba = clf.predict_proba(X[:5])
    assert proba.shape == (5, 8)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, atol=1e-6)
    assert clf.classes_[np.argmax(proba[0])] == y[0]


def test_unknown_label_error(data):
    X, y, _ = data
    y2 = y.copy()
    y2[3] = "wiggle"
    with pytest.raises(ValueError, match=r"wiggle.*vocabulary.*press_and_slide"):
        SkillClassifier().fit(X, y2)
    # A custom vocabulary accepts its own labels.
    clf = SkillClassifier(labels=("a", "b")).fit(X[:30], ["a"] * 15 + ["b"] * 15)
    assert tuple(clf.classes_) == ("a", "b")
    assert clf.rank(X[0])[0][0] == "a"


def test_wrong_width_and_nan(data, fitted):
    X, y, _ = data
    with pytest.raises(ValueError, match=r"29 features.*trained on 30"):
        fitted.predict(X[:3, :29])
    with pytest.raises(ValueError, match="NaN"):
        fitted.predict(np.full((1, 30), np.nan))
    bad = X.copy()
    bad[7, 4] = np.nan
    with pytest.raises(ValueError, match=r"NaN.*rows \[7\]"):
        SkillClassifier().fit(bad, y)
    with pytest.raises(ValueError, match="samples but y has"):
        SkillClassifier().fit(X, y[:-1])


def test_constant_feature_no_nan(data):
    X, y, _ = data
    Xc = X.copy()
    Xc[:, 5] = 2.5
    clf = SkillClassifier().fit(Xc, y)
    assert np.all(np.isfinite(clf.scaler_.transform(Xc)))
    assert np.all(np.isfinite(clf.decision_function(Xc)))
    assert clf.score(Xc, y) == pytest.approx(1.0)


def test_grid_search_small(data):
    X, y, _ = data
    best, summary = grid_search(X, y, C_grid=(1, 100), gamma_grid=("scale", 0.1), folds=3)
    assert isinstance(best, SkillClassifier)
    assert len(summary.rows) == 4
    assert set(summary.best_params) == {"C", "gamma"}
    assert 0.0 <= summary.best_score <= 1.0
    assert best.score(X, y) == pytest.approx(1.0)
    assert "rank" in summary.to_text()


# -------------------------------------------------------------------- persistence


def test_save_load_round_trip(tmp_path, data, fitted):
    X, _, _ = data
    path = fitted.save(tmp_path / "model.joblib", feature_version=FV, dataset_name="blobs")
    loaded = SkillClassifier.load(path, expected_feature_version=FV)
    np.testing.assert_array_equal(loaded.predict(X), fitted.predict(X))
    np.testing.assert_allclose(loaded.decision_function(X), fitted.decision_function(X))
    info = loaded.model_info_
    assert info["format"] == FORMAT and info["format_version"] == 1
    assert info["feature_version"] == FV
    assert info["labels"] == list(KROCO_LABELS)
    assert info["metadata"]["n_samples"] == 120
    assert info["metadata"]["dataset_name"] == "blobs"
    assert "sklearn_version" in info
    # Atomic write leaves no temporary files behind.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.joblib"]
    # Overwriting works too (os.replace) and still leaves a single file.
    fitted.save(path, feature_version=FV)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.joblib"]


def test_load_refuses_wrong_feature_version(tmp_path, fitted):
    path = fitted.save(tmp_path / "m.joblib", feature_version=FV)
    with pytest.raises(ModelFormatError, match=r"m\.joblib.*expected feature_version 'other'"):
        SkillClassifier.load(path, expected_feature_version="other")
    # None skips the check.
    assert SkillClassifier.load(path, expected_feature_version=None).n_features_in_ == 30


def test_feature_version_looked_up_lazily(tmp_path, fitted, monkeypatch):
    fake = types.ModuleType("fof_framework.recognition.features")
    fake.FEATURE_VERSION = "lazy-7"
    monkeypatch.setitem(sys.modules, "fof_framework.recognition.features", fake)
    path = fitted.save(tmp_path / "m.joblib")
    assert SkillClassifier.read_header(path)["feature_version"] == "lazy-7"
    assert SkillClassifier.load(path).model_info_["feature_version"] == "lazy-7"
    fake.FEATURE_VERSION = "lazy-8"
    with pytest.raises(ModelFormatError, match=r"lazy-8.*lazy-7"):
        SkillClassifier.load(path)


def test_load_refuses_wrong_format_version(tmp_path, fitted):
    path = fitted.save(tmp_path / "m.joblib", feature_version=FV)
    header = SkillClassifier.read_header(path)
    raw = path.read_bytes()
    head_len = len(pickle.dumps(header, protocol=4))
    header["format_version"] = 99
    (tmp_path / "v99.joblib").write_bytes(pickle.dumps(header, protocol=4) + raw[head_len:])
    with pytest.raises(ModelFormatError, match=r"v99\.joblib.*format_version 1, found 99"):
        SkillClassifier.load(tmp_path / "v99.joblib", expected_feature_version=FV)


def test_load_refuses_random_file(tmp_path):
    path = tmp_path / "noise.bin"
    path.write_bytes(np.random.default_rng(0).bytes(500))
    with pytest.raises(ModelFormatError, match=r"noise\.bin.*not a fof-skill-classifier"):
        SkillClassifier.load(path, expected_feature_version=FV)
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    with pytest.raises(ModelFormatError, match=r"notes\.txt"):
        SkillClassifier.load(text, expected_feature_version=FV)


def test_load_refuses_other_joblib_objects(tmp_path, fitted):
    # A joblib file of an arbitrary object: refused from the header, before unpickling it.
    other = tmp_path / "other.joblib"
    joblib.dump(fitted, other)  # a bare estimator (class reference in the first pickle)
    with pytest.raises(ModelFormatError, match=r"other\.joblib.*plain-data header"):
        SkillClassifier.load(other, expected_feature_version=FV)
    plain = tmp_path / "plain.joblib"
    joblib.dump({"format": "something-else", "x": [1, 2]}, plain)
    with pytest.raises(ModelFormatError, match=r"plain\.joblib.*'something-else'"):
        SkillClassifier.load(plain, expected_feature_version=FV)
    arr = tmp_path / "array.joblib"
    joblib.dump(np.arange(4), arr, compress=3)
    with pytest.raises(ModelFormatError, match=r"array\.joblib"):
        SkillClassifier.load(arr, expected_feature_version=FV)


# --------------------------------------------------------------------- evaluation


def test_cross_validate_stratified(data):
    X, y, _ = data
    res = cross_validate(X, y, folds=3)
    assert len(res.fold_accuracies) == 3
    assert res.accuracy_mean == pytest.approx(1.0)
    assert res.confusion.shape == (8, 8)
    assert res.confusion.sum() == len(y)
    assert np.all(res.predictions == y)
    assert res.group_accuracy is None
    json.dumps(res.to_dict())


def test_cross_validate_leave_one_group_out_with_missing_class(data):
    X, y, _ = data
    groups = np.tile(["tool_a", "tool_b", "tool_c"], len(y) // 3)
    # All 'push' samples belong to tool_c: held out, the model has never seen 'push'.
    groups[y == "push"] = "tool_c"
    res = cross_validate(X, y, groups=groups)
    assert set(res.group_accuracy) == {"tool_a", "tool_b", "tool_c"}
    assert len(res.fold_accuracies) == 3
    assert res.group_accuracy["tool_a"] == pytest.approx(1.0)
    assert res.group_accuracy["tool_c"] < 1.0
    k = res.labels.index("push")
    assert res.report.recall[k] == 0.0
    assert ["push"] in res.missing_classes
    assert any("push" in n for n in res.notes)
    assert np.all(res.predictions[y != "push"] == y[y != "push"])


def test_classification_report(tmp_path):
    y_true = ["touch", "touch", "press", "press", "push"]
    y_pred = ["touch", "press", "press", "press", "touch"]
    rep = ClassificationReport.from_predictions(y_true, y_pred)
    assert rep.labels == ("touch", "press", "push")
    assert rep.accuracy == pytest.approx(0.6)
    np.testing.assert_array_equal(rep.confusion, [[1, 1, 0], [0, 2, 0], [1, 0, 0]])
    assert rep.recall[1] == pytest.approx(1.0)
    assert rep.precision[1] == pytest.approx(2 / 3)
    assert list(rep.support) == [2, 2, 1]
    d = rep.to_dict()
    assert json.loads(json.dumps(d)) == d
    assert d["per_class"]["push"] == {"precision": 0.0, "recall": 0.0, "f1": 0.0, "support": 1}
    text = rep.to_text()
    lines = text.splitlines()
    assert lines[0].startswith("class") and "precision" in lines[0]
    assert len({len(line) for line in lines}) == 1  # aligned columns
    assert "press" in text and "accuracy" in lines[-1]
    np.testing.assert_allclose(rep.normalized_confusion().sum(axis=1), 1.0)
    png = rep.plot_confusion(tmp_path / "fig" / "cm.png")
    assert png.exists() and png.stat().st_size > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
