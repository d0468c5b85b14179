"""Parameterization benchmarks: θ = f(X) of one demonstrated segment (thesis 8.1.1).

Run:  python benchmarks/bench_parameterization.py [--repeat 20] [--artifacts 0] [--check]

Demonstrations come from the teaching simulator (a touch of the housing storage, an
insertion into the target housing, a press, a slide, a whole stamping task); the timed
part is the skill's mapping alone (``Skill.parameterize``: contact detection, the KB
queries for the storage, target or surface, the parameters) and, for comparison, the
whole driver (recognition, fallback, SHACL check of the instance). Target of issue 13:
parameterizing one segment <= 20 ms. ``--artifacts N`` adds a generated workcell of N
stored artifacts (benchmarks/synthetic_workcell.py) to see how the KB searches scale.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from rich.console import Console

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import measure, print_table
from fof_framework.demo.teaching import demonstration, make_scene
from fof_framework.demo.teaching.storage_touch import storage_touch
from fof_framework.demo.teaching.tasks import insert_demonstration, task_demonstration
from fof_framework.kb import KnowledgeBase
from fof_framework.parameterization import steps_from_demonstration, steps_from_sequence
from fof_framework.resources import example_workcell
from fof_framework.skill import SkillRegistry
from synthetic_workcell import generate

TARGET = 20e-3


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeat", type=int, default=20, help="repetitions per measurement")
    parser.add_argument("--artifacts", type=int, default=0, help="extra stored artifacts")
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    console = Console(width=110)
    with console.status("demonstrating in the teaching simulator"), make_scene() as scene:
        demos = {
            "touch": storage_touch(scene, np.random.default_rng(0)),
            "insert": insert_demonstration(scene, np.random.default_rng(2)),
            "press": demonstration(scene, "press", 0, 1),
            "press_and_slide": demonstration(scene, "press_and_slide", 0, 0),
        }
        stamping = task_demonstration(
            scene, "stamping", np.random.default_rng(5), variation="nominal"
        )
    kb = KnowledgeBase()
    kb.load(example_workcell())
    if args.artifacts:
        kb.load_data(generate(storages=max(1, args.artifacts // 100), places=101), name="generated")
    console.print(f"world: {len(kb.artifacts())} artifacts, {len(kb)} triples")
    registry = SkillRegistry.default()
    rows: list[tuple[str, float, float, float | None]] = []
    for skill, demo in demos.items():
        mapping = registry.skill_class(skill)()
        mapping.parameterize(demo, kb)  # warm the KB's caches, as in an editing session
        rows.append(
            (
                f"{skill}.parameterize, one segment",
                *measure(lambda m=mapping, d=demo: m.parameterize(d, kb), args.repeat),
                TARGET,
            )
        )
    touch = demos["touch"]
    steps_from_demonstration(touch, kb)
    rows.append(
        (
            "steps_from_demonstration(touch): recognize, parameterize, SHACL",
            *measure(lambda: steps_from_demonstration(touch, kb), max(3, args.repeat // 4)),
            None,
        )
    )
    rows.append(
        (
            "steps_from_sequence(stamping): 11 recognized skills → 4 steps",
            *measure(lambda: steps_from_sequence(stamping, kb), max(3, args.repeat // 10)),
            None,
        )
    )
    failed = print_table(console, "fof_framework parameterization benchmarks", rows)
    return 1 if failed and args.check else 0


if __name__ == "__main__":
    raise SystemExit(main())
