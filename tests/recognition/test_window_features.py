"""Sliding-window features and classifier of the sequence recognition (thesis Sec. 5.2.3,
Table 5.1, Algorithm 2)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.exceptions import NotFittedError

from fof_framework.demo import Demonstration
from fof_framework.recognition.sequence import (
    ADDED_FEATURES,
    CLASSIFIED_SKILLS,
    WINDOW_C,
    WINDOW_FEATURE_NAMES,
    WINDOW_GAMMA,
    WindowRecognizer,
    label_runs,
    segment_features,
    signal_norms,
    training_windows,
    window_features,
)

from .test_feature_invariance import _rigid as rigid
from .test_features import line, random_segment, segment

RATE = 50.0
ID = {name: i for i, name in enumerate(WINDOW_FEATURE_NAMES)}


def _reference(seg: np.ndarray, width: int) -> np.ndarray:
    """The features window by window, written out plainly (numpy per window)."""
    norms = signal_norms(seg)
    dt = 1.0 / RATE
    v = np.gradient(seg[:, 0:3], dt, axis=0)
    # ȯ like signal_norms: only its norm is needed for the statistics; the powers use the
    # vectors, recomputed here from the central differences of the orientation steps
    from fof_framework.recognition.features import angular_steps

    steps = angular_steps(seg[:, 3:7])
    w = np.empty((len(seg), 3))
    w[1:-1] = (steps[:-1] + steps[1:]) / (2 * dt)
    w[0], w[-1] = steps[0] / dt, steps[-1] / dt
    rows = []
    for k in range(len(seg) - width + 1):
        sl = slice(k, k + width)
        stats = []
        for col in range(4):
            x = norms[sl, col]
            stats += [x.std(), x.sum(), x.max(), np.median(x), x.min(), x.var(), x.mean()]
        f, tau, p = seg[sl, 7:10], seg[sl, 10:13], seg[sl, 0:3]
        fn = np.linalg.norm(f, axis=1)
        peak = int(np.argmax(fn))
        to_max = (fn[peak] - fn[0]) / (peak * dt) if peak > 0 else 0.0
        fall = width - 1 - peak
        from_max = (fn[-1] - fn[peak]) / (fall * dt) if fall > 0 else 0.0
        design = np.column_stack([tau, np.ones(width)])
        coef, *_ = np.linalg.lstsq(design, f, rcond=None)
        ss_res = ((f - design @ coef) ** 2).sum()
        ss_tot = ((f - f.mean(axis=0)) ** 2).sum()
        r2 = 0.0 if ss_tot <= 1e-12 * (f**2).sum() else min(1.0, max(0.0, 1 - ss_res / ss_tot))
        added = [
            np.einsum("ij,ij->", f, v[sl]) / width,
            np.einsum("ij,ij->", tau, w[sl]) / width,
            to_max,
            from_max,
            width / RATE,
            np.linalg.norm(p[-1] - p[0]),
            r2,
        ]
        rows.append(stats + added)
    return np.array(rows)


def test_names_and_shape():
    assert len(WINDOW_FEATURE_NAMES) == 35 == len(set(WINDOW_FEATURE_NAMES))
    assert WINDOW_FEATURE_NAMES[:7] == tuple(
        f"speed_p_{s}" for s in ("std", "sum", "max", "median", "min", "variance", "mean")
    )
    assert WINDOW_FEATURE_NAMES[-7:] == ADDED_FEATURES
    seg = random_segment(np.random.default_rng(0), 60)
    assert window_features(seg).shape == (60 - 20 + 1, 35)  # W = 0.4 s at 50 Hz
    assert window_features(seg, window=5).shape == (56, 35)


@pytest.mark.parametrize("width", [3, 7, 20])
def test_vectorised_windows_equal_the_plain_computation(width):
    seg = random_segment(np.random.default_rng(width), 70)
    np.testing.assert_allclose(
        window_features(seg, window=width), _reference(seg, width), rtol=1e-7, atol=1e-9
    )


def test_signal_norms_of_a_turn_and_a_slide():
    n = 40
    t = np.arange(n) / RATE
    q = np.column_stack([np.zeros(n), np.zeros(n), np.sin(0.75 * t), np.cos(0.75 * t)])
    p = line(n, 0.05, [0.0, 1.0, 0.0])
    norms = signal_norms(segment(p, q, f=np.tile([0.0, 3.0, 4.0], (n, 1))))
    np.testing.assert_allclose(norms[:, 0], 0.05 / ((n - 1) / RATE))  # ‖ṗ‖, m/s
    np.testing.assert_allclose(norms[:, 1], 1.5)  # ‖ȯ‖: the angle is 2 × 0.75 t
    np.testing.assert_allclose(norms[:, 2], 5.0)
    np.testing.assert_allclose(norms[:, 3], 0.0)


def test_a_constant_press_and_a_force_ramp():
    n = 30
    still = segment(np.tile([0.1, 0.2, 0.3], (n, 1)), f=np.tile([0.0, 0.0, -10.0], (n, 1)))
    z = segment_features(still)
    assert z[ID["force_mean"]] == pytest.approx(10.0)
    assert z[ID["force_std"]] == pytest.approx(0.0, abs=1e-12)
    assert z[ID["force_sum"]] == pytest.approx(10.0 * n)
    assert z[ID["speed_p_max"]] == 0.0 and z[ID["mean_power_p"]] == 0.0
    assert z[ID["slope_to_max_f"]] == 0.0 and z[ID["slope_from_max_f"]] == 0.0
    assert z[ID["duration"]] == pytest.approx(n / RATE) and z[ID["r2_tau_f"]] == 0.0
    ramp = still.copy()
    ramp[:, 9] = -np.linspace(0.0, 12.0, n)  # 12 N in (n − 1) / 50 s, peak at the end
    z = segment_features(ramp)
    assert z[ID["slope_to_max_f"]] == pytest.approx(12.0 / ((n - 1) / RATE))
    assert z[ID["slope_from_max_f"]] == 0.0


def test_distance_and_power_of_a_slide():
    n = 41
    p = line(n, 0.08, [1.0, 0.0, 0.0])
    f = np.tile([-3.0, 0.0, -10.0], (n, 1))  # friction against +x and the press
    z = segment_features(segment(p, f=f))
    speed = 0.08 / ((n - 1) / RATE)
    assert z[ID["distance_p"]] == pytest.approx(0.08)
    assert z[ID["mean_power_p"]] == pytest.approx(-3.0 * speed)
    assert z[ID["speed_p_median"]] == pytest.approx(speed)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**16), width=st.integers(3, 25))
def test_a_rigid_transform_of_the_world_changes_nothing(seed, width):
    rng = np.random.default_rng(seed)
    seg = random_segment(rng, 40)
    moved = rigid(seg, rng)
    a, b = window_features(seg, window=width), window_features(moved, window=width)
    scale = np.maximum(np.abs(a), 1.0)
    np.testing.assert_allclose(b / scale, a / scale, rtol=0, atol=1e-6)


def test_bad_input_is_refused_with_a_reason():
    seg = random_segment(np.random.default_rng(1), 30)
    with pytest.raises(ValueError, match=r"shape \(n, 15\)"):
        window_features(seg[:, :13])
    bad = seg.copy()
    bad[4, 8] = np.nan
    with pytest.raises(
        ValueError, match=r"demonstration has a non-finite value .* sample 4 column f_y"
    ):
        window_features(bad)
    with pytest.raises(ValueError, match="at least 3 samples"):
        window_features(seg, window=2)
    with pytest.raises(ValueError, match="longer than the 30 samples"):
        window_features(seg, window=31)
    zero = seg.copy()
    zero[7, 3:7] = 0.0
    with pytest.raises(ValueError, match="zero quaternion at sample 7"):
        window_features(zero)


# -- the window classifier (Algorithm 2) --------------------------------------------------


def _task(seed: int) -> Demonstration:
    """A synthetic whole task: move, press (still, 10–20 N), move, slide (along x), move."""
    rng = np.random.default_rng(seed)
    parts, labels, pos = [], [], np.array([0.1, 0.2, 0.3])
    for label, n in (("move", 40), ("press", 50), ("move", 40), ("slide", 60), ("move", 30)):
        n += int(rng.integers(-5, 6))
        data = np.zeros((n, 15))
        data[:, 6] = 1.0
        data[:, 14] = -1.0
        step = {"move": [0.004, 0.002, 0.0], "press": [0.0, 0.0, 0.0], "slide": [0.002, 0.0, 0.0]}
        data[:, 0:3] = pos + np.cumsum(np.tile(step[label], (n, 1)), axis=0)
        pos = data[-1, 0:3]
        if label != "move":
            data[:, 9] = -rng.uniform(10.0, 20.0)
        if label == "slide":
            data[:, 7] = -0.4 * abs(data[0, 9])
        data[:, 7:13] += rng.normal(scale=0.2, size=(n, 6))
        parts.append(data)
        labels += [label] * n
    return Demonstration(np.vstack(parts), labels=labels, name=f"task{seed}")


def test_training_windows_take_whole_segments_and_their_windows():
    demo = _task(0)
    X, y = training_windows([demo], stride=5)
    assert X.shape[1] == 35 and len(X) == len(y)
    per_segment = [s for s in demo.segments if s.label in CLASSIFIED_SKILLS]
    expected = sum(1 + len(range(0, (s.end - s.start) - 20 + 1, 5)) for s in per_segment)
    assert len(y) == expected
    with pytest.raises(ValueError, match="no labelled segment"):
        training_windows([demo], labels=("contour",))
    with pytest.raises(ValueError, match="stride"):
        training_windows([demo], stride=0)


def test_the_window_classifier_segments_a_new_task():
    X, y = training_windows([_task(s) for s in range(4)])
    model = WindowRecognizer().fit(X, y)
    assert (model.C, model.gamma) == (WINDOW_C, WINDOW_GAMMA) == (100.0, 0.01)
    demo = _task(11)
    predicted = model.predict_samples(demo.data)
    assert predicted.shape == (len(demo),)
    truth = np.array(demo.labels, dtype=object)
    # the window centred on t still holds up to W / 2 samples of a neighbouring skill
    # near each boundary; away from them the labels are right; over-segmentation like
    # this is what the combined recognition of Sec. 5.2.4 is for
    settled = np.zeros(len(demo), dtype=bool)
    for seg in demo.segments:
        settled[seg.start + 10 : seg.end - 10] = True
    assert np.mean(predicted[settled] == truth[settled]) > 0.9
    runs = label_runs(predicted)
    assert [r.label for r in runs][:1] == ["move"] and runs[-1].end == len(demo)
    assert {"press", "slide"} <= {r.label for r in runs}


def test_an_unfitted_window_classifier_says_so():
    with pytest.raises(NotFittedError, match="not fitted"):
        WindowRecognizer().predict_samples(_task(0).data)
