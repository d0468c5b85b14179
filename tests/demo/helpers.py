"""Synthetic valid demonstrations for the demo tests."""

from __future__ import annotations

import numpy as np


def rotation_z(angles: np.ndarray) -> np.ndarray:
    """(N, 4) quaternions (x, y, z, w) for rotations by ``angles`` about z."""
    half = np.asarray(angles) / 2.0
    return np.stack([0 * half, 0 * half, np.sin(half), np.cos(half)], axis=1)


def samples(n: int = 100, rate: float = 50.0, seed: int = 0) -> np.ndarray:
    """A valid (n, 15) demonstration: a line, a z rotation, a press, gripper closing."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate
    data = np.zeros((n, 15))
    data[:, 0] = 0.4 + 0.1 * t
    data[:, 1] = -0.2 * t
    data[:, 2] = 0.3 - 0.05 * t
    data[:, 3:7] = rotation_z(0.5 * t)
    data[:, 7:13] = rng.normal(scale=2.0, size=(n, 6))
    data[:, 9] -= np.where(t > t[-1] / 2, 10.0, 0.0)
    data[:, 13] = np.linspace(1.0, 0.0, n)
    data[:, 14] = np.where(t < t[-1] / 3, -1.0, np.where(t < 2 * t[-1] / 3, 0.0, 1.0))
    return data
