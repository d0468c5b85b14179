"""Every registered primitive conforms to the uniform primitive interface (static look;
tests/test_conformance.py ticks them on a robot)."""

from __future__ import annotations

import pytest

from fof_framework.conformance import check_primitive_class
from fof_framework.geometry import Pose
from fof_framework.primitive import FramePose, Primitive, PrimitiveRegistry, Status, resolve_target

REGISTRY = PrimitiveRegistry.discover()


def test_shipped_primitives_are_discovered() -> None:
    assert {"planned_motion", "cartesian_path", "open_gripper", "close_gripper"} <= set(
        REGISTRY.names()
    )


@pytest.mark.parametrize("name", REGISTRY.names())
def test_primitive_conforms(name: str) -> None:
    assert check_primitive_class(REGISTRY.get(name)) == []


def test_check_primitive_finds_problems() -> None:
    class Sloppy(Primitive):
        name = "Sloppy Name"

        def __init__(self, speed, *args):
            super().__init__()

    problems = check_primitive_class(Sloppy)
    assert any("snake_case" in p for p in problems)
    assert any("docstring" in p for p in problems)
    assert any("'reads'" in p for p in problems)
    assert any("override update" in p for p in problems)
    assert any("'speed' needs a type annotation" in p for p in problems)
    assert any("'args' must be passable by keyword" in p for p in problems)
    assert Status.SUCCESS.value == "success"


def test_frame_poses_resolve_through_the_kb_as_it_is_now(kb) -> None:
    offset = Pose.from_xyz_quat([0.0, 0.0, 0.1])
    target = FramePose(kb.iri("vw:housing_1"), offset, "above")
    assert str(target).endswith("housing_1 ∘ above")
    before = resolve_target(kb, target)
    assert before.is_close(kb.world_pose("vw:housing_1") @ offset)
    kb.place_on("vw:housing_1", "vw:hs_place_3")  # the frame moves: so does the target
    after = resolve_target(kb, target)
    assert after.is_close(
        kb.world_pose("vw:hs_place_3") @ kb.placement("vw:HousingDesign", "vw:hs_place_3") @ offset
    )
    assert not after.is_close(before)
    world = Pose.from_xyz_quat([0.1, 0.2, 0.3])
    assert resolve_target(kb, world) is world
