"""A learned exploration task as a file: skills, relation tree, motions (thesis 6.3).

:func:`learn_model` turns a fitted :class:`~.learner.ExplorationTaskLearner` into a
:class:`LearnedTask`: per skill its kind, its parent in the relation tree, its **anchor**
(the nearest HE skill above it in the tree, whose contact moves it at run time), the
learned goal, and its motion —

* an HE skill: the approach waypoints, x_sp, x_ep and the fixed orientation of its
  extended exploration path (6.3.2), in its parent's learned frame (Algorithm 5);
* every other skill (MO, GC, GO): a time-based GMM of its demonstrations (moved into
  its parent's frame, Eq. 6.5), the GMR trajectory (Eq. 6.6) and the position and
  orientation DMPs learned from it, whose start and goal adapt at run time (6.3.2).

Why an anchor is enough for Algorithm 6: after HE skill a finds its contact x_c, the tree
puts a at x_c, and every skill below a moves with it, so a skill's goal is its learned
goal shifted by ``x_c(a) − μ_a`` (μ_a: a's learned goal, its mean key point); an HE
skill's whole exploration line shifts the same way (Algorithm 6, line 4).

The file is an ``.npz`` (no pickles) named by the SHA-256 of its content in the task; a
skill refuses a model whose hash differs (:func:`load_model`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from ...demo.model import POSITION, QUATERNION
from ..dmp import OrientationDMP, PositionDMP
from ..gmr import TimeGMM
from ..model_files import ModelFileError, npz_bytes, read_checked, read_npz, write_model
from ..signal import resample
from .relations import ROOT

FORMAT = "fof-exploration-task/1"
"""Format name and version written into every model file."""

MOTION_SAMPLES = 100
"""Samples each trial of a free skill is resampled to before the GMM (Eq. 6.5)."""

APPROACH_POINTS = 8
"""Waypoints of an HE skill's approach path (the mean of the resampled trials)."""

_DMP_PARAMETERS = (
    "n_basis",
    "alpha_y",
    "beta_y",
    "alpha_z",
    "overlap",
    "regularization",
    "smooth_scaling",
)


@dataclass(frozen=True, eq=False)
class LearnedSkill:
    """One skill of a learned exploration task.

    Attributes:
        index, kind, name: position in the sequence, HE/MO/GC/GO, label (``HE0``).
        parent: its parent in the relation tree (:data:`ROOT` = −1: the origin).
        anchor: the nearest HE skill above it in the tree (−1: none, it never moves).
        anchor_goal: that HE skill's learned goal μ_a (3,) (zeros without an anchor).
        goal: its own learned goal (3,) in the world (the tree's, Algorithm 5).
        orientation: goal orientation (x, y, z, w); an HE skill's fixed EEP orientation.
        duration: demonstrated duration, s.
        approach: HE: approach waypoints (APPROACH_POINTS, 3), ending near x_sp.
        start_point, end_point: HE: x_sp, x_ep (3,).
        position_dmp, orientation_dmp: free skills: the DMPs of the GMR trajectory.
        trajectory: free skills: the GMR trajectory (n, 7) position + quaternion.
    """

    index: int
    kind: str
    name: str
    parent: int
    anchor: int
    anchor_goal: NDArray[np.float64]
    goal: NDArray[np.float64]
    orientation: NDArray[np.float64]
    duration: float
    approach: NDArray[np.float64] | None = None
    start_point: NDArray[np.float64] | None = None
    end_point: NDArray[np.float64] | None = None
    position_dmp: PositionDMP | None = None
    orientation_dmp: OrientationDMP | None = None
    trajectory: NDArray[np.float64] | None = None

    def shift(self, anchor_contact: NDArray[np.float64] | None) -> NDArray[np.float64]:
        """How far this skill moves at run time: ``x_c(anchor) − μ_anchor`` (3,)."""
        if self.anchor == ROOT or anchor_contact is None:
            return np.zeros(3)
        return np.asarray(anchor_contact, float) - self.anchor_goal


@dataclass(frozen=True, eq=False)
class LearnedTask:
    """The skills of a learned exploration task, their tree and where they came from."""

    skills: tuple[LearnedSkill, ...]
    tree_dot: str
    trials: int
    sample_rate: float

    def save(self, path: str | Path) -> str:
        """Write the model atomically; return its SHA-256 (hex)."""
        return write_model(path, self.to_bytes())

    def to_bytes(self) -> bytes:
        """The ``.npz`` content (deterministic for the same model)."""
        arrays: dict[str, NDArray[Any]] = {}
        meta: dict[str, Any] = {
            "format": FORMAT,
            "trials": self.trials,
            "sample_rate": self.sample_rate,
            "tree_dot": self.tree_dot,
            "skills": [],
        }
        for s in self.skills:
            entry = {
                "index": s.index,
                "kind": s.kind,
                "name": s.name,
                "parent": s.parent,
                "anchor": s.anchor,
                "duration": s.duration,
            }
            key = f"s{s.index}_"
            arrays[key + "anchor_goal"] = s.anchor_goal
            arrays[key + "goal"] = s.goal
            arrays[key + "orientation"] = s.orientation
            for name in ("approach", "start_point", "end_point", "trajectory"):
                value = getattr(s, name)
                if value is not None:
                    arrays[key + name] = value
            for name in ("position_dmp", "orientation_dmp"):
                dmp = getattr(s, name)
                if dmp is not None:
                    learned = sorted(k for k in vars(dmp) if k.endswith("_") and k[0] != "_")
                    entry[name] = {p: getattr(dmp, p) for p in _DMP_PARAMETERS}
                    entry[name + "_learned"] = learned
                    for attribute in learned:
                        arrays[f"{key}{name}_{attribute}"] = np.asarray(getattr(dmp, attribute))
            meta["skills"].append(entry)
        return npz_bytes(meta, arrays)

    @classmethod
    def from_bytes(cls, data: bytes, *, name: str = "model") -> LearnedTask:
        """Read a model written by :meth:`to_bytes`.

        Raises:
            ModelFileError: not such a model (the message names ``name``).
        """
        meta, arrays = read_npz(data, name, "an exploration model", FORMAT)
        skills = []
        try:
            for entry in meta["skills"]:
                key = f"s{entry['index']}_"
                position = _dmp(PositionDMP, entry, arrays, key + "position_dmp")
                orientation = _dmp(OrientationDMP, entry, arrays, key + "orientation_dmp")
                skills.append(
                    LearnedSkill(
                        index=int(entry["index"]),
                        kind=str(entry["kind"]),
                        name=str(entry["name"]),
                        parent=int(entry["parent"]),
                        anchor=int(entry["anchor"]),
                        anchor_goal=arrays[key + "anchor_goal"],
                        goal=arrays[key + "goal"],
                        orientation=arrays[key + "orientation"],
                        duration=float(entry["duration"]),
                        approach=arrays.get(key + "approach"),
                        start_point=arrays.get(key + "start_point"),
                        end_point=arrays.get(key + "end_point"),
                        trajectory=arrays.get(key + "trajectory"),
                        position_dmp=position,
                        orientation_dmp=orientation,
                    )
                )
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelFileError(f"{name}: incomplete exploration model ({exc})") from None
        return cls(
            tuple(skills), str(meta["tree_dot"]), int(meta["trials"]), float(meta["sample_rate"])
        )


D = TypeVar("D", PositionDMP, OrientationDMP)


def _dmp(cls: type[D], entry: dict[str, Any], arrays: dict[str, Any], key: str) -> D | None:
    """A DMP restored from its hyperparameters and learned arrays (``None``: absent)."""
    name = key.split("_", 1)[1]
    if name not in entry:
        return None
    dmp = cls(**entry[name])
    for attribute in entry[name + "_learned"]:
        value = arrays[f"{key}_{attribute}"]
        setattr(dmp, attribute, value.item() if value.ndim == 0 else value)
    return dmp


def load_model(path: str | Path, sha256: str | None = None) -> LearnedTask:
    """The model at ``path``, checked against ``sha256`` when given (cached by content).

    Raises:
        ModelFileError: no such file, another hash, or not a model.
    """
    data, digest = read_checked(path, sha256, "exploration model")
    return _parse(data, digest, str(path))


@lru_cache(maxsize=8)
def _parse(data: bytes, digest: str, name: str) -> LearnedTask:
    return LearnedTask.from_bytes(data, name=name)


# ---------------------------------------------------------------------- learning


def _anchor(skill: int, parents: list[int], kinds: list[str]) -> int:
    node = parents[skill]
    while node != ROOT:
        if kinds[node] == "HE":
            return node
        node = parents[node]
    return ROOT


def learn_model(learner: Any, *, random_state: int = 0) -> LearnedTask:
    """The :class:`LearnedTask` of a fitted :class:`~.learner.ExplorationTaskLearner`.

    Free skills are encoded from the trials' own (unwarped) samples of the skill, moved
    by Algorithm 5's per-trial translation into the parent's frame and resampled to
    :data:`MOTION_SAMPLES`, by a time-based GMM and GMR (Eqs. 6.5–6.6), whose trajectory
    the position and orientation DMPs learn (6.3.2).
    """
    tree = learner.tree_
    skills_in = learner.skills_
    pre = learner.segmenter_.preprocessor_
    rate = float(getattr(pre, "sample_rate", 50.0) or 50.0)
    parents = [int(tree.parent_of(s.index)) for s in skills_in]
    kinds = [s.kind for s in skills_in]
    moved = learner.relations_.transformed_positions_
    out = []
    for s in skills_in:
        anchor = _anchor(s.index, parents, kinds)
        anchor_goal = np.zeros(3) if anchor == ROOT else np.asarray(tree.world_goal(anchor))
        goal = np.asarray(tree.world_goal(s.index), float)
        duration = len(s) / rate
        common = {
            "index": s.index,
            "kind": s.kind,
            "name": s.name,
            "parent": parents[s.index],
            "anchor": anchor,
            "anchor_goal": anchor_goal,
            "goal": goal,
            "duration": duration,
        }
        if s.kind == "HE":
            he = learner.exploration_[s.index]
            approaches = [resample(p, APPROACH_POINTS) for p in he.approach_paths_ if len(p) >= 2]
            approach = np.mean(approaches, axis=0) if approaches else he.start_point_[None]
            out.append(
                LearnedSkill(
                    **common,
                    orientation=np.asarray(he.orientation_, float),
                    approach=np.asarray(approach, float),
                    start_point=np.asarray(he.start_point_, float),
                    end_point=np.asarray(he.end_point_, float),
                )
            )
            continue
        trials = []
        for i in range(s.data.shape[0]):
            a, b = pre.trial_span(i, s.start, s.end)
            own = np.array(pre.trials_[i][a:b, :7], dtype=float)
            if len(own) < 2:
                own = np.array(s.data[i, :, :7], dtype=float)
            # Algorithm 5 moved the whole skill of trial i by one translation
            own[:, POSITION] += moved[s.index][i, -1] - s.data[i, -1, POSITION]
            trials.append(resample(own, MOTION_SAMPLES, quaternion=QUATERNION))
        times = np.linspace(0.0, duration, MOTION_SAMPLES)
        gmm = TimeGMM(random_state=random_state, sample_rate=rate).fit(trials, times)
        trajectory = gmm.predict(times, quaternion=QUATERNION)
        dt = times[1] - times[0]
        position_dmp = PositionDMP().fit(dt, trajectory[:, POSITION])
        orientation_dmp = OrientationDMP().fit(dt, trajectory[:, QUATERNION])
        out.append(
            LearnedSkill(
                **common,
                orientation=trajectory[-1, QUATERNION] / np.linalg.norm(trajectory[-1, QUATERNION]),
                position_dmp=position_dmp,
                orientation_dmp=orientation_dmp,
                trajectory=trajectory,
            )
        )
    return LearnedTask(tuple(out), learner.to_dot(), int(skills_in[0].data.shape[0]), rate)
