"""Joint-space motion planning with OMPL 2.x (nanobind bindings).

:class:`MotionPlanner` plans collision-free paths of the 7 arm joints in a
``RealVectorStateSpace(7)`` bounded by the URDF joint limits; a state is valid when
:meth:`CollisionScene.is_valid(q, margin) <.collision.CollisionScene.is_valid>` holds.
Motions are checked every ``resolution`` × (space extent) (default 0.5 %); the solution
is simplified (shortcutting + B-spline smoothing of OMPL's ``PathSimplifier``), densely
interpolated (≤ ``max_step`` rad per joint, default 1 deg) and every interpolated state is
re-checked. If that re-check fails the problem is re-planned once with a 4× finer
resolution; a path is only returned when the re-check is clean. Only exact solutions are
accepted.

Determinism: ``ompl.util.RNG.setSeed(seed + 1)`` (OMPL rejects seed 0) before every
query, so the same seed, scene and query give the same path.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from ..geometry import Pose
from .collision import CollisionScene
from .model import Q_HOME, RobotModel, UnreachableError

PLANNERS = (
    "RRTConnect",
    "RRT",
    "RRTstar",
    "InformedRRTstar",
    "PRM",
    "PRMstar",
    "BITstar",
    "KPIECE1",
    "BKPIECE1",
    "LBKPIECE1",
    "FMT",
    "BFMT",
    "AORRTC",
)
"""Planner names accepted by :class:`MotionPlanner` (classes of ``ompl.geometric``)."""

ou.setLogLevel(ou.LOG_ERROR)


class PlanningError(RuntimeError):
    """No collision-free path was found; the message names the planner and the cause."""


class MotionPlanner:
    """OMPL joint-space planner for a :class:`RobotModel` in a :class:`CollisionScene`.

    Args:
        model: the robot.
        scene: its collision scene (the held object and allowed pairs are respected).
        planner: name from :data:`PLANNERS`; optimising planners (RRTstar, PRM, BITstar…)
            stop at their first solution (cost threshold ∞) unless ``optimize=True``.
        seed: RNG seed (int ≥ 0).
        timeout: planning time limit, s.
        margin: clearance required by the validity check, m.
        resolution: motion-check resolution as a fraction of the space extent.
        max_step: maximum joint step of the returned path, rad (default 1 deg).
        simplify_time: time budget for path simplification, s.
        optimize: let optimising planners use the whole ``timeout``.
    """

    def __init__(
        self,
        model: RobotModel,
        scene: CollisionScene,
        planner: str = "RRTConnect",
        seed: int = 0,
        timeout: float = 1.0,
        margin: float = 0.01,
        *,
        resolution: float = 0.005,
        max_step: float = math.radians(1.0),
        simplify_time: float = 0.05,
        optimize: bool = False,
    ) -> None:
        if planner not in PLANNERS:
            raise ValueError(f"unknown planner {planner!r}; choose one of {', '.join(PLANNERS)}")
        if seed < 0:
            raise ValueError(f"seed must be >= 0, got {seed}")
        if timeout <= 0 or margin < 0 or not 0 < resolution < 1 or max_step <= 0:
            raise ValueError("timeout, resolution, max_step must be > 0 and margin >= 0")
        self.model = model
        self.scene = scene
        self.planner = planner
        self.seed = int(seed)
        self.timeout = float(timeout)
        self.margin = float(margin)
        self.resolution = float(resolution)
        self.max_step = float(max_step)
        self.simplify_time = float(simplify_time)
        self.optimize = optimize
        self.last_stats: dict[str, float] = {}

    # ------------------------------------------------------------------ helpers
    def _check_endpoint(self, q: ArrayLike, what: str) -> NDArray:
        arr = self.model.check_q(q)
        if not self.model.within_limits(arr, 1e-9):
            bad = [
                f"{self.model.joint_names[i]}={arr[i]:.4f}"
                for i in range(arr.size)
                if not self.model.lower[i] - 1e-9 <= arr[i] <= self.model.upper[i] + 1e-9
            ]
            raise PlanningError(f"{self.planner}: {what} invalid: outside joint limits ({bad})")
        if not self.scene.is_valid(arr, self.margin):
            pairs = self.scene.collisions(arr, self.margin)
            names = ", ".join(f"{a} – {b}" for a, b in pairs)
            raise PlanningError(
                f"{self.planner}: {what} invalid: in collision (margin {self.margin} m): {names}"
            )
        return np.clip(arr, self.model.lower, self.model.upper)

    def densify(self, waypoints: NDArray) -> NDArray:
        """Linear interpolation of ``waypoints`` (M, 7) so no joint moves > ``max_step``."""
        out = [waypoints[0]]
        for a, b in itertools.pairwise(waypoints):
            n = max(1, math.ceil(float(np.max(np.abs(b - a))) / self.max_step))
            t = np.linspace(0.0, 1.0, n + 1)[1:, None]
            out.extend(a + t * (b - a))
        return np.asarray(out)

    def check_path(self, path: NDArray) -> int | None:
        """Index of the first state of ``path`` (N, 7) that is invalid, else ``None``."""
        valid = self.scene.is_valid
        for k, q in enumerate(path):
            if not valid(q, self.margin):
                return k
        return None

    # ------------------------------------------------------------------ planning
    def plan(
        self, q_start: ArrayLike, q_goal: ArrayLike, *, timeout: float | None = None
    ) -> NDArray:
        """Collision-free joint path from ``q_start`` to ``q_goal`` (both (7,), rad).

        Returns:
            array (N, 7): ``path[0] == q_start``, ``path[-1] == q_goal``, consecutive
            states differ by ≤ ``max_step`` rad per joint, every state valid.

        Raises:
            PlanningError: start/goal outside limits or in collision (naming the colliding
                pairs), timeout, only an approximate solution, or dense re-check failure.
        """
        start = self._check_endpoint(q_start, "start")
        goal = self._check_endpoint(q_goal, "goal")
        limit = self.timeout if timeout is None else float(timeout)
        waypoints = self._solve(start, goal, limit, self.resolution)
        dense = self.densify(waypoints)
        bad = self.check_path(dense)
        if bad is not None:  # resolution too coarse for this path: re-plan finer once
            waypoints = self._solve(start, goal, limit, self.resolution / 4)
            dense = self.densify(waypoints)
            bad = self.check_path(dense)
            if bad is not None:
                pairs = self.scene.collisions(dense[bad], self.margin)
                raise PlanningError(
                    f"{self.planner}: dense re-check failed at state {bad}/{len(dense)} ({pairs})"
                )
        dense[0], dense[-1] = start, goal
        return dense

    def _solve(self, start: NDArray, goal: NDArray, limit: float, resolution: float) -> NDArray:
        n = self.model.nq
        ou.setLogLevel(ou.LOG_NONE)  # setSeed complains once sampling has started
        ou.RNG.setSeed(self.seed + 1)
        ou.setLogLevel(ou.LOG_ERROR)
        space = ob.RealVectorStateSpace(n)
        bounds = ob.RealVectorBounds(n)
        for i in range(n):
            bounds.setLow(i, float(self.model.lower[i]))
            bounds.setHigh(i, float(self.model.upper[i]))
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        is_valid, margin = self.scene.is_valid, self.margin
        idx = range(n)
        checks = [0]

        def validity(state: ob.State) -> bool:
            checks[0] += 1
            return is_valid(np.array([state[i] for i in idx]), margin)

        si.setStateValidityChecker(validity)
        si.setStateValidityCheckingResolution(resolution)
        si.setup()
        s, g = space.allocState(), space.allocState()  # uninitialised: set every component
        for i in range(n):
            s[i] = float(start[i])
            g[i] = float(goal[i])
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(s, g)
        objective = None
        if not self.optimize and self.planner not in ("RRTConnect", "RRT"):
            objective = ob.PathLengthOptimizationObjective(si)
            objective.setCostThreshold(ob.Cost(math.inf))
            pdef.setOptimizationObjective(objective)
        planner = getattr(og, self.planner)(si)
        planner.setProblemDefinition(pdef)
        planner.setup()
        path = simplifier = status = None
        try:
            status = planner.solve(limit)
            exact = status == ob.PlannerStatus.EXACT_SOLUTION and pdef.hasExactSolution()
            if not exact:
                if pdef.hasApproximateSolution() or status == ob.PlannerStatus.APPROXIMATE_SOLUTION:
                    cause = "only an approximate solution found"
                elif status == ob.PlannerStatus.TIMEOUT:
                    cause = "timeout"
                else:
                    cause = f"status {status}"
                raise PlanningError(
                    f"{self.planner}: no exact solution within {limit:g} s: {cause} "
                    f"(seed {self.seed}, {checks[0]} validity checks)"
                )
            path = pdef.getSolutionPath()
            simplifier = og.PathSimplifier(si)
            if self.simplify_time > 0:
                simplifier.simplify(path, self.simplify_time)
            waypoints = np.array(
                [
                    [st[i] for i in idx]
                    for st in (path.getState(k) for k in range(path.getStateCount()))
                ],
                dtype=float,
            )
            self.last_stats = {"checks": float(checks[0]), "waypoints": float(len(waypoints))}
            return waypoints
        finally:
            del path, simplifier, status, planner, objective, pdef, s, g, si, space, bounds

    def plan_to_pose(
        self,
        q_start: ArrayLike,
        target: Pose,
        name: str = "target",
        *,
        frame: str = "tcp",
        seeds: int = 8,
        timeout: float | None = None,
    ) -> NDArray:
        """Plan from ``q_start`` to a configuration whose ``frame`` reaches ``target``.

        IK is solved from ``q_start``, home and ``seeds`` random starts (seeded); the
        collision-free solutions are tried in order of joint distance to ``q_start``.

        Raises:
            UnreachableError: no IK solution at all (message names ``name``).
            PlanningError: no collision-free IK solution, or planning failed for all.
        """
        start = self.model.check_q(q_start)
        rng = np.random.default_rng(self.seed)
        solutions: list[NDArray] = []
        colliding: list[tuple[str, str]] = []
        last_error: UnreachableError | None = None
        inits: list[NDArray | None] = [start, Q_HOME]
        inits += [self.model.random_q(rng) for _ in range(seeds)]
        for q0 in inits:
            try:
                q = self.model.ik(target, q0, frame=frame, name=name, restarts=2, rng=rng)
            except UnreachableError as exc:
                last_error = exc
                continue
            if any(np.allclose(q, other, atol=1e-3) for other in solutions):
                continue
            if self.scene.is_valid(q, self.margin):
                solutions.append(q)
            else:
                colliding = self.scene.collisions(q, self.margin)
        if not solutions:
            if colliding:
                raise PlanningError(
                    f"{self.planner}: every IK solution for {name} is in collision: {colliding}"
                )
            assert last_error is not None
            raise last_error
        solutions.sort(key=lambda q: float(np.max(np.abs(q - start))))
        errors = []
        for q in solutions[:3]:
            try:
                return self.plan(start, q, timeout=timeout)
            except PlanningError as exc:
                errors.append(str(exc))
        raise PlanningError(f"{self.planner}: no path to {name}: " + "; ".join(errors))
