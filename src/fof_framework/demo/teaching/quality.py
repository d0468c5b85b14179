"""Physics sanity of teaching-simulator demonstrations, measured from the recorded data.

The checks of issue 4 over a whole set (``fof dataset check FILE``) instead of the few
seeds of the unit tests: each one reads the 50 Hz samples, plus the attributes the
scripts record from the simulator (commanded force, object displacement, depth reached,
mechanism rotation), and counts the demonstrations that pass. A set from another source
(KROCO, a real robot) lacks those attributes; its demonstrations are counted as not
checkable, not as failures.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ...constants import FORCE_THRESHOLD
from ..model import FORCE, Demonstration

PRESS_TOLERANCE = 0.2
"""Press peak within ±20 % of the commanded normal force."""
TOUCH_PEAK = 20.0
"""A touch stays light: peak ‖f‖ below this, N."""
TOUCH_TIME_ABOVE = 0.4
"""… and spends less than this above the contact threshold (5 N), s."""
LIFT_OFF_FORCE = 1.0
"""Normal force below which a slide counts as lifted off, N."""
LIFT_OFF_TIME = 0.1
"""Longest lift-off allowed during a slide, s."""
SLIDE_FORCE_TOLERANCE = 0.25
"""Median normal force of a slide within ±25 % of the commanded one."""
PUSH_DISPLACEMENT = 0.015
"""A push moves its object at least this far, m."""
INSERT_DEPTH = 0.005
"""An insert ends at least this deep below the hole entry, m."""
TURN_SHARE = 0.5
"""A turn rotates its mechanism by at least this share of the commanded angle."""
FORCE_SPIKE = 100.0
"""No ‖f‖ above this anywhere, N."""


@dataclass
class CheckResult:
    """One check over a set: how many demonstrations passed, and the worst value."""

    name: str
    skill: str
    limit: str
    passed: int = 0
    checked: int = 0
    not_checkable: int = 0
    worst: float | None = None
    failures: list[str] = field(default_factory=list)
    """Names of the failing demonstrations (at most :data:`MAX_FAILURES`)."""

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "skill": self.skill,
            "limit": self.limit,
            "passed": self.passed,
            "checked": self.checked,
            "not_checkable": self.not_checkable,
            "worst": self.worst,
            "failures": list(self.failures),
        }


MAX_FAILURES = 10

# a check maps a demonstration to (value, passed), or None when it cannot be checked
Measure = Callable[[Demonstration], tuple[float, bool] | None]


def label_span(demo: Demonstration, label: str) -> slice | None:
    """Samples from the first to the last ground-truth segment labelled ``label``."""
    segs = [s for s in demo.segments if s.label == label]
    return slice(segs[0].start, segs[-1].end) if segs else None


def normal_force(demo: Demonstration) -> np.ndarray | None:
    """Force the tool exerts into the surface along the task frame's normal (the
    ``normal_x/y/z`` attributes of the surface scripts), or ``None`` without them."""
    try:
        n = np.array([float(demo.attributes[f"normal_{a}"]) for a in "xyz"])
    except (KeyError, TypeError, ValueError):
        return None
    return -demo.data[:, FORCE] @ n


def longest_run(mask: np.ndarray) -> int:
    """Length of the longest run of true values in ``mask``."""
    runs = "".join("1" if x else "0" for x in mask).split("0")
    return max((len(r) for r in runs), default=0)


def _press_peak(demo: Demonstration) -> tuple[float, bool] | None:
    fn, seg = normal_force(demo), label_span(demo, "press")
    if fn is None or seg is None or "force" not in demo.attributes:
        return None
    commanded = float(demo.attributes["force"])
    error = abs(float(fn[seg].max()) - commanded) / commanded
    return error, error <= PRESS_TOLERANCE


def _touch_light(demo: Demonstration) -> tuple[float, bool] | None:
    norm = np.linalg.norm(demo.data[:, FORCE], axis=1)
    above = float((norm > FORCE_THRESHOLD).sum() / demo.sample_rate)
    return float(norm.max()), bool(norm.max() < TOUCH_PEAK and above < TOUCH_TIME_ABOVE)


def _slide_phase(demo: Demonstration) -> np.ndarray | None:
    """Normal force of the slide proper: past the force build-up, before the release."""
    fn, seg = normal_force(demo), label_span(demo, "press_and_slide")
    if fn is None or seg is None:
        return None
    slide = fn[seg.start + 15 : seg.stop - 12]
    return slide if slide.size else None


def _slide_keeps_contact(demo: Demonstration) -> tuple[float, bool] | None:
    slide = _slide_phase(demo)
    if slide is None:
        return None
    lift_off = longest_run(slide < LIFT_OFF_FORCE) / demo.sample_rate
    return lift_off, lift_off <= LIFT_OFF_TIME


def _slide_force(demo: Demonstration) -> tuple[float, bool] | None:
    slide = _slide_phase(demo)
    if slide is None or "force" not in demo.attributes:
        return None
    commanded = float(demo.attributes["force"])
    error = abs(float(np.median(slide)) - commanded) / commanded
    return error, error <= SLIDE_FORCE_TOLERANCE


def _attribute_at_least(key: str, limit: float) -> Measure:
    def measure(demo: Demonstration) -> tuple[float, bool] | None:
        if key not in demo.attributes:
            return None
        value = float(demo.attributes[key])
        return value, value >= limit

    return measure


def _turn_rotates(demo: Demonstration) -> tuple[float, bool] | None:
    a = demo.attributes
    if "turned" not in a or "angle" not in a or not float(a["angle"]):
        return None
    share = float(a["turned"]) / float(a["angle"])  # negative: turned the wrong way
    return share, share >= TURN_SHARE


def _no_spikes(demo: Demonstration) -> tuple[float, bool] | None:
    peak = float(np.linalg.norm(demo.data[:, FORCE], axis=1).max())
    return peak, peak < FORCE_SPIKE


# (name, skill or "*", limit as text, measure, whether lower values are worse)
CHECKS: tuple[tuple[str, str, str, Measure, bool], ...] = (
    ("press peak error", "press", f"≤ {PRESS_TOLERANCE:.0%}", _press_peak, False),
    ("touch peak ‖f‖ [N]", "touch",
     f"< {TOUCH_PEAK:g} N, < {TOUCH_TIME_ABOVE} s > {FORCE_THRESHOLD:g} N", _touch_light, False),
    ("slide lift-off [s]", "press_and_slide", f"≤ {LIFT_OFF_TIME} s", _slide_keeps_contact,
     False),
    ("slide force error", "press_and_slide", f"median ≤ {SLIDE_FORCE_TOLERANCE:.0%}",
     _slide_force, False),
    ("push displacement [m]", "push", f"≥ {PUSH_DISPLACEMENT} m",
     _attribute_at_least("object_displacement", PUSH_DISPLACEMENT), True),
    ("insert depth [m]", "insert", f"≥ {INSERT_DEPTH} m",
     _attribute_at_least("depth_reached", INSERT_DEPTH), True),
    ("turned / commanded", "turn", f"≥ {TURN_SHARE}", _turn_rotates, True),
    ("peak ‖f‖ [N]", "*", f"< {FORCE_SPIKE:g} N", _no_spikes, False),
)  # fmt: skip


def physics_checks(demos: Iterable[Demonstration]) -> list[CheckResult]:
    """Run every check of :data:`CHECKS` on the demonstrations it applies to."""
    demos = list(demos)
    results = []
    for name, skill, limit, measure, lower_is_worse in CHECKS:
        result = CheckResult(name, skill, limit)
        values = []
        for demo in demos:
            if skill != "*" and demo.label != skill:
                continue
            outcome = measure(demo)
            if outcome is None:
                result.not_checkable += 1
                continue
            value, ok = outcome
            result.checked += 1
            result.passed += bool(ok)
            values.append(value)
            if not ok and len(result.failures) < MAX_FAILURES:
                result.failures.append(demo.name or "?")
        if values:
            result.worst = float(min(values) if lower_is_worse else max(values))
        results.append(result)
    return results


def failed(results: Sequence[CheckResult]) -> bool:
    """Whether any demonstration failed a check."""
    return any(r.passed < r.checked for r in results)


__all__ = [
    "CHECKS",
    "CheckResult",
    "failed",
    "label_span",
    "longest_run",
    "normal_force",
    "physics_checks",
]
