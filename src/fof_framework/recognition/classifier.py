"""Support-vector skill classifier for contact segments (thesis ch. 4.2.4, 4.3).

A contact segment of a demonstration is described by a feature vector ``z`` (Table 4.1,
computed by :mod:`fof_framework.recognition.features`). :class:`SkillClassifier` maps such
vectors to one of the KROCO contact skills: the features are min-max normalised to ``[0, 1]``
with the normalisation stored alongside the model ("The values of this normalization step are
saved for the prediction step"), then an RBF support vector machine with ``C = 100`` (found by
a 5-fold cross-validated hyperparameter search) predicts the skill. The one-vs-rest decision
scores ``d_c(z)`` order the alternatives the user can choose from when correcting a suggestion
(:meth:`SkillClassifier.rank`, Fig. 4.17).

This module works on feature *matrices* (``m x n`` numpy arrays) and label arrays only; the
feature module is imported lazily where its version string is needed, so the classifier can
be trained and tested without it.

Persistence (:meth:`SkillClassifier.save` / :meth:`SkillClassifier.load`) uses joblib, i.e.
**pickle**: loading a model file can execute arbitrary code, so model files must come from a
trusted source. :meth:`~SkillClassifier.load` checks a plain-data header (read with an
unpickler that refuses every class) before it unpickles the estimator itself.
"""

# sklearn naming (X for matrices, C for the SVM regulariser) is kept on purpose.
# ruff: noqa: N803, N806

from __future__ import annotations

import importlib
import json
import os
import pickle
import tempfile
import time
import types
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import joblib
import numpy as np
import sklearn
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.calibration import CalibratedClassifierCV
from sklearn.metrics import confusion_matrix, precision_recall_fscore_support
from sklearn.model_selection import GridSearchCV, LeaveOneGroupOut, StratifiedKFold
from sklearn.preprocessing import MinMaxScaler
from sklearn.svm import SVC
from sklearn.utils.validation import check_is_fitted

from ..demo.io import KROCO_LABELS

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "CVResult",
    "ClassificationReport",
    "GridSearchSummary",
    "ModelFormatError",
    "SkillClassifier",
    "cross_validate",
    "current_feature_version",
    "grid_search",
]

FORMAT = "fof-skill-classifier"
"""Value of the ``format`` field of a saved model file."""

FORMAT_VERSION = 1
"""Layout version of saved model files; bump when the stored dict changes incompatibly."""

_FEATURES_MODULE = "fof_framework.recognition.features"

# Sentinel: "look the expected feature version up in the features module" (None = don't check).
_CURRENT: Any = object()


DEFAULT_GAMMA = 0.01
"""RBF kernel coefficient γ = 1 / (2σ²) on the [0, 1]-scaled features: the value of the
thesis' Table 5.2 for its RBF SVMs with C = 100 (ch. 4 reports only C from its grid
search). On the teaching-simulator set (``fof dataset build --per-class 50 --seed 0``):
5-fold CV 0.970, leave-one-tool-out 0.957, leave-one-environment-out 0.912, against
0.960 / 0.950 / 0.922 at γ = 0.05 and 0.907 / 0.905 (tool / environment, earlier set) at
sklearn's "scale" (≈ 0.6 here): a wide kernel generalises to unseen tools and surfaces
(docs/recognition.md)."""


class ModelFormatError(ValueError):
    """A model file is unreadable, of another format or incompatible with this code."""


def current_feature_version() -> str:
    """``FEATURE_VERSION`` of the feature module, imported lazily (it may not be installed).

    Raises :class:`RuntimeError` with a hint when the module cannot be imported, so callers
    know to pass the version explicitly.
    """
    try:
        module = importlib.import_module(_FEATURES_MODULE)
        return str(module.FEATURE_VERSION)
    except (ImportError, AttributeError) as exc:
        raise RuntimeError(
            f"cannot determine the feature version ({_FEATURES_MODULE}.FEATURE_VERSION is "
            f"unavailable: {exc}); pass it explicitly"
        ) from exc


def _check_matrix(X: Any, *, n_features: int | None = None, what: str = "X") -> np.ndarray:
    """``X`` as a finite float ``m x n`` matrix; a single vector is treated as one row."""
    arr = np.asarray(X, dtype=float)
    if arr.ndim == 1:
        arr = arr.reshape(1, -1)
    if arr.ndim != 2:
        raise ValueError(f"{what} must be a 2-D feature matrix (m x n), got shape {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError(f"{what} is empty (0 samples)")
    if n_features is not None and arr.shape[1] != n_features:
        raise ValueError(
            f"{what} has {arr.shape[1]} features per sample, but the classifier was trained "
            f"on {n_features}"
        )
    if not np.all(np.isfinite(arr)):
        rows = sorted({int(i) for i in np.argwhere(~np.isfinite(arr))[:, 0]})
        raise ValueError(
            f"{what} contains NaN or infinite values (rows {rows[:10]}"
            f"{' ...' if len(rows) > 10 else ''}); fix the feature computation for those "
            "segments"
        )
    return arr


def _check_labels(y: Any, vocabulary: Sequence[str], *, what: str = "y") -> np.ndarray:
    """``y`` as a 1-D array of strings, every one in ``vocabulary``."""
    arr = np.asarray(y)
    if arr.ndim != 1:
        arr = arr.reshape(-1)
    labels = np.array([str(v) for v in arr], dtype=object)
    unknown = sorted(set(labels) - set(vocabulary))
    if unknown:
        raise ValueError(
            f"{what} contains label(s) {unknown} not in the vocabulary {tuple(vocabulary)}"
        )
    return labels


class _only_with_probability:  # noqa: N801 - used as a decorator
    """Method descriptor that exists only when ``probability=True``.

    Like sklearn's ``available_if`` (so ``hasattr(clf, "predict_proba")`` is False without
    calibration), but the AttributeError says *why*.
    """

    def __init__(self, fn: Any) -> None:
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


class SkillClassifier(ClassifierMixin, BaseEstimator):
    """Min-max normalisation + RBF SVM over contact features (thesis 4.2.4).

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
        Label vocabulary (class-id order); ``None`` = :data:`~fof_framework.demo.io.KROCO_LABELS`.
    random_state:
        Seed for the calibration folds (the plain SVC fit is deterministic).

    Attributes (after :meth:`fit`)
    ------------------------------
    classes_:
        Labels seen in training, in vocabulary order; columns of :meth:`decision_function`.
    n_features_in_:
        Width of the training matrix; later inputs must have the same width.
    scaler_, svc_:
        The fitted :class:`~sklearn.preprocessing.MinMaxScaler` and :class:`~sklearn.svm.SVC`.
    training_info_:
        JSON-serialisable metadata (sample count, per-class counts, fit time, timestamp).
    """

    def __init__(
        self,
        C: float = 100.0,
        gamma: str | float = DEFAULT_GAMMA,
        probability: bool = False,
        labels: tuple[str, ...] | None = None,
        random_state: int | None = 0,
    ) -> None:
        # sklearn convention: store parameters unchanged, validate in fit (clone/get_params).
        self.C = C
        self.gamma = gamma
        self.probability = probability
        self.labels = labels
        self.random_state = random_state

    # ------------------------------------------------------------------ fitting

    @property
    def vocabulary_(self) -> tuple[str, ...]:
        """The label vocabulary in effect (``labels`` or the KROCO labels)."""
        return tuple(self.labels) if self.labels is not None else KROCO_LABELS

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

    def fit(self, X: Any, y: Any) -> SkillClassifier:
        """Fit normalisation and SVM on feature matrix ``X`` (m x n) and string labels ``y``."""
        vocabulary = self.vocabulary_
        if len(set(vocabulary)) != len(vocabulary):
            raise ValueError(f"label vocabulary has duplicates: {vocabulary}")
        Xa = _check_matrix(X)
        ya = _check_labels(y, vocabulary)
        if len(ya) != Xa.shape[0]:
            raise ValueError(f"X has {Xa.shape[0]} samples but y has {len(ya)} labels")
        present = [c for c in vocabulary if c in set(ya)]
        if len(present) < 2:
            raise ValueError(f"need samples of at least two classes to train, got only {present}")
        start = time.perf_counter()
        # Class ids in vocabulary order, so classes_ (and decision columns) follow Table 4.1's
        # skill order rather than alphabetical order.
        index = {c: i for i, c in enumerate(vocabulary)}
        y_id = np.array([index[c] for c in ya], dtype=int)

        self.scaler_ = MinMaxScaler(feature_range=(0.0, 1.0))
        Xs = self.scaler_.fit_transform(Xa)
        self.svc_ = self._make_svc().fit(Xs, y_id)
        self.classes_ = np.array([vocabulary[i] for i in self.svc_.classes_], dtype=object)
        self.n_features_in_ = Xa.shape[1]

        self.calibrator_ = None
        if self.probability:
            counts = np.bincount(y_id)
            n_cv = int(min(5, counts[counts > 0].min()))
            if n_cv < 2:
                raise ValueError(
                    "probability=True needs at least 2 samples of every class for Platt "
                    "scaling's internal cross-validation"
                )
            cv = StratifiedKFold(n_splits=n_cv, shuffle=True, random_state=self.random_state)
            self.calibrator_ = CalibratedClassifierCV(
                self._make_svc(), method="sigmoid", cv=cv, ensemble=False
            ).fit(Xs, y_id)

        self.training_info_ = {
            "n_samples": int(Xa.shape[0]),
            "n_features": int(Xa.shape[1]),
            "class_counts": {c: int(np.sum(ya == c)) for c in present},
            "fit_seconds": round(time.perf_counter() - start, 6),
            "trained_at": datetime.now(UTC).isoformat(timespec="seconds"),
        }
        return self

    # --------------------------------------------------------------- prediction

    def _scaled(self, X: Any) -> np.ndarray:
        check_is_fitted(self, ("scaler_", "svc_"))
        return self.scaler_.transform(_check_matrix(X, n_features=self.n_features_in_))

    def decision_scores(self, X: Any) -> np.ndarray:
        """Per-class decision scores ``d_c(z)``, always ``m x len(classes_)``.

        Unlike :meth:`decision_function` this also gives two columns for a binary model
        (``[-d, d]``), so ranking code need not special-case it.
        """
        d = self.decision_function(X)
        if d.ndim == 1:
            d = np.column_stack([-d, d])
        return d

    def decision_function(self, X: Any) -> np.ndarray:
        """One-vs-rest decision scores (columns = :attr:`classes_`; 1-D for two classes).

        Computed in numpy from the fitted support vectors (the same numbers as
        ``SVC.decision_function``, checked in the tests): for one segment this is ~20×
        faster than the library call, whose input checks dominate at this size.
        """
        xs = self._scaled_fast(X)
        svc = self.svc_
        sv, sv_sq, weights, first, second = self._ovo_tables()
        d2 = (xs * xs).sum(axis=1)[:, None] + sv_sq[None, :] - 2.0 * xs @ sv.T
        kernel = np.exp(-svc._gamma * np.maximum(d2, 0.0))
        ovo = kernel @ weights + svc.intercept_
        if first is None:
            return ovo[:, 0]  # sklearn flips the public binary coefficients already
        # sklearn's one-vs-one → one-vs-rest transform (votes + squashed confidences),
        # vectorised: pair (i, j) votes for i when its value is ≥ 0
        wins_first = (ovo >= 0).astype(float)
        votes = wins_first @ first + (1.0 - wins_first) @ second
        confidence = ovo @ (first - second)
        return votes + confidence / (3.0 * (np.abs(confidence) + 1.0))

    def _ovo_tables(self) -> tuple:
        """Per-model constants of :meth:`decision_function`, built once per fitted SVC.

        ``weights`` (n_SV × n_pairs) holds libsvm's one-vs-one dual coefficients so that
        all pair values are one product ``kernel @ weights``; ``first``/``second`` map
        pairs to the classes they vote for (``None`` for a binary model).
        """
        svc = self.svc_
        cached = getattr(self, "_ovo_cache", None)
        if cached is not None and cached[0] is svc:
            return cached[1]
        sv = svc.support_vectors_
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
        tables = (sv, (sv * sv).sum(axis=1), weights, first, second)
        self._ovo_cache = (svc, tables)
        return tables

    def _scaled_fast(self, X: Any) -> np.ndarray:
        check_is_fitted(self, ("scaler_", "svc_"))
        xa = _check_matrix(X, n_features=self.n_features_in_)
        return xa * self.scaler_.scale_ + self.scaler_.min_

    def predict(self, X: Any) -> np.ndarray:
        """Predicted skill labels (object array of strings)."""
        return self.classes_[np.argmax(self.decision_scores(X), axis=1)]

    @_only_with_probability
    def predict_proba(self, X: Any) -> np.ndarray:
        """Platt-scaled class probabilities (columns = :attr:`classes_`).

        Only with ``probability=True``. The probabilities come from a separate calibration
        and may rarely disagree with :meth:`predict` (which uses the decision function).
        """
        check_is_fitted(self, "calibrator_")
        return self.calibrator_.predict_proba(self._scaled(X))

    def rank(self, z: Any) -> list[tuple[str, float]]:
        """All trained classes for one feature vector, highest decision score first.

        This is the ordered list the user corrects a suggestion from (thesis 4.2.5,
        Fig. 4.17); its first entry equals :meth:`predict`.
        """
        za = np.asarray(z, dtype=float)
        if za.ndim == 2 and za.shape[0] != 1:
            raise ValueError(f"rank() takes one feature vector, got {za.shape[0]}; use rank_batch")
        return self.rank_batch(za.reshape(1, -1))[0]

    def rank_batch(self, X: Any) -> list[list[tuple[str, float]]]:
        """:meth:`rank` for every row of ``X``."""
        scores = self.decision_scores(X)
        out = []
        for row in scores:
            # Stable sort on the negated score: equal scores keep vocabulary order, matching
            # argmax (first maximum) in predict().
            order = np.argsort(-row, kind="stable")
            out.append([(str(self.classes_[i]), float(row[i])) for i in order])
        return out

    # -------------------------------------------------------------- persistence

    def save(
        self,
        path: str | os.PathLike[str],
        *,
        feature_version: str | None = None,
        dataset_name: str | None = None,
        dataset_hash: str | None = None,
        extra: dict[str, Any] | None = None,
    ) -> Path:
        """Write the fitted model atomically to ``path`` (temp file + ``os.replace``).

        The file is a plain-data header (pickled dict of str/int/float/list/dict only)
        followed by a joblib payload ``{format, format_version, feature_version, labels,
        sklearn_version, metadata, estimator}``. ``feature_version`` defaults to
        ``features.FEATURE_VERSION`` (looked up lazily).
        """
        check_is_fitted(self, ("scaler_", "svc_"))
        if feature_version is None:
            feature_version = current_feature_version()
        metadata = dict(self.training_info_)
        metadata.update(
            {
                "dataset_name": dataset_name,
                "dataset_hash": dataset_hash,
                "params": {k: v for k, v in self.get_params().items() if k != "labels"},
                "extra": dict(extra or {}),
            }
        )
        header: dict[str, Any] = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "feature_version": str(feature_version),
            "labels": list(self.vocabulary_),
            "classes": [str(c) for c in self.classes_],
            "n_features": int(self.n_features_in_),
            "sklearn_version": sklearn.__version__,
            "metadata": metadata,
        }
        # Fail early (before writing anything) if metadata is not plain data.
        json.dumps(header)
        payload = dict(header, estimator=self)
        target = Path(path)
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                pickle.dump(header, fh, protocol=4)
                joblib.dump(payload, fh)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, target)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        return target

    @classmethod
    def read_header(cls, path: str | os.PathLike[str]) -> dict[str, Any]:
        """The plain-data header of a model file, read without unpickling any object.

        Raises :class:`ModelFormatError` naming the file when it is not a model file.
        """
        p = Path(path)
        try:
            with open(p, "rb") as fh:
                header = _PlainUnpickler(fh).load()
        except FileNotFoundError:
            raise
        except _ForbiddenObjectError as exc:
            raise ModelFormatError(
                f"{p}: not a {FORMAT} file (expected a plain-data header, found an object of "
                f"{exc}; a joblib/pickle file of something else?)"
            ) from None
        except Exception as exc:  # any unpickling failure means "not our file"
            raise ModelFormatError(
                f"{p}: not a {FORMAT} file (cannot read a header: {type(exc).__name__}: {exc})"
            ) from None
        if not isinstance(header, dict) or header.get("format") != FORMAT:
            found = header.get("format") if isinstance(header, dict) else type(header).__name__
            raise ModelFormatError(f"{p}: expected format {FORMAT!r}, found {found!r}")
        return header

    @classmethod
    def load(
        cls,
        path: str | os.PathLike[str],
        *,
        expected_feature_version: str | None = _CURRENT,
    ) -> SkillClassifier:
        """Load a model written by :meth:`save`.

        Checks, before unpickling the estimator: the header is plain data, ``format`` is
        ``"fof-skill-classifier"``, ``format_version`` equals :data:`FORMAT_VERSION` and
        ``feature_version`` equals ``expected_feature_version`` (default: the current
        ``features.FEATURE_VERSION``; ``None`` skips that check). Each failure raises
        :class:`ModelFormatError` naming the file and expected vs found values.

        .. warning:: The estimator part is a joblib pickle; only load files from trusted
           sources (the header check guards against wrong files, not malicious ones).
        """
        p = Path(path)
        header = cls.read_header(p)
        if header.get("format_version") != FORMAT_VERSION:
            raise ModelFormatError(
                f"{p}: expected format_version {FORMAT_VERSION}, found "
                f"{header.get('format_version')!r}"
            )
        if expected_feature_version is _CURRENT:
            expected_feature_version = current_feature_version()
        if (
            expected_feature_version is not None
            and header.get("feature_version") != expected_feature_version
        ):
            raise ModelFormatError(
                f"{p}: expected feature_version {expected_feature_version!r}, found "
                f"{header.get('feature_version')!r} (retrain the model on current features)"
            )
        try:
            with open(p, "rb") as fh:
                _PlainUnpickler(fh).load()  # skip the header
                payload = joblib.load(fh)
        except Exception as exc:
            raise ModelFormatError(
                f"{p}: header is valid but the model payload cannot be read "
                f"({type(exc).__name__}: {exc})"
            ) from None
        est = payload.get("estimator") if isinstance(payload, dict) else None
        if not isinstance(est, SkillClassifier):
            raise ModelFormatError(
                f"{p}: expected a SkillClassifier in the payload, found {type(est).__name__}"
            )
        if payload.get("feature_version") != header.get("feature_version"):
            raise ModelFormatError(f"{p}: header and payload disagree on feature_version")
        est.model_info_ = {k: v for k, v in payload.items() if k != "estimator"}
        return est


class _ForbiddenObjectError(Exception):
    """Raised by :class:`_PlainUnpickler` for any global reference."""


class _PlainUnpickler(pickle.Unpickler):
    """Unpickler that refuses every global, i.e. accepts only builtin plain data."""

    def find_class(self, module: str, name: str) -> Any:
        raise _ForbiddenObjectError(f"{module}.{name}")


# ---------------------------------------------------------------------- evaluation


@dataclass
class ClassificationReport:
    """Accuracy, per-class precision/recall/F1/support and confusion matrix (thesis 4.3).

    Build with :meth:`from_predictions`. ``confusion[i, j]`` counts samples of true class
    ``labels[i]`` predicted as ``labels[j]``.
    """

    labels: tuple[str, ...]
    confusion: np.ndarray
    accuracy: float
    precision: np.ndarray
    recall: np.ndarray
    f1: np.ndarray
    support: np.ndarray

    @classmethod
    def from_predictions(
        cls, y_true: Any, y_pred: Any, *, labels: Sequence[str] | None = None
    ) -> ClassificationReport:
        """Report for true vs predicted labels.

        ``labels`` fixes rows/columns; default: the KROCO labels that occur in either array
        (in vocabulary order), followed by any other label alphabetically.
        """
        yt = np.array([str(v) for v in np.asarray(y_true).reshape(-1)], dtype=object)
        yp = np.array([str(v) for v in np.asarray(y_pred).reshape(-1)], dtype=object)
        if len(yt) != len(yp):
            raise ValueError(f"y_true has {len(yt)} entries but y_pred has {len(yp)}")
        if labels is None:
            seen = set(yt) | set(yp)
            labels = [c for c in KROCO_LABELS if c in seen] + sorted(seen - set(KROCO_LABELS))
        labels = tuple(labels)
        cm = confusion_matrix(yt, yp, labels=list(labels))
        p, r, f, s = precision_recall_fscore_support(yt, yp, labels=list(labels), zero_division=0)
        acc = float(np.mean(yt == yp)) if len(yt) else float("nan")
        return cls(labels, cm, acc, p, r, f, s)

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

    def normalized_confusion(self) -> np.ndarray:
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
        fig.savefig(out, dpi=100)
        return out


@dataclass
class CVResult:
    """Outcome of :func:`cross_validate`.

    ``predictions[i]`` is the out-of-fold prediction for sample ``i``. ``missing_classes``
    lists, per fold, test-fold classes absent from that fold's training data (the SVC cannot
    predict them, so their recall there is 0). ``group_accuracy`` is filled in for
    leave-one-group-out.
    """

    fold_accuracies: np.ndarray
    predictions: np.ndarray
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
    def confusion(self) -> np.ndarray:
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
    template = SkillClassifier(**params)
    Xa = _check_matrix(X)
    ya = _check_labels(y, template.vocabulary_)
    if len(ya) != Xa.shape[0]:
        raise ValueError(f"X has {Xa.shape[0]} samples but y has {len(ya)} labels")
    if groups is not None:
        ga = np.asarray(groups).reshape(-1)
        if len(ga) != len(ya):
            raise ValueError(f"groups has {len(ga)} entries but y has {len(ya)}")
        splits = list(LeaveOneGroupOut().split(Xa, ya, ga))
    else:
        ga = None
        cv = StratifiedKFold(n_splits=folds, shuffle=True, random_state=random_state)
        splits = list(cv.split(Xa, ya))

    pred = np.empty(len(ya), dtype=object)
    accs: list[float] = []
    missing: list[list[str]] = []
    notes: list[str] = []
    group_acc: dict[str, float] = {}
    for k, (tr, te) in enumerate(splits):
        train_classes = set(ya[tr])
        missing.append([c for c in template.vocabulary_ if c in set(ya[te]) - train_classes])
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
    labels = [c for c in template.vocabulary_ if c in set(ya) | set(pred)]
    report = ClassificationReport.from_predictions(ya, pred, labels=labels)
    return CVResult(
        fold_accuracies=np.array(accs),
        predictions=pred,
        report=report,
        missing_classes=missing,
        group_accuracy=group_acc if ga is not None else None,
        notes=notes,
    )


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
    labels: tuple[str, ...] | None = None,
    n_jobs: int | None = None,
) -> tuple[SkillClassifier, GridSearchSummary]:
    """Stratified ``folds``-fold grid search over ``C`` and ``gamma`` (thesis 4.2.4).

    The thesis' search found ``C = 100``. Returns the best classifier refitted on all data
    and a :class:`GridSearchSummary`.
    """
    est = SkillClassifier(labels=labels, random_state=random_state)
    Xa = _check_matrix(X)
    ya = _check_labels(y, est.vocabulary_)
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
