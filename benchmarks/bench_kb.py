"""Knowledge-base benchmarks: frames, named queries at 10 000 artifacts, validation.

Run:  python benchmarks/bench_kb.py [--artifacts 10000] [--repeat 200] [--check]

Prints a table of median / best times and the targets of issue 2 (2-core machine):
cached world_pose <= 20 µs, uncached <= 1 ms, named queries <= 5 ms at 10 000
artifacts, load + validation of the example workcell <= 2 s.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from rich.console import Console

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import measure, print_table
from fof_framework.kb import KnowledgeBase
from fof_framework.resources import example_workcell
from fof_framework.tasks import Ref, StepSpec, TaskSpec
from synthetic_workcell import generate


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--artifacts", type=int, default=10_000, help="approximate number of stored artifacts"
    )
    parser.add_argument("--repeat", type=int, default=200, help="repetitions per measurement")
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    console = Console(width=110)
    rows: list[tuple[str, float, float, float | None]] = []

    def validate_example() -> None:
        kb = KnowledgeBase()
        kb.load(example_workcell())
        assert kb.validate().conforms

    validate_example()  # warm caches (shape parsing, imports)
    rows.append(("load + validate example workcell", *measure(validate_example, 5), 2.0))

    storages = max(1, args.artifacts // 100)
    with console.status(f"generating a workcell with {storages * 100} artifacts"):
        kb = KnowledgeBase()
        kb.load_data(generate(storages=storages, places=101), name="generated")
    console.print(f"generated workcell: {storages * 100} artifacts, {len(kb)} triples")

    deep = f"gen:a{storages - 1}_42"
    kb.world_pose(deep)
    rows.append(
        (
            "world_pose depth 5, cached",
            *measure(lambda: kb.world_pose(deep), args.repeat * 10),
            20e-6,
        )
    )
    rows.append(
        (
            "world_pose depth 5, uncached",
            *measure(lambda: kb.world_pose(deep), args.repeat, kb._invalidate),
            1e-3,
        )
    )

    design, storage = kb.iri("gen:Design3"), kb.iri(f"gen:storage{min(7, storages - 1)}")
    steps = tuple(
        StepSpec("pick", {"object": Ref(str(design)), "storage": Ref(str(storage))})
        for _ in range(20)
    )
    task = kb.add_task(TaskSpec(name="bench", steps=steps))
    queries: list[tuple[str, Callable[[], object]]] = [
        ("artifacts_of_design(design, storage)", lambda: kb.artifacts_of_design(design, storage)),
        ("free_places(storage)", lambda: kb.free_places(storage)),
        ("next_artifact(design, storage)", lambda: kb.next_artifact(design, storage)),
        ("next_artifact(design) any storage", lambda: kb.next_artifact(design)),
        ("grasp_set(design)", lambda: kb.grasp_set(design)),
        ("skill_library()", kb.skill_library),
        ("task_steps(task) [20 steps]", lambda: kb.named_query("task_steps", task=task)),
        ("artifacts_of_design(design) [1000 rows]", lambda: kb.artifacts_of_design(design)),
    ]
    for name, fn in queries:
        fn()
        target = None if "1000 rows" in name else 5e-3
        rows.append((f"{name} @ {storages * 100}", *measure(fn, max(5, args.repeat // 10)), target))

    failed = print_table(console, "fof_framework KB benchmarks", rows)
    return 1 if failed and args.check else 0


if __name__ == "__main__":
    raise SystemExit(main())
