"""Pieces the shipped primitives share: joint-trajectory timing and following, gripper waits.

They live here, not in the executor, so that a primitive library depends on the primitive
contract and on these helpers only.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .constants import HOLDING
from .geometry import Pose, slerp
from .primitive import Primitive, Status
from .robot import RobotInterface

PANDA_MAX_JOINT_VELOCITY = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
"""Franka Panda joint velocity limits, rad/s."""

GRIPPER_SETTLE_TIME = 0.1
"""Seconds the fingers must be still (or the object held) before a gripper motion ends."""


def interpolate(a: Pose, b: Pose, step: float) -> list[Pose]:
    """Poses from ``a`` (exclusive) to ``b`` (inclusive), at most ``step`` m apart, slerped."""
    distance = float(np.linalg.norm(b.position - a.position))
    qa, qb = a.quaternion, b.quaternion
    if float(qa @ qb) < 0.0:
        qb = -qb
    angle = 2.0 * float(np.arccos(np.clip(abs(float(qa @ qb)), -1.0, 1.0)))
    n = max(1, int(np.ceil(max(distance / step, angle / 0.05))))
    poses = []
    for i in range(1, n + 1):
        s = i / n
        q = slerp(qa, qb, s)
        poses.append(Pose(a.position + s * (b.position - a.position), q))
    return poses


def joint_path(
    model: Any, q: NDArray, poses: Sequence[Pose], *, step: float, name: str
) -> tuple[NDArray, str | None]:
    """Joint positions along straight TCP lines through ``poses`` from the TCP at ``q``.

    IK is seeded from the previous point, so the motion stays continuous. Returns the
    joint path and ``None``, or what went wrong (an unreachable pose, or a joint jump near
    a singularity or a limit) naming ``name`` and the pose's index.
    """
    from .planning import UnreachableError

    current = model.tcp(q)
    joints = [np.asarray(q, float)]
    for index, target in enumerate(poses):
        for pose in interpolate(current, target, step):
            try:
                q_next = model.ik(pose, joints[-1], name=f"{name} #{index}", restarts=0)
            except UnreachableError as exc:
                return np.array(joints), str(exc)
            if np.abs(q_next - joints[-1]).max() > 0.3:
                return np.array(joints), (
                    f"{name} #{index}: the straight line needs a joint jump (near a "
                    "singularity or joint limit)"
                )
            joints.append(q_next)
        current = target
    return np.array(joints), None


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Piecewise-linear joint trajectory through ``waypoints`` (N, n) at ``times`` (N,).

    Each segment lasts as long as its slowest joint needs at ``velocity_scale`` of its
    limit, with a smooth (cosine) velocity profile per segment so the controller is not
    kicked at the corners.
    """

    waypoints: NDArray
    times: NDArray

    @classmethod
    def from_path(
        cls,
        path: NDArray,
        *,
        velocity_scale: float = 0.5,
        max_velocity: NDArray = PANDA_MAX_JOINT_VELOCITY,
        min_segment_time: float = 0.01,
    ) -> JointTrajectory:
        """Time-parameterise a joint path (N, n).

        Raises:
            ValueError: empty path, wrong width, or a velocity scale outside (0, 1].
        """
        waypoints = np.atleast_2d(np.asarray(path, dtype=float))
        if waypoints.shape[0] < 1 or waypoints.shape[1] != len(max_velocity):
            raise ValueError(f"joint path must be (N, {len(max_velocity)}), got {waypoints.shape}")
        if not 0.0 < velocity_scale <= 1.0:
            raise ValueError(f"velocity_scale must be in (0, 1], got {velocity_scale}")
        # A cosine profile peaks at pi/2 times its mean speed: budget for it.
        speed = max_velocity * velocity_scale / (np.pi / 2)
        steps = np.abs(np.diff(waypoints, axis=0))
        durations = np.maximum((steps / speed).max(axis=1, initial=0.0), min_segment_time)
        times = np.concatenate([[0.0], np.cumsum(durations)])
        return cls(waypoints, times)

    @cached_property
    def times_list(self) -> list[float]:
        """The knot times as a Python list (bisect on it is cheaper than numpy per sample)."""
        return [float(t) for t in self.times]

    @property
    def duration(self) -> float:
        """Total time in seconds."""
        return float(self.times[-1])

    def sample(self, t: float) -> NDArray:
        """Joint positions at time ``t`` (clamped to the ends)."""
        if t <= 0.0 or len(self.times) == 1:
            return np.array(self.waypoints[0], dtype=float)
        if t >= self.times[-1]:
            return np.array(self.waypoints[-1], dtype=float)
        i = bisect.bisect_right(self.times_list, t) - 1
        span = self.times[i + 1] - self.times[i]
        s = (t - self.times[i]) / span
        blend = 0.5 - 0.5 * np.cos(np.pi * s)
        return np.asarray(self.waypoints[i] + blend * (self.waypoints[i + 1] - self.waypoints[i]))


class JointFollower:
    """Feeds a :class:`JointTrajectory` to the joint position controller tick by tick.

    Succeeds once the trajectory has ended and every joint is within ``tolerance`` rad of
    the final waypoint; fails if that does not happen within ``settle_time`` seconds.
    """

    def __init__(
        self, trajectory: JointTrajectory, *, tolerance: float = 5e-3, settle_time: float = 1.5
    ) -> None:
        self.trajectory = trajectory
        self.tolerance = tolerance
        self.settle_time = settle_time
        self.elapsed = 0.0

    def tick(self, robot: RobotInterface) -> tuple[Status, str | None]:
        """Command the next set point; return the status and, on failure, the reason."""
        self.elapsed += robot.dt
        robot.command_joint_positions(self.trajectory.sample(self.elapsed))
        if self.elapsed < self.trajectory.duration:
            return Status.RUNNING, None
        error = float(np.abs(robot.state().joint_positions - self.trajectory.waypoints[-1]).max())
        if error <= self.tolerance:
            return Status.SUCCESS, None
        if self.elapsed > self.trajectory.duration + self.settle_time:
            return Status.FAILURE, (
                f"did not reach the end of the path: joint error {error:.4f} rad after "
                f"{self.settle_time} s of settling (blocked by contact?)"
            )
        return Status.RUNNING, None


class PoseFollower(Primitive):
    """Base of primitives that move the TCP along straight lines through poses they work
    out at their start (``cartesian_path``, ``dmp_motion``): IK along the lines
    (:func:`joint_path`), then a joint trajectory followed tick by tick.

    Subclasses implement :meth:`poses` (and may set ``self._error`` from it) and carry the
    ``target_name``, ``step`` and ``velocity_scale`` parameters.
    """

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        self._follower: JointFollower | None = None
        self._error: str | None = None

    def poses(self) -> list[Any]:
        """The TCP poses (world frame) to pass through, worked out at the start."""
        raise NotImplementedError

    def initialise(self) -> None:
        poses = self.poses()
        if self._error is not None:
            return
        joints, self._error = joint_path(
            self.motion.model,
            self.robot.state().joint_positions,
            poses,
            step=self.params["step"],
            name=self.params["target_name"],
        )
        if self._error is None:
            trajectory = JointTrajectory.from_path(
                joints, velocity_scale=self.params["velocity_scale"]
            )
            self._follower = JointFollower(trajectory)

    def update(self) -> Status:
        if self._error is not None:
            return self.fail(self._error)
        assert self._follower is not None
        status, reason = self._follower.tick(self.robot)
        return self.fail(reason) if status is Status.FAILURE and reason else status


class GripperMotion(Primitive):
    """Command a normalised opening and wait until the fingers stop or hold an object.

    A base for the gripper primitives: subclasses set :attr:`width` and their ``name``.
    """

    width: float = 1.0
    timeout = 3.0

    def __init__(self, speed: float = 0.1, force: float = 40.0, **params: Any) -> None:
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
        return self._elapsed > GRIPPER_SETTLE_TIME and longest >= GRIPPER_SETTLE_TIME

    def update(self) -> Status:
        return Status.SUCCESS if self.settled() else Status.RUNNING
