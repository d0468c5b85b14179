"""Trajectory-learning benchmarks: GMR, time-based GMM fit, DMP fit and rollout.

Run:  python benchmarks/bench_learning_gmr.py [--steps 1000] [--components 10] [--repeat 20]
      [--check]

The data are synthetic 15-column demonstrations (thesis Eq. 3.3: position, quaternion
xyzw, wrench, gripper, grasp status; 50 Hz), three of them, each ``--components``
seconds long, so the default time-based GMM has ``--components`` components (thesis
7.2.3: one per second) in 16 dimensions (time + 15).

* GMR of ``--steps`` query times (mean and covariance, thesis Eq. 3.5-3.6, 7.4): target
  ≤ 15 ms on the 2-core reference machine (issue target), ours
  (``fof_framework.learning.gmr.TimeGMM.gmr``) side by side with the ``gmr`` package on
  the same mixture (same weights, means, covariances): its vectorised ``GMM.predict``
  gives only the means, the covariances need ``GMM.condition(...).to_mvn()`` per step.
  The ``gmr`` package runs with BLAS on one thread, as ours does (on a loaded 2-core
  machine waking BLAS threads costs milliseconds per call).
* ``TimeGMM.fit`` (k-means + EM, scikit-learn).
* ``PositionDMP`` / ``OrientationDMP`` fit and rollout of the GMR trajectory, next to
  ``movement_primitives``' ``DMP`` / ``CartesianDMP`` (``imitate`` / ``open_loop``, its
  compiled step functions) when it is installed (it needs ``pytransform3d`` too).

Missing comparison packages are named and skipped. ``--check`` exits 1 when a target is
missed.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from rich.console import Console
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import measure, print_table
from fof_framework.learning.dmp import OrientationDMP, PositionDMP
from fof_framework.learning.gmr import TimeGMM

TARGET_GMR = 15e-3
"""GMR over 1 000 steps, 10 components, 16-D (mean + covariance), s."""

Row = tuple[str, float, float, float | None]


def synthetic_demos(seconds: float, count: int = 3, rate: float = 50.0) -> list[np.ndarray]:
    """``count`` noisy 15-column demonstrations of a pick-like motion, ``seconds`` long."""
    rng = np.random.default_rng(0)
    n = round(seconds * rate) + 1
    s = np.linspace(0.0, 1.0, n)
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5
    demos = []
    for _ in range(count):
        x = np.zeros((n, 15))
        x[:, 0] = 0.4 * mj + 0.02 * np.sin(6 * np.pi * s)
        x[:, 1] = -0.2 * mj + 0.01 * rng.normal()
        x[:, 2] = 0.3 + 0.15 * np.sin(np.pi * s) ** 2 - 0.25 * mj
        # the tool pointing down (180° about x) turned by up to 0.8 rad about world z
        half = 0.5 * 0.8 * mj
        x[:, 3] = np.cos(half)
        x[:, 4] = np.sin(half)
        x[:, 7:10] = rng.normal(0.0, 0.3, (n, 3))
        x[:, 9] += -8.0 * (s > 0.8)
        x[:, 10:13] = rng.normal(0.0, 0.02, (n, 3))
        x[:, 13] = np.where(s < 0.85, 1.0, 0.2)
        x[:, 14] = -1.0  # no object during the whole free motion: a constant column
        x[:, :3] += rng.normal(0.0, 1e-3, (n, 3))
        demos.append(x)
    return demos


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=1000, help="GMR query steps")
    parser.add_argument("--components", type=int, default=10, help="GMM components (= s)")
    parser.add_argument("--repeat", type=int, default=20, help="repetitions per measurement")
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    console = Console(width=120)
    repeat = max(1, args.repeat)
    demos = synthetic_demos(float(args.components))
    n = len(demos[0])
    rows: list[Row] = []

    model = TimeGMM().fit(demos)
    k, d = model.n_components_, model.n_outputs_
    console.print(
        f"{len(demos)} demonstrations × {n} samples × 15 columns; TimeGMM: {k} components, "
        f"{1 + d}-D, EM converged={model.converged_} in {model.n_iter_} iterations"
    )
    t = np.linspace(model.time_range_[0], model.time_range_[1], args.steps)
    size = f"{args.steps} steps × {k} comp × {1 + d}-D"
    rows.append(
        (f"GMR {size}, ours (mean + cov)", *measure(lambda: model.gmr(t), repeat), TARGET_GMR)
    )
    rows.append((f"GMR {size}, ours (mean only)", *measure(lambda: model.predict(t), repeat), None))
    try:
        import gmr as gmr_package
    except ImportError:
        console.print("[yellow]the gmr package is not installed: only ours is timed[/]")
    else:
        ref = gmr_package.GMM(
            n_components=k,
            priors=model.weights_,
            means=model.means_,
            covariances=model.covariances_,
        )

        def ref_predict() -> object:
            return ref.predict(np.array([0]), t[:, None])

        def ref_mean_cov() -> object:
            out = []
            for ti in t:
                mvn = ref.condition(np.array([0]), np.array([ti])).to_mvn()
                out.append((mvn.mean, mvn.covariance))
            return out

        with threadpool_limits(limits=1, user_api="blas"):
            rows.append(
                (
                    f"GMR {size}, gmr package predict (mean only)",
                    *measure(ref_predict, repeat),
                    None,
                )
            )
            rows.append(
                (
                    f"GMR {size}, gmr package per-step condition + to_mvn",
                    *measure(ref_mean_cov, max(1, repeat // 10)),
                    None,
                )
            )

    rows.append(
        (
            f"TimeGMM.fit {len(demos)} × {n} samples, {k} comp",
            *measure(lambda: TimeGMM().fit(demos), max(1, repeat // 4)),
            None,
        )
    )

    # DMPs learn the GMR trajectory (thesis 6.3.2)
    times = np.arange(n) / 50.0
    y = model.predict(times, quaternion=slice(3, 7))
    pos, quat = y[:, :3], y[:, 3:7]
    pdmp = PositionDMP().fit(times, pos)
    odmp = OrientationDMP().fit(times, quat)
    nb = pdmp.n_basis
    goal = pos[-1] + np.array([0.05, -0.03, 0.02])
    dmp_rows: list[tuple[str, Callable[[], object], int]] = [
        (f"PositionDMP.fit {n} samples, {nb} basis", lambda: PositionDMP().fit(times, pos), repeat),
        ("PositionDMP.rollout (new goal)", lambda: pdmp.rollout(goal=goal), repeat),
        (
            f"OrientationDMP.fit {n} samples, {nb} basis",
            lambda: OrientationDMP().fit(times, quat),
            repeat,
        ),
        ("OrientationDMP.rollout", odmp.rollout, repeat),
    ]
    try:
        from movement_primitives.dmp import DMP, CartesianDMP
    except ImportError as exc:
        console.print(f"[yellow]movement_primitives is not usable ({exc}): only ours is timed[/]")
    else:
        duration = float(times[-1])
        wxyz = quat[:, [3, 0, 1, 2]]
        mp_pos = DMP(n_dims=3, execution_time=duration, dt=0.02, n_weights_per_dim=nb)
        mp_pos.imitate(times, pos)
        mp_cart = CartesianDMP(execution_time=duration, dt=0.02, n_weights_per_dim=nb)
        mp_cart.imitate(times, np.hstack([pos, wxyz]))

        def mp_pos_fit() -> None:
            DMP(n_dims=3, execution_time=duration, dt=0.02, n_weights_per_dim=nb).imitate(
                times, pos
            )

        def mp_pos_rollout() -> object:
            mp_pos.configure(goal_y=goal)
            return mp_pos.open_loop()

        def mp_cart_fit() -> None:
            CartesianDMP(execution_time=duration, dt=0.02, n_weights_per_dim=nb).imitate(
                times, np.hstack([pos, wxyz])
            )

        dmp_rows += [
            ("movement_primitives DMP.imitate", mp_pos_fit, repeat),
            ("movement_primitives DMP.open_loop (new goal)", mp_pos_rollout, repeat),
            ("movement_primitives CartesianDMP.imitate (pos+rot)", mp_cart_fit, repeat),
            (
                "movement_primitives CartesianDMP.open_loop (pos+rot)",
                mp_cart.open_loop,
                max(1, repeat // 4),
            ),
        ]
    for name, fn, reps in dmp_rows:
        rows.append((name, *measure(fn, reps), None))

    failed = print_table(console, "fof_framework trajectory learning (GMR, GMM, DMP)", rows)
    return 1 if failed and args.check else 0


if __name__ == "__main__":
    raise SystemExit(main())
