"""The person in the loop of collaborative incremental programming (thesis 7.3.1, 7.3.4).

When the monitor detects an anomaly the robot stops and asks the person how the new
situation shall be embedded into the task graph (Fig. 7.16): *graph extension* (a new
dedicated action, with a demonstration from the anomalous state) or *action refinement*
(``user``-refine with a demonstration, ``auto``-refine by the robot continuing). The robot
calls a :class:`User`:

* :class:`User` — the interface (a Protocol): ``on_anomaly(event, graph) -> Decision``;
* :class:`SimulatedUser` — a scripted person for tests and experiments, deterministic
  given its seed; it decides by the anomalous modality (``policy``) and demonstrates with
  a given generator, its ``timing``, ``quality`` and ``patience`` documented there;
* :class:`CallbackUser` — an adapter for any callable (a GUI, a CLI prompt);
* :func:`apply_decision` — what the robot does with a decision (:meth:`TaskGraph.extend`
  or :meth:`TaskGraph.refine` for the pending anomaly).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...demo.model import POSITION, QUATERNION
from ..signal import resample
from ..solutions.monitor import AnomalyEvent
from .action import DEFAULT_ALPHA
from .graph import TaskGraph, anomaly_modality

__all__ = [
    "DECISION_KINDS",
    "CallbackUser",
    "Decision",
    "PatienceExhaustedError",
    "SimulatedUser",
    "User",
    "apply_decision",
]

FloatArray = NDArray[np.float64]
DECISION_KINDS: tuple[str, ...] = ("refine", "extend")
REFINE_MODES: tuple[str, ...] = ("user", "auto")


@dataclass(frozen=True)
class Decision:
    """The person's answer to an anomaly (thesis 7.3.4).

    Attributes:
        kind: ``"extend"`` (graph extension) or ``"refine"`` (action refinement).
        demonstration: ``X_Udem`` (extend) or ``X_Rref`` (user-refine; for auto-refine
            the robot's continuation, or None when the recorded execution is complete).
        mode: ``"user"`` or ``"auto"`` (refine only).
        alpha: α of Eq. 7.11 (extend only).
    """

    kind: str
    demonstration: FloatArray | None = field(default=None, repr=False, compare=False)
    mode: str = "user"
    alpha: float = DEFAULT_ALPHA

    def __post_init__(self) -> None:
        if self.kind not in DECISION_KINDS:
            raise ValueError(
                f"decision kind must be one of {list(DECISION_KINDS)}, got {self.kind!r}"
            )
        if self.mode not in REFINE_MODES:
            raise ValueError(f"refine mode must be one of {list(REFINE_MODES)}, got {self.mode!r}")
        if self.demonstration is None and (self.kind == "extend" or self.mode == "user"):
            raise ValueError(
                f"a {self.kind!r} decision in mode {self.mode!r} needs a demonstration"
            )
        if self.demonstration is not None:
            arr = np.array(self.demonstration, dtype=np.float64)
            arr.setflags(write=False)
            object.__setattr__(self, "demonstration", arr)


@runtime_checkable
class User(Protocol):
    """The person the robot asks when it needs a decision (thesis Fig. 7.16)."""

    def on_anomaly(self, event: AnomalyEvent, graph: TaskGraph) -> Decision:
        """How the anomaly ``event`` (pending in ``graph``) shall be handled."""
        ...


class PatienceExhaustedError(RuntimeError):
    """The simulated person has answered as many anomalies as their patience allows."""


Demonstrator = Callable[[str, AnomalyEvent, TaskGraph, np.random.Generator], ArrayLike | None]
"""``demonstrate(kind, event, graph, rng)``: the simulated person's raw trial for a
decision ``kind`` (``"extend"`` or ``"refine"``); None for auto-refine without data."""


class SimulatedUser:
    """A scripted person, deterministic given ``seed`` (for tests, thesis 7.3.6 scenarios).

    Args:
        demonstrate: the person's skill, see :data:`Demonstrator`; it returns the trial
            as the person would ideally give it.
        policy: ``"extend"`` or ``"refine"`` for every anomaly, or a mapping from the
            anomalous modality (``p``, ``o``, ``f``, ``tau``, ``g``, ``h``, see
            :func:`.graph.anomaly_modality`) to it, with ``"*"`` as the default
            (e.g. ``{"f": "refine", "g": "extend"}``: weight irrelevant, size relevant,
            as in thesis 7.3.6).
        refine_mode: ``"user"`` or ``"auto"`` for refinements.
        seed: the seed of the generator handed to ``demonstrate`` and of the variations.
        timing: the person's pace: the trial is resampled to ``timing`` times its length
            (> 1: slower), each time scaled by ``1 + timing_jitter · u``, u ~ U(−1, 1).
            Not applied to auto-refine continuations (the robot's timed trajectory).
        timing_jitter: see ``timing``, 0 ≤ · < 1.
        quality: the standard deviation (m) of white position noise the person's hand
            adds to every demonstrated sample (0: a perfect demonstration).
        patience: the number of anomalies the person answers; the next one raises
            :class:`PatienceExhaustedError` (None: unlimited).
        alpha: α of Eq. 7.11 in the extension decisions.

    Attributes:
        answered: the number of anomalies answered so far.
        log: ``(action, modality, kind)`` of every answer.
    """

    def __init__(
        self,
        demonstrate: Demonstrator,
        *,
        policy: str | Mapping[str, str] = "extend",
        refine_mode: str = "user",
        seed: int = 0,
        timing: float = 1.0,
        timing_jitter: float = 0.0,
        quality: float = 0.0,
        patience: int | None = None,
        alpha: float = DEFAULT_ALPHA,
    ) -> None:
        kinds = [policy] if isinstance(policy, str) else list(policy.values())
        for k in kinds:
            if k not in DECISION_KINDS:
                raise ValueError(f"policy values must be in {list(DECISION_KINDS)}, got {k!r}")
        if refine_mode not in REFINE_MODES:
            raise ValueError(f"refine_mode must be in {list(REFINE_MODES)}, got {refine_mode!r}")
        if not (math.isfinite(timing) and timing > 0):
            raise ValueError(f"timing must be > 0, got {timing!r}")
        if not 0.0 <= timing_jitter < 1.0:
            raise ValueError(f"timing_jitter must lie in [0, 1), got {timing_jitter!r}")
        if not (math.isfinite(quality) and quality >= 0):
            raise ValueError(f"quality must be >= 0, got {quality!r}")
        if patience is not None and (isinstance(patience, bool) or patience < 0):
            raise ValueError(f"patience must be None or >= 0, got {patience!r}")
        self.demonstrate = demonstrate
        self.policy = policy
        self.refine_mode = refine_mode
        self.timing = float(timing)
        self.timing_jitter = float(timing_jitter)
        self.quality = float(quality)
        self.patience = patience
        self.alpha = alpha
        self.rng = np.random.default_rng(seed)
        self.answered = 0
        self.log: list[tuple[str, str, str]] = []

    def choose(self, modality: str) -> str:
        """The decision kind of the policy for an anomaly in ``modality``."""
        if isinstance(self.policy, str):
            return self.policy
        if modality in self.policy:
            return self.policy[modality]
        if "*" in self.policy:
            return self.policy["*"]
        raise ValueError(f"the policy has no decision for modality {modality!r} and no '*'")

    def on_anomaly(self, event: AnomalyEvent, graph: TaskGraph) -> Decision:
        """Decide by the anomalous modality and demonstrate (see the class docstring)."""
        if self.patience is not None and self.answered >= self.patience:
            raise PatienceExhaustedError(f"the user gave up after {self.answered} anomalies")
        pending = graph.pending
        action = pending.action if pending is not None else (event.solution or "")
        modality = (
            anomaly_modality(graph.action(action), event)
            if action in graph.edges
            else event.dominant
        )
        kind = self.choose(modality)
        mode = self.refine_mode if kind == "refine" else "user"
        raw = self.demonstrate(kind, event, graph, self.rng)
        demo = None if raw is None else np.array(raw, dtype=np.float64)
        if demo is not None and not (kind == "refine" and mode == "auto"):
            demo = self._vary(demo)
        self.answered += 1
        self.log.append((action, modality, kind))
        return Decision(kind, demo, mode=mode, alpha=self.alpha)

    def _vary(self, demo: FloatArray) -> FloatArray:
        scale = self.timing * (1.0 + self.timing_jitter * self.rng.uniform(-1.0, 1.0))
        n = max(2, round(len(demo) * scale))
        out = (
            resample(demo, n, quaternion=QUATERNION) if n != len(demo) and len(demo) >= 2 else demo
        )
        out = np.array(out, dtype=np.float64)
        if self.quality > 0.0:
            out[:, POSITION] += self.rng.normal(0.0, self.quality, (len(out), 3))
        return out


class CallbackUser:
    """A :class:`User` from a callable ``(event, graph) -> Decision | mapping``.

    A mapping is turned into a :class:`Decision` (keys ``kind``, ``demonstration``,
    ``mode``, ``alpha``), so a GUI or CLI can answer with plain data.
    """

    def __init__(
        self, callback: Callable[[AnomalyEvent, TaskGraph], Decision | Mapping[str, Any]]
    ) -> None:
        if not callable(callback):
            raise ValueError("callback must be callable")
        self.callback = callback

    def on_anomaly(self, event: AnomalyEvent, graph: TaskGraph) -> Decision:
        """The callback's answer as a validated :class:`Decision`."""
        answer = self.callback(event, graph)
        if isinstance(answer, Decision):
            return answer
        if isinstance(answer, Mapping):
            unknown = set(answer) - {"kind", "demonstration", "mode", "alpha"}
            if unknown:
                raise ValueError(f"unknown decision field(s) {sorted(unknown)}")
            return Decision(**dict(answer))
        raise ValueError(
            f"the callback must return a Decision or a mapping, got {type(answer).__name__}"
        )


def apply_decision(
    graph: TaskGraph,
    decision: Decision,
    *,
    repeat: Callable[[FloatArray], ArrayLike | Sequence[ArrayLike]] | None = None,
) -> str:
    """Carry out ``decision`` for the pending anomaly of ``graph`` (thesis 7.3.4).

    Args:
        graph: a graph with a pending anomaly.
        decision: the person's answer.
        repeat: for ``extend``: the robot's repetition of ``X̃_Udem``
            (:meth:`TaskGraph.extended_demonstration`), one array or several; None: the
            new action learns from ``X̃_Udem`` alone.

    Returns:
        The new decision state's name (extend) or the refined action's name (refine).

    Raises:
        ValueError: no pending anomaly, data the graph refuses (the graph is unchanged).
    """
    pending = graph.pending
    if pending is None:
        raise ValueError("no pending anomaly to apply a decision to")
    if decision.kind == "refine":
        graph.refine(pending.action, decision.demonstration, decision.mode)
        return pending.action
    assert decision.demonstration is not None
    reps: ArrayLike | Sequence[ArrayLike] = ()
    if repeat is not None:
        extended = graph.extended_demonstration(
            pending.action, decision.demonstration, alpha=decision.alpha
        )
        reps = repeat(extended)
    return graph.extend(
        pending.action,
        new_demonstration=decision.demonstration,
        repetitions=reps,
        alpha=decision.alpha,
    )
