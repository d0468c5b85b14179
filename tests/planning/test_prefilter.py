"""The AABB pre-filter of CollisionScene.is_valid is conservative: same answers, same paths."""

from __future__ import annotations

import coal
import numpy as np
import pytest

from fof_framework.geometry import Pose
from fof_framework.planning import Q_HOME, CollisionScene, MotionPlanner, RobotModel

DOWN = (1.0, 0.0, 0.0, 0.0)
MARGINS = (0.0, 0.005, 0.01)


def _boundary_states(scene: CollisionScene, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """States within ~1e-4 rad of a validity change at margin 0.01 (bisection on segments)."""
    model = scene.model
    out: list[np.ndarray] = []
    while len(out) < n:
        a, b = model.random_q(rng), model.random_q(rng)
        if scene.is_valid_exact(a) == scene.is_valid_exact(b):
            continue
        lo, hi = (a, b) if scene.is_valid_exact(a) else (b, a)  # lo valid, hi not
        while np.max(np.abs(hi - lo)) > 1e-4:
            mid = (lo + hi) / 2
            if scene.is_valid_exact(mid):
                lo = mid
            else:
                hi = mid
        out.extend((lo, hi))
    return out


GJK_BAND = 1e-5
"""coal's answer for a pair whose distance is within GJK tolerance (1e-6 m) of the margin
depends on its warm start (the previous query), so the exact check itself may flip there."""


def _assert_same(scene: CollisionScene, qs: list[np.ndarray]) -> dict[float, int]:
    invalid = dict.fromkeys(MARGINS, 0)
    in_band = 0
    for q in qs:
        for margin in MARGINS:
            exact = scene.is_valid_exact(q, margin)
            if scene.is_valid(q, margin) != exact:
                gap = scene.distance(q) - margin
                assert abs(gap) < GJK_BAND, (q.tolist(), margin, gap)
                in_band += 1
            invalid[margin] += not exact
    assert in_band <= len(qs) // 100  # only states placed on the boundary by bisection
    return invalid


def test_prefilter_is_active(scene: CollisionScene) -> None:
    assert scene._broadphase is not None


def test_prefilter_matches_exact_check_on_random_and_boundary_q(scene: CollisionScene) -> None:
    rng = np.random.default_rng(7)
    qs = [scene.model.random_q(rng) for _ in range(2000)] + _boundary_states(scene, rng, 300)
    invalid = _assert_same(scene, qs)
    # both answers occur, and the margin matters (states valid at 0 but not at 5 mm / 1 cm)
    assert 0 < invalid[0.0] < invalid[0.005] < invalid[0.01] < len(qs)


def test_prefilter_matches_with_held_object_and_allowed_pairs(
    world_kb, model: RobotModel, scene: CollisionScene
) -> None:
    scene.attach("vw:housing_1", coal.Box(0.08, 0.06, 0.05), Pose.from_xyz_quat([0, 0, 0.03]))
    scene.allow_contact("vw:housing_storage")
    rng = np.random.default_rng(11)
    qs = [model.random_q(rng) for _ in range(800)] + _boundary_states(scene, rng, 100)
    _assert_same(scene, qs)
    scene.detach(Pose.from_xyz_quat([0.4, 0.3, 0.8]))
    _assert_same(scene, qs[:300])


def test_degenerate_geometry_keeps_the_exact_check(model: RobotModel) -> None:
    where = model.base_pose.position + np.array([0.5, 0.0, 0.3])
    flat = CollisionScene(model, [("sheet", coal.Box(0.3, 0.3, 0.0), Pose.from_xyz_quat(where))])
    assert flat._broadphase is None  # a zero-volume AABB would never be checked
    q = model.ik(Pose.from_xyz_quat(where, DOWN), Q_HOME, name="sheet")
    assert not flat.is_valid(q) and not flat.is_valid_exact(q)
    assert CollisionScene(model)._broadphase is not None  # self pairs only


def test_link_hulls_shared_between_scenes(model: RobotModel, scene: CollisionScene) -> None:
    other = CollisionScene(model)
    assert all(a[4] is b[4] for a, b in zip(scene._links, other._links, strict=True))


@pytest.mark.parametrize("seed", [0, 3])
def test_paths_identical_with_and_without_prefilter(
    model: RobotModel, scene: CollisionScene, seed: int
) -> None:
    housing = scene.object_pose("vw:housing_3").position
    pre = Pose.from_xyz_quat(housing + np.array([0.0, 0.0, 0.12]), DOWN)
    goal = model.ik(pre, Q_HOME, name="vw:housing_3 pre-grasp")
    mid = (model.tcp(Q_HOME).position + pre.position) / 2
    scene.add_object("obstacle", coal.Box(0.15, 0.03, 0.15), Pose.from_xyz_quat(mid))
    # simplification is time-budgeted; give it ample time so both runs converge alike
    planner = MotionPlanner(model, scene, seed=seed, simplify_time=1.0)
    fast = planner.plan(Q_HOME, goal)
    checks = planner.last_stats["checks"]
    scene._broadphase = None  # exact all-pairs check
    exact = planner.plan(Q_HOME, goal)
    assert planner.last_stats["checks"] == checks
    assert exact.shape == fast.shape and np.array_equal(exact, fast)
