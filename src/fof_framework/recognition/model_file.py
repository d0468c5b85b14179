"""Model files of the skill classifier (thesis 4.2.4: "The values of this normalization step
are saved for the prediction step"; 4.2.5: the retrained model replaces the old one).

A model file is a plain-data header (a pickled dict of str/int/float/list/dict only)
followed by a joblib payload ``{format, format_version, feature_version, labels, classes,
n_features, sklearn_version, metadata, estimator}``. The estimator part is **pickle**:
loading it can execute arbitrary code, so model files must come from a trusted source.
:func:`load_model` first reads the header with an unpickler that refuses every class and
checks format, layout version and feature version, so a wrong or stale file is refused
before anything is unpickled (this guards against wrong files, not malicious ones).

Against malicious ones: the **trust store** (:func:`trust_store_path`, a JSON file in the
user's data folder) lists the SHA-256 of every model file this user wrote
(:func:`save_model`, i.e. ``fof train`` / ``fof retrain``) or explicitly trusted
(:func:`trust_model`, ``--trust-model``). :func:`load_model` unpickles only files whose
digest is listed, and hashes and unpickles the same bytes, so the file cannot be swapped
between the check and the load. A model file from elsewhere is refused with a message
saying why until the user trusts it.

The feature version (``features.FEATURE_VERSION``) is looked up lazily, so the classifier
can be saved and loaded without the feature module.
"""

from __future__ import annotations

import datetime
import hashlib
import importlib
import io
import json
import os
import pickle
from pathlib import Path
from typing import Any

import joblib
import sklearn
from sklearn.utils.validation import check_is_fitted

from ..files import atomic_write, atomic_write_text, file_state, input_problem
from .classifier import SkillClassifier

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "ModelFormatError",
    "UntrustedModelError",
    "current_feature_version",
    "file_digest",
    "is_trusted",
    "load_estimator",
    "load_model",
    "read_header",
    "save_estimator",
    "save_model",
    "trust_model",
    "trust_store_path",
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


class UntrustedModelError(ModelFormatError):
    """A model file whose digest is not in the trust store (it was written elsewhere)."""


TRUST_STORE_FORMAT = "fof-trusted-models"


def trust_store_path() -> Path:
    """The trust store: ``$FOF_TRUST_STORE``, else
    ``$XDG_DATA_HOME/fof_framework/trusted_models.json`` (``~/.local/share/…``)."""
    explicit = os.environ.get("FOF_TRUST_STORE")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "fof_framework" / "trusted_models.json"


def file_digest(data: bytes) -> str:
    """SHA-256 of a model file's bytes, hex."""
    return hashlib.sha256(data).hexdigest()


def _trusted() -> dict[str, Any]:
    path = trust_store_path()
    if not path.is_file():
        return {}
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ModelFormatError(f"{path}: unreadable trust store ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != TRUST_STORE_FORMAT:
        raise ModelFormatError(f"{path}: not a {TRUST_STORE_FORMAT} file")
    models = doc.get("models", {})
    return models if isinstance(models, dict) else {}


def is_trusted(path: str | os.PathLike[str]) -> bool:
    """Whether the model file's current bytes are in the trust store."""
    return file_digest(Path(path).read_bytes()) in _trusted()


def trust_model(path: str | os.PathLike[str], *, data: bytes | None = None) -> str:
    """Add the model file (its current bytes, or ``data``) to the trust store.

    Returns:
        The digest recorded.
    """
    digest = file_digest(Path(path).read_bytes() if data is None else data)
    store = trust_store_path()
    state = file_state(store)
    models = _trusted()
    if digest not in models:
        models[digest] = {
            "path": str(Path(path).resolve()),
            "trusted": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        }
        store.parent.mkdir(parents=True, exist_ok=True)
        text = json.dumps({"format": TRUST_STORE_FORMAT, "models": models}, indent=1)
        atomic_write_text(store, text, unchanged_since=state)
    return digest


def _from_features_module(name: str, what: str) -> Any:
    """Attribute ``name`` of the feature module, imported lazily (this module must not
    import it at load time); :class:`RuntimeError` with a hint when it is unavailable, so
    callers know to pass ``what`` explicitly."""
    try:
        return getattr(importlib.import_module(_FEATURES_MODULE), name)
    except (ImportError, AttributeError) as exc:
        raise RuntimeError(
            f"cannot determine {what} ({_FEATURES_MODULE}.{name} is unavailable: {exc}); "
            "pass it explicitly"
        ) from exc


def current_feature_count() -> int:
    """Number of features (``len(FEATURE_NAMES)``) of the feature module."""
    return len(_from_features_module("FEATURE_NAMES", "the number of features"))


def current_feature_version() -> str:
    """``FEATURE_VERSION`` of the feature module (:class:`RuntimeError` when unavailable)."""
    return str(_from_features_module("FEATURE_VERSION", "the feature version"))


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
    return save_estimator(
        classifier,
        path,
        format=FORMAT,
        feature_version=str(feature_version),
        fields={
            "labels": list(classifier.labels) if classifier.labels is not None else classes,
            "classes": [str(c) for c in classes],
            "n_features": int(classifier.n_features_in_),
            "metadata": metadata,
        },
    )


def save_estimator(
    estimator: Any,
    path: str | os.PathLike[str],
    *,
    format: str,
    feature_version: str,
    fields: dict[str, Any],
) -> Path:
    """Write ``estimator`` atomically as a model file of ``format``: the plain-data header
    ``{format, format_version, feature_version, sklearn_version, **fields}`` (checked to
    be JSON data before anything is written), then the joblib payload; the file is added
    to the trust store (this user wrote it)."""
    header: dict[str, Any] = {
        "format": format,
        "format_version": FORMAT_VERSION,
        "feature_version": str(feature_version),
        "sklearn_version": sklearn.__version__,
        **fields,
    }
    # Fail early (before writing anything) if metadata is not plain data.
    json.dumps(header)
    payload = dict(header, estimator=estimator)
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)

    buffer = io.BytesIO()
    pickle.dump(header, buffer, protocol=4)
    joblib.dump(payload, buffer)
    data = buffer.getvalue()
    written = atomic_write(target, lambda tmp: Path(tmp).write_bytes(data))
    trust_model(target, data=data)  # this user wrote it: loading it back is safe
    return written


def read_header(path: str | os.PathLike[str], *, format: str = FORMAT) -> dict[str, Any]:
    """The plain-data header of a model file, read without unpickling any object.

    Raises:
        FileNotFoundError: no such file.
        ModelFormatError: not a model file of ``format`` (naming the file and what was
            found).
    """
    return _header(_model_bytes(Path(path)), Path(path), format)


def _model_bytes(p: Path) -> bytes:
    problem = input_problem(p)
    if problem == "no such file":
        raise FileNotFoundError(f"{p}: no such file")
    if problem is not None:
        raise ModelFormatError(f"{p}: {problem}")
    return p.read_bytes()


def _header(data: bytes, p: Path, format: str = FORMAT) -> dict[str, Any]:
    try:
        with io.BytesIO(data) as fh:
            header = _PlainUnpickler(fh).load()
    except _ForbiddenObjectError as exc:
        raise ModelFormatError(
            f"{p}: not a {format} file (expected a plain-data header, found an object of "
            f"{exc}; a joblib/pickle file of something else?)"
        ) from None
    except Exception as exc:  # any unpickling failure means "not our file"
        raise ModelFormatError(
            f"{p}: not a {format} file (cannot read a header: {type(exc).__name__}: {exc})"
        ) from None
    if not isinstance(header, dict) or header.get("format") != format:
        found = header.get("format") if isinstance(header, dict) else type(header).__name__
        raise ModelFormatError(f"{p}: expected format {format!r}, found {found!r}")
    return header


def load_model(
    path: str | os.PathLike[str],
    *,
    expected_feature_version: str | None = _CURRENT,
    trust: bool = False,
) -> SkillClassifier:
    """Load a classifier written by :func:`save_model`.

    Only files in the trust store are unpickled (see the module docstring); ``trust``
    adds this one first (the user vouches for its source).

    Checks, before unpickling the estimator: the header is plain data, ``format`` is
    ``"fof-skill-classifier"``, ``format_version`` equals :data:`FORMAT_VERSION` and
    ``feature_version`` equals ``expected_feature_version`` (default: the current
    ``features.FEATURE_VERSION``; ``None`` skips that check). The header fields are
    available afterwards as the estimator's ``model_info_``.

    .. warning:: The estimator part is a joblib pickle; only trust files from trusted
       sources (the header check guards against wrong files, the trust store against
       files from elsewhere).

    Raises:
        FileNotFoundError: no such file.
        UntrustedModelError: the file is not in the trust store and ``trust`` is false.
        ModelFormatError: each failed check, naming the file and expected vs found values.
    """
    if expected_feature_version is _CURRENT:
        expected_feature_version = current_feature_version()
    est, info = load_estimator(
        path,
        format=FORMAT,
        expected_type=SkillClassifier,
        expected_feature_version=expected_feature_version,
        trust=trust,
    )
    est.model_info_ = info
    return est


def load_estimator(
    path: str | os.PathLike[str],
    *,
    format: str,
    expected_type: type,
    expected_feature_version: str | None,
    trust: bool = False,
) -> tuple[Any, dict[str, Any]]:
    """Load the estimator of a model file of ``format`` (see :func:`load_model` for the
    checks and the trust store) and the header fields.

    Raises:
        FileNotFoundError: no such file.
        UntrustedModelError: the file is not in the trust store and ``trust`` is false.
        ModelFormatError: each failed check, naming the file and expected vs found values.
    """
    p = Path(path)
    data = _model_bytes(p)  # checked, hashed and unpickled: the same bytes
    header = _header(data, p, format)
    if header.get("format_version") != FORMAT_VERSION:
        raise ModelFormatError(
            f"{p}: expected format_version {FORMAT_VERSION}, found {header.get('format_version')!r}"
        )
    if (
        expected_feature_version is not None
        and header.get("feature_version") != expected_feature_version
    ):
        raise ModelFormatError(
            f"{p}: expected feature_version {expected_feature_version!r}, found "
            f"{header.get('feature_version')!r} (retrain the model on current features)"
        )
    if trust:
        trust_model(p, data=data)
    elif file_digest(data) not in _trusted():
        raise UntrustedModelError(
            f"{p}: not a model this user trained or trusted (its SHA-256 is not in "
            f"{trust_store_path()}). A model file is a pickle and loading it runs code "
            "stored in it; if you trust its source, pass --trust-model (Python: "
            "load_model(path, trust=True) or trust_model(path))"
        )
    try:
        # buffered: joblib peeks at the compression magic, and would seek a bare BytesIO
        # back to the start (the header) to read it again
        with io.BufferedReader(io.BytesIO(data)) as fh:
            _PlainUnpickler(fh).load()  # skip the header
            payload = joblib.load(fh)
    except Exception as exc:
        raise ModelFormatError(
            f"{p}: header is valid but the model payload cannot be read "
            f"({type(exc).__name__}: {exc})"
        ) from None
    est = payload.get("estimator") if isinstance(payload, dict) else None
    if not isinstance(est, expected_type):
        raise ModelFormatError(
            f"{p}: expected a {expected_type.__name__} in the payload, found {type(est).__name__}"
        )
    if payload.get("feature_version") != header.get("feature_version"):
        raise ModelFormatError(f"{p}: header and payload disagree on feature_version")
    return est, {k: v for k, v in payload.items() if k != "estimator"}
