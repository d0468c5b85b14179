"""Physics sanity of the turn and hand-over teaching scripts (recorded data only)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.model import FORCE, GRASP, QUATERNION, TORQUE
from fof_framework.demo.teaching.hand_over import hand_over
from fof_framework.demo.teaching.scene import make_scene
from fof_framework.demo.teaching.turn import turn
from fof_framework.geometry import quaternion_conjugate, quaternion_multiply

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def scene():
    s = make_scene()
    yield s
    s.close()


def _labels(demo):
    return np.array(demo.labels, dtype=object)


def _rotation_about(q0, q1, axis) -> float:
    """Signed angle of the rotation q1 q0⁻¹ about ``axis`` (its projection)."""
    r = quaternion_multiply(q1, quaternion_conjugate(q0))
    r = r if r[3] >= 0 else -r
    angle = 2.0 * np.arctan2(np.linalg.norm(r[:3]), r[3])
    if angle < 1e-9:
        return 0.0
    return float(angle * (r[:3] / np.linalg.norm(r[:3])) @ np.asarray(axis))


# valve 1 and 2, knob 11 and lever 0 once recorded single samples of the turn as "no
# object" or "moving": the fingers' contacts on a turning handle flicker, the grip holds.
@pytest.mark.parametrize(
    ("env", "seed"),
    [("valve", 1), ("valve", 2), ("knob", 3), ("knob", 11), ("lever", 2), ("lever", 0)],
)
def test_turn_rotates_the_mechanism(scene, env, seed) -> None:
    demo = turn(scene, np.random.default_rng(seed), environment=env)
    a, x, lab = demo.attributes, demo.data, _labels(demo)
    assert demo.label == "turn" and demo.environment == env and demo.tool == "fingers"
    assert abs(a["turned"]) >= 0.5 * abs(a["angle"])
    assert np.sign(a["turned"]) == np.sign(a["angle"])
    m = np.flatnonzero(lab == "turn")
    assert (x[m, GRASP] == 1).all()
    rot = _rotation_about(x[m[0], QUATERNION], x[m[-1], QUATERNION], a["axis"])
    assert rot == pytest.approx(a["turned"], abs=np.radians(12.0))
    assert np.linalg.norm(x[:, FORCE], axis=1).max() < 60.0
    assert np.linalg.norm(x[:, TORQUE], axis=1).max() < 10.0
    if env != "lever":  # the wrist feels the hand driving the knob against its friction
        tau_axis = np.median(x[m][:, TORQUE] @ np.asarray(a["axis"]))
        assert np.sign(tau_axis) == np.sign(a["angle"]) and abs(tau_axis) > 0.1, tau_axis
    if not a["pregrasped"]:
        assert x[0, GRASP] == -1 and x[0, 13] > 0.4  # open, closing on the handle later
    assert x[-1, GRASP] == -1  # released


def test_turn_a_socket_with_a_held_bar(scene) -> None:
    demo = turn(scene, np.random.default_rng(4), tool="bar")
    a, x, lab = demo.attributes, demo.data, _labels(demo)
    assert demo.environment == "socket" and demo.tool == "bar"
    assert abs(a["turned"]) >= 0.5 * abs(a["angle"]) and np.sign(a["turned"]) == np.sign(a["angle"])
    m = np.flatnonzero(lab == "turn")
    rot = _rotation_about(x[m[0], QUATERNION], x[m[-1], QUATERNION], [0.0, 0.0, 1.0])
    assert rot == pytest.approx(a["turned"], abs=np.radians(12.0))
    assert (x[:, GRASP] == 1).all()  # the bar stays in the hand
    force = np.linalg.norm(x[m, FORCE], axis=1)
    assert np.median(force) > 5.0  # pressed onto the socket's floor while turning
    assert np.linalg.norm(x[:, TORQUE], axis=1).max() < 10.0
    with pytest.raises(ValueError, match="not supported"):
        turn(scene, np.random.default_rng(0), tool="bar", environment="lever")


@pytest.mark.parametrize(("env", "seed"), [("hand_touch", 1), ("hand_pull", 0)])
def test_hand_over_touch_displaces_the_held_object(scene, env, seed) -> None:
    demo = hand_over(scene, np.random.default_rng(seed), environment=env)
    x, lab = demo.data, _labels(demo)
    assert demo.label == "hand_over" and demo.environment == env and demo.tool is not None
    m = np.flatnonzero(lab == "hand_over")
    f = np.linalg.norm(x[:, FORCE], axis=1)
    assert f[m].max() >= 3.0
    assert f.max() < 100.0
    disp = np.linalg.norm(x[m, :3] - x[m[0], :3], axis=1).max()
    assert 0.001 < disp < 0.03
    assert (x[m, GRASP] == 1).all()


@pytest.mark.slow
@pytest.mark.parametrize("script", [turn, hand_over])
def test_same_seed_same_demonstration(script) -> None:
    demos = []
    for _ in range(2):
        with make_scene() as s:
            demos.append(script(s, np.random.default_rng(7)))
    a, b = demos
    np.testing.assert_array_equal(a.data, b.data)
    assert a.tool == b.tool and a.environment == b.environment
    assert list(a.labels) == list(b.labels)
