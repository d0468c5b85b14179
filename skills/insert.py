"""insert: insert the held artifact into the fit of a target along the place axis (thesis 8.2.2).

P is the insertion place frame (e.g. the bottom of a bore, z axis along the bore axis,
pointing out of the hole), T the placement transform of the held artifact's design at P
and H the current TCP pose relative to the held artifact, so F = P ∘ T ∘ H is the final
TCP pose. The insertion direction is −z of P; the entry lies ``depth`` above F along the
axis (default: twice T's offset along the axis, i.e. the held artifact's full length when
it stands on P — the deepest insertion a grasp from outside the hole allows):

=================  ===========================================================
planned_motion     collision-free to the pre-insertion pose, 3 cm above the entry
                   (TCP such that the held artifact is aligned with the place axis)
cartesian_move     along −axis towards F at ``speed``, stop on the first contact
                   (the first-contact frame of 8.2.2; fails without contact)
motion_force_path  set point on the axis at F with w_d = [0, 0, −force, 0, 0, 0] (tool
                   on environment) ramped up, held, ramped down; soft along the axis
open_gripper       release
cartesian_move     depart 8 cm along +axis (opposite to the insertion direction)
=================  ===========================================================

Effect: the artifact is placed on P (``kb.place_on``). Outputs: ``inserted_at`` (the
place) and ``max_force`` (largest measured ‖f‖ while inserting, N).
"""

import numpy as np

from fof_framework.geometry import Pose
from fof_framework.kb import SkillError, WorldStateError
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import VELOCITY_SCALE, OutputSpec, ParameterSpec, Skill, SkillDeclaration

PRE_INSERTION = 0.03
"""Distance of the pre-insertion pose above the entry along the place axis, m."""

DEPARTURE = 0.08
"""Length of the departure opposite to the insertion direction, m."""

RAMP_TIME = 0.2
"""Seconds of the force ramps up and down."""

HOLD_TIME = 0.5
"""Seconds the full insertion force is held at the final depth."""

RATE = 100.0
"""Sampling rate of the force profile, Hz."""

INSERT_STIFFNESS = (1500.0, 1500.0, 100.0, 60.0, 60.0, 60.0)
"""Impedance while inserting: soft along world z so that the wrench overlay sets the force."""


def force_profile(force: float, hold_time: float = HOLD_TIME) -> np.ndarray:
    """(N, 6) wrenches: ramp to [0, 0, −force] in RAMP_TIME, hold, ramp back to zero."""
    ramp = np.linspace(0.0, 1.0, max(2, round(RAMP_TIME * RATE) + 1))
    hold = np.ones(max(1, round(hold_time * RATE)))
    scale = np.concatenate([ramp, hold, ramp[::-1]])
    wrenches = np.zeros((len(scale), 6))
    wrenches[:, 2] = -force * scale
    return wrenches


def shifted(pose: Pose, offset: np.ndarray) -> Pose:
    """``pose`` translated by ``offset`` (world axes), orientation unchanged."""
    return Pose(pose.position + offset, pose.quaternion)


class Insert(Skill):
    """Insert the held artifact into a place (e.g. a bore) with force (peg in hole)."""

    declaration = SkillDeclaration(
        name="insert",
        label="Insert",
        comment=(
            "Insert the held artifact into the fit of a target object (peg in hole): move "
            "collision-free above the insertion place aligned with its axis, move along the "
            "axis until the first contact, push to the final depth with the desired force "
            "(impedance control with a wrench overlay), release and depart opposite to the "
            "insertion direction. The artifact ends on the insertion place."
        ),
        kb_class="fof:InsertSkill",
        kind="fof:ContactSkill",
        parameters=(
            ParameterSpec(
                "place",
                "fof:Place",
                "Insertion place",
                "Place to insert into; its frame is the final position (e.g. a bore bottom), "
                "its z axis the insertion axis pointing out of the hole.",
            ),
            ParameterSpec(
                "force", "float", "Force", "Insertion force, N.", required=False, default=10.0
            ),
            ParameterSpec(
                "depth",
                "float",
                "Depth",
                "Insertion depth from the entry to the final pose along the axis, m; when "
                "omitted twice the placement's offset along the axis.",
                required=False,
            ),
            ParameterSpec(
                "speed",
                "float",
                "Speed",
                "Speed of the motion until the first contact, m/s.",
                required=False,
                default=0.01,
            ),
            VELOCITY_SCALE,
        ),
        outputs=(
            OutputSpec("inserted_at", "fof:Place", "Insertion place"),
            OutputSpec("max_force", "float", "Maximum force", "Largest ‖f‖ reached, N."),
        ),
    )

    def expand(self, params, kb):
        place = params["place"]
        where = kb.qname(place)
        force, speed = float(params["force"]), float(params["speed"])
        if force <= 0.0 or speed <= 0.0:
            raise SkillError(
                f"insert into {where}: force and speed must be positive "
                f"(got {force} N, {speed} m/s)"
            )
        gripper = kb.equipped_tool()
        held = kb.held_artifact(gripper)
        if held is None:
            raise SkillError(
                f"insert into {where}: {kb.qname(gripper)} holds nothing to insert "
                "(pick the artifact first)"
            )
        design = kb.design_of(held)
        try:
            placement = kb.placement(design, place)
        except WorldStateError:
            raise SkillError(
                f"insert into {where}: the held {kb.qname(held)} ({kb.qname(design)}) "
                f"does not fit, {where} has no placement for {kb.qname(design)}"
            ) from None
        storage = kb.local_pose(place)[0]
        if place not in kb.free_places(storage):
            raise SkillError(f"insert into {where}: {where} is occupied")
        frame = kb.world_pose(place)
        axis = frame.rotation_matrix @ np.array([0.0, 0.0, 1.0])  # out of the hole
        depth = params.get("depth")
        depth = 2.0 * float(placement.position[2]) if depth is None else float(depth)
        if depth <= 0.0:
            raise SkillError(f"insert into {where}: depth must be positive (got {depth} m)")
        tcp_world = kb.world_pose(gripper) @ kb.tcp_transform(gripper)
        tcp_in_object = kb.world_pose(held).inverse() @ tcp_world
        final = frame @ placement @ tcp_in_object
        pre = shifted(final, (depth + PRE_INSERTION) * axis)
        departure = shifted(final, DEPARTURE * axis)
        wrenches = force_profile(force)
        wrenches[:, :3] = np.outer(-wrenches[:, 2], -axis)  # along the insertion direction
        self.artifact, self.place = held, place
        self.final_pose, self.pre_pose = final, pre
        name = f"{kb.qname(held)} into {where}"
        return [
            PrimitiveCall(
                "planned_motion",
                {
                    "target": pre,
                    "target_name": f"{name} pre-insertion",
                    "velocity_scale": params["velocity_scale"],
                },
                "approach",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": final,
                    "target_name": name,
                    "speed": speed,
                    "stop_on_contact": True,
                    "force_threshold": min(5.0, 0.5 * force),
                },
                "contact",
            ),
            PrimitiveCall(
                "motion_force_path",
                {
                    "poses": [final] * len(wrenches),
                    "wrenches": wrenches,
                    "rate": RATE,
                    "stiffness": INSERT_STIFFNESS,
                },
                "insert",
            ),
            PrimitiveCall("open_gripper", {}, "release"),
            PrimitiveCall(
                "cartesian_move",
                {"target": departure, "target_name": f"{name} departure"},
                "depart",
            ),
        ]

    def effects(self, params, kb, outputs):
        kb.place_on(self.artifact, self.place)
        return {"inserted_at": self.place, "max_force": float(outputs["insert"]["max_force"])}
