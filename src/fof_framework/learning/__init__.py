"""The learning toolkit of thesis chapters 6–7: small estimators, numpy arrays in and out.

* :mod:`.dtw` — multivariate dynamic time warping (distance, path, distance matrix,
  alignment to a reference, medoid; Sakoe–Chiba band), compiled with numba (6.2.2,
  7.2.2);
* :mod:`.gmr` — a time-based Gaussian mixture and Gaussian mixture regression
  (:class:`TimeGMM`, mean and covariance per step; 6.3.2, 7.2.3);
* :mod:`.dmp` — dynamic movement primitives for position and for orientation
  (quaternion log/exp maps) with adaptable start and goal (6.3.2);
* :mod:`.signal` — zero-phase Butterworth low-pass and resampling;
* :mod:`.exploration` — haptic exploration learned from demonstrations (ch. 6).

The names below are imported on first use (numba and scikit-learn load only then).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy_exports import lazy_exports

if TYPE_CHECKING:
    from .dmp import OrientationDMP, PositionDMP
    from .dtw import align_to, dtw_distance, dtw_matrix, dtw_path, medoid
    from .gmr import TimeGMM
    from .signal import butter_lowpass, resample

_LAZY: dict[str, str] = {
    "OrientationDMP": "dmp",
    "PositionDMP": "dmp",
    "align_to": "dtw",
    "dtw_distance": "dtw",
    "dtw_matrix": "dtw",
    "dtw_path": "dtw",
    "medoid": "dtw",
    "TimeGMM": "gmr",
    "butter_lowpass": "signal",
    "resample": "signal",
}

__getattr__, __dir__ = lazy_exports(__name__, _LAZY)

__all__ = [
    "OrientationDMP",
    "PositionDMP",
    "TimeGMM",
    "align_to",
    "butter_lowpass",
    "dtw_distance",
    "dtw_matrix",
    "dtw_path",
    "medoid",
    "resample",
]
