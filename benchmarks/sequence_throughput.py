"""Online skill-sequence recognition (thesis Algorithm 3): throughput, the latency from a
gripper event to the consolidated sequence, and memory against demonstration length.

Whole-task demonstrations of a file are played back to back until a stream is at least
``--seconds`` long (60 s and 600 s by default), pushed sample by sample into the online
recognizer. Reported per length: samples per second over the whole stream (``finish``
included; the best of ``--repeat`` runs); the longest and the median time of the pushes
that consolidated a stretch before a gripper skill (the latency: the consolidation runs
inside the push that ends the gripper skill); the most samples held at once; and the
batch recognition's time for comparison. Targets of issue 12: ≥ 10 000 samples/s,
≤ 50 ms latency at 60 s, memory flat in the length::

    fof demo synth-task --task assembly --n 4 --seed 1 --out assembly.h5
    python benchmarks/sequence_throughput.py assembly.h5
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from fof_framework.demo.io import read_demonstrations
from fof_framework.recognition.sequence.defaults import (
    default_sequence_recognizer,
    load_sequence_model,
)


def _stream_of(path: Path, seconds: float) -> tuple[np.ndarray, float]:
    demos = read_demonstrations(path)
    rate = demos[0].sample_rate
    parts, total, k = [], 0, 0
    while total < seconds * rate:
        part = demos[k % len(demos)].data
        parts.append(part)
        total += len(part)
        k += 1
    return np.vstack(parts), rate


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("file", type=Path, help="whole-task file")
    parser.add_argument("--model", type=Path, help="sequence model (default: shipped)")
    parser.add_argument("--seconds", type=float, nargs="+", default=[60.0, 600.0])
    parser.add_argument("--repeat", type=int, default=3, help="throughput: best of N runs")
    args = parser.parse_args(argv)
    recognizer = load_sequence_model(args.model) if args.model else default_sequence_recognizer()
    print(
        f"{'stream':>9} {'samples':>8} {'samples/s':>10} {'latency max':>12} "
        f"{'median':>8} {'held max':>9} {'batch s':>8}"
    )
    for seconds in args.seconds:
        data, rate = _stream_of(args.file, seconds)
        elapsed = float("inf")
        for _ in range(args.repeat):  # throughput: nothing but the pushes, best run
            stream = recognizer.stream(sample_rate=rate)
            started = time.perf_counter()
            for row in data:
                stream.push(row)
            stream.finish()
            elapsed = min(elapsed, time.perf_counter() - started)
        watched = recognizer.stream(sample_rate=rate)  # latency and memory, instrumented
        latencies, held, consolidated = [], 0, 0
        for row in data:
            t0 = time.perf_counter()
            changes = watched.push(row)
            spent = time.perf_counter() - t0
            if changes:
                now = sum(s.state == "consolidated" for s in watched.sequence)
                if now > consolidated:
                    latencies.append(spent)
                consolidated = now
            held = max(held, watched.buffered_samples)
        t0 = time.perf_counter()
        batch = recognizer.recognize(data, sample_rate=rate)
        batch_s = time.perf_counter() - t0
        assert list(stream.sequence) == batch, "online and batch disagree"
        lat_max = max(latencies) * 1e3 if latencies else float("nan")
        lat_med = statistics.median(latencies) * 1e3 if latencies else float("nan")
        print(
            f"{len(data) / rate:>8.0f}s {len(data):>8d} {len(data) / elapsed:>10.0f} "
            f"{lat_max:>10.1f}ms {lat_med:>6.1f}ms {held:>9d} {batch_s:>8.2f}"
        )


if __name__ == "__main__":
    main()
