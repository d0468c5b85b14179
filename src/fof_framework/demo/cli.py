"""``fof demo`` and ``fof dataset``: plot and summarise demonstration files (KROCO, sequence,
CSV; thesis Eq. 3.3, Fig. 4.14) and make them by simulated kinesthetic teaching.

Every command that reads a demonstration file — here and in ``fof train | evaluate | cv |
recognize | retrain | features`` — goes through :func:`read_file`, i.e.
:func:`~fof_framework.demo.io.read_demonstrations`, with the same ``--gripper`` /
``--wrench-sign`` options (:data:`GripperOption`, :data:`WrenchSignOption`) and defaults.

Import-light on purpose (``fof --help`` imports it): matplotlib, pybullet and the
recognition modules are imported inside the commands that use them.

Exit codes: 0 success; 2 unreadable or malformed file or bad usage.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from ..constants import FORCE_THRESHOLD, KROCO_WRENCH_SIGN

if TYPE_CHECKING:
    from .model import Demonstration

EXIT_MALFORMED = 2

demo_app = typer.Typer(
    help=(
        "Demonstrations: inspect KROCO, sequence and CSV files; make them by simulated "
        "kinesthetic teaching.\n\n"
        "  fof demo stats recording.h5 --format json\n\n"
        "  fof demo plot kroco.h5 --index 3 --contacts --out demo.png\n\n"
        "  fof demo synth --skill contour --n 10 --out contour.h5"
    ),
    no_args_is_help=True,
)

out = Console(soft_wrap=True, highlight=False)
err = Console(stderr=True, soft_wrap=True, highlight=False)


class Gripper(StrEnum):
    """Gripper column convention of a KROCO file (see :func:`~.io.read_kroco`)."""

    kroco = "kroco"
    fof = "fof"


class Format(StrEnum):
    table = "table"
    json = "json"


GripperOption = Annotated[
    Gripper,
    typer.Option(help="KROCO files: gripper column convention (kroco: 0 open … 1 closed)."),
]
"""``--gripper`` of every command that reads demonstration files (same default everywhere)."""
WrenchSignOption = Annotated[
    int,
    typer.Option(
        "--wrench-sign",
        help="KROCO files: +1 file stores the wrench on the environment, -1 the opposite.",
    ),
]
"""``--wrench-sign`` of every command that reads demonstration files (default
:data:`~fof_framework.constants.KROCO_WRENCH_SIGN`)."""


def output(path: Path, suffixes: tuple[str, ...], option: str = "--out") -> Path:
    """Check an output path before the work (see :func:`fof_framework.files.check_output`);
    exit 2 with the reason when it cannot be written."""
    from ..files import OutputPathError, check_output

    try:
        return check_output(path, suffixes=suffixes, option=option)
    except OutputPathError as exc:
        raise _fail(str(exc)) from None


H5_SUFFIXES = (".h5", ".hdf5")
"""Suffixes of the HDF5 demonstration files the commands write."""


def _fail(message: str) -> typer.Exit:
    err.print(f"[bold red]error:[/] {escape(message)}")
    return typer.Exit(EXIT_MALFORMED)


def read_file(
    path: Path,
    gripper: Gripper = Gripper.kroco,
    wrench_sign: int = KROCO_WRENCH_SIGN,
    *,
    errors: list[tuple[str, str]] | None = None,
    index: int | None = None,
) -> list[Demonstration]:
    """:func:`~fof_framework.demo.io.read_demonstrations` for a command: exit 2 with the
    message on an unreadable file, a bad option or a file without demonstrations.

    With ``errors`` (a list), a demonstration invalid on its own is skipped, reported on
    stderr and appended to it (training and evaluation keep the rest); without it the
    first one ends the command. With ``index`` (``--index``, counting the file's
    demonstrations) only that one is read, so a bad neighbour does not block it.
    """
    from .io import read_demonstrations
    from .model import DemonstrationError

    if wrench_sign not in (1, -1):
        raise _fail(f"--wrench-sign must be 1 or -1, got {wrench_sign}")
    try:
        demos = read_demonstrations(
            path, gripper=gripper.value, wrench_sign=wrench_sign, errors=errors, index=index
        )
    except DemonstrationError as exc:  # its message names the file and the entry
        raise _fail(str(exc)) from None
    except OSError as exc:  # e.g. a CSV file without read permission
        raise _fail(f"{path}: {exc}") from None
    for _, message in errors or ():
        err.print(f"[yellow]skipped[/] {escape(message)}")
    if not demos:
        raise _fail(f"{path}: contains no demonstrations")
    return demos


def label_stats(demos: list[Demonstration], threshold: float = FORCE_THRESHOLD) -> dict[str, Any]:
    """Per-label segment counts, samples, durations, peak ‖f‖ / ‖τ‖ and share above
    ``threshold`` N, over all ``demos`` (unlabelled samples count as ``"(none)"``)."""
    import numpy as np

    from .kinematics import force_norm, torque_norm

    acc: dict[str, dict[str, Any]] = {}
    for demo in demos:
        fn, tn = force_norm(demo.force), torque_norm(demo.torque)
        segments = list(demo.segments)
        covered = np.zeros(len(demo), dtype=bool)
        for seg in segments:
            covered[seg.start : seg.end] = True
        rows = [(seg.label, np.arange(seg.start, seg.end)) for seg in segments]
        if not covered.all():
            rows.append(("(none)", np.flatnonzero(~covered)))
        for label, idx in rows:
            entry = acc.setdefault(
                label,
                {
                    "segments": 0,
                    "samples": 0,
                    "duration": 0.0,
                    "peak_force": 0.0,
                    "peak_torque": 0.0,
                    "above": 0,
                },
            )
            entry["segments"] += 1
            entry["samples"] += len(idx)
            entry["duration"] += len(idx) / demo.sample_rate
            entry["peak_force"] = max(entry["peak_force"], float(fn[idx].max()))
            entry["peak_torque"] = max(entry["peak_torque"], float(tn[idx].max()))
            entry["above"] += int((fn[idx] > threshold).sum())
    for entry in acc.values():
        entry["share_above_threshold"] = entry.pop("above") / entry["samples"]
    return dict(sorted(acc.items()))


@demo_app.command("stats")
def stats(
    file: Annotated[Path, typer.Argument(help="KROCO, sequence (.h5) or CSV file.")],
    index: Annotated[
        int | None, typer.Option("--index", "-i", help="Only demonstration i (default: all).")
    ] = None,
    format: Annotated[Format, typer.Option("--format", "-f", help="Output format.")] = (
        Format.table
    ),
    gripper: GripperOption = Gripper.kroco,
    wrench_sign: WrenchSignOption = KROCO_WRENCH_SIGN,
) -> None:
    """Per-label counts, durations, peak ‖f‖ and ‖τ‖, share of samples above 5 N."""
    # All demonstrations: the bad ones are skipped and named; one: only it is read.
    skipped: list[tuple[str, str]] = []
    demos = read_file(
        file, gripper, wrench_sign, errors=skipped if index is None else None, index=index
    )
    result = label_stats(demos)
    if format is Format.json:
        payload = {
            "file": str(file),
            "demonstrations": len(demos),
            "skipped": [{"entry": entry, "reason": reason} for entry, reason in skipped],
            "samples": sum(len(d) for d in demos),
            "force_threshold": FORCE_THRESHOLD,
            "labels": result,
        }
        out.print_json(json.dumps(payload))
        return
    table = Table(title=f"{file} — {len(demos)} demonstration(s)")
    for col in (
        "label",
        "segments",
        "samples",
        "duration [s]",
        "peak ‖f‖ [N]",
        "peak ‖τ‖ [Nm]",
        f"‖f‖ > {FORCE_THRESHOLD:g} N",
    ):
        table.add_column(col, justify="left" if col == "label" else "right")
    for label, e in result.items():
        table.add_row(
            escape(label),
            str(e["segments"]),
            str(e["samples"]),
            f"{e['duration']:.2f}",
            f"{e['peak_force']:.2f}",
            f"{e['peak_torque']:.3f}",
            f"{100 * e['share_above_threshold']:.1f} %",
        )
    out.print(table)


def plot_demonstration(
    demo: Demonstration,
    path: Path,
    title: str | None = None,
    contacts: Sequence[tuple[int, int]] = (),
) -> None:
    """Position, force and torque over time (3 stacked axes), labelled segments shaded.

    ``contacts`` (start, end) sample ranges are drawn as grey bars along the top of each
    axis (the in-contact segments of thesis Fig. 4.14).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    from ..files import atomic_write

    t = demo.times
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(10, 7), constrained_layout=True)
    panels = [
        (demo.position, ("p_x", "p_y", "p_z"), "position [m]"),
        (demo.force, ("f_x", "f_y", "f_z"), "force [N]"),
        (demo.torque, ("τ_x", "τ_y", "τ_z"), "torque [Nm]"),
    ]
    labels = list(dict.fromkeys(seg.label for seg in demo.segments))
    cmap = plt.get_cmap("tab10" if len(labels) <= 10 else "tab20")
    colours = {label: cmap(i % cmap.N) for i, label in enumerate(labels)}
    dt = 1.0 / demo.sample_rate
    for ax, (values, names, ylabel) in zip(axes, panels, strict=True):
        for seg in demo.segments:
            ax.axvspan(
                demo.start_time + seg.start * dt,
                demo.start_time + (seg.end - 1) * dt + dt,
                color=colours[seg.label],
                alpha=0.25,
                linewidth=0,
            )
        for start, end in contacts:
            ax.axvspan(
                demo.start_time + start * dt,
                demo.start_time + end * dt,
                ymin=0.93,
                ymax=1.0,
                color="0.35",
                linewidth=0,
            )
        for col, name in enumerate(names):
            ax.plot(t, values[:, col], label=name, linewidth=1.2)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize="small", ncols=3)
    axes[-1].set_xlabel("time [s]")
    handles = [Patch(color=colours[x], alpha=0.4, label=x) for x in labels]
    if contacts:
        handles.append(Patch(color="0.35", label="in contact (5 N / 2 Nm)"))
    if handles:
        fig.legend(
            handles=handles,
            loc="outside lower center",
            ncols=min(len(handles), 6),
            title="labels",
        )
    axes[0].set_title(title or demo.name or "demonstration")
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=100))
    plt.close(fig)


@demo_app.command("plot")
def plot(
    file: Annotated[Path, typer.Argument(help="KROCO, sequence (.h5) or CSV file.")],
    out_path: Annotated[Path, typer.Option("--out", "-o", help="PNG file to write.")],
    index: Annotated[int, typer.Option("--index", "-i", help="Demonstration index.")] = 0,
    gripper: GripperOption = Gripper.kroco,
    wrench_sign: WrenchSignOption = KROCO_WRENCH_SIGN,
    contacts: Annotated[
        bool,
        typer.Option("--contacts", help="Also mark the contact segments (thesis Algorithm 4)."),
    ] = False,
    recognized: Annotated[
        bool,
        typer.Option(
            "--recognized",
            help="Recognize the skill sequence and shade it under the ground truth (Fig. 5.9).",
        ),
    ] = False,
    approaches: Annotated[
        bool,
        typer.Option(
            "--approaches",
            help="Symbolic, data-driven and combined recognition one above the other (Fig. 5.7).",
        ),
    ] = False,
    model: Annotated[
        Path | None,
        typer.Option(
            "--model", help="Sequence model (fof train-sequence) for --recognized/--approaches."
        ),
    ] = None,
    trust_model: Annotated[
        bool, typer.Option("--trust-model", help="Trust a --model file trained elsewhere.")
    ] = False,
) -> None:
    """Plot position, force and torque of demonstration i with its labelled segments.

    With --recognized or --approaches (whole-task files) the skill sequence recognition
    (thesis ch. 5) runs on it and the plot shows its skills under the ground truth.

    Examples:

      fof demo plot demos.h5 --index 3 --out demo.png

      fof demo plot demos.h5 --index 3 --contacts --out demo.png

      fof demo plot stamping.h5 --recognized --out recognized.png

      fof demo plot stamping.h5 --approaches --out approaches.png
    """
    output(out_path, (".png",))
    if recognized and approaches:
        raise _fail("use either --recognized or --approaches (one plot per file)")
    (demo,) = read_file(file, gripper, wrench_sign, index=index)
    if recognized or approaches:
        from ..recognition.sequence.cli import plot_recognition

        plot_recognition(demo, out_path, model, trust_model, compare=approaches)
        out.print(f"wrote {escape(str(out_path))}")
        return
    title = f"{file.name} [{index}]" + (f" — {demo.label}" if demo.label else "")
    found: list[tuple[int, int]] = []
    if contacts:
        from ..recognition.segmentation import ContactSegmenter

        found = [(s.start, s.end) for s in ContactSegmenter().segment(demo)]
    plot_demonstration(demo, out_path, title, found)
    out.print(f"wrote {escape(str(out_path))}")


__all__ = [
    "Gripper",
    "GripperOption",
    "WrenchSignOption",
    "dataset_app",
    "demo_app",
    "label_stats",
    "plot_demonstration",
    "read_file",
]


@demo_app.command("synth")
def synth(
    skill: Annotated[str, typer.Option("--skill", help="A KROCO class, e.g. press, turn.")],
    n: Annotated[int, typer.Option("--n", min=1, help="Number of demonstrations.")] = 10,
    seed: Annotated[int, typer.Option("--seed", help="Random seed (same seed, same data).")] = 0,
    out: Annotated[Path, typer.Option("--out", help="KROCO HDF5 file to write.")] = Path(
        "demos.h5"
    ),
    tool: Annotated[
        str | None, typer.Option("--tool", help="Fix the tool (default: random per demo).")
    ] = None,
    environment: Annotated[
        str | None,
        typer.Option("--environment", help="Fix the environment (default: random per demo)."),
    ] = None,
    variant: Annotated[
        str | None,
        typer.Option(
            "--variant",
            help=(
                "Fix the way of doing the skill, its family (default: random per demo): "
                "touch tap/glancing/probe, press ramp/slow/impact/repeated, press_and_slide "
                "line/zigzag/arc/circle/spiral/strokes, insert search_sharp/"
                "search_chamfered/direct/tilted; the other skills' family is --environment."
            ),
        ),
    ] = None,
) -> None:
    """Synthesise single-skill kinesthetic demonstrations with the teaching simulator.

    A scripted, human-like teacher guides the simulated compliant robot through real
    pybullet contacts; the robot records its state at 50 Hz (thesis Eq. 3.3). Skills:
    touch, press, press_and_slide, contour, insert, hand_over, turn, push.

    Examples:

      fof demo synth --skill press --n 20 --seed 1 --out press.h5

      fof demo synth --skill insert --tool short_cylinder --environment shallow_block --out i.h5

      fof demo synth --skill press_and_slide --variant circle --environment drum --tool sponge
    """
    from .teaching.cli_hooks import synth_command
    from .teaching.synthesis import check_request

    try:
        check_request(skill, tool, environment, variant)
    except ValueError as error:
        raise _fail(str(error)) from None
    output(out, H5_SUFFIXES)
    synth_command(skill, n, seed, out, tool=tool, environment=environment, variant=variant)
    typer.echo(f"wrote {out} ({n} demonstrations of {skill})")


@demo_app.command("synth-task")
def synth_task(
    task: Annotated[str, typer.Option("--task", help="stamping, assembly or insertion.")],
    n: Annotated[int, typer.Option("--n", min=1, help="Number of demonstrations.")] = 5,
    seed: Annotated[int, typer.Option("--seed", help="Random seed (same seed, same data).")] = 0,
    out: Annotated[Path, typer.Option("--out", help="Sequence HDF5 file to write.")] = Path(
        "tasks.h5"
    ),
    variation: Annotated[
        str | None,
        typer.Option(
            "--variation",
            help="Fix the user variation (default: random per demonstration): stamping "
            "nominal/extra_press/press_before_place, assembly nominal/close_before_press/"
            "two_slides, insertion nominal/press_holding_then_open/close_before_press.",
        ),
    ] = None,
    teacher: Annotated[
        str,
        typer.Option("--teacher", help="Teaching style: default, brisk or careful."),
    ] = "default",
) -> None:
    """Synthesise whole-task demonstrations with per-sample ground-truth labels.

    Stamping and assembly (gluing) as in thesis 5.4.2 (Figs. 5.8, 5.10) and the motor
    insertion of 8.2.2, each demonstration with a random user variation of Table 5.3
    (e.g. an extra press) unless --variation fixes one, built from the example workcell
    of the KB; written as a sequence file (docs/formats.md).

    Examples:

      fof demo synth-task --task stamping --n 5 --seed 0 --out stamping.h5

      fof demo synth-task --task assembly --variation nominal --n 4 --out assembly.h5

      fof demo synth-task --task stamping --teacher careful --seed 3 --out careful.h5
    """
    output(out, H5_SUFFIXES)
    from .teaching.scene import TEACHER_STYLES
    from .teaching.tasks import TASKS, VARIATIONS, synth_task_command

    if teacher not in TEACHER_STYLES:
        raise _fail(f"unknown teaching style {teacher!r}; one of {', '.join(TEACHER_STYLES)}")

    if task not in TASKS:
        raise _fail(f"unknown task {task!r}; available: {', '.join(TASKS)}")
    if variation is not None and variation not in VARIATIONS[task]:
        raise _fail(
            f"unknown {task} variation {variation!r}; available: {', '.join(VARIATIONS[task])}"
        )
    synth_task_command(task, n, seed, out, variation=variation, teacher=teacher)
    typer.echo(f"wrote {out} ({n} demonstrations of {task})")


dataset_app = typer.Typer(help="Training sets from the teaching simulator.", no_args_is_help=True)


@dataset_app.command("build")
def dataset_build(
    per_class: Annotated[
        int, typer.Option("--per-class", min=1, help="Demonstrations per contact skill.")
    ] = 50,
    seed: Annotated[int, typer.Option("--seed", help="Random seed (same seed, same data).")] = 0,
    out: Annotated[Path, typer.Option("--out", help="KROCO HDF5 file to write.")] = Path(
        "dataset.h5"
    ),
    processes: Annotated[
        int | None, typer.Option("--processes", "-j", min=1, help="Worker processes (CPUs).")
    ] = None,
    teacher: Annotated[
        str,
        typer.Option(
            "--teacher",
            help=(
                "Teaching style: default, brisk or careful (another person), or mixed "
                "(all three in turn; the teacher attribute names each demonstration's)."
            ),
        ),
    ] = "default",
    physics_rate: Annotated[
        int,
        typer.Option(
            "--physics-rate",
            min=50,
            help="Physics steps per second (a multiple of the 50 Hz sample rate).",
        ),
    ] = 500,
) -> None:
    """Build a KROCO-layout training set: --per-class demonstrations of each of the 8
    contact skills (thesis 4.3.1), in parallel, with a progress bar.

    The file is the same for any number of processes.

    Examples:

      fof dataset build --per-class 50 --seed 0 --out kroco_sim.h5

      fof dataset build --per-class 10 --seed 5 --teacher brisk --out other_person.h5

      fof dataset build --per-class 12 --seed 7 --physics-rate 1000 --out fine_physics.h5

      fof dataset build --per-class 50 --seed 0 --teacher mixed --out widened.h5
    """
    from .teaching.dataset import MIXED, build_command
    from .teaching.scene import TEACHER_STYLES

    if teacher not in TEACHER_STYLES and teacher != MIXED:
        styles = ", ".join([*TEACHER_STYLES, MIXED])
        raise _fail(f"unknown teaching style {teacher!r}; one of {styles}")
    if physics_rate % 50:
        raise _fail(
            f"--physics-rate must be a multiple of 50 Hz (the sample rate), got {physics_rate}"
        )
    output(out, H5_SUFFIXES)
    count, seconds = build_command(
        per_class, seed, out, processes=processes, teacher=teacher, time_step=1.0 / physics_rate
    )
    typer.echo(f"wrote {out} ({count} demonstrations in {seconds:.0f} s)")


@dataset_app.command("check")
def dataset_check(
    file: Annotated[Path, typer.Argument(help="KROCO file from fof dataset build / demo synth.")],
    format: Annotated[Format, typer.Option("--format", "-f", help="Output format.")] = (
        Format.table
    ),
    gripper: GripperOption = Gripper.kroco,
    wrench_sign: WrenchSignOption = KROCO_WRENCH_SIGN,
) -> None:
    """Physics sanity of a teaching-simulator set, measured from the recorded data.

    Press peaks within ±20 % of the commanded force, touches light, slides without
    lift-off, pushes that move the object, inserts deeper than the hole entry, turns that
    rotate the mechanism, no force spikes. Exits 1 when a demonstration fails a check or
    cannot be read at all (it is named and the others are still checked).

    Example:

      fof dataset check kroco_sim.h5
    """
    from .teaching.quality import failed, physics_checks

    unreadable: list[tuple[str, str]] = []
    demos = read_file(file, gripper, wrench_sign, errors=unreadable)
    results = physics_checks(demos)
    if format is Format.json:
        payload = {
            "file": str(file),
            "demonstrations": len(demos),
            "unreadable": [{"entry": entry, "reason": reason} for entry, reason in unreadable],
        }
        out.print_json(json.dumps({**payload, "checks": [r.to_dict() for r in results]}))
    else:
        table = Table(title=f"{file} — physics checks on {len(demos)} demonstration(s)")
        for col in ("check", "skill", "limit", "passed", "worst", "failing"):
            table.add_column(col, justify="right" if col in ("passed", "worst") else "left")
        for r in results:
            worst = "" if r.worst is None else f"{r.worst:.3g}"
            passed = f"{r.passed}/{r.checked}" + (
                f" ({r.not_checkable} n/a)" if r.not_checkable else ""
            )
            failing = ", ".join(n.removeprefix(f"{file}:") for n in r.failures)
            table.add_row(r.name, r.skill, r.limit, passed, worst, failing)
        out.print(table)
    if failed(results) or unreadable:
        raise typer.Exit(1)
