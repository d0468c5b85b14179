"""Low-pass filtering and resampling of demonstration time series (learning/signal.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal as sps

from fof_framework.demo.model import QUATERNION
from fof_framework.learning.signal import butter_lowpass, resample, resample_time

RATE = 50.0


def _sine(freq: float, seconds: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(round(seconds * RATE)) / RATE
    return t, np.sin(2 * np.pi * freq * t)


def _amplitude(x: np.ndarray) -> float:
    core = x[len(x) // 4 : -len(x) // 4]  # away from the edges
    return float(np.sqrt(2.0 * np.mean(core**2)))


def _random_quaternions(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


# -- butter_lowpass ------------------------------------------------------------------------


def test_lowpass_keeps_a_constant_and_slow_signals() -> None:
    const = np.full(200, 3.5)
    np.testing.assert_allclose(butter_lowpass(const, 1.0, RATE), const, atol=1e-12)
    _, slow = _sine(0.05, 60.0)
    # forward-backward 1st order: |H(f)|² = 1 / (1 + (f / fc)²)
    assert _amplitude(butter_lowpass(slow, 1.0, RATE)) == pytest.approx(1 / (1 + 0.05**2), abs=0.01)


def test_lowpass_attenuates_high_frequencies_as_the_squared_butterworth_response() -> None:
    _, fast = _sine(10.0)
    out = butter_lowpass(fast, 1.0, RATE)
    # the digital (bilinear) response at 10 Hz is a bit below the analogue 1/(1+100)
    b, a = sps.butter(1, 1.0, fs=RATE)
    _, h = sps.freqz(b, a, worN=[10.0], fs=RATE)
    assert _amplitude(out) == pytest.approx(abs(h[0]) ** 2, rel=0.05)
    assert _amplitude(out) < 0.011


def test_lowpass_is_zero_phase_at_the_cutoff() -> None:
    t, x = _sine(1.0)
    out = butter_lowpass(x, 1.0, RATE)
    assert _amplitude(out) == pytest.approx(0.5, abs=0.01)  # −6 dB: the response squared
    core = slice(len(t) // 4, -len(t) // 4)
    lags = np.arange(-10, 11)
    corr = [np.dot(np.roll(out, lag)[core], x[core]) for lag in lags]
    assert lags[int(np.argmax(corr))] == 0


def test_lowpass_equals_scipy_filtfilt_of_the_same_design() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=(300, 2))
    b, a = sps.butter(2, 2.0, fs=RATE)
    expected = sps.filtfilt(b, a, x, axis=0)
    np.testing.assert_allclose(butter_lowpass(x, 2.0, RATE, order=2), expected, atol=1e-9)


def test_lowpass_filters_only_the_requested_columns_and_copies() -> None:
    rng = np.random.default_rng(2)
    data = rng.normal(size=(100, 15))
    before = data.copy()
    out = butter_lowpass(data, 1.0, RATE, columns=slice(7, 13))
    np.testing.assert_array_equal(data, before)  # input untouched
    np.testing.assert_array_equal(out[:, :7], data[:, :7])
    np.testing.assert_array_equal(out[:, 13:], data[:, 13:])
    assert np.std(out[:, 7:13]) < 0.5 * np.std(data[:, 7:13])
    by_index = butter_lowpass(data, 1.0, RATE, columns=[7, 8, 9, 10, 11, 12])
    np.testing.assert_array_equal(by_index, out)


def test_lowpass_handles_short_series() -> None:
    out = butter_lowpass([1.0, 2.0, 4.0], 1.0, RATE)
    assert out.shape == (3,) and np.all(np.isfinite(out))
    assert butter_lowpass([[1.0], [2.0]], 1.0, RATE).shape == (2, 1)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"cutoff_hz": 25.0}, "Nyquist"),
        ({"cutoff_hz": 0.0}, "cutoff_hz"),
        ({"cutoff_hz": 1.0, "order": 0}, "order"),
        ({"cutoff_hz": 1.0, "sample_rate": -1.0}, "sample_rate"),
    ],
)
def test_lowpass_rejects_bad_parameters(kwargs: dict, message: str) -> None:
    kwargs = {"sample_rate": RATE, **kwargs}
    with pytest.raises(ValueError, match=message):
        butter_lowpass(np.zeros(20), **kwargs)


def test_lowpass_rejects_bad_data() -> None:
    with pytest.raises(ValueError, match="NaN"):
        butter_lowpass([0.0, np.nan, 1.0], 1.0, RATE)
    with pytest.raises(ValueError, match="at least 2"):
        butter_lowpass([1.0], 1.0, RATE)
    with pytest.raises(ValueError, match="1-D"):
        butter_lowpass(np.zeros((3, 3, 3)), 1.0, RATE)
    with pytest.raises(ValueError, match="2-D"):
        butter_lowpass(np.zeros(10), 1.0, RATE, columns=slice(0, 1))
    with pytest.raises(ValueError, match="out of range"):
        butter_lowpass(np.zeros((10, 3)), 1.0, RATE, columns=[5])


# -- resample ------------------------------------------------------------------------------


def test_resample_keeps_the_ends_and_is_exact_for_linear_data() -> None:
    x = np.column_stack([np.linspace(0, 1, 7), np.linspace(5, -1, 7)])
    out = resample(x, 25)
    assert out.shape == (25, 2)
    np.testing.assert_allclose(out[[0, -1]], x[[0, -1]])
    np.testing.assert_allclose(
        out, np.column_stack([np.linspace(0, 1, 25), np.linspace(5, -1, 25)])
    )
    np.testing.assert_array_equal(resample(x, 7), x)
    assert resample(np.arange(5.0), 3).tolist() == [0.0, 2.0, 4.0]


@settings(max_examples=50, deadline=None)
@given(
    m=st.integers(2, 40),
    n=st.integers(2, 80),
    slope=st.floats(-10, 10),
    offset=st.floats(-10, 10),
)
def test_resample_of_a_line_is_the_line(m: int, n: int, slope: float, offset: float) -> None:
    x = offset + slope * np.linspace(0.0, 1.0, m)
    np.testing.assert_allclose(resample(x, n), offset + slope * np.linspace(0.0, 1.0, n), atol=1e-9)


def test_resample_quaternions_are_unit_and_hit_the_input_samples() -> None:
    rng = np.random.default_rng(3)
    data = rng.normal(size=(11, 15))
    q = _random_quaternions(11)
    q[1:] = q[0] + 0.05 * np.cumsum(rng.normal(size=(10, 4)), axis=0)  # a smooth-ish path
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[5:] *= -1.0  # a sign flip in the input
    data[:, QUATERNION] = q
    out = resample(data, 21, quaternion=QUATERNION)  # every other sample is an input one
    np.testing.assert_allclose(np.linalg.norm(out[:, QUATERNION], axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(out[::2], data, atol=1e-12)
    # the midpoint between samples 4 and 5 (opposite signs) is a proper average rotation
    mid = out[9, QUATERNION]
    assert abs(mid @ q[4]) > 0.9 and abs(mid @ q[5]) > 0.9


def test_resample_rejects_bad_arguments() -> None:
    with pytest.raises(ValueError, match="n must be"):
        resample(np.zeros((4, 2)), 1)
    with pytest.raises(ValueError, match="4 columns"):
        resample(np.ones((4, 15)), 8, quaternion=slice(3, 6))
    with pytest.raises(ValueError, match="2-D"):
        resample(np.ones(4), 8, quaternion=slice(0, 4))
    with pytest.raises(ValueError, match="zero quaternion"):
        resample(np.zeros((4, 15)), 8, quaternion=QUATERNION)


# -- resample_time -------------------------------------------------------------------------


def test_resample_time_brings_100_hz_to_50_hz() -> None:
    t = np.arange(201) / 100.0
    data = np.zeros((201, 15))
    data[:, 0] = np.sin(t)
    angle = 0.5 * t
    data[:, 3] = np.sin(angle / 2)  # rotation about x
    data[:, 6] = np.cos(angle / 2)
    new_t = np.arange(101) / 50.0
    out = resample_time(data, t, new_t, quaternion=QUATERNION)
    np.testing.assert_allclose(out, data[::2], atol=1e-12)
    between = resample_time(data, t, [0.005], quaternion=QUATERNION)[0]
    assert between[0] == pytest.approx(np.sin(0.005), abs=1e-6)
    assert np.linalg.norm(between[QUATERNION]) == pytest.approx(1.0)


def test_resample_time_rejects_extrapolation_and_bad_times() -> None:
    x = np.arange(5.0)
    t = np.arange(5.0)
    with pytest.raises(ValueError, match="extrapolate"):
        resample_time(x, t, [4.5])
    with pytest.raises(ValueError, match="strictly increasing"):
        resample_time(x, [0, 1, 1, 2, 3], [1.0])
    with pytest.raises(ValueError, match="shape"):
        resample_time(x, t[:4], [1.0])
    with pytest.raises(ValueError, match="finite"):
        resample_time(x, t, [np.nan])
