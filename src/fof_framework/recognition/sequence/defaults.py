"""Model files and the shipped default of the sequence recognizer.

Like the contact classifier's default (:mod:`fof_framework.recognition.defaults`), the
package ships the *training features* of both SVMs (``default_sequence_features.npz``),
not a pickle: fitting takes about a second and cannot break with a new scikit-learn
release. Regenerate it after a change of the features or of the simulator with::

    fof demo synth-task --task stamping --n 10 --seed 0 --out st0.h5
    fof demo synth-task --task assembly --n 10 --seed 0 --out as0.h5
    fof demo synth-task --task insertion --n 6 --seed 0 --out in0.h5
    fof dataset build --per-class 50 --seed 0 --teacher mixed --out kroco_sim.h5
    fof train-sequence --data st0.h5 --data as0.h5 --data in0.h5 --data kroco_sim.h5 \\
        --kroco-leave-out insert \\
        --features-out src/fof_framework/recognition/sequence/default_sequence_features.npz

(``kroco_sim.h5`` is the contact classifier's training set. Its single-skill inserts —
pegs into blocks, searched for in many ways — are left out: with them, held-out brisk
presses were recognized as ``peg_in_hole``, stamping accuracy 0.90 instead of 0.97.)

A trained recognizer is saved as a model file (:func:`save_sequence_model`, format
``fof-sequence-recognizer``) with the checks and the trust store of
:mod:`fof_framework.recognition.model_file`.
"""

# sklearn naming (X for feature matrices) is kept on purpose.
# ruff: noqa: N806

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...demo.model import Demonstration
from ...files import atomic_write
from ..model_file import ModelFormatError, load_estimator, save_estimator
from .recognizer import SequenceRecognizer, training_segments
from .sequence_features import SEQUENCE_FEATURE_VERSION
from .windowed import WINDOW_STRIDE, training_windows

__all__ = [
    "DEFAULT_SEQUENCE_FEATURES",
    "SEQUENCE_FORMAT",
    "SequenceFeatures",
    "default_sequence_recognizer",
    "load_sequence_features",
    "load_sequence_model",
    "save_sequence_features",
    "save_sequence_model",
]

SEQUENCE_FORMAT = "fof-sequence-recognizer"
"""``format`` of a sequence recognizer's model file."""

DEFAULT_SEQUENCE_FEATURES = Path(__file__).with_name("default_sequence_features.npz")
"""The shipped training features of both SVMs."""

_PARAMETERS = (
    "force_threshold",
    "torque_threshold",
    "gripper_step",
    "min_contact",
    "min_skill",
    "chunk",
)


@dataclass(frozen=True)
class SequenceFeatures:
    """Training rows of the window SVM (``Xw``, ``yw``) and of the segment SVM (``Xs``,
    ``ys``), the feature version and how they were made."""

    Xw: NDArray
    yw: NDArray
    Xs: NDArray
    ys: NDArray
    feature_version: str
    provenance: dict[str, Any]

    def recognizer(self, **parameters: Any) -> SequenceRecognizer:
        """A recognizer fitted on these rows (both SVMs with Table 5.2's C and γ)."""
        rec = SequenceRecognizer.create(**parameters)
        rec.fit_features(self.Xw, self.yw, self.Xs, self.ys)
        rec.training = dict(self.provenance)
        return rec

    @classmethod
    def from_demonstrations(
        cls,
        demonstrations: Iterable[Demonstration],
        *,
        provenance: dict[str, Any],
        stride: int = WINDOW_STRIDE,
    ) -> SequenceFeatures:
        """Both SVMs' training rows from labelled demonstrations (sequence vocabulary)."""
        demos = list(demonstrations)
        Xw, yw = training_windows(demos, stride=stride)
        Xs, ys = training_segments(demos, symbolic=SequenceRecognizer().symbolic)
        return cls(Xw, yw, Xs, ys, SEQUENCE_FEATURE_VERSION, dict(provenance))


def save_sequence_features(path: str | os.PathLike[str], features: SequenceFeatures) -> Path:
    """Write the training rows atomically as a compressed ``.npz`` (float32 features:
    the SVMs z-score them, the shipped file stays small)."""
    json.dumps(features.provenance)  # plain data, checked before anything is written

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            np.savez_compressed(
                fh,
                Xw=features.Xw.astype(np.float32),
                yw=features.yw.astype(str),
                Xs=features.Xs.astype(np.float32),
                ys=features.ys.astype(str),
                feature_version=np.array(features.feature_version),
                provenance=np.array(json.dumps(features.provenance)),
            )

    return atomic_write(Path(path), write)


def load_sequence_features(
    path: str | os.PathLike[str] = DEFAULT_SEQUENCE_FEATURES,
) -> SequenceFeatures:
    """Read training rows written by :func:`save_sequence_features`.

    Raises:
        ModelFormatError: not such a file, or features of another version (naming the
            command that makes new ones).
    """
    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as data:
            found = str(data["feature_version"])
            features = SequenceFeatures(
                data["Xw"].astype(float),
                data["yw"].astype(object),
                data["Xs"].astype(float),
                data["ys"].astype(object),
                found,
                json.loads(str(data["provenance"])),
            )
    except (OSError, KeyError, ValueError) as exc:
        raise ModelFormatError(f"{p}: not a sequence feature file ({exc})") from None
    if found != SEQUENCE_FEATURE_VERSION:
        raise ModelFormatError(
            f"{p}: features of version {found!r}, this code computes "
            f"{SEQUENCE_FEATURE_VERSION!r}; make new ones with fof train-sequence "
            "--features-out"
        )
    return features


def save_sequence_model(recognizer: SequenceRecognizer, path: str | os.PathLike[str]) -> Path:
    """Write a fitted recognizer as a model file (atomically; added to the trust store).

    Raises:
        sklearn.exceptions.NotFittedError: a recognizer that is not fitted.
        TypeError: provenance that is not plain JSON data.
    """
    classes = recognizer.classes  # raises when not fitted
    return save_estimator(
        recognizer,
        path,
        format=SEQUENCE_FORMAT,
        feature_version=SEQUENCE_FEATURE_VERSION,
        fields={
            "classes": list(classes),
            "window_classes": [str(c) for c in recognizer.window_svm.classes_],
            "parameters": {name: getattr(recognizer, name) for name in _PARAMETERS},
            "svm": {"C": recognizer.segment_svm.C, "gamma": recognizer.segment_svm.gamma},
            "training": dict(recognizer.training),
        },
    )


def load_sequence_model(path: str | os.PathLike[str], *, trust: bool = False) -> SequenceRecognizer:
    """Load a recognizer written by :func:`save_sequence_model` (the checks and the
    trust store of :func:`~fof_framework.recognition.model_file.load_model`).

    Raises:
        FileNotFoundError, UntrustedModelError, ModelFormatError: as ``load_model``;
            a contact-classifier file or one of other sequence features is refused.
    """
    recognizer, _ = load_estimator(
        path,
        format=SEQUENCE_FORMAT,
        expected_type=SequenceRecognizer,
        expected_feature_version=SEQUENCE_FEATURE_VERSION,
        trust=trust,
    )
    return recognizer


@lru_cache(maxsize=1)
def default_sequence_recognizer() -> SequenceRecognizer:
    """The recognizer fitted on the shipped training features."""
    return load_sequence_features(DEFAULT_SEQUENCE_FEATURES).recognizer()


def provenance_of(recognizer: SequenceRecognizer) -> dict[str, Any]:
    """What a recognizer was trained on and with which parameters (plain data)."""
    return {
        "training": dict(recognizer.training),
        "parameters": {name: getattr(recognizer, name) for name in _PARAMETERS},
        "classes": list(recognizer.classes),
    }
