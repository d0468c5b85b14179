"""The default skill classifier, available right after install (thesis 4.2.5: a small
labelled set bootstraps the system).

The package ships the *features* of a teaching-simulator training set
(``default_features.npz``: Z ∈ ℝ^{m×30}, labels, tools, environments, the feature
version, and how it was made), not a pickled model: training takes a fraction of a second
(the benchmark says how little), and a feature file cannot break with a new scikit-learn
release the way a pickle can. Regenerate it after a feature change with::

    fof dataset build --per-class 50 --seed 0 --out kroco_sim.h5
    fof features --data kroco_sim.h5 --out src/fof_framework/recognition/default_features.npz
"""

from __future__ import annotations

import os
from dataclasses import dataclass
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


def save_features(
    path: str | os.PathLike[str],
    X: NDArray,  # noqa: N803
    y: NDArray,
    tools: NDArray,
    environments: NDArray,
    *,
    source: str,
) -> Path:
    """Write a feature set (atomically) for :func:`load_features`."""
    path = Path(path)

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
