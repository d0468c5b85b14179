"""The shipped primitives' behaviour, ticked by the executor on the kinematic robot (fast,
no physics; the pybullet tests run them against real contacts)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fof_framework.conformance import KinematicRobot, graspable_objects
from fof_framework.constants import HOLDING, MOVING, NO_OBJECT
from fof_framework.execution.executor import Executor
from fof_framework.geometry import TOOL_DOWN, Pose
from fof_framework.kb import KnowledgeBase
from fof_framework.planning import MotionServices
from fof_framework.primitive import FramePose, PrimitiveCall
from fof_framework.robot import RobotState


@pytest.fixture
def executor(kb: KnowledgeBase) -> Executor:
    motion = MotionServices.for_kb(kb)
    return Executor(kb, KinematicRobot(motion, graspable=graspable_objects(kb)), motion)


def _above(kb: KnowledgeBase, entity: str, height: float) -> Pose:
    return Pose(kb.world_pose(entity).position + np.array([0.0, 0.0, height]), TOOL_DOWN)


def test_planned_motion_resolves_a_frame_pose_when_it_starts(kb, executor) -> None:
    offset = Pose.from_xyz_quat([0.0, 0.0, 0.15], TOOL_DOWN)  # 15 cm above, tool down
    target = FramePose(kb.iri("vw:housing_1"), offset, "above")
    record, primitive = executor.run_primitive(
        PrimitiveCall("planned_motion", {"target": target, "target_name": "above the housing"})
    )
    assert record.outcome == "success", record.reason
    tcp = executor.robot.state().tcp_pose
    assert tcp.is_close(kb.world_pose("vw:housing_1") @ offset, atol=5e-3)
    assert primitive.outputs["waypoints"] >= 2


def test_cartesian_move_stops_at_the_first_contact(kb, executor) -> None:
    executor.run_primitive(
        PrimitiveCall("planned_motion", {"target": _above(kb, "vw:ink_pad", 0.05)})
    )
    record, primitive = executor.run_primitive(
        PrimitiveCall(
            "cartesian_move",
            {
                "target": _above(kb, "vw:ink_pad", -0.05),
                "target_name": "through the pad",
                "speed": 0.02,
                "stop_on_contact": True,
                "force_threshold": 1.0,
            },
        )
    )
    assert record.outcome == "success", record.reason
    contact = primitive.outputs["contact_pose"]
    assert contact is not None and np.linalg.norm(primitive.outputs["contact_wrench"][:3]) > 1.0
    top = kb.world_pose("vw:ink_pad").position[2]
    assert contact.position[2] > top - 0.01  # it stopped at the pad, not 5 cm into it


def test_cartesian_move_without_contact_fails_naming_the_target(kb, executor) -> None:
    record, _ = executor.run_primitive(
        PrimitiveCall(
            "cartesian_move",
            {
                "target": executor.robot.state().tcp_pose,
                "target_name": "thin air",
                "stop_on_contact": True,
            },
        )
    )
    assert record.outcome == "failure" and record.reason == "no contact along the path to thin air"


def test_close_gripper_on_nothing_fails_when_an_object_is_expected(executor) -> None:
    record, _ = executor.run_primitive(
        PrimitiveCall("close_gripper", {"object_name": "vw:housing_1"})
    )
    assert record.outcome == "failure"
    assert "closed on nothing: expected vw:housing_1 between the fingers" in record.reason
    record, primitive = executor.run_primitive(
        PrimitiveCall("close_gripper", {"expect_object": False})
    )
    assert record.outcome == "success" and primitive.outputs["grasp_status"] == -1


class _PushingFingers(KinematicRobot):
    """A gripper whose fingers stop at the object's width but report "moving" for
    ``moving_for`` seconds (a finger pushing an off-centre object until the other one
    arrives), then holding."""

    def __init__(self, *args, moving_for: float, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.moving_for = moving_for
        self._closed_at: float | None = None

    def command_gripper(self, width: float, speed: float = 0.1, force: float = 20.0) -> None:
        if width < self._width and self._closed_at is None:
            self._closed_at = self._time
        self._width = min(max(width, 0.75), self._width)

    def state(self) -> RobotState:
        state = super().state()
        pushing = self._closed_at is not None and self._time - self._closed_at < self.moving_for
        status = MOVING if pushing else HOLDING if self._closed_at is not None else NO_OBJECT
        return dataclasses.replace(state, grasp_status=status)


@pytest.mark.parametrize(("moving_for", "outcome"), [(0.6, "success"), (5.0, "failure")])
def test_close_gripper_waits_for_fingers_that_still_push_the_object(
    kb, moving_for: float, outcome: str
) -> None:
    motion = MotionServices.for_kb(kb)
    robot = _PushingFingers(motion, moving_for=moving_for)
    record, primitive = Executor(kb, robot, motion).run_primitive(
        PrimitiveCall("close_gripper", {"object_name": "the box"})
    )
    assert record.outcome == outcome, record.reason
    if outcome == "success":
        assert primitive.outputs["grasp_status"] == HOLDING
    else:
        assert "closed on nothing: expected the box" in record.reason
        assert "grasp status 0" in record.reason


def test_motion_force_path_reports_its_largest_force(kb, executor) -> None:
    executor.run_primitive(
        PrimitiveCall("planned_motion", {"target": _above(kb, "vw:ink_pad", 0.05)})
    )
    executor.run_primitive(
        PrimitiveCall(
            "cartesian_move",
            {"target": _above(kb, "vw:ink_pad", -0.05), "stop_on_contact": True},
        )
    )
    hold = executor.robot.state().tcp_pose
    wrenches = np.zeros((20, 6))
    wrenches[:, 2] = -8.0  # pressing down with 8 N (ideal force control in contact)
    record, primitive = executor.run_primitive(
        PrimitiveCall("motion_force_path", {"poses": [hold] * 20, "wrenches": wrenches})
    )
    assert record.outcome == "success", record.reason
    assert primitive.outputs["max_force"] == pytest.approx(8.0)


def test_wait_for_pull_times_out_with_a_reason(executor) -> None:
    record, _ = executor.run_primitive(
        PrimitiveCall("wait_for_pull", {"threshold": 5.0, "timeout": 0.3})
    )
    assert record.outcome == "failure"
    assert record.reason == "nobody pulled (‖f‖ ≤ 5.0 N within 0.3 s)"


def test_bad_primitive_parameters_fail_before_anything_moves(executor) -> None:
    before = executor.robot.state().joint_positions
    record, _ = executor.run_primitive(
        PrimitiveCall("cartesian_move", {"target": Pose.identity(), "speed": -1.0})
    )
    assert record.outcome == "failure" and "speed must be positive" in record.reason
    np.testing.assert_array_equal(executor.robot.state().joint_positions, before)
