"""The default skill classifier, available right after install (thesis 4.2.5: a small
labelled set bootstraps the system).

The package ships the *features* of a teaching-simulator training set
(``default_features.npz``: Z ∈ ℝ^{m×30}, labels, tools, environments, the feature
version, and how it was made), not a pickled model: training takes a fraction of a second
(the benchmark says how little), and a feature file cannot break with a new scikit-learn
release the way a pickle can. Regenerate it after a feature change with::

    fof dataset build --per-class 50 --seed 0 --teacher mixed --out kroco_sim.h5
    fof features --data kroco_sim.h5 --out src/fof_framework/recognition/default_features.npz

The file records its provenance (:attr:`FeatureSet.provenance`: the data file and its
SHA-256, what the demonstrations were made with, the package version and the date) and
each row's family, so that a leave-one-family-out evaluation can be run on it.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..files import atomic_write
from .classifier import SkillClassifier
from .features import FEATURE_VERSION

DEFAULT_FEATURES = Path(__file__).with_name("default_features.npz")
"""The shipped feature set."""


@dataclass(frozen=True)
class FeatureSet:
    """A stored feature matrix with its labels and groups."""

    X: NDArray
    y: NDArray
    tools: NDArray
    environments: NDArray
    feature_version: str
    source: str
    families: NDArray = field(default_factory=lambda: np.zeros(0, dtype=object))
    """Each row's family (``""`` where unknown; empty for files without families)."""
    provenance: dict = field(default_factory=dict)
    """How the set was made (see :func:`save_features`)."""


def save_features(
    path: str | os.PathLike[str],
    X: NDArray,  # noqa: N803
    y: NDArray,
    tools: NDArray,
    environments: NDArray,
    *,
    source: str,
    families: NDArray | None = None,
    provenance: dict | None = None,
) -> Path:
    """Write a feature set (atomically) for :func:`load_features`.

    Args:
        families: each row's family (issue 11's held-out families); ``""`` where unknown.
        provenance: JSON-serialisable facts about how the set was made.
    """
    path = Path(path)
    fam = np.full(len(y), "", dtype=object) if families is None else np.asarray(families)
    if len(fam) != len(y):
        raise ValueError(f"families has {len(fam)} entries but y has {len(y)}")
    facts = json.dumps(provenance or {}, sort_keys=True, default=str)

    def write(tmp: str) -> None:
        with open(tmp, "wb") as handle:  # a file object: numpy would append .npz to a name
            np.savez_compressed(
                handle,
                X=np.asarray(X, dtype=float),
                y=np.asarray(y, dtype=str),
                tools=np.asarray(tools, dtype=str),
                environments=np.asarray(environments, dtype=str),
                feature_version=np.asarray(FEATURE_VERSION),
                source=np.asarray(source),
                families=np.asarray(fam, dtype=str),
                provenance=np.asarray(facts),
            )

    return atomic_write(path, write)


def load_features(path: str | os.PathLike[str] = DEFAULT_FEATURES) -> FeatureSet:
    """Read a feature set; refuses one computed with another feature version.

    Raises:
        ValueError: unreadable file, missing arrays, or another feature version.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as f:
            data = {k: f[k] for k in ("X", "y", "tools", "environments", "feature_version")}
            source = str(f["source"]) if "source" in f else ""
            families = f["families"].astype(object) if "families" in f else None
            provenance = json.loads(str(f["provenance"])) if "provenance" in f else {}
    except (OSError, KeyError, ValueError) as error:
        raise ValueError(f"{path}: not a feature set ({error})") from None
    version = str(data["feature_version"])
    if version != FEATURE_VERSION:
        raise ValueError(
            f"{path}: features of version {version!r}, but this fof_framework computes "
            f"{FEATURE_VERSION!r}; regenerate it with `fof features --data SET.h5 --out {path}`"
        )
    return FeatureSet(
        data["X"].astype(float),
        data["y"].astype(object),
        data["tools"].astype(object),
        data["environments"].astype(object),
        version,
        source,
        np.full(len(data["y"]), "", dtype=object) if families is None else families,
        provenance,
    )


@lru_cache(maxsize=1)
def default_classifier() -> SkillClassifier:
    """The classifier trained on the shipped feature set (C = 100, thesis 4.2.4), with
    Platt-scaled probabilities for ``fof recognize``'s reject option."""
    features = load_features(DEFAULT_FEATURES)
    clf = SkillClassifier(probability=True).fit(features.X, features.y)
    clf.training_info_["dataset"] = f"{DEFAULT_FEATURES.name}: {features.source}"
    return clf


__all__ = ["DEFAULT_FEATURES", "FeatureSet", "default_classifier", "load_features", "save_features"]
