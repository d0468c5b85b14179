"""The solution pool and the scheduler of Algorithm 7 (thesis 7.2.4).

A :class:`SolutionPool` holds the learned solutions (``Y_s``, ``Z_s`` of 7.2.3, with the
factors of the monitoring). The :class:`Scheduler` runs Algorithm 7 as pure logic: it is
given the measured state of every control step and returns the state to command next;
it never talks to a robot or a simulator.

Algorithm 7::

    t ← 1; s ← get_nominal_solution(SP)
    while SP not empty:
        goto_start_point(s, t); execute_solution(s); remove s from SP
        event ← wait_for_event(ε)
        if event is anomaly:
            if SP not empty: s, t ← find_alternative_solution(x_e, s)
            else: return stop_on_error
        else: return finished

* **Nominal solution** (7.2.4, :data:`NOMINAL_STRATEGIES`): (i) ``"first_demonstration"``,
  the solution whose cluster holds the first demonstration; (ii) ``"user"``, the one the
  person names; (iii) ``"shortest"``, the one with the fewest samples "to favour short
  execution times and simple behaviours", used in the thesis' experiments and the
  default here.
* **Alternative solution**: for the erroneous state ``x_e`` and every solution s still in
  the pool, ``C_s = min_t (Y_s(t) − x_e) Z_s(t)⁻¹ (Y_s(t) − x_e)ᵀ`` (Eq. 7.5); the
  alternative is ``s* = argmin_s C_s`` over the pool without the executed solutions
  (Eq. 7.6; Algorithm 7 removes every executed solution, so a failed one is never tried
  again), and it is entered at ``t* = argmin_t`` of the same expression (Eq. 7.7), i.e.
  the trimmed trajectory ``[Y_s*(t*); …; Y_s*(N_s*)]`` is executed. (Eq. 7.7 prints
  ``Z_s``; the covariance of the candidate s*, as in Eq. 7.5, is meant and used.)
* **Approach** (``goto_start_point``, Fig. 7.26 "the robot interpolated to the entry
  state"; its form is this project's choice, see :func:`approach`): from the state where
  the robot stopped to the entry state, linear in position, gripper and wrench, slerp in
  orientation, as long as the slower of ``approach_speed`` (m/s) and
  ``approach_angular_speed`` (rad/s) needs. It starts at the measured pose and gripper
  and at the last *commanded* wrench (the measured wrench holds the unexpected force
  that caused the anomaly; commanding it as feed-forward, Eq. 7.1, would push on). The
  approach is not monitored (there is no model of it); the alternative's monitor starts
  afresh at ``t*``.
* **Start**: with a ``start_state`` the nominal solution is approached from it the same
  way; without one its first command is ``Y_s(0)``.
* Every decision (nominal choice, switch, stop, finish) is a :class:`TraceEntry` in
  :attr:`Scheduler.trace`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constants import SAMPLE_RATE
from ...demo.model import FORCE, POSITION, QUATERNION, TORQUE
from .action import ProbabilisticAction
from .monitor import (
    DEFAULT_CONSECUTIVE,
    DEFAULT_THRESHOLD,
    AnomalyEvent,
    Columns,
    MahalanobisFactors,
    Monitor,
)

__all__ = [
    "NOMINAL_STRATEGIES",
    "Decision",
    "Scheduler",
    "Solution",
    "SolutionPool",
    "TraceEntry",
    "approach",
    "closest_state",
]

FloatArray = NDArray[np.float64]

NOMINAL_STRATEGIES = ("first_demonstration", "user", "shortest")
"""The nominal-solution strategies (i)–(iii) of thesis 7.2.4."""

Status = Literal["running", "finished", "stop_on_error"]
Phase = Literal["approach", "execute"]
WRENCH = slice(FORCE.start, TORQUE.stop)

DEFAULT_APPROACH_SPEED = 0.1
"""m/s, the translational speed of the approach to an entry state (this project's choice)."""
DEFAULT_APPROACH_ANGULAR_SPEED = 0.5
"""rad/s, its rotational speed (this project's choice)."""


# ---------------------------------------------------------------------------------------
# solutions


@dataclass(frozen=True)
class Solution:
    """One solution of the pool: a learned action and where it came from.

    Attributes:
        name: unique within the pool.
        action: the fitted :class:`~.action.ProbabilisticAction` (``Y_s``, ``Z_s``).
        demonstrations: indices (in the batch) of the demonstrations it was learned from.
        factors: the precomputed Mahalanobis factors of ``Z_s`` (built here).
    """

    name: str
    action: ProbabilisticAction
    demonstrations: tuple[int, ...] = ()
    modalities: Mapping[str, Columns] | None = field(default=None, repr=False)
    factors: MahalanobisFactors = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"a solution needs a non-empty name, got {self.name!r}")
        object.__setattr__(self, "demonstrations", tuple(int(i) for i in self.demonstrations))
        factors = MahalanobisFactors.from_action(self.action, modalities=self.modalities)
        object.__setattr__(self, "factors", factors)

    @property
    def mean(self) -> FloatArray:
        """``Y_s`` (N_s, D)."""
        return self.factors.mean

    @property
    def n_samples(self) -> int:
        """N_s."""
        return self.factors.n_samples


class SolutionPool(Sequence[Solution]):
    """The solution pool SP of thesis 7.2 (Fig. 7.2a): solutions in parallel.

    Args:
        solutions: at least one :class:`Solution`, unique names, the same state width.

    Attributes:
        clustering: the fitted :class:`~.clustering.SolutionClustering` when built by
            :meth:`from_demonstrations`, else None.
    """

    def __init__(self, solutions: Sequence[Solution]) -> None:
        sols = list(solutions)
        if not sols:
            raise ValueError("a solution pool needs at least one solution")
        names = [s.name for s in sols]
        if len(set(names)) != len(names):
            raise ValueError(f"solution names must be unique, got {names}")
        widths = {s.factors.width for s in sols}
        if len(widths) != 1:
            raise ValueError(f"all solutions need the same state width, got {sorted(widths)}")
        self._solutions = tuple(sols)
        self.clustering: Any = None

    @classmethod
    def from_demonstrations(
        cls,
        demonstrations: Sequence[ArrayLike],
        n_solutions: int,
        *,
        names: Sequence[str] | None = None,
        clustering: Mapping[str, Any] | None = None,
        action: Mapping[str, Any] | None = None,
        modalities: Mapping[str, Columns] | None = None,
    ) -> SolutionPool:
        """Cluster a batch (7.2.2) and learn one action per cluster (7.2.3).

        Args:
            demonstrations: the unlabelled batch, (n_i, 15) arrays.
            n_solutions: S, given by the person.
            names: one name per solution (in the order of their first demonstration);
                default ``solution_0``, ``solution_1``, …
            clustering: keyword arguments of :class:`~.clustering.SolutionClustering`.
            action: keyword arguments of :class:`~.action.ProbabilisticAction`.
            modalities: the monitored modalities (default :data:`.monitor.MODALITIES`).

        Raises:
            ValueError: as :meth:`SolutionClustering.fit` and
                :meth:`ProbabilisticAction.fit`; a wrong number of names.
        """
        from .clustering import SolutionClustering

        fitted = SolutionClustering(n_solutions, **dict(clustering or {})).fit(demonstrations)
        count = fitted.n_clusters_
        if names is None:
            labels = [f"solution_{s}" for s in range(count)]
        else:
            labels = [str(n) for n in names]
            if len(labels) < count:
                raise ValueError(f"{len(labels)} names for {count} solutions")
            labels = labels[:count]
        solutions = []
        for s in range(count):
            learned = ProbabilisticAction(**dict(action or {})).fit(fitted.aligned_[s])
            solutions.append(
                Solution(
                    labels[s],
                    learned,
                    demonstrations=tuple(fitted.members_[s].tolist()),
                    modalities=modalities,
                )
            )
        pool = cls(solutions)
        pool.clustering = fitted
        return pool

    @overload
    def __getitem__(self, index: int) -> Solution: ...
    @overload
    def __getitem__(self, index: slice) -> Sequence[Solution]: ...
    def __getitem__(self, index: int | slice) -> Solution | Sequence[Solution]:
        return self._solutions[index]

    def __len__(self) -> int:
        return len(self._solutions)

    def __iter__(self) -> Iterator[Solution]:
        return iter(self._solutions)

    @property
    def names(self) -> tuple[str, ...]:
        """The solution names, in pool order."""
        return tuple(s.name for s in self._solutions)

    def index(self, solution: object, start: int = 0, stop: int | None = None) -> int:
        """The pool index of a solution given by name, index or :class:`Solution`."""
        if isinstance(solution, Solution):
            solution = solution.name
        if isinstance(solution, str):
            if solution not in self.names:
                raise ValueError(f"no solution {solution!r} in the pool {list(self.names)}")
            return self.names.index(solution)
        if isinstance(solution, int | np.integer) and not isinstance(solution, bool):
            if not 0 <= int(solution) < len(self):
                raise ValueError(f"solution index {solution} outside 0 … {len(self) - 1}")
            return int(solution)
        raise ValueError(f"a solution is a name or an index, got {solution!r}")

    def nominal(self, strategy: str = "shortest", choice: str | int | None = None) -> int:
        """The index of the nominal solution by strategy (i)–(iii) of thesis 7.2.4.

        Args:
            strategy: ``"first_demonstration"`` (i), ``"user"`` (ii, ``choice`` names the
                solution) or ``"shortest"`` (iii, the fewest samples; ties: pool order).
            choice: the person's choice for ``"user"``.

        Raises:
            ValueError: an unknown strategy, ``"user"`` without (or another strategy
                with) a ``choice``, ``"first_demonstration"`` without demonstration
                indices.
        """
        if strategy not in NOMINAL_STRATEGIES:
            raise ValueError(f"unknown strategy {strategy!r}: use one of {NOMINAL_STRATEGIES}")
        if strategy == "user":
            if choice is None:
                raise ValueError("strategy 'user' needs the person's choice of solution")
            return self.index(choice)
        if choice is not None:
            raise ValueError(f"a choice of solution is only for strategy 'user', not {strategy!r}")
        if strategy == "shortest":
            return int(np.argmin([s.n_samples for s in self._solutions]))
        firsts = [min(s.demonstrations, default=math.inf) for s in self._solutions]
        if all(math.isinf(f) for f in firsts):
            raise ValueError(
                "strategy 'first_demonstration' needs the solutions' demonstration indices"
            )
        return int(np.argmin(firsts))


def closest_state(factors: MahalanobisFactors, state: ArrayLike) -> tuple[int, float]:
    """The step closest to ``state`` and its squared Mahalanobis distance (Eqs. 7.5, 7.7).

    Returns:
        ``(t*, C_s)``: ``t* = argmin_t (Y(t) − x) Z(t)⁻¹ (Y(t) − x)ᵀ`` and that minimum
        (the first step on ties).
    """
    squared = factors.squared_to_all(state)
    t = int(np.argmin(squared))
    return t, float(squared[t])


def _slerp(q0: FloatArray, q1: FloatArray, u: FloatArray) -> FloatArray:
    """Rows of the shortest-arc slerp from unit ``q0`` to unit ``q1`` at fractions ``u``."""
    q0 = q0 / np.linalg.norm(q0)
    q1 = q1 / np.linalg.norm(q1)
    dot = float(q0 @ q1)
    if dot < 0.0:
        q1, dot = -q1, -dot
    theta = math.acos(min(1.0, dot))
    if theta < 1e-9:
        out = (1.0 - u)[:, None] * q0 + u[:, None] * q1
    else:
        s = math.sin(theta)
        out = (np.sin((1.0 - u) * theta) / s)[:, None] * q0 + (np.sin(u * theta) / s)[:, None] * q1
    return np.asarray(out / np.linalg.norm(out, axis=1, keepdims=True), dtype=np.float64)


def approach(
    start: ArrayLike,
    entry: ArrayLike,
    *,
    speed: float = DEFAULT_APPROACH_SPEED,
    angular_speed: float = DEFAULT_APPROACH_ANGULAR_SPEED,
    sample_rate: float = SAMPLE_RATE,
    position: slice = POSITION,
    quaternion: slice | None = QUATERNION,
) -> FloatArray:
    """The commands of the interpolated approach from ``start`` to ``entry`` (7.2.4).

    The approach takes ``T = max(‖Δp‖ / speed, Δθ / angular_speed)`` seconds, i.e.
    ``m = max(1, ceil(T · sample_rate))`` intervals; the result holds the ``m − 1``
    states strictly between ``start`` and ``entry`` (the entry itself is the first
    command of the trimmed solution). Every column is interpolated linearly except the
    quaternion (slerp on the shorter arc, with the sign of ``entry``).

    Returns:
        (m − 1, D) array, possibly empty (``start`` already at ``entry``).
    """
    a = np.asarray(start, dtype=np.float64)
    b = np.asarray(entry, dtype=np.float64)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(
            f"start and entry must be states of one shape (D,), got {a.shape}, {b.shape}"
        )
    for value, name in (
        (speed, "speed"),
        (angular_speed, "angular_speed"),
        (sample_rate, "sample_rate"),
    ):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be > 0, got {value!r}")
    seconds = float(np.linalg.norm(b[position] - a[position])) / speed
    if quaternion is not None:
        qa, qb = a[quaternion], b[quaternion]
        dot = abs(float(qa @ qb)) / max(float(np.linalg.norm(qa) * np.linalg.norm(qb)), 1e-300)
        seconds = max(seconds, 2.0 * math.acos(min(1.0, dot)) / angular_speed)
    intervals = max(1, math.ceil(round(seconds * sample_rate, 9)))
    u = np.arange(1, intervals, dtype=np.float64) / intervals
    out = (1.0 - u)[:, None] * a + u[:, None] * b
    if quaternion is not None and len(u):
        out[:, quaternion] = _slerp(b[quaternion], a[quaternion], 1.0 - u)
    return out


# ---------------------------------------------------------------------------------------
# the scheduler


@dataclass(frozen=True)
class TraceEntry:
    """One decision of the scheduler (Algorithm 7).

    Attributes:
        kind: ``"nominal"`` (the first solution), ``"switch"`` (to an alternative),
            ``"stop_on_error"`` (an anomaly and no solution left) or ``"finished"``.
        step: the control step (counted from 0 over the whole run) of the decision.
        time: ``step / sample_rate``, s.
        solution: the solution executed from now on (None for stop / finish).
        previous: the solution that failed or finished (None for the nominal choice).
        entry_index: t*, the step of ``solution`` where execution starts (Eq. 7.7).
        cost: C_s* (Eq. 7.5) of the chosen alternative.
        costs: C_s of every candidate (the pool without the executed solutions).
        approach_steps: the number of interpolated approach commands before t*.
        event: the anomaly that caused a switch or a stop.
        strategy: the nominal strategy, for ``"nominal"``.
    """

    kind: Literal["nominal", "switch", "stop_on_error", "finished"]
    step: int
    time: float
    solution: str | None
    previous: str | None = None
    entry_index: int | None = None
    cost: float | None = None
    costs: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    approach_steps: int = 0
    event: AnomalyEvent | None = None
    strategy: str | None = None


@dataclass(frozen=True)
class Decision:
    """What :meth:`Scheduler.step` decided for one measured state.

    Attributes:
        step: the control step the measured state belonged to.
        status: ``"running"``, ``"finished"`` or ``"stop_on_error"``.
        command: the state to command next (None when not running any more).
        solution: the solution the next command belongs to (None when done).
        phase: ``"approach"`` or ``"execute"`` of the next command (None when done).
        index: the trajectory step of the next command (None during an approach).
        distance: ``D_M`` of the measured state (None when it was not monitored).
        event: the anomaly raised at this step, if any.
        entry: the trace entry of a switch, stop or finish at this step, if any.
    """

    step: int
    status: Status
    command: FloatArray | None
    solution: str | None
    phase: Phase | None
    index: int | None
    distance: float | None = None
    event: AnomalyEvent | None = None
    entry: TraceEntry | None = None


class Scheduler:
    """Algorithm 7: execute, monitor and switch between the solutions of a pool (7.2.4).

    Args:
        pool: the :class:`SolutionPool`.
        strategy: the nominal strategy of :data:`NOMINAL_STRATEGIES`; default
            ``"user"`` when ``nominal`` is given, else ``"shortest"`` (thesis iii).
        nominal: the person's choice (name or index) for strategy ``"user"``.
        threshold, consecutive, modality_thresholds: of every solution's
            :class:`~.monitor.Monitor` (ε = 6, e = 30).
        approach_speed, approach_angular_speed: of :func:`approach`, m/s and rad/s.
        start_state: the robot's state before the run (the nominal solution is
            approached from it), or None (start at ``Y_s(0)``).

    Use::

        scheduler = Scheduler(pool)
        while scheduler.status == "running":
            measured = robot(scheduler.command)        # execute one step, measure
            decision = scheduler.step(measured)

    or :meth:`run` with a function that plays the robot.
    """

    def __init__(
        self,
        pool: SolutionPool,
        *,
        strategy: str | None = None,
        nominal: str | int | None = None,
        threshold: float | None = DEFAULT_THRESHOLD,
        consecutive: int = DEFAULT_CONSECUTIVE,
        modality_thresholds: Mapping[str, float] | None = None,
        approach_speed: float = DEFAULT_APPROACH_SPEED,
        approach_angular_speed: float = DEFAULT_APPROACH_ANGULAR_SPEED,
        start_state: ArrayLike | None = None,
    ) -> None:
        if not isinstance(pool, SolutionPool):
            pool = SolutionPool(pool)
        self.pool = pool
        self.strategy = (
            strategy if strategy is not None else ("user" if nominal is not None else "shortest")
        )
        self.threshold = threshold
        self.consecutive = consecutive
        self.modality_thresholds = modality_thresholds
        self.approach_speed = float(approach_speed)
        self.approach_angular_speed = float(approach_angular_speed)
        self.trace: list[TraceEntry] = []
        self.status: Status = "running"
        self._steps = 0
        first = pool.nominal(self.strategy, nominal)
        self._remaining = [i for i in range(len(pool)) if i != first]
        self._monitors: dict[int, Monitor] = {}
        self._enter(first, 0, None if start_state is None else self._check(start_state))
        self.trace.append(
            TraceEntry(
                kind="nominal",
                step=0,
                time=0.0,
                solution=pool[first].name,
                entry_index=0,
                approach_steps=len(self._approach),
                strategy=self.strategy,
            )
        )

    # -- helpers ---------------------------------------------------------------------------

    @property
    def _rate(self) -> float:
        return self.pool[self._current].factors.sample_rate

    def _check(self, state: ArrayLike) -> FloatArray:
        x = np.asarray(state, dtype=np.float64)
        width = self.pool[0].factors.width
        if x.shape != (width,):
            raise ValueError(f"a state must have shape ({width},), got {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ValueError("a state contains NaN or inf")
        return x

    def _monitor(self, solution: int) -> Monitor:
        monitor = self._monitors.get(solution)
        if monitor is None:
            monitor = Monitor(
                self.pool[solution].factors,
                threshold=self.threshold,
                consecutive=self.consecutive,
                modality_thresholds=self.modality_thresholds,
                solution=self.pool[solution].name,
            )
            self._monitors[solution] = monitor
        monitor.reset()
        return monitor

    def _enter(self, solution: int, index: int, start: FloatArray | None) -> None:
        """goto_start_point(s, t): approach from ``start`` (if given), then execute."""
        factors = self.pool[solution].factors
        self._current = solution
        self._index = index
        self._monitor_now = self._monitor(solution)
        if start is None:
            self._approach = np.zeros((0, factors.width))
        else:
            self._approach = approach(
                start,
                factors.mean[index],
                speed=self.approach_speed,
                angular_speed=self.approach_angular_speed,
                sample_rate=factors.sample_rate,
                quaternion=factors.quaternion,
            )
        self._approach_k = 0

    # -- state -----------------------------------------------------------------------------

    @property
    def solution(self) -> str | None:
        """The name of the running solution (None when done)."""
        return self.pool[self._current].name if self.status == "running" else None

    @property
    def phase(self) -> Phase | None:
        """``"approach"`` or ``"execute"`` (None when done)."""
        if self.status != "running":
            return None
        return "approach" if self._approach_k < len(self._approach) else "execute"

    @property
    def index(self) -> int | None:
        """The trajectory step of the current command (None during an approach)."""
        return self._index if self.phase == "execute" else None

    @property
    def command(self) -> FloatArray | None:
        """The state to command at the current step (a copy; None when done)."""
        phase = self.phase
        if phase is None:
            return None
        if phase == "approach":
            return np.array(self._approach[self._approach_k])
        return np.array(self.pool[self._current].factors.mean[self._index])

    @property
    def remaining(self) -> tuple[str, ...]:
        """The solutions still in the pool (not executed yet)."""
        return tuple(self.pool[i].name for i in self._remaining)

    @property
    def steps(self) -> int:
        """The number of control steps done."""
        return self._steps

    def find_alternative(self, state: ArrayLike) -> tuple[int, int, float, dict[str, float]]:
        """``s*, t*`` for the erroneous state among the remaining solutions (Eqs. 7.5–7.7).

        Returns:
            ``(solution index, t*, C_s*, {name: C_s})``.

        Raises:
            ValueError: no solution left.
        """
        x = self._check(state)
        if not self._remaining:
            raise ValueError("no alternative solution left in the pool")
        best: tuple[float, int, int] | None = None
        costs: dict[str, float] = {}
        for s in self._remaining:
            t, cost = closest_state(self.pool[s].factors, x)
            costs[self.pool[s].name] = cost
            if best is None or cost < best[0]:
                best = (cost, s, t)
        assert best is not None
        return best[1], best[2], best[0], costs

    # -- the loop --------------------------------------------------------------------------

    def step(self, measured: ArrayLike) -> Decision:
        """Consume the measured state of the current command; decide the next command.

        Raises:
            RuntimeError: the run is over (finished or stopped).
            ValueError: a measured state of the wrong shape or with NaN/inf.
        """
        if self.status != "running":
            raise RuntimeError(f"the run is over ({self.status}): make a new Scheduler")
        step = self._steps
        self._steps += 1
        if self.phase == "approach":
            self._check(measured)  # not monitored: there is no model of the approach
            self._approach_k += 1
            return self._decision(step)
        monitor = self._monitor_now
        event = monitor.step(measured, self._index)
        distance = float(monitor.last_distances[0])
        if event is None:
            self._index += 1
            if self._index < self.pool[self._current].n_samples:
                return self._decision(step, distance)
            entry = TraceEntry(
                kind="finished",
                step=step,
                time=step / self._rate,
                solution=None,
                previous=self.pool[self._current].name,
            )
            self.trace.append(entry)
            self.status = "finished"
            return self._decision(step, distance, entry=entry)
        failed = self.pool[self._current].name
        if not self._remaining:
            entry = TraceEntry(
                kind="stop_on_error",
                step=step,
                time=step / self._rate,
                solution=None,
                previous=failed,
                event=event,
            )
            self.trace.append(entry)
            self.status = "stop_on_error"
            return self._decision(step, distance, event, entry)
        solution, t, cost, costs = self.find_alternative(event.state)
        self._remaining.remove(solution)
        start = np.array(event.state)
        start[WRENCH] = event.commanded[WRENCH]  # the last commanded wrench, not the measured
        self._enter(solution, t, start)
        entry = TraceEntry(
            kind="switch",
            step=step,
            time=step / self._rate,
            solution=self.pool[solution].name,
            previous=failed,
            entry_index=t,
            cost=cost,
            costs=MappingProxyType(costs),
            approach_steps=len(self._approach),
            event=event,
        )
        self.trace.append(entry)
        return self._decision(step, distance, event, entry)

    def _decision(
        self,
        step: int,
        distance: float | None = None,
        event: AnomalyEvent | None = None,
        entry: TraceEntry | None = None,
    ) -> Decision:
        return Decision(
            step=step,
            status=self.status,
            command=self.command,
            solution=self.solution,
            phase=self.phase,
            index=self.index,
            distance=distance,
            event=event,
            entry=entry,
        )

    def run(
        self,
        robot: Callable[[FloatArray, int], ArrayLike],
        *,
        max_steps: int | None = None,
    ) -> Status:
        """Run to the end: ``robot(command, step)`` returns the measured state.

        Args:
            robot: executes one command and returns the state measured afterwards.
            max_steps: stop after this many steps even when still running.

        Returns:
            the final :attr:`status` (``"running"`` only when ``max_steps`` cut it short).
        """
        while self.status == "running" and (max_steps is None or self._steps < max_steps):
            command = self.command
            assert command is not None
            self.step(robot(command, self._steps))
        return self.status
