"""The 30 contact features of thesis Table 4.1 (Sec. 4.2.3) and three contact-frame ones.

:func:`contact_features` maps one contact segment, an (n, 15) array with the columns of
:mod:`fof_framework.demo.model`, to a (33,) vector (:data:`FEATURE_NAMES`): IDs 0–29 are
Table 4.1 (index = table ID, :data:`TABLE_4_1`), IDs 30–32 the *contact-frame* alignments
between the tool axis, the force and the motion (:data:`CONTACT_FRAME`, added in issue 11:
they tell a sideways contour along a straight edge from a slide and a push, which the
table's norms cannot; docs/recognition.md). Every feature is invariant to a rigid
transform of the whole segment (positions rotated and translated, orientations, forces and
torques rotated with the same rotation); the Table 4.1 features are also invariant to a
constant tool-frame offset of the orientation (Sec. 4.2.3, requirements 1 and 4), the
contact-frame ones to a rotation of the tool frame about its own z axis (they read TCP z
as the tool axis, the usual approach-vector convention). Where the table is ambiguous the
reading chosen here is documented in ``docs/recognition.md``; :data:`FEATURE_VERSION`
changes whenever a definition does.

Conventions: ``Δt = 1 / sample_rate``; velocities are central differences (one-sided at the
two ends, as :func:`numpy.gradient`); the orientation displacement between two samples is the
world-frame rotation vector of ``q⁽ᵗ⁺¹⁾ ⊗ q⁽ᵗ⁾⁻¹`` (angle ∈ [0, π], so q and −q agree) and
the angular velocity ``ȯ`` is the central difference of these displacements.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fof_framework.constants import SAMPLE_COLUMNS, SAMPLE_RATE
from fof_framework.demo.model import FORCE, POSITION, QUATERNION, TORQUE
from fof_framework.geometry import matrix_from_quaternion

__all__ = [
    "CONTACT_FRAME",
    "FEATURE_DEPENDENCIES",
    "FEATURE_FAMILIES",
    "FEATURE_NAMES",
    "FEATURE_VERSION",
    "MIN_SAMPLES",
    "TABLE_4_1",
    "ZPC_DEADBAND_ABS",
    "ZPC_DEADBAND_REL",
    "SegmentTooShort",
    "angular_steps",
    "central_velocity",
    "check_samples",
    "contact_features",
    "feature_matrix",
]

FEATURE_VERSION = "table4.1-v1+contact-frame-v1"
"""Identifies the feature definitions; stored feature vectors of another version are not
comparable."""

FEATURE_NAMES: tuple[str, ...] = (
    "duration",  # 0
    "path_length_p",  # 1
    "path_length_o",  # 2
    "path_length_ratio_p",  # 3
    "path_length_ratio_o",  # 4
    "distance_p",  # 5
    "distance_o",  # 6
    "time_to_max_dp",  # 7
    "time_to_max_do",  # 8
    "time_to_max_f",  # 9
    "time_to_max_tau",  # 10
    "mean_abs_dp",  # 11
    "mean_abs_do",  # 12
    "mean_abs_f",  # 13
    "mean_abs_tau",  # 14
    "normalized_sum_f",  # 15
    "normalized_sum_tau",  # 16
    "work_p",  # 17
    "work_o",  # 18
    "mean_power_p",  # 19
    "mean_power_o",  # 20
    "zero_power_crossings",  # 21
    "r2_dp_f",  # 22
    "r2_do_tau",  # 23
    "linearity_p",  # 24
    "planarity_p",  # 25
    "relative_spatial_variance_p",  # 26
    "relative_spatial_variance_o",  # 27
    "relative_wrench_variance_f",  # 28
    "relative_wrench_variance_tau",  # 29
    "force_tool_axis_alignment",  # 30
    "force_motion_alignment",  # 31
    "motion_tool_axis_alignment",  # 32
)
"""Feature names; the index is the ID (of Table 4.1 for 0–29)."""

TABLE_4_1 = slice(0, 30)
"""The columns of the thesis' Table 4.1 (``X[:, TABLE_4_1]`` is the thesis' feature set)."""
CONTACT_FRAME = slice(30, 33)
"""The contact-frame columns (IDs 30–32), this project's addition."""

FEATURE_FAMILIES: dict[str, tuple[str, ...]] = {
    "timing": ("duration", "time_to_max_dp", "time_to_max_do", "time_to_max_f", "time_to_max_tau"),
    "path": (
        "path_length_p",
        "path_length_o",
        "path_length_ratio_p",
        "path_length_ratio_o",
        "distance_p",
        "distance_o",
    ),
    "speed": ("mean_abs_dp", "mean_abs_do"),
    "wrench": (
        "mean_abs_f",
        "mean_abs_tau",
        "normalized_sum_f",
        "normalized_sum_tau",
        "relative_wrench_variance_f",
        "relative_wrench_variance_tau",
    ),
    "energy": ("work_p", "work_o", "mean_power_p", "mean_power_o", "zero_power_crossings"),
    "coupling": ("r2_dp_f", "r2_do_tau"),
    "shape": (
        "linearity_p",
        "planarity_p",
        "relative_spatial_variance_p",
        "relative_spatial_variance_o",
    ),
    "contact_frame": (
        "force_tool_axis_alignment",
        "force_motion_alignment",
        "motion_tool_axis_alignment",
    ),
}
"""The features grouped by what they describe (each name once); the invariance tests and
docs/recognition.md go family by family."""

_TOOL = "tool length"
_SIGN = "wrench sign"
_NOISE_RATE = "sensor noise × sample rate"
_AXIS = "tool axis = TCP z"
FEATURE_DEPENDENCIES: dict[str, tuple[str, ...]] = {
    # the TCP's path, not the tool tip's: the same tip motion with a rotation moves the TCP
    # of a longer tool along another path
    "path_length_p": (_TOOL,),
    "path_length_ratio_p": (_TOOL,),
    "distance_p": (_TOOL,),
    "time_to_max_dp": (_TOOL,),
    "mean_abs_dp": (_TOOL, _NOISE_RATE),
    "mean_abs_do": (_NOISE_RATE,),
    "linearity_p": (_TOOL,),
    "planarity_p": (_TOOL,),
    "relative_spatial_variance_p": (_TOOL,),
    "r2_dp_f": (_TOOL,),
    # moments about the wrist sensor's origin: a longer tool, a longer lever
    "time_to_max_tau": (_TOOL,),
    "mean_abs_tau": (_TOOL,),
    "normalized_sum_tau": (_TOOL,),
    "relative_wrench_variance_tau": (_TOOL,),
    "r2_do_tau": (_TOOL,),
    # energy the tool puts into the environment is positive: the sign convention matters
    "work_p": (_TOOL, _SIGN),
    "mean_power_p": (_TOOL, _SIGN),
    "work_o": (_TOOL, _SIGN),
    "mean_power_o": (_TOOL, _SIGN),
    "zero_power_crossings": (_TOOL, "sample rate", "sensor noise"),
    # the tool axis is TCP z: a tool frame whose z is not along the tool reads another axis
    "force_tool_axis_alignment": (_AXIS,),
    "motion_tool_axis_alignment": (_TOOL, _AXIS),
    "force_motion_alignment": (_TOOL,),
}
"""What a feature depends on besides the skill, where it is not invariant (the rest
depend on nothing but the segment's motion and wrench). World position and orientation,
the robot's base and a tool-frame offset of the orientation change no feature (tested);
durations are in seconds and rates in SI units, so the sample rate enters only where
listed. The dependencies listed are kept on purpose, as Table 4.1 defines the features
(docs/recognition.md, "What the features depend on"); ``wrench sign`` is fixed when a
file is read (``--wrench-sign``)."""

MIN_SAMPLES = 3
"""The fewest samples the features are defined for (central differences need three)."""

ZPC_DEADBAND_ABS = 1e-2
"""|P| ≤ this (W) is treated as zero power by the zero-power-crossing count (ID 21)."""
ZPC_DEADBAND_REL = 0.05
"""… as is |P| ≤ this fraction of the segment's max |P|."""

_EPS_LENGTH = 1e-12
"""Path lengths (m or rad) at or below this count as no motion."""
_ARGMAX_REL = 1e-9
"""Samples within this relative margin of the maximum tie; the first of them wins, so that
rounding (e.g. after a rotation) cannot move time-to-max between equal peaks."""
_R2_REL = 1e-12
"""Total variance at or below this fraction of the mean square counts as constant."""
_R2_RCOND = 1e-10
"""Input directions with less variance than this fraction of the largest are dropped."""


class SegmentTooShort(ValueError):  # noqa: N818 - the name the recognition API promises
    """A segment with fewer than :data:`MIN_SAMPLES` samples."""


def check_samples(
    samples: ArrayLike, *, what: str = "contact segment", min_samples: int = MIN_SAMPLES
) -> NDArray[np.float64]:
    """``samples`` as an (n, 15) float array of at least ``min_samples`` rows with finite
    pose and wrench; the errors name ``what``, the sample and the column.

    Raises:
        SegmentTooShort: fewer than ``min_samples`` rows.
        ValueError: another width, or NaN/inf in pose or wrench.
    """
    arr = np.asarray(samples, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != len(SAMPLE_COLUMNS):
        raise ValueError(
            f"a {what} must have shape (n, {len(SAMPLE_COLUMNS)}) with columns "
            f"{', '.join(SAMPLE_COLUMNS)}; got shape {arr.shape}"
        )
    if len(arr) < min_samples:
        raise SegmentTooShort(
            f"{what} has {len(arr)} sample(s); features need at least {min_samples}"
        )
    wanted = arr[:, : TORQUE.stop]
    if not np.isfinite(wanted).all():
        row, col = np.argwhere(~np.isfinite(wanted))[0]
        raise ValueError(
            f"{what} has a non-finite value (NaN/inf) at sample {row} column {SAMPLE_COLUMNS[col]}"
        )
    return arr


def _relative_rotations(q_to: NDArray, q_from: NDArray) -> tuple[NDArray, NDArray]:
    """Rotation vectors (m, 3) and angles (m,) of ``q_to ⊗ q_from⁻¹`` (world frame)."""
    ax, ay, az, aw = q_to[:, 0], q_to[:, 1], q_to[:, 2], q_to[:, 3]
    bx, by, bz, bw = q_from[:, 0], q_from[:, 1], q_from[:, 2], q_from[:, 3]
    w = aw * bw + ax * bx + ay * by + az * bz
    vx = bw * ax - aw * bx - (ay * bz - az * by)
    vy = bw * ay - aw * by - (az * bx - ax * bz)
    vz = bw * az - aw * bz - (ax * by - ay * bx)
    v = np.stack((vx, vy, vz), axis=1)
    s = np.sqrt(vx * vx + vy * vy + vz * vz)
    # |w| picks the shorter of the two rotations q and −q describe.
    angle = 2.0 * np.arctan2(s, np.abs(w))
    sign = np.where(w < 0.0, -1.0, 1.0)
    tiny = s < 1e-12
    scale = np.where(tiny, 2.0 / np.maximum(np.abs(w), 1e-300), angle / np.where(tiny, 1.0, s))
    return v * (scale * sign)[:, None], angle


def angular_steps(quaternions: ArrayLike) -> NDArray:
    """World-frame rotation vectors (n − 1, 3) of the steps ``q⁽ᵗ⁺¹⁾ ⊗ q⁽ᵗ⁾⁻¹`` (the
    orientation displacement of the conventions above; q and −q agree).

    Raises:
        ValueError: a zero quaternion.
    """
    q = np.asarray(quaternions, dtype=float)
    qn = _norms(q)
    if (qn < 1e-9).any():
        raise ValueError(f"zero quaternion at sample {int(np.argmin(qn))}")
    q = q / qn[:, None]
    return _relative_rotations(q[1:], q[:-1])[0]


def central_velocity(delta: NDArray, dt: float) -> NDArray:
    """Central-difference velocity (n, 3) from the n − 1 consecutive displacements."""
    out = np.empty((len(delta) + 1, delta.shape[1]))
    out[1:-1] = (delta[:-1] + delta[1:]) / (2.0 * dt)
    out[0] = delta[0] / dt
    out[-1] = delta[-1] / dt
    return out


def _norms(x: NDArray) -> NDArray:
    return np.sqrt(np.einsum("ij,ij->i", x, x))


def _time_to_max(norm: NDArray) -> float:
    peak = norm.max()
    first = int(np.argmax(norm >= peak * (1.0 - _ARGMAX_REL)))
    return first / (len(norm) - 1)


def _r2(s_xx_eig: tuple[NDArray, NDArray], s_xy: NDArray, s_yy: NDArray, y_sq: float) -> float:
    """R² of the least-squares fit y = A x + b from the centred scatter matrices.

    SS_res = SS_tot − tr(S_xyᵀ S_xx⁺ S_xy) with SS summed over the output dimensions; the
    pseudo-inverse drops input directions without variance (no motion explains nothing).
    """
    ss_tot = float(np.trace(s_yy))
    if ss_tot <= _R2_REL * y_sq or ss_tot == 0.0:
        return 0.0
    lam, u = s_xx_eig
    keep = lam > _R2_RCOND * max(float(lam[-1]), 0.0)
    proj = u[:, keep].T @ s_xy
    explained = float(np.sum(proj * proj / lam[keep][:, None]))
    return min(1.0, max(0.0, explained / ss_tot))


def _frobenius(block: NDArray, n: int) -> float:
    """Frobenius norm of a (population) covariance block: rotation invariant."""
    return float(np.sqrt(np.sum(block * block))) / n


def _alignment(a: NDArray, b: NDArray, weight: NDArray) -> float:
    """Weighted mean |cos ∠(a⁽ᵗ⁾, b⁽ᵗ⁾)| = Σ |a·b| / Σ ‖a‖‖b‖ (0 where the weights are all 0).

    Weighting by ‖a‖‖b‖ lets samples without force or motion (noise directions) count as
    little as they mean; the absolute value makes it sign-free (a tool pressing down or
    pulling up is equally along its axis).
    """
    total = float(weight.sum())
    if total <= _EPS_LENGTH:
        return 0.0
    return min(1.0, float(np.abs(np.einsum("ij,ij->i", a, b)).sum()) / total)


def contact_features(segment: ArrayLike, *, sample_rate: float = SAMPLE_RATE) -> NDArray:
    """The 33 features of one (n, 15) contact segment: Table 4.1 (IDs 0–29), contact frame
    (IDs 30–32, :data:`CONTACT_FRAME`).

    Raises:
        SegmentTooShort: fewer than :data:`MIN_SAMPLES` samples.
        ValueError: wrong width, NaN/inf in pose or wrench, or a zero quaternion.
    """
    arr = check_samples(segment)
    n = len(arr)
    dt = 1.0 / sample_rate
    p = arr[:, POSITION]
    q = arr[:, QUATERNION]
    qn = _norms(q)
    if (qn < 1e-9).any():
        raise ValueError(f"contact segment has a zero quaternion at sample {int(np.argmin(qn))}")
    q = q / qn[:, None]
    f = arr[:, FORCE]
    tau = arr[:, TORQUE]
    z = np.zeros(len(FEATURE_NAMES))

    z[0] = n / sample_rate  # ID 0, s

    # One batched call: consecutive steps, every sample to the last, the first to each.
    last = np.repeat(q[-1:], n, axis=0)
    first = np.repeat(q[:1], n, axis=0)
    rv, ang = _relative_rotations(
        np.concatenate((q[1:], last, q)), np.concatenate((q[:-1], q, first))
    )
    do, dangle = rv[: n - 1], ang[: n - 1]
    to_last = ang[n - 1 : 2 * n - 1]
    rot = rv[2 * n - 1 :]  # world-frame rotation from the first orientation to each

    # Consecutive displacements: exact geometry for path length and work.
    dp = np.diff(p, axis=0)
    d_p = float(_norms(dp).sum())
    d_o = float(dangle.sum())
    z[1], z[2] = d_p, d_o

    end_to_start_p = float(np.linalg.norm(p[-1] - p[0]))
    # No motion at all counts as perfectly straight (see docs); the triangle inequality
    # bounds the ratio by 1 up to rounding.
    z[3] = min(end_to_start_p / d_p, 1.0) if d_p > _EPS_LENGTH else 1.0
    z[4] = min(float(to_last[0]) / d_o, 1.0) if d_o > _EPS_LENGTH else 1.0

    z[5] = float(_norms(p[-1] - p).max())  # ID 5: max_t ‖p⁽ᴺ⁾ − p⁽ᵗ⁾‖
    z[6] = float(to_last.max())  # ID 6: max_t ∠(q⁽ᴺ⁾, q⁽ᵗ⁾)

    v = central_velocity(dp, dt)
    w = central_velocity(do, dt)
    stacked = np.concatenate((p, rot, v, w, f, tau), axis=1)  # (n, 18)
    triples = stacked.reshape(n, 6, 3)
    norms = np.sqrt(np.einsum("nki,nki->kn", triples, triples))
    nf, nt = norms[4], norms[5]
    for k in range(4):
        z[7 + k] = _time_to_max(norms[2 + k])
    z[11:15] = norms[2:].mean(axis=1)

    sums = stacked.sum(axis=0)
    z[15] = float(np.linalg.norm(sums[12:15])) / n
    z[16] = float(np.linalg.norm(sums[15:18])) / n

    # Trapezoidal work Σ ½(f⁽ᵗ⁾ + f⁽ᵗ⁺¹⁾)ᵀ Δp⁽ᵗ⁾: exactly F·L for a constant force along a
    # straight path, whatever the speed profile.
    work_p = 0.5 * float(np.einsum("ij,ij->", f[:-1] + f[1:], dp))
    work_o = 0.5 * float(np.einsum("ij,ij->", tau[:-1] + tau[1:], do))
    z[17], z[18] = work_p, work_o
    span = (n - 1) * dt
    z[19], z[20] = work_p / span, work_o / span

    power = np.einsum("ij,ij->i", f, v)
    abs_power = np.abs(power)
    deadband = max(ZPC_DEADBAND_ABS, ZPC_DEADBAND_REL * float(abs_power.max()))
    signs = power[abs_power > deadband] > 0.0
    z[21] = float(np.count_nonzero(signs[1:] != signs[:-1]))

    centred = stacked - sums / n
    scatter = centred.T @ centred  # (18, 18) blocks: p, rot, ṗ, ȯ, f, ϱ
    lam, vec = np.linalg.eigh(np.stack((scatter[0:3, 0:3], scatter[6:9, 6:9], scatter[9:12, 9:12])))
    sq = np.einsum("ni,ni->i", stacked[:, 12:], stacked[:, 12:])
    z[22] = _r2((lam[1], vec[1]), scatter[6:9, 12:15], scatter[12:15, 12:15], float(sq[:3].sum()))
    z[23] = _r2((lam[2], vec[2]), scatter[9:12, 15:18], scatter[15:18, 15:18], float(sq[3:].sum()))

    eig = lam[0][::-1].clip(min=0.0) / n
    total = float(eig.sum())
    if total > _EPS_LENGTH**2:
        z[24] = eig[0] / total
        z[25] = (eig[0] + eig[1]) / total
    else:
        z[24] = z[25] = 1.0  # all positions coincide: trivially on a line and a plane

    z[26] = _frobenius(scatter[0:3, 0:3], n) / d_p if d_p > _EPS_LENGTH else 0.0
    z[27] = _frobenius(scatter[3:6, 3:6], n) / d_o if d_o > _EPS_LENGTH else 0.0
    fmax, tmax = float(nf.max()), float(nt.max())
    z[28] = _frobenius(scatter[12:15, 12:15], n) / fmax if fmax > 0.0 else 0.0
    z[29] = _frobenius(scatter[15:18, 15:18], n) / tmax if tmax > 0.0 else 0.0

    # Contact frame: the three angles between the tool axis (TCP z), the force and the
    # motion. A slide presses along the tool and moves across it (1, 0, 0), a contour
    # presses and moves across it (0, 0, 0), a push moves along its force (·, 1, ·), an
    # insert moves along its axis (·, ·, 1) — whatever the world axes.
    axis = matrix_from_quaternion(q.T)[:, 2].T  # TCP z of every sample, (n, 3)
    nv = norms[2]
    z[30] = _alignment(f, axis, nf)
    z[31] = _alignment(f, v, nf * nv)
    z[32] = _alignment(v, axis, nv)
    return z


def feature_matrix(segments: Sequence[ArrayLike], *, sample_rate: float = SAMPLE_RATE) -> NDArray:
    """Features of many segments as an (m, 33) matrix (``(0, 33)`` for none).

    Raises:
        SegmentTooShort, ValueError: as :func:`contact_features`; the message names the
            index of the offending segment.
    """
    out = np.empty((len(segments), len(FEATURE_NAMES)))
    for i, seg in enumerate(segments):
        try:
            out[i] = contact_features(seg, sample_rate=sample_rate)
        except SegmentTooShort as exc:
            raise SegmentTooShort(f"segment {i}: {exc}") from None
        except ValueError as exc:
            raise ValueError(f"segment {i}: {exc}") from None
    return out
