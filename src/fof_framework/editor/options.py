"""The values a parameter may take at a step: :class:`Options` and how they are found.

The world is the one :class:`~fof_framework.editor.world.AnticipatedWorld` anticipates
before the step. From the individuals of the parameter's class, a *world filter* keeps
the available ones (thesis 8.1.2: "only objects that are available in the current workcell
and are not yet bound as a resource elsewhere"):

==================  ==========================================================
artifact            exists (not handed over or removed) and not in the gripper
place               free; of the step's storage when it names one; with a
                    placement for the held artifact's design when one is held
storage device      holds an artifact of the step's design when it names one;
                    else, with an artifact held, has a free place for it
design              some artifact of it is stored on a place (of the step's
                    storage when it names one) and not in the gripper
artifact            (robots and tools are left out unless the parameter is one)
anything else       exists
==================  ==========================================================

When the filter leaves at most :data:`TRIAL_LIMIT` values, each is also tried by
anticipating the step with it (``checked``), which drops, e.g., a tool that cannot be
mounted. Larger sets are not tried one by one (that would cost a KB transaction per
value); :meth:`~fof_framework.editor.TaskEditor.set_param` always tries the value it sets.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from ..kb.errors import KBError
from ..skill import LITERAL_TYPES, ParameterSpec, SkillRegistry
from ..tasks import OutputRef, Ref, StepSpec

if TYPE_CHECKING:
    from ..kb import KnowledgeBase
    from .world import AnticipatedWorld

TRIAL_LIMIT = 32
"""Most world-filtered values that are each tried by anticipating the step with them."""

ARTIFACT, PLACE, STORAGE, DESIGN, TOOL = (
    "fof:Artifact",
    "fof:Place",
    "fof:StorageDevice",
    "fof:Design",
    "fof:Tool",
)


@dataclass(frozen=True)
class Options:
    """What a parameter of a step may be set to, in the world before that step.

    Attributes:
        step: the step index (``len(task.steps)`` for a step about to be appended).
        skill: the step's skill.
        parameter: the parameter's declaration (type, unit, default, comment).
        values: IRI values (as :class:`~fof_framework.tasks.Ref`) valid in that world, in
            IRI order; ``(False, True)`` for a boolean; ``()`` for other literals.
        references: outputs of earlier steps of a fitting type, as values to wire.
        current: the step's value now (a Ref, literal or OutputRef; ``None`` if unset).
        resolved: for a ``current`` output reference, the value the earlier step is
            anticipated to produce (``None`` when only the run tells).
        default: the declared default (literal parameters).
        checked: whether every value was also tried by anticipating the step with it.
        approximate: why the world before the step is only a guess (``None``: exact).
    """

    step: int
    skill: str
    parameter: ParameterSpec
    values: tuple[Any, ...] = ()
    references: tuple[OutputRef, ...] = ()
    current: Any = None
    resolved: Any = None
    default: Any = None
    checked: bool = False
    approximate: str | None = None

    @property
    def exact(self) -> bool:
        """Whether the world before the step is known exactly (see ``approximate``)."""
        return self.approximate is None

    def note(self, show: Callable[[Any], Any] = str) -> str:
        """One line on where the current value comes from, or on the world's accuracy."""
        if isinstance(self.current, OutputRef):
            known = (
                "" if self.resolved is None else f" (anticipated: {show(Ref(str(self.resolved)))})"
            )
            return (
                f"the value comes from step {self.current.step}, output "
                f"{self.current.output!r}, when the task runs{known}"
            )
        if self.approximate is not None:
            return f"approximate: {self.approximate}"
        return ""

    def to_dict(self, show: Callable[[Any], Any] = str) -> dict[str, Any]:
        """A JSON-ready form; ``show`` turns IRI values into text (e.g. prefixed names)."""

        def value(v: Any) -> Any:
            if isinstance(v, OutputRef):
                return {"from_step": v.step, "output": v.output}
            return show(v) if isinstance(v, Ref) else v

        spec = self.parameter
        return {
            "step": self.step,
            "skill": self.skill,
            "parameter": spec.name,
            "type": spec.type,
            "unit": spec.unit or None,
            "required": spec.required,
            "default": self.default,
            "current": value(self.current),
            "resolved": None if self.resolved is None else show(Ref(str(self.resolved))),
            "values": [value(v) for v in self.values],
            "references": [value(r) for r in self.references],
            "checked": self.checked,
            "exact": self.exact,
            "note": self.note(show),
        }


class OptionFinder:
    """Computes :class:`Options` on an anticipated world; caches what never changes.

    Instances of each class are read once, in the world as loaded (anticipation only
    removes artifacts, which the live artifact list then shows); subclass tests of the
    ontology are cached.
    """

    def __init__(self, world: AnticipatedWorld, registry: SkillRegistry) -> None:
        self.world = world
        self.kb: KnowledgeBase = world.kb
        self.registry = registry
        self._subclass: dict[tuple[str, str], bool] = {}
        self._instances: dict[str, tuple[Any, ...]] = {}
        types = {p.type for d in registry for p in d.parameters if not p.is_literal}
        for cls in sorted(types):  # in the world as given: nothing anticipated yet
            self._instances[cls] = self._read_instances(cls)
        self._artifacts = frozenset(self.kb.artifacts())

    def _read_instances(self, cls: str) -> tuple[Any, ...]:
        try:
            if cls == ARTIFACT:
                return tuple(self.kb.artifacts())
            return tuple(self.kb.instances_of(cls))
        except KBError:  # an unknown prefix in a third-party declaration
            return ()

    def instances(self, cls: str) -> tuple[Any, ...]:
        """Individuals of ``cls`` in the world as loaded, by IRI."""
        if cls not in self._instances:
            self._instances[cls] = self._read_instances(cls)
        return self._instances[cls]

    def is_a(self, cls: str, other: str) -> bool:
        """Whether class ``cls`` is ``other`` or one of its subclasses (cached)."""
        key = (cls, other)
        if key not in self._subclass:
            try:
                answer = self.kb.query(
                    "ASK { ?c rdfs:subClassOf* ?d }", c=self.kb.iri(cls), d=self.kb.iri(other)
                ).boolean
                self._subclass[key] = cls == other or bool(answer)
            except KBError:
                self._subclass[key] = False
        return self._subclass[key]

    # ------------------------------------------------------------------ options

    def options(self, steps: Sequence[StepSpec], index: int, step: StepSpec, name: str) -> Options:
        """Options of parameter ``name`` of ``step`` placed at ``index`` (see module docs)."""
        declaration = self.registry.get(step.skill)
        spec = declaration.parameter(name)
        approximate = self.world.approximate(steps, index)  # also brings the world there
        current = step.params.get(name)
        resolved = None
        if isinstance(current, OutputRef) and current.step < index:
            resolved = self.world.outputs(current.step).get(current.output)
        options = Options(
            step=index,
            skill=step.skill,
            parameter=spec,
            current=current,
            resolved=resolved,
            default=spec.default,
            approximate=approximate,
            references=self.references(steps[:index], spec),
        )
        if spec.is_literal:
            return replace(options, values=(False, True) if spec.type == "bool" else ())
        siblings, _ = self.world.resolve(
            StepSpec(step.skill, {k: v for k, v in step.params.items() if k != name}),
            index,
            missing_ok=True,
        )
        values = self.available(spec.type, declaration.parameters, siblings or {})
        checked = False
        if len(values) <= TRIAL_LIMIT and self._baseline_fits(steps, index, step, name):
            values = [
                v
                for v in values
                if self.world.trial(
                    steps, index, replace(step, params={**step.params, name: Ref(str(v))})
                )
                is None
            ]
            checked = True
        return replace(options, values=tuple(Ref(str(v)) for v in values), checked=checked)

    def _baseline_fits(
        self, steps: Sequence[StepSpec], index: int, step: StepSpec, name: str
    ) -> bool:
        """Whether trying values of ``name`` one by one tells anything: the other
        required values are there and, for an optional ``name``, the step fits as it is
        or without it (pick with a storage alone fails whatever the storage: it needs an
        object; pick of an artifact wired from a touch fits, so other artifacts can be
        tried in its place)."""
        declaration = self.registry.get(step.skill)
        spec = declaration.parameter(name)
        if any(
            p.required and p.name != name and p.name not in step.params
            for p in declaration.parameters
        ):
            return False
        if spec.required:
            return True
        if name in step.params and self.world.trial(steps, index, step) is None:
            return True
        without = replace(step, params={k: v for k, v in step.params.items() if k != name})
        return self.world.trial(steps, index, without) is None

    def references(self, earlier: Sequence[StepSpec], spec: ParameterSpec) -> tuple[OutputRef, ...]:
        """Outputs of the earlier steps whose type fits the parameter."""
        found = []
        for i, step in enumerate(earlier):
            for output in self.registry.get(step.skill).outputs:
                if spec.is_literal or output.type in LITERAL_TYPES:
                    fits = output.type == spec.type
                else:
                    fits = self.is_a(output.type, spec.type)
                if fits:
                    found.append(OutputRef(i, output.name))
        return tuple(found)

    def available(
        self, cls: str, parameters: Sequence[ParameterSpec], siblings: Mapping[str, Any]
    ) -> list[Any]:
        """Individuals of ``cls`` available in the current world (the module's table)."""
        kb = self.kb
        live = frozenset(kb.artifacts())
        removed = self._artifacts - live
        held = self._held()
        held_design = None if held is None else kb.design_of(held)

        def sibling(kind: str) -> Any:
            for p in parameters:
                if not p.is_literal and p.name in siblings and self.is_a(p.type, kind):
                    return siblings[p.name]
            return None

        base = [x for x in self.instances(cls) if x not in removed]
        if self.is_a(cls, PLACE):
            storage = sibling(STORAGE)
            storages = [storage] if storage is not None else self.instances(STORAGE)
            free = {p for s in storages if s not in removed for p in self._free(s)}
            return [
                p
                for p in base
                if p in free and (held_design is None or self._accepts(held_design, p))
            ]
        if self.is_a(cls, STORAGE):
            design = sibling(DESIGN)
            if design is not None:
                holding = {r.storage for r in self._stored(design, None) if r.storage is not None}
                return [s for s in base if s in holding]
            if held_design is not None:
                return [
                    s for s in base if any(self._accepts(held_design, p) for p in self._free(s))
                ]
            return base
        if self.is_a(cls, DESIGN):
            storage = sibling(STORAGE)
            try:  # stored: on a place (of the storage), so not the held one
                stored = kb.stored_designs(storage)
            except KBError:
                stored = set()
            return [d for d in base if d in stored]
        if self.is_a(cls, ARTIFACT):
            agents: set[Any] = set()  # the robot and its tools are artifacts too, not resources
            for kind in ("fof:Robot", TOOL):
                if not self.is_a(cls, kind):
                    agents.update(self.instances(kind))
            return [a for a in base if a in live and a != held and a not in agents]
        return base

    def _held(self) -> Any:
        try:
            return self.kb.held_artifact(self.kb.equipped_tool())
        except KBError:  # no robot, or no tool mounted
            return None

    def _free(self, storage: Any) -> list[Any]:
        try:
            return self.kb.free_places(storage)
        except KBError:
            return []

    def _stored(self, design: Any, storage: Any) -> list[Any]:
        try:
            return self.kb.artifacts_of_design(design, storage)
        except KBError:
            return []

    def _accepts(self, design: Any, place: Any) -> bool:
        try:
            self.kb.placement(design, place)
        except KBError:
            return False
        return True
