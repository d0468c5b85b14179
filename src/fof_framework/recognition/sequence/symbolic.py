"""Symbolic recognition of the logic skills (thesis Sec. 5.2.2, Algorithm 1).

Every logic skill of Fig. 5.2a has a precondition and a postcondition over symbols of the
samples. Each skill is IDLE until its precondition holds, then ACTIVE (from that sample)
until its postcondition holds; the first ACTIVE skill to reach its postcondition is DONE,
its samples are labelled with it and every other skill is reset to IDLE (Algorithm 1).
*move* fills the gaps between the other skills (its pre- and postconditions are
AnyLogicSkillPost and AnyLogicSkillPre).

The symbols (thesis Eqs. for ContactRisingEdge / ContactFallingEdge; the gripper symbols
are this project's reading of Fig. 5.2a, whose conditions the text does not spell out —
docs/recognition.md, "Symbolic recognition"):

* ``ContactRisingEdge``: ‖f‖ or ‖ϱ‖ rises over its threshold (5 N, 2 Nm) from one sample
  to the next; ``ContactFallingEdge``: one falls below its threshold while the other is
  below its own.
* ``GripperCloses`` / ``GripperOpens``: the opening g falls / rises by more than
  :data:`GRIPPER_STEP` from one sample to the next; ``GripperStill``: neither.
* ``Holding`` / ``Empty``: the grasp status h is 1 (an object in the hand) / −1 (none;
  0 while the fingers move).

Skills: ``contact`` (abstract, refined later by the data-driven stage): pre
ContactRisingEdge, post ContactFallingEdge. ``pick`` and ``close_gripper``: pre the
gripper starts closing; post it is still again, Holding (pick) or Empty
(close_gripper). ``place`` and ``open_gripper``: pre the gripper starts opening while an
object is (place) or is not (open_gripper) held; post it is still again (and Empty, for
place).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ...constants import FORCE_THRESHOLD, HOLDING, NO_OBJECT, SAMPLE_RATE, TORQUE_THRESHOLD
from ...demo.model import FORCE, GRASP, GRIPPER, TORQUE, Segment
from ..features import check_samples

__all__ = [
    "GRIPPER_SKILLS",
    "GRIPPER_STEP",
    "LOGIC_SKILLS",
    "MIN_CONTACT",
    "SymbolicRecognizer",
    "symbolic_segments",
]

GRIPPER_SKILLS: tuple[str, ...] = ("pick", "place", "open_gripper", "close_gripper")
"""The gripper skills of Fig. 5.2a."""
LOGIC_SKILLS: tuple[str, ...] = ("move", "contact", *GRIPPER_SKILLS)
"""Every skill the symbolic pipeline recognizes (``contact`` is abstract)."""

MIN_CONTACT = 0.06
"""Shortest contact that counts, s (3 samples at 50 Hz). A force hovering at the 5 N
threshold crosses it up and down within a sample or two; taken as DONE, such a flicker
would reset a pick in progress (Algorithm 1's first-DONE-wins), as it did in one of 8
simulated assemblies (the fingers' squeeze on the housing read 5.4 N for one sample).
Shorter contacts are dropped without resetting anything; the thesis has no such rule."""

GRIPPER_STEP = 0.002
"""A change of the normalised gripper opening per sample above which the gripper counts
as moving (0.16 mm of the 80 mm stroke at 50 Hz: the teaching simulator's fingers move
2 mm per sample, a person's slow squeeze about 0.5 mm)."""


_Reading = tuple[float, float, float, float]
"""What the symbols are made of: ‖f‖, ‖ϱ‖, g and h of one sample."""


@dataclass
class _Skill:
    name: str
    start: int = -1

    @property
    def active(self) -> bool:
        return self.start >= 0


class SymbolicRecognizer:
    """Algorithm 1, sample by sample: :meth:`push` one (15,) sample at a time,
    :meth:`finish` at the end; each returns the segments it completed (time order).

    ``move`` segments fill the gaps between the others; a skill still ACTIVE at the end
    is not DONE, so its samples are left to ``move`` (the thesis labels only completed
    skills).
    """

    def __init__(
        self,
        *,
        force_threshold: float = FORCE_THRESHOLD,
        torque_threshold: float = TORQUE_THRESHOLD,
        gripper_step: float = GRIPPER_STEP,
        min_contact: float = MIN_CONTACT,
        sample_rate: float = SAMPLE_RATE,
    ) -> None:
        self.force_threshold = float(force_threshold)
        self.torque_threshold = float(torque_threshold)
        self.gripper_step = float(gripper_step)
        self.min_contact_samples = max(1, round(float(min_contact) * float(sample_rate)))
        self._skills = {name: _Skill(name) for name in LOGIC_SKILLS if name != "move"}
        self._previous: _Reading | None = None
        self._t = 0
        self._covered = 0  # samples before this are in emitted segments

    def push(self, sample: ArrayLike) -> list[Segment]:
        """Process the next sample; the segments that became DONE with it."""
        x = check_samples(np.atleast_2d(sample), what="sample", min_samples=1)[0]
        return self.push_checked(x)

    def push_checked(self, x: np.ndarray | list[float]) -> list[Segment]:
        """:meth:`push` for a (15,) sample (array or list) the caller has checked."""
        values = x.tolist() if isinstance(x, np.ndarray) else x
        now = (
            math.hypot(*values[FORCE]),
            math.hypot(*values[TORQUE]),
            values[GRIPPER],
            values[GRASP],
        )
        done: list[Segment] = []
        if self._previous is not None:
            done = self._step(self._previous, now)
        self._previous = now
        self._t += 1
        return done

    def finish(self) -> list[Segment]:
        """End of the demonstration: the trailing ``move`` (if any samples are left)."""
        out = self._fill(self._t)
        self._covered = self._t
        return out

    def _fill(self, until: int) -> list[Segment]:
        if until > self._covered:
            return [Segment(self._covered, until, "move")]
        return []

    def _step(self, a: _Reading, b: _Reading) -> list[Segment]:
        """Symbols between samples ``t − 1`` (a) and ``t`` (b); b is sample ``self._t``."""
        t = self._t
        fa, ta, ga, ha = a
        fb, tb, gb, hb = b
        df, dt = self.force_threshold, self.torque_threshold
        rising = (fa < df < fb) or (ta < dt < tb)
        falling = ((fa > df > fb) and tb < dt) or ((ta > dt > tb) and fb < df)
        dg = gb - ga
        closes, opens = dg < -self.gripper_step, dg > self.gripper_step
        still = not (closes or opens)
        held_before = ha == HOLDING
        # the grasp status reads 0 (fingers moving) until the fingers settle: only −1 and
        # 1 decide between a closing without an object and a pick
        held_now, empty_now = hb == HOLDING, hb == NO_OBJECT
        skills = self._skills
        if not (rising or closes or opens) and all(s.start < 0 for s in skills.values()):
            return []  # all IDLE and no precondition: the common case, kept cheap
        # preconditions (a skill already ACTIVE keeps its start)
        starts = {
            "contact": rising,
            "pick": closes,
            "close_gripper": closes,
            "place": opens and held_before,
            "open_gripper": opens and not held_before,
        }
        for name, pre in starts.items():
            if pre and not skills[name].active:
                skills[name].start = t
        # postconditions, in Fig. 5.2a's order; the first DONE wins
        posts = {
            "contact": falling,
            "pick": still and held_now,
            "close_gripper": still and empty_now,
            "place": still and empty_now,
            "open_gripper": still,
        }
        for name, post in posts.items():
            skill = skills[name]
            flicker = name == "contact" and t - skill.start < self.min_contact_samples
            if skill.active and post and flicker:  # dropped, nothing reset
                skill.start = -1
                continue
            if skill.active and post and t > skill.start:
                start = max(skill.start, self._covered)
                out = [*self._fill(start), Segment(start, t, name)]
                self._covered = t
                for other in skills.values():
                    other.start = -1
                return out
        return []


def symbolic_segments(
    samples: ArrayLike,
    *,
    force_threshold: float = FORCE_THRESHOLD,
    torque_threshold: float = TORQUE_THRESHOLD,
    gripper_step: float = GRIPPER_STEP,
    min_contact: float = MIN_CONTACT,
    sample_rate: float = SAMPLE_RATE,
) -> tuple[Segment, ...]:
    """Algorithm 1 over a whole (n, 15) demonstration: its logic-skill segments, the
    gaps filled with ``move``, in time order (end exclusive)."""
    arr = check_samples(samples, what="demonstration", min_samples=1)
    recognizer = SymbolicRecognizer(
        force_threshold=force_threshold,
        torque_threshold=torque_threshold,
        gripper_step=gripper_step,
        min_contact=min_contact,
        sample_rate=sample_rate,
    )
    out: list[Segment] = []
    for x in arr:
        out += recognizer.push(x)
    out += recognizer.finish()
    return tuple(out)
