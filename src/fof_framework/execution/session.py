"""One simulated run of a task file: KB + pybullet world + robot + planner + executor."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..constants import EXECUTION_TIME_STEP
from ..kb import InvalidWorldError, KnowledgeBase
from ..kb.taskfiles import load_task, world_for_task
from ..planning import MotionServices
from ..primitive import Primitive
from .executor import ExecutionReport, Executor, PrimitiveRecord, StepRecord


@dataclass
class Session:
    """Everything a run needs, built from a task file and its workcell."""

    kb: KnowledgeBase
    task: Any
    world: Any
    robot: Any
    motion: MotionServices
    executor: Executor

    def run(self) -> ExecutionReport:
        """Run the task from its first step."""
        return self.executor.run(self.task)

    def close(self) -> None:
        """Disconnect the simulation."""
        self.world.close()

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_session(
    task_file: str | Path,
    *,
    kb_files: Iterable[str | Path] = (),
    workcell: str | Path | None = None,
    gui: bool = False,
    seed: int = 0,
    time_step: float = EXECUTION_TIME_STEP,
    on_step: Callable[[StepRecord], None] | None = None,
    validate: bool = True,
    prepare: Callable[[KnowledgeBase], None] | None = None,
    on_primitive: Callable[[PrimitiveRecord, Primitive], None] | None = None,
) -> Session:
    """Load a task file (YAML or TTL) with its workcell and extra KB files; build the sim.

    Args:
        kb_files: extra RDF files loaded into the world (e.g. more artifacts).
        workcell: the world to run in instead of the task's ``workcell`` (e.g. a KB saved
            by ``fof run --save-kb``; the task it holds is reused, the run is a new
            execution of it).
        prepare: called with the KB once the world is loaded, before the task is added
            and anything is built (an experiment's changes to the world).
        on_primitive: passed to the :class:`~.executor.Executor` (each finished
            primitive with its outputs).
        validate: check the world and the task against the SHACL shapes before anything
            is built (a run in a world that violates them would move the robot through
            a model that is wrong, e.g. two artifacts on one place).

    Raises:
        TaskFileError, KBParseError, SkillError: bad task or world files.
        InvalidWorldError: the world with the task violates the shapes.
    """
    spec = load_task(task_file)
    if workcell is None:
        kb = world_for_task(spec, task_file)
    else:
        kb = KnowledgeBase()
        kb.load(workcell)
    for path in kb_files:
        kb.load(path)
    if prepare is not None:  # e.g. an experiment's arrangement of the world
        prepare(kb)
    task = kb.add_task(spec, check_world=True)
    if validate:
        report = kb.validate()
        if not report.conforms:
            raise InvalidWorldError(f"the world of {task_file} with its task", report.lines())
    from ..sim import PybulletRobot, SimWorld  # only now: a refused run loads no simulator

    world = SimWorld(kb, gui=gui, time_step=time_step)
    try:
        options = kb.robot_options()
        robot = PybulletRobot(
            world,
            dt=time_step,
            payload_sensed=not options["payload_compensated"],
            payload_compensated=options["payload_compensated"],
            couple_fingers=options["couple_fingers"],
        )
        robot.reset()
        motion = MotionServices.for_kb(kb, seed=seed)
        executor = Executor(kb, robot, motion, on_step=on_step, on_primitive=on_primitive)
        executor.sync_tool_pose()
    except Exception:
        world.close()
        raise
    return Session(kb, task, world, robot, motion, executor)
