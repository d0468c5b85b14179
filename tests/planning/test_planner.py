"""MotionPlanner: planning around an obstacle, dense re-check, determinism, errors."""

from __future__ import annotations

import coal
import numpy as np
import pytest

from fof_framework.geometry import Pose
from fof_framework.planning import Q_HOME, CollisionScene, MotionPlanner, PlanningError, RobotModel

DOWN = (1.0, 0.0, 0.0, 0.0)


@pytest.fixture
def blocked(
    world_kb, model: RobotModel, scene: CollisionScene
) -> tuple[CollisionScene, np.ndarray]:
    """Scene with a box between the home TCP and a pre-grasp above vw:housing_3."""
    housing = scene.object_pose("vw:housing_3").position
    pre = Pose.from_xyz_quat(housing + np.array([0.0, 0.0, 0.12]), DOWN)
    goal = model.ik(pre, Q_HOME, name="vw:housing_3 pre-grasp")
    mid = (model.tcp(Q_HOME).position + pre.position) / 2
    scene.add_object("obstacle", coal.Box(0.15, 0.03, 0.15), Pose.from_xyz_quat(mid))
    assert scene.is_valid(Q_HOME) and scene.is_valid(goal)
    line = np.linspace(Q_HOME, goal, 60)
    assert not all(scene.is_valid(q) for q in line)  # the straight joint path is blocked
    return scene, goal


def test_plan_around_obstacle(model: RobotModel, blocked) -> None:
    scene, goal = blocked
    planner = MotionPlanner(model, scene, seed=0)
    path = planner.plan(Q_HOME, goal)
    assert path.ndim == 2 and path.shape[1] == 7 and len(path) > 2
    assert np.allclose(path[0], Q_HOME) and np.allclose(path[-1], goal)
    assert np.max(np.abs(np.diff(path, axis=0))) <= np.radians(1.0) + 1e-9
    assert all(scene.is_valid(q, 0.01) for q in path)  # dense re-check is clean
    lower, upper = model.joint_limits()
    assert np.all(path >= lower - 1e-9) and np.all(path <= upper + 1e-9)
    again = MotionPlanner(model, scene, seed=0).plan(Q_HOME, goal)
    assert again.shape == path.shape and np.allclose(again, path)


@pytest.mark.parametrize("name", ["PRM", "BITstar"])
def test_other_planners(model: RobotModel, blocked, name: str) -> None:
    scene, goal = blocked
    path = MotionPlanner(model, scene, planner=name, timeout=5.0).plan(Q_HOME, goal)
    assert all(scene.is_valid(q, 0.01) for q in path)


def test_timeout_raises(model: RobotModel, blocked) -> None:
    scene, goal = blocked
    with pytest.raises(PlanningError, match=r"RRTConnect.*no exact solution"):
        MotionPlanner(model, scene, timeout=1e-6).plan(Q_HOME, goal)


def test_invalid_goal_names_colliding_pair(model: RobotModel, scene: CollisionScene) -> None:
    into_table = model.ik(Pose.from_xyz_quat([-0.25, 0.0, 0.70], DOWN), Q_HOME, name="table")
    with pytest.raises(PlanningError, match=r"goal invalid.*vw:table") as info:
        MotionPlanner(model, scene).plan(Q_HOME, into_table)
    assert "RRTConnect" in str(info.value)
    with pytest.raises(PlanningError, match="start invalid"):
        MotionPlanner(model, scene).plan(into_table, Q_HOME)


def test_plan_to_pose(model: RobotModel, blocked) -> None:
    scene, _goal = blocked
    housing = scene.object_pose("vw:housing_3").position
    target = Pose.from_xyz_quat(housing + np.array([0.0, 0.0, 0.12]), DOWN)
    path = MotionPlanner(model, scene).plan_to_pose(Q_HOME, target, "vw:housing_3 pre-grasp")
    assert np.linalg.norm(model.tcp(path[-1]).position - target.position) <= 1e-4


def test_unknown_planner() -> None:
    with pytest.raises(ValueError, match="unknown planner"):
        MotionPlanner(None, None, planner="Dijkstra")  # type: ignore[arg-type]
