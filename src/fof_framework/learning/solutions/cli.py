"""``fof learn solutions``: a conditional task from a batch of demonstrations (thesis 7.2)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from ..cli import EXIT_INVALID, EXIT_MALFORMED, err, learn_app, out
from ..cli import fail as _fail


@learn_app.command("solutions")
def solutions(
    demos: Annotated[
        Path, typer.Option("--demos", "-d", help="The batch (KROCO or sequence HDF5).")
    ],
    k: Annotated[int, typer.Option("--k", "-k", help="S, the number of solutions.")],
    out_file: Annotated[
        Path, typer.Option("--out", "-o", help="The learned task (.ttl/.yaml/.yml).")
    ],
    names: Annotated[
        str | None,
        typer.Option(
            "--names",
            help="Solution names, comma-separated, in the order of each solution's first "
            "demonstration (default solution_0, solution_1, …).",
        ),
    ] = None,
    index: Annotated[
        list[int] | None,
        typer.Option("--index", "-i", help="Use only these demonstrations (repeatable)."),
    ] = None,
    threshold: Annotated[
        float, typer.Option(help="Anomaly threshold ε of the Mahalanobis distance (Eq. 7.2).")
    ] = 6.0,
    consecutive: Annotated[
        int, typer.Option(help="Steps the distance must stay above ε (e; 50 Hz).")
    ] = 30,
    strategy: Annotated[
        str,
        typer.Option(help="Nominal solution: shortest, first_demonstration or user (--nominal)."),
    ] = "shortest",
    nominal: Annotated[
        str | None, typer.Option(help="The solution to start with (strategy user).")
    ] = None,
    model: Annotated[
        Path | None,
        typer.Option("--model", help="Where the model goes (default: OUT with suffix .npz)."),
    ] = None,
    workcell: Annotated[
        Path | None,
        typer.Option("--workcell", "-w", help="Workcell of the task (default: the example)."),
    ] = None,
    plots: Annotated[
        Path | None,
        typer.Option("--plots", help="Folder for plots of the solutions (PNG)."),
    ] = None,
    estimator: Annotated[
        str,
        typer.Option(
            help="How each solution is learned: aligned (per-step mean and spread of the "
            "aligned demonstrations) or gmr (thesis 7.2.3: time-based GMM and GMR, which "
            "rounds off the corners of a motion; docs/learning.md)."
        ),
    ] = "aligned",
) -> None:
    """Learn a conditional task from a batch of unlabelled demonstrations (thesis 7.2).

    The demonstrations are z-normalised and clustered by DTW and single-linkage
    clustering into S solutions (7.2.2); each solution is learned as a time-based GMM
    and GMR over the full 15-D state (7.2.3). The task is one `learned_solutions` step:
    it runs the nominal solution, monitors the Mahalanobis distance and switches to
    the closest state of another solution on an anomaly (Algorithm 7; `fof run`).
    Writes the task and the model (.npz, named by its SHA-256 in the task); a TTL task
    also describes the solution pool in RDF. Nothing is written when the batch does not
    make S solutions.

    Examples:

      fof learn solutions --demos cartons.h5 --k 2 --names full,empty --out sort.ttl

      fof learn solutions --demos pegs.h5 --k 1 --threshold 6 --out insert.yaml --plots figs/
    """
    from ...demo.cli import read_file
    from ...files import OutputPathError, check_output
    from ...resources import example_workcell
    from .model import learn_solutions, save_learned_task

    model_path = model or out_file.with_suffix(".npz")
    try:
        check_output(out_file, suffixes=(".yaml", ".yml", ".ttl"), option="--out")
        check_output(model_path, suffixes=(".npz",), option="--model")
        if plots is not None and not plots.is_dir():
            raise OutputPathError(f"--plots {plots}: no such folder")
    except OutputPathError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    if estimator not in ("aligned", "gmr"):
        raise _fail(f"--estimator must be aligned or gmr, got {estimator!r}", EXIT_MALFORMED)
    labels = None if names is None else [n.strip() for n in names.split(",")]
    if labels is not None and (len(labels) != k or not all(labels)):
        raise _fail(f"--names must give {k} non-empty names, got {names!r}", EXIT_MALFORMED)
    trials = read_file(demos)
    if index:
        missing = [i for i in index if not 0 <= i < len(trials)]
        if missing:
            raise _fail(f"{demos} has demonstrations 0..{len(trials) - 1}, not {missing}", 2)
        trials = [trials[i] for i in index]
    rates = {float(t.sample_rate) for t in trials}
    if len(rates) != 1:
        raise _fail(f"{demos}: the demonstrations have different sample rates {rates}", 1)
    with err.status(f"clustering {len(trials)} demonstrations into {k} solutions"):
        try:
            learned = learn_solutions(
                [t.data for t in trials],
                k,
                names=labels,
                threshold=threshold,
                consecutive=consecutive,
                strategy="user" if nominal else strategy,
                nominal=nominal,
                sample_rate=rates.pop(),
                estimator=estimator,
            )
        except ValueError as exc:
            raise _fail(f"{demos}: {exc}", EXIT_INVALID) from None
    cell = str((workcell or example_workcell()).resolve())
    pool = save_learned_task(
        learned, out_file, model_path, name=out_file.stem.replace(".", "_"), workcell=cell
    )
    table = Table("solution", "demonstrations", "samples", "duration (s)", title="solutions")
    for record in pool.solutions:
        mark = " (nominal)" if record.name == learned.nominal_solution else ""
        table.add_row(
            record.name + mark,
            ", ".join(str(i) for i in record.demonstrations),
            str(record.samples),
            f"{record.duration:.1f}",
        )
    out.print(table)
    if plots is not None:
        from .plots import plot_solutions

        written = plot_solutions(learned, [t.data for t in trials], plots)
        out.print(f"plots: {', '.join(str(p) for p in written)}")
    out.print(f"wrote {out_file}, {model_path} (sha256 {pool.sha256[:12]}…)")


@learn_app.command("solutions-experiment")
def solutions_experiment(
    experiment: Annotated[str, typer.Argument(help="monitoring, weight or alternatives.")],
    runs: Annotated[int, typer.Option(help="Runs (cycling through the cases).")] = 20,
    seed: Annotated[int, typer.Option(help="Seed of the simulated person and worlds.")] = 0,
    teacher: Annotated[
        str, typer.Option(help="Teaching style of the simulated person: default, brisk, careful.")
    ] = "default",
    threshold: Annotated[
        list[float] | None,
        typer.Option(help="ε instead of the experiment's (repeatable: a sweep)."),
    ] = None,
    consecutive: Annotated[
        list[int] | None,
        typer.Option(help="e instead of 30 (repeatable: a sweep over every ε × e)."),
    ] = None,
    plots: Annotated[
        Path | None,
        typer.Option("--plots", help="Folder for a plot per run (Figs. 7.7–7.15, PNG)."),
    ] = None,
    estimator: Annotated[
        str, typer.Option(help="aligned or gmr (see `fof learn solutions --help`).")
    ] = "aligned",
    fmt: Annotated[str, typer.Option("--format", "-f", help="table or json")] = "table",
) -> None:
    """The experiments of thesis 7.2.5: learn a conditional task, run it on random worlds.

    monitoring: pick a peg and insert it (4 demonstrations, S = 1); nominal runs,
    runs with an obstacle in the hole (must stop at the anomaly) and the same without
    monitoring (pushes on). weight: full and empty cartons (3 + 3 demonstrations,
    S = 2); each must end in its box. alternatives: empty box, full box, profile
    (9 demonstrations, S = 3, nominal empty_box). Every run draws positions (± 3 mm)
    and masses (± 10 %). Exit 1 if a run is not correct.

    Examples:

      fof learn solutions-experiment weight --runs 20 --plots figs/

      fof learn solutions-experiment monitoring --threshold 4 --threshold 6 --consecutive 15
    """
    import json

    from .experiment import EXPERIMENTS, run_experiment

    if experiment not in EXPERIMENTS:
        raise _fail(f"unknown experiment {experiment!r}: use {', '.join(EXPERIMENTS)}", 2)
    if fmt not in ("table", "json"):
        raise _fail(f"--format must be table or json, got {fmt!r}", EXIT_MALFORMED)
    if runs < 1:
        raise _fail(f"--runs must be at least 1, got {runs}", EXIT_MALFORMED)
    if estimator not in ("aligned", "gmr"):
        raise _fail(f"--estimator must be aligned or gmr, got {estimator!r}", EXIT_MALFORMED)
    if plots is not None and not plots.is_dir():
        raise _fail(f"--plots {plots}: no such folder", EXIT_MALFORMED)
    epsilons: list[float | None] = [*threshold] if threshold else [None]
    steps: list[int | None] = [*consecutive] if consecutive else [None]
    settings = [(t, e) for t in epsilons for e in steps]
    done: list[Any] = []
    with err.status(f"demonstrating and learning {experiment}") as status:

        def progress(run: Any) -> None:
            done.append(run)
            status.update(f"ran {len(done)}/{runs * len(settings)}: {run.case} seed {run.seed}")

        try:
            results = run_experiment(
                experiment,
                runs=runs,
                seed=seed,
                teacher=teacher,
                settings=settings,
                plots=plots,
                progress=progress,
                estimator=estimator,
            )
        except ValueError as exc:
            raise _fail(str(exc), EXIT_INVALID) from None
    if fmt == "json":
        print(json.dumps({"runs": [r.to_dict() for r in results]}, indent=2))
    else:
        table = Table(
            "ε", "e", "case", "runs", "correct", "anomaly detected", "solutions", title=experiment
        )
        for key in dict.fromkeys((r.threshold, r.consecutive, r.case) for r in results):
            mine = [r for r in results if (r.threshold, r.consecutive, r.case) == key]
            paths = sorted({" → ".join(r.solutions) for r in mine})
            table.add_row(
                f"{key[0]:g}",
                str(key[1]),
                key[2],
                str(len(mine)),
                str(sum(r.correct for r in mine)),
                str(sum(bool(r.anomalies) for r in mine)),
                escape("; ".join(paths)),
            )
        out.print(table)
        wrong = [r for r in results if not r.correct]
        for r in wrong[:10]:
            out.print(
                escape(f"not correct: {r.case} seed {r.seed}: {r.status}, {r.outcome}, {r.reason}")
            )
        out.print(f"{len(results) - len(wrong)}/{len(results)} runs correct")
    if any(not r.correct for r in results):
        raise typer.Exit(EXIT_INVALID)
