"""Sequential batch programming (SBP): conditional tasks from a batch of demonstrations.

The numeric core of thesis Sec. 7.2 "Multiple Solutions": a person demonstrates every
way a task may have to be solved (e.g. sorting full and empty cartons by their weight),
without labelling the demonstrations, and says how many solutions S there are. Then

* :mod:`.clustering` — 7.2.2: z-transform, multivariate DTW distance matrix, single-
  linkage hierarchical clustering into S clusters, medoid per cluster, alignment of the
  cluster's demonstrations to the medoid (:class:`SolutionClustering`);
* :mod:`.action` — 7.2.3: one probabilistic action per solution, a time-based GMM over
  the aligned demonstrations and GMR: mean ``Y_s`` (N, 15) and covariance ``Z_s``
  (N, 15, 15) per step, regularised (:class:`ProbabilisticAction`);
* :mod:`.monitor` — 7.1.6, 7.2.5: the Mahalanobis distance ``D_M`` (Eq. 7.2) and the
  per-modality distances ``D_p, D_f, D_g, D_h``, a threshold ε held for e consecutive
  steps, anomaly events (:class:`Monitor`, :class:`AnomalyEvent`);
* :mod:`.scheduler` — 7.2.4, Algorithm 7: the solution pool, the nominal solution
  (strategies i–iii), the alternative closest to the erroneous state (Eqs. 7.5–7.7),
  entered at that state after an interpolated approach, ``stop_on_error`` when none is
  left, and a trace of every decision (:class:`Scheduler`, :class:`SolutionPool`).

Everything is numpy in, numpy out; no simulator. The names below are imported on first
use: importing this package loads neither scikit-learn, scipy nor numba.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ...lazy_exports import lazy_exports

if TYPE_CHECKING:
    from .action import (
        BLOCKS,
        SENSOR_NOISE_STD,
        ProbabilisticAction,
        noise_floor,
    )
    from .clustering import (
        SolutionClustering,
        consistent_quaternions,
        z_transform,
    )
    from .monitor import (
        MODALITIES,
        AnomalyEvent,
        MahalanobisFactors,
        Monitor,
        MonitorDistances,
        mahalanobis,
    )
    from .scheduler import (
        NOMINAL_STRATEGIES,
        Decision,
        Scheduler,
        Solution,
        SolutionPool,
        TraceEntry,
        approach,
        closest_state,
    )

_LAZY: dict[str, str] = {
    "BLOCKS": "action",
    "SENSOR_NOISE_STD": "action",
    "ProbabilisticAction": "action",
    "noise_floor": "action",
    "SolutionClustering": "clustering",
    "consistent_quaternions": "clustering",
    "z_transform": "clustering",
    "MODALITIES": "monitor",
    "AnomalyEvent": "monitor",
    "MahalanobisFactors": "monitor",
    "Monitor": "monitor",
    "MonitorDistances": "monitor",
    "mahalanobis": "monitor",
    "NOMINAL_STRATEGIES": "scheduler",
    "Decision": "scheduler",
    "Scheduler": "scheduler",
    "Solution": "scheduler",
    "SolutionPool": "scheduler",
    "TraceEntry": "scheduler",
    "approach": "scheduler",
    "closest_state": "scheduler",
}

__getattr__, __dir__ = lazy_exports(__name__, _LAZY)

__all__ = [
    "BLOCKS",
    "MODALITIES",
    "NOMINAL_STRATEGIES",
    "SENSOR_NOISE_STD",
    "AnomalyEvent",
    "Decision",
    "MahalanobisFactors",
    "Monitor",
    "MonitorDistances",
    "ProbabilisticAction",
    "Scheduler",
    "Solution",
    "SolutionClustering",
    "SolutionPool",
    "TraceEntry",
    "approach",
    "closest_state",
    "consistent_quaternions",
    "mahalanobis",
    "noise_floor",
    "z_transform",
]
