"""Online anomaly detection by the Mahalanobis distance (thesis 7.1.6, 7.2.4–7.2.5, 7.3.4).

At every step t of the execution the measured state ``M(t)`` is compared with the
commanded state ``Y(t)`` of the running solution by the Mahalanobis distance

    D_M(t) = sqrt((M(t) − Y(t)) Z(t)⁻¹ (M(t) − Y(t))ᵀ)                        (Eq. 7.2)

over the whole 15-D state, and, to tell which modality caused an error, by the same
distance restricted to one modality m and its diagonal block ``Z_m,m(t)`` of Eq. 7.4
(``D_p``, ``D_f``, ``D_g``, ``D_h`` of 7.2.5; :data:`MODALITIES` adds orientation ``o``
and torque ``tau`` so that every column belongs to one modality). When ``D_M`` exceeds
the threshold ε for e consecutive steps an :class:`AnomalyEvent` is raised; it carries
the erroneous state ``x_e`` for the scheduler (Algorithm 7).

Defaults from the thesis: ε = 6 (7.2.5, peg-in-hole and weight sorting; the experiment
with three solutions used ε = 20), e = 30 steps = 0.6 s at 50 Hz (7.3.4, the only
number the thesis gives for "a few consecutive time steps" of 7.1.6).

Choices where the thesis is vague (parameters of :class:`Monitor`):

* "exceeds" is strict: a step counts when ``D > ε``.
* The event fires at the e-th consecutive exceeding step: a deviation present from step
  k on gives an event at step ``k + e − 1`` (``onset_index = k``, t_thresh of Eq. 7.11).
  Steps are consecutive when their indices are; a gap in the indices passed to
  :meth:`Monitor.step` restarts the count. After an event the count restarts, so a
  deviation that persists fires again e steps later.
* Per-modality thresholds ε_m (7.3.4, Eqs. 7.9–7.10) are optional
  (``modality_thresholds``); a modality with its own threshold triggers on its own run of
  e steps. ``threshold=None`` monitors the modalities only.
* The measured quaternion is put on the hemisphere of the commanded one before the
  difference is taken (q and −q are the same orientation; the GMR mean has the sign of
  the demonstrations).
* ``exceeded`` of an event lists the modalities whose distance is above their threshold
  (ε_m, else ε) at the event step; ``dominant`` is the modality with the largest
  distance, the answer to "what went wrong" when no single modality is above ε.

Speed: the inverse Cholesky factors ``L(t)⁻¹`` (``Z = L Lᵀ``, so ``D² = ‖L⁻¹ (M − Y)‖²``)
of the full covariance and of every modality block are computed once, stacked into one
matrix per step, so a step is one small matrix-vector product and a few sums. A
numba-compiled kernel does the step, the threshold test and the counting in about 1 µs
(``benchmarks/bench_monitoring.py``); without numba a numpy fallback gives the same
results in about 6 µs.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import math
import operator
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constants import SAMPLE_RATE
from ...demo.model import FORCE, GRASP, GRIPPER, POSITION, QUATERNION, TORQUE

if TYPE_CHECKING:
    from .action import ProbabilisticAction

__all__ = [
    "DEFAULT_CONSECUTIVE",
    "DEFAULT_THRESHOLD",
    "MODALITIES",
    "AnomalyEvent",
    "MahalanobisFactors",
    "Monitor",
    "MonitorDistances",
    "backend",
    "mahalanobis",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Columns = slice | int | Sequence[int]

DEFAULT_THRESHOLD = 6.0
"""ε, thesis 7.2.5 (ε = 6 in the peg-in-hole and weight-sorting experiments)."""
DEFAULT_CONSECUTIVE = 30
"""e, thesis 7.3.4: 30 samples = 0.6 s at 50 Hz."""

MODALITIES: Mapping[str, Columns] = MappingProxyType(
    {
        "p": POSITION,
        "o": QUATERNION,
        "f": FORCE,
        "tau": TORQUE,
        "g": GRIPPER,
        "h": GRASP,
    }
)
"""The monitored modalities and their columns: position ``D_p``, orientation ``D_o``,
force ``D_f`` (thesis 7.2.5: with the sub-matrix ``Z_f,f`` of ``Z_w,w``), torque
``D_tau``, gripper finger distance ``D_g`` and grasp status ``D_h``."""

TOTAL = "M"
"""The key of ``D_M`` (Eq. 7.2, the whole state) among the distances."""


def mahalanobis(state: ArrayLike, mean: ArrayLike, covariance: ArrayLike) -> float:
    """``D_M`` of Eq. 7.2 for one state, by a linear solve (the reference formula).

    Args:
        state: (D,) measured state ``M``.
        mean: (D,) commanded state ``Y``.
        covariance: (D, D) symmetric positive definite ``Z``.
    """
    x = np.asarray(state, dtype=np.float64)
    y = np.asarray(mean, dtype=np.float64)
    z = np.asarray(covariance, dtype=np.float64)
    diff = x - y
    return math.sqrt(float(diff @ np.linalg.solve(z, diff)))


# ---------------------------------------------------------------------------------------
# kernels (plain Python, compiled with numba on first use; numpy fallback below)


def _step_kernel(
    x: FloatArray,
    mean: FloatArray,
    stack: FloatArray,
    t: int,
    qa: int,
    qb: int,
    starts: IntArray,
    thresholds: FloatArray,
    counts: IntArray,
    out: FloatArray,
) -> int:
    """Distances of state ``x`` at step ``t`` into ``out``, update ``counts``, return
    the longest current run of exceeding steps (over the criteria)."""
    d = x.shape[0]
    diff = np.empty(d)
    dot = 0.0
    for j in range(qa, qb):
        dot += x[j] * mean[t, j]
    for j in range(d):
        diff[j] = x[j] - mean[t, j]
    if dot < 0.0:
        for j in range(qa, qb):
            diff[j] = -x[j] - mean[t, j]
    longest = 0
    for g in range(starts.shape[0] - 1):
        acc = 0.0
        for r in range(starts[g], starts[g + 1]):
            s = 0.0
            for j in range(d):
                s += stack[t, r, j] * diff[j]
            acc += s * s
        value = math.sqrt(acc)
        out[g] = value
        if value > thresholds[g]:
            counts[g] += 1
        else:
            counts[g] = 0
        if counts[g] > longest:
            longest = counts[g]
    return longest


def _step_numpy(
    x: FloatArray,
    mean: FloatArray,
    stack: FloatArray,
    t: int,
    qa: int,
    qb: int,
    starts: IntArray,
    thresholds: FloatArray,
    counts: IntArray,
    out: FloatArray,
) -> int:
    """:func:`_step_kernel` in numpy."""
    y = mean[t]
    diff = x - y
    if qb > qa and float(x[qa:qb] @ y[qa:qb]) < 0.0:
        diff[qa:qb] = -x[qa:qb] - y[qa:qb]
    v = stack[t] @ diff
    np.sqrt(np.add.reduceat(v * v, starts[:-1]), out=out)
    above = out > thresholds
    counts[above] += 1
    counts[~above] = 0
    return int(counts.max())


_log = logging.getLogger(__name__)


@functools.cache
def _numba_step() -> Callable[..., int] | None:
    """The compiled step kernel, or None when numba is not importable."""
    try:
        import numba
    except ImportError:
        return None
    try:
        return numba.njit(cache=True, nogil=True)(_step_kernel)
    except RuntimeError as exc:  # no writable cache directory
        _log.info("monitor kernel compiled without numba's disk cache: %s", exc)
        return numba.njit(cache=False, nogil=True)(_step_kernel)


_force_numpy = False


def _kernel() -> Callable[..., int]:
    if _force_numpy:
        return _step_numpy
    compiled = _numba_step()
    return _step_numpy if compiled is None else compiled


def backend() -> str:
    """``"numba"`` when the compiled step kernel is used, else ``"numpy"``."""
    return "numpy" if _force_numpy or _numba_step() is None else "numba"


@contextlib.contextmanager
def _numpy_fallback() -> Iterator[None]:
    """Monitors created inside the block use the numpy kernel (tests, benchmarks)."""
    global _force_numpy
    before, _force_numpy = _force_numpy, True
    try:
        yield
    finally:
        _force_numpy = before


# ---------------------------------------------------------------------------------------
# factors


def _columns(columns: Columns, width: int, name: str) -> IntArray:
    if isinstance(columns, slice):
        idx = np.arange(width)[columns]
    elif isinstance(columns, int | np.integer) and not isinstance(columns, bool):
        idx = np.array([int(columns)])
    else:
        idx = np.asarray(list(columns), dtype=np.int64)  # type: ignore[arg-type]
    if idx.size == 0 or np.any(idx < 0) or np.any(idx >= width):
        raise ValueError(f"modality {name!r}: columns {columns!r} are not within 0 … {width - 1}")
    if len(set(idx.tolist())) != idx.size:
        raise ValueError(f"modality {name!r}: repeated columns {columns!r}")
    return idx.astype(np.int64)


def _inverse_cholesky(cov: FloatArray, what: str) -> FloatArray:
    """``L⁻¹`` for every step, ``cov = L Lᵀ``; a ValueError names the first bad step."""
    try:
        low = np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        for t in range(len(cov)):
            try:
                np.linalg.cholesky(cov[t])
            except np.linalg.LinAlgError:
                raise ValueError(
                    f"the covariance {what} at step {t} is not positive definite "
                    "(regularise it: ProbabilisticAction's noise_std / relative_ridge)"
                ) from None
        raise  # pragma: no cover - batched and per-step Cholesky disagree
    return np.asarray(np.linalg.inv(low), dtype=np.float64)


@dataclass(frozen=True)
class MonitorDistances:
    """Distances of a series of states (offline, :meth:`MahalanobisFactors.distances`).

    Attributes:
        indices: (K,) the trajectory steps compared.
        total: (K,) ``D_M`` (Eq. 7.2).
        modalities: per modality name, (K,) ``D_m``.
    """

    indices: IntArray
    total: FloatArray
    modalities: Mapping[str, FloatArray]

    def __getitem__(self, name: str) -> FloatArray:
        """``"M"`` for ``D_M``, else a modality name."""
        return self.total if name == TOTAL else self.modalities[name]


class MahalanobisFactors:
    """Precomputed inverse Cholesky factors of ``Z(t)`` and of its modality blocks.

    The immutable part of a monitor, shared by every :class:`Monitor` of one solution and
    used by the scheduler for Eqs. 7.5–7.7.

    Args:
        mean: (N, D) commanded trajectory ``Y``.
        covariance: (N, D, D) symmetric positive definite ``Z``.
        modalities: name → columns (a slice, a column or a list of columns) of each
            modality distance; :data:`MODALITIES` by default (15 columns).
        quaternion: the quaternion columns (a slice of 4 adjacent columns), or None.
        sample_rate: Hz, for the times of events.

    Raises:
        ValueError: shapes, non-finite values, a covariance that is not positive
            definite (named by step), bad modality columns.
    """

    def __init__(
        self,
        mean: ArrayLike,
        covariance: ArrayLike,
        *,
        modalities: Mapping[str, Columns] | None = None,
        quaternion: slice | None = QUATERNION,
        sample_rate: float = SAMPLE_RATE,
    ) -> None:
        y = np.array(mean, dtype=np.float64)
        z = np.asarray(covariance, dtype=np.float64)
        if y.ndim != 2 or y.shape[0] < 1:
            raise ValueError(f"mean must have shape (N, D), got {y.shape}")
        n, d = y.shape
        if z.shape != (n, d, d):
            raise ValueError(f"covariance must have shape ({n}, {d}, {d}), got {z.shape}")
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
            raise ValueError("mean and covariance must be finite")
        if not (math.isfinite(sample_rate) and sample_rate > 0):
            raise ValueError(f"sample_rate must be > 0, got {sample_rate!r}")
        mods = dict(MODALITIES if modalities is None else modalities)
        if TOTAL in mods:
            raise ValueError(f"{TOTAL!r} names D_M (the whole state), not a modality")
        qa = qb = 0
        if quaternion is not None:
            q_idx = np.arange(d)[quaternion]
            if q_idx.size != 4 or np.any(np.diff(q_idx) != 1):
                raise ValueError(
                    f"quaternion {quaternion!r} must select 4 adjacent of the {d} columns"
                )
            qa, qb = int(q_idx[0]), int(q_idx[-1]) + 1
        blocks = [_inverse_cholesky(z, "Z")]
        sizes = [d]
        for name, cols in mods.items():
            idx = _columns(cols, d, name)
            inv = _inverse_cholesky(z[:, idx[:, None], idx[None, :]], f"block {name!r}")
            embedded = np.zeros((n, idx.size, d))
            embedded[:, :, idx] = inv
            blocks.append(embedded)
            sizes.append(idx.size)
        self.mean: FloatArray = y
        self.covariance: FloatArray = np.array(z)
        self.names: tuple[str, ...] = tuple(mods)
        self.columns: Mapping[str, IntArray] = MappingProxyType(
            {name: _columns(cols, d, name) for name, cols in mods.items()}
        )
        self.sample_rate = float(sample_rate)
        self.quaternion = quaternion
        self._stack = np.ascontiguousarray(np.concatenate(blocks, axis=1))
        self._starts = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self._qa, self._qb = qa, qb
        for arr in (self.mean, self.covariance, self._stack, self._starts):
            arr.setflags(write=False)

    @classmethod
    def from_action(
        cls,
        action: ProbabilisticAction,
        *,
        modalities: Mapping[str, Columns] | None = None,
    ) -> MahalanobisFactors:
        """The factors of a learned action's ``Y_s`` and ``Z_s`` (thesis 7.2.3)."""
        action._check_fitted()
        return cls(
            action.mean_,
            action.covariance_,
            modalities=modalities,
            quaternion=action.quaternion,
            sample_rate=float(action.sample_rate),
        )

    @property
    def n_samples(self) -> int:
        """N, the steps of the trajectory."""
        return int(self.mean.shape[0])

    @property
    def width(self) -> int:
        """D, the columns of a state."""
        return int(self.mean.shape[1])

    def _diff(self, states: FloatArray, indices: IntArray) -> FloatArray:
        """``states − mean[indices]`` with each measured quaternion on the mean's side."""
        y = self.mean[indices]
        diff = states - y
        qa, qb = self._qa, self._qb
        if qb > qa:
            flip = np.sum(states[:, qa:qb] * y[:, qa:qb], axis=1) < 0.0
            diff[flip, qa:qb] = -states[flip, qa:qb] - y[flip, qa:qb]
        return diff

    def _states(self, states: ArrayLike) -> FloatArray:
        x = np.asarray(states, dtype=np.float64)
        if x.ndim == 1:
            x = x[None, :]
        if x.ndim != 2 or x.shape[1] != self.width:
            raise ValueError(f"states must have shape (K, {self.width}), got {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ValueError("states contain NaN or inf")
        return x

    def distances(self, states: ArrayLike, indices: ArrayLike | None = None) -> MonitorDistances:
        """``D_M`` and every ``D_m`` of a series of states, vectorised (offline plots).

        Args:
            states: (K, D) measured states.
            indices: (K,) the trajectory step of each state; default ``0 … K − 1``.

        Raises:
            ValueError: wrong shapes, NaN/inf, indices outside ``0 … N − 1``.
        """
        x = self._states(states)
        idx = self._indices(indices, len(x))
        v = np.einsum("krd,kd->kr", self._stack[idx], self._diff(x, idx))
        d = np.sqrt(np.add.reduceat(v * v, self._starts[:-1], axis=1))
        mods = {name: d[:, g + 1].copy() for g, name in enumerate(self.names)}
        return MonitorDistances(indices=idx, total=d[:, 0].copy(), modalities=mods)

    def _indices(self, indices: ArrayLike | None, count: int) -> IntArray:
        if indices is None:
            if count > self.n_samples:
                raise ValueError(
                    f"{count} states for a trajectory of {self.n_samples} steps: give indices"
                )
            return np.arange(count, dtype=np.int64)
        idx = np.asarray(indices)
        if idx.shape != (count,) or idx.dtype.kind not in "iu":
            raise ValueError(f"indices must be {count} integers, got {idx.dtype} {idx.shape}")
        if count and (idx.min() < 0 or idx.max() >= self.n_samples):
            raise ValueError(f"indices must lie in 0 … {self.n_samples - 1}")
        return idx.astype(np.int64)

    def squared_to_all(self, state: ArrayLike) -> FloatArray:
        """``(Y(t) − x) Z(t)⁻¹ (Y(t) − x)ᵀ`` for every step t, shape (N,) (Eqs. 7.5, 7.7)."""
        x = self._states(state)[0]
        n, d = self.n_samples, self.width
        diff = self._diff(np.broadcast_to(x, (n, d)), np.arange(n))
        v = np.einsum("nrd,nd->nr", self._stack[:, :d, :], diff)
        return np.asarray(np.einsum("nr,nr->n", v, v), dtype=np.float64)


# ---------------------------------------------------------------------------------------
# events and the online monitor


@dataclass(frozen=True)
class AnomalyEvent:
    """An anomaly: a distance above its threshold for e consecutive steps (7.1.6).

    Attributes:
        index: the trajectory step t = e at which the event fired.
        onset_index: the first step of the run above the threshold (t_thresh, Eq. 7.11).
        time: ``index / sample_rate``, s (time within the solution's trajectory).
        state: the measured erroneous state ``x_e`` (a read-only copy).
        commanded: the commanded state ``Y(t)`` at that step (a read-only copy).
        distance: ``D_M`` at the event step.
        modality_distances: ``D_m`` of every modality at the event step.
        exceeded: the modalities above their threshold at the event step.
        triggered_by: the criteria whose run reached e steps (``"M"`` and/or modalities).
        dominant: the modality with the largest distance.
        solution: the name of the monitored solution, if the monitor has one.
    """

    index: int
    onset_index: int
    time: float
    state: FloatArray = field(repr=False)
    commanded: FloatArray = field(repr=False)
    distance: float
    modality_distances: Mapping[str, float]
    exceeded: tuple[str, ...]
    triggered_by: tuple[str, ...]
    dominant: str
    solution: str | None = None


class Monitor:
    """Online anomaly detection for one solution (thesis 7.1.6, 7.2.5, 7.3.4).

    Args:
        factors: the solution's :class:`MahalanobisFactors`, or a fitted
            :class:`~.action.ProbabilisticAction` (factored here).
        threshold: ε for ``D_M`` (Eq. 7.2); ``None``: only the modality thresholds;
            ``math.inf``: distances are computed but never raise an anomaly (execution
            without monitoring, the baseline of thesis 7.2.5).
        consecutive: e, the number of consecutive steps above a threshold that raise an
            anomaly (≥ 1).
        modality_thresholds: optional ε_m per modality name (7.3.4).
        solution: a name copied into the events.

    ``step`` costs about 1 µs with numba (see the module docstring); it allocates only
    when it returns an event.
    """

    def __init__(
        self,
        factors: MahalanobisFactors | ProbabilisticAction,
        *,
        threshold: float | None = DEFAULT_THRESHOLD,
        consecutive: int = DEFAULT_CONSECUTIVE,
        modality_thresholds: Mapping[str, float] | None = None,
        solution: str | None = None,
    ) -> None:
        if not isinstance(factors, MahalanobisFactors):
            factors = MahalanobisFactors.from_action(factors)
        if (
            isinstance(consecutive, bool)
            or not isinstance(consecutive, int | np.integer)
            or consecutive < 1
        ):
            raise ValueError(f"consecutive (e) must be an integer >= 1, got {consecutive!r}")
        thresholds = np.full(1 + len(factors.names), np.inf)
        if threshold is not None and threshold != math.inf:
            thresholds[0] = _threshold(threshold, "threshold")
        for name, value in (modality_thresholds or {}).items():
            if name not in factors.names:
                raise ValueError(f"unknown modality {name!r}: use {list(factors.names)}")
            thresholds[1 + factors.names.index(name)] = _threshold(value, f"threshold of {name}")
        if threshold is None and np.all(np.isinf(thresholds)):
            raise ValueError("nothing to monitor: give a threshold or modality_thresholds")
        self.factors = factors
        self.threshold = threshold
        self.consecutive = int(consecutive)
        self.modality_thresholds: Mapping[str, float] = MappingProxyType(
            dict(modality_thresholds or {})
        )
        self.solution = solution
        self._thresholds = thresholds
        self._report = np.where(np.isinf(thresholds[1:]), thresholds[0], thresholds[1:])
        self._counts = np.zeros(len(thresholds), np.int64)
        self._out = np.zeros(len(thresholds))
        self._kernel = _kernel()
        self._last = -2
        self._mean = factors.mean
        self._stack = factors._stack
        self._starts = factors._starts
        self._qa, self._qb = factors._qa, factors._qb
        self._n = factors.n_samples
        self._shape = (factors.width,)

    def reset(self) -> None:
        """Forget the current run of exceeding steps."""
        self._counts[:] = 0
        self._last = -2

    @property
    def last_distances(self) -> FloatArray:
        """``[D_M, D_m …]`` of the last :meth:`step` (a copy; order of ``factors.names``)."""
        return self._out.copy()

    @property
    def count(self) -> int:
        """The longest current run of consecutive exceeding steps."""
        return int(self._counts.max())

    def step(self, state: ArrayLike, index: int) -> AnomalyEvent | None:
        """Compare the measured ``state`` with the commanded state of step ``index``.

        Args:
            state: (D,) measured state ``M(t)``.
            index: the trajectory step t, ``0 … N − 1``.

        Returns:
            An :class:`AnomalyEvent` on the e-th consecutive step above a threshold, else
            None.

        Raises:
            ValueError: a state of the wrong shape or with NaN/inf, an index outside the
                trajectory.
        """
        x = np.asarray(state, dtype=np.float64)
        if x.shape != self._shape:
            raise ValueError(f"state must have shape {self._shape}, got {x.shape}")
        index = operator.index(index)  # an int, not a float
        if not 0 <= index < self._n:
            raise ValueError(f"index {index} is outside the trajectory (0 … {self._n - 1})")
        if index != self._last + 1:
            self._counts[:] = 0
        self._last = index
        longest = self._kernel(
            x,
            self._mean,
            self._stack,
            index,
            self._qa,
            self._qb,
            self._starts,
            self._thresholds,
            self._counts,
            self._out,
        )
        if not math.isfinite(self._out[0]):
            self._counts[:] = 0
            raise ValueError("state contains NaN or inf")
        if longest < self.consecutive:
            return None
        return self._event(x, index)

    def _event(self, x: FloatArray, index: int) -> AnomalyEvent:
        names = self.factors.names
        out = self._out
        counts = self._counts
        triggered = tuple(
            TOTAL if g == 0 else names[g - 1]
            for g in range(len(counts))
            if counts[g] >= self.consecutive
        )
        run = int(max(counts[g] for g in range(len(counts)) if counts[g] >= self.consecutive))
        mods = {name: float(out[g + 1]) for g, name in enumerate(names)}
        exceeded = tuple(name for g, name in enumerate(names) if out[g + 1] > self._report[g])
        dominant = max(mods, key=mods.__getitem__) if mods else TOTAL
        state = x.copy()
        commanded = np.array(self._mean[index])
        state.setflags(write=False)
        commanded.setflags(write=False)
        self._counts[:] = 0
        return AnomalyEvent(
            index=index,
            onset_index=index - run + 1,
            time=index / self.factors.sample_rate,
            state=state,
            commanded=commanded,
            distance=float(out[0]),
            modality_distances=MappingProxyType(mods),
            exceeded=exceeded,
            triggered_by=triggered,
            dominant=dominant,
            solution=self.solution,
        )

    def distances(self, states: ArrayLike, indices: ArrayLike | None = None) -> MonitorDistances:
        """Vectorised distances of a series of states (:meth:`MahalanobisFactors.distances`)."""
        return self.factors.distances(states, indices)

    def scan(self, states: ArrayLike, indices: ArrayLike | None = None) -> AnomalyEvent | None:
        """The first event of a recorded run, stepping through ``states`` (offline).

        Starts from a reset monitor and leaves it reset.
        """
        x = self.factors._states(states)
        idx = self.factors._indices(indices, len(x))
        self.reset()
        try:
            for k in range(len(x)):
                event = self.step(x[k], int(idx[k]))
                if event is not None:
                    return event
            return None
        finally:
            self.reset()


def _threshold(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return v
