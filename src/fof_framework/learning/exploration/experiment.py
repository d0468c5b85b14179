"""The experiment of thesis 6.4 in simulation: learn the box-staple task, run it on every
arrangement.

Two (or more) demonstrations from the teaching simulator (default: the thesis' demo A,
boxes at p11, p21, p22, and demo B, one box at p11; Fig. 6.6) are learned
(:class:`~.learner.ExplorationTaskLearner`, :func:`~.model.learn_model`) into a task of
``explore`` and ``learned_motion`` steps; the task runs in pybullet (``fof run``'s
session) on each of the eight physically possible non-empty arrangements of the 2×2
staple (:data:`~fof_framework.demo.teaching.box_staple.ARRANGEMENTS`), each with a few
seeds of small pose noise on the boxes. A run succeeds when every step succeeds and the
top box of the first non-empty column from the explored side ends within
:data:`PLACE_TOLERANCE` of the demonstrated place.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

PLACE_TOLERANCE = 0.03
"""How close to the demonstrated place the box must end (m, horizontal)."""

POSE_NOISE = 0.002
"""Standard deviation of the boxes' horizontal pose noise per run, m (seed 0: none).

The explorations measure the staple along x (the first touch) and z (the second); an
offset across them (y) is not explored and goes straight into the grasp, whose fingers
open 1 cm wider than the box on each side. At 3 mm some seeds tilt a box on the
fingertips (docs/learning.md)."""


@dataclass(frozen=True)
class StapleRun:
    """One run of the learned task on one arrangement."""

    arrangement: str
    seed: int
    expected_box: str
    success: bool
    reason: str
    contacts: tuple[str, ...]
    placed_error: float | None

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return asdict(self)


def expected_box(arrangement: str, placement: dict[str, str]) -> str:
    """The top box of the first non-empty column from the explored side (column 2)."""
    from ...demo.teaching.box_staple import PLACES, columns

    counts = columns(arrangement)
    column = 2 if counts[1] else 1
    return placement[PLACES[column, counts[column - 1]]]


def arrange_world(
    kb: Any, arrangement: str, rng: np.random.Generator | None = None, noise: float = POSE_NOISE
) -> dict[str, str]:
    """Put the KB's boxes into ``arrangement`` before a run; return place → box.

    Unused boxes leave the workcell (removed from the KB, so the simulation does not
    build them); a fourth box is added for "22". With ``rng``, each stack is shifted by
    a little horizontal noise (:data:`POSE_NOISE`), the same for the boxes of a column.
    """
    from ...demo.teaching.box_staple import BOX_DESIGN, BOXES, PLACES, assign_boxes, filled_places
    from ...geometry import Pose

    places = filled_places(arrangement)
    if len(places) == 4 and not kb.exists(kb.iri(BOXES[3])):
        kb.add_artifact(BOXES[3], BOX_DESIGN, "vw:table", Pose.from_xyz_quat([0.5, 0.5, 0.03]))
    usable = [b for b in BOXES if kb.exists(kb.iri(b))]
    assigned = assign_boxes(arrangement, usable)
    for box in usable:
        kb.set_pose(box, "fof:world", Pose.from_xyz_quat([2.0, 2.0, 0.03]))
    for p, box in assigned.items():
        kb.place_on(box, p)
    if rng is not None:
        for column in (1, 2):
            shift = rng.normal(0.0, noise, size=2)
            for row in (1, 2):
                stacked = assigned.get(PLACES[column, row])
                if stacked is not None:
                    parent, local = kb.local_pose(stacked)
                    moved = Pose(local.position + np.array([*shift, 0.0]), local.quaternion)
                    kb.set_pose(stacked, parent, moved)
    for box in usable:
        if box not in assigned.values():
            kb.remove_artifact(box)
    return dict(assigned)


def run_arrangement(
    task_file: Path, arrangement: str, seed: int = 0, *, noise: float = POSE_NOISE
) -> StapleRun:
    """Run the learned task once on ``arrangement`` (pose noise from ``seed``; 0: none)."""
    from ...demo.teaching.box_staple import PLACE_POSITION
    from ...execution.session import open_session

    rng = np.random.default_rng(seed)
    placement: dict[str, str] = {}

    def prepare(kb: Any) -> None:
        placement.update(arrange_world(kb, arrangement, rng if seed else None, noise))

    with open_session(task_file, prepare=prepare, seed=seed) as session:
        box = expected_box(arrangement, placement)
        report = session.run()
        contacts = tuple(
            s.outputs.get("contact_point", "") for s in report.steps if s.skill == "explore"
        )
        end = session.world.pose_of(box).position
    error = float(np.linalg.norm(end[:2] - PLACE_POSITION[:2]))
    if not report.success:
        reason = str(report.reason)
    elif error > PLACE_TOLERANCE:
        reason = f"{box} ended {error * 1000:.0f} mm from the place"
    else:
        reason = ""
    return StapleRun(arrangement, seed, box, not reason, reason, contacts, error)


def learn_task(demos: Sequence[Any], folder: Path, *, name: str = "box_staple") -> tuple[Path, Any]:
    """Learn the task from ``demos`` into ``folder`` (model + YAML); return the task file."""
    from ...resources import example_workcell
    from ...tasks import task_to_yaml
    from .learner import ExplorationTaskLearner
    from .model import learn_model
    from .steps import task_spec

    learner = ExplorationTaskLearner().fit(list(demos))
    model = learn_model(learner)
    model_file = folder / f"{name}.npz"
    sha = model.save(model_file)
    spec = task_spec(model, model_file, sha, name=name, workcell=str(example_workcell()))
    task_file = folder / f"{name}.yaml"
    task_file.write_text(task_to_yaml(spec), encoding="utf-8")
    return task_file, learner


def run_experiment(
    demo_arrangements: Sequence[str] = ("12", "10"),
    *,
    arrangements: Sequence[str] | None = None,
    seeds: Sequence[int] = (0, 1, 2),
    demo_seed: int = 0,
    noise: float = POSE_NOISE,
    teacher: str = "default",
    demos: Sequence[Any] | None = None,
    progress: Callable[[StapleRun], None] | None = None,
) -> list[StapleRun]:
    """Demonstrate (or take ``demos``), learn, run every arrangement with every seed."""
    from ...demo.teaching.box_staple import ARRANGEMENTS, exploration_demonstrations

    if demos is None:
        demos = exploration_demonstrations(
            tuple(demo_arrangements), seed=demo_seed, teacher=teacher
        )
    runs = []
    with tempfile.TemporaryDirectory(prefix="fof-staple-") as tmp:
        task_file, _ = learn_task(demos, Path(tmp))
        for arrangement in arrangements or ARRANGEMENTS:
            for seed in seeds:
                run = run_arrangement(task_file, arrangement, seed, noise=noise)
                runs.append(run)
                if progress is not None:
                    progress(run)
    return runs
