"""One recognized skill of a whole-task demonstration (thesis 5.2.5, Fig. 5.4).

A :class:`RecognizedSkill` is what every stage of the sequence recognition outputs and
what the task records in the KB, the plots and ``fof recognize-sequence --format json``
are made from: a segment ``[start, end)`` of the demonstration's samples, its skill label,
the decision scores of the classified skills (empty for a gripper skill, which the
symbolic stage decides without scores) and its consolidation state.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from ...demo.model import Segment

__all__ = ["CONSOLIDATION_STATES", "ConsolidationState", "RecognizedSkill", "as_segments"]

ConsolidationState = Literal["preliminary", "symbolic", "consolidated"]
CONSOLIDATION_STATES: tuple[ConsolidationState, ...] = ("preliminary", "symbolic", "consolidated")
"""The thesis' colours of Fig. 5.4, in order: *preliminary* (yellow: the window SVM's
label while a contact is running), *symbolic* (green: the symbolic recognition has
ended the skill) and *consolidated* (turquoise: the combined recognition has run over
it; it does not change any more)."""


@dataclass(frozen=True)
class RecognizedSkill:
    """Samples ``start`` … ``end − 1`` recognized as skill ``label``.

    Attributes:
        start: first sample (inclusive).
        end: last sample (exclusive).
        label: a skill of the sequence vocabulary (``move``, ``press``, ``pick`` …).
        scores: decision score per classified skill (Eq. 5.1); empty when the label
            did not come from an SVM (gripper skills, the abstract ``contact``).
        state: consolidation state, one of :data:`CONSOLIDATION_STATES`.
    """

    start: int
    end: int
    label: str
    scores: Mapping[str, float] = field(default_factory=dict)
    state: ConsolidationState = "consolidated"

    def __post_init__(self) -> None:
        if int(self.start) < 0 or int(self.end) <= int(self.start):
            raise ValueError(
                f"recognized skill {self.label!r} [{self.start}, {self.end}) must satisfy "
                "0 <= start < end"
            )
        if self.state not in CONSOLIDATION_STATES:
            raise ValueError(
                f"consolidation state must be one of {CONSOLIDATION_STATES}, got {self.state!r}"
            )
        object.__setattr__(self, "start", int(self.start))
        object.__setattr__(self, "end", int(self.end))
        object.__setattr__(self, "label", str(self.label))
        object.__setattr__(self, "scores", {str(k): float(v) for k, v in self.scores.items()})

    def __len__(self) -> int:
        return self.end - self.start

    @property
    def segment(self) -> Segment:
        """The bare segment (bounds and label)."""
        return Segment(self.start, self.end, self.label)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form: ``{"start", "end", "label", "scores", "state"}``."""
        return {
            "start": self.start,
            "end": self.end,
            "label": self.label,
            "scores": dict(self.scores),
            "state": self.state,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> RecognizedSkill:
        """Inverse of :meth:`to_dict`."""
        return cls(
            int(data["start"]),
            int(data["end"]),
            str(data["label"]),
            dict(data.get("scores") or {}),
            data.get("state", "consolidated"),
        )


def as_segments(skills: Sequence[RecognizedSkill | Segment]) -> tuple[Segment, ...]:
    """The bare segments of recognized skills (segments pass through)."""
    return tuple(s.segment if isinstance(s, RecognizedSkill) else s for s in skills)
