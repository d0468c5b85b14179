"""DTW benchmarks: fof_framework.learning.dtw against tslearn, side by side in one run.

Run:  python benchmarks/bench_learning_dtw.py [--series 20] [--length 1000] [--features 15]
                                              [--band 0.1] [--repeat 5] [--check]

The workload of thesis 7.2.2 (clustering): the pairwise DTW distance matrix of
``--series`` demonstrations of ``--length`` samples and ``--features`` channels (the 15
columns of a demonstration: position, quaternion, wrench, gripper), random normal data
(DTW's cost does not depend on the values). Target: our ``dtw_matrix`` is at least as
fast as tslearn's ``cdist_dtw`` (the faster of its serial default and ``n_jobs=-1``),
measured in the same run, without and with a Sakoe–Chiba band (equal lengths, so both
libraries use the same band). Single pairs (``dtw_distance`` / ``dtw_path``) are timed
too, and the numpy fallback once. Every function is called once before it is timed (the
JIT compilation is not measured there); the compilation itself is timed in a subprocess
with an empty numba cache, and the load from a warm cache after it. tslearn is imported
only here; without it only ours is timed.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import fmt, measure, print_table
from fof_framework.learning import dtw

_COMPILE_PROBE = """
import time
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()
import numpy as np
from fof_framework.learning import dtw
x = np.zeros((5, 2)); y = np.ones((4, 2))
t2 = time.perf_counter(); dtw.dtw_distance(x, y); t3 = time.perf_counter()
dtw.dtw_path(x, y); t4 = time.perf_counter()
print(t1 - t0, t3 - t2, t4 - t3)
"""


def _compile_times(console: Console) -> None:
    """Import numba + first calls, with an empty and then with a warm numba cache."""
    if dtw.backend() != "numba":
        console.print("numba is not importable: the numpy fallback is used (no JIT)")
        return
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        for label in ("empty numba cache (compile)", "warm numba cache (load)"):
            out = subprocess.run(
                [sys.executable, "-c", _COMPILE_PROBE],
                capture_output=True,
                text=True,
                env=env,
                check=True,
            ).stdout.split()
            imp, first, path = (float(v) for v in out)
            console.print(
                f"first calls, {label}: dtw_distance {fmt(first)}, then dtw_path "
                f"{fmt(path)} (import numba {fmt(imp)})"
            )


def _tslearn() -> Any:
    try:
        import tslearn.metrics
    except ImportError:
        return None
    return tslearn.metrics


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--series", type=int, default=20, help="series in the matrix")
    parser.add_argument("--length", type=int, default=1000, help="samples per series")
    parser.add_argument("--features", type=int, default=15, help="features per sample")
    parser.add_argument("--band", type=float, default=0.1, help="band, fraction of length")
    parser.add_argument("--repeat", type=int, default=5, help="repetitions per measurement")
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    console = Console(width=110)
    rng = np.random.default_rng(0)
    data = rng.standard_normal((args.series, args.length, args.features))
    series = list(data)
    x, y = series[0], series[1]
    radius = dtw._radius(args.band, args.length, args.length)
    ts = _tslearn()
    jobs = dtw._default_jobs()
    console.print(
        f"backend {dtw.backend()}, {jobs} CPU(s); {args.series} series x {args.length} "
        f"samples x {args.features} features; band {args.band} = radius {radius}"
    )
    _compile_times(console)

    def timed(fn: Callable[[], object], repeat: int = args.repeat) -> tuple[float, float]:
        fn()  # warm-up: JIT compilation / cache load is not measured
        return measure(fn, repeat)

    rows: list[tuple[str, float, float, float | None]] = []
    k = args.series
    for banded in (False, True):
        band = radius if banded else None
        tag = f", band r={radius}" if banded else ""
        theirs: list[tuple[str, tuple[float, float]]] = []
        if ts is not None:
            kw: dict[str, Any] = (
                {"global_constraint": "sakoe_chiba", "sakoe_chiba_radius": radius} if banded else {}
            )
            theirs.append(
                (f"tslearn cdist_dtw {k}x{k}{tag}", timed(lambda kw=kw: ts.cdist_dtw(data, **kw)))
            )
            theirs.append(
                (
                    f"tslearn cdist_dtw {k}x{k}{tag}, n_jobs=-1",
                    timed(lambda kw=kw: ts.cdist_dtw(data, n_jobs=-1, **kw)),
                )
            )
            ours_m = dtw.dtw_matrix(series, band=band)
            diff = np.abs(ours_m - ts.cdist_dtw(data, **kw)).max()
            console.print(f"max |ours - tslearn| over the matrix{tag}: {diff:.3g}")
        target = min(t[1][0] for t in theirs) if theirs else None
        rows.append(
            (
                f"dtw_matrix {k}x{k}{tag}",
                *timed(lambda band=band: dtw.dtw_matrix(series, band=band)),
                target,
            )
        )
        rows.append(
            (
                f"dtw_matrix {k}x{k}{tag}, n_jobs=1",
                *timed(lambda band=band: dtw.dtw_matrix(series, band=band, n_jobs=1)),
                None,
            )
        )
        rows.extend((name, *t, None) for name, t in theirs)

    pair = f"{args.length}x{args.features}"
    repeat = args.repeat * 4
    rows.append(
        (f"dtw_distance, one pair {pair}", *timed(lambda: dtw.dtw_distance(x, y), repeat), None)
    )
    rows.append(
        (
            f"dtw_distance, one pair {pair}, band r={radius}",
            *timed(lambda: dtw.dtw_distance(x, y, band=radius), repeat),
            None,
        )
    )
    rows.append((f"dtw_path, one pair {pair}", *timed(lambda: dtw.dtw_path(x, y), repeat), None))
    rows.append((f"align_to, one pair {pair}", *timed(lambda: dtw.align_to(x, y), repeat), None))
    if ts is not None:
        rows.append((f"tslearn dtw, one pair {pair}", *timed(lambda: ts.dtw(x, y), repeat), None))
        rows.append(
            (
                f"tslearn dtw, one pair {pair}, band r={radius}",
                *timed(
                    lambda: ts.dtw(
                        x, y, global_constraint="sakoe_chiba", sakoe_chiba_radius=radius
                    ),
                    repeat,
                ),
                None,
            )
        )
        rows.append(
            (f"tslearn dtw_path, one pair {pair}", *timed(lambda: ts.dtw_path(x, y), repeat), None)
        )
    else:
        console.print("tslearn is not installed: only fof_framework's DTW is timed")
    if dtw.backend() == "numba":
        with dtw._numpy_fallback():
            rows.append(
                (
                    f"dtw_distance, one pair {pair}, numpy fallback",
                    *timed(lambda: dtw.dtw_distance(x, y), max(1, args.repeat // 2)),
                    None,
                )
            )
    failed = print_table(console, "fof_framework DTW benchmarks (ours vs tslearn)", rows)
    return 1 if failed and args.check else 0


if __name__ == "__main__":
    raise SystemExit(main())
