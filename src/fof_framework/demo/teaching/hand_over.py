"""Teaching script of the hand-over skill: a human hand touches, pulls, pushes or lifts.

KROCO-style (thesis 4.1.3, 4.3.1: "recorded by holding the end-effector with one hand and
touching it with the other hand, leading to a small position displacement"): the teacher
brings the robot, a tool in its closed hand (:data:`~.scene.TOOLS` except the bare
fingers), to a hand-over pose above the table and holds it there with a compliant grip
(moderate stiffness), labelled ``approach``; during ``hand_over`` a simulated human hand
(a dynamic 8 × 8 × 3 cm pad held by a force-limited pybullet constraint whose target is
updated every control period) comes in, acts on the held object and leaves; during
``retreat`` the robot either keeps the object or opens the hand (h → −1; the object
drops).

Environments (issue 11: an independent simulator's hand-overs were read as presses half
the time, so the hand does more than one thing), each its own family
(``attributes["family"]``, ``"hand_over:<touch|pull|push|lift>"``):

* ``hand_touch`` — the hand touches the object's side or (three in ten) its end face from
  below: half the time just briefly (5–8 N, held 0.05–0.15 s), otherwise firmly (8–12 N,
  0.2–0.6 s);
* ``hand_pull`` — the hand hooks behind the object and drags it towards the person with
  5–15 N (a pulling hand acts on the object's far side);
* ``hand_push`` — the hand pushes the object away from the person or sideways with a firm
  8–20 N for 0.3–0.8 s (the object gives way by force / grip stiffness, 1–3 cm);
* ``hand_lift`` — the hand takes the object from below and lifts it by 1–3 cm, up to
  10–20 N (the grip's compliance sets the force): the tool presses down on the hand,
  the recorded f_z < 0 while the TCP rises.

The force-limited constraint sets the hand's force; the wrench (what the tool exerts on
its environment, here the hand) is measured from the real contacts of the pad with the
held object.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pybullet as pb
from numpy.typing import NDArray

from ...geometry import Pose, quaternion_from_matrix
from ..model import Demonstration
from .scene import DOWN, Scene, choose, get_tool, make_teacher, rotation_about, start
from .teacher import Move

TOOLS: tuple[str, ...] = ("bar", "cylinder", "short_cylinder")
"""Objects handed over (the hand-held tools)."""
ENVIRONMENTS: tuple[str, ...] = ("hand_touch", "hand_pull", "hand_push", "hand_lift")
"""Environments of ``hand_over`` (one family each, see the module docstring)."""
FAMILIES: tuple[str, ...] = tuple(f"hand_over:{e.removeprefix('hand_')}" for e in ENVIRONMENTS)
"""Family labels (``attributes["family"]``), one per environment."""

TOUCH_BRIEF_FORCE = (5.0, 8.0)
"""Force of a hand that just touches, N (above the 5 N contact threshold at its peak)."""
TOUCH_FIRM_FORCE = (8.0, 12.0)
"""Force of a firm touch, N."""
PULL_FORCE = (5.0, 15.0)
"""Force of a pulling hand, N."""
PUSH_FORCE = (8.0, 20.0)
"""Force of a pushing hand, N."""
LIFT_HEIGHT = (0.01, 0.03)
"""How far a lifting hand rises beyond the first touch, m."""
LIFT_FORCE = (10.0, 20.0)
"""Most a lifting hand pushes up with, N."""
PHASE_TIMES = ((0.3, 0.5), (0.15, 0.3), (0.2, 0.6), (0.3, 0.5))
"""Ranges of the hand's phases, s: coming in, pressing, holding, leaving."""
BRIEF_TIMES = ((0.3, 0.5), (0.1, 0.2), (0.05, 0.15), (0.25, 0.4))
"""Phases of a brief touch, s."""
PUSH_TIMES = ((0.3, 0.5), (0.25, 0.45), (0.3, 0.8), (0.3, 0.5))
"""Phases of a push or a lift, s (a firmer, longer action)."""

PAD_HALF_EXTENTS = (0.04, 0.04, 0.015)
"""Half size of the simulated hand, m (8 × 8 × 3 cm, z = its thin side)."""
PAD_MASS = 0.1
"""Mass of the simulated hand, kg."""
HOLD_STIFFNESS = (600.0, 1200.0, 25.0, 40.0)
"""Ranges of the teacher's translational (N/m) and rotational (Nm/rad) stiffness while
holding the robot still (compliant: the touch displaces the object by millimetres)."""
_PARK = np.array([1.2, -1.5, 0.1])

_ATTRIBUTE = "_teaching_hand_pad"
"""Attribute of the :class:`~fof_framework.sim.world.SimWorld` caching the hand body."""


def _pad(scene: Scene) -> tuple[int, int]:
    """The hand body and its driving constraint (created once per scene)."""
    pad = getattr(scene.world, _ATTRIBUTE, None)
    if pad is None:
        c = scene.world.client
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=PAD_HALF_EXTENTS, physicsClientId=c)
        vis = pb.createVisualShape(
            pb.GEOM_BOX,
            halfExtents=PAD_HALF_EXTENTS,
            rgbaColor=[0.9, 0.75, 0.6, 1.0],
            physicsClientId=c,
        )
        body = pb.createMultiBody(
            PAD_MASS, col, vis, basePosition=_PARK.tolist(), physicsClientId=c
        )
        pb.changeDynamics(
            body, -1, lateralFriction=1.0, linearDamping=0.0, angularDamping=0.0, physicsClientId=c
        )
        cid = pb.createConstraint(
            body,
            -1,
            -1,
            -1,
            pb.JOINT_FIXED,
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            _PARK.tolist(),
            physicsClientId=c,
        )
        pad = (body, cid)
        setattr(scene.world, _ATTRIBUTE, pad)
    return pad


def _place_pad(scene: Scene, position: NDArray, orientation: NDArray, force: float) -> None:
    body, _ = _pad(scene)
    c = scene.world.client
    pb.resetBasePositionAndOrientation(
        body, position.tolist(), orientation.tolist(), physicsClientId=c
    )
    pb.resetBaseVelocity(body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=c)
    _drive(scene, position, orientation, force)


def _drive(scene: Scene, position: NDArray, orientation: NDArray, force: float) -> None:
    _, cid = _pad(scene)
    pb.changeConstraint(
        cid,
        jointChildPivot=position.tolist(),
        jointChildFrameOrientation=orientation.tolist(),
        maxForce=float(force),
        physicsClientId=scene.world.client,
    )


def _mj(u: float) -> float:
    u = min(max(u, 0.0), 1.0)
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u))


def hand_over(
    scene: Scene,
    rng: np.random.Generator,
    *,
    tool: str | None = None,
    environment: str | None = None,
    on_sample: Callable[..., None] | None = None,
) -> Demonstration:
    """Hold a tool still while a human hand touches, pulls, pushes or lifts it.

    The environment is the hand's action (:data:`ENVIRONMENTS`); its family is recorded
    in ``attributes["family"]``.
    """
    t = get_tool(choose(rng, tool, TOOLS, "tool"), TOOLS)
    env = choose(rng, environment, ENVIRONMENTS, "environment")
    robot = scene.robot
    # hand-over pose high above the free table area left of the box staple
    pose_tcp = np.array(
        [rng.uniform(-0.42, -0.3), rng.uniform(-0.32, -0.18), rng.uniform(1.0, 1.1)]
    )
    yaw = float(rng.uniform(-0.6, 0.6))
    o = quaternion_from_matrix(
        rotation_about(np.array([0.0, 0.0, 1.0]), yaw) @ Pose(np.zeros(3), DOWN).rotation_matrix
    )
    z = np.array([0.0, 0.0, -1.0])  # tool axis (pointing down)
    tcp0 = pose_tcp + np.append(rng.uniform(-0.04, 0.04, size=2), rng.uniform(0.02, 0.05))
    k_t, k_r = float(rng.uniform(*HOLD_STIFFNESS[:2])), float(rng.uniform(*HOLD_STIFFNESS[2:]))
    # where and how the hand acts (the person stands on the far side, +x)
    style = env.removeprefix("hand_")
    kind = "any"
    press_depth = 0.02  # target beyond the surface: the constraint saturates at ``force``
    timing = PHASE_TIMES
    lift = 0.0
    if style == "lift" or (style == "touch" and rng.random() < 0.3):
        side = "below"  # the end face, from below
        d = np.array([0.0, 0.0, 1.0])
        contact = pose_tcp + t.reach * z
    else:
        side = "side"
        if style == "pull":  # the hand acts on the object's far side, towards the person
            kind = "towards"
            phi = float(rng.uniform(-0.6, 0.6))
        elif style == "push" and rng.random() < 0.4:
            kind = "sideways"
            phi = float(rng.choice([-1.0, 1.0])) * np.pi / 2 + float(rng.uniform(-0.4, 0.4))
        elif style == "push":
            kind = "away"
            phi = float(rng.uniform(-0.6, 0.6))
        else:
            kind = "any"
            phi = float(rng.uniform(0.0, 2 * np.pi))
        d = np.array([np.cos(phi), np.sin(phi), 0.0])
        if style != "pull":
            d = -d  # pushes from the person's side (or from aside) into the object
        radius = t.radius if t.radius > 0 else t.half_extents[0] * 1.2
        along = float(rng.uniform(0.55, 0.85)) * t.reach + 0.02
        contact = pose_tcp + along * z - radius * d
    if style == "touch" and rng.random() < 0.5:  # a hand that just touches, briefly
        kind = "brief"
        force = float(rng.uniform(*TOUCH_BRIEF_FORCE))
        timing = BRIEF_TIMES
    elif style == "touch":
        kind = "firm"
        force = float(rng.uniform(*TOUCH_FIRM_FORCE))
    elif style == "pull":
        force = float(rng.uniform(*PULL_FORCE))
    elif style == "push":
        force = float(rng.uniform(*PUSH_FORCE))
        timing = PUSH_TIMES
        press_depth = force / k_t + 0.01  # the object gives way by force / k_t
    else:  # lift: the hand rises by ``lift``; the grip's compliance sets the force
        kind = "up"
        lift = float(rng.uniform(*LIFT_HEIGHT))
        force = float(rng.uniform(*LIFT_FORCE))
        press_depth = lift
        timing = PUSH_TIMES
    pad_axis = d
    ref = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    px = np.cross(ref, pad_axis)
    px /= np.linalg.norm(px)
    pad_rot = np.column_stack([px, np.cross(pad_axis, px), pad_axis])
    pad_q = quaternion_from_matrix(pad_rot)
    half = PAD_HALF_EXTENTS[2]
    # for a pull, the pad's far face hooks behind the object... the pad centre lies
    # half a thickness before the contact point either way
    pad_contact = contact - half * d
    pad_start = pad_contact - float(rng.uniform(0.06, 0.1)) * d + rng.normal(0.0, 0.01, 3)

    stiffness = np.array([k_t] * 3 + [k_r] * 3)
    damping = np.array([2.0 * np.sqrt(k_t * 4.0)] * 3 + [0.8] * 3)
    release = bool(rng.random() < 0.5)
    teacher = make_teacher(scene, rng)
    human = teacher.human
    dt = robot.dt
    n_in, n_press, n_hold, n_out = (round(float(rng.uniform(a, b)) / dt) for a, b in timing)
    contact_time = (n_in + n_press + n_hold + n_out + 5) * dt * human.speed
    moves = [
        Move(pose_tcp, float(rng.uniform(0.6, 0.9)), label="approach", orientation=o),
        Move(
            pose_tcp,
            float(rng.uniform(0.15, 0.3)),
            stiffness=stiffness,
            damping=damping,
            label="approach",
            orientation=o,
        ),
        Move(
            pose_tcp,
            contact_time,
            stiffness=stiffness,
            damping=damping,
            label="hand_over",
            orientation=o,
        ),
        Move(
            pose_tcp,
            float(rng.uniform(0.4, 0.6)),
            stiffness=stiffness,
            damping=damping,
            label="retreat",
            orientation=o,
        ),
        Move(
            pose_tcp + np.array([0.0, 0.0, float(rng.uniform(0.03, 0.06))]),
            float(rng.uniform(0.4, 0.6)),
            label="retreat",
            hesitate=True,
            orientation=o,
        ),
    ]
    steps = [max(1, round(human.duration(m.duration) / dt)) for m in moves]
    bounds = np.concatenate([[0], np.cumsum(steps)])
    t0 = int(bounds[2])
    open_at = int(bounds[3]) + 3 if release else None

    start(scene, tcp0, o, t)
    _place_pad(scene, pad_start, pad_q, force + 2.0)
    contact_end = pad_contact + press_depth * d

    def hook(i: int, state: object) -> None:
        k = i - t0
        if 0 <= k < n_in:
            p = pad_start + _mj((k + 1) / n_in) * (pad_contact - pad_start)
            _drive(scene, p, pad_q, force + 2.0)
        elif n_in <= k < n_in + n_press:
            s = _mj((k - n_in + 1) / n_press)
            _drive(
                scene,
                pad_contact + s * (contact_end - pad_contact),
                pad_q,
                PAD_MASS * 9.81 + s * force,
            )
        elif n_in + n_press + n_hold <= k < n_in + n_press + n_hold + n_out:
            s = _mj((k - n_in - n_press - n_hold + 1) / n_out)
            _drive(scene, contact_end + s * (pad_start - contact_end), pad_q, force + 2.0)
        if i == open_at:
            robot.command_gripper(min(t.width + 0.2, 1.0), 0.1)
        if on_sample is not None:
            on_sample(i, state)

    demo = teacher.guide(
        moves,
        label="hand_over",
        tool=t.name,
        environment=env,
        on_sample=hook,
        attributes={
            "family": f"hand_over:{style}",
            "style": kind,
            "side": side,
            "lift": lift,
            "direction": d.tolist(),
            "force": force,
            "contact": contact.tolist(),
            "stiffness": [k_t, k_r],
            "release": release,
            "speed": human.speed,
            "tremor": human.tremor,
        },
    )
    _place_pad(scene, _PARK, np.array([0.0, 0.0, 0.0, 1.0]), 10.0)
    return demo


__all__ = ["ENVIRONMENTS", "TOOLS", "hand_over"]
