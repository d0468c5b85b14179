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

Learnt from one demonstration (θ = f(X), 8.2.2, Fig. 8.5b): ``demonstrated_path`` holds
the TCP poses and the wrenches of the demonstration from its first contact (threshold
rule, 4.2.2) to the end of the insertion (the gripper opening), relative to the frame of
P, so that the strategy is replayed at any other pose of the target. The primitives are
then:

=================  ===========================================================
planned_motion     collision-free to the first-contact pose, lifted 3 cm along the
                   place axis (a planner cannot plan *into* contact)
motion_force_path  down to the first-contact pose at ``speed``, then the demonstrated
                   poses with the demonstrated wrench overlay (Eq. 7.1), mapped through
                   the place's current world pose; the wrench ramped to 0 at the end
open_gripper       release
cartesian_move     depart 8 cm along +axis from the last demonstrated pose
=================  ===========================================================

``force`` and ``depth`` do not apply then (the demonstration gives both). The place is the
free place nearest to the demonstrated end pose (the TCP within
:data:`TARGET_RADIUS` of its axis, at most :data:`TARGET_HEIGHT` above it); the grasp is
assumed to be the design's, as in the demonstration.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from fof_framework.constants import FORCE_THRESHOLD, HOLDING
from fof_framework.geometry import Pose
from fof_framework.kb import IRI, KnowledgeBase, SkillError, WorldStateError
from fof_framework.primitive import FramePose, PrimitiveCall
from fof_framework.skill import (
    VELOCITY_SCALE,
    OutputSpec,
    ParameterizationError,
    ParameterSpec,
    PrimitiveOutputs,
    Skill,
    SkillDeclaration,
    SkillPlan,
)
from fof_framework.skill_support import (
    FORCE_RAMP_TIME,
    PROFILE_RATE,
    decode_path,
    encode_path,
    force_profile,
    free_place_under,
    required_contact,
    shifted,
)

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration

PRE_INSERTION = 0.03
"""Distance of the pre-insertion pose above the entry along the place axis, m."""

DEPARTURE = 0.08
"""Length of the departure opposite to the insertion direction, m."""

HOLD_TIME = 0.5
"""Seconds the full insertion force is held at the final depth."""

INSERT_STIFFNESS = (1500.0, 1500.0, 100.0, 60.0, 60.0, 60.0)
"""Impedance while inserting: soft along world z so that the wrench overlay sets the force."""

TARGET_RADIUS = 0.02
"""Largest distance of the demonstrated end TCP from a place's axis for that place to be
the insertion target, m (the bore radius plus the teacher's search)."""

TARGET_HEIGHT = 0.15
"""Largest height of the demonstrated end TCP above the target place, m."""


@dataclass(frozen=True, kw_only=True)
class InsertPlan(SkillPlan):
    """The held artifact and the insertion place it ends on."""

    artifact: IRI
    place: IRI


class Insert(Skill[InsertPlan]):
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
                "force", "float", "Force", "Insertion force.", "N", required=False, default=10.0
            ),
            ParameterSpec(
                "depth",
                "float",
                "Depth",
                "Insertion depth from the entry to the final pose along the axis; when "
                "omitted twice the placement's offset along the axis.",
                "m",
                required=False,
            ),
            ParameterSpec(
                "speed",
                "float",
                "Speed",
                "Speed of the motion until the first contact.",
                "m/s",
                required=False,
                default=0.01,
            ),
            ParameterSpec(
                "demonstrated_path",
                "str",
                "Demonstrated path",
                "TCP poses and wrenches from the first contact to the end of a demonstrated "
                "insertion, relative to the place frame: samples 'x y z qx qy qz qw fx fy fz "
                "tx ty tz' separated by ';' (replaces force and depth).",
                required=False,
            ),
            ParameterSpec(
                "path_rate",
                "float",
                "Path rate",
                "Sampling rate of the demonstrated path.",
                "Hz",
                required=False,
                default=50.0,
            ),
            VELOCITY_SCALE,
        ),
        outputs=(
            OutputSpec("inserted_at", "fof:Place", "Insertion place"),
            OutputSpec("max_force", "float", "Maximum force", "Largest ‖f‖ reached.", "N"),
        ),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> InsertPlan:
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
        if design is None:
            raise SkillError(f"insert into {where}: the held {kb.qname(held)} has no design")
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
        if params.get("demonstrated_path"):
            calls = _demonstrated_calls(params, frame, place, f"{kb.qname(held)} into {where}")
            return InsertPlan(params=params, calls=calls, artifact=held, place=place)
        depth = params.get("depth")
        depth = 2.0 * float(placement.position[2]) if depth is None else float(depth)
        if depth <= 0.0:
            raise SkillError(f"insert into {where}: depth must be positive (got {depth} m)")
        tcp_world = kb.world_pose(gripper) @ kb.tcp_transform(gripper)
        tcp_in_object = kb.world_pose(held).inverse() @ tcp_world
        final_in_place = placement @ tcp_in_object
        final = frame @ final_in_place
        # The pre-insertion pose and the departure lie on the place's z axis above the final
        # pose: as poses in the place frame they are shifted along its z.
        pre = FramePose(place, shifted(final_in_place, [0, 0, depth + PRE_INSERTION]), "entry")
        departure = FramePose(place, shifted(final_in_place, [0, 0, DEPARTURE]), "departure")
        wrenches = force_profile(-force * axis, HOLD_TIME)  # along the insertion direction
        name = f"{kb.qname(held)} into {where}"
        calls = (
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
                    "target": FramePose(place, final_in_place, "final"),
                    "target_name": name,
                    "speed": speed,
                    "stop_on_contact": True,
                    "force_threshold": min(FORCE_THRESHOLD, 0.5 * force),
                },
                "contact",
            ),
            PrimitiveCall(
                "motion_force_path",
                {
                    "poses": [final] * len(wrenches),
                    "wrenches": wrenches,
                    "rate": PROFILE_RATE,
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
        )
        return InsertPlan(params=params, calls=calls, artifact=held, place=place)

    def effects(
        self, plan: InsertPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        kb.place_on(plan.artifact, plan.place)
        return {"inserted_at": plan.place, "max_force": float(outputs["insert"]["max_force"])}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """The held artifact ends on the insertion place (as :meth:`effects`)."""
        plan = self.expand(params, kb)
        kb.place_on(plan.artifact, plan.place)
        return {"inserted_at": plan.place}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        contact, _ = required_contact(
            segment, "insert", "an insertion is learnt from its first contact on"
        )
        held = np.asarray(segment.grasp) == HOLDING
        if not held[contact]:
            raise ParameterizationError(
                "insert: nothing is held at the first contact; an insertion needs the "
                "inserted object in the gripper"
            )
        released = np.flatnonzero(~held[contact:])
        end = contact + int(released[0]) if released.size else len(segment)
        if end - contact < 2:
            raise ParameterizationError(
                f"insert: the object is released {end - contact} sample(s) after the first "
                "contact; an insertion needs the motion in contact"
            )
        tcp = [Pose(p, q) for p, q in zip(segment.position, segment.quaternion, strict=True)]
        place = nearest_insertion_place(kb, tcp[end - 1].position)
        frame = kb.world_pose(place)
        to_place = frame.inverse()
        rotation = frame.rotation_matrix
        relative = [to_place @ pose for pose in tcp[contact:end]]
        wrench = np.hstack([segment.force[contact:end], segment.torque[contact:end]])
        wrench_in_place = np.hstack([wrench[:, :3] @ rotation, wrench[:, 3:] @ rotation])
        return {
            "place": place,
            "demonstrated_path": encode_path(relative, wrench_in_place),
            "path_rate": float(segment.sample_rate),
        }


def nearest_insertion_place(kb: KnowledgeBase, tcp: np.ndarray) -> IRI:
    """The free place whose axis passes nearest to the demonstrated end TCP position.

    Raises:
        ParameterizationError: no free place within :data:`TARGET_RADIUS` of its axis and
            :data:`TARGET_HEIGHT` above it.
    """
    place = free_place_under(kb, tcp, radius=TARGET_RADIUS, height=TARGET_HEIGHT)
    if place is None:
        x, y, z = tcp
        raise ParameterizationError(
            f"insert: no free place of the KB has its axis within {TARGET_RADIUS} m of the "
            f"demonstrated end of the insertion at ({x:.3f}, {y:.3f}, {z:.3f}) m; the "
            "insertion target must be modelled with a free insertion place"
        )
    return place


def _demonstrated_calls(
    params: Mapping[str, Any], frame: Pose, place: IRI, name: str
) -> tuple[PrimitiveCall, ...]:
    """The primitives of a demonstrated insertion (module docstring, second table)."""
    try:
        relative, wrenches = decode_path(params["demonstrated_path"], f"insert into {name}")
    except ValueError as exc:
        raise SkillError(f"{exc} (parameter demonstrated_path)") from None
    rate = float(params["path_rate"])
    if rate <= 0.0:
        raise SkillError(f"insert into {name}: path_rate must be positive (got {rate} Hz)")
    speed = float(params["speed"])
    if speed <= 0.0:
        raise SkillError(f"insert into {name}: speed must be positive (got {speed} m/s)")
    rotation = frame.rotation_matrix
    first, last = relative[0], relative[-1]
    pre = shifted(first, [0, 0, PRE_INSERTION])
    # the approach from the planned pre-contact pose down to the first contact, unguarded
    # (the demonstration's contact may be missed by a millimetre: the path goes on)
    steps = max(2, round(PRE_INSERTION / speed * rate))
    approach = [
        frame @ Pose(pre.position + t * (first.position - pre.position), first.quaternion)
        for t in np.linspace(0.0, 1.0, steps, endpoint=False)
    ]
    poses = approach + [frame @ pose for pose in relative]
    world = np.hstack([wrenches[:, :3] @ rotation.T, wrenches[:, 3:] @ rotation.T])
    ramp = np.linspace(1.0, 0.0, max(2, round(FORCE_RAMP_TIME * rate) + 1))[1:]
    poses += [poses[-1]] * len(ramp)
    world = np.vstack([np.zeros((steps, 6)), world, np.outer(ramp, world[-1])])
    return (
        PrimitiveCall(
            "planned_motion",
            {
                "target": FramePose(place, pre, "pre-contact"),
                "target_name": f"{name} pre-contact",
                "velocity_scale": params["velocity_scale"],
            },
            "approach",
        ),
        PrimitiveCall(
            "motion_force_path",
            {"poses": poses, "wrenches": world, "rate": rate, "stiffness": INSERT_STIFFNESS},
            "insert",
        ),
        PrimitiveCall("open_gripper", {}, "release"),
        PrimitiveCall(
            "cartesian_move",
            {
                "target": FramePose(place, shifted(last, [0, 0, DEPARTURE]), "departure"),
                "target_name": f"{name} departure",
            },
            "depart",
        ),
    )
