"""Clustering a batch of demonstrations into solutions (learning/solutions/clustering.py, 7.2.2).

The synthetic demonstrations defined here are shared by the other test files of this
package: a pick-and-place of a carton (thesis 7.2.5, weight-based sorting) whose weight
pulls on the wrist once it is lifted. ``full`` cartons (10 N) go to +y, ``empty`` ones
(1.5 N) to −y, ``profile`` (5.5 N) to a third place.
"""

from __future__ import annotations

import functools
import warnings
from typing import Any, cast

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fof_framework.constants import SAMPLE_RATE
from fof_framework.demo.model import FORCE, GRASP, GRIPPER, POSITION, QUATERNION, TORQUE
from fof_framework.learning.dtw import dtw_distance
from fof_framework.learning.signal import butter_lowpass
from fof_framework.learning.solutions.clustering import (
    SolutionClustering,
    consistent_quaternions,
    validate_demonstrations,
    z_transform,
)

PICK = np.array([0.4, 0.0, 0.05])
START = np.array([0.3, 0.0, 0.3])
KINDS = {
    # weight pulling on the tool once lifted (f_z, N) and the place position
    "full": (-10.0, np.array([0.5, 0.3, 0.2])),
    "empty": (-1.5, np.array([0.5, -0.3, 0.2])),
    "profile": (-5.5, np.array([0.2, 0.25, 0.25])),
}
WRENCH = slice(FORCE.start, TORQUE.stop)
LIFT = 0.02
"""The object hangs on the gripper once it is this far (m) above the pick height."""
LEVER = np.array([0.01, 0.0, -0.12])
"""The carried object's centre of mass relative to the wrist sensor, m."""
GRASP_AT = (0.36, 0.42)
"""Fractions of the demonstration: the gripper closes between them."""


def _smooth(s: np.ndarray, a: float, b: float) -> np.ndarray:
    u = np.clip((s - a) / (b - a), 0.0, 1.0)
    return 10 * u**3 - 15 * u**4 + 6 * u**5


def wrist_wrench(weight: float, position: np.ndarray, held: np.ndarray) -> np.ndarray:
    """(n, 6) wrench of an object of ``weight`` (N, negative: it pulls down) on the tool.

    It hangs on the gripper once lifted ``LIFT`` above the pick height; its inertia adds
    lateral forces while it is carried, and its centre of mass, ``LEVER`` below and
    beside the sensor, the torques ``τ = r × f``.
    """
    hang = held * np.clip((position[:, 2] - PICK[2]) / LIFT, 0.0, 1.0)
    mass = -weight / 9.81
    dt = 1.0 / SAMPLE_RATE
    acc = np.gradient(np.gradient(position, dt, axis=0), dt, axis=0)
    force = np.column_stack([-mass * acc[:, 0], -mass * acc[:, 1], np.full(len(hang), weight)])
    force *= hang[:, None]
    return np.column_stack([force, np.cross(LEVER, force)])


def carton_demo(
    kind: str,
    rng: np.random.Generator | None = None,
    seconds: float = 6.0,
    *,
    warp: float = 0.0,
) -> np.ndarray:
    """One 15-column demonstration (thesis Eq. 3.3) at 50 Hz; ``rng=None``: noise-free.

    ``warp`` bends the time axis (``s → s + warp · s (1 − s)``), so that demonstrations of
    one kind differ in timing as well as in length.
    """
    weight, goal = KINDS[kind]
    n = round(seconds * SAMPLE_RATE)
    s = np.linspace(0.0, 1.0, n)
    s = s + warp * s * (1.0 - s)
    x = np.zeros((n, 15))
    x[:, POSITION] = (
        START
        + _smooth(s, 0.0, 0.35)[:, None] * (PICK - START)
        + _smooth(s, 0.5, 1.0)[:, None] * (goal - PICK)
    )
    x[:, QUATERNION] = [1.0, 0.0, 0.0, 0.0]  # tool pointing down
    x[:, GRIPPER] = 1.0 - 0.7 * _smooth(s, *GRASP_AT)
    x[:, GRASP] = np.where(s < GRASP_AT[0], -1.0, np.where(s < GRASP_AT[1], 0.0, 1.0))
    x[:, WRENCH] = wrist_wrench(weight, x[:, POSITION], (x[:, GRASP] > 0.5).astype(float))
    if rng is not None:
        x[:, POSITION] += rng.normal(0.0, 3e-3, 3) + rng.normal(0.0, 5e-4, (n, 3))
        noise = np.column_stack([rng.normal(0.0, 0.2, (n, 3)), rng.normal(0.0, 0.02, (n, 3))])
        # the demonstration system low-passes the wrench at 1 Hz (thesis 7.1.5)
        x[:, WRENCH] += butter_lowpass(noise, 1.0, SAMPLE_RATE)
    return x


def carton_batch(
    kinds: tuple[str, ...] = ("full", "empty", "full", "empty", "full", "empty"),
    seed: int = 0,
) -> list[np.ndarray]:
    """Interleaved demonstrations of several kinds, of varying length and timing."""
    rng = np.random.default_rng(seed)
    return [
        carton_demo(k, rng, float(rng.uniform(5.5, 6.5)), warp=float(rng.uniform(-0.15, 0.15)))
        for k in kinds
    ]


BATCH_KINDS = ("full", "empty", "full", "empty", "empty", "full")


@pytest.fixture(scope="module")
def batch() -> list[np.ndarray]:
    return carton_batch(BATCH_KINDS)


@pytest.fixture(scope="module")
def fitted(batch: list[np.ndarray]) -> SolutionClustering:
    return SolutionClustering(2).fit(batch)


def _partition(labels: np.ndarray) -> set[frozenset[int]]:
    return {frozenset(np.flatnonzero(labels == c).tolist()) for c in set(labels.tolist())}


# ---------------------------------------------------------------------------------------
# clustering


def test_two_behaviours_are_recovered(fitted: SolutionClustering) -> None:
    truth = {frozenset(i for i, k in enumerate(BATCH_KINDS) if k == kind) for kind in KINDS}
    truth.discard(frozenset())
    assert _partition(fitted.labels_) == truth
    # numbered by their first demonstration: demonstration 0 is in solution 0
    assert fitted.labels_.tolist() == [0, 1, 0, 1, 1, 0]
    assert fitted.n_clusters_ == 2
    assert fitted.sizes() == [3, 3]
    assert [m.tolist() for m in fitted.members_] == [[0, 2, 5], [1, 3, 4]]


def test_the_distances_are_dtw_of_the_batch_z_transform(
    batch: list[np.ndarray], fitted: SolutionClustering
) -> None:
    stacked = np.concatenate(batch)
    mean, std = stacked.mean(axis=0), stacked.std(axis=0)
    std[std == 0.0] = 1.0
    z = [(x - mean) / std for x in batch]
    assert fitted.distances_[0, 3] == pytest.approx(dtw_distance(z[0], z[3]), rel=1e-9)
    assert fitted.distances_[2, 5] == pytest.approx(dtw_distance(z[2], z[5]), rel=1e-9)
    np.testing.assert_allclose(fitted.distances_, fitted.distances_.T)
    np.testing.assert_allclose(np.diag(fitted.distances_), 0.0)
    # a within-solution pair is closer than every between-solution pair
    d = fitted.distances_
    within = max(d[0, 2], d[0, 5], d[2, 5], d[1, 3], d[1, 4], d[3, 4])
    between = min(d[i, j] for i in (0, 2, 5) for j in (1, 3, 4))
    assert within < between


def test_medoids_minimise_the_squared_distances(fitted: SolutionClustering) -> None:
    for members, med in zip(fitted.members_, fitted.medoids_, strict=True):
        assert med in members
        sums = [sum(fitted.distances_[k, j] ** 2 for j in members) for k in members]
        assert med == members[int(np.argmin(sums))]


def test_members_are_aligned_to_their_medoid(
    batch: list[np.ndarray], fitted: SolutionClustering
) -> None:
    for s, (members, med) in enumerate(zip(fitted.members_, fitted.medoids_, strict=True)):
        aligned = fitted.aligned(s)
        assert isinstance(aligned, np.ndarray)
        assert aligned.shape == (len(members), len(batch[med]), 15)
        row = int(np.flatnonzero(members == med)[0])
        np.testing.assert_allclose(aligned[row], batch[med], atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(aligned[:, :, QUATERNION], axis=2), 1.0)
    all_aligned = fitted.aligned()
    assert isinstance(all_aligned, list) and len(all_aligned) == 2


def _grasp_onsets(fitted: SolutionClustering) -> list[list[int]]:
    out = []
    for s in range(fitted.n_clusters_):
        aligned = fitted.aligned(s)
        assert isinstance(aligned, np.ndarray)
        out.append([int(np.argmax(a[:, GRASP] > 0.5)) for a in aligned])
    return out


@pytest.mark.parametrize("seed", [0, 5])
def test_a_noise_floor_on_the_scale_aligns_the_grasps(seed: int) -> None:
    batch = carton_batch(BATCH_KINDS, seed=seed)
    plain = SolutionClustering(2).fit(batch)
    floored = SolutionClustering(2, min_scale="noise").fit(batch)
    assert floored.labels_.tolist() == plain.labels_.tolist()
    # warped onto the medoid's time axis: every grasp closes at the same step
    for onsets in _grasp_onsets(floored):
        assert max(onsets) - min(onsets) <= 1
    # the plain z-transform blows the noise-only torque τ_z up to unit variance, and the
    # DTW paths follow that noise (seed 5: grasps 0.7 s apart after alignment)
    assert plain.scale_[12] < 0.01 and floored.scale_[12] == pytest.approx(0.05)
    spread = max(max(o) - min(o) for o in _grasp_onsets(plain))
    assert spread >= (1 if seed == 0 else 10)


def test_a_common_length_resamples_the_clusters(batch: list[np.ndarray]) -> None:
    fitted = SolutionClustering(2, length=120).fit(batch)
    for s in range(2):
        aligned = fitted.aligned(s)
        assert isinstance(aligned, np.ndarray)
        assert aligned.shape[1] == 120
        np.testing.assert_allclose(np.linalg.norm(aligned[:, :, QUATERNION], axis=2), 1.0)


def test_one_solution_and_one_per_demonstration(batch: list[np.ndarray]) -> None:
    one = SolutionClustering(1).fit(batch)
    assert one.labels_.tolist() == [0] * 6 and one.n_clusters_ == 1
    every = SolutionClustering(6).fit(batch)
    assert every.labels_.tolist() == [0, 1, 2, 3, 4, 5]
    assert every.medoids_.tolist() == [0, 1, 2, 3, 4, 5]
    single = SolutionClustering(1).fit(batch[:1])
    assert single.labels_.tolist() == [0] and single.distances_.shape == (1, 1)


def test_three_behaviours_with_s_three() -> None:
    kinds = ("profile", "full", "empty", "empty", "profile", "full", "full", "empty", "profile")
    fitted = SolutionClustering(3).fit(carton_batch(kinds, seed=3))
    truth = {frozenset(i for i, k in enumerate(kinds) if k == kind) for kind in KINDS}
    assert _partition(fitted.labels_) == truth


def test_ties_give_fewer_clusters_with_a_warning(batch: list[np.ndarray]) -> None:
    same = [batch[0], batch[0].copy(), batch[0].copy(), batch[1]]
    with pytest.warns(UserWarning, match="only 2 cluster"):
        fitted = SolutionClustering(3).fit(same)
    assert fitted.n_clusters_ == 2
    assert fitted.labels_.tolist() == [0, 0, 0, 1]


@settings(max_examples=12, deadline=None)
@given(st.permutations(list(range(len(BATCH_KINDS)))))
def test_clustering_does_not_depend_on_the_order(order: list[int]) -> None:
    batch, reference = _reference()
    shuffled = SolutionClustering(2).fit([batch[i] for i in order])
    back = np.asarray(order)
    # the same groups of (original) demonstrations and the same medoids
    assert {frozenset(back[list(g)].tolist()) for g in _partition(shuffled.labels_)} == (
        _partition(reference.labels_)
    )
    assert sorted(back[shuffled.medoids_].tolist()) == sorted(reference.medoids_.tolist())
    np.testing.assert_allclose(
        shuffled.distances_, reference.distances_[np.ix_(back, back)], rtol=1e-9, atol=1e-9
    )


@functools.cache
def _reference() -> tuple[list[np.ndarray], SolutionClustering]:
    """The batch and its clustering, once (hypothesis does not take function fixtures)."""
    batch = carton_batch(BATCH_KINDS)
    return batch, SolutionClustering(2).fit(batch)


# ---------------------------------------------------------------------------------------
# preprocessing


def test_z_transform_guards_constant_columns(batch: list[np.ndarray]) -> None:
    demos = [x.copy() for x in batch]
    for x in demos:
        x[:, 11] = 0.25  # a torque column constant over the whole batch
    z, mean, scale = z_transform(demos)
    assert scale[11] == 1.0 and mean[11] == pytest.approx(0.25)
    stacked = np.concatenate(z)
    assert np.all(np.isfinite(stacked))
    np.testing.assert_allclose(stacked[:, 11], 0.0, atol=1e-15)
    varying = [c for c in range(15) if c not in (3, 4, 5, 6, 11)]
    np.testing.assert_allclose(stacked[:, varying].mean(axis=0), 0.0, atol=1e-9)
    np.testing.assert_allclose(stacked[:, varying].std(axis=0), 1.0, rtol=1e-9)
    back = [zz * scale + mean for zz in z]
    np.testing.assert_allclose(np.concatenate(back), np.concatenate(demos), atol=1e-12)


def test_quaternion_signs_are_made_consistent() -> None:
    rng = np.random.default_rng(5)
    angle = np.linspace(0.0, 2.5, 40)  # a turn about z of up to 143°
    q = np.column_stack([np.zeros(40), np.zeros(40), np.sin(angle / 2), np.cos(angle / 2)])
    a = np.zeros((40, 15))
    a[:, QUATERNION] = q
    b = a.copy()
    b[:, QUATERNION] *= -1.0  # the whole demonstration on the other hemisphere
    b[20:, QUATERNION] *= -1.0  # and a sign jump in the middle
    c = a + rng.normal(0.0, 1e-3, a.shape)
    out = consistent_quaternions([a, b, c])
    for x in out:
        np.testing.assert_allclose(x[:, QUATERNION], a[:, QUATERNION], atol=5e-3)
    assert np.all(b[:20, 3:7] == -a[:20, 3:7])  # the input is not modified


def test_a_demonstration_with_negated_quaternions_clusters_the_same(
    batch: list[np.ndarray], fitted: SolutionClustering
) -> None:
    flipped = [x.copy() for x in batch]
    flipped[3][:, QUATERNION] *= -1.0
    again = SolutionClustering(2).fit(flipped)
    assert again.labels_.tolist() == fitted.labels_.tolist()
    np.testing.assert_allclose(again.distances_, fitted.distances_, rtol=1e-9)


# ---------------------------------------------------------------------------------------
# bad input


@pytest.mark.parametrize("s", [0, -1, 1.5, True, "2", None])
def test_s_must_be_a_positive_integer(batch: list[np.ndarray], s: object) -> None:
    with pytest.raises(ValueError, match="number of solutions S must be an integer >= 1"):
        SolutionClustering(cast(Any, s)).fit(batch)


def test_fewer_demonstrations_than_solutions(batch: list[np.ndarray]) -> None:
    with pytest.raises(ValueError, match=r"2 demonstration\(s\) cannot form S = 3"):
        SolutionClustering(3).fit(batch[:2])


def test_wrong_width_nan_and_short_demonstrations_are_named(batch: list[np.ndarray]) -> None:
    narrow = [batch[0], batch[1][:, :14]]
    with pytest.raises(ValueError, match=r"demonstration 1 has 14 columns, expected 15"):
        SolutionClustering(2).fit(narrow)
    bad = [batch[0].copy(), batch[1]]
    bad[0][7, 9] = np.nan
    with pytest.raises(
        ValueError, match=r"demonstration 0 contains NaN or inf \(first at sample 7"
    ):
        SolutionClustering(2).fit(bad)
    with pytest.raises(ValueError, match=r"demonstration 1 is too short: 5 samples, need at least"):
        SolutionClustering(2).fit([batch[0], batch[1][:5]])
    with pytest.raises(ValueError, match="must be 2-D"):
        SolutionClustering(1).fit([batch[0][:, 0]])
    with pytest.raises(ValueError, match="wrap a single demonstration in a list"):
        SolutionClustering(1).fit(cast(Any, batch[0]))
    with pytest.raises(ValueError, match="no demonstrations given"):
        SolutionClustering(1).fit([])
    with pytest.raises(ValueError, match="length must be None or an integer >= 2"):
        SolutionClustering(1, length=1).fit(batch)


def test_validate_demonstrations_copies(batch: list[np.ndarray]) -> None:
    out = validate_demonstrations(batch[:2])
    out[0][0, 0] = 99.0
    assert batch[0][0, 0] != 99.0


def test_unfitted_access_raises() -> None:
    with pytest.raises(RuntimeError, match="not fitted"):
        SolutionClustering(2).aligned()


def test_unknown_solution_index(fitted: SolutionClustering) -> None:
    with pytest.raises(ValueError, match="solution 2 does not exist: there are 2 solutions"):
        fitted.aligned(2)


def test_no_warning_on_a_regular_batch(batch: list[np.ndarray]) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        SolutionClustering(2).fit(batch)
