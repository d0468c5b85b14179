"""Fixtures the recognition tests share: separable blobs and a classifier fitted on them."""

from __future__ import annotations

import pytest

from fof_framework.recognition.classifier import SkillClassifier

from .helpers import blobs


@pytest.fixture(scope="module")
def data():
    """``(X, y, centres)`` of well separated blobs, one per KROCO class."""
    return blobs()


@pytest.fixture(scope="module")
def fitted(data):
    """A SkillClassifier fitted on :func:`data`."""
    X, y, _ = data
    return SkillClassifier().fit(X, y)
