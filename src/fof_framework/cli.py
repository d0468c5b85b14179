"""The ``fof`` command line.

Exit codes: 0 success; 1 the input is well-formed but invalid (SHACL violations, unknown
entities, frames that do not resolve, task steps that do not fit); 2 unreadable or
malformed input (bad TTL/YAML/SPARQL syntax, missing files) or bad usage.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import sys
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table
from rich.tree import Tree

from . import __version__
from .kb.errors import KBError, KBParseError, KBQueryError
from .plugins import PluginError
from .resources import example_workcell, shipped_dir
from .vocabulary import RDF_FORMATS

if TYPE_CHECKING:
    from .kb import KnowledgeBase
    from .skill import SkillRegistry

# Heavy libraries (rdflib, pyshacl, pinocchio, pybullet, scikit-learn, matplotlib) are
# imported inside the commands that need them: `fof --help` and `fof validate` stay fast
# (docs/benchmarks.md, "Command-line start-up").

EXIT_INVALID = 1
EXIT_MALFORMED = 2


app = typer.Typer(
    name="fof",
    help=(
        "fof_framework: intuitive robot programming with force-based skills.\n\n"
        "Examples:\n\n"
        "  fof example                                   # the shipped workcell at a glance\n\n"
        "  fof validate ontology/workcells/variable_workstation.ttl\n\n"
        "  fof pose vw:housing_1 --kb ontology/workcells/variable_workstation.ttl\n\n"
        "  fof task convert tasks/pick_and_place_housing.yaml /tmp/task.ttl\n\n"
        "  fof dataset build --per-class 50 --out kroco_sim.h5  # teaching simulator\n\n"
        "  fof recognize kroco_sim.h5 --index 3                 # skill recognition"
    ),
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode="rich",
)
task_app = typer.Typer(help="Show, convert and edit task files (YAML ↔ TTL).", no_args_is_help=True)
app.add_typer(task_app, name="task")
from .editor.cli import register as _register_editor  # noqa: E402

_register_editor(task_app)  # fof task new|add|add-demo|options|check|edit
from .demo.cli import dataset_app, demo_app  # noqa: E402

app.add_typer(demo_app, name="demo")
app.add_typer(dataset_app, name="dataset")
from .kb.sequence_cli import sequence_app  # noqa: E402

app.add_typer(sequence_app, name="sequence")

out = Console(soft_wrap=True, highlight=False)
err = Console(stderr=True, soft_wrap=True, highlight=False)

KbOption = Annotated[
    list[Path] | None,
    typer.Option(
        "--kb",
        "-k",
        help="RDF file to load (repeatable). Default: the shipped example workcell.",
    ),
]


@contextlib.contextmanager
def _status_after_delay(text: str) -> Iterator[Callable[[str], None]]:
    """A spinner on stderr that appears only once the work has taken
    :data:`~fof_framework.constants.PROGRESS_DELAY` seconds; yields a function that
    changes its text (what is being done now)."""
    from .constants import PROGRESS_DELAY

    status = err.status(escape(text))
    timer = threading.Timer(PROGRESS_DELAY, status.start)
    timer.daemon = True
    timer.start()
    try:
        yield lambda now: status.update(escape(now))
    finally:
        timer.cancel()
        if timer.is_alive():
            timer.join()
        status.stop()


def _fail(message: str, code: int) -> typer.Exit:
    err.print(f"[bold red]error:[/] {escape(message)}")
    return typer.Exit(code)


def _open_kb(files: list[Path] | None) -> KnowledgeBase:
    from .kb import KnowledgeBase
    from .kb.taskfiles import is_yaml
    from .tasks import TaskFileError

    paths = files or [example_workcell()]
    rdf_paths = [path for path in paths if not is_yaml(path)]
    try:
        kb = KnowledgeBase()
        for path in rdf_paths:
            kb.load(path)
        # A task file (YAML, or RDF naming fof:workcellFile) brings its own workcell
        # unless the command line also names a world.
        worlds_given = any(kb.task_workcells(path) is None for path in rdf_paths)
        if not worlds_given:
            from .kb.taskfiles import workspace_reference

            for path in rdf_paths:
                for written in kb.task_workcells(path) or []:
                    workcell = workspace_reference(written, path, "workcell")
                    _load_workcell_once(kb, workcell, path)
        for path in paths:
            if is_yaml(path):
                _load_task_into(kb, path, with_workcell=not worlds_given)
    except KBParseError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    except TaskFileError as exc:
        raise _fail(str(exc), EXIT_MALFORMED if exc.malformed else EXIT_INVALID) from None
    except PluginError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    return kb


def _load_task_into(kb: KnowledgeBase, path: Path, *, with_workcell: bool) -> None:
    """Add a task file's task; with ``with_workcell`` also the workcell it names (once)."""
    from .kb.taskfiles import load_task, resolve_workcell
    from .tasks import TaskFileError

    spec = load_task(path, kb.skill_registry)
    workcell = resolve_workcell(spec, path) if with_workcell else None
    if workcell is not None:
        _load_workcell_once(kb, workcell, path)
    try:
        kb.add_task(spec, check_world=False)
    except KBError as exc:
        raise TaskFileError(str(path), str(exc)) from None


def _load_workcell_once(kb: KnowledgeBase, workcell: Path, task_path: Path) -> None:
    """Load the workcell a task file names, unless it is loaded already."""
    from .tasks import TaskFileError

    if str(workcell) in {str(Path(source).resolve()) for source in kb.sources}:
        return
    if not workcell.is_file():
        raise TaskFileError(
            str(task_path), f"workcell file not found (looked at {workcell})", malformed=True
        )
    kb.load(workcell)


def _iri(kb: KnowledgeBase, text: str) -> Any:
    try:
        return kb.iri(text)
    except KBError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None


# ---------------------------------------------------------------------------- validate


@app.command()
def validate(
    files: Annotated[list[Path], typer.Argument(help="RDF files and/or YAML task files.")],
    reason: Annotated[
        bool, typer.Option("--reason", help="Also check OWL consistency with HermiT (needs Java).")
    ] = False,
    fmt: Annotated[str, typer.Option("--format", "-f", help="text or json")] = "text",
) -> None:
    """Validate files (merged into one KB with the ontology) against the SHACL shapes.

    Exit 0 when they conform, 1 with one line per violation otherwise, 2 when a file
    cannot be read or parsed.

    Examples:

      fof validate ontology/workcells/variable_workstation.ttl

      fof validate workcell.ttl tasks/pick_and_place_housing.yaml --format json
    """
    if fmt not in ("text", "json"):
        raise _fail(f"--format must be text or json, got {fmt!r}", EXIT_MALFORMED)
    names = ", ".join(str(f) for f in files)
    with _status_after_delay(f"reading {names}") as show:
        kb = _open_kb(files)
        report = kb.validate(progress=show)
    consistency: tuple[bool, str] | None = None
    if reason:
        from .workspace import WorkspaceError

        try:
            consistency = kb.check_consistency()
        except (KBError, WorkspaceError) as exc:
            raise _fail(str(exc), EXIT_MALFORMED) from None
    ok = report.conforms and (consistency is None or consistency[0])
    if fmt == "json":
        payload: dict[str, Any] = {
            "conforms": report.conforms,
            "violations": [
                {
                    "focus_node": v.focus_node,
                    "path": v.path,
                    "constraint": v.constraint,
                    "shape": v.shape,
                    "message": v.message,
                    "severity": v.severity,
                    "value": v.value,
                }
                for v in report.violations
            ],
        }
        if consistency is not None:
            payload["owl_consistent"], payload["owl_message"] = consistency
        out.print_json(json.dumps(payload))
    else:
        if report.conforms:
            out.print(f"[green]conforms[/]: {escape(names)} ({len(kb)} triples)")
        else:
            out.print(f"[red]{len(report.violations)} violation(s)[/] in {escape(names)}:")
            for line in report.lines():
                out.print(f"  {escape(line)}")
        if consistency is not None:
            colour = "green" if consistency[0] else "red"
            out.print(f"[{colour}]OWL[/]: {escape(consistency[1])}")
    raise typer.Exit(0 if ok else EXIT_INVALID)


# ---------------------------------------------------------------------------- query


@app.command()
def query(
    sparql: Annotated[
        str, typer.Argument(help="SPARQL SELECT/ASK text, '@file.rq', or '-' for stdin.")
    ],
    kb_files: KbOption = None,
    fmt: Annotated[str, typer.Option("--format", "-f", help="table, csv or json")] = "table",
) -> None:
    """Run a SPARQL query over the ontology, skill library and the given files.

    The ontology's prefixes (fof:, vw:, rdfs:, ...) are declared for you. JSON output
    follows the SPARQL 1.1 Query Results JSON format.

    Examples:

      fof query "SELECT ?a WHERE { ?a fof:idealizedByDesign vw:HousingDesign }"

      fof query @free_places.rq --kb my_cell.ttl --format csv
    """
    if fmt not in ("table", "csv", "json"):
        raise _fail(f"--format must be table, csv or json, got {fmt!r}", EXIT_MALFORMED)
    source = "the query"
    if sparql == "-":
        sparql, source = sys.stdin.read(), "standard input"
    elif sparql.startswith("@"):
        from .files import InputFileError, read_text

        source = sparql[1:]
        try:
            sparql = read_text(source, what="SPARQL file")
        except InputFileError as exc:
            raise _fail(str(exc), EXIT_MALFORMED) from None
    if not sparql.strip():
        raise _fail(f"{source}: empty; expected a SPARQL SELECT or ASK", EXIT_MALFORMED)
    kb = _open_kb(kb_files)
    try:
        result = kb.query(sparql)
    except KBQueryError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    if fmt == "json":
        out.print_json(json.dumps(result.to_json()))
        return
    if result.boolean is not None:
        out.print("true" if result.boolean else "false")
        return
    if fmt == "csv":
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(result.variables)
        writer.writerows(result.text_rows())
        sys.stdout.write(buffer.getvalue())
    else:
        table = Table(*result.variables, show_lines=False)
        for row in result.text_rows(kb.qname):
            table.add_row(*(escape(cell) for cell in row))
        out.print(table)
        out.print(f"{len(result)} row(s)")


# ---------------------------------------------------------------------------- pose


@app.command()
def pose(
    entity: Annotated[str, typer.Argument(help="IRI or prefixed name, e.g. vw:housing_1.")],
    kb_files: KbOption = None,
    relative_to: Annotated[
        str | None, typer.Option("--relative-to", "-r", help="Express the pose in this frame.")
    ] = None,
    fmt: Annotated[str, typer.Option("--format", "-f", help="text or json")] = "text",
) -> None:
    """Pose of an entity in the world (or relative to another frame).

    JSON output is {"position": \\[x, y, z], "quaternion": \\[x, y, z, w]}.

    Examples:

      fof pose vw:housing_1

      fof pose vw:housing_1 --relative-to vw:robot --format json
    """
    if fmt not in ("text", "json"):
        raise _fail(f"--format must be text or json, got {fmt!r}", EXIT_MALFORMED)
    kb = _open_kb(kb_files)
    target = _iri(kb, entity)
    try:
        result = (
            kb.relative_pose(target, _iri(kb, relative_to))
            if relative_to
            else kb.world_pose(target)
        )
    except KBError as exc:
        raise _fail(str(exc), EXIT_INVALID) from None
    if fmt == "json":
        out.print_json(json.dumps(result.to_dict()))
    else:
        frame = relative_to or "fof:world"
        p = " ".join(f"{v: .6f}" for v in result.position)
        q = " ".join(f"{v: .6f}" for v in result.quaternion)
        out.print(f"{escape(kb.qname(target))} in {escape(frame)}")
        out.print(f"  position   [m]      {p}")
        out.print(f"  quaternion [xyzw]   {q}")


# ---------------------------------------------------------------------------- frames


def _frame_tree(kb: KnowledgeBase) -> Tree:
    root = kb.frame_tree()

    def label(node: Any) -> str:
        kind = f" [dim]({escape(kb.qname(node.kind))})[/]" if node.kind is not None else ""
        if node.local is None:
            return f"[bold]{escape(kb.qname(node.iri))}[/]{kind}"
        world = kb.world_pose(node.iri).position
        xyz = ", ".join(f"{v:.3f}" for v in world)
        return f"{escape(kb.qname(node.iri))}{kind} [cyan]@ ({xyz})[/]"

    def add(tree: Tree, node: Any) -> None:
        for child in node.children:
            add(tree.add(label(child)), child)

    tree = Tree(label(root) + "  [dim](world positions in m)[/]")
    add(tree, root)
    return tree


@app.command()
def frames(kb_files: KbOption = None) -> None:
    """Print the frame tree (spatialParent hierarchy) with world positions.

    Example:

      fof frames --kb ontology/workcells/variable_workstation.ttl
    """
    kb = _open_kb(kb_files)
    try:
        out.print(_frame_tree(kb))
    except KBError as exc:
        raise _fail(str(exc), EXIT_INVALID) from None


# ---------------------------------------------------------------------------- skills


def _registry(skill_dirs: list[Path] | None) -> SkillRegistry:
    from .skill import SkillRegistry

    try:
        return SkillRegistry.discover(skill_dirs or [])
    except PluginError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None


def _with_unit(text: str, unit: str) -> str:
    return f"{text} [{unit}]" if unit else text


def _skills_table(registry: SkillRegistry) -> Table:
    table = Table(
        "skill", "label", "parameters (type, default)", "outputs", "θ=f(X)", title="Skill library"
    )
    for declaration in registry:
        params = "\n".join(
            _with_unit(f"{p.name}: {p.type}", p.unit)
            + ("" if p.required else f" = {p.default}" if p.default is not None else " (optional)")
            for p in declaration.parameters
        )
        outputs = "\n".join(_with_unit(f"{o.name}: {o.type}", o.unit) for o in declaration.outputs)
        learnable = "yes" if registry.skill_class(declaration.name).parameterizable() else "—"
        table.add_row(
            declaration.name, declaration.label, escape(params), escape(outputs), learnable
        )
    return table


def _check_skills(registry: SkillRegistry, primitive_dirs: list[Path], only: str | None) -> None:
    from .conformance import check_library
    from .kb import KnowledgeBase
    from .primitive import PrimitiveRegistry

    try:
        primitives = PrimitiveRegistry.discover(primitive_dirs)
    except PluginError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None

    def example_kb() -> KnowledgeBase:
        kb = KnowledgeBase(skills=registry)
        kb.load(example_workcell())
        return kb

    table = Table("skill", "conforms", "effects checked", "notes", title="Skill contract")
    with err.status("checking the skill library on the example workcell …") as status:

        def progress(report: Any) -> None:
            status.update(f"checked {report.name} …")

        try:
            reports, primitive_problems = check_library(
                registry,
                example_kb,
                primitives=primitives,
                on_report=progress,
                only=None if only is None else [only],
            )
        except PluginError as exc:
            raise _fail(str(exc), EXIT_MALFORMED) from None
        except KeyError as exc:
            raise _fail(exc.args[0], EXIT_INVALID) from None
    failed = False
    for report in reports:
        failed |= not report.ok
        notes = report.problems or report.notes
        table.add_row(
            report.name,
            "yes" if report.ok else "[red]no[/]",
            "yes" if report.effects_checked else "—",
            escape("\n".join(notes)),
        )
    out.print(table)
    for name, problems in sorted(primitive_problems.items()):
        failed |= bool(problems)
        verdict = "conforms" if not problems else escape("; ".join(problems))
        out.print(f"primitive {name}: {verdict}")
    raise typer.Exit(EXIT_INVALID if failed else 0)


@app.command()
def skills(
    name: Annotated[str | None, typer.Argument(help="Show one skill in detail.")] = None,
    skill_dir: Annotated[
        list[Path] | None,
        typer.Option("--skill-dir", help="Extra skill library directory (repeatable)."),
    ] = None,
    primitive_dir: Annotated[
        list[Path] | None,
        typer.Option(
            "--primitive-dir", help="Extra primitive library directory for --check (repeatable)."
        ),
    ] = None,
    check: Annotated[
        bool,
        typer.Option(
            "--check",
            help="Run every skill and primitive through its contract on the example "
            "workcell (expand, tick on a kinematic robot, effects); exit 1 on a violation.",
        ),
    ] = False,
    fmt: Annotated[
        str,
        typer.Option("--format", "-f", help="table, or ttl: the skill classes generated in the KB"),
    ] = "table",
) -> None:
    """List the skill library (shipped skills/, $FOF_SKILL_PATH, --skill-dir, entry points).

    Skill types the ontology declares that no skill implements are listed after the table.

    Examples:

      fof skills

      fof skills pick

      fof skills --check --skill-dir my_skills/ --primitive-dir my_primitives/

      fof skills tap --check --skill-dir my_skills/          # one skill

      fof skills --format ttl > skill_library.ttl
    """
    from .kb import KnowledgeBase

    registry = _registry(skill_dir)
    if fmt not in ("table", "ttl"):
        raise _fail(f"--format must be table or ttl, got {fmt!r}", EXIT_MALFORMED)
    if check:
        _check_skills(registry, primitive_dir or [], name)
    if fmt == "ttl":
        sys.stdout.write(KnowledgeBase(skills=registry).skill_library_text())
        return
    if name is None:
        out.print(_skills_table(registry))
        unimplemented = KnowledgeBase(skills=registry).unimplemented_skill_types()
        if unimplemented:
            out.print(
                "declared in the ontology, not implemented: "
                + ", ".join(unimplemented)
                + " (steps of these types cannot be added to a task)"
            )
        return
    try:
        declaration = registry.get(name)
    except KeyError as exc:
        raise _fail(exc.args[0], EXIT_INVALID) from None
    out.print(f"[bold]{declaration.name}[/] — {escape(declaration.label)} ({declaration.kb_class})")
    out.print(escape(declaration.comment))
    out.print(f"defined in {escape(registry.origin(name))}")
    table = Table("parameter", "type", "unit", "required", "default", "description")
    for p in declaration.parameters:
        table.add_row(
            p.name,
            p.type,
            p.unit,
            "yes" if p.required else "no",
            "" if p.default is None else str(p.default),
            escape(p.comment),
        )
    out.print(table)
    for o in declaration.outputs:
        out.print(escape(f"output {_with_unit(f'{o.name}: {o.type}', o.unit)} — {o.label}"))
    learnable = registry.skill_class(name).parameterizable()
    out.print(
        "parameterization from a demonstration (θ = f(X), thesis 8.1.1): "
        + ("declared" if learnable else "not declared; give the parameters explicitly")
    )


# ---------------------------------------------------------------------------- tasks


def _load_task_or_exit(path: Path) -> Any:
    from .kb.taskfiles import load_task
    from .tasks import TaskFileError

    try:
        return load_task(path)
    except TaskFileError as exc:
        raise _fail(str(exc), EXIT_MALFORMED if exc.malformed else EXIT_INVALID) from None
    except PluginError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None


@task_app.command("show")
def task_show(
    file: Annotated[Path, typer.Argument(help="Task file (.yaml/.yml or RDF).")],
) -> None:
    """Show a task's steps and check them against the skill library and its workcell.

    Example:

      fof task show tasks/pick_and_place_housing.yaml
    """
    from .kb.taskfiles import check_task
    from .tasks import Ref, TaskFileError, compact_iri, default_prefixes

    spec = _load_task_or_exit(file)
    try:
        check_task(spec, file)
    except TaskFileError as exc:
        raise _fail(str(exc), EXIT_MALFORMED if exc.malformed else EXIT_INVALID) from None
    except KBParseError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    out.print(
        f"[bold]task {escape(spec.name)}[/]" + (f" — {escape(spec.label)}" if spec.label else "")
    )
    if spec.comment:
        out.print(escape(spec.comment))
    out.print(f"workcell: {escape(spec.workcell or '(none)')}")
    prefixes = {**default_prefixes(), **spec.prefixes}
    table = Table("#", "skill", "label", "parameters")
    for i, step in enumerate(spec.steps):
        params = "\n".join(
            f"{k} = {compact_iri(v, prefixes) if isinstance(v, Ref) else v}"
            for k, v in sorted(step.params.items())
        )
        table.add_row(str(i), step.skill, escape(step.label or ""), escape(params))
    out.print(table)


@task_app.command("convert")
def task_convert(
    source: Annotated[Path, typer.Argument(help="Input task file (.yaml/.yml or .ttl/...).")],
    target: Annotated[Path, typer.Argument(help="Output file; its extension picks the form.")],
) -> None:
    """Convert a task between YAML and TTL (by extension); the output is written atomically.

    Relative workcell paths are rewritten so they still point at the same file.

    Examples:

      fof task convert tasks/pick_and_place_housing.yaml /tmp/pick.ttl

      fof task convert /tmp/pick.ttl /tmp/pick.yaml
    """
    from .files import OutputPathError, check_output
    from .kb.taskfiles import YAML_SUFFIXES, rebase_workcell, save_task

    try:
        check_output(target, suffixes=(*YAML_SUFFIXES, *RDF_FORMATS), option="OUT")
    except OutputPathError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    spec = _load_task_or_exit(source)
    spec = rebase_workcell(spec, source, target)
    try:
        save_task(spec, target)
    except (OSError, KBError) as exc:
        raise _fail(f"cannot write {target}: {exc}", EXIT_INVALID) from None
    out.print(f"wrote {escape(str(target))} ({len(spec.steps)} steps)")


# ---------------------------------------------------------------------------- run


@app.command()
def run(
    task: Annotated[Path, typer.Argument(help="Task file (.yaml/.yml or RDF).")],
    kb_files: Annotated[
        list[Path] | None, typer.Option("--kb", "-k", help="Extra RDF file to load (repeatable).")
    ] = None,
    workcell: Annotated[
        Path | None,
        typer.Option(
            "--workcell",
            "-w",
            help="World to run in instead of the task's workcell, e.g. a KB saved by --save-kb.",
        ),
    ] = None,
    gui: Annotated[bool, typer.Option("--gui", help="Show the pybullet GUI.")] = False,
    report: Annotated[
        Path | None, typer.Option("--report", help="Write the execution trace as JSON.")
    ] = None,
    save_kb: Annotated[
        Path | None, typer.Option("--save-kb", help="Save the resulting world (validated) as TTL.")
    ] = None,
    record: Annotated[
        Path | None,
        typer.Option(
            "--record", help="Write the 15-D robot state at 50 Hz as a sequence file (.h5)."
        ),
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Planner seed.")] = 0,
) -> None:
    """Run a task in the pybullet simulation (headless unless --gui).

    Exit 0 only when every skill succeeded.

    Examples:

      fof run tasks/pick_and_place.yaml

      fof run tasks/pick_and_place.yaml --report run.json --save-kb after.ttl

      fof run tasks/pick_and_place.yaml --record run.h5

      fof run tasks/pick_and_place.yaml --workcell after.ttl   (continue in a saved world)
    """
    from .execution.session import open_session
    from .files import OutputPathError, atomic_write_text, check_output, file_state
    from .tasks import TaskFileError

    def show(step: Any) -> None:
        colour = "green" if step.outcome == "success" else "red"
        line = f"[{colour}]{step.outcome:7}[/] step {step.index} {step.skill}"
        if step.label:
            line += f" — {escape(step.label)}"
        line += f"  [dim]({step.end_time - step.start_time:.1f} s)[/]"
        if step.reason:
            line += f"\n          {escape(step.reason)}"
        # The spinner (stderr) and the step lines (stdout) share a terminal: take the
        # spinner down while a line is written, or the line lands on the spinner's.
        if spinning:
            spinner.stop()
        out.print(line)
        if spinning:
            spinner.start()

    spinner = err.status(f"running {escape(str(task))}")
    spinning = False

    # Every output is checked before the robot moves: a bad path found after the run
    # would lose the run.
    try:
        if report is not None:
            check_output(report, suffixes=(".json",), option="--report")
        if save_kb is not None:
            check_output(save_kb, suffixes=tuple(RDF_FORMATS), option="--save-kb")
        if record is not None:
            check_output(record, suffixes=(".h5", ".hdf5"), option="--record")
    except OutputPathError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    if gui:
        from .sim.world import display_problem

        problem = display_problem()
        if problem is not None:
            raise _fail(f"--gui needs a display: {problem}", EXIT_MALFORMED)
    # Two runs saving to one file: the second to finish refuses instead of silently
    # replacing what the first wrote.
    save_kb_state = None if save_kb is None else file_state(save_kb)
    try:
        session = open_session(
            task,
            kb_files=kb_files or [],
            workcell=workcell,
            gui=gui,
            seed=seed,
            on_step=show,
        )
    except KBParseError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    except TaskFileError as exc:
        raise _fail(str(exc), EXIT_MALFORMED if exc.malformed else EXIT_INVALID) from None
    except KBError as exc:
        raise _fail(str(exc), EXIT_INVALID) from None
    with session:
        with spinner:
            spinning = True
            result = session.run()
            spinning = False
        robot_time = result.end_time - result.start_time
        summary = (
            f"{result.outcome}: {len(result.steps)} skill(s), {robot_time:.1f} s robot time "
            f"in {result.wall_time:.1f} s ({result.real_time_factor:.0f}× real time)"
        )
        out.print(("[green]" if result.success else "[red]") + escape(summary) + "[/]")
        # The report and the recording describe a failed run as well as a good one; the
        # KB of a half-run task is not written (its world is not one the task leads to).
        failed_writes: list[str] = []

        def write(option: str, path: Path, action: Any) -> None:
            try:
                action()
            except OSError as exc:
                failed_writes.append(f"{option} {path}: {exc.strerror or exc}")

        if report is not None:
            text = json.dumps(result.to_dict(), indent=2)
            write("--report", report, lambda: atomic_write_text(report, text))
        executor = session.executor
        if record is not None and len(executor.samples) < 2:
            # A run that failed before the robot moved has nothing to record.
            err.print(
                f"[yellow]not written[/]: --record {escape(str(record))} "
                f"({len(executor.samples)} samples recorded; the run stopped before moving)"
            )
        elif record is not None:
            from .execution.recording import write_sequence_file

            write(
                "--record",
                record,
                lambda: write_sequence_file(
                    record,
                    executor.samples,
                    executor.sample_labels,
                    result.task,
                    executor.sample_steps,
                ),
            )
        if save_kb is not None and not result.success:
            err.print(f"[yellow]not written[/]: --save-kb {escape(str(save_kb))} (the run failed)")
        elif save_kb is not None:
            validation = session.kb.validate()
            if not validation.conforms:
                for line in validation.lines():
                    err.print(f"  {escape(line)}")
                raise _fail(
                    f"the resulting world violates the shapes; {save_kb} not written", EXIT_INVALID
                )
            write(
                "--save-kb",
                save_kb,
                lambda: session.kb.save(save_kb, unchanged_since=save_kb_state),
            )
        for message in failed_writes:
            err.print(f"[bold red]error:[/] not written: {escape(message)}")
    if failed_writes:
        raise typer.Exit(EXIT_MALFORMED)
    raise typer.Exit(0 if result.success else EXIT_INVALID)


# ---------------------------------------------------------------------------- example


@app.command()
def scenario(
    name: Annotated[
        str,
        typer.Argument(help="touch_pick (thesis 8.2.1), pick_insert (8.2.2) or stamping."),
    ],
    pattern: Annotated[
        list[str] | None,
        typer.Option(
            "--pattern",
            "-p",
            help="touch_pick: fill pattern to run, e.g. 10110 (repeatable; default: all 31).",
        ),
    ] = None,
    pose: Annotated[
        list[str] | None,
        typer.Option(
            "--pose",
            help="pick_insert: fixture pose, stamping: paper pose X,Y,TURN (m, m, degrees) "
            "to run at, or 'demonstrated' (repeatable; default: demonstrated + new poses).",
        ),
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the simulated demonstration.")] = 0,
    from_end: Annotated[
        bool,
        typer.Option("--from-end", help="touch_pick: demonstrate from the row's far end."),
    ] = False,
    demo: Annotated[
        Path | None,
        typer.Option("--demo", help="Use this demonstration (HDF5/CSV) instead of simulating."),
    ] = None,
    index: Annotated[int, typer.Option(help="Demonstration index in --demo.")] = 0,
    depth: Annotated[
        float,
        typer.Option(
            help="pick_insert with --demo: where the demonstrated motor ended above the "
            "bore bottom, m."
        ),
    ] = 0.0,
    save_demo: Annotated[
        Path | None,
        typer.Option("--save-demo", help="Write the simulated demonstration (KROCO HDF5)."),
    ] = None,
    save_task: Annotated[
        Path | None, typer.Option("--save-task", help="Write the task built (YAML or TTL).")
    ] = None,
    fmt: Annotated[str, typer.Option("--format", "-f", help="table or json")] = "table",
) -> None:
    """Run an experiment of thesis 8.2 headless: demonstrate, parameterize, run, report.

    touch_pick: equip_device and pick by hand, one touch demonstrated on the housing
    storage (teaching simulator, or --demo), recognized and parameterized; run on every
    fill pattern of the storage while the KB believes it full.

    pick_insert: equip_device and pick of a motor by hand, one insertion into the target
    housing demonstrated, recognized and parameterized; run with the fixture where it
    was demonstrated and at new poses.

    stamping: one whole stamping task demonstrated, recognized as a skill sequence and
    parameterized, equip_device and a move added by hand; run with the paper where it
    was demonstrated and at new poses. Exit 1 if a run fails.

    Example:

      fof scenario touch_pick

      fof scenario touch_pick --from-end --pattern 01011 --pattern 00001

      fof scenario pick_insert --pose demonstrated --pose 0.1,-0.12,0 --format json

      fof scenario stamping --seed 5 --save-task stamping.yaml

      fof scenario touch_pick --save-demo touch.h5 --save-task touch_pick.yaml
    """
    from . import scenarios
    from .skill import ParameterizationError

    if name not in scenarios.SCENARIOS:
        raise _fail(
            f"unknown scenario {name!r}; expected one of {', '.join(scenarios.SCENARIOS)}",
            EXIT_MALFORMED,
        )
    if fmt not in ("table", "json"):
        raise _fail(f"--format must be table or json, got {fmt!r}", EXIT_MALFORMED)
    touching = name == "touch_pick"
    try:
        patterns = [scenarios.check_pattern(p) for p in pattern or scenarios.fill_patterns()]
        poses = [_fixture_pose(p) for p in pose] if pose else None
    except (scenarios.ScenarioError, ValueError) as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    source = str(demo) if demo is not None else f"teaching simulator, seed {seed}"
    with _status_after_delay("demonstrating and parameterizing …"):
        if demo is not None:
            from .demo.io import read_demonstrations
            from .demo.model import DemonstrationError

            try:
                (demonstration,) = read_demonstrations(demo, index=index)
            except DemonstrationError as exc:
                raise _fail(str(exc), EXIT_MALFORMED) from None
            demonstrated_depth = depth
        elif touching:
            demonstration = scenarios.touch_demonstration(seed, from_end=from_end)
        elif name == "stamping":
            demonstration = scenarios.stamping_demonstration(seed)
        else:
            demonstration, demonstrated_depth = scenarios.insert_demonstration(seed)
        try:
            if touching:
                task = scenarios.touch_pick_task(demonstration, source=source)
            elif name == "stamping":
                task = scenarios.stamping_task(demonstration, source=source)
            else:
                task = scenarios.pick_insert_task(demonstration, source=source)
        except ParameterizationError as exc:
            raise _fail(str(exc), EXIT_INVALID) from None
    if save_demo is not None and demo is None:
        from .demo.io import write_kroco

        if name == "stamping":
            from .demo.io import write_sequence

            write_sequence(save_demo, [demonstration])
        else:
            write_kroco(save_demo, [demonstration])
    if save_task is not None:
        from .kb.taskfiles import save_task as write_task

        write_task(task, save_task)
    from rich.progress import Progress

    new = scenarios.NEW_PAPER_POSES if name == "stamping" else scenarios.NEW_FIXTURE_POSES
    runs = len(patterns) if touching else len(poses or [None, *new])
    result: Any
    with Progress(console=err, transient=True, disable=fmt == "json") as bar:
        job = bar.add_task(f"running {name}", total=runs)

        def advance(_: object) -> None:
            bar.advance(job)

        if touching:
            result = scenarios.run_touch_pick(task, patterns, seed=seed, progress=advance)
        elif name == "stamping":
            result = scenarios.run_stamping(task, poses, seed=seed, progress=advance)
        else:
            result = scenarios.run_pick_insert(
                task, demonstrated_depth, poses, seed=seed, progress=advance
            )
    if fmt == "json":
        out.print_json(data=result.to_dict())
    else:
        _print_scenario(task, source, result, name)
    if result.successes < len(result.results):
        raise typer.Exit(EXIT_INVALID)


def _fixture_pose(text: str) -> tuple[float, float, float] | None:
    """``demonstrated`` or ``X,Y,TURN`` of ``--pose``."""
    if text == "demonstrated":
        return None
    parts = text.split(",")
    try:
        x, y, turn = (float(v) for v in parts)
    except ValueError:
        raise ValueError(
            f"--pose {text!r}: expected X,Y,TURN (m, m, degrees, e.g. 0.1,-0.12,30) or "
            "'demonstrated'"
        ) from None
    return x, y, turn


def _print_scenario(task: Any, source: str, result: Any, name: str) -> None:
    from .tasks import Ref, compact_iri, default_prefixes

    def short(value: object) -> str:
        if isinstance(value, Ref):
            return compact_iri(value, default_prefixes())
        text = str(value)
        return text if len(text) <= 40 else f"{text[:37]}… ({text.count(';') + 1} samples)"

    for learnt in (s for s in task.steps if s.origin is not None):
        out.print(
            f"{learnt.skill} parameterized from {escape(source)}: "
            + ", ".join(f"{k}={escape(short(v))}" for k, v in sorted(learnt.params.items()))
        )
    if name == "touch_pick":
        table = Table("pattern", "expected", "touched", "picked", "result")
        for r in result.results:
            table.add_row(r.pattern, r.expected, r.touched or "—", r.picked or "—", _ok(r))
    elif name == "stamping":
        table = Table("paper pose", "off the spot", "force (demonstrated)", "result")
        for r in result.results:
            table.add_row(
                r.pose,
                "—" if r.spot_error is None else f"{r.spot_error * 1e3:.1f} mm",
                "—" if r.force is None else f"{r.force:.1f} N ({r.demonstrated_force:.1f})",
                _ok(r),
            )
    else:
        table = Table("fixture pose", "release depth", "final depth", "off axis", "result")

        def mm(value: float | None, demonstrated: float | None = None) -> str:
            if value is None:
                return "—"
            shown = f"{value * 1e3:.1f} mm"
            return shown if demonstrated is None else f"{shown} ({demonstrated * 1e3:.1f})"

        for r in result.results:
            table.add_row(
                r.pose,
                mm(r.release_depth, r.demonstrated_release),
                mm(r.final_depth, r.demonstrated_depth),
                mm(r.radial),
                _ok(r),
            )
    out.print(table)
    out.print(f"{result.successes}/{len(result.results)} runs succeeded")


def _ok(result: Any) -> str:
    return "[green]✔[/]" if result.success else f"[red]✘[/] {escape(result.reason)}"


@app.command()
def example(
    workcell: Annotated[
        Path | None, typer.Option("--workcell", "-w", help="Workcell TTL (default: shipped).")
    ] = None,
    run_task: Annotated[
        bool, typer.Option("--run/--no-run", help="Also run the shipped pick_and_place task.")
    ] = True,
) -> None:
    """The main job on the example workcell: validate it, print its frame tree and skills,
    and run the shipped pick-and-place task in the simulation.

    Example:

      fof example

      fof example --no-run
    """
    path = workcell or example_workcell()
    kb = _open_kb([path])
    report = kb.validate()
    if report.conforms:
        out.print(
            f"[green]✔ {escape(str(path))} conforms to the SHACL shapes[/] ({len(kb)} triples)"
        )
    else:
        out.print(f"[red]✘ {escape(str(path))}: {len(report.violations)} violation(s)[/]")
        for line in report.lines():
            out.print(f"  {escape(line)}")
    out.print(_frame_tree(kb))
    out.print(_skills_table(kb.skill_registry))
    if not report.conforms:
        raise typer.Exit(EXIT_INVALID)
    if run_task and workcell is not None:
        # The shipped task names entities of the shipped workcell (vw:housing_storage …).
        out.print(
            "\n[yellow]not run[/]: the shipped task tasks/pick_and_place.yaml is written for "
            "the shipped workcell; run a task of yours on this one with "
            f"[bold]fof run TASK --workcell {escape(str(workcell))}[/]"
        )
    elif run_task:
        task = _shown_task_path(shipped_dir("tasks") / "pick_and_place.yaml")
        out.print(f"\n[bold]fof run {escape(str(task))}[/]")
        run(task, kb_files=None, gui=False, report=None, save_kb=None, record=None, seed=0)


def _shown_task_path(shipped: Path) -> Path:
    """The copy of a shipped task a person can open: ``tasks/<name>`` of the checkout
    they work in when it is the same file, else the installed one."""
    local = Path("tasks") / shipped.name
    try:
        if local.resolve() == shipped.resolve() or local.read_bytes() == shipped.read_bytes():
            return local
    except OSError:
        pass
    return shipped


def _version(value: bool) -> None:
    if value:
        out.print(f"fof_framework {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Show the version.")
    ] = False,
    allow_path: Annotated[
        list[Path] | None,
        typer.Option(
            "--allow-path",
            metavar="DIR",
            help="Let paths written inside files (workcell:, fof:meshFile, JSON-LD contexts, "
            "HDF5 links) reach this folder too (repeatable; default: the referring file's "
            "folder, the working directory, the installed resources).",
        ),
    ] = None,
    allow_network: Annotated[
        bool,
        typer.Option(
            "--allow-network",
            help="Let SPARQL SERVICE/FROM, remote JSON-LD contexts and owl:imports use the "
            "network (default: offline).",
        ),
    ] = False,
) -> None:
    """fof_framework command line."""
    from .workspace import AccessPolicy, current_policy, set_policy

    set_policy(None)  # each invocation starts from the environment's policy
    if allow_path or allow_network:
        base = current_policy()
        roots = tuple(p.expanduser().resolve() for p in allow_path or ())
        set_policy(
            AccessPolicy(
                allow_network=allow_network or base.allow_network,
                allowed_roots=(*base.allowed_roots, *roots),
            )
        )


from .learning.cli import learn_app  # noqa: E402
from .web.cli import serve as _serve  # noqa: E402

app.add_typer(learn_app, name="learn")  # fof learn exploration, solutions (thesis ch. 6–7)

app.command("serve")(_serve)

from .recognition.cli import register as _register_recognition  # noqa: E402

_register_recognition(app)  # after the core commands, so `fof --help` lists them first


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":
    main()


__all__ = ["app", "main"]
