"""Gripper waiting logic shared by the open_gripper and close_gripper primitives."""

from __future__ import annotations

from ..constants import HOLDING
from ..primitive import Primitive, Status

SETTLE_TIME = 0.1
"""Seconds the fingers must be still (or the object held) before a gripper motion ends."""


class GripperMotion(Primitive):
    """Command a normalised opening and wait until the fingers stop or hold an object."""

    width: float = 1.0
    timeout = 3.0

    def __init__(self, speed: float = 0.1, force: float = 40.0, **params: object):
        super().__init__(speed=speed, force=force, **params)
        self._elapsed = 0.0
        self._last_width: float | None = None
        self._still = 0
        self._holding = 0

    def initialise(self) -> None:
        self.robot.command_gripper(
            self.width, speed=self.params["speed"], force=self.params["force"]
        )

    def settled(self) -> bool:
        """True once the opening has not changed, or an object has been held, for 0.1 s.

        Holding counts because fingers squeezing a round object keep jittering by a few
        hundredths of a millimetre per tick although the grasp is complete.
        """
        self._elapsed += self.robot.dt
        state = self.robot.state()
        width = state.gripper_width
        if self._last_width is not None and abs(width - self._last_width) < 1e-4:
            self._still += 1
        else:
            self._still = 0
        closing = self.width < 1.0
        self._holding = self._holding + 1 if closing and state.grasp_status == HOLDING else 0
        self._last_width = width
        longest = max(self._still, self._holding) * self.robot.dt
        return self._elapsed > SETTLE_TIME and longest >= SETTLE_TIME

    def update(self) -> Status:
        return Status.SUCCESS if self.settled() else Status.RUNNING
