"""``fof dataset build``: the KROCO-layout training set from the teaching simulator."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.io import KROCO_LABELS, read_kroco
from fof_framework.demo.teaching.dataset import build_dataset
from fof_framework.demo.teaching.quality import physics_checks
from tests.conftest import run_fof

pytestmark = pytest.mark.sim


@pytest.mark.slow
def test_processes_do_not_change_the_set():
    calls = []
    serial = build_dataset(2, 4, skills=("touch", "push"), processes=1)
    parallel = build_dataset(
        2, 4, skills=("touch", "push"), processes=2, progress=lambda *a: calls.append(a)
    )
    assert [d.name for d in serial] == ["touch/4/0", "touch/4/1", "push/4/0", "push/4/1"]
    assert [d.name for d in parallel] == [d.name for d in serial]
    for a, b in zip(serial, parallel, strict=True):
        np.testing.assert_allclose(a.data, b.data, rtol=0, atol=1e-9)
        assert (a.tool, a.environment, a.label) == (b.tool, b.environment, b.label)
    assert calls[-1] == (4, 4)


def test_bad_requests():
    with pytest.raises(ValueError, match="no teaching script"):
        build_dataset(1, 0, skills=("juggle",))
    with pytest.raises(ValueError, match="at least 1"):
        build_dataset(0, 0)


def test_cli_builds_every_class(tmp_path):
    out = tmp_path / "set.h5"
    r = run_fof("dataset", "build", "--per-class", "1", "--seed", "2", "--out", str(out), "-j", "2")
    assert r.returncode == 0, r.stderr
    demos = read_kroco(out)
    assert [d.label for d in demos] == list(KROCO_LABELS)
    assert all(d.tool and d.environment for d in demos)


def test_cli_physics_rate_must_divide_into_samples(tmp_path):
    out = tmp_path / "set.h5"
    r = run_fof("dataset", "build", "--per-class", "1", "--physics-rate", "75", "--out", str(out))
    assert r.returncode != 0
    assert "multiple of 50 Hz" in r.stderr + r.stdout
    assert not out.exists()


@pytest.mark.slow
def test_every_push_of_the_seed_0_set_moves_its_object():
    # push/0/9, /0/22 and /0/48 once moved their object only 4–6 mm: a box met high up
    # tipped, and a box next to the robot's base left the hand hanging above its set point
    demos = build_dataset(50, 0, skills=("push",), processes=2)
    (result,) = [r for r in physics_checks(demos) if r.name == "push displacement [m]"]
    assert (result.passed, result.checked) == (50, 50), result.failures
