"""SkillClassifier, the estimator (thesis 4.2.4), on synthetic blobs."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from fof_framework.demo.io import KROCO_LABELS
from fof_framework.recognition.classifier import DEFAULT_GAMMA, SkillClassifier, check_features


def test_fit_predict_separable(data, fitted):
    X, y, centers = data
    assert fitted.score(X, y) == pytest.approx(1.0)
    assert list(fitted.predict(centers)) == list(KROCO_LABELS)
    assert tuple(fitted.classes_) == KROCO_LABELS  # Table 4.1 order, not alphabetical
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
        "compress": True,
    }
    c2 = clone(SkillClassifier(C=3.0, labels=("a", "b")))
    assert c2.C == 3.0 and c2.labels == ("a", "b")
    c2.set_params(gamma=0.1)
    assert c2.gamma == 0.1


def test_learned_attributes_only_after_fit(data):
    X, y, _ = data
    clf = SkillClassifier()
    assert not [k for k in vars(clf) if k.endswith("_")]
    with pytest.raises(NotFittedError, match="not fitted"):
        clf.predict(X[:2])
    with pytest.raises(NotFittedError):
        clf.rank(X[0])
    clf.fit(X, y)
    assert {"classes_", "n_features_in_", "scaler_", "svc_", "training_info_"} <= set(vars(clf))


def test_predict_does_not_change_the_estimator(data, fitted):
    X, _, _ = data
    before = pickle.dumps(fitted)
    state = dict(vars(fitted))
    fitted.predict(X[:3])
    fitted.rank(X[0])
    fitted.decision_function(X)
    assert vars(fitted).keys() == state.keys()
    assert all(vars(fitted)[k] is v for k, v in state.items())
    assert pickle.dumps(fitted) == before


@pytest.mark.parametrize(
    ("y_of", "dtype_kind"),
    [
        (lambda cid: cid, "i"),  # integer class ids stay integers
        (lambda cid: np.array(KROCO_LABELS)[cid], "U"),  # a str array stays a str array
        (lambda cid: np.array(KROCO_LABELS, dtype=object)[cid], "O"),
    ],
)
def test_labels_keep_their_type(data, y_of, dtype_kind):
    X, _, _ = data
    cid = np.repeat(np.arange(8), 15)
    y = y_of(cid)
    clf = SkillClassifier().fit(X, y)
    pred = clf.predict(X)
    assert pred.dtype.kind == clf.classes_.dtype.kind == dtype_kind
    np.testing.assert_array_equal(pred, y)
    assert clf.rank(X[0])[0][0] == y[0]
    assert type(clf.rank(X[0])[0][0]) is type(y.tolist()[0])  # Python values, not numpy


def test_class_order_follows_the_vocabulary(data):
    X, _, _ = data
    y = np.repeat(np.array(["zeta", "alpha", "push", "touch"], dtype=object), 30)
    clf = SkillClassifier().fit(X, y)
    # KROCO skills in Table 4.1 order first, any other labels sorted after them.
    assert clf.classes_.tolist() == ["touch", "push", "alpha", "zeta"]
    named = SkillClassifier(labels=("zeta", "touch", "alpha", "push")).fit(X, y)
    assert named.classes_.tolist() == ["zeta", "touch", "alpha", "push"]
    np.testing.assert_array_equal(clf.predict(X), named.predict(X))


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
    reference = fitted.svc_.decision_function(fitted.normalize(X))
    np.testing.assert_allclose(fitted.decision_function(X), reference, rtol=0, atol=1e-9)
    # The short input path (float ndarray) and the validated one (lists) agree exactly.
    np.testing.assert_array_equal(
        fitted.decision_function(X[:4].tolist()), fitted.decision_function(X[:4])
    )
    two = np.isin(y, ["press", "touch"])
    binary = SkillClassifier().fit(X[two], y[two])
    reference = binary.svc_.decision_function(binary.normalize(X[two]))
    np.testing.assert_allclose(binary.decision_function(X[two]), reference, rtol=0, atol=1e-9)
    assert binary.decision_scores(X[two]).shape == (two.sum(), 2)


def test_pickle_rebuilds_the_decision_tables(data, fitted):
    X, _, _ = data
    state = fitted.__getstate__()
    assert "_tables" not in state  # derived from svc_, not stored in model files
    again = pickle.loads(pickle.dumps(fitted))
    np.testing.assert_array_equal(again.decision_function(X), fitted.decision_function(X))
    # A model pickled before the tables existed (it may carry the old per-call cache).
    old = SkillClassifier.__new__(SkillClassifier)
    old.__setstate__({**state, "_ovo_cache": ("svc", ())})
    assert "_ovo_cache" not in vars(old)
    np.testing.assert_array_equal(old.decision_function(X), fitted.decision_function(X))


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
        SkillClassifier(labels=KROCO_LABELS).fit(X, y2)
    assert "wiggle" in SkillClassifier().fit(X, y2).classes_  # no vocabulary: any label
    # A custom vocabulary accepts its own labels.
    clf = SkillClassifier(labels=("a", "b")).fit(X[:30], ["a"] * 15 + ["b"] * 15)
    assert tuple(clf.classes_) == ("a", "b")
    assert clf.rank(X[0])[0][0] == "a"


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"C": 0.0}, "C must be a finite number > 0"),
        ({"C": "big"}, "C must be"),
        ({"gamma": -1.0}, "gamma must be 'scale', 'auto' or a number > 0"),
        ({"gamma": "wide"}, "gamma must be"),
        ({"probability": "yes"}, "probability must be True or False"),
        ({"labels": "press"}, "sequence of labels"),
        ({"labels": ("press", "press")}, "duplicates"),
    ],
)
def test_parameters_validated_in_fit(data, params, message):
    X, y, _ = data
    clf = SkillClassifier(**params)  # storing never fails (clone / set_params)
    with pytest.raises(ValueError, match=message):
        clf.fit(X, y)


def test_wrong_width_and_nan(data, fitted):
    X, y, _ = data
    with pytest.raises(ValueError, match=r"X has 29 features, but SkillClassifier is expecting 30"):
        fitted.predict(X[:3, :29])
    with pytest.raises(ValueError, match="Reshape your data"):
        fitted.predict(X[0])  # one vector: rank() takes it, predict() wants a matrix
    with pytest.raises(ValueError, match="NaN"):
        fitted.predict(np.full((1, 30), np.nan))
    bad = X.copy()
    bad[7, 4] = np.nan
    with pytest.raises(ValueError, match=r"NaN.*rows \[7\]"):
        SkillClassifier().fit(bad, y)
    with pytest.raises(ValueError, match="inconsistent numbers of samples"):
        SkillClassifier().fit(X, y[:-1])
    with pytest.raises(ValueError, match="only one class"):
        SkillClassifier().fit(X[:15], y[:15])
    with pytest.raises(ValueError, match=r"2-D feature matrix.*reshape"):
        check_features(X[0])


def test_constant_feature_no_nan(data):
    X, y, _ = data
    Xc = X.copy()
    Xc[:, 5] = 2.5
    clf = SkillClassifier().fit(Xc, y)
    assert np.all(np.isfinite(clf.scaler_.transform(Xc)))
    assert np.all(np.isfinite(clf.decision_function(Xc)))
    assert clf.score(Xc, y) == pytest.approx(1.0)


def test_compression_is_a_signed_log_of_the_median_magnitude():
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.lognormal(0.0, 2.0, 40), -rng.lognormal(1.0, 1.0, 40), np.zeros(40)])
    y = np.repeat(["press", "touch"], 20)
    clf = SkillClassifier().fit(X, y)
    scale = clf.compress_scale_
    np.testing.assert_allclose(scale[:2], np.median(np.abs(X[:, :2]), axis=0))
    assert scale[2] == 1.0  # an all-zero feature keeps a unit scale
    compressed = np.sign(X) * np.log1p(np.abs(X) / scale)
    np.testing.assert_allclose(clf.normalize(X), clf.scaler_.transform(compressed))
    plain = SkillClassifier(compress=False).fit(X, y)
    assert plain.compress_scale_ is None
    np.testing.assert_allclose(plain.normalize(X), plain.scaler_.transform(X))
    with pytest.raises(ValueError, match="compress must be True or False"):
        SkillClassifier(compress="yes").fit(X, y)


def test_a_model_pickled_before_the_compression_loads_as_plain_min_max(data):
    X, y, _ = data
    clf = SkillClassifier(compress=False).fit(X, y)
    state = clf.__getstate__()
    del state["compress"], state["compress_scale_"]  # what an older model file holds
    old = SkillClassifier.__new__(SkillClassifier)
    old.__setstate__(state)
    assert old.compress is False and old.get_params()["compress"] is False
    np.testing.assert_array_equal(old.predict(X), clf.predict(X))
