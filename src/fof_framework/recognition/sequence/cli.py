"""``fof train-sequence | recognize-sequence | evaluate-sequence | teach``: whole-task
demonstrations to skill sequences from the command line (thesis ch. 5).

Import-light: ``fof --help`` imports this module; scikit-learn, h5py, matplotlib and the
simulator are imported inside the commands.
"""

from __future__ import annotations

import hashlib
import json
import sys
import time
from datetime import UTC, datetime
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.markup import escape

from ...constants import KROCO_WRENCH_SIGN
from ...demo.cli import Gripper, GripperOption, WrenchSignOption, output, read_file
from ...vocabulary import RDF_FORMATS
from ..cli import MODEL_SUFFIXES, Format, TrustOption, _fail, err, out

if TYPE_CHECKING:
    from collections.abc import Sequence

    from ...demo.model import Demonstration, Segment
    from .recognizer import SequenceRecognizer
    from .result import RecognizedSkill

STATE_STYLE = {"preliminary": "yellow", "symbolic": "green", "consolidated": "cyan"}
"""The thesis' consolidation colours (Fig. 5.4: yellow, green, turquoise) in a terminal."""


SequenceModelOption = Annotated[
    Path | None,
    typer.Option(
        "--model",
        help="Sequence model file (fof train-sequence); default: the shipped default. A "
        "model file is a pickle: only files this user trained (or trusted with "
        "--trust-model) are loaded.",
    ),
]


def sequence_recognizer(model: Path | None, trust: bool = False) -> SequenceRecognizer:
    """The ``--model`` recognizer or the shipped default; exit 2 with the reason."""
    from ..model_file import ModelFormatError
    from .defaults import default_sequence_recognizer, load_sequence_model

    try:
        if model is None:
            return default_sequence_recognizer()
        return load_sequence_model(model, trust=trust)
    except (OSError, ModelFormatError, ValueError) as error:
        raise _fail(str(error)) from None


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _skill_line(k: int, skill: RecognizedSkill, rate: float) -> str:
    best = max(skill.scores.values()) if skill.scores else None
    score = "" if best is None else f"  score {best:+.2f}"
    style = STATE_STYLE[skill.state]
    return (
        f"{k:3d}  {skill.start:6d}–{skill.end:<6d} {skill.start / rate:7.2f}–"
        f"{skill.end / rate:<7.2f} s  [bold]{skill.label:<13}[/] "
        f"[{style}]{skill.state}[/]{score}"
    )


# --------------------------------------------------------------------- train-sequence


def train_sequence(
    data: Annotated[
        list[Path],
        typer.Option(
            "--data",
            help="Labelled whole-task (sequence) or KROCO single-skill file (repeatable).",
        ),
    ],
    out_path: Annotated[
        Path | None, typer.Option("--out", help="Sequence model file to write (.joblib).")
    ] = None,
    features_out: Annotated[
        Path | None,
        typer.Option(
            "--features-out",
            help="Also write both SVMs' training features (.npz), the form the package "
            "ships its default in.",
        ),
    ] = None,
    c: Annotated[float, typer.Option("--C", min=1e-6, help="SVM C (Table 5.2: 100).")] = 100.0,
    gamma: Annotated[
        float, typer.Option("--gamma", min=1e-9, help="RBF γ (Table 5.2: 0.01).")
    ] = 0.01,
    stride: Annotated[
        int, typer.Option("--stride", min=1, help="Every k-th window of a skill is trained on.")
    ] = 10,
    kroco_leave_out: Annotated[
        list[str] | None,
        typer.Option(
            "--kroco-leave-out",
            help="Leave the KROCO demonstrations of this class out (repeatable; touch, turn "
            "and push always are).",
        ),
    ] = None,
) -> None:
    """Train the sequence recognizer's two SVMs (thesis 5.2.3, 5.2.4) on labelled files.

    Whole-task files label every sample in the sequence vocabulary (recordings of the
    executor are mapped, docs/recognition.md); KROCO files contribute their contacts
    (approach and retreat are move; touch, turn and push have no counterpart and are
    left out). The model file records what it was trained on (files and SHA-256).

    Examples:

      fof train-sequence --data stamping.h5 --data assembly.h5 --out seq_model.joblib

      fof train-sequence --data tasks.h5 --data kroco.h5 --features-out seq_features.npz

      fof train-sequence --data tasks.h5 --data kroco.h5 --kroco-leave-out insert --out m.joblib
    """
    from ... import __version__
    from ...demo.model import DemonstrationError
    from .defaults import SequenceFeatures, save_sequence_features, save_sequence_model
    from .training import read_training_demonstrations

    if out_path is None and features_out is None:
        raise _fail("give --out MODEL.joblib and/or --features-out FEATURES.npz")
    if out_path is not None:
        output(out_path, MODEL_SUFFIXES)
    if features_out is not None:
        output(features_out, (".npz",), "--features-out")
    try:
        training = read_training_demonstrations(data, kroco_left_out=kroco_leave_out or ())
    except (DemonstrationError, ValueError) as error:
        raise _fail(str(error)) from None
    provenance: dict[str, Any] = {
        "files": [
            {"name": Path(f).name, "sha256": _sha256(Path(f)), **info}
            for f, info in training.files.items()
        ],
        "demonstrations": len(training.demonstrations),
        "fof_framework": __version__,
        "created": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "stride": stride,
        "kroco_left_out": sorted(kroco_leave_out or ()),
    }
    started = time.perf_counter()
    with out.status("computing the training features"):
        try:
            features = SequenceFeatures.from_demonstrations(
                training.demonstrations, provenance=provenance, stride=stride
            )
        except ValueError as error:
            raise _fail(str(error)) from None
    with out.status(f"fitting two SVMs ({len(features.yw)} + {len(features.ys)} rows)"):
        try:
            recognizer = features.recognizer(C=c, gamma=gamma)
        except ValueError as error:
            raise _fail(str(error)) from None
    for f, info in training.files.items():
        left = ", ".join(f"{k} ×{n}" for k, n in dict(info["left_out"]).items())  # type: ignore[call-overload]
        out.print(
            f"{escape(f)}: {info['format']}, {info['demonstrations']} demonstration(s)"
            + (f", left out: {escape(left)}" if left else "")
        )
    counts = {str(k): int((features.ys == k).sum()) for k in recognizer.classes}
    out.print(
        f"trained on {len(training.demonstrations)} demonstration(s) in "
        f"{time.perf_counter() - started:.1f} s: window SVM {len(features.yw)} rows, segment "
        f"SVM {len(features.ys)} skills ({', '.join(f'{k} {n}' for k, n in counts.items())})"
    )
    if features_out is not None:
        save_sequence_features(features_out, features)
        out.print(f"wrote {escape(str(features_out))}")
    if out_path is not None:
        save_sequence_model(recognizer, out_path)
        out.print(f"wrote {escape(str(out_path))}")


# ----------------------------------------------------------------- recognize-sequence


def _online(
    recognizer: SequenceRecognizer, demo: Demonstration, *, show: bool
) -> tuple[list[RecognizedSkill], dict[str, Any]]:
    """Push the samples one by one (Algorithm 3); print each consolidation when ``show``."""
    stream = recognizer.stream(sample_rate=demo.sample_rate)
    consolidated = 0
    updates = 0
    started = time.perf_counter()

    def report(changes: list) -> None:
        nonlocal consolidated, updates
        updates += len(changes)
        done = [s for s in stream.sequence if s.state == "consolidated"]
        if show and len(done) > consolidated:
            at = stream.samples_seen / demo.sample_rate
            new = ", ".join(s.label for s in done[consolidated:])
            out.print(f"t = {at:6.2f} s  [cyan]consolidated[/] {escape(new)}")
        consolidated = len(done)

    for row in demo.data:
        report(stream.push(row))
    report(stream.finish())
    elapsed = time.perf_counter() - started
    return list(stream.sequence), {
        "updates": updates,
        "samples_per_second": len(demo) / elapsed if elapsed > 0 else None,
    }


def recognize_sequence(
    file: Annotated[Path, typer.Argument(help="Whole-task demonstration file (.h5 or CSV).")],
    index: Annotated[int, typer.Option("--index", "-i", help="Demonstration index.")] = 0,
    model: SequenceModelOption = None,
    trust_model: TrustOption = False,
    online: Annotated[
        bool,
        typer.Option(
            "--online",
            help="Feed the samples one at a time (Algorithm 3) and show each "
            "consolidation as it happens.",
        ),
    ] = False,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="PNG: signals with recognized and true skills (Fig. 5.9)."),
    ] = None,
    compare: Annotated[
        Path | None,
        typer.Option(
            "--compare",
            help="PNG: symbolic, data-driven and combined recognition one above the other "
            "(Fig. 5.7).",
        ),
    ] = None,
    kb_file: Annotated[
        Path | None, typer.Option("--kb", help="Knowledge base to add the task to.")
    ] = None,
    save_kb: Annotated[
        Path | None,
        typer.Option("--save-kb", help="Write the KB with the recognized task (Turtle)."),
    ] = None,
    task_name: Annotated[
        str | None,
        typer.Option("--task-name", help="Name of the task in the KB (default: from the file)."),
    ] = None,
    fmt: Annotated[Format, typer.Option("--format", "-f", help="text or json")] = Format.text,
    gripper: GripperOption = Gripper.kroco,
    wrench_sign: WrenchSignOption = KROCO_WRENCH_SIGN,
) -> None:
    """Recognize the skill sequence of a whole-task demonstration (thesis Fig. 5.3).

    Gripper skills come from the symbolic recognition, contact skills and moves from the
    two SVMs and the segments pool; every skill shows its samples, seconds, label,
    consolidation state and best decision score. With --save-kb the sequence becomes a
    task of recognized skill instances in the KB, to edit with `fof sequence`.

    Examples:

      fof recognize-sequence stamping.h5 --index 2

      fof recognize-sequence stamping.h5 --online --plot seq.png --compare approaches.png

      fof recognize-sequence stamping.h5 --format json --save-kb task.ttl
    """
    for path, option in ((plot, "--plot"), (compare, "--compare")):
        if path is not None:
            output(path, (".png",), option)
    if kb_file is not None and save_kb is None:
        raise _fail("--kb needs --save-kb OUT.ttl (the input KB is never overwritten)")
    if save_kb is not None:
        output(save_kb, tuple(RDF_FORMATS), "--save-kb")
        if kb_file is not None and save_kb.resolve() == kb_file.resolve():
            raise _fail(f"--save-kb {save_kb} is the --kb input; give another file")
    recognizer = sequence_recognizer(model, trust_model)
    (demo,) = read_file(file, gripper, wrench_sign, index=index)
    show = online and fmt is Format.text
    try:
        if online:
            skills, stats = _online(recognizer, demo, show=show)
        else:
            started = time.perf_counter()
            skills = recognizer.recognize(demo)
            stats = {"seconds": time.perf_counter() - started}
    except ValueError as error:
        raise _fail(f"{file} [{index}]: {error}") from None
    if plot is not None or compare is not None:
        _plots(recognizer, demo, skills, plot, compare)
    iri = None
    if save_kb is not None:
        iri = _save_task(file, index, demo, skills, kb_file, save_kb, task_name)
    if fmt is Format.json:
        print(
            json.dumps(
                {
                    "file": str(file),
                    "index": index,
                    "demonstration": demo.name,
                    "samples": len(demo),
                    "sample_rate": demo.sample_rate,
                    "model": str(model) if model else "default",
                    "mode": "online" if online else "batch",
                    "segments": [s.to_dict() for s in skills],
                    **({"task": iri} if iri else {}),
                    **stats,
                },
                allow_nan=False,
            )
        )
        return
    out.print(f"{escape(str(file))} [{index}]: {len(skills)} skills, {len(demo)} samples")
    for k, skill in enumerate(skills):
        out.print(_skill_line(k, skill, demo.sample_rate))
    for path in (plot, compare):
        if path is not None:
            out.print(f"wrote {escape(str(path))}")
    if iri is not None:
        out.print(f"recorded task {escape(iri)} in {escape(str(save_kb))}")


def plot_recognition(
    demo: Demonstration, path: Path, model: Path | None, trust: bool, *, compare: bool
) -> None:
    """``fof demo plot --recognized/--approaches``: recognize and plot one demonstration."""
    recognizer = sequence_recognizer(model, trust)
    try:
        skills = recognizer.recognize(demo)
    except ValueError as error:
        raise _fail(f"{demo.name}: {error}") from None
    _plots(recognizer, demo, skills, None if compare else path, path if compare else None)


def _plots(
    recognizer: SequenceRecognizer,
    demo: Demonstration,
    skills: list[RecognizedSkill],
    plot: Path | None,
    compare: Path | None,
) -> None:
    from .plots import plot_comparison, plot_sequence

    truth = _truth(demo)
    if plot is not None:
        plot_sequence(demo, skills, plot, truth=truth)
    if compare is not None:
        approaches: dict[str, Sequence[Segment | RecognizedSkill]] = {
            "symbolic": recognizer.symbolic(demo),
            "data-driven": recognizer.data_driven(demo),
            "combined": skills,
        }
        plot_comparison(demo, approaches, compare, truth=truth)


def _truth(demo: Demonstration) -> list[Any] | None:
    """The demonstration's labelled segments when they are in the sequence vocabulary."""
    from ...demo.io import SEQUENCE_LABELS

    segs = list(demo.segments)
    return segs if segs and all(s.label in SEQUENCE_LABELS for s in segs) else []


def _save_task(
    file: Path,
    index: int,
    demo: Demonstration,
    skills: list[RecognizedSkill],
    kb_file: Path | None,
    save_kb: Path,
    task_name: str | None,
) -> str:
    import re

    from ...kb import KnowledgeBase
    from ...kb.errors import KBError

    name = task_name or re.sub(r"[^A-Za-z0-9_-]", "_", f"{file.stem}_{index}")
    if not name[:1].isalpha():
        name = f"task_{name}"
    kb = KnowledgeBase()
    try:
        if kb_file is not None:
            kb.load(kb_file)
        iri = kb.add_recognized_task(
            name,
            skills,
            data_file=str(file),
            data_sha256=_sha256(file),
            num_samples=len(demo),
            index=index,
            sample_rate=demo.sample_rate,
        )
        kb.save(save_kb)
    except (KBError, ValueError, OSError) as error:
        raise _fail(str(error)) from None
    return kb.qname(iri)


# ------------------------------------------------------------------ evaluate-sequence


def evaluate_sequence(
    data: Annotated[
        list[Path],
        typer.Option("--data", help="Labelled whole-task file (repeatable)."),
    ],
    model: SequenceModelOption = None,
    trust_model: TrustOption = False,
    tolerance: Annotated[
        float,
        typer.Option("--tolerance", min=0.0, help="± margin of a segmentation point, s (Eq. 5.3)."),
    ] = 0.2,
    confusion: Annotated[
        Path | None,
        typer.Option("--confusion", help="PNG of the confusion by data point label (Fig. 5.5)."),
    ] = None,
    online: Annotated[
        bool, typer.Option("--online", help="Recognize sample by sample (Algorithm 3).")
    ] = False,
    fmt: Annotated[Format, typer.Option("--format", "-f", help="text or json")] = Format.text,
) -> None:
    """Evaluate the sequence recognition on labelled whole-task files (thesis 5.3.1).

    Reports the F1 score of the segmentation points within ±tolerance (Eq. 5.3, matched
    one-to-one), the per-sample accuracy (Eq. 5.4), the confusion matrix by data point
    label (Fig. 5.5), the extra skills per demonstration (over-segmentation) and, for
    each demonstration, the recognized sequence next to the ground truth (Table 5.3).
    Recordings of the executor are mapped to the sequence vocabulary (docs/recognition.md).
    Evaluate on files the model was not trained on.

    Examples:

      fof evaluate-sequence --data stamping_seed1.h5 --data assembly_seed1.h5

      fof evaluate-sequence --model seq_model.joblib --data test.h5 --format json

      fof evaluate-sequence --data test.h5 --confusion confusion.png
    """
    from ...demo.model import DemonstrationError
    from .metrics import evaluate_sequences
    from .training import read_training_demonstrations

    if confusion is not None:
        output(confusion, (".png",), "--confusion")
    recognizer = sequence_recognizer(model, trust_model)
    try:
        demos = read_training_demonstrations(data).demonstrations
    except (DemonstrationError, ValueError) as error:
        raise _fail(str(error)) from None
    if not demos:
        raise _fail("no labelled demonstration in " + ", ".join(map(str, data)))
    from rich.progress import Progress

    pairs = []
    with Progress(console=err, transient=True) as progress:
        bar = progress.add_task("recognizing", total=len(demos))
        for demo in demos:
            try:
                if online:
                    found, _ = _online(recognizer, demo, show=False)
                else:
                    found = recognizer.recognize(demo)
            except ValueError as error:
                raise _fail(f"{demo.name}: {error}") from None
            pairs.append((demo.name or "?", len(demo), demo.sample_rate, demo.segments, found))
            progress.advance(bar)
    result = evaluate_sequences(pairs, tolerance_seconds=tolerance)
    if confusion is not None:
        result.plot_confusion(confusion)
    if fmt is Format.json:
        print(json.dumps({"model": str(model) if model else "default", **result.to_dict()}))
        return
    out.print(escape(result.to_text()))
    if confusion is not None:
        out.print(f"wrote {escape(str(confusion))}")


# ---------------------------------------------------------------------- teach --task


class TeachTask(StrEnum):
    stamping = "stamping"
    assembly = "assembly"
    insertion = "insertion"


def teach(
    task: Annotated[TeachTask, typer.Option("--task", help="stamping, assembly or insertion.")],
    seed: Annotated[int, typer.Option("--seed", help="Random seed of the teacher.")] = 0,
    model: SequenceModelOption = None,
    trust_model: TrustOption = False,
    speed: Annotated[
        float,
        typer.Option(
            "--speed",
            min=0.0,
            help="Replay at this multiple of real time (0: as fast as possible; default 4, "
            "0 with --no-tty).",
        ),
    ] = 4.0,
    no_tty: Annotated[
        bool,
        typer.Option("--no-tty", help="Print every change as a JSON line instead of a live view."),
    ] = False,
    save_kb: Annotated[
        Path | None,
        typer.Option("--save-kb", help="Save the recognized task into this KB file (Turtle)."),
    ] = None,
    save_demo: Annotated[
        Path | None,
        typer.Option("--save-demo", help="Save the demonstration as a sequence file (.h5)."),
    ] = None,
) -> None:
    """Teach a whole task in the simulator and watch its skill sequence grow (thesis 5.2.5).

    A simulated person demonstrates the task kinesthetically (the teacher of `fof demo
    synth-task`); the recording — with the simulated force/torque sensor's offsets,
    filter and noise, which are applied to the whole recording — is then fed sample by
    sample to the online recognizer, as from a robot, at --speed times real time. The
    task representation is shown as it develops: one line per skill, its consolidation
    state as colour (yellow: the window SVM's current label, green: ended by the
    symbolic recognition, cyan: consolidated by the combined recognition; Fig. 5.4). At
    the end it offers to save the demonstration and the task (or saves them to
    --save-demo / --save-kb without asking).

    Examples:

      fof teach --task stamping --seed 3

      fof teach --task assembly --no-tty --save-kb assembly_task.ttl
    """
    import numpy as np
    from rich.live import Live
    from rich.table import Table

    from ...demo.io import write_sequence
    from ...demo.teaching.scene import make_scene
    from ...demo.teaching.tasks import task_demonstration

    if save_kb is not None:
        output(save_kb, tuple(RDF_FORMATS), "--save-kb")
    if save_demo is not None:
        output(save_demo, (".h5", ".hdf5"), "--save-demo")
    recognizer = sequence_recognizer(model, trust_model)
    live = not no_tty and sys.stdout.isatty()
    pace = 0.0 if no_tty else speed
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0]))
    status = err if no_tty else out
    busy = f"the simulated teacher demonstrates {task.value} (seed {seed})"
    with status.status(busy), make_scene() as scene:
        demo = task_demonstration(scene, task.value, rng)
    demo = demo.replace(name=f"{task.value}/{seed}")
    stream = recognizer.stream(sample_rate=demo.sample_rate)

    def table() -> Table:
        at = stream.samples_seen / demo.sample_rate
        view = Table(
            title=f"{task.value}, seed {seed}: {at:5.1f} s of {len(demo) / demo.sample_rate:.1f} s"
        )
        for column in ("#", "samples", "seconds", "skill", "state"):
            view.add_column(column)
        for k, skill in enumerate(stream.sequence):
            style = STATE_STYLE[skill.state]
            view.add_row(
                str(k),
                f"{skill.start}–{skill.end}",
                f"{skill.start / demo.sample_rate:.2f}–{skill.end / demo.sample_rate:.2f}",
                f"[{style}]{skill.label}[/]",
                f"[{style}]{skill.state}[/]",
            )
        return view

    def json_lines(changes: list) -> None:
        for change in changes:
            print(
                json.dumps(
                    {
                        "t": stream.samples_seen / demo.sample_rate,
                        "first": change.first,
                        "skills": [skill.to_dict() for skill in change.skills],
                    }
                ),
                flush=True,
            )

    started = time.perf_counter()

    def wait(i: int) -> None:
        if pace > 0.0:
            lag = i / demo.sample_rate / pace - (time.perf_counter() - started)
            if lag > 0.0:
                time.sleep(lag)

    if live:
        with Live(table(), console=out, refresh_per_second=10) as view:
            for i, row in enumerate(demo.data):
                if stream.push(row):
                    view.update(table())
                wait(i)
            stream.finish()
            view.update(table())
    else:
        for i, row in enumerate(demo.data):
            changes = stream.push(row)
            if no_tty:
                json_lines(changes)
            wait(i)
        changes = stream.finish()
        if no_tty:
            json_lines(changes)
        else:
            out.print(table())
    skills = list(stream.sequence)
    if (
        live
        and save_kb is None
        and save_demo is None
        and typer.confirm("save the demonstration and the task?", default=False)
    ):
        save_demo = output(
            Path(typer.prompt("demonstration file", default=f"{task.value}_{seed}.h5")),
            (".h5", ".hdf5"),
            "demonstration file",
        )
        save_kb = output(
            Path(typer.prompt("knowledge base file", default=f"{task.value}_{seed}_task.ttl")),
            tuple(RDF_FORMATS),
            "knowledge base file",
        )
    if save_kb is not None and save_demo is None:
        save_demo = save_kb.with_suffix(".h5")
    saved: dict[str, str] = {}
    if save_demo is not None:
        write_sequence(save_demo, [demo])
        saved["demo"] = str(save_demo)
    if save_kb is not None and save_demo is not None:
        saved["task"] = _save_task(
            save_demo, 0, demo, skills, None, save_kb, f"{task.value}_{seed}"
        )
        saved["kb"] = str(save_kb)
    if no_tty:
        print(json.dumps({"done": True, "skills": len(skills), **saved}))
    elif saved:
        out.print(", ".join(f"{k} {escape(v)}" for k, v in saved.items()))


def register(app: typer.Typer) -> None:
    """Add the sequence commands to the ``fof`` app."""
    for command in (train_sequence, recognize_sequence, evaluate_sequence):
        app.command(command.__name__.replace("_", "-"))(command)
    app.command("teach")(teach)


__all__ = ["plot_recognition", "register", "sequence_recognizer"]
