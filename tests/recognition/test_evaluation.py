"""Classification reports, cross-validation and grid search (thesis 4.2.3, 4.2.4, 4.3)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fof_framework.recognition.classifier import SkillClassifier
from fof_framework.recognition.evaluation import (
    ClassificationReport,
    cross_validate,
    grid_search,
)


def test_grid_search_small(data):
    X, y, _ = data
    best, summary = grid_search(X, y, C_grid=(1, 100), gamma_grid=("scale", 0.1), folds=3)
    assert isinstance(best, SkillClassifier)
    assert len(summary.rows) == 4
    assert set(summary.best_params) == {"C", "gamma"}
    assert 0.0 <= summary.best_score <= 1.0
    assert best.score(X, y) == pytest.approx(1.0)
    assert "rank" in summary.to_text()


def test_cross_validate_stratified(data):
    X, y, _ = data
    res = cross_validate(X, y, folds=3)
    assert len(res.fold_accuracies) == 3
    assert res.accuracy_mean == pytest.approx(1.0)
    assert res.confusion.shape == (8, 8)
    assert res.confusion.sum() == len(y)
    assert np.all(res.predictions == y)
    assert res.group_accuracy is None
    json.dumps(res.to_dict())


def test_cross_validation_that_cannot_be_split_says_why(data):
    X, y, _ = data
    keep = np.concatenate([np.flatnonzero(y == c)[:2] for c in np.unique(y)])
    with pytest.raises(ValueError, match=r"5-fold .* at least 5 segments .* \(use 2 folds"):
        cross_validate(X[keep], y[keep], folds=5)
    assert len(cross_validate(X[keep], y[keep], folds=2).fold_accuracies) == 2
    with pytest.raises(ValueError, match="leave-one-group-out needs at least 2 groups"):
        cross_validate(X, y, groups=["gripper"] * len(y))
    with pytest.raises(ValueError, match="at least 2 folds"):
        cross_validate(X, y, folds=1)


def test_cross_validate_leave_one_group_out_with_missing_class(data):
    X, y, _ = data
    groups = np.tile(["tool_a", "tool_b", "tool_c"], len(y) // 3)
    # All 'push' samples belong to tool_c: held out, the model has never seen 'push'.
    groups[y == "push"] = "tool_c"
    res = cross_validate(X, y, groups=groups)
    assert set(res.group_accuracy) == {"tool_a", "tool_b", "tool_c"}
    assert len(res.fold_accuracies) == 3
    assert res.group_accuracy["tool_a"] == pytest.approx(1.0)
    assert res.group_accuracy["tool_c"] < 1.0
    k = res.labels.index("push")
    assert res.report.recall[k] == 0.0
    assert ["push"] in res.missing_classes
    assert any("push" in n for n in res.notes)
    assert np.all(res.predictions[y != "push"] == y[y != "push"])


def test_classification_report(tmp_path):
    y_true = ["touch", "touch", "press", "press", "push"]
    y_pred = ["touch", "press", "press", "press", "touch"]
    rep = ClassificationReport.from_predictions(y_true, y_pred)
    assert rep.labels == ("touch", "press", "push")
    assert rep.accuracy == pytest.approx(0.6)
    np.testing.assert_array_equal(rep.confusion, [[1, 1, 0], [0, 2, 0], [1, 0, 0]])
    assert rep.recall[1] == pytest.approx(1.0)
    assert rep.precision[1] == pytest.approx(2 / 3)
    assert list(rep.support) == [2, 2, 1]
    d = rep.to_dict()
    assert json.loads(json.dumps(d)) == d
    assert d["per_class"]["push"] == {"precision": 0.0, "recall": 0.0, "f1": 0.0, "support": 1}
    text = rep.to_text()
    lines = text.splitlines()
    assert lines[0].startswith("class") and "precision" in lines[0]
    assert len({len(line) for line in lines}) == 1  # aligned columns
    assert "press" in text and "accuracy" in lines[-1]
    np.testing.assert_allclose(rep.normalized_confusion().sum(axis=1), 1.0)
    png = rep.plot_confusion(tmp_path / "fig" / "cm.png")
    assert png.exists() and png.stat().st_size > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
