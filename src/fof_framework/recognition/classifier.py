"""Support-vector skill classifier for contact segments (thesis ch. 4.2.4, 4.3).

A contact segment of a demonstration is described by a feature vector ``z`` (Table 4.1,
computed by :mod:`fof_framework.recognition.features`). :class:`SkillClassifier` maps such
vectors to one of the KROCO contact skills: the features are min-max normalised to ``[0, 1]``
with the normalisation stored alongside the model ("The values of this normalization step are
saved for the prediction step"), then an RBF support vector machine with ``C = 100`` (found by
a 5-fold cross-validated hyperparameter search) predicts the skill. The one-vs-rest decision
scores ``d_c(z)`` order the alternatives the user can choose from when correcting a suggestion
(:meth:`SkillClassifier.rank`, Fig. 4.17).

The classifier is a scikit-learn estimator (it passes
:func:`sklearn.utils.estimator_checks.check_estimator`): numpy feature matrices (``m x n``)
in, label arrays of the training labels' type out. Saving and loading model files is
:mod:`.model_file`; reports, cross-validation and grid search are :mod:`.evaluation`.
"""

# sklearn naming (X for matrices, C for the SVM regulariser) is kept on purpose.
# ruff: noqa: N803, N806

from __future__ import annotations

import math
import numbers
import time
import types
from collections.abc import Callable, Hashable, Sequence
from datetime import UTC, datetime
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.calibration import CalibratedClassifierCV
from sklearn.exceptions import NotFittedError
from sklearn.model_selection import StratifiedKFold
from sklearn.preprocessing import MinMaxScaler
from sklearn.svm import SVC
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import validate_data

from ..demo.io import KROCO_LABELS

__all__ = [
    "DEFAULT_GAMMA",
    "EXPECTED_FAILED_CHECKS",
    "SkillClassifier",
    "check_features",
    "check_folds",
    "check_groups",
    "check_labels",
]

DEFAULT_GAMMA = 0.01
"""RBF kernel coefficient γ = 1 / (2σ²) on the [0, 1]-scaled features: the value of the
thesis' Table 5.2 for its RBF SVMs with C = 100 (ch. 4 reports only C from its grid
search). On the teaching-simulator set before issue 11 (``fof dataset build --per-class
50 --seed 0``, plain min-max): 5-fold CV 0.970, leave-one-tool-out 0.957,
leave-one-environment-out 0.912, against 0.960 / 0.950 / 0.922 at γ = 0.05 and 0.907 /
0.905 (tool / environment, earlier set) at sklearn's "scale" (≈ 0.6 here): a wide kernel
generalises to unseen tools and surfaces. On the widened set with the compression 0.01
is as good as 0.03 and 0.1 (5-fold CV 0.972, docs/recognition.md)."""


# ---------------------------------------------------------------------- input checks


def check_features(X: Any, *, what: str = "X") -> NDArray[np.float64]:
    """``X`` as a finite float ``m x n`` feature matrix (thesis 4.2.3: one row per segment).

    Raises:
        ValueError: not 2-D, no samples, or NaN/inf (naming the offending rows).
    """
    arr = np.asarray(X, dtype=float)
    if arr.ndim != 2:
        raise ValueError(
            f"{what} must be a 2-D feature matrix (m segments x n features), got shape "
            f"{arr.shape}; reshape a single feature vector z with z.reshape(1, -1)"
        )
    if arr.shape[0] == 0:
        raise ValueError(f"{what} is empty (0 samples)")
    _check_finite(arr, what)
    return arr


def _check_finite(arr: NDArray[np.float64], what: str) -> None:
    if not np.isfinite(arr).all():
        rows = sorted({int(i) for i in np.argwhere(~np.isfinite(arr))[:, 0]})
        raise ValueError(
            f"{what} contains NaN or infinite values (rows {rows[:10]}"
            f"{' ...' if len(rows) > 10 else ''}); fix the feature computation for those "
            "segments"
        )


def check_labels(y: Any, labels: Sequence[Hashable] | None = None, *, what: str = "y") -> NDArray:
    """``y`` as a 1-D label array of its own dtype; with ``labels``, every label must be one.

    Raises:
        ValueError: a label outside ``labels`` (listing them and the vocabulary).
    """
    arr = np.asarray(y)
    if arr.ndim != 1:
        arr = arr.reshape(-1)
    if labels is not None:
        allowed = set(labels)
        unknown = sorted({str(v) for v in arr.tolist() if v not in allowed})
        if unknown:
            raise ValueError(
                f"{what} contains label(s) {unknown} not in the vocabulary {tuple(labels)}"
            )
    return arr


def check_folds(y: Any, folds: int) -> None:
    """Refuse a stratified ``folds``-fold split that cannot be made (thesis 4.3.2: 5 folds).

    Every class needs at least ``folds`` samples, one per test fold.

    Raises:
        ValueError: naming the classes with too few samples and their counts.
    """
    if folds < 2:
        raise ValueError(f"cross-validation needs at least 2 folds, got {folds}")
    names, counts = np.unique(np.asarray(y).reshape(-1), return_counts=True)
    if len(names) == 0:
        raise ValueError("cross-validation needs labelled samples; there are none")
    short = [(str(n), int(c)) for n, c in zip(names.tolist(), counts, strict=True) if c < folds]
    if short:
        listed = ", ".join(f"{name} ({count})" for name, count in short)
        fewest = min(count for _, count in short)
        hint = f"use {fewest} folds or fewer" if fewest >= 2 else "add demonstrations"
        raise ValueError(
            f"{folds}-fold cross-validation needs at least {folds} segments of every skill; "
            f"too few of: {listed} ({hint})"
        )


def check_groups(groups: NDArray) -> None:
    """Refuse leave-one-group-out over fewer than two groups (nothing would be held out)."""
    distinct = sorted({str(g) for g in groups.tolist()})
    if len(distinct) < 2:
        raise ValueError(
            f"leave-one-group-out needs at least 2 groups; every segment has {distinct[0]!r}"
            if distinct
            else "leave-one-group-out needs groups; none given"
        )


def _class_order(present: NDArray, labels: Sequence[Hashable] | None) -> NDArray[np.intp]:
    """Permutation of the sorted distinct labels ``present`` into the class order.

    Class ids follow the vocabulary (``labels``, else Table 4.1's KROCO skill order) so that
    ``classes_`` and the decision columns list the skills as the thesis does; labels outside
    the KROCO vocabulary keep the sorted order of :func:`numpy.unique`, the scikit-learn
    convention for ``classes_``.
    """
    order = {c: i for i, c in enumerate(labels if labels is not None else KROCO_LABELS)}
    keys = [
        (0, order[c]) if c in order else (1, i)
        for i, c in enumerate(present.tolist())  # tolist: numpy scalars → hashable natives
    ]
    return np.array(sorted(range(len(keys)), key=keys.__getitem__), dtype=np.intp)


class _only_with_probability:  # noqa: N801 - used as a decorator
    """Method descriptor that exists only when ``probability=True``.

    Like sklearn's ``available_if`` (so ``hasattr(clf, "predict_proba")`` is False without
    calibration), but the AttributeError says *why*.
    """

    def __init__(self, fn: Callable[..., Any]) -> None:
        self.fn = fn
        self.__doc__ = fn.__doc__

    def __get__(self, obj: Any, owner: Any = None) -> Any:
        if obj is None:
            return self.fn
        if not obj.probability:
            raise AttributeError(
                f"{self.fn.__name__} is only available with probability=True (Platt "
                "scaling); use decision_function / rank for scores"
            )
        return types.MethodType(self.fn, obj)


class _DecisionTables(NamedTuple):
    """Per-model constants of :meth:`SkillClassifier.decision_function`.

    ``weights`` (n_SV × n_pairs) holds libsvm's one-vs-one dual coefficients so that all
    pair values are one product ``kernel @ weights``; ``first``/``second`` map pairs to
    the classes they vote for (``None`` for a binary model).
    """

    sv: NDArray[np.float64]
    sv_sq: NDArray[np.float64]
    weights: NDArray[np.float64]
    first: NDArray[np.float64] | None
    second: NDArray[np.float64] | None


def _decision_tables(svc: SVC) -> _DecisionTables:
    sv = np.asarray(svc.support_vectors_, dtype=float)
    n_classes = len(svc.classes_)
    starts = np.concatenate([[0], np.cumsum(svc.n_support_)])
    coef = svc.dual_coef_
    pairs = [(i, j) for i in range(n_classes) for j in range(i + 1, n_classes)]
    weights = np.zeros((len(sv), len(pairs)))
    for p, (i, j) in enumerate(pairs):  # libsvm's one-vs-one layout
        si, sj = slice(starts[i], starts[i + 1]), slice(starts[j], starts[j + 1])
        weights[si, p] = coef[j - 1, si]
        weights[sj, p] = coef[i, sj]
    first = second = None
    if n_classes > 2:
        rows = np.arange(len(pairs))
        first = np.zeros((len(pairs), n_classes))
        second = np.zeros((len(pairs), n_classes))
        first[rows, [i for i, _ in pairs]] = 1.0
        second[rows, [j for _, j in pairs]] = 1.0
    return _DecisionTables(sv, (sv * sv).sum(axis=1), weights, first, second)


def _is_positive_number(value: Any) -> bool:
    """A finite real number > 0 (``True`` is a number to Python, not a parameter value)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return False
    return math.isfinite(float(value)) and float(value) > 0


EXPECTED_FAILED_CHECKS = {
    "check_sample_weight_equivalence_on_dense_data": (
        "a weight of k is not k copies of a sample: the compression scale (a median) and "
        "the min-max ranges are fitted on the samples unweighted, and libsvm's weighted C "
        "is not equivalent to repeated samples either (scikit-learn's SVC fails the check)"
    ),
}
"""scikit-learn estimator checks :class:`SkillClassifier` does not pass, with the reason."""


class SkillClassifier(ClassifierMixin, BaseEstimator):
    """Min-max normalisation + RBF SVM over contact features (thesis 4.2.4), the features
    first compressed by a signed logarithm (issue 11; ``compress``).

    Parameters
    ----------
    C:
        Regularisation of the SVM loss; 100 as found by the thesis' 5-fold grid search.
    gamma:
        RBF kernel width (``"scale"``, ``"auto"`` or a float), as in :class:`sklearn.svm.SVC`.
        Default :data:`DEFAULT_GAMMA` (thesis Table 5.2; see its docstring).
    probability:
        Also fit a Platt-scaled (sigmoid) calibration so that :meth:`predict_proba` exists.
        ``SVC(probability=True)`` is deprecated in scikit-learn 1.9, so this uses
        ``CalibratedClassifierCV(SVC, method="sigmoid", ensemble=False)`` on the normalised
        features; :meth:`predict` and :meth:`rank` keep using the decision function.
    labels:
        Label vocabulary (class order). ``None``: any labels; KROCO skill names come first
        in Table 4.1's order (:data:`~fof_framework.demo.io.KROCO_LABELS`), others follow
        sorted. Given, every training label must be in it and it fixes the class order.
    random_state:
        Seed for the calibration folds (the plain SVC fit is deterministic).
    compress:
        Map every feature through ``sign(z) · log(1 + |z| / s)`` before the min-max
        normalisation, ``s`` the feature's median magnitude in training (1 where that is
        0). Several Table 4.1 features span orders of magnitude across ways of doing a
        skill (work, power, path lengths, durations); min-max alone squeezes most samples
        into a corner of [0, 1] set by the few largest. The thesis names min-max only; the
        compression is this project's choice (docs/recognition.md: 5-fold CV 0.922 → 0.972
        on the widened teaching set). ``False`` is the thesis' plain min-max.

    Attributes (after :meth:`fit`)
    ------------------------------
    classes_:
        Labels seen in training (the dtype of ``y``), in class order; columns of
        :meth:`decision_function`.
    n_features_in_:
        Width of the training matrix; later inputs must have the same width.
    compress_scale_:
        The per-feature ``s`` of ``compress`` (``None`` without it).
    scaler_, svc_:
        The fitted :class:`~sklearn.preprocessing.MinMaxScaler` (on the compressed
        features) and :class:`~sklearn.svm.SVC`.
    calibrator_:
        The Platt scaling (``probability=True``), else ``None``.
    training_info_:
        JSON-serialisable metadata (sample count, per-class counts, fit time, timestamp).
    """

    def __init__(
        self,
        C: float = 100.0,
        gamma: str | float = DEFAULT_GAMMA,
        probability: bool = False,
        labels: Sequence[Hashable] | None = None,
        random_state: int | None = 0,
        compress: bool = True,
    ) -> None:
        # sklearn convention: store parameters unchanged, validate in fit (clone/get_params).
        self.C = C
        self.gamma = gamma
        self.probability = probability
        self.labels = labels
        self.random_state = random_state
        self.compress = compress

    # ------------------------------------------------------------------ fitting

    def _check_params(self) -> None:
        if not _is_positive_number(self.C):
            raise ValueError(f"SkillClassifier: C must be a finite number > 0, got {self.C!r}")
        if not (self.gamma in ("scale", "auto") or _is_positive_number(self.gamma)):
            raise ValueError(
                f"SkillClassifier: gamma must be 'scale', 'auto' or a number > 0, got "
                f"{self.gamma!r}"
            )
        for name in ("probability", "compress"):
            if not isinstance(getattr(self, name), bool | np.bool_):
                raise ValueError(
                    f"SkillClassifier: {name} must be True or False, got {getattr(self, name)!r}"
                )
        if self.labels is not None:
            if isinstance(self.labels, str):
                raise ValueError(
                    f"SkillClassifier: labels must be a sequence of labels, not the string "
                    f"{self.labels!r}"
                )
            labels = list(self.labels)
            if len(set(labels)) != len(labels):
                raise ValueError(f"SkillClassifier: label vocabulary has duplicates: {labels}")

    def _make_svc(self) -> SVC:
        # break_ties=True makes SVC.predict the argmax of the ovr decision function, so the
        # top of rank() is always the prediction (plain ovo voting may break ties otherwise).
        return SVC(
            C=float(self.C),
            kernel="rbf",
            gamma=self.gamma,
            decision_function_shape="ovr",
            break_ties=True,
        )

    def fit(self, X: Any, y: Any, sample_weight: Any = None) -> SkillClassifier:
        """Fit normalisation and SVM on feature matrix ``X`` (m x n) and labels ``y`` (m,).

        ``sample_weight`` (m,) scales each sample's ``C`` (e.g. the person's corrections
        weigh more than the base data, :func:`~.memory.retrain`); the normalisation is
        fitted, unweighted, on the samples whose weight is above 0.

        Raises:
            ValueError: invalid parameters, NaN/inf features, a label outside ``labels``,
                fewer than two classes, or too few samples per class for calibration.
        """
        self._check_params()
        X, y = validate_data(self, X, y, dtype=np.float64, ensure_all_finite=False)
        _check_finite(X, "X")
        check_classification_targets(y)
        y = check_labels(y, self.labels)
        present, inverse = np.unique(y, return_inverse=True)
        if len(present) < 2:
            raise ValueError(
                f"y has only one class ({present.tolist()}); the SVM needs samples of at "
                "least two classes to train"
            )
        start = time.perf_counter()
        order = _class_order(present, self.labels)
        # Class ids in class order (libsvm numbers the classes by id), so the decision
        # columns follow the vocabulary rather than the sorted labels.
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        y_id = rank[inverse.reshape(-1)]

        weight = None
        counted = np.ones(len(y_id), dtype=bool)
        if sample_weight is not None:
            weight = np.asarray(sample_weight, dtype=float).reshape(-1)
            if len(weight) != len(y_id) or not np.isfinite(weight).all() or (weight < 0).any():
                raise ValueError(
                    f"sample_weight must be {len(y_id)} finite numbers ≥ 0, one per sample"
                )
            counted = weight > 0.0
            if not counted.any():
                raise ValueError("sample_weight is zero for every sample: nothing to fit")
        # the normalisation is fitted on the samples that count, unweighted
        self.compress_scale_: NDArray[np.float64] | None = None
        if self.compress:
            typical = np.median(np.abs(X[counted]), axis=0)
            self.compress_scale_ = np.where(typical > 0.0, typical, 1.0)
        self.scaler_ = MinMaxScaler(feature_range=(0.0, 1.0))
        self.scaler_.fit(self._compressed(X[counted]))
        Xs = np.asarray(self.scaler_.transform(self._compressed(X)), dtype=np.float64)
        self.svc_ = self._make_svc().fit(Xs, y_id, sample_weight=weight)
        self.classes_ = present[order]
        self._tables = _decision_tables(self.svc_)

        self.calibrator_: CalibratedClassifierCV | None = None
        if self.probability:
            counts = np.bincount(y_id)
            n_cv = int(min(5, counts.min()))
            if n_cv < 2:
                raise ValueError(
                    "probability=True needs at least 2 samples of every class for Platt "
                    "scaling's internal cross-validation"
                )
            cv = StratifiedKFold(n_splits=n_cv, shuffle=True, random_state=self.random_state)
            self.calibrator_ = CalibratedClassifierCV(
                self._make_svc(), method="sigmoid", cv=cv, ensemble=False
            ).fit(Xs, y_id, sample_weight=weight)

        names = self.classes_.tolist()
        self.training_info_ = {
            "n_samples": int(X.shape[0]),
            "n_features": int(X.shape[1]),
            "class_counts": {c: int(n) for c, n in zip(names, np.bincount(y_id), strict=True)},
            "fit_seconds": round(time.perf_counter() - start, 6),
            "trained_at": datetime.now(UTC).isoformat(timespec="seconds"),
        }
        return self

    # ------------------------------------------------------------- pickling

    def __getstate__(self) -> dict[str, Any]:
        # The decision tables are derived from svc_: leave them out of model files (which
        # keeps the file layout of format version 1) and rebuild them on loading.
        state = dict(super().__getstate__())
        state.pop("_tables", None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        state = dict(state)
        state.pop("_ovo_cache", None)  # per-call cache of models saved before the tables
        # models saved before the compression existed used plain min-max
        state.setdefault("compress", False)
        state.setdefault("compress_scale_", None)
        super().__setstate__(state)
        if "svc_" in state:
            self._tables = _decision_tables(self.svc_)

    # --------------------------------------------------------------- prediction

    def _validated(self, X: Any) -> NDArray[np.float64]:
        """``X`` checked against the fitted model, as a float matrix.

        A plain numeric 2-D ndarray of the right width takes a short path: scikit-learn's
        ``validate_data`` costs ~0.2 ms per call in 1.9, more than the whole prediction of
        one segment (thesis 4.3.2 times the prediction). Anything else goes through it, so
        lists, data frames, sparse and 1-D inputs behave and fail as in scikit-learn.
        """
        if not hasattr(self, "svc_"):
            raise NotFittedError(
                "This SkillClassifier is not fitted yet; call fit(X, y) first (or use "
                "fof_framework.recognition.defaults.default_classifier())"
            )
        if (
            type(X) is np.ndarray
            and X.ndim == 2
            and X.dtype.kind in "fiu"
            and X.shape[0] > 0
            and X.shape[1] == self.n_features_in_
            and not hasattr(self, "feature_names_in_")
        ):
            Xa = X.astype(np.float64, copy=False)
        else:
            Xa = validate_data(self, X, reset=False, dtype=np.float64, ensure_all_finite=False)
        _check_finite(Xa, "X")
        return Xa

    def _compressed(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        scale = getattr(self, "compress_scale_", None)
        if scale is None:
            return X
        return np.asarray(np.sign(X) * np.log1p(np.abs(X) / scale), dtype=np.float64)

    def _scaled(self, X: Any) -> NDArray[np.float64]:
        # MinMaxScaler.transform's arithmetic without its per-call input validation.
        Xa = self._compressed(self._validated(X))
        return np.asarray(Xa * self.scaler_.scale_ + self.scaler_.min_, dtype=np.float64)

    def normalize(self, X: Any) -> NDArray[np.float64]:
        """The features as the SVM sees them: compressed (``compress``) and min-max
        normalised with the training data's ranges."""
        return self._scaled(X)

    def decision_function(self, X: Any) -> NDArray[np.float64]:
        """One-vs-rest decision scores (columns = :attr:`classes_`; 1-D for two classes).

        Computed in numpy from the fitted support vectors (the same numbers as
        ``SVC.decision_function``, checked in the tests): for one segment this is ~20×
        faster than the library call, whose input checks dominate at this size.
        """
        xs = self._scaled(X)
        sv, sv_sq, weights, first, second = self._tables
        d2 = (xs * xs).sum(axis=1)[:, None] + sv_sq[None, :] - 2.0 * xs @ sv.T
        kernel = np.exp(-self.svc_._gamma * np.maximum(d2, 0.0))
        ovo = kernel @ weights + self.svc_.intercept_
        if first is None or second is None:
            return np.asarray(ovo[:, 0])  # sklearn flips the public binary coefficients
        # sklearn's one-vs-one → one-vs-rest transform (votes + squashed confidences),
        # vectorised: pair (i, j) votes for i when its value is ≥ 0
        wins_first = (ovo >= 0).astype(float)
        votes = wins_first @ first + (1.0 - wins_first) @ second
        confidence = ovo @ (first - second)
        return np.asarray(votes + confidence / (3.0 * (np.abs(confidence) + 1.0)))

    def decision_scores(self, X: Any) -> NDArray[np.float64]:
        """Per-class decision scores ``d_c(z)``, always ``m x len(classes_)``.

        Unlike :meth:`decision_function` this also gives two columns for a binary model
        (``[-d, d]``), so ranking code need not special-case it.
        """
        d = self.decision_function(X)
        if d.ndim == 1:
            d = np.column_stack([-d, d])
        return d

    def predict(self, X: Any) -> NDArray:
        """Predicted labels (the dtype of the training labels): argmax of the scores."""
        best = np.argmax(self.decision_scores(X), axis=1)
        return np.asarray(self.classes_[best])

    @_only_with_probability
    def predict_proba(self, X: Any) -> NDArray[np.float64]:
        """Platt-scaled class probabilities (columns = :attr:`classes_`).

        Only with ``probability=True``. The probabilities come from a separate calibration
        and may rarely disagree with :meth:`predict` (which uses the decision function).
        """
        xs = self._scaled(X)
        if self.calibrator_ is None:  # fitted with probability=False, then set_params
            raise NotFittedError(
                "this SkillClassifier was fitted with probability=False; refit it for predict_proba"
            )
        return np.asarray(self.calibrator_.predict_proba(xs), dtype=np.float64)

    def rank(self, z: Any) -> list[tuple[Any, float]]:
        """All trained classes for one feature vector, highest decision score first.

        This is the ordered list the user corrects a suggestion from (thesis 4.2.5,
        Fig. 4.17); its first entry equals :meth:`predict`.
        """
        za = np.asarray(z, dtype=float)
        if za.ndim == 2 and za.shape[0] != 1:
            raise ValueError(f"rank() takes one feature vector, got {za.shape[0]}; use rank_batch")
        return self.rank_batch(za.reshape(1, -1))[0]

    def rank_batch(self, X: Any) -> list[list[tuple[Any, float]]]:
        """:meth:`rank` for every row of ``X`` (labels as Python values, e.g. ``str``)."""
        scores = self.decision_scores(X)
        names = self.classes_.tolist()
        out = []
        for row in scores:
            # Stable sort on the negated score: equal scores keep class order, matching
            # argmax (first maximum) in predict().
            order = np.argsort(-row, kind="stable")
            out.append([(names[i], float(row[i])) for i in order])
        return out
