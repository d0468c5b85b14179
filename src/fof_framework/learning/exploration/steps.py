"""Learned exploration tasks as skill instances: the seam between the model and the
skill library (``skills/explore.py``, ``skills/learned_motion.py``,
``primitives/dmp_motion.py`` import only this module of the learning package).

:func:`task_spec` writes a learned task as steps: every HE skill an ``explore`` step,
every other skill a ``learned_motion`` step, each naming the model file, its SHA-256 and
its skill, and — for a skill below an exploration in the relation tree — wired to that
exploration's ``contact_point`` output (``anchor_contact``), so the executor hands the
explored contact to every skill that moves with it (Algorithm 6). Every step also carries
its edge of the relation tree (:class:`~fof_framework.tasks.SkillRelation`: parent step
and parent→child translation, Algorithm 5), which the KB stores as ``fof:SkillRelation``;
the model file holds the same tree with the learned motions.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ...kb.errors import SkillError
from ...skill import ParameterSpec
from ...tasks import OutputRef, SkillRelation, StepSpec, TaskSpec
from ..model_files import ModelFileError, sha256_of

if TYPE_CHECKING:  # the model (scikit-learn, scipy) loads when a learned skill runs
    from .model import LearnedSkill, LearnedTask

ROOT = -1
"""A skill's parent when it hangs at the origin ({O}); the same as ``relations.ROOT``."""


def load_model(path: str | Path, sha256: str | None = None) -> LearnedTask:
    """:func:`.model.load_model` (imported on first use)."""
    from .model import load_model as load

    return load(path, sha256)


__all__ = [
    "MODEL_PARAMETERS",
    "ROOT",
    "ModelFileError",
    "example_parameters",
    "learned_skill",
    "load_model",
    "task_spec",
]

MODEL_PARAMETERS = (
    ParameterSpec("model", "str", "Model file", "The learned exploration model (.npz)."),
    ParameterSpec("model_sha256", "str", "Model hash", "SHA-256 of the model file."),
    ParameterSpec("skill", "int", "Skill", "Index of this skill in the model."),
    ParameterSpec(
        "anchor_contact",
        "str",
        "Anchor contact",
        "Contact point 'x y z' of the exploration this skill moves with (its anchor's "
        "contact_point output); omitted: the skill keeps its learned place.",
        required=False,
    ),
)
"""Parameters every learned skill of an exploration task has (explore, learned_motion)."""


def learned_skill(
    params: Mapping[str, Any], *, exploration: bool
) -> tuple[LearnedSkill, NDArray[np.float64]]:
    """The model's skill of a step, and how far it moves (its anchor's contact shift).

    Raises:
        SkillError: a missing or changed model, a skill of the other kind (HE for
            ``exploration``, MO/GC/GO otherwise), or a malformed contact.
    """
    try:
        model = load_model(params["model"], params["model_sha256"])
    except ModelFileError as exc:
        raise SkillError(str(exc)) from None
    index = int(params["skill"])
    if not 0 <= index < len(model.skills):
        raise SkillError(f"the model has skills 0..{len(model.skills) - 1}, not {index}")
    skill = model.skills[index]
    if (skill.kind == "HE") != exploration:
        wanted = "an exploration (HE)" if exploration else "a free motion (MO, GC, GO)"
        raise SkillError(f"skill {index} of the model is {skill.name}, not {wanted}")
    contact = params.get("anchor_contact")
    point = None
    if contact is not None:
        try:
            point = np.array([float(v) for v in str(contact).split()], dtype=float)
        except ValueError:
            point = np.zeros(0)
        if point.shape != (3,) or not np.isfinite(point).all():
            raise SkillError(f"anchor_contact must be 'x y z' in metres, got {contact!r}")
    return skill, skill.shift(point)


def task_spec(
    model: LearnedTask,
    model_file: str | Path,
    sha256: str,
    *,
    name: str = "exploration",
    workcell: str | None = None,
) -> TaskSpec:
    """The learned task as steps (see the module docstring)."""
    path = str(Path(model_file).resolve())
    steps = []
    for skill in model.skills:
        params: dict[str, Any] = {"model": path, "model_sha256": sha256, "skill": skill.index}
        if skill.anchor != ROOT:
            params["anchor_contact"] = OutputRef(skill.anchor, "contact_point")
        kind = "explore" if skill.kind == "HE" else "learned_motion"
        label = {
            "HE": "explore until contact",
            "GC": "move and grasp",
            "GO": "move and release",
            "MO": "move",
        }[skill.kind]
        origin = np.zeros(3) if skill.parent == ROOT else model.skills[skill.parent].goal
        x, y, z = (float(v) for v in skill.goal - origin)
        parent = None if skill.parent == ROOT else skill.parent
        relation = SkillRelation(parent, (x, y, z))
        steps.append(StepSpec(kind, params, f"{skill.name}: {label}", relation=relation))
    return TaskSpec(
        name=name,
        steps=tuple(steps),
        label="Exploration task learned from demonstrations (thesis ch. 6)",
        comment=f"{len(model.skills)} skills from {model.trials} demonstrations; "
        f"relation tree in {Path(model_file).name}",
        workcell=workcell,
    )


def example_parameters(*, exploration: bool) -> dict[str, Any]:
    """A working parameter set of ``explore`` (``exploration``) or ``learned_motion`` on
    the shipped example workcell, with a small synthetic model (for ``fof skills
    --check``, :meth:`~fof_framework.skill.Skill.examples`): an exploration straight
    down onto box 3 of the box staple, then a learned motion 5 cm up from its contact."""
    import tempfile

    from ..dmp import OrientationDMP, PositionDMP
    from .model import LearnedSkill, LearnedTask

    down = np.array([1.0, 0.0, 0.0, 0.0])  # TCP pointing down (x, y, z, w)
    top = np.array([-0.10, -0.35, 0.88])
    z_axis = np.array([0.0, 0.0, 1.0])
    times = np.linspace(0.0, 1.0, 51)
    line = top + np.outer(times, 0.05 * z_axis)
    quats = np.tile(down, (len(times), 1))
    model = LearnedTask(
        skills=(
            LearnedSkill(
                index=0,
                kind="HE",
                name="HE0",
                parent=ROOT,
                anchor=ROOT,
                anchor_goal=np.zeros(3),
                goal=top,
                orientation=down,
                duration=2.0,
                approach=np.array([top + 0.10 * z_axis, top + 0.07 * z_axis]),
                start_point=top + 0.05 * z_axis,
                end_point=top - 0.03 * z_axis,
            ),
            LearnedSkill(
                index=1,
                kind="MO",
                name="MO1",
                parent=0,
                anchor=0,
                anchor_goal=top,
                goal=line[-1],
                orientation=down,
                duration=1.0,
                position_dmp=PositionDMP(n_basis=10).fit(times[1], line),
                orientation_dmp=OrientationDMP(n_basis=10).fit(times[1], quats),
                trajectory=np.hstack([line, quats]),
            ),
        ),
        tree_dot="digraph relation_tree { root -> HE0; HE0 -> MO1; }",
        trials=2,
        sample_rate=50.0,
    )
    data = model.to_bytes()
    sha = sha256_of(data)
    path = Path(tempfile.gettempdir()) / f"fof-example-exploration-{sha[:16]}.npz"
    if not path.exists():
        model.save(path)
    params: dict[str, Any] = {"model": str(path), "model_sha256": sha}
    if exploration:
        return {**params, "skill": 0}
    return {**params, "skill": 1, "anchor_contact": "-0.1000 -0.3500 0.8800"}
