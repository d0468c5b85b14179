"""``fof train | evaluate | cv | recognize | retrain | features``: skill recognition from the
command line (thesis 4.2, 4.3).

Every command reads demonstration files through :func:`fof_framework.demo.cli.read_file`
(i.e. :func:`~fof_framework.demo.io.read_demonstrations`) with the same ``--gripper`` and
``--wrench-sign`` options and defaults as ``fof demo``, so a demonstration is the same
samples whether it is trained on, evaluated or recognized.

Import-light: ``fof --help`` imports this module, so scikit-learn, scipy, h5py, joblib and
matplotlib are imported inside the commands that need them.
"""

from __future__ import annotations

import json
import os
import time
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape

from ..constants import KROCO_WRENCH_SIGN, UNSURE_MARGIN
from ..demo.cli import Gripper, GripperOption, WrenchSignOption, output, read_file
from ..vocabulary import RDF_FORMATS

MODEL_SUFFIXES = (".joblib",)
"""Suffix of the model files ``fof train`` and ``fof retrain`` write."""

if TYPE_CHECKING:
    from ..demo.model import Demonstration
    from .classifier import SkillClassifier
    from .pipeline import ContactDataset, RecognizedSegment

out = Console(soft_wrap=True, highlight=False)
err = Console(stderr=True, soft_wrap=True, highlight=False)


class FeatureColumns(StrEnum):
    """Which features a cross-validation uses."""

    all = "all"
    table4_1 = "table4.1"


class Format(StrEnum):
    text = "text"
    json = "json"


DataOption = Annotated[
    Path, typer.Option("--data", help="Demonstration file (KROCO, sequence or CSV).")
]


def _fail(message: str) -> typer.Exit:
    err.print(f"[red]error:[/] {escape(message)}")
    return typer.Exit(2)


ModelOption = Annotated[
    Path | None,
    typer.Option(
        "--model",
        help="Model file (fof train); default: the shipped default model. A model file is a "
        "pickle: only files this user trained (or trusted with --trust-model) are loaded.",
    ),
]
UnsureMarginOption = Annotated[
    float,
    typer.Option(
        "--unsure-margin",
        min=0.0,
        max=1.0,
        help="The reject option: 'unsure: A or B' when the second skill's probability is "
        "within this of the first's (0 never, 1 always); evaluate reports how it did "
        "(models with probabilities).",
    ),
]
TrustOption = Annotated[
    bool,
    typer.Option(
        "--trust-model",
        help="Trust the --model file although it was not trained here (loading it runs "
        "code stored in it); it is added to the trust store.",
    ),
]


def _classifier(model: Path | None, trust: bool = False) -> SkillClassifier:
    from .defaults import default_classifier
    from .model_file import ModelFormatError, load_model

    if model is None:
        try:
            return default_classifier()
        except ValueError as error:
            raise _fail(str(error)) from None
    try:
        return load_model(model, trust=trust)
    except (OSError, ModelFormatError) as error:
        raise _fail(str(error)) from None


def _calibratable(*label_sets: Any) -> bool:
    """Platt scaling needs two samples of every class (its internal cross-validation);
    a model trained on fewer has decision scores only, and says so when it recognizes."""
    import numpy as np

    labels = np.concatenate([np.asarray(y, dtype=object).reshape(-1) for y in label_sets])
    _, counts = np.unique(labels.astype(str), return_counts=True)
    return bool(len(counts) and counts.min() >= 2)


def _dataset(
    path: Path, gripper: Gripper, wrench_sign: int
) -> tuple[list[Demonstration], ContactDataset]:
    """The file's demonstrations and the features of their main contacts (thesis 4.3.2).

    Demonstrations that are unreadable on their own or have no usable contact segment are
    skipped, reported on stderr and listed in the dataset's ``problems``.
    """
    from .pipeline import contact_dataset

    unreadable: list[tuple[str, str]] = []
    demos = read_file(path, gripper, wrench_sign, errors=unreadable)
    data = contact_dataset(demos)
    for _, name, message in data.problems:
        err.print(f"[yellow]skipped[/] {escape(name)}: {escape(message)}")
    data.total += len(unreadable)
    data.problems += [(-1, entry, f"unreadable: {message}") for entry, message in unreadable]
    if len(data.y) == 0:
        raise _fail(f"{path}: no demonstration with a usable contact segment")
    return demos, data


def train(
    data: DataOption,
    model: Annotated[Path, typer.Option("--out", help="Model file to write.")] = Path(
        "model.joblib"
    ),
    grid: Annotated[
        bool, typer.Option("--grid-search", help="Choose C and γ by 5-fold grid search.")
    ] = False,
    gripper: GripperOption = Gripper.kroco,
    wrench_sign: WrenchSignOption = KROCO_WRENCH_SIGN,
) -> None:
    """Train the skill classifier (RBF SVM, C = 100, thesis 4.2.4) on labelled demonstrations.

    Example:

      fof train --data kroco_sim.h5 --out model.joblib
    """
    from sklearn.base import clone

    from .classifier import SkillClassifier
    from .evaluation import grid_search
    from .model_file import save_model

    output(model, MODEL_SUFFIXES)
    _, dataset = _dataset(data, gripper, wrench_sign)
    began = time.perf_counter()
    if grid:
        clf, summary = grid_search(dataset.X, dataset.y)
        out.print(summary.to_text())
        if _calibratable(dataset.y):
            # The chosen C and γ, refitted with Platt scaling for recognize's reject option.
            clf = clone(clf).set_params(probability=True).fit(dataset.X, dataset.y)
    else:
        clf = SkillClassifier(probability=_calibratable(dataset.y)).fit(dataset.X, dataset.y)
    seconds = time.perf_counter() - began
    save_model(clf, model, dataset_name=str(data))
    out.print(
        f"trained on {len(dataset.y)} segments in {seconds:.3f} s; wrote {escape(str(model))}"
    )


def evaluate(
    data: DataOption,
    model: ModelOption = None,
    trust_model: TrustOption = False,
    confusion: Annotated[
        Path | None, typer.Option("--confusion", help="Write the confusion matrix as PNG.")
    ] = None,
    unsure_margin: UnsureMarginOption = UNSURE_MARGIN,
    by: Annotated[
        str | None,
        typer.Option(
            "--by",
            help="Also report the accuracy per tool, environment or attribute (e.g. family).",
        ),
    ] = None,
    fmt: Annotated[Format, typer.Option("--format", help="Report format.")] = Format.text,
    gripper: GripperOption = Gripper.kroco,
    wrench_sign: WrenchSignOption = KROCO_WRENCH_SIGN,
) -> None:
    """Evaluate a model on demonstrations it was not trained on.

    Each demonstration is segmented, its main contact segment classified; reports
    accuracy, per-class precision/recall, the confusion matrix, the share of
    demonstrations without a contact segment, and the per-segment time of features +
    prediction. The JSON report also lists every demonstration's prediction. For a model
    with probabilities it also says how the reject option would have done: how many
    segments `fof recognize` would ask about at --unsure-margin (and at 0.1, 0.2, 0.3),
    the accuracy on the rest, and the share of the errors among those asked about.

    Examples:

      fof evaluate --model model.joblib --data heldout.h5 --confusion confusion.png

      fof evaluate --data heldout.h5 --by family
    """
    import numpy as np

    from .evaluation import ClassificationReport, reject_option
    from .features import contact_features

    clf = _classifier(model, trust_model)
    if confusion is not None:
        output(confusion, (".png",), "--confusion")
    demos, dataset = _dataset(data, gripper, wrench_sign)
    began = time.perf_counter()
    for row, seg in zip(dataset.index, dataset.segments, strict=True):
        demo = demos[row]
        # Times what recognizing a new segment costs (features + prediction, thesis
        # 4.3.2); the dataset's features were computed before the clock started.
        clf.predict(contact_features(demo.data[seg.slice], sample_rate=demo.sample_rate)[None])
    per_segment = (time.perf_counter() - began) / max(len(dataset.y), 1)
    foreign = sorted({str(label) for label in dataset.y} - {str(c) for c in clf.classes_})
    if foreign:
        raise _fail(
            f"{data}: label(s) {', '.join(foreign)} are not skills the model knows "
            f"({', '.join(map(str, clf.classes_))}); evaluate needs demonstrations of its "
            "classes (check the file's labels, or train a model on these)"
        )
    predicted = clf.predict(dataset.X)
    report = ClassificationReport.from_predictions(dataset.y, predicted, labels=clf.classes_)
    margins = sorted({0.1, 0.2, 0.3, float(unsure_margin)})
    reject = (
        reject_option(clf.predict_proba(dataset.X), dataset.y, predicted, margins)
        if getattr(clf, "probability", False)
        else []
    )
    per_group: dict[str, dict[str, float | int]] = {}
    if by is not None:
        groups = dataset.group_values(by)
        if not any(groups):
            raise _fail(f"{data}: no demonstration has {by!r} to break the accuracy down by")
        for group in sorted(set(groups.tolist())):
            rows = groups == group
            per_group[group or "(none)"] = {
                "n": int(rows.sum()),
                "accuracy": float(np.mean(predicted[rows] == dataset.y[rows])),
            }
    info = getattr(clf, "model_info_", {}) or {}
    summary = {
        "demonstrations": dataset.total,
        "segments": len(dataset.y),
        "no_contact_share": dataset.no_contact_share,
        "skipped": [{"index": i, "name": n, "reason": m} for i, n, m in dataset.problems],
        "prediction_seconds_per_segment": per_segment,
        "training_seconds": (info.get("metadata") or clf.training_info_).get("fit_seconds"),
        **report.to_dict(),
        "reject_option": reject,
        **({"by": by, "group_accuracy": per_group} if by is not None else {}),
        "predictions": [
            {
                "name": demos[row].name,
                "segment": [seg.start, seg.end],
                "true": str(label),
                "predicted": str(guess),
            }
            for row, seg, label, guess in zip(
                dataset.index, dataset.segments, dataset.y, predicted, strict=True
            )
        ],
    }
    if fmt is Format.json:
        out.print(json.dumps(summary, indent=2, default=float))
    else:
        out.print(report.to_text())
        out.print(
            f"segments {len(dataset.y)} of {dataset.total} demonstrations; "
            f"no contact in {100 * dataset.no_contact_share:.1f} %; "
            f"features + prediction {1000 * per_segment:.3f} ms per segment; "
            f"training took {summary['training_seconds'] or float('nan'):.3f} s"
        )
        if per_group:
            worst = min(per_group, key=lambda g: (per_group[g]["accuracy"], g))
            for group, row in per_group.items():
                out.print(f"  {by} {group:<32} {row['n']:>4}  {row['accuracy']:.3f}")
            out.print(f"  worst {by}: {worst} ({per_group[worst]['accuracy']:.3f})")
        for row in reject:
            sure, caught = row["sure_accuracy"], row["errors_caught"]
            out.print(
                f"unsure at margin {row['margin']:.2f}: asks about "
                f"{100 * (row['unsure_share'] or 0.0):.1f} % of the segments; "
                + ("none left" if sure is None else f"{sure:.3f} accurate on the rest")
                + "; "
                + ("no errors" if caught is None else f"{100 * caught:.0f} % of the errors asked")
            )
    if confusion is not None:
        name = model.name if model is not None else "default model"
        report.plot_confusion(confusion, title=f"{name} on {data.name}")
        # With --format json stdout holds the JSON document and nothing else.
        (err if fmt is Format.json else out).print(f"wrote {escape(str(confusion))}")


def cv(
    data: DataOption,
    folds: Annotated[int, typer.Option("--folds", min=2, help="Number of folds.")] = 5,
    group_by: Annotated[
        str | None,
        typer.Option(
            "--group-by",
            help=(
                "Leave one group out instead of k folds: tool, environment, or a "
                "demonstration attribute such as family (one way of doing a skill) or "
                "teacher (the teaching style)."
            ),
        ),
    ] = None,
    corrections: Annotated[
        str | None,
        typer.Option(
            "--corrections",
            help=(
                "With an attribute --group-by: also measure each held-out family after "
                "K of its demonstrations were corrected by the person, e.g. 1,3,5."
            ),
        ),
    ] = None,
    repeats: Annotated[
        int, typer.Option("--repeats", min=1, help="Random draws per correction count.")
    ] = 5,
    features: Annotated[
        FeatureColumns,
        typer.Option(
            "--features",
            help=(
                "all: Table 4.1 and the contact-frame features (what the models use); "
                "table4.1: the thesis' 30 alone (an ablation)."
            ),
        ),
    ] = FeatureColumns.all,
    fmt: Annotated[Format, typer.Option("--format", help="Report format.")] = Format.text,
    gripper: GripperOption = Gripper.kroco,
    wrench_sign: WrenchSignOption = KROCO_WRENCH_SIGN,
) -> None:
    """Cross-validate the classifier (thesis 4.3.2: 5-fold) or leave one group out.

    With --group-by tool or environment every group is held out in turn (thesis 4.3.3).
    With an attribute (family, teacher, …) demonstrations without it always train, and
    a family that is the only one of its skill is skipped; the table ends with the
    worst family.

    Examples:

      fof cv --data kroco_sim.h5

      fof cv --data kroco_sim.h5 --group-by tool

      fof cv --data kroco_sim.h5 --group-by family --corrections 1,3,5

      fof cv --data kroco_sim.h5 --group-by family --features table4.1
    """
    import numpy as np

    from .evaluation import cross_validate, hold_out_families
    from .features import TABLE_4_1

    counts = _correction_counts(corrections)
    if counts and group_by in (None, "tool", "environment"):
        raise _fail("--corrections needs --group-by with an attribute such as family")
    _, dataset = _dataset(data, gripper, wrench_sign)
    matrix = dataset.X if features is FeatureColumns.all else dataset.X[:, TABLE_4_1]
    if group_by not in (None, "tool", "environment"):
        try:
            groups = dataset.group_values(group_by)
        except ValueError as error:
            raise _fail(f"{data}: {error}") from None
        if not any(groups):
            keys = sorted({k for a in dataset.attributes for k in a})
            raise _fail(
                f"{data}: no demonstration has the attribute {group_by!r} "
                f"(it has: tool, environment, {', '.join(keys) or 'no attributes'})"
            )
        try:
            held = hold_out_families(matrix, dataset.y, groups, corrections=counts, repeats=repeats)
        except ValueError as error:
            raise _fail(f"{data}: {error}") from None
        if fmt is Format.json:
            out.print(json.dumps({"group_by": group_by, **held.to_dict()}, indent=2))
            return
        out.print(held.to_text())
        return
    logo = None if group_by is None else dataset.group_values(group_by)
    try:
        result = cross_validate(matrix, dataset.y, folds=folds, groups=logo)
    except ValueError as error:
        raise _fail(f"{data}: {error}") from None
    pooled = float(np.mean(result.predictions == dataset.y))
    if fmt is Format.json:
        out.print(
            json.dumps({**result.to_dict(), "pooled_accuracy": pooled}, indent=2, default=float)
        )
        return
    out.print(result.report.to_text())
    if result.group_accuracy:
        for group, accuracy in sorted(result.group_accuracy.items()):
            out.print(f"  held out {group_by or ''} {group!s:>16}: {accuracy:.3f}")
    for note in result.notes:
        out.print(f"note: {escape(note)}")
    out.print(
        f"accuracy {pooled:.3f} pooled, {result.accuracy_mean:.3f} ± {result.accuracy_std:.3f} "
        f"over {len(result.fold_accuracies)} folds ({len(dataset.y)} segments)"
    )


def _correction_counts(text: str | None) -> tuple[int, ...]:
    """``"1,3,5"`` → (1, 3, 5); a clear error for anything but positive integers."""
    if text is None:
        return ()
    try:
        counts = tuple(int(part) for part in text.split(",") if part.strip())
    except ValueError:
        counts = ()
    if not counts or any(k < 1 for k in counts):
        raise _fail(f"--corrections expects positive integers separated by commas, got {text!r}")
    return counts


def _default_memory() -> Path:
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "fof_framework" / "memory.json"


def recognize(
    file: Annotated[Path, typer.Argument(help="Demonstration file (KROCO, sequence or CSV).")],
    model: ModelOption = None,
    trust_model: TrustOption = False,
    index: Annotated[int, typer.Option("--index", "-i", help="Demonstration index.")] = 0,
    accept: Annotated[
        bool, typer.Option("--accept", help="Accept the top skill of every segment (memory).")
    ] = False,
    correct: Annotated[
        list[str] | None,
        typer.Option(
            "--correct",
            help="Correct a segment's skill: LABEL (segment 0) or K=LABEL; repeatable.",
        ),
    ] = None,
    memory: Annotated[
        Path | None,
        typer.Option("--memory", help="Long-term memory file (default: the user's data dir)."),
    ] = None,
    kb_file: Annotated[
        Path | None, typer.Option("--kb", help="Knowledge base to record the results in.")
    ] = None,
    save_kb: Annotated[
        Path | None, typer.Option("--save-kb", help="Where to write the KB (Turtle).")
    ] = None,
    unsure_margin: UnsureMarginOption = UNSURE_MARGIN,
    gripper: GripperOption = Gripper.kroco,
    wrench_sign: WrenchSignOption = KROCO_WRENCH_SIGN,
) -> None:
    """Segment one demonstration and rank the skills of each contact segment (Fig. 4.17).

    Each segment shows the suggested skill with its probability (Platt scaling) and the
    best decision scores; when two skills are about as probable it says "unsure: A or B"
    and asks for --correct instead of suggesting. With --accept or --correct the
    segments' feature vectors and final labels go into the long-term memory (thesis
    4.2.5; `fof retrain` uses it); --accept takes the sure segments only. With
    --kb/--save-kb the demonstration, its segments and their ranked scores are recorded
    in the KB.

    Examples:

      fof recognize demo.h5 --index 3

      fof recognize demo.h5 --correct press_and_slide --memory mem.json

      fof recognize demo.h5 --accept --kb workcell.ttl --save-kb out.ttl
    """
    from ..demo.io import KROCO_LABELS
    from .memory import LongTermMemory, MemoryFormatError, Provenance
    from .pipeline import SkillRecognizer

    if kb_file is not None and save_kb is None:
        raise _fail("--kb needs --save-kb OUT.ttl (the input KB is never overwritten)")
    if save_kb is not None:
        output(save_kb, tuple(RDF_FORMATS), "--save-kb")
        if kb_file is not None and save_kb.resolve() == kb_file.resolve():
            raise _fail(
                f"--save-kb {save_kb} is the --kb input; the input KB is never overwritten, "
                "give another file"
            )
    if memory is not None:
        output(memory, (".json",), "--memory")
    corrections = _corrections(correct or [], KROCO_LABELS)
    if accept and corrections:
        raise _fail("use either --accept or --correct")
    clf = _classifier(model, trust_model)
    (demo,) = read_file(file, gripper, wrench_sign, index=index)
    results = SkillRecognizer(clf).recognize(demo)
    if not results:
        out.print("no contact segment (‖f‖ ≤ 5 N and ‖τ‖ ≤ 2 Nm throughout)")
        raise typer.Exit(1)
    bad = [k for k in corrections if k >= len(results)]
    if bad:
        raise _fail(f"--correct names segment {bad[0]}, but there are {len(results)} segments")
    finals: list[str | None] = []
    for k, r in enumerate(results):
        s = r.segment
        ranked = ", ".join(f"{skill} {score:+.2f}" for skill, score in r.ranking[:4])
        probability = dict(r.probabilities or ())
        candidates = r.candidates(unsure_margin)
        unsure = len(candidates) > 1
        final = corrections.get(k, r.skill if accept and not unsure else None)
        finals.append(final)
        verdict = "accepted" if final == r.skill else "corrected"
        note = "" if final is None else escape(f"  [{verdict}: {final}]")
        if unsure and k not in corrections:
            note += escape(f"  [choose: --correct {k}=SKILL]")
        if unsure:
            options = " or ".join(f"{c} (p {probability[c]:.2f})" for c in candidates)
            suggestion = f"[bold yellow]unsure: {escape(options)}[/]"
        elif probability:
            suggestion = f"[bold]{r.skill}[/] (p {probability[r.skill]:.2f})"
        else:
            suggestion = f"[bold]{r.skill}[/]"
        out.print(
            f"segment {k}: samples {s.start}–{s.end} ({s.duration(demo.sample_rate):.2f} s) → "
            f"{suggestion}   ({ranked}, …){note}"
        )
    pairs = len(clf.classes_) - 1
    calibrated = any(r.probabilities for r in results)
    out.print(
        f"[dim]scores: one-vs-one contests won out of {pairs} (thesis 4.2.4's SVM), plus a "
        "confidence within ±1/3"
        + (
            f"; p: Platt-scaled probability; unsure when the next skill is within "
            f"{unsure_margin:g} of the first"
            if calibrated
            else "; this model has no probabilities (train it again with fof train)"
        )
        + "[/]"
    )
    if accept or corrections:
        path = memory or _default_memory()
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            mem = LongTermMemory(path)
            for r, final in zip(results, finals, strict=True):
                if final is None:
                    continue
                where = Provenance(
                    source=str(file),
                    demo_index=index,
                    segment_start=r.segment.start,
                    segment_end=r.segment.end,
                )
                mem.add(r.z, r.skill, final, provenance=where)
        except (MemoryFormatError, ValueError) as error:
            raise _fail(str(error)) from None
        except OSError as error:
            raise _fail(f"--memory {path}: {error.strerror or error}") from None
        out.print(f"memory {escape(str(path))}: {len(mem)} samples")
    if save_kb is not None:
        _record_in_kb(file, index, demo, results, finals, kb_file, save_kb)


def _corrections(values: list[str], vocabulary: tuple[str, ...]) -> dict[int, str]:
    out_: dict[int, str] = {}
    for value in values:
        k, _, label = value.rpartition("=")
        segment = int(k) if k.isdigit() else 0
        if k and not k.isdigit():
            raise _fail(f"--correct {value!r}: expected LABEL or K=LABEL")
        if label not in vocabulary:
            raise _fail(
                f"--correct {value!r}: unknown skill {label!r}; one of {', '.join(vocabulary)}"
            )
        out_[segment] = label
    return out_


def _record_in_kb(
    file: Path,
    index: int,
    demo: Demonstration,
    results: list[RecognizedSegment],
    finals: list[str | None],
    kb_file: Path | None,
    save_kb: Path,
) -> None:
    from ..kb import KnowledgeBase
    from ..kb.errors import KBError
    from .results import record_recognition

    kb = KnowledgeBase()
    try:
        if kb_file is not None:
            kb.load(kb_file)
        iri = record_recognition(kb, demo, results, data_file=file, index=index, accepted=finals)
        kb.save(save_kb)
    except (KBError, ValueError, OSError) as error:
        raise _fail(str(error)) from None
    name = kb.qname(kb.iri(iri))
    out.print(f"recorded {len(results)} segment(s) of {name} in {escape(str(save_kb))}")


def retrain(
    memory: Annotated[Path, typer.Option("--memory", help="Long-term memory file.")],
    out_path: Annotated[Path, typer.Option("--out", help="Model file to write.")] = Path(
        "model.joblib"
    ),
    data: Annotated[
        Path | None,
        typer.Option("--data", help="Base demonstration file (default: the shipped feature set)."),
    ] = None,
    gripper: GripperOption = Gripper.kroco,
    wrench_sign: WrenchSignOption = KROCO_WRENCH_SIGN,
) -> None:
    """Retrain on the base data plus the long-term memory (thesis 4.2.5).

    Example:

      fof retrain --memory ~/.local/share/fof_framework/memory.json --out model.joblib
    """
    from .defaults import load_features
    from .memory import LongTermMemory, MemoryFormatError
    from .memory import retrain as refit
    from .model_file import save_model

    output(out_path, MODEL_SUFFIXES)
    from ..files import input_problem

    problem = input_problem(memory)
    if problem is not None:
        nothing = " (nothing to retrain on)" if problem in ("no such file", "is empty") else ""
        raise _fail(f"--memory {memory}: {problem}{nothing}")
    if data is None:
        base = load_features()
        x, y = base.X, base.y
    else:
        _, dataset = _dataset(data, gripper, wrench_sign)
        x, y = dataset.X, dataset.y
    try:
        mem = LongTermMemory(memory)
    except MemoryFormatError as error:
        raise _fail(str(error)) from None
    clf = refit(x, y, mem, probability=_calibratable(y, mem.y))
    save_model(clf, out_path, dataset_name=str(data or "default features") + f" + {memory}")
    out.print(
        f"retrained on {len(y)} base + {len(mem)} memory samples; wrote {escape(str(out_path))}"
    )


def features(
    data: DataOption,
    out_path: Annotated[
        Path | None, typer.Option("--out", help="Write the feature set (.npz).")
    ] = None,
    rank: Annotated[
        bool, typer.Option("--rank", help="Mutual-information ranking and k-best ablation.")
    ] = False,
    plots: Annotated[
        Path | None, typer.Option("--plots", help="Directory for ranking.png and ablation.png.")
    ] = None,
    gripper: GripperOption = Gripper.kroco,
    wrench_sign: WrenchSignOption = KROCO_WRENCH_SIGN,
) -> None:
    """Compute the 33 contact features (Table 4.1 and the contact frame) of a demonstration
    file; rank them by mutual information and run the k-best ablation (thesis Figs. 4.15,
    4.16).

    Examples:

      fof features --data kroco_sim.h5 --rank --plots figures/

      fof features --data kroco_sim.h5 --out features.npz
    """
    from .analysis import k_best_ablation, mutual_information_ranking, plot_ablation, plot_ranking

    if out_path is not None:
        output(out_path, (".npz",))
    if plots is not None:
        # --plots names a folder: an existing one is written into, a new one is made
        # in a folder that exists
        output(plots / "ranking.png" if plots.is_dir() else plots, (), "--plots")
    from .defaults import save_features

    _, dataset = _dataset(data, gripper, wrench_sign)
    out.print(f"{len(dataset.y)} segments × {dataset.X.shape[1]} features")
    if out_path is not None:
        save_features(
            out_path,
            dataset.X,
            dataset.y,
            dataset.tools,
            dataset.environments,
            source=f"{data.name}: {len(dataset.y)} segments of {dataset.total} demonstrations",
            families=dataset.group_values("family"),
            provenance=_provenance(data, dataset),
        )
        out.print(f"wrote {escape(str(out_path))}")
    if rank or plots is not None:
        try:
            ranking = mutual_information_ranking(dataset.X, dataset.y)
            ablation = k_best_ablation(dataset.X, dataset.y, ranking)
        except ValueError as error:
            raise _fail(f"{data}: {error}") from None
        for position, (fid, name, score) in enumerate(ranking, 1):
            out.print(f"{position:2d}. ID {fid:2d} {name:<34} {score:.3f}")
        for k, mean, std in ablation:
            out.print(f"k = {k:2d}: accuracy {mean:.3f} ± {std:.3f}")
        if plots is not None:
            plots.mkdir(exist_ok=True)
            plot_ranking(ranking, plots / "ranking.png")
            plot_ablation(ablation, plots / "ablation.png")
            out.print(f"wrote {escape(str(plots / 'ranking.png'))}, ablation.png")


def _provenance(path: Path, dataset: ContactDataset) -> dict[str, Any]:
    """What a stored feature set was made from: the file, and what its demonstrations
    say about themselves (source, teaching styles, physics rate, seeds, families)."""
    import hashlib
    from collections import Counter
    from datetime import UTC, datetime

    from .. import __version__

    def counts(key: str) -> dict[str, int]:
        return dict(sorted(Counter(str(a[key]) for a in dataset.attributes if key in a).items()))

    return {
        "data": path.name,
        "data_sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
        "demonstrations": dataset.total,
        "segments": len(dataset.y),
        "fof_framework": __version__,
        "created": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "teacher": counts("teacher"),
        "physics_rate": counts("physics_rate"),
        "seed": counts("seed"),
        "families": len(set(dataset.group_values("family")) - {""}),
    }


def register(app: typer.Typer) -> None:
    """Add the recognition commands to the ``fof`` app."""
    from .sequence.cli import register as register_sequence

    for command in (train, evaluate, cv, recognize, retrain, features):
        app.command(command.__name__)(command)
    register_sequence(app)


__all__ = ["register"]
