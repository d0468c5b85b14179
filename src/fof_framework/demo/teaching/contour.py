"""Teaching script *contour*: follow a free-form edge keeping a force normal to it.

Thesis 4.1.3 (contour skill) and the KROCO dataset (4.3.1: demonstrated on "the wood form
and the box"): the side of the hand-held tool presses sideways against the vertical wall
of a static object and follows it around a curve with a roughly constant normal force
while moving tangentially. Unlike press-and-slide, the direction of the force rotates
with the wall normal.

Environments (props in ``ontology/workcells/teaching/contour.ttl``, moved per
demonstration into table area A, x 0.09..0.22, y -0.32..0.0, the unused ones parked
beside the table):

* ``wood_form``: a round wood form of radius 0.04, 0.05 or 0.06 m; 60-150° of its
  circumference on the side facing the robot are followed;
* ``box_corner``: a 0.08 m x 0.06 m box; one face is followed, then the corner is rounded
  and the next face followed (the normal turns 90°);
* ``ellipse``: an elliptic wood form (semi-axes 0.065 m and 0.04 m, a triangle mesh);
  a 60-140° turn of its normal is followed;
* ``straight_edge``: 3-5 cm along one straight face of the box, the normal never turns
  (an edge followed like a ruler: the force is sideways, against the wall, which tells
  it from a slide over a surface);
* ``hexagon``: a hexagonal form (4.5 cm sides, a triangle mesh); 2-4 cm of one face,
  round 1 or 2 of its 120° corners (the normal turns 60° at each) and 2-4 cm of the last
  face, on the side facing the robot;
* ``ring_inside``: the concave wall inside a ring (inner radius 6 cm, a triangle mesh),
  60-120° of it on the far side from the robot, the tool pressing outward against it
  (the normal points to the ring's axis and turns the other way round than on a form).

Tools: the round ones (``cylinder``, ``short_cylinder``); the tool points down with its
tip 5-10 mm above the table, so that its lower side touches the 0.04 m high wall.

The teacher approaches the wall from outside (a free move to 5 mm off it, a brief stop,
a slow feel along the inward normal), ramps the force in, follows the contour, holds,
releases the force and retreats outward. The follow is one move per control period,
generated while the teacher executes them (:class:`GeneratedMoves`): the set point runs
along the tool-centre path (the wall offset outward by the tool radius minus a little
penetration) on a minimum-jerk schedule but never more than :data:`LEAD` ahead of the
tool; the impedance is soft along, and the force overlay points against, the normal the
teacher feels (from the nearest wall point to the actual tool axis), plus a little push
along the wall against friction. Randomised: prop pose, radius, arc start and length,
direction (cw/ccw), force (6-12 N: above the 5 N contact threshold), speed, tool,
friction, tremor, noise.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from ...constants import TEACHING_CONTROL_PERIOD
from ...geometry import Pose, matrix_from_quaternion
from ..model import Demonstration
from .scene import (
    CONTACT_DAMPING,
    CONTACT_STIFFNESS,
    Scene,
    Tool,
    choose,
    descent,
    get_tool,
    in_frame,
    make_teacher,
    set_friction,
    start,
    tool_orientation,
)
from .teacher import Move

TOOLS: tuple[str, ...] = ("cylinder", "short_cylinder")
"""Tools this script supports: the round ones (the flat pads of the bare fingers and the
square bar keep their own face normal against a curved wall and catch on a corner)."""
ENVIRONMENTS: tuple[str, ...] = (
    "wood_form",
    "box_corner",
    "ellipse",
    "straight_edge",
    "hexagon",
    "ring_inside",
)
"""Environments this script supports."""

TABLE_Z = 0.75
"""Table top, world z, m."""
FORM_HEIGHT = 0.04
"""Height of every contour prop, m."""
WOOD_FORMS = {
    0.04: "vw:teaching_wood_form_40",
    0.05: "vw:teaching_wood_form_50",
    0.06: "vw:teaching_wood_form_60",
}
"""Round wood forms by radius."""
ELLIPSE = "vw:teaching_ellipse_form"
ELLIPSE_AXES = (0.065, 0.04)
"""Semi-axes of the elliptic form (local x, y), m."""
BOX = "vw:teaching_contour_box"
BOX_HALF = (0.04, 0.03)
"""Half sizes of the contour box (local x, y), m."""
HEXAGON = "vw:teaching_hexagon_form"
HEXAGON_SIDE = 0.045
"""Side (= circumradius) of the hexagonal form, m; a vertex on its local +x axis."""
RING = "vw:teaching_ring_form"
RING_INNER_RADIUS = 0.06
"""Radius of the ring's inner (concave) wall, m (a 48-gon: within 0.1 mm of the circle
where its faces are, 0.5 mm at its vertices)."""
_PROPS = (*WOOD_FORMS.values(), ELLIPSE, BOX, HEXAGON, RING)
_UP = np.array([0.0, 0.0, 1.0])
LEAD = 0.006
"""How far the hand's set point leads the tool along the contour at most, m."""
CATCH_UP = 2.0
"""Longest extra time the teacher waits for a lagging tool at the end, s."""


def _park(scene: Scene, keep: str) -> None:
    """Park every contour prop except ``keep`` beside the table."""
    for i, iri in enumerate(_PROPS):
        if iri != keep:
            scene.set_world_pose(iri, Pose(np.array([1.2 + 0.2 * i, -0.8, 0.05]), _yaw_q(0.0)))


def _yaw_q(yaw: float) -> NDArray:
    return np.array([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])


def _rot2(yaw: float) -> NDArray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


def _wood_form(rng: np.random.Generator) -> tuple[str, Pose, tuple, dict]:
    """Pose a round form; contact points (M, 2) and outward normals (M, 2) of the arc."""
    radius = float(list(WOOD_FORMS)[int(rng.integers(len(WOOD_FORMS)))])
    centre = np.array(
        [rng.uniform(0.155, 0.22 - radius), rng.uniform(-0.30 + radius, -0.02 - radius)]
    )
    arc = np.radians(rng.uniform(60.0, 150.0))
    mid = np.pi + rng.uniform(-0.5, 0.5) * max(np.radians(170.0) - arc, 0.0)  # facing the robot
    sign = 1.0 if rng.random() < 0.5 else -1.0  # ccw / cw
    theta = mid - sign * arc / 2 + sign * np.linspace(0.0, arc, 181)
    normals = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    points = centre + radius * normals
    pose = Pose(
        np.array([*centre, TABLE_Z + FORM_HEIGHT / 2]), _yaw_q(float(rng.uniform(0, 2 * np.pi)))
    )
    return WOOD_FORMS[radius], pose, (points, normals), {"radius": radius}


def _ellipse(rng: np.random.Generator) -> tuple[str, Pose, tuple, dict]:
    """Pose the elliptic form; a 60-140° turn of its normal on the side facing the robot."""
    a, b = ELLIPSE_AXES
    yaw = float(np.pi / 2 + rng.uniform(-0.35, 0.35))  # major axis roughly along y
    centre = np.array([rng.uniform(0.16, 0.175), rng.uniform(-0.23, -0.09)])
    turn = np.radians(rng.uniform(60.0, 140.0))
    sign = 1.0 if rng.random() < 0.5 else -1.0
    # world normal angles around pi (facing the robot); the local normal angle psi maps to
    # the parameter t of (a cos t, b sin t) by tan(t) = (b / a) tan(psi)
    mid = np.pi + rng.uniform(-0.5, 0.5) * max(np.radians(160.0) - turn, 0.0)
    psi_world = mid - sign * turn / 2 + sign * np.linspace(0.0, turn, 241)
    psi = psi_world - yaw
    t = np.arctan2(b * np.sin(psi), a * np.cos(psi))
    local = np.stack([a * np.cos(t), b * np.sin(t)], axis=1)
    points = centre + local @ _rot2(yaw).T
    normals = np.stack([np.cos(psi_world), np.sin(psi_world)], axis=1)
    pose = Pose(np.array([*centre, TABLE_Z + FORM_HEIGHT / 2]), _yaw_q(yaw))
    return ELLIPSE, pose, (points, normals), {"semi_axes": [a, b]}


def _box_corner(rng: np.random.Generator) -> tuple[str, Pose, tuple, dict]:
    hx, hy = BOX_HALF
    yaw = float(rng.uniform(-0.4, 0.4))
    centre = np.array([rng.uniform(0.16, 0.17), rng.uniform(-0.22, -0.10)])
    # corners on the robot's (-x) side of the box: (-hx, +hy) or (-hx, -hy)
    sy = 1.0 if rng.random() < 0.5 else -1.0
    corner = np.array([-hx, sy * hy])
    l_x = float(rng.uniform(0.025, 0.045))  # along the -x face (towards the corner)
    l_y = float(rng.uniform(0.025, 0.045))  # along the ±y face (away from the corner)
    n_face = 40
    face_a = [
        (corner + np.array([0.0, -sy * l_x * (1 - u)]), np.array([-1.0, 0.0]))
        for u in np.linspace(0.0, 1.0, n_face, endpoint=False)
    ]
    around = [
        (corner, np.array([np.cos(p), np.sin(p)]))
        for p in np.pi - sy * np.linspace(0.0, np.pi / 2, 31)
    ]
    face_b = [
        (corner + np.array([l_y * u, 0.0]), np.array([0.0, sy]))
        for u in np.linspace(0.0, 1.0, n_face + 1)[1:]
    ]
    path = face_a + around + face_b
    if rng.random() < 0.5:  # start on the ±y face instead
        path = path[::-1]
    r = _rot2(yaw)
    points = centre + np.array([p for p, _ in path]) @ r.T
    normals = np.array([n for _, n in path]) @ r.T
    pose = Pose(np.array([*centre, TABLE_Z + FORM_HEIGHT / 2]), _yaw_q(yaw))
    return BOX, pose, (points, normals), {"face_lengths": [l_x, l_y]}


def _straight_edge(rng: np.random.Generator) -> tuple[str, Pose, tuple, dict]:
    """3-5 cm along the box's face towards the robot (-x), in either direction."""
    hx, hy = BOX_HALF
    yaw = float(rng.uniform(-0.4, 0.4))
    centre = np.array([rng.uniform(0.16, 0.17), rng.uniform(-0.22, -0.10)])
    length = float(rng.uniform(0.03, 0.05))
    start = float(rng.uniform(-hy + 0.005, hy - 0.005 - length))
    ys = start + np.linspace(0.0, length, 61)
    if rng.random() < 0.5:
        ys = ys[::-1]
    local = np.stack([np.full_like(ys, -hx), ys], axis=1)
    r = _rot2(yaw)
    points = centre + local @ r.T
    normals = np.broadcast_to(np.array([-1.0, 0.0]) @ r.T, points.shape).copy()
    pose = Pose(np.array([*centre, TABLE_Z + FORM_HEIGHT / 2]), _yaw_q(yaw))
    return BOX, pose, (points, normals), {"face_lengths": [length]}


def _hexagon(rng: np.random.Generator) -> tuple[str, Pose, tuple, dict]:
    """Round 1 or 2 corners of the hexagon facing the robot (-x), in either direction."""
    yaw = float(rng.uniform(0.0, np.pi / 3))  # the hexagon repeats every 60°
    centre = np.array([rng.uniform(0.16, 0.17), rng.uniform(-0.22, -0.10)])
    corners = int(rng.integers(1, 3))
    # face k runs from vertex k to k + 1, outward normal at 30° + 60° k (local); the run
    # of faces k0 … k0 + corners is centred on the direction towards the robot (180°)
    k0 = round((np.pi - yaw - np.pi / 6) / (np.pi / 3) - corners / 2)
    vertex = [
        HEXAGON_SIDE * np.array([np.cos(k * np.pi / 3), np.sin(k * np.pi / 3)])
        for k in range(k0, k0 + corners + 2)
    ]
    normal = [
        np.array([np.cos(a), np.sin(a)])
        for a in np.pi / 6 + np.pi / 3 * np.arange(k0, k0 + corners + 1)
    ]
    first, last = (float(rng.uniform(0.02, 0.04)) for _ in range(2))
    path: list[tuple[NDArray, NDArray]] = []
    for i in range(corners + 1):
        a, b = vertex[i], vertex[i + 1]
        lo = 1.0 - first / HEXAGON_SIDE if i == 0 else 0.0
        hi = last / HEXAGON_SIDE if i == corners else 1.0
        path += [(a + u * (b - a), normal[i]) for u in np.linspace(lo, hi, 40, endpoint=False)]
        if i < corners:  # round the corner at b: the normal turns 60° about it
            path += [
                (b, np.array([np.cos(p), np.sin(p)]))
                for p in np.pi / 6 + np.pi / 3 * (k0 + i) + np.linspace(0.0, np.pi / 3, 21)
            ]
    path.append((vertex[-2] + (last / HEXAGON_SIDE) * (vertex[-1] - vertex[-2]), normal[-1]))
    if rng.random() < 0.5:
        path = path[::-1]
    r = _rot2(yaw)
    points = centre + np.array([p for p, _ in path]) @ r.T
    normals = np.array([n for _, n in path]) @ r.T
    pose = Pose(np.array([*centre, TABLE_Z + FORM_HEIGHT / 2]), _yaw_q(yaw))
    return HEXAGON, pose, (points, normals), {"corners": corners, "face_lengths": [first, last]}


def _ring_inside(rng: np.random.Generator) -> tuple[str, Pose, tuple, dict]:
    """60-120° of the ring's inner wall on the side away from the robot (+x), cw or ccw."""
    centre = np.array([rng.uniform(0.10, 0.13), rng.uniform(-0.20, -0.12)])
    arc = np.radians(rng.uniform(60.0, 120.0))
    mid = rng.uniform(-0.3, 0.3)  # the wall point furthest from the robot is at angle 0
    sign = 1.0 if rng.random() < 0.5 else -1.0
    theta = mid - sign * arc / 2 + sign * np.linspace(0.0, arc, 181)
    radial = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    points = centre + RING_INNER_RADIUS * radial
    normals = -radial  # from the wall into the free space inside
    pose = Pose(
        np.array([*centre, TABLE_Z + FORM_HEIGHT / 2]), _yaw_q(float(rng.uniform(0, 2 * np.pi)))
    )
    return RING, pose, (points, normals), {"radius": RING_INNER_RADIUS, "centre": centre.tolist()}


_ENVIRONMENTS = {
    "wood_form": _wood_form,
    "box_corner": _box_corner,
    "ellipse": _ellipse,
    "straight_edge": _straight_edge,
    "hexagon": _hexagon,
    "ring_inside": _ring_inside,
}


def _half_width(tool: Tool, rotation: NDArray, normal: NDArray) -> float:
    """Distance from the tool axis to its side touching a wall of outward ``normal``."""
    if tool.radius > 0.0:
        return tool.radius
    return float(
        sum(h * abs(float(normal @ rotation[:, i])) for i, h in enumerate(tool.half_extents))
    )


def _task(normal: NDArray) -> NDArray:
    """Task frame rotation: z = outward wall normal (horizontal), x = up."""
    z = np.array([normal[0], normal[1], 0.0])
    z /= np.linalg.norm(z)
    x = _UP.copy()
    return np.stack([x, np.cross(z, x), z], axis=1)


class _FeltNormal:
    """The wall normal where the tool actually is (the teacher feels the wall).

    Calling it with the path index of the current set point returns the (low-pass
    filtered) direction from the nearest wall point to the actual tool axis (the contact
    normal of a round tool; at a corner it turns about the edge), the wall point searched
    between the last felt one and the set point's (progress never goes backwards).
    """

    def __init__(
        self, scene: Scene, points: NDArray, normals: NDArray, path: NDArray, arc: NDArray
    ) -> None:
        self.robot = scene.robot
        self.points = points
        self.normals = normals
        self.path = path[:, :2]
        self.arc = arc
        self.index = 0
        self.progress_index = 0
        self.normal = normals[0].copy()

    def progress(self) -> float:
        """Arc length along the tool-centre path of the point nearest to the tool."""
        xy = self.robot.tcp_pose().position[:2]
        lo = self.progress_index
        hi = min(lo + 40, len(self.path))
        self.progress_index = lo + int(np.argmin(np.linalg.norm(self.path[lo:hi] - xy, axis=1)))
        return float(self.arc[self.progress_index])

    def __call__(self, reach: int) -> NDArray:
        xy = self.robot.tcp_pose().position[:2]
        hi = max(reach, self.index) + 1
        d = np.linalg.norm(self.points[self.index : hi] - xy, axis=1)
        self.index += int(np.argmin(d))
        away = xy - self.points[self.index]
        norm = float(np.linalg.norm(away))
        felt = self.normals[self.index, :2] if norm < 1e-4 else away / norm
        n = 0.5 * self.normal + 0.5 * np.array([*felt, 0.0])
        self.normal = n / np.linalg.norm(n)
        return self.normal


class GeneratedMoves:
    """Moves executed by :meth:`Teacher.guide`, the tail generated while it runs.

    ``head`` is fixed; ``tail()`` yields the remaining moves one at a time, each computed
    after the previous one was executed (so it can use the robot's actual state).
    """

    def __init__(self, head: list[Move], tail: Callable[[], Iterator[Move]]) -> None:
        self.head = head
        self.tail = tail

    def __bool__(self) -> bool:
        return True

    def __getitem__(self, i: int) -> Move:
        if i != 0:
            raise IndexError("only the first move is known in advance")
        return self.head[0]

    def __iter__(self) -> Iterator[Move]:
        yield from self.head
        yield from self.tail()


def contour(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Follow the wall of a static form around a curve with a 6-12 N normal force."""
    tool_name = choose(rng, tool, TOOLS, "tool")
    env = choose(rng, environment, ENVIRONMENTS, "environment")
    the_tool = get_tool(tool_name, TOOLS)
    iri, pose, (points, normals), geometry = _ENVIRONMENTS[env](rng)
    _park(scene, iri)
    scene.set_world_pose(iri, pose)
    # the pair's friction coefficient; Bullet multiplies the two bodies' coefficients
    mu = float(rng.uniform(0.15, 0.4))
    tool_mu = pb.getDynamicsInfo(scene.tool_body(the_tool), -1, physicsClientId=scene.world.client)[
        1
    ]
    set_friction(scene, scene.body(iri), mu / max(tool_mu, 1e-3))

    yaw = float(rng.uniform(-0.2, 0.2))
    o = tool_orientation(
        np.eye(3), yaw, float(rng.uniform(0.0, 0.03)), float(rng.uniform(0, 2 * np.pi))
    )
    rot = matrix_from_quaternion(o)
    tip_z = TABLE_Z + float(rng.uniform(0.005, 0.01))
    tcp_z = tip_z + the_tool.reach
    penetration = float(rng.uniform(0.0005, 0.0015))
    n3 = np.hstack([normals, np.zeros((len(normals), 1))])
    offsets = np.array([_half_width(the_tool, rot, n) - penetration for n in n3])
    centres = points + offsets[:, None] * normals
    path = np.hstack([centres, np.full((len(centres), 1), tcp_z)])

    teacher = make_teacher(scene, rng)
    speed = teacher.human.speed
    force = float(rng.uniform(6.0, 12.0))
    v = float(rng.uniform(0.035, 0.06))  # nominal tangential speed, m/s
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    arc_s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    duration = max(length / v, 1.2) / speed
    steps = max(2, round(duration / TEACHING_CONTROL_PERIOD))

    n0 = n3[0]
    task0 = _task(n0)
    contact0 = path[0] + penetration * n0  # tool side just touching the wall
    above = contact0 + float(rng.uniform(0.03, 0.05)) * n0 + float(rng.uniform(0.01, 0.025)) * _UP
    start(scene, above, o, the_tool)
    moves = [*descent(rng, contact0, n0, o, task0)]
    moves.append(
        Move(
            path[0],
            float(rng.uniform(0.2, 0.35)),
            -force * n0,
            in_frame(CONTACT_STIFFNESS, task0),
            label="contour",
            damping=in_frame(CONTACT_DAMPING, task0),
            orientation=o,
        )
    )
    hold = float(rng.uniform(0.15, 0.3))
    release = float(rng.uniform(0.15, 0.25))
    back = float(rng.uniform(0.02, 0.04))
    lift = float(rng.uniform(0.015, 0.03))
    retreat_time = float(rng.uniform(0.35, 0.5))
    # the follow: one move per control period along a minimum-jerk arc-length profile
    u = np.arange(1, steps + 1) / steps
    s = length * (u * u * u * (10.0 + u * (-15.0 + 6.0 * u)))
    hold_steps = max(1, round(hold / speed / TEACHING_CONTROL_PERIOD))
    felt = _FeltNormal(scene, points, n3, path, arc_s)
    # the teacher also pushes the tool along against the friction it feels (a guess)
    push_along = mu * float(rng.uniform(0.5, 0.9))

    def point(sk: float) -> tuple[NDArray, int]:
        j = int(np.clip(np.searchsorted(arc_s, sk), 1, len(arc_s) - 1))
        w = (sk - arc_s[j - 1]) / max(arc_s[j] - arc_s[j - 1], 1e-12)
        return (1 - w) * path[j - 1] + w * path[j], j

    def contact_move(p: NDArray, f: NDArray, n: NDArray) -> Move:
        task = _task(n)
        return Move(
            p,
            TEACHING_CONTROL_PERIOD,
            f,
            in_frame(CONTACT_STIFFNESS, task),
            label="contour",
            damping=in_frame(CONTACT_DAMPING, task),
            orientation=o,
        )

    last = {"p": path[0]}

    def follow() -> Iterator[Move]:
        # the hand never runs more than LEAD ahead of the tool along the path (a person
        # waits for the tool at a corner instead of dragging it off the wall)
        for k in range(steps + round(CATCH_UP / TEACHING_CONTROL_PERIOD)):
            progress = felt.progress()
            if k >= steps and progress >= length - 0.001:
                break
            sk = min(s[min(k, steps - 1)], progress + LEAD)
            p, j = point(sk)
            n = felt(j)
            tangent = path[j] - path[j - 1]
            tangent[2] = 0.0
            tangent -= float(tangent @ n) * n
            tangent /= max(float(np.linalg.norm(tangent)), 1e-12)
            yield contact_move(p, -force * n + push_along * force * tangent, n)
        # hold: the hand stays with the tool, pressing only (the friction relaxes)
        for _ in range(hold_steps):
            p, j = point(min(felt.progress(), length))
            last["p"] = p
            yield contact_move(p, -force * felt(j), felt.normal)
        n = felt.normal
        task = _task(n)
        yield Move(
            last["p"],
            release,
            np.zeros(3),
            in_frame(CONTACT_STIFFNESS, task),
            label="contour",
            damping=in_frame(CONTACT_DAMPING, task),
            orientation=o,
        )
        away = last["p"] + back * n + lift * _UP
        yield Move(away, retreat_time, label="retreat", hesitate=True, orientation=o)

    trajectory = GeneratedMoves(moves, follow)

    turn = float(
        np.degrees(np.unwrap(np.arctan2(normals[:, 1], normals[:, 0]))[[0, -1]] @ [-1.0, 1.0])
    )
    attributes = {
        "force": force,
        "friction": mu,
        "speed": speed,
        "tangential_speed": v * speed,
        "turn": turn,
        "direction": "ccw" if turn > 0 else "cw",
        "path_length": length,
        "penetration": penetration,
        "tip_height": tip_z - TABLE_Z,
        "form_pose": [*pose.position.tolist(), *pose.quaternion.tolist()],
        **geometry,
    }
    return teacher.guide(
        trajectory,
        label="contour",
        tool=tool_name,
        environment=env,
        on_sample=on_sample,
        attributes=attributes,
    )


__all__ = ["ENVIRONMENTS", "TOOLS", "GeneratedMoves", "contour"]
