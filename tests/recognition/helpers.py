"""Synthetic features and demonstrations shared by the recognition tests."""

from __future__ import annotations

import numpy as np

from fof_framework.demo import Demonstration
from fof_framework.demo.io import KROCO_LABELS


def blobs(n_per_class: int = 15, n_features: int = 30, spread: float = 0.5, seed: int = 0):
    """Eight well-separated Gaussian blobs, one per KROCO label: (X, y, centers)."""
    rng = np.random.default_rng(seed)
    centers = rng.normal(0.0, 5.0, size=(len(KROCO_LABELS), n_features))
    X = np.vstack([c + rng.normal(0.0, spread, (n_per_class, n_features)) for c in centers])
    y = np.repeat(np.array(KROCO_LABELS, dtype=object), n_per_class)
    return X, y, centers


def contact_demo(kind: str, seed: int, tool: str = "t0") -> Demonstration:
    """A synthetic single-contact demonstration: a still press, or a slide along x."""
    rng = np.random.default_rng(seed)
    n = 150
    data = np.zeros((n, 15))
    data[:, 6] = 1.0
    data[:, 14] = -1.0
    data[:, 13] = 0.0
    contact = slice(40, 40 + int(rng.integers(40, 70)))
    force = rng.uniform(8.0, 20.0)
    data[contact, 9] = -force
    if kind == "press_and_slide":
        steps = np.zeros(n)
        steps[contact] = rng.uniform(0.001, 0.002)
        data[:, 0] = np.cumsum(steps)
        data[contact, 7] = -0.3 * force  # friction against the motion
    data[:, 7:13] += rng.normal(scale=0.2, size=(n, 6))
    return Demonstration(data, label=kind, tool=tool, environment="table", name=f"{kind}{seed}")


def contact_set(n: int = 12) -> list[Demonstration]:
    """``n`` presses and ``n`` press-and-slides, alternating between two tools."""
    return [
        contact_demo(k, s, tool=f"t{s % 2}") for k in ("press", "press_and_slide") for s in range(n)
    ]
