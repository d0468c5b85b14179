"""Model files of the skill classifier (thesis 4.2.4: "The values of this normalization step
are saved for the prediction step"; 4.2.5: the retrained model replaces the old one).

A model file is a plain-data header (a pickled dict of str/int/float/list/dict only)
followed by a joblib payload ``{format, format_version, feature_version, labels, classes,
n_features, sklearn_version, metadata, estimator}``. The estimator part is **pickle**:
loading it can execute arbitrary code, so model files must come from a trusted source.
:func:`load_model` first reads the header with an unpickler that refuses every class and
checks format, layout version and feature version, so a wrong or stale file is refused
before anything is unpickled (this guards against wrong files, not malicious ones).

The feature version (``features.FEATURE_VERSION``) is looked up lazily, so the classifier
can be saved and loaded without the feature module.
"""

from __future__ import annotations

import importlib
import json
import os
import pickle
from pathlib import Path
from typing import Any

import joblib
import sklearn
from sklearn.utils.validation import check_is_fitted

from ..files import atomic_write, input_problem
from .classifier import SkillClassifier

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "ModelFormatError",
    "current_feature_version",
    "load_model",
    "read_header",
    "save_model",
]

FORMAT = "fof-skill-classifier"
"""Value of the ``format`` field of a saved model file."""

FORMAT_VERSION = 1
"""Layout version of saved model files; bump when the stored dict changes incompatibly."""

_FEATURES_MODULE = "fof_framework.recognition.features"

_CURRENT: Any = object()
"""Sentinel of :func:`load_model`: "expect the feature module's version" (``None`` =
don't check)."""


class ModelFormatError(ValueError):
    """A model file is unreadable, of another format or incompatible with this code."""


def current_feature_version() -> str:
    """``FEATURE_VERSION`` of the feature module (Table 4.1), imported lazily.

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


class _ForbiddenObjectError(Exception):
    """Raised by :class:`_PlainUnpickler` for any global reference."""


class _PlainUnpickler(pickle.Unpickler):
    """Unpickler that refuses every global, i.e. accepts only builtin plain data."""

    def find_class(self, module: str, name: str) -> Any:
        raise _ForbiddenObjectError(f"{module}.{name}")


def save_model(
    classifier: SkillClassifier,
    path: str | os.PathLike[str],
    *,
    feature_version: str | None = None,
    dataset_name: str | None = None,
    dataset_hash: str | None = None,
    extra: dict[str, Any] | None = None,
) -> Path:
    """Write a fitted classifier atomically to ``path`` (temp file + ``os.replace``).

    ``feature_version`` defaults to ``features.FEATURE_VERSION`` (looked up lazily); the
    metadata (training info, dataset name/hash, parameters, ``extra``) must be plain JSON
    data, checked before anything is written.

    Raises:
        sklearn.exceptions.NotFittedError: ``classifier`` is not fitted.
        TypeError: metadata that is not JSON-serialisable.
    """
    check_is_fitted(classifier, ("scaler_", "svc_"))
    if feature_version is None:
        feature_version = current_feature_version()
    metadata = dict(classifier.training_info_)
    metadata.update(
        {
            "dataset_name": dataset_name,
            "dataset_hash": dataset_hash,
            "params": {k: v for k, v in classifier.get_params().items() if k != "labels"},
            "extra": dict(extra or {}),
        }
    )
    classes = classifier.classes_.tolist()
    header: dict[str, Any] = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "feature_version": str(feature_version),
        "labels": list(classifier.labels) if classifier.labels is not None else classes,
        "classes": [str(c) for c in classes],
        "n_features": int(classifier.n_features_in_),
        "sklearn_version": sklearn.__version__,
        "metadata": metadata,
    }
    # Fail early (before writing anything) if metadata is not plain data.
    json.dumps(header)
    payload = dict(header, estimator=classifier)
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)

    def write(tmp: str) -> None:
        with open(tmp, "wb") as handle:
            pickle.dump(header, handle, protocol=4)
            joblib.dump(payload, handle)

    return atomic_write(target, write)


def read_header(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The plain-data header of a model file, read without unpickling any object.

    Raises:
        FileNotFoundError: no such file.
        ModelFormatError: not a model file (naming the file and what was found).
    """
    p = Path(path)
    problem = input_problem(p)
    if problem == "no such file":
        raise FileNotFoundError(f"{p}: no such file")
    if problem is not None:
        raise ModelFormatError(f"{p}: {problem}")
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


def load_model(
    path: str | os.PathLike[str],
    *,
    expected_feature_version: str | None = _CURRENT,
) -> SkillClassifier:
    """Load a classifier written by :func:`save_model`.

    Checks, before unpickling the estimator: the header is plain data, ``format`` is
    ``"fof-skill-classifier"``, ``format_version`` equals :data:`FORMAT_VERSION` and
    ``feature_version`` equals ``expected_feature_version`` (default: the current
    ``features.FEATURE_VERSION``; ``None`` skips that check). The header fields are
    available afterwards as the estimator's ``model_info_``.

    .. warning:: The estimator part is a joblib pickle; only load files from trusted
       sources (the header check guards against wrong files, not malicious ones).

    Raises:
        FileNotFoundError: no such file.
        ModelFormatError: each failed check, naming the file and expected vs found values.
    """
    p = Path(path)
    header = read_header(p)
    if header.get("format_version") != FORMAT_VERSION:
        raise ModelFormatError(
            f"{p}: expected format_version {FORMAT_VERSION}, found {header.get('format_version')!r}"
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
