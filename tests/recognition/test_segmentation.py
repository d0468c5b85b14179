"""Contact segmentation (thesis Sec. 4.2.2, Algorithm 4): batch, streaming, low-pass."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from fof_framework.constants import SAMPLE_WIDTH
from fof_framework.demo.model import FORCE, TORQUE, Demonstration
from fof_framework.recognition import (
    ContactSegment,
    ContactSegmenter,
    StreamingSegmenter,
    gap_samples,
    segment_norms,
)

RATE = 50.0


def demo_from(force: np.ndarray, torque: np.ndarray | None = None) -> np.ndarray:
    """(N, 15) data whose wrench norms are ``force`` / ``torque`` (along x)."""
    n = len(force)
    data = np.zeros((n, SAMPLE_WIDTH))
    data[:, 6] = 1.0
    data[:, 13] = 1.0
    data[:, 14] = -1.0
    data[:, FORCE.start] = force
    if torque is not None:
        data[:, TORQUE.start + 2] = torque
    return data


def pattern(*runs: tuple[int, int]) -> np.ndarray:
    """Force trace from (on, length) runs: 10 N while on, 0 N otherwise."""
    return np.concatenate([np.full(length, 10.0 if on else 0.0) for on, length in runs])


def reference(
    force: np.ndarray, torque: np.ndarray, df: float, dt: float, gap: int, min_samples: int = 1
) -> list[ContactSegment]:
    """Algorithm 4 literally (state machine; before sample 0 counts as below) + merging."""
    raw: list[list[int]] = []
    in_contact = False
    for i, (f, t) in enumerate(zip(force, torque, strict=True)):
        if not in_contact and (f > df or t > dt):
            raw.append([i, -1])
            in_contact = True
        elif in_contact and f <= df and t <= dt:
            raw[-1][1] = i
            in_contact = False
    if in_contact:
        raw[-1][1] = len(force)
    merged: list[list[int]] = []
    for seg in raw:
        if merged and seg[0] - merged[-1][1] < gap:
            merged[-1][1] = seg[1]
        else:
            merged.append(seg)
    return [ContactSegment(s, e) for s, e in merged if e - s >= min_samples]


def streamed(segmenter: ContactSegmenter, data: np.ndarray) -> list[ContactSegment]:
    stream = segmenter.stream()
    out: list[ContactSegment] = []
    for row in data:
        out.extend(stream.push(row))
    out.extend(stream.finish())
    return out


# -- ContactSegment -------------------------------------------------------------------------


def test_contact_segment_helpers() -> None:
    seg = ContactSegment(10, 35)
    assert len(seg) == 25
    assert seg.slice == slice(10, 35)
    assert seg.duration(50.0) == pytest.approx(0.5)
    assert seg.duration() == pytest.approx(0.5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        seg.start = 3  # type: ignore[misc]
    with pytest.raises(ValueError, match="start < end"):
        ContactSegment(5, 5)
    with pytest.raises(ValueError, match="start < end"):
        ContactSegment(-1, 5)


def test_gap_samples() -> None:
    assert gap_samples(0.25, 50.0) == 13  # 12 samples = 240 ms merge, 13 = 260 ms kept
    assert gap_samples(0.2, 50.0) == 10  # exactly 200 ms is not shorter than min_gap
    assert gap_samples(0.0, 50.0) == 1
    with pytest.raises(ValueError, match="min_gap"):
        gap_samples(-0.1, 50.0)
    with pytest.raises(ValueError, match="sample_rate"):
        gap_samples(0.25, 0.0)


# -- batch ----------------------------------------------------------------------------------


def test_single_force_pulse() -> None:
    data = demo_from(pattern((0, 20), (1, 30), (0, 20)))
    assert ContactSegmenter().segment(data) == [ContactSegment(20, 50)]


def test_threshold_comparison_is_strict() -> None:
    force = np.array([0.0, 5.0, 5.0, 0.0, 5.0 + 1e-9, 5.0 + 1e-9, 0.0])
    segs = ContactSegmenter(min_gap=0.0).segment(demo_from(force))
    assert segs == [ContactSegment(4, 6)]
    torque = np.array([0.0, 2.0, 2.0 + 1e-9, 0.0])
    segs = ContactSegmenter(min_gap=0.0).segment(demo_from(np.zeros(4), torque))
    assert segs == [ContactSegment(2, 3)]


def test_force_or_torque_starts_both_below_ends() -> None:
    # Force 10..30 on, torque 25..45 on: contact spans the union (Algorithm 4, Fig. 4.14).
    n = 60
    force = np.zeros(n)
    force[10:30] = 8.0
    torque = np.zeros(n)
    torque[25:45] = 3.0
    segs = ContactSegmenter(min_gap=0.0).segment(demo_from(force, torque))
    assert segs == [ContactSegment(10, 45)]
    # Torque alone triggers contact.
    segs = ContactSegmenter(min_gap=0.0).segment(demo_from(np.zeros(n), torque))
    assert segs == [ContactSegment(25, 45)]


def test_force_norm_uses_all_components() -> None:
    data = demo_from(np.zeros(5))
    data[2, FORCE] = [3.0, 3.0, 3.0]  # ‖f‖ ≈ 5.196 > 5 although each component is 3
    assert ContactSegmenter(min_gap=0.0).segment(data) == [ContactSegment(2, 3)]


def test_contact_at_start_and_open_at_end_are_emitted() -> None:
    data = demo_from(pattern((1, 15), (0, 30), (1, 15)))
    seg = ContactSegmenter()
    expected = [ContactSegment(0, 15), ContactSegment(45, 60)]
    assert seg.segment(data) == expected
    assert streamed(seg, data) == expected


def test_short_gaps_merge_long_gaps_split() -> None:
    seg = ContactSegmenter(min_gap=0.2)  # 10 samples
    merged = demo_from(pattern((0, 5), (1, 10), (0, 9), (1, 10), (0, 5)))
    assert seg.segment(merged) == [ContactSegment(5, 34)]
    split = demo_from(pattern((0, 5), (1, 10), (0, 10), (1, 10), (0, 5)))
    assert seg.segment(split) == [ContactSegment(5, 15), ContactSegment(25, 35)]


def test_chains_of_short_gaps_merge_into_one_segment() -> None:
    runs = [(0, 3)] + [(1, 4), (0, 5)] * 6 + [(1, 4), (0, 20)]
    assert ContactSegmenter(min_gap=0.2).segment(demo_from(pattern(*runs))) == [
        ContactSegment(3, 3 + 7 * 4 + 6 * 5)
    ]


def test_leading_and_trailing_gaps_are_never_merged() -> None:
    data = demo_from(pattern((0, 2), (1, 10), (0, 2)))
    assert ContactSegmenter(min_gap=1.0).segment(data) == [ContactSegment(2, 12)]


def test_no_contact_and_empty_data() -> None:
    seg = ContactSegmenter()
    assert seg.segment(demo_from(np.zeros(50))) == []
    assert seg.segment(np.zeros((0, SAMPLE_WIDTH))) == []
    assert streamed(seg, np.zeros((0, SAMPLE_WIDTH))) == []


def test_min_samples_drops_short_contacts() -> None:
    data = demo_from(pattern((0, 5), (1, 1), (0, 20), (1, 6), (0, 20), (1, 2)))
    seg = ContactSegmenter(min_samples=3)
    assert seg.segment(data) == [ContactSegment(26, 32)]
    assert streamed(seg, data) == [ContactSegment(26, 32)]
    with pytest.raises(ValueError, match="min_samples"):
        ContactSegmenter(min_samples=0).segment(data)


def test_segment_norms_matches_segment() -> None:
    rng = np.random.default_rng(3)
    data = demo_from(rng.uniform(0, 10, 300), rng.uniform(0, 4, 300))
    seg = ContactSegmenter()
    f, t = seg.norms(data)
    assert segment_norms(f, t) == seg.segment(data)
    assert seg.segment(data)  # the random data does contain contacts
    with pytest.raises(ValueError, match="torque_norm has"):
        segment_norms(f, t[:-1])
    with pytest.raises(ValueError, match="1-D"):
        segment_norms(f[:, None], t)
    bad = f.copy()
    bad[7] = np.nan
    with pytest.raises(ValueError, match="sample 7"):
        segment_norms(bad, t)


def test_accepts_demonstration() -> None:
    data = demo_from(pattern((0, 20), (1, 30), (0, 20)))
    demo = Demonstration(data)
    assert ContactSegmenter().segment(demo) == [ContactSegment(20, 50)]
    with pytest.raises(ValueError, match="100 Hz"):
        ContactSegmenter(sample_rate=100.0).segment(demo)


def test_batch_validation() -> None:
    seg = ContactSegmenter()
    with pytest.raises(ValueError, match=r"shape \(N, 15\)"):
        seg.segment(np.zeros((10, 6)))
    with pytest.raises(ValueError, match=r"shape \(N, 15\)"):
        seg.segment(np.zeros(15))
    data = demo_from(np.zeros(10))
    data[4, FORCE.start + 1] = np.nan
    with pytest.raises(ValueError, match="sample 4 column f_y"):
        seg.segment(data)


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"lowpass_cutoff": 25.0}, r"lowpass_cutoff must lie in \(0, 25\) Hz"),
        ({"lowpass_cutoff": 0.0}, "lowpass_cutoff"),
        ({"lowpass_cutoff": 1.0, "lowpass_order": 0}, "lowpass_order"),
        ({"force_threshold": float("nan")}, "force_threshold"),
        ({"torque_threshold": -1.0}, "torque_threshold"),
        ({"min_gap": -1.0}, "min_gap"),
        ({"sample_rate": 0.0}, "sample_rate"),
        ({"min_samples": 1.5}, "min_samples"),
        ({"force_columns": (7, 8, 9), "torque_columns": (9, 10)}, "distinct columns"),
        ({"force_columns": (-1,)}, "force_columns"),
    ],
)
def test_parameter_validation(params: dict, message: str) -> None:
    # scikit-learn convention: __init__ only stores, every method that runs validates.
    seg = ContactSegmenter(**params)
    stored = seg.get_params()
    assert all(stored[k] is v for k, v in params.items())  # stored unchanged
    data = demo_from(np.zeros(10))
    for method in (seg.segment, seg.fit, seg.predict, seg.contact_mask):
        with pytest.raises(ValueError, match=message):
            method(data)
    with pytest.raises(ValueError, match=message):
        seg.stream()


# -- streaming ------------------------------------------------------------------------------


def test_streaming_emits_when_gap_reaches_min_gap() -> None:
    seg = ContactSegmenter(min_gap=0.2)  # 10 samples
    data = demo_from(pattern((0, 5), (1, 10), (0, 30)))
    stream = StreamingSegmenter(seg)
    emitted_at = []
    for i, row in enumerate(data):
        out = stream.push(row)
        if out:
            emitted_at.append((i, out))
    # Contact ends at 15 (first NC sample); the 10th NC sample is index 24.
    assert emitted_at == [(24, [ContactSegment(5, 15)])]
    assert stream.finish() == []


def test_streaming_open_contact_closed_by_finish_and_reset() -> None:
    stream = ContactSegmenter().stream()
    for row in demo_from(pattern((0, 3), (1, 7))):
        assert stream.push(row) == []
    assert stream.in_contact
    assert stream.samples_seen == 10
    assert stream.finish() == [ContactSegment(3, 10)]
    assert stream.samples_seen == 0  # finish resets: the next demonstration starts at 0
    out = [s for row in demo_from(pattern((1, 4), (0, 20))) for s in stream.push(row)]
    assert out == [ContactSegment(0, 4)]
    assert stream.finish() == []


def test_streaming_pending_gap_shorter_than_min_gap_at_end() -> None:
    data = demo_from(pattern((1, 10), (0, 3)))
    stream = ContactSegmenter().stream()
    assert [s for row in data for s in stream.push(row)] == []
    assert stream.finish() == [ContactSegment(0, 10)]


def test_streaming_accepts_lists_and_validates() -> None:
    stream = StreamingSegmenter()
    row = demo_from(np.array([10.0]))[0].tolist()
    assert stream.push(row) == []
    assert stream.push(tuple(row)) == []
    with pytest.raises(ValueError, match="expected 15"):
        stream.push(row[:13])
    bad = list(row)
    bad[8] = float("nan")
    with pytest.raises(ValueError, match="sample 2 column f_y"):
        stream.push(bad)
    bad[8] = float("inf")
    with pytest.raises(ValueError, match="finite"):
        stream.push(bad)
    with pytest.raises(ValueError, match="not numeric"):
        stream.push(["x"] * 15)  # type: ignore[list-item]
    assert stream.samples_seen == 2  # rejected samples leave the state unchanged
    assert stream.finish() == [ContactSegment(0, 2)]


def test_run_equals_push_loop() -> None:
    data = demo_from(pattern((0, 3), (1, 7), (0, 40), (1, 2)))
    seg = ContactSegmenter()
    assert seg.stream().run(data) == streamed(seg, data) == seg.segment(data)


# -- low-pass -------------------------------------------------------------------------------


def test_lowpass_is_causal_butterworth_with_steady_state_start() -> None:
    seg = ContactSegmenter(lowpass_cutoff=1.0)
    rng = np.random.default_rng(0)
    wrench = rng.normal(size=(200, 6)) + 3.0
    b, a = signal.butter(1, 1.0, fs=RATE)
    expected, _ = signal.lfilter(
        b, a, wrench, axis=0, zi=signal.lfilter_zi(b, a)[:, None] * wrench[0]
    )
    np.testing.assert_allclose(seg.filter_wrench(wrench), expected, rtol=0, atol=1e-12)
    # A constant wrench stays constant (no ramp up from zero at the start).
    const = np.full((50, 6), 7.0)
    np.testing.assert_allclose(seg.filter_wrench(const), const, rtol=1e-12)
    assert seg.segment(demo_from(np.full(50, 7.0))) == [ContactSegment(0, 50)]
    # Off: unchanged copy.
    off = ContactSegmenter()
    out = off.filter_wrench(wrench)
    np.testing.assert_array_equal(out, wrench)
    assert out is not wrench


def test_lowpass_delays_and_suppresses_spikes() -> None:
    step = demo_from(pattern((0, 50), (1, 150)))
    plain = ContactSegmenter().segment(step)
    filtered = ContactSegmenter(lowpass_cutoff=1.0).segment(step)
    assert plain == [ContactSegment(50, 200)]
    # 1st-order 1 Hz: 10 N step crosses 5 N after ≈ ln 2 / (2π · 1 Hz) ≈ 0.11 s ≈ 6 samples.
    assert len(filtered) == 1 and 53 <= filtered[0].start <= 58
    spike = demo_from(pattern((0, 50), (1, 1), (0, 50)))
    assert ContactSegmenter().segment(spike) == [ContactSegment(50, 51)]
    assert ContactSegmenter(lowpass_cutoff=1.0).segment(spike) == []


# -- batch == streaming == Algorithm 4 --------------------------------------------------------

runs_strategy = st.lists(st.tuples(st.integers(0, 3), st.integers(1, 30)), min_size=1, max_size=25)


def _trace(runs: list[tuple[int, int]], level_on: float, level_off: float) -> np.ndarray:
    return np.concatenate([np.full(n, level_on if on else level_off) for on, n in runs])


@settings(max_examples=300, deadline=None)
@given(
    runs=runs_strategy,
    gap=st.integers(0, 20),
    min_samples=st.integers(1, 4),
    at_threshold=st.booleans(),
)
def test_batch_equals_streaming_equals_algorithm4(
    runs: list[tuple[int, int]], gap: int, min_samples: int, at_threshold: bool
) -> None:
    # State 0: nothing; 1: force only; 2: torque only; 3: both. Off samples may sit exactly
    # on the thresholds to exercise the strict comparison.
    force = _trace([(s in (1, 3), n) for s, n in runs], 6.0, 5.0 if at_threshold else 1.0)
    torque = _trace([(s in (2, 3), n) for s, n in runs], 2.5, 2.0 if at_threshold else 0.5)
    data = demo_from(force, torque)
    seg = ContactSegmenter(min_gap=gap / RATE, min_samples=min_samples)
    assert seg.min_gap_samples == max(gap, 1)
    batch = seg.segment(data)
    assert batch == reference(force, torque, 5.0, 2.0, max(gap, 1), min_samples)
    assert streamed(seg, data) == batch
    for a, b in itertools.pairwise(batch):
        assert b.start - a.end >= seg.min_gap_samples


@settings(max_examples=100, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(0, 400),
    cutoff=st.sampled_from([None, 1.0, 5.0]),
    order=st.integers(1, 3),
    gap=st.sampled_from([0.0, 0.1, 0.25, 0.5]),
)
def test_batch_equals_streaming_on_noisy_wrench(
    seed: int, n: int, cutoff: float | None, order: int, gap: float
) -> None:
    rng = np.random.default_rng(seed)
    data = demo_from(np.zeros(n))
    levels = rng.choice([0.0, 8.0], size=(n // 10 + 1, 1)).repeat(10, axis=0)[:n]
    data[:, FORCE] = rng.normal(size=(n, 3)) * 2.0 + levels * rng.normal(size=(1, 3))
    data[:, TORQUE] = rng.normal(size=(n, 3)) * 1.2
    seg = ContactSegmenter(lowpass_cutoff=cutoff, lowpass_order=order, min_gap=gap)
    batch = seg.segment(data)
    f, t = seg.norms(data)
    assert batch == reference(f, t, 5.0, 2.0, seg.min_gap_samples)
    assert streamed(seg, data) == batch
    assert seg.stream().run(data.tolist()) == batch
