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
    report = json.loads(r.stdout[: r.stdout.rindex("}") + 1])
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
