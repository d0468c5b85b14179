"""Editor benchmarks: parameter options at step 20 of a task with 1 000 artifacts.

Run:  python benchmarks/bench_editor.py [--artifacts 1000] [--steps 20] [--repeat 20] [--check]

The world is the example workcell (robot and gripper) plus a generated one of
``--artifacts`` stored artifacts (benchmarks/synthetic_workcell.py). The task alternates
pick (a design from a storage) and place (into that storage), ``--steps`` steps, and the
options are asked for step ``--steps`` (a step about to be appended) and for the last
existing step. Target of issue 13 (2-core machine): options for a parameter at step 20
with 1 000 artifacts <= 50 ms, after an edit of the step before it (the world up to
step 19 stays anticipated), when nothing changed, and in the worst case, after an edit
at step 0: all 20 steps are anticipated again (as after opening the task).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

from rich.console import Console

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import measure, print_table
from fof_framework.editor import TaskEditor
from fof_framework.kb import KnowledgeBase
from fof_framework.resources import example_workcell
from fof_framework.tasks import TaskSpec
from synthetic_workcell import generate


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--artifacts", type=int, default=1000, help="stored artifacts (~)")
    parser.add_argument("--steps", type=int, default=20, help="steps of the task (even)")
    parser.add_argument("--repeat", type=int, default=20, help="repetitions per measurement")
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    console = Console(width=110)
    storages = max(1, args.artifacts // 100)
    with console.status(f"generating a workcell with {storages * 100} artifacts"):
        kb = KnowledgeBase()
        kb.load(example_workcell())
        kb.load_data(generate(storages=storages, places=101), name="generated")
    start = time.perf_counter()
    editor = TaskEditor(kb, TaskSpec("bench", ()))
    opened = time.perf_counter() - start
    console.print(
        f"world: {len(kb.artifacts())} artifacts, {len(kb)} triples; editor opened in "
        f"{opened * 1e3:.0f} ms"
    )
    pairs = max(1, args.steps // 2)
    start = time.perf_counter()
    for i in range(pairs):
        storage = f"gen:storage{i % storages}"
        editor.append("pick", {"object": f"gen:Design{i % 10}", "storage": storage})
        editor.append("place", {"storage": storage})
    console.print(f"{len(editor.steps)} steps appended in {time.perf_counter() - start:.2f} s")
    n = len(editor.steps)
    last = n - 1  # a place step
    speed = [0.1]

    def edit_last() -> None:  # an edit of step n-1 (set, then the options below)
        speed[0] = 0.2 if speed[0] == 0.1 else 0.1
        editor.set_param(last, "velocity_scale", speed[0])

    def edit_first() -> None:
        speed[0] = 0.2 if speed[0] == 0.1 else 0.1
        editor.set_param(0, "velocity_scale", speed[0])

    rows: list[tuple[str, float, float, float | None]] = []
    at = f"@ {n} steps, {storages * 100} artifacts"
    cases: list[tuple[str, Callable[[], object]]] = [
        (f"options(step {n}, pick.object)", lambda: editor.options(n, "object", skill="pick")),
        (f"options(step {n}, pick.artifact)", lambda: editor.options(n, "artifact", skill="pick")),
        (f"options(step {n}, pick.storage)", lambda: editor.options(n, "storage", skill="pick")),
        (f"options(step {last}, place.place)", lambda: editor.options(last, "place")),
    ]
    for name, fn in cases:
        rows.append(
            (
                f"{name} after an edit of step {last}",
                *measure(fn, args.repeat, edit_last),
                50e-3,
            )
        )
    for name, fn in cases:
        fn()
        rows.append((f"{name}, cached", *measure(fn, args.repeat * 10), 50e-3))
    name, fn = cases[0]
    rows.append(
        (
            f"{name} after an edit of step 0",
            *measure(fn, max(3, args.repeat // 4), edit_first),
            50e-3,
        )
    )
    rows.append(
        (
            f"set_param(step {last}, place)",
            *measure(
                lambda: editor.set_param(last, "place", editor.options(last, "place").values[-1]),
                max(3, args.repeat // 4),
                lambda: (
                    editor.set_param(last, "place", None)
                    if "place" in editor.steps[last].params
                    else None
                ),
            ),
            None,
        )
    )
    rows.append(("validate()", *measure(editor.validate, 3), None))
    editor.close()
    failed = print_table(console, f"fof_framework editor benchmarks {at}", rows)
    return 1 if failed and args.check else 0


if __name__ == "__main__":
    raise SystemExit(main())
