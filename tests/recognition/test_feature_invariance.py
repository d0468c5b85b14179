"""What each Table 4.1 feature depends on besides the skill (issue 11), family by family.

``features.FEATURE_DEPENDENCIES`` documents the dependencies kept on purpose; these tests
hold the documentation to the code: a feature not listed for a change must not move under
it, and a listed one must move (so the list is not wider than the truth).
"""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.geometry import matrix_from_quaternion
from fof_framework.recognition.features import (
    FEATURE_DEPENDENCIES,
    FEATURE_FAMILIES,
    FEATURE_NAMES,
    contact_features,
)

from .test_features import axis_angle, qmul, random_segment, segment

ID = {name: i for i, name in enumerate(FEATURE_NAMES)}


def _depends(name: str, what: str) -> bool:
    return any(what in d for d in FEATURE_DEPENDENCIES.get(name, ()))


def _scale(a: np.ndarray) -> np.ndarray:
    return np.maximum(np.abs(a), 1.0)


def test_families_cover_every_feature_once():
    names = [n for family in FEATURE_FAMILIES.values() for n in family]
    assert sorted(names) == sorted(FEATURE_NAMES)
    assert set(FEATURE_DEPENDENCIES) <= set(FEATURE_NAMES)


def _rigid(seg: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    r = rng.normal(size=4)
    r /= np.linalg.norm(r)
    mat = matrix_from_quaternion(r)
    moved = seg.copy()
    moved[:, 0:3] = seg[:, 0:3] @ mat.T + rng.uniform(-2.0, 2.0, size=3)
    moved[:, 3:7] = qmul(np.broadcast_to(r, (len(seg), 4)), seg[:, 3:7])
    moved[:, 7:10] = seg[:, 7:10] @ mat.T
    moved[:, 10:13] = seg[:, 10:13] @ mat.T
    return moved


@pytest.mark.parametrize("family", sorted(FEATURE_FAMILIES))
def test_world_and_robot_base_do_not_matter(family):
    """A rigid transform of the whole demonstration — another place in the world, another
    robot base — changes no feature of any family."""
    ids = [ID[n] for n in FEATURE_FAMILIES[family]]
    for seed in range(8):
        rng = np.random.default_rng(seed)
        seg = random_segment(rng, int(rng.integers(20, 120)))
        a, b = contact_features(seg)[ids], contact_features(_rigid(seg, rng))[ids]
        np.testing.assert_allclose(b / _scale(a), a / _scale(a), rtol=0, atol=1e-6)


def _smooth(rate: float, seconds: float = 2.0) -> np.ndarray:
    """One smooth contact (a wiping arc with a turning hand and a varying wrench) sampled
    at ``rate``."""
    t = np.arange(round(seconds * rate)) / rate
    u = t / seconds
    p = np.column_stack([0.05 * np.sin(2.5 * u), 0.04 * (1 - np.cos(2.5 * u)), 0.01 * u**2])
    q = axis_angle(np.array([0.3, 0.2, 1.0]), 0.8 * np.sin(1.7 * u))
    f = np.column_stack([3 * np.cos(3 * u), 2 * np.sin(2 * u), -10 - 4 * np.sin(np.pi * u)])
    tau = np.column_stack([0.2 * np.sin(4 * u), 0.1 * u, 0.3 * np.cos(2 * u)])
    return segment(p, q, f, tau)


@pytest.mark.parametrize("family", sorted(FEATURE_FAMILIES))
def test_the_sample_rate_matters_only_where_documented(family):
    """The same smooth contact recorded at 50 Hz and at 125 Hz (features computed with
    each rate): durations are in seconds and rates in SI units."""
    slow, fast = (
        contact_features(_smooth(50.0), sample_rate=50.0),
        contact_features(_smooth(125.0), sample_rate=125.0),
    )
    for name in FEATURE_FAMILIES[family]:
        if _depends(name, "sample rate"):
            continue
        i = ID[name]
        assert fast[i] == pytest.approx(slow[i], rel=0.03, abs=1e-3), name


def _longer_tool(seg: np.ndarray, extra: float) -> np.ndarray:
    """The same tool-tip motion and contact force with a tool ``extra`` m longer: the TCP
    and the sensor sit further back along the tool axis (TCP z)."""
    out = seg.copy()
    axes = np.stack([matrix_from_quaternion(q)[:, 2] for q in seg[:, 3:7]])
    out[:, 0:3] = seg[:, 0:3] - extra * axes
    out[:, 10:13] = seg[:, 10:13] + extra * np.cross(axes, seg[:, 7:10])
    return out


def test_tool_length_matters_only_where_documented():
    rng = np.random.default_rng(5)
    seg = random_segment(rng, 80)
    a, b = contact_features(seg), contact_features(_longer_tool(seg, 0.1))
    for name in FEATURE_NAMES:
        i = ID[name]
        if _depends(name, "tool length"):
            assert not np.isclose(a[i], b[i], rtol=1e-6, atol=1e-9), f"{name} is not affected"
        else:
            assert b[i] == pytest.approx(a[i], rel=1e-7, abs=1e-9), name


def test_the_wrench_sign_convention_matters_only_where_documented():
    """A file written with the reaction wrench (environment on tool) instead: only the
    energy features change, by their sign; ``--wrench-sign`` fixes it on reading."""
    rng = np.random.default_rng(6)
    seg = random_segment(rng, 80)
    flipped = seg.copy()
    flipped[:, 7:13] *= -1.0
    a, b = contact_features(seg), contact_features(flipped)
    for name in FEATURE_NAMES:
        i = ID[name]
        if _depends(name, "wrench sign"):
            assert b[i] == pytest.approx(-a[i], rel=1e-9), name
        else:
            assert b[i] == pytest.approx(a[i], rel=1e-9, abs=1e-12), name
