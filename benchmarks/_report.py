"""Shared table output of the benchmark scripts (median, best, target, ok)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence

from rich.console import Console
from rich.table import Table


def fmt(seconds: float) -> str:
    """Seconds as µs / ms / s."""
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


def print_table(
    console: Console, title: str, rows: Sequence[tuple[str, float, float, float | None]]
) -> int:
    """Print ``(name, median, best, target)`` rows; return how many missed their target."""
    table = Table("benchmark", "median", "best", "target", "ok", title=title)
    failed = 0
    for name, median, best, target in rows:
        ok = "" if target is None else ("yes" if median <= target else "NO")
        failed += ok == "NO"
        table.add_row(
            name, fmt(median), fmt(best), "" if target is None else f"≤ {fmt(target)}", ok
        )
    console.print(table)
    return failed


def measure(
    fn: Callable[[], object], repeat: int, setup: Callable[[], object] | None = None
) -> tuple[float, float]:
    """Median and best wall time of ``fn`` in seconds (``setup`` runs untimed before each call)."""
    times = []
    for _ in range(repeat):
        if setup is not None:
            setup()
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)
