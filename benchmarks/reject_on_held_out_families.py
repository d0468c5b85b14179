"""How the reject option would do on ways of doing a skill the model has never seen.

Each family of a demonstration file (``attributes["family"]``) is held out in turn: a
classifier with Platt-scaled probabilities (``SkillClassifier(probability=True)``, as the
default model) is trained on every other family and gives the held-out family's
probabilities; :func:`~fof_framework.recognition.evaluation.reject_option` then says, per
margin, how many segments the person would be asked about and how many of the wrong
suggestions that would have caught. docs/recognition.md ("Probabilities and the reject
option") reports::

    python benchmarks/reject_on_held_out_families.py --data kroco_sim.h5
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from fof_framework.demo.io import read_demonstrations
from fof_framework.recognition.classifier import SkillClassifier
from fof_framework.recognition.evaluation import reject_option
from fof_framework.recognition.pipeline import contact_dataset


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, required=True, help="demonstrations")
    parser.add_argument("--by", default="family", help="attribute to hold out by")
    parser.add_argument("--margins", default="0.1,0.2,0.4,0.6", help="comma-separated")
    args = parser.parse_args(argv)
    margins = [float(m) for m in args.margins.split(",")]
    data = contact_dataset(read_demonstrations(args.data))
    groups = data.group_values(args.by)
    labels = sorted(set(data.y.tolist()))
    proba = np.zeros((len(data.y), len(labels)))
    predicted = np.empty(len(data.y), dtype=object)
    tested = np.zeros(len(data.y), dtype=bool)
    for group in sorted({g for g in groups.tolist() if g}):
        held = groups == group
        rest = ~held
        if not set(data.y[held]) <= set(data.y[rest]):
            continue  # the skill's only family: the model could not know the class
        clf = SkillClassifier(probability=True, labels=labels).fit(data.X[rest], data.y[rest])
        proba[held] = clf.predict_proba(data.X[held])
        predicted[held] = clf.predict(data.X[held])
        tested |= held
    right = predicted[tested] == data.y[tested]
    print(f"{tested.sum()} segments held out by {args.by}: accuracy {right.mean():.3f}")
    print(f"{'margin':>7} {'asked':>8} {'accuracy on the rest':>21} {'errors asked':>13}")
    for row in reject_option(proba[tested], data.y[tested], predicted[tested], margins):
        sure = row["sure_accuracy"]
        caught = row["errors_caught"]
        print(
            f"{row['margin']:7.2f} {row['unsure_share']:8.1%} "
            f"{'-' if sure is None else f'{sure:.3f}':>21} "
            f"{'-' if caught is None else f'{caught:.0%}':>13}"
        )


if __name__ == "__main__":
    main()
