"""The executor: runs a task's skill instances from the KB on a robot (thesis 8.1.3).

Each skill instance is a transaction on the world state: it is expanded into primitives
with the KB as it is when the skill starts (θ_p = f_p(θ)), the primitives are ticked on
the robot until they succeed or fail, and only when all of them succeeded are the skill's
effects written to the KB. On failure the KB is rolled back to its state before the
skill, and the run stops, naming the skill, the primitive and the reason.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..constants import SAMPLE_RATE
from ..kb import IRI, KBError, KnowledgeBase
from ..planning import MotionServices
from ..primitive import Primitive, PrimitiveCall, PrimitiveRegistry, Status
from ..robot import RobotInterface
from ..skill import Skill, SkillPlan
from ..tasks import OutputRef


@dataclass
class PrimitiveRecord:
    """Outcome of one primitive."""

    name: str
    label: str
    outcome: str
    start_time: float
    end_time: float
    reason: str | None = None


@dataclass
class StepRecord:
    """Outcome of one skill instance."""

    index: int
    step: str
    skill: str
    label: str | None
    outcome: str
    start_time: float
    end_time: float
    reason: str | None = None
    failed_primitive: str | None = None
    outputs: dict[str, str] = field(default_factory=dict)
    primitives: list[PrimitiveRecord] = field(default_factory=list)


@dataclass
class ExecutionReport:
    """The execution trace of a task run (also written to the KB and as JSON)."""

    task: str
    outcome: str
    start_time: float
    end_time: float
    wall_time: float
    steps: list[StepRecord]
    reason: str | None = None
    next_step: int | None = None

    @property
    def success(self) -> bool:
        """True when every skill succeeded."""
        return self.outcome == "success"

    @property
    def real_time_factor(self) -> float:
        """Robot time per wall-clock time (> 1: faster than real time)."""
        return (self.end_time - self.start_time) / max(self.wall_time, 1e-9)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        data = asdict(self)
        data["real_time_factor"] = self.real_time_factor
        return data


class Executor:
    """Run tasks of skill instances from the KB on a robot.

    Args:
        kb: the knowledge base holding the task and the world.
        robot: the robot backend.
        motion: the motion services handed to primitives (robot model, collision scene,
            planner).
        primitives: the primitive library (default: discovered).
        on_step: called with each finished :class:`StepRecord` (progress display).
        on_tick: called after every control period with the running primitive's call
            (monitoring, e.g. contact checks in tests).
        on_primitive: called with each finished primitive's record and the primitive
            itself (its outputs, e.g. the log of ``execute_solutions`` for plots).
    """

    def __init__(
        self,
        kb: KnowledgeBase,
        robot: RobotInterface,
        motion: MotionServices,
        *,
        primitives: PrimitiveRegistry | None = None,
        on_step: Callable[[StepRecord], None] | None = None,
        on_tick: Callable[[PrimitiveCall], None] | None = None,
        on_primitive: Callable[[PrimitiveRecord, Primitive], None] | None = None,
    ) -> None:
        self.kb = kb
        self.robot = robot
        self.motion = motion
        self.primitives = primitives or PrimitiveRegistry.discover()
        self._skills: dict[str, Skill[Any]] = {}
        self.on_step = on_step
        self.on_tick = on_tick
        self.on_primitive = on_primitive
        self.samples: list[np.ndarray] = []
        self.sample_labels: list[str] = []
        self.sample_steps: list[int] = []
        self._current_skill = "move"
        self._current_step = -1
        self._stop_requested = False
        self._ticks = 0
        self._ticks_per_sample = max(1, round(1.0 / (SAMPLE_RATE * robot.dt)))
        self._robot_iri = kb.robot()
        self._tool_iri = kb.equipped_tool(self._robot_iri)

    # ----------------------------------------------------------------- control

    @property
    def current_step(self) -> int:
        """Index of the task step running now (-1 before the first one)."""
        return self._current_step

    def request_stop(self) -> None:
        """Stop after the current skill (resume with ``run(task, start_step=next_step)``)."""
        self._stop_requested = True

    pause = request_stop

    def run(self, task: str | IRI, *, start_step: int = 0) -> ExecutionReport:
        """Run the task's steps from ``start_step`` on; stop at the first failure."""
        self._stop_requested = False
        task_iri = self.kb.iri(task)
        steps = self.kb.task_steps(task_iri)
        start_time, wall = self.robot.state().time, time.perf_counter()
        records: list[StepRecord] = []
        outcome, reason, next_step = "success", None, None
        for step in steps:
            if step.index < start_step:
                continue
            if self._stop_requested:
                outcome, next_step = "stopped", step.index
                reason = f"stopped before step {step.index}"
                break
            record = self.run_step(
                step.iri, step.index, step.skill, step.label, steps=[s.iri for s in steps]
            )
            records.append(record)
            if self.on_step is not None:
                self.on_step(record)
            if record.outcome != "success":
                outcome, next_step = "failure", step.index
                reason = f"step {step.index} ({record.skill}): {record.reason}"
                break
        report = ExecutionReport(
            task=str(task_iri),
            outcome=outcome,
            start_time=start_time,
            end_time=self.robot.state().time,
            wall_time=time.perf_counter() - wall,
            steps=records,
            reason=reason,
            next_step=next_step,
        )
        self.kb.record_execution(task_iri, report.to_dict())
        return report

    # ----------------------------------------------------------------- one skill

    def run_step(
        self,
        step: IRI,
        index: int,
        skill_name: str,
        label: str | None,
        *,
        steps: list[IRI] | None = None,
    ) -> StepRecord:
        """Run one skill instance as a transaction on the KB.

        ``steps`` are the task's skill instances in order; parameters wired to an earlier
        step's output (:class:`~fof_framework.tasks.OutputRef`) are read from the outputs
        the KB recorded for that step.
        """
        transaction = self.kb.begin()
        self._current_skill = skill_name
        self._current_step = index
        start = self.robot.state().time
        record = StepRecord(index, str(step), skill_name, label, "success", start, start)
        try:
            skill = self.skill(skill_name)
            params = self._resolve(self.kb.skill_parameters(step), steps or [])
            plan = skill.expand(params, self.kb)
            if not isinstance(plan, SkillPlan):
                raise KBError(
                    f"skill {skill_name!r} returned {type(plan).__name__} from expand(); "
                    "the contract is a SkillPlan"
                )
        except (KBError, KeyError, ValueError) as exc:
            return self._failed(record, transaction, f"cannot expand: {_message(exc)}")
        outputs: dict[str, dict[str, Any]] = {}
        for call in plan.calls:
            primitive_record, primitive = self.run_primitive(call)
            record.primitives.append(primitive_record)
            if primitive_record.outcome != "success":
                record.failed_primitive = f"{call.name} ({call.label or call.name})"
                return self._failed(record, transaction, primitive_record.reason or "failed")
            outputs[call.label or call.name] = primitive.outputs
        try:
            produced = skill.effects(plan, self.kb, outputs)
            declared = {o.name for o in skill.declaration.outputs}
            undeclared = sorted(set(produced) - declared)
            if undeclared:
                raise KBError(
                    f"skill {skill_name!r} produced undeclared output(s) {undeclared}; "
                    f"declared: {sorted(declared) or 'none'}"
                )
            self.sync_tool_pose()
            self.motion.refresh(self.kb)
        except KBError as exc:
            return self._failed(record, transaction, f"effects: {_message(exc)}")
        self.kb.set_skill_outputs(step, produced)
        record.outputs = {
            k: self.kb.qname(v) if isinstance(v, IRI) else str(v) for k, v in produced.items()
        }
        record.end_time = self.robot.state().time
        self.kb.commit(transaction)
        return record

    def skill(self, name: str) -> Skill[Any]:
        """The (stateless) skill implementing ``name``, one instance per executor."""
        if name not in self._skills:
            self._skills[name] = self.kb.skill_registry.skill_class(name)()
        return self._skills[name]

    def _resolve(self, params: dict[str, Any], steps: list[IRI]) -> dict[str, Any]:
        resolved = dict(params)
        for name, value in params.items():
            if not isinstance(value, OutputRef):
                continue
            if not 0 <= value.step < len(steps):
                raise KBError(
                    f"parameter {name!r} refers to step {value.step}, which the task lacks"
                )
            produced = self.kb.skill_outputs(steps[value.step])
            if value.output not in produced:
                raise KBError(
                    f"parameter {name!r} takes output {value.output!r} of step {value.step}, "
                    "which has not produced it (has that step run successfully?)"
                )
            resolved[name] = produced[value.output]
        return resolved

    def _failed(self, record: StepRecord, transaction: Any, reason: str) -> StepRecord:
        self.kb.rollback(transaction)
        self.motion.refresh(self.kb)
        record.outcome, record.reason = "failure", reason
        record.end_time = self.robot.state().time
        return record

    def run_primitive(self, call: PrimitiveCall) -> tuple[PrimitiveRecord, Primitive]:
        """Instantiate and tick one primitive until it succeeds, fails or times out."""
        start = self.robot.state().time
        label = call.label or call.name
        try:
            primitive = self.primitives.get(call.name)(**call.params)
            primitive.setup(self.robot, self.kb, self.motion)
            primitive.initialise()
        except (KeyError, TypeError, ValueError, KBError) as exc:
            record = PrimitiveRecord(call.name, label, "failure", start, start, _message(exc))
            return record, Primitive()
        status = Status.RUNNING
        elapsed = 0.0
        while status is Status.RUNNING:
            status = primitive.update()
            self.robot.step()
            self._record_sample()
            if self.on_tick is not None:
                self.on_tick(call)
            elapsed += self.robot.dt
            if status is Status.RUNNING and elapsed > primitive.timeout:
                status = primitive.fail(f"timed out after {primitive.timeout:.1f} s")
        primitive.terminate(status)
        outcome = "success" if status is Status.SUCCESS else "failure"
        record = PrimitiveRecord(
            call.name, label, outcome, start, self.robot.state().time, primitive.failure_reason
        )
        if self.on_primitive is not None:
            self.on_primitive(record, primitive)
        return record, primitive

    def _record_sample(self) -> None:
        self._ticks += 1
        if self._ticks % self._ticks_per_sample == 0:
            self.samples.append(self.robot.state().sample())
            self.sample_labels.append(self._current_skill)
            self.sample_steps.append(self._current_step)

    def sync_tool_pose(self) -> None:
        """Write the tool's current pose (flange relative to the robot base) into the KB."""
        flange = self.robot.state().flange_pose
        base = self.kb.world_pose(self._robot_iri)
        self.kb.set_pose(self._tool_iri, self._robot_iri, base.inverse() @ flange)


def _message(exc: BaseException) -> str:
    return exc.args[0] if isinstance(exc, KeyError) and exc.args else str(exc)
