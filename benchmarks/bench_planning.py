"""Motion-planning benchmarks: IK, collision check, RRTConnect pick approach.

Run:  python benchmarks/bench_planning.py [--repeat 20] [--samples 500] [--check]

Prints a table of median / best times and the targets (2-core machine, constants
``TARGET_*`` below): collision check (self + 10 boxes) <= 50 µs, IK <= 2 ms median,
RRTConnect pick approach around an obstacle in the example workcell <= 20 ms median (of
20 seeds). ``--check`` exits 1 when a target is missed. The rows "is_valid_exact" time the check
without the AABB pre-filter (every pair to coal) for comparison.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import coal
import numpy as np
from rich.console import Console

from fof_framework.geometry import Pose
from fof_framework.kb import KnowledgeBase
from fof_framework.planning import Q_HOME, CollisionScene, MotionPlanner, RobotModel
from fof_framework.resources import example_workcell

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import print_table

DOWN = (1.0, 0.0, 0.0, 0.0)
TARGET_IK = 2e-3
"""IK of a random reachable pose, median, s."""
TARGET_CHECK = 50e-6
"""Collision check of the arm + 10 boxes, median, s."""
TARGET_PLAN = 20e-3
"""RRTConnect pick approach around an obstacle (incl. dense re-check), median, s."""


def stats(times: list[float]) -> tuple[float, float]:
    return statistics.median(times), min(times)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeat", type=int, default=20, help="planning queries (seeds)")
    parser.add_argument("--samples", type=int, default=500, help="random q for the checks")
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    console = Console(width=110)
    rows: list[tuple[str, float, float, float | None]] = []
    kb = KnowledgeBase()
    kb.load(example_workcell())
    model = RobotModel(base_pose=kb.world_pose("vw:robot"))
    rng = np.random.default_rng(0)

    # IK: random reachable TCP poses, from home
    times = []
    for k in range(max(1, args.samples // 2)):
        target = model.tcp(model.random_q(rng))
        start = time.perf_counter()
        model.ik(target, rng=k)
        times.append(time.perf_counter() - start)
    rows.append(("IK, random reachable pose (DLS + restarts)", *stats(times), TARGET_IK))

    # collision check: self + 10 boxes
    base = model.base_pose.position
    boxes = [
        (
            f"box{k}",
            coal.Box(0.1, 0.1, 0.1),
            Pose.from_xyz_quat(
                base + np.array([rng.uniform(0.3, 0.7), rng.uniform(-0.5, 0.5), 0.05])
            ),
        )
        for k in range(10)
    ]
    scene10 = CollisionScene(model, boxes)
    qs = [model.random_q(rng) for _ in range(max(2, args.samples))]
    valid_qs = [q for q in qs if scene10.is_valid(q)] or qs
    for label, sample in (("random q", qs), ("valid q only (all pairs)", valid_qs)):
        for check, suffix, target in (
            (scene10.is_valid, "", TARGET_CHECK),
            (scene10.is_valid_exact, "_exact", None),
        ):
            times = []
            for q in sample:
                start = time.perf_counter()
                check(q)
                times.append(time.perf_counter() - start)
            rows.append((f"is_valid{suffix}, self + 10 boxes, {label}", *stats(times), target))
    times = []
    for q in valid_qs[:200]:
        start = time.perf_counter()
        scene10.distance(q)
        times.append(time.perf_counter() - start)
    rows.append(("distance, self + 10 boxes", *stats(times), None))

    # planning: home -> pre-grasp above vw:housing_3 around an obstacle, example workcell
    scene = CollisionScene.from_kb(kb, model)
    for check, suffix in ((scene.is_valid, ""), (scene.is_valid_exact, "_exact")):
        times = []
        for q in valid_qs[:200]:
            start = time.perf_counter()
            check(q)
            times.append(time.perf_counter() - start)
        rows.append(
            (f"is_valid{suffix}, example workcell ({len(scene.pairs)} pairs)", *stats(times), None)
        )
    housing = scene.object_pose("vw:housing_3").position
    pre = Pose.from_xyz_quat(housing + np.array([0.0, 0.0, 0.12]), DOWN)
    goal = model.ik(pre, Q_HOME, name="vw:housing_3 pre-grasp")
    mid = (model.tcp(Q_HOME).position + pre.position) / 2
    scene.add_object("obstacle", coal.Box(0.15, 0.03, 0.15), Pose.from_xyz_quat(mid))
    times, checks = [], []
    for seed in range(args.repeat):
        planner = MotionPlanner(model, scene, seed=seed)
        start = time.perf_counter()
        planner.plan(Q_HOME, goal)
        times.append(time.perf_counter() - start)
        checks.append(planner.last_stats["checks"])
    rows.append(
        (
            f"RRTConnect pick approach, obstacle (median of {args.repeat})",
            *stats(times),
            TARGET_PLAN,
        )
    )
    console.print(f"median validity checks per query: {statistics.median(checks):.0f}")

    failed = print_table(console, "fof_framework planning benchmarks", rows)
    return 1 if failed and args.check else 0


if __name__ == "__main__":
    raise SystemExit(main())
