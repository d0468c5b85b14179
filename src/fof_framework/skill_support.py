"""What the shipped skills share: the Panda hand's geometry, force profiles, contact searches.

Skills import these helpers and the KB; they do not reach into the executor or the
planner. Every profile here is sampled at :data:`PROFILE_RATE` for the
``motion_force_path`` primitive (impedance with a wrench overlay, thesis Eq. 7.1); wrenches
are the wrench the tool exerts on the environment, world axes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .constants import FORCE_THRESHOLD, HOLDING, TORQUE_THRESHOLD
from .geometry import TOOL_DOWN, Pose, quaternion_multiply
from .primitive import PrimitiveCall

if TYPE_CHECKING:
    from .demo.model import Demonstration
    from .kb import IRI, Geometry, KnowledgeBase

PROFILE_RATE = 100.0
"""Sampling rate of the pose and force profiles of the contact skills, Hz."""

FORCE_RAMP_TIME = 0.2
"""Seconds over which a contact force is ramped up and down (no step in the wrench)."""

SEARCH_SPEED = 0.02
"""Speed of a contact search, m/s (slow: the contact spike stays near the threshold)."""

SEARCH_OVERSHOOT = 0.02
"""How far past the expected surface a contact search aims, m."""

FINGER_FRONT = 0.019
"""Distance from the TCP to the front of the closed Panda fingers where they meet a side
2 cm above the table, m (measured in the simulation)."""

FINGER_HALF_THICKNESS = 0.011
"""Distance from the TCP to the front face of the closed fingers near the fingertips, m
(measured; the fingers taper towards their tips)."""

FINGERTIP_REACH = 0.01
"""How far the closed fingertips reach below the TCP, m (measured on the table)."""

MIN_SIDE_TCP_HEIGHT = 0.015
"""Lowest TCP height above an object's bottom when the fingers meet its side, m (the
fingertips reach 1 cm below the TCP and must stay clear of the table)."""


def half_height(kb: KnowledgeBase, design: IRI | None) -> float:
    """Half the vertical extent of an upright artifact of ``design`` (0 without a design)."""
    return 0.0 if design is None else kb.design(design).geometry.half_height()


def half_extent(geometry: Geometry, axes: NDArray, direction: NDArray) -> float:
    """Half the width along the unit ``direction`` of a shape whose frame has ``axes``.

    ``axes`` is the rotation matrix of the shape's frame in the world (columns = its axes);
    meshes count as points (0: their extent is not in the KB).
    """
    if geometry.kind == "cylinder" and geometry.radius is not None:
        return float(geometry.radius)
    if geometry.kind == "box" and geometry.size is not None:
        size = np.asarray(geometry.size, dtype=float)
        return 0.5 * float(np.abs(direction @ axes) @ size)
    return 0.0


def vertical_extent(geometry: Geometry, axes: NDArray) -> float:
    """Height of a box or cylinder in a frame with ``axes`` (0 for meshes), m."""
    if geometry.kind == "cylinder" and geometry.height is not None:
        return float(geometry.height)
    if geometry.kind == "box" and geometry.size is not None:
        return float(np.abs(axes[2]) @ np.asarray(geometry.size, dtype=float))
    return 0.0


def tool_reach(kb: KnowledgeBase) -> float:
    """How far the held artifact reaches below the TCP (0 when nothing is held), m."""
    gripper = kb.equipped_tool()
    held = kb.held_artifact(gripper)
    if held is None:
        return 0.0
    tcp = kb.world_pose(gripper) @ kb.tcp_transform(gripper)
    bottom = float(kb.world_pose(held).position[2]) - half_height(kb, kb.design_of(held))
    return max(0.0, float(tcp.position[2]) - bottom)


def tool_facing(direction: ArrayLike) -> NDArray:
    """TCP orientation pointing down with the tool x axis along the horizontal ``direction``.

    The closed fingers' front face looks along the tool x axis: this is how the hand
    meets a side face (push, contour).
    """
    d = np.asarray(direction, dtype=float)
    angle = float(np.arctan2(d[1], d[0]))
    yaw = np.array([0.0, 0.0, np.sin(angle / 2), np.cos(angle / 2)])
    return quaternion_multiply(yaw, TOOL_DOWN)


def _ramp() -> NDArray:
    return np.linspace(0.0, 1.0, max(2, round(FORCE_RAMP_TIME * PROFILE_RATE) + 1))


def force_profile(force: ArrayLike, hold_time: float) -> NDArray:
    """(N, 6) wrenches: ramp to the force vector (3,) in FORCE_RAMP_TIME, hold, ramp to 0."""
    ramp = _ramp()
    hold = np.ones(max(1, round(hold_time * PROFILE_RATE)))
    scale = np.concatenate([ramp, hold, ramp[::-1]])
    wrenches = np.zeros((len(scale), 6))
    wrenches[:, :3] = np.outer(scale, np.asarray(force, dtype=float))
    return wrenches


@dataclass(frozen=True)
class ForcePath:
    """Set points and wrenches of a contact motion, and which samples move.

    Attributes:
        poses: TCP set points (N), world.
        wrenches: (N, 6) desired wrenches.
        moving: the slice of the samples between the two ramps (the full force).
    """

    poses: tuple[Pose, ...]
    wrenches: NDArray
    moving: slice


def force_path(
    start: ArrayLike, end: ArrayLike, force: ArrayLike, speed: float, orientation: ArrayLike
) -> ForcePath:
    """Ramp the force vector (3,) up at ``start``, move to ``end`` at ``speed``, ramp down.

    Used for sliding on a surface (press_and_slide) and following a face (contour).
    """
    a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    ramp = _ramp()
    n = max(2, round(float(np.linalg.norm(b - a)) / speed * PROFILE_RATE) + 1)
    scale = np.concatenate([ramp, np.ones(n), ramp[::-1]])
    along = np.concatenate([np.zeros(len(ramp)), np.linspace(0.0, 1.0, n), np.ones(len(ramp))])
    q = np.asarray(orientation, dtype=float)
    poses = tuple(Pose(a + s * (b - a), q) for s in along)
    wrenches = np.zeros((len(scale), 6))
    wrenches[:, :3] = np.outer(scale, np.asarray(force, dtype=float))
    return ForcePath(poses, wrenches, slice(len(ramp), len(ramp) + n))


def approach_and_touch_down(
    point: NDArray, name: str, force: float, clearance: float
) -> list[PrimitiveCall]:
    """Planned motion to ``clearance`` above ``point``, then a slow move down until contact.

    The contact threshold is half the force to be applied, at most the thesis' 5 N
    (4.2.2). Labels: ``approach``, ``contact`` (its ``contact_pose`` output is where the
    tool met the surface).
    """
    up = np.array([0.0, 0.0, clearance])
    return [
        PrimitiveCall(
            "planned_motion",
            {"target": Pose(point + up, TOOL_DOWN), "target_name": f"above {name}"},
            "approach",
        ),
        PrimitiveCall(
            "cartesian_move",
            {
                "target": Pose(point - np.array([0.0, 0.0, SEARCH_OVERSHOOT]), TOOL_DOWN),
                "target_name": name,
                "speed": SEARCH_SPEED,
                "stop_on_contact": True,
                "force_threshold": min(FORCE_THRESHOLD, 0.5 * force),
            },
            "contact",
        ),
    ]


def shifted(pose: Pose, offset: ArrayLike) -> Pose:
    """``pose`` translated by ``offset`` (world axes), orientation unchanged."""
    return Pose(pose.position + np.asarray(offset, dtype=float), pose.quaternion)


# ---------------------------------------------------------------------------- θ = f(X)


def contact_mask(segment: Demonstration) -> NDArray:
    """Samples in contact by the threshold rule of thesis 4.2.2: ‖f‖ > 5 N or ‖τ‖ > 2 Nm."""
    force = np.linalg.norm(segment.force, axis=1)
    torque = np.linalg.norm(segment.torque, axis=1)
    return np.asarray((force > FORCE_THRESHOLD) | (torque > TORQUE_THRESHOLD))


def first_contact(segment: Demonstration) -> int | None:
    """Index of the first sample in contact (:func:`contact_mask`); ``None`` without one.

    This is the "first physical contact point" of thesis 8.1.3 / 8.2.2.
    """
    mask = contact_mask(segment)
    return int(np.argmax(mask)) if mask.any() else None


def motion_before(segment: Demonstration, index: int, window: float = 0.4) -> NDArray:
    """TCP displacement over the ``window`` seconds before sample ``index`` (3,), m."""
    back = max(0, index - round(window * segment.sample_rate))
    return np.asarray(segment.position[index] - segment.position[back])


PATH_COLUMNS = 13
"""Numbers per sample of a demonstrated path: x y z qx qy qz qw fx fy fz τx τy τz."""


def encode_path(poses: Sequence[Pose], wrenches: ArrayLike) -> str:
    """A demonstrated pose and wrench trajectory as a skill parameter value (text).

    One sample per ``;``-separated row: position (m) and quaternion (xyzw) of the pose,
    then the wrench the tool exerts (N, Nm), all in the frame the poses are relative to.
    """
    w = np.asarray(wrenches, dtype=float)
    rows = [
        " ".join(f"{v:.5g}" for v in (*pose.position, *pose.quaternion, *wrench))
        for pose, wrench in zip(poses, w, strict=True)
    ]
    return "; ".join(rows)


def decode_path(text: str, where: str) -> tuple[list[Pose], NDArray]:
    """The poses and (N, 6) wrenches of :func:`encode_path` text.

    Raises:
        ValueError: not rows of 13 finite numbers with unit quaternions (names ``where``).
    """
    poses, wrenches = [], []
    for number, row in enumerate(text.split(";")):
        try:
            values = [float(v) for v in row.split()]
        except ValueError:
            raise ValueError(
                f"{where}: sample {number} is not numbers: {row.strip()[:60]!r}"
            ) from None
        if len(values) != PATH_COLUMNS or not np.all(np.isfinite(values)):
            raise ValueError(
                f"{where}: sample {number} needs {PATH_COLUMNS} finite numbers "
                "(x y z qx qy qz qw fx fy fz tx ty tz), got "
                f"{len(values)}: {row.strip()[:60]!r}"
            )
        quaternion = np.asarray(values[3:7])
        norm = float(np.linalg.norm(quaternion))
        if not 0.99 < norm < 1.01:
            raise ValueError(
                f"{where}: sample {number} has a non-unit quaternion (norm {norm:.3f})"
            )
        poses.append(Pose(np.asarray(values[:3]), quaternion / norm))
        wrenches.append(values[7:])
    return poses, np.asarray(wrenches, dtype=float).reshape(-1, 6)


def contact_span(segment: Demonstration) -> tuple[int, int] | None:
    """First and last sample in contact (:func:`contact_mask`), ``None`` without contact."""
    mask = np.flatnonzero(contact_mask(segment))
    return (int(mask[0]), int(mask[-1])) if mask.size else None


def required_contact(segment: Demonstration, skill: str, why: str) -> tuple[int, int]:
    """:func:`contact_span` of a segment a skill is parameterized from.

    Raises:
        ParameterizationError: no contact; the message names ``skill`` and ``why`` it
            needs one.
    """
    span = contact_span(segment)
    if span is None:
        from .skill import ParameterizationError

        raise ParameterizationError(
            f"{skill}: the demonstration has no contact (‖f‖ > 5 N or ‖τ‖ > 2 Nm, thesis "
            f"4.2.2); {why}"
        )
    return span


def demonstrated_speed(
    segment: Demonstration, first: int, last: int, travel: float, lowest: float, highest: float
) -> float:
    """``travel`` (m or rad) over the time from sample ``first`` to ``last``, clipped to the
    skill's speed range [``lowest``, ``highest``]: the demonstrated speed of a contact."""
    duration = max((last - first) / segment.sample_rate, 1e-3)
    return float(np.clip(travel / duration, lowest, highest))


def force_level(segment: Demonstration, first: int, last: int) -> float:
    """The demonstrated force level of a contact, N: the median ‖f‖ of the samples
    ``first`` … ``last`` at 80 % or more of the peak (the plateau, not the ramps)."""
    force = np.linalg.norm(segment.force[first : last + 1], axis=1)
    return float(np.median(force[force >= 0.8 * force.max()]))


def plateau_time(segment: Demonstration, first: int, last: int) -> float:
    """Seconds the force of samples ``first`` … ``last`` stays at 80 % of its peak or more."""
    force = np.linalg.norm(segment.force[first : last + 1], axis=1)
    return float(np.count_nonzero(force >= 0.8 * force.max()) / segment.sample_rate)


def grasp_change(segment: Demonstration, closing: bool) -> int | None:
    """First sample where the grasp status h becomes holding (``closing``) or stops being
    holding (not ``closing``); ``None`` without such a change."""
    held = np.asarray(segment.grasp) == HOLDING
    change = np.flatnonzero(held[1:] & ~held[:-1] if closing else ~held[1:] & held[:-1])
    return int(change[0]) + 1 if change.size else None


@dataclass(frozen=True)
class Shape:
    """An artifact with its design's geometry and mass and its world pose."""

    artifact: IRI
    geometry: Geometry
    mass: float
    pose: Pose

    def footprint_distance(self, point: ArrayLike) -> float | None:
        """Horizontal distance of ``point`` from the footprint of the upright box or
        cylinder (0 inside it), m; ``None`` for other shapes."""
        g = self.geometry
        offset = np.asarray(point, dtype=float) - self.pose.position
        local = self.pose.rotation_matrix.T @ offset
        if g.kind == "box" and g.size is not None:
            outside = np.maximum(np.abs(local[:2]) - 0.5 * np.asarray(g.size[:2]), 0.0)
            return float(np.linalg.norm(outside))
        if g.kind == "cylinder" and g.radius is not None:
            return max(0.0, float(np.hypot(local[0], local[1])) - float(g.radius))
        return None

    @property
    def top(self) -> float:
        """World z of the top face (upright), m."""
        return float(self.pose.position[2]) + self.geometry.half_height()


def shapes(kb: KnowledgeBase) -> list[Shape]:
    """Every artifact with a design but the held one, as a :class:`Shape` (designs read
    once each): what a demonstrated contact can have touched."""
    designs: dict[IRI, Any] = {}
    found = []
    held = kb.held_artifact(kb.equipped_tool())
    for artifact in kb.artifacts():
        design = kb.design_of(artifact)
        if design is None or artifact == held:
            continue
        if design not in designs:
            designs[design] = kb.design(design)
        info = designs[design]
        found.append(Shape(artifact, info.geometry, info.mass, kb.world_pose(artifact)))
    return found


@dataclass(frozen=True)
class SurfaceContact:
    """The contact of a demonstrated press or slide: samples ``first`` … ``last`` in
    contact, the TCP ``point`` at the peak force, the ``target`` under it, the force level."""

    target: IRI
    first: int
    last: int
    point: NDArray
    force: float


def surface_contact(segment: Demonstration, kb: KnowledgeBase, skill: str) -> SurfaceContact:
    """The :class:`SurfaceContact` of ``segment`` (thesis 8.1.1: parameters relative to the
    pressed artifact).

    Raises:
        ParameterizationError: no contact, or no artifact under it (names ``skill``).
    """
    from .skill import ParameterizationError

    first, last = required_contact(segment, skill, "the target and the force come from it")
    grasp = np.asarray(segment.grasp)
    if grasp[first] == HOLDING and np.any(grasp[last:] != HOLDING):
        raise ParameterizationError(
            f"{skill}: the object held at the contact is released after it and stays "
            f"behind; a {skill} keeps its tool (an object left in contact is an insert or a "
            "place)"
        )
    peak = first + int(np.argmax(np.linalg.norm(segment.force[first : last + 1], axis=1)))
    point = np.asarray(segment.position[peak], dtype=float)
    target = artifact_below(kb, point)
    if target is None:
        x, y, z = point
        raise ParameterizationError(
            f"{skill}: no artifact of the KB has its top face under the demonstrated contact "
            f"at ({x:.3f}, {y:.3f}, {z:.3f}) m (within 0.3 m below it)"
        )
    return SurfaceContact(target, first, last, point, force_level(segment, first, last))


def artifact_below(
    kb: KnowledgeBase, point: ArrayLike, *, depth: float = 0.3, margin: float = 0.01
) -> IRI | None:
    """The artifact whose top face is the highest one below ``point`` (at most ``depth``
    below it, 5 mm above it at most) with ``point`` over its footprint (``margin``): what
    a press or slide demonstrated with the TCP at ``point`` pressed on (a held tool or
    the fingertips in between)."""
    p = np.asarray(point, dtype=float)
    best: tuple[float, IRI | None] = (float("inf"), None)
    for shape in shapes(kb):
        gap = float(p[2]) - shape.top
        if not -0.005 <= gap <= min(depth, best[0]):
            continue
        distance = shape.footprint_distance(p)
        if distance is not None and distance <= margin:
            best = (gap, shape.artifact)
    return best[1]


def artifact_beside(
    kb: KnowledgeBase, point: ArrayLike, *, within: float = 0.05, movable: bool = False
) -> IRI | None:
    """The artifact whose footprint is nearest to ``point`` horizontally (at most
    ``within``), with ``point`` between its bottom and :data:`SIDE_TOOL_REACH` above its
    top (a held tool reaches down from the TCP): what a contour or a push demonstrated
    with the TCP at ``point`` touched from the side. ``movable``: only artifacts with a
    mass (not fixtures, not the table)."""
    p = np.asarray(point, dtype=float)
    best: tuple[float, IRI | None] = (float("inf"), None)
    for shape in shapes(kb):
        if movable and shape.mass <= 0.0:
            continue
        bottom = float(shape.pose.position[2]) - shape.geometry.half_height()
        if not bottom <= float(p[2]) <= shape.top + SIDE_TOOL_REACH:
            continue
        distance = shape.footprint_distance(p)
        if distance is None or (distance == 0.0 and float(p[2]) > shape.top):
            continue  # over its top face: that touches the top, not a side
        if distance <= within and distance < best[0]:
            best = (distance, shape.artifact)
    return best[1]


SIDE_TOOL_REACH = 0.2
"""How far above an artifact's top the TCP may be while a held tool touches its side, m."""


def surface_point(kb: KnowledgeBase, target: IRI, params: Mapping[str, Any]) -> NDArray:
    """World x, y (z: the frame's) of the point ``offset_x``, ``offset_y`` of ``params``
    on the target (:data:`~fof_framework.skill.SURFACE_OFFSETS`)."""
    frame = kb.world_pose(target)
    offset = [float(params.get("offset_x", 0.0)), float(params.get("offset_y", 0.0)), 0.0]
    shift = frame.rotation_matrix @ np.asarray(offset)
    return np.asarray(frame.position + np.array([shift[0], shift[1], 0.0]))


def surface_offsets(kb: KnowledgeBase, target: IRI, point: ArrayLike) -> dict[str, float]:
    """``offset_x``, ``offset_y`` putting :func:`surface_point` under ``point``."""
    frame = kb.world_pose(target)
    horizontal = np.asarray(point, dtype=float) - frame.position
    horizontal[2] = 0.0
    local = frame.rotation_matrix.T @ horizontal
    return {"offset_x": round(float(local[0]), 4), "offset_y": round(float(local[1]), 4)}


def free_place_under(
    kb: KnowledgeBase, point: ArrayLike, *, radius: float = 0.02, height: float = 0.15
) -> IRI | None:
    """The free place whose axis (its frame's z) passes nearest to ``point``, within
    ``radius`` of it and with ``point`` at most ``height`` above the place (5 mm below
    at most): where an object released at ``point`` would stay, a bore or a place."""
    p = np.asarray(point, dtype=float)
    best: tuple[float, IRI | None] = (float("inf"), None)
    for storage in kb.instances_of("fof:StorageDevice"):
        for place in kb.free_places(storage):
            frame = kb.world_pose(place)
            x, y, z = frame.rotation_matrix.T @ (p - frame.position)
            off_axis = float(np.hypot(x, y))
            if off_axis <= radius and -0.005 <= z <= height and off_axis < best[0]:
                best = (off_axis, place)
    return best[1]
