"""``fof learn exploration``: an exploration task learned from demonstrations (thesis ch. 6)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from ..cli import EXIT_INVALID, EXIT_MALFORMED, err, learn_app, out
from ..cli import fail as _fail


@learn_app.command("exploration")
def exploration(
    demos: Annotated[
        Path, typer.Option("--demos", "-d", help="Demonstrations (KROCO or sequence HDF5).")
    ],
    out_file: Annotated[
        Path, typer.Option("--out", "-o", help="The learned task (.yaml/.yml or .ttl).")
    ],
    index: Annotated[
        list[int] | None,
        typer.Option("--index", "-i", help="Use only these demonstrations (repeatable)."),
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
        typer.Option("--plots", help="Folder for the plots of Figs. 6.7–6.10 (PNG)."),
    ] = None,
    k_e: Annotated[
        float | None,
        typer.Option("--k-e", help="Half length of every exploration line, m (default: learned)."),
    ] = None,
) -> None:
    """Learn an adaptive exploration task from two or more demonstrations (thesis ch. 6).

    The demonstrations are aligned by DTW to their medoid, segmented into motion (MO),
    haptic exploration (HE), grasp (GC) and release (GO) skills, related in a relation
    tree (Eqs. 6.1–6.4, Algorithm 5), and encoded (exploration lines; GMM/GMR and DMPs).
    Writes the task (explore and learned_motion steps, runnable with `fof run`), the model
    (.npz, named by its SHA-256 in the task) and the relation tree (.dot). Nothing is
    written when the demonstrations do not make a task.

    Examples:

      fof learn exploration --demos staple.h5 --out staple_task.yaml

      fof learn exploration --demos staple.h5 -i 0 -i 1 --out t.ttl --plots figs/
    """
    from ...demo.cli import read_file
    from ...files import OutputPathError, atomic_write_text, check_output
    from ...kb.taskfiles import save_task
    from ...resources import example_workcell

    model_path = model or out_file.with_suffix(".npz")
    dot_path = out_file.with_suffix(".dot")
    try:
        check_output(out_file, suffixes=(".yaml", ".yml", ".ttl"), option="--out")
        check_output(model_path, suffixes=(".npz",), option="--model")
        if plots is not None and not plots.is_dir():
            raise OutputPathError(f"--plots {plots}: no such folder")
    except OutputPathError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    trials = read_file(demos)
    if index:
        missing = [i for i in index if not 0 <= i < len(trials)]
        if missing:
            raise _fail(f"{demos} has demonstrations 0..{len(trials) - 1}, not {missing}", 2)
        trials = [trials[i] for i in index]
    if len(trials) < 2:
        raise _fail(
            f"{demos}: {len(trials)} demonstration(s); learning an exploration needs at "
            "least two (the spread between them is the region to explore, thesis 6.2.1)",
            EXIT_INVALID,
        )
    from .he import HESkillLearner
    from .learner import ExplorationTaskLearner
    from .model import learn_model
    from .steps import task_spec

    with err.status(f"learning from {len(trials)} demonstrations"):
        try:
            learner = ExplorationTaskLearner(exploration=HESkillLearner(k_e=k_e)).fit(trials)
            learned = learn_model(learner)
        except ValueError as exc:
            raise _fail(f"{demos}: {exc}", EXIT_INVALID) from None
    sha = learned.save(model_path)
    cell = str((workcell or example_workcell()).resolve())
    spec = task_spec(learned, model_path, sha, name=out_file.stem.replace(".", "_"), workcell=cell)
    save_task(spec, out_file)
    from ...graph_render import to_dot, to_svg

    nodes, edges = relation_tree(spec)
    atomic_write_text(dot_path, to_dot(nodes, edges, name=f"relation tree of {spec.name}"))
    svg_path = out_file.with_suffix(".svg")
    atomic_write_text(svg_path, to_svg(nodes, edges, title=f"relation tree of {spec.name}"))
    table = Table("skill", "kind", "parent", "moves with", "goal (m)", title="learned skills")
    names = {s.index: s.name for s in learned.skills}
    for s in learned.skills:
        table.add_row(
            s.name,
            s.kind,
            names.get(s.parent, "root"),
            names.get(s.anchor, "—"),
            " ".join(f"{v:.3f}" for v in s.goal),
        )
    out.print(table)
    if plots is not None:
        written = plot_learning(learner, learned, plots)
        out.print(f"plots: {', '.join(str(p) for p in written)}")
    out.print(f"wrote {out_file}, {model_path} (sha256 {sha[:12]}…), {dot_path}, {svg_path}")


def relation_tree(spec: Any) -> tuple[list[Any], list[Any]]:
    """The relation tree of a learned task's steps (Fig. 6.9) as drawing nodes and edges:
    the origin {O}, one node per skill (``HE0`` …), an edge per parent→child relation
    labelled with its translation in cm."""
    from ...graph_render import Edge, Node

    names = [(step.label or step.skill).split(":")[0] for step in spec.steps]
    nodes = [Node("root", "{O}", "start"), *(Node(name) for name in names)]
    edges = []
    for name, step in zip(names, spec.steps, strict=True):
        if step.relation is not None:
            parent = "root" if step.relation.parent is None else names[step.relation.parent]
            shift = " ".join(f"{v * 100:.0f}" for v in step.relation.translation)
            edges.append(Edge(parent, name, f"({shift}) cm"))
    return nodes, edges


def plot_learning(learner: Any, learned: Any, folder: Path) -> list[Path]:
    """Figs. 6.7–6.10: averaged wrench with the segments, relation distances V, the
    positions per skill, and each HE skill's key points and exploration line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    pre = learner.segmenter_.preprocessor_
    colours = {"HE": "#48c9b0", "MO": "#cccccc", "GC": "#f5d76e", "GO": "#7bc96f"}
    written = []
    force = np.linalg.norm(pre.force_mean_, axis=1)
    torque = np.linalg.norm(pre.torque_mean_, axis=1)
    fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
    for ax, values, label in ((axes[0], force, "‖F_m‖ [N]"), (axes[1], torque, "‖T_m‖ [Nm]")):
        ax.plot(values, color="k", lw=1)
        ax.set_ylabel(label)
        for s in learner.skills_:
            ax.axvspan(s.start, s.end, color=colours[s.kind], alpha=0.35)
            ax.text((s.start + s.end) / 2, ax.get_ylim()[1] * 0.9, s.name, ha="center", fontsize=8)
    axes[1].set_xlabel("sample (medoid time axis)")
    fig.suptitle("Averaged wrench and the learned skills (thesis Fig. 6.7)")
    written.append(_save(fig, folder / "fig6_7_segments.png"))
    distances = learner.relations_.distances_
    labels = learner.relations_.labels_
    fig, ax = plt.subplots(figsize=(5, 4.5))
    image = ax.imshow(distances, cmap="viridis")
    ax.set_xticks(range(len(labels)), labels)
    ax.set_yticks(range(len(labels)), labels)
    fig.colorbar(image, ax=ax, label="V [m]")
    ax.set_title("Relation distances V (Eq. 6.3, Fig. 6.8)")
    written.append(_save(fig, folder / "fig6_8_relations.png"))
    (folder / "fig6_9_tree.dot").write_text(learned.tree_dot, encoding="utf-8")
    written.append(folder / "fig6_9_tree.dot")
    for index, he in learner.exploration_.items():
        fig = plt.figure(figsize=(6, 5))
        ax = fig.add_subplot(projection="3d")
        for path in he.paths_:
            ax.plot(*np.asarray(path).T, lw=0.8, color="#888888")
        points = he.key_points_
        ax.scatter(*points.T, color="#d64545", label="key points")
        line = np.array([he.start_point_, he.end_point_])
        ax.plot(*line.T, color="#2f6fde", lw=2, label="exploration line x_sp → x_ep")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.legend(fontsize=8)
        name = learner.skills_[index].name
        ax.set_title(f"{name}: positions and learned exploration (Fig. 6.10)")
        written.append(_save(fig, folder / f"fig6_10_{name}.png"))
    return written


def _save(fig: Any, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


@learn_app.command("box-staple")
def box_staple(
    demo_arrangement: Annotated[
        list[str] | None,
        typer.Option(
            "--demo-arrangement",
            help="Arrangement of a demonstration, boxes per column, e.g. 12 (repeatable; "
            "default: the thesis' demo A 12 and demo B 10).",
        ),
    ] = None,
    arrangement: Annotated[
        list[str] | None,
        typer.Option("--arrangement", "-a", help="Run only on these (default: all 8)."),
    ] = None,
    seeds: Annotated[int, typer.Option(help="Runs per arrangement (seed 0: no noise).")] = 3,
    noise: Annotated[
        float, typer.Option(help="Standard deviation of the boxes' pose noise, m.")
    ] = 0.002,
    demo_seed: Annotated[int, typer.Option(help="Seed of the simulated person.")] = 0,
    teacher: Annotated[
        str, typer.Option(help="Teaching style of the simulated person: default, brisk, careful.")
    ] = "default",
    demos: Annotated[
        Path | None,
        typer.Option("--demos", help="Learn from these demonstrations instead of simulating."),
    ] = None,
    fmt: Annotated[str, typer.Option("--format", "-f", help="table or json")] = "table",
) -> None:
    """The experiment of thesis 6.4: learn the box-staple task, run it on every arrangement.

    The teaching simulator demonstrates the task (touch along the bottom row, touch down
    onto the first staple found, pick its top box, place it at a fixed place); the task
    learned from the demonstrations runs in pybullet on each of the 8 arrangements of
    the 2×2 staple (each column 0, 1 or 2 boxes), `--seeds` times with small pose noise.
    Exit 1 if a run fails.

    Examples:

      fof learn box-staple

      fof learn box-staple --demo-arrangement 12 --demo-arrangement 10 --demo-arrangement 21

      fof learn box-staple --arrangement 01 --seeds 5 --format json
    """
    import json

    from ...demo.teaching.box_staple import ARRANGEMENTS, columns
    from .experiment import run_experiment

    if fmt not in ("table", "json"):
        raise _fail(f"--format must be table or json, got {fmt!r}", EXIT_MALFORMED)
    for a in [*(demo_arrangement or []), *(arrangement or [])]:
        try:
            columns(a)
        except ValueError as exc:
            raise _fail(str(exc), EXIT_MALFORMED) from None
    if seeds < 1:
        raise _fail(f"--seeds must be at least 1, got {seeds}", EXIT_MALFORMED)
    recorded = None
    if demos is not None:
        from ...demo.cli import read_file

        recorded = read_file(demos)
    runs: list[Any] = []
    todo = len(arrangement or ARRANGEMENTS) * seeds
    with err.status("demonstrating and learning") as status:

        def progress(run: Any) -> None:
            runs.append(run)
            status.update(f"ran {len(runs)}/{todo}: {run.arrangement} seed {run.seed}")

        try:
            run_experiment(
                tuple(demo_arrangement or ("12", "10")),
                arrangements=arrangement,
                seeds=tuple(range(seeds)),
                demo_seed=demo_seed,
                noise=noise,
                teacher=teacher,
                demos=recorded,
                progress=progress,
            )
        except ValueError as exc:
            raise _fail(str(exc), EXIT_INVALID) from None
    ok = sum(r.success for r in runs)
    if fmt == "json":
        print(json.dumps({"runs": [r.to_dict() for r in runs], "successes": ok}, indent=2))
    else:
        table = Table("arrangement", "runs", "succeeded", "box", "failures", title="box staple")
        for a in dict.fromkeys(r.arrangement for r in runs):
            mine = [r for r in runs if r.arrangement == a]
            fails = "; ".join(f"seed {r.seed}: {r.reason}" for r in mine if not r.success)
            good = sum(r.success for r in mine)
            table.add_row(a, str(len(mine)), str(good), mine[0].expected_box, escape(fails))
        out.print(table)
        out.print(f"{ok}/{len(runs)} runs succeeded")
    if ok != len(runs):
        raise typer.Exit(EXIT_INVALID)
