"""Validation benchmarks: long tasks and big workcells (issue 10).

Run:  python benchmarks/bench_validation.py [--steps 5000] [--artifacts 10000]
      [--repeat 3] [--reference] [--check]

Validates (SHACL, as ``fof validate`` does) the example workcell plus a generated task of
``--steps`` steps (move / press alternating, every step with its parameters), and a
generated workcell of about ``--artifacts`` stored artifacts
(``benchmarks/synthetic_workcell.py``). Targets (2-core machine): a 5 000-step task with
its workcell in <= 10 s. ``--reference`` also times pySHACL alone (``native=False``) on
a tenth of the steps, to show what the native evaluators save.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from rich.console import Console

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import print_table
from fof_framework.kb import KnowledgeBase
from fof_framework.kb.validation import validate_graph
from fof_framework.resources import example_workcell
from fof_framework.tasks import StepSpec, TaskSpec
from synthetic_workcell import generate


def _task_kb(steps: int) -> KnowledgeBase:
    kb = KnowledgeBase()
    kb.load(example_workcell())
    spec = TaskSpec(
        f"bench_{steps}",
        [
            StepSpec("move", {"target": "vw:housing_storage", "height_offset": 0.25})
            if number % 2 == 0
            else StepSpec("press", {"target": "vw:fixture", "force": 10.0})
            for number in range(steps)
        ],
    )
    kb.add_task(spec)
    return kb


def _time(fn: object, repeat: int) -> tuple[float, float]:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        report = fn()  # type: ignore[operator]
        times.append(time.perf_counter() - start)
        assert report.conforms, report
    return statistics.median(times), min(times)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=5000, help="steps of the generated task")
    parser.add_argument(
        "--artifacts", type=int, default=10_000, help="approximate stored artifacts"
    )
    parser.add_argument("--repeat", type=int, default=3, help="timed runs per row")
    parser.add_argument(
        "--reference", action="store_true", help="also time pySHACL alone on steps/10"
    )
    parser.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    args = parser.parse_args(argv)
    console = Console(width=max(Console().width, 110))
    rows: list[tuple[str, float, float, float | None]] = []

    task_kb = _task_kb(args.steps)
    triples = list(task_kb.backend.triples((None, None, None)))
    median, best = _time(lambda: validate_graph(triples), args.repeat)
    rows.append((f"validate task, {args.steps} steps ({len(triples)} triples)", median, best, 10.0))
    if args.reference:
        small = max(1, args.steps // 10)
        small_triples = list(_task_kb(small).backend.triples((None, None, None)))
        for native in (True, False):
            median, best = _time(
                lambda native=native: validate_graph(small_triples, native=native), 1
            )
            name = "native + pySHACL" if native else "pySHACL alone"
            rows.append((f"validate task, {small} steps, {name}", median, best, None))

    storages = max(1, round(args.artifacts / 100))
    world = KnowledgeBase()
    world.load_data(generate(storages=storages, places=101), name="generated")
    world_triples = list(world.backend.triples((None, None, None)))
    median, best = _time(lambda: validate_graph(world_triples), args.repeat)
    rows.append(
        (
            f"validate workcell, {storages * 100} artifacts ({len(world_triples)} triples)",
            median,
            best,
            None,
        )
    )
    failed = print_table(console, "fof_framework validation benchmarks", rows)
    return 1 if args.check and failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
