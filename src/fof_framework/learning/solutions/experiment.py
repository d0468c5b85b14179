"""The experiments of thesis 7.2.5 in simulation: learn a conditional task from teaching-
simulator demonstrations, run it in pybullet on randomised worlds.

Three experiments (:data:`EXPERIMENTS`), each on the workcell of 7.2.5
(``ontology/workcells/sbp_workstation.ttl``, :mod:`~fof_framework.demo.teaching.solutions`):

* ``monitoring`` — pick a peg and insert it (Fig. 7.6), 4 demonstrations, S = 1. Nominal
  runs must finish with the peg in the hole and no anomaly; runs with an obstacle in the
  hole must stop at the anomaly; the same obstacle run without monitoring pushes on
  (Figs. 7.7–7.9).
* ``weight`` — full (0.85 kg) and empty (0.15 kg) cartons that look the same, 3
  demonstrations each, S = 2: each carton must end in its box (Figs. 7.10–7.12).
* ``alternatives`` — empty box, full box, profile, 9 demonstrations, S = 3, nominal
  ``empty_box`` as in the thesis, so a profile at the pick location takes the two-step
  switch empty_box → full_box → profile of Fig. 7.15.

Every run draws the object's position on its place (± 3 mm; the peg ± 0.5 mm) and its
mass (± 10 %) from its seed (:func:`~fof_framework.demo.teaching.solutions.arrange_sbp_world`).
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "EXPERIMENTS",
    "SbpRun",
    "learn_experiment",
    "outcome_of",
    "run_case",
    "run_experiment",
]

EXPERIMENTS: dict[str, dict[str, Any]] = {
    "monitoring": {
        "solutions": 1,
        "threshold": 6.0,
        "names": ("peg_in_hole",),
        "cases": ("nominal", "obstacle", "obstacle_unmonitored"),
    },
    "weight": {
        "solutions": 2,
        "threshold": 6.0,
        "names": ("full_carton", "empty_carton"),
        "cases": ("full_carton", "empty_carton"),
    },
    "alternatives": {
        "solutions": 3,
        "threshold": 10.0,
        "nominal": "empty_box",
        "cases": ("empty_box", "full_box", "profile"),
    },
}
"""Per experiment: S, ε (thesis 7.2.5: 6 for the peg and the cartons; for the three
alternatives the thesis' 20 misses every full box here, 8–12 work, 10 is used — the
sweep in docs/learning.md), the solution names (in the order of their first demonstration;
``alternatives``: named by the kind of their demonstrations), the nominal solution and
the world cases the runs cycle through."""

PLACE_TOLERANCE = 0.05
"""How close (m, horizontal) to a delivery place an object must end to count as there."""

INSERTED_DEPTH = 0.02
"""How deep (m) the peg must end in the bore to count as inserted (the bore is 30 mm)."""


@dataclass(frozen=True)
class SbpRun:
    """One run of a learned conditional task.

    Attributes:
        experiment, case, seed: what ran (``case``: the world, see :data:`EXPERIMENTS`).
        monitoring: whether the monitor could raise anomalies.
        status: the scheduler's end: ``finished`` or ``stop_on_error`` (or ``failure``:
            the task failed for another reason, see ``reason``).
        solutions: the solutions executed, in order.
        anomalies: times (s) of the anomaly events.
        outcome: where the object ended (a place name, ``inserted``, ``not inserted``,
            ``elsewhere``).
        correct: whether the run did what the case needs (see :func:`run_experiment`).
        reason: the failure message, if any.
        threshold, consecutive: ε and e of the run.
        events: every switch and stop: time, from, to, the anomaly's dominant modality
            and the costs C_s of the candidates (Eq. 7.5).
    """

    experiment: str
    case: str
    seed: int
    monitoring: bool
    status: str
    solutions: tuple[str, ...]
    anomalies: tuple[float, ...]
    outcome: str
    correct: bool
    reason: str = ""
    threshold: float = 0.0
    consecutive: int = 0
    events: tuple[dict[str, Any], ...] = ()
    plot: str | None = None
    log: list[dict[str, Any]] = field(default_factory=list, repr=False, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """JSON form (without the log)."""
        data = asdict(self)
        data.pop("log")
        return data


def learn_experiment(
    experiment: str,
    folder: Path,
    *,
    seed: int = 0,
    teacher: str = "default",
    threshold: float | None = None,
    consecutive: int | None = None,
    estimator: str = "aligned",
) -> tuple[Path, Any, list[Any]]:
    """Demonstrate and learn ``experiment`` into ``folder``: (task file, pool, demos)."""
    from ...demo.teaching import solutions as scenes
    from .model import learn_solutions, save_learned_task
    from .monitor import DEFAULT_CONSECUTIVE, DEFAULT_THRESHOLD

    spec = _experiment(experiment)
    if experiment == "monitoring":
        demos = scenes.peg_insert_demonstrations(4, seed=seed, teacher=teacher)
        names: Sequence[str] | None = spec["names"]
    elif experiment == "weight":
        demos = scenes.carton_demonstrations(scenes.DEFAULT_CARTONS, seed=seed, teacher=teacher)
        names = spec["names"]  # demonstration 0 is a full carton
    else:
        demos = scenes.alternatives_demonstrations(seed=seed, teacher=teacher)
        names = None
    learned = learn_solutions(
        [d.data for d in demos],
        spec["solutions"],
        names=names,
        threshold=spec.get("threshold", DEFAULT_THRESHOLD) if threshold is None else threshold,
        consecutive=DEFAULT_CONSECUTIVE if consecutive is None else consecutive,
        nominal=None,
        estimator=estimator,
    )
    if names is None:  # name each solution by the kind of its demonstrations
        kinds = [str(d.label) for d in demos]
        labels = []
        for solution in learned.pool:
            members = {kinds[i] for i in solution.demonstrations}
            labels.append(members.pop() if len(members) == 1 else solution.name)
        learned = learn_solutions(
            [d.data for d in demos],
            spec["solutions"],
            names=labels,
            threshold=learned.threshold,
            consecutive=learned.consecutive,
            nominal=spec.get("nominal") if spec.get("nominal") in labels else None,
            estimator=estimator,
        )
    task_file = folder / f"sbp_{experiment}.ttl"
    save_learned_task(
        learned,
        task_file,
        folder / f"{experiment}.npz",
        name=f"sbp_{experiment}",
        workcell=str(scenes.sbp_workcell()),
    )
    return task_file, learned, list(demos)


def _experiment(name: str) -> dict[str, Any]:
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}: use one of {', '.join(EXPERIMENTS)}")
    return EXPERIMENTS[name]


def outcome_of(world: Any, kb: Any, experiment: str, picked: str | None) -> str:
    """Where the experiment's object ended: a delivery place, ``inserted`` / ``not
    inserted`` (the peg), or ``elsewhere``."""
    from ...demo.teaching import solutions as scenes

    if experiment == "monitoring":
        depth = scenes.peg_depth(world, kb)
        return "inserted" if depth is not None and depth > INSERTED_DEPTH else "not inserted"
    assert picked is not None
    where = world.pose_of(picked).position
    best, name = PLACE_TOLERANCE, "elsewhere"
    for place in (scenes.FULL_BIN_PLACE, scenes.EMPTY_BIN_PLACE, scenes.PROFILE_PLACE):
        gap = float(np.linalg.norm(where[:2] - kb.world_pose(place).position[:2]))
        if gap < best:
            best, name = gap, place
    return name


def _expected(experiment: str, case: str) -> str:
    from ...demo.teaching import solutions as scenes

    if experiment == "monitoring":
        return "inserted" if case == "nominal" else "not inserted"
    return scenes.TARGET[case]


def _variant(task_file: Path, overrides: dict[str, Any]) -> Path:
    """The same task with some step parameters changed (written once next to it)."""
    import dataclasses

    from ...kb.taskfiles import load_task, save_task

    if not overrides:
        return task_file
    tag = "_".join(f"{k}-{v}" for k, v in sorted(overrides.items())).replace(".", "p")
    path = task_file.with_name(f"{task_file.stem}_{tag}.yaml")
    if not path.exists():
        spec = load_task(task_file)
        steps = tuple(dataclasses.replace(s, params={**s.params, **overrides}) for s in spec.steps)
        save_task(dataclasses.replace(spec, name=f"{spec.name}_{tag}", steps=steps), path)
    return path


def run_case(
    task_file: Path,
    learned: Any,
    experiment: str,
    case: str,
    seed: int,
    *,
    plot: Path | None = None,
    threshold: float | None = None,
    consecutive: int | None = None,
) -> SbpRun:
    """Run the learned task once on ``case`` with the world drawn from ``seed``
    (``threshold``, ``consecutive``: ε and e instead of the model's)."""
    from ...demo.teaching import solutions as scenes
    from ...execution.session import open_session

    monitoring = case != "obstacle_unmonitored"
    world_case = "peg" if experiment == "monitoring" else case
    obstacle = case.startswith("obstacle")
    rng = np.random.default_rng(seed)
    drawn: list[Any] = []
    logs: list[dict[str, Any]] = []

    def prepare(kb: Any) -> None:
        drawn.append(scenes.arrange_sbp_world(kb, world_case, rng, obstacle=obstacle))

    def keep(record: Any, primitive: Any) -> None:
        if record.name == "execute_solutions":
            logs.append(dict(primitive.outputs))

    overrides: dict[str, Any] = {} if monitoring else {"monitoring": False}
    if threshold is not None:
        overrides["threshold"] = float(threshold)
    if consecutive is not None:
        overrides["consecutive"] = int(consecutive)
    task_file = _variant(task_file, overrides)
    with open_session(task_file, prepare=prepare, seed=seed, on_primitive=keep) as session:
        scenes.apply_sbp_masses(session.world, drawn[0])
        report = session.run()
        outcome = outcome_of(session.world, session.kb, experiment, drawn[0].picked)
    outputs = logs[-1] if logs else {}
    trace = outputs.get("trace", [])
    status = str(outputs.get("status", "failure"))
    solutions = [e.solution for e in trace if e.kind in ("nominal", "switch")]
    anomalies = tuple(float(e.event.time) for e in trace if e.event is not None)
    events = tuple(
        {
            "kind": e.kind,
            "time": float(e.time),
            "from": e.previous,
            "to": e.solution,
            "dominant": e.event.dominant if e.event is not None else None,
            "costs": {k: float(v) for k, v in e.costs.items()},
        }
        for e in trace
        if e.kind in ("switch", "stop_on_error")
    )
    expected = _expected(experiment, case)
    if experiment == "monitoring":
        wanted = "finished" if case != "obstacle" else "stop_on_error"
        correct = status == wanted and outcome == expected
    else:
        correct = status == "finished" and outcome == expected
    reason = "" if report.success else str(report.reason)
    path = None
    if plot is not None and outputs.get("log"):
        from .plots import plot_run

        title = f"{experiment}: {case}, seed {seed} — " + " → ".join(str(s) for s in solutions)
        eps = float("inf") if not monitoring else threshold
        path = str(plot_run(learned, outputs["log"], trace, plot, title=title, threshold=eps))
    return SbpRun(
        experiment,
        case,
        seed,
        monitoring,
        status if report.success or status == "stop_on_error" else "failure",
        tuple(str(s) for s in solutions),
        anomalies,
        outcome,
        correct,
        reason,
        learned.threshold if threshold is None else float(threshold),
        learned.consecutive if consecutive is None else int(consecutive),
        events,
        path,
        list(outputs.get("log", [])),
    )


def run_experiment(
    experiment: str,
    *,
    runs: int = 20,
    seed: int = 0,
    teacher: str = "default",
    settings: Sequence[tuple[float | None, int | None]] = ((None, None),),
    plots: Path | None = None,
    progress: Callable[[SbpRun], None] | None = None,
    estimator: str = "aligned",
) -> list[SbpRun]:
    """Demonstrate, learn once, then for every (ε, e) of ``settings`` (None: the
    experiment's) ``runs`` runs cycling through the experiment's cases (run k: case
    k mod |cases|, world seed ``seed · 1000 + k + 1``, the same worlds for every
    setting). A run is correct when it ends as the case needs: nominal peg runs finish
    with the peg inserted, obstacle runs stop at the anomaly with monitoring and finish
    without it (the peg not inserted); a sorting run finishes with the object at its
    delivery place."""
    spec = _experiment(experiment)
    out: list[SbpRun] = []
    with tempfile.TemporaryDirectory(prefix=f"fof-sbp-{experiment}-") as tmp:
        task_file, learned, _ = learn_experiment(
            experiment, Path(tmp), seed=seed, teacher=teacher, estimator=estimator
        )
        for threshold, consecutive in settings:
            for k in range(runs):
                case = spec["cases"][k % len(spec["cases"])]
                plot = None
                if plots is not None and (threshold, consecutive) == tuple(settings[0]):
                    plot = plots / f"{experiment}_{k:02d}_{case}.png"
                run = run_case(
                    task_file,
                    learned,
                    experiment,
                    case,
                    seed * 1000 + k + 1,
                    plot=plot,
                    threshold=threshold,
                    consecutive=consecutive,
                )
                out.append(run)
                if progress is not None:
                    progress(run)
    return out
