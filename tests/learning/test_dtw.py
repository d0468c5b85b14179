"""Multivariate DTW (fof_framework.learning.dtw): against a brute-force reference and
tslearn, known cases, the Sakoe–Chiba band, sets of series, the numpy fallback, errors."""

from __future__ import annotations

import contextlib
import math
import os
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from fof_framework.learning import dtw
from fof_framework.learning.dtw import (
    align_to,
    dtw_distance,
    dtw_matrix,
    dtw_path,
    medoid,
    medoid_from_distances,
)

REPO = Path(__file__).resolve().parents[2]


# --- an independent reference: the textbook recursion over the full matrix --------------


def _in_band(i: int, j: int, n: int, m: int, r: int | None) -> bool:
    """The slanted band of the module docstring, cell by cell, in exact integers."""
    if r is None:
        return True
    if n >= m:
        long, span, a, b = n - 1, m - 1, i, j
    else:
        long, span, a, b = m - 1, n - 1, j, i
    if long == 0:
        return True
    low = ((a - r) * span) // long  # floor and ceil of (a -+ r) * span / long, exactly
    high = -((-(a + r) * span) // long)
    return max(low, 0) <= b <= min(high, span)


def brute_force(x: np.ndarray, y: np.ndarray, r: int | None = None) -> float:
    n, m = len(x), len(y)
    acc = [[math.inf] * (m + 1) for _ in range(n + 1)]
    acc[0][0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            if not _in_band(i - 1, j - 1, n, m, r):
                continue
            cost = sum((float(a) - float(b)) ** 2 for a, b in zip(x[i - 1], y[j - 1], strict=True))
            acc[i][j] = cost + min(acc[i - 1][j - 1], acc[i - 1][j], acc[i][j - 1])
    return math.sqrt(acc[n][m])


def path_cost(x: np.ndarray, y: np.ndarray, path: np.ndarray) -> float:
    return math.sqrt(sum(float(((x[i] - y[j]) ** 2).sum()) for i, j in path))


def assert_valid_path(path: np.ndarray, n: int, m: int) -> None:
    assert path.ndim == 2 and path.shape[1] == 2
    assert path.dtype == np.int64
    assert tuple(path[0]) == (0, 0)
    assert tuple(path[-1]) == (n - 1, m - 1)
    steps = {tuple(s) for s in np.diff(path, axis=0)}
    assert steps <= {(1, 1), (1, 0), (0, 1)}, steps
    assert max(n, m) <= len(path) <= n + m - 1


def rand(rng: np.random.Generator, n: int, d: int = 3) -> np.ndarray:
    return rng.standard_normal((n, d))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240601)


@pytest.fixture(params=["numba", "numpy"])
def backend(request: pytest.FixtureRequest) -> Iterator[str]:
    """Every test with this fixture runs on both implementations."""
    if request.param == "numba":
        if dtw.backend() != "numba":
            pytest.skip("numba is not importable")
        yield "numba"
    else:
        with dtw._numpy_fallback():
            assert dtw.backend() == "numpy"
            yield "numpy"


# --- brute force, known cases -----------------------------------------------------------


@pytest.mark.parametrize("band", [None, 0, 1, 3, 0.5])
def test_matches_brute_force_on_small_series(
    rng: np.random.Generator, backend: str, band: int | float | None
) -> None:
    for n, m in [(1, 1), (1, 5), (5, 1), (4, 4), (7, 3), (3, 8), (9, 9), (10, 6)]:
        x, y = rand(rng, n), rand(rng, m)
        r = dtw._radius(band, n, m)
        expected = brute_force(x, y, r)
        assert dtw_distance(x, y, band=band) == pytest.approx(expected, rel=1e-12)
        path, dist = dtw_path(x, y, band=band)
        assert dist == pytest.approx(expected, rel=1e-12)
        assert_valid_path(path, n, m)
        assert path_cost(x, y, path) == pytest.approx(expected, rel=1e-12)
        assert all(_in_band(int(i), int(j), n, m, r) for i, j in path)


def test_identical_series_are_at_distance_zero(rng: np.random.Generator, backend: str) -> None:
    x = rand(rng, 50, 4)
    assert dtw_distance(x, x) == 0.0
    assert dtw_distance(x, x.copy(), band=0) == 0.0
    path, dist = dtw_path(x, x)
    assert dist == 0.0
    np.testing.assert_array_equal(path, np.c_[np.arange(50), np.arange(50)])


def test_a_time_shifted_copy_is_close(backend: str) -> None:
    t = np.linspace(0.0, 1.0, 200)
    bump = np.exp(-(((t - 0.4) / 0.05) ** 2))
    shifted = np.exp(-(((t - 0.5) / 0.05) ** 2))  # 20 samples later
    x = np.c_[bump, 2 * bump]
    y = np.c_[shifted, 2 * shifted]
    euclid = float(np.sqrt(((x - y) ** 2).sum()))
    assert dtw_distance(x, y) < 0.05 * euclid
    # a band narrower than the shift cannot absorb it, one as wide can
    assert dtw_distance(x, y, band=5) > 0.5 * euclid
    assert dtw_distance(x, y, band=25) < 0.05 * euclid


def test_a_repeated_sample_costs_nothing(rng: np.random.Generator, backend: str) -> None:
    x = rand(rng, 30)
    stretched = np.repeat(x, 2, axis=0)  # the same motion, twice as slow
    assert dtw_distance(x, stretched) == 0.0
    assert dtw_distance(stretched, x, band=0) == 0.0  # the slanted band follows the slope


def test_univariate_values_by_hand() -> None:
    col = lambda v: np.asarray(v, dtype=float).reshape(-1, 1)  # noqa: E731
    assert dtw_distance(col([1, 2, 3]), col([1, 2, 2, 3])) == 0.0
    assert dtw_distance(col([1, 2, 3]), col([1, 2, 2, 3, 4])) == 1.0
    assert dtw_distance(col([0, 0]), col([3, 4])) == 5.0
    path, _ = dtw_path(col([0, 1, 1, 2]), col([0, 1, 2]))
    np.testing.assert_array_equal(path, [[0, 0], [1, 1], [2, 1], [3, 2]])


def test_inputs_of_other_types(rng: np.random.Generator) -> None:
    x = rand(rng, 6, 2)
    as_list = x.tolist()
    assert dtw_distance(as_list, x) == 0.0
    assert dtw_distance(x.astype(np.float32), x.astype(np.float32)) == 0.0
    assert dtw_distance(np.array([[1, 2], [3, 4]]), np.array([[1.0, 2.0], [3.0, 5.0]])) == 1.0
    fortran = np.asfortranarray(rand(rng, 7, 3))
    assert dtw_distance(fortran, fortran[::-1]) == dtw_distance(
        np.ascontiguousarray(fortran), np.ascontiguousarray(fortran[::-1])
    )


def test_inputs_are_not_modified(rng: np.random.Generator) -> None:
    x, y = rand(rng, 8), rand(rng, 5)
    x0, y0 = x.copy(), y.copy()
    dtw_distance(x, y)
    dtw_path(x, y, band=1)
    align_to(x, y)
    dtw_matrix([x, y])
    np.testing.assert_array_equal(x, x0)
    np.testing.assert_array_equal(y, y0)


# --- band ---------------------------------------------------------------------------------


def test_band_zero_on_equal_lengths_is_euclidean(rng: np.random.Generator, backend: str) -> None:
    x, y = rand(rng, 40, 5), rand(rng, 40, 5)
    expected = float(np.sqrt(((x - y) ** 2).sum()))
    assert dtw_distance(x, y, band=0) == pytest.approx(expected, rel=1e-12)
    path, _ = dtw_path(x, y, band=0)
    np.testing.assert_array_equal(path, np.c_[np.arange(40), np.arange(40)])


def test_a_band_never_lowers_the_distance(rng: np.random.Generator, backend: str) -> None:
    for n, m in [(30, 30), (30, 17), (12, 40)]:
        x, y = rand(rng, n), rand(rng, m)
        values = [dtw_distance(x, y, band=r) for r in (0, 1, 2, 4, 8, 16, 64)]
        free = dtw_distance(x, y)
        assert all(v >= free for v in values)
        assert values == sorted(values, reverse=True)  # a wider band: never worse
        assert values[-1] == free  # wider than the matrix: no constraint
        assert dtw_distance(x, y, band=1.0) == free


def test_a_fractional_band_is_a_radius_of_the_longer_length(rng: np.random.Generator) -> None:
    x, y = rand(rng, 100), rand(rng, 60)
    assert dtw._radius(0.1, 100, 60) == 10
    assert dtw._radius(0.1, 1000, 1000) == 100  # not 101 from 0.1 * 1000 rounding up
    assert dtw._radius(0.001, 10, 10) == 1
    assert dtw_distance(x, y, band=0.1) == dtw_distance(x, y, band=10)
    assert dtw_distance(y, x, band=0.25) == dtw_distance(y, x, band=25)


@pytest.mark.parametrize(("n", "m"), [(1, 9), (9, 1), (2, 50), (50, 2), (37, 23), (23, 37)])
@pytest.mark.parametrize("r", [0, 1, 3])
def test_the_slanted_band_always_reaches_the_end(n: int, m: int, r: int) -> None:
    lo, hi = dtw._window(n, m, r)
    assert lo[0] == 0 and hi[-1] == m - 1
    assert (lo <= hi).all()
    assert (np.diff(lo) >= 0).all() and (np.diff(hi) >= 0).all()
    assert (lo[1:] <= hi[:-1] + 1).all()
    for i in range(n):  # the windows are the cell-by-cell rule
        cells = [j for j in range(m) if _in_band(i, j, n, m, r)]
        assert cells == list(range(lo[i], hi[i] + 1))
    # the band of (y, x) is the transpose of the band of (x, y)
    lo_t, hi_t = dtw._window(m, n, r)
    mask = np.zeros((n, m), bool)
    mask_t = np.zeros((m, n), bool)
    for i in range(n):
        mask[i, lo[i] : hi[i] + 1] = True
    for j in range(m):
        mask_t[j, lo_t[j] : hi_t[j] + 1] = True
    np.testing.assert_array_equal(mask, mask_t.T)
    rng = np.random.default_rng(n * 100 + m)
    x, y = rand(rng, n), rand(rng, m)
    value = dtw_distance(x, y, band=r)
    assert math.isfinite(value)
    assert value == dtw_distance(y, x, band=r)


def test_band_on_equal_lengths_is_the_usual_sakoe_chiba() -> None:
    lo, hi = dtw._window(10, 10, 2)
    np.testing.assert_array_equal(lo, np.maximum(np.arange(10) - 2, 0))
    np.testing.assert_array_equal(hi, np.minimum(np.arange(10) + 2, 9))


# --- sets of series ---------------------------------------------------------------------


def test_matrix_is_symmetric_with_zero_diagonal(rng: np.random.Generator, backend: str) -> None:
    series = [rand(rng, n) for n in (12, 20, 7, 15, 20)]
    for band in (None, 2, 0.3):
        mat = dtw_matrix(series, band=band)
        assert mat.shape == (5, 5) and mat.dtype == np.float64
        np.testing.assert_array_equal(mat, mat.T)
        np.testing.assert_array_equal(np.diag(mat), 0.0)
        for i in range(5):
            for j in range(5):
                if i != j:
                    assert mat[i, j] == dtw_distance(series[i], series[j], band=band)


def test_matrix_threads_serial_and_progress(rng: np.random.Generator) -> None:
    series = [rand(rng, 300, 4) for _ in range(6)]  # enough cells for threads
    calls: list[tuple[int, int]] = []
    threaded = dtw_matrix(series, progress=lambda done, total: calls.append((done, total)))
    serial = dtw_matrix(series, n_jobs=1)
    two = dtw_matrix(series, n_jobs=2)
    np.testing.assert_array_equal(threaded, serial)
    np.testing.assert_array_equal(two, serial)
    assert calls and calls[-1] == (15, 15)
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)
    assert all(total == 15 for _, total in calls)
    steps: list[int] = []
    dtw_matrix(series, n_jobs=1, progress=lambda done, total: steps.append(done))
    assert steps == list(range(1, 16))


def test_matrix_of_one_series_and_of_a_3d_array(rng: np.random.Generator) -> None:
    assert dtw_matrix([rand(rng, 5)]).tolist() == [[0.0]]
    stack = rng.standard_normal((3, 10, 2))
    np.testing.assert_array_equal(dtw_matrix(stack), dtw_matrix(list(stack)))


def test_medoid_is_the_central_series(backend: str) -> None:
    t = np.linspace(0.0, 2 * np.pi, 60)
    base = np.c_[np.sin(t), np.cos(t)]
    offsets = [2.0, -1.0, 0.0, 1.0, -2.0]  # index 2 is in the middle
    series = [base[: 60 - 3 * k] + off for k, off in enumerate(offsets)]
    assert medoid(series) == 2
    assert medoid(series, band=0.2) == 2
    mat = dtw_matrix(series)
    assert medoid_from_distances(mat) == 2
    # one cluster of the set: the sub-matrix of its members
    members = [0, 1, 3]  # offsets 2, -1, 1: 1.0 is closest to the others
    assert members[medoid_from_distances(mat[np.ix_(members, members)])] == 3


def test_medoid_minimises_the_sum_of_squares_not_of_distances() -> None:
    d = np.array(
        [[0.0, 1.0, 1.0, 8.0], [1.0, 0.0, 5.0, 5.0], [1.0, 5.0, 0.0, 5.0], [8.0, 5.0, 5.0, 0.0]]
    )
    # sums: 10, 11, 11, 18 -> 0; squares: 66, 51, 51, 114 -> 1 (the thesis' criterion; the
    # tie with 2 goes to the lower index)
    assert int(np.argmin(d.sum(axis=0))) == 0
    assert medoid_from_distances(d) == 1


def test_align_to_maps_the_series_onto_the_reference_axis(
    rng: np.random.Generator, backend: str
) -> None:
    x = rand(rng, 25, 3)
    slow = np.repeat(x, 3, axis=0)  # 75 samples
    out = align_to(x, slow)
    assert out.shape == (25, 3) and out.dtype == np.float64
    np.testing.assert_allclose(out, x, rtol=1e-15, atol=1e-15)  # (a + a + a) / 3
    np.testing.assert_array_equal(align_to(slow, x), slow)
    np.testing.assert_array_equal(align_to(x, x), x)
    y = rand(rng, 40, 3)
    out = align_to(x, y, band=0.2)
    assert out.shape == (25, 3)
    path, _ = dtw_path(x, y, band=0.2)
    for i in range(25):
        np.testing.assert_allclose(out[i], y[path[path[:, 0] == i, 1]].mean(axis=0), rtol=1e-12)


def test_align_to_averages_the_samples_mapped_to_one_index() -> None:
    ref = np.array([[0.0], [10.0]])
    ser = np.array([[0.0], [1.0], [-1.0], [10.0]])
    # path (0,0) (0,1) (0,2) (1,3): index 0 gets the mean of 0, 1, -1
    np.testing.assert_array_equal(align_to(ref, ser), [[0.0], [10.0]])
    ser = np.array([[0.0], [2.0], [10.0]])
    np.testing.assert_array_equal(align_to(ref, ser), [[1.0], [10.0]])


# --- the numpy fallback -----------------------------------------------------------------


def test_the_numpy_fallback_gives_identical_results(rng: np.random.Generator) -> None:
    if dtw.backend() != "numba":
        pytest.skip("numba is not importable: only the fallback exists")
    cases = [(rand(rng, n, 4), rand(rng, m, 4)) for n, m in [(1, 1), (13, 29), (40, 40), (31, 9)]]
    series = [rand(rng, n, 4) for n in (10, 25, 17, 25)]
    results = []
    for fallback in (False, True):
        ctx = dtw._numpy_fallback() if fallback else contextlib.nullcontext()
        with ctx:
            assert dtw.backend() == ("numpy" if fallback else "numba")
            out = []
            for band in (None, 0, 3, 0.5):
                for x, y in cases:
                    out.append(dtw_distance(x, y, band=band))
                    path, dist = dtw_path(x, y, band=band)
                    out.extend([path.tolist(), dist, align_to(x, y, band=band).tolist()])
                out.append(dtw_matrix(series, band=band).tolist())
            out.append(medoid(series))
            results.append(out)
    assert results[0] == results[1]  # bit for bit


def test_without_numba_the_fallback_is_used() -> None:
    """A process in which ``import numba`` fails (as where it is not installed)."""
    code = textwrap.dedent(
        """
        import sys
        sys.modules["numba"] = None  # import numba -> ImportError
        import numpy as np
        from fof_framework.learning import dtw
        rng = np.random.default_rng(1)
        x, y = rng.standard_normal((20, 3)), rng.standard_normal((14, 3))
        print(dtw.backend(), repr(dtw.dtw_distance(x, y, band=2)))
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=REPO
    )
    name, value = out.stdout.split()
    assert name == "numpy"
    rng = np.random.default_rng(1)
    x, y = rng.standard_normal((20, 3)), rng.standard_normal((14, 3))
    assert float(value) == dtw_distance(x, y, band=2)


def test_no_writable_numba_cache_compiles_without_it() -> None:
    """``cache=True`` raises where no cache directory is writable; then no cache is used."""

    class FakeNumba:
        def __init__(self) -> None:
            self.calls: list[bool] = []

        def njit(self, *, cache: bool, nogil: bool) -> object:
            self.calls.append(cache)
            if cache:
                raise RuntimeError("cannot cache function 'f': no locator available for file")
            return lambda func: func

    fake = FakeNumba()
    func = dtw._jit(fake, dtw._backtrack_kernel)
    assert func is dtw._backtrack_kernel
    assert fake.calls == [True, False]


def test_one_compiled_variant_for_every_kind_of_input(rng: np.random.Generator) -> None:
    """Read-only, float32, Fortran-ordered and strided inputs reuse the one compilation."""
    if dtw.backend() != "numba":
        pytest.skip("numba is not importable")
    x, y = rand(rng, 30), rand(rng, 20)
    read_only = x.copy()
    read_only.flags.writeable = False
    for a, b in [
        (x, y),
        (read_only, y),
        (x.astype(np.float32), y[::2]),
        (np.asfortranarray(x), y.tolist()),
    ]:
        dtw_distance(a, b)
        dtw_path(a, b, band=2)
        align_to(b, a)
    dtw_matrix([x, read_only, y])
    kernels = dtw._numba_kernels()
    assert kernels is not None
    assert len(kernels.accumulate.signatures) == 1  # type: ignore[attr-defined]
    assert len(kernels.backtrack.signatures) == 1  # type: ignore[attr-defined]


@pytest.mark.skipif(not hasattr(os, "geteuid"), reason="POSIX only")
def test_importing_the_module_does_not_import_numba() -> None:
    code = "import sys; import fof_framework.learning.dtw; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --- properties (hypothesis) ------------------------------------------------------------

_values = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False, width=64)


@st.composite
def pairs(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    d = draw(st.integers(1, 3))
    n = draw(st.integers(1, 9))
    m = draw(st.integers(1, 9))
    x = draw(hnp.arrays(np.float64, (n, d), elements=_values))
    y = draw(hnp.arrays(np.float64, (m, d), elements=_values))
    return x, y


@settings(max_examples=150, deadline=None)
@given(pairs(), st.one_of(st.none(), st.integers(0, 10)))
def test_properties(pair: tuple[np.ndarray, np.ndarray], band: int | None) -> None:
    x, y = pair
    n, m = len(x), len(y)
    dist = dtw_distance(x, y, band=band)
    assert dist >= 0.0
    assert dist == dtw_distance(y, x, band=band)
    assert dtw_distance(x, x, band=band) == 0.0
    assert dist >= dtw_distance(x, y)
    assert dist == pytest.approx(brute_force(x, y, band), rel=1e-9, abs=1e-9)
    path, pdist = dtw_path(x, y, band=band)
    assert pdist == dist
    assert_valid_path(path, n, m)
    assert path_cost(x, y, path) == pytest.approx(dist, rel=1e-9, abs=1e-9)
    assert align_to(x, y, band=band).shape == x.shape


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        hnp.arrays(np.float64, st.tuples(st.integers(1, 6), st.just(2)), elements=_values),
        min_size=1,
        max_size=5,
    )
)
def test_matrix_properties(series: list[np.ndarray]) -> None:
    mat = dtw_matrix(series)
    np.testing.assert_array_equal(mat, mat.T)
    assert (mat >= 0).all() and (np.diag(mat) == 0).all()
    assert 0 <= medoid(series) < len(series)


# --- tslearn (the convention we follow) --------------------------------------------------


def test_equal_to_tslearn(rng: np.random.Generator) -> None:
    ts = pytest.importorskip("tslearn.metrics")
    for n, m, d in [(1, 1, 1), (5, 9, 2), (50, 50, 15), (120, 80, 7), (33, 100, 3)]:
        x, y = rng.standard_normal((n, d)), rng.standard_normal((m, d))
        assert dtw_distance(x, y) == pytest.approx(ts.dtw(x, y), rel=1e-12)
        path, dist = dtw_path(x, y)
        their_path, their_dist = ts.dtw_path(x, y)
        assert dist == pytest.approx(their_dist, rel=1e-12)
        assert path.tolist() == [list(p) for p in their_path]
        if n == m:  # tslearn widens its band by |n - m|: the same only for equal lengths
            for r in (0, 3, 10):
                theirs = ts.dtw(x, y, global_constraint="sakoe_chiba", sakoe_chiba_radius=r)
                assert dtw_distance(x, y, band=r) == pytest.approx(theirs, rel=1e-12)
    series = [rng.standard_normal((40, 5)) for _ in range(6)]
    np.testing.assert_allclose(
        dtw_matrix(series), ts.cdist_dtw(np.stack(series)), rtol=1e-12, atol=0
    )


# --- bad input ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("x", "message"),
    [
        (np.zeros(5), r"x must be a 2-D array .* got 1-D shape \(5,\) \(a univariate"),
        (np.zeros((2, 3, 4)), r"x must be a 2-D array .* got 3-D"),
        (np.zeros((0, 3)), r"x is empty"),
        (np.zeros((4, 0)), r"x has no features"),
        (
            np.array([[0.0, 1.0], [np.nan, 2.0]]),
            r"x contains NaN or inf \(first at sample 1, feature 0",
        ),
        (np.array([[0.0, np.inf]]), r"x contains NaN or inf \(first at sample 0, feature 1"),
        (np.array([["a", "b"]]), r"x must be numeric"),
        (np.ones((2, 3)) * 1j, r"x must be real-valued"),
        ([[1.0, 2.0, 3.0], [1.0]], r"x must be an array of shape \(n_samples, n_features\)"),
    ],
)
def test_bad_series_are_named(x: object, message: str) -> None:
    y = np.zeros((3, 3))
    with pytest.raises(ValueError, match=message):
        dtw_distance(x, y)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=message):
        dtw_path(x, y)  # type: ignore[arg-type]


def test_the_other_arguments_are_named() -> None:
    good = np.zeros((3, 2))
    with pytest.raises(ValueError, match=r"y is empty"):
        dtw_distance(good, np.zeros((0, 2)))
    with pytest.raises(ValueError, match=r"x has 2 features but y has 3"):
        dtw_distance(good, np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"reference has 2 features but series has 1"):
        align_to(good, np.zeros((4, 1)))
    with pytest.raises(ValueError, match=r"reference contains NaN"):
        align_to(np.array([[np.nan, 0.0]]), good)


@pytest.mark.parametrize(
    ("band", "message"),
    [
        (-1, r"band radius must be >= 0 samples, got -1"),
        (0.0, r"must be in \(0, 1\], got 0\.0 \(use an int"),
        (1.5, r"must be in \(0, 1\], got 1\.5"),
        (-0.2, r"must be in \(0, 1\]"),
        (float("nan"), r"must be in \(0, 1\]"),
        (True, r"band must be None, an int >= 0 or a float in \(0, 1\], got True"),
        ("wide", r"band must be None, an int >= 0 or a float in \(0, 1\], got str"),
    ],
)
def test_bad_bands(band: object, message: str) -> None:
    x = np.zeros((3, 2))
    for call in (
        lambda: dtw_distance(x, x, band=band),  # type: ignore[arg-type]
        lambda: dtw_path(x, x, band=band),  # type: ignore[arg-type]
        lambda: dtw_matrix([x, x], band=band),  # type: ignore[arg-type]
        lambda: medoid([x, x], band=band),  # type: ignore[arg-type]
        lambda: align_to(x, x, band=band),  # type: ignore[arg-type]
    ):
        with pytest.raises(ValueError, match=message):
            call()


def test_numpy_integer_bands_are_accepted() -> None:
    x = np.arange(12.0).reshape(6, 2)
    assert dtw_distance(x, x[::-1], band=np.int64(2)) == dtw_distance(x, x[::-1], band=2)
    assert dtw_distance(x, x[::-1], band=np.float32(0.5)) == dtw_distance(x, x[::-1], band=3)


def test_bad_sets() -> None:
    good = np.zeros((3, 2))
    with pytest.raises(ValueError, match=r"series is empty"):
        dtw_matrix([])
    with pytest.raises(ValueError, match=r"series is empty"):
        medoid([])
    with pytest.raises(ValueError, match=r"got one 2-D array of shape \(3, 2\)"):
        dtw_matrix(good)
    with pytest.raises(ValueError, match=r"series\[1\] is empty"):
        dtw_matrix([good, np.zeros((0, 2))])
    with pytest.raises(ValueError, match=r"series\[0\] has 2 features but series\[2\] has 3"):
        dtw_matrix([good, good, np.zeros((3, 3))])
    with pytest.raises(ValueError, match=r"n_jobs must be >= 1"):
        dtw_matrix([good, good], n_jobs=0)
    with pytest.raises(ValueError, match=r"square"):
        medoid_from_distances(np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"square"):
        medoid_from_distances(np.zeros((0, 0)))
    with pytest.raises(ValueError, match=r"NaN or inf"):
        medoid_from_distances(np.array([[0.0, np.nan], [np.nan, 0.0]]))


# --- the benchmark script keeps running ---------------------------------------------------


def test_benchmark_script_runs_small() -> None:
    result = subprocess.run(
        [
            sys.executable,
            str(REPO / "benchmarks" / "bench_learning_dtw.py"),
            "--series",
            "3",
            "--length",
            "30",
            "--features",
            "2",
            "--repeat",
            "1",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=REPO,
        env={**os.environ, "COLUMNS": "200"},
    )
    assert result.returncode == 0, result.stderr
    assert "dtw_matrix 3x3" in result.stdout
    assert "numpy fallback" in result.stdout or "numpy fallback is used" in result.stdout
