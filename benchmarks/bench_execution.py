"""Execution benchmark: real-time factor of a task run headless, planning vs simulation.

Run:  python benchmarks/bench_execution.py [TASK] [--repeat 3] [--profile 25] [--check]

TASK defaults to tasks/pick_and_place.yaml. Each repeat opens a fresh session
(``open_session(task)``, untimed) and times ``session.run()``. Prints, per primitive name,
the robot time (from ``report.steps[*].primitives``) and the wall time (each
``Executor.run_primitive`` call timed with ``time.perf_counter``), then the wall time of
the components inside the run, attributed to the outermost timed call:

* planning: ``MotionPlanner.plan_to_pose`` / ``plan`` (IK of the goal + OMPL + re-check);
* IK (Cartesian paths): ``RobotModel.ik`` outside the planner;
* scene refresh: ``MotionServices.refresh`` after every skill (collision scene rebuild);
* simulation: ``robot.step`` (pybullet stepping and the robot's control law);
* other: the rest (executor loop, trajectory following, KB reads and writes).

Target (2-core machine): real-time factor (robot time / wall time of ``run()``)
>= 10 x (median over the repeats). ``--check`` exits 1 when it is missed or a run fails.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import statistics
import time
from collections import defaultdict
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

REPO = Path(__file__).resolve().parents[1]
DEFAULT_TASK = REPO / "tasks" / "pick_and_place.yaml"
TARGET_RTF = 10.0
"""Required real-time factor of a headless task run."""

COMPONENTS = ("planning", "IK (Cartesian paths)", "scene refresh", "simulation", "other")


class Clock:
    """Wall time per component; a call nested in a timed call counts for the outer one."""

    def __init__(self) -> None:
        self.totals: dict[str, float] = defaultdict(float)
        self.counts: dict[str, int] = defaultdict(int)
        self._depth = 0

    def wrap(self, fn: Callable[..., Any], component: str) -> Callable[..., Any]:
        def timed(*args: Any, **kwargs: Any) -> Any:
            if self._depth:
                return fn(*args, **kwargs)
            self._depth += 1
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.totals[component] += time.perf_counter() - start
                self.counts[component] += 1
                self._depth -= 1

        return timed


@contextmanager
def patched(obj: Any, name: str, value: Any) -> Iterator[None]:
    """Temporarily replace ``obj.name`` (class or instance attribute)."""
    missing = object()
    old = obj.__dict__.get(name, missing) if hasattr(obj, "__dict__") else missing
    setattr(obj, name, value)
    try:
        yield
    finally:
        if old is missing:
            delattr(obj, name)
        else:
            setattr(obj, name, old)


def run_once(task: Path, seed: int, profile: cProfile.Profile | None) -> dict[str, Any]:
    """Open a session, time ``session.run()`` and its components."""
    from contextlib import ExitStack

    from fof_framework.execution.session import open_session
    from fof_framework.planning import MotionPlanner, RobotModel

    opened = time.perf_counter()
    session = open_session(task, seed=seed)
    open_time = time.perf_counter() - opened
    clock = Clock()
    primitive_wall: list[tuple[str, float]] = []
    executor = session.executor
    run_primitive = executor.run_primitive

    def timed_primitive(call: Any) -> Any:
        start = time.perf_counter()
        try:
            return run_primitive(call)
        finally:
            primitive_wall.append((call.name, time.perf_counter() - start))

    try:
        with ExitStack() as stack:
            for cls, name, component in (
                (MotionPlanner, "plan_to_pose", "planning"),
                (MotionPlanner, "plan", "planning"),
                (RobotModel, "ik", "IK (Cartesian paths)"),
            ):
                stack.enter_context(patched(cls, name, clock.wrap(getattr(cls, name), component)))
            services = session.motion
            stack.enter_context(
                patched(services, "refresh", clock.wrap(services.refresh, "scene refresh"))
            )
            robot = session.robot
            stack.enter_context(patched(robot, "step", clock.wrap(robot.step, "simulation")))
            stack.enter_context(patched(executor, "run_primitive", timed_primitive))
            if profile is not None:
                profile.enable()
            try:
                report = session.run()
            finally:
                if profile is not None:
                    profile.disable()
    finally:
        session.close()
    robot_time = report.end_time - report.start_time
    per_primitive: dict[str, list[float]] = defaultdict(lambda: [0, 0.0, 0.0])
    records = [p for step in report.steps for p in step.primitives]
    for record, (name, wall) in zip(records, primitive_wall, strict=False):
        row = per_primitive[name]
        row[0] += 1
        row[1] += record.end_time - record.start_time
        row[2] += wall
    components = dict(clock.totals)
    components["other"] = report.wall_time - sum(components.values())
    return {
        "outcome": report.outcome,
        "reason": report.reason,
        "robot_time": robot_time,
        "wall_time": report.wall_time,
        "rtf": report.real_time_factor,
        "open_time": open_time,
        "components": components,
        "counts": dict(clock.counts),
        "primitives": dict(per_primitive),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("task", nargs="?", default=str(DEFAULT_TASK), help="task file (YAML/TTL)")
    parser.add_argument("--repeat", type=int, default=3, help="runs (fresh session each)")
    parser.add_argument("--seed", type=int, default=0, help="planner seed")
    parser.add_argument(
        "--profile", type=int, default=0, metavar="N", help="print the N top cProfile entries"
    )
    parser.add_argument("--check", action="store_true", help="exit 1 when the target is missed")
    args = parser.parse_args(argv)
    console = Console(width=110)
    task = Path(args.task)
    if not task.is_file():
        console.print(f"task file {task} does not exist (nothing to benchmark)", soft_wrap=True)
        return 2
    profile = cProfile.Profile() if args.profile else None
    runs = [run_once(task, args.seed, profile) for _ in range(max(1, args.repeat))]
    failed = [r for r in runs if r["outcome"] != "success"]
    for r in failed:
        console.print(f"[red]run {r['outcome']}: {r['reason']}[/red]")
    best = sorted(runs, key=lambda r: r["wall_time"])[len(runs) // 2]  # the median run

    table = Table(
        "primitive", "calls", "robot time", "wall time", "RTF", title=f"{task.name}: primitives"
    )
    for name, (calls, robot_time, wall) in best["primitives"].items():
        table.add_row(name, str(calls), f"{robot_time:.2f} s", _fmt(wall), _rtf(robot_time, wall))
    console.print(table)

    table = Table("component (wall time of run())", "calls", "wall time", "share")
    for name in COMPONENTS:
        wall = best["components"].get(name, 0.0)
        calls = best["counts"].get(name)
        table.add_row(
            name, "" if calls is None else str(calls), _fmt(wall), f"{wall / best['wall_time']:.0%}"
        )
    console.print(table)

    rtfs = [r["rtf"] for r in runs]
    rtf = statistics.median(rtfs)
    ok = rtf >= TARGET_RTF and not failed
    table = Table(
        "benchmark",
        "robot time",
        "wall time",
        "RTF (median)",
        "RTF (best)",
        "target",
        "ok",
        title="fof_framework execution benchmark",
    )
    table.add_row(
        f"{task.name}, headless, {len(runs)} run(s)",
        f"{best['robot_time']:.2f} s",
        _fmt(statistics.median(r["wall_time"] for r in runs)),
        f"{rtf:.1f} x",
        f"{max(rtfs):.1f} x",
        f"≥ {TARGET_RTF:g} x",
        "yes" if ok else "NO",
    )
    console.print(table)
    console.print(f"session setup (open_session, untimed): {_fmt(best['open_time'])}")
    if profile is not None:
        out = io.StringIO()
        pstats.Stats(profile, stream=out).sort_stats("tottime").print_stats(args.profile)
        console.print(out.getvalue(), markup=False, highlight=False)
    return 1 if args.check and not ok else 0


def _rtf(robot_time: float, wall: float) -> str:
    return f"{robot_time / wall:.1f} x" if wall > 0 else ""


def _fmt(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:.1f} ms"
    return f"{seconds:.2f} s"


if __name__ == "__main__":
    raise SystemExit(main())
