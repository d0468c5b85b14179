"""<wait_for_pull>: hold the current pose until a person pulls or touches (thesis 4.1.3)."""

from __future__ import annotations

import numpy as np

from fof_framework.constants import FORCE_THRESHOLD
from fof_framework.geometry import Pose
from fof_framework.primitive import Primitive, Status

SETTLE_TIME = 0.1
"""Seconds after the start during which readings are ignored (controller switch-over)."""

SUSTAIN_TIME = 0.05
"""Seconds the force must stay above the threshold (rejects single-tick spikes)."""

POSITION_STIFFNESS = 1500.0
"""Translational stiffness of the hold, N/m (the controller default)."""


class WaitForPull(Primitive):
    """Hold the TCP pose with the impedance controller until an external force appears.

    The external force is the larger of the measured wrist force ‖f‖ and the force the
    impedance spring holds against, K · ‖x − x_d‖ (the controller's deflection as a force
    estimate: a pull on a *held* object reaches the arm through the grasp, which a
    contact-based wrist sensor model does not see). The primitive succeeds once it stays
    above ``threshold`` for 50 ms and fails after ``timeout`` s: "nobody pulled (‖f‖ ≤ …
    N within … s)". The hold continues afterwards.

    Args:
        threshold: pull/touch force, N.
        timeout: how long to wait, s.

    Outputs:
        pull_force: the estimated external force when it was detected, N;
        pull_direction: unit vector of the force the environment exerts on the tool.
    """

    name = "wait_for_pull"
    reads = ("robot TCP pose", "wrist wrench")
    writes = ("impedance set point",)
    timeout = 600.0

    def __init__(self, threshold: float = FORCE_THRESHOLD, timeout: float = 30.0) -> None:
        if threshold <= 0.0 or timeout <= 0.0:
            raise ValueError(
                f"wait_for_pull: threshold and timeout must be positive ({threshold}, {timeout})"
            )
        super().__init__(threshold=float(threshold), timeout=float(timeout))
        self.timeout = float(timeout) + 1.0  # the executor's limit comes after our own
        self._hold: Pose | None = None
        self._elapsed = 0.0
        self._above = 0.0

    def initialise(self) -> None:
        self._hold = self.robot.state().tcp_pose
        self.outputs["pull_force"] = 0.0

    def external_force(self) -> np.ndarray:
        """Estimated force of the environment on the tool (3,), N."""
        assert self._hold is not None
        state = self.robot.state()
        measured = -np.asarray(state.wrench[:3], dtype=float)
        deflection = POSITION_STIFFNESS * (state.tcp_pose.position - self._hold.position)
        return measured if np.linalg.norm(measured) >= np.linalg.norm(deflection) else deflection

    def update(self) -> Status:
        assert self._hold is not None
        self.robot.command_impedance(self._hold)
        self._elapsed += self.robot.dt
        force = self.external_force()
        magnitude = float(np.linalg.norm(force))
        if self._elapsed > SETTLE_TIME and magnitude > self.params["threshold"]:
            self._above += self.robot.dt
            if self._above >= SUSTAIN_TIME:
                self.outputs["pull_force"] = magnitude
                self.outputs["pull_direction"] = force / magnitude
                return Status.SUCCESS
        else:
            self._above = 0.0
        if self._elapsed >= self.params["timeout"]:
            return self.fail(
                f"nobody pulled (‖f‖ ≤ {self.params['threshold']:.1f} N within "
                f"{self.params['timeout']:.1f} s)"
            )
        return Status.RUNNING


__all__ = ["WaitForPull"]
