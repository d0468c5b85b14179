"""Solution pool and Algorithm 7 (learning/solutions/scheduler.py, thesis 7.2.4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fof_framework.constants import SAMPLE_RATE
from fof_framework.demo.model import FORCE, GRASP, POSITION, QUATERNION, TORQUE
from fof_framework.learning.solutions.action import ProbabilisticAction
from fof_framework.learning.solutions.scheduler import (
    NOMINAL_STRATEGIES,
    Scheduler,
    Solution,
    SolutionPool,
    TraceEntry,
    approach,
    closest_state,
)

from .test_clustering import KINDS, LEVER, LIFT, PICK, carton_batch

WRENCH = slice(FORCE.start, TORQUE.stop)


class Carton:
    """A robot that tracks the commanded pose and carries a carton of ``weight``.

    It returns the measured state of every step: the commanded pose and gripper with a
    little noise, the wrench of the carried carton (its weight once lifted, its inertia,
    ``τ = r × f``) and the grasp status (−1 when there is no carton to grasp).
    """

    def __init__(self, weight: float | None, seed: int = 0) -> None:
        self.weight = weight
        self.rng = np.random.default_rng(seed)
        self.positions: list[np.ndarray] = []
        self.commands: list[np.ndarray] = []

    def __call__(self, command: np.ndarray, step: int) -> np.ndarray:
        self.commands.append(command.copy())
        x = command.copy()
        x[POSITION] += self.rng.normal(0.0, 3e-4, 3)
        self.positions.append(x[POSITION].copy())
        held = command[GRASP] > 0.5
        x[WRENCH] = self.rng.normal(0.0, 0.05, 6)
        if self.weight is None:
            if held:
                x[GRASP] = -1.0  # closed on nothing
            return x
        if held and len(self.positions) >= 3:
            p0, p1, p2 = self.positions[-3:]
            acc = (p2 - 2 * p1 + p0) * SAMPLE_RATE**2
            hang = float(np.clip((x[2] - PICK[2]) / LIFT, 0.0, 1.0))
            mass = -self.weight / 9.81
            force = hang * np.array([-mass * acc[0], -mass * acc[1], self.weight])
            x[WRENCH] += np.r_[force, np.cross(LEVER, force)]
        return x


@pytest.fixture(scope="module")
def pool() -> SolutionPool:
    batch = carton_batch(("full", "empty", "full", "empty", "empty", "full"), seed=2)
    return SolutionPool.from_demonstrations(
        batch, 2, names=["full", "empty"], clustering={"min_scale": "noise"}
    )


@pytest.fixture(scope="module")
def pool3() -> SolutionPool:
    kinds = ("profile", "full", "empty", "empty", "profile", "full", "full", "empty", "profile")
    return SolutionPool.from_demonstrations(
        carton_batch(kinds, seed=4), 3, names=["profile", "full", "empty"]
    )


def _kinds(trace: list[TraceEntry]) -> list[str]:
    return [e.kind for e in trace]


def _brute_force_entry(action: ProbabilisticAction, x: np.ndarray) -> int:
    costs = [
        float((y - x) @ np.linalg.solve(z, y - x))
        for y, z in zip(action.mean_, action.covariance_, strict=True)
    ]
    return int(np.argmin(costs))


def test_the_pool_holds_the_clustered_solutions(pool: SolutionPool) -> None:
    assert pool.names == ("full", "empty")
    assert [s.demonstrations for s in pool] == [(0, 2, 5), (1, 3, 4)]
    assert pool.clustering is not None and pool.clustering.n_clusters_ == 2
    for s in pool:
        assert s.mean.shape == (s.n_samples, 15)
    assert pool.index("empty") == 1 and pool.index(0) == 0 and pool.index(pool[1]) == 1


def test_nominal_strategies_i_to_iii(pool: SolutionPool, pool3: SolutionPool) -> None:
    assert NOMINAL_STRATEGIES == ("first_demonstration", "user", "shortest")
    assert pool.nominal("first_demonstration") == 0
    assert pool3.nominal("first_demonstration") == 0  # profile holds demonstration 0
    lengths = [s.n_samples for s in pool3]
    assert pool3.nominal("shortest") == int(np.argmin(lengths))
    assert pool3.nominal("user", "empty") == 2 and pool3.nominal("user", 1) == 1
    scheduler = Scheduler(pool3)  # default: strategy (iii)
    assert scheduler.trace[0].strategy == "shortest"
    assert scheduler.solution == pool3.names[int(np.argmin(lengths))]
    assert Scheduler(pool3, nominal="full").trace[0].strategy == "user"
    first = Scheduler(pool3, strategy="first_demonstration")
    assert first.solution == "profile"
    assert first.trace == [
        TraceEntry(
            kind="nominal",
            step=0,
            time=0.0,
            solution="profile",
            entry_index=0,
            strategy="first_demonstration",
        )
    ]


def test_the_nominal_solution_finishes_in_its_own_environment(pool: SolutionPool) -> None:
    robot = Carton(KINDS["full"][0])
    scheduler = Scheduler(pool, nominal="full")
    assert scheduler.phase == "execute" and scheduler.index == 0
    assert scheduler.run(robot) == "finished"
    assert _kinds(scheduler.trace) == ["nominal", "finished"]
    assert scheduler.steps == pool[0].n_samples
    assert scheduler.trace[-1].previous == "full"
    np.testing.assert_allclose(np.array(robot.commands), pool[0].mean)
    assert scheduler.command is None and scheduler.solution is None
    with pytest.raises(RuntimeError, match="the run is over"):
        scheduler.step(robot.commands[-1])


def test_an_empty_carton_switches_to_its_solution_at_the_closest_state(
    pool: SolutionPool,
) -> None:
    robot = Carton(KINDS["empty"][0], seed=1)
    scheduler = Scheduler(pool, nominal="full")
    decisions = []
    while scheduler.status == "running":
        command = scheduler.command
        assert command is not None
        decisions.append(scheduler.step(robot(command, scheduler.steps)))
    assert scheduler.status == "finished"
    assert _kinds(scheduler.trace) == ["nominal", "switch", "finished"]
    switch = scheduler.trace[1]
    assert (switch.previous, switch.solution) == ("full", "empty")
    event = switch.event
    assert event is not None and "f" in event.exceeded and event.dominant == "f"
    assert switch.step == event.index  # the switch happens at the anomaly
    # Eq. 7.7: the entry is the step of "empty" closest to the erroneous state
    empty = pool[1]
    assert switch.entry_index == _brute_force_entry(empty.action, event.state)
    assert switch.costs.keys() == {"empty"} and switch.cost == switch.costs["empty"]
    t, cost = closest_state(empty.factors, event.state)
    assert (t, cost) == (switch.entry_index, pytest.approx(switch.cost))
    entry = empty.mean[t]
    # entered while the carton is held and lifted, not from the beginning
    assert entry[GRASP] > 0.5 and entry[FORCE.stop - 1] == pytest.approx(KINDS["empty"][0], abs=0.5)
    assert t > int(np.argmax(empty.mean[:, GRASP] > 0.5))
    # the interpolated approach from where the robot stopped to the entry state
    k = switch.step + 1
    commands = np.array(robot.commands)
    steps = switch.approach_steps
    assert steps == math.ceil(np.linalg.norm(entry[:3] - event.state[:3]) / 0.1 * 50) - 1
    path = np.vstack([event.state[POSITION], commands[k : k + steps, POSITION], entry[POSITION]])
    gaps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    np.testing.assert_allclose(gaps, gaps[0], rtol=1e-9)
    assert all(d.phase == "approach" and d.index is None for d in decisions[k - 1 : k - 1 + steps])
    # the commanded wrench starts from the last command, not from the measured push
    np.testing.assert_allclose(
        commands[k, WRENCH],
        event.commanded[WRENCH] + (entry[WRENCH] - event.commanded[WRENCH]) / (steps + 1),
    )
    # then the trimmed solution from t* to its end, to the place of the empty cartons
    np.testing.assert_allclose(commands[k + steps :], empty.mean[t:])
    assert np.linalg.norm(commands[-1, POSITION] - KINDS["empty"][1]) < 0.05
    assert scheduler.steps == switch.step + 1 + steps + (empty.n_samples - t)


def test_no_solution_left_stops_on_error(pool: SolutionPool) -> None:
    robot = Carton(None)  # nothing to pick: both solutions fail at the grasp
    scheduler = Scheduler(pool, nominal="full")
    assert scheduler.run(robot) == "stop_on_error"
    assert _kinds(scheduler.trace) == ["nominal", "switch", "stop_on_error"]
    switch, stop = scheduler.trace[1], scheduler.trace[2]
    assert switch.event is not None and "h" in switch.event.exceeded
    # the closest state of "empty" to a failed grasp is the pick itself: the robot retries
    entry_index = switch.entry_index
    assert entry_index is not None
    assert pool[1].mean[entry_index, GRASP] < 0.5
    assert stop.previous == "empty" and stop.solution is None and stop.event is not None
    assert stop.event.solution == "empty" and "h" in stop.event.exceeded
    assert scheduler.remaining == ()
    assert scheduler.status == "stop_on_error" and scheduler.command is None


def test_a_single_solution_stops_at_its_anomaly(pool: SolutionPool) -> None:
    alone = SolutionPool([pool[0]])
    scheduler = Scheduler(alone)
    assert scheduler.run(Carton(KINDS["empty"][0])) == "stop_on_error"
    assert _kinds(scheduler.trace) == ["nominal", "stop_on_error"]


def test_the_closest_of_several_alternatives(pool3: SolutionPool) -> None:
    scheduler = Scheduler(pool3, nominal="empty")
    assert scheduler.run(Carton(KINDS["profile"][0], seed=3)) == "finished"
    assert _kinds(scheduler.trace) == ["nominal", "switch", "finished"]
    switch = scheduler.trace[1]
    assert switch.solution == "profile" and switch.costs.keys() == {"full", "profile"}
    assert switch.costs["profile"] < switch.costs["full"]


def test_failed_solutions_are_never_tried_again(pool3: SolutionPool) -> None:
    scheduler = Scheduler(pool3, nominal="empty")
    assert scheduler.run(Carton(-15.0, seed=5)) == "stop_on_error"  # heavier than any
    assert _kinds(scheduler.trace) == ["nominal", "switch", "switch", "stop_on_error"]
    first, second = scheduler.trace[1], scheduler.trace[2]
    assert first.costs.keys() == {"full", "profile"}
    assert second.previous == first.solution
    assert {first.solution, second.solution} == {"full", "profile"}
    # Algorithm 7 removed the executed solutions: only one candidate is left
    assert second.costs.keys() == {second.solution}
    assert scheduler.trace[3].previous == second.solution


def test_a_start_state_is_approached_first(pool: SolutionPool) -> None:
    start = pool[0].mean[0].copy()
    start[POSITION] += [0.0, 0.0, 0.1]
    scheduler = Scheduler(pool, nominal="full", start_state=start)
    assert scheduler.phase == "approach" and scheduler.index is None
    assert scheduler.trace[0].approach_steps == 49  # 10 cm at 0.1 m/s, 50 Hz
    decision = None
    for _ in range(49):
        command = scheduler.command
        assert command is not None
        decision = scheduler.step(command)
    assert decision is not None and decision.phase == "execute" and decision.index == 0
    assert decision.command is not None
    np.testing.assert_allclose(decision.command, pool[0].mean[0])


def test_the_approach_interpolates() -> None:
    a = np.zeros(15)
    a[QUATERNION] = [0.0, 0.0, 0.0, 1.0]
    b = a.copy()
    assert approach(a, b).shape == (0, 15)
    b[POSITION] = [0.03, 0.04, 0.0]  # 5 cm: 0.5 s at 0.1 m/s
    b[QUATERNION] = [0.0, 0.0, math.sin(0.5), math.cos(0.5)]  # 1 rad about z: 2 s
    b[13] = 0.5
    out = approach(a, b)
    assert out.shape == (99, 15)  # 100 intervals of the slower rotation
    np.testing.assert_allclose(np.linalg.norm(out[:, QUATERNION], axis=1), 1.0)
    angles = 2 * np.arctan2(out[:, 5], out[:, 6])
    np.testing.assert_allclose(np.diff(np.r_[0.0, angles, 1.0]), 0.01, atol=1e-9)
    np.testing.assert_allclose(out[:, 13], np.arange(1, 100) / 100 * 0.5)
    flipped = b.copy()
    flipped[QUATERNION] *= -1.0  # the same orientation: the shorter arc, entry's sign
    again = approach(a, flipped)
    assert again.shape == out.shape
    np.testing.assert_allclose(again[:, QUATERNION], -out[:, QUATERNION], atol=1e-12)
    fast = approach(a, b, speed=1.0, angular_speed=10.0)
    assert fast.shape == (4, 15)  # 5 cm at 1 m/s: 0.05 s, 3 intervals; 1 rad / 10: 5
    with pytest.raises(ValueError, match="speed must be > 0"):
        approach(a, b, speed=0.0)


def test_bad_input(pool: SolutionPool) -> None:
    with pytest.raises(ValueError, match="unknown strategy 'random'"):
        Scheduler(pool, strategy="random")
    with pytest.raises(ValueError, match="strategy 'user' needs the person's choice"):
        Scheduler(pool, strategy="user")
    with pytest.raises(ValueError, match="only for strategy 'user'"):
        Scheduler(pool, strategy="shortest", nominal="full")
    with pytest.raises(ValueError, match="no solution 'half' in the pool"):
        Scheduler(pool, nominal="half")
    with pytest.raises(ValueError, match="solution index 2 outside 0 … 1"):
        pool.index(2)
    with pytest.raises(ValueError, match="solution names must be unique"):
        SolutionPool([pool[0], pool[0]])
    with pytest.raises(ValueError, match="needs at least one solution"):
        SolutionPool([])
    with pytest.raises(ValueError, match="non-empty name"):
        Solution("", pool[0].action)
    with pytest.raises(ValueError, match="2 names for 3 solutions"):
        SolutionPool.from_demonstrations(
            carton_batch(("full", "empty", "profile")), 3, names=["a", "b"]
        )
    scheduler = Scheduler(pool)
    with pytest.raises(ValueError, match=r"state must have shape \(15,\)"):
        scheduler.step(np.zeros(3))
    bare = SolutionPool([Solution("x", pool[0].action)])
    with pytest.raises(ValueError, match="needs the solutions' demonstration indices"):
        bare.nominal("first_demonstration")
