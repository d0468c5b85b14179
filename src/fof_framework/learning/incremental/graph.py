"""The task graph of collaborative incremental programming (thesis 7.3.4–7.3.5, Fig. 7.17).

Nodes are system states of kind ``start``, ``end`` and ``decision`` (DS); every directed
edge is an action: an :class:`~.action.IncrementalAction` together with the names of the
trials it was learned from (the arrays live in :attr:`TaskGraph.data`). The graph grows by

* :meth:`TaskGraph.create` — the first demonstration and its repetition become the
  action ``s1`` from ``start`` to ``end`` (Fig. 7.17a–b);
* :meth:`TaskGraph.run` / :meth:`TaskGraph.record_anomaly` — an execution of an action
  and the anomaly the monitor raised (Fig. 7.17c–d); it stays *pending* until the person
  decides;
* :meth:`TaskGraph.extend` — *graph extension*: the action is split at
  ``t_α = t_thresh + α e`` (Eq. 7.11) into ``s1A`` (steps ``[0, t_α)``) and ``s1B``
  (``[t_α, N)``), a decision state is inserted between them, and the person's new
  demonstration, appended to the execution ``M`` recorded during ``[t_α, t_anomaly]``
  (``X̃_Udem = [M, X_Udem]``), and the robot's repetition of it become the second
  outgoing action ``s2`` (Fig. 7.17e–h);
* :meth:`TaskGraph.refine` — *action refinement* in ``user`` or ``auto`` mode: the new
  trial ``X_Rref``, appended to the execution before the anomaly (``X̃_Rref = [M,
  X_Rref]``), is added to the action's trials and the action is learned again (7.3.3);
* :meth:`TaskGraph.decide` — in a decision state the outgoing action whose first state
  is nearest to the measured state in the anomalous modality, Euclidean (Eq. 7.12).

Every operation is atomic: it builds a new graph and swaps it in only when it succeeded,
so a ValueError leaves the graph as it was. :meth:`TaskGraph.to_dict` gives a JSON-able
description (names, edges, trial names, thresholds; not the arrays) for the knowledge
base, :meth:`TaskGraph.from_dict` learns the actions again from it and the arrays.

Choices where the thesis is vague:

* ``t_α`` is rounded to the nearest step; both parts of a split action need ≥ 2 steps.
* The parts ``s1A`` and ``s1B`` are encoded again from their slices of ``s1``'s aligned
  trials and get thresholds by Eqs. 7.9/7.10 over their own steps.
* The decision modality of a DS is the modality whose run triggered the anomaly, the one
  with the largest ``D_m / ε_m`` when several did.
* In ``auto`` refinement the robot continues the timed trajectory, so ``M`` plus the
  continuation must cover the action's N steps; ``user`` refinement takes a
  demonstration of any length. In both the new trial is DTW-aligned like a repetition.
* The new action ``s2`` ends in the node ``target`` (default: the end node ``end``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constants import SAMPLE_WIDTH
from ...demo.model import QUATERNION
from ..solutions.clustering import validate_demonstrations
from ..solutions.monitor import TOTAL, AnomalyEvent
from .action import DEFAULT_ALPHA, IncrementalAction, modality_columns

__all__ = [
    "FORMAT",
    "NODE_KINDS",
    "ActionEdge",
    "Node",
    "PendingAnomaly",
    "TaskGraph",
    "TrialRef",
    "anomaly_modality",
    "split_index",
]

FloatArray = NDArray[np.float64]
NodeKind = Literal["start", "end", "decision"]
NODE_KINDS: tuple[str, ...] = ("start", "end", "decision")
FORMAT = "fof-cip-task-graph"
"""The ``format`` field of :meth:`TaskGraph.to_dict`."""
_VERSION = 1


@dataclass(frozen=True)
class Node:
    """A system state (thesis 7.3.4): ``start``, ``end`` or ``decision`` (DS).

    Attributes:
        name: unique node name.
        kind: one of :data:`NODE_KINDS`.
        modality: of a DS, the modality its decision compares (Eq. 7.12).
        action: of a DS, the action that was split to create it (None otherwise).
    """

    name: str
    kind: str
    modality: str | None = None
    action: str | None = None


@dataclass(frozen=True)
class TrialRef:
    """A trial an action learned from: the name of its array in :attr:`TaskGraph.data`
    and whether it was DTW-aligned to the demonstration (``aligned=False``: it already is
    on the demonstration's time axis)."""

    name: str
    align: bool = True


@dataclass(frozen=True)
class ActionEdge:
    """An action of the graph: a directed edge from ``source`` to ``target`` (7.3.4).

    Attributes:
        name: the action's name (``s1``, ``s1A``, ``s2`` …).
        source, target: node names.
        action: the fitted :class:`~.action.IncrementalAction`.
        demonstration: the name of its demonstration ``X_U`` in :attr:`TaskGraph.data`.
        repetitions: its further trials (robot repetitions, refinements).
    """

    name: str
    source: str
    target: str
    action: IncrementalAction = field(repr=False)
    demonstration: str
    repetitions: tuple[TrialRef, ...] = ()


@dataclass(frozen=True)
class PendingAnomaly:
    """An anomaly waiting for the person's decision (Fig. 7.17d).

    Attributes:
        action: the name of the action that was running.
        event: the monitor's event (``onset_index`` is t_thresh, ``index`` t_anomaly).
        measured: the recorded execution ``M``, row k = trajectory step k, at least up to
            ``event.index`` (read-only copy).
    """

    action: str
    event: AnomalyEvent
    measured: FloatArray = field(repr=False)


def split_index(event: AnomalyEvent, consecutive: int, alpha: float = DEFAULT_ALPHA) -> int:
    """``t_α = t_thresh + α e`` (Eq. 7.11), rounded to a step.

    Args:
        event: the anomaly; ``event.onset_index`` is t_thresh.
        consecutive: e.
        alpha: α, 0 < α < 1.

    Raises:
        ValueError: α outside (0, 1).
    """
    if isinstance(alpha, bool) or not isinstance(alpha, int | float) or not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must lie in (0, 1) (thesis Eq. 7.11), got {alpha!r}")
    return int(event.onset_index + round(alpha * consecutive))


def anomaly_modality(action: IncrementalAction, event: AnomalyEvent) -> str:
    """The modality that caused an anomaly (7.3.5): of those whose run reached e steps,
    the one with the largest ``D_m / ε_m``; else of those above ε_m; else the dominant."""
    names = [m for m in event.triggered_by if m != TOTAL] or list(event.exceeded)
    if not names:
        return event.dominant
    thr = action.thresholds_
    return max(names, key=lambda m: event.modality_distances[m] / thr[m])


def _series(value: ArrayLike, what: str) -> FloatArray:
    return validate_demonstrations([value], width=SAMPLE_WIDTH, min_samples=1, what=what)[0]


def _readonly(arr: FloatArray) -> FloatArray:
    out = np.array(arr, dtype=np.float64)
    out.setflags(write=False)
    return out


class TaskGraph:
    """A CIP task graph (thesis 7.3.4, Fig. 7.17h); see the module docstring.

    Args:
        template: the unfitted :class:`~.action.IncrementalAction` whose parameters every
            new action uses (default: ``IncrementalAction()``).

    An empty graph is built with :meth:`add_node` and :meth:`add_action` or, as in the
    thesis, with :meth:`create`.
    """

    def __init__(self, template: IncrementalAction | None = None) -> None:
        self.template = (IncrementalAction() if template is None else template).clone()
        self._nodes: dict[str, Node] = {}
        self._edges: dict[str, ActionEdge] = {}
        self._data: dict[str, FloatArray] = {}
        self._pending: PendingAnomaly | None = None

    # -- construction --------------------------------------------------------------------

    @classmethod
    def create(
        cls,
        demonstration: ArrayLike,
        repetitions: ArrayLike | Sequence[ArrayLike] = (),
        *,
        name: str = "s1",
        template: IncrementalAction | None = None,
    ) -> TaskGraph:
        """``start —s1→ end`` from the first demonstration and its repetition(s)
        (Fig. 7.17a–b)."""
        graph = cls(template)
        graph.add_node("start", "start")
        graph.add_node("end", "end")
        graph.add_action(name, "start", "end", demonstration, repetitions)
        graph.validate()
        return graph

    def _copy(self) -> TaskGraph:
        new = TaskGraph(self.template)
        new._nodes = dict(self._nodes)
        new._edges = dict(self._edges)
        new._data = dict(self._data)
        new._pending = self._pending
        return new

    def _swap(self, new: TaskGraph) -> None:
        self._nodes, self._edges = new._nodes, new._edges
        self._data, self._pending = new._data, new._pending

    def add_node(
        self, name: str, kind: str, *, modality: str | None = None, action: str | None = None
    ) -> None:
        """Add a node (no validation of the whole graph; see :meth:`validate`).

        Raises:
            ValueError: an empty or used name, an unknown kind or modality.
        """
        if not isinstance(name, str) or not name:
            raise ValueError(f"a node name must be a non-empty string, got {name!r}")
        if name in self._nodes:
            raise ValueError(f"node {name!r} already exists")
        if kind not in NODE_KINDS:
            raise ValueError(f"unknown node kind {kind!r}: use {list(NODE_KINDS)}")
        if modality is not None:
            modality_columns(modality)
        self._nodes[name] = Node(name, kind, modality, action)

    def add_action(
        self,
        name: str,
        source: str,
        target: str,
        demonstration: ArrayLike,
        repetitions: ArrayLike | Sequence[ArrayLike] = (),
        *,
        align: bool | Sequence[bool] = True,
    ) -> ActionEdge:
        """Learn an action from its trials (7.3.3) and add it as an edge (atomic).

        The arrays are stored in :attr:`data` as ``"<name>.U"`` and ``"<name>.R<i>"``.

        Raises:
            ValueError: a used name, unknown nodes, bad trials.
        """
        new = self._copy()
        edge = new._add_action(name, source, target, demonstration, repetitions, align)
        self._swap(new)
        return edge

    def _add_action(
        self,
        name: str,
        source: str,
        target: str,
        demonstration: ArrayLike,
        repetitions: ArrayLike | Sequence[ArrayLike],
        align: bool | Sequence[bool],
        refs: Sequence[str] | None = None,
    ) -> ActionEdge:
        if not isinstance(name, str) or not name:
            raise ValueError(f"an action name must be a non-empty string, got {name!r}")
        if name in self._edges:
            raise ValueError(f"action {name!r} already exists")
        for node in (source, target):
            if node not in self._nodes:
                raise ValueError(f"unknown node {node!r}")
        if self._nodes[source].kind == "end":
            raise ValueError(f"an action cannot leave the end node {source!r}")
        if self._nodes[target].kind == "start":
            raise ValueError(f"an action cannot enter the start node {target!r}")
        if isinstance(repetitions, np.ndarray) and repetitions.ndim == 2:
            repetitions = [repetitions]
        reps = list(repetitions)  # type: ignore[arg-type]
        action = self.template.clone().fit(demonstration, reps, align=align)
        names = list(refs) if refs is not None else self._trial_names(name, len(reps))
        self._data[names[0]] = _readonly(np.asarray(demonstration, dtype=np.float64))
        for ref, rep in zip(names[1:], reps, strict=True):
            self._data[ref] = _readonly(np.asarray(rep, dtype=np.float64))
        edge = ActionEdge(
            name,
            source,
            target,
            action,
            names[0],
            tuple(TrialRef(r, f) for r, f in zip(names[1:], action.align_flags_, strict=True)),
        )
        self._edges[name] = edge
        return edge

    def _trial_names(self, action: str, n_reps: int, first: int = 0) -> list[str]:
        names = [f"{action}.U"] if first == 0 else []
        names += [f"{action}.R{i}" for i in range(first, first + n_reps)]
        for ref in names:
            if ref in self._data:
                raise ValueError(f"trial name {ref!r} is already used")
        return names

    # -- access --------------------------------------------------------------------------

    @property
    def nodes(self) -> Mapping[str, Node]:
        """The nodes by name (read-only view)."""
        return MappingProxyType(self._nodes)

    @property
    def edges(self) -> Mapping[str, ActionEdge]:
        """The actions by name (read-only view)."""
        return MappingProxyType(self._edges)

    @property
    def data(self) -> Mapping[str, FloatArray]:
        """The trials of all actions by name (read-only arrays); what :meth:`from_dict`
        needs besides the dict."""
        return MappingProxyType(self._data)

    @property
    def pending(self) -> PendingAnomaly | None:
        """The anomaly waiting for a decision, if any."""
        return self._pending

    def action(self, name: str) -> IncrementalAction:
        """The fitted action of edge ``name``."""
        return self._edge(name).action

    def _edge(self, name: str) -> ActionEdge:
        edge = self._edges.get(name) if isinstance(name, str) else None
        if edge is None:
            raise ValueError(f"unknown action {name!r}: the graph has {sorted(self._edges)}")
        return edge

    def outgoing(self, node: str) -> list[str]:
        """The names of the actions leaving ``node`` (in insertion order)."""
        if node not in self._nodes:
            raise ValueError(f"unknown node {node!r}")
        return [e.name for e in self._edges.values() if e.source == node]

    def trials(self, action: str) -> list[FloatArray]:
        """The stored trials of an action, demonstration first."""
        edge = self._edge(action)
        return [self._data[edge.demonstration]] + [self._data[r.name] for r in edge.repetitions]

    # -- execution and anomalies (7.3.4) ---------------------------------------------------

    def run(self, action: str, states: ArrayLike) -> AnomalyEvent | None:
        """Monitor a recorded execution of ``action`` (row k = step k, 7.3.4).

        The first anomaly, if any, becomes :attr:`pending` (with ``states`` as ``M``);
        without one the pending anomaly is left as it was.
        """
        edge = self._edge(action)
        x = _series(states, "execution")
        event = edge.action.monitor(solution=action).scan(x)
        if event is not None:
            self.record_anomaly(action, event, x)
        return event

    def record_anomaly(self, action: str, event: AnomalyEvent, measured: ArrayLike) -> None:
        """Make ``event`` of ``action`` the pending anomaly (the robot stops, 7.3.4).

        Raises:
            ValueError: an unknown action, an event outside the action, ``measured`` not
                covering the steps up to the event.
        """
        self._pending = self._check_anomaly(action, event, measured)

    def _check_anomaly(
        self, action: str, event: AnomalyEvent, measured: ArrayLike
    ) -> PendingAnomaly:
        edge = self._edge(action)
        if not isinstance(event, AnomalyEvent):
            raise ValueError(f"expected an AnomalyEvent, got {type(event).__name__}")
        n = len(edge.action)
        if not 0 <= event.onset_index <= event.index < n:
            raise ValueError(
                f"the anomaly (steps {event.onset_index} … {event.index}) is outside "
                f"action {action!r} of {n} steps"
            )
        x = _series(measured, "execution")
        if len(x) <= event.index:
            raise ValueError(
                f"the measured execution has {len(x)} steps, the anomaly is at step "
                f"{event.index}: M must cover the steps up to the anomaly"
            )
        return PendingAnomaly(action, event, _readonly(x))

    def _resolve(
        self, action: str, anomaly: AnomalyEvent | None, measured: ArrayLike | None
    ) -> PendingAnomaly:
        self._edge(action)
        pending = self._pending
        if anomaly is None:
            if pending is None:
                raise ValueError(f"no pending anomaly: run action {action!r} first")
            if pending.action != action:
                raise ValueError(
                    f"the pending anomaly belongs to action {pending.action!r}, not {action!r}"
                )
            if measured is None:
                return pending
            return self._check_anomaly(action, pending.event, measured)
        if measured is None:
            if pending is not None and pending.action == action and pending.event is anomaly:
                return pending
            raise ValueError("give the measured execution M with an anomaly that is not pending")
        return self._check_anomaly(action, anomaly, measured)

    @staticmethod
    def _modality(edge: ActionEdge, event: AnomalyEvent) -> str:
        return anomaly_modality(edge.action, event)

    # -- graph extension (7.3.4, Eq. 7.11) ---------------------------------------------------

    def extended_demonstration(
        self,
        action: str,
        new_demonstration: ArrayLike,
        anomaly: AnomalyEvent | None = None,
        *,
        measured: ArrayLike | None = None,
        alpha: float = DEFAULT_ALPHA,
    ) -> FloatArray:
        """``X̃_Udem = [M(t_α … t_anomaly), X_Udem]``, what the robot repeats (7.3.4)."""
        pending = self._resolve(action, anomaly, measured)
        edge = self._edges[action]
        t_alpha = split_index(pending.event, int(edge.action.consecutive), alpha)
        demo = _series(new_demonstration, "new demonstration")
        return np.concatenate([pending.measured[t_alpha : pending.event.index + 1], demo])

    def extend(
        self,
        action: str,
        anomaly: AnomalyEvent | None = None,
        new_demonstration: ArrayLike | None = None,
        *,
        measured: ArrayLike | None = None,
        repetitions: ArrayLike | Sequence[ArrayLike] = (),
        alpha: float = DEFAULT_ALPHA,
        names: tuple[str, str, str] | None = None,
        target: str | None = None,
    ) -> str:
        """Graph extension (thesis 7.3.4, Fig. 7.17e–h); returns the new DS's name.

        ``action`` is split at ``t_α = t_thresh + α e`` (Eq. 7.11) into the head (steps
        ``[0, t_α)``, from the old source to the new DS) and the tail (``[t_α, N)``, from
        the DS to the old target); the new action learned from
        ``X̃_Udem = [M(t_α … t_anomaly), X_Udem]`` and ``repetitions`` (the robot's
        repetition(s) of ``X̃_Udem``, DTW-aligned) leaves the DS for ``target``.

        Args:
            action: the action that was running.
            anomaly: its event; None: the pending anomaly of ``action``.
            new_demonstration: ``X_Udem``, the person's demonstration from the anomalous
                state.
            measured: the execution ``M`` (row k = step k, up to the anomaly at least);
                None: the pending anomaly's.
            repetitions: the robot's repetition(s) of :meth:`extended_demonstration`.
            alpha: α of Eq. 7.11, 0 < α < 1.
            names: (head, tail, new action); default ``(s1A, s1B, s<k+1>)``.
            target: the node the new action ends in; default ``"end"``.

        Raises:
            ValueError: no pending anomaly or one of another action, an unknown action or
                node, used names, bad arrays, a split leaving a part of < 2 steps. The
                graph is unchanged.
        """
        pending = self._resolve(action, anomaly, measured)
        if new_demonstration is None:
            raise ValueError("graph extension needs the person's new demonstration")
        edge = self._edges[action]
        event = pending.event
        t_alpha = split_index(event, int(edge.action.consecutive), alpha)
        n = len(edge.action)
        if not 2 <= t_alpha <= n - 2:
            raise ValueError(
                f"t_alpha = {t_alpha} leaves a part of < 2 steps of action {action!r} ({n} steps)"
            )
        head, tail, new_name = names or (f"{action}A", f"{action}B", self._next_name())
        target = "end" if target is None else target
        if len({head, tail, new_name}) != 3:
            raise ValueError(f"the three action names must differ, got {(head, tail, new_name)}")
        for nm in (head, tail, new_name):
            if nm in self._edges and nm != action:
                raise ValueError(f"action {nm!r} already exists")
        if target not in self._nodes or self._nodes[target].kind == "start":
            raise ValueError(f"unknown target node {target!r}")
        demo = _series(new_demonstration, "new demonstration")
        extended = np.concatenate([pending.measured[t_alpha : event.index + 1], demo])

        new = self._copy()
        del new._edges[action]
        for ref in (edge.demonstration, *(r.name for r in edge.repetitions)):
            new._data.pop(ref, None)  # the parts hold their own slices
        ds = new._next_ds()
        new.add_node(ds, "decision", modality=self._modality(edge, event), action=action)
        part_a, part_b = edge.action.split(t_alpha)
        for part_name, part, src, dst in (
            (head, part_a, edge.source, ds),
            (tail, part_b, ds, edge.target),
        ):
            refs = new._trial_names(part_name, len(part.aligned_) - 1)
            new._add_action(part_name, src, dst, part.aligned_[0], part.aligned_[1:], False, refs)
        new._add_action(new_name, ds, target, extended, repetitions, True)
        new._pending = None
        new.validate()
        self._swap(new)
        return ds

    def _next_name(self) -> str:
        numbers = [int(m.group(1)) for n in self._edges if (m := re.match(r"s(\d+)", n))]
        return f"s{max(numbers, default=0) + 1}"

    def _next_ds(self) -> str:
        k = 1 + sum(1 for n in self._nodes.values() if n.kind == "decision")
        while f"DS{k}" in self._nodes:
            k += 1
        return f"DS{k}"

    # -- action refinement (7.3.4) -----------------------------------------------------------

    def refine(
        self,
        action: str,
        demonstration: ArrayLike | None = None,
        mode: str = "user",
        *,
        measured: ArrayLike | None = None,
    ) -> IncrementalAction:
        """Action refinement of the pending anomaly's action (thesis 7.3.4).

        ``X̃_Rref = [M(0 … t_anomaly), X_Rref]`` is added to the action's trials (DTW-
        aligned like a repetition) and the action is learned again (7.3.3); its
        thresholds follow from all trials (Eqs. 7.9, 7.10).

        Args:
            action: the action of the pending anomaly.
            demonstration: ``X_Rref``: in ``"user"`` mode the person's correction from
                the anomalous state (required); in ``"auto"`` mode the robot's
                continuation of the timed trajectory after the anomaly (monitoring off),
                exactly the ``N − 1 − t_anomaly`` remaining steps, or None when
                ``measured`` already holds the whole execution (N steps).
            mode: ``"user"`` (user-refine) or ``"auto"`` (auto-refine).
            measured: the execution M; None: the pending anomaly's.

        Returns:
            The new action (also in the graph).

        Raises:
            ValueError: no pending anomaly (or one of another action), an unknown action
                or mode, data that do not fit the mode. The graph is unchanged.
        """
        if mode not in ("user", "auto"):
            raise ValueError(f"mode must be 'user' or 'auto', got {mode!r}")
        edge = self._edge(action)
        pending = self._resolve(action, None, measured)
        event = pending.event
        n = len(edge.action)
        before = pending.measured[: event.index + 1]
        if mode == "user":
            if demonstration is None:
                raise ValueError("user-refine needs the person's demonstration X_Rref")
            trial = np.concatenate([before, _series(demonstration, "refinement")])
        elif demonstration is None:
            if len(pending.measured) != n:
                raise ValueError(
                    f"auto-refine without a continuation needs the whole execution of "
                    f"{n} steps, the measured one has {len(pending.measured)}"
                )
            trial = np.array(pending.measured)
        else:
            cont = _series(demonstration, "continuation")
            if len(before) + len(cont) != n:
                raise ValueError(
                    f"auto-refine continues the timed trajectory: the continuation must "
                    f"have {n - len(before)} steps, got {len(cont)}"
                )
            trial = np.concatenate([before, cont])
        if len(trial) < 2:
            raise ValueError("the refinement trial needs at least 2 steps")

        new = self._copy()
        refs = new._trial_names(action, 1, first=len(edge.repetitions))
        del new._edges[action]
        old = self.trials(action)
        flags = [r.align for r in edge.repetitions] + [True]
        new._add_action(
            action,
            edge.source,
            edge.target,
            old[0],
            [*old[1:], trial],
            flags,
            [edge.demonstration, *(r.name for r in edge.repetitions), *refs],
        )
        new._pending = None
        self._swap(new)
        return new._edges[action].action

    # -- task execution (7.3.5, Eq. 7.12) ----------------------------------------------------

    def decision_distances(
        self, state_node: str, measured_state: ArrayLike, modality: str | None = None
    ) -> dict[str, float]:
        """``‖m_DS,m − Y_s,m^(0)‖`` for every action ``s`` leaving the DS (Eq. 7.12).

        Quaternions (``modality="o"``) compare sign-invariantly (q ≡ −q).
        """
        node = self._nodes.get(state_node)
        if node is None:
            raise ValueError(f"unknown node {state_node!r}")
        if node.kind != "decision":
            raise ValueError(f"node {state_node!r} is a {node.kind} node, not a decision state")
        mod = modality or node.modality
        if mod is None:
            raise ValueError(f"decision state {state_node!r} has no modality: give one")
        cols = modality_columns(mod)
        x = np.asarray(measured_state, dtype=np.float64)
        if x.shape != (SAMPLE_WIDTH,) or not np.all(np.isfinite(x)):
            raise ValueError(f"measured_state must be a finite ({SAMPLE_WIDTH},) state")
        out: dict[str, float] = {}
        q_cols = set(np.arange(SAMPLE_WIDTH)[QUATERNION].tolist())
        for name in self.outgoing(state_node):
            y0 = self._edges[name].action.first_state()[cols]
            xm = x[cols]
            dist = float(np.linalg.norm(xm - y0))
            if set(cols.tolist()) == q_cols:
                dist = min(dist, float(np.linalg.norm(xm + y0)))
            out[name] = dist
        if not out:
            raise ValueError(f"decision state {state_node!r} has no outgoing action")
        return out

    def decide(
        self, state_node: str, measured_state: ArrayLike, modality: str | None = None
    ) -> str:
        """The next action in a decision state: ``argmin_s ‖m_DS,m − Y_s,m^(0)‖``
        (Eq. 7.12, Euclidean in the modality ``m``; default the DS's own modality)."""
        dists = self.decision_distances(state_node, measured_state, modality)
        return min(dists, key=dists.__getitem__)

    # -- checks and export -------------------------------------------------------------------

    def validate(self) -> None:
        """Check the structure (Fig. 7.17h).

        Raises:
            ValueError: not exactly one start node, no end node, a cycle, a decision state
                without outgoing actions, an end node with outgoing actions, an end node
                unreachable from the start.
        """
        from ...kb.errors import KBError

        try:
            self.to_record().check()  # the one set of rules, also applied before the KB stores it
        except KBError as exc:
            raise ValueError(str(exc).removeprefix("task graph 'task_graph': ")) from None

    def to_record(self, name: str = "task_graph") -> Any:
        """The graph as the KB stores it (:class:`~fof_framework.kb.task_graphs.
        TaskGraphRecord`): states with their kind (a decision state labelled with its
        decision modality), actions as edges; the arrays stay in :attr:`data`."""
        from ...kb.task_graphs import GraphAction, GraphState, TaskGraphRecord

        states = tuple(
            GraphState(
                n.name, n.kind, n.name if n.modality is None else f"{n.name}\n({n.modality})"
            )
            for n in self._nodes.values()
        )
        actions = tuple(
            GraphAction(e.name, e.source, e.target, e.name) for e in self._edges.values()
        )
        return TaskGraphRecord(name, states, actions)

    def to_dot(self) -> str:
        """Graphviz DOT in the style of Fig. 7.17h: start and end circles, decision states
        as diamonds (with their decision modality), actions as labelled edges
        (:func:`fof_framework.graph_render.to_dot`)."""
        from ...graph_render import to_dot

        record = self.to_record()
        return to_dot(record.nodes(), record.edges(), name="task_graph")

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able description: nodes, edges, trial names, thresholds, lengths and the
        action parameters; not the arrays (:attr:`data`) nor a pending anomaly."""
        return {
            "format": FORMAT,
            "version": _VERSION,
            "params": _jsonable(self.template.params()),
            "nodes": [
                {"name": n.name, "kind": n.kind, "modality": n.modality, "action": n.action}
                for n in self._nodes.values()
            ],
            "edges": [
                {
                    "name": e.name,
                    "source": e.source,
                    "target": e.target,
                    "demonstration": e.demonstration,
                    "repetitions": [{"name": r.name, "align": r.align} for r in e.repetitions],
                    "length": len(e.action),
                    "consecutive": int(e.action.consecutive),
                    "thresholds": dict(e.action.thresholds_),
                }
                for e in self._edges.values()
            ],
        }

    @classmethod
    def from_dict(cls, description: Mapping[str, Any], data: Mapping[str, ArrayLike]) -> TaskGraph:
        """The graph of :meth:`to_dict`, its actions learned again from ``data``.

        Raises:
            ValueError: another format, a missing trial, trials whose relearned action does
                not match the stored length or thresholds, an invalid structure.
        """
        try:
            if description.get("format") != FORMAT:
                raise ValueError(f"not a {FORMAT!r} description")
            params = dict(description.get("params") or {})
            graph = cls(IncrementalAction(**params))
            for n in description["nodes"]:
                graph.add_node(
                    n["name"], n["kind"], modality=n.get("modality"), action=n.get("action")
                )
            for e in description["edges"]:
                refs = [e["demonstration"], *(r["name"] for r in e["repetitions"])]
                missing = [r for r in refs if r not in data]
                if missing:
                    raise ValueError(f"action {e['name']!r}: trial(s) {missing} missing in data")
                edge = graph._add_action(
                    e["name"],
                    e["source"],
                    e["target"],
                    data[refs[0]],
                    [data[r] for r in refs[1:]],
                    [bool(r["align"]) for r in e["repetitions"]],
                    refs,
                )
                if len(edge.action) != int(e["length"]):
                    raise ValueError(f"action {e['name']!r}: the data give another length")
                stored = {k: float(v) for k, v in e["thresholds"].items()}
                now = dict(edge.action.thresholds_)
                if set(stored) != set(now) or not all(
                    math.isclose(stored[k], now[k], rel_tol=1e-6, abs_tol=1e-9) for k in now
                ):
                    raise ValueError(f"action {e['name']!r}: the data give other thresholds")
        except (KeyError, TypeError) as exc:
            raise ValueError(f"malformed task graph description: {exc!r}") from None
        graph.validate()
        return graph


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
