"""Synthetic demonstrations of the box staple task of thesis Fig. 6.5/6.6 (numpy only).

Boxes are 0.1 m cubes on a table (z = 0) at four locations: column 1 at x = 0.4, column 2
at x = 0.5 (y = 0), rows 1 and 2. The robot starts at HOME (x = 0.8) and, per trial:

1. touches the bottom row horizontally, moving in −x until it meets the first box face
   (HE0: column 2's face x = 0.55 when p21 is there, else column 1's x = 0.45);
2. touches the top of that column vertically, moving in −z (HE1: z = 0.2 for two boxes,
   0.1 for one);
3. grasps the top box 5 cm below its top (GC), 4. places it at the fixed PLACE (GO),
5. returns HOME (MO).

Demonstration A (Fig. 6.6): boxes p11, p21, p22 — face 0.55, column 2, top 0.2.
Demonstration B: box p11 only — face 0.45, column 1, top 0.1.

The touch is a compliant contact (stiffness :data:`STIFFNESS`, 15 mm deep, 30 N): the
force the tool exerts on the box (this project's Eq. 3.3 sign: pushing in −x reads
f_x < 0), with the torque τ = r × f about a sensor :data:`LEVER` above the fingertip.
The robot stops (min-jerk rest to rest) at every way point and stands still while the
gripper moves, so the pre-processing has waiting times to cut.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fof_framework.learning.exploration import ExplorationTaskLearner

RATE = 50.0
HOME = np.array([0.8, 0.0, 0.3])
PLACE = np.array([0.3, 0.3, 0.1])
STIFFNESS = 2000.0
"""N/m; 15 mm deep gives 30 N."""
DEPTH = 0.015
LEVER = np.array([0.0, 0.0, -0.15])
"""From the sensor to the fingertip (the contact point), m."""
GRASP_BELOW_TOP = 0.05
HELD_OPENING = 0.5
QUAT = np.array([1.0, 0.0, 0.0, 0.0])
"""Gripper pointing down (x, y, z, w): 180° about x."""


@dataclass(frozen=True)
class Layout:
    """Where the touches of one trial meet the boxes."""

    face: float  # x of the first box face in the bottom row
    column: float  # x of that column
    top: float  # z of the column's top


LAYOUT_A = Layout(face=0.55, column=0.5, top=0.2)  # boxes p11, p21, p22
LAYOUT_B = Layout(face=0.45, column=0.4, top=0.1)  # box p11
LAYOUT_NEW = Layout(face=0.55, column=0.5, top=0.1)  # boxes p11, p12, p21 (Fig. 6.11)


class _Recorder:
    def __init__(self, speed: float, rng: np.random.Generator) -> None:
        self.speed = speed  # duration scale (> 1: slower)
        self.rng = rng
        self.rows: list[NDArray[np.float64]] = []
        self.p = HOME.copy()
        self.g = 1.0
        self.h = -1.0

    def _row(self, p: NDArray, f: NDArray, g: float, h: float) -> None:
        tau = np.cross(LEVER, f)
        self.rows.append(np.concatenate([p, QUAT, f, tau, [g, h]]))

    def wait(self, duration: float) -> None:
        for _ in range(round(duration * RATE)):
            self._row(self.p, np.zeros(3), self.g, self.h)

    def move(
        self, target: NDArray, duration: float, *, face: tuple[int, float] | None = None
    ) -> None:
        """Min-jerk to ``target``; ``face = (axis, level)``: a box surface the tool may
        press into from above (the tool exerts −k·depth along that axis)."""
        n = max(1, round(duration * self.speed * RATE))
        start = self.p.copy()
        for k in range(1, n + 1):
            s = k / n
            s = 10 * s**3 - 15 * s**4 + 6 * s**5
            p = start + (target - start) * s
            f = np.zeros(3)
            if face is not None:
                axis, level = face
                depth = max(0.0, level - p[axis])
                f[axis] = -STIFFNESS * depth
            self._row(p, f, self.g, self.h)
        self.p = np.asarray(target, dtype=float).copy()

    def gripper(self, target: float, duration: float, *, holding: bool) -> None:
        n = round(duration * RATE)
        start = self.g
        for k in range(1, n + 1):
            self._row(self.p, np.zeros(3), start + (target - start) * k / n, 0.0)
        self.g = target
        self.h = 1.0 if holding else -1.0

    def data(self, noise: float) -> NDArray[np.float64]:
        arr = np.array(self.rows)
        if noise:
            arr[:, 7:13] += self.rng.normal(0.0, noise, size=(len(arr), 6))
        return arr


def demonstration(
    layout: Layout,
    *,
    speed: float = 1.0,
    seed: int = 0,
    noise: float = 0.2,
    touch: bool = True,
    grasp: bool = True,
    place: bool = True,
) -> NDArray[np.float64]:
    """One (N, 15) trial of the box task in ``layout``.

    ``speed`` scales the motion durations; ``noise`` is the wrench noise (N, Nm);
    ``touch=False`` stops short of the boxes (no contact); ``grasp``/``place`` leave out
    the gripper actions (a different task).
    """
    r = _Recorder(speed, np.random.default_rng(seed))
    face, col, top = layout.face, layout.column, layout.top
    stop = 0.03 if not touch else 0.0  # a trial that never reaches the boxes
    r.wait(0.5)
    r.move(np.array([0.75, 0.0, 0.05]), 1.5)
    # HE0: horizontal touch in -x (the face's outward normal is +x: the tool presses -x)
    horizontal = (0, face)
    r.move(np.array([face + stop, 0.0, 0.05]), 1.5, face=horizontal)
    r.move(np.array([face + stop - DEPTH, 0.0, 0.05]), 0.6, face=horizontal)
    r.move(np.array([face + 0.02, 0.0, 0.05]), 0.8, face=horizontal)
    r.move(np.array([0.7, 0.0, 0.05]), 1.0)
    # HE1: vertical touch in -z
    vertical = (2, top)
    r.move(np.array([0.7, 0.0, 0.35]), 1.2)
    r.move(np.array([col, 0.0, 0.35]), 1.2)
    r.move(np.array([col, 0.0, top + stop]), 1.5, face=vertical)
    r.move(np.array([col, 0.0, top + stop - DEPTH]), 0.6, face=vertical)
    r.move(np.array([col, 0.0, top + 0.02]), 0.8, face=vertical)
    # GC: around the top box, close
    r.move(np.array([col, 0.0, top + 0.08]), 1.0)
    r.move(np.array([col, 0.0, top - GRASP_BELOW_TOP]), 1.2)
    r.wait(0.3)
    if grasp:
        r.gripper(HELD_OPENING, 0.5, holding=True)
        r.wait(0.3)
    # GO: lift, carry, open
    r.move(np.array([col, 0.0, top + 0.1]), 1.0)
    r.move(PLACE, 2.0)
    r.wait(0.3)
    if place and grasp:
        r.gripper(1.0, 0.5, holding=False)
        r.wait(0.3)
    # MO: home
    r.move(PLACE + np.array([0.0, 0.0, 0.15]), 1.0)
    r.move(HOME, 2.0)
    r.wait(0.5)
    return r.data(noise)


@functools.cache
def box_demos() -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Demonstrations A and B of Fig. 6.6 (B 15 % slower, other noise)."""
    return demonstration(LAYOUT_A, seed=1), demonstration(LAYOUT_B, speed=1.15, seed=2)


@functools.cache
def fitted_learner() -> ExplorationTaskLearner:
    """The ExplorationTaskLearner fitted on :func:`box_demos` (shared, do not mutate)."""
    return ExplorationTaskLearner().fit(list(box_demos()))
