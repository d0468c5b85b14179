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

:class:`ContactSegmenter` is a (stateless) scikit-learn estimator: ``predict(X)`` gives the
per-sample contact labels (segment index, ``-1`` outside contact) of one demonstration.
:func:`expected_failed_checks` declares the estimator checks that cannot apply to a time
series segmenter, with the reasons.
"""

# sklearn naming (X for the sample matrix of the estimator API) is kept on purpose.
# ruff: noqa: N803

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal
from sklearn.base import BaseEstimator
from sklearn.utils import Tags
from sklearn.utils.validation import validate_data

from fof_framework.constants import (
    FORCE_THRESHOLD,
    SAMPLE_COLUMNS,
    SAMPLE_RATE,
    SAMPLE_WIDTH,
    TORQUE_THRESHOLD,
)
from fof_framework.demo.model import FORCE, TORQUE, Demonstration

__all__ = [
    "SAMPLE_FORCE_COLUMNS",
    "SAMPLE_TORQUE_COLUMNS",
    "ContactSegment",
    "ContactSegmenter",
    "StreamingSegmenter",
    "expected_failed_checks",
    "gap_samples",
    "segment_norms",
]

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


SAMPLE_FORCE_COLUMNS: tuple[int, ...] = tuple(range(FORCE.start, FORCE.stop))
"""Columns of f_x, f_y, f_z in a sample of Eq. 3.3 (the default ``force_columns``)."""
SAMPLE_TORQUE_COLUMNS: tuple[int, ...] = tuple(range(TORQUE.start, TORQUE.stop))
"""Columns of ϱ_x, ϱ_y, ϱ_z in a sample of Eq. 3.3 (the default ``torque_columns``)."""


class _Design(NamedTuple):
    """The validated parameters of a :class:`ContactSegmenter`, ready to run."""

    force_threshold: float
    torque_threshold: float
    min_gap_samples: int
    min_samples: int
    force_columns: tuple[int, ...]
    torque_columns: tuple[int, ...]
    width: int | None
    """Required number of columns (15 for the sample layout), ``None``: any wide enough."""
    min_width: int
    filter: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None
    """``(b, a, zi)`` of the low-pass, normalised so that ``a[0] == 1``; ``None``: off."""


@lru_cache(maxsize=32)
def _butterworth(
    order: int, cutoff: float, sample_rate: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    b, a = signal.butter(order, cutoff, fs=sample_rate)
    # lfilter divides by a[0] internally; doing it here lets the streaming recurrence use
    # the very same coefficients (bit-identical outputs).
    b, a = b / a[0], a / a[0]
    zi = signal.lfilter_zi(b, a)
    for arr in (b, a, zi):
        arr.setflags(write=False)  # shared by every segmenter with these parameters
    return b, a, zi


def _columns(value: Any, name: str) -> tuple[int, ...]:
    try:
        cols = tuple(value)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of column indices, got {value!r}") from None
    if any(isinstance(c, bool) or not isinstance(c, numbers.Integral) or c < 0 for c in cols):
        raise ValueError(f"{name} must hold column indices >= 0, got {value!r}")
    return tuple(int(c) for c in cols)


def _number(value: Any, name: str, *, positive: bool = False) -> float:
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if not (ok and math.isfinite(value) and (value > 0 if positive else value >= 0)):
        raise ValueError(
            f"{name} must be a finite number {'>' if positive else '>='} 0, got {value!r}"
        )
    return float(value)


def _integer(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    return int(value)


class ContactSegmenter(BaseEstimator):
    """Threshold contact segmentation (Sec. 4.2.2, Algorithm 4), batch API.

    A scikit-learn estimator: ``fit(X)`` only validates (the segmenter learns nothing from
    data; the thresholds are the thesis' 5 N / 2 Nm), and ``predict(X)`` labels every
    sample of one demonstration with the index of its contact segment (``-1`` outside
    contact). :meth:`segment` gives the segments themselves and works unfitted, as do
    :meth:`predict` and :meth:`stream` (the estimator is stateless).

    Args:
        force_threshold: δ_f, N.
        torque_threshold: δ_ϱ, Nm.
        min_gap: NC gaps between contacts shorter than this are merged, s (Sec. 4.2.2).
        sample_rate: Hz.
        lowpass_cutoff: cut-off of the causal Butterworth low-pass applied to the wrench
            components before thresholding, Hz (Sec. 6.2.2 uses 1 Hz); ``None`` = off.
        lowpass_order: Butterworth order (Sec. 6.2.2: first order).
        min_samples: contacts shorter than this (after merging) are dropped; 1 keeps all.
        force_columns, torque_columns: columns of the force and torque components. The
            defaults are those of the (N, 15) sample of Eq. 3.3, and then the data must
            have exactly its 15 columns; other columns segment other layouts (e.g. a raw
            6-axis F/T log: ``(0, 1, 2)`` and ``(3, 4, 5)``). An empty torque (force)
            sequence leaves that criterion out.

    Parameters are validated where they are used (``fit``, ``segment``, ``predict``, …),
    not in ``__init__`` (scikit-learn convention), so a bad value raises there.
    """

    def __init__(
        self,
        force_threshold: float = FORCE_THRESHOLD,
        torque_threshold: float = TORQUE_THRESHOLD,
        min_gap: float = 0.25,
        sample_rate: float = SAMPLE_RATE,
        lowpass_cutoff: float | None = None,
        lowpass_order: int = 1,
        min_samples: int = 1,
        force_columns: Sequence[int] = SAMPLE_FORCE_COLUMNS,
        torque_columns: Sequence[int] = SAMPLE_TORQUE_COLUMNS,
    ) -> None:
        self.force_threshold = force_threshold
        self.torque_threshold = torque_threshold
        self.min_gap = min_gap
        self.sample_rate = sample_rate
        self.lowpass_cutoff = lowpass_cutoff
        self.lowpass_order = lowpass_order
        self.min_samples = min_samples
        self.force_columns = force_columns
        self.torque_columns = torque_columns

    def __sklearn_tags__(self) -> Tags:
        tags = super().__sklearn_tags__()
        # Stateless: fit() validates only, so segment()/predict() need no fit (like
        # sklearn's Normalizer). Checks then call predict on unfitted instances too.
        tags.requires_fit = False
        return tags

    # ------------------------------------------------------------------ parameters

    def _design(self) -> _Design:
        """The validated parameters (raises ``ValueError`` naming the bad one)."""
        try:
            return self._validated_design()
        except ValueError as error:
            raise ValueError(f"ContactSegmenter: {error}") from None

    def _validated_design(self) -> _Design:
        force_threshold = _number(self.force_threshold, "force_threshold")
        torque_threshold = _number(self.torque_threshold, "torque_threshold")
        rate = _number(self.sample_rate, "sample_rate", positive=True)
        gap = gap_samples(self.min_gap, rate)
        min_samples = _integer(self.min_samples, "min_samples")
        fcols = _columns(self.force_columns, "force_columns")
        tcols = _columns(self.torque_columns, "torque_columns")
        if len(set(fcols + tcols)) != len(fcols + tcols):
            raise ValueError(
                f"force_columns {fcols} and torque_columns {tcols} must name distinct columns"
            )
        sample_layout = fcols == SAMPLE_FORCE_COLUMNS and tcols == SAMPLE_TORQUE_COLUMNS
        width = SAMPLE_WIDTH if sample_layout else None
        min_width = max(fcols + tcols, default=-1) + 1
        coefficients = None
        if self.lowpass_cutoff is not None:
            cutoff = _number(self.lowpass_cutoff, "lowpass_cutoff")
            nyquist = rate / 2.0
            if not 0.0 < cutoff < nyquist:
                raise ValueError(
                    f"lowpass_cutoff must lie in (0, {nyquist:g}) Hz (Nyquist at {rate:g} Hz), "
                    f"got {self.lowpass_cutoff}"
                )
            order = _integer(self.lowpass_order, "lowpass_order")
            coefficients = _butterworth(order, cutoff, rate)
        return _Design(
            force_threshold,
            torque_threshold,
            gap,
            min_samples,
            fcols,
            tcols,
            width,
            min_width,
            coefficients,
        )

    @property
    def min_gap_samples(self) -> int:
        """The fewest NC samples that keep two contacts apart (:func:`gap_samples`)."""
        return gap_samples(self.min_gap, _number(self.sample_rate, "sample_rate", positive=True))

    # ------------------------------------------------------------------ data

    def _data(self, data: ArrayLike | Demonstration, design: _Design) -> NDArray[np.float64]:
        if isinstance(data, Demonstration):
            if not math.isclose(data.sample_rate, self.sample_rate):
                raise ValueError(
                    f"{data!r} is sampled at {data.sample_rate:g} Hz but the segmenter "
                    f"expects {self.sample_rate:g} Hz; resample it first"
                )
            _check_width(data.data, design)
            return data.data
        arr = np.asarray(data, dtype=float)
        _check_width(arr, design)
        bad = ~np.isfinite(arr)
        if bad.any():
            row, col = np.argwhere(bad)[0]
            name = SAMPLE_COLUMNS[col] if design.width == SAMPLE_WIDTH else f"{col}"
            raise ValueError(
                f"demonstration data has {int(bad.sum())} non-finite value(s) (NaN/inf), "
                f"first at sample {row} column {name}"
            )
        return arr

    def filter_wrench(self, wrench: ArrayLike) -> NDArray[np.float64]:
        """The (N, k) wrench components after the causal low-pass (a copy; unchanged if off).

        The filter state starts in steady state at the first sample, so a demonstration
        that begins in contact does not show a spurious ramp up from zero.
        """
        return _lowpass(np.array(wrench, dtype=float), self._design())

    def norms(self, data: ArrayLike | Demonstration) -> tuple[NDArray, NDArray]:
        """Per-sample ‖f‖ and ‖ϱ‖ (after the low-pass, if on) of (N, 15) data."""
        design = self._design()
        return _norms(self._data(data, design), design)

    def contact_mask(self, data: ArrayLike | Demonstration) -> NDArray[np.bool_]:
        """Per-sample raw contact state (before gap merging) of (N, 15) data."""
        design = self._design()
        return _mask(self._data(data, design), design)

    def segment(self, data: ArrayLike | Demonstration) -> list[ContactSegment]:
        """In-contact segments of (N, 15) demonstration data (or a :class:`Demonstration`).

        Raises:
            ValueError: wrong width, NaN/inf, a demonstration at another sample rate, or
                an invalid parameter.
        """
        design = self._design()
        mask = _mask(self._data(data, design), design)
        return _segments_from_mask(mask, design.min_gap_samples, design.min_samples)

    def stream(self) -> StreamingSegmenter:
        """A fresh :class:`StreamingSegmenter` with these parameters."""
        return StreamingSegmenter(self)

    # ------------------------------------------------------------------ scikit-learn API

    def fit(self, X: ArrayLike, y: Any = None) -> ContactSegmenter:
        """Validate the parameters and the (N, 15) samples ``X``; ``y`` is ignored.

        Returns ``self``. Nothing is learned: the thresholds of Algorithm 4 are given, so
        fitting only fixes ``n_features_in_`` for later calls.
        """
        design = self._design()
        arr = validate_data(self, X, dtype=np.float64, ensure_all_finite=False)
        self._data(arr, design)
        return self

    def predict(self, X: ArrayLike) -> NDArray[np.intp]:
        """Per-sample contact labels of one demonstration's (N, 15) samples ``X``.

        Sample ``t`` gets the index ``k`` of the contact segment of :meth:`segment` that
        holds it, ``-1`` when it is outside every contact (so ``predict(X) >= 0`` is the
        in-contact state after gap merging). The labels depend on the neighbouring samples
        (gap merging, minimum length, low-pass), so ``X`` must be one whole time series in
        sample order.
        """
        design = self._design()
        arr = self._data(
            validate_data(self, X, reset=False, dtype=np.float64, ensure_all_finite=False),
            design,
        )
        labels = np.full(len(arr), -1, dtype=np.intp)
        mask = _mask(arr, design)
        for k, seg in enumerate(
            _segments_from_mask(mask, design.min_gap_samples, design.min_samples)
        ):
            labels[seg.slice] = k
        return labels


def _check_width(arr: NDArray[np.float64], design: _Design) -> None:
    if design.width is not None:
        if arr.ndim != 2 or arr.shape[1] != design.width:
            raise ValueError(
                f"demonstration data must have shape (N, {SAMPLE_WIDTH}) with columns "
                f"{', '.join(SAMPLE_COLUMNS)}; got shape {arr.shape} (other layouts: set "
                "force_columns / torque_columns)"
            )
    elif arr.ndim != 2 or arr.shape[1] < design.min_width:
        n = arr.shape[1] if arr.ndim == 2 else 0
        raise ValueError(
            f"X has {n} feature(s) per sample, but force_columns {design.force_columns} and "
            f"torque_columns {design.torque_columns} need at least {design.min_width}; got "
            f"shape {arr.shape}"
        )


def _lowpass(w: NDArray[np.float64], design: _Design) -> NDArray[np.float64]:
    if design.filter is None or len(w) == 0:
        return w
    b, a, zi = design.filter
    out, _ = signal.lfilter(b, a, w, axis=0, zi=zi[:, None] * w[0][None, :])
    return np.asarray(out, dtype=float)


def _norm(w: NDArray[np.float64], start: int, stop: int) -> NDArray[np.float64]:
    # Sum the squares left to right, exactly as the streaming path does with floats.
    total = np.zeros(len(w))
    for k in range(start, stop):
        total = total + w[:, k] * w[:, k]
    return np.sqrt(total)


def _norms(arr: NDArray[np.float64], design: _Design) -> tuple[NDArray, NDArray]:
    nf = len(design.force_columns)
    w = _lowpass(arr[:, list(design.force_columns + design.torque_columns)], design)
    return _norm(w, 0, nf), _norm(w, nf, w.shape[1])


def _mask(arr: NDArray[np.float64], design: _Design) -> NDArray[np.bool_]:
    f, t = _norms(arr, design)
    return np.asarray((f > design.force_threshold) | (t > design.torque_threshold))


def expected_failed_checks(estimator: ContactSegmenter) -> dict[str, str]:
    """scikit-learn estimator checks that cannot apply to ``estimator``, with the reason.

    For ``check_estimator(est, expected_failed_checks=expected_failed_checks(est))`` and
    ``parametrize_with_checks(..., expected_failed_checks=expected_failed_checks)``.
    """
    time_series = (
        "labels one time series: gap merging, minimum length and low-pass make a sample's "
        "label depend on its neighbours (Algorithm 4)"
    )
    failures = {
        "check_methods_sample_order_invariance": time_series,
        "check_methods_subset_invariance": time_series,
    }
    if estimator._design().width is not None:
        layout = (
            "the default columns need the 15-column sample of Eq. 3.3; the check fits random "
            "data of 1-10 columns (it passes with force_columns/torque_columns for such data)"
        )
        failures.update(dict.fromkeys(_SAMPLE_LAYOUT_CHECKS, layout))
    return failures


_SAMPLE_LAYOUT_CHECKS: tuple[str, ...] = (
    "check_dict_unchanged",
    "check_dont_overwrite_parameters",
    "check_dtype_object",
    "check_estimators_dtypes",
    "check_estimators_fit_returns_self",
    "check_estimators_nan_inf",
    "check_estimators_overwrite_params",
    "check_estimators_pickle",
    "check_f_contiguous_array_estimator",
    "check_fit2d_1feature",
    "check_fit2d_1sample",
    "check_fit2d_predict1d",
    "check_fit_check_is_fitted",
    "check_fit_idempotent",
    "check_fit_score_takes_y",
    "check_n_features_in",
    "check_n_features_in_after_fitting",
    "check_pipeline_consistency",
    "check_positive_only_tag_during_fit",
    "check_readonly_memmap_input",
)
"""Checks (scikit-learn 1.9) that fit random data of 1 … 10 columns, not 15."""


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
        "_cols",
        "_fthr",
        "_gap",
        "_in_contact",
        "_min_samples",
        "_min_width",
        "_n",
        "_nf",
        "_order",
        "_pending_end",
        "_pending_start",
        "_slice",
        "_state",
        "_tthr",
        "_unrolled",
        "_width",
        "_zi",
        "segmenter",
    )

    def __init__(self, segmenter: ContactSegmenter | None = None) -> None:
        self.segmenter = segmenter if segmenter is not None else ContactSegmenter()
        design = self.segmenter._design()
        self._fthr = design.force_threshold
        self._tthr = design.torque_threshold
        self._gap = design.min_gap_samples
        self._min_samples = design.min_samples
        self._width = design.width
        self._min_width = design.min_width
        self._nf = len(design.force_columns)
        self._unrolled = self._nf == 3 and len(design.torque_columns) == 3
        cols = design.force_columns + design.torque_columns
        self._cols = cols
        # A contiguous run of columns (the Eq. 3.3 wrench 7…12) is read with one slice.
        contiguous = cols == tuple(range(cols[0], cols[0] + len(cols))) if cols else False
        self._slice = slice(cols[0], cols[0] + len(cols)) if contiguous else None
        b, a, zi = design.filter if design.filter is not None else ((), (), ())
        self._b: list[float] = [float(v) for v in b]
        self._a: list[float] = [float(v) for v in a]
        self._zi: list[float] = [float(v) for v in zi]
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
        if len(row) != self._width:  # one comparison on the hot path (the sample layout)
            if self._width is not None:
                raise ValueError(
                    f"sample {self._n} has {len(row)} values; expected {SAMPLE_WIDTH} "
                    f"({', '.join(SAMPLE_COLUMNS)})"
                )
            if len(row) < self._min_width:
                raise ValueError(
                    f"sample {self._n} has {len(row)} values; the force/torque columns need "
                    f"at least {self._min_width}"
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
                    name = SAMPLE_COLUMNS[col] if self._width == SAMPLE_WIDTH else col
                    raise ValueError(
                        f"sample {self._n} column {name} is {value}; expected a finite number"
                    )
        return row

    def push(self, sample: Sequence[float] | NDArray) -> list[ContactSegment]:
        """Add one (15,) sample; returns the segments that are now certain (often ``[]``).

        Raises:
            ValueError: wrong length or NaN/inf (the segmenter state is left unchanged).
        """
        row = self._check(sample)
        sl = self._slice
        w = row[sl] if sl is not None else [row[c] for c in self._cols]
        if self._order:
            w = self._filter(w)
        i = self._n
        self._n = i + 1
        if self._unrolled:  # three force and three torque components: the hot path
            fx, fy, fz, tx, ty, tz = w
            active = (
                math.sqrt(fx * fx + fy * fy + fz * fz) > self._fthr
                or math.sqrt(tx * tx + ty * ty + tz * tz) > self._tthr
            )
        else:
            nf = self._nf
            f_sq = t_sq = 0.0
            for x in w[:nf]:
                f_sq += x * x
            for x in w[nf:]:
                t_sq += x * x
            active = math.sqrt(f_sq) > self._fthr or math.sqrt(t_sq) > self._tthr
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
