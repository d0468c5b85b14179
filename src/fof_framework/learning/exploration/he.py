"""The haptic exploration (HE) skill: exploration path from demonstrations (thesis Sec. 6.3.2).

The variance of the HE key points K_HE (contact positions, one per trial; after
Algorithm 5 when the skill is relative to a parent) stands for the uncertainty of the
environment:

* K_HE ~ N(μ_HE, Σ_HE), μ_HE the mean, Σ_HE = Cov(K_HE);
* the main exploration vector e_HE is the principal eigenvector of Σ_HE (PCA);
* its sign: with F̂_IC^[i] the maximum contact force vector of trial i and
  F̄_IC = (1/I) Σ_i F̂_IC^[i], e_HE is inverted if F̄_IC · e_HE > 0 ("This allows to determine
  if the exploration direction points against the expected contact force. If positive,
  the main exploration vector e_HE must be inverted to align with the approaching path.");
* the extended exploration path (EEP) P_EEP runs in linearly spaced points from the start
  point x_sp = μ_HE − k_e e_HE to the end point x_ep = μ_HE + k_e e_HE;
* the approach path (AP) P_AP^[i] are the samples of trial i from the start of the HE
  data until the first that comes within a distance of x_sp; P_HE = [P_AP, P_EEP];
* the orientation is fixed over the EEP: the quaternion average (Markley et al., the
  eigenvector method) of the orientations at the contact points.

The contact force of the thesis is the force the sensor feels (environment on tool; JR3
between flange and gripper, 6.4.1): pushing into an object, it points *against* the
motion, so "invert if F̄·e > 0" leaves e along the approach. This project's sample
(Eq. 3.3, :mod:`fof_framework.demo.model`) stores the opposite sign, the wrench the tool
exerts on the environment (pressing down on a table reads f_z < 0). The force is therefore
converted to the thesis' sense first (``wrench_sign``), then the thesis rule is applied
exactly as written.

Choices the thesis leaves open (parameters of :class:`HESkillLearner`): k_e, the AP
distance, the number of EEP points, which orientations are "at the contact points".
"""

# sklearn naming (X for the data handed to fit) is kept on purpose.
# ruff: noqa: N803

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator

from fof_framework.constants import SAMPLE_RATE
from fof_framework.demo.model import FORCE, POSITION, QUATERNION
from fof_framework.learning import signal as lsignal

from .segments import SegmentedSkill

__all__ = [
    "AP_DISTANCE",
    "K_E_FACTOR",
    "MIN_SPREAD",
    "HESkillLearner",
    "average_quaternions",
    "exploration_direction",
    "max_contact_forces",
]

K_E_FACTOR = 1.5
"""Default extent of the exploration line relative to the demonstrated contacts (thesis:
k_e is "a parameter to scale the exploration region", no value). With the contacts'
offsets along e from their mean between ``low`` and ``high``, the line runs from
``low − m`` to ``high + m`` with the margin m = (K_E_FACTOR − 1) · (high − low) / 2: for
contacts symmetric about their mean (two demonstrations) that is the thesis' μ ∓ k_e e
with k_e = K_E_FACTOR · the largest offset. The start lies outside every demonstrated
contact (Sec. 6.5.2: "to avoid unexpected collisions"). Departure: the thesis' line is
symmetric about μ, which an uneven set (two of three demonstrations at the near box)
pulls towards the near side, so far that the box staple's exploration started on the
valve beside it; this line keeps the same margin beyond the outermost contacts instead
(docs/learning.md). An explicit ``k_e`` gives the thesis' symmetric line."""

AP_DISTANCE = 0.01
"""The approach path ends at the first sample within this distance of x_sp, m (thesis:
"a distance", no value); 1 cm is well below the spacing of the box rows of Fig. 6.5 and
a few samples of a demonstrated approach at 50 Hz. When no sample comes that close, the
AP ends at the sample nearest to x_sp."""

MIN_SPREAD = 1e-4
"""Smallest principal standard deviation of the key points, m, for which an exploration
direction is learned (0.1 mm: below it the trials touched the same point and e would be
noise). Below it :class:`HESkillLearner` raises."""


def average_quaternions(
    quaternions: ArrayLike, weights: ArrayLike | None = None
) -> NDArray[np.float64]:
    """The average orientation of unit quaternions (Markley et al. 2007), (4,) x, y, z, w.

    The eigenvector of the largest eigenvalue of M = Σ_i w_i q_i q_iᵀ; insensitive to the
    sign of each q_i (q and −q are one rotation). The result has w ≥ 0 (the sign is
    arbitrary; fixed for determinism).

    Args:
        quaternions: (M, 4) unit quaternions (x, y, z, w); normalised here.
        weights: optional (M,) non-negative weights.

    Raises:
        ValueError: wrong shape, zero or non-finite quaternions, bad weights.
    """
    q = np.asarray(quaternions, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4 or len(q) == 0:
        raise ValueError(f"quaternions must have shape (M, 4) with M >= 1, got {q.shape}")
    if not np.isfinite(q).all():
        raise ValueError("quaternions contain NaN or inf")
    norms = np.linalg.norm(q, axis=1)
    if (norms < 1e-12).any():
        raise ValueError(f"zero quaternion at row {int(np.argmin(norms))}")
    q = q / norms[:, None]
    w = np.ones(len(q)) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (len(q),) or not np.isfinite(w).all() or (w < 0).any() or w.sum() <= 0:
        raise ValueError(
            f"weights must be {len(q)} finite non-negative numbers, not all zero; got {weights!r}"
        )
    m = (q * w[:, None]).T @ q
    _, vectors = np.linalg.eigh(m)
    mean = vectors[:, -1]
    if mean[3] < 0 or (mean[3] == 0 and mean[np.argmax(np.abs(mean))] < 0):
        mean = -mean
    return np.asarray(mean / np.linalg.norm(mean))


def max_contact_forces(forces: ArrayLike) -> NDArray[np.float64]:
    """F̂_IC^[i]: per trial the force vector of largest norm in the IC data, (I, 3).

    Args:
        forces: (I, N_IC, 3) forces of the contact segment.
    """
    f = np.asarray(forces, dtype=float)
    if f.ndim != 3 or f.shape[2] != 3 or f.shape[1] == 0:
        raise ValueError(f"contact forces must have shape (I, N_IC >= 1, 3), got {f.shape}")
    peak = np.argmax(np.linalg.norm(f, axis=2), axis=1)
    return np.asarray(f[np.arange(len(f)), peak])


def exploration_direction(
    points: ArrayLike, contact_forces: ArrayLike
) -> tuple[NDArray[np.float64], float]:
    """The main exploration vector e_HE and its variance (the principal eigenvalue).

    Args:
        points: key points K_HE (I, 3).
        contact_forces: F̂_IC^[i] (I, 3) *in the thesis' sense*, the force the environment
            exerts on the tool (:class:`HESkillLearner` converts the project's sign).

    Returns:
        ``(e, λ_max)``: the unit principal eigenvector of Σ_HE = Cov(K_HE), signed by the
        thesis rule, and its eigenvalue (m²).
    """
    k = np.asarray(points, dtype=float)
    f = np.asarray(contact_forces, dtype=float)
    if k.ndim != 2 or k.shape[1] != 3 or len(k) < 2:
        raise ValueError(f"key points must have shape (I >= 2, 3), got {k.shape}")
    if f.shape != k.shape:
        raise ValueError(f"contact forces must have the key points' shape {k.shape}, got {f.shape}")
    values, vectors = np.linalg.eigh(np.cov(k, rowvar=False))
    e = vectors[:, -1]
    f_mean = f.mean(axis=0)  # F̄_IC
    # Thesis 6.3.2, exactly: "If [F̄_IC · e_HE is] positive, the main exploration vector
    # e_HE must be inverted to align with the approaching path." (F̄ in the thesis' sense,
    # the reaction on the tool, so the result points against it, i.e. along the approach.)
    if float(f_mean @ e) > 0.0:
        e = -e
    return np.asarray(e), float(values[-1])


def _number(value: Any, name: str, *, positive: bool = True) -> float:
    ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
    if not (ok and math.isfinite(value) and (value > 0 if positive else value >= 0)):
        raise ValueError(
            f"{name} must be a finite number {'>' if positive else '>='} 0, got {value!r}"
        )
    return float(value)


class HESkillLearner(BaseEstimator):
    """Thesis Sec. 6.3.2: the exploration motion of one HE skill from its data R_HE.

    ``fit(X, contact_start=…)`` takes the HE skill's per-trial data (I, N, 15) — NC samples
    first, the IC samples from ``contact_start`` on — or a :class:`SegmentedSkill` of kind
    HE. Pass the data *after* Algorithm 5 when the skill has a parent (e.g. with positions
    from ``SkillRelationLearner.transformed_positions_``), as in Fig. 6.10b.

    Args:
        k_e: half length of the EEP, m (x_sp = μ − k_e e, x_ep = μ + k_e e, the thesis'
            line); ``None``: a margin beyond the outermost contacts, set by
            ``k_e_factor`` (:data:`K_E_FACTOR`).
        k_e_factor: see ``k_e``.
        ap_distance: :data:`AP_DISTANCE`, m.
        eep_speed: speed along the EEP, m/s, which sets the number of EEP points at
            ``sample_rate``; ``None``: the median demonstrated speed of the approach (the
            NC samples), so the exploration runs as fast as the person approached.
        sample_rate: Hz.
        wrench_sign: +1 (default) when the force columns hold the wrench the tool exerts
            on the environment (this project's Eq. 3.3 convention), −1 when they hold the
            sensed reaction (environment on tool, the thesis' contact force).
        min_spread: :data:`MIN_SPREAD`, m.

    Attributes:
        key_points_: K_HE (I, 3) (the last sample of every trial).
        mean_, covariance_: μ_HE (3,), Σ_HE (3, 3).
        direction_: e_HE (3,), unit.
        max_contact_forces_: F̂_IC^[i] (I, 3), in the data's sign convention.
        mean_contact_force_: F̄_IC (3,), in the data's sign convention.
        k_e_: half the length of the exploration line x_sp … x_ep, m.
        start_point_, end_point_: x_sp, x_ep (3,).
        orientation_: the fixed EEP orientation (4,) x, y, z, w: Markley's average of the
            orientations at the key points (the contact points: the last contact sample of
            every trial).
        eep_: P_EEP (M, 3), x_sp … x_ep.
        approach_paths_: P_AP^[i], one (n_i, 3) array per trial.
        paths_: P_HE^[i] = [P_AP^[i], P_EEP], one (n_i + M, 3) array per trial.
    """

    def __init__(
        self,
        k_e: float | None = None,
        k_e_factor: float = K_E_FACTOR,
        ap_distance: float = AP_DISTANCE,
        eep_speed: float | None = None,
        sample_rate: float = SAMPLE_RATE,
        wrench_sign: int = 1,
        min_spread: float = MIN_SPREAD,
    ) -> None:
        self.k_e = k_e
        self.k_e_factor = k_e_factor
        self.ap_distance = ap_distance
        self.eep_speed = eep_speed
        self.sample_rate = sample_rate
        self.wrench_sign = wrench_sign
        self.min_spread = min_spread

    def fit(
        self,
        X: SegmentedSkill | ArrayLike,
        y: Any = None,
        *,
        contact_start: int | None = None,
        name: str = "HE",
    ) -> HESkillLearner:
        """Learn the exploration motion; ``y`` is ignored. Returns ``self``.

        Args:
            X: the HE skill (its ``data`` and ``contact_start`` are used) or its (I, N, 15)
                data.
            contact_start: first IC sample in ``X`` (required for array data).
            name: the skill's label for error messages (taken from a SegmentedSkill).

        Raises:
            ValueError: malformed data, a skill that is not HE, no IC or no NC samples,
                key points that do not spread (no exploration direction), bad parameters.
        """
        if isinstance(X, SegmentedSkill):
            if X.kind != "HE":
                raise ValueError(f"{X.name} is a {X.kind} skill; HESkillLearner needs an HE skill")
            data = np.asarray(X.data, dtype=float)
            contact_start = X.contact_start
            name = X.name
        else:
            data = np.asarray(X, dtype=float)
        if data.ndim != 3 or data.shape[2] < FORCE.stop or data.shape[0] < 2:
            raise ValueError(
                f"{name}: data must have shape (I >= 2, N, 15) (trials, samples, columns), got "
                f"{data.shape}"
            )
        if not np.isfinite(data).all():
            raise ValueError(f"{name}: data contains NaN or inf")
        n = data.shape[1]
        if contact_start is None or not 0 < int(contact_start) < n:
            raise ValueError(
                f"{name}: contact_start must index the first in-contact sample, 0 < "
                f"contact_start < {n} (the HE data is [S_NC, S_IC], both non-empty), got "
                f"{contact_start!r}"
            )
        split = int(contact_start)
        rate = _number(self.sample_rate, "sample_rate")
        ap_distance = _number(self.ap_distance, "ap_distance")
        min_spread = _number(self.min_spread, "min_spread", positive=False)
        if self.wrench_sign not in (1, -1):
            raise ValueError(f"wrench_sign must be +1 or -1, got {self.wrench_sign!r}")

        positions = data[:, :, POSITION]
        points = positions[:, -1]  # K_HE: goal position of every trial
        forces = max_contact_forces(data[:, split:, FORCE])
        # the thesis' contact force is the reaction on the tool: −(tool on environment)
        reaction = -float(self.wrench_sign) * forces
        e, variance = exploration_direction(points, reaction)
        spread = math.sqrt(max(variance, 0.0))
        if spread <= min_spread:
            raise ValueError(
                f"{name}: the contact points of the {len(points)} trials do not spread "
                f"(principal standard deviation {spread:.3g} m <= {min_spread:g} m): an "
                "exploration direction needs demonstrations that touch at different places"
            )
        mean = points.mean(axis=0)
        if self.k_e is None:
            # A margin beyond the outermost contacts on either side: the thesis' line
            # μ ∓ k_e e when the contacts lie symmetric about their mean (always for two
            # demonstrations); an uneven set does not pull the start towards the side most
            # demonstrations touched (see K_E_FACTOR).
            factor = _number(self.k_e_factor, "k_e_factor")
            offsets = (points - mean) @ e
            low, high = float(offsets.min()), float(offsets.max())
            margin = (factor - 1.0) * (high - low) / 2.0
            start = mean + (low - margin) * e
            end = mean + (high + margin) * e
            k_e = (high - low) / 2.0 + margin
        else:
            k_e = _number(self.k_e, "k_e")
            start = mean - k_e * e
            end = mean + k_e * e

        if self.eep_speed is None:
            steps = np.linalg.norm(np.diff(positions[:, :split], axis=1), axis=2)
            speed = float(np.median(steps)) * rate if steps.size else 0.0
            if not speed > 0:
                raise ValueError(
                    f"{name}: the approach (NC samples) does not move; pass eep_speed to set "
                    "the exploration speed"
                )
        else:
            speed = _number(self.eep_speed, "eep_speed")
        count = max(2, math.ceil(float(np.linalg.norm(end - start)) / (speed / rate)) + 1)
        eep = np.linspace(start, end, count)

        approach = [self._approach(p[:split], start, ap_distance) for p in positions]
        quats = data[:, -1, QUATERNION]  # orientation at every trial's contact (key) point
        self.key_points_ = points
        self.mean_ = mean
        self.covariance_ = np.cov(points, rowvar=False)
        self.direction_ = e
        self.max_contact_forces_ = forces
        self.mean_contact_force_ = forces.mean(axis=0)
        self.k_e_ = k_e
        self.start_point_ = start
        self.end_point_ = end
        self.orientation_ = average_quaternions(quats)
        self.eep_ = eep
        self.approach_paths_ = approach
        self.paths_ = [np.concatenate([a, eep]) for a in approach]
        return self

    @staticmethod
    def _approach(
        path: NDArray[np.float64], start: NDArray[np.float64], distance: float
    ) -> NDArray[np.float64]:
        """P_AP of one trial: samples up to the first within ``distance`` of x_sp (inclusive);
        the nearest sample when none is that close."""
        gaps = np.linalg.norm(path - start, axis=1)
        close = np.flatnonzero(gaps < distance)
        stop = int(close[0]) if close.size else int(np.argmin(gaps))
        return path[: stop + 1].copy()

    def resampled_paths(self, n: int) -> NDArray[np.float64]:
        """The I paths P_HE^[i] resampled to ``n`` samples each, (I, n, 3), for Eq. 6.5."""
        return np.stack([lsignal.resample(p, n) for p in self.paths_])
