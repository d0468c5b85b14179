"""Skill-sequence recognition on held-out whole-task files (thesis 5.3.1, 5.3.2): F1 of the
segmentation points (Eq. 5.3, ±0.2 s), per-sample accuracy (Eq. 5.4) and Table 5.3's
sequence check, per file, and the three approaches of Fig. 5.7 side by side (symbolic
only, data-driven only, combined).

Train on some seeds, evaluate on others (the numbers in docs/recognition.md)::

    for t in stamping assembly insertion; do
        fof demo synth-task --task $t --n 10 --seed 0 --out ${t}_0.h5
        fof demo synth-task --task $t --n 6 --seed 1 --out ${t}_1.h5
        fof demo synth-task --task $t --n 4 --seed 2 --variation nominal --out ${t}_nominal.h5
    done
    fof train-sequence --data stamping_0.h5 --data assembly_0.h5 --data insertion_0.h5 \\
        --out seq.joblib
    python benchmarks/sequence_recognition.py --model seq.joblib stamping_1.h5 \\
        assembly_1.h5 insertion_1.h5 stamping_nominal.h5 assembly_nominal.h5

Without ``--model`` the shipped default recognizer is used (trained on seed 0).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from fof_framework.recognition.sequence.defaults import (
    default_sequence_recognizer,
    load_sequence_model,
)
from fof_framework.recognition.sequence.metrics import evaluate_sequences
from fof_framework.recognition.sequence.training import read_training_demonstrations


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("files", type=Path, nargs="+", help="labelled whole-task files")
    parser.add_argument("--model", type=Path, help="sequence model (default: shipped)")
    parser.add_argument("--tolerance", type=float, default=0.2, help="± s (Eq. 5.3)")
    args = parser.parse_args(argv)
    recognizer = load_sequence_model(args.model) if args.model else default_sequence_recognizer()
    approaches = {
        "symbolic": lambda d: recognizer.symbolic(d),
        "data-driven": lambda d: recognizer.data_driven(d),
        "combined": lambda d: recognizer.recognize(d),
    }
    pooled: dict[str, list] = {name: [] for name in approaches}
    print(
        f"{'file':<28} {'n':>3} {'F1':>6} {'prec':>6} {'rec':>6} {'acc':>6} "
        f"{'seq ok':>7} {'extra':>6} {'s/demo':>7}"
    )
    for path in args.files:
        demos = read_training_demonstrations([path]).demonstrations
        per_file = []
        started = time.perf_counter()
        for demo in demos:
            for name, run in approaches.items():
                found = run(demo)
                entry = (demo.name or "?", len(demo), demo.sample_rate, demo.segments, found)
                pooled[name].append(entry)
                if name == "combined":
                    per_file.append(entry)
        seconds = (time.perf_counter() - started) / max(1, len(demos))
        result = evaluate_sequences(per_file, tolerance_seconds=args.tolerance)
        print(
            f"{path.name:<28} {len(demos):>3} {result.f1:>6.3f} {result.precision:>6.3f} "
            f"{result.recall:>6.3f} {result.accuracy:>6.3f} "
            f"{result.matching_sequences:>3}/{len(demos):<3} "
            f"{result.mean_extra_skills:>+6.2f} {seconds:>7.2f}"
        )
    print()
    print(f"{'approach (all files)':<28} {'F1':>6} {'acc':>6} {'seq ok':>7} {'extra':>6}")
    for name, entries in pooled.items():
        result = evaluate_sequences(entries, tolerance_seconds=args.tolerance)
        print(
            f"{name:<28} {result.f1:>6.3f} {result.accuracy:>6.3f} "
            f"{result.matching_sequences:>3}/{len(entries):<3} {result.mean_extra_skills:>+6.2f}"
        )


if __name__ == "__main__":
    main()
