"""contour: follow a side face of a box keeping a force normal to it (thesis Sec. 4.1.3).

``edge`` names the vertical side face of the target's box geometry (its frame's ±x or ±y
side); n is its outward normal and t the tangent (the box's y axis for ±x, x for ±y). The
TCP points down with the closed fingers' front (the tool x axis) along −n, beside the
face at its mid-height, but at least 1.5 cm above the box's bottom so that the fingertips
stay clear of the table. S and E lie 1.5 cm inside the face's ends, the finger front on
the face:

=================  ===========================================================
close_gripper      fingers closed (nothing expected between them)
planned_motion     collision-free to 6 cm above S + 3 cm · n
cartesian_move     down to S + 3 cm · n
cartesian_move     along −n towards S − 1 cm · n, stop on contact (fails without)
motion_force_path  w_d = −force · n (tool on environment, into the face): 0.2 s ramp
                   at S, follow the face S → E at ``speed``, 0.2 s ramp down at E; soft
                   along the world axis nearest to n
cartesian_move     retreat: 3 cm out along n and 5 cm up
=================  ===========================================================

This is a contour along a known straight edge: the path comes from the KB geometry, the
force normal to it is held by the impedance controller's wrench overlay. No world-state
effect. Output: ``max_force`` (largest ‖f‖ while following, N).
"""

import numpy as np

from fof_framework.geometry import TOOL_DOWN, Pose, quaternion_multiply
from fof_framework.kb import SkillError
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import OutputSpec, ParameterSpec, Skill, SkillDeclaration

FINGER_FRONT = 0.019
"""Distance from the TCP to the front of the closed fingers at a side face, m (as push)."""

EDGES = {"+x": (0, 1.0), "-x": (0, -1.0), "+y": (1, 1.0), "-y": (1, -1.0)}
"""Edge name → (box axis of the face normal, sign)."""

END_MARGIN = 0.015
"""Distance of the start and end of the path from the face's ends, m."""

STANDOFF = 0.03
"""Distance from the face of the approach and the retreat, m."""

APPROACH_CLEARANCE = 0.06
"""Height above the standoff pose of the planned approach, m."""

MIN_TCP_HEIGHT = 0.015
"""Lowest TCP height above the box's bottom (the fingertips reach 1 cm below it), m."""

RAMP_TIME = 0.2
"""Seconds of the force ramps up and down."""

RATE = 100.0
"""Sampling rate of the pose and force profile, Hz."""

SOFT = 50.0
"""Stiffness along the normal, N/m: the wrench overlay sets the force."""


def tool_towards(direction: np.ndarray) -> np.ndarray:
    """TCP orientation pointing down with its x axis along the horizontal ``direction``."""
    angle = float(np.arctan2(direction[1], direction[0]))
    yaw = np.array([0.0, 0.0, np.sin(angle / 2), np.cos(angle / 2)])
    return quaternion_multiply(yaw, TOOL_DOWN)


def follow_profile(
    start: np.ndarray, end: np.ndarray, force: np.ndarray, speed: float, q: np.ndarray
) -> tuple[list[Pose], np.ndarray]:
    """Set points and (N, 6) wrenches: ramp ``force`` up at start, follow, ramp down."""
    ramp = np.linspace(0.0, 1.0, max(2, round(RAMP_TIME * RATE) + 1))
    n = max(2, round(float(np.linalg.norm(end - start)) / speed * RATE) + 1)
    scale = np.concatenate([ramp, np.ones(n), ramp[::-1]])
    along = np.concatenate([np.zeros(len(ramp)), np.linspace(0.0, 1.0, n), np.ones(len(ramp))])
    poses = [Pose(start + a * (end - start), q) for a in along]
    wrenches = np.zeros((len(scale), 6))
    wrenches[:, :3] = np.outer(scale, force)
    return poses, wrenches


class Contour(Skill):
    """Follow a vertical side face of a box keeping a horizontal force normal to it."""

    declaration = SkillDeclaration(
        name="contour",
        label="Contour",
        comment=(
            "Follow a side face of a box-shaped target from one end to the other while "
            "pressing against it with a force normal to the face (impedance control with "
            "a wrench overlay); the path comes from the target's KB geometry."
        ),
        kb_class="fof:ContourSkill",
        kind="fof:ContactSkill",
        parameters=(
            ParameterSpec("target", "fof:Artifact", "Target", "Box-shaped artifact to follow."),
            ParameterSpec(
                "edge",
                "str",
                "Edge",
                "Side face of the target's frame: '+x', '-x', '+y' or '-y'.",
                required=False,
                default="-x",
            ),
            ParameterSpec(
                "force", "float", "Force", "Normal force, N.", required=False, default=5.0
            ),
            ParameterSpec(
                "speed", "float", "Speed", "Following speed, m/s.", required=False, default=0.03
            ),
        ),
        outputs=(OutputSpec("max_force", "float", "Maximum force", "Largest ‖f‖, N."),),
    )

    def expand(self, params, kb):
        target, edge = params["target"], str(params["edge"])
        name = kb.qname(target)
        force, speed = float(params["force"]), float(params["speed"])
        if force <= 0.0 or speed <= 0.0:
            raise SkillError(f"contour: force and speed must be positive (got {force}, {speed})")
        if edge not in EDGES:
            raise SkillError(f"contour: edge must be one of {', '.join(EDGES)}, got {edge!r}")
        design = kb.design_of(target)
        geometry = None if design is None else kb.design(design).geometry
        if geometry is None or geometry.kind != "box":
            raise SkillError(f"contour: {name} needs box geometry")
        if kb.held_artifact(kb.equipped_tool()) is not None:
            raise SkillError(f"contour: the gripper holds an object; it cannot follow {name}")
        size = np.array([float(v) for v in geometry.size])
        frame = kb.world_pose(target)
        axes = frame.rotation_matrix
        if abs(float(axes[2, 2])) < 0.99:
            raise SkillError(f"contour: {name} is not upright; its side faces are not vertical")
        axis, sign = EDGES[edge]
        other = 1 - axis
        normal = sign * axes[:, axis]
        normal[2] = 0.0
        normal /= np.linalg.norm(normal)
        tangent = axes[:, other].copy()
        tangent[2] = 0.0
        tangent /= np.linalg.norm(tangent)
        half_length = 0.5 * size[other] - END_MARGIN
        if half_length <= 0.0:
            raise SkillError(f"contour: the {edge} face of {name} is too short to follow")
        bottom = float(frame.position[2]) - 0.5 * size[2]
        z = bottom + max(0.5 * size[2], MIN_TCP_HEIGHT)
        if z >= bottom + size[2]:
            raise SkillError(
                f"contour: {name} is {size[2]:.3f} m high; the fingers cannot touch its side "
                f"above the {MIN_TCP_HEIGHT - 0.01:.3f} m fingertip clearance"
            )
        face = frame.position + 0.5 * size[axis] * normal
        face = np.array([face[0], face[1], z]) + FINGER_FRONT * normal
        start, end = face - half_length * tangent, face + half_length * tangent
        q = tool_towards(-normal)
        out = STANDOFF * normal
        up = np.array([0.0, 0.0, APPROACH_CLEARANCE])
        stiffness = [1500.0, 1500.0, 1500.0, 150.0, 150.0, 150.0]
        stiffness[int(np.argmax(np.abs(normal[:2])))] = SOFT
        poses, wrenches = follow_profile(start, end, -force * normal, speed, q)
        self.normal, self.tangent, self.start, self.end = normal, tangent, start, end
        return [
            PrimitiveCall("close_gripper", {"expect_object": False}, "close"),
            PrimitiveCall(
                "planned_motion",
                {"target": Pose(start + out + up, q), "target_name": f"beside {name} {edge}"},
                "approach",
            ),
            PrimitiveCall(
                "cartesian_move",
                {"target": Pose(start + out, q), "target_name": f"beside {name} {edge}"},
                "descend",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": Pose(start - 0.01 * normal, q),
                    "target_name": f"the {edge} face of {name}",
                    "speed": 0.02,
                    "stop_on_contact": True,
                    "force_threshold": min(2.0, 0.5 * force),
                },
                "contact",
            ),
            PrimitiveCall(
                "motion_force_path",
                {"poses": poses, "wrenches": wrenches, "rate": RATE, "stiffness": stiffness},
                "follow",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": Pose(end + out + np.array([0.0, 0.0, 0.05]), q),
                    "target_name": "retreat",
                },
                "retreat",
            ),
        ]

    def effects(self, params, kb, outputs):
        return {"max_force": float(outputs["follow"]["max_force"])}
