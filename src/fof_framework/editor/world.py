"""The world at each step of a task, anticipated on the KB (thesis 8.1.2).

:class:`AnticipatedWorld` keeps the KB in the state *before step i* of the task being
edited: it opens one nested transaction per step and lets each step's
:meth:`~fof_framework.skill.Skill.anticipate` change the KB inside it. Asking for the world
before another step rolls back or anticipates only the difference, and an edit at step k
rolls back steps k, k+1, … only. So the first question about step 20 anticipates 20
steps; every further question about step 20 (or 19, or 21) costs almost nothing, and no
copy of the KB is ever made.

Output references (``{from_step: 0, output: picked_artifact}``) are symbolic: a step that
anticipates an output (pick's ``picked_artifact``, place's ``placed_at``) lets later
references resolve to that value. An output only the run measures (touch's
``touched_artifact``) cannot be known: a step whose parameter depends on one is not
anticipated, and the world after it is marked *approximate* with the reason. So is the
world after a step whose skill changes the world but declares no anticipation
(:meth:`~fof_framework.skill.Skill.anticipates`), and after a step that does not fit.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ..kb.errors import KBError
from ..skill import Skill, SkillRegistry
from ..tasks import OutputRef, Ref, StepSpec

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

#: Exceptions by which a skill's anticipation says "this step does not fit this world".
STEP_ERRORS: tuple[type[Exception], ...] = (KBError, KeyError, ValueError, TypeError)


def error_text(exc: BaseException) -> str:
    """The message of an exception (a ``KeyError``'s without the quotes ``str`` adds)."""
    if isinstance(exc, KeyError) and exc.args:
        return str(exc.args[0])
    return str(exc)


@dataclass
class StepWorld:
    """What anticipating one step of the task gave.

    Attributes:
        index: the step.
        skill: its skill.
        token: the KB transaction holding the step's anticipated change.
        params: the step's parameters as the skill saw them (defaults filled in, IRIs as
            KB IRIs), or ``None`` when an output reference could not be resolved.
        outputs: the outputs the skill anticipated (values known before the run).
        error: why the step does not fit the world before it (``None``: it fits).
        approximate: why the world after this step is only a guess (``None``: exact).
    """

    index: int
    skill: str
    token: Any
    params: dict[str, Any] | None
    outputs: dict[str, Any] = field(default_factory=dict)
    error: str | None = None
    approximate: str | None = None


class AnticipatedWorld:
    """The KB as it will be before step ``i`` of a task, for any ``i`` (see module docs).

    The KB belongs to this object while it is open: other writes to it would be undone
    with the anticipation. :meth:`close` rolls every anticipation back.
    """

    def __init__(self, kb: KnowledgeBase, registry: SkillRegistry) -> None:
        self.kb = kb
        self.registry = registry
        self._skills: dict[str, Skill[Any]] = {}
        self._defaults: dict[str, dict[str, Any]] = {}
        self._applied: list[StepWorld] = []

    # ------------------------------------------------------------------ cursor

    def skill(self, name: str) -> Skill[Any]:
        """The (stateless) skill instance of ``name``."""
        if name not in self._skills:
            self._skills[name] = self.registry.skill_class(name)()
        return self._skills[name]

    def at(self, steps: Sequence[StepSpec], index: int) -> None:
        """Bring the KB to the world before step ``index`` of ``steps``."""
        self.invalidate(index)
        while len(self._applied) < index:
            self._apply(steps, len(self._applied))

    def invalidate(self, index: int) -> None:
        """Forget the anticipation of steps ``index``, ``index + 1``, … (they changed)."""
        while len(self._applied) > max(index, 0):
            self.kb.rollback(self._applied.pop().token)

    def close(self) -> None:
        """Roll every anticipation back: the KB is as it was given."""
        self.invalidate(0)

    def step(self, steps: Sequence[StepSpec], index: int) -> StepWorld:
        """The anticipation of step ``index`` (anticipated up to it if need be)."""
        if len(self._applied) <= index:
            self.at(steps, index + 1)
        return self._applied[index]

    def approximate(self, steps: Sequence[StepSpec], index: int) -> str | None:
        """Why the world before step ``index`` is only a guess (``None``: it is exact)."""
        self.at(steps, index)
        for applied in self._applied[:index]:
            if applied.approximate is not None:
                return applied.approximate
        return None

    # ------------------------------------------------------------- parameters

    def defaults(self, skill: str) -> dict[str, Any]:
        """The skill's parameter defaults as the KB declares them (decision 0004)."""
        if skill not in self._defaults:
            self._defaults[skill] = self.kb.parameter_defaults(skill)
        return self._defaults[skill]

    def resolve(
        self, step: StepSpec, index: int, *, missing_ok: bool = False
    ) -> tuple[dict[str, Any] | None, str | None]:
        """The step's parameters as its skill sees them, or ``None`` and the reason.

        IRI values become KB IRIs, defaults are filled in, and output references take
        the value an earlier step anticipated (steps before ``index`` must be applied).
        """
        params: dict[str, Any] = dict(self.defaults(step.skill))
        for name, value in step.params.items():
            if isinstance(value, OutputRef):
                producer = self._applied[value.step] if value.step < len(self._applied) else None
                if producer is None or value.output not in producer.outputs:
                    skill = "" if producer is None else f" ({producer.skill})"
                    return None, (
                        f"step {index} ({step.skill}): parameter {name!r} takes output "
                        f"{value.output!r} of step {value.step}{skill}, known only when the "
                        "task runs"
                    )
                params[name] = producer.outputs[value.output]
            elif isinstance(value, Ref):
                params[name] = self.kb.iri(str(value))
            else:
                params[name] = value
        declaration = self.registry.get(step.skill)
        missing = [p.name for p in declaration.parameters if p.required and p.name not in params]
        if missing and not missing_ok:
            return None, f"step {index} ({step.skill}): no value for {', '.join(missing)}"
        return params, None

    # ------------------------------------------------------------- anticipation

    def _apply(self, steps: Sequence[StepSpec], index: int) -> None:
        step = steps[index]
        token = self.kb.begin()
        params, unresolved = self.resolve(step, index)
        applied = StepWorld(index, step.skill, token, params)
        skill = self.skill(step.skill)
        if params is None:
            applied.approximate = f"{unresolved}; the step is not anticipated"
        else:
            try:
                applied.outputs = dict(skill.anticipate(params, self.kb))
            except STEP_ERRORS as exc:
                self.kb.rollback(token)
                applied.token = self.kb.begin()
                applied.error = error_text(exc)
                applied.approximate = (
                    f"step {index} ({step.skill}) does not fit the world before it; "
                    "the steps after it are checked as if it were left out"
                )
            else:
                cls = type(skill)
                if not cls.anticipates() and cls.changes_world():
                    applied.approximate = (
                        f"step {index} ({step.skill}): the skill does not anticipate its "
                        "effects, so the world after it is the world before it"
                    )
        self._applied.append(applied)

    def trial(self, steps: Sequence[StepSpec], index: int, step: StepSpec) -> str | None:
        """Whether ``step`` fits the world before step ``index``: ``None`` or the reason.

        Nothing stays changed. A step whose output references cannot be resolved is not
        tried (``None``).
        """
        self.at(steps, index)
        params, _ = self.resolve(step, index)
        if params is None:
            return None
        token = self.kb.begin()
        try:
            self.skill(step.skill).anticipate(params, self.kb)
        except STEP_ERRORS as exc:
            return error_text(exc)
        finally:
            self.kb.rollback(token)
        return None

    def outputs(self, index: int) -> Mapping[str, Any]:
        """Outputs anticipated for step ``index`` (applied already)."""
        return self._applied[index].outputs if index < len(self._applied) else {}
