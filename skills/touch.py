"""touch: locate the next artifact of a storage by a linear exploration motion (thesis 8.2.1).

The exploration line is the best fit (SVD) through the positions of all places of the
storage, oriented from the first place (lowest place index) to the last (``reverse``: from
the last to the first), raised to the height of the object's centre (design placement)
plus ``approach_height`` and shifted ``lateral_offset`` to the left of its direction. The
TCP, with
the fingers closed and pointing down, explores along it from before the first place to
past the last one and stops at the first contact:

=================  ===========================================================
close_gripper      fingers closed (nothing expected between them)
planned_motion     collision-free to 6 cm above the start of the line
cartesian_move     down to the start of the line
cartesian_move     along the line, stop on contact (fails without contact)
cartesian_move     retreat: back towards the start and 5 cm up
=================  ===========================================================

Effect (thesis 8.2.1, "updating the inferred object position"): the touched place is the
place nearest to the contact point shifted by the finger half-thickness and half the
object's width along the line. If the KB has an artifact of the design there, its belief
is confirmed; otherwise the artifact the KB believed on the first occupied place is put
there (kb.place_on). Artifacts the KB believed on places the fingers swept through
without contact are not there: they are removed from the KB (their location is unknown).
Outputs: ``touched_artifact``, ``contact_point`` ("x y z" of the TCP at contact, m).

Parameterization from one demonstration (θ = f(X), 8.2.1): the first contact (threshold
rule) gives the contact point; the storage is the one whose place line passes nearest to
it (within :data:`MAX_LINE_DISTANCE`, the contact no further than a place pitch beyond the
row's ends); the line is translated to pass through the contact point (``approach_height``
above the object centre, ``lateral_offset`` beside the line: both relative to the storage's
places, not world coordinates) and oriented like the demonstrated motion before the
contact (the SVD direction may be anti-parallel to it: ``reverse``). The object is the
design of the artifact the KB has nearest to the contact in that storage.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from fof_framework.geometry import TOOL_DOWN, Pose
from fof_framework.kb import IRI, KnowledgeBase, SkillError
from fof_framework.primitive import PrimitiveCall
from fof_framework.skill import (
    OutputSpec,
    ParameterizationError,
    ParameterSpec,
    PrimitiveOutputs,
    Skill,
    SkillDeclaration,
    SkillPlan,
)
from fof_framework.skill_support import (
    FINGER_HALF_THICKNESS,
    half_extent,
    motion_before,
    required_contact,
)

if TYPE_CHECKING:
    from fof_framework.demo.model import Demonstration

APPROACH_CLEARANCE = 0.06
"""Height above the start of the line the planned motion goes to, m."""

RETREAT_HEIGHT = 0.05
"""Height of the retreat above the exploration line, m."""

START_CLEARANCE = 0.03
"""Minimum gap between the first object's face and the TCP at the start of the line, m."""

MAX_LINE_DISTANCE = 0.05
"""How far a demonstrated contact may lie from a storage's place line to be a touch of that
storage, m (a housing is 5 cm wide: the fingers touch its side within half of that)."""

MAX_LINE_SLOPE = 0.5
"""Largest |sin| of a place line's elevation for a storage to be explored by touch."""

UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class ExplorationLine:
    """The SVD best-fit line through a storage's places (thesis 8.2.1).

    Attributes:
        centroid: mean of the place positions (3,), world.
        direction: unit direction from the first place to the last (3,).
        places: the storage's places in place order.
        positions: their world positions (N, 3).
    """

    centroid: NDArray
    direction: NDArray
    places: tuple[IRI, ...]
    positions: NDArray

    @property
    def coordinates(self) -> NDArray:
        """Each place's coordinate along the line (N,), m from the centroid."""
        return np.asarray((self.positions - self.centroid) @ self.direction)

    @property
    def lateral(self) -> NDArray:
        """Unit horizontal vector to the left of the direction (z × direction)."""
        left = np.cross(UP, self.direction)
        return np.asarray(left / np.linalg.norm(left))

    def reversed(self) -> ExplorationLine:
        """The same line explored from the last place to the first."""
        return ExplorationLine(
            self.centroid, -self.direction, self.places[::-1], self.positions[::-1]
        )


def exploration_line(kb: KnowledgeBase, storage: IRI) -> ExplorationLine:
    """The best-fit line through the places of ``storage``.

    The direction is the principal right-singular vector of the centred place positions,
    signed to point from the first place to the last.
    """
    places = kb.places(storage)
    if len(places) < 2:
        raise SkillError(
            f"touch: {kb.qname(storage)} needs at least two places for an exploration line"
        )
    positions = np.array([kb.world_pose(p).position for p in places])
    centroid = positions.mean(axis=0)
    _, _, vt = np.linalg.svd(positions - centroid)
    direction = vt[0] / np.linalg.norm(vt[0])
    if float(direction @ (positions[-1] - positions[0])) < 0.0:
        direction = -direction
    return ExplorationLine(centroid, direction, tuple(places), positions)


@dataclass(frozen=True, kw_only=True)
class TouchPlan(SkillPlan):
    """The exploration line, the line's height and half the object's width along it."""

    line: ExplorationLine
    height: float
    half_width: float

    def touched_place(self, contact: NDArray) -> tuple[int, IRI]:
        """Index and IRI of the place nearest to the object centre a TCP contact implies."""
        line = self.line
        at = float((contact - line.centroid) @ line.direction)
        at += FINGER_HALF_THICKNESS + self.half_width
        index = int(np.argmin(np.abs(line.coordinates - at)))
        return index, line.places[index]


class Touch(Skill[TouchPlan]):
    """Explore along the storage's places until contact; correct the KB's belief."""

    declaration = SkillDeclaration(
        name="touch",
        label="Touch",
        comment=(
            "Locate the next artifact of a design in a storage by touch: a linear "
            "exploration motion along the best-fit line through the storage's places "
            "(SVD), at the height of the object's centre, that stops at the first contact; "
            "the KB's belief of where the artifact is gets corrected (thesis 8.2.1)."
        ),
        kb_class="fof:TouchSkill",
        kind="fof:ContactSkill",
        parameters=(
            ParameterSpec("storage", "fof:StorageDevice", "Storage", "Storage to explore."),
            ParameterSpec("object", "fof:Design", "Object", "Design of the artifact to locate."),
            ParameterSpec(
                "approach_height",
                "float",
                "Approach height",
                "Height of the exploration line above the object's centre.",
                "m",
                required=False,
                default=0.0,
            ),
            ParameterSpec(
                "lateral_offset",
                "float",
                "Lateral offset",
                "Shift of the exploration line to the left of its direction (horizontal).",
                "m",
                required=False,
                default=0.0,
            ),
            ParameterSpec(
                "reverse",
                "bool",
                "Reverse",
                "Explore from the storage's last place towards its first.",
                required=False,
                default=False,
            ),
            ParameterSpec(
                "speed",
                "float",
                "Speed",
                "Exploration speed.",
                "m/s",
                required=False,
                default=0.03,
            ),
            ParameterSpec(
                "force_threshold",
                "float",
                "Force threshold",
                "Contact force that ends the exploration. A touch is a slight, brief "
                "contact (thesis 4.1.3): a free-standing 0.15 kg housing starts to slide "
                "below 1 N, so the default stays well under the 5 N contact threshold that "
                "segments demonstrations (4.2.2).",
                "N",
                required=False,
                default=0.3,
            ),
        ),
        outputs=(
            OutputSpec("touched_artifact", "fof:Artifact", "Touched artifact"),
            OutputSpec(
                "contact_point", "str", "Contact point", "TCP at contact, 'x y z' in metres."
            ),
        ),
    )

    def expand(self, params: Mapping[str, Any], kb: KnowledgeBase) -> TouchPlan:
        storage, design = params["storage"], params["object"]
        line = exploration_line(kb, storage)
        if abs(float(line.direction @ UP)) > MAX_LINE_SLOPE:
            raise SkillError(
                f"touch: the places of {kb.qname(storage)} lie one above the other, not in "
                "a row to explore horizontally"
            )
        if params.get("reverse", False):
            line = line.reversed()
        first = line.places[0]
        centre = kb.world_pose(first) @ kb.placement(design, first)
        height = float(centre.position[2]) + params["approach_height"]
        s = line.coordinates
        pitch = float(s[-1] - s[0]) / (len(line.places) - 1)
        half = half_extent(kb.design(design).geometry, centre.rotation_matrix, line.direction)
        lead = max(pitch / 2, half + FINGER_HALF_THICKNESS + START_CLEARANCE)

        shift = float(params.get("lateral_offset", 0.0)) * line.lateral

        def point(at: float) -> NDArray:
            p = line.centroid + at * line.direction + shift
            return np.asarray(p + np.array([0.0, 0.0, height - float(p[2])]))

        start, end = point(s[0] - lead), point(s[-1] + pitch / 2)
        up = np.array([0.0, 0.0, APPROACH_CLEARANCE])
        name = kb.qname(storage)
        calls = (
            PrimitiveCall("close_gripper", {"expect_object": False}, "close"),
            PrimitiveCall(
                "planned_motion",
                {"target": Pose(start + up, TOOL_DOWN), "target_name": f"{name} exploration"},
                "approach",
            ),
            PrimitiveCall(
                "cartesian_move",
                {"target": Pose(start, TOOL_DOWN), "target_name": f"{name} exploration start"},
                "descend",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": Pose(end, TOOL_DOWN),
                    "target_name": f"the end of {name}",
                    "speed": params["speed"],
                    "stop_on_contact": True,
                    "force_threshold": params["force_threshold"],
                },
                "explore",
            ),
            PrimitiveCall(
                "cartesian_move",
                {
                    "target": Pose(start + np.array([0.0, 0.0, RETREAT_HEIGHT]), TOOL_DOWN),
                    "target_name": f"{name} retreat",
                },
                "retreat",
            ),
        )
        return TouchPlan(params=params, calls=calls, line=line, height=height, half_width=half)

    def effects(
        self, plan: TouchPlan, kb: KnowledgeBase, outputs: PrimitiveOutputs
    ) -> dict[str, Any]:
        params = plan.params
        contact = outputs["explore"]["contact_pose"].position
        index, place = plan.touched_place(contact)
        stored = kb.artifacts_of_design(params["object"], params["storage"])
        order = {p: i for i, p in enumerate(plan.line.places)}
        occupant = next((a.artifact for a in stored if a.place == place), None)
        passed = [a.artifact for a in stored if a.place in order and order[a.place] < index]
        if occupant is not None:
            touched = occupant
        elif stored:  # the one believed first along the exploration
            touched = min(stored, key=lambda a: order.get(a.place, len(order))).artifact
            kb.place_on(touched, place)
        else:
            raise SkillError(
                f"touch: contact at {kb.qname(place)}, but the KB has no artifact of "
                f"{kb.qname(params['object'])} in {kb.qname(params['storage'])}"
            )
        for artifact in passed:
            if artifact != touched:
                kb.remove_artifact(artifact)
        x, y, z = (float(v) for v in contact)
        return {"touched_artifact": touched, "contact_point": f"{x:.4f} {y:.4f} {z:.4f}"}

    def anticipate(self, params: Mapping[str, Any], kb: KnowledgeBase) -> dict[str, Any]:
        """The touch finds what the KB believes first along the exploration (the world
        may differ: that is what the run finds out and corrects)."""
        plan = self.expand(params, kb)
        order = {p: i for i, p in enumerate(plan.line.places)}
        believed = sorted(
            (order[a.place], str(a.artifact), a.artifact)
            for a in kb.artifacts_of_design(params["object"], params["storage"])
            if a.place is not None and a.place in order
        )
        if not believed:
            raise SkillError(
                f"touch: the KB has no artifact of {kb.qname(params['object'])} in "
                f"{kb.qname(params['storage'])} to find"
            )
        return {"touched_artifact": believed[0][2]}

    def parameterize(self, segment: Demonstration, kb: KnowledgeBase) -> dict[str, Any]:
        contact_index, _ = required_contact(
            segment, "touch", "a touch is parameterized from where the fingers met the object"
        )
        contact = np.asarray(segment.position[contact_index], dtype=float)
        storage, line, distance = nearest_storage_line(kb, contact)
        if storage is None or line is None:
            raise ParameterizationError(
                "touch: the KB has no storage with at least two places to explore"
            )
        if distance > MAX_LINE_DISTANCE:
            x, y, z = contact
            raise ParameterizationError(
                f"touch: the demonstrated contact at ({x:.3f}, {y:.3f}, {z:.3f}) m is "
                f"{distance:.3f} m from the place line of the nearest storage "
                f"{kb.qname(storage)} (at most {MAX_LINE_DISTANCE} m): touch an object "
                "of a storage"
            )
        reverse = bool(float(motion_before(segment, contact_index) @ line.direction) < 0.0)
        design = _nearest_design(kb, line, contact)
        if design is None:
            raise ParameterizationError(
                f"touch: the KB has no artifact in {kb.qname(storage)}, so the design to "
                "locate is unknown; add the pick's design to the storage or give 'object'"
            )
        centre = kb.world_pose(line.places[0]) @ kb.placement(design, line.places[0])
        offset = contact - line.centroid
        return {
            "storage": storage,
            "object": design,
            "approach_height": round(float(contact[2] - centre.position[2]), 4),
            "lateral_offset": round(float(offset @ line.lateral) * (-1 if reverse else 1), 4),
            "reverse": reverse,
        }


def nearest_storage_line(
    kb: KnowledgeBase, point: NDArray
) -> tuple[IRI | None, ExplorationLine | None, float]:
    """The storage whose place line passes nearest to ``point``, its line and the distance.

    Only points beside the row count: at most one place pitch beyond its first or last
    place along the line (a touch beyond that is not on the row). Storages with fewer than
    two places have no line.
    """
    best: tuple[IRI | None, ExplorationLine | None, float] = (None, None, float("inf"))
    for storage in kb.instances_of("fof:StorageDevice"):
        try:
            line = exploration_line(kb, storage)
        except SkillError:
            continue  # fewer than two places: no line
        if abs(float(line.direction @ UP)) > MAX_LINE_SLOPE:
            continue  # places stacked along a bore axis (a fixture): no row to explore
        s = line.coordinates
        pitch = float(s[-1] - s[0]) / (len(s) - 1)
        offset = np.asarray(point, dtype=float) - line.centroid
        along = float(offset @ line.direction)
        if not s[0] - pitch <= along <= s[-1] + pitch:
            continue
        across = offset - along * line.direction
        horizontal = float(np.linalg.norm(across - float(across @ UP) * UP))
        if horizontal < best[2]:
            best = (storage, line, horizontal)
    return best


def _nearest_design(kb: KnowledgeBase, line: ExplorationLine, point: NDArray) -> IRI | None:
    """Design of the artifact the KB believes on the line's places nearest to ``point``."""
    nearest: tuple[float, IRI | None] = (float("inf"), None)
    for place in line.places:
        for artifact in kb.artifacts_on(place):
            design = kb.design_of(artifact)
            d = float(np.linalg.norm(kb.world_pose(artifact).position - point))
            if design is not None and d < nearest[0]:
                nearest = (d, design)
    return nearest[1]
