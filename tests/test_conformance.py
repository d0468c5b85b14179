"""Every shipped skill and primitive runs through its contract; broken ones are caught."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pytest

from fof_framework.conformance import (
    CheckReport,
    KinematicRobot,
    check_library,
    check_skill,
    graspable_objects,
)
from fof_framework.kb import KnowledgeBase
from fof_framework.planning import MotionServices
from fof_framework.primitive import Primitive, PrimitiveCall, PrimitiveRegistry, Status
from fof_framework.resources import example_workcell
from fof_framework.skill import OutputSpec, Skill, SkillDeclaration, SkillPlan, SkillRegistry

# The kinematic robot has no person to pull (hand_over waits in vain) and inserts a peg
# without touching the bore wall (insert's contact search finds nothing): their
# primitives still run through the lifecycle, their effects are checked in the sim tests.
EFFECTS_NOT_REACHED = {"hand_over", "insert"}


def _example_kb() -> KnowledgeBase:
    kb = KnowledgeBase()
    kb.load(example_workcell())
    return kb


@pytest.fixture(scope="module")
def library() -> tuple[list[CheckReport], dict[str, list[str]]]:
    return check_library(SkillRegistry.default(), _example_kb)


def test_every_shipped_skill_conforms(library) -> None:
    reports, _ = library
    assert {r.name for r in reports} == set(SkillRegistry.default().names())
    for report in reports:
        assert report.ok, f"{report.name}: {report.problems}\n" + "\n".join(report.notes)


def test_effects_are_exercised_where_the_kinematic_robot_can_reach_them(library) -> None:
    reports, _ = library
    reached = {r.name for r in reports if r.effects_checked}
    assert reached == set(SkillRegistry.default().names()) - EFFECTS_NOT_REACHED


def test_every_shipped_primitive_conforms_and_is_ticked(library) -> None:
    _, primitives = library
    assert set(primitives) == set(PrimitiveRegistry.discover().names())
    assert {name: problems for name, problems in primitives.items() if problems} == {}


# --------------------------------------------------------------------- broken skills


class _Stateful(Skill[SkillPlan]):
    """Stashes what its effects need on itself (the contract forbids it)."""

    declaration = SkillDeclaration("stateful", "Stateful", "", "fof:MoveSkill")

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        self.remembered = kb.robot()
        return SkillPlan(params=params, calls=())


class _ListReturner(Skill[SkillPlan]):
    """Returns a list of calls instead of a plan."""

    declaration = SkillDeclaration("lister", "Lister", "", "fof:MoveSkill")

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        return [PrimitiveCall("open_gripper")]  # type: ignore[return-value]


class _Crasher(Skill[SkillPlan]):
    """Fails with a TypeError instead of a SkillError."""

    declaration = SkillDeclaration("crasher", "Crasher", "", "fof:MoveSkill")

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        return SkillPlan(params=params, calls=(PrimitiveCall("cartesian_move", {"speed": 0.1}),))


class _Undeclared(Skill[SkillPlan]):
    """Produces an output its declaration does not have."""

    declaration = SkillDeclaration(
        "undeclared",
        "Undeclared",
        "",
        "fof:MoveSkill",
        outputs=(OutputSpec("count", "int", "Count"),),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        return SkillPlan(params=params, calls=(PrimitiveCall("open_gripper", {}, "open"),))

    def effects(
        self, plan: SkillPlan, kb: KnowledgeBase, outputs: Mapping[str, Any]
    ) -> dict[str, Any]:
        return {"count": "three", "extra": 1}


@pytest.mark.parametrize(
    ("cls", "message"),
    [
        (_Stateful, "stored state on the skill"),
        (_ListReturner, "returned list, not a SkillPlan"),
        (_Crasher, "cannot be built from the plan's parameters"),
        (_Undeclared, "produced outputs ['count', 'extra']"),
    ],
)
def test_broken_skills_are_reported(cls: type[Skill[Any]], message: str) -> None:
    report = check_skill(cls, _example_kb(), validate=False)
    assert not report.ok
    assert any(message in p for p in report.problems), report.problems


def test_a_wrongly_typed_output_is_reported() -> None:
    report = check_skill(_Undeclared, _example_kb(), validate=False)
    assert any("output 'count' is str 'three', declared int" in p for p in report.problems)


class _Sulky(Primitive):
    """Returns a string from update()."""

    name = "sulky"
    reads = ("nothing",)
    writes = ("nothing",)

    def update(self) -> Status:
        return "done"  # type: ignore[return-value]


class _UsesSulky(Skill[SkillPlan]):
    """Calls the sulky primitive."""

    declaration = SkillDeclaration("uses_sulky", "Uses sulky", "", "fof:MoveSkill")

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> SkillPlan:
        return SkillPlan(params=params, calls=(PrimitiveCall("sulky"),))


def test_a_primitive_that_breaks_the_tick_contract_is_reported() -> None:
    primitives = PrimitiveRegistry.discover()
    primitives.register(_Sulky)
    report = check_skill(_UsesSulky, _example_kb(), primitives=primitives, validate=False)
    assert any("sulky.update() returned 'done', not a Status" in p for p in report.problems)


def test_the_kinematic_robot_feels_contact_and_holds_what_it_grasps() -> None:
    kb = _example_kb()
    motion = MotionServices.for_kb(kb)
    robot = KinematicRobot(motion, graspable=graspable_objects(kb))
    assert "vw:housing_1" in robot.graspable and "vw:valve/handle" in robot.graspable
    assert "vw:table" not in robot.graspable
    start = robot.state()
    assert start.grasp_status == -1 and start.gripper_width == 1.0
    assert not any(start.wrench)
    # straight down onto the table below the TCP: a contact force builds up
    tcp = start.tcp_pose
    table_top = kb.world_pose("vw:table").position[2] + 0.375
    for z in [tcp.position[2] - 0.01 * k for k in range(1, 200)]:
        target = type(tcp)([tcp.position[0], tcp.position[1], z], tcp.quaternion)
        robot.command_impedance(target)
        robot.step()
        if any(robot.state().wrench):
            break
    state = robot.state()
    assert abs(state.tcp_pose.position[2] - table_top) < 0.1
    assert state.wrench[2] < 0.0  # pressing down: the tool pushes the table down
    robot.command_gripper(0.0)
    assert robot.state().grasp_status == -1  # nothing between the fingers


def test_the_check_leaves_the_kb_as_it_was() -> None:
    # place needs the gripper to hold something: the search puts the KB into that state
    # inside a transaction and must undo it, also when it stops early.
    kb = _example_kb()
    before = set(kb.abox())
    report = check_skill(SkillRegistry.default().skill_class("place"), kb, validate=False)
    assert report.ok and "holding" in report.notes[0]
    assert set(kb.abox()) == before
    assert kb.held_artifact("vw:gripper") is None
