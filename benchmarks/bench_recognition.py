"""Skill-recognition benchmarks (thesis 4.3.2: 1.39 s training, 3·10⁻⁴ s prediction).

Run:  python benchmarks/bench_recognition.py [--repeat 20] [--check]

Uses the shipped feature set (``recognition/default_features.npz``, ~400 segments of the
teaching simulator) and the segments of a small generated demonstration set:

* training the SVM (min-max scaling + RBF SVC, C = 100) on all segments: ≤ 0.3 s;
* features (Table 4.1) + prediction of one contact segment: ≤ 1 ms;
* streaming contact segmentation (Algorithm 4), per-sample ``push``: ≥ 50 000 samples/s
  (the table shows the time per sample, target ≤ 20 µs); the batch API is shown too.

``--check`` exits 1 when a target is missed.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from rich.console import Console

from fof_framework.recognition.classifier import SkillClassifier
from fof_framework.recognition.defaults import load_features
from fof_framework.recognition.features import contact_features
from fof_framework.recognition.segmentation import ContactSegmenter

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import print_table

TARGET_TRAIN = 0.3
"""Training on the ~400 shipped segments, s."""
TARGET_PREDICT = 1e-3
"""Features + prediction of one segment, s."""
TARGET_STREAM = 1.0 / 50_000
"""Streaming segmentation, s per sample (≥ 50 000 samples/s)."""


def _timed(fn, repeat: int) -> tuple[float, float]:
    times = []
    for _ in range(repeat):
        began = time.perf_counter()
        fn()
        times.append(time.perf_counter() - began)
    return statistics.median(times), min(times)


def _stream_demo(n: int, seed: int = 0) -> np.ndarray:
    """n samples of 15 columns with contacts switching on and off every ~0.5 s."""
    rng = np.random.default_rng(seed)
    data = np.zeros((n, 15))
    data[:, 6] = 1.0
    data[:, 14] = -1.0
    on = (np.arange(n) // 25) % 2 == 1
    data[:, 9] = np.where(on, -12.0, 0.0) + rng.normal(0, 0.3, n)
    return data


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args()
    console = Console()

    features = load_features()
    x, y = features.X, features.y
    train = _timed(lambda: SkillClassifier().fit(x, y), max(3, args.repeat // 4))
    calibrated_train = _timed(
        lambda: SkillClassifier(probability=True).fit(x, y), max(3, args.repeat // 4)
    )
    clf = SkillClassifier().fit(x, y)
    calibrated = SkillClassifier(probability=True).fit(x, y)

    # segments to classify: synthetic 60-sample contacts (features depend only on shape)
    rng = np.random.default_rng(1)
    segments = []
    for _ in range(50):
        seg = _stream_demo(60, int(rng.integers(1 << 30)))
        seg[:, 0] = np.cumsum(rng.normal(0.0, 1e-3, 60))
        segments.append(seg)
    k = iter(range(10**9))

    def one() -> None:
        seg = segments[next(k) % len(segments)]
        clf.predict(contact_features(seg)[None, :])

    per_segment = _timed(one, args.repeat * 10)

    def one_probability() -> None:
        seg = segments[next(k) % len(segments)]
        calibrated.predict_proba(contact_features(seg)[None, :])

    per_segment_probability = _timed(one_probability, args.repeat * 10)
    data = _stream_demo(50_000)
    segmenter = ContactSegmenter()

    def stream() -> None:
        s = segmenter.stream()
        for row in data:
            s.push(row)
        s.finish()

    rows_list = data.tolist()

    def stream_lists() -> None:
        s = segmenter.stream()
        for row in rows_list:
            s.push(row)
        s.finish()

    streamed = _timed(stream_lists, 3)
    streamed_np = _timed(stream, 3)
    batch = _timed(lambda: segmenter.segment(data), args.repeat)
    n = len(data)
    rows = [
        (f"train SVM on {len(y)} segments", *train, TARGET_TRAIN),
        (f"train SVM + Platt scaling on {len(y)} segments", *calibrated_train, TARGET_TRAIN),
        ("features + predict, one segment", *per_segment, TARGET_PREDICT),
        ("features + probabilities, one segment", *per_segment_probability, None),
        (
            "streaming segmentation, per sample (lists)",
            streamed[0] / n,
            streamed[1] / n,
            TARGET_STREAM,
        ),
        (
            "streaming segmentation, per sample (ndarray rows)",
            streamed_np[0] / n,
            streamed_np[1] / n,
            TARGET_STREAM,
        ),
        ("batch segmentation, per sample", batch[0] / n, batch[1] / n, None),
    ]
    failed = print_table(console, "skill recognition (thesis 4.2–4.3)", rows)
    console.print(
        f"streaming: {n / streamed[0]:,.0f} samples/s (lists), "
        f"{n / streamed_np[0]:,.0f} samples/s (ndarray rows)"
    )
    return 1 if args.check and failed else 0


if __name__ == "__main__":
    sys.exit(main())
