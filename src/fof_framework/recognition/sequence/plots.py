"""Plots of recognized skill sequences (thesis Figs. 5.7, 5.9 and 5.11).

:func:`plot_sequence` draws one demonstration's signals with its recognized skills
overlaid as coloured segments (Figs. 5.9 and 5.11: gripper position and force z), the
ground truth and recognized skills as band rows below and a strip with the consolidation
state of each recognized skill (Fig. 5.4's yellow, green and turquoise).
:func:`plot_comparison` puts the band rows of several recognition approaches under the
force norm (Fig. 5.7: symbolic, data-driven and combined). :func:`sequence_figure` and
:func:`comparison_figure` return the figures without writing them.

Colours are fixed per skill (:data:`SKILL_COLOURS`), so one skill looks the same in
every plot and every row; labels outside the vocabulary get a stable colour of their own.

matplotlib is imported inside the functions: importing this module stays as cheap as
the recognition itself. The figures are drawn on matplotlib's Agg canvas directly, as
the other recognition plots are (:mod:`..evaluation`, :mod:`..analysis`), so no pyplot
state or global backend is touched.
"""

from __future__ import annotations

import os
import zlib
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ...demo.io import SEQUENCE_LABELS
from ...demo.model import Demonstration, Segment
from ...files import atomic_write
from .result import CONSOLIDATION_STATES, ConsolidationState, RecognizedSkill
from .symbolic import LOGIC_SKILLS

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "SKILL_COLOURS",
    "STATE_COLOURS",
    "comparison_figure",
    "plot_comparison",
    "plot_sequence",
    "sequence_figure",
    "skill_colour",
]

Skills = Sequence[Segment | RecognizedSkill]

_VOCABULARY: tuple[str, ...] = tuple(dict.fromkeys((*SEQUENCE_LABELS, *LOGIC_SKILLS)))

_FIXED_COLOURS: dict[str, str] = {
    # Light grey for the transfer motions, which dominate every task, so that the
    # gripper and contact skills stand out; dark grey for the abstract contact, which
    # is "some contact skill, not yet known".
    "move": "#c7c7c7",
    "contact": "#595959",
    "pick": "#1f77b4",
    "place": "#aec7e8",
    "close_gripper": "#9467bd",
    "open_gripper": "#c5b0d5",
    "press": "#d62728",
    "slide": "#ff7f0e",
    "contour": "#2ca02c",
    "peg_in_hole": "#8c564b",
    "user": "#e377c2",
}
SKILL_COLOURS: Mapping[str, str] = {label: _FIXED_COLOURS[label] for label in _VOCABULARY}
"""Colour of each skill of the sequence vocabulary
(:data:`~fof_framework.demo.io.SEQUENCE_LABELS`) and of the abstract ``contact`` of the
symbolic recognition, in vocabulary order (the legends' order)."""

_EXTRA_COLOURS: tuple[str, ...] = (
    "#98df8a",
    "#ff9896",
    "#ffbb78",
    "#c49c94",
    "#f7b6d2",
    "#bcbd22",
    "#dbdb8d",
    "#9edae5",
)

STATE_COLOURS: Mapping[ConsolidationState, str] = {
    "preliminary": "#f5d000",
    "symbolic": "#3cb44b",
    "consolidated": "#40e0d0",
}
"""Colour of each consolidation state, as in thesis Fig. 5.4: yellow (preliminary),
green (symbolic), turquoise (consolidated)."""

_TRUTH_ROW = "ground truth"
_RECOGNIZED_ROW = "recognized"
_STATE_ROW = "state"


def skill_colour(label: str) -> str:
    """The colour of skill ``label``: :data:`SKILL_COLOURS`, else one of a spare palette
    picked by a checksum of the name (the same in every run and every plot)."""
    if label in SKILL_COLOURS:
        return SKILL_COLOURS[label]
    return _EXTRA_COLOURS[zlib.crc32(label.encode()) % len(_EXTRA_COLOURS)]


# -- input ---------------------------------------------------------------------------------


def _checked(
    demo: Demonstration, skills: Iterable[Any], what: str
) -> list[Segment | RecognizedSkill]:
    # A skill past the end would be drawn beyond the signals it claims to label, which
    # hides the bug (often a recognizer run on another demonstration) instead of showing it.
    items = list(skills)
    n = len(demo)
    name = f" {demo.name!r}" if demo.name else ""
    for item in items:
        if not isinstance(item, Segment | RecognizedSkill):
            raise TypeError(f"{what}: expected Segment or RecognizedSkill, got {item!r}")
        if item.end > n:
            raise ValueError(
                f"{what}: skill {item.label!r} [{item.start}, {item.end}) lies outside "
                f"demonstration{name} of {n} samples (expected end <= {n})"
            )
    return items


def _labels_in_order(rows: Iterable[Sequence[Segment | RecognizedSkill]]) -> list[str]:
    seen = dict.fromkeys(s.label for row in rows for s in row)
    known = [label for label in SKILL_COLOURS if label in seen]
    return known + [label for label in seen if label not in SKILL_COLOURS]


# -- drawing -------------------------------------------------------------------------------


def _figure(width: float, height: float) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _span(demo: Demonstration, item: Segment | RecognizedSkill) -> tuple[float, float]:
    """Start time and duration of samples ``start`` … ``end − 1`` (each lasts 1 / rate)."""
    dt = 1.0 / demo.sample_rate
    return demo.start_time + item.start * dt, (item.end - item.start) * dt


def _text_colour(colour: str) -> str:
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(colour)
    return "black" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "white"


def _band(ax: Axes, demo: Demonstration, items: Skills, name: str) -> None:
    """One band row: a coloured rectangle per skill (its label is added by
    :func:`_label_bands` once the layout is known)."""
    from matplotlib.patches import Rectangle

    for item in items:
        start, width = _span(demo, item)
        ax.add_patch(
            Rectangle(
                (start, 0.0),
                width,
                1.0,
                facecolor=skill_colour(item.label),
                edgecolor="white",
                linewidth=0.8,
                gid=item.label,
            )
        )
    _row_axes(ax, name)


def _state_strip(ax: Axes, demo: Demonstration, items: Skills) -> None:
    from matplotlib.patches import Rectangle

    for item in items:
        state = item.state if isinstance(item, RecognizedSkill) else None
        start, width = _span(demo, item)
        ax.add_patch(
            Rectangle(
                (start, 0.0),
                width,
                1.0,
                facecolor=STATE_COLOURS[state] if state else "white",
                edgecolor="white",
                linewidth=0.8,
                gid=state or "",
            )
        )
    _row_axes(ax, name=_STATE_ROW, fontsize=7)


def _row_axes(ax: Axes, name: str, fontsize: float = 9) -> None:
    ax.set_ylim(0.0, 1.0)
    ax.set_yticks([])
    ax.set_ylabel(name, rotation=0, ha="right", va="center", fontsize=fontsize)
    for side in ("top", "right", "left"):
        ax.spines[side].set_visible(False)


def _label_bands(fig: Figure, axes: Sequence[Axes]) -> None:
    """Write each skill's label into its rectangle where it fits.

    Whether it fits is only known in pixels, after the layout: the figure is laid out
    once, each label is measured and dropped if wider than its rectangle. The labels are
    kept out of the layout so that saving lays the figure out the same way again.
    """
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    for ax in axes:
        for patch in ax.patches:
            label = patch.get_gid()
            x0, width = patch.get_x(), patch.get_width()  # type: ignore[attr-defined]
            text = ax.text(
                x0 + width / 2,
                0.5,
                str(label).replace("_", " "),
                ha="center",
                va="center",
                fontsize=7,
                color=_text_colour(skill_colour(str(label))),
                clip_on=True,
            )
            text.set_in_layout(False)
            left, right = ax.transData.transform([(x0, 0.0), (x0 + width, 0.0)])[:, 0]
            if text.get_window_extent(renderer).width > 0.9 * (right - left):
                text.remove()


def _label_legend(fig: Figure, labels: Sequence[str]) -> None:
    from matplotlib.patches import Patch

    if labels:
        fig.legend(
            handles=[Patch(color=skill_colour(x), label=x) for x in labels],
            loc="outside lower center",
            ncols=min(len(labels), 6),
            fontsize="small",
            title="skills",
        )


def _overlay(ax: Axes, demo: Demonstration, items: Skills) -> None:
    for item in items:
        start, width = _span(demo, item)
        ax.axvspan(start, start + width, color=skill_colour(item.label), alpha=0.2, linewidth=0)


def _time_axis(ax: Axes, demo: Demonstration) -> None:
    ax.set_xlim(demo.start_time, demo.start_time + len(demo) / demo.sample_rate)
    ax.set_xlabel("time [s]")


# -- figures -------------------------------------------------------------------------------


def sequence_figure(
    demo: Demonstration,
    recognized: Skills,
    *,
    truth: Skills | None = None,
    title: str | None = None,
) -> Figure:
    """The figure of :func:`plot_sequence`, not written (for notebooks and tests).

    Axes from top to bottom: position, force, gripper width, then the band rows
    ``ground truth`` (when there is one), ``recognized`` and ``state``; each band axes
    holds one rectangle per skill (``patch.get_gid()`` is its label, or its state on the
    ``state`` row), and its y label is the row's name.
    """
    skills = _checked(demo, recognized, "recognized")
    gt = _checked(demo, demo.segments if truth is None else truth, "ground truth")
    t = demo.times
    rows: list[tuple[str, float]] = [("position", 2.2), ("force", 1.8), ("gripper", 0.9)]
    if gt:
        rows.append((_TRUTH_ROW, 0.45))
    rows += [(_RECOGNIZED_ROW, 0.45), (_STATE_ROW, 0.18)]
    ratios = [h for _, h in rows]
    fig = _figure(10.0, sum(ratios) + 1.6)
    axes = fig.subplots(len(rows), 1, sharex=True, gridspec_kw={"height_ratios": ratios})
    ax_of = {name: ax for (name, _), ax in zip(rows, axes, strict=True)}

    ax = ax_of["position"]
    for col, name in enumerate(("p_x", "p_y", "p_z")):
        ax.plot(t, demo.position[:, col], label=name, linewidth=1.2)
    ax.set_ylabel("position [m]")
    ax = ax_of["force"]
    ax.plot(t, np.linalg.norm(demo.force, axis=1), label="‖f‖", linewidth=1.2, color="0.2")
    ax.plot(t, demo.force[:, 2], label="f_z", linewidth=1.2, color="tab:red")
    ax.set_ylabel("force [N]")
    ax = ax_of["gripper"]
    ax.plot(t, demo.gripper, label="g", linewidth=1.2, color="tab:purple")
    ax.set_ylim(-0.05, 1.05)
    ax.set_ylabel("gripper")
    for name in ("position", "force", "gripper"):
        _overlay(ax_of[name], demo, skills)
        ax_of[name].grid(True, alpha=0.3)
        ax_of[name].legend(loc="upper right", fontsize="small", ncols=3)

    bands = []
    if gt:
        _band(ax_of[_TRUTH_ROW], demo, gt, _TRUTH_ROW)
        bands.append(ax_of[_TRUTH_ROW])
    _band(ax_of[_RECOGNIZED_ROW], demo, skills, _RECOGNIZED_ROW)
    bands.append(ax_of[_RECOGNIZED_ROW])
    _state_strip(ax_of[_STATE_ROW], demo, skills)
    _time_axis(axes[-1], demo)
    axes[0].set_title(title or demo.name or "recognized skills")

    _label_legend(fig, _labels_in_order([gt, skills]))
    _state_legend(fig)
    _label_bands(fig, bands)
    return fig


def _state_legend(fig: Figure) -> None:
    from matplotlib.patches import Patch

    fig.legend(
        handles=[Patch(color=STATE_COLOURS[s], label=s) for s in CONSOLIDATION_STATES],
        loc="outside right lower",
        fontsize="x-small",
        title="state",
        title_fontsize="x-small",
    )


def comparison_figure(
    demo: Demonstration,
    approaches: Mapping[str, Skills],
    *,
    truth: Skills | None = None,
    title: str | None = None,
) -> Figure:
    """The figure of :func:`plot_comparison`, not written.

    Axes from top to bottom: the force norm, ``ground truth`` (when there is one), then
    one band row per approach in the mapping's order (y label: the approach's name).
    """
    if not approaches:
        raise ValueError("plot_comparison needs at least one approach")
    rows = {str(name): _checked(demo, skills, str(name)) for name, skills in approaches.items()}
    gt = _checked(demo, demo.segments if truth is None else truth, "ground truth")
    bands = ({_TRUTH_ROW: gt} if gt else {}) | rows
    ratios = [1.8] + [0.45] * len(bands)
    fig = _figure(10.0, sum(ratios) + 1.6)
    axes = fig.subplots(len(ratios), 1, sharex=True, gridspec_kw={"height_ratios": ratios})

    axes[0].plot(demo.times, np.linalg.norm(demo.force, axis=1), linewidth=1.2, color="0.2")
    axes[0].set_ylabel("‖f‖ [N]")
    axes[0].grid(True, alpha=0.3)
    for ax, (name, items) in zip(axes[1:], bands.items(), strict=True):
        _band(ax, demo, items, name)
    _time_axis(axes[-1], demo)
    axes[0].set_title(title or demo.name or "comparison of approaches")

    _label_legend(fig, _labels_in_order(bands.values()))
    _label_bands(fig, axes[1:])
    return fig


# -- files ---------------------------------------------------------------------------------


def _save(fig: Figure, path: str | os.PathLike[str]) -> Path:
    # The directory must exist (atomic_write's rule: no folder made where nobody asked).
    return atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=100))


def plot_sequence(
    demo: Demonstration,
    recognized: Skills,
    path: str | os.PathLike[str],
    *,
    truth: Skills | None = None,
    title: str | None = None,
) -> Path:
    """Write a PNG of the recognized skills of one demonstration (thesis Figs. 5.9, 5.11).

    Rows, sharing the time axis (s): the gripper position p_x, p_y, p_z; the force norm
    ‖f‖ and f_z; the gripper width g — each with the recognized skills overlaid as
    coloured segments; the band rows *ground truth* (``truth``, else ``demo.segments``;
    omitted when there is none) and *recognized*, one coloured span per skill with its
    label written in it where it fits; a thin *state* strip with each recognized skill's
    consolidation state (Fig. 5.4: yellow preliminary, green symbolic, turquoise
    consolidated; white for a bare :class:`Segment`). Legends: the skills shown and the
    states.

    Args:
        demo: the demonstration.
        recognized: the recognized skills (sample ranges of ``demo``).
        path: the PNG to write, atomically; its directory must exist.
        truth: ground-truth segments instead of ``demo.segments``.
        title: figure title (default: the demonstration's name).

    Returns:
        ``path``.

    Raises:
        ValueError: a skill (recognized or truth) ends after the demonstration's last
            sample.
        TypeError: an item is neither a :class:`Segment` nor a :class:`RecognizedSkill`.
        OSError: the file cannot be written.
    """
    return _save(sequence_figure(demo, recognized, truth=truth, title=title), path)


def plot_comparison(
    demo: Demonstration,
    approaches: Mapping[str, Skills],
    path: str | os.PathLike[str],
    *,
    truth: Skills | None = None,
    title: str | None = None,
) -> Path:
    """Write a PNG comparing recognition approaches on one demonstration (thesis Fig. 5.7).

    Rows, sharing the time axis (s): the force norm ‖f‖; *ground truth* (``truth``, else
    ``demo.segments``; omitted when there is none); one band row per approach, named by
    its key (e.g. ``{"symbolic": …, "data-driven": …, "combined": …}``), each skill a
    coloured span labelled where it fits. The colours are those of :data:`SKILL_COLOURS`,
    so the abstract ``contact`` of the symbolic row is told apart from the skills the
    other rows resolve it into.

    Raises:
        ValueError: no approaches, or a skill ends after the demonstration's last sample
            (the message names the row).
        TypeError: an item is neither a :class:`Segment` nor a :class:`RecognizedSkill`.
        OSError: the file cannot be written.
    """
    return _save(comparison_figure(demo, approaches, truth=truth, title=title), path)
