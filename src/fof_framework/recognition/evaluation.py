"""Evaluation of the skill classifier (thesis 4.2.3, 4.2.4, 4.3).

:class:`ClassificationReport` (accuracy, per-class precision/recall/F1, the confusion matrix
and its plot, like Fig. 4.21b), :func:`cross_validate` (stratified k-fold as in 4.3.2, or
leave-one-group-out over tools / environments as in 4.3.3) and :func:`grid_search` (the
5-fold search over ``C`` and ``γ`` of 4.2.4) around :class:`~.classifier.SkillClassifier`.
"""

# sklearn naming (X for matrices, C for the SVM regulariser) is kept on purpose.
# ruff: noqa: N803, N806

from __future__ import annotations

import os
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sklearn.metrics import confusion_matrix, precision_recall_fscore_support
from sklearn.model_selection import GridSearchCV, LeaveOneGroupOut, StratifiedKFold

from ..constants import CORRECTION_WEIGHT
from ..demo.io import KROCO_LABELS
from ..files import atomic_write
from .classifier import SkillClassifier, check_features, check_folds, check_groups, check_labels

__all__ = [
    "CVResult",
    "ClassificationReport",
    "FamilyHoldOut",
    "FamilyResult",
    "GridSearchSummary",
    "cross_validate",
    "grid_search",
    "hold_out_families",
    "reject_option",
]


@dataclass
class ClassificationReport:
    """Accuracy, per-class precision/recall/F1/support and confusion matrix (thesis 4.3).

    Build with :meth:`from_predictions`. ``confusion[i, j]`` counts samples of true class
    ``labels[i]`` predicted as ``labels[j]``.
    """

    labels: tuple[str, ...]
    confusion: NDArray[np.int64]
    accuracy: float
    precision: NDArray[np.float64]
    recall: NDArray[np.float64]
    f1: NDArray[np.float64]
    support: NDArray[np.int64]

    @classmethod
    def from_predictions(
        cls, y_true: Any, y_pred: Any, *, labels: Sequence[Any] | NDArray | None = None
    ) -> ClassificationReport:
        """Report for true vs predicted labels (compared as strings).

        ``labels`` fixes rows/columns, e.g. a classifier's ``classes_``; default: the KROCO
        labels that occur in either array (in vocabulary order), followed by any other
        label alphabetically.
        """
        yt = np.array([str(v) for v in np.asarray(y_true).reshape(-1)], dtype=object)
        yp = np.array([str(v) for v in np.asarray(y_pred).reshape(-1)], dtype=object)
        if len(yt) != len(yp):
            raise ValueError(f"y_true has {len(yt)} entries but y_pred has {len(yp)}")
        if labels is None:
            seen = set(yt) | set(yp)
            names = [c for c in KROCO_LABELS if c in seen] + sorted(seen - set(KROCO_LABELS))
        else:
            names = [str(c) for c in labels]
        cm = confusion_matrix(yt, yp, labels=names)
        p, r, f, s = precision_recall_fscore_support(yt, yp, labels=names, zero_division=0)
        acc = float(np.mean(yt == yp)) if len(yt) else float("nan")
        return cls(tuple(names), cm, acc, p, r, f, s)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable dict (plain floats/ints/lists)."""
        return {
            "accuracy": float(self.accuracy),
            "labels": list(self.labels),
            "confusion": self.confusion.astype(int).tolist(),
            "per_class": {
                c: {
                    "precision": float(self.precision[i]),
                    "recall": float(self.recall[i]),
                    "f1": float(self.f1[i]),
                    "support": int(self.support[i]),
                }
                for i, c in enumerate(self.labels)
            },
        }

    def to_text(self) -> str:
        """Aligned table of per-class metrics plus overall accuracy."""
        w = max([len("accuracy")] + [len(c) for c in self.labels])
        lines = [f"{'class':<{w}}  precision  recall     f1  support"]
        for i, c in enumerate(self.labels):
            lines.append(
                f"{c:<{w}}  {self.precision[i]:9.3f}  {self.recall[i]:6.3f}  "
                f"{self.f1[i]:5.3f}  {int(self.support[i]):7d}"
            )
        lines.append(
            f"{'accuracy':<{w}}  {self.accuracy:9.3f}  {'':6}  {'':5}  {int(self.support.sum()):7d}"
        )
        return "\n".join(lines)

    def normalized_confusion(self) -> NDArray[np.float64]:
        """Row-normalised confusion matrix (rows without samples stay zero, not NaN)."""
        cm = self.confusion.astype(float)
        rows = cm.sum(axis=1, keepdims=True)
        return np.divide(cm, rows, out=np.zeros_like(cm), where=rows > 0)

    def plot_confusion(self, path: str | os.PathLike[str], *, title: str | None = None) -> Path:
        """Save a row-normalised, annotated confusion matrix image (like thesis Fig. 4.21b)."""
        # Figure + Agg canvas directly: no pyplot global state, no backend switching.
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        norm = self.normalized_confusion()
        n = len(self.labels)
        fig = Figure(figsize=(1.0 + 0.8 * n, 0.8 + 0.7 * n))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
        im = ax.imshow(norm, vmin=0.0, vmax=1.0, cmap="Blues")
        ax.set_xticks(range(n), self.labels, rotation=45, ha="right")
        ax.set_yticks(range(n), self.labels)
        ax.set_xlabel("predicted")
        ax.set_ylabel("true")
        for i in range(n):
            for j in range(n):
                ax.text(
                    j,
                    i,
                    f"{norm[i, j]:.2f}",
                    ha="center",
                    va="center",
                    color="white" if norm[i, j] > 0.5 else "black",
                    fontsize=8,
                )
        ax.set_title(title or f"accuracy {self.accuracy:.3f}")
        fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
        fig.tight_layout()
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(out, lambda tmp: fig.savefig(tmp, format="png", dpi=100))
        return out


@dataclass
class CVResult:
    """Outcome of :func:`cross_validate`.

    ``predictions[i]`` is the out-of-fold prediction for sample ``i``. ``missing_classes``
    lists, per fold, test-fold classes absent from that fold's training data (the SVC cannot
    predict them, so their recall there is 0). ``group_accuracy`` is filled in for
    leave-one-group-out.
    """

    fold_accuracies: NDArray[np.float64]
    predictions: NDArray
    report: ClassificationReport
    missing_classes: list[list[str]] = field(default_factory=list)
    group_accuracy: dict[str, float] | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def accuracy_mean(self) -> float:
        return float(np.mean(self.fold_accuracies))

    @property
    def accuracy_std(self) -> float:
        return float(np.std(self.fold_accuracies))

    @property
    def confusion(self) -> NDArray[np.int64]:
        return self.report.confusion

    @property
    def labels(self) -> tuple[str, ...]:
        return self.report.labels

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable summary (without the per-sample predictions)."""
        return {
            "accuracy_mean": self.accuracy_mean,
            "accuracy_std": self.accuracy_std,
            "fold_accuracies": [float(a) for a in self.fold_accuracies],
            "missing_classes": self.missing_classes,
            "group_accuracy": self.group_accuracy,
            "notes": list(self.notes),
            "report": self.report.to_dict(),
        }


def _vocabulary_order(labels: Sequence[Hashable] | None, present: set[Any]) -> list[Any]:
    """``present`` labels in the classifier's class order (vocabulary first, then sorted)."""
    order = list(labels) if labels is not None else list(KROCO_LABELS)
    first = [c for c in order if c in present]
    return first + sorted(present - set(first), key=str)


def cross_validate(
    X: Any,
    y: Any,
    *,
    folds: int = 5,
    groups: Any = None,
    random_state: int | None = 0,
    **classifier_params: Any,
) -> CVResult:
    """Cross-validated evaluation of :class:`SkillClassifier` (thesis 4.2.3, 4.3.3).

    Without ``groups``: stratified ``folds``-fold CV (shuffled with ``random_state``). With
    ``groups`` (one id per sample, e.g. tool or environment): leave-one-group-out, reporting
    the accuracy per held-out group. A training fold that lacks a class does not fail; the
    class is listed in :attr:`CVResult.missing_classes`. A training fold with a single class
    predicts that class (noted in :attr:`CVResult.notes`).
    """
    params = dict(classifier_params)
    params.setdefault("random_state", random_state)
    labels = params.get("labels")
    Xa = check_features(X)
    ya = check_labels(y, labels)
    if len(ya) != Xa.shape[0]:
        raise ValueError(f"X has {Xa.shape[0]} samples but y has {len(ya)} labels")
    if groups is not None:
        ga = np.asarray(groups).reshape(-1)
        if len(ga) != len(ya):
            raise ValueError(f"groups has {len(ga)} entries but y has {len(ya)}")
        check_groups(ga)
        splits = list(LeaveOneGroupOut().split(Xa, ya, ga))
    else:
        ga = None
        check_folds(ya, folds)
        cv = StratifiedKFold(n_splits=folds, shuffle=True, random_state=random_state)
        splits = list(cv.split(Xa, ya))

    pred = np.empty(len(ya), dtype=object)
    accs: list[float] = []
    missing: list[list[str]] = []
    notes: list[str] = []
    group_acc: dict[str, float] = {}
    for k, (tr, te) in enumerate(splits):
        train_classes = set(ya[tr].tolist())
        absent = set(ya[te].tolist()) - train_classes
        missing.append(_vocabulary_order(labels, absent))
        if len(train_classes) < 2:
            (only,) = train_classes
            pred[te] = only
            notes.append(f"fold {k}: training data has only class {only!r}; predicted it")
        else:
            clf = SkillClassifier(**params).fit(Xa[tr], ya[tr])
            pred[te] = clf.predict(Xa[te])
        acc = float(np.mean(pred[te] == ya[te]))
        accs.append(acc)
        if ga is not None:
            group_acc[str(ga[te][0])] = acc
        if missing[-1]:
            notes.append(f"fold {k}: classes {missing[-1]} absent from training, not predictable")
    seen = set(ya.tolist()) | set(pred.tolist())
    report = ClassificationReport.from_predictions(ya, pred, labels=_vocabulary_order(labels, seen))
    return CVResult(
        fold_accuracies=np.array(accs),
        predictions=pred,
        report=report,
        missing_classes=missing,
        group_accuracy=group_acc if ga is not None else None,
        notes=notes,
    )


def reject_option(
    probabilities: Any, y_true: Any, predicted: Any, margins: Sequence[float]
) -> list[dict[str, float | None]]:
    """How the reject option (thesis 4.2.5: ask rather than tell) would have done.

    A segment is *unsure* at ``margin`` when its second most probable skill is within
    ``margin`` of the most probable one (as :meth:`~.pipeline.RecognizedSegment.
    candidates`). Per margin: the share of segments the person would be asked about, the
    accuracy on the others, and the share of the wrong suggestions that would have been
    asked about instead (``None`` where there are no sure segments / no errors).
    """
    proba = np.asarray(probabilities, dtype=float)
    truth, guess = np.asarray(y_true, dtype=object), np.asarray(predicted, dtype=object)
    if proba.ndim != 2 or len(proba) != len(truth) or len(truth) != len(guess):
        raise ValueError("probabilities must be (m, classes) with one row per label")
    top2 = np.sort(proba, axis=1)[:, -2:] if proba.shape[1] > 1 else np.ones((len(proba), 2))
    gap = top2[:, 1] - top2[:, 0]
    wrong = guess != truth
    rows = []
    for margin in margins:
        unsure = gap < margin if proba.shape[1] > 1 else np.zeros(len(gap), dtype=bool)
        sure = ~unsure
        rows.append(
            {
                "margin": float(margin),
                "unsure_share": float(unsure.mean()) if len(unsure) else 0.0,
                "sure_accuracy": float((~wrong[sure]).mean()) if sure.any() else None,
                "errors_caught": float(unsure[wrong].mean()) if wrong.any() else None,
            }
        )
    return rows


@dataclass(frozen=True)
class FamilyResult:
    """One held-out family of :func:`hold_out_families`.

    Attributes:
        family: the family id (e.g. ``"press_and_slide:zigzag"``).
        classes: the skills its samples are labelled with.
        n: its number of samples.
        accuracy: accuracy on all of them, the family never seen in training.
        confused_with: the most frequent wrong prediction (``None``: none wrong).
        corrected: ``k -> accuracy`` on the family's other samples after ``k`` of its
            samples, corrected by the person, joined the training data (mean over the
            random draws; missing where the family has no more than ``k`` samples).
    """

    family: str
    classes: tuple[str, ...]
    n: int
    accuracy: float
    confused_with: str | None
    corrected: dict[int, float] = field(default_factory=dict)


@dataclass
class FamilyHoldOut:
    """Outcome of :func:`hold_out_families`: one :class:`FamilyResult` per family."""

    results: list[FamilyResult]
    corrections: tuple[int, ...]
    notes: list[str] = field(default_factory=list)

    @property
    def worst(self) -> FamilyResult:
        """The family recognised worst without corrections."""
        if not self.results:
            raise ValueError("no family could be held out")
        return min(self.results, key=lambda r: (r.accuracy, r.family))

    def pooled_accuracy(self, k: int = 0) -> float:
        """Sample-weighted accuracy over the families (``k`` corrections; only the
        families that have a result for ``k``)."""
        rows = [
            (r.accuracy if k == 0 else r.corrected[k], r.n - k)
            for r in self.results
            if k == 0 or k in r.corrected
        ]
        total = sum(n for _, n in rows)
        return sum(a * n for a, n in rows) / total if total else float("nan")

    def worst_accuracy(self, k: int = 0) -> float:
        """The lowest family accuracy after ``k`` corrections."""
        values = [r.accuracy if k == 0 else r.corrected.get(k) for r in self.results]
        present = [v for v in values if v is not None]
        return min(present) if present else float("nan")

    def to_dict(self) -> dict[str, Any]:
        return {
            "corrections": list(self.corrections),
            "families": [
                {
                    "family": r.family,
                    "classes": list(r.classes),
                    "n": r.n,
                    "accuracy": r.accuracy,
                    "confused_with": r.confused_with,
                    "corrected": {str(k): a for k, a in r.corrected.items()},
                }
                for r in self.results
            ],
            "worst": self.worst.family if self.results else None,
            "pooled_accuracy": {str(k): self.pooled_accuracy(k) for k in (0, *self.corrections)},
            "worst_accuracy": {str(k): self.worst_accuracy(k) for k in (0, *self.corrections)},
            "notes": list(self.notes),
        }

    def to_text(self) -> str:
        ks = self.corrections
        head = f"{'held-out family':<32} {'n':>4} {'accuracy':>8}"
        head += "".join(f" {f'+{k} corr.':>9}" for k in ks) + "  mostly confused with"
        lines = [head]
        for r in sorted(self.results, key=lambda r: r.family):
            row = f"{r.family:<32} {r.n:>4} {r.accuracy:>8.3f}"
            for k in ks:
                row += f" {r.corrected[k]:>9.3f}" if k in r.corrected else f" {'-':>9}"
            lines.append(row + f"  {r.confused_with or ''}")
        summary = f"{'pooled':<32} {sum(r.n for r in self.results):>4} "
        summary += f"{self.pooled_accuracy():>8.3f}"
        summary += "".join(f" {self.pooled_accuracy(k):>9.3f}" for k in ks)
        worst = f"{'worst':<32} {'':>4} {self.worst_accuracy():>8.3f}"
        worst += "".join(f" {self.worst_accuracy(k):>9.3f}" for k in ks)
        if self.results:
            worst += f"  ({self.worst.family})"
        return "\n".join([*lines, summary, worst, *(f"note: {n}" for n in self.notes)])


def hold_out_families(
    X: Any,
    y: Any,
    families: Any,
    *,
    corrections: Sequence[int] = (1, 3, 5),
    repeats: int = 5,
    random_state: int | None = 0,
    correction_weight: float = CORRECTION_WEIGHT,
    **classifier_params: Any,
) -> FamilyHoldOut:
    """Hold out one family at a time: train on every other sample, test on the family.

    A *family* is one way of doing a skill that the training data may not have seen — a
    slide path shape, a hole type, a tool, a teaching style (issue 11). Samples whose
    family is ``""`` or ``None`` are never held out (they always train). A family whose
    classes have no sample outside it cannot be tested this way (the classifier could not
    know the class) and is skipped with a note.

    The correction experiment (thesis 4.2.5): ``k`` samples of the held-out family,
    labelled by the person, join the training data with ``correction_weight`` (as
    :func:`~.memory.retrain` weighs memory samples) and the accuracy is measured on the
    family's remaining samples; the mean over ``repeats`` random choices of the ``k``.
    """
    params = dict(classifier_params)
    params.setdefault("random_state", random_state)
    Xa = check_features(X)
    ya = check_labels(y, params.get("labels"))
    fa = np.array(["" if f is None else str(f) for f in np.asarray(families, dtype=object)])
    if len(fa) != len(ya) or len(ya) != Xa.shape[0]:
        raise ValueError(
            f"X, y and families differ in length ({Xa.shape[0]}, {len(ya)}, {len(fa)})"
        )
    ks = tuple(sorted({int(k) for k in corrections}))
    if any(k < 1 for k in ks):
        raise ValueError(f"corrections must be positive numbers of samples, got {list(ks)}")
    rng = np.random.default_rng(random_state)
    results: list[FamilyResult] = []
    notes: list[str] = []
    for family in sorted(set(fa.tolist()) - {""}):
        held = np.flatnonzero(fa == family)
        rest = np.flatnonzero(fa != family)
        classes = tuple(_vocabulary_order(params.get("labels"), set(ya[held].tolist())))
        unknown = [c for c in classes if c not in set(ya[rest].tolist())]
        if unknown:
            notes.append(f"{family}: not held out, the only family of {', '.join(unknown)}")
            continue
        if len(set(ya[rest].tolist())) < 2:
            notes.append(f"{family}: not held out, the rest has a single class")
            continue
        pred = SkillClassifier(**params).fit(Xa[rest], ya[rest]).predict(Xa[held])
        wrong = pred[pred != ya[held]]
        confused = None
        if len(wrong):
            values, counts = np.unique(wrong.astype(str), return_counts=True)
            confused = str(values[int(np.argmax(counts))])
        corrected: dict[int, float] = {}
        for k in ks:
            if len(held) <= k:
                continue
            accs = []
            for _ in range(repeats):
                order = rng.permutation(held)
                shown, tested = order[:k], order[k:]
                train = np.concatenate([rest, shown])
                weight = np.concatenate([np.ones(len(rest)), np.full(k, correction_weight)])
                model = SkillClassifier(**params).fit(Xa[train], ya[train], sample_weight=weight)
                accs.append(float(np.mean(model.predict(Xa[tested]) == ya[tested])))
            corrected[k] = float(np.mean(accs))
        results.append(
            FamilyResult(
                family=family,
                classes=classes,
                n=len(held),
                accuracy=float(np.mean(pred == ya[held])),
                confused_with=confused,
                corrected=corrected,
            )
        )
    return FamilyHoldOut(results, ks, notes)


@dataclass
class GridSearchSummary:
    """Summary of :func:`grid_search`: best parameters and one row per grid point."""

    best_params: dict[str, Any]
    best_score: float
    rows: list[dict[str, Any]]

    def to_text(self) -> str:
        lines = [f"{'C':>8}  {'gamma':>8}  {'mean':>6}  {'std':>6}  rank"]
        for r in sorted(self.rows, key=lambda r: r["rank"]):
            lines.append(
                f"{r['C']:>8g}  {r['gamma']!s:>8}  {r['mean_accuracy']:6.3f}  "
                f"{r['std_accuracy']:6.3f}  {r['rank']:4d}"
            )
        return "\n".join(lines)


def grid_search(
    X: Any,
    y: Any,
    *,
    C_grid: Sequence[float] = (1, 10, 100, 1000),
    gamma_grid: Sequence[str | float] = ("scale", 0.01, 0.1, 1, 10),
    folds: int = 5,
    random_state: int | None = 0,
    labels: Sequence[Hashable] | None = None,
    n_jobs: int | None = None,
) -> tuple[SkillClassifier, GridSearchSummary]:
    """Stratified ``folds``-fold grid search over ``C`` and ``gamma`` (thesis 4.2.4).

    The thesis' search found ``C = 100``. Returns the best classifier refitted on all data
    and a :class:`GridSearchSummary`.
    """
    est = SkillClassifier(labels=labels, random_state=random_state)
    Xa = check_features(X)
    ya = check_labels(y, labels)
    search = GridSearchCV(
        est,
        param_grid={"C": [float(c) for c in C_grid], "gamma": list(gamma_grid)},
        cv=StratifiedKFold(n_splits=folds, shuffle=True, random_state=random_state),
        scoring="accuracy",
        n_jobs=n_jobs,
        refit=True,
        error_score="raise",
    )
    search.fit(Xa, ya)
    res = search.cv_results_
    rows = [
        {
            "C": float(res["param_C"][i]),
            "gamma": res["param_gamma"][i],
            "mean_accuracy": float(res["mean_test_score"][i]),
            "std_accuracy": float(res["std_test_score"][i]),
            "rank": int(res["rank_test_score"][i]),
        }
        for i in range(len(res["params"]))
    ]
    summary = GridSearchSummary(dict(search.best_params_), float(search.best_score_), rows)
    return search.best_estimator_, summary
