"""Model files of the skill classifier: atomic save, header checks before unpickling."""

from __future__ import annotations

import pickle
import sys
import types

import joblib
import numpy as np
import pytest

from fof_framework.demo.io import KROCO_LABELS
from fof_framework.recognition.classifier import SkillClassifier
from fof_framework.recognition.model_file import (
    FORMAT,
    ModelFormatError,
    load_model,
    read_header,
    save_model,
)

FV = "test-features-1"


def test_save_load_round_trip(tmp_path, data, fitted):
    X, _, _ = data
    path = save_model(fitted, tmp_path / "model.joblib", feature_version=FV, dataset_name="blobs")
    loaded = load_model(path, expected_feature_version=FV)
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
    save_model(fitted, path, feature_version=FV)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.joblib"]


def test_load_refuses_wrong_feature_version(tmp_path, fitted):
    path = save_model(fitted, tmp_path / "m.joblib", feature_version=FV)
    with pytest.raises(ModelFormatError, match=r"m\.joblib.*expected feature_version 'other'"):
        load_model(path, expected_feature_version="other")
    # None skips the check.
    assert load_model(path, expected_feature_version=None).n_features_in_ == 30


def test_feature_version_looked_up_lazily(tmp_path, fitted, monkeypatch):
    fake = types.ModuleType("fof_framework.recognition.features")
    fake.FEATURE_VERSION = "lazy-7"
    monkeypatch.setitem(sys.modules, "fof_framework.recognition.features", fake)
    path = save_model(fitted, tmp_path / "m.joblib")
    assert read_header(path)["feature_version"] == "lazy-7"
    assert load_model(path).model_info_["feature_version"] == "lazy-7"
    fake.FEATURE_VERSION = "lazy-8"
    with pytest.raises(ModelFormatError, match=r"lazy-8.*lazy-7"):
        load_model(path)


def test_load_refuses_wrong_format_version(tmp_path, fitted):
    path = save_model(fitted, tmp_path / "m.joblib", feature_version=FV)
    header = read_header(path)
    raw = path.read_bytes()
    head_len = len(pickle.dumps(header, protocol=4))
    header["format_version"] = 99
    (tmp_path / "v99.joblib").write_bytes(pickle.dumps(header, protocol=4) + raw[head_len:])
    with pytest.raises(ModelFormatError, match=r"v99\.joblib.*format_version 1, found 99"):
        load_model(tmp_path / "v99.joblib", expected_feature_version=FV)


def test_load_refuses_random_file(tmp_path):
    path = tmp_path / "noise.bin"
    path.write_bytes(np.random.default_rng(0).bytes(500))
    with pytest.raises(ModelFormatError, match=r"noise\.bin.*not a fof-skill-classifier"):
        load_model(path, expected_feature_version=FV)
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    with pytest.raises(ModelFormatError, match=r"notes\.txt"):
        load_model(text, expected_feature_version=FV)


def test_load_refuses_other_joblib_objects(tmp_path, fitted):
    # A joblib file of an arbitrary object: refused from the header, before unpickling it.
    other = tmp_path / "other.joblib"
    joblib.dump(fitted, other)  # a bare estimator (class reference in the first pickle)
    with pytest.raises(ModelFormatError, match=r"other\.joblib.*plain-data header"):
        load_model(other, expected_feature_version=FV)
    plain = tmp_path / "plain.joblib"
    joblib.dump({"format": "something-else", "x": [1, 2]}, plain)
    with pytest.raises(ModelFormatError, match=r"plain\.joblib.*'something-else'"):
        load_model(plain, expected_feature_version=FV)
    arr = tmp_path / "array.joblib"
    joblib.dump(np.arange(4), arr, compress=3)
    with pytest.raises(ModelFormatError, match=r"array\.joblib"):
        load_model(arr, expected_feature_version=FV)


def test_save_refuses_an_unfitted_classifier(tmp_path):
    from sklearn.exceptions import NotFittedError

    with pytest.raises(NotFittedError):
        save_model(SkillClassifier(), tmp_path / "m.joblib", feature_version=FV)
    assert not list(tmp_path.iterdir())


def test_integer_labelled_model_round_trip(tmp_path, data):
    X, _, _ = data
    y = np.repeat(np.arange(8), 15)
    clf = SkillClassifier().fit(X, y)
    path = save_model(clf, tmp_path / "ints.joblib", feature_version=FV)
    assert read_header(path)["labels"] == list(range(8))
    back = load_model(path, expected_feature_version=FV)
    assert back.predict(X).dtype.kind == "i"
    np.testing.assert_array_equal(back.predict(X), y)


def test_only_models_written_or_trusted_here_are_unpickled(tmp_path, fitted, monkeypatch):
    from fof_framework.recognition.model_file import (
        UntrustedModelError,
        is_trusted,
        trust_model,
        trust_store_path,
    )

    monkeypatch.setenv("FOF_TRUST_STORE", str(tmp_path / "store.json"))
    path = save_model(fitted, tmp_path / "mine.joblib", feature_version=FV)
    assert is_trusted(path) and trust_store_path() == tmp_path / "store.json"
    # a model file from elsewhere: same layout, other bytes (another user's training)
    foreign = tmp_path / "foreign.joblib"
    foreign.write_bytes(path.read_bytes() + b"\0")
    unpickled = []
    monkeypatch.setattr("joblib.load", lambda *a, **k: unpickled.append(a))
    with pytest.raises(UntrustedModelError, match=r"foreign.joblib: not a model this user"):
        load_model(foreign, expected_feature_version=FV)
    assert unpickled == []  # refused before anything was unpickled
    monkeypatch.undo()
    monkeypatch.setenv("FOF_TRUST_STORE", str(tmp_path / "store.json"))
    assert load_model(foreign, expected_feature_version=FV, trust=True).n_features_in_ == 30
    assert load_model(foreign, expected_feature_version=FV)  # trusted from now on
    # a trusted file that changes is a new file
    path.write_bytes(path.read_bytes() + b"\0\0")
    with pytest.raises(UntrustedModelError):
        load_model(path, expected_feature_version=FV)
    assert trust_model(path) and load_model(path, expected_feature_version=FV) is not None
