"""Kinematic and wrench helpers for demonstration arrays (pure numpy).

Quaternions are (x, y, z, w) and unit; all quantities are in the world frame.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..constants import SAMPLE_RATE


def _dt(rate: float) -> float:
    if not rate > 0:
        raise ValueError(f"sample rate must be positive, got {rate}")
    return 1.0 / rate


def linear_velocity(position: ArrayLike, rate: float = SAMPLE_RATE) -> NDArray:
    """Linear velocity (N, 3), m/s, of positions (N, 3), m, sampled at ``rate`` Hz.

    Central differences inside, one-sided at the ends (``numpy.gradient``); N >= 2.
    """
    p = np.asarray(position, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 2:
        raise ValueError(f"positions must have shape (N >= 2, 3), got {p.shape}")
    return np.gradient(p, _dt(rate), axis=0)


def _multiply(a: NDArray, b: NDArray) -> NDArray:
    """Row-wise Hamilton product a ⊗ b of (M, 4) quaternions (x, y, z, w)."""
    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=1,
    )


def rotation_vector(q: ArrayLike) -> NDArray:
    """Rotation vectors (M, 3), rad (axis × angle, angle in [0, π]), of quaternions (M, 4)."""
    q = np.asarray(q, dtype=float)
    q = np.where(q[:, 3:4] < 0.0, -q, q)
    v = q[:, :3]
    s = np.linalg.norm(v, axis=1)
    angle = 2.0 * np.arctan2(s, q[:, 3])
    scale = np.where(s > 1e-12, angle / np.where(s > 1e-12, s, 1.0), 2.0)
    return v * scale[:, None]


def angular_velocity(quaternion: ArrayLike, rate: float = SAMPLE_RATE) -> NDArray:
    """World-frame angular velocity (N, 3), rad/s, of orientations (N, 4) (x, y, z, w).

    ω_t = log(q_{t+1} ⊗ q_{t−1}*) / (2 Δt) inside, one-sided at the ends; exact for a
    constant-rate rotation (rate below π / (2 Δt)). N >= 2.
    """
    q = np.asarray(quaternion, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4 or len(q) < 2:
        raise ValueError(f"quaternions must have shape (N >= 2, 4), got {q.shape}")
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    dt = _dt(rate)
    conj = q * np.array([-1.0, -1.0, -1.0, 1.0])
    omega = np.empty((len(q), 3))
    if len(q) > 2:
        omega[1:-1] = rotation_vector(_multiply(q[2:], conj[:-2])) / (2.0 * dt)
    omega[0] = rotation_vector(_multiply(q[1:2], conj[0:1]))[0] / dt
    omega[-1] = rotation_vector(_multiply(q[-1:], conj[-2:-1]))[0] / dt
    return omega


def force_norm(force: ArrayLike) -> NDArray:
    """‖f‖ (N,), N, of forces (N, 3) (or of full samples (N, 15))."""
    f = np.asarray(force, dtype=float)
    if f.ndim == 2 and f.shape[1] == 15:
        f = f[:, 7:10]
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"forces must have shape (N, 3) or (N, 15), got {f.shape}")
    return np.linalg.norm(f, axis=1)


def torque_norm(torque: ArrayLike) -> NDArray:
    """‖τ‖ (N,), Nm, of torques (N, 3) (or of full samples (N, 15))."""
    t = np.asarray(torque, dtype=float)
    if t.ndim == 2 and t.shape[1] == 15:
        t = t[:, 10:13]
    if t.ndim != 2 or t.shape[1] != 3:
        raise ValueError(f"torques must have shape (N, 3) or (N, 15), got {t.shape}")
    return np.linalg.norm(t, axis=1)


__all__ = ["angular_velocity", "force_norm", "linear_velocity", "rotation_vector", "torque_norm"]
