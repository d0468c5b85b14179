"""A learned conditional task as a file: the solution pool of thesis 7.2 and its settings.

:func:`learn_solutions` clusters a batch of unlabelled demonstrations into S solutions
(7.2.2) and learns one probabilistic action per solution (7.2.3); :class:`LearnedSolutions`
holds the pool with the monitoring and scheduling settings the person chose (ε, e, the
nominal strategy) and where every solution came from.

The file is an ``.npz`` without pickles, named by its SHA-256 in the task (decision 0010):
per solution its name, the indices of its demonstrations in the batch, ``Y_s`` (N_s, 15)
and the regularised ``Z_s`` (N_s, 15, 15) — the covariances the monitor factors, so a
loaded pool monitors exactly as the learned one. A skill refuses a file whose hash
differs (:func:`load_solutions`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constants import SAMPLE_RATE
from ..model_files import ModelFileError, npz_bytes, read_checked, read_npz, write_model
from .monitor import DEFAULT_CONSECUTIVE, DEFAULT_THRESHOLD
from .scheduler import NOMINAL_STRATEGIES, Solution, SolutionPool

__all__ = [
    "FORMAT",
    "LearnedSolutions",
    "learn_solutions",
    "load_solutions",
    "save_learned_task",
]

FORMAT = "fof-solution-pool/1"
"""Format name and version written into every model file."""

CLUSTERING_SCALE_FLOOR: dict[str, float] = {
    "p": 0.02,
    "o": 0.1,
    "f": 2.0,
    "tau": 0.2,
    "g": 0.1,
    "h": 0.5,
}
"""Floors on the σ of the clustering's z-transform per channel group (m, quaternion
component, N, Nm, opening, grasp status): the smallest spread over the batch that a
person's demonstrations differ by on purpose — 2 cm, about 11°, 2 N. The thesis scales
every channel to unit variance (7.2.2); then the channels the batch hardly varies
(orientation held within half a degree, lateral forces of 0.5 N) are scaled up 10–500×,
their jitter dominates the DTW distances, and the teaching simulator's full and empty
cartons were not separated (demonstrations of one kind as far apart as of the other).
With these floors all tested batches cluster by kind (docs/learning.md). A parameter
(``clustering={"min_scale": …}`` of :func:`learn_solutions`)."""

MAX_LENGTH_RATIO = 4.0
"""Longest / shortest demonstration of a batch beyond which it is refused. Solutions of
one task differ in length (a detour to another box), but not several-fold; such a batch
holds a demonstration of another task or a recording left running (a choice of this
project, parameter ``max_length_ratio``)."""


@dataclass(frozen=True, eq=False)
class LearnedSolutions:
    """A solution pool (thesis 7.2) with its settings.

    Attributes:
        pool: the :class:`~.scheduler.SolutionPool` (names, ``Y_s``, ``Z_s``).
        labels: the solution index of every demonstration of the batch, in batch order.
        threshold: ε of the monitoring (Eq. 7.2; thesis 7.2.5: 6).
        consecutive: e, the steps D_M must stay above ε for an anomaly (30 = 0.6 s).
        strategy: how the nominal solution is chosen (:data:`~.scheduler.NOMINAL_STRATEGIES`).
        nominal: the person's choice for strategy ``"user"``.
        sample_rate: Hz of ``Y_s``.
    """

    pool: SolutionPool
    labels: tuple[int, ...]
    threshold: float = DEFAULT_THRESHOLD
    consecutive: int = DEFAULT_CONSECUTIVE
    strategy: str = "shortest"
    nominal: str | None = None
    sample_rate: float = SAMPLE_RATE
    names: tuple[str, ...] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "labels", tuple(int(v) for v in self.labels))
        object.__setattr__(self, "names", self.pool.names)
        if self.strategy not in NOMINAL_STRATEGIES:
            raise ValueError(
                f"unknown nominal strategy {self.strategy!r}: use one of {NOMINAL_STRATEGIES}"
            )
        self.pool.nominal(self.strategy, self.nominal)  # raises on a bad choice
        if not (self.threshold > 0 and np.isfinite(self.threshold)):
            raise ValueError(f"threshold ε must be a positive number, got {self.threshold!r}")
        if isinstance(self.consecutive, bool) or int(self.consecutive) < 1:
            raise ValueError(f"consecutive steps e must be >= 1, got {self.consecutive!r}")

    @property
    def nominal_solution(self) -> str:
        """The name of the solution the robot starts with."""
        return self.pool[self.pool.nominal(self.strategy, self.nominal)].name

    def save(self, path: str | Path) -> str:
        """Write the model atomically; return its SHA-256 (hex)."""
        return write_model(path, self.to_bytes())

    def to_bytes(self) -> bytes:
        """The ``.npz`` content (deterministic for the same pool)."""
        arrays: dict[str, NDArray[Any]] = {}
        meta: dict[str, Any] = {
            "format": FORMAT,
            "labels": list(self.labels),
            "threshold": float(self.threshold),
            "consecutive": int(self.consecutive),
            "strategy": self.strategy,
            "nominal": self.nominal,
            "sample_rate": float(self.sample_rate),
            "solutions": [],
        }
        for s, solution in enumerate(self.pool):
            meta["solutions"].append(
                {"name": solution.name, "demonstrations": list(solution.demonstrations)}
            )
            arrays[f"s{s}_mean"] = np.asarray(solution.action.mean_, dtype=np.float64)
            arrays[f"s{s}_covariance"] = np.asarray(solution.action.covariance_, np.float64)
        return npz_bytes(meta, arrays)

    @classmethod
    def from_bytes(cls, data: bytes, *, name: str = "model") -> LearnedSolutions:
        """Read a model written by :meth:`to_bytes`.

        Raises:
            ModelFileError: not such a model (the message names ``name``).
        """
        from .action import ProbabilisticAction

        meta, arrays = read_npz(data, name, "a solution-pool model", FORMAT)
        try:
            rate = float(meta["sample_rate"])
            solutions = []
            for s, entry in enumerate(meta["solutions"]):
                action = ProbabilisticAction.from_arrays(
                    arrays[f"s{s}_mean"], arrays[f"s{s}_covariance"], sample_rate=rate
                )
                solutions.append(
                    Solution(str(entry["name"]), action, tuple(entry["demonstrations"]))
                )
            return cls(
                SolutionPool(solutions),
                tuple(meta["labels"]),
                threshold=float(meta["threshold"]),
                consecutive=int(meta["consecutive"]),
                strategy=str(meta["strategy"]),
                nominal=None if meta["nominal"] is None else str(meta["nominal"]),
                sample_rate=rate,
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelFileError(f"{name}: incomplete solution-pool model ({exc})") from None


def load_solutions(path: str | Path, sha256: str | None = None) -> LearnedSolutions:
    """The model at ``path``, checked against ``sha256`` when given (cached by content).

    Raises:
        ModelFileError: no such file, another hash, or not a solution-pool model.
    """
    data, digest = read_checked(path, sha256, "solution-pool model")
    return _parse(data, digest, str(path))


@lru_cache(maxsize=8)
def _parse(data: bytes, digest: str, name: str) -> LearnedSolutions:
    return LearnedSolutions.from_bytes(data, name=name)


def learn_solutions(
    demonstrations: Sequence[ArrayLike],
    n_solutions: int,
    *,
    names: Sequence[str] | None = None,
    threshold: float = DEFAULT_THRESHOLD,
    consecutive: int = DEFAULT_CONSECUTIVE,
    strategy: str | None = None,
    nominal: str | None = None,
    sample_rate: float = SAMPLE_RATE,
    clustering: dict[str, Any] | None = None,
    action: dict[str, Any] | None = None,
    max_length_ratio: float = MAX_LENGTH_RATIO,
    estimator: str = "gmr",
) -> LearnedSolutions:
    """Cluster the batch into S solutions and learn each (7.2.2–7.2.3).

    The clustering floors the z-transform's σ at :data:`CLUSTERING_SCALE_FLOOR` unless
    ``clustering`` says otherwise: channels that carry only noise or jitter would
    otherwise be scaled up to unit variance and steer the DTW distances and paths.

    Args:
        demonstrations: the unlabelled batch, (n_i, 15) arrays at ``sample_rate``.
        n_solutions: S, given by the person.
        names: one name per solution, in the order of each solution's first
            demonstration (default ``solution_0`` …).
        threshold, consecutive: ε and e of the monitoring.
        max_length_ratio: see :data:`MAX_LENGTH_RATIO`.
        estimator: how each solution's ``Y_s``, ``Z_s`` are learned: ``"gmr"`` (thesis
            7.2.3) or ``"aligned"`` (see :class:`~.action.ProbabilisticAction`).
        strategy, nominal: the nominal solution (default ``"user"`` when ``nominal`` is
            given, else ``"shortest"``, thesis strategy iii).

    Raises:
        ValueError: too few demonstrations for S, malformed demonstrations, bad settings.
    """
    if isinstance(n_solutions, bool) or not isinstance(n_solutions, int) or n_solutions < 1:
        raise ValueError(f"the number of solutions S must be an integer >= 1, got {n_solutions!r}")
    if len(demonstrations) < n_solutions:
        raise ValueError(
            f"{len(demonstrations)} demonstration(s) cannot make {n_solutions} solutions: "
            "every solution needs at least one demonstration"
        )
    lengths = [len(np.asarray(d)) for d in demonstrations]
    longest, shortest = int(np.argmax(lengths)), int(np.argmin(lengths))
    if lengths[shortest] > 0 and lengths[longest] > max_length_ratio * lengths[shortest]:
        raise ValueError(
            f"demonstration {longest} has {lengths[longest]} samples, "
            f"{lengths[longest] / lengths[shortest]:.1f}× the {lengths[shortest]} of "
            f"demonstration {shortest}; the demonstrations of one task should not differ in "
            f"length by more than {max_length_ratio:g}× (another task, or a recording left "
            "running?)"
        )
    settings = {"min_scale": dict(CLUSTERING_SCALE_FLOOR), **(clustering or {})}
    action_settings = {"sample_rate": sample_rate, "estimator": estimator, **(action or {})}
    pool = SolutionPool.from_demonstrations(
        demonstrations, n_solutions, names=names, clustering=settings, action=action_settings
    )
    labels = np.asarray(pool.clustering.labels_, dtype=int)
    return LearnedSolutions(
        pool,
        tuple(labels.tolist()),
        threshold=threshold,
        consecutive=consecutive,
        strategy=strategy or ("user" if nominal is not None else "shortest"),
        nominal=nominal,
        sample_rate=sample_rate,
    )


def save_learned_task(
    learned: LearnedSolutions,
    out_file: Path,
    model_file: Path,
    *,
    name: str,
    workcell: str,
) -> Any:
    """Write the model and the task (one ``learned_solutions`` step; a TTL task also
    describes the pool as ``fof:SolutionPool``, :mod:`fof_framework.kb.solutions`).

    Returns:
        the pool's :class:`~fof_framework.kb.solutions.SolutionPoolRecord`.
    """
    from ...kb.solutions import SolutionPoolRecord, SolutionRecord
    from ...kb.taskfiles import save_task
    from .steps import task_spec

    sha = learned.save(model_file)
    spec = task_spec(model_file, sha, name=name, workcell=workcell, solutions=learned.names)
    pool = SolutionPoolRecord(
        str(Path(model_file).resolve()),
        sha,
        learned.threshold,
        learned.consecutive,
        learned.strategy,
        tuple(
            SolutionRecord(s.name, s.demonstrations, s.n_samples, s.n_samples / learned.sample_rate)
            for s in learned.pool
        ),
        learned.nominal,
    )
    save_task(spec, out_file, pools={0: pool})
    return pool
