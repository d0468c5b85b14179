"""Rigid-body geometry on plain numpy arrays, with quaternions in (x, y, z, w) order.

Functions follow the ``<target>_from_<source>`` naming of pytransform3d; note that
pytransform3d orders quaternions (w, x, y, z) while fof_framework uses (x, y, z, w)
throughout, as the demonstration format of thesis Eq. 3.3 does.

:class:`Pose` is the small immutable pose type returned by the knowledge base frames
API (``KnowledgeBase.world_pose`` and friends).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

UNIT_QUATERNION_TOLERANCE = 1e-6
"""Allowed deviation of ``|q|^2`` from 1 (the SHACL shape uses the same value)."""


def check_quaternion(q: ArrayLike, *, normalize: bool = False, what: str = "quaternion") -> NDArray:
    """Validate a quaternion (x, y, z, w) and return it as a float array of shape (4,).

    Args:
        q: four numbers.
        normalize: renormalise a finite, non-zero quaternion instead of rejecting a
            non-unit one.
        what: name used in error messages.

    Raises:
        ValueError: wrong shape, non-finite, or not unit (within
            :data:`UNIT_QUATERNION_TOLERANCE`) while ``normalize`` is false.
    """
    arr = np.asarray(q, dtype=float)
    if arr.shape != (4,):
        raise ValueError(f"{what} must have 4 components (x, y, z, w), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} has non-finite components: {arr.tolist()}")
    norm_sq = float(arr @ arr)
    if normalize:
        if norm_sq < 1e-24:
            raise ValueError(f"{what} is zero and cannot be normalised")
        return arr / math.sqrt(norm_sq)
    if abs(norm_sq - 1.0) > UNIT_QUATERNION_TOLERANCE:
        raise ValueError(
            f"{what} {arr.tolist()} is not unit: |q|^2 = {norm_sq:.9g}, expected 1 ± "
            f"{UNIT_QUATERNION_TOLERANCE:g}"
        )
    return arr


def check_translation(t: ArrayLike, *, what: str = "translation") -> NDArray:
    """Validate a translation and return it as a float array of shape (3,)."""
    arr = np.asarray(t, dtype=float)
    if arr.shape != (3,):
        raise ValueError(f"{what} must have 3 components (x, y, z), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} has non-finite components: {arr.tolist()}")
    return arr


def matrix_from_quaternion(q: NDArray) -> NDArray:
    """Rotation matrix (3, 3) from a unit quaternion (x, y, z, w)."""
    x, y, z, w = q
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return np.array(
        [
            [1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy)],
            [2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx)],
            [2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy)],
        ]
    )


def quaternion_from_matrix(r: NDArray) -> NDArray:
    """Unit quaternion (x, y, z, w) with non-negative w from a rotation matrix (3, 3).

    Shepperd's method: pick the largest of the four diagonal combinations for
    numerical stability.
    """
    m = np.asarray(r, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = np.array(
            [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
        )
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = np.array(
            [s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
        )
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = np.array(
            [(m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
        )
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = np.array(
            [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s]
        )
    q /= np.linalg.norm(q)
    return -q if q[3] < 0.0 else q


def quaternion_multiply(a: NDArray, b: NDArray) -> NDArray:
    """Hamilton product ``a ⊗ b`` of quaternions (x, y, z, w): rotate by b, then by a."""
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


def quaternion_conjugate(q: NDArray) -> NDArray:
    """Conjugate (the inverse of a unit quaternion)."""
    return np.array([-q[0], -q[1], -q[2], q[3]])


def rotate_vector(q: NDArray, v: NDArray) -> NDArray:
    """Rotate vector ``v`` (3,) by unit quaternion ``q`` (x, y, z, w)."""
    u = q[:3]
    w = q[3]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


TOOL_DOWN = np.array([1.0, 0.0, 0.0, 0.0])
"""Quaternion (x, y, z, w) of a TCP whose z axis points down: 180° about world x."""
TOOL_DOWN.setflags(write=False)


def slerp(qa: NDArray, qb: NDArray, s: float) -> NDArray:
    """Spherical linear interpolation between unit quaternions (x, y, z, w), ``s`` in [0, 1].

    Takes the shorter arc (q and −q are the same rotation).
    """
    if float(qa @ qb) < 0.0:
        qb = -qb
    dot = float(np.clip(qa @ qb, -1.0, 1.0))
    if dot > 0.9995:  # nearly parallel: normalised lerp avoids dividing by sin(θ) ≈ 0
        q = qa + s * (qb - qa)
        return q / np.linalg.norm(q)
    theta = math.acos(dot)
    q = (math.sin((1 - s) * theta) * qa + math.sin(s * theta) * qb) / math.sin(theta)
    return q / np.linalg.norm(q)


def _readonly(arr: NDArray) -> NDArray:
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False, slots=True)
class Pose:
    """An immutable rigid transform: ``position`` (3,) in metres, ``quaternion`` (4,) xyzw.

    A pose ``T_a_b`` maps coordinates in frame b to frame a; composition follows the
    matrix product: ``(T_a_b @ T_b_c).as_matrix() == T_a_b.as_matrix() @ T_b_c.as_matrix()``.

    Examples:
        >>> lift = Pose.from_xyz_quat([0, 0, 0.1])
        >>> (lift @ lift).position.tolist()
        [0.0, 0.0, 0.2]
        >>> (lift @ lift.inverse()).is_close(Pose.identity())
        True
    """

    position: NDArray
    quaternion: NDArray

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _readonly(check_translation(self.position).copy()))
        quat = check_quaternion(self.quaternion).copy()
        object.__setattr__(self, "quaternion", _readonly(quat))

    @classmethod
    def identity(cls) -> Pose:
        """The identity transform."""
        return cls(np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))

    @classmethod
    def from_xyz_quat(
        cls, position: ArrayLike, quaternion: ArrayLike = (0.0, 0.0, 0.0, 1.0)
    ) -> Pose:
        """Build from a translation and a quaternion (x, y, z, w)."""
        return cls(np.asarray(position, dtype=float), np.asarray(quaternion, dtype=float))

    @classmethod
    def from_matrix(cls, matrix: ArrayLike) -> Pose:
        """Build from a homogeneous 4×4 matrix whose rotation block is orthonormal.

        Raises:
            ValueError: wrong shape, non-finite entries, or a rotation block that is
                not a proper rotation (tolerance 1e-6).
        """
        m = np.asarray(matrix, dtype=float)
        if m.shape != (4, 4):
            raise ValueError(f"homogeneous matrix must be 4x4, got shape {m.shape}")
        if not np.all(np.isfinite(m)):
            raise ValueError("homogeneous matrix has non-finite entries")
        r = m[:3, :3]
        if not np.allclose(r @ r.T, np.eye(3), atol=1e-6) or np.linalg.det(r) < 0:
            raise ValueError("rotation block of the matrix is not a proper rotation")
        if not np.allclose(m[3], [0.0, 0.0, 0.0, 1.0], atol=1e-12):
            raise ValueError(f"last row of a homogeneous matrix must be [0, 0, 0, 1], got {m[3]}")
        return cls(m[:3, 3].copy(), quaternion_from_matrix(r))

    def as_matrix(self) -> NDArray:
        """Homogeneous 4×4 matrix."""
        m = np.eye(4)
        m[:3, :3] = matrix_from_quaternion(self.quaternion)
        m[:3, 3] = self.position
        return m

    @property
    def rotation_matrix(self) -> NDArray:
        """Rotation block (3, 3)."""
        return matrix_from_quaternion(self.quaternion)

    def __matmul__(self, other: Pose) -> Pose:
        if not isinstance(other, Pose):
            return NotImplemented
        return self.compose(other)

    def compose(self, other: Pose) -> Pose:
        """``self ∘ other``: the pose of ``other``'s frame expressed in ``self``'s reference."""
        q = quaternion_multiply(self.quaternion, other.quaternion)
        # Renormalise so long chains cannot drift past the unit tolerance.
        q /= math.sqrt(float(q @ q))
        p = self.position + rotate_vector(self.quaternion, other.position)
        return Pose(p, q)

    def inverse(self) -> Pose:
        """The inverse transform."""
        q_inv = quaternion_conjugate(self.quaternion)
        return Pose(-rotate_vector(q_inv, self.position), q_inv)

    def transform_point(self, point: ArrayLike) -> NDArray:
        """Map a point (3,) from the pose's frame to its reference frame."""
        return self.position + rotate_vector(self.quaternion, np.asarray(point, dtype=float))

    def is_close(self, other: Pose, *, atol: float = 1e-9) -> bool:
        """Same transform within ``atol`` (q and −q are the same rotation)."""
        if not np.allclose(self.position, other.position, atol=atol, rtol=0.0):
            return False
        dot = abs(float(self.quaternion @ other.quaternion))
        return 1.0 - dot <= atol

    def to_dict(self) -> dict[str, list[float]]:
        """``{"position": [x, y, z], "quaternion": [x, y, z, w]}`` (the CLI's JSON form)."""
        return {"position": self.position.tolist(), "quaternion": self.quaternion.tolist()}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Pose:
        """Inverse of :meth:`to_dict`; raises ``ValueError`` naming the missing key."""
        try:
            return cls.from_xyz_quat(data["position"], data.get("quaternion", (0, 0, 0, 1)))
        except KeyError as exc:
            raise ValueError(f"pose needs a 'position' key, got keys {sorted(data)}") from exc

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Pose):
            return NotImplemented
        return bool(
            np.array_equal(self.position, other.position)
            and np.array_equal(self.quaternion, other.quaternion)
        )

    def __hash__(self) -> int:
        return hash((self.position.tobytes(), self.quaternion.tobytes()))

    def __repr__(self) -> str:
        p = ", ".join(f"{v:.6g}" for v in self.position)
        q = ", ".join(f"{v:.6g}" for v in self.quaternion)
        return f"Pose(position=[{p}], quaternion=[{q}])"


def pose_from_sequence(values: Sequence[float]) -> Pose:
    """Pose from seven numbers ``[x, y, z, qx, qy, qz, qw]`` (or three: identity rotation)."""
    if len(values) == 3:
        return Pose.from_xyz_quat(values)
    if len(values) == 7:
        return Pose.from_xyz_quat(values[:3], values[3:])
    raise ValueError(f"a pose needs 3 or 7 numbers [x, y, z(, qx, qy, qz, qw)], got {len(values)}")
