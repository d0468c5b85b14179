"""Teaching-simulator benchmarks: wall time per simulated demonstration, per skill.

Run:  python benchmarks/bench_teaching.py [--repeat 3] [--skills contour,insert] [--check]

Each skill's script (fof_framework.demo.teaching) runs ``--repeat`` times in one scene at
the teaching rate (1 kHz physics, 50 Hz samples), with a new seed each time. Target: a
median of at most 1.8 s of wall time per demonstration. It follows from the dataset
target (400 demonstrations in < 3 min with two processes at the build's 500 Hz physics,
i.e. ≤ 0.9 s each, docs/teaching.md) and the twice as many physics steps at 1 kHz.
``--check`` exits 1 when a skill misses it.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from rich.console import Console

from fof_framework.demo.teaching import make_scene
from fof_framework.demo.teaching.synthesis import SCRIPTS, demonstration

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import print_table

TARGET_PER_DEMONSTRATION = 1.8
"""Median wall time of one simulated demonstration, s."""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="demonstrations per skill")
    parser.add_argument(
        "--skills", default=",".join(SCRIPTS), help=f"comma-separated, of {', '.join(SCRIPTS)}"
    )
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    skills = [s for s in args.skills.split(",") if s]
    unknown = sorted(set(skills) - set(SCRIPTS))
    if unknown:
        parser.error(f"unknown skill(s) {unknown}; known: {', '.join(SCRIPTS)}")
    rows = []
    with make_scene() as scene:
        for skill in skills:
            times = []
            for seed in range(args.repeat):
                start = time.perf_counter()
                demonstration(scene, skill, seed, 0)
                times.append(time.perf_counter() - start)
            rows.append(
                (f"{skill}, one demonstration", statistics.median(times), min(times),
                 TARGET_PER_DEMONSTRATION)
            )  # fmt: skip
    failed = print_table(Console(), "Teaching simulator (wall time)", rows)
    return 1 if args.check and failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
