"""The haptic exploration skill's path (thesis 6.3.2): e_HE, x_sp, x_ep, AP, EEP, orientation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fof_framework.demo.model import FORCE, POSITION
from fof_framework.learning.exploration import (
    HESkillLearner,
    average_quaternions,
    exploration_direction,
    max_contact_forces,
)
from fof_framework.learning.exploration.he import K_E_FACTOR

from .exploration_box import QUAT, fitted_learner


def _he(index: int) -> HESkillLearner:
    return fitted_learner().exploration_[index]


def _approach_direction(index: int) -> np.ndarray:
    """Mean direction of the demonstrated motion just before contact (transformed data)."""
    learner = fitted_learner()
    skill = learner.skills_[index]
    pos = learner.relations_.transformed_positions_[index]
    c = skill.contact_start
    step = (pos[:, c] - pos[:, c - 10]).mean(axis=0)
    return step / np.linalg.norm(step)


def test_the_exploration_vectors_follow_the_demonstrated_motions() -> None:
    he0, he1 = _he(0), _he(1)
    # HE0 explores horizontally in -x (towards the staple), HE1 vertically downwards
    assert he0.direction_ @ [-1.0, 0.0, 0.0] > 0.99
    assert he1.direction_ @ [0.0, 0.0, -1.0] > 0.99
    for index, he in ((0, he0), (1, he1)):
        np.testing.assert_allclose(np.linalg.norm(he.direction_), 1.0)
        assert he.direction_ @ _approach_direction(index) > 0.95
        # the tool pushes along the motion (this project's sign of f): F̄ · e > 0
        assert he.mean_contact_force_ @ he.direction_ > 15.0


def test_start_and_end_point_straddle_the_key_points() -> None:
    for he in (_he(0), _he(1)):
        proj = (he.key_points_ - he.mean_) @ he.direction_
        assert (he.start_point_ - he.mean_) @ he.direction_ < proj.min()
        assert (he.end_point_ - he.mean_) @ he.direction_ > proj.max()
        np.testing.assert_allclose(he.start_point_, he.mean_ - he.k_e_ * he.direction_)
        np.testing.assert_allclose(he.end_point_, he.mean_ + he.k_e_ * he.direction_)
        # the default k_e: K_E_FACTOR times the largest demonstrated offset along e
        np.testing.assert_allclose(he.k_e_, K_E_FACTOR * np.abs(proj).max())
        np.testing.assert_allclose(he.mean_, he.key_points_.mean(axis=0))
        np.testing.assert_allclose(he.covariance_, np.cov(he.key_points_, rowvar=False))


def test_the_box_exploration_region() -> None:
    he0 = _he(0)
    # HE0: the faces at 0.55 and 0.45, mean 0.5, k_e = 1.5 · 0.05 (plus the filter's smear)
    k_e = K_E_FACTOR * 0.05
    np.testing.assert_allclose(he0.start_point_, [0.5 + k_e, 0.0, 0.05], atol=0.02)
    np.testing.assert_allclose(he0.end_point_, [0.5 - k_e, 0.0, 0.05], atol=0.02)


def test_the_eep_is_a_line_and_the_ap_ends_at_the_start_point() -> None:
    for he in (_he(0), _he(1)):
        eep = he.eep_
        np.testing.assert_allclose(eep[0], he.start_point_)
        np.testing.assert_allclose(eep[-1], he.end_point_)
        steps = np.diff(eep, axis=0)
        np.testing.assert_allclose(steps, np.broadcast_to(steps[0], steps.shape), atol=1e-12)
        for ap, path in zip(he.approach_paths_, he.paths_, strict=True):
            np.testing.assert_array_equal(path, np.concatenate([ap, eep]))
        assert he.resampled_paths(50).shape == (2, 50, 3)


def test_the_ap_ends_at_the_first_sample_near_the_start_point() -> None:
    learner = fitted_learner()
    for index in (0, 1):
        he, skill = _he(index), learner.skills_[index]
        pos = learner.relations_.transformed_positions_[index][:, : skill.contact_start]
        for ap, trial in zip(he.approach_paths_, pos, strict=True):
            gaps = np.linalg.norm(trial - he.start_point_, axis=1)
            close = np.flatnonzero(gaps < 0.01)  # AP_DISTANCE
            # the first sample that close, else (the warped trial jumps past x_sp) the nearest
            stop = close[0] if close.size else np.argmin(gaps)
            np.testing.assert_array_equal(ap, trial[: stop + 1])
            assert gaps[stop] < 0.04  # the jumps of the warped data are a few cm
    # the trial that does come within the distance ends there
    assert any(np.linalg.norm(ap[-1] - _he(0).start_point_) < 0.01 for ap in _he(0).approach_paths_)


def test_the_eep_runs_at_the_demonstrated_speed() -> None:
    learner = fitted_learner()
    skill = learner.skills_[0]
    he = _he(0)
    pos = skill.data[:, : skill.contact_start, POSITION]
    demonstrated = np.median(np.linalg.norm(np.diff(pos, axis=1), axis=2))
    step = np.linalg.norm(he.eep_[1] - he.eep_[0])
    assert step == pytest.approx(demonstrated, rel=0.02)
    faster = HESkillLearner(eep_speed=1.0).fit(skill)
    assert len(faster.eep_) == int(np.ceil(2 * faster.k_e_ / 0.02)) + 1


def test_the_orientation_is_the_average_at_the_contacts() -> None:
    for he in (_he(0), _he(1)):
        assert abs(he.orientation_ @ QUAT) == pytest.approx(1.0)


def test_the_sign_rule_of_the_thesis() -> None:
    """'If [F̄·e] positive, e must be inverted': e ends up against the reaction force."""
    points = np.array([[0.45, 0.0, 0.0], [0.55, 0.0, 0.0]])
    reaction = np.array([[8.0, 0.5, 0.0], [12.0, -0.5, 0.0]])  # the box pushes back in +x
    e, variance = exploration_direction(points, reaction)
    np.testing.assert_allclose(e, [-1.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(variance, 0.005)
    e, _ = exploration_direction(points, -reaction)
    np.testing.assert_allclose(e, [1.0, 0.0, 0.0], atol=1e-12)


def test_the_wrench_sign_convention() -> None:
    skill = fitted_learner().skills_[0]
    flipped = skill.data.copy()
    flipped[:, :, FORCE] *= -1.0  # the sensed reaction instead of the tool's force
    a = HESkillLearner().fit(skill)
    b = HESkillLearner(wrench_sign=-1).fit(flipped, contact_start=skill.contact_start)
    np.testing.assert_allclose(a.direction_, b.direction_)
    wrong = HESkillLearner(wrench_sign=-1).fit(skill)  # the convention confused
    np.testing.assert_allclose(wrong.direction_, -a.direction_)


def test_max_contact_forces() -> None:
    f = np.zeros((2, 4, 3))
    f[0, 2] = [0.0, -9.0, 0.0]
    f[0, 1] = [5.0, 0.0, 0.0]
    f[1, 3] = [0.0, 0.0, 7.0]
    np.testing.assert_array_equal(max_contact_forces(f), [[0, -9, 0], [0, 0, 7]])


def test_bad_he_input_is_named() -> None:
    learner = fitted_learner()
    he0 = learner.skills_[0]
    with pytest.raises(ValueError, match="GC2 is a GC skill"):
        HESkillLearner().fit(learner.skills_[2])
    with pytest.raises(ValueError, match="contact_start must index"):
        HESkillLearner().fit(he0.data)
    with pytest.raises(ValueError, match=r"shape \(I >= 2, N, 15\)"):
        HESkillLearner().fit(he0.data[:1], contact_start=he0.contact_start)
    same = he0.data.copy()
    same[1] = same[0]  # both trials touched the same point
    with pytest.raises(ValueError, match="HE7: the contact points of the 2 trials do not spread"):
        HESkillLearner().fit(same, contact_start=he0.contact_start, name="HE7")
    with pytest.raises(ValueError, match="wrench_sign"):
        HESkillLearner(wrench_sign=0).fit(he0)
    explicit = HESkillLearner(k_e=0.3).fit(he0)
    assert explicit.k_e_ == 0.3


unit = arrays(np.float64, (4,), elements=st.floats(-1, 1, allow_nan=False)).filter(
    lambda q: np.linalg.norm(q) > 0.1
)


@settings(max_examples=80, deadline=None)
@given(unit, st.lists(st.booleans(), min_size=1, max_size=6))
def test_the_average_of_one_rotation_is_that_rotation(q: np.ndarray, signs: list[bool]) -> None:
    q = q / np.linalg.norm(q)
    qs = np.array([q if s else -q for s in signs])  # q and -q are the same rotation
    mean = average_quaternions(qs)
    assert abs(mean @ q) == pytest.approx(1.0)
    assert mean[3] >= 0.0


@settings(max_examples=60, deadline=None)
@given(unit, st.floats(0.01, 0.5))
def test_the_average_of_a_symmetric_spread_is_its_middle(q: np.ndarray, angle: float) -> None:
    """Rotations by ±angle about an axis around q average to q (Markley's mean)."""
    q = q / np.linalg.norm(q)
    half = angle / 2
    turn = np.array([0.0, 0.0, np.sin(half), np.cos(half)])  # about z, x y z w

    def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        ax, ay, az, aw = a
        bx, by, bz, bw = b
        return np.array(
            [
                aw * bx + ax * bw + ay * bz - az * by,
                aw * by - ax * bz + ay * bw + az * bx,
                aw * bz + ax * by - ay * bx + az * bw,
                aw * bw - ax * bx - ay * by - az * bz,
            ]
        )

    back = turn * [-1, -1, -1, 1]
    mean = average_quaternions([mul(q, turn), -mul(q, back)])
    assert abs(mean @ q) == pytest.approx(1.0, abs=1e-9)


def test_average_quaternions_weights_and_errors() -> None:
    a = np.array([0.0, 0.0, 0.0, 1.0])
    b = np.array([0.0, 0.0, 1.0, 0.0])
    np.testing.assert_allclose(average_quaternions([a, b], weights=[1.0, 0.0]), a)
    with pytest.raises(ValueError, match=r"shape \(M, 4\)"):
        average_quaternions(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="zero quaternion at row 1"):
        average_quaternions([a, np.zeros(4)])
    with pytest.raises(ValueError, match="weights"):
        average_quaternions([a, b], weights=[0.0, 0.0])
