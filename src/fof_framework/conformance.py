"""Conformance checks of skills and primitives against their contracts.

Like scikit-learn's ``check_estimator``, these run a library class through its contract
instead of only looking at it:

* :func:`check_primitive_class` — a static look at a primitive class (name, docstring,
  ``reads``/``writes``, keyword parameters with annotations, timeout);
* :func:`check_skill_class` — a static look at a skill class (declaration, method
  signatures, no state set in ``__init__``);
* :func:`check_skill` — construct the skill, find parameters with which it expands on a
  workcell (the shipped example by default), check that ``expand`` returns a
  :class:`~fof_framework.skill.SkillPlan` of registered, constructible primitives and
  changes neither the KB nor the skill, tick every primitive of the plan through its
  lifecycle on a :class:`KinematicRobot`, and, when they all succeed, apply the effects
  inside a transaction and check the outputs against the declaration.

``fof skills --check`` runs :func:`check_library` over the discovered libraries; the test
suite runs it over the shipped ones.
"""

from __future__ import annotations

import contextlib
import inspect
import itertools
from collections.abc import Callable, Generator, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .constants import HOLDING, NO_OBJECT
from .geometry import Pose
from .kb import IRI, KBError, KnowledgeBase, SkillError
from .planning import MotionServices, UnreachableError
from .planning.model import Q_HOME
from .plugins import is_snake_case
from .primitive import Primitive, PrimitiveCall, PrimitiveRegistry, Status
from .robot import RobotInterface, RobotState
from .skill import (
    LITERAL_TYPES,
    ParameterSpec,
    Skill,
    SkillPlan,
    SkillRegistry,
)

CONTACT_STIFFNESS = 2000.0
"""Stiffness of the kinematic robot's contacts, N/m: force per metre of penetration."""

MIN_CONTACT_FORCE = 1.0
"""Force the kinematic robot reads at the first touch of a surface, N."""

GRASP_RADIUS = 0.03
"""A closing gripper holds an object when a graspable one is this close to the TCP, m."""

HELD_OPENING = 0.3
"""Normalised opening at which the kinematic fingers stop on a held object."""

TRIAL_VALUES: dict[str, tuple[Any, ...]] = {
    "float": (0.2, 0.05),
    "int": (1,),
    "str": ("",),
    "bool": (False, True),
}
"""Values tried for required literal parameters (they have no default)."""

MAX_CANDIDATES_PER_PARAMETER = 6
"""At most this many KB individuals are tried for one class-typed parameter."""

MAX_EXPANSIONS = 300
"""At most this many parameter combinations are tried per skill and world state."""

MAX_RUNS = 6
"""At most this many fitting expansions are ticked per skill, looking for one whose
primitives all succeed on the kinematic robot (so that the effects are checked too)."""


# --------------------------------------------------------------------- the fake robot


class KinematicRobot(RobotInterface):
    """An ideal, kinematic Panda: no physics, for conformance checks and fast tests.

    Joint commands are reached within one control period. A Cartesian impedance set point
    (thesis Eq. 7.1) is reached through one IK solve per period (it stays where it is
    when the set point is out of reach). Contacts come from the KB's collision scene
    (coal): while the robot or its held object penetrates a world object, the wrist reads
    :data:`CONTACT_STIFFNESS` × depth (at least :data:`MIN_CONTACT_FORCE`) along the last
    TCP motion; with a wrench overlay in contact the environment pushes back with exactly
    the desired wrench (ideal force control). A closing gripper stops on an object when a
    graspable scene object is within :data:`GRASP_RADIUS` of the TCP.

    Args:
        motion: the workcell's motion services; their scene is read anew every tick, so
            the executor's refresh after a skill is seen.
        graspable: names of the scene objects the fingers can close on (see
            :func:`graspable_objects`); the table under the hand is not one of them.
        dt: control period, s.
        q: initial joint positions (default: the planner's home configuration).
    """

    def __init__(
        self,
        motion: MotionServices,
        *,
        graspable: Sequence[str] = (),
        dt: float = 0.02,
        q: ArrayLike | None = None,
    ) -> None:
        self.motion = motion
        self.graspable = frozenset(graspable)
        self.dt = float(dt)
        self._q = np.array(Q_HOME if q is None else q, dtype=float)
        self._dq = np.zeros_like(self._q)
        self._time = 0.0
        self._width = 1.0
        self._grasp = NO_OBJECT
        self._desired: NDArray | None = None
        self._last_tcp = motion.model.tcp(self._q).position

    def state(self) -> RobotState:
        model = self.motion.model
        return RobotState(
            time=self._time,
            joint_positions=self._q.copy(),
            joint_velocities=self._dq.copy(),
            tcp_pose=model.tcp(self._q),
            flange_pose=model.fk(self._q),
            wrench=self._wrench(),
            gripper_width=self._width,
            grasp_status=self._grasp,
        )

    def step(self, periods: int = 1) -> None:
        self._time += periods * self.dt

    def joint_limits(self) -> tuple[NDArray, NDArray]:
        return self.motion.model.joint_limits()

    def _move_to(self, q: NDArray) -> None:
        lower, upper = self.motion.model.joint_limits()
        q = np.clip(np.asarray(q, dtype=float), lower, upper)
        self._last_tcp = self.motion.model.tcp(self._q).position
        self._dq = (q - self._q) / self.dt
        self._q = q

    def command_joint_positions(self, q: NDArray) -> None:
        self._desired = None
        self._move_to(q)

    def command_impedance(
        self,
        target: Pose,
        wrench: NDArray | None = None,
        stiffness: NDArray | None = None,
        damping: NDArray | None = None,
    ) -> None:
        self._desired = None if wrench is None else np.asarray(wrench, dtype=float)
        try:
            q = self.motion.model.ik(target, self._q, restarts=0, name="impedance set point")
        except UnreachableError:
            return
        self._move_to(q)

    def command_gripper(self, width: float, speed: float = 0.1, force: float = 20.0) -> None:
        width = float(np.clip(width, 0.0, 1.0))
        if width >= self._width:
            self._width, self._grasp = width, NO_OBJECT
            return
        tcp = self.motion.model.tcp(self._q).position
        if self.graspable & set(self.motion.scene.objects_near(tcp, GRASP_RADIUS)):
            self._width, self._grasp = max(width, HELD_OPENING), HOLDING
        else:
            self._width, self._grasp = width, NO_OBJECT

    def _wrench(self) -> NDArray:
        scene = self.motion.scene
        if scene.is_valid(self._q, margin=0.0):
            return np.zeros(6)
        if self._desired is not None and np.linalg.norm(self._desired[:3]) > 0.0:
            return self._desired.copy()
        depth = max(0.0, -scene.distance(self._q))
        motion = self.motion.model.tcp(self._q).position - self._last_tcp
        norm = float(np.linalg.norm(motion))
        direction = motion / norm if norm > 1e-9 else np.array([0.0, 0.0, -1.0])
        wrench = np.zeros(6)
        wrench[:3] = max(MIN_CONTACT_FORCE, CONTACT_STIFFNESS * depth) * direction
        return wrench


def graspable_objects(kb: KnowledgeBase) -> list[str]:
    """Scene names of what a gripper can close on: artifacts whose design has a grasp set,
    and mechanism handles (``"<mechanism>/handle"``)."""
    names = []
    for artifact in kb.artifacts():
        design = kb.design_of(artifact)
        if design is not None and kb.grasp_set(design):
            names.append(kb.qname(artifact))
        if kb.is_instance(artifact, "fof:RevoluteMechanism"):
            names.append(f"{kb.qname(artifact)}/handle")
    return names


# --------------------------------------------------------------------- static checks


def check_primitive_class(cls: type[Primitive]) -> list[str]:
    """Problems with a primitive class's conformance to the uniform interface (empty = ok).

    A snake_case ``name``, a docstring, declared ``reads`` and ``writes``, an overridden
    :meth:`~fof_framework.primitive.Primitive.update`, an ``__init__`` whose parameters
    are keyword parameters with type annotations (θ_p as data), a positive timeout.
    """
    problems = []
    if not is_snake_case(getattr(cls, "name", None)):
        problems.append("needs a snake_case class attribute 'name'")
    if not (cls.__doc__ or "").strip():
        problems.append("needs a docstring (what it does, its parameters)")
    for attribute in ("reads", "writes"):
        value = getattr(cls, attribute, ())
        if not isinstance(value, tuple) or not value or not all(isinstance(v, str) for v in value):
            problems.append(f"must declare '{attribute}' as a non-empty tuple of strings")
    if cls.update is Primitive.update:
        problems.append("must override update()")
    for parameter in list(inspect.signature(cls.__init__).parameters.values())[1:]:
        if parameter.kind in (parameter.VAR_POSITIONAL, parameter.POSITIONAL_ONLY):
            problems.append(f"__init__ parameter {parameter.name!r} must be passable by keyword")
        elif (
            parameter.kind is not parameter.VAR_KEYWORD and parameter.annotation is parameter.empty
        ):
            problems.append(f"__init__ parameter {parameter.name!r} needs a type annotation")
    if not isinstance(getattr(cls, "timeout", None), int | float) or cls.timeout <= 0:
        problems.append("timeout must be a positive number of seconds")
    return problems


_SIGNATURES = {
    "expand": ("params", "kb"),
    "effects": ("plan", "kb", "outputs"),
    "parameterize": ("segment", "kb"),
}


def check_skill_class(cls: type[Skill[Any]]) -> list[str]:
    """Problems with a skill class's shape (empty = ok): declaration and method signatures."""
    from .skill import SkillDeclaration

    problems = []
    if not isinstance(getattr(cls, "declaration", None), SkillDeclaration):
        problems.append("needs a SkillDeclaration class attribute 'declaration'")
    if not (cls.__doc__ or "").strip():
        problems.append("needs a docstring")
    if getattr(cls, "__abstractmethods__", None):
        missing = ", ".join(sorted(cls.__abstractmethods__))
        problems.append(f"is abstract: implement {missing}")
    for method, expected in _SIGNATURES.items():
        names = tuple(inspect.signature(getattr(cls, method)).parameters)[1:]
        if names != expected:
            problems.append(
                f"{method}() must take ({', '.join(expected)}), takes ({', '.join(names)})"
            )
    try:
        init = list(inspect.signature(cls).parameters.values())
    except (TypeError, ValueError):
        init = []
    if any(p.default is p.empty for p in init):
        problems.append("must be constructible without arguments (skills are stateless)")
    return problems


# --------------------------------------------------------------------- dynamic checks


@dataclass
class CheckReport:
    """Outcome of checking one skill.

    Attributes:
        name: the skill.
        problems: contract violations (empty: the skill conforms).
        notes: what the check did: the parameters it expanded with, each primitive's
            outcome on the kinematic robot, whether the effects ran.
        params: the parameters of the expansion that was ticked (``None``: none fitted).
        primitives: the primitive names of that plan, in order.
        ticked: ``(call label, primitive name, "success" | "failure")`` of every primitive
            that ran through its lifecycle.
        effects_checked: whether every primitive succeeded and the effects were checked.
    """

    name: str
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    params: dict[str, Any] | None = None
    primitives: list[str] = field(default_factory=list)
    ticked: list[tuple[str, str, str]] = field(default_factory=list)
    effects_checked: bool = False

    @property
    def ok(self) -> bool:
        """True when no problem was found."""
        return not self.problems


def _same(a: Any, b: Any) -> bool:
    """Deep equality of plan values (numpy arrays, poses, mappings, sequences)."""
    if isinstance(a, Pose) and isinstance(b, Pose):
        return a.is_close(b, atol=0.0)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if hasattr(a, "__dataclass_fields__") and type(a) is type(b):
        return all(_same(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__)
    return bool(a == b)


def _candidates(kb: KnowledgeBase, spec: ParameterSpec) -> list[Any]:
    if spec.is_literal:
        return [spec.default] if spec.default is not None else list(TRIAL_VALUES[spec.type])
    # Things of the workcell before the frames that only anchor it (the world, a table
    # the robot stands on is still an artifact): a skill is rarely meant for fof:world.
    individuals = kb.instances_of(spec.type)
    individuals.sort(key=lambda iri: (not kb.is_instance(iri, "fof:Artifact"), str(iri)))
    return individuals[:MAX_CANDIDATES_PER_PARAMETER]


def _parameter_sets(kb: KnowledgeBase, skill: Skill[Any]) -> Iterator[dict[str, Any]]:
    """Parameter combinations to try: the required ones, then one optional IRI at a time."""
    declaration = skill.declaration
    defaults = kb.parameter_defaults(declaration.name)
    for example in skill.examples(kb):
        yield {**defaults, **example}
    required = [p for p in declaration.parameters if p.required]
    optional = [p for p in declaration.parameters if not p.required and not p.is_literal]
    choices = [_candidates(kb, p) for p in required]
    for extra in [None, *optional]:
        extra_choices = [[None]] if extra is None else [_candidates(kb, extra)]
        for values in itertools.product(*choices, *extra_choices):
            params = dict(defaults)
            params.update({p.name: v for p, v in zip(required, values, strict=False)})
            if extra is not None:
                params[extra.name] = values[-1]
            yield params


def _world_states(kb: KnowledgeBase) -> Generator[str, None, None]:
    """Put the KB in each world state the search tries (inside a transaction); yield a name.

    The workcell as loaded, then the gripper holding each artifact that has a grasp.
    """
    yield "the workcell as loaded"
    tool = kb.equipped_tool()
    if kb.held_artifact(tool) is not None:
        return
    for artifact in kb.artifacts():
        design = kb.design_of(artifact)
        if design is None or not kb.grasp_set(design):
            continue
        token = kb.begin()
        try:
            kb.attach_to_gripper(artifact, tool, kb.grasp_set(design)[0].pose)
        except KBError:
            kb.rollback(token)
            continue
        try:
            yield f"the gripper holding {kb.qname(artifact)}"
        finally:  # also when the caller stops early: the KB is left as it was
            kb.rollback(token)


def _expansions(
    skill: Skill[Any], kb: KnowledgeBase, report: CheckReport
) -> Iterator[tuple[dict[str, Any], SkillPlan]]:
    """Parameters with which the skill expands in the current world, and the plans."""
    for count, params in enumerate(_parameter_sets(kb, skill)):
        if count >= MAX_EXPANSIONS:
            return
        try:
            plan = skill.expand(dict(params), kb)
        except (SkillError, KBError):
            continue  # the world does not fit these parameters: try the next ones
        except Exception as exc:  # a contract violation: must raise SkillError
            report.problems.append(
                f"expand({_show(kb, params)}) raised {type(exc).__name__}: {exc} "
                "(expected a SkillPlan or a SkillError naming what does not fit)"
            )
            return
        yield params, plan


def _show(kb: KnowledgeBase, params: Mapping[str, Any]) -> str:
    return ", ".join(
        f"{k}={kb.qname(v) if isinstance(v, IRI) else v!r}" for k, v in sorted(params.items())
    )


def _check_plan(
    params: dict[str, Any],
    plan: Any,
    kb: KnowledgeBase,
    primitives: PrimitiveRegistry,
    report: CheckReport,
) -> bool:
    if not isinstance(plan, SkillPlan):
        report.problems.append(f"expand() returned {type(plan).__name__}, not a SkillPlan")
        return False
    if not _same(dict(plan.params), params):
        report.problems.append("the plan's params are not the parameters expand() was given")
    for call in plan.calls:
        if not isinstance(call, PrimitiveCall):
            report.problems.append(f"the plan holds {type(call).__name__}, not a PrimitiveCall")
            return False
        if call.name not in primitives:
            report.problems.append(f"the plan calls unknown primitive {call.name!r}")
            return False
        try:
            primitives.get(call.name)(**call.params)
        except Exception as exc:
            report.problems.append(
                f"primitive {call.name!r} ({call.label}) cannot be built from the plan's "
                f"parameters: {type(exc).__name__}: {exc}"
            )
            return False
    return True


def _tick(
    call: PrimitiveCall,
    primitives: PrimitiveRegistry,
    robot: KinematicRobot,
    kb: KnowledgeBase,
    motion: MotionServices,
    report: CheckReport,
) -> Primitive | None:
    """Run one primitive through setup → initialise → update… → terminate."""
    primitive = primitives.get(call.name)(**call.params)
    primitive.setup(robot, kb, motion)
    primitive.initialise()
    status, elapsed = Status.RUNNING, 0.0
    while status is Status.RUNNING:
        status = primitive.update()
        if not isinstance(status, Status):
            report.problems.append(f"{call.name}.update() returned {status!r}, not a Status")
            return None
        robot.step()
        elapsed += robot.dt
        if status is Status.RUNNING and elapsed > primitive.timeout:
            status = primitive.fail(f"timed out after {primitive.timeout:.1f} s")
    primitive.terminate(status)
    report.ticked.append((call.label or call.name, call.name, status.value))
    if not isinstance(primitive.outputs, dict):
        report.problems.append(f"{call.name}: outputs must be a dict")
    if status is Status.FAILURE:
        if not isinstance(primitive.failure_reason, str) or not primitive.failure_reason:
            report.problems.append(f"{call.name} failed without a failure_reason")
        report.notes.append(
            f"{call.label or call.name} ({call.name}): failed on the kinematic robot: "
            f"{primitive.failure_reason}"
        )
        return None
    report.notes.append(f"{call.label or call.name} ({call.name}): succeeded in {elapsed:.2f} s")
    return primitive


def _check_outputs(
    skill: Skill[Any], produced: Any, kb: KnowledgeBase, report: CheckReport
) -> None:
    if not isinstance(produced, dict):
        report.problems.append(f"effects() returned {type(produced).__name__}, not a dict")
        return
    declared = {o.name: o for o in skill.declaration.outputs}
    if set(produced) != set(declared):
        report.problems.append(
            f"effects() produced outputs {sorted(produced)}, the declaration has {sorted(declared)}"
        )
    for name, value in produced.items():
        spec = declared.get(name)
        if spec is None:
            continue
        if spec.type in LITERAL_TYPES:
            expected = LITERAL_TYPES[spec.type]
            ok = isinstance(value, expected) or (expected is float and isinstance(value, int))
            if not ok or (expected is not bool and isinstance(value, bool)):
                report.problems.append(
                    f"output {name!r} is {type(value).__name__} {value!r}, declared {spec.type}"
                )
        elif not (isinstance(value, IRI) and kb.is_instance(value, spec.type)):
            report.problems.append(f"output {name!r} = {value!r} is not a {spec.type} of the KB")


def check_skill(
    cls: type[Skill[Any]],
    kb: KnowledgeBase,
    *,
    motion: MotionServices | None = None,
    primitives: PrimitiveRegistry | None = None,
    validate: bool = True,
) -> CheckReport:
    """Run a skill class through the skill contract on the workcell in ``kb``.

    Args:
        cls: the skill class.
        kb: a KB holding a workcell and the skill library (it is left as it was).
        motion: motion services for the workcell (built from ``kb`` when omitted).
        primitives: the primitive library (discovered when omitted).
        validate: check with SHACL that the KB still conforms after the effects.

    Returns:
        The :class:`CheckReport`; ``report.ok`` when the skill conforms.
    """
    name = getattr(getattr(cls, "declaration", None), "name", cls.__name__)
    report = CheckReport(name, check_skill_class(cls))
    if report.problems:
        return report
    primitives = primitives or PrimitiveRegistry.discover()
    try:
        skill = cls()
    except Exception as exc:
        report.problems.append(f"construction failed: {type(exc).__name__}: {exc}")
        return report
    with contextlib.closing(_world_states(kb)) as worlds:
        runs = _ticked_runs(skill, kb, worlds, motion, primitives, report, validate)
    if report.problems:
        return report
    if not runs:
        report.notes.append(
            "no parameters of the workcell fit the skill in any world state tried "
            "(the workcell as loaded, the gripper holding each graspable artifact)"
        )
        report.problems.append("could not be expanded on this workcell")
        return report
    # Report the run that got furthest; every run's lifecycle problems count.
    best = max(runs, key=lambda r: (r.effects_checked, sum(o == "success" for *_, o in r.ticked)))
    best.problems = [p for r in runs for p in r.problems]
    best.ticked = [t for r in runs for t in r.ticked]
    if len(runs) > 1:
        best.notes.append(f"{len(runs)} parameter sets were ticked; this one got furthest")
    return best


def _ticked_runs(
    skill: Skill[Any],
    kb: KnowledgeBase,
    worlds: Iterator[str],
    motion: MotionServices | None,
    primitives: PrimitiveRegistry,
    report: CheckReport,
    validate: bool,
) -> list[CheckReport]:
    """Expand and tick in each world state until a run reaches the effects.

    Contract violations of the expansion go into ``report``; each ticked run gets a
    report of its own.
    """
    before = len(kb), dict(vars(skill))
    runs: list[CheckReport] = []
    for world in worlds:
        for params, plan in _expansions(skill, kb, report):
            if (len(kb), dict(vars(skill))) != before and world == "the workcell as loaded":
                report.problems.append("expand() changed the KB or stored state on the skill")
            if not _check_plan(params, plan, kb, primitives, report):
                return runs
            again = skill.expand(dict(params), kb)
            if not _same(again.calls, plan.calls):
                report.problems.append("expand() is not deterministic: a second call differs")
            if report.problems:
                return runs
            run = CheckReport(report.name, params=params, primitives=[c.name for c in plan.calls])
            run.notes.append(f"expanded in {world} with {_show(kb, params)}")
            _run(skill, plan, kb, motion, primitives, run, validate)
            runs.append(run)
            if run.problems or run.effects_checked or len(runs) >= MAX_RUNS:
                return runs
            if len(runs) > 1 and run.notes[-1] == runs[-2].notes[-1]:
                break  # the same primitive failed for the same reason: more tries won't help
        if report.problems:
            return runs
    return runs


def _run(
    skill: Skill[Any],
    plan: SkillPlan,
    kb: KnowledgeBase,
    motion: MotionServices | None,
    primitives: PrimitiveRegistry,
    report: CheckReport,
    validate: bool,
) -> None:
    motion = motion or MotionServices.for_kb(kb)
    motion.refresh(kb)  # the scene of the world state the plan was made in
    robot = KinematicRobot(motion, graspable=graspable_objects(kb))
    outputs: dict[str, dict[str, Any]] = {}
    for call in plan.calls:
        primitive = _tick(call, primitives, robot, kb, motion, report)
        if primitive is None:
            return
        outputs[call.label or call.name] = primitive.outputs
    token = kb.begin()
    try:
        produced = skill.effects(plan, kb, outputs)
        _check_outputs(skill, produced, kb, report)
        if validate:
            result = kb.validate()
            if not result.conforms:
                report.problems.append(f"the KB violates the shapes after effects():\n{result}")
        report.effects_checked = True
        report.notes.append("effects applied (then rolled back); outputs match the declaration")
    except (SkillError, KBError) as exc:
        report.notes.append(f"effects refused the kinematic robot's outcome: {exc}")
    finally:
        kb.rollback(token)


def check_library(
    skills: SkillRegistry,
    kb_factory: Callable[[], KnowledgeBase],
    *,
    primitives: PrimitiveRegistry | None = None,
    on_report: Callable[[CheckReport], None] | None = None,
    only: Sequence[str] | None = None,
) -> tuple[list[CheckReport], dict[str, list[str]]]:
    """Check every skill of ``skills`` and every primitive class of ``primitives``.

    Args:
        skills: the skill library.
        kb_factory: makes a fresh KB with the workcell (one per skill).
        primitives: the primitive library (discovered when omitted).
        on_report: called with each skill's report as it is done (progress).
        only: check just these skills (the primitives are then looked at, not required
            to be ticked).

    Returns:
        ``(skill reports, primitive problems by primitive name)``; with every skill
        checked, a primitive that no skill's plan ticked is reported as not exercised.

    Raises:
        KeyError: a name in ``only`` is not in the library (the message lists them).
    """
    primitives = primitives or PrimitiveRegistry.discover()
    names = skills.names() if only is None else list(only)
    for name in names:
        skills.skill_class(name)  # unknown names fail before any work
    reports = []
    ticked: set[str] = set()
    for name in names:
        kb = kb_factory()
        report = check_skill(skills.skill_class(name), kb, primitives=primitives)
        reports.append(report)
        ticked.update(name for _, name, _ in report.ticked)
        if on_report is not None:
            on_report(report)
    primitive_problems = {
        name: check_primitive_class(primitives.get(name)) for name in primitives.names()
    }
    for name, problems in primitive_problems.items():
        if only is None and name not in ticked:
            problems.append("not ticked by any skill's plan on this workcell")
    return reports, primitive_problems
