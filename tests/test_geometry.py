"""Pose type: composition, inversion, conversions, validation (property tests)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fof_framework.geometry import (
    Pose,
    check_quaternion,
    matrix_from_quaternion,
    pose_from_sequence,
    quaternion_from_matrix,
)

coordinate = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
component = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def poses(draw: st.DrawFn) -> Pose:
    q = np.array([draw(component) for _ in range(4)])
    if np.linalg.norm(q) < 1e-3:
        q = np.array([0.0, 0.0, 0.0, 1.0])
    q /= np.linalg.norm(q)
    return Pose.from_xyz_quat([draw(coordinate) for _ in range(3)], q)


@given(poses(), poses())
@settings(max_examples=200)
def test_composition_matches_matrix_product(a: Pose, b: Pose) -> None:
    np.testing.assert_allclose((a @ b).as_matrix(), a.as_matrix() @ b.as_matrix(), atol=1e-9)


@given(poses())
@settings(max_examples=200)
def test_inverse_matches_matrix_inverse(a: Pose) -> None:
    np.testing.assert_allclose(a.inverse().as_matrix(), np.linalg.inv(a.as_matrix()), atol=1e-9)
    assert (a @ a.inverse()).is_close(Pose.identity(), atol=1e-9)


@given(poses())
@settings(max_examples=200)
def test_matrix_round_trip(a: Pose) -> None:
    assert Pose.from_matrix(a.as_matrix()).is_close(a, atol=1e-9)


@given(poses(), st.lists(coordinate, min_size=3, max_size=3))
def test_transform_point_matches_matrix(a: Pose, point: list[float]) -> None:
    expected = (a.as_matrix() @ np.array([*point, 1.0]))[:3]
    np.testing.assert_allclose(a.transform_point(point), expected, atol=1e-9)


def test_quaternion_order_is_xyzw() -> None:
    half_turn_about_x = Pose.from_xyz_quat([0, 0, 0], [1, 0, 0, 0])
    np.testing.assert_allclose(
        half_turn_about_x.rotation_matrix, np.diag([1.0, -1.0, -1.0]), atol=1e-12
    )
    quarter_about_z = matrix_from_quaternion(np.array([0, 0, np.sqrt(0.5), np.sqrt(0.5)]))
    np.testing.assert_allclose(quarter_about_z @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(
        quaternion_from_matrix(quarter_about_z), [0, 0, np.sqrt(0.5), np.sqrt(0.5)]
    )


def test_pose_is_immutable() -> None:
    pose = Pose.identity()
    with pytest.raises(ValueError):
        pose.position[0] = 1.0
    with pytest.raises(AttributeError):
        pose.position = np.zeros(3)  # type: ignore[misc]


@pytest.mark.parametrize(
    ("quaternion", "message"),
    [
        ([0, 0, 0, 2], "not unit"),
        ([0, 0, 1], "4 components"),
        ([0, 0, float("nan"), 1], "non-finite"),
    ],
)
def test_bad_quaternions_are_rejected(quaternion: list[float], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Pose.from_xyz_quat([0, 0, 0], quaternion)


def test_bad_translation_and_matrix_are_rejected() -> None:
    with pytest.raises(ValueError, match="non-finite"):
        Pose.from_xyz_quat([0, float("inf"), 0])
    with pytest.raises(ValueError, match="4x4"):
        Pose.from_matrix(np.eye(3))
    with pytest.raises(ValueError, match="proper rotation"):
        Pose.from_matrix(np.diag([1.0, 1.0, -1.0, 1.0]))


def test_normalize_option_and_sequences() -> None:
    np.testing.assert_allclose(check_quaternion([0, 0, 0, 2], normalize=True), [0, 0, 0, 1])
    assert pose_from_sequence([1, 2, 3]).is_close(Pose.from_xyz_quat([1, 2, 3]))
    with pytest.raises(ValueError, match="3 or 7"):
        pose_from_sequence([1, 2])
    assert Pose.from_dict(Pose.identity().to_dict()) == Pose.identity()
    with pytest.raises(ValueError, match="position"):
        Pose.from_dict({"quaternion": [0, 0, 0, 1]})
