"""Long-term memory of user-labelled contact segments (thesis 4.2.5, Fig. 4.13).

Every suggestion the system makes ends in a labelled sample: the user either *accepts* the
predicted skill (``y = ŷ``) or *corrects* it by picking another one from the ranked list.
Both outcomes are stored here together with the feature vector ``z``, where the segment came
from and the feature version, so the classifier can later be retrained on the base data plus
everything the users labelled (:func:`retrain`).

Storage format
--------------
One UTF-8 JSON document per memory::

    {"format": "fof-long-term-memory", "format_version": 1,
     "feature_version": "...", "n_features": 33, "labels": [...],
     "records": [{"z": [...33 floats...], "predicted": "press", "final": "press_and_slide",
                  "accepted": false, "feature_version": "...",
                  "provenance": {"source": "demo.h5", "demo_index": 3,
                                 "segment_start": 120, "segment_end": 480,
                                 "timestamp": "2026-...Z", "extra": {}}}, ...]}

Why JSON rather than ``.npz`` + sidecar or JSON lines: a single file can be replaced
atomically as a whole (two files cannot), it is readable and diffable by hand, Python's
float ``repr`` round-trips exactly so features survive unchanged, and the memory is small
(hundreds to a few thousand samples of 33 numbers). Every change rewrites the file through a
temporary file in the same directory + :func:`os.replace`, so a crash leaves either the old
or the new version, never a torn file.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from ..constants import CORRECTION_WEIGHT
from ..demo.io import KROCO_LABELS
from ..files import InputFileError, atomic_write_text, file_state, read_text
from .classifier import SkillClassifier
from .model_file import current_feature_count, current_feature_version

__all__ = [
    "MEMORY_FORMAT",
    "MEMORY_FORMAT_VERSION",
    "LongTermMemory",
    "MemoryFormatError",
    "MemoryRecord",
    "Provenance",
    "retrain",
]

MEMORY_FORMAT = "fof-long-term-memory"
MEMORY_FORMAT_VERSION = 1


class MemoryFormatError(ValueError):
    """A memory file is unreadable, of another format or incompatible."""


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds").replace("+00:00", "Z")


@dataclass(frozen=True)
class Provenance:
    """Where a labelled segment came from.

    ``segment_start``/``segment_end`` are sample indices into the demonstration;
    ``timestamp`` is an ISO 8601 string (default: now, UTC); ``extra`` is free-form
    JSON-serialisable data (user, GUI session, tool, ...).
    """

    source: str | None = None
    demo_index: int | None = None
    segment_start: int | None = None
    segment_end: int | None = None
    timestamp: str = field(default_factory=_now)
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def coerce(cls, value: Provenance | Mapping[str, Any] | None) -> Provenance:
        """A :class:`Provenance` from itself, a mapping of its fields, or ``None``."""
        if value is None:
            return cls()
        if isinstance(value, Provenance):
            return value
        known = {"source", "demo_index", "segment_start", "segment_end", "timestamp", "extra"}
        data = dict(value)
        unknown = {k: data.pop(k) for k in list(data) if k not in known}
        extra = dict(data.pop("extra", None) or {})
        extra.update(unknown)  # unknown keys are kept, not dropped silently
        if data.get("source") is not None:
            data["source"] = str(data["source"])
        return cls(**data, extra=extra)


@dataclass(frozen=True)
class MemoryRecord:
    """One labelled sample: features ``z``, predicted ``y``, final label ``ŷ``."""

    z: np.ndarray
    predicted: str | None
    final: str
    accepted: bool
    provenance: Provenance
    feature_version: str

    def to_json(self) -> dict[str, Any]:
        return {
            "z": [float(v) for v in self.z],
            "predicted": self.predicted,
            "final": self.final,
            "accepted": bool(self.accepted),
            "feature_version": self.feature_version,
            "provenance": asdict(self.provenance),
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> MemoryRecord:
        z = np.asarray(data["z"], dtype=float)
        z.setflags(write=False)
        return cls(
            z=z,
            predicted=data.get("predicted"),
            final=str(data["final"]),
            accepted=bool(data["accepted"]),
            provenance=Provenance.coerce(data.get("provenance")),
            feature_version=str(data["feature_version"]),
        )


class LongTermMemory:
    """Persistent store of accepted/corrected samples (thesis 4.2.5).

    Opening a path that exists loads it (and never writes to it unless a sample is added);
    a missing path starts an empty memory that is written on the first :meth:`add`.

    Parameters
    ----------
    path:
        The JSON file (see the module docstring for the layout).
    feature_version:
        Version of the features stored here; ``None`` = ``features.FEATURE_VERSION`` (looked
        up lazily). An existing file of another feature version is refused.
    labels:
        Label vocabulary; ``None`` = :data:`~fof_framework.demo.io.KROCO_LABELS`.
    n_features:
        Width of the feature vectors; ``None`` = ``len(features.FEATURE_NAMES)`` (33: Table
        4.1 and the contact-frame features).
    autosave:
        Write the file after every :meth:`add` (default). Otherwise call :meth:`save`.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        feature_version: str | None = None,
        labels: Sequence[str] | None = None,
        n_features: int | None = None,
        autosave: bool = True,
    ) -> None:
        self.path = Path(path)
        self.feature_version = (
            str(feature_version) if feature_version is not None else current_feature_version()
        )
        self.labels: tuple[str, ...] = tuple(labels) if labels is not None else KROCO_LABELS
        self.n_features = int(n_features) if n_features is not None else current_feature_count()
        self.autosave = autosave
        self._records: list[MemoryRecord] = []
        # The version of the file this memory was read from: a save refuses to replace
        # a file another process wrote in between (its samples would be lost).
        self._file_state = file_state(self.path)
        if self.path.exists():
            self._load()

    # ------------------------------------------------------------------ file I/O

    def _load(self) -> None:
        p = self.path
        try:
            doc = json.loads(read_text(p, what="long-term memory"))
        except InputFileError as exc:
            raise MemoryFormatError(f"{exc}; the file was left untouched") from None
        except json.JSONDecodeError as exc:
            raise MemoryFormatError(
                f"{p}: cannot read long-term memory ({type(exc).__name__}: {exc}); the file "
                "was left untouched"
            ) from None
        if not isinstance(doc, dict) or doc.get("format") != MEMORY_FORMAT:
            found = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
            raise MemoryFormatError(f"{p}: expected format {MEMORY_FORMAT!r}, found {found!r}")
        if doc.get("format_version") != MEMORY_FORMAT_VERSION:
            raise MemoryFormatError(
                f"{p}: expected format_version {MEMORY_FORMAT_VERSION}, found "
                f"{doc.get('format_version')!r}"
            )
        if doc.get("feature_version") != self.feature_version:
            raise MemoryFormatError(
                f"{p}: expected feature_version {self.feature_version!r}, found "
                f"{doc.get('feature_version')!r} (features of another version cannot be mixed)"
            )
        if doc.get("n_features") != self.n_features:
            raise MemoryFormatError(
                f"{p}: expected {self.n_features} features per sample, found "
                f"{doc.get('n_features')!r}"
            )
        try:
            records = [MemoryRecord.from_json(r) for r in doc["records"]]
        except (KeyError, TypeError, ValueError) as exc:
            raise MemoryFormatError(
                f"{p}: malformed record ({type(exc).__name__}: {exc})"
            ) from None
        for i, r in enumerate(records):
            if r.z.shape != (self.n_features,) or not np.all(np.isfinite(r.z)):
                raise MemoryFormatError(
                    f"{p}: record {i} has a feature vector of shape {r.z.shape} or non-finite "
                    f"values (expected {self.n_features} finite values)"
                )
            if r.final not in self.labels:
                raise MemoryFormatError(
                    f"{p}: record {i} has label {r.final!r} not in the vocabulary {self.labels}"
                )
        self._records = records

    def save(self) -> Path:
        """Write the memory atomically (temp file in the same directory + ``os.replace``).

        Raises:
            OutputChangedError: another process wrote the file since this memory read it
                (nothing is replaced; open the memory again and add the samples again).
        """
        doc = {
            "format": MEMORY_FORMAT,
            "format_version": MEMORY_FORMAT_VERSION,
            "feature_version": self.feature_version,
            "n_features": self.n_features,
            "labels": list(self.labels),
            "records": [r.to_json() for r in self._records],
        }
        text = json.dumps(doc, indent=1, allow_nan=False)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        written = atomic_write_text(self.path, text, unchanged_since=self._file_state)
        self._file_state = file_state(self.path)
        return written

    # --------------------------------------------------------------- adding data

    def _check_label(self, label: str, what: str) -> str:
        if label not in self.labels:
            raise ValueError(f"{what} label {label!r} is not in the vocabulary {self.labels}")
        return label

    def add(
        self,
        z: Any,
        predicted: str | None,
        final: str,
        provenance: Provenance | Mapping[str, Any] | None = None,
        *,
        feature_version: str | None = None,
    ) -> MemoryRecord:
        """Store sample ``z`` with predicted label ``y`` and the user's final label ``ŷ``.

        ``predicted`` may be ``None`` for samples labelled without a suggestion.
        ``feature_version`` (of ``z``; default: the memory's) must equal the memory's.
        """
        if feature_version is not None and str(feature_version) != self.feature_version:
            raise ValueError(
                f"feature vector is of feature version {feature_version!r}, but memory "
                f"{self.path} holds version {self.feature_version!r}"
            )
        za = np.array(z, dtype=float)
        if za.ndim == 2 and za.shape[0] == 1:
            za = za[0]
        if za.shape != (self.n_features,):
            raise ValueError(f"feature vector has shape {za.shape}, expected ({self.n_features},)")
        if not np.all(np.isfinite(za)):
            raise ValueError("feature vector contains NaN or infinite values")
        final = self._check_label(str(final), "final")
        if predicted is not None:
            predicted = self._check_label(str(predicted), "predicted")
        za.setflags(write=False)
        record = MemoryRecord(
            z=za,
            predicted=predicted,
            final=final,
            accepted=predicted == final,
            provenance=Provenance.coerce(provenance),
            feature_version=self.feature_version,
        )
        self._records.append(record)
        if self.autosave:
            try:
                self.save()
            except BaseException:
                self._records.pop()  # keep memory and file consistent
                raise
        return record

    def accept(
        self,
        z: Any,
        predicted: str,
        provenance: Provenance | Mapping[str, Any] | None = None,
        **kwargs: Any,
    ) -> MemoryRecord:
        """The user accepted the suggestion: store ``z`` with ``ŷ = y`` (thesis 4.2.5)."""
        return self.add(z, predicted, predicted, provenance, **kwargs)

    def correct(
        self,
        z: Any,
        predicted: str | None,
        final: str,
        provenance: Provenance | Mapping[str, Any] | None = None,
        **kwargs: Any,
    ) -> MemoryRecord:
        """The user corrected the suggestion ``predicted`` to ``final``.

        ``final`` must be in the vocabulary (``ValueError`` naming it otherwise). Picking the
        suggested label again is recorded as accepted.
        """
        return self.add(z, predicted, final, provenance, **kwargs)

    # ------------------------------------------------------------------ queries

    def __len__(self) -> int:
        return len(self._records)

    @property
    def records(self) -> tuple[MemoryRecord, ...]:
        """All records, oldest first (read-only view)."""
        return tuple(self._records)

    @property
    def X(self) -> np.ndarray:  # noqa: N802 - sklearn naming for the feature matrix
        """Feature matrix ``len(self) x n_features``."""
        if not self._records:
            return np.empty((0, self.n_features))
        return np.vstack([r.z for r in self._records])

    @property
    def y(self) -> np.ndarray:
        """Final (user-confirmed) labels, object array of strings."""
        return np.array([r.final for r in self._records], dtype=object)

    def counts(self) -> dict[str, int]:
        """Number of samples per final label, for every vocabulary label (zeros included)."""
        y = [r.final for r in self._records]
        return {c: y.count(c) for c in self.labels}

    def n_corrected(self) -> int:
        """Number of samples where the user corrected the suggestion."""
        return sum(not r.accepted for r in self._records)


def retrain(
    base_X: Any,  # noqa: N803 - sklearn naming
    base_y: Any,
    memory: LongTermMemory,
    *,
    memory_weight: float = CORRECTION_WEIGHT,
    **classifier_params: Any,
) -> SkillClassifier:
    """Refit a :class:`SkillClassifier` on the base data plus all memory samples.

    Memory samples are appended to the base data without deduplication: a memory sample
    does *not* override a base sample with the same features; each enters training with
    ``memory_weight`` times a base sample's weight (:data:`~fof_framework.constants.
    CORRECTION_WEIGHT`), and the soft-margin SVM settles conflicts. A few corrections in
    a region so shift the decision boundary there, as in the thesis' interactive scheme
    (4.2.5). ``labels`` defaults to the memory's vocabulary.
    """
    classifier_params.setdefault("labels", memory.labels)
    if not (np.isfinite(memory_weight) and memory_weight > 0):
        raise ValueError(f"memory_weight must be a number > 0, got {memory_weight!r}")
    bx = np.asarray(base_X, dtype=float)
    if bx.ndim != 2 or bx.shape[1] != memory.n_features:
        raise ValueError(
            f"base_X has shape {bx.shape}, expected (m, {memory.n_features}) like the memory"
        )
    by = np.asarray(base_y, dtype=object).reshape(-1)
    features = np.vstack([bx, memory.X])
    labels = np.concatenate([by, memory.y])
    weights = np.concatenate([np.ones(len(by)), np.full(len(memory.y), float(memory_weight))])
    return SkillClassifier(**classifier_params).fit(features, labels, sample_weight=weights)
