"""<close_gripper>: close the fingers; report the grasp status (thesis 8.1.3)."""

from __future__ import annotations

from typing import Any

from fof_framework.constants import HOLDING, MOVING
from fof_framework.primitive import Status
from fof_framework.primitive_support import GripperMotion

STATUS_WAIT = 1.0
"""How long the primitive waits, after the opening has settled, for a grasp status that
still says the fingers move (s). A finger that touches an off-centre object first pushes
it until the other finger arrives: the opening stays constant while both fingers still
move, and the gripper reports "moving", as a real gripper does until its fingers stop."""


class CloseGripper(GripperMotion):
    """Close the gripper until the fingers stop.

    Args:
        expect_object: fail when the fingers close on nothing (the object is missing
            where the KB says it is); the reason names ``object_name``.
        object_name: the artifact expected between the fingers.

    Outputs:
        grasp_status: −1 nothing held, 1 object held; gripper_width: final opening 0..1.
    """

    name = "close_gripper"
    reads = ("gripper state",)
    writes = ("gripper opening",)
    width = 0.0

    def __init__(
        self, expect_object: bool = True, object_name: str = "the object", **params: Any
    ) -> None:
        super().__init__(expect_object=expect_object, object_name=object_name, **params)

    _status_wait = 0.0

    def update(self) -> Status:
        if not self.settled():
            return Status.RUNNING
        state = self.robot.state()
        if state.grasp_status == MOVING and self._status_wait < STATUS_WAIT:
            self._status_wait += self.robot.dt
            return Status.RUNNING
        self.outputs["grasp_status"] = state.grasp_status
        self.outputs["gripper_width"] = state.gripper_width
        if self.params["expect_object"] and state.grasp_status != HOLDING:
            return self.fail(
                f"closed on nothing: expected {self.params['object_name']} between the fingers "
                f"(opening {state.gripper_width:.3f}, grasp status {state.grasp_status})"
            )
        return Status.SUCCESS
