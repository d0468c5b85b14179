"""Long-term memory of accepted/corrected samples and retraining (thesis 4.2.5)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fof_framework.demo.io import KROCO_LABELS
from fof_framework.recognition.classifier import SkillClassifier
from fof_framework.recognition.features import FEATURE_NAMES
from fof_framework.recognition.memory import (
    LongTermMemory,
    MemoryFormatError,
    Provenance,
    retrain,
)

FV = "test-features-1"
N = len(FEATURE_NAMES)


def blobs(n_per_class: int = 12, seed: int = 0):
    rng = np.random.default_rng(seed)
    centers = rng.normal(0.0, 5.0, size=(len(KROCO_LABELS), N))
    X = np.vstack([c + rng.normal(0.0, 0.5, (n_per_class, N)) for c in centers])
    y = np.repeat(np.array(KROCO_LABELS, dtype=object), n_per_class)
    return X, y, centers


def test_add_accept_correct_persist_reload(tmp_path):
    path = tmp_path / "ltm" / "memory.json"
    mem = LongTermMemory(path, feature_version=FV)
    assert len(mem) == 0 and not path.exists()
    assert mem.X.shape == (0, N)
    z = np.arange(N, dtype=float) / 7.0
    r1 = mem.accept(
        z,
        "press",
        provenance={
            "source": "demo.h5",
            "demo_index": 2,
            "segment_start": 10,
            "segment_end": 90,
            "user": "anna",
        },
    )
    assert r1.accepted and r1.final == "press" and r1.predicted == "press"
    assert r1.provenance.extra == {"user": "anna"}
    r2 = mem.correct(
        z + 1, "press", "press_and_slide", provenance=Provenance(source="demo.h5", demo_index=3)
    )
    assert not r2.accepted and r2.final == "press_and_slide"
    mem.add(z + 2, None, "push")
    assert len(mem) == 3
    assert mem.counts()["press"] == 1 and mem.counts()["touch"] == 0
    assert list(mem.counts()) == list(KROCO_LABELS)
    assert mem.n_corrected() == 2  # the un-suggested 'push' counts as not accepted
    # Persisted atomically: only the memory file, no temporaries.
    assert sorted(p.name for p in path.parent.iterdir()) == ["memory.json"]
    doc = json.loads(path.read_text())
    assert doc["format"] == "fof-long-term-memory" and doc["feature_version"] == FV

    again = LongTermMemory(path, feature_version=FV)
    assert len(again) == 3
    np.testing.assert_array_equal(again.X, mem.X)  # exact float round trip
    assert list(again.y) == ["press", "press_and_slide", "push"]
    rec = again.records[0]
    assert rec.provenance.source == "demo.h5" and rec.provenance.segment_end == 90
    assert rec.provenance.timestamp.endswith("Z")
    assert rec.feature_version == FV


def test_two_sessions_on_one_memory_never_lose_a_sample(tmp_path):
    from fof_framework.files import OutputChangedError

    path = tmp_path / "memory.json"
    first = LongTermMemory(path, feature_version=FV)
    second = LongTermMemory(path, feature_version=FV)  # opened before first saved
    first.accept(np.zeros(N), "press")
    with pytest.raises(OutputChangedError, match="while this command ran"):
        second.accept(np.ones(N), "push")
    assert len(LongTermMemory(path, feature_version=FV)) == 1  # first's sample is kept
    first.accept(np.ones(N), "touch")  # the same session goes on saving
    assert len(LongTermMemory(path, feature_version=FV)) == 2


def test_correct_label_must_be_in_vocabulary(tmp_path):
    mem = LongTermMemory(tmp_path / "m.json", feature_version=FV)
    with pytest.raises(ValueError, match=r"'wobble'.*vocabulary.*'touch'"):
        mem.correct(np.zeros(N), "touch", "wobble")
    with pytest.raises(ValueError, match="'nope'"):
        mem.accept(np.zeros(N), "nope")
    assert len(mem) == 0 and not (tmp_path / "m.json").exists()


def test_wrong_width_nan_and_feature_version(tmp_path):
    path = tmp_path / "m.json"
    mem = LongTermMemory(path, feature_version=FV)
    with pytest.raises(ValueError, match=rf"shape \(29,\).*\({N},\)"):
        mem.accept(np.zeros(29), "touch")
    with pytest.raises(ValueError, match="NaN"):
        mem.accept(np.full(N, np.nan), "touch")
    with pytest.raises(ValueError, match="feature version 'v0'"):
        mem.accept(np.zeros(N), "touch", feature_version="v0")
    mem.accept(np.zeros(N), "touch", feature_version=FV)
    # Opening the file expecting another feature version is refused.
    with pytest.raises(MemoryFormatError, match=r"m\.json.*feature_version 'v2'.*found"):
        LongTermMemory(path, feature_version="v2")


def test_corrupt_file_error_leaves_file_untouched(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{"format": "fof-long-term-memory", "records": [')
    before = path.read_bytes()
    with pytest.raises(MemoryFormatError, match=r"broken\.json.*cannot read"):
        LongTermMemory(path, feature_version=FV)
    assert path.read_bytes() == before
    other = tmp_path / "other.json"
    other.write_text('{"hello": 1}')
    with pytest.raises(MemoryFormatError, match=r"other\.json.*expected format"):
        LongTermMemory(other, feature_version=FV)
    binary = tmp_path / "bin.json"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(MemoryFormatError, match=r"bin\.json"):
        LongTermMemory(binary, feature_version=FV)


def test_retrain_uses_memory_samples(tmp_path):
    X, y, centers = blobs()
    rng = np.random.default_rng(5)
    # A region the base data knows as 'touch' that users keep correcting to 'push'.
    region = centers[0] + np.array([3.0] + [0.0] * (N - 1))
    Z = region + rng.normal(0.0, 0.3, (20, N))
    mem = LongTermMemory(tmp_path / "m.json", feature_version=FV, autosave=False)
    base = retrain(X, y, mem)  # empty memory = base data only
    assert set(base.predict(Z)) == {"touch"}
    for z, p in zip(Z, base.predict(Z), strict=True):
        mem.correct(z, p, "push", provenance={"source": "session-1"})
    mem.save()
    new = retrain(X, y, LongTermMemory(tmp_path / "m.json", feature_version=FV), C=100.0)
    probe = region + rng.normal(0.0, 0.3, (10, N))
    assert np.mean(new.predict(probe) == "push") >= 0.9
    # Elsewhere the base behaviour is kept.
    np.testing.assert_array_equal(new.predict(centers[1:]), np.array(KROCO_LABELS[1:]))
    assert new.training_info_["n_samples"] == len(y) + 20
    with pytest.raises(ValueError, match="base_X has shape"):
        retrain(X[:, :10], y, mem)


def test_corrections_weigh_more_than_base_samples(tmp_path):
    """One or two corrections inside a region the base data holds (thesis 4.2.5): with
    the default memory weight they win there, with equal weight the base data does."""
    X, y, centers = blobs()
    region = centers[0] + np.array([0.6] + [0.0] * (N - 1))  # among the 'touch' samples
    mem = LongTermMemory(tmp_path / "m.json", feature_version=FV, autosave=False)
    for _ in range(2):
        mem.correct(region, "touch", "push", provenance={"source": "session-2"})
    equal = retrain(X, y, mem, memory_weight=1.0)
    heavy = retrain(X, y, mem, memory_weight=30.0)
    assert equal.predict(region[None])[0] == "touch"
    assert heavy.predict(region[None])[0] == "push"
    np.testing.assert_array_equal(heavy.predict(centers[1:]), np.array(KROCO_LABELS[1:]))
    with pytest.raises(ValueError, match="memory_weight"):
        retrain(X, y, mem, memory_weight=0.0)
    with pytest.raises(ValueError, match="sample_weight must be"):
        SkillClassifier().fit(X, y, sample_weight=np.ones(3))
