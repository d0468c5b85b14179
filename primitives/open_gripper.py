"""<open_gripper>: open the fingers and wait until they stop (thesis 8.1.3)."""

from __future__ import annotations

from fof_framework.primitive_support import GripperMotion


class OpenGripper(GripperMotion):
    """Open the gripper fully (normalised width 1)."""

    name = "open_gripper"
    reads = ("gripper state",)
    writes = ("gripper opening",)
    width = 1.0
