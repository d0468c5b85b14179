"""From a demonstration to executable skill instances: (s, X) → (s, θ) (thesis 8.1, Fig. 8.1).

Programming by demonstration gives a skill ``s`` and the demonstration ``X`` of it; the
parameterization stage derives the parameters θ = f(X) with the knowledge base, and the
executor expands (s, θ) into primitives (θ_p = f_p(θ), 8.1.3) as it does for a step
written by hand. Each skill's mapping f lives with the skill, in its
:meth:`~fof_framework.skill.Skill.parameterize`; this module is the driver around them:

1. contact segmentation and skill recognition rank the skills of the demonstration's
   main contact (thesis 4.2; :class:`~fof_framework.recognition.pipeline.SkillRecognizer`);
2. the candidates are tried best first. A candidate is rejected, and the next-ranked one
   tried, when the world state rules it out (thesis 8.1.1: a place only while something
   is held, a pick only while nothing is — and a touch, which explores with the closed
   fingers —, an insert only with an insertion target: the skill's own check), when the
   skill declares no mapping, or when its mapping cannot derive the parameters from this
   segment and KB;
3. the first candidate that parameterizes becomes a :class:`~fof_framework.tasks.StepSpec`
   with its :class:`~fof_framework.tasks.DemonstrationOrigin` (file, index, samples,
   the recognizer's label and every ranked skill, so that the person can choose another
   one later), validated against the SHACL shapes before it is returned.

The samples a skill's mapping sees: all of a single-skill demonstration (its approach —
touch: the exploration direction —, every contact of it — an insertion's rim contact and
the drop into the bore — and what follows — the release); of a whole task, the
recognized skill's samples and the settling after them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .constants import HOLDING
from .demo.io import SEQUENCE_SKILLS
from .demo.model import GRASP, Demonstration
from .kb.errors import SkillError
from .skill import NotParameterizableError, ParameterizationError, SkillRegistry
from .tasks import DemonstrationOrigin, RankedSkill, Ref, StepSpec

if TYPE_CHECKING:
    from .kb import KnowledgeBase
    from .primitive import PrimitiveCall
    from .recognition.pipeline import SkillRecognizer
    from .recognition.sequence.recognizer import SequenceRecognizer

NEEDS_HELD_OBJECT = frozenset({"place", "insert", "hand_over"})
"""Skills that are only valid candidates while something is held (thesis 8.1.1)."""

NEEDS_EMPTY_GRIPPER = frozenset({"pick", "touch"})
"""Skills that are only valid candidates while nothing is held (thesis 8.1.1; touch
explores with the closed fingers, its first primitive closes the empty gripper)."""


RELEASES = frozenset({"place", "open_gripper"})
"""Gripper skills that release the held object (thesis Fig. 5.2a)."""

RELEASING_SKILLS = frozenset({"insert", "place", "hand_over"})
"""Skills whose primitives end by releasing the object: a release recognized right after
one of them is part of it, not another step."""

SETTLE_TIME = 0.5
"""Seconds after a recognized skill that its parameterization also sees, s: the grasp
status is set when the fingers have stopped, a few samples after a gripper skill ends."""


@dataclass(frozen=True)
class Rejection:
    """A ranked skill that did not become the step, and why."""

    skill: str
    reason: str


@dataclass(frozen=True)
class ParameterizedStep:
    """A skill instance derived from a demonstration.

    Attributes:
        step: the step, its parameters relative to KB frames and its origin.
        context: the samples the parameters were derived from (origin start … end).
        rejected: the better-ranked skills that were tried first, with the reasons.
        primitives: θ_p = f_p(θ) (thesis 8.1.3): the primitive calls the step expands to
            in the KB it was derived in; empty when that world does not let it expand
            (``expansion_problem`` says why, e.g. an insert while the KB holds nothing —
            the executor expands it again, in the world at its turn).
    """

    step: StepSpec
    context: Demonstration
    rejected: tuple[Rejection, ...] = ()
    primitives: tuple[PrimitiveCall, ...] = ()
    expansion_problem: str | None = None


def skill_of_label(label: str) -> str:
    """The library skill a recognizer label stands for (``slide`` → ``press_and_slide``)."""
    return SEQUENCE_SKILLS.get(label, label)


def steps_from_demonstration(
    demo: Demonstration,
    kb: KnowledgeBase,
    *,
    file: str | None = None,
    index: int | None = None,
    recognizer: SkillRecognizer | None = None,
    skill: str | None = None,
    registry: SkillRegistry | None = None,
) -> list[ParameterizedStep]:
    """Recognize the demonstration's main contact and parameterize it (thesis 8.1.1).

    Args:
        demo: a single-skill demonstration (50 Hz samples, thesis Eq. 3.3).
        kb: the world the step will run in, as it is at that step; not changed.
        file, index: where the demonstration is stored, kept in the step's origin.
        recognizer: the skill recognizer; default: the shipped classifier (C = 100).
        skill: the person's choice of skill; the ranking is kept but not followed.
        registry: the skill library; default: the KB's.

    Returns:
        One step (a list, so that callers are ready for multi-segment demonstrations).

    Raises:
        ParameterizationError: no contact in the demonstration, an unknown ``skill``,
            or no ranked skill could be parameterized (every reason is listed).
    """
    registry = registry or kb.skill_registry
    where = demo.name or file or "demonstration"
    if skill is not None:
        try:
            registry.get(skill)
        except KeyError as exc:
            raise ParameterizationError(f"{where}: {exc.args[0]}") from None
    recognizer = recognizer or default_recognizer()
    recognized = recognizer.recognize(demo)
    if not recognized:
        raise ParameterizationError(
            f"{where}: no contact (‖f‖ > 5 N or ‖τ‖ > 2 Nm for long enough, thesis 4.2.2) "
            "in the demonstration, so no contact skill to parameterize; add motion and "
            "gripper steps by hand"
        )
    from .recognition.pipeline import main_contact

    main = main_contact(demo, [r.segment for r in recognized])
    chosen = next(r for r in recognized if r.segment == main)
    # one skill: all of it is the skill's (an insertion's rim contact, its drop and the
    # release; a touch's approach), whichever contact the recognizer classified
    start, end = 0, len(demo)
    context = demo
    ranked = tuple(
        RankedSkill(name, float(score))
        for name, score in _ranked_skills(chosen.ranking)
        if name in registry
    )
    candidates = [skill] if skill is not None else [r.skill for r in ranked]
    held = bool(float(demo.data[main.start, GRASP]) == HOLDING)
    rejected: list[Rejection] = []
    for candidate in candidates:
        reason = _world_rules_out(candidate, held)
        if reason is None:
            try:
                params = registry.skill_class(candidate)().parameterize(context, kb)
            except (ParameterizationError, NotParameterizableError) as exc:
                reason = str(exc)
            else:
                origin = DemonstrationOrigin(
                    file=file or demo.name or "<memory>",
                    index=index or 0,
                    start=start,
                    end=end,
                    label=chosen.skill,
                    alternatives=ranked,
                )
                step = StepSpec(candidate, _as_step_values(params), origin=origin)
                _check_shapes(kb, step, where)
                calls, problem = _expansion(kb, registry, step)
                return [ParameterizedStep(step, context, tuple(rejected), calls, problem)]
        rejected.append(Rejection(candidate, reason))
    raise ParameterizationError(
        f"{where}: samples {start}–{end} (recognized as {chosen.skill}) could not be "
        "parameterized as any ranked skill:\n"
        + "\n".join(f"  {r.skill}: {r.reason}" for r in rejected)
    )


def is_whole_task(demo: Demonstration) -> bool:
    """Whether a demonstration shows a task rather than one contact skill: the grasp
    status changes in it (something is picked or released: gripper skills, thesis 5.2)."""
    grasp = np.asarray(demo.grasp)
    return bool(np.any((grasp[1:] == HOLDING) != (grasp[:-1] == HOLDING)))


def steps_from_sequence(
    demo: Demonstration,
    kb: KnowledgeBase,
    *,
    file: str | None = None,
    index: int | None = None,
    recognizer: SequenceRecognizer | None = None,
    keep_moves: bool = False,
    registry: SkillRegistry | None = None,
) -> list[ParameterizedStep]:
    """A whole-task demonstration as parameterized steps (thesis 5.2 → 8.1.1).

    The sequence recognizer tiles the demonstration with skills (move, pick, press …);
    each is parameterized from its samples in the world the earlier steps leave: the
    steps are anticipated (:meth:`~fof_framework.skill.Skill.anticipate`) on ``kb`` one
    after the other — a place then knows what the pick before it took — and the KB is
    given back unchanged. The world rules of :func:`steps_from_demonstration` apply, with
    what the anticipated KB holds; a rejected skill falls back to the next one by the
    segment's scores. Left out, because the skills around them do it themselves:
    ``move`` segments (unless ``keep_moves``: every skill plans its own collision-free
    approach), an ``open_gripper`` right before a pick (pick opens first) and a release
    right after a skill that releases (an insert ends with ``open_gripper``).

    Raises:
        ParameterizationError: a recognized skill that no candidate parameterizes (names
            its index, label, samples and every reason); nothing is returned then.
    """
    registry = registry or kb.skill_registry
    where = demo.name or file or "demonstration"
    if recognizer is None:
        from .recognition.sequence.defaults import default_sequence_recognizer

        recognizer = default_sequence_recognizer()
    recognized = recognizer.recognize(demo)
    labels = [skill_of_label(r.label) for r in recognized]
    steps: list[ParameterizedStep] = []
    token = kb.begin()
    try:
        for number, skill in enumerate(recognized):
            name = labels[number]
            following = next((n for n in labels[number + 1 :] if n != "move"), None)
            if (name == "move" and not keep_moves) or (
                name == "open_gripper" and following == "pick"
            ):
                continue
            if name in RELEASES and steps and steps[-1].step.skill in RELEASING_SKILLS:
                continue  # the skill before released the object already (an insert opens)
            # a sample before (a grasp change on the first one shows) and the settling
            # after it (the grasp status follows the fingers' stop by a few samples); a
            # contact that ends in a release sees the release (a press keeps its tool, an
            # object left in a bore was inserted)
            start = max(0, skill.start - 1)
            last = skill.end
            if number + 1 < len(recognized) and labels[number + 1] in RELEASES:
                last = recognized[number + 1].end
            end = min(len(demo), last + round(SETTLE_TIME * demo.sample_rate))
            context = demo.slice(start, end)
            ranked = tuple(
                RankedSkill(n, float(v))
                for n, v in _ranked_skills(
                    sorted(skill.scores.items(), key=lambda item: -float(item[1]))
                )
                if n in registry
            )
            candidates = [name, *(r.skill for r in ranked if r.skill != name)]
            held = kb.held_artifact(kb.equipped_tool()) is not None
            rejected: list[Rejection] = []
            for candidate in candidates:
                reason = _world_rules_out(candidate, held, in_kb=True)
                if reason is None:
                    try:
                        params = registry.skill_class(candidate)().parameterize(context, kb)
                        origin = DemonstrationOrigin(
                            file=file or demo.name or "<memory>",
                            index=index or 0,
                            start=skill.start,
                            end=skill.end,
                            label=skill.label,
                            alternatives=ranked,
                        )
                        step = StepSpec(candidate, _as_step_values(params), origin=origin)
                        _check_shapes(kb, step, where)
                        calls, problem = _expansion(kb, registry, step)
                        _anticipate(kb, registry, step)
                    except (ParameterizationError, NotParameterizableError, SkillError) as exc:
                        reason = str(exc)
                    else:
                        steps.append(
                            ParameterizedStep(step, context, tuple(rejected), calls, problem)
                        )
                        break
                rejected.append(Rejection(candidate, reason))
            else:
                raise ParameterizationError(
                    f"{where}: skill {number} ({skill.label}, samples {skill.start}–"
                    f"{skill.end}) could not be parameterized:\n"
                    + "\n".join(f"  {r.skill}: {r.reason}" for r in rejected)
                )
    finally:
        kb.rollback(token)
    return steps


def _values(kb: KnowledgeBase, step: StepSpec) -> dict[str, Any]:
    """The step's parameters as a skill sees them: defaults filled in, IRIs as KB IRIs."""
    params = dict(kb.parameter_defaults(step.skill))
    for name, value in step.params.items():
        params[name] = kb.iri(str(value)) if isinstance(value, Ref) else value
    return params


def _anticipate(kb: KnowledgeBase, registry: SkillRegistry, step: StepSpec) -> None:
    """Apply the step's expected effect to ``kb`` (the world the next step sees)."""
    registry.skill_class(step.skill)().anticipate(_values(kb, step), kb)


def _expansion(
    kb: KnowledgeBase, registry: SkillRegistry, step: StepSpec
) -> tuple[tuple[PrimitiveCall, ...], str | None]:
    """θ_p of the step in ``kb`` as it is, or why it does not expand there."""
    try:
        plan = registry.skill_class(step.skill)().expand(_values(kb, step), kb)
    except SkillError as exc:
        return (), str(exc)
    return tuple(plan.calls), None


def default_recognizer() -> SkillRecognizer:
    """The single-skill recognizer a demonstration is parameterized with by default
    (thesis 4.2: contact segmentation and the shipped SVM, C = 100)."""
    from .recognition.defaults import default_classifier
    from .recognition.pipeline import SkillRecognizer

    return SkillRecognizer(default_classifier())


def _ranked_skills(ranking: Sequence[tuple[str, float]]) -> list[tuple[str, float]]:
    """The ranking in skill names, each skill once (its best score)."""
    seen: dict[str, float] = {}
    for label, score in ranking:
        seen.setdefault(skill_of_label(label), float(score))
    return list(seen.items())


def _world_rules_out(skill: str, held: bool, *, in_kb: bool = False) -> str | None:
    """Why the world state rules ``skill`` out, if it does (8.1.1). ``in_kb``: ``held`` is
    what the KB holds at this step, else what the demonstration's grasp status says."""
    if skill in NEEDS_HELD_OBJECT and not held:
        if in_kb:
            return (
                "the KB holds nothing at this step (no pick before it), and it needs a held object"
            )
        return "nothing is held at the contact, and it needs a held object"
    if skill in NEEDS_EMPTY_GRIPPER and held:
        if in_kb:
            return "the KB holds an object at this step, and it needs an empty gripper"
        return "an object is held at the contact, and it needs an empty gripper"
    return None


def _as_step_values(params: dict[str, Any]) -> dict[str, Any]:
    """Parameter values as a step stores them: IRIs as :class:`~fof_framework.tasks.Ref`."""
    from .kb import IRI

    return {
        name: Ref(str(value)) if isinstance(value, IRI) else _plain(value)
        for name, value in params.items()
    }


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    return value


def _check_shapes(kb: KnowledgeBase, step: StepSpec, where: str) -> None:
    """SHACL validation of the instance before it is stored (issue 13)."""
    try:
        report = kb.validate_steps([step])
    except SkillError as exc:
        raise ParameterizationError(f"{where}: {step.skill}: {exc}") from None
    if not report.conforms:
        raise ParameterizationError(
            f"{where}: the parameterized {step.skill} violates the shapes:\n{report}"
        )


__all__ = [
    "NEEDS_EMPTY_GRIPPER",
    "NEEDS_HELD_OBJECT",
    "ParameterizedStep",
    "Rejection",
    "default_recognizer",
    "is_whole_task",
    "skill_of_label",
    "steps_from_demonstration",
    "steps_from_sequence",
]
