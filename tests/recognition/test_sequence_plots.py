"""Plots of recognized skill sequences (thesis Figs. 5.7, 5.9, 5.11)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.io import SEQUENCE_LABELS
from fof_framework.demo.model import Demonstration, Segment
from fof_framework.recognition.sequence.plots import (
    SKILL_COLOURS,
    STATE_COLOURS,
    comparison_figure,
    plot_comparison,
    plot_sequence,
    sequence_figure,
    skill_colour,
)
from fof_framework.recognition.sequence.result import CONSOLIDATION_STATES, RecognizedSkill

RATE = 50.0
N = 500
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

TRUTH = (
    Segment(0, 100, "move"),
    Segment(100, 130, "pick"),
    Segment(130, 250, "move"),
    Segment(250, 350, "press"),
    Segment(350, 400, "move"),
    Segment(400, 430, "place"),
    Segment(430, 500, "move"),
)
RECOGNIZED = (
    RecognizedSkill(0, 100, "move", state="consolidated"),
    RecognizedSkill(100, 130, "pick", state="consolidated"),
    RecognizedSkill(130, 250, "move", state="consolidated"),
    RecognizedSkill(250, 340, "press", {"press": 1.2, "slide": 0.3}, state="symbolic"),
    RecognizedSkill(340, 400, "move", state="symbolic"),
    RecognizedSkill(400, 430, "place", state="preliminary"),
)


def demo(segments=TRUTH) -> Demonstration:
    """10 s at 50 Hz: move, pick, move, a 10 N press along z, move, place, move."""
    t = np.arange(N) / RATE
    data = np.zeros((N, 15))
    data[:, 0] = 0.4 + 0.02 * t
    data[:, 2] = 0.3 - 0.01 * t
    data[:, 6] = 1.0
    data[250:350, 9] = -10.0
    data[:, 13] = np.where((t >= 2.0) & (t < 8.0), 0.3, 1.0)
    data[:, 14] = np.where((t >= 2.6) & (t < 8.0), 1.0, -1.0)
    return Demonstration(data, sample_rate=RATE, segments=segments, name="synthetic")


def band(fig, row: str):
    (ax,) = [ax for ax in fig.axes if ax.get_ylabel() == row]
    return ax


def test_every_sequence_label_and_contact_has_its_own_colour():
    assert set(SKILL_COLOURS) == {*SEQUENCE_LABELS, "contact"}
    assert len(set(SKILL_COLOURS.values())) == len(SKILL_COLOURS)
    assert set(STATE_COLOURS) == set(CONSOLIDATION_STATES)
    # A label outside the vocabulary still gets a colour, the same on every call.
    assert skill_colour("wipe") == skill_colour("wipe")
    assert skill_colour("press") == SKILL_COLOURS["press"]


def test_sequence_figure_has_one_span_per_skill_in_each_row():
    fig = sequence_figure(demo(), RECOGNIZED)
    truth, recognized, state = (
        band(fig, "ground truth"),
        band(fig, "recognized"),
        band(fig, "state"),
    )
    assert [p.get_gid() for p in truth.patches] == [s.label for s in TRUTH]
    assert [p.get_gid() for p in recognized.patches] == [s.label for s in RECOGNIZED]
    assert [p.get_gid() for p in state.patches] == [s.state for s in RECOGNIZED]
    # Rows in the thesis' order: signals, then truth above recognized above state.
    rows = [ax.get_ylabel() for ax in fig.axes]
    assert rows.index("ground truth") < rows.index("recognized") < rows.index("state")


def test_spans_sit_at_the_skills_times_in_seconds():
    fig = sequence_figure(demo(), RECOGNIZED)
    press = band(fig, "recognized").patches[3]
    assert press.get_x() == pytest.approx(250 / RATE)
    assert press.get_width() == pytest.approx(90 / RATE)
    assert press.get_facecolor()[:3] == pytest.approx(_rgb(SKILL_COLOURS["press"]))
    state = band(fig, "state").patches
    assert state[3].get_facecolor()[:3] == pytest.approx(_rgb(STATE_COLOURS["symbolic"]))
    assert state[5].get_facecolor()[:3] == pytest.approx(_rgb(STATE_COLOURS["preliminary"]))
    # The shared time axis covers the whole demonstration.
    assert fig.axes[0].get_xlim() == pytest.approx((0.0, N / RATE))


def test_labels_are_written_only_into_spans_wide_enough():
    fig = sequence_figure(demo(), [*RECOGNIZED[:-1], RecognizedSkill(400, 402, "place")])
    texts = [t.get_text() for t in band(fig, "recognized").texts]
    assert "press" in texts and "move" in texts
    assert "place" not in texts  # 40 ms: far narrower than the word


def test_legends_name_the_shown_skills_and_the_states():
    fig = sequence_figure(demo(), RECOGNIZED)
    skills, states = fig.legends
    assert [t.get_text() for t in skills.get_texts()] == ["move", "pick", "place", "press"]
    assert [t.get_text() for t in states.get_texts()] == list(CONSOLIDATION_STATES)


def test_without_ground_truth_the_row_is_left_out():
    fig = sequence_figure(demo(segments=()), RECOGNIZED)
    assert "ground truth" not in [ax.get_ylabel() for ax in fig.axes]
    # An explicit truth replaces the demonstration's segments.
    fig = sequence_figure(demo(segments=()), RECOGNIZED, truth=TRUTH[:2])
    assert len(band(fig, "ground truth").patches) == 2


def test_plot_sequence_writes_a_png(tmp_path):
    path = plot_sequence(demo(), RECOGNIZED, tmp_path / "seq.png", title="stamping")
    assert path == tmp_path / "seq.png"
    data = path.read_bytes()
    assert data.startswith(PNG_MAGIC)
    assert 20_000 < len(data) < 1_000_000
    assert [p.name for p in tmp_path.iterdir()] == ["seq.png"]  # no temporary left


def test_plot_comparison_has_a_row_per_approach(tmp_path):
    approaches = {
        "symbolic": [
            RecognizedSkill(0, 100, "move", state="symbolic"),
            RecognizedSkill(100, 130, "pick", state="symbolic"),
            RecognizedSkill(130, 250, "move", state="symbolic"),
            RecognizedSkill(250, 350, "contact", state="symbolic"),
            RecognizedSkill(350, 500, "move", state="symbolic"),
        ],
        "data-driven": [
            Segment(0, 250, "move"),
            Segment(250, 270, "slide"),
            Segment(270, 350, "press"),
        ],
        "combined": RECOGNIZED,
    }
    fig = comparison_figure(demo(), approaches)
    rows = [ax.get_ylabel() for ax in fig.axes]
    assert rows == ["‖f‖ [N]", "ground truth", "symbolic", "data-driven", "combined"]
    for name, skills in approaches.items():
        assert [p.get_gid() for p in band(fig, name).patches] == [s.label for s in skills]
    assert "contact" in [t.get_text() for t in fig.legends[0].get_texts()]

    data = plot_comparison(demo(), approaches, tmp_path / "cmp.png").read_bytes()
    assert data.startswith(PNG_MAGIC) and len(data) > 10_000


def test_skills_outside_the_demonstration_are_refused(tmp_path):
    late = RecognizedSkill(450, 501, "move")
    with pytest.raises(ValueError, match=r"'move' \[450, 501\).*500 samples"):
        plot_sequence(demo(), [late], tmp_path / "x.png")
    with pytest.raises(ValueError, match=r"combined: skill 'move' \[450, 501\).*500 samples"):
        plot_comparison(demo(), {"symbolic": RECOGNIZED, "combined": [late]}, tmp_path / "x.png")
    with pytest.raises(ValueError, match="ground truth"):
        plot_sequence(demo(), RECOGNIZED, tmp_path / "x.png", truth=[Segment(0, 600, "move")])
    with pytest.raises(ValueError, match="at least one approach"):
        plot_comparison(demo(), {}, tmp_path / "x.png")
    with pytest.raises(TypeError, match="Segment or RecognizedSkill"):
        plot_sequence(demo(), [(0, 10, "move")], tmp_path / "x.png")
    assert not list(tmp_path.iterdir())


def _rgb(colour: str) -> tuple[float, float, float]:
    from matplotlib.colors import to_rgb

    return to_rgb(colour)
