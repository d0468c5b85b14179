"""Feature analysis: mutual-information ranking and k-best ablation (thesis 4.2.3).

The thesis scores each of the 30 contact features (Table 4.1) by its mutual information with
the skill label, estimated non-parametrically from k-nearest-neighbour entropy estimates
(Kraskov et al., the estimator :func:`sklearn.feature_selection.mutual_info_classif`
implements), sorts them (Fig. 4.15) and cross-validates the SVM on the k best features for
k = 1 … 30 (Fig. 4.16, accuracy converging to about 0.96).
"""

# sklearn naming (X for feature matrices) is kept on purpose.
# ruff: noqa: N803, N806

from __future__ import annotations

import importlib
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from sklearn.feature_selection import mutual_info_classif
from sklearn.model_selection import StratifiedKFold, cross_val_score

from ..files import atomic_write
from .classifier import SkillClassifier, check_features, check_folds, check_labels

__all__ = [
    "AblationRow",
    "RankedFeature",
    "k_best_ablation",
    "mutual_information_ranking",
    "plot_ablation",
    "plot_ranking",
]


class RankedFeature(NamedTuple):
    """A feature's Table 4.1 ID, name and mutual-information score (nats)."""

    id: int
    name: str
    score: float


class AblationRow(NamedTuple):
    """Cross-validated accuracy using the ``k`` best-ranked features."""

    k: int
    mean_accuracy: float
    std_accuracy: float


def _default_names(n: int) -> list[str]:
    # The feature module is optional here: fall back to generic names when it is missing or
    # its vocabulary does not match the matrix width (e.g. a reduced feature set).
    try:
        names = list(importlib.import_module("fof_framework.recognition.features").FEATURE_NAMES)
    except (ImportError, AttributeError):
        names = []
    return names if len(names) == n else [f"feature_{i}" for i in range(n)]


def mutual_information_ranking(
    X: Any,
    y: Any,
    *,
    random_state: int | None = 0,
    feature_names: Sequence[str] | None = None,
    n_neighbors: int = 3,
) -> list[RankedFeature]:
    """Features sorted by mutual information with the label, highest first (Fig. 4.15).

    ``feature_names`` defaults to ``features.FEATURE_NAMES`` (looked up lazily) when its
    length matches, else ``feature_<id>``. Equal scores keep ID order.
    """
    Xa = check_features(X)
    ya = np.asarray([str(v) for v in np.asarray(y).reshape(-1)], dtype=object)
    if len(ya) != Xa.shape[0]:
        raise ValueError(f"X has {Xa.shape[0]} samples but y has {len(ya)} labels")
    names = list(feature_names) if feature_names is not None else _default_names(Xa.shape[1])
    if len(names) != Xa.shape[1]:
        raise ValueError(f"{len(names)} feature names for {Xa.shape[1]} features")
    scores = mutual_info_classif(
        Xa, ya, discrete_features=False, n_neighbors=n_neighbors, random_state=random_state
    )
    order = np.argsort(-scores, kind="stable")
    return [RankedFeature(int(i), str(names[i]), float(scores[i])) for i in order]


def _ranked_ids(ranking: Sequence[Any]) -> list[int]:
    """IDs from a ranking given as RankedFeature/tuples ``(id, ...)`` or plain ints."""
    return [int(r[0]) if isinstance(r, tuple | list) else int(r) for r in ranking]


def k_best_ablation(
    X: Any,
    y: Any,
    ranking: Sequence[Any],
    *,
    folds: int = 5,
    ks: Sequence[int] | None = None,
    random_state: int | None = 0,
    **classifier_params: Any,
) -> list[AblationRow]:
    """Stratified ``folds``-fold CV accuracy of :class:`SkillClassifier` on the k best features.

    ``ks`` defaults to ``1 … len(ranking)`` (1 … 30 for the full feature set, Fig. 4.16).
    The same shuffled folds are used for every k so the curve compares like with like.
    """
    Xa = check_features(X)
    est = SkillClassifier(**classifier_params)
    ya = check_labels(y, est.labels)
    ids = _ranked_ids(ranking)
    if not ids or max(ids) >= Xa.shape[1] or min(ids) < 0:
        raise ValueError(f"ranking IDs must lie in 0 … {Xa.shape[1] - 1}")
    ks = list(ks) if ks is not None else list(range(1, len(ids) + 1))
    bad = [k for k in ks if not 1 <= k <= len(ids)]
    if bad:
        raise ValueError(f"k values {bad} outside 1 … {len(ids)}")
    check_folds(ya, folds)
    cv = StratifiedKFold(n_splits=folds, shuffle=True, random_state=random_state)
    rows = []
    for k in ks:
        scores = cross_val_score(est, Xa[:, ids[:k]], ya, cv=cv, scoring="accuracy")
        rows.append(AblationRow(int(k), float(np.mean(scores)), float(np.std(scores))))
    return rows


def _figure(width: float, height: float) -> Any:
    # Figure + Agg canvas directly: no pyplot global state, works headless.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Any, path: str | os.PathLike[str]) -> Path:
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    atomic_write(out, lambda tmp: fig.savefig(tmp, format="png", dpi=100))
    return out


def plot_ranking(ranking: Sequence[Any], path: str | os.PathLike[str]) -> Path:
    """Bar chart of the MI score per feature ID in ranked order (like Fig. 4.15)."""
    fig = _figure(max(6.0, 0.28 * len(ranking)), 3.5)
    ax = fig.add_subplot(1, 1, 1)
    ids = [str(r[0]) for r in ranking]
    ax.bar(range(len(ranking)), [float(r[2]) for r in ranking], color="tab:blue")
    ax.set_xticks(range(len(ranking)), ids, fontsize=7)
    ax.set_xlabel("feature ID (sorted by score)")
    ax.set_ylabel("mutual information score")
    return _save(fig, path)


def plot_ablation(results: Sequence[Any], path: str | os.PathLike[str]) -> Path:
    """CV accuracy (mean ± std) over the number of best features k (like Fig. 4.16)."""
    fig = _figure(6.0, 3.5)
    ax = fig.add_subplot(1, 1, 1)
    k = np.array([r[0] for r in results], dtype=float)
    mean = np.array([r[1] for r in results], dtype=float)
    std = np.array([r[2] for r in results], dtype=float)
    ax.plot(k, mean, marker="o", markersize=3)
    ax.fill_between(k, mean - std, mean + std, alpha=0.25)
    ax.set_ylim(0.0, 1.05)
    ax.set_xlabel("number of best features k")
    ax.set_ylabel("classification accuracy")
    ax.grid(True, alpha=0.3)
    return _save(fig, path)
