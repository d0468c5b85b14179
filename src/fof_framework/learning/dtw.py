"""Multivariate dynamic time warping (DTW) of demonstration time series.

The thesis uses DTW twice:

* 6.2.2 "Pre-Processing" (task segmentation): the DTW distances of all pairs of trials
  give the *medoid* trial (minimum sum of squared distances to the others), and every
  trial is warped onto the medoid's time axis (:func:`medoid`, :func:`align_to`);
* 7.2.2 "Clustering" (multiple solutions): the pairwise DTW distance matrix of the
  standardised demonstrations feeds single-linkage hierarchical clustering, and the
  demonstrations of each cluster are realigned with the cluster's medoid
  (:func:`dtw_matrix`, :func:`medoid_from_distances`, :func:`align_to`).

Conventions (those of ``tslearn.metrics.dtw``, so values are comparable):

* a time series is a 2-D float array of shape ``(n_samples, n_features)``; rows are
  samples, columns are channels (*dependent* multivariate DTW: one warping path for all
  channels, thesis 2.4.3 [131]);
* the local cost of matching sample ``x[i]`` with ``y[j]`` is the squared Euclidean
  distance ``sum_k (x[i, k] - y[j, k])**2``;
* steps are ``(i+1, j+1)``, ``(i+1, j)`` and ``(i, j+1)``; the path runs from ``(0, 0)``
  to ``(n-1, m-1)``;
* the DTW *distance* is the square root of the minimal accumulated cost along a path.

Band (Sakoe–Chiba global constraint), argument ``band`` of every function:

* ``None``: no constraint;
* an ``int`` ``r >= 0``: a radius in samples;
* a ``float`` in ``(0, 1]``: a fraction of the longer series, ``r = ceil(band * max(n, m))``
  (``1.0`` is the full matrix).

For equal lengths the band is the usual ``|i - j| <= r`` (identical to tslearn's
``sakoe_chiba_radius``; ``r = 0`` is the sample-wise Euclidean distance). For unequal
lengths it is *slanted*: it follows the straight line from ``(0, 0)`` to ``(n-1, m-1)``
and its half-width is ``r`` samples of the longer series, scaled to the shorter axis and
rounded outwards. With ``n >= m`` row ``i`` admits the columns
``floor((i - r)(m-1)/(n-1)) <= j <= ceil((i + r)(m-1)/(n-1))`` (clipped to ``[0, m-1]``);
with ``n < m`` the same rule holds with the roles of rows and columns swapped. The end
``(n-1, m-1)`` is therefore always reachable, even for ``r = 0``, and the band of
``(y, x)`` is the transpose of the band of ``(x, y)``, so the distance is symmetric.
(tslearn instead widens a diagonal band by ``|n - m|``; its banded values equal ours only
for equal lengths.)

Implementation: with numba installed the kernels are compiled on first use
(``@njit(cache=True, nogil=True)``; the compilation takes about 0.6 s once, later
processes load it from numba's disk cache in about 0.15 s) and :func:`dtw_matrix` runs
pairs in threads (the kernels release the GIL). Without numba a pure-numpy implementation
(anti-diagonal wavefront) gives bit-identical results, 50-100x slower. :func:`backend`
tells which one is in use. Memory: a distance needs ``O(m)``; a path stores one byte
(numba) or nine bytes (numpy) per band cell, i.e. ``n * m`` bytes without a band.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import math
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "align_to",
    "backend",
    "dtw_distance",
    "dtw_matrix",
    "dtw_path",
    "medoid",
    "medoid_from_distances",
]

Band = int | float | None
"""``None``, a radius in samples (``int >= 0``) or a fraction of the longer length."""

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_INF = math.inf


# ---------------------------------------------------------------------------------------
# input checks


def _as_series(value: ArrayLike, name: str) -> FloatArray:
    """``value`` as a C-contiguous float64 array of shape (n, d), or a ValueError."""
    try:
        arr = np.asarray(value)
    except ValueError as exc:  # ragged nested lists
        raise ValueError(
            f"{name} must be an array of shape (n_samples, n_features): {exc}"
        ) from None
    if arr.dtype.kind == "c":
        raise ValueError(f"{name} must be real-valued, got dtype {arr.dtype}")
    if arr.dtype.kind not in "biuf":
        try:
            arr = arr.astype(np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be numeric, got dtype {arr.dtype}") from None
    if arr.ndim != 2:
        hint = " (a univariate series is x.reshape(-1, 1))" if arr.ndim == 1 else ""
        raise ValueError(
            f"{name} must be a 2-D array of shape (n_samples, n_features), "
            f"got {arr.ndim}-D shape {arr.shape}{hint}"
        )
    if arr.shape[0] == 0:
        raise ValueError(f"{name} is empty: shape {arr.shape} has no samples")
    if arr.shape[1] == 0:
        raise ValueError(f"{name} has no features: shape {arr.shape}")
    out = np.ascontiguousarray(arr, dtype=np.float64)
    if not out.flags.writeable:  # numba would compile (and cache) a read-only variant
        out = out.copy()
    finite = np.isfinite(out)
    if not finite.all():
        i, k = (int(v) for v in np.argwhere(~finite)[0])
        raise ValueError(
            f"{name} contains NaN or inf (first at sample {i}, feature {k}: {out[i, k]})"
        )
    return out


def _same_features(x: FloatArray, y: FloatArray, xname: str, yname: str) -> None:
    if x.shape[1] != y.shape[1]:
        raise ValueError(
            f"{xname} has {x.shape[1]} features but {yname} has {y.shape[1]}: "
            "both series need the same number of columns"
        )


def _check_band(band: object) -> Band:
    """Validate ``band`` (see the module docstring); return it unchanged."""
    if band is None:
        return None
    if isinstance(band, bool | np.bool_):
        raise ValueError(f"band must be None, an int >= 0 or a float in (0, 1], got {band!r}")
    if isinstance(band, int | np.integer):
        if band < 0:
            raise ValueError(f"band radius must be >= 0 samples, got {band}")
        return int(band)
    if isinstance(band, float | np.floating):
        if not (math.isfinite(band) and 0.0 < band <= 1.0):
            raise ValueError(
                f"band as a float is a fraction of the longer length and must be in (0, 1], "
                f"got {band!r} (use an int for a radius in samples, e.g. band=0)"
            )
        return float(band)
    raise ValueError(
        f"band must be None, an int >= 0 or a float in (0, 1], got {type(band).__name__}"
    )


def _radius(band: Band, n: int, m: int) -> int | None:
    """The radius in samples for series of lengths ``n`` and ``m`` (None: unbanded)."""
    if band is None:
        return None
    if isinstance(band, float):
        # round() keeps e.g. 0.1 * 1000 = 100.00000000000001 from becoming 101
        return math.ceil(round(band * max(n, m), 9))
    return band


def _window(n: int, m: int, radius: int | None) -> tuple[IntArray, IntArray]:
    """Admissible columns ``lo[i] <= j <= hi[i]`` of every row (see the module docstring).

    Both bounds are non-decreasing, ``lo[0] = 0``, ``hi[-1] = m - 1`` and
    ``lo[i + 1] <= hi[i] + 1``, so a monotone, contiguous path always exists.
    """
    if radius is None or radius >= max(n, m) - 1:
        return np.zeros(n, np.int64), np.full(n, m - 1, np.int64)
    if n >= m:
        # rows are the longer axis: exact integer floor/ceil of (i -+ r) * (m-1)/(n-1)
        i = np.arange(n, dtype=np.int64)
        span, long = m - 1, max(n - 1, 1)
        lo = ((i - radius) * span) // long
        hi = -((-(i + radius) * span) // long)
        return np.clip(lo, 0, m - 1), np.clip(hi, 0, m - 1)
    # columns are the longer axis: the column windows by the same rule, then per row
    # the columns whose window holds it (contiguous since both bounds are monotone)
    j = np.arange(m, dtype=np.int64)
    span, long = n - 1, m - 1
    clo = np.clip(((j - radius) * span) // long, 0, n - 1)
    chi = np.clip(-((-(j + radius) * span) // long), 0, n - 1)
    rows = np.arange(n, dtype=np.int64)
    lo = np.searchsorted(chi, rows, side="left").astype(np.int64)
    hi = (np.searchsorted(clo, rows, side="right") - 1).astype(np.int64)
    return lo, hi


# ---------------------------------------------------------------------------------------
# kernels. Plain Python here; compiled with numba by _numba_kernels() when it is
# importable. The numpy fallback below computes the same floating-point operations in the
# same order, so both give identical results.


def _accumulate_kernel(
    x: FloatArray,
    yt: FloatArray,
    lo: IntArray,
    hi: IntArray,
    offsets: IntArray,
    dirs: NDArray[np.uint8],
    record: bool,
) -> float:
    """Minimal accumulated cost; with ``record`` also the step into every band cell.

    ``x``: (n, d); ``yt``: the other series transposed, (d, m), C-contiguous. ``dirs``
    (one byte per band cell, row ``i`` at ``offsets[i]``) gets 0 = from (i-1, j-1),
    1 = from (i-1, j), 2 = from (i, j-1); ties prefer that order (as tslearn).
    """
    n, d = x.shape
    m = yt.shape[1]
    inf = np.inf
    row = np.full(m + 1, inf)  # row[j + 1] = D[i - 1, j] while row i is computed
    row[0] = 0.0  # D[-1, -1]: the virtual start
    cost = np.empty(m)
    for i in range(n):
        a = lo[i]
        w = hi[i] + 1 - a
        # local costs of row i, vectorised over j, features summed in order 0..d-1
        xr = x[i]
        r0 = yt[0, a : a + w]
        t0 = xr[0]
        for j in range(w):
            t = t0 - r0[j]
            cost[j] = t * t
        for k in range(1, d):
            r = yt[k, a : a + w]
            xv = xr[k]
            for j in range(w):
                t = xv - r[j]
                cost[j] = cost[j] + t * t
        diag = row[a]  # D[i - 1, a - 1]
        row[a] = inf  # D[i, a - 1] is outside the band
        left = inf
        if record:
            base = offsets[i]
            for j in range(w):
                up = row[a + j + 1]
                # branch-free: the minimum and which one, diagonal first on ties
                first = diag <= up
                best = diag if first else up
                step = 0 if first else 1
                if left < best:
                    best = left
                    step = 2
                dirs[base + j] = step
                diag = up
                left = cost[j] + best
                row[a + j + 1] = left
        else:
            for j in range(w):
                up = row[a + j + 1]
                best = diag if diag <= up else up
                if left < best:
                    best = left
                diag = up
                left = cost[j] + best
                row[a + j + 1] = left
    return float(row[m])


def _backtrack_kernel(
    dirs: NDArray[np.uint8], offsets: IntArray, lo: IntArray, n: int, m: int
) -> IntArray:
    """The warping path, shape (k, 2), from the recorded steps."""
    path = np.empty((n + m - 1, 2), np.int64)
    i = n - 1
    j = m - 1
    k = n + m - 2
    path[k, 0] = i
    path[k, 1] = j
    while i > 0 or j > 0:
        step = dirs[offsets[i] + j - lo[i]]
        if step == 0:
            i -= 1
            j -= 1
        elif step == 1:
            i -= 1
        else:
            j -= 1
        k -= 1
        path[k, 0] = i
        path[k, 1] = j
    return path[k:].copy()


def _accumulate_numpy(
    x: FloatArray,
    y: FloatArray,
    lo: IntArray,
    hi: IntArray,
    offsets: IntArray,
    dirs: NDArray[np.uint8],
    record: bool,
) -> float:
    """:func:`_accumulate_kernel` in numpy: one vectorised step per anti-diagonal.

    Cells on the anti-diagonal ``i + j = s`` depend only on the two before it; their band
    cells form one run of rows (``lo[i] + i`` and ``hi[i] + i`` are increasing). The
    accumulated costs are kept per band cell (row ``i`` at ``offsets[i]``).
    """
    n, d = x.shape
    m = y.shape[0]
    acc = np.empty(int(offsets[-1]))
    rows = np.arange(n, dtype=np.int64)
    row_first = lo + rows  # row i has band cells on the anti-diagonals
    row_last = hi + rows  # row_first[i] <= s <= row_last[i] (both increasing)

    def previous(ii: IntArray, jj: IntArray) -> FloatArray:
        """Accumulated cost at (ii, jj); inf outside the band, 0 at (-1, -1)."""
        iic = np.maximum(ii, 0)
        inside = (ii >= 0) & (jj >= lo[iic]) & (jj <= hi[iic])
        idx = np.where(inside, offsets[iic] + jj - lo[iic], 0)
        out = np.where(inside, acc[idx], _INF)
        out[(ii < 0) & (jj < 0)] = 0.0
        return out

    for s in range(n + m - 1):
        i0 = int(np.searchsorted(row_last, s, side="left"))
        i1 = int(np.searchsorted(row_first, s, side="right"))
        ii = rows[i0:i1]
        jj = s - ii
        xs = x[ii]
        ys = y[jj]
        t = xs[:, 0] - ys[:, 0]
        cost = t * t
        for k in range(1, d):
            t = xs[:, k] - ys[:, k]
            cost = cost + t * t
        diag = previous(ii - 1, jj - 1)
        up = previous(ii - 1, jj)
        left = previous(ii, jj - 1)
        best = np.minimum(np.minimum(diag, up), left)
        idx = offsets[ii] + jj - lo[ii]
        acc[idx] = cost + best
        if record:
            dirs[idx] = np.where((diag <= up) & (diag <= left), 0, np.where(up <= left, 1, 2))
    return float(acc[-1])


@dataclass(frozen=True)
class _Kernels:
    accumulate: Callable[..., float]
    backtrack: Callable[..., IntArray]


_log = logging.getLogger(__name__)


def _jit(numba: Any, func: Callable[..., Any]) -> Callable[..., Any]:
    """``numba.njit(cache=True, nogil=True)(func)``; without a writable cache, no cache.

    numba caches next to the source (``__pycache__``) or, where that is read-only (an
    installed package), silently in the user's cache directory (``NUMBA_CACHE_DIR``, else
    ``~/.cache/numba``). Where neither is writable ``cache=True`` raises RuntimeError
    ("no locator available"); then the kernels are compiled without the disk cache, once
    per process, and that is logged (INFO), not warned.
    """
    try:
        return numba.njit(cache=True, nogil=True)(func)
    except RuntimeError as exc:
        _log.info("DTW kernel %s compiled without numba's disk cache: %s", func.__name__, exc)
        return numba.njit(cache=False, nogil=True)(func)


@functools.cache
def _numba_kernels() -> _Kernels | None:
    """The compiled kernels, or None when numba is not importable (numpy fallback).

    numba is imported here, on first use, not when this module is imported.
    """
    try:
        import numba
    except ImportError:
        return None
    return _Kernels(
        accumulate=_jit(numba, _accumulate_kernel), backtrack=_jit(numba, _backtrack_kernel)
    )


_force_numpy = False


def _kernels() -> _Kernels | None:
    """The kernels in use: numba's, or None for the numpy fallback."""
    return None if _force_numpy else _numba_kernels()


@contextlib.contextmanager
def _numpy_fallback() -> Iterator[None]:
    """Use the numpy fallback inside the block, as without numba (tests, benchmarks).

    Not thread-safe: it switches the module for every thread.
    """
    global _force_numpy
    before, _force_numpy = _force_numpy, True
    try:
        yield
    finally:
        _force_numpy = before


def backend() -> str:
    """``"numba"`` when the compiled kernels are used, else ``"numpy"`` (the fallback)."""
    return "numba" if _kernels() is not None else "numpy"


# ---------------------------------------------------------------------------------------
# one pair


def _offsets(lo: IntArray, hi: IntArray) -> IntArray:
    offsets = np.zeros(len(lo) + 1, np.int64)
    np.cumsum(hi - lo + 1, out=offsets[1:])
    return offsets


_NO_DIRS = np.zeros(0, np.uint8)


def _pair_cost(
    x: FloatArray, y: FloatArray, yt: FloatArray, band: Band, kernels: _Kernels | None
) -> float:
    """Accumulated cost (squared distance) of validated series."""
    n, m = len(x), len(y)
    lo, hi = _window(n, m, _radius(band, n, m))
    if kernels is not None:
        return kernels.accumulate(x, yt, lo, hi, lo, _NO_DIRS, False)
    return _accumulate_numpy(x, y, lo, hi, _offsets(lo, hi), _NO_DIRS, False)


def _pair_path(x: FloatArray, y: FloatArray, band: Band) -> tuple[IntArray, float]:
    kernels = _kernels()
    n, m = len(x), len(y)
    lo, hi = _window(n, m, _radius(band, n, m))
    offsets = _offsets(lo, hi)
    dirs = np.empty(int(offsets[-1]), np.uint8)
    if kernels is not None:
        yt = np.ascontiguousarray(y.T)
        cost = kernels.accumulate(x, yt, lo, hi, offsets, dirs, True)
        path = kernels.backtrack(dirs, offsets, lo, n, m)
    else:
        cost = _accumulate_numpy(x, y, lo, hi, offsets, dirs, True)
        path = _backtrack_kernel(dirs, offsets, lo, n, m)
    return path, math.sqrt(cost)


def dtw_distance(x: ArrayLike, y: ArrayLike, *, band: Band = None) -> float:
    """DTW distance of two multivariate time series (thesis 6.2.2, 7.2.2).

    Args:
        x: shape (n, d).
        y: shape (m, d), the same number of features ``d``.
        band: Sakoe–Chiba constraint: None, a radius in samples (int >= 0) or a fraction
            of the longer length (float in (0, 1]); see the module docstring.

    Returns:
        ``sqrt`` of the minimal accumulated squared Euclidean cost over warping paths
        (equal to ``tslearn.metrics.dtw(x, y)``); 0.0 for identical series.

    Raises:
        ValueError: not 2-D, no samples or no features, NaN/inf, different feature
            counts, or a bad ``band``.
    """
    xa = _as_series(x, "x")
    ya = _as_series(y, "y")
    _same_features(xa, ya, "x", "y")
    band = _check_band(band)
    kernels = _kernels()
    yt = np.ascontiguousarray(ya.T) if kernels is not None else ya
    return math.sqrt(_pair_cost(xa, ya, yt, band, kernels))


def dtw_path(x: ArrayLike, y: ArrayLike, *, band: Band = None) -> tuple[IntArray, float]:
    """Optimal warping path and DTW distance of two time series (thesis 6.2.2, 7.2.2).

    Args:
        x: shape (n, d).
        y: shape (m, d).
        band: as in :func:`dtw_distance`.

    Returns:
        ``(path, distance)``: ``path`` is an int64 array of shape (k, 2),
        ``max(n, m) <= k <= n + m - 1``, of index pairs ``(i, j)`` from ``(0, 0)`` to
        ``(n - 1, m - 1)``, each step one of (+1, +1), (+1, 0), (0, +1); ``distance`` is
        :func:`dtw_distance` ``(x, y)``. Ties between steps prefer the diagonal, then
        (+1, 0) (as tslearn).

    Raises:
        ValueError: as :func:`dtw_distance`.
    """
    xa = _as_series(x, "x")
    ya = _as_series(y, "y")
    _same_features(xa, ya, "x", "y")
    return _pair_path(xa, ya, _check_band(band))


# ---------------------------------------------------------------------------------------
# sets of series


def _as_set(series: Sequence[ArrayLike]) -> list[FloatArray]:
    if isinstance(series, np.ndarray) and series.ndim == 2:
        raise ValueError(
            f"series must be a sequence of (n_i, d) arrays, got one 2-D array of shape "
            f"{series.shape}; wrap a single series in a list"
        )
    if isinstance(series, str | bytes):
        raise ValueError("series must be a sequence of (n_i, d) arrays, got a string")
    arrays = [_as_series(s, f"series[{k}]") for k, s in enumerate(series)]
    if not arrays:
        raise ValueError("series is empty: need at least one time series")
    for k, s in enumerate(arrays[1:], start=1):
        _same_features(arrays[0], s, "series[0]", f"series[{k}]")
    return arrays


def _default_jobs() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


_MIN_THREADED_CELLS = 1e6


def dtw_matrix(
    series: Sequence[ArrayLike],
    *,
    band: Band = None,
    progress: Callable[[int, int], object] | None = None,
    n_jobs: int | None = None,
) -> FloatArray:
    """Pairwise DTW distance matrix of a set of time series (thesis 7.2.2, the matrix D_DTW).

    Only the pairs ``i < j`` are computed; the matrix is mirrored, its diagonal is 0.

    Args:
        series: ``k`` arrays of shape (n_i, d): lengths may differ, ``d`` may not (a 3-D
            array of shape (k, n, d) works too).
        band: as in :func:`dtw_distance`; a fraction applies to each pair's longer length.
        progress: called as ``progress(done, total)`` with the number of finished pairs,
            in the calling thread (after every pair when serial, else after each batch).
        n_jobs: threads for the pairs (numba backend only): None = the usable CPUs
            (serial when all pairs together have fewer than a million cells), 1 = serial
            in the calling thread.

    Returns:
        float64 array of shape (k, k), symmetric, zero diagonal; entry (i, j) equals
        ``dtw_distance(series[i], series[j], band=band)``.

    Raises:
        ValueError: no series, or a series that :func:`dtw_distance` rejects (named by its
            index, e.g. ``series[3]``), different feature counts, or a bad ``band``.
    """
    arrays = _as_set(series)
    band = _check_band(band)
    if n_jobs is not None and n_jobs < 1:
        raise ValueError(f"n_jobs must be >= 1 or None, got {n_jobs}")
    kernels = _kernels()
    count = len(arrays)
    transposed = [np.ascontiguousarray(s.T) for s in arrays] if kernels is not None else arrays
    pairs = [(i, j) for i in range(count) for j in range(i + 1, count)]
    total = len(pairs)
    out = np.zeros((count, count))

    def run(chunk: Sequence[tuple[int, int]]) -> list[float]:
        return [
            math.sqrt(_pair_cost(arrays[i], arrays[j], transposed[j], band, kernels))
            for i, j in chunk
        ]

    jobs = 1 if kernels is None else (n_jobs or _default_jobs())
    lengths = np.array([len(s) for s in arrays], dtype=np.float64)
    cells = (lengths.sum() ** 2 - (lengths**2).sum()) / 2  # of all pairs, unbanded
    if n_jobs is None and cells < _MIN_THREADED_CELLS:
        jobs = 1  # a few milliseconds of work: threads would cost more than they save
    jobs = min(jobs, total)
    if jobs <= 1:
        for done, (i, j) in enumerate(pairs, start=1):
            out[i, j] = out[j, i] = run([(i, j)])[0]
            if progress is not None:
                progress(done, total)
        return out
    size = max(1, math.ceil(total / (jobs * 8)))
    chunks = [pairs[start : start + size] for start in range(0, total, size)]
    done = 0
    with ThreadPoolExecutor(max_workers=jobs, thread_name_prefix="dtw") as pool:
        for chunk, values in zip(chunks, pool.map(run, chunks), strict=True):
            for (i, j), value in zip(chunk, values, strict=True):
                out[i, j] = out[j, i] = value
            done += len(chunk)
            if progress is not None:
                progress(done, total)
    return out


def medoid_from_distances(distances: ArrayLike) -> int:
    """Index of the medoid of a DTW distance matrix (thesis 6.2.2 and 7.2.2).

    The medoid minimises the sum of squared distances to all series,
    ``argmin_k sum_i d[i, k]**2`` (the thesis text of 6.2.2 says "minimum"; its printed
    formula's argmax is a typo). Ties go to the lowest index.

    Args:
        distances: square matrix (k, k) of distances, e.g. from :func:`dtw_matrix` (or
            its sub-matrix of one cluster, ``D[np.ix_(members, members)]``).

    Raises:
        ValueError: not a non-empty square matrix, or NaN/inf in it.
    """
    d = np.asarray(distances, dtype=np.float64)
    if d.ndim != 2 or d.shape[0] != d.shape[1] or d.shape[0] == 0:
        raise ValueError(f"distances must be a non-empty square (k, k) matrix, got {d.shape}")
    if not np.isfinite(d).all():
        raise ValueError("distances contain NaN or inf")
    return int(np.argmin((d**2).sum(axis=0)))


def medoid(series: Sequence[ArrayLike], *, band: Band = None) -> int:
    """Index of the medoid series: minimum sum of squared DTW distances to the others.

    The reference trial of thesis 6.2.2 ("Pre-Processing") and of each cluster in 7.2.2.
    Equal to ``medoid_from_distances(dtw_matrix(series, band=band))``.

    Args:
        series: ``k >= 1`` arrays of shape (n_i, d).
        band: as in :func:`dtw_distance`.

    Raises:
        ValueError: as :func:`dtw_matrix`.
    """
    return medoid_from_distances(dtw_matrix(series, band=band))


def align_to(reference: ArrayLike, series: ArrayLike, *, band: Band = None) -> FloatArray:
    """``series`` warped onto the time axis of ``reference`` (thesis 6.2.2, 7.2.2).

    For every reference index ``i`` the result holds the mean of the samples
    ``series[j]`` that the optimal warping path of ``dtw_path(reference, series)`` maps to
    ``i`` (every ``i`` occurs on the path at least once).

    Args:
        reference: shape (n, d), e.g. the medoid trial.
        series: shape (m, d).
        band: as in :func:`dtw_distance`.

    Returns:
        float64 array of shape (n, d), a new array (the inputs are not modified).

    Raises:
        ValueError: as :func:`dtw_distance` (arguments named ``reference`` and ``series``).
    """
    ref = _as_series(reference, "reference")
    ser = _as_series(series, "series")
    _same_features(ref, ser, "reference", "series")
    path, _ = _pair_path(ref, ser, _check_band(band))
    starts = np.flatnonzero(np.r_[True, np.diff(path[:, 0]) != 0])
    sums = np.add.reduceat(ser[path[:, 1]], starts, axis=0)
    counts = np.diff(np.r_[starts, len(path)])
    return np.asarray(sums / counts[:, None], dtype=np.float64)
