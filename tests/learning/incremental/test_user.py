"""The person in the loop: protocol, simulated user, callback adapter (thesis 7.3.4)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from fof_framework.demo.model import POSITION
from fof_framework.learning.incremental.graph import TaskGraph
from fof_framework.learning.incremental.user import (
    CallbackUser,
    Decision,
    PatienceExhaustedError,
    SimulatedUser,
    User,
    apply_decision,
)
from fof_framework.learning.solutions.monitor import AnomalyEvent

from .test_action import GOAL_B, box_trial, execution, trials


def sorting_demonstrator(
    kind: str, event: AnomalyEvent, graph: TaskGraph, rng: np.random.Generator
) -> np.ndarray | None:
    """The person of thesis 7.3.6: small boxes go to goal B, weights do not matter.

    Extension: the rest of a small-box trial to goal B from the anomalous step on;
    refinement: None (auto-refine uses the robot's own continuation).
    """
    if kind == "refine":
        return None
    return box_trial(rng, size=0.4, goal=GOAL_B, offset=0.0)[event.index + 1 :]


def repeat(extended: np.ndarray) -> list[np.ndarray]:
    """The robot's repetition of X̃_Udem: it tracks it with a little sensor noise."""
    rng = np.random.default_rng(len(extended))
    return [extended + rng.normal(0.0, 3e-4, extended.shape)]


def _user(**kw: Any) -> SimulatedUser:
    kw.setdefault("policy", {"f": "refine", "g": "extend"})
    kw.setdefault("refine_mode", "auto")
    return SimulatedUser(sorting_demonstrator, **kw)


def test_protocol() -> None:
    assert isinstance(_user(), User)
    assert isinstance(CallbackUser(lambda e, g: {"kind": "refine", "mode": "auto"}), User)


def test_simulated_user_builds_the_sorting_graph() -> None:
    """Thesis 7.3.6: a lighter box is refined, a smaller box extends the graph."""
    graph = TaskGraph.create(*trials(1))
    user = _user(seed=3)
    event = graph.run("s1", execution(30, weight=3.0))
    assert event is not None
    decision = user.on_anomaly(event, graph)
    assert (decision.kind, decision.mode, decision.demonstration) == ("refine", "auto", None)
    assert apply_decision(graph, decision) == "s1"
    assert graph.run("s1", execution(31, weight=3.0)) is None

    event = graph.run("s1", execution(40, size=0.4))
    assert event is not None
    decision = user.on_anomaly(event, graph)
    assert decision.kind == "extend"
    ds = apply_decision(graph, decision, repeat=repeat)
    assert sorted(graph.edges) == ["s1A", "s1B", "s2"]
    assert len(graph.edges["s2"].repetitions) == 1
    assert user.log == [("s1", "f", "refine"), ("s1", "g", "extend")]
    assert user.answered == 2
    n_a = len(graph.action("s1A"))
    assert graph.decide(ds, execution(50, size=0.4)[n_a]) == "s2"
    assert graph.decide(ds, execution(51, weight=3.0)[n_a]) == "s1B"


def _decision_demo(user: SimulatedUser) -> np.ndarray:
    graph = TaskGraph.create(*trials(1))
    event = graph.run("s1", execution(40, size=0.4))
    assert event is not None
    demo = user.on_anomaly(event, graph).demonstration
    assert demo is not None
    return demo


def test_simulated_user_is_deterministic_given_the_seed() -> None:
    a = _decision_demo(_user(seed=5, quality=1e-3, timing=1.2, timing_jitter=0.2))
    b = _decision_demo(_user(seed=5, quality=1e-3, timing=1.2, timing_jitter=0.2))
    c = _decision_demo(_user(seed=6, quality=1e-3, timing=1.2, timing_jitter=0.2))
    np.testing.assert_array_equal(a, b)
    assert a.shape != c.shape or not np.array_equal(a, c)


def test_timing_and_quality() -> None:
    exact = _decision_demo(_user(seed=5))
    slow = _decision_demo(_user(seed=5, timing=1.5))
    assert len(slow) == round(1.5 * len(exact))
    noisy = _decision_demo(_user(seed=5, quality=5e-3))
    assert noisy.shape == exact.shape
    residual = noisy[:, POSITION] - exact[:, POSITION]
    assert 3e-3 < residual.std() < 7e-3


def test_patience() -> None:
    graph = TaskGraph.create(*trials(1))
    event = graph.run("s1", execution(40, size=0.4))
    assert event is not None
    user = _user(patience=1)
    user.on_anomaly(event, graph)
    with pytest.raises(PatienceExhaustedError):
        user.on_anomaly(event, graph)


def test_policy_without_default() -> None:
    user = SimulatedUser(sorting_demonstrator, policy={"f": "refine"})
    with pytest.raises(ValueError, match="no decision for modality 'g'"):
        user.choose("g")
    assert SimulatedUser(sorting_demonstrator, policy={"*": "extend"}).choose("g") == "extend"
    with pytest.raises(ValueError, match="policy"):
        SimulatedUser(sorting_demonstrator, policy="ignore")
    with pytest.raises(ValueError, match="timing"):
        SimulatedUser(sorting_demonstrator, timing=0.0)


def test_callback_user() -> None:
    graph = TaskGraph.create(*trials(1))
    event = graph.run("s1", execution(30, weight=3.0))
    assert event is not None
    seen: list[AnomalyEvent] = []

    def ask(ev: AnomalyEvent, g: TaskGraph) -> dict[str, Any]:
        seen.append(ev)
        return {"kind": "refine", "mode": "auto"}

    decision = CallbackUser(ask).on_anomaly(event, graph)
    assert seen == [event]
    assert decision == Decision("refine", None, mode="auto")
    with pytest.raises(ValueError, match="unknown decision field"):
        CallbackUser(lambda e, g: {"kind": "refine", "why": 1}).on_anomaly(event, graph)
    with pytest.raises(ValueError, match="Decision or a mapping"):
        CallbackUser(lambda e, g: "refine").on_anomaly(event, graph)  # type: ignore[arg-type, return-value]


def test_decision_validation() -> None:
    with pytest.raises(ValueError, match="kind"):
        Decision("ignore", np.zeros((3, 15)))
    with pytest.raises(ValueError, match="needs a demonstration"):
        Decision("extend")
    with pytest.raises(ValueError, match="needs a demonstration"):
        Decision("refine", mode="user")
    with pytest.raises(ValueError, match="mode"):
        Decision("refine", mode="manual")


def test_apply_decision_needs_a_pending_anomaly() -> None:
    graph = TaskGraph.create(*trials(1))
    with pytest.raises(ValueError, match="no pending anomaly"):
        apply_decision(graph, Decision("refine", mode="auto"))
