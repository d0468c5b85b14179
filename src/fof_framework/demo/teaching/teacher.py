"""A scripted, human-like teacher for simulated kinesthetic teaching (thesis 1.4.1, 3.1).

A person guiding a compliant robot is emulated by commanding the robot's Cartesian
impedance controller (thesis Eq. 7.1) once per control period: the impedance set point
follows the teacher's hand (minimum-jerk segments between via points, a per-demonstration
speed factor, physiological tremor, occasional hesitations) and the wrench overlay is the
force the teacher pushes with (a set point with slow drift and noise). The robot's state
is recorded every control period (50 Hz, ``dt`` = 0.02 s, the wrench averaged over the
physics sub-steps) as a real robot would record it (thesis Eq. 3.3), plus sensor noise.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...constants import SAMPLE_RATE
from ...geometry import TOOL_DOWN, Pose, slerp
from ...robot import RobotState
from ...sim.panda import PybulletRobot
from ...sim.world import SimWorld
from ..model import Demonstration, segments_from_labels
from .sensor import SensorSetup

SOURCE = "teaching-sim"
"""``Demonstration.source`` of simulated teaching."""

FREE_STIFFNESS = np.array([1500.0, 1500.0, 1500.0, 60.0, 60.0, 60.0])
"""Impedance while the teacher moves the robot freely [N/m ×3, Nm/rad ×3]."""

FORCE_FEEL_TIME = 0.3
"""Time constant of the teacher's force correction by feel, s (human haptic reaction)."""

FREE_DAMPING = np.array([120.0, 120.0, 120.0, 0.8, 0.8, 0.8])
"""Damping D of Eq. 7.1 used by the teacher (about critical for the Panda's arm)."""


def minimum_jerk(u: ArrayLike) -> NDArray[np.float64]:
    """The 5th-order minimum-jerk profile s(u) = 10u³ − 15u⁴ + 6u⁵ on u ∈ [0, 1]."""
    x = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))


@dataclass(frozen=True)
class Move:
    """One segment of a teacher's motion: reach a via point in ``duration`` seconds.

    Attributes:
        position: TCP via point (3,), world, m.
        duration: nominal duration (before the speed factor), s.
        force: desired tool-on-environment force (3,) at the end of the move, N; the force
            set point blends from the previous move's with the same minimum-jerk profile.
        stiffness: impedance K during the move, diagonal (6,) in world axes or a (6, 6)
            matrix (``None``: :data:`FREE_STIFFNESS`).
        damping: impedance D, like ``stiffness`` (``None``: :data:`FREE_DAMPING`).
        label: ground-truth label of the samples of this move (``None``: unlabelled).
        hesitate: whether the teacher may pause briefly after this move.
        orientation: TCP quaternion (x, y, z, w) at the end of the move, default pointing
            down; it is slerped from the previous move's with the same profile.
        regulate: whether the teacher corrects the pushing force by feel (a slow integral
            action on the felt force along the desired force, time constant
            :data:`FORCE_FEEL_TIME`, bounded to ±50 % of the set point).
    """

    position: NDArray
    duration: float
    force: NDArray = field(default_factory=lambda: np.zeros(3))
    stiffness: NDArray | None = None
    label: str | None = None
    damping: NDArray | None = None
    hesitate: bool = False
    orientation: NDArray = field(default_factory=lambda: np.asarray(TOOL_DOWN, dtype=float))
    regulate: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", np.asarray(self.position, dtype=float).reshape(3))
        object.__setattr__(self, "force", np.asarray(self.force, dtype=float).reshape(3))
        for name in ("stiffness", "damping"):
            gains = getattr(self, name)
            if gains is not None:
                gains = np.asarray(gains, dtype=float)
                if gains.shape not in ((6,), (6, 6)):
                    raise ValueError(
                        f"move {name} must have shape (6,) or (6, 6), got {gains.shape}"
                    )
                object.__setattr__(self, name, gains)
        if not self.duration > 0.0:
            raise ValueError(f"move duration must be positive, got {self.duration}")


class Trajectory(Protocol):
    """The moves :meth:`Teacher.guide` executes: a list, or moves generated while it runs.

    Only the first move must be known in advance (its label is that of sample 0); the
    others are taken one at a time, so each may depend on the robot's state after the
    previous one (:class:`~fof_framework.demo.teaching.contour.GeneratedMoves`). An empty
    trajectory is falsy.
    """

    def __getitem__(self, index: int, /) -> Move: ...

    def __iter__(self) -> Iterator[Move]: ...


class HumanMotion:
    """Human imperfections, drawn once per demonstration from a seeded generator.

    Args:
        rng: numpy Generator (all randomness comes from it).
        speed: speed factor (durations are divided by it); drawn from U(0.8, 1.25) if
            ``None``.
        tremor: tremor amplitude, m (≈ 0.5 mm); ``None``: U(0.3, 0.7) mm.
        hesitation_probability: chance of a short pause after a move that allows one.
        force_drift: relative amplitude bound of the slow force drift (0.1 = ±10 %); the
            demonstration's drift amplitude is 50–100 % of it.
        force_noise: relative force noise (standard deviation, low-pass filtered).
    """

    def __init__(
        self,
        rng: np.random.Generator,
        *,
        speed: float | None = None,
        tremor: float | None = None,
        hesitation_probability: float = 0.3,
        force_drift: float = 0.1,
        force_noise: float = 0.015,
    ) -> None:
        self.rng = rng
        self.speed = float(rng.uniform(0.8, 1.25) if speed is None else speed)
        self.tremor = float(rng.uniform(3e-4, 7e-4) if tremor is None else tremor)
        self.hesitation_probability = float(hesitation_probability)
        # tremor: three sinusoids per axis in the 8–12 Hz band with random phases
        self._tremor_f = rng.uniform(8.0, 12.0, size=(3, 3))
        self._tremor_phase = rng.uniform(0.0, 2 * np.pi, size=(3, 3))
        self._tremor_w = rng.uniform(0.5, 1.0, size=(3, 3))
        self._tremor_w /= np.sqrt((self._tremor_w**2).sum(axis=1, keepdims=True) / 2.0)
        # slow force drift: two sinusoids of 0.1–0.5 Hz, bounded by force_drift
        amp = rng.uniform(0.3, 1.0, size=2)
        self._drift_a = force_drift * rng.uniform(0.5, 1.0) * amp / amp.sum()
        self._drift_f = rng.uniform(0.1, 0.5, size=2)
        self._drift_phase = rng.uniform(0.0, 2 * np.pi, size=2)
        self.force_noise = float(force_noise)
        self._noise_state = 0.0

    def duration(self, nominal: float) -> float:
        """Actual duration of a move of ``nominal`` seconds."""
        return nominal / self.speed

    def tremor_offset(self, t: float) -> NDArray:
        """Band-limited tremor displacement (3,) at time ``t``, m (RMS ≈ ``tremor``)."""
        phases = 2 * np.pi * self._tremor_f * t + self._tremor_phase
        return self.tremor * (self._tremor_w * np.sin(phases)).sum(axis=1) / np.sqrt(3.0)

    def hesitation(self) -> float:
        """Length of a pause the teacher makes now (0 most of the time), s."""
        if self.rng.random() < self.hesitation_probability:
            return float(self.rng.uniform(0.1, 0.3))
        return 0.0

    def force_factor(self, t: float) -> float:
        """Multiplicative force regulation error at ``t``: slow drift (±10 %) + noise."""
        drift = float(
            (self._drift_a * np.sin(2 * np.pi * self._drift_f * t + self._drift_phase)).sum()
        )
        # first-order filtered noise (a hand does not jitter its force white)
        self._noise_state = 0.8 * self._noise_state + 0.6 * float(self.rng.normal())
        return 1.0 + drift + self.force_noise * self._noise_state


class Teacher:
    """Guides a robot through :class:`Move` s and records the demonstration at 50 Hz.

    Args:
        world: the :class:`~fof_framework.sim.world.SimWorld` (kept for the skill scripts).
        robot: the simulated robot, commanded only through the
            :class:`~fof_framework.robot.RobotInterface` (``dt`` must be 0.02 s); its
            world's physics step is recorded as the ``physics_rate`` attribute.
        rng: numpy Generator; the teacher's :class:`HumanMotion` and the sensor noise
            are drawn from it.
        human: the teacher's imperfections (drawn from ``rng`` when ``None``).
        force_sigma, torque_sigma: standard deviations of the Gaussian noise added to the
            recorded force (N) and torque (Nm), the wrist sensor's noise, when no
            ``sensor`` is given.
        sensor: the wrist sensor's setup (:class:`~.sensor.SensorSetup`: noise, bias,
            drift, payload error, filter, sample jitter); its draw is recorded in the
            attributes.
        stiffness_scale: factor on every move's impedance stiffness (the damping scales
            with its square root, keeping the damping ratio): how stiff the teaching
            mode of this robot is set.
        style: name of the teaching style, recorded as the ``teacher`` attribute.
    """

    def __init__(
        self,
        world: SimWorld,
        robot: PybulletRobot,
        rng: np.random.Generator,
        *,
        human: HumanMotion | None = None,
        force_sigma: float = 0.2,
        torque_sigma: float = 0.02,
        sensor: SensorSetup | None = None,
        stiffness_scale: float = 1.0,
        style: str | None = None,
    ) -> None:
        if abs(robot.dt * SAMPLE_RATE - 1.0) > 1e-9:
            raise ValueError(f"the robot's control period must be 0.02 s, got {robot.dt}")
        self.world = world
        self.robot = robot
        self.rng = rng
        self.human = HumanMotion(rng) if human is None else human
        if sensor is None:
            sensor = SensorSetup.noise_only(force_sigma, torque_sigma)
        self.sensor = sensor
        if not stiffness_scale > 0.0:
            raise ValueError(f"stiffness_scale must be positive, got {stiffness_scale}")
        self.stiffness_scale = float(stiffness_scale)
        self.style = style

    def guide(
        self,
        trajectory: Trajectory,
        *,
        label: str | None = None,
        tool: str | None = None,
        environment: str | None = None,
        name: str | None = None,
        attributes: dict | None = None,
        on_sample: Callable[[int, RobotState], None] | None = None,
    ) -> Demonstration:
        """Execute ``trajectory`` from the robot's current TCP and record every period.

        Per control period the impedance set point is the minimum-jerk interpolation
        between via points plus tremor, and the wrench overlay the blended force set point
        times the teacher's force factor. Sample 0 is the state before the first command.

        Args:
            label: KROCO class of the whole demonstration.
            on_sample: called as ``on_sample(i, state)`` after sample ``i`` is read
                (e.g. to compare with the simulator's contact forces).

        Returns:
            The recorded demonstration (source :data:`SOURCE`) with per-move segments.
        """
        robot, human = self.robot, self.human
        dt = robot.dt
        state = robot.state()
        rows = [state.sample()]
        labels: list[str | None] = [trajectory[0].label if trajectory else None]
        if on_sample is not None:
            on_sample(0, state)
        start = state.tcp_pose.position.copy()
        start_orientation = state.tcp_pose.quaternion.copy()
        force = np.zeros(3)
        correction = 0.0  # the teacher's felt-force correction along the set point, N
        t = 0.0
        for move in trajectory:
            stiffness = FREE_STIFFNESS if move.stiffness is None else move.stiffness
            damping = FREE_DAMPING if move.damping is None else move.damping
            if self.stiffness_scale != 1.0:
                stiffness = stiffness * self.stiffness_scale
                damping = damping * np.sqrt(self.stiffness_scale)
            steps = max(1, round(human.duration(move.duration) / dt))
            pause = human.hesitation() if move.hesitate else 0.0
            total = steps + round(pause / dt)
            for k in range(1, total + 1):
                s = float(minimum_jerk(min(k / steps, 1.0)))
                t += dt
                position = start + s * (move.position - start) + human.tremor_offset(t)
                orientation = slerp(start_orientation, move.orientation, s)
                f = (force + s * (move.force - force)) * human.force_factor(t)
                magnitude = float(np.linalg.norm(f))
                steady = k >= steps or np.array_equal(force, move.force)
                if move.regulate and magnitude > 0.5 and steady:
                    felt = float(state.wrench[:3] @ f) / magnitude
                    correction += dt / FORCE_FEEL_TIME * (magnitude - felt)
                    correction = float(np.clip(correction, -0.5 * magnitude, 0.5 * magnitude))
                    f = f * (1.0 + correction / magnitude)
                elif not (move.regulate and magnitude > 0.5):
                    correction *= 0.5
                wrench = np.concatenate([f, np.zeros(3)])
                robot.command_impedance(Pose(position, orientation), wrench, stiffness, damping)
                robot.step()
                state = robot.state()
                rows.append(state.sample())
                labels.append(move.label)
                if on_sample is not None:
                    on_sample(len(rows) - 1, state)
            start, force, start_orientation = move.position, move.force, move.orientation
        data = self.sensor.apply(np.array(rows), self.rng)
        segments = segments_from_labels(labels)
        recorded: dict[str, object] = {
            "physics_rate": round(1.0 / robot.world.time_step),
            **self.sensor.attributes,
        }
        recorded["stiffness_scale"] = self.stiffness_scale
        if self.style is not None:
            recorded["teacher"] = self.style
        return Demonstration(
            data,
            sample_rate=SAMPLE_RATE,
            name=name,
            source=SOURCE,
            tool=tool,
            environment=environment,
            attributes={**recorded, **(attributes or {})},
            label=label,
            segments=segments,
        )


__all__ = [
    "FREE_DAMPING",
    "FREE_STIFFNESS",
    "SOURCE",
    "HumanMotion",
    "Move",
    "Teacher",
    "Trajectory",
    "minimum_jerk",
]
