"""Contact-state segmentation of a demonstration (thesis Sec. 4.2.2, Sec. 6.2.2, Algorithm 4).

A demonstration alternates between unconstrained motion (no-contact, NC) and tool contact
(in-contact, IC). A sample is *in contact* when

    ‖f⁽ᵗ⁾‖ > δ_f  ∨  ‖ϱ⁽ᵗ⁾‖ > δ_ϱ

(strict ``>``; a norm exactly at its threshold counts as below). Contact therefore starts on
a rising edge of either norm over its threshold and ends only when *both* are at or below
theirs (Algorithm 4, lines 5–17). Afterwards every NC gap shorter than ``min_gap`` seconds
between two IC segments is removed, i.e. the two segments are merged (Sec. 4.2.2: 250 ms).
NC stretches before the first and after the last contact are never merged.

Two APIs give identical segments:

* :meth:`ContactSegmenter.segment` (batch, vectorised) and the lower-level
  :func:`segment_norms` on precomputed force/torque norms;
* :class:`StreamingSegmenter` (sample by sample, :meth:`~StreamingSegmenter.push` and
  :meth:`~StreamingSegmenter.finish`), which emits a segment as soon as it is certain, i.e.
  when the NC gap after it has reached ``min_gap`` (a shorter gap would merge it with the
  next contact).

A contact still open at the end of the data is emitted closed at N (by ``finish()`` when
streaming). The optional first-order Butterworth low-pass (Sec. 6.2.2: 1 Hz) is causal in
both APIs (``lfilter`` with the state initialised to steady state at the first sample), so
batch and streaming agree with the filter on as well.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal

from fof_framework.constants import (
    FORCE_THRESHOLD,
    SAMPLE_COLUMNS,
    SAMPLE_RATE,
    SAMPLE_WIDTH,
    TORQUE_THRESHOLD,
)
from fof_framework.demo.model import FORCE, TORQUE, Demonstration

__all__ = [
    "ContactSegment",
    "ContactSegmenter",
    "StreamingSegmenter",
    "gap_samples",
    "segment_norms",
]

_F0, _T0 = FORCE.start, TORQUE.start
_GAP_TOLERANCE = 1e-9
"""Slack when converting ``min_gap`` seconds to samples, so 0.2 s × 50 Hz is 10, not 11."""


@dataclass(frozen=True, slots=True)
class ContactSegment:
    """An in-contact segment: samples ``start`` … ``end − 1`` (end exclusive)."""

    start: int
    end: int

    def __post_init__(self) -> None:
        if self.start < 0 or self.end <= self.start:
            raise ValueError(f"contact segment [{self.start}, {self.end}) needs 0 <= start < end")

    def __len__(self) -> int:
        return self.end - self.start

    @property
    def slice(self) -> slice:
        """``slice(start, end)`` for indexing the demonstration array."""
        return slice(self.start, self.end)

    def duration(self, sample_rate: float = SAMPLE_RATE) -> float:
        """``(end − start) / sample_rate``, s (each sample stands for one sample period)."""
        return (self.end - self.start) / sample_rate


def gap_samples(min_gap: float, sample_rate: float) -> int:
    """The fewest NC samples that form a gap kept between two contacts.

    A gap of ``k`` samples lasts ``k / sample_rate`` s and is merged iff that is shorter than
    ``min_gap``; e.g. 0.25 s at 50 Hz: 12 samples (240 ms) merge, 13 (260 ms) are kept.
    Always at least 1 (``min_gap = 0`` merges nothing).
    """
    if not (math.isfinite(min_gap) and min_gap >= 0):
        raise ValueError(f"min_gap must be a finite number of seconds >= 0, got {min_gap}")
    if not (math.isfinite(sample_rate) and sample_rate > 0):
        raise ValueError(f"sample_rate must be positive, got {sample_rate}")
    return max(1, math.ceil(min_gap * sample_rate - _GAP_TOLERANCE))


def _segments_from_mask(
    active: NDArray[np.bool_], min_gap_samples: int, min_samples: int
) -> list[ContactSegment]:
    if active.size == 0:
        return []
    # Runs of True via edges of the zero-padded mask: +1 rising (start), −1 falling (end).
    edges = np.diff(np.concatenate(([0], active.view(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1)
    if starts.size > 1:
        keep = (starts[1:] - ends[:-1]) >= min_gap_samples
        starts = starts[np.concatenate(([True], keep))]
        ends = ends[np.concatenate((keep, [True]))]
    if min_samples > 1:
        long_enough = (ends - starts) >= min_samples
        starts, ends = starts[long_enough], ends[long_enough]
    return [ContactSegment(int(s), int(e)) for s, e in zip(starts, ends, strict=True)]


def _check_norms(values: ArrayLike, what: str) -> NDArray[np.float64]:
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1:
        raise ValueError(f"{what} must be a 1-D array of norms, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        first = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ValueError(f"{what}: non-finite value (NaN/inf) at sample {first}")
    return arr


def segment_norms(
    force_norm: ArrayLike,
    torque_norm: ArrayLike,
    *,
    force_threshold: float = FORCE_THRESHOLD,
    torque_threshold: float = TORQUE_THRESHOLD,
    min_gap: float = 0.25,
    sample_rate: float = 50.0,
    min_samples: int = 1,
) -> list[ContactSegment]:
    """Contact segments from per-sample ‖f‖ and ‖ϱ‖ (Sec. 4.2.2, Algorithm 4), vectorised.

    The low-level form of :meth:`ContactSegmenter.segment` (no low-pass here: pass norms of
    an already filtered wrench). Segments shorter than ``min_samples`` are dropped after
    merging.

    Raises:
        ValueError: arrays that are not 1-D, differ in length or hold NaN/inf.
    """
    f = _check_norms(force_norm, "force_norm")
    t = _check_norms(torque_norm, "torque_norm")
    if f.shape != t.shape:
        raise ValueError(f"force_norm has {f.size} samples but torque_norm has {t.size}")
    active = (f > force_threshold) | (t > torque_threshold)
    return _segments_from_mask(active, gap_samples(min_gap, sample_rate), min_samples)


class ContactSegmenter:
    """Threshold contact segmentation (Sec. 4.2.2, Algorithm 4), batch API.

    Args:
        force_threshold: δ_f, N.
        torque_threshold: δ_ϱ, Nm.
        min_gap: NC gaps between contacts shorter than this are merged, s (Sec. 4.2.2).
        sample_rate: Hz.
        lowpass_cutoff: cut-off of the causal Butterworth low-pass applied to the six wrench
            components before thresholding, Hz (Sec. 6.2.2 uses 1 Hz); ``None`` = off.
        lowpass_order: Butterworth order (Sec. 6.2.2: first order).
        min_samples: contacts shorter than this (after merging) are dropped; 1 keeps all.
    """

    def __init__(
        self,
        force_threshold: float = FORCE_THRESHOLD,
        torque_threshold: float = TORQUE_THRESHOLD,
        min_gap: float = 0.25,
        sample_rate: float = 50.0,
        lowpass_cutoff: float | None = None,
        lowpass_order: int = 1,
        min_samples: int = 1,
    ) -> None:
        for name, value in (
            ("force_threshold", force_threshold),
            ("torque_threshold", torque_threshold),
        ):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value}")
        self.force_threshold = float(force_threshold)
        self.torque_threshold = float(torque_threshold)
        self.min_gap = float(min_gap)
        self.sample_rate = float(sample_rate)
        self.min_gap_samples = gap_samples(min_gap, sample_rate)
        if int(min_samples) < 1:
            raise ValueError(f"min_samples must be >= 1, got {min_samples}")
        self.min_samples = int(min_samples)
        self.lowpass_cutoff = None if lowpass_cutoff is None else float(lowpass_cutoff)
        self.lowpass_order = int(lowpass_order)
        self._b: NDArray[np.float64] | None = None
        self._a: NDArray[np.float64] | None = None
        self._zi: NDArray[np.float64] | None = None
        if self.lowpass_cutoff is not None:
            nyquist = self.sample_rate / 2.0
            if not (0.0 < self.lowpass_cutoff < nyquist):
                raise ValueError(
                    f"lowpass_cutoff must lie in (0, {nyquist:g}) Hz (Nyquist at "
                    f"{self.sample_rate:g} Hz), got {self.lowpass_cutoff}"
                )
            if self.lowpass_order < 1:
                raise ValueError(f"lowpass_order must be >= 1, got {lowpass_order}")
            b, a = signal.butter(self.lowpass_order, self.lowpass_cutoff, fs=self.sample_rate)
            # lfilter divides by a[0] internally; doing it here lets the streaming
            # recurrence use the very same coefficients (bit-identical outputs).
            self._b, self._a = b / a[0], a / a[0]
            self._zi = signal.lfilter_zi(self._b, self._a)

    def __repr__(self) -> str:
        return (
            f"ContactSegmenter(force_threshold={self.force_threshold:g}, "
            f"torque_threshold={self.torque_threshold:g}, min_gap={self.min_gap:g}, "
            f"sample_rate={self.sample_rate:g}, lowpass_cutoff={self.lowpass_cutoff}, "
            f"lowpass_order={self.lowpass_order}, min_samples={self.min_samples})"
        )

    def _data(self, data: ArrayLike | Demonstration) -> NDArray[np.float64]:
        if isinstance(data, Demonstration):
            if not math.isclose(data.sample_rate, self.sample_rate):
                raise ValueError(
                    f"{data!r} is sampled at {data.sample_rate:g} Hz but the segmenter "
                    f"expects {self.sample_rate:g} Hz; resample it first"
                )
            return data.data
        arr = np.asarray(data, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != SAMPLE_WIDTH:
            raise ValueError(
                f"demonstration data must have shape (N, {SAMPLE_WIDTH}) with columns "
                f"{', '.join(SAMPLE_COLUMNS)}; got shape {arr.shape}"
            )
        bad = ~np.isfinite(arr)
        if bad.any():
            row, col = np.argwhere(bad)[0]
            raise ValueError(
                f"demonstration data has {int(bad.sum())} non-finite value(s) (NaN/inf), "
                f"first at sample {row} column {SAMPLE_COLUMNS[col]}"
            )
        return arr

    def filter_wrench(self, wrench: ArrayLike) -> NDArray[np.float64]:
        """The (N, 6) wrench after the causal low-pass (a copy; unchanged if it is off).

        The filter state starts in steady state at the first sample, so a demonstration
        that begins in contact does not show a spurious ramp up from zero.
        """
        w = np.array(wrench, dtype=float)
        if self._b is None or len(w) == 0:
            return w
        assert self._a is not None and self._zi is not None
        zi = self._zi[:, None] * w[0][None, :]
        out, _ = signal.lfilter(self._b, self._a, w, axis=0, zi=zi)
        return np.asarray(out, dtype=float)

    def norms(self, data: ArrayLike | Demonstration) -> tuple[NDArray, NDArray]:
        """Per-sample ‖f‖ and ‖ϱ‖ (after the low-pass, if on) of (N, 15) data."""
        arr = self._data(data)
        w = self.filter_wrench(arr[:, _F0 : TORQUE.stop])
        # Sum the squares left to right, exactly as the streaming path does with floats.
        f = np.sqrt(w[:, 0] * w[:, 0] + w[:, 1] * w[:, 1] + w[:, 2] * w[:, 2])
        t = np.sqrt(w[:, 3] * w[:, 3] + w[:, 4] * w[:, 4] + w[:, 5] * w[:, 5])
        return f, t

    def contact_mask(self, data: ArrayLike | Demonstration) -> NDArray[np.bool_]:
        """Per-sample raw contact state (before gap merging) of (N, 15) data."""
        f, t = self.norms(data)
        return (f > self.force_threshold) | (t > self.torque_threshold)

    def segment(self, data: ArrayLike | Demonstration) -> list[ContactSegment]:
        """In-contact segments of (N, 15) demonstration data (or a :class:`Demonstration`).

        Raises:
            ValueError: wrong width, NaN/inf, or a demonstration at another sample rate.
        """
        return _segments_from_mask(self.contact_mask(data), self.min_gap_samples, self.min_samples)

    def stream(self) -> StreamingSegmenter:
        """A fresh :class:`StreamingSegmenter` with these parameters."""
        return StreamingSegmenter(self)


class StreamingSegmenter:
    """Sample-by-sample contact segmentation; gives exactly :meth:`ContactSegmenter.segment`.

    :meth:`push` returns the segments that became certain with this sample (usually none):
    a contact is emitted once the NC gap after it has lasted ``min_gap``. :meth:`finish`
    emits the segment still pending (closed at its last contact sample, or at N if contact
    is still on) and resets the segmenter for the next demonstration. Sample indices count
    from 0 at the first push after construction / :meth:`finish` / :meth:`reset`.
    """

    __slots__ = (
        "_a",
        "_b",
        "_fthr",
        "_gap",
        "_in_contact",
        "_min_samples",
        "_n",
        "_order",
        "_pending_end",
        "_pending_start",
        "_state",
        "_tthr",
        "_zi",
        "segmenter",
    )

    def __init__(self, segmenter: ContactSegmenter | None = None) -> None:
        self.segmenter = segmenter if segmenter is not None else ContactSegmenter()
        s = self.segmenter
        self._fthr = s.force_threshold
        self._tthr = s.torque_threshold
        self._gap = s.min_gap_samples
        self._min_samples = s.min_samples
        self._b: list[float] = [] if s._b is None else [float(v) for v in s._b]
        self._a: list[float] = [] if s._a is None else [float(v) for v in s._a]
        self._zi: list[float] = [] if s._zi is None else [float(v) for v in s._zi]
        self._order = len(self._zi)
        self.reset()

    def reset(self) -> None:
        """Forget all samples (the next push is sample 0); pending contact is discarded."""
        self._n = 0
        self._in_contact = False
        self._pending_start = -1
        self._pending_end = -1
        self._state: list[list[float]] | None = None

    @property
    def samples_seen(self) -> int:
        """Samples pushed since the last reset."""
        return self._n

    @property
    def in_contact(self) -> bool:
        """Raw contact state of the last sample (before gap merging)."""
        return self._in_contact

    def _filter(self, w: list[float]) -> list[float]:
        # Direct form II transposed, the operation order of scipy's lfilter so that the
        # result is bit-identical with the batch path.
        b, a, n = self._b, self._a, self._order
        if self._state is None:
            self._state = [[zk * x for zk in self._zi] for x in w]
        out = []
        for x, z in zip(w, self._state, strict=True):
            y = z[0] + b[0] * x
            for k in range(n - 1):
                z[k] = z[k + 1] + x * b[k + 1] - y * a[k + 1]
            z[n - 1] = x * b[n] - y * a[n]
            out.append(y)
        return out

    def _check(self, sample: Sequence[float] | NDArray) -> list[float]:
        row = sample.tolist() if isinstance(sample, np.ndarray) else list(sample)
        if len(row) != SAMPLE_WIDTH:
            raise ValueError(
                f"sample {self._n} has {len(row)} values; expected {SAMPLE_WIDTH} "
                f"({', '.join(SAMPLE_COLUMNS)})"
            )
        try:
            total = sum(row)
        except TypeError:
            raise ValueError(f"sample {self._n} is not numeric: {row!r}") from None
        if not math.isfinite(total):
            # The sum is non-finite for any NaN/inf (and, harmlessly, on overflow), so the
            # per-value check only runs on the rare bad sample.
            for col, value in enumerate(row):
                if not math.isfinite(value):
                    raise ValueError(
                        f"sample {self._n} column {SAMPLE_COLUMNS[col]} is {value}; expected a "
                        "finite number"
                    )
        return row

    def push(self, sample: Sequence[float] | NDArray) -> list[ContactSegment]:
        """Add one (15,) sample; returns the segments that are now certain (often ``[]``).

        Raises:
            ValueError: wrong length or NaN/inf (the segmenter state is left unchanged).
        """
        row = self._check(sample)
        if self._order:
            fx, fy, fz, tx, ty, tz = self._filter(row[_F0 : TORQUE.stop])
        else:
            fx, fy, fz, tx, ty, tz = row[_F0 : TORQUE.stop]
        i = self._n
        self._n = i + 1
        active = (
            math.sqrt(fx * fx + fy * fy + fz * fz) > self._fthr
            or math.sqrt(tx * tx + ty * ty + tz * tz) > self._tthr
        )
        was = self._in_contact
        self._in_contact = active
        if active:
            if self._pending_start < 0:
                self._pending_start = i
            return []
        if was:
            self._pending_end = i
        if self._pending_start >= 0 and i + 1 - self._pending_end >= self._gap:
            return self._emit(self._pending_end)
        return []

    def _emit(self, end: int) -> list[ContactSegment]:
        start = self._pending_start
        self._pending_start = -1
        if end - start < self._min_samples:
            return []
        return [ContactSegment(start, end)]

    def finish(self) -> list[ContactSegment]:
        """Emit the pending segment (an open contact closes at N) and reset."""
        out: list[ContactSegment] = []
        if self._pending_start >= 0:
            out = self._emit(self._n if self._in_contact else self._pending_end)
        self.reset()
        return out

    def run(self, data: ArrayLike) -> list[ContactSegment]:
        """Push every row of (N, 15) ``data`` then :meth:`finish` (convenience, for tests)."""
        out: list[ContactSegment] = []
        for row in np.asarray(data, dtype=float):
            out.extend(self.push(row))
        out.extend(self.finish())
        return out
