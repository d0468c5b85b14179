"""Collaborative incremental programming (CIP): task graphs built with the robot (7.3).

The numeric core of thesis Sec. 7.3 "Collaborative Programming with Task Graphs": the
person demonstrates an action once, the robot repeats it, executes it under monitoring and
asks the person when it detects an anomaly; the answer extends the task graph with a
decision state and a new action, or refines the running action.

* :mod:`.action` — 7.3.3–7.3.4: one action from one demonstration and the robot's
  repetition(s) (DTW alignment, GMM/GMR or per-step moments, Eq. 7.8), automatic
  per-modality thresholds (Eqs. 7.9, 7.10), an anomaly after e = 30 steps
  (:class:`IncrementalAction`);
* :mod:`.graph` — 7.3.4–7.3.5, Fig. 7.17: the task graph of start, end and decision
  states with actions as edges, graph extension at ``t_α`` (Eq. 7.11), user- and
  auto-refinement, the decision in a DS (Eq. 7.12), validation, DOT and dict export
  (:class:`TaskGraph`);
* :mod:`.user` — the person in the loop: the :class:`User` protocol, a deterministic
  :class:`SimulatedUser`, :class:`CallbackUser` and :func:`apply_decision`.

The names below are imported on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ...lazy_exports import lazy_exports

if TYPE_CHECKING:
    from .action import DEFAULT_ALPHA, IncrementalAction, modality_columns
    from .graph import (
        ActionEdge,
        Node,
        PendingAnomaly,
        TaskGraph,
        TrialRef,
        anomaly_modality,
        split_index,
    )
    from .user import (
        CallbackUser,
        Decision,
        PatienceExhaustedError,
        SimulatedUser,
        User,
        apply_decision,
    )

_LAZY: dict[str, str] = {
    "DEFAULT_ALPHA": "action",
    "IncrementalAction": "action",
    "modality_columns": "action",
    "ActionEdge": "graph",
    "Node": "graph",
    "PendingAnomaly": "graph",
    "TaskGraph": "graph",
    "TrialRef": "graph",
    "anomaly_modality": "graph",
    "split_index": "graph",
    "CallbackUser": "user",
    "Decision": "user",
    "PatienceExhaustedError": "user",
    "SimulatedUser": "user",
    "User": "user",
    "apply_decision": "user",
}

__getattr__, __dir__ = lazy_exports(__name__, _LAZY)

__all__ = [
    "DEFAULT_ALPHA",
    "ActionEdge",
    "CallbackUser",
    "Decision",
    "IncrementalAction",
    "Node",
    "PatienceExhaustedError",
    "PendingAnomaly",
    "SimulatedUser",
    "TaskGraph",
    "TrialRef",
    "User",
    "anomaly_modality",
    "apply_decision",
    "modality_columns",
    "split_index",
]
