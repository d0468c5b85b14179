"""The experiments of thesis 8.2 as seeded headless scenarios (``fof scenario NAME``).

**touch_pick** (8.2.1, Fig. 8.3): a new task gets ``equip_device`` by hand, one touch
demonstrated in the teaching simulator on the housing storage, recognized and
parameterized (:mod:`fof_framework.parameterization`: the storage, the design and the
exploration line come from the demonstration and the KB), and a pick of what the touch
found, by hand. The task then runs on every *fill pattern* of the storage (each of its five
places empty or occupied, at least one housing: 31 patterns) while the KB believes the
storage full (``ontology/workcells/scenarios/full_housing_storage.ttl``): the housings of
the empty places exist in the KB only. A pattern succeeds when the touch reports the
first real housing along the demonstrated direction, the pick takes that housing and
the housing is in the gripper, lifted off its place, at the end.

**pick_insert** (8.2.2, Fig. 8.5): ``equip_device`` and a pick of the next motor by hand,
one insertion of a motor into the target housing in the fixture demonstrated in the
teaching simulator, recognized and parameterized (the insertion place is found from the
KB; the demonstrated poses and wrenches are kept relative to it). The task runs with the
fixture — and the housing it clamps — where it was demonstrated and at
:data:`NEW_FIXTURE_POSES` (set in the KB before the run, never demonstrated), and on
another housing of the same design in a second fixture, the insert's place changed in
the editor (:func:`retargeted_insert`). A pose
succeeds when the run succeeds, the motor ends in the bore (within :data:`BORE_RADIAL` of
its axis) and its depth in the bore is within :data:`DEPTH_TOLERANCE` of the depth the
demonstrated motor ended at (both after the gripper opened; the depth at the release is
reported too).

**stamping** (5.4.2 → 8.1, the mixed PbD/OSP task): one whole stamping task demonstrated
in the teaching simulator (pick the stamp, press it into the ink pad, press it onto the
paper, put it back) is recognized as a skill sequence (thesis 5.2), every skill is
parameterized in the world the ones before it leave (:func:`~fof_framework.
parameterization.steps_from_sequence`), and ``equip_device`` before and a move away
after are added by hand. The task runs with the paper where it was demonstrated and at
:data:`NEW_PAPER_POSES`; a run succeeds when the stamp comes down on the paper within
:data:`SPOT_TOLERANCE` of the demonstrated spot (relative to the paper) with the
demonstrated force (within :data:`FORCE_TOLERANCE`).
"""

from __future__ import annotations

import itertools
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .resources import example_workcell, ontology_dir
from .tasks import OutputRef, Ref, StepSpec, TaskSpec, task_to_yaml

FULL_HOUSING_STORAGE = ("workcells", "scenarios", "full_housing_storage.ttl")
"""The scenario belief file, relative to the ontology directory."""

STORAGE = "vw:housing_storage"
BELIEVED = ("vw:housing_1", "vw:housing_2", "vw:housing_4", "vw:housing_3", "vw:housing_5")
"""The housing the KB believes on places 1 … 5 in the touch_pick scenario."""

LIFTED = 0.02
"""How far above its place a picked housing must be at the end, m."""

INSERT_PLACE = "vw:fixture_insert_place"
FIXTURE = "vw:fixture"
OTHER_INSERT_PLACE = "vw:fixture_2_insert_place"
SECOND_FIXTURE = ("workcells", "scenarios", "second_fixture.ttl")
"""A second fixture with another housing of the target's design (its insertion place is
:data:`OTHER_INSERT_PLACE`), relative to the ontology directory."""

NEW_FIXTURE_POSES: tuple[tuple[float, float, float], ...] = (
    (0.10, -0.12, 0.0),
    (0.06, -0.20, 30.0),
    (-0.06, -0.20, -45.0),
    (0.02, -0.11, 90.0),
)
"""Fixture poses on the table the insertion was not demonstrated at: x, y (m, table
frame, as the fixture's transform) and the turn about z (degrees); all free of the other
objects and within the Panda's reach."""

DEPTH_TOLERANCE = 0.002
"""Largest difference of the inserted motor's depth from the demonstrated one, m."""

BORE_RADIAL = 0.003
"""Largest distance of the inserted motor's axis from the bore axis, m (1.5 mm clearance
and a slight tilt)."""


class ScenarioError(ValueError):
    """A scenario cannot be set up (unknown name, bad fill pattern)."""


@dataclass(frozen=True)
class PatternResult:
    """One run of the touch_pick task on one fill pattern.

    Attributes:
        pattern: ``"11010"``: place i holds a housing in the world when character i is 1.
        expected: the first real housing along the exploration (prefixed name).
        touched, picked: what the touch reported and the pick took (``None``: not reached).
        success: touched == picked == expected and the housing is in the gripper, lifted.
        reason: why not, when it failed.
    """

    pattern: str
    expected: str
    touched: str | None
    picked: str | None
    success: bool
    reason: str = ""


@dataclass(frozen=True)
class TouchPickResult:
    """The task built from the demonstration and the result per fill pattern."""

    task: TaskSpec
    results: tuple[PatternResult, ...]

    @property
    def successes(self) -> int:
        return sum(r.success for r in self.results)

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": "touch_pick",
            "successes": self.successes,
            "runs": len(self.results),
            "task": task_to_yaml(self.task),
            "results": [asdict(r) for r in self.results],
        }


def fill_patterns(places: int = 5) -> list[str]:
    """Every fill pattern with at least one occupied place (``2**places - 1``)."""
    return ["".join(bits) for bits in itertools.product("01", repeat=places) if "1" in bits]


def check_pattern(pattern: str, places: int = 5) -> str:
    """``pattern`` if it is a fill pattern of ``places`` places.

    Raises:
        ScenarioError: another length, other characters or no occupied place.
    """
    if len(pattern) != places or set(pattern) - {"0", "1"} or "1" not in pattern:
        raise ScenarioError(
            f"fill pattern {pattern!r}: expected {places} characters 0 (empty) or 1 "
            "(a housing), at least one 1, e.g. 10110"
        )
    return pattern


def touch_demonstration(seed: int = 0, *, from_end: bool = False) -> Any:
    """One touch on the housing storage from the teaching simulator (thesis 8.2.1)."""
    from .demo.teaching.scene import make_scene
    from .demo.teaching.storage_touch import storage_touch

    with make_scene() as scene:
        return storage_touch(scene, np.random.default_rng(seed), storage=STORAGE, from_end=from_end)


def touch_pick_task(demo: Any, *, source: str = "teaching simulator") -> TaskSpec:
    """equip_device and pick by hand around the touch parameterized from ``demo``.

    Raises:
        ParameterizationError: the demonstration does not parameterize as a touch.
    """
    from .kb import KnowledgeBase
    from .parameterization import steps_from_demonstration

    kb = KnowledgeBase()
    kb.load(example_workcell())
    kb.load(ontology_dir().joinpath(*FULL_HOUSING_STORAGE))
    (touch,) = steps_from_demonstration(demo, kb, file=source, index=0)
    gripper = Ref(str(kb.iri("vw:gripper")))
    return TaskSpec(
        name="touch_pick",
        label="Touch and pick (thesis 8.2.1)",
        comment="equip_device and pick added by hand, the touch from one demonstration.",
        workcell=str(example_workcell()),
        steps=(
            StepSpec("equip_device", {"tool": gripper}, "Use the gripper"),
            StepSpec(
                touch.step.skill, touch.step.params, "Find the next housing", touch.step.origin
            ),
            StepSpec("pick", {"artifact": OutputRef(1, "touched_artifact")}, "Take it"),
        ),
    )


def run_touch_pick(
    task: TaskSpec,
    patterns: Sequence[str] | None = None,
    *,
    seed: int = 0,
    progress: Callable[[PatternResult], None] | None = None,
) -> TouchPickResult:
    """Run ``task`` once per fill pattern (default: all 31) with the KB believing all full."""
    patterns = [check_pattern(p) for p in (patterns or fill_patterns())]
    reverse = bool(task.steps[1].params.get("reverse", False))
    results = []
    with tempfile.TemporaryDirectory(prefix="fof-scenario-") as tmp:
        path = Path(tmp) / "touch_pick.yaml"
        path.write_text(task_to_yaml(task), encoding="utf-8")
        for pattern in patterns:
            result = _run_pattern(path, pattern, reverse, seed)
            results.append(result)
            if progress is not None:
                progress(result)
    return TouchPickResult(task, tuple(results))


def _run_pattern(path: Path, pattern: str, reverse: bool, seed: int) -> PatternResult:
    from .execution.session import open_session
    from .geometry import Pose

    order = range(len(pattern) - 1, -1, -1) if reverse else range(len(pattern))
    expected = BELIEVED[next(i for i in order if pattern[i] == "1")]
    with open_session(
        path, kb_files=[ontology_dir().joinpath(*FULL_HOUSING_STORAGE)], seed=seed
    ) as session:
        world = session.world
        for i, artifact in enumerate(BELIEVED):
            if pattern[i] == "0":  # taken away in the world; the KB still believes it there
                far = Pose.from_xyz_quat([3.0 + 0.3 * i, 3.0, 0.02])
                world.set_pose(world.body_of(artifact), far)
        start_z = float(world.pose_of(expected).position[2])
        report = session.run()
        outputs = {s.skill: s.outputs for s in report.steps}
        touched = outputs.get("touch", {}).get("touched_artifact")
        picked = outputs.get("pick", {}).get("picked_artifact")
        lifted = float(world.pose_of(expected).position[2]) - start_z
        held = _held(session, expected)
    reason = ""
    if not report.success:
        reason = str(report.reason)
    elif touched != expected or picked != expected:
        reason = f"expected {expected}, touched {touched}, picked {picked}"
    elif not held or lifted < LIFTED:
        reason = f"{expected} is not in the gripper (lifted {lifted:.3f} m)"
    return PatternResult(pattern, expected, touched, picked, not reason, reason)


def _held(session: Any, artifact: str) -> bool:
    """Whether the KB has ``artifact`` in the equipped tool."""
    kb = session.kb
    return bool(kb.held_artifact(kb.equipped_tool()) == kb.iri(artifact))


@dataclass(frozen=True)
class InsertResult:
    """One run of the pick_insert task with the fixture at one pose.

    Attributes:
        pose: fixture x, y (m) and turn (degrees); ``demonstrated`` for the demonstrated one.
        release_depth: height of the motor's frame above its inserted placement (the bore
            bottom) when the gripper opened, m (``None``: not reached).
        demonstrated_release: the same in the demonstration (:func:`path_depth`), m.
        final_depth: the motor's height above the bore bottom at the end, m.
        demonstrated_depth: the same of the demonstrated motor, m.
        radial: distance of the motor from the bore axis at the end, m.
        success: the run succeeded, the motor ends within :data:`DEPTH_TOLERANCE` of the
            demonstrated depth and within :data:`BORE_RADIAL` of the bore axis.
    """

    pose: str
    release_depth: float | None
    demonstrated_release: float
    final_depth: float | None
    demonstrated_depth: float
    radial: float | None
    success: bool
    reason: str = ""


@dataclass(frozen=True)
class PickInsertResult:
    """The task built from the demonstration and the result per fixture pose."""

    task: TaskSpec
    results: tuple[InsertResult, ...]

    @property
    def successes(self) -> int:
        return sum(r.success for r in self.results)

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": "pick_insert",
            "successes": self.successes,
            "runs": len(self.results),
            "task": task_to_yaml(self.task),
            "results": [asdict(r) for r in self.results],
        }


def insert_demonstration(seed: int = 0) -> tuple[Any, float]:
    """One motor insertion into the target housing from the teaching simulator (8.2.2) and
    the depth the demonstrated motor ended at (its frame's height above its inserted
    placement on the bore bottom, m, measured in the teaching simulator)."""
    from .demo.teaching.scene import make_scene
    from .demo.teaching.tasks import insert_demonstration as demonstrate

    with make_scene() as scene:
        demo = demonstrate(scene, np.random.default_rng(seed))
        motor = str(demo.attributes["motor"])
        depth, _ = _motor_in_bore(scene.kb, motor, scene.world.pose_of(motor))
    return demo, depth


def path_depth(task: TaskSpec) -> float:
    """The depth of the demonstrated motor when the gripper opened, from the insert's path:
    the height of the motor's frame at the last demonstrated TCP pose (held by the
    design's grasp) above its inserted placement on the bore bottom, m. Released above the
    bottom, the motor then drops onto it: the release depth is reported, not checked."""
    from .kb import KnowledgeBase
    from .skill_support import decode_path

    kb = KnowledgeBase()
    kb.load(example_workcell())
    insert = next(s for s in task.steps if s.skill == "insert")
    relative, _ = decode_path(str(insert.params["demonstrated_path"]), "insert")
    design = kb.iri("vw:MotorDesign")
    grasp = kb.grasp_set(design)[0].pose
    motor = relative[-1] @ grasp.inverse()
    inserted = kb.placement(design, INSERT_PLACE)
    return float((inserted.inverse() @ motor).position[2])


def _motor_in_bore(
    kb: Any, motor: str, pose: Any, insert_place: str = INSERT_PLACE
) -> tuple[float, float]:
    """The motor's height above its inserted placement and its distance from the axis, m."""
    place = kb.iri(insert_place)
    design = kb.design_of(motor)
    inserted = kb.world_pose(place) @ kb.placement(design, place)
    local = inserted.inverse() @ pose
    x, y, z = local.position
    return float(z), float(np.hypot(x, y))


def pick_insert_task(demo: Any, *, source: str = "teaching simulator") -> TaskSpec:
    """equip_device and pick of a motor by hand before the insert parameterized from ``demo``.

    Raises:
        ParameterizationError: the demonstration does not parameterize as an insertion.
    """
    from .kb import KnowledgeBase
    from .parameterization import steps_from_demonstration

    kb = KnowledgeBase()
    kb.load(example_workcell())
    (insert,) = steps_from_demonstration(demo, kb, file=source, index=0)
    if insert.step.skill != "insert":
        from .skill import ParameterizationError

        raise ParameterizationError(
            f"{source}: the demonstration became a {insert.step.skill}, not an insert"
        )
    return TaskSpec(
        name="pick_insert",
        label="Pick and insert a motor (thesis 8.2.2)",
        comment="equip_device and pick added by hand, the insert from one demonstration.",
        workcell=str(example_workcell()),
        steps=(
            StepSpec("equip_device", {"tool": Ref(str(kb.iri("vw:gripper")))}, "Use the gripper"),
            StepSpec(
                "pick",
                {
                    "object": Ref(str(kb.iri("vw:MotorDesign"))),
                    "storage": Ref(str(kb.iri("vw:motor_storage"))),
                },
                "Take the next motor",
            ),
            StepSpec(insert.step.skill, insert.step.params, "Insert it", insert.step.origin),
        ),
    )


def run_pick_insert(
    task: TaskSpec,
    demonstrated_depth: float = 0.0,
    poses: Sequence[tuple[float, float, float] | None] | None = None,
    *,
    seed: int = 0,
    progress: Callable[[InsertResult], None] | None = None,
    world_change: Callable[[Any], None] | None = None,
    other_target: bool = True,
) -> PickInsertResult:
    """Run ``task`` with the fixture at each pose (``None``: where it was demonstrated)
    and, with ``other_target``, once more on another housing of the same design in a
    second fixture: the demonstrated insert's place set to :data:`OTHER_INSERT_PLACE` in
    the editor (which offers it as a valid place at that step), no new demonstration.

    ``demonstrated_depth``: where the demonstrated motor ended above the bore bottom, m
    (:func:`insert_demonstration`; 0: seated on the bottom).

    ``world_change`` is called with each session before its run, to make the simulated
    world differ from the KB (e.g. take the target housing away)."""
    chosen = list(poses) if poses is not None else [None, *NEW_FIXTURE_POSES]
    released = path_depth(task)
    results = []
    runs: list[tuple[TaskSpec, str, tuple[float, float, float] | None]] = [
        (task, INSERT_PLACE, pose) for pose in chosen
    ]
    if other_target:
        runs.append((retargeted_insert(task, OTHER_INSERT_PLACE), OTHER_INSERT_PLACE, None))
    with tempfile.TemporaryDirectory(prefix="fof-scenario-") as tmp:
        for number, (spec, place, pose) in enumerate(runs):
            path = Path(tmp) / f"pick_insert_{number}.yaml"
            path.write_text(task_to_yaml(spec), encoding="utf-8")
            world = Path(tmp) / f"world_{number}.ttl"
            result = _run_pose(
                path, world, pose, demonstrated_depth, released, seed, world_change, place
            )
            results.append(result)
            if progress is not None:
                progress(result)
    return PickInsertResult(task, tuple(results))


def retargeted_insert(task: TaskSpec, place: str) -> TaskSpec:
    """``task`` with its insert's place set to ``place`` through the editor, in the world
    with the second fixture (:data:`SECOND_FIXTURE`): the editor refuses a place that is
    not a free place for the held motor at that step.

    Raises:
        EditorError: ``place`` is no valid insertion place at the insert's step.
    """
    from .editor import TaskEditor
    from .kb import KnowledgeBase

    kb = KnowledgeBase()
    kb.load(example_workcell())
    kb.load(ontology_dir().joinpath(*SECOND_FIXTURE))
    step = next(i for i, s in enumerate(task.steps) if s.skill == "insert")
    with TaskEditor(kb, task) as editor:
        editor.set_param(step, "place", place)
        return editor.task


def _run_pose(
    task_path: Path,
    world_path: Path,
    pose: tuple[float, float, float] | None,
    demonstrated_depth: float,
    demonstrated_release: float,
    seed: int,
    world_change: Callable[[Any], None] | None = None,
    place: str = INSERT_PLACE,
) -> InsertResult:
    from .execution.session import open_session

    other = place != INSERT_PLACE
    name = f"{place} (another housing)" if other else _pose_name(pose)
    extra = [ontology_dir().joinpath(*SECOND_FIXTURE)] if other else []
    _moved_world(world_path, FIXTURE, pose, extra)
    with open_session(task_path, workcell=world_path, seed=seed) as session:
        if world_change is not None:
            world_change(session)
        at_release: list[Any] = []

        def watch(call: Any) -> None:
            if call.name == "motion_force_path" and call.label == "insert":
                held = session.robot.held_body()
                if held is not None:
                    at_release[:] = [session.world.artifact_of(held)]
                    at_release.append(session.world.pose_of(at_release[0]))

        session.executor.on_tick = watch
        report = session.run()
        if not report.success or not at_release:
            reason = str(report.reason) if not report.success else "nothing held while inserting"
            return InsertResult(
                name, None, demonstrated_release, None, demonstrated_depth, None, False, reason
            )
        motor = session.kb.qname(at_release[0])
        release, _ = _motor_in_bore(session.kb, motor, at_release[1], place)
        final, radial = _motor_in_bore(session.kb, motor, session.world.pose_of(motor), place)
    reason = ""
    if abs(final - demonstrated_depth) > DEPTH_TOLERANCE:
        reason = (
            f"ends {final * 1e3:.1f} mm above the bore bottom, the demonstrated motor "
            f"{demonstrated_depth * 1e3:.1f} mm: not inserted"
        )
    elif radial > BORE_RADIAL:
        reason = f"{radial * 1e3:.1f} mm off the bore axis"
    return InsertResult(
        name, release, demonstrated_release, final, demonstrated_depth, radial, not reason, reason
    )


PAPER = "vw:paper"

NEW_PAPER_POSES: tuple[tuple[float, float, float], ...] = (
    (0.06, 0.10, 0.0),
    (0.03, 0.13, 15.0),
    (0.08, 0.08, -10.0),
)
"""Paper poses the stamping was not demonstrated at: x, y (m, as the paper's transform)
and the turn about z (degrees); clear of the ink pad, the stamp holder and the fixture."""

SPOT_TOLERANCE = 0.005
"""Largest distance of the stamp's press from the demonstrated spot on the paper, m."""

FORCE_TOLERANCE = 0.25
"""Largest relative difference of the measured press force from the parameterized one."""


@dataclass(frozen=True)
class StampResult:
    """One run of the stamping task with the paper at one pose.

    Attributes:
        pose: paper x, y (m) and turn (degrees); ``demonstrated`` where it was demonstrated.
        spot_error: distance of the press on the paper from the demonstrated spot, m.
        force, demonstrated_force: the paper press's largest measured force and the
            parameterized one, N.
    """

    pose: str
    spot_error: float | None
    force: float | None
    demonstrated_force: float
    success: bool
    reason: str = ""


@dataclass(frozen=True)
class StampingResult:
    """The task built from the demonstration and the result per paper pose."""

    task: TaskSpec
    results: tuple[StampResult, ...]

    @property
    def successes(self) -> int:
        return sum(r.success for r in self.results)

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": "stamping",
            "successes": self.successes,
            "runs": len(self.results),
            "task": task_to_yaml(self.task),
            "results": [asdict(r) for r in self.results],
        }


def stamping_demonstration(seed: int = 0) -> Any:
    """One whole stamping task from the teaching simulator (thesis 5.4.2)."""
    from .demo.teaching.scene import make_scene
    from .demo.teaching.tasks import task_demonstration

    with make_scene() as scene:
        return task_demonstration(
            scene, "stamping", np.random.default_rng(seed), variation="nominal"
        )


def stamping_task(demo: Any, *, source: str = "teaching simulator") -> TaskSpec:
    """The recognized and parameterized stamping between two steps added by hand.

    Raises:
        ParameterizationError: a recognized skill that does not parameterize, or a
            sequence without a press on the paper.
    """
    from .kb import KnowledgeBase
    from .parameterization import steps_from_sequence
    from .skill import ParameterizationError

    kb = KnowledgeBase()
    kb.load(example_workcell())
    learnt = [p.step for p in steps_from_sequence(demo, kb, file=source, index=0)]
    paper = str(kb.iri(PAPER))
    if not any(s.skill == "press" and s.params.get("target") == paper for s in learnt):
        raise ParameterizationError(
            f"{source}: the recognized sequence ({', '.join(s.skill for s in learnt)}) has "
            f"no press on {PAPER}"
        )
    return TaskSpec(
        name="stamping_demonstrated",
        label="Stamping, demonstrated once",
        comment="Recognized and parameterized from one demonstration; equip and move by hand.",
        workcell=str(example_workcell()),
        steps=(
            StepSpec("equip_device", {"tool": Ref(str(kb.iri("vw:gripper")))}, "Use the gripper"),
            *learnt,
            StepSpec(
                "move",
                {"target": Ref(str(kb.iri("vw:table"))), "height_offset": 0.45},
                "Move away",
            ),
        ),
    )


def run_stamping(
    task: TaskSpec,
    poses: Sequence[tuple[float, float, float] | None] | None = None,
    *,
    seed: int = 0,
    progress: Callable[[StampResult], None] | None = None,
    world_change: Callable[[Any], None] | None = None,
) -> StampingResult:
    """Run ``task`` with the paper at each pose (``None``: where it was demonstrated);
    ``world_change`` as in :func:`run_pick_insert`."""
    chosen = list(poses) if poses is not None else [None, *NEW_PAPER_POSES]
    paper_step = max(
        i
        for i, s in enumerate(task.steps)
        if s.skill == "press" and s.params["target"].endswith("#paper")
    )
    results = []
    with tempfile.TemporaryDirectory(prefix="fof-scenario-") as tmp:
        path = Path(tmp) / "stamping.yaml"
        path.write_text(task_to_yaml(task), encoding="utf-8")
        for number, pose in enumerate(chosen):
            world = Path(tmp) / f"world_{number}.ttl"
            result = _run_stamp(path, world, task, paper_step, pose, seed, world_change)
            results.append(result)
            if progress is not None:
                progress(result)
    return StampingResult(task, tuple(results))


def _moved_world(
    path: Path,
    entity: str,
    pose: tuple[float, float, float] | None,
    extra: Sequence[Path] = (),
) -> None:
    """The example workcell (and ``extra`` files) with ``entity`` at ``pose`` (x, y,
    turn°) on its parent, saved to ``path``."""
    from .geometry import Pose
    from .kb import KnowledgeBase

    kb = KnowledgeBase()
    kb.load(example_workcell())
    for file in extra:
        kb.load(file)
    if pose is not None:
        x, y, turn = pose
        parent, old = kb.local_pose(entity)
        half = np.radians(turn) / 2.0
        quaternion = [0.0, 0.0, np.sin(half), np.cos(half)]
        kb.set_pose(entity, parent, Pose.from_xyz_quat([x, y, old.position[2]], quaternion))
    kb.save(path)


def _pose_name(pose: tuple[float, float, float] | None) -> str:
    if pose is None:
        return "demonstrated"
    return f"x={pose[0]:+.2f} y={pose[1]:+.2f} turn={pose[2]:+.0f}°"


def _run_stamp(
    task_path: Path,
    world_path: Path,
    task: TaskSpec,
    paper_step: int,
    pose: tuple[float, float, float] | None,
    seed: int,
    world_change: Callable[[Any], None] | None,
) -> StampResult:
    from .execution.session import open_session

    name = _pose_name(pose)
    press = task.steps[paper_step].params
    wanted = float(press["force"])
    _moved_world(world_path, PAPER, pose)
    with open_session(task_path, workcell=world_path, seed=seed) as session:
        if world_change is not None:
            world_change(session)
        pressed: list[Any] = []

        def watch(call: Any) -> None:
            if call.name == "motion_force_path" and session.executor.current_step == paper_step:
                pressed[:] = [session.robot.tcp_pose()]

        session.executor.on_tick = watch
        report = session.run()
        if not report.success or not pressed:
            reason = str(report.reason) if not report.success else "the paper was not pressed"
            return StampResult(name, None, None, wanted, False, reason)
        paper = session.world.pose_of(PAPER)  # where the paper really is
        local = (paper.inverse() @ pressed[0]).position
        spot = float(
            np.hypot(local[0] - float(press["offset_x"]), local[1] - float(press["offset_y"]))
        )
        force = float(report.steps[paper_step].outputs["max_force"])
    reason = ""
    if spot > SPOT_TOLERANCE:
        reason = f"pressed {spot * 1e3:.1f} mm from the demonstrated spot on the paper"
    elif abs(force - wanted) > FORCE_TOLERANCE * wanted:
        reason = f"pressed with {force:.1f} N, demonstrated {wanted:.1f} N"
    return StampResult(name, spot, force, wanted, not reason, reason)


SCENARIOS = ("touch_pick", "pick_insert", "stamping")
"""The scenarios ``fof scenario`` runs."""

__all__ = [
    "NEW_FIXTURE_POSES",
    "NEW_PAPER_POSES",
    "SCENARIOS",
    "InsertResult",
    "PatternResult",
    "PickInsertResult",
    "ScenarioError",
    "StampResult",
    "StampingResult",
    "TouchPickResult",
    "check_pattern",
    "fill_patterns",
    "insert_demonstration",
    "path_depth",
    "pick_insert_task",
    "retargeted_insert",
    "run_pick_insert",
    "run_stamping",
    "run_touch_pick",
    "stamping_demonstration",
    "stamping_task",
    "touch_demonstration",
    "touch_pick_task",
]
