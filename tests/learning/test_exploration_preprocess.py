"""Pre-processing of the demonstration set (thesis 6.2.2): idle removal, low-pass, DTW."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fof_framework.demo.model import FORCE, GRASP, GRIPPER, QUATERNION, TORQUE, Demonstration
from fof_framework.learning import dtw
from fof_framework.learning.exploration import DemonstrationPreprocessor, idle_mask, remove_idle
from fof_framework.learning.signal import butter_lowpass

from .exploration_box import LAYOUT_A, LAYOUT_B, box_demos, demonstration


def _line(n: int, *, speed: float = 0.1, wait: tuple[int, int] | None = None) -> np.ndarray:
    """(n, 15) samples moving along x at ``speed`` m/s, standing still in ``wait``."""
    data = np.zeros((n, 15))
    v = np.full(n, speed / 50.0)
    if wait is not None:
        v[wait[0] : wait[1]] = 0.0
    data[:, 0] = np.cumsum(v)
    data[:, QUATERNION] = [0.0, 0.0, 0.0, 1.0]
    data[:, GRIPPER] = 1.0
    data[:, GRASP] = -1.0
    return data


def test_idle_samples_are_removed_and_moving_ones_kept() -> None:
    data = _line(100, wait=(40, 70))
    mask = idle_mask(data)
    # the two samples at each edge of the wait see half the motion: still above 5 mm/s
    assert not mask[:40].any() and not mask[71:].any()
    assert mask[41:69].all()
    kept, index = remove_idle(data)
    assert len(kept) == 100 - int(mask.sum())
    np.testing.assert_array_equal(kept, data[index])


def test_turning_on_the_spot_is_not_idle() -> None:
    data = _line(50, speed=0.0)
    angle = np.linspace(0.0, 1.0, 50)  # 1 rad in 1 s about z
    data[:, QUATERNION] = np.stack(
        [np.zeros(50), np.zeros(50), np.sin(angle / 2), np.cos(angle / 2)], axis=1
    )
    assert not idle_mask(data).any()
    assert idle_mask(data, angular_threshold=2.0).all()


def test_a_single_trial_is_rejected_with_the_reason() -> None:
    with pytest.raises(ValueError, match=r"1 demonstration trial.*at least 2"):
        DemonstrationPreprocessor().fit([box_demos()[0]])
    with pytest.raises(ValueError, match="single ndarray"):
        DemonstrationPreprocessor().fit(box_demos()[0])  # type: ignore[arg-type]


def test_malformed_trials_are_named() -> None:
    a = box_demos()[0]
    with pytest.raises(ValueError, match=r"'trial 1': data must have shape \(N, 15\)"):
        DemonstrationPreprocessor().fit([a, a[:, :14]])
    bad = a.copy()
    bad[3, FORCE.start] = np.nan
    with pytest.raises(ValueError, match=r"'trial 1': 1 non-finite.*sample 3 column f_x"):
        DemonstrationPreprocessor().fit([a, bad])
    with pytest.raises(ValueError, match="trial 0: only 0 of 100 samples move"):
        DemonstrationPreprocessor().fit([_line(100, speed=0.0), a])


def test_bad_parameters_are_named() -> None:
    demos = list(box_demos())
    with pytest.raises(ValueError, match="wrench_cutoff must be below the Nyquist"):
        DemonstrationPreprocessor(wrench_cutoff=30.0).fit(demos)
    with pytest.raises(ValueError, match="dtw_signals must be non-empty names"):
        DemonstrationPreprocessor(dtw_signals=("speed",)).fit(demos)


@pytest.fixture(scope="module")
def fitted() -> DemonstrationPreprocessor:
    return DemonstrationPreprocessor().fit(list(box_demos()))


def test_the_trials_are_warped_onto_the_medoid(fitted: DemonstrationPreprocessor) -> None:
    pre = fitted
    n_m = len(pre.trials_[pre.medoid_])
    assert pre.aligned_.shape == (2, n_m, 15)
    np.testing.assert_allclose(pre.aligned_[pre.medoid_], pre.trials_[pre.medoid_])
    # the medoid minimises the sum of squared DTW distances (thesis text: "minimum")
    assert pre.medoid_ == dtw.medoid_from_distances(pre.distances_)
    np.testing.assert_allclose(pre.distances_, pre.distances_.T)
    # every warped trial keeps unit quaternions and grasp states in {-1, 0, 1}
    norms = np.linalg.norm(pre.aligned_[:, :, QUATERNION], axis=2)
    np.testing.assert_allclose(norms, 1.0)
    assert set(np.unique(pre.aligned_[:, :, GRASP])) <= {-1.0, 0.0, 1.0}


def test_the_wrench_is_filtered_and_averaged(fitted: DemonstrationPreprocessor) -> None:
    pre = fitted
    raw = box_demos()[1]
    kept = raw[pre.kept_indices_[1]]
    wrench = slice(FORCE.start, TORQUE.stop)
    np.testing.assert_allclose(pre.trials_[1][:, wrench], butter_lowpass(kept[:, wrench], 1.0))
    np.testing.assert_allclose(pre.force_mean_, pre.aligned_[:, :, FORCE].mean(axis=0))
    np.testing.assert_allclose(pre.torque_mean_, pre.aligned_[:, :, TORQUE].mean(axis=0))
    assert pre.wrench_mean_.shape == (pre.n_samples_, 6)


def test_medoid_indices_are_monotone(fitted: DemonstrationPreprocessor) -> None:
    pre = fitted
    mapped = [pre.to_medoid_index(1, j) for j in range(len(pre.trials_[1]))]
    assert mapped[0] == 0 and mapped[-1] <= pre.n_samples_ - 1
    assert all(a <= b for a, b in itertools.pairwise(mapped))
    with pytest.raises(ValueError, match="out of range"):
        pre.to_medoid_index(1, len(pre.trials_[1]))
    with pytest.raises(ValueError, match="trial 2 out of range"):
        pre.to_medoid_index(2, 0)


def test_the_medoid_of_three_trials_is_the_middle_one() -> None:
    # three speeds of one task: the middle one is closest to both others
    demos = [demonstration(LAYOUT_A, speed=s, seed=3, noise=0.0) for s in (0.8, 1.0, 1.25)]
    pre = DemonstrationPreprocessor().fit(demos)
    assert pre.medoid_ == 1


def test_demonstration_objects_are_accepted() -> None:
    a, b = box_demos()
    from_arrays = DemonstrationPreprocessor().fit([a, b])
    demos = [Demonstration(a, name="A"), Demonstration(b, name="B")]
    from_demos = DemonstrationPreprocessor().fit(demos)
    np.testing.assert_allclose(from_demos.aligned_, from_arrays.aligned_)
    with pytest.raises(ValueError, match=r"trial 1 \('B'\) is sampled at 100 Hz"):
        DemonstrationPreprocessor().fit([demos[0], Demonstration(b, name="B", sample_rate=100)])


def test_trials_of_other_layouts_align_on_their_contacts() -> None:
    """DTW on velocity and wrench lines up the touches although the places differ."""
    a = demonstration(LAYOUT_A, seed=4)
    b = demonstration(LAYOUT_B, speed=1.3, seed=5)
    pre = DemonstrationPreprocessor().fit([a, b])
    f = np.linalg.norm(pre.aligned_[:, :, FORCE], axis=2)
    touching = f > 5.0
    # where one warped trial touches, so does the other (up to the filter's smear)
    overlap = (touching[0] & touching[1]).sum() / max(touching[0].sum(), touching[1].sum())
    assert overlap > 0.8


def test_an_array_of_equal_length_trials_is_a_set() -> None:
    a = demonstration(LAYOUT_A, seed=6)
    b = demonstration(LAYOUT_A, seed=7)
    pre = DemonstrationPreprocessor().fit(np.stack([a, b]))
    assert pre.n_trials_ == 2


def test_trial_spans_map_medoid_segments_back(fitted: DemonstrationPreprocessor) -> None:
    pre = fitted
    n = pre.n_samples_
    assert pre.trial_span(1, 0, n) == (0, len(pre.trials_[1]))
    assert pre.trial_span(pre.medoid_, 10, 20) == (10, 20)
    a, b = pre.trial_span(1, 100, 200)
    assert a < b
    assert pre.to_medoid_index(1, a) <= 100 and pre.to_medoid_index(1, b - 1) < 200
    assert pre.to_medoid_index(1, b) >= 200
    with pytest.raises(ValueError, match="span"):
        pre.trial_span(1, 5, 5)
