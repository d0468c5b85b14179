"""Every registered primitive conforms to the uniform primitive interface."""

from __future__ import annotations

import pytest

from fof_framework.primitive import Primitive, PrimitiveRegistry, Status, check_primitive

REGISTRY = PrimitiveRegistry.discover()


def test_shipped_primitives_are_discovered() -> None:
    assert {"planned_motion", "cartesian_path", "open_gripper", "close_gripper"} <= set(
        REGISTRY.names()
    )


@pytest.mark.parametrize("name", REGISTRY.names())
def test_primitive_conforms(name: str) -> None:
    assert check_primitive(REGISTRY.get(name)) == []


def test_check_primitive_finds_problems() -> None:
    class Sloppy(Primitive):
        name = "Sloppy Name"

        def __init__(self, speed, *args):
            super().__init__()

    problems = check_primitive(Sloppy)
    assert any("snake_case" in p for p in problems)
    assert any("docstring" in p for p in problems)
    assert any("'reads'" in p for p in problems)
    assert any("override update" in p for p in problems)
    assert any("'speed' needs a type annotation" in p for p in problems)
    assert any("'args' must be passable by keyword" in p for p in problems)
    assert Status.SUCCESS.value == "success"
