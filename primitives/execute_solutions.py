"""<execute_solutions>: run a learned solution pool with monitoring and switching
(thesis 7.2.4, Algorithm 7; execution module Eq. 7.1, monitoring Eq. 7.2)."""

from __future__ import annotations

import numpy as np

from fof_framework.constants import SAMPLE_RATE
from fof_framework.geometry import Pose
from fof_framework.learning.solutions.steps import command_of, scheduler_for
from fof_framework.primitive import Primitive, Status

GRIP_FORCE = 40.0
"""Finger force while the learned grasp status says "holding", N per finger."""


class ExecuteSolutions(Primitive):
    """Track the commands of Algorithm 7 at the model's rate (50 Hz) until it finishes.

    Every period the measured 15-D state ``[p, q, f, τ, g, h]`` goes to the scheduler,
    which monitors it against the running solution (Eq. 7.2, ε held for e steps) and
    returns the next commanded state: the pose set point and the wrench overlay of the
    impedance controller (Eq. 7.1; between two commands the set point is interpolated
    linearly), and the gripper feed-forward — the learned opening ``Y_g``, or closing
    with :data:`GRIP_FORCE` while the learned grasp status ``Y_h`` says holding. On an
    anomaly the scheduler switches to the closest state of another solution (Eqs.
    7.5–7.7) after an interpolated approach; with none left the primitive fails
    (``stop_on_error``) and the robot holds where it is, without the wrench overlay.

    Args: the ``learned_solutions`` step's parameters (``model``, ``model_sha256``,
        ``monitoring``, ``threshold``, ``consecutive``, ``nominal``).

    Outputs:
        status: ``finished`` / ``stop_on_error``; solution: the last solution run;
        switches: how many switches; trace: the scheduler's decisions (TraceEntry);
        log: per control step ``step``, ``solution``, ``phase`` (approach / execute),
        ``index`` (the solution's trajectory step, None in an approach), ``command``
        (15,), ``measured`` (15,), ``distance`` (D_M or None) — for the plots of
        Figs. 7.7–7.15.
    """

    name = "execute_solutions"
    reads = ("robot state", "wrist wrench", "gripper state")
    writes = ("impedance set point", "commanded wrench", "gripper opening")
    timeout = 600.0

    def initialise(self) -> None:
        start = self.robot.state().sample()
        self.scheduler = scheduler_for(self.params, start_state=start)
        self._period = 1.0 / SAMPLE_RATE
        self._clock = 0.0
        self._previous: np.ndarray = start.copy()
        self._command: np.ndarray = np.asarray(self.scheduler.command, dtype=float)
        self._index = self.scheduler.index
        self._gripper: float | None = None
        self.outputs.update(status="running", solution=self.scheduler.solution, switches=0)
        self.outputs["log"] = []
        self.outputs["trace"] = list(self.scheduler.trace)

    def update(self) -> Status:
        share = min(self._clock / self._period, 1.0)
        self._actuate((1.0 - share) * self._previous + share * self._command)
        self._clock += self.robot.dt
        if self._clock + 1e-9 < self._period:
            return Status.RUNNING
        self._clock -= self._period
        measured = self.robot.state().sample()
        decision = self.scheduler.step(measured)
        self.outputs["log"].append(
            {
                "step": decision.step,
                "solution": self.outputs["solution"],
                "phase": "approach" if self._index is None else "execute",
                "index": self._index,
                "command": self._command.copy(),
                "measured": measured,
                "distance": decision.distance,
            }
        )
        self.outputs["trace"] = list(self.scheduler.trace)
        self.outputs["switches"] = sum(e.kind == "switch" for e in self.scheduler.trace)
        self.outputs["status"] = decision.status
        if decision.status == "finished":
            return Status.SUCCESS
        if decision.status == "stop_on_error":
            event = decision.event
            assert event is not None
            return self.fail(
                f"anomaly in solution {self.outputs['solution']!r} at {event.time:.2f} s "
                f"(D_M {event.distance:.1f} > ε for {self.scheduler.consecutive} steps, "
                f"mostly {event.dominant}) and no other solution left to switch to"
            )
        self.outputs["solution"] = decision.solution
        assert decision.command is not None
        self._previous = self._command
        self._command = np.asarray(decision.command, dtype=float)
        self._index = decision.index
        return Status.RUNNING

    def _actuate(self, state: np.ndarray) -> None:
        position, quaternion, wrench, opening, grip = command_of(state)
        self.robot.command_impedance(Pose(position, quaternion), wrench)
        width = 0.0 if grip else opening
        if self._gripper is None or abs(width - self._gripper) > 1e-3:
            self.robot.command_gripper(width, 0.1, GRIP_FORCE)
            self._gripper = width

    def terminate(self, status: Status) -> None:
        # hold the measured pose without the wrench overlay (a sane resting mode)
        state = self.robot.state()
        self.robot.command_impedance(state.tcp_pose, None)


__all__ = ["ExecuteSolutions"]
