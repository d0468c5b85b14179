"""Models trained on stored feature sets, compared on one held-out demonstration file.

Each feature set (``fof features --out``; default: the shipped one) trains the default
classifier twice — with the thesis' plain min-max normalisation and with this project's
compression (``SkillClassifier(compress=…)``) — and the shipped set once more on its
Table 4.1 columns alone (without the contact-frame features, IDs 30–32). Every model is
evaluated on the held-out file, overall and per family. A set of an older feature
version with the 30 Table 4.1 columns (before issue 11's contact-frame features) is
evaluated on the test file's Table 4.1 columns. docs/recognition.md compares the default
model before issue 11 with today's this way::

    git show adbad89:src/fof_framework/recognition/default_features.npz > before.npz
    python benchmarks/compare_feature_sets.py --test test.h5 before.npz
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from fof_framework.demo.io import read_demonstrations
from fof_framework.recognition.classifier import SkillClassifier
from fof_framework.recognition.defaults import DEFAULT_FEATURES, load_features
from fof_framework.recognition.features import FEATURE_NAMES, TABLE_4_1
from fof_framework.recognition.pipeline import contact_dataset


def _stored(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Features and labels of a set; an older version is accepted when it is Table 4.1."""
    try:
        stored = load_features(path)
        return stored.X, stored.y
    except ValueError:
        with np.load(path, allow_pickle=False) as f:
            features, labels = f["X"].astype(float), f["y"].astype(object)
        if features.shape[1] != len(FEATURE_NAMES[TABLE_4_1]):
            raise
        return features, labels


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("features", nargs="*", type=Path, help="feature sets (.npz)")
    parser.add_argument("--test", type=Path, required=True, help="held-out demonstrations")
    parser.add_argument("--by", default="family", help="attribute to break down by")
    args = parser.parse_args(argv)
    test = contact_dataset(read_demonstrations(args.test))
    groups = test.group_values(args.by)
    columns: list[tuple[str, np.ndarray]] = []
    for path in [*args.features, DEFAULT_FEATURES]:
        features, labels = _stored(path)
        variants = [("", slice(None))]
        if path == DEFAULT_FEATURES:
            variants.append((" Table 4.1 only", TABLE_4_1))
        for suffix, cols in variants:
            train = features[:, cols]
            held_out = test.X[:, : train.shape[1]]  # Table 4.1 comes first
            for compress in (False, True):
                if suffix and not compress:
                    continue
                clf = SkillClassifier(compress=compress).fit(train, labels)
                name = f"{path.stem}{suffix}{' compressed' if compress else ' min-max'}"
                columns.append((name, clf.predict(held_out) == test.y))
    for number, (name, right) in enumerate(columns):
        print(f"[{number}] {name:<48} accuracy {right.mean():.3f} on {len(right)} segments")
    print(f"{args.by:<32}" + "".join(f"{f'[{i}]':>7}" for i in range(len(columns))) + "      n")
    for group in sorted(set(groups.tolist())):
        rows = groups == group
        cells = "".join(f"{right[rows].mean():7.3f}" for _, right in columns)
        print(f"{group or '(none)':<32}{cells}{rows.sum():7d}")


if __name__ == "__main__":
    main()
