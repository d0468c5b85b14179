"""Contact features of thesis Table 4.1 (Sec. 4.2.3): analytic cases and invariances."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fof_framework.constants import SAMPLE_WIDTH
from fof_framework.recognition import (
    FEATURE_NAMES,
    FEATURE_VERSION,
    MIN_SAMPLES,
    ZPC_DEADBAND_ABS,
    SegmentTooShort,
    contact_features,
    feature_matrix,
)
from fof_framework.recognition.features import CONTACT_FRAME, FEATURE_DEPENDENCIES, TABLE_4_1

RATE = 50.0
DT = 1.0 / RATE
ID = {name: i for i, name in enumerate(FEATURE_NAMES)}


def segment(
    p: np.ndarray,
    q: np.ndarray | None = None,
    f: np.ndarray | None = None,
    tau: np.ndarray | None = None,
) -> np.ndarray:
    n = len(p)
    data = np.zeros((n, SAMPLE_WIDTH))
    data[:, 0:3] = p
    data[:, 3:7] = [0.0, 0.0, 0.0, 1.0] if q is None else q
    if f is not None:
        data[:, 7:10] = f
    if tau is not None:
        data[:, 10:13] = tau
    data[:, 13] = 1.0
    data[:, 14] = -1.0
    return data


def axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Quaternions (x, y, z, w) of rotations by ``angle`` (n,) about unit ``axis``."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    half = np.asarray(angle)[..., None] / 2.0
    return np.concatenate((np.sin(half) * axis, np.cos(half)), axis=-1)


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        (
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ),
        axis=-1,
    )


def rotation_matrix(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_segment(rng: np.random.Generator, n: int) -> np.ndarray:
    """A smooth random contact: random-walk pose, wrench loosely coupled to the motion."""
    p = np.cumsum(rng.normal(size=(n, 3)) * 2e-3, axis=0) + rng.normal(size=3)
    rates = np.cumsum(rng.normal(size=(n, 3)) * 0.02, axis=0)
    q = np.empty((n, 4))
    q[0] = rng.normal(size=4)
    q[0] /= np.linalg.norm(q[0])
    for i in range(1, n):
        angle = np.linalg.norm(rates[i])
        step = axis_angle(rates[i] / max(angle, 1e-12), np.array(angle))
        q[i] = qmul(step, q[i - 1])
    f = np.gradient(p, axis=0) * rng.normal(size=(1, 3)) * 500 + rng.normal(size=(n, 3)) * 2
    tau = rng.normal(size=(n, 3)).cumsum(axis=0) * 0.1
    return segment(p, q, f, tau)


def line(n: int, length: float, direction: np.ndarray, speed_profile: np.ndarray | None = None):
    u = np.linspace(0.0, 1.0, n) if speed_profile is None else speed_profile
    direction = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    return np.array([0.1, -0.2, 0.3]) + length * u[:, None] * direction


# -- the table ------------------------------------------------------------------------------


def test_feature_names_follow_table_4_1() -> None:
    assert len(FEATURE_NAMES) == 33 == len(set(FEATURE_NAMES))
    assert len(FEATURE_NAMES[TABLE_4_1]) == 30
    assert FEATURE_NAMES[CONTACT_FRAME] == (
        "force_tool_axis_alignment",
        "force_motion_alignment",
        "motion_tool_axis_alignment",
    )
    assert FEATURE_NAMES[0] == "duration"
    assert FEATURE_NAMES[21] == "zero_power_crossings"
    assert FEATURE_NAMES[24:26] == ("linearity_p", "planarity_p")
    assert FEATURE_VERSION.startswith("table4.1-")
    assert MIN_SAMPLES == 3


def test_duration_in_seconds() -> None:
    z = contact_features(segment(line(75, 0.1, [1, 0, 0])))
    assert z[ID["duration"]] == pytest.approx(1.5)
    z = contact_features(segment(line(75, 0.1, [1, 0, 0])), sample_rate=25.0)
    assert z[ID["duration"]] == pytest.approx(3.0)


# -- position geometry ----------------------------------------------------------------------


def test_straight_line() -> None:
    n, length = 51, 0.2
    z = contact_features(segment(line(n, length, [1, 2, -0.5])))
    assert z[ID["path_length_p"]] == pytest.approx(length)
    assert z[ID["path_length_ratio_p"]] == pytest.approx(1.0)
    assert z[ID["distance_p"]] == pytest.approx(length)
    assert z[ID["linearity_p"]] == pytest.approx(1.0)
    assert z[ID["planarity_p"]] == pytest.approx(1.0)
    speed = length / ((n - 1) * DT)
    assert z[ID["mean_abs_dp"]] == pytest.approx(speed)
    # Uniformly spaced points on a segment of length L: variance L²(n+1)/(12(n−1)).
    var = length**2 * (n + 1) / (12 * (n - 1))
    assert z[ID["relative_spatial_variance_p"]] == pytest.approx(var / length)


def test_planar_circle() -> None:
    n, r = 201, 0.05
    t = np.linspace(0.0, 2 * np.pi, n)
    p = np.stack((r * np.cos(t), r * np.sin(t), np.zeros(n)), axis=1)
    z = contact_features(segment(p))
    assert z[ID["planarity_p"]] == pytest.approx(1.0)
    assert z[ID["linearity_p"]] == pytest.approx(0.5, abs=0.01)
    assert z[ID["path_length_p"]] == pytest.approx(2 * np.pi * r, rel=1e-3)
    assert z[ID["path_length_ratio_p"]] == pytest.approx(0.0, abs=1e-12)
    assert z[ID["distance_p"]] == pytest.approx(2 * r, rel=1e-3)  # the far side of the circle


def test_distance_is_max_distance_to_the_end_point() -> None:
    # Out 3 cm and back (a touch): start-to-end is 0, the distance feature is the depth.
    out = np.linspace(0.0, 0.03, 26)
    z_axis = np.concatenate((out, out[-2::-1]))
    p = np.stack((np.zeros_like(z_axis), np.zeros_like(z_axis), -z_axis), axis=1)
    z = contact_features(segment(p))
    assert z[ID["distance_p"]] == pytest.approx(0.03)
    assert z[ID["path_length_p"]] == pytest.approx(0.06)
    assert z[ID["path_length_ratio_p"]] == pytest.approx(0.0, abs=1e-12)


# -- orientation ------------------------------------------------------------------------------


def test_constant_rate_rotation() -> None:
    n, total = 61, 1.2
    angles = np.linspace(0.0, total, n)
    q = axis_angle(np.array([1.0, 1.0, 0.0]), angles)
    z = contact_features(segment(np.zeros((n, 3)), q))
    assert z[ID["path_length_o"]] == pytest.approx(total)
    assert z[ID["path_length_ratio_o"]] == pytest.approx(1.0)
    assert z[ID["distance_o"]] == pytest.approx(total)
    rate = total / ((n - 1) * DT)
    assert z[ID["mean_abs_do"]] == pytest.approx(rate)
    assert z[ID["time_to_max_do"]] == 0.0  # constant rate: all samples tie, the first wins
    # Rotation about one axis: the orientation deviations lie on a line of length `total`.
    var = total**2 * (n + 1) / (12 * (n - 1))
    assert z[ID["relative_spatial_variance_o"]] == pytest.approx(var / total)


def test_rotation_beyond_pi_takes_the_short_way_between_samples() -> None:
    n = 41
    q = axis_angle(np.array([0.0, 0.0, 1.0]), np.linspace(0.0, 1.5 * np.pi, n))
    z = contact_features(segment(np.zeros((n, 3)), q))
    assert z[ID["path_length_o"]] == pytest.approx(1.5 * np.pi)
    # End to start is a 0.5 π rotation the other way round.
    assert z[ID["path_length_ratio_o"]] == pytest.approx(0.5 / 1.5)


def test_q_and_minus_q_give_the_same_features() -> None:
    rng = np.random.default_rng(7)
    seg = random_segment(rng, 80)
    flipped = seg.copy()
    flip = rng.random(80) < 0.5
    flipped[flip, 3:7] *= -1.0
    np.testing.assert_allclose(
        contact_features(flipped), contact_features(seg), rtol=1e-9, atol=1e-12
    )


def test_tool_frame_offset_does_not_change_features() -> None:
    """Table 4.1 ignores any constant tool-frame offset; the contact-frame features read
    TCP z as the tool axis, so they ignore a turn about it and nothing else."""
    rng = np.random.default_rng(11)
    seg = random_segment(rng, 60)
    offset = rng.normal(size=4)
    offset /= np.linalg.norm(offset)
    moved = seg.copy()
    moved[:, 3:7] = qmul(seg[:, 3:7], offset)
    a, b = contact_features(seg), contact_features(moved)
    np.testing.assert_allclose(b[TABLE_4_1], a[TABLE_4_1], rtol=1e-7, atol=1e-10)
    for i in range(CONTACT_FRAME.start, CONTACT_FRAME.stop):
        if any("TCP z" in d for d in FEATURE_DEPENDENCIES.get(FEATURE_NAMES[i], ())):
            assert not np.isclose(a[i], b[i], rtol=1e-6), FEATURE_NAMES[i]
    about_z = axis_angle(np.array([0.0, 0.0, 1.0]), np.array(1.1))
    moved[:, 3:7] = qmul(seg[:, 3:7], np.broadcast_to(about_z, (len(seg), 4)))
    np.testing.assert_allclose(contact_features(moved), a, rtol=1e-7, atol=1e-10)


# -- contact frame ----------------------------------------------------------------------------

_DOWN = np.array([0.0, -1.0, 0.0, 0.0])
"""TCP z pointing down (180° about x), the tool's usual pose over a table."""


@pytest.mark.parametrize(
    ("name", "motion", "force", "expected"),
    [
        # press and slide: presses along the tool (down), moves across it
        ("slide", [1.0, 0.5, 0.0], [0.0, 0.0, -10.0], (1.0, 0.0, 0.0)),
        # contour: presses sideways against a wall, moves along the wall
        ("contour", [1.0, 0.0, 0.0], [0.0, 8.0, 0.0], (0.0, 0.0, 0.0)),
        # push: moves the way it pushes, sideways
        ("push", [0.0, 1.0, 0.0], [0.0, 12.0, 0.0], (0.0, 1.0, 0.0)),
        # insert: moves down its axis, pressing down it
        ("insert", [0.0, 0.0, -1.0], [0.0, 0.0, -6.0], (1.0, 1.0, 1.0)),
    ],
)
def test_contact_frame_alignments(name, motion, force, expected) -> None:
    n = 40
    p = line(n, 0.05, motion)
    f = np.tile(force, (n, 1))
    z = contact_features(segment(p, np.tile(_DOWN, (n, 1)), f))
    np.testing.assert_allclose(z[CONTACT_FRAME], expected, atol=1e-9, err_msg=name)


def test_contact_frame_alignment_of_a_tilted_force() -> None:
    """A force 60° off the tool axis: |cos 60°| = 0.5 whichever side it leans to."""
    n = 30
    p = line(n, 0.03, [1.0, 0.0, 0.0])
    lean = np.where(np.arange(n)[:, None] % 2 == 0, 1.0, -1.0)
    f = np.column_stack(
        [
            lean[:, 0] * math.sin(math.pi / 3) * 5,
            np.zeros(n),
            -math.cos(math.pi / 3) * 5 * np.ones(n),
        ]
    )
    z = contact_features(segment(p, np.tile(_DOWN, (n, 1)), f))
    assert z[ID["force_tool_axis_alignment"]] == pytest.approx(0.5)


def test_contact_frame_without_force_or_motion_is_zero() -> None:
    n = 10
    z = contact_features(segment(np.tile([0.1, 0.2, 0.3], (n, 1))))
    np.testing.assert_array_equal(z[CONTACT_FRAME], 0.0)


# -- wrench and power -------------------------------------------------------------------------


def test_work_of_constant_force_along_a_straight_path() -> None:
    n, length = 41, 0.25
    profile = (1 - np.cos(np.linspace(0.0, np.pi, n))) / 2  # accelerate and decelerate
    direction = np.array([0.0, 0.6, 0.8])
    force = np.array([2.0, 3.0, -7.0])
    z = contact_features(segment(line(n, length, direction, profile), f=np.tile(force, (n, 1))))
    work = float(force @ direction) * length
    assert z[ID["work_p"]] == pytest.approx(work)
    assert z[ID["mean_power_p"]] == pytest.approx(work / ((n - 1) * DT))
    assert z[ID["mean_abs_f"]] == pytest.approx(np.linalg.norm(force))
    assert z[ID["normalized_sum_f"]] == pytest.approx(np.linalg.norm(force))
    assert z[ID["relative_wrench_variance_f"]] == pytest.approx(0.0, abs=1e-12)
    assert z[ID["r2_dp_f"]] == 0.0  # a constant force has nothing to explain


def test_rotational_work_of_constant_torque() -> None:
    n, total = 31, 0.8
    axis = np.array([0.0, 0.0, 1.0])
    q = axis_angle(axis, np.linspace(0.0, total, n))
    tau = np.tile([0.5, 0.0, 1.5], (n, 1))
    z = contact_features(segment(np.zeros((n, 3)), q, tau=tau))
    assert z[ID["work_o"]] == pytest.approx(1.5 * total)
    assert z[ID["mean_power_o"]] == pytest.approx(1.5 * total / ((n - 1) * DT))


def test_zero_power_crossings_count_sign_changes() -> None:
    n = 40
    p = line(n, (n - 1) * DT, [1, 0, 0])  # 1 m/s along x
    signs = np.repeat([1.0, -1.0, 1.0, 1.0, -1.0], 8)
    f = np.zeros((n, 3))
    f[:, 0] = 4.0 * signs
    z = contact_features(segment(p, f=f))
    assert z[ID["zero_power_crossings"]] == 3
    # Power inside the deadband does not count, even if it flips sign: + [dead] + + −.
    f[8:16, 0] = ZPC_DEADBAND_ABS / 2 * np.where(np.arange(8) % 2, 1.0, -1.0)
    z = contact_features(segment(p, f=f))
    assert z[ID["zero_power_crossings"]] == 1
    f[:, 0] = 1e-4 * np.where(np.arange(n) % 2, 1.0, -1.0)  # pure noise: no crossings
    assert contact_features(segment(p, f=f))[ID["zero_power_crossings"]] == 0


def test_r2_is_one_for_force_linear_in_velocity() -> None:
    rng = np.random.default_rng(5)
    n = 100
    p = np.cumsum(rng.normal(size=(n, 3)) * 1e-3, axis=0)
    v = np.gradient(p, DT, axis=0)
    a = rng.normal(size=(3, 3)) * 50
    f = v @ a.T + [1.0, -2.0, 3.0]
    z = contact_features(segment(p, f=f))
    assert z[ID["r2_dp_f"]] == pytest.approx(1.0)
    noisy = f + rng.normal(size=f.shape) * np.std(f) * 0.5
    r2 = contact_features(segment(p, f=noisy))[ID["r2_dp_f"]]
    assert 0.3 < r2 < 0.99
    unrelated = rng.normal(size=f.shape)
    assert contact_features(segment(p, f=unrelated))[ID["r2_dp_f"]] < 0.2


def test_r2_is_zero_without_motion() -> None:
    rng = np.random.default_rng(2)
    z = contact_features(
        segment(np.zeros((30, 3)), f=rng.normal(size=(30, 3)), tau=rng.normal(size=(30, 3)))
    )
    assert z[ID["r2_dp_f"]] == 0.0
    assert z[ID["r2_do_tau"]] == 0.0


def test_time_to_max_is_a_fraction_of_the_segment() -> None:
    n = 61
    f = np.zeros((n, 3))
    f[:, 2] = -np.exp(-(((np.arange(n) - 45) / 5.0) ** 2)) * 20
    tau = np.zeros((n, 3))
    tau[15, 0] = 3.0
    p = line(n, 0.1, [1, 0, 0], np.linspace(0, 1, n) ** 2)  # accelerating: max speed at end
    z = contact_features(segment(p, f=f, tau=tau))
    assert z[ID["time_to_max_f"]] == pytest.approx(45 / 60)
    assert z[ID["time_to_max_tau"]] == pytest.approx(15 / 60)
    assert z[ID["time_to_max_dp"]] == pytest.approx(1.0)


def test_relative_wrench_variance() -> None:
    n = 40
    f = np.zeros((n, 3))
    f[: n // 2, 0] = 10.0  # half at 10 N, half at 0 N along x: variance 25 N²
    z = contact_features(segment(line(n, 0.1, [0, 1, 0]), f=f))
    assert z[ID["relative_wrench_variance_f"]] == pytest.approx(25.0 / 10.0)
    assert z[ID["normalized_sum_f"]] == pytest.approx(5.0)
    assert z[ID["relative_wrench_variance_tau"]] == 0.0  # zero torque: documented 0


def test_no_motion_no_wrench_is_finite_with_documented_values() -> None:
    z = contact_features(segment(np.full((10, 3), 0.4)))
    assert np.isfinite(z).all()
    assert z[ID["path_length_ratio_p"]] == z[ID["path_length_ratio_o"]] == 1.0
    assert z[ID["linearity_p"]] == z[ID["planarity_p"]] == 1.0
    assert z[ID["relative_spatial_variance_p"]] == z[ID["relative_spatial_variance_o"]] == 0.0
    assert z[ID["time_to_max_f"]] == 0.0
    others = np.delete(
        z,
        [
            ID[k]
            for k in (
                "duration",
                "path_length_ratio_p",
                "path_length_ratio_o",
                "linearity_p",
                "planarity_p",
            )
        ],
    )
    assert (others == 0.0).all()


def test_minimum_segment_is_defined() -> None:
    rng = np.random.default_rng(0)
    z = contact_features(random_segment(rng, MIN_SAMPLES))
    assert z.shape == (len(FEATURE_NAMES),) and np.isfinite(z).all()


# -- invariance -------------------------------------------------------------------------------

unit_quaternion = st.lists(st.floats(-1.0, 1.0, allow_nan=False), min_size=4, max_size=4).filter(
    lambda v: sum(x * x for x in v) > 1e-2
)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(MIN_SAMPLES, 150),
    rot=unit_quaternion,
    shift=st.lists(st.floats(-2.0, 2.0, allow_nan=False), min_size=3, max_size=3),
)
def test_rigid_transform_invariance(
    seed: int, n: int, rot: list[float], shift: list[float]
) -> None:
    seg = random_segment(np.random.default_rng(seed), n)
    r = np.asarray(rot) / np.linalg.norm(rot)
    mat = rotation_matrix(r)
    moved = seg.copy()
    moved[:, 0:3] = seg[:, 0:3] @ mat.T + shift
    moved[:, 3:7] = qmul(np.broadcast_to(r, (n, 4)), seg[:, 3:7])
    moved[:, 7:10] = seg[:, 7:10] @ mat.T
    moved[:, 10:13] = seg[:, 10:13] @ mat.T
    a, b = contact_features(seg), contact_features(moved)
    zpc = ID["zero_power_crossings"]
    assert a[zpc] == b[zpc]
    scale = np.maximum(np.abs(a), 1.0)
    np.testing.assert_allclose(b / scale, a / scale, rtol=0, atol=1e-6)


# -- API and validation -----------------------------------------------------------------------


def test_feature_matrix() -> None:
    rng = np.random.default_rng(1)
    segs = [random_segment(rng, n) for n in (5, 50, 120)]
    m = feature_matrix(segs)
    assert m.shape == (3, len(FEATURE_NAMES))
    for row, seg in zip(m, segs, strict=True):
        np.testing.assert_array_equal(row, contact_features(seg))
    assert feature_matrix([]).shape == (0, len(FEATURE_NAMES))
    with pytest.raises(SegmentTooShort, match="segment 1"):
        feature_matrix([segs[0], segs[0][:2]])
    bad = segs[1].copy()
    bad[3, 8] = math.nan
    with pytest.raises(ValueError, match=r"segment 0.*sample 3 column f_y"):
        feature_matrix([bad])


def test_validation() -> None:
    with pytest.raises(SegmentTooShort, match="at least 3"):
        contact_features(np.tile(segment(np.zeros((1, 3))), (2, 1)))
    assert issubclass(SegmentTooShort, ValueError)
    with pytest.raises(ValueError, match=r"shape \(n, 15\)"):
        contact_features(np.zeros((10, 13)))
    seg = segment(np.zeros((10, 3)))
    seg[4, 1] = math.inf
    with pytest.raises(ValueError, match="sample 4 column p_y"):
        contact_features(seg)
    seg = segment(np.zeros((10, 3)))
    seg[2, 3:7] = 0.0
    with pytest.raises(ValueError, match="zero quaternion at sample 2"):
        contact_features(seg)


def test_non_unit_quaternions_are_normalised() -> None:
    rng = np.random.default_rng(4)
    seg = random_segment(rng, 40)
    scaled = seg.copy()
    scaled[:, 3:7] *= rng.uniform(0.5, 2.0, size=(40, 1))
    np.testing.assert_allclose(
        contact_features(scaled), contact_features(seg), rtol=1e-9, atol=1e-12
    )
