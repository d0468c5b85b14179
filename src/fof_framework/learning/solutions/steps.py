"""Learned conditional tasks as skill instances: the seam between the solution pool and
the skill library (``skills/learned_solutions.py`` and ``primitives/execute_solutions.py``
import only this module of the package).

A conditional task learned by sequential batch programming (thesis 7.2) is one
``learned_solutions`` step: it names the model file (the solution pool, by SHA-256) and
the monitoring and scheduling settings; at run time the ``execute_solutions`` primitive
runs Algorithm 7 — the nominal solution tracked by the impedance controller with wrench
overlay (Eq. 7.1), monitored by the Mahalanobis distance (Eq. 7.2), switching to the
closest state of another solution on an anomaly (Eqs. 7.5–7.7).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...kb.errors import SkillError
from ...skill import OutputSpec, ParameterSpec
from ...tasks import StepSpec, TaskSpec
from ..model_files import ModelFileError, sha256_of

if TYPE_CHECKING:  # the pool (numpy, numba) loads when the skill runs
    from .model import LearnedSolutions
    from .scheduler import Scheduler

__all__ = [
    "HOLDING_LEVEL",
    "SOLUTION_OUTPUTS",
    "SOLUTION_PARAMETERS",
    "ModelFileError",
    "command_of",
    "example_parameters",
    "load_solutions",
    "scheduler_for",
    "solutions_of",
    "task_spec",
]

SOLUTION_PARAMETERS = (
    ParameterSpec("model", "str", "Model file", "The learned solution pool (.npz)."),
    ParameterSpec("model_sha256", "str", "Model hash", "SHA-256 of the model file."),
    ParameterSpec(
        "monitoring",
        "bool",
        "Monitoring",
        "Watch the Mahalanobis distance to the learned state and react to anomalies "
        "(thesis 7.2.4); off: execute the nominal solution blindly (the baseline of 7.2.5).",
        required=False,
        default=True,
    ),
    ParameterSpec(
        "threshold",
        "float",
        "Anomaly threshold ε",
        "Mahalanobis distance above which a state is abnormal (Eq. 7.2); 0: the model's.",
        required=False,
        default=0.0,
    ),
    ParameterSpec(
        "consecutive",
        "int",
        "Consecutive steps e",
        "Steps the distance must stay above ε for an anomaly (50 Hz); 0: the model's.",
        required=False,
        default=0,
    ),
    ParameterSpec(
        "nominal",
        "str",
        "Nominal solution",
        "The solution to start with (the person's choice, strategy ii of 7.2.4); empty: "
        "the model's strategy.",
        required=False,
        default="",
    ),
)
"""Parameters of a ``learned_solutions`` step."""

SOLUTION_OUTPUTS = (
    OutputSpec("solution", "str", "Solution", "The solution that finished the task."),
    OutputSpec("switches", "int", "Switches", "How often the robot switched solutions."),
)
"""Outputs of a ``learned_solutions`` step."""


HOLDING_LEVEL = 0.5
"""Commanded grasp status h above which the gripper grips (h: −1 none, 0 moving, 1 held)."""


def command_of(state: Any) -> tuple[Any, Any, Any, float, bool]:
    """A commanded 15-D state ``[p, q, f, τ, g, h]`` as what the robot is told (Eq. 7.1):
    set-point position (3,), unit quaternion xyzw (4,), wrench overlay (6,), gripper
    opening 0..1, and whether to grip (the learned grasp status says held)."""
    import numpy as np

    from ...demo.model import FORCE, GRASP, GRIPPER, POSITION, QUATERNION, TORQUE

    x = np.asarray(state, dtype=float)
    quaternion = x[QUATERNION] / np.linalg.norm(x[QUATERNION])
    wrench = np.concatenate([x[FORCE], x[TORQUE]])
    opening = float(np.clip(x[GRIPPER], 0.0, 1.0))
    return x[POSITION], quaternion, wrench, opening, bool(x[GRASP] > HOLDING_LEVEL)


def load_solutions(path: str | Path, sha256: str | None = None) -> LearnedSolutions:
    """:func:`.model.load_solutions` (imported on first use)."""
    from .model import load_solutions as load

    return load(path, sha256)


def solutions_of(params: Mapping[str, Any]) -> LearnedSolutions:
    """The solution pool a step names, with its own settings checked.

    Raises:
        SkillError: a missing or changed model, an unknown nominal solution, a negative
            threshold or step count.
    """
    try:
        learned = load_solutions(params["model"], params["model_sha256"])
    except ModelFileError as exc:
        raise SkillError(str(exc)) from None
    nominal = str(params.get("nominal") or "")
    if nominal and nominal not in learned.names:
        raise SkillError(
            f"nominal solution {nominal!r} is not in the pool; it has {', '.join(learned.names)}"
        )
    threshold = float(params.get("threshold") or 0.0)
    consecutive = int(params.get("consecutive") or 0)
    if threshold < 0 or consecutive < 0:
        raise SkillError(
            f"threshold ({threshold}) and consecutive ({consecutive}) must be >= 0 (0: the model's)"
        )
    return learned


def scheduler_for(params: Mapping[str, Any], start_state: Any = None) -> Scheduler:
    """Algorithm 7 for a step: the pool, ε, e and the nominal solution of ``params``.

    Without monitoring the scheduler never raises an anomaly (ε = ∞): the nominal
    solution runs to its end whatever the robot feels.
    """
    from .scheduler import Scheduler

    learned = solutions_of(params)
    nominal = str(params.get("nominal") or "") or None
    threshold = float(params.get("threshold") or 0.0) or learned.threshold
    monitoring = bool(params.get("monitoring", True))
    return Scheduler(
        learned.pool,
        strategy="user" if nominal else learned.strategy,
        nominal=nominal or learned.nominal,
        threshold=threshold if monitoring else float("inf"),
        consecutive=int(params.get("consecutive") or 0) or learned.consecutive,
        start_state=start_state,
    )


def task_spec(
    model_file: str | Path,
    sha256: str,
    *,
    name: str = "conditional",
    workcell: str | None = None,
    solutions: tuple[str, ...] = (),
) -> TaskSpec:
    """The learned conditional task: one ``learned_solutions`` step naming the model."""
    params = {"model": str(Path(model_file).resolve()), "model_sha256": sha256}
    pool = ", ".join(solutions)
    return TaskSpec(
        name=name,
        steps=(StepSpec("learned_solutions", params, "run the learned solutions"),),
        label="Conditional task learned from a batch of demonstrations (thesis 7.2)",
        comment=f"solutions {pool} in {Path(model_file).name}" if pool else None,
        workcell=workcell,
    )


def example_parameters() -> dict[str, Any]:
    """A working parameter set on the shipped example workcell with a small synthetic
    pool (for ``fof skills --check`` and :meth:`~fof_framework.skill.Skill.examples`):
    two solutions that start at the robot's home pose and move 3 cm up, one of them
    holding 2 N more upwards force."""
    import tempfile

    import numpy as np

    from ...geometry import TOOL_DOWN
    from .action import ProbabilisticAction
    from .model import LearnedSolutions
    from .scheduler import Solution, SolutionPool

    n = 40
    start = np.array([-0.23, 0.0, 1.13])  # 4 cm below the Panda's home TCP (example workcell)
    mean = np.zeros((n, 15))
    mean[:, 0:3] = start + np.outer(np.linspace(0.0, 1.0, n), [0.0, 0.0, 0.03])
    mean[:, 3:7] = TOOL_DOWN
    mean[:, 13] = 1.0
    mean[:, 14] = -1.0
    heavier = mean.copy()
    heavier[:, 9] = 2.0
    cov = np.tile(np.diag([1e-4] * 3 + [1e-4] * 4 + [1.0] * 6 + [1e-2, 1e-2]), (n, 1, 1))
    pool = SolutionPool(
        [
            Solution("light", ProbabilisticAction.from_arrays(mean, cov), (0,)),
            Solution("heavy", ProbabilisticAction.from_arrays(heavier, cov), (1,)),
        ]
    )
    model = LearnedSolutions(pool, (0, 1), strategy="first_demonstration")
    data = model.to_bytes()
    sha = sha256_of(data)
    path = Path(tempfile.gettempdir()) / f"fof-example-solutions-{sha[:16]}.npz"
    if not path.exists():
        model.save(path)
    return {"model": str(path), "model_sha256": sha}
