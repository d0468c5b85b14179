"""`fof recognize` and `fof evaluate` read a demonstration file the same way (issue 9).

`recognize` used to read KROCO files with the opposite wrench sign from `train` and
`evaluate`; on simulated pushes that turned `push` into `hand_over`. Both now go through
`demo.io.read_demonstrations` with the same options, so they must agree on every
demonstration of a file.
"""

from __future__ import annotations

import json
import re

import pytest

from fof_framework.demo.io import write_kroco
from tests.conftest import run_fof


@pytest.fixture(scope="module")
def simulated(tmp_path_factory: pytest.TempPathFactory):
    """Three teaching-simulator demonstrations: two pushes (sign-sensitive) and a press."""
    from fof_framework.demo.teaching.scene import make_scene
    from fof_framework.demo.teaching.synthesis import synthesize

    scene = make_scene()
    try:
        demos = synthesize("push", 2, seed=0, scene=scene)
        demos += synthesize("press", 1, seed=0, scene=scene)
    finally:
        scene.close()
    path = tmp_path_factory.mktemp("sim") / "sim.h5"
    write_kroco(path, demos)
    return path, len(demos)


@pytest.mark.sim
def test_recognize_agrees_with_evaluate_on_every_demonstration(simulated) -> None:
    path, count = simulated
    r = run_fof("evaluate", "--data", str(path), "--format", "json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    evaluated = {p["name"]: p for p in report["predictions"]}
    assert len(evaluated) == count
    line = re.compile(r"segment \d+: samples (\d+)–(\d+) .*→ (\w+)")
    for k in range(count):
        r = run_fof("recognize", str(path), "--index", str(k))
        assert r.returncode == 0, r.stderr
        recognized = {
            (int(m[1]), int(m[2])): m[3] for m in map(line.search, r.stdout.splitlines()) if m
        }
        expected = evaluated[f"{path}:/data/{k}"]
        start, end = expected["segment"]  # evaluate classifies the main contact segment
        assert recognized.get((start, end)) == expected["predicted"], (k, recognized, expected)


@pytest.mark.sim
def test_evaluate_json_is_the_only_thing_on_stdout(simulated, tmp_path) -> None:
    path, count = simulated
    confusion = tmp_path / "confusion.png"
    r = run_fof("evaluate", "--data", str(path), "--format", "json", "--confusion", str(confusion))
    assert r.returncode == 0, r.stderr
    assert len(json.loads(r.stdout)["predictions"]) == count
    assert "wrote" in r.stderr and confusion.is_file()


@pytest.mark.sim
def test_a_file_with_one_class_id_per_demonstration_evaluates_like_its_original(
    simulated, tmp_path
) -> None:
    """Several tools write /labels as the class id of every demonstration (issue 11)."""
    import h5py
    import numpy as np

    from fof_framework.demo.io import KROCO_LABELS, read_kroco

    path, _ = simulated
    converted = tmp_path / "ids.h5"
    converted.write_bytes(path.read_bytes())
    with h5py.File(converted, "r+") as handle:
        ids = [KROCO_LABELS.index(d.label) for d in read_kroco(path)]
        del handle["labels"]
        handle["labels"] = np.array(ids, dtype=np.int32)
        for key in handle["data"]:
            del handle["data"][key].attrs["label"]
    original = json.loads(run_fof("evaluate", "--data", str(path), "--format", "json").stdout)
    r = run_fof("evaluate", "--data", str(converted), "--format", "json")
    assert r.returncode == 0, r.stderr
    again = json.loads(r.stdout)
    assert [p["true"] for p in again["predictions"]] == [p["true"] for p in original["predictions"]]
    assert again["accuracy"] == original["accuracy"]


@pytest.mark.sim
def test_evaluate_refuses_labels_the_model_does_not_know(simulated, tmp_path) -> None:
    from fof_framework.demo.io import KROCO_LABELS, read_kroco

    path, _ = simulated
    demos = [d.replace(label="wipe") if d.label == "press" else d for d in read_kroco(path)]
    foreign = tmp_path / "foreign.h5"
    write_kroco(foreign, demos, labels=(*KROCO_LABELS, "wipe"))
    r = run_fof("evaluate", "--data", str(foreign))
    assert r.returncode == 2, r.stdout + r.stderr
    assert "wipe are not skills the model knows" in r.stderr
    assert "Traceback" not in r.stderr
