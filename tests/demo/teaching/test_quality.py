"""Physics checks of teaching-simulator sets (``fof dataset check``), on hand-made data."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fof_framework.demo.io import write_kroco
from fof_framework.demo.model import Demonstration, Segment
from fof_framework.demo.teaching.quality import failed, physics_checks
from tests.conftest import run_fof
from tests.demo.helpers import samples


def _press(peak: float, commanded: float, name: str = "press/0/0") -> Demonstration:
    data = samples(100)
    data[:, 7:13] = 0.0
    data[40:60, 9] = -np.interp(np.arange(20), [0, 10, 19], [0.0, peak, 0.0])
    return Demonstration(
        data,
        name=name,
        label="press",
        attributes={"force": commanded, "normal_x": 0.0, "normal_y": 0.0, "normal_z": 1.0},
        segments=(Segment(40, 60, "press"),),
    )


def _by_name(results):
    return {(r.name, r.skill): r for r in results}


def test_press_peak_within_tolerance_passes_and_outside_fails():
    results = _by_name(physics_checks([_press(10.5, 10.0), _press(13.0, 10.0, "press/0/1")]))
    r = results[("press peak error", "press")]
    assert (r.passed, r.checked) == (1, 2)
    assert r.worst == pytest.approx(0.3, abs=0.01)
    assert r.failures == ["press/0/1"]
    assert failed(list(results.values()))


def test_turn_share_and_wrong_direction():
    def turn(turned: float, name: str) -> Demonstration:
        return Demonstration(
            samples(60), name=name, label="turn", attributes={"angle": 1.0, "turned": turned}
        )

    r = _by_name(physics_checks([turn(0.9, "a"), turn(0.3, "b"), turn(-0.8, "c")]))[
        ("turned / commanded", "turn")
    ]
    assert (r.passed, r.checked, r.failures) == (1, 3, ["b", "c"])
    assert r.worst == pytest.approx(-0.8)


def test_foreign_data_is_not_checkable_rather_than_failing():
    demo = Demonstration(samples(80), name="kroco/3", label="push")  # no simulator attributes
    r = _by_name(physics_checks([demo]))
    push = r[("push displacement [m]", "push")]
    assert (push.checked, push.not_checkable) == (0, 1)
    assert r[("peak ‖f‖ [N]", "*")].checked == 1  # the recorded data alone is checked
    assert not failed(list(r.values()))


def test_force_spike_fails_every_skill():
    data = samples(80)
    data[30, 7] = 250.0
    demo = Demonstration(data, name="touch/0/0", label="touch")
    r = _by_name(physics_checks([demo]))
    assert r[("peak ‖f‖ [N]", "*")].failures == ["touch/0/0"]
    assert r[("touch peak ‖f‖ [N]", "touch")].passed == 0


def test_cli_table_json_and_exit_code(tmp_path):
    good = tmp_path / "good.h5"
    write_kroco(good, [_press(10.5, 10.0)])
    r = run_fof("dataset", "check", str(good))
    assert r.returncode == 0, r.stderr
    assert "press peak error" in r.stdout and "1/1" in r.stdout
    bad = tmp_path / "bad.h5"
    write_kroco(bad, [_press(10.5, 10.0), _press(14.0, 10.0, "press/0/1")])
    r = run_fof("dataset", "check", str(bad), "--format", "json")
    assert r.returncode == 1
    checks = {c["name"]: c for c in json.loads(r.stdout)["checks"]}
    assert [f.split(":")[-1] for f in checks["press peak error"]["failures"]] == ["/data/1"]
    r = run_fof("dataset", "check", str(tmp_path / "missing.h5"))
    assert r.returncode != 0 and "missing.h5" in r.stderr + r.stdout
