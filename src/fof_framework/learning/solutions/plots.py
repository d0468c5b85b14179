"""Plots of learned solutions and of their runs, in the style of thesis Figs. 7.7–7.15.

* :func:`plot_solutions`: per solution the commanded vertical force ± 2σ with the
  demonstrations it was learned from, and the gripper width and grasp status.
* :func:`plot_run`: one execution — measured and commanded vertical force with the ± 2σ
  band of the running solution (top), the monitored errors D_M, D_p, D_f, D_g, D_h with
  ε (bottom), vertical bars at every switch and anomaly (Figs. 7.9, 7.12, 7.14, 7.15).

matplotlib with the Agg backend (no display needed).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ...demo.model import FORCE, GRASP, GRIPPER

__all__ = ["plot_run", "plot_solutions", "run_distances"]

FZ = FORCE.start + 2
"""Column of the vertical force f_z."""

EVENT_COLOUR = "#7b2d8e"
"""Colour of the vertical bars at switches and anomalies (the thesis' purple)."""


def _figure(rows: int) -> tuple[Any, Any]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.6 * rows), sharex=True, squeeze=False)
    return fig, axes[:, 0]


def _save(fig: Any, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_solutions(learned: Any, demonstrations: Sequence[ArrayLike], folder: Path) -> list[Path]:
    """One PNG per solution: ``solution_<name>.png`` (see the module docstring)."""
    written = []
    rate = learned.sample_rate
    for solution in learned.pool:
        fig, (force, gripper) = _figure(2)
        mean = solution.mean
        sigma = np.sqrt(np.clip(solution.action.covariance_[:, FZ, FZ], 0.0, None))
        t = np.arange(len(mean)) / rate
        for i in solution.demonstrations:
            demo = np.asarray(demonstrations[i])
            force.plot(np.arange(len(demo)) / rate, demo[:, FZ], color="0.7", lw=0.8)
        force.fill_between(t, mean[:, FZ] - 2 * sigma, mean[:, FZ] + 2 * sigma, color="#b5e3b5")
        force.plot(t, mean[:, FZ], color="k", lw=1.4, label="μ (commanded)")
        force.set_ylabel("f_z (N)")
        force.set_title(f"solution {solution.name}: {len(solution.demonstrations)} demonstrations")
        force.legend(loc="upper right")
        gripper.plot(t, mean[:, GRIPPER], label="g (opening)")
        gripper.plot(t, mean[:, GRASP], label="h (grasp status)")
        gripper.set_xlabel("t (s)")
        gripper.legend(loc="upper right")
        written.append(_save(fig, folder / f"solution_{solution.name}.png"))
    return written


def run_distances(learned: Any, log: Sequence[Mapping[str, Any]]) -> dict[str, np.ndarray]:
    """Per control step of a run: D_M and each modality's distance to the state the
    running solution commanded (NaN during an approach), as the monitor computed them."""
    names = learned.pool[0].factors.names
    out = {name: np.full(len(log), np.nan) for name in ("M", *names)}
    by_solution: dict[str, list[int]] = {}
    for k, row in enumerate(log):
        if row["index"] is not None:
            by_solution.setdefault(row["solution"], []).append(k)
    for name, rows in by_solution.items():
        factors = learned.pool[learned.pool.index(name)].factors
        states = np.array([log[k]["measured"] for k in rows])
        indices = np.array([log[k]["index"] for k in rows])
        distances = factors.distances(states, indices)
        out["M"][rows] = distances.total
        for modality in names:
            out[modality][rows] = distances[modality]
    return out


def plot_run(
    learned: Any,
    log: Sequence[Mapping[str, Any]],
    trace: Sequence[Any],
    path: Path,
    *,
    title: str = "",
    threshold: float | None = None,
) -> Path:
    """Figs. 7.7–7.15 for one run (see the module docstring); returns ``path``."""
    rate = learned.sample_rate
    t = np.array([row["step"] for row in log], dtype=float) / rate
    measured = np.array([row["measured"] for row in log])
    commanded = np.array([row["command"] for row in log])
    sigma = np.full(len(log), np.nan)
    for k, row in enumerate(log):
        if row["index"] is not None:
            cov = learned.pool[learned.pool.index(row["solution"])].action.covariance_
            sigma[k] = np.sqrt(max(float(cov[row["index"], FZ, FZ]), 0.0))
    fig, (force, errors) = _figure(2)
    band = commanded[:, FZ]
    force.fill_between(t, band - 2 * sigma, band + 2 * sigma, color="#b5e3b5", label="± 2σ")
    force.plot(t, commanded[:, FZ], color="k", lw=1.2, label="μ (commanded)")
    force.plot(t, measured[:, FZ], color="#d9541e", lw=1.0, label="m (measured)")
    force.set_ylabel("f_z (N)")
    force.set_title(title)
    force.legend(loc="upper right", fontsize=8)
    distances = run_distances(learned, log)
    labels = {"M": "D_M", "p": "D_p", "f": "D_f", "g": "D_g", "h": "D_h"}
    for name, label in labels.items():
        if name in distances:
            errors.plot(t, distances[name], lw=1.4 if name == "M" else 0.9, label=label)
    eps = learned.threshold if threshold is None else threshold
    if np.isfinite(eps):
        errors.axhline(eps, color="r", ls="--", lw=0.8, label="ε")
    errors.set_yscale("symlog", linthresh=1.0)
    errors.set_ylim(bottom=0.0)
    errors.set_ylabel("error (Mahalanobis)")
    errors.set_xlabel("t (s)")
    for entry in trace:
        if entry.kind in ("switch", "stop_on_error"):
            for axis in (force, errors):
                axis.axvline(entry.time, color=EVENT_COLOUR, lw=2.0, alpha=0.7)
            errors.annotate(
                f"{entry.kind}: {entry.previous} → {entry.solution or 'stop'}",
                (entry.time, 1.0),
                fontsize=7,
                color=EVENT_COLOUR,
            )
    errors.legend(loc="upper right", fontsize=8, ncol=3)
    return _save(fig, path)
