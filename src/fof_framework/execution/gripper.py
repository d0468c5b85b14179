"""Gripper waiting logic shared by the open_gripper and close_gripper primitives."""

from __future__ import annotations

from fof_framework.primitive import Primitive, Status


class GripperMotion(Primitive):
    """Command a normalised opening and wait until the fingers stop."""

    width: float = 1.0
    timeout = 3.0

    def __init__(self, speed: float = 0.1, force: float = 40.0, **params: object):
        super().__init__(speed=speed, force=force, **params)
        self._elapsed = 0.0
        self._last_width: float | None = None
        self._still = 0

    def initialise(self) -> None:
        self.robot.command_gripper(
            self.width, speed=self.params["speed"], force=self.params["force"]
        )

    def settled(self) -> bool:
        """True once the opening has not changed for 0.1 s (after at least 0.1 s)."""
        self._elapsed += self.robot.dt
        width = self.robot.state().gripper_width
        if self._last_width is not None and abs(width - self._last_width) < 1e-4:
            self._still += 1
        else:
            self._still = 0
        self._last_width = width
        return self._elapsed > 0.1 and self._still * self.robot.dt >= 0.1

    def update(self) -> Status:
        return Status.SUCCESS if self.settled() else Status.RUNNING
