"""Signal conditioning of demonstration time series: low-pass filtering and resampling.

* :func:`butter_lowpass`: zero-phase Butterworth low-pass filter. The thesis filters the
  wrench of every demonstration with a 1st-order Butterworth low-pass at 1 Hz (6.2.2
  "Pre-Processing", 7.2.1).
* :func:`resample`: linear interpolation to ``n`` samples along axis 0 (thesis 3.2 and
  7.2.2: time series of different lengths are resampled to a common length before they
  are stacked into one GMM, Eq. 3.4 / 7.3). Quaternion columns are interpolated
  component-wise and re-normalised (normalised lerp, the same linear-space treatment the
  thesis gives quaternions in GMR and DTW, 7.2.3).
* :func:`resample_time`: the same, at arbitrary query times.

Arrays are numpy in, numpy out; the input is never modified. Rows are samples (50 Hz in
the framework, :data:`fof_framework.constants.SAMPLE_RATE`), columns are channels, e.g.
the 15 columns of :mod:`fof_framework.demo.model`
(``[p(3), q xyzw(4), f(3), τ(3), g, h]``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal as _sig

from ..constants import SAMPLE_RATE

__all__ = ["butter_lowpass", "resample", "resample_time"]

Columns = slice | Sequence[int] | None


def _as_series(data: ArrayLike, what: str = "data") -> NDArray[np.float64]:
    """``data`` as a float array (n,) or (n, d) with finite values and n >= 2."""
    arr = np.array(data, dtype=float)  # a copy: callers may write into it
    if arr.ndim not in (1, 2):
        raise ValueError(f"{what} must be 1-D (n,) or 2-D (n, d), got shape {arr.shape}")
    if arr.shape[0] < 2:
        raise ValueError(f"{what} needs at least 2 samples along axis 0, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} contains NaN or inf")
    return arr


def _column_indices(columns: Columns, width: int, what: str) -> NDArray[np.intp]:
    if columns is None:
        return np.arange(width)
    if isinstance(columns, slice):
        idx = np.arange(width)[columns]
    else:
        idx = np.asarray(columns, dtype=np.intp).reshape(-1)
        if np.any(idx < -width) or np.any(idx >= width):
            raise ValueError(f"{what} {list(columns)} out of range for {width} columns")
        idx = np.unique(idx % width)
    if idx.size == 0:
        raise ValueError(f"{what} {columns!r} selects no column of {width}")
    return idx


def butter_lowpass(
    data: ArrayLike,
    cutoff_hz: float,
    sample_rate: float = SAMPLE_RATE,
    order: int = 1,
    *,
    columns: Columns = None,
) -> NDArray[np.float64]:
    """Zero-phase Butterworth low-pass filter along axis 0 (thesis 6.2.2, 7.2.1).

    The filter is designed with :func:`scipy.signal.butter` (second-order sections) and
    applied forward and backward with :func:`scipy.signal.sosfiltfilt`, so it does not
    delay the signal. Note that the forward-backward pass squares the magnitude response:
    the effective order is ``2 * order`` and the gain at ``cutoff_hz`` is −6 dB (−3 dB for
    the single causal pass the thesis describes). The thesis setting is
    ``butter_lowpass(wrench, 1.0, 50.0, order=1)``.

    Short series are padded less: the default odd-extension pad length of
    :func:`~scipy.signal.sosfiltfilt` is clipped to ``n - 1`` samples.

    Args:
        data: (n,) or (n, d) samples, rows are time steps; n >= 2.
        cutoff_hz: cut-off frequency, Hz, ``0 < cutoff_hz < sample_rate / 2``.
        sample_rate: Hz (the framework's 50 Hz by default).
        order: filter order >= 1 (the thesis: 1).
        columns: only filter these columns of a 2-D ``data`` (a slice such as
            ``slice(7, 13)`` for the wrench of a 15-column sample, or indices); the others
            are returned unchanged. ``None`` filters all.

    Returns:
        The filtered copy, same shape as ``data``.

    Raises:
        ValueError: wrong shape, fewer than 2 samples, NaN/inf, a cut-off outside
            (0, Nyquist), a non-positive sample rate or order, ``columns`` on 1-D data.
    """
    arr = _as_series(data)
    if not (math.isfinite(sample_rate) and sample_rate > 0):
        raise ValueError(f"sample_rate must be a positive number of Hz, got {sample_rate!r}")
    nyquist = sample_rate / 2.0
    if not (math.isfinite(cutoff_hz) and 0.0 < cutoff_hz < nyquist):
        raise ValueError(
            f"cutoff_hz must lie in (0, {nyquist:g}) Hz (the Nyquist frequency of "
            f"{sample_rate:g} Hz), got {cutoff_hz!r}"
        )
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or order < 1:
        raise ValueError(f"order must be an integer >= 1, got {order!r}")
    if columns is not None and arr.ndim == 1:
        raise ValueError("columns needs 2-D data (n, d)")
    sos = _sig.butter(int(order), cutoff_hz, btype="low", fs=sample_rate, output="sos")
    # sosfiltfilt's default pad length (its docstring), clipped for short series.
    zeros = min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    padlen = min(3 * (2 * len(sos) + 1 - zeros), arr.shape[0] - 1)
    if arr.ndim == 1:
        return np.asarray(_sig.sosfiltfilt(sos, arr, padlen=padlen), dtype=float)
    idx = _column_indices(columns, arr.shape[1], "columns")
    arr[:, idx] = _sig.sosfiltfilt(sos, arr[:, idx], axis=0, padlen=padlen)
    return arr


def _quaternion_columns(quaternion: slice | None, width: int | None) -> NDArray[np.intp] | None:
    if quaternion is None:
        return None
    if width is None:
        raise ValueError("quaternion columns need 2-D data (n, d)")
    if not isinstance(quaternion, slice):
        raise ValueError(
            f"quaternion must be a slice of 4 columns, e.g. slice(3, 7), got {quaternion!r}"
        )
    idx = np.arange(width)[quaternion]
    if idx.size != 4:
        raise ValueError(
            f"quaternion {quaternion!r} must select 4 columns (x, y, z, w) of {width}, "
            f"selects {idx.size}"
        )
    return idx


def _interpolate(
    arr: NDArray[np.float64],
    x: NDArray[np.float64],
    xq: NDArray[np.float64],
    q_idx: NDArray[np.intp] | None,
) -> NDArray[np.float64]:
    """Rows of ``arr`` (sampled at increasing ``x``) linearly interpolated at ``xq``."""
    right = np.clip(np.searchsorted(x, xq, side="right"), 1, len(x) - 1)
    left = right - 1
    u = (xq - x[left]) / (x[right] - x[left])
    u = np.clip(u, 0.0, 1.0)
    if arr.ndim == 1:
        return (1.0 - u) * arr[left] + u * arr[right]
    uc = u[:, None]
    out = (1.0 - uc) * arr[left] + uc * arr[right]
    if q_idx is not None:
        q0 = arr[left][:, q_idx]
        q1 = arr[right][:, q_idx]
        # Interpolate towards the representative of q1 on q0's hemisphere (q and −q are
        # the same rotation); past the middle of an interval keep q1's own sign, so the
        # output equals the input at the input's samples and only flips sign where the
        # input does.
        sign = np.where(np.sum(q0 * q1, axis=1) < 0.0, -1.0, 1.0)[:, None]
        q = (1.0 - uc) * q0 + uc * (sign * q1)
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        q *= np.where(uc > 0.5, sign, 1.0)
        out[:, q_idx] = q
    return out


def resample(data: ArrayLike, n: int, *, quaternion: slice | None = None) -> NDArray[np.float64]:
    """Linear interpolation of ``data`` to ``n`` evenly spaced samples along axis 0.

    The first and last samples are kept; sample ``i`` of the result lies at the fractional
    source index ``i * (m - 1) / (n - 1)`` for ``m`` input samples (thesis 3.2, 7.2.2:
    demonstrations of different lengths are resampled to a common length N before they
    are stacked, Eq. 3.4 / 7.3).

    With ``quaternion=slice(3, 7)`` those four columns (x, y, z, w) are interpolated on
    the shorter arc (the neighbour is sign-aligned first) and re-normalised to unit
    length (normalised lerp); at the input's own sample positions they equal the input.

    Args:
        data: (m,) or (m, d) samples, m >= 2.
        n: number of output samples, >= 2.
        quaternion: the 4 quaternion columns of a 2-D ``data``, or ``None``.

    Returns:
        (n,) or (n, d) resampled copy.

    Raises:
        ValueError: wrong shape, fewer than 2 samples, NaN/inf, ``n < 2``, a quaternion
            slice that does not select 4 columns, zero quaternions.
    """
    arr = _as_series(data)
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
        raise ValueError(f"n must be an integer >= 2, got {n!r}")
    q_idx = _quaternion_columns(quaternion, arr.shape[1] if arr.ndim == 2 else None)
    _check_quaternions(arr, q_idx)
    m = arr.shape[0]
    x = np.arange(m, dtype=float)
    xq = np.linspace(0.0, m - 1.0, int(n))
    return _interpolate(arr, x, xq, q_idx)


def resample_time(
    data: ArrayLike,
    times: ArrayLike,
    new_times: ArrayLike,
    *,
    quaternion: slice | None = None,
) -> NDArray[np.float64]:
    """Linear interpolation of ``data`` sampled at ``times`` to ``new_times`` (axis 0).

    Same interpolation as :func:`resample` (quaternion columns: normalised lerp on the
    shorter arc), at arbitrary query times, e.g. ``np.arange(0, times[-1], 1 / 50)`` to
    bring a recording to the framework's 50 Hz.

    Args:
        data: (m,) or (m, d) samples, m >= 2.
        times: (m,) strictly increasing sample times, s.
        new_times: (n,) query times within ``[times[0], times[-1]]`` (any order).
        quaternion: the 4 quaternion columns of a 2-D ``data``, or ``None``.

    Returns:
        (n,) or (n, d) samples at ``new_times``.

    Raises:
        ValueError: shapes that do not match, NaN/inf, times not strictly increasing,
            query times outside the sampled span (no extrapolation).
    """
    arr = _as_series(data)
    t = np.asarray(times, dtype=float)
    tq = np.asarray(new_times, dtype=float)
    if t.shape != (arr.shape[0],):
        raise ValueError(f"times must have shape ({arr.shape[0]},), got {t.shape}")
    if tq.ndim != 1:
        raise ValueError(f"new_times must be 1-D, got shape {tq.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(tq))):
        raise ValueError("times and new_times must be finite")
    if np.any(np.diff(t) <= 0.0):
        raise ValueError("times must be strictly increasing")
    span = t[-1] - t[0]
    slack = 1e-9 * max(1.0, span)
    if tq.size and (tq.min() < t[0] - slack or tq.max() > t[-1] + slack):
        raise ValueError(
            f"new_times [{tq.min():g}, {tq.max():g}] leave the sampled span "
            f"[{t[0]:g}, {t[-1]:g}]: resample_time does not extrapolate"
        )
    q_idx = _quaternion_columns(quaternion, arr.shape[1] if arr.ndim == 2 else None)
    _check_quaternions(arr, q_idx)
    return _interpolate(arr, t, tq, q_idx)


def _check_quaternions(arr: NDArray[np.float64], q_idx: NDArray[np.intp] | None) -> None:
    if q_idx is None:
        return
    norms = np.linalg.norm(arr[:, q_idx], axis=1)
    if np.any(norms < 1e-12):
        raise ValueError(f"zero quaternion at sample {int(np.argmin(norms))}")
