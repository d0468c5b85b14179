"""Sequential batch programming benchmarks: monitoring step, learning, switching (7.2).

Run:  python benchmarks/bench_monitoring.py [--seconds 10] [--demos 4] [--repeat 20]
      [--check]

The data are synthetic 15-column demonstrations (thesis Eq. 3.3, 50 Hz) of a pick and
place whose carried weight decides the solution (the weight-sorting task of 7.2.5):
``--demos`` demonstrations of each of two behaviours, ``--seconds`` long (default 10 s:
500 steps, so the time-based GMM has 10 components in 16 dimensions, thesis 7.2.3).

* ``Monitor.step``: µs per control step of the online monitoring (Eq. 7.2 over the whole
  state plus the six modality distances, threshold, consecutive count), measured over a
  whole execution of one solution, numba kernel and numpy fallback. Target ≤ 10 µs per
  step (a 1 kHz control loop, Fig. 7.3, leaves 1 ms; the monitor takes 1 % of it).
* ``Scheduler.step``: one step of Algorithm 7 around it (command, monitor, advance).
* the precomputation of the inverse Cholesky factors, the vectorised offline distances,
  the search for the closest state of Eqs. 7.5/7.7, the approach (all per solution).
* learning: ``ProbabilisticAction.fit`` of ``--demos`` aligned demonstrations (k-means +
  EM + GMR + regularisation, 7.2.3), GMR alone, the clustering of the batch (z-transform,
  DTW matrix, single linkage, alignment, 7.2.2) and the whole pool.

Every function is called once before it is timed (numba compiles on first use).
``--check`` exits 1 when a target is missed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from rich.console import Console

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import measure, print_table
from fof_framework.constants import SAMPLE_RATE
from fof_framework.demo.model import FORCE, GRASP, GRIPPER, POSITION, QUATERNION, TORQUE
from fof_framework.learning.signal import butter_lowpass
from fof_framework.learning.solutions import monitor as monitor_module
from fof_framework.learning.solutions.action import ProbabilisticAction
from fof_framework.learning.solutions.clustering import SolutionClustering
from fof_framework.learning.solutions.monitor import MahalanobisFactors, Monitor
from fof_framework.learning.solutions.scheduler import (
    Scheduler,
    SolutionPool,
    approach,
    closest_state,
)

TARGET_STEP = 10e-6
"""One monitoring step (Eq. 7.2 and the modality distances), s."""

Row = tuple[str, float, float, float | None]
WRENCH = slice(FORCE.start, TORQUE.stop)


def _smooth(s: np.ndarray, a: float, b: float) -> np.ndarray:
    u = np.clip((s - a) / (b - a), 0.0, 1.0)
    return 10 * u**3 - 15 * u**4 + 6 * u**5


def carton_demo(
    weight: float, goal_y: float, seconds: float, rng: np.random.Generator
) -> np.ndarray:
    """A pick and place of a carton of ``weight`` N to ``(0.5, goal_y, 0.2)``."""
    n = round(seconds * SAMPLE_RATE)
    s = np.linspace(0.0, 1.0, n)
    s = s + rng.uniform(-0.1, 0.1) * s * (1.0 - s)  # timing differs between demonstrations
    start, pick, goal = (
        np.array([0.3, 0.0, 0.3]),
        np.array([0.4, 0.0, 0.05]),
        np.array([0.5, goal_y, 0.2]),
    )
    x = np.zeros((n, 15))
    x[:, POSITION] = (
        start
        + _smooth(s, 0.0, 0.35)[:, None] * (pick - start)
        + _smooth(s, 0.5, 1.0)[:, None] * (goal - pick)
    )
    x[:, QUATERNION] = [1.0, 0.0, 0.0, 0.0]
    x[:, GRIPPER] = 1.0 - 0.7 * _smooth(s, 0.36, 0.42)
    x[:, GRASP] = np.where(s < 0.36, -1.0, np.where(s < 0.42, 0.0, 1.0))
    hang = (x[:, GRASP] > 0.5) * np.clip((x[:, 2] - 0.05) / 0.02, 0.0, 1.0)
    x[:, FORCE.stop - 1] = weight * hang
    x[:, POSITION] += rng.normal(0.0, 3e-3, 3) + rng.normal(0.0, 5e-4, (n, 3))
    noise = np.column_stack([rng.normal(0.0, 0.2, (n, 3)), rng.normal(0.0, 0.02, (n, 3))])
    x[:, WRENCH] += butter_lowpass(noise, 1.0, SAMPLE_RATE)  # thesis 7.1.5
    return x


def batch(count: int, seconds: float) -> list[np.ndarray]:
    """``count`` full and ``count`` empty carton demonstrations, interleaved."""
    rng = np.random.default_rng(0)
    out = []
    for _ in range(count):
        out.append(carton_demo(-10.0, 0.3, seconds * rng.uniform(0.95, 1.05), rng))
        out.append(carton_demo(-1.5, -0.3, seconds * rng.uniform(0.95, 1.05), rng))
    return out


def _per_step(fn: object, steps: int, repeat: int) -> tuple[float, float]:
    median, best = measure(fn, repeat)  # type: ignore[arg-type]
    return median / steps, best / steps


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seconds", type=float, default=10.0, help="demonstration length, s")
    parser.add_argument("--demos", type=int, default=4, help="demonstrations per behaviour")
    parser.add_argument("--repeat", type=int, default=20, help="repetitions per measurement")
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    console = Console(width=120)
    repeat = max(1, args.repeat)
    demos = batch(max(1, args.demos), max(1.0, args.seconds))
    rows: list[Row] = []

    clustering = SolutionClustering(2, min_scale="noise").fit(demos)
    aligned = clustering.aligned(0)
    assert isinstance(aligned, np.ndarray)
    action = ProbabilisticAction().fit(aligned)
    assert action.gmm_ is not None
    n = action.n_samples
    console.print(
        f"{len(demos)} demonstrations (2 behaviours) × ~{len(demos[0])} samples × 15 columns; "
        f"solution 0: {aligned.shape[0]} aligned demonstrations × {n} steps, TimeGMM "
        f"{action.gmm_.n_components_} components, 16-D; monitor backend: "
        f"{monitor_module.backend()}"
    )

    # -- monitoring -------------------------------------------------------------------------
    factors = MahalanobisFactors.from_action(action)
    run = aligned[0] + np.random.default_rng(1).normal(0.0, 1e-4, aligned[0].shape)

    def execute(monitor: Monitor) -> None:
        monitor.reset()
        step = monitor.step
        for t in range(n):
            step(run[t], t)

    numba_monitor = Monitor(factors, threshold=1e9)
    execute(numba_monitor)  # compile
    rows.append(
        (
            f"Monitor.step ({monitor_module.backend()}), per step, D_M + 6 modalities",
            *_per_step(lambda: execute(numba_monitor), n, repeat),
            TARGET_STEP,
        )
    )
    with monitor_module._numpy_fallback():
        numpy_monitor = Monitor(factors, threshold=1e9)
    rows.append(
        (
            "Monitor.step (numpy fallback), per step",
            *_per_step(lambda: execute(numpy_monitor), n, max(1, repeat // 4)),
            None,
        )
    )

    pool = SolutionPool.from_demonstrations(
        demos, 2, names=["full", "empty"], clustering={"min_scale": "noise"}
    )

    def schedule() -> None:
        scheduler = Scheduler(pool, nominal="full", threshold=1e9)
        while scheduler.status == "running":
            command = scheduler.command
            assert command is not None
            scheduler.step(command)

    schedule()
    rows.append(
        (
            "Scheduler.step (command + monitor + advance), per step",
            *_per_step(schedule, pool[0].n_samples, repeat),
            None,
        )
    )
    rows.append(
        (
            f"MahalanobisFactors (inverse Cholesky, 7 blocks × {n} steps)",
            *measure(lambda: MahalanobisFactors.from_action(action), repeat),
            None,
        )
    )
    rows.append(
        (
            f"distances() vectorised, {n} steps",
            *measure(lambda: factors.distances(run), repeat),
            None,
        )
    )
    erroneous = pool[1].mean[n // 2] + 0.01
    rows.append(
        (
            f"closest_state (Eqs. 7.5/7.7) over {pool[0].n_samples} steps",
            *measure(lambda: closest_state(pool[0].factors, erroneous), repeat),
            None,
        )
    )
    rows.append(
        (
            "approach (10 cm, 90°)",
            *measure(
                lambda: approach(
                    pool[0].mean[0],
                    np.r_[pool[0].mean[0, :3] + 0.1, 0.0, 0.0, 0.7071, 0.7071, np.zeros(8)],
                ),
                repeat,
            ),
            None,
        )
    )

    # -- learning ---------------------------------------------------------------------------
    gmm = action.gmm_
    rows.append(
        (
            f"TimeGMM.gmr {n} steps × {gmm.n_components_} comp × 16-D",
            *measure(lambda: gmm.gmr(action.times_, quaternion=QUATERNION), repeat),
            None,
        )
    )
    rows.append(
        (
            f"ProbabilisticAction.fit {aligned.shape[0]} demos × {n} × 15 (EM + GMR)",
            *measure(lambda: ProbabilisticAction().fit(aligned), max(1, repeat // 4)),
            None,
        )
    )
    rows.append(
        (
            f"SolutionClustering.fit {len(demos)} demos, S = 2",
            *measure(
                lambda: SolutionClustering(2, min_scale="noise").fit(demos), max(1, repeat // 4)
            ),
            None,
        )
    )
    rows.append(
        (
            f"SolutionPool.from_demonstrations {len(demos)} demos, S = 2",
            *measure(
                lambda: SolutionPool.from_demonstrations(
                    demos, 2, clustering={"min_scale": "noise"}
                ),
                max(1, repeat // 4),
            ),
            None,
        )
    )

    failed = print_table(console, "fof_framework sequential batch programming (7.2)", rows)
    return 1 if failed and args.check else 0


if __name__ == "__main__":
    raise SystemExit(main())
