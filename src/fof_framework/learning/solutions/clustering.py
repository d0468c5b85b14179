"""Clustering a batch of unlabelled demonstrations into S solutions (thesis Sec. 7.2.2).

The person demonstrates every solution of a conditional task, in any order and without
labels, and says how many solutions S there are. :class:`SolutionClustering` then

1. makes the quaternion signs consistent (:func:`consistent_quaternions`; q and −q are
   the same rotation, but DTW, the z-transform and the GMM work in Euclidean space);
2. stacks all demonstrations, ``X = [X^[1]; …; X^[I]]``, and standardises every column
   by the z-transform ``z_{n,d} = (x_{n,d} − mean_d) / σ_d`` over the whole batch
   (:func:`z_transform`), so that position, wrench and gripper columns weigh alike in the
   warping error;
3. computes the pairwise multivariate DTW distance matrix ``D_DTW`` of the standardised
   demonstrations (:func:`fof_framework.learning.dtw.dtw_matrix`);
4. clusters ``D_DTW`` by single-linkage hierarchical clustering and flattens the tree
   into at most S clusters (``scipy.cluster.hierarchy.fcluster(..., criterion=
   "maxclust")``: the smallest cophenetic threshold that leaves no more than S clusters);
5. picks the medoid of each cluster, ``argmin_k Σ_l d_DTW(k, l)²`` over its members;
6. warps every member onto the medoid's time axis with the DTW path (computed on the
   standardised data), resamples the warped demonstrations to one length ``N_s`` (the
   medoid's, unless ``length`` is given) and undoes the z-transform (7.2.3), giving the
   cluster matrix ``C_s`` as an array (I_s, N_s, D).

Choices where the thesis is silent (each a parameter):

* **Solution numbering** (not in the thesis): clusters are numbered in the order of their
  first demonstration, so solution 0 holds demonstration 0 (nominal strategy i of
  7.2.4) and the numbering does not depend on scipy's arbitrary cluster ids.
* **Zero standard deviation** (a column constant over the whole batch, e.g. the grasp
  status when no demonstration grasps): the column is only centred (σ taken as 1), as
  :class:`~fof_framework.learning.gmr.TimeGMM` does.
* **Fewer than S clusters**: when distances tie (e.g. repeated identical
  demonstrations), ``maxclust`` can only return fewer clusters; that is accepted with a
  :class:`UserWarning` and ``n_clusters_`` tells how many there are.
* **Noise-only channels**: with the plain z-transform a channel that carries only
  sensor noise over the whole batch (a lateral force in a pick-and-place) is blown up to
  unit variance and pulls the DTW paths around (measured on the synthetic cartons of
  the tests: grasp steps misaligned by up to 0.7 s). ``min_scale="noise"`` floors σ at
  the sensor noise of :data:`.action.SENSOR_NOISE_STD` and aligns them to the sample;
  the default ``None`` keeps the thesis' plain z-transform.
* **DTW band**: none by default (``band``, as in :mod:`fof_framework.learning.dtw`).
* **Shortest demonstration**: ``min_samples = 10`` (0.2 s at 50 Hz); anything shorter
  is a mis-pressed pedal, not a demonstration.
* **Quaternion signs**: every demonstration is made sign-continuous (a sample is
  negated when its dot product with the previous one is negative) and its first sample
  is put on the hemisphere of the first sample of the first demonstration.
* **Averaged samples**: where the DTW path maps several samples onto one medoid sample,
  :func:`~fof_framework.learning.dtw.align_to` averages them; averaged quaternions are
  re-normalised.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from typing import Self

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constants import SAMPLE_WIDTH
from ...demo.model import QUATERNION
from ..dtw import Band, align_to, dtw_matrix, medoid_from_distances
from ..signal import resample

__all__ = ["SolutionClustering", "consistent_quaternions", "validate_demonstrations", "z_transform"]

FloatArray = NDArray[np.float64]

MIN_SAMPLES = 10
"""Default shortest accepted demonstration, samples (0.2 s at 50 Hz)."""


def _quaternion_columns(quaternion: slice | None, width: int) -> NDArray[np.intp] | None:
    if quaternion is None:
        return None
    if not isinstance(quaternion, slice):
        raise ValueError(f"quaternion must be a slice of 4 columns or None, got {quaternion!r}")
    idx = np.arange(width)[quaternion]
    if idx.size != 4:
        raise ValueError(
            f"quaternion {quaternion!r} must select 4 of the {width} columns, selects {idx.size}"
        )
    return idx


def validate_demonstrations(
    demonstrations: Sequence[ArrayLike],
    *,
    width: int = SAMPLE_WIDTH,
    min_samples: int = MIN_SAMPLES,
    what: str = "demonstration",
) -> list[FloatArray]:
    """The demonstrations as float64 copies of shape (n_i, width), or a ValueError.

    Args:
        demonstrations: a sequence of (n_i, width) arrays (a 3-D array (I, n, width) is a
            sequence too).
        width: the number of columns every sample must have (15, thesis Eq. 3.3).
        min_samples: the fewest samples a demonstration may have.
        what: the noun used in error messages.

    Raises:
        ValueError: an empty batch, a single 2-D array instead of a batch, a demonstration
            that is not 2-D, has another width, fewer than ``min_samples`` samples, or
            NaN/inf (the message names the demonstration index and the first bad cell).
    """
    if isinstance(demonstrations, str | bytes):
        raise ValueError(f"expected a sequence of {what}s (n_i, {width}) arrays, got a string")
    if isinstance(demonstrations, np.ndarray) and demonstrations.ndim == 2:
        raise ValueError(
            f"expected a sequence of {what}s, got one 2-D array of shape "
            f"{demonstrations.shape}; wrap a single {what} in a list"
        )
    out: list[FloatArray] = []
    for i, demo in enumerate(demonstrations):
        try:
            arr = np.array(demo, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{what} {i} is not a numeric (n, {width}) array: {exc}") from None
        if arr.ndim != 2:
            raise ValueError(f"{what} {i} must be 2-D (n, {width}), got shape {arr.shape}")
        if arr.shape[1] != width:
            raise ValueError(
                f"{what} {i} has {arr.shape[1]} columns, expected {width} "
                "([p(3), q xyzw(4), f(3), τ(3), g, h], thesis Eq. 3.3)"
                if width == SAMPLE_WIDTH
                else f"{what} {i} has {arr.shape[1]} columns, expected {width}"
            )
        if arr.shape[0] < min_samples:
            raise ValueError(
                f"{what} {i} is too short: {arr.shape[0]} samples, need at least {min_samples}"
            )
        finite = np.isfinite(arr)
        if not finite.all():
            row, col = (int(v) for v in np.argwhere(~finite)[0])
            raise ValueError(
                f"{what} {i} contains NaN or inf (first at sample {row}, column {col})"
            )
        out.append(arr)
    if not out:
        raise ValueError(f"no {what}s given")
    return out


def consistent_quaternions(
    demonstrations: Sequence[FloatArray],
    quaternion: slice | None = QUATERNION,
    *,
    reference: ArrayLike | None = None,
) -> list[FloatArray]:
    """Copies of the demonstrations with sign-consistent quaternions (thesis 7.2.3).

    q and −q are the same rotation; the Euclidean machinery (z-transform, DTW, GMM) needs
    one representative. Each demonstration is made sign-continuous (sample ``k`` is
    negated when ``q_k · q_{k−1} < 0``), after its first sample has been put on the
    hemisphere of ``reference`` (default: the first sample of the first demonstration).

    Args:
        demonstrations: (n_i, D) float arrays.
        quaternion: the four quaternion columns (x, y, z, w), or None (nothing to do).
        reference: a quaternion (4,) whose hemisphere the first samples join.

    Returns:
        New arrays; the inputs are not modified.
    """
    demos = [np.array(d, dtype=np.float64) for d in demonstrations]
    if quaternion is None or not demos:
        return demos
    idx = _quaternion_columns(quaternion, demos[0].shape[1])
    assert idx is not None
    ref = demos[0][0, idx] if reference is None else np.asarray(reference, dtype=np.float64)
    if ref.shape != (4,):
        raise ValueError(f"reference must be a quaternion of shape (4,), got {ref.shape}")
    for demo in demos:
        q = demo[:, idx]
        # sign of every sample relative to its predecessor, accumulated along the demo
        flips = np.r_[np.dot(q[0], ref) < 0.0, np.sum(q[1:] * q[:-1], axis=1) < 0.0]
        sign = np.where(np.cumsum(flips) % 2 == 1, -1.0, 1.0)
        demo[:, idx] = q * sign[:, None]
    return demos


def z_transform(
    demonstrations: Sequence[FloatArray],
    min_scale: ArrayLike | None = None,
) -> tuple[list[FloatArray], FloatArray, FloatArray]:
    """Column-wise z-transform over the stacked batch (thesis 7.2.2).

    ``z_{n,d} = (x_{n,d} − x̄_{*,d}) / σ_{x_{*,d}}``, mean and (population) standard
    deviation over column ``d`` of ``X = [X^[1]; …; X^[I]]``. A column with σ = 0 (or
    σ below 1e-12 of its magnitude, i.e. constant up to rounding) is only centred.

    Args:
        demonstrations: (n_i, D) arrays.
        min_scale: optional floor on σ, a float or (D,) array: a column whose spread over
            the whole batch is below it (a channel that only carries sensor noise) is
            divided by the floor instead, so its noise is not blown up to unit variance.
            None (the thesis): no floor.

    Returns:
        ``(standardised, mean, scale)``: the standardised demonstrations and the (D,)
        mean and scale; ``x = z · scale + mean`` inverts it.
    """
    stacked = np.concatenate(demonstrations, axis=0)
    mean = stacked.mean(axis=0)
    std = stacked.std(axis=0)
    tiny = 1e-12 * np.maximum(np.abs(mean), 1.0)
    scale = np.where(std > tiny, std, 1.0)
    if min_scale is not None:
        floor = np.broadcast_to(np.asarray(min_scale, dtype=np.float64), scale.shape)
        if not np.all(np.isfinite(floor)) or np.any(floor < 0.0):
            raise ValueError("min_scale must be finite and >= 0")
        scale = np.where(std > tiny, np.maximum(scale, floor), scale)
    return [(d - mean) / scale for d in demonstrations], mean, scale


def _check_n_solutions(n_solutions: object) -> int:
    if (
        isinstance(n_solutions, bool)
        or not isinstance(n_solutions, int | np.integer)
        or n_solutions < 1
    ):
        raise ValueError(f"the number of solutions S must be an integer >= 1, got {n_solutions!r}")
    return int(n_solutions)


class SolutionClustering:
    """Unsupervised clustering of demonstrations into S solutions (thesis 7.2.2).

    Args:
        n_solutions: S, the number of solutions the person says the batch contains.
        band: Sakoe–Chiba band of the DTW steps (None, a radius in samples or a fraction;
            see :mod:`fof_framework.learning.dtw`).
        length: common length ``N_s`` of the aligned demonstrations of every cluster;
            ``None`` keeps the medoid's length (thesis: the warped demonstrations are
            resampled to one length ``N_s`` per cluster).
        quaternion: the quaternion columns (sign-aligned, re-normalised), or None.
        width: the number of columns of a sample (15, thesis Eq. 3.3).
        min_samples: the shortest accepted demonstration, samples.
        n_jobs: threads for the DTW matrix (see :func:`~fof_framework.learning.dtw.dtw_matrix`).
        min_scale: a floor on the σ of the z-transform (see :func:`z_transform`):
            ``None`` (the thesis' plain z-transform), ``"noise"`` (the sensor noise
            floors of :data:`.action.SENSOR_NOISE_STD`), a mapping of some of those
            groups, a float or a (D,) array.

    Attributes (after :meth:`fit`):
        labels_: (I,) int, the solution of every demonstration, 0 … n_clusters_ − 1,
            numbered in the order of their first demonstration.
        n_clusters_: the number of clusters found (S, or fewer on ties, see above).
        members_: per solution, the (I_s,) indices of its demonstrations, ascending.
        medoids_: (n_clusters_,) int, the index (into the batch) of each cluster's medoid.
        distances_: (I, I) DTW distance matrix ``D_DTW`` of the standardised batch.
        linkage_: the scipy single-linkage matrix ((I − 1, 4); empty for I = 1).
        mean_, scale_: (D,) the z-transform (``z = (x − mean_) / scale_``).
        aligned_: per solution, the aligned demonstrations ``C_s`` in data units,
            (I_s, N_s, D) (see :meth:`aligned`).
    """

    def __init__(
        self,
        n_solutions: int,
        *,
        band: Band = None,
        length: int | None = None,
        quaternion: slice | None = QUATERNION,
        width: int = SAMPLE_WIDTH,
        min_samples: int = MIN_SAMPLES,
        n_jobs: int | None = None,
        min_scale: str | Mapping[str, float] | ArrayLike | None = None,
    ) -> None:
        self.n_solutions = n_solutions
        self.band = band
        self.length = length
        self.quaternion = quaternion
        self.width = width
        self.min_samples = min_samples
        self.n_jobs = n_jobs
        self.min_scale = min_scale

    def fit(self, demonstrations: Sequence[ArrayLike]) -> Self:
        """Cluster, find the medoids and align every cluster (thesis 7.2.2).

        Args:
            demonstrations: the batch, I arrays of shape (n_i, width), lengths may differ.

        Returns:
            self, fitted.

        Raises:
            ValueError: S < 1 or not an integer, fewer demonstrations than S, a
                demonstration of the wrong width, too short or with NaN/inf, a bad
                ``length`` or ``band``.
        """
        s = _check_n_solutions(self.n_solutions)
        if self.length is not None and (
            isinstance(self.length, bool)
            or not isinstance(self.length, int | np.integer)
            or self.length < 2
        ):
            raise ValueError(f"length must be None or an integer >= 2, got {self.length!r}")
        min_samples = max(2, int(self.min_samples))
        demos = validate_demonstrations(
            demonstrations, width=int(self.width), min_samples=min_samples
        )
        if len(demos) < s:
            raise ValueError(
                f"{len(demos)} demonstration(s) cannot form S = {s} solutions: every "
                "solution needs at least one demonstration"
            )
        q_idx = _quaternion_columns(self.quaternion, int(self.width))
        demos = consistent_quaternions(demos, self.quaternion)
        standardised, mean, scale = z_transform(demos, self._min_scale())
        distances = dtw_matrix(standardised, band=self.band, n_jobs=self.n_jobs)
        raw_labels, linkage = self._cluster(distances, s)
        labels = _renumber(raw_labels)
        n_clusters = int(labels.max()) + 1
        if n_clusters < s:
            warnings.warn(
                f"the DTW distances allow only {n_clusters} cluster(s), not S = {s} "
                "(tied distances, e.g. repeated identical demonstrations)",
                UserWarning,
                stacklevel=2,
            )
        members = [np.flatnonzero(labels == c) for c in range(n_clusters)]
        medoids = np.array(
            [int(m[medoid_from_distances(distances[np.ix_(m, m)])]) for m in members],
            dtype=np.int64,
        )
        aligned = []
        for m, med in zip(members, medoids, strict=True):
            ref = standardised[med]
            n_s = len(ref) if self.length is None else int(self.length)
            warped = []
            for i in m:
                w = ref if i == med else align_to(ref, standardised[i], band=self.band)
                w = w * scale + mean
                if q_idx is not None:
                    w[:, q_idx] /= np.linalg.norm(w[:, q_idx], axis=1, keepdims=True)
                if n_s != len(w):
                    w = resample(w, n_s, quaternion=self.quaternion)
                warped.append(w)
            aligned.append(np.stack(warped))
        self.labels_ = labels
        self.n_clusters_ = n_clusters
        self.members_ = members
        self.medoids_ = medoids
        self.distances_ = distances
        self.linkage_ = linkage
        self.mean_ = mean
        self.scale_ = scale
        self.aligned_ = aligned
        self.n_demonstrations_ = len(demos)
        return self

    def _min_scale(self) -> ArrayLike | None:
        if self.min_scale is None:
            return None
        from .action import noise_floor

        if isinstance(self.min_scale, str):
            if self.min_scale != "noise":
                raise ValueError(
                    f"min_scale must be None, 'noise', a mapping, a float or an array, "
                    f"got {self.min_scale!r}"
                )
            return noise_floor(None, int(self.width))
        return noise_floor(self.min_scale, int(self.width))

    @staticmethod
    def _cluster(distances: FloatArray, s: int) -> tuple[NDArray[np.int64], FloatArray]:
        """Single-linkage clustering of ``D_DTW`` flattened to at most ``s`` clusters."""
        count = len(distances)
        if count == 1:
            return np.zeros(1, np.int64), np.zeros((0, 4))
        from scipy.cluster.hierarchy import fcluster, linkage
        from scipy.spatial.distance import squareform

        condensed = squareform(distances, checks=False)
        tree = linkage(condensed, method="single")
        raw = fcluster(tree, t=s, criterion="maxclust")
        return np.asarray(raw, dtype=np.int64), np.asarray(tree, dtype=np.float64)

    def _check_fitted(self) -> None:
        if not hasattr(self, "labels_"):
            raise RuntimeError("SolutionClustering is not fitted: call fit() first")

    def aligned(self, solution: int | None = None) -> list[FloatArray] | FloatArray:
        """The aligned demonstrations ``C_s`` in data units (thesis 7.2.2–7.2.3).

        Args:
            solution: a solution index, or None for all.

        Returns:
            One (I_s, N_s, D) array for ``solution``, else a list of them, one per
            solution (copies).
        """
        self._check_fitted()
        if solution is None:
            return [a.copy() for a in self.aligned_]
        if not 0 <= int(solution) < self.n_clusters_:
            raise ValueError(
                f"solution {solution} does not exist: there are {self.n_clusters_} solutions"
            )
        return self.aligned_[int(solution)].copy()

    def sizes(self) -> list[int]:
        """The number of demonstrations I_s of every solution."""
        self._check_fitted()
        return [len(m) for m in self.members_]


def _renumber(raw: NDArray[np.int64]) -> NDArray[np.int64]:
    """Cluster ids renumbered 0, 1, … in the order of their first occurrence."""
    order: dict[int, int] = {}
    for value in raw.tolist():
        order.setdefault(int(value), len(order))
    return np.array([order[int(v)] for v in raw.tolist()], dtype=np.int64)
