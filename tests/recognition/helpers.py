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


def _phase(kind: str, n: int, rng: np.random.Generator, state: dict) -> np.ndarray:
    """``n`` samples of one skill of a synthetic whole task, continuing ``state`` (the
    position, the opening g and the grasp status h)."""
    rows = np.zeros((n, 15))
    rows[:, 6] = 1.0  # identity orientation (xyzw)
    p = state["p"]
    g0, h0 = state["g"], state["h"]
    if kind == "move":
        step = rng.normal(0.0, 1.0, 3)
        step *= rng.uniform(0.002, 0.006) / np.linalg.norm(step)
        path = p + np.outer(np.sin(np.linspace(0, np.pi, n)) ** 2, step).cumsum(axis=0)
        rows[:, :3] = path
        rows[:, 13], rows[:, 14] = g0, h0
    elif kind in ("press", "slide"):
        force = rng.uniform(8.0, 20.0)
        profile = np.sin(np.linspace(0, np.pi, n)) ** 0.5 * force
        rows[:, 9] = -profile
        if kind == "slide":
            v = rng.uniform(0.0015, 0.003)
            rows[:, :3] = p + np.outer(np.arange(n) * v, [1.0, 0.0, 0.0])
            rows[:, 7] = -0.4 * profile
        else:
            rows[:, :3] = p
        rows[:, 13], rows[:, 14] = g0, h0
    else:  # gripper skills: still, the fingers move for 15 samples, then settle
        target = {"open_gripper": 0.75, "place": 0.75, "pick": 0.5, "close_gripper": 0.0}[kind]
        settled = {"open_gripper": -1, "place": -1, "pick": 1, "close_gripper": -1}[kind]
        rows[:, :3] = p
        moving = min(15, n - 1)
        rows[:, 13] = np.concatenate(
            [np.linspace(g0, target, moving + 1)[1:], np.full(n - moving, target)]
        )
        rows[:, 14] = np.where(np.arange(n) < moving, 0, settled)
        state["g"], state["h"] = target, settled
    rows[:, 7:13] += rng.normal(scale=0.15, size=(n, 6))
    state["p"] = rows[-1, :3].copy()
    return rows


SYNTHETIC_TASK = (
    "move", "open_gripper", "move", "pick", "move", "press", "move", "slide", "move",
    "place", "move",
)  # fmt: skip


def whole_task(seed: int, plan: tuple[str, ...] = SYNTHETIC_TASK) -> Demonstration:
    """A synthetic whole-task demonstration following ``plan`` (labels per sample), no
    simulator: free moves, gripper skills, presses and slides, with sensor noise."""
    rng = np.random.default_rng(seed)
    state = {"p": np.array([0.3, 0.0, 0.9]), "g": 0.0, "h": -1}
    parts, labels = [], []
    for kind in plan:
        gripper = kind in ("pick", "place", "open_gripper", "close_gripper")
        n = int(rng.integers(15, 17)) if gripper else int(rng.integers(40, 90))
        parts.append(_phase(kind, n, rng, state))
        labels += [kind] * n
    return Demonstration(np.vstack(parts), labels=labels, name=f"task{seed}")
