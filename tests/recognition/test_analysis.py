"""Mutual-information ranking and k-best ablation (thesis 4.2.3, Figs. 4.15/4.16)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.io import KROCO_LABELS
from fof_framework.recognition.analysis import (
    k_best_ablation,
    mutual_information_ranking,
    plot_ablation,
    plot_ranking,
)


def informative_data(n_per_class: int = 10, seed: int = 0):
    """30 features: 0, 7 and 21 carry the class, the rest is pure noise."""
    rng = np.random.default_rng(seed)
    y = np.repeat(np.array(KROCO_LABELS, dtype=object), n_per_class)
    cid = np.repeat(np.arange(len(KROCO_LABELS)), n_per_class).astype(float)
    X = rng.normal(0.0, 1.0, (len(y), 30))
    X[:, 7] = 3.0 * cid + rng.normal(0.0, 0.2, len(y))
    X[:, 21] = -2.0 * cid + rng.normal(0.0, 0.5, len(y))
    X[:, 0] = np.where(cid % 2 == 0, 1.0, -1.0) * 4 + rng.normal(0.0, 0.3, len(y))
    return X, y


@pytest.fixture(scope="module")
def data():
    return informative_data()


@pytest.fixture(scope="module")
def ranking(data):
    X, y = data
    return mutual_information_ranking(X, y, feature_names=[f"f{i}" for i in range(30)])


def test_mi_ranking_puts_informative_first(ranking):
    assert len(ranking) == 30
    assert {r.id for r in ranking[:2]} == {7, 21}
    assert {r.id for r in ranking[:3]} == {0, 7, 21}
    scores = [r.score for r in ranking]
    assert scores == sorted(scores, reverse=True)
    assert ranking[0].name == f"f{ranking[0].id}"
    assert sorted(r.id for r in ranking) == list(range(30))
    # Informative features score clearly above every noise feature.
    assert ranking[2].score > 2 * ranking[3].score


def test_mi_ranking_default_names_and_validation(data):
    X, y = data
    small = mutual_information_ranking(X[:, :5], y)
    assert [r.name for r in sorted(small)] == [f"feature_{i}" for i in range(5)]
    with pytest.raises(ValueError, match="feature names"):
        mutual_information_ranking(X, y, feature_names=["a"])


def test_k_best_ablation(data, ranking, tmp_path):
    X, y = data
    rows = k_best_ablation(X, y, ranking, folds=2)
    assert [r.k for r in rows] == list(range(1, 31))
    assert all(0.0 <= r.mean_accuracy <= 1.0 and r.std_accuracy >= 0.0 for r in rows)
    # Two informative features already separate the classes well; noise-only k=30 still works.
    assert rows[1].mean_accuracy >= 0.9
    few = k_best_ablation(X, y, [r.id for r in ranking], folds=2, ks=(1, 3))
    assert [r.k for r in few] == [1, 3]
    assert few[1].mean_accuracy == pytest.approx(rows[2].mean_accuracy)
    with pytest.raises(ValueError, match="outside"):
        k_best_ablation(X, y, ranking, folds=2, ks=(0,))

    p1 = plot_ranking(ranking, tmp_path / "mi.png")
    p2 = plot_ablation(rows, tmp_path / "sub" / "ablation.png")
    for p in (p1, p2):
        assert p.exists() and p.stat().st_size > 0
        assert p.read_bytes()[:4] == b"\x89PNG"
