"""The CIP task graph: extension, refinement, decisions, checks, export (thesis 7.3.4-7.3.5)."""

from __future__ import annotations

import json
from typing import NamedTuple

import numpy as np
import pytest

from fof_framework.demo.model import FORCE, GRIPPER
from fof_framework.learning.incremental.action import IncrementalAction
from fof_framework.learning.incremental.graph import FORMAT, TaskGraph, split_index
from fof_framework.learning.solutions.monitor import AnomalyEvent

from .test_action import GOAL_B, N, box_trial, execution, trials

FZ = FORCE.stop - 1
E = 30


def _snapshot(graph: TaskGraph) -> tuple[str, list[str], object]:
    return json.dumps(graph.to_dict(), sort_keys=True), sorted(graph.data), graph.pending


class Info(NamedTuple):
    """What :func:`small_box_extension` did."""

    event: AnomalyEvent
    demo: np.ndarray
    extended: np.ndarray
    ds: str
    measured: np.ndarray


def small_box_extension(seed: int = 7) -> tuple[TaskGraph, Info]:
    """start -s1-> end, a smaller box (gripper anomaly), extended with s2 to goal B."""
    graph = TaskGraph.create(*trials(1))
    measured = execution(seed, size=0.4)
    event = graph.run("s1", measured)
    assert event is not None
    rng = np.random.default_rng(seed + 1)
    demo = box_trial(rng, size=0.4, goal=GOAL_B, offset=0.0)[event.index + 1 :]
    extended = graph.extended_demonstration("s1", demo)
    repetition = extended + rng.normal(0.0, 3e-4, extended.shape)
    ds = graph.extend("s1", new_demonstration=demo, repetitions=[repetition])
    return graph, Info(event, demo, extended, ds, measured)


@pytest.fixture(scope="module")
def extended() -> tuple[TaskGraph, Info]:
    return small_box_extension()


def test_create_is_start_action_end() -> None:
    graph = TaskGraph.create(*trials(1))
    assert {n: v.kind for n, v in graph.nodes.items()} == {"start": "start", "end": "end"}
    edge = graph.edges["s1"]
    assert (edge.source, edge.target, len(edge.action)) == ("start", "end", N)
    assert edge.demonstration == "s1.U"
    assert [r.name for r in edge.repetitions] == ["s1.R0"]
    assert graph.pending is None
    graph.validate()


def test_run_records_the_pending_anomaly() -> None:
    graph = TaskGraph.create(*trials(1))
    assert graph.run("s1", execution(100)) is None
    assert graph.pending is None
    event = graph.run("s1", execution(7, size=0.4))
    assert event is not None and graph.pending is not None
    assert graph.pending.action == "s1" and graph.pending.event is event


def test_extend_splits_at_t_alpha(extended: tuple[TaskGraph, Info]) -> None:
    graph, info = extended
    event = info.event
    t_alpha = event.onset_index + round(E / 3)  # Eq. 7.11 with α = 1/3, e = 30
    assert split_index(event, E) == t_alpha
    ds = info.ds
    assert ds == "DS1"
    assert graph.nodes[ds].kind == "decision"
    assert graph.nodes[ds].modality == "g"
    assert sorted(graph.edges) == ["s1A", "s1B", "s2"]
    a, b, s2 = graph.edges["s1A"], graph.edges["s1B"], graph.edges["s2"]
    assert (a.source, a.target, b.source, b.target) == ("start", ds, ds, "end")
    assert (s2.source, s2.target) == (ds, "end")
    assert len(a.action) == t_alpha
    assert len(b.action) == N - t_alpha
    # X̃_Udem = [M(t_α … t_anomaly), X_Udem]
    demo = info.demo
    assert len(s2.action) == (event.index + 1 - t_alpha) + len(demo)
    np.testing.assert_allclose(
        graph.data["s2.U"][: event.index + 1 - t_alpha], info.measured[t_alpha : event.index + 1]
    )
    np.testing.assert_allclose(graph.data["s2.U"][event.index + 1 - t_alpha :], demo)
    # the parts keep s1's trials, split at t_α
    s1_demo = trials(1)[0]
    np.testing.assert_allclose(graph.data["s1A.U"], s1_demo[:t_alpha])
    np.testing.assert_allclose(graph.data["s1B.U"], s1_demo[t_alpha:])
    assert [r.align for r in a.repetitions] == [False]
    assert [r.align for r in s2.repetitions] == [True]
    assert graph.outgoing(ds) == ["s1B", "s2"]
    referenced = {r for e in graph.edges.values() for r in [e.demonstration]}
    referenced |= {r.name for e in graph.edges.values() for r in e.repetitions}
    assert set(graph.data) == referenced
    assert graph.pending is None
    graph.validate()


@pytest.mark.parametrize("alpha", [0.1, 0.5, 0.9])
def test_extend_alpha(alpha: float) -> None:
    graph = TaskGraph.create(*trials(1))
    event = graph.run("s1", execution(7, size=0.4))
    assert event is not None
    demo = box_trial(None, size=0.4, goal=GOAL_B)[event.index + 1 :]
    graph.extend("s1", new_demonstration=demo, alpha=alpha)
    t_alpha = event.onset_index + round(alpha * E)
    assert len(graph.action("s1A")) == t_alpha
    assert len(graph.action("s2")) == event.index + 1 - t_alpha + len(demo)


def test_decide_chooses_the_branch_of_the_box(
    extended: tuple[TaskGraph, Info],
) -> None:
    graph, info = extended
    ds = info.ds
    t_alpha = len(graph.action("s1A"))
    for size, expected in [(0.6, "s1B"), (0.4, "s2")]:
        state = execution(300, size=size)[t_alpha]
        assert graph.decide(ds, state) == expected
        dists = graph.decision_distances(ds, state)
        for name, d in dists.items():  # Eq. 7.12: Euclidean, modality g
            y0 = graph.action(name).mean_[0, GRIPPER]
            assert d == pytest.approx(abs(state[GRIPPER] - y0))


def test_decide_is_euclidean_not_mahalanobis(
    extended: tuple[TaskGraph, Info],
) -> None:
    graph, info = extended
    ds = info.ds
    state = np.array(graph.action("s1B").mean_[0])
    y_b = graph.action("s1B").first_state("g")[0]
    y_2 = graph.action("s2").first_state("g")[0]
    state[GRIPPER] = y_b + 0.4 * (y_2 - y_b)  # nearer to s1B in metres
    assert graph.decide(ds, state) == "s1B"
    state[GRIPPER] = y_b + 0.6 * (y_2 - y_b)
    assert graph.decide(ds, state) == "s2"
    # another modality can be given explicitly
    assert graph.decide(ds, state, modality="p") in {"s1B", "s2"}


def test_decide_bad_input(extended: tuple[TaskGraph, Info]) -> None:
    graph, info = extended
    with pytest.raises(ValueError, match="not a decision state"):
        graph.decide("start", np.zeros(15))
    with pytest.raises(ValueError, match="unknown node"):
        graph.decide("DS9", np.zeros(15))
    with pytest.raises(ValueError, match="measured_state"):
        graph.decide(info.ds, np.zeros(14))
    with pytest.raises(ValueError, match="unknown modality"):
        graph.decide(info.ds, np.zeros(15), modality="x")


def test_extended_graph_runs_nominally() -> None:
    graph, _ = small_box_extension()
    n_a = len(graph.action("s1A"))
    small = execution(400, size=0.4)
    big = execution(401)
    assert graph.run("s1A", small[:n_a]) is None
    assert graph.run("s1B", big[n_a:]) is None


def test_user_refine_adds_the_trial() -> None:
    graph = TaskGraph.create(*trials(1))
    measured = execution(20, weight=3.0)
    event = graph.run("s1", measured)
    assert event is not None and "f" in event.triggered_by
    correction = execution(21, weight=3.0)[event.index + 1 :: 1]
    action = graph.refine("s1", correction, mode="user")
    assert graph.action("s1") is action
    edge = graph.edges["s1"]
    assert [r.name for r in edge.repetitions] == ["s1.R0", "s1.R1"]
    trial = graph.data["s1.R1"]
    assert len(trial) == event.index + 1 + len(correction)  # X̃_Rref = [M, X_Rref]
    np.testing.assert_allclose(trial[: event.index + 1], measured[: event.index + 1])
    assert len(action.aligned_) == 3
    assert graph.pending is None


def test_auto_refine_learns_that_weight_is_irrelevant() -> None:
    graph = TaskGraph.create(*trials(1))
    sigma_before = graph.action("s1").model_.std()[:, FZ].max()
    light = execution(30, weight=3.0)
    assert graph.run("s1", light) is not None
    graph.refine("s1", mode="auto")  # the robot continued to the end: M is complete
    np.testing.assert_allclose(graph.data["s1.R1"], light)
    assert graph.action("s1").model_.std()[:, FZ].max() > 2.0 * sigma_before
    assert graph.run("s1", execution(31, weight=3.0)) is None
    assert graph.run("s1", execution(32, weight=10.0)) is None
    assert graph.run("s1", execution(33, size=0.4)) is not None  # size still matters


def test_auto_refine_with_a_continuation() -> None:
    graph = TaskGraph.create(*trials(1))
    light = execution(30, weight=3.0)
    event = graph.run("s1", light[:200])
    assert event is not None
    before = _snapshot(graph)
    with pytest.raises(ValueError, match="must have"):
        graph.refine("s1", light[event.index + 1 : -1], mode="auto")
    assert _snapshot(graph) == before
    with pytest.raises(ValueError, match="whole execution"):
        graph.refine("s1", mode="auto")
    graph.refine("s1", light[event.index + 1 :], mode="auto")
    np.testing.assert_allclose(graph.data["s1.R1"], light)


def test_bad_requests_leave_the_graph_unchanged() -> None:
    graph = TaskGraph.create(*trials(1))
    before = _snapshot(graph)
    demo = box_trial(None, size=0.4, goal=GOAL_B)[150:]
    with pytest.raises(ValueError, match="no pending anomaly"):
        graph.refine("s1", demo)
    with pytest.raises(ValueError, match="no pending anomaly"):
        graph.extend("s1", new_demonstration=demo)
    with pytest.raises(ValueError, match="unknown action"):
        graph.refine("s7", demo)
    assert _snapshot(graph) == before

    event = graph.run("s1", execution(7, size=0.4))
    assert event is not None
    before = _snapshot(graph)
    with pytest.raises(ValueError, match="unknown action"):
        graph.extend("s7", new_demonstration=demo)
    with pytest.raises(ValueError, match="mode"):
        graph.refine("s1", demo, mode="manual")
    with pytest.raises(ValueError, match="needs the person's demonstration"):
        graph.refine("s1", None, mode="user")
    with pytest.raises(ValueError, match="alpha"):
        graph.extend("s1", new_demonstration=demo, alpha=1.5)
    with pytest.raises(ValueError, match="columns"):
        graph.extend("s1", new_demonstration=demo[:, :14])
    with pytest.raises(ValueError, match="must differ"):
        graph.extend("s1", new_demonstration=demo, names=("a", "b", "a"))
    with pytest.raises(ValueError, match="target"):
        graph.extend("s1", new_demonstration=demo, target="nowhere")
    bad_rep = demo.copy()
    bad_rep[0, 0] = np.inf
    with pytest.raises(ValueError, match="NaN or inf"):
        graph.extend("s1", new_demonstration=demo, repetitions=[bad_rep])
    assert _snapshot(graph) == before
    assert graph.pending is not None and graph.pending.event is event


def test_pending_anomaly_of_another_action(
    extended: tuple[TaskGraph, Info],
) -> None:
    graph, _ = small_box_extension()
    n_a = len(graph.action("s1A"))
    event = graph.run("s1B", execution(50, weight=3.0)[n_a:])
    assert event is not None
    with pytest.raises(ValueError, match="belongs to action 's1B'"):
        graph.refine("s2", mode="auto")


def test_an_explicit_anomaly_needs_its_measurement() -> None:
    graph = TaskGraph.create(*trials(1))
    measured = execution(7, size=0.4)
    event = graph.action("s1").monitor().scan(measured)
    assert event is not None
    demo = box_trial(None, size=0.4, goal=GOAL_B)[event.index + 1 :]
    with pytest.raises(ValueError, match="measured execution"):
        graph.extend("s1", event, demo)
    with pytest.raises(ValueError, match="cover"):
        graph.extend("s1", event, demo, measured=measured[: event.index])
    graph.extend("s1", event, demo, measured=measured)
    assert sorted(graph.edges) == ["s1A", "s1B", "s2"]


def _manual(template: IncrementalAction | None = None) -> TaskGraph:
    graph = TaskGraph(template)
    for name, kind in [("start", "start"), ("DS1", "decision"), ("end", "end")]:
        graph.add_node(name, kind)
    return graph


def test_validate_errors() -> None:
    demo = box_trial(None)[:20]
    cyclic = _manual()
    cyclic.add_node("DS2", "decision")
    cyclic.add_action("a", "start", "DS1", demo)
    cyclic.add_action("b", "DS1", "DS2", demo)
    cyclic.add_action("c", "DS2", "DS1", demo)
    cyclic.add_action("d", "DS2", "end", demo)
    with pytest.raises(ValueError, match="cycle"):
        cyclic.validate()

    dead = _manual()
    dead.add_action("a", "start", "DS1", demo)
    dead.add_action("b", "start", "end", demo)
    with pytest.raises(ValueError, match="no outgoing action"):
        dead.validate()

    unreachable = _manual()
    unreachable.add_node("end2", "end")
    unreachable.add_action("a", "start", "DS1", demo)
    unreachable.add_action("b", "DS1", "end", demo)
    with pytest.raises(ValueError, match=r"end node\(s\) \['end2'\] unreachable"):
        unreachable.validate()

    no_start = TaskGraph()
    no_start.add_node("end", "end")
    with pytest.raises(ValueError, match="start"):
        no_start.validate()

    ok = _manual()
    ok.add_action("a", "start", "DS1", demo)
    ok.add_action("b", "DS1", "end", demo)
    ok.validate()
    with pytest.raises(ValueError, match="already exists"):
        ok.add_action("a", "start", "end", demo)
    with pytest.raises(ValueError, match="unknown node"):
        ok.add_action("z", "start", "DS5", demo)
    with pytest.raises(ValueError, match="end node"):
        ok.add_action("z", "end", "DS1", demo)
    with pytest.raises(ValueError, match="kind"):
        ok.add_node("X", "middle")


def test_to_dot(extended: tuple[TaskGraph, Info]) -> None:
    graph, _ = extended
    dot = graph.to_dot()
    assert dot.startswith('digraph "task_graph" {')
    assert '"start" [label="start", shape=circle' in dot
    assert '"end" [label="end", shape=doublecircle' in dot
    assert '"DS1" [label="DS1\\n(g)", shape=diamond]' in dot
    assert '"start" -> "DS1" [label="s1A"];' in dot
    assert '"DS1" -> "end" [label="s1B"];' in dot
    assert '"DS1" -> "end" [label="s2"];' in dot


def test_dict_round_trip(extended: tuple[TaskGraph, Info]) -> None:
    graph, _ = extended
    description = graph.to_dict()
    text = json.dumps(description)
    assert description["format"] == FORMAT
    edges = {e["name"]: e for e in description["edges"]}
    assert edges["s2"]["demonstration"] == "s2.U"
    assert edges["s1A"]["thresholds"] == dict(graph.action("s1A").thresholds_)
    assert "mean" not in text and "covariance" not in text
    again = TaskGraph.from_dict(json.loads(text), dict(graph.data))
    assert again.to_dict() == description
    state = execution(300, size=0.4)[len(graph.action("s1A"))]
    assert again.decide("DS1", state) == graph.decide("DS1", state) == "s2"
    np.testing.assert_allclose(again.action("s2").mean_, graph.action("s2").mean_)


def test_from_dict_bad_input(extended: tuple[TaskGraph, Info]) -> None:
    graph, _ = extended
    description = graph.to_dict()
    data = dict(graph.data)
    del data["s2.R0"]
    with pytest.raises(ValueError, match="missing"):
        TaskGraph.from_dict(description, data)
    tampered = json.loads(json.dumps(description))
    tampered["edges"][0]["thresholds"]["f"] *= 2.0
    with pytest.raises(ValueError, match="thresholds"):
        TaskGraph.from_dict(tampered, graph.data)
    with pytest.raises(ValueError, match="not a 'fof-cip-task-graph' description"):
        TaskGraph.from_dict({"format": "other"}, graph.data)
    broken = json.loads(json.dumps(description))
    del broken["nodes"]
    with pytest.raises(ValueError, match="malformed"):
        TaskGraph.from_dict(broken, graph.data)


def test_the_graph_goes_into_the_kb_as_a_valid_task_graph(
    extended: tuple[TaskGraph, Info],
) -> None:
    from fof_framework.kb import KnowledgeBase
    from fof_framework.kb.task_graphs import read_task_graph, task_graph_triples

    graph, _ = extended
    record = graph.to_record("box_sorting")
    kb = KnowledgeBase()
    iri, triples = task_graph_triples(record)
    kb.backend.apply(add=triples)
    assert kb.validate().conforms
    again = read_task_graph(kb, iri)
    assert {s.id for s in again.states} == {"start", "DS1", "end"}
    assert {(a.source, a.target) for a in again.actions} == {
        ("start", "DS1"),
        ("DS1", "end"),
    }
    assert len(again.actions) == 3
