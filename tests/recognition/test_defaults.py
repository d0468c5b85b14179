"""The shipped feature set and the default model trained from it."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.io import KROCO_LABELS
from fof_framework.recognition import defaults
from fof_framework.recognition.defaults import default_classifier, load_features, save_features
from fof_framework.recognition.features import FEATURE_NAMES, FEATURE_VERSION


def test_shipped_features_match_this_version_and_cover_every_skill():
    shipped = load_features()
    assert shipped.feature_version == FEATURE_VERSION
    assert shipped.X.shape[1] == len(FEATURE_NAMES) and len(shipped.X) >= 300
    assert set(shipped.y) == set(KROCO_LABELS)
    assert len(set(shipped.tools)) >= 3 and len(set(shipped.environments)) >= 8
    clf = default_classifier()
    assert np.mean(clf.predict(shipped.X) == shipped.y) > 0.9  # training fit


def test_round_trip_and_refusals(tmp_path, monkeypatch):
    x = np.random.default_rng(0).normal(size=(4, 30))
    path = save_features(
        tmp_path / "f.npz", x, ["press"] * 4, ["bar"] * 4, ["table"] * 4, source="test"
    )
    back = load_features(path)
    np.testing.assert_array_equal(back.X, x)
    assert list(back.y) == ["press"] * 4 and back.source == "test"
    monkeypatch.setattr(defaults, "FEATURE_VERSION", "table4.1-v999")
    with pytest.raises(ValueError, match="regenerate it"):
        load_features(path)
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match=r"junk\.npz: not a feature set"):
        load_features(tmp_path / "junk.npz")


def test_families_and_provenance_round_trip(tmp_path):
    x = np.zeros((2, 30))
    path = save_features(
        tmp_path / "f.npz",
        x,
        ["press", "touch"],
        ["bar", "bar"],
        ["table", "table"],
        source="test",
        families=["press:slow", ""],
        provenance={"data": "set.h5", "seed": {"0": 2}},
    )
    back = load_features(path)
    assert list(back.families) == ["press:slow", ""]
    assert back.provenance == {"data": "set.h5", "seed": {"0": 2}}
    with pytest.raises(ValueError, match="families has 1 entries"):
        save_features(
            tmp_path / "g.npz", x, ["a", "b"], ["t"] * 2, ["e"] * 2, source="", families=[""]
        )
    old = save_features(tmp_path / "old.npz", x, ["a", "b"], ["t"] * 2, ["e"] * 2, source="")
    assert list(load_features(old).families) == ["", ""] and load_features(old).provenance == {}
