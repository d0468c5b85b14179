"""Skill relation learning and the relation tree (thesis Sec. 6.3.1, Eqs. 6.1–6.4, Algorithm 5).

Every skill r has I key points K_r ∈ R^{I×3}, its goal position in every trial (the last
sample of R_r, :attr:`~.segments.SegmentedSkill.key_points`). From them:

* Eq. 6.1 / 6.2: the dimension-wise relation distance
  v^d_{m,n} = Var_i(K_m(i, d) − K_n(i, d)) for m ≠ n and v^d_{m,m} = Var_i(K_m(i, d))
  (relative to the origin {O});
* Eq. 6.3: V(m, n) = sqrt((1/3) Σ_d v^d_{m,n}), symmetric and non-negative;
* Eq. 6.4: the parent of m is k = argmin_{k ≤ m} V(m, k) — causal; k = m means "relative to
  the origin" (the root); the first skill is therefore always at the root;
* the relation matrix R_rel with R_rel(m, k) = 1;
* Algorithm 5: for each child c of parent p the child's key points and positions are moved
  by the parent's key-point translations T = [μ_p, …, μ_p]ᵀ − K_p, and the tree edge gets
  the parent→child translation ₚtᶜ = mean(K_c − K_p). A root child's parent is {O}
  (K_O = 0), so its edge holds its mean key point μ_c.

Choices the thesis leaves open:

* Var is the unbiased sample variance (ddof = 1, as ``numpy.cov``); any common factor
  leaves the argmin of Eq. 6.4 unchanged.
* Ties in Eq. 6.4 (within ``tie_tolerance``, default 1 mm) go to the root first — a goal
  that did not move relative to the origin in the demonstrations should not follow a
  skill that is explored anew — and otherwise to the earliest skill (``argmin``'s first
  index).
* Algorithm 5 transforms K_c in place; for a grandchild it does not say whether the
  parent's *transformed* or *demonstrated* key points enter T. The demonstrated (world)
  ones are used: with the transformed ones the grandparent's variation would be added
  back to the grandchild (K_gc + μ_c − K_c − μ_p + K_p), defeating the purpose of the
  relative frame. ₚtᶜ is the same either way (mean T = 0).
"""

# sklearn naming (X for the data handed to fit) is kept on purpose.
# ruff: noqa: N803

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator

from .segments import SegmentedSkill

__all__ = [
    "ROOT",
    "RelationTree",
    "SkillRelationLearner",
    "build_relation_tree",
    "key_points",
    "relation_distances",
    "relation_matrix",
    "select_parents",
]

ROOT = -1
"""The root node {O} (coordinate origin) of a relation tree, as a parent index."""

DEFAULT_TIE_TOLERANCE = 1e-3
"""Relation distances this close (m) count as equal in Eq. 6.4 (see the module docstring).

1 mm: a person guiding the arm does not repeat a pose better than that, so smaller
differences of V are noise. It matters for goals that are fixed in the world (a place
position, the home pose): V(m, m) ≈ V(m, k) ≈ 0 for every other fixed goal k, and the
strict argmin would pick a parent by noise; with the tolerance they go to the root."""


def key_points(skills: Sequence[SegmentedSkill]) -> NDArray[np.float64]:
    """The key points of every skill stacked, L = {K_1, …, K_{N_r}}: (N_r, I, 3)."""
    if not skills:
        raise ValueError("no skills: the relation learning needs at least one skill")
    return np.stack([np.asarray(s.key_points, dtype=float) for s in skills])


def _check_key_points(points: ArrayLike) -> NDArray[np.float64]:
    arr = np.asarray(points, dtype=float)
    if arr.ndim != 3 or arr.shape[0] < 1 or arr.shape[2] != 3:
        raise ValueError(
            f"key points must have shape (N_r, I, 3) (skills, trials, xyz), got {arr.shape}"
        )
    if arr.shape[1] < 2:
        raise ValueError(
            f"key points of {arr.shape[1]} trial(s): relation distances (Eqs. 6.1-6.3) are "
            "variances over trials and need I >= 2"
        )
    if not np.isfinite(arr).all():
        raise ValueError("key points contain NaN or inf")
    return arr


def relation_distances(points: ArrayLike) -> NDArray[np.float64]:
    """The relation distance matrix V ∈ R^{N_r×N_r} (Eqs. 6.1–6.3).

    Args:
        points: key points (N_r, I, 3).

    Returns:
        V with V(m, n) = sqrt(mean_d v^d_{m,n}); v^d_{m,n} = Var_i(K_m(i,d) − K_n(i,d))
        off the diagonal (Eq. 6.1), Var_i(K_m(i,d)) on it (Eq. 6.2).
    """
    k = _check_key_points(points)
    diff = k[:, None, :, :] - k[None, :, :, :]  # (N_r, N_r, I, 3)
    v = diff.var(axis=2, ddof=1)  # Eq. 6.1
    n = len(k)
    v[np.arange(n), np.arange(n)] = k.var(axis=1, ddof=1)  # Eq. 6.2
    distances = np.sqrt(v.mean(axis=2))  # Eq. 6.3
    return np.asarray(0.5 * (distances + distances.T))  # exact symmetry despite rounding


def select_parents(
    distances: ArrayLike, *, tie_tolerance: float = DEFAULT_TIE_TOLERANCE
) -> NDArray[np.intp]:
    """The parent of every skill by Eq. 6.4, k = argmin_{k ≤ m} V(m, k); ROOT when k = m.

    Args:
        distances: V (N_r, N_r).
        tie_tolerance: distances within this of the minimum tie; a tie with k = m goes to
            the root, other ties to the earliest skill.

    Returns:
        (N_r,) parent indices, :data:`ROOT` (−1) for skills relative to the origin.
    """
    v = np.asarray(distances, dtype=float)
    if v.ndim != 2 or v.shape[0] != v.shape[1] or v.shape[0] < 1:
        raise ValueError(f"relation distances must be a square (N_r, N_r) matrix, got {v.shape}")
    if not (math.isfinite(tie_tolerance) and tie_tolerance >= 0):
        raise ValueError(f"tie_tolerance must be a finite number >= 0, got {tie_tolerance!r}")
    parents = np.empty(len(v), dtype=np.intp)
    for m in range(len(v)):
        row = v[m, : m + 1]
        best = float(row.min())
        if row[m] <= best + tie_tolerance:
            parents[m] = ROOT
        else:
            parents[m] = int(np.flatnonzero(row <= best + tie_tolerance)[0])
    return parents


def relation_matrix(parents: ArrayLike) -> NDArray[np.int8]:
    """R_rel ∈ {0, 1}^{N_r×N_r}: R_rel(m, k) = 1 for the parent k of m, R_rel(m, m) = 1 at root."""
    p = _check_parents(parents)
    r = np.zeros((len(p), len(p)), dtype=np.int8)
    for m, k in enumerate(p):
        r[m, m if k == ROOT else k] = 1
    return r


def _check_parents(parents: ArrayLike) -> NDArray[np.intp]:
    p = np.asarray(parents)
    if p.ndim != 1 or not np.issubdtype(p.dtype, np.integer):
        raise ValueError(f"parents must be a 1-D array of skill indices, got {parents!r}")
    for m, k in enumerate(p.tolist()):
        if not (k == ROOT or 0 <= k < m):
            raise ValueError(
                f"skill {m} has parent {k}; a parent must be ROOT ({ROOT}) or an earlier "
                f"skill (0 … {m - 1}): Eq. 6.4 is causal"
            )
    return p.astype(np.intp)


def _vector(value: ArrayLike, what: str) -> NDArray[np.float64]:
    arr = np.array(value, dtype=float).reshape(-1)
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise ValueError(f"{what} must be 3 finite numbers (x, y, z), got {value!r}")
    return arr


@dataclass
class RelationTree:
    """Relative goal translations between skills (thesis Fig. 6.9, Algorithm 5).

    Nodes are skill indices 0 … N_r − 1 (plus :data:`ROOT`); every skill has one parent,
    an earlier skill or the root, and an edge translation ₚtᶜ from the parent's goal to its
    own. A skill's goal in the world (get_trafo(O, r) of Algorithm 6) is the sum of the
    translations along its path from the root. Methods accept a skill index or its label.

    Attributes:
        labels: skill labels (``HE0``, ``GC2`` …), for lookups and :meth:`to_dot`.
        parents: parent of every skill, :data:`ROOT` for root children.
    """

    labels: tuple[str, ...]
    parents: tuple[int, ...]
    _translations: list[NDArray[np.float64]] = field(repr=False)

    def __post_init__(self) -> None:
        self.labels = tuple(str(s) for s in self.labels)
        self.parents = tuple(int(p) for p in _check_parents(np.asarray(self.parents, dtype=int)))
        if len(self.labels) != len(self.parents) or len(self._translations) != len(self.parents):
            raise ValueError(
                f"relation tree needs one label, parent and translation per skill; got "
                f"{len(self.labels)} labels, {len(self.parents)} parents and "
                f"{len(self._translations)} translations"
            )
        if len(set(self.labels)) != len(self.labels):
            raise ValueError(f"skill labels must be unique, got {self.labels}")
        self._translations = [
            _vector(t, f"translation of {label}")
            for t, label in zip(self._translations, self.labels, strict=True)
        ]

    @classmethod
    def from_translations(
        cls,
        parents: Sequence[int],
        translations: ArrayLike,
        labels: Sequence[str] | None = None,
    ) -> RelationTree:
        """A tree from parents (N_r,) and edge translations (N_r, 3) (row c: ₚtᶜ)."""
        t = np.asarray(translations, dtype=float)
        if t.ndim != 2 or t.shape != (len(parents), 3):
            raise ValueError(
                f"translations must have shape ({len(parents)}, 3), one per skill; got {t.shape}"
            )
        names = tuple(labels) if labels is not None else tuple(f"S{i}" for i in range(len(t)))
        return cls(names, tuple(int(p) for p in parents), [row.copy() for row in t])

    def __len__(self) -> int:
        return len(self.parents)

    def index(self, skill: int | str) -> int:
        """The index of ``skill`` (an index, or a label such as ``"HE1"``).

        Raises:
            ValueError: an unknown label or an index out of range.
        """
        if isinstance(skill, str):
            if skill not in self.labels:
                raise ValueError(f"no skill {skill!r} in the relation tree {self.labels}")
            return self.labels.index(skill)
        i = int(skill)
        if not 0 <= i < len(self.parents):
            raise ValueError(f"skill {i} out of range (0 … {len(self.parents) - 1})")
        return i

    def label(self, skill: int) -> str:
        """The label of node ``skill`` (``"root"`` for :data:`ROOT`)."""
        return "root" if skill == ROOT else self.labels[self.index(skill)]

    def parent_of(self, skill: int | str) -> int:
        """The parent index of ``skill``, :data:`ROOT` for a root child."""
        return self.parents[self.index(skill)]

    def children(self, skill: int | str = ROOT) -> tuple[int, ...]:
        """The direct children of ``skill`` (default: of the root), in sequence order."""
        node = ROOT if skill == ROOT else self.index(skill)
        return tuple(c for c, p in enumerate(self.parents) if p == node)

    def descendants(self, skill: int | str) -> tuple[int, ...]:
        """All skills below ``skill`` (children, their children, …), sorted."""
        node = self.index(skill)
        out: list[int] = []
        frontier = [node]
        while frontier:
            kids = [c for n in frontier for c in self.children(n)]
            out.extend(kids)
            frontier = kids
        return tuple(sorted(out))

    def path(self, skill: int | str) -> tuple[int, ...]:
        """The skills from the root child down to ``skill`` (inclusive)."""
        node = self.index(skill)
        chain = [node]
        while self.parents[chain[-1]] != ROOT:
            chain.append(self.parents[chain[-1]])
        return tuple(reversed(chain))

    def translation(self, parent: int | str, child: int | str) -> NDArray[np.float64]:
        """ₚtᶜ, the (3,) translation from ``parent``'s goal (or the origin) to ``child``'s.

        Raises:
            ValueError: ``parent`` is not the parent of ``child``.
        """
        c = self.index(child)
        p = ROOT if parent == ROOT else self.index(parent)
        if self.parents[c] != p:
            raise ValueError(
                f"{self.label(p)} is not the parent of {self.labels[c]} (its parent is "
                f"{self.label(self.parents[c])})"
            )
        return self._translations[c].copy()

    def update(self, child: int | str, translation: ArrayLike) -> None:
        """Replace the translation from ``child``'s parent to ``child`` (Algorithm 6, line 13).

        Every descendant of ``child`` moves with it (its goal is relative).
        """
        c = self.index(child)
        self._translations[c] = _vector(translation, f"translation of {self.labels[c]}")

    def world_goal(self, skill: int | str) -> NDArray[np.float64]:
        """get_trafo(O, skill): the (3,) goal of ``skill`` in the world frame (ROOT: origin)."""
        if skill == ROOT:
            return np.zeros(3)
        total = np.zeros(3)
        for node in self.path(skill):
            total = total + self._translations[node]
        return total

    def world_goals(self) -> NDArray[np.float64]:
        """The world goals of all skills, (N_r, 3)."""
        return np.array([self.world_goal(i) for i in range(len(self))]).reshape(-1, 3)

    def copy(self) -> RelationTree:
        """An independent copy (execution adapts a copy, the learned tree stays)."""
        return RelationTree(self.labels, self.parents, [t.copy() for t in self._translations])

    def __iter__(self) -> Iterator[tuple[int, int, NDArray[np.float64]]]:
        """The edges ``(parent, child, translation)`` in sequence order."""
        for c, p in enumerate(self.parents):
            yield p, c, self._translations[c].copy()

    def to_dot(self, *, name: str = "relation_tree", precision: int = 3) -> str:
        """The tree in Graphviz DOT, like thesis Fig. 6.9: root on top, an arrow per
        parent→child transformation labelled with its translation (m)."""

        def q(text: str) -> str:
            return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'

        lines = [
            f"digraph {q(name)} {{",
            "  rankdir=TB;",
            '  node [shape=ellipse, fontname="Helvetica"];',
            '  edge [fontname="Helvetica", fontsize=10];',
            '  "root" [shape=box, label="root {O}"];',
        ]
        for label in self.labels:
            lines.append(f"  {q(label)};")
        for p, c, t in self:
            vec = ", ".join(f"{x:.{precision}f}" for x in t)
            lines.append(f"  {q(self.label(p))} -> {q(self.labels[c])} [label={q(f'({vec})')}];")
        lines.append("}")
        return "\n".join(lines) + "\n"


def build_relation_tree(
    points: ArrayLike,
    parents: ArrayLike,
    positions: Sequence[ArrayLike] | None = None,
    labels: Sequence[str] | None = None,
) -> tuple[RelationTree, NDArray[np.float64], list[NDArray[np.float64]] | None]:
    """Algorithm 5: the relation tree and the child data moved into their parents' frames.

    Args:
        points: key points (N_r, I, 3) as demonstrated (world frame).
        parents: (N_r,) from :func:`select_parents` (or the rows of R_rel).
        positions: optional position data P_r per skill, each (I, N_r, 3).
        labels: skill labels (default ``S0`` …).

    Returns:
        ``(tree, transformed key points (N_r, I, 3), transformed positions or None)``.
        Root children keep their data; a child c of p gets K_c + T and P_c + T with
        T = [μ_p, …, μ_p]ᵀ − K_p (demonstrated K_p, see the module docstring).
    """
    k = _check_key_points(points)
    p = _check_parents(parents)
    if len(p) != len(k):
        raise ValueError(f"{len(p)} parents for the key points of {len(k)} skills")
    pos = None
    if positions is not None:
        pos = [np.array(x, dtype=float) for x in positions]
        if len(pos) != len(k):
            raise ValueError(f"{len(pos)} position arrays for {len(k)} skills")
        for r, x in enumerate(pos):
            if x.ndim != 3 or x.shape[0] != k.shape[1] or x.shape[2] != 3:
                raise ValueError(
                    f"positions of skill {r} must have shape (I={k.shape[1]}, N_r, 3), got "
                    f"{x.shape}"
                )
    moved = k.copy()
    translations = np.empty((len(k), 3))
    for c, parent in enumerate(p):
        if parent == ROOT:
            translations[c] = k[c].mean(axis=0)  # K_O = 0
            continue
        offsets = k[parent].mean(axis=0) - k[parent]  # line 2: T = [μ_p …]ᵀ − K_p, (I, 3)
        moved[c] = k[c] + offsets  # line 3
        if pos is not None:
            pos[c] = pos[c] + offsets[:, None, :]  # line 4
        translations[c] = (moved[c] - k[parent]).mean(axis=0)  # line 5
    names = labels if labels is not None else [f"S{i}" for i in range(len(k))]
    tree = RelationTree.from_translations(p.tolist(), translations, names)  # line 6
    return tree, moved, pos


class SkillRelationLearner(BaseEstimator):
    """Sec. 6.3.1 end to end: key points → V → parents → R_rel → relation tree.

    ``fit(skills)`` takes the recognized skills (:class:`SegmentedSkill`, e.g.
    ``TaskSegmenter().fit(demos).skills_``).

    Args:
        tie_tolerance: see :func:`select_parents`.

    Attributes:
        labels_: skill labels.
        key_points_: (N_r, I, 3) demonstrated key points.
        distances_: V (N_r, N_r).
        parents_: (N_r,) parent indices (:data:`ROOT` = −1).
        relation_matrix_: R_rel (N_r, N_r).
        tree_: the :class:`RelationTree`.
        transformed_key_points_: (N_r, I, 3) after Algorithm 5.
        transformed_positions_: per skill (I, N_r, 3) after Algorithm 5.
    """

    def __init__(self, tie_tolerance: float = DEFAULT_TIE_TOLERANCE) -> None:
        self.tie_tolerance = tie_tolerance

    def fit(self, X: Sequence[SegmentedSkill], y: Any = None) -> SkillRelationLearner:
        """Learn the relations of the skills ``X``; ``y`` is ignored. Returns ``self``."""
        skills = list(X)
        points = key_points(skills)
        distances = relation_distances(points)
        parents = select_parents(distances, tie_tolerance=float(self.tie_tolerance))
        labels = [s.name for s in skills]
        tree, moved, positions = build_relation_tree(
            points, parents, [s.positions for s in skills], labels
        )
        self.labels_ = tuple(labels)
        self.key_points_ = points
        self.distances_ = distances
        self.parents_ = parents
        self.relation_matrix_ = relation_matrix(parents)
        self.tree_ = tree
        self.transformed_key_points_ = moved
        self.transformed_positions_ = positions
        return self
