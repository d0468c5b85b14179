"""Shared planning fixtures: the example workcell's robot model and collision scene."""

from __future__ import annotations

import pytest

from fof_framework.kb import KnowledgeBase
from fof_framework.planning import CollisionScene, RobotModel
from fof_framework.resources import example_workcell


@pytest.fixture(scope="module")
def world_kb() -> KnowledgeBase:
    kb = KnowledgeBase()
    kb.load(example_workcell())
    return kb


@pytest.fixture(scope="module")
def model(world_kb: KnowledgeBase) -> RobotModel:
    return RobotModel(base_pose=world_kb.world_pose("vw:robot"))


@pytest.fixture
def scene(world_kb: KnowledgeBase, model: RobotModel) -> CollisionScene:
    return CollisionScene.from_kb(world_kb, model)
