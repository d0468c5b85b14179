"""The data-driven sliding-window recognition alone (thesis Algorithm 2) on whole tasks.

Trains :class:`~fof_framework.recognition.sequence.WindowRecognizer` on labelled
whole-task files (``fof demo synth-task``) and labels every sample of held-out ones;
prints the per-sample accuracy over the samples of classified skills (the gripper skills
are the symbolic pipeline's), the accuracy once a window lies inside one skill (W samples
after each boundary), and how many segments it finds against the ground truth's (all of
them, gripper skills included)::

    fof demo synth-task --task stamping --n 6 --seed 0 --out st0.h5
    fof demo synth-task --task stamping --n 4 --seed 1 --out st1.h5
    python benchmarks/window_recognition.py --train st0.h5 --test st1.h5
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from fof_framework.demo.io import read_demonstrations
from fof_framework.recognition.sequence import (
    CLASSIFIED_SKILLS,
    WINDOW_SECONDS,
    WindowRecognizer,
    label_runs,
    training_windows,
)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--train", type=Path, nargs="+", required=True)
    parser.add_argument("--test", type=Path, nargs="+", required=True)
    args = parser.parse_args(argv)
    train = [d for path in args.train for d in read_demonstrations(path)]
    features, labels = training_windows(train)
    model = WindowRecognizer().fit(features, labels)
    print(f"trained on {len(labels)} windows and segments of {len(train)} demonstrations")
    print(f"{'demonstration':<28}{'accuracy':>9}{'settled':>9}{'segments':>10}{'truth':>7}")
    right = settled_right = total = settled_total = 0
    for path in args.test:
        for demo in read_demonstrations(path):
            predicted = model.predict_samples(demo.data, sample_rate=demo.sample_rate)
            truth = np.array(demo.labels, dtype=object)
            classified = np.isin(truth, CLASSIFIED_SKILLS)
            settled = np.zeros(len(demo), dtype=bool)
            width = round(WINDOW_SECONDS * demo.sample_rate)
            for seg in demo.segments:
                settled[seg.start + width : seg.end] = True
            settled &= classified
            hits = predicted == truth
            right += int(hits[classified].sum())
            total += int(classified.sum())
            settled_right += int(hits[settled].sum())
            settled_total += int(settled.sum())
            n_truth = len(demo.segments)  # gripper skills too: the prediction covers them
            print(
                f"{demo.name:<28}{hits[classified].mean():9.3f}{hits[settled].mean():9.3f}"
                f"{len(label_runs(predicted)):10d}{n_truth:7d}"
            )
    print(f"{'all':<28}{right / total:9.3f}{settled_right / settled_total:9.3f}")


if __name__ == "__main__":
    main()
