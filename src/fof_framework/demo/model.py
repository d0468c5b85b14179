"""The demonstration data model (thesis Eq. 3.3).

A :class:`Demonstration` is an N × 15 float array sampled at (by default) 50 Hz with the
columns :data:`COLUMNS` = ``[p_x, p_y, p_z, q_x, q_y, q_z, q_w, f_x, f_y, f_z, τ_x, τ_y, τ_z,
g, h]``:

* ``p``: TCP position in the world frame, m; ``q``: TCP orientation, unit quaternion (x, y,
  z, w), world frame;
* ``f``, ``τ``: the wrench the tool exerts on the environment, gravity- and
  payload-compensated, world axes, moment about the wrist sensor origin; pressing down on
  a table reads f_z < 0 (same convention as :mod:`fof_framework.robot`);
* ``g``: gripper opening, 0 closed … 1 open; ``h``: grasp status −1 no object, 0 moving,
  1 object held.

Ground truth is optional: a skill ``label`` for the whole demonstration (KROCO), per-sample
``labels`` or labelled :class:`Segment` s (end exclusive).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..constants import SAMPLE_COLUMNS as COLUMNS
from ..constants import SAMPLE_RATE
from ..constants import SAMPLE_WIDTH as WIDTH

POSITION = slice(0, 3)
QUATERNION = slice(3, 7)
FORCE = slice(7, 10)
TORQUE = slice(10, 13)
GRIPPER = 13
GRASP = 14

QUATERNION_WARN_TOLERANCE = 1e-3
"""``| |q| − 1 |`` above this renormalises with a warning (below: silently)."""
QUATERNION_ERROR_TOLERANCE = 0.1
"""``| |q| − 1 |`` above this is an error."""
GRIPPER_TOLERANCE = 1e-9

MAX_ABS_POSITION = 1e3
"""Largest |p| component accepted, m: no robot cell is a kilometre wide."""
MAX_ABS_WRENCH = 1e5
"""Largest |f| (N) or |τ| (Nm) component accepted. Wrist force/torque sensors measure up
to a few kN; values beyond this are a corrupt file or a unit error, and squaring them in
the features would overflow (1e300² = inf)."""


class DemonstrationError(ValueError):
    """Invalid demonstration data or a malformed demonstration file.

    The message names the demonstration (or file and path inside it) and what is expected.
    """


@dataclass(frozen=True, slots=True)
class Segment:
    """Samples ``start`` … ``end − 1`` carry ground-truth ``label`` (end exclusive)."""

    start: int
    end: int
    label: str

    def __post_init__(self) -> None:
        if not (
            isinstance(self.start, int | np.integer) and isinstance(self.end, int | np.integer)
        ):
            raise DemonstrationError(f"segment bounds must be integers, got {self!r}")
        if self.start < 0 or self.end <= self.start:
            raise DemonstrationError(
                f"segment {self.label!r} [{self.start}, {self.end}) must satisfy 0 <= start < end"
            )
        object.__setattr__(self, "start", int(self.start))
        object.__setattr__(self, "end", int(self.end))
        object.__setattr__(self, "label", str(self.label))

    def __len__(self) -> int:
        return self.end - self.start


def segments_from_labels(labels: Sequence[str | None]) -> tuple[Segment, ...]:
    """Maximal runs of equal per-sample labels as segments (``None`` samples are skipped)."""
    segments: list[Segment] = []
    start = 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != labels[start]:
            if labels[start] is not None:
                segments.append(Segment(start, i, str(labels[start])))
            start = i
    return tuple(segments)


def _readonly(arr: NDArray) -> NDArray:
    arr.setflags(write=False)
    return arr


def _slerp(q0: NDArray, q1: NDArray, u: NDArray) -> NDArray:
    """Row-wise slerp of unit quaternions (M, 4) at fractions u (M,), shortest path."""
    dot = np.sum(q0 * q1, axis=1)
    q1 = np.where(dot[:, None] < 0.0, -q1, q1)
    dot = np.abs(dot).clip(-1.0, 1.0)
    theta = np.arccos(dot)
    sin_theta = np.sin(theta)
    small = sin_theta < 1e-9
    safe = np.where(small, 1.0, sin_theta)
    w0 = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / safe)
    w1 = np.where(small, u, np.sin(u * theta) / safe)
    out = w0[:, None] * q0 + w1[:, None] * q1
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def _resample(data: NDArray, times: NDArray, rate: float) -> tuple[NDArray, NDArray, NDArray]:
    """Resample rows at ``times`` (strictly increasing) to ``rate`` Hz from ``times[0]``.

    Returns the new data (M, 15), the new times (M,) and, for each new sample, the index of
    the nearest source sample (M,) (used for g, h and labels).
    """
    duration = times[-1] - times[0]
    count = math.floor(duration * rate + 1e-6) + 1
    new_times = times[0] + np.arange(count) / rate
    new_times = np.minimum(new_times, times[-1])
    right = np.clip(np.searchsorted(times, new_times, side="right"), 1, len(times) - 1)
    left = right - 1
    u = ((new_times - times[left]) / (times[right] - times[left])).clip(0.0, 1.0)
    nearest = np.where(u > 0.5, right, left)
    out = np.empty((count, WIDTH))
    for col in (*range(0, 3), *range(7, 13)):
        out[:, col] = np.interp(new_times, times, data[:, col])
    out[:, QUATERNION] = _slerp(data[left, QUATERNION], data[right, QUATERNION], u)
    out[:, GRIPPER] = data[nearest, GRIPPER]
    out[:, GRASP] = data[nearest, GRASP]
    return out, new_times, nearest


class Demonstration:
    """One demonstration: N × 15 samples (thesis Eq. 3.3) plus metadata and ground truth.

    Arrays are read-only; derive new demonstrations with :meth:`slice`, :meth:`resample`
    or :meth:`replace`.

    Args:
        data: (N, 15) samples, columns :data:`COLUMNS`.
        sample_rate: Hz (the framework's rate is :data:`SAMPLE_RATE`).
        name: identifier used in error messages (e.g. ``file.h5:/data/3``).
        source: where the data came from (file, robot, simulator).
        tool, environment: KROCO-style metadata.
        attributes: free-form metadata (copied, read-only view).
        label: skill label of the whole demonstration.
        labels: per-sample ground-truth labels (N,) (``None`` for unlabelled samples).
        segments: labelled segments (end exclusive); derived from ``labels`` when omitted.
        start_time: time of the first sample, s.
        min_samples: fewer samples is an error.

    Raises:
        DemonstrationError: wrong width, NaN/inf, non-unit quaternions beyond
            :data:`QUATERNION_ERROR_TOLERANCE`, g outside [0, 1], h outside {−1, 0, 1},
            too few samples, labels or segments that do not fit.
    """

    __slots__ = (
        "_attributes",
        "_data",
        "_labels",
        "_segments",
        "environment",
        "label",
        "name",
        "sample_rate",
        "source",
        "start_time",
        "tool",
    )

    def __init__(
        self,
        data: ArrayLike,
        *,
        sample_rate: float = SAMPLE_RATE,
        name: str | None = None,
        source: str | None = None,
        tool: str | None = None,
        environment: str | None = None,
        attributes: Mapping[str, Any] | None = None,
        label: str | None = None,
        labels: Sequence[str | None] | None = None,
        segments: Iterable[Segment] | None = None,
        start_time: float = 0.0,
        min_samples: int = 2,
    ) -> None:
        self.name = name
        what = f"demonstration {name!r}" if name else "demonstration"
        if not (math.isfinite(sample_rate) and sample_rate > 0):
            raise DemonstrationError(f"{what}: sample rate must be positive, got {sample_rate}")
        self.sample_rate = float(sample_rate)
        self.source = source
        self.tool = tool
        self.environment = environment
        self.label = None if label is None else str(label)
        self.start_time = float(start_time)
        self._attributes = MappingProxyType(dict(attributes or {}))
        self._data = _readonly(self._validate(data, what, min_samples))
        n = len(self._data)
        if labels is not None:
            labels = tuple(None if x is None else str(x) for x in labels)
            if len(labels) != n:
                raise DemonstrationError(
                    f"{what}: {len(labels)} per-sample labels for {n} samples (expected {n})"
                )
        self._labels = labels
        if segments is None:
            segs = segments_from_labels(labels) if labels is not None else ()
        else:
            segs = tuple(segments)
            for seg in segs:
                if not isinstance(seg, Segment):
                    raise DemonstrationError(f"{what}: expected Segment, got {seg!r}")
                if seg.end > n:
                    raise DemonstrationError(
                        f"{what}: segment {seg.label!r} [{seg.start}, {seg.end}) exceeds the "
                        f"{n} samples (expected end <= {n})"
                    )
        self._segments = segs

    @staticmethod
    def _validate(data: ArrayLike, what: str, min_samples: int) -> NDArray:
        try:
            arr = np.array(data, dtype=float)
        except (TypeError, ValueError) as exc:
            raise DemonstrationError(f"{what}: data is not a numeric array ({exc})") from None
        if arr.ndim != 2 or arr.shape[1] != WIDTH:
            raise DemonstrationError(
                f"{what}: data must have shape (N, {WIDTH}) with columns {', '.join(COLUMNS)}; "
                f"got shape {arr.shape}"
            )
        if len(arr) < min_samples:
            raise DemonstrationError(
                f"{what}: {len(arr)} sample(s), expected at least {min_samples}"
            )
        bad = ~np.isfinite(arr)
        if bad.any():
            row, col = np.argwhere(bad)[0]
            raise DemonstrationError(
                f"{what}: {int(bad.sum())} non-finite value(s) (NaN/inf), first at sample "
                f"{row} column {COLUMNS[col]}; expected finite numbers"
            )
        for columns, limit, unit in (
            (POSITION, MAX_ABS_POSITION, "m"),
            (slice(FORCE.start, TORQUE.stop), MAX_ABS_WRENCH, "N or Nm"),
        ):
            beyond = np.abs(arr[:, columns]) > limit
            if beyond.any():
                row, col = np.argwhere(beyond)[0]
                name = COLUMNS[columns.start + col]
                raise DemonstrationError(
                    f"{what}: {name} = {arr[row, columns.start + col]:.6g} at sample {row} is "
                    f"outside ±{limit:g} {unit} (a corrupt file or a unit error?)"
                )
        norms = np.linalg.norm(arr[:, QUATERNION], axis=1)
        dev = np.abs(norms - 1.0)
        worst = int(np.argmax(dev))
        if dev[worst] > QUATERNION_ERROR_TOLERANCE:
            raise DemonstrationError(
                f"{what}: quaternion at sample {worst} has norm {norms[worst]:.6g}; expected "
                f"unit quaternions (x, y, z, w) within ±{QUATERNION_ERROR_TOLERANCE:g}"
            )
        if dev[worst] > QUATERNION_WARN_TOLERANCE:
            warnings.warn(
                f"{what}: renormalised {int((dev > QUATERNION_WARN_TOLERANCE).sum())} "
                f"quaternion(s) with | |q| - 1 | up to {dev[worst]:.3g} "
                f"(> {QUATERNION_WARN_TOLERANCE:g})",
                stacklevel=3,
            )
        arr[:, QUATERNION] /= norms[:, None]
        g = arr[:, GRIPPER]
        if (g < -GRIPPER_TOLERANCE).any() or (g > 1 + GRIPPER_TOLERANCE).any():
            row = int(np.argmax((g < 0) | (g > 1)))
            raise DemonstrationError(
                f"{what}: gripper opening g = {g[row]:.6g} at sample {row}; expected 0 "
                "(closed) … 1 (open)"
            )
        arr[:, GRIPPER] = g.clip(0.0, 1.0)
        h = arr[:, GRASP]
        bad_h = ~np.isin(h, (-1.0, 0.0, 1.0))
        if bad_h.any():
            row = int(np.argmax(bad_h))
            raise DemonstrationError(
                f"{what}: grasp status h = {h[row]:.6g} at sample {row}; expected -1 (no "
                "object), 0 (moving) or 1 (object held)"
            )
        return arr

    # -- construction helpers -------------------------------------------------------------

    @classmethod
    def from_timestamps(
        cls,
        data: ArrayLike,
        times: ArrayLike,
        *,
        rate: float = SAMPLE_RATE,
        labels: Sequence[str | None] | None = None,
        min_samples: int = 2,
        **kwargs: Any,
    ) -> Demonstration:
        """Build from samples at ``times`` (s, strictly increasing), resampled to ``rate``.

        Positions and wrench are interpolated linearly, quaternions by slerp, g, h and the
        per-sample labels take the nearest sample. Samples already on a ``rate`` grid are
        kept unchanged.

        Raises:
            DemonstrationError: as the constructor, or timestamps that are not finite and
                strictly increasing or do not match the samples.
        """
        name = kwargs.get("name")
        what = f"demonstration {name!r}" if name else "demonstration"
        t = np.asarray(times, dtype=float).reshape(-1)
        raw = cls(data, sample_rate=rate, labels=labels, min_samples=min_samples, **kwargs)
        if len(t) != len(raw):
            raise DemonstrationError(
                f"{what}: {len(t)} timestamps for {len(raw)} samples (expected one per sample)"
            )
        if not np.all(np.isfinite(t)):
            raise DemonstrationError(f"{what}: timestamps must be finite")
        steps = np.diff(t)
        if (steps <= 0).any():
            row = int(np.argmax(steps <= 0)) + 1
            raise DemonstrationError(
                f"{what}: timestamps are not strictly increasing at sample {row} "
                f"({t[row - 1]:.6g} s then {t[row]:.6g} s)"
            )
        if np.allclose(steps, 1.0 / rate, rtol=0, atol=1e-6):
            return raw.replace(start_time=float(t[0]))
        return raw._resampled_from(t, rate)

    def _resampled_from(self, times: NDArray, rate: float) -> Demonstration:
        data, new_times, nearest = _resample(self._data, times, rate)
        labels = None if self._labels is None else [self._labels[i] for i in nearest]
        segments = None
        if self._segments and self._segments_are_explicit():
            segs = []
            for seg in self._segments:
                start = int(np.searchsorted(new_times, times[seg.start] - 0.5 / rate))
                end = (
                    len(new_times)
                    if seg.end >= len(times)
                    else int(np.searchsorted(new_times, times[seg.end] - 0.5 / rate))
                )
                if end > start:
                    segs.append(Segment(start, end, seg.label))
            segments = segs
        return self.replace(
            data=data,
            sample_rate=rate,
            labels=labels,
            segments=segments,
            start_time=float(new_times[0]),
        )

    def _segments_are_explicit(self) -> bool:
        """Whether the segments say more than the per-sample labels (e.g. a boundary
        between two consecutive steps of the same skill)."""
        return self._labels is None or self._segments != segments_from_labels(self._labels)

    def resample(self, rate: float = SAMPLE_RATE) -> Demonstration:
        """The same demonstration at ``rate`` Hz (itself if already at that rate)."""
        if math.isclose(rate, self.sample_rate):
            return self
        return self._resampled_from(self.times, float(rate))

    def replace(self, **changes: Any) -> Demonstration:
        """A copy with some constructor arguments changed (labels/segments kept if fitting)."""
        kwargs = self._constructor_arguments()
        if "data" in changes and "labels" not in changes and "segments" not in changes:
            kwargs["labels"] = None
            kwargs["segments"] = None
        kwargs.update(changes)
        if changes.get("labels") is not None and "segments" not in changes:
            kwargs["segments"] = None
        return Demonstration(kwargs.pop("data"), **kwargs)

    def _constructor_arguments(self) -> dict[str, Any]:
        return {
            "data": self._data,
            "sample_rate": self.sample_rate,
            "name": self.name,
            "source": self.source,
            "tool": self.tool,
            "environment": self.environment,
            "attributes": dict(self._attributes),
            "label": self.label,
            "labels": self._labels,
            "segments": self._segments if self._segments_are_explicit() else None,
            "start_time": self.start_time,
            "min_samples": 1,
        }

    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle through the constructor (worker processes return demonstrations)."""
        kwargs = self._constructor_arguments()
        return (_rebuild, (kwargs.pop("data"), kwargs))

    # -- access ---------------------------------------------------------------------------

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        label = f", label={self.label!r}" if self.label else ""
        return (
            f"Demonstration({self.name or 'unnamed'!s}, {len(self)} samples at "
            f"{self.sample_rate:g} Hz{label}, {len(self._segments)} segment(s))"
        )

    @property
    def data(self) -> NDArray:
        """(N, 15) samples, read-only."""
        return self._data

    @property
    def duration(self) -> float:
        """Time from the first to the last sample, s."""
        return (len(self) - 1) / self.sample_rate

    @property
    def times(self) -> NDArray:
        """(N,) sample times, s."""
        return _readonly(self.start_time + np.arange(len(self)) / self.sample_rate)

    @property
    def position(self) -> NDArray:
        """(N, 3) TCP position, world frame, m."""
        return self._data[:, POSITION]

    @property
    def quaternion(self) -> NDArray:
        """(N, 4) TCP orientation, unit quaternions (x, y, z, w), world frame."""
        return self._data[:, QUATERNION]

    @property
    def force(self) -> NDArray:
        """(N, 3) force the tool exerts on the environment, world axes, N."""
        return self._data[:, FORCE]

    @property
    def torque(self) -> NDArray:
        """(N, 3) moment about the wrist sensor origin, world axes, Nm."""
        return self._data[:, TORQUE]

    @property
    def wrench(self) -> NDArray:
        """(N, 6) ``[f, τ]``."""
        return self._data[:, 7:13]

    @property
    def gripper(self) -> NDArray:
        """(N,) gripper opening, 0 closed … 1 open."""
        return self._data[:, GRIPPER]

    @property
    def grasp(self) -> NDArray:
        """(N,) grasp status −1 / 0 / 1."""
        return self._data[:, GRASP]

    @property
    def attributes(self) -> Mapping[str, Any]:
        """Free-form metadata (read-only view)."""
        return self._attributes

    @property
    def labels(self) -> tuple[str | None, ...] | None:
        """Per-sample ground truth (N,): given labels, else from segments (``None`` where
        uncovered), else the whole-demonstration ``label``; ``None`` without ground truth."""
        if self._labels is not None:
            return self._labels
        if self._segments:
            out: list[str | None] = [None] * len(self)
            for seg in self._segments:
                out[seg.start : seg.end] = [seg.label] * len(seg)
            return tuple(out)
        if self.label is not None:
            return (self.label,) * len(self)
        return None

    @property
    def segments(self) -> tuple[Segment, ...]:
        """Labelled segments (end exclusive); the whole demonstration if only ``label``."""
        if not self._segments and self.label is not None:
            return (Segment(0, len(self), self.label),)
        return self._segments

    def slice(self, start: int, end: int) -> Demonstration:
        """Samples ``start`` … ``end − 1`` (ground truth clipped to the range)."""
        n = len(self)
        if not (0 <= start < end <= n):
            raise DemonstrationError(
                f"{self.name or 'demonstration'}: slice [{start}, {end}) outside 0 … {n}"
            )
        labels = None if self._labels is None else self._labels[start:end]
        segments = None
        if labels is None:
            segments = [
                Segment(max(s.start, start) - start, min(s.end, end) - start, s.label)
                for s in self._segments
                if s.end > start and s.start < end
            ]
        return self.replace(
            data=self._data[start:end],
            labels=labels,
            segments=segments,
            start_time=self.start_time + start / self.sample_rate,
        )

    def segment_data(self, segment: Segment) -> Demonstration:
        """The samples of ``segment`` as a demonstration labelled ``segment.label``."""
        part = self.slice(segment.start, segment.end)
        return part.replace(label=segment.label)


def _rebuild(data: NDArray, kwargs: dict[str, Any]) -> Demonstration:
    return Demonstration(data, **kwargs)
