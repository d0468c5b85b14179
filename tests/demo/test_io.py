"""Demonstration files: KROCO, sequence and CSV round trips and malformed files."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fof_framework.demo import Demonstration, DemonstrationError
from fof_framework.demo.io import (
    KROCO_LABELS,
    SEQUENCE_LABELS,
    detect_format,
    read_csv,
    read_demonstrations,
    read_kroco,
    read_sequence,
    recording_labels,
    write_csv,
    write_kroco,
    write_sequence,
)
from fof_framework.execution.recording import write_sequence_file

from .helpers import samples


@st.composite
def demonstrations(draw) -> np.ndarray:
    n = draw(st.integers(2, 40))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    data = np.empty((n, 15))
    data[:, 0:3] = rng.uniform(-1, 1, (n, 3))
    q = rng.normal(size=(n, 4))
    data[:, 3:7] = q / np.linalg.norm(q, axis=1, keepdims=True)
    data[:, 7:13] = rng.normal(scale=10, size=(n, 6))
    data[:, 13] = rng.uniform(0, 1, n)
    data[:, 14] = rng.choice([-1.0, 0.0, 1.0], n)
    return data


def _same(a: Demonstration, b: Demonstration) -> None:
    assert len(a) == len(b)
    np.testing.assert_allclose(a.data, b.data, rtol=1e-12, atol=1e-12)


SETTINGS = settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


@SETTINGS
@given(
    data=demonstrations(),
    cls=st.integers(0, 7),
    gripper=st.sampled_from(["kroco", "fof"]),
    sign=st.sampled_from([1, -1]),
)
def test_kroco_round_trip(tmp_path: Path, data, cls, gripper, sign) -> None:
    demo = Demonstration(
        data, label=KROCO_LABELS[cls], tool="bar", environment="box", attributes={"hash": "abc"}
    )
    path = tmp_path / "k.h5"
    write_kroco(path, [demo, demo], gripper=gripper, wrench_sign=sign)
    back = read_kroco(path, gripper=gripper, wrench_sign=sign)
    assert len(back) == 2
    _same(back[1], demo)
    assert back[0].label == KROCO_LABELS[cls]
    assert back[0].tool == "bar" and back[0].environment == "box"
    assert back[0].attributes["hash"] == "abc"
    assert back[0].name.endswith(":/data/0")


def test_kroco_keeps_segments_and_attributes_for_fof(tmp_path: Path) -> None:
    from fof_framework.demo.model import Segment

    n = 60
    from .helpers import samples

    segments = [Segment(0, 20, "approach"), Segment(20, 45, "press"), Segment(45, n, "retreat")]
    demo = Demonstration(
        samples(n),
        label="press",
        segments=segments,
        attributes={"force": 12.5, "normal": [0.0, 0.0, 1.0], "hash": "h"},
    )
    path = tmp_path / "k.h5"
    write_kroco(path, [demo])
    (back,) = read_kroco(path)
    assert [(s.start, s.end, s.label) for s in back.segments] == [
        (0, 20, "approach"),
        (20, 45, "press"),
        (45, n, "retreat"),
    ]
    assert back.attributes["force"] == 12.5 and back.attributes["normal"] == [0.0, 0.0, 1.0]


@SETTINGS
@given(data=demonstrations(), seed=st.integers(0, 1000))
def test_sequence_round_trip(tmp_path: Path, data, seed) -> None:
    rng = np.random.default_rng(seed)
    labels = [SEQUENCE_LABELS[i] for i in rng.integers(0, len(SEQUENCE_LABELS), len(data))]
    demo = Demonstration(data, labels=labels, attributes={"task": "demo_task"})
    path = tmp_path / "s.h5"
    write_sequence(path, [demo])
    (back,) = read_sequence(path, vocabulary=SEQUENCE_LABELS)
    _same(back, demo)
    assert back.labels == tuple(labels)
    assert back.attributes["task"] == "demo_task"


@SETTINGS
@given(data=demonstrations(), labelled=st.booleans(), times=st.booleans())
def test_csv_round_trip(tmp_path: Path, data, labelled, times) -> None:
    labels = ["press"] * len(data) if labelled else None
    demo = Demonstration(data, labels=labels)
    path = tmp_path / "d.csv"
    write_csv(path, demo, times=times)
    back = read_csv(path)
    _same(back, demo)
    assert back.labels == demo.labels


def test_kroco_raw_layout_and_gripper_conventions(tmp_path: Path) -> None:
    """A KROCO file as published: gripper 0 open … 1 closed; reading it either way."""
    data = samples(30)  # fof convention: g from 1 (open) to 0 (closed)
    raw = data.copy()
    raw[:, 13] = 1.0 - raw[:, 13]
    path = tmp_path / "kroco.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset(
            "labels", data=np.array(KROCO_LABELS, dtype=object), dtype=h5py.string_dtype()
        )
        ds = f.create_dataset("data/0", data=raw)
        ds.attrs.update(
            {
                "label": 3,
                "label_string": "contour",
                "tool": "cone",
                "environment": "wood form",
                "hash": "f00",
            }
        )
    (demo,) = read_kroco(path)  # default: KROCO gripper convention
    np.testing.assert_allclose(demo.gripper, data[:, 13])
    assert demo.label == "contour" and demo.tool == "cone"
    (as_fof,) = read_kroco(path, gripper="fof")
    np.testing.assert_allclose(as_fof.gripper, raw[:, 13])
    (flipped,) = read_kroco(path, wrench_sign=-1)
    np.testing.assert_allclose(flipped.force, -data[:, 7:10])
    np.testing.assert_allclose(flipped.torque, -data[:, 10:13])
    # written with the fof convention, read back with the kroco one: gripper mirrored
    other = tmp_path / "fof.h5"
    write_kroco(other, [demo], gripper="fof")
    (mirrored,) = read_kroco(other, gripper="kroco")
    np.testing.assert_allclose(mirrored.gripper, 1.0 - demo.gripper)
    (right,) = read_kroco(other, gripper="fof")
    np.testing.assert_allclose(right.gripper, demo.gripper)
    with pytest.raises(ValueError, match="gripper convention"):
        read_kroco(path, gripper="open")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="wrench_sign"):
        read_kroco(path, wrench_sign=0)


def test_reads_fof_run_recording(tmp_path: Path) -> None:
    data = samples(40)
    labels = ["pick"] * 20 + ["press_and_slide"] * 20
    path = tmp_path / "rec.h5"
    write_sequence_file(path, list(data), labels, "vw:task")
    assert detect_format(path) == "sequence"
    (demo,) = read_demonstrations(path)
    np.testing.assert_allclose(demo.data, data)
    assert demo.attributes["task"] == "vw:task"
    assert [s.label for s in demo.segments] == ["pick", "press_and_slide"]
    with pytest.raises(DemonstrationError, match=r"press_and_slide.*not in the vocabulary"):
        read_sequence(path, vocabulary=SEQUENCE_LABELS)
    assert read_sequence(path, vocabulary=None)[0].labels == tuple(labels)


def test_consecutive_steps_of_one_skill_stay_two_segments(tmp_path: Path) -> None:
    data = samples(60)
    labels = ["move"] * 10 + ["press"] * 50
    steps = [-1] * 10 + [0] * 20 + [1] * 30
    path = tmp_path / "rec.h5"
    write_sequence_file(path, list(data), labels, "vw:stamping", steps)
    (demo,) = read_demonstrations(path)
    assert [(s.start, s.end, s.label) for s in demo.segments] == [
        (0, 10, "move"),
        (10, 30, "press"),
        (30, 60, "press"),
    ]
    # what a copy or a resampled copy keeps
    assert demo.replace(name="x").segments == demo.segments
    assert [s.label for s in demo.resample(25.0).segments] == ["move", "press", "press"]
    # files whose labels say it all carry no segment attributes
    plain = tmp_path / "plain.h5"
    write_sequence_file(plain, list(data), labels, "vw:task", [0] * 10 + [1] * 50)
    import h5py

    with h5py.File(plain) as handle:
        assert "segment_starts" not in handle["demos/0"].attrs
    with h5py.File(path) as handle:
        assert list(handle["demos/0"].attrs["segment_ends"]) == [10, 30, 60]


def test_writers_reject_bad_labels(tmp_path: Path) -> None:
    with pytest.raises(DemonstrationError, match="not a KROCO class"):
        write_kroco(tmp_path / "k.h5", [Demonstration(samples(5), label="dance")])
    with pytest.raises(DemonstrationError, match="label for every sample"):
        write_sequence(tmp_path / "s.h5", [Demonstration(samples(5))])
    with pytest.raises(DemonstrationError, match="not in the vocabulary"):
        write_sequence(tmp_path / "s.h5", [Demonstration(samples(5), label="dance")])
    assert not list(tmp_path.iterdir())


def test_atomic_write_leaves_old_file(tmp_path: Path, monkeypatch) -> None:
    path = tmp_path / "s.h5"
    write_sequence(path, [Demonstration(samples(5), label="move")])
    before = path.read_bytes()

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(h5py.Group, "create_dataset", boom)
    with pytest.raises(RuntimeError):
        write_sequence(path, [Demonstration(samples(7), label="move")])
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["s.h5"]


def test_resampled_on_write(tmp_path: Path) -> None:
    demo = Demonstration(samples(100, rate=100.0), sample_rate=100.0, label="press")
    write_kroco(tmp_path / "k.h5", [demo])
    assert len(read_kroco(tmp_path / "k.h5")[0]) == 50


def _h5(path: Path, build) -> Path:
    with h5py.File(path, "w") as f:
        build(f)
    return path


@pytest.mark.parametrize(
    ("build", "reader", "match"),
    [
        (lambda f: f.create_group("other"), read_kroco, "missing group /data"),
        (
            lambda f: f.create_dataset("data/0", data=np.zeros((4, 14))),
            read_kroco,
            r"/data/0: dataset has shape \(4, 14\)",
        ),
        (lambda f: f.create_group("data/0"), read_kroco, "missing dataset /data/0/data"),
        (
            lambda f: f.create_dataset("data/0", data=samples(4)).attrs.update({"label": 9}),
            read_kroco,
            "class id 9",
        ),
        (lambda f: f.create_group("data"), read_sequence, "missing group /demos"),
        (lambda f: f.create_group("demos/0"), read_sequence, "missing dataset /demos/0/data"),
        (lambda f: f.create_dataset("demos/0", data=samples(4)), read_sequence, "expected a group"),
        (
            lambda f: f.create_dataset("demos/0/data", data=np.zeros(15)),
            read_sequence,
            r"/demos/0/data: dataset has shape \(15,\)",
        ),
        (
            lambda f: (
                f.create_dataset("demos/0/data", data=samples(4)),
                f.create_dataset("demos/0/labels", data=["move"] * 3),
            ),
            read_sequence,
            "/demos/0/labels: 3 labels for 4 samples",
        ),
    ],
)
def test_malformed_hdf5(tmp_path: Path, build, reader, match) -> None:
    path = _h5(tmp_path / "bad.h5", build)
    with pytest.raises(DemonstrationError, match=match) as info:
        reader(path)
    assert str(path) in str(info.value)


def test_invalid_samples_in_file_name_the_path(tmp_path: Path) -> None:
    bad = samples(4)
    bad[2, 14] = 3.0
    path = _h5(tmp_path / "bad.h5", lambda f: f.create_dataset("data/5", data=bad))
    with pytest.raises(DemonstrationError, match=r"bad.h5:/data/5.*grasp status"):
        read_kroco(path)


def test_not_hdf5_and_missing(tmp_path: Path) -> None:
    (tmp_path / "x.h5").write_text("hello")
    with pytest.raises(DemonstrationError, match="not a readable HDF5"):
        read_demonstrations(tmp_path / "x.h5")
    with pytest.raises(DemonstrationError, match="no such file"):
        read_demonstrations(tmp_path / "missing.h5")
    with pytest.raises(DemonstrationError, match="no such file"):
        read_csv(tmp_path / "missing.csv")
    _h5(tmp_path / "e.h5", lambda f: f.create_group("nothing"))
    with pytest.raises(DemonstrationError, match="neither a sequence file"):
        detect_format(tmp_path / "e.h5")


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "empty file"),
        ("p_x,p_y\n1,2\n", "lacks column"),
        ("p_x,p_y,p_z,q_x,q_y,q_z,q_w,f_x,f_y,f_z,tau_x,tau_y,tau_z,g,h,zzz\n", "zzz"),
        (
            "p_x,p_y,p_z,q_x,q_y,q_z,q_w,f_x,f_y,f_z,tau_x,tau_y,tau_z,g,h\n"
            "0,0,0,0,0,0,1,0,0,0,0,0,0,1,-1\n0,0,0,0,0,0,1,0,0,0,0,0,0,1\n",
            "line 3 has 14",
        ),
        (
            "p_x,p_y,p_z,q_x,q_y,q_z,q_w,f_x,f_y,f_z,tau_x,tau_y,tau_z,g,h\n"
            "0,0,0,0,0,0,1,0,0,0,0,0,0,1,-1\n0,0,0,0,0,0,1,x,0,0,0,0,0,1,-1\n",
            "line 3 column f_x",
        ),
        (
            "t,p_x,p_y,p_z,q_x,q_y,q_z,q_w,f_x,f_y,f_z,tau_x,tau_y,tau_z,g,h\n"
            "0.1,0,0,0,0,0,0,1,0,0,0,0,0,0,1,-1\n0.0,0,0,0,0,0,0,1,0,0,0,0,0,0,1,-1\n",
            "not strictly increasing",
        ),
    ],
)
def test_malformed_csv(tmp_path: Path, text: str, match: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(DemonstrationError, match=match) as info:
        read_csv(path)
    assert "bad.csv" in str(info.value)


def test_csv_with_other_rate_timestamps(tmp_path: Path) -> None:
    demo = Demonstration(samples(200, rate=100.0), sample_rate=100.0, label="press")
    path = tmp_path / "d.csv"
    write_csv(path, demo)
    back = read_csv(path)
    assert len(back) == 100 and back.sample_rate == 50.0
    assert back.labels == ("press",) * 100


def test_read_demonstrations_dispatches_on_the_layout(tmp_path: Path) -> None:
    data = samples(30)
    kroco, seq, csv = tmp_path / "k.h5", tmp_path / "s.h5", tmp_path / "d.csv"
    write_kroco(kroco, [Demonstration(data, label="press")])
    write_sequence(seq, [Demonstration(data, labels=["move"] * 30)])
    write_csv(csv, Demonstration(data))
    for path in (kroco, seq, csv):
        (demo,) = read_demonstrations(path)
        np.testing.assert_allclose(demo.data, data, atol=1e-12)
    # The KROCO conventions reach the KROCO reader, and only it.
    (flipped,) = read_demonstrations(kroco, wrench_sign=-1, gripper="fof")
    (direct,) = read_kroco(kroco, wrench_sign=-1, gripper="fof")
    np.testing.assert_array_equal(flipped.data, direct.data)
    (same,) = read_demonstrations(seq, wrench_sign=-1, gripper="fof")
    np.testing.assert_allclose(same.data, data, atol=1e-12)
    with pytest.raises(ValueError, match="wrench_sign must be"):
        read_demonstrations(csv, wrench_sign=2)
    with pytest.raises(ValueError, match="gripper convention"):
        read_demonstrations(csv, gripper="open")  # type: ignore[arg-type]


def test_read_demonstrations_skips_invalid_entries_when_asked(tmp_path: Path) -> None:
    data = samples(30)
    kroco, seq = tmp_path / "k.h5", tmp_path / "s.h5"
    write_kroco(kroco, [Demonstration(data, label="press")] * 2)
    write_sequence(seq, [Demonstration(data, labels=["move"] * 30)] * 2)
    with h5py.File(kroco, "a") as f:
        f["data/1"][4, 14] = 3.0  # not a grasp status
    with h5py.File(seq, "a") as f:
        del f["demos/0/labels"]
        f["demos/0/labels"] = np.array(["move"] * 29, dtype=object).astype("S")
    for path, entry in ((kroco, "/data/1"), (seq, "/demos/0")):
        with pytest.raises(DemonstrationError, match=entry):
            read_demonstrations(path)
        errors: list[tuple[str, str]] = []
        assert len(read_demonstrations(path, errors=errors)) == 1
        assert [where for where, _ in errors] == [entry]
        assert str(path) in errors[0][1]


def test_recording_vocabulary_comes_from_the_skill_library(tmp_path: Path) -> None:
    from fof_framework.skill import SkillRegistry

    labels = recording_labels()
    assert labels[: len(SEQUENCE_LABELS)] == SEQUENCE_LABELS
    assert set(labels) == set(SEQUENCE_LABELS) | set(SkillRegistry.default().names())
    assert len(labels) == len(set(labels))


def test_reading_needs_the_skill_library_only_for_sequence_files(tmp_path: Path) -> None:
    # A fresh interpreter: importing demo.io, or reading KROCO and CSV files, must not
    # discover the skill library; reading a sequence file with the default vocabulary does.
    import subprocess
    import sys

    kroco, seq, csv = tmp_path / "k.h5", tmp_path / "s.h5", tmp_path / "d.csv"
    write_kroco(kroco, [Demonstration(samples(10), label="press")])
    write_sequence(
        seq, [Demonstration(samples(10), labels=["press_and_slide"] * 10)], vocabulary=None
    )
    write_csv(csv, Demonstration(samples(10)))
    script = f"""
import sys
from fof_framework.demo.io import read_demonstrations
read_demonstrations({str(kroco)!r}); read_demonstrations({str(csv)!r})
before = "fof_framework.skill" in sys.modules
read_demonstrations({str(seq)!r})
print(before, "fof_framework.skill" in sys.modules)
"""
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["False", "True"]


def test_one_bad_demonstration_does_not_block_reading_a_good_one(tmp_path: Path) -> None:
    path = tmp_path / "k.h5"
    write_kroco(path, [Demonstration(samples(30), label="press") for _ in range(3)])
    with h5py.File(path, "r+") as handle:  # demonstration 1 gets a corrupt force
        data = handle["data/1"][()]
        data[5, 7] = 1e300
        handle["data/1"][...] = data
    with pytest.raises(DemonstrationError, match=r"data/1.*outside"):
        read_demonstrations(path)
    (good,) = read_demonstrations(path, index=2)
    assert good.name.endswith("/data/2")
    errors: list[tuple[str, str]] = []
    assert len(read_demonstrations(path, errors=errors)) == 2
    assert [entry for entry, _ in errors] == ["/data/1"]
    with pytest.raises(DemonstrationError, match="index 3 out of range 0 … 2"):
        read_demonstrations(path, index=3)
    csv_path = tmp_path / "d.csv"
    write_csv(csv_path, Demonstration(samples(5)))
    assert len(read_demonstrations(csv_path, index=0)) == 1
    with pytest.raises(DemonstrationError, match="index 1 out of range 0 … 0"):
        read_demonstrations(csv_path, index=1)


def _kroco_with_top_labels(path: Path, labels: np.ndarray, *, entry_labels: bool) -> Path:
    """Three demonstrations; top-level ``labels`` replaced by ``labels`` (other tools)."""
    demos = [
        Demonstration(samples(60, seed=k), label=name)
        for k, name in enumerate(("push", "press", "push"))
    ]
    write_kroco(path, demos)
    with h5py.File(path, "r+") as handle:
        del handle["labels"]
        handle["labels"] = labels
        if not entry_labels:
            for key in handle["data"]:
                del handle["data"][key].attrs["label"]
    return path


def test_kroco_labels_may_be_one_class_id_per_demonstration(tmp_path: Path) -> None:
    ids = np.array([KROCO_LABELS.index(n) for n in ("push", "press", "push")], dtype=np.int64)
    for entry_labels in (False, True):
        path = _kroco_with_top_labels(
            tmp_path / f"v{entry_labels}.h5", ids, entry_labels=entry_labels
        )
        assert [d.label for d in read_kroco(path)] == ["push", "press", "push"]
    as_floats = _kroco_with_top_labels(tmp_path / "f.h5", ids.astype(float), entry_labels=False)
    assert [d.label for d in read_kroco(as_floats)] == ["push", "press", "push"]


@pytest.mark.parametrize(
    ("labels", "message"),
    [
        (np.array([7, 6]), r"2 class ids for 3 demonstrations"),
        (np.array([7, 6, 99]), r"class id\(s\) 99, expected 0 … 7"),
        (np.array([0.5, 1.0, 2.0]), r"float64 values; expected class names"),
        (np.array(["2", "2", "5"], dtype=object), r"numbers written as text"),
        (np.array(["push", "push"], dtype=object), r"unique and not empty"),
    ],
)
def test_a_kroco_label_table_that_is_neither_names_nor_ids_is_refused(
    tmp_path: Path, labels: np.ndarray, message: str
) -> None:
    if labels.dtype == object:
        labels = labels.astype(h5py.string_dtype())
    path = _kroco_with_top_labels(tmp_path / "bad.h5", labels, entry_labels=False)
    with pytest.raises(DemonstrationError, match=rf"bad\.h5:/labels: .*{message}"):
        read_kroco(path)


def test_a_class_id_vector_that_disagrees_with_an_entry_label_is_refused(tmp_path: Path) -> None:
    ids = np.array([KROCO_LABELS.index(n) for n in ("push", "push", "push")])
    path = _kroco_with_top_labels(tmp_path / "x.h5", ids, entry_labels=True)
    with pytest.raises(DemonstrationError, match=r"/data/1: its label 'press' disagrees"):
        read_kroco(path)
