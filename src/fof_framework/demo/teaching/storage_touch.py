"""A touch demonstrated on an object of a storage (thesis 8.2.1, Fig. 8.3a/c).

The teacher brings the closed fingers beside the first object of a storage row, at about
the height of its centre, moves slowly towards it along the row until the fingertips
meet its side face, taps it (a 6–9 N peak for 0.1–0.2 s: a touch has to pass the 5 N
contact threshold of the segmentation, 4.2.2) and retreats back and up. The person's
other hand steadies the object while it is tapped (the 0.15 kg housing would otherwise
be knocked off its place by a 6 N tap): the object is held static during the
demonstration and made dynamic again afterwards.

Randomised: the teacher's imperfections, the contact height (±8 mm about the object's
centre), the lateral offset from the row's line (±5 mm), the tap force and duration, and
the side the row is approached from (``from_end=True`` touches the last object of the
row, coming from beyond its end: the demonstrated exploration runs backwards along the
storage's place order, which the parameterization must notice).
"""

from __future__ import annotations

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from ...kb import StoredArtifact
from ..model import Demonstration
from .scene import FINGERS, Scene, make_teacher, start
from .skills import TaskFrame, _contact_move, _smoothstep
from .teacher import Move

TAP_FORCE = (6.0, 9.0)
"""Peak force of the tap on the object's side, N (above the 5 N contact threshold)."""


def tap_moves(
    contact: NDArray,
    normal: NDArray,
    orientation: NDArray,
    frame: TaskFrame,
    force: float,
    rise: int,
    hold: int,
    fall: int,
) -> list[Move]:
    """A push on a face: a smooth force pulse (``rise``, ``hold``, ``fall`` control
    periods, peak ``force`` N along −``normal``), one move per period, the set point 1 mm
    inside the face, labelled ``touch``."""
    k = np.arange(1, rise + hold + fall + 1)
    pulse = np.minimum(_smoothstep(k / rise), _smoothstep((rise + hold + fall - k) / fall))
    return [
        _contact_move(
            contact - 0.001 * normal,
            0.02,
            -force * p * normal,
            "touch",
            orientation,
            frame,
            soft=True,
            regulate=False,
        )
        for p in pulse
    ]


def _row_direction(scene: Scene, storage: str) -> NDArray:
    """Unit horizontal direction from the storage's first place to its last."""
    kb = scene.kb
    places = kb.places(kb.iri(storage))
    direction = kb.world_pose(places[-1]).position - kb.world_pose(places[0]).position
    direction[2] = 0.0
    return np.asarray(direction / np.linalg.norm(direction))


def storage_touch(
    scene: Scene,
    rng: np.random.Generator,
    *,
    storage: str = "vw:housing_storage",
    from_end: bool = False,
) -> Demonstration:
    """Record one touch on the first (``from_end``: last) occupied place of ``storage``.

    Raises:
        ValueError: the storage holds nothing in the scene's KB.
    """
    kb = scene.kb
    storage_iri = kb.iri(storage)
    occupants = {a.place: a.artifact for a in _stored(scene, storage)}
    places = kb.places(storage_iri)
    order = [p for p in (reversed(places) if from_end else places) if p in occupants]
    if not order:
        raise ValueError(f"storage_touch: {storage} holds no artifact to touch")
    artifact = occupants[order[0]]
    direction = _row_direction(scene, storage)
    heading = -direction if from_end else direction
    centre = kb.world_pose(artifact).position
    design = kb.design_of(artifact)
    if design is None:
        raise ValueError(f"storage_touch: {kb.qname(artifact)} has no design in the KB")
    half = 0.5 * float(abs(np.asarray(kb.design(design).geometry.size) @ np.abs(heading)))
    lateral = np.cross([0.0, 0.0, 1.0], heading)
    height = float(rng.uniform(-0.008, 0.008))
    offset = float(rng.uniform(-0.005, 0.005))
    face = centre - half * heading + height * np.array([0.0, 0.0, 1.0]) + offset * lateral
    normal = -heading  # the touched face looks back along the approach
    rotation = np.column_stack([lateral, np.array([0.0, 0.0, 1.0]), normal])
    frame = TaskFrame(rotation, face)
    orientation = np.array([1.0, 0.0, 0.0, 0.0])  # fingers down, closed
    contact = FINGERS.tcp_for_contact(face, orientation, normal)
    beside = contact + float(rng.uniform(0.03, 0.05)) * normal
    above = beside + np.array([0.0, 0.0, float(rng.uniform(0.05, 0.07))])
    body = scene.body(str(artifact))
    info = pb.getDynamicsInfo(body, -1, physicsClientId=scene.world.client)
    pb.changeDynamics(body, -1, mass=0.0, physicsClientId=scene.world.client)
    try:
        start(scene, above, orientation, FINGERS)
        teacher = make_teacher(scene, rng)
        force = float(rng.uniform(*TAP_FORCE))
        tap = tap_moves(contact, normal, orientation, frame, force, 5, int(rng.integers(3, 8)), 4)
        moves = [
            Move(beside, float(rng.uniform(0.8, 1.1)), label="approach", orientation=orientation),
            Move(beside, float(rng.uniform(0.1, 0.2)), label="approach", orientation=orientation),
            _contact_move(
                contact - 0.0015 * normal,
                float(rng.uniform(1.2, 1.6)),
                np.zeros(3),
                "approach",
                orientation,
                frame,
                soft=True,
            ),
            *tap,
            Move(beside, float(rng.uniform(0.4, 0.6)), label="retreat", orientation=orientation),
            Move(
                above,
                float(rng.uniform(0.5, 0.7)),
                label="retreat",
                hesitate=True,
                orientation=orientation,
            ),
        ]
        return teacher.guide(
            moves,
            label="touch",
            tool=FINGERS.name,
            environment=kb.qname(storage_iri),
            attributes={
                "force": force,
                "touched_artifact": kb.qname(artifact),
                "from_end": float(from_end),
                "speed": teacher.human.speed,
            },
        )
    finally:
        pb.changeDynamics(
            body,
            -1,
            mass=float(info[0]),
            localInertiaDiagonal=info[2],
            physicsClientId=scene.world.client,
        )


def _stored(scene: Scene, storage: str) -> list[StoredArtifact]:
    """What the scene's KB has in ``storage``, every design."""
    kb = scene.kb
    return [
        a
        for design in kb.instances_of("fof:Design")
        for a in kb.artifacts_of_design(design, kb.iri(storage))
    ]
