"""Ways of doing the surface skills (issue 11): slide paths, press and touch styles.

One seeded demonstration per variant, measured from the recorded data: the label and the
family, contact kept through the labelled phase, and the shape that was asked for (of
the path the tool actually took, or of the force it actually felt).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from fof_framework.constants import FORCE_THRESHOLD
from fof_framework.demo.model import POSITION, Demonstration
from fof_framework.demo.teaching import demonstration
from fof_framework.demo.teaching.quality import (
    label_span,
    longest_run,
    normal_force,
    physics_checks,
)
from fof_framework.demo.teaching.skills import (
    _SLIDE_REGIONS,
    PRESS_STYLES,
    SLIDE_PATHS,
    SLIDE_SURFACES,
    TOUCH_STYLES,
    press_and_slide,
    slide_path,
)
from tests.demo.teaching.test_skills import scene  # noqa: F401  (module-scoped fixture)

pytestmark = pytest.mark.sim

SEED = 11
"""Seed of the demonstration series of this file (``demonstration(scene, skill, SEED, i)``)."""
CONTACT_FORCE = 1.0
"""Normal force above which the tool counts as on the surface, N."""
PRESSING = 0.5
"""Share of its peak normal force from the first to the last sample above which a
contact phase counts: past the slow ramps' tails, where the force is near the sensor's
noise and bias, and past the bump of a touchdown (measured: up to 5 N, 40 % of a slow
press's peak, before its force ramp starts from almost nothing)."""
LIFT_OFF = 0.1
"""Longest stretch below :data:`CONTACT_FORCE` allowed inside a contact phase, s."""
SMOOTHING = 7
"""Samples of the moving average taken over positions before measuring a path (0.14 s:
the teacher's 8–12 Hz tremor would otherwise add centimetres of length)."""

# which demonstration index of the series shows each variant: any works, these are short
_INDEX = {"press_and_slide": 0, "press": 1, "touch": 2}


@pytest.fixture(scope="module")
def made(scene):  # noqa: F811
    """``made(skill, key, variant)``: the seeded demonstration of that variant (cached)."""
    cache: dict[tuple[str, str], Demonstration] = {}

    def make(skill: str, key: str, variant: str) -> Demonstration:
        if (skill, variant) not in cache:
            cache[skill, variant] = demonstration(
                scene, skill, SEED, _INDEX[skill], **{key: variant}
            )
        return cache[skill, variant]

    return make


# ---------------------------------------------------------------------------- measures


def contact_span(demo: Demonstration) -> slice:
    """From the first to the last sample of the labelled phase with the tool pressing
    on the surface (normal force above :data:`PRESSING` of its peak)."""
    span = label_span(demo, demo.label or "")
    assert span is not None, "no labelled contact phase"
    fn = normal_force(demo)
    assert fn is not None
    on = np.flatnonzero(fn[span] > PRESSING * fn[span].max())
    assert on.size, "the tool never pressed on the surface"
    return slice(span.start + int(on[0]), span.start + int(on[-1]) + 1)


def assert_keeps_contact(demo: Demonstration) -> None:
    fn = normal_force(demo)
    assert fn is not None
    lifted = longest_run(fn[contact_span(demo)] < CONTACT_FORCE) / demo.sample_rate
    assert lifted <= LIFT_OFF, f"lifted off for {lifted:.2f} s"


def checked(made: Callable[..., Demonstration], skill: str, key: str, variant: str):
    """The seeded demonstration of a variant, after the checks every variant passes: its
    family, contact kept through the labelled phase, the physics checks."""
    demo = made(skill, key, variant)
    assert_family(demo, skill, key, variant)
    assert_keeps_contact(demo)
    assert_physics(demo)
    return demo


def surface_track(demo: Demonstration) -> np.ndarray:
    """TCP positions of the contact phase in the surface plane, (N, 2), smoothed.

    The tool's orientation is held while it slides, so the TCP traces the contact point's
    path shifted by a constant.
    """
    n = np.array([float(demo.attributes[f"normal_{a}"]) for a in "xyz"])
    across = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    across /= np.linalg.norm(across)
    basis = np.column_stack([across, np.cross(n, across)])
    xy = demo.data[contact_span(demo), POSITION] @ basis
    kernel = np.ones(SMOOTHING) / SMOOTHING
    return np.column_stack([np.convolve(xy[:, i], kernel, mode="valid") for i in range(2)])


def path_length(track: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(track, axis=0), axis=1).sum())


def principal_axes(track: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Coordinates of ``track`` along its principal axes (largest spread first)."""
    centred = track - track.mean(axis=0)
    _, _, axes = np.linalg.svd(centred, full_matrices=False)
    return centred @ axes[0], centred @ axes[1]


def fit_circle(track: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares circle (centre, radius) through the points (Kåsa's fit).

    Not the centroid: 1.5 turns of a circle weigh one half more, pulling it off centre.
    """
    a = np.column_stack([2 * track, np.ones(len(track))])
    b = (track**2).sum(axis=1)
    (cx, cy, c), *_ = np.linalg.lstsq(a, b, rcond=None)
    centre = np.array([cx, cy])
    return centre, float(np.sqrt(c + centre @ centre))


def swept_angle(track: np.ndarray, centre: np.ndarray) -> float:
    """Angle the points sweep about ``centre`` (unwrapped, absolute), degrees."""
    d = track - centre
    angle = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    return float(np.degrees(abs(angle[-1] - angle[0])))


def reversals(values: np.ndarray, hysteresis: float) -> int:
    """How often ``values`` change direction by more than ``hysteresis``."""
    count, direction = 0, 0
    low = high = values[0]
    for x in values[1:]:
        low, high = min(low, x), max(high, x)
        if direction >= 0 and x < high - hysteresis:
            count += direction > 0
            direction, low = -1, x
        elif direction <= 0 and x > low + hysteresis:
            count += direction < 0
            direction, high = 1, x
    return count


def turn_of_chord(track: np.ndarray) -> float:
    """Largest distance of the points from the straight line start → end, m."""
    chord = track[-1] - track[0]
    unit = chord / np.linalg.norm(chord)
    d = track - track[0]
    return float(np.abs(d[:, 0] * unit[1] - d[:, 1] * unit[0]).max())


# shape checks of the measured track per slide path
def _line(track: np.ndarray, demo: Demonstration) -> None:
    length = float(np.linalg.norm(track[-1] - track[0]))
    assert turn_of_chord(track) < 0.1 * length
    assert length == pytest.approx(demo.attributes["slide_length"], rel=0.2)


def _zigzag(track: np.ndarray, demo: Demonstration) -> None:
    # sideways of the way it goes, start → end (the principal axis tilts with the legs)
    chord = track[-1] - track[0]
    across = np.array([-chord[1], chord[0]]) / np.linalg.norm(chord)
    assert reversals(track @ across, hysteresis=0.004) >= 2


def _arc(track: np.ndarray, demo: Demonstration) -> None:
    chord = float(np.linalg.norm(track[-1] - track[0]))
    assert turn_of_chord(track) > 0.1 * chord, "a straight line, not an arc"
    centre, _ = fit_circle(track)
    assert 50.0 <= swept_angle(track, centre) <= 190.0


def _circle(track: np.ndarray, demo: Demonstration) -> None:
    centre, radius = fit_circle(track)
    distance = np.linalg.norm(track - centre, axis=1)
    assert 0.012 <= radius <= 0.045
    assert np.std(distance) < 0.15 * radius, "not round"
    assert swept_angle(track, centre) >= 330.0
    # the hand wipes on without stopping: in the middle of the wipe the speed never
    # drops below a third of its typical value
    speed = np.linalg.norm(np.diff(track, axis=0), axis=1)
    middle = speed[len(speed) // 5 : -len(speed) // 5]
    assert middle.min() > np.median(middle) / 3


def _spiral(track: np.ndarray, demo: Demonstration) -> None:
    centre, _ = fit_circle(track[len(track) // 2 :])  # the outer turn
    distance = np.linalg.norm(track - centre, axis=1)
    quarter = len(track) // 4
    assert distance[-quarter:].mean() > 2.0 * distance[:quarter].mean(), "not outward"
    assert swept_angle(track, centre) >= 450.0


def _strokes(track: np.ndarray, demo: Demonstration) -> None:
    along, _ = principal_axes(track)
    assert path_length(track) >= 2.0 * float(np.linalg.norm(track[-1] - track[0]))
    assert path_length(track) >= 1.6 * float(np.ptp(along))  # back over the same ground
    assert reversals(along, hysteresis=0.01) >= 1


_SHAPE: dict[str, Callable[[np.ndarray, Demonstration], None]] = {
    "line": _line,
    "zigzag": _zigzag,
    "arc": _arc,
    "circle": _circle,
    "spiral": _spiral,
    "strokes": _strokes,
}


def assert_family(demo: Demonstration, skill: str, key: str, variant: str) -> None:
    assert demo.label == skill
    assert demo.attributes[key] == variant
    assert demo.attributes["family"] == f"{skill}:{variant}"


def assert_physics(demo: Demonstration) -> None:
    """Every check of ``fof dataset check`` that applies passes."""
    for result in physics_checks([demo]):
        assert result.passed == result.checked, (result.name, result.worst)


# ---------------------------------------------------------------------------- slides


@pytest.mark.parametrize("shape", SLIDE_PATHS)
def test_slide_follows_the_path_asked_for(made, shape):
    demo = checked(made, "press_and_slide", "path", shape)
    _SHAPE[shape](surface_track(demo), demo)
    assert demo.attributes["slide_length"] > 0.03


@pytest.mark.parametrize("env", SLIDE_SURFACES)
@pytest.mark.parametrize("shape", SLIDE_PATHS)
def test_planned_paths_stay_on_the_surface(shape, env):
    region = np.array(_SLIDE_REGIONS[env])
    for seed in range(40):
        route, scale = slide_path(np.random.default_rng(seed), shape, env)
        points = route.points
        assert np.all(points >= region[:, 0] - 1e-12) and np.all(points <= region[:, 1] + 1e-12)
        assert 0.3 < scale <= 1.0
        if shape == "zigzag":
            assert 3 <= len(route.legs) <= 6
        if shape == "strokes":  # strokes and the shifts between them
            assert len(route.legs) in (3, 5, 7)
        if shape == "circle":
            centre, radius = fit_circle(points)
            assert 0.015 * scale - 1e-9 <= radius <= 0.04 + 1e-9
            assert swept_angle(points, centre) in (pytest.approx(360.0), pytest.approx(540.0))
        if shape == "arc":
            centre, _ = fit_circle(points)
            assert 60.0 - 1e-6 <= swept_angle(points, centre) <= 180.0 + 1e-6


def test_unknown_path_is_refused(scene):  # noqa: F811
    with pytest.raises(ValueError, match="path 'wave' is not supported"):
        press_and_slide(scene, np.random.default_rng(0), path="wave")


# ---------------------------------------------------------------------------- presses


def force_peaks(fn: np.ndarray, low: float, high: float) -> int:
    """Peaks of ``fn`` above ``high`` separated by a dip below ``low``."""
    peaks, armed = 0, True
    for x in fn:
        if armed and x > high:
            peaks, armed = peaks + 1, False
        elif x < low:
            armed = True
    return peaks


def rise_time(fn: np.ndarray, sample_rate: float) -> float:
    """Time from 10 % to 90 % of the largest force, s."""
    top = fn.max()
    return float((np.argmax(fn > 0.9 * top) - np.argmax(fn > 0.1 * top)) / sample_rate)


@pytest.mark.parametrize("style", PRESS_STYLES)
def test_press_style(made, style):
    demo = checked(made, "press", "style", style)
    fn = normal_force(demo)
    assert fn is not None
    pressing = fn[contact_span(demo)]
    held = float(demo.attributes["hold_force"])
    # 10–90 % of a minimum-jerk ramp take 60 % of it: of 0.2–0.35 s or of 0.8–1.5 s,
    # divided by the teacher's speed factor (0.8–1.25)
    rise = rise_time(fn[label_span(demo, "press")], demo.sample_rate)
    if style == "ramp":
        assert rise < 0.35
    if style == "slow":
        assert rise > 0.35
    if style == "impact":  # peaks at once, then settles to the held force
        settled = float(np.median(pressing[-25:-10]))
        assert settled == pytest.approx(held, rel=0.25)
        assert pressing.max() > 1.2 * settled
        assert np.argmax(pressing) < 0.3 * demo.sample_rate
    if style == "repeated":
        eased = float(demo.attributes["release_force"])
        presses = force_peaks(pressing, low=eased + 1.5, high=0.7 * held)
        assert presses == demo.attributes["presses"] >= 2
    else:
        assert force_peaks(pressing, low=0.3 * held, high=0.7 * held) == 1


# ---------------------------------------------------------------------------- touches


@pytest.mark.parametrize("style", TOUCH_STYLES)
def test_touch_style(made, style):
    demo = checked(made, "touch", "style", style)
    fn = normal_force(demo)
    assert fn is not None and fn.max() > FORCE_THRESHOLD
    moved = demo.data[contact_span(demo), POSITION]
    travel = float(np.linalg.norm(moved[-1] - moved[0]))
    if style == "glancing":  # part of the 1–2 cm while touching: friction holds the tool
        assert travel > 0.35 * demo.attributes["glance_length"] > 0.003
    else:
        assert travel < 0.002
    # the force is built up over 0.1 s (tap, glancing) or 0.25–0.4 s (probe); measured on
    # the recorded force the two overlap (filter, noise, teacher speed), so the commanded
    # time is checked, and that a probe, too, stays light and brief (assert_physics)
    assert (demo.attributes["rise"] >= 0.25) == (style == "probe")


def test_push_family_is_its_object(scene):  # noqa: F811
    demo = demonstration(scene, "push", SEED, 0, environment="housing")
    assert demo.attributes["family"] == "push:housing"
