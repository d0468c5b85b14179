"""Build a KROCO-layout training set with the teaching simulator (``fof dataset build``).

The set has ``per_class`` demonstrations of each of the 8 contact skills (thesis 4.3.1:
KROCO has about 400 in all). Work is cut into fixed chunks of :data:`CHUNK` consecutive
demonstrations of one skill; every chunk runs in a fresh scene, so the file is the same
whatever the number of processes. Physics runs at 500 Hz here by default (the 50 Hz
samples average 10 sub-steps): on the 8 scripts it gives the same force peaks as 1 kHz to
a few per cent at 0.6× the cost (docs/teaching.md).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path

from ...constants import DATASET_TIME_STEP
from ..io import KROCO_LABELS, write_kroco
from ..model import Demonstration
from .scene import TEACHER_STYLES
from .synthesis import SCRIPTS, demonstration

CHUNK = 10
"""Demonstrations per work unit (one scene each)."""


def _chunks(skills: Sequence[str], per_class: int) -> list[tuple[str, int, int]]:
    return [
        (skill, start, min(start + CHUNK, per_class))
        for skill in skills
        for start in range(0, per_class, CHUNK)
    ]


MIXED = "mixed"
"""``teacher`` value that takes the teaching styles in turn, one per chunk."""


def _chunk_teacher(teacher: str, skill: str, start: int) -> str:
    """The style of the chunk at ``start``: ``mixed`` cycles through every style (offset
    per skill, so that each style teaches each skill)."""
    if teacher != MIXED:
        return teacher
    styles = list(TEACHER_STYLES)
    return styles[(start // CHUNK + KROCO_LABELS.index(skill)) % len(styles)]


def _run_chunk(
    skill: str, start: int, stop: int, seed: int, time_step: float, teacher: str = "default"
) -> list[Demonstration]:
    from .scene import make_scene

    style = _chunk_teacher(teacher, skill, start)
    with make_scene(time_step=time_step, teacher=style) as scene:
        return [demonstration(scene, skill, seed, i) for i in range(start, stop)]


def build_dataset(
    per_class: int,
    seed: int,
    *,
    skills: Sequence[str] = KROCO_LABELS,
    processes: int | None = None,
    time_step: float = DATASET_TIME_STEP,
    teacher: str = "default",
    progress: Callable[[int, int], None] | None = None,
) -> list[Demonstration]:
    """``per_class`` seeded teaching demonstrations of each skill, in skill order.

    Args:
        skills: KROCO classes to include (all 8 by default).
        processes: worker processes (default: the CPU count; 1 runs in this process).
        time_step: physics step, s.
        teacher: teaching style (:data:`~.scene.TEACHER_STYLES`; another "person"), or
            :data:`MIXED` for all of them in turn (one per chunk; the ``teacher``
            attribute names each demonstration's).
        progress: called as ``progress(done, total)`` after each chunk.

    Raises:
        ValueError: an unknown skill or ``per_class < 1``.
    """
    if per_class < 1:
        raise ValueError(f"per_class must be at least 1, got {per_class}")
    unknown = [s for s in skills if s not in SCRIPTS]
    if unknown:
        raise ValueError(f"no teaching script for {unknown} (available: {', '.join(SCRIPTS)})")
    if teacher not in TEACHER_STYLES and teacher != MIXED:
        styles = ", ".join([*TEACHER_STYLES, MIXED])
        raise ValueError(f"unknown teaching style {teacher!r} (one of {styles})")
    chunks = _chunks(skills, per_class)
    total = per_class * len(skills)
    done = 0
    results: dict[tuple[str, int, int], list[Demonstration]] = {}
    workers = processes or os.cpu_count() or 1
    if workers == 1:
        for chunk in chunks:
            results[chunk] = _run_chunk(*chunk, seed, time_step, teacher)
            done += len(results[chunk])
            if progress is not None:
                progress(done, total)
    else:
        with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
            futures = {pool.submit(_run_chunk, *c, seed, time_step, teacher): c for c in chunks}
            for future in as_completed(futures):
                chunk = futures[future]
                results[chunk] = future.result()
                done += len(results[chunk])
                if progress is not None:
                    progress(done, total)
    return [demo for chunk in chunks for demo in results[chunk]]


def build_command(
    per_class: int,
    seed: int,
    out: Path,
    *,
    skills: Sequence[str] = KROCO_LABELS,
    processes: int | None = None,
    teacher: str = "default",
    time_step: float = DATASET_TIME_STEP,
) -> tuple[int, float]:
    """Build the set with a progress bar and write it as a KROCO file (atomically).

    Returns:
        (number of demonstrations, wall time in s).
    """
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    began = time.perf_counter()
    columns = (*Progress.get_default_columns()[:1], BarColumn(), MofNCompleteColumn())
    with Progress(*columns, TimeElapsedColumn()) as bar:
        task = bar.add_task("teaching", total=per_class * len(skills))
        demos = build_dataset(
            per_class,
            seed,
            skills=skills,
            processes=processes,
            teacher=teacher,
            time_step=time_step,
            progress=lambda done, total: bar.update(task, completed=done),
        )
    write_kroco(out, demos)
    return len(demos), time.perf_counter() - began


__all__ = ["CHUNK", "DATASET_TIME_STEP", "MIXED", "build_command", "build_dataset"]
