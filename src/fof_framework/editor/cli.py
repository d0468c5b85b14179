"""``fof task new|add|add-demo|options|check|edit``: the editor on the command line.

Each command reads the task file and the workcell it names, makes one edit with
:class:`~fof_framework.editor.TaskEditor` and writes the file back atomically (YAML or TTL,
as it was), only when the edit is valid and the file did not change meanwhile; on an
error the file is left byte for byte as it was. Undo across commands is not kept: each
command is one edit of a file (keep task files under version control).

Exit codes (:mod:`fof_framework.cli`): 0 done; 1 the edit does not fit the task or the
world (the message names the file, the step, the skill and the parameter, and lists the
valid values); 2 an unreadable or malformed file, or bad usage.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

if TYPE_CHECKING:
    from ..skill import ParameterSpec
    from .editor import TaskEditor

EXIT_INVALID = 1
EXIT_MALFORMED = 2

out = Console(soft_wrap=True, highlight=False)
err = Console(stderr=True, soft_wrap=True, highlight=False)

TaskArg = Annotated[Path, typer.Argument(help="Task file (.yaml/.yml or .ttl), edited in place.")]
ParamOption = Annotated[
    list[str] | None,
    typer.Option(
        "--param",
        "-p",
        help="NAME=VALUE (repeatable): a prefixed name or <IRI>, a number, true/false, "
        "text, or {from_step: I, output: NAME}.",
    ),
]


def _fail(message: str, code: int) -> typer.Exit:
    err.print(f"[bold red]error:[/] {escape(message)}")
    return typer.Exit(code)


def _open(path: Path) -> TaskEditor:
    from ..plugins import PluginError
    from ..tasks import TaskFileError
    from .editor import TaskEditor

    try:
        editor = TaskEditor.open(path)
    except TaskFileError as exc:
        raise _fail(str(exc), EXIT_MALFORMED if exc.malformed else EXIT_INVALID) from None
    except PluginError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    if editor.task.workcell is None:
        raise _fail(
            f"{path}: the task names no workcell, so there is no world to edit it against; "
            "add `workcell: PATH` (fof task new NAME --workcell W writes one)",
            EXIT_INVALID,
        )
    return editor


def _edit(path: Path, change: Any) -> None:
    """Open the task, ``change(editor)`` (returns what to print), save if it succeeded."""
    from ..files import OutputChangedError, file_state
    from .editor import EditorError

    before = file_state(path)
    editor = _open(path)
    try:
        message = change(editor)
    except EditorError as exc:
        raise _fail(f"{path}: {exc}", EXIT_INVALID) from None
    finally:
        editor.close()
    try:
        editor.save(path, unchanged_since=before)
    except OutputChangedError as exc:
        raise _fail(str(exc), EXIT_INVALID) from None
    except OSError as exc:
        raise _fail(f"cannot write {path}: {exc}", EXIT_INVALID) from None
    out.print(f"{escape(message)}; wrote {escape(str(path))} ({len(editor.steps)} steps)")


def parse_value(spec: ParameterSpec, text: str) -> Any:
    """A command-line value for parameter ``spec``: IRIs stay text (the editor resolves
    prefixed names), literals are read as YAML 1.2 scalars of the declared type,
    ``{from_step: I, output: NAME}`` is an output reference.

    Raises:
        ValueError: the text is no value of that type.
    """
    import yaml

    stripped = text.strip()
    if stripped.startswith("{"):
        try:
            data = yaml.safe_load(stripped)
        except yaml.YAMLError:
            raise ValueError(
                f"{text!r} is not a mapping like {{from_step: 0, output: NAME}}"
            ) from None
        if not isinstance(data, dict) or set(data) != {"from_step", "output"}:
            raise ValueError(f"an output reference is {{from_step: I, output: NAME}}, got {text!r}")
        return data
    if not spec.is_literal or spec.type == "str":
        return text
    if spec.type == "bool":
        lowered = stripped.lower()
        if lowered in ("true", "yes", "on"):
            return True
        if lowered in ("false", "no", "off"):
            return False
        raise ValueError(f"parameter {spec.name!r} expects true or false, got {text!r}")
    try:
        number = int(stripped) if spec.type == "int" else float(stripped)
    except ValueError:
        raise ValueError(f"parameter {spec.name!r} expects {spec.type}, got {text!r}") from None
    return number


def _params(editor: TaskEditor, skill: str, pairs: list[str]) -> dict[str, Any]:
    """``NAME=VALUE`` options as values for ``skill`` (exit 2 on a malformed pair)."""
    try:
        declaration = editor.registry.get(skill)
    except KeyError as exc:
        raise _fail(f"{editor.path}: {exc.args[0]}", EXIT_INVALID) from None
    values: dict[str, Any] = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        name = name.strip()
        if not sep or not name:
            raise _fail(f"--param {pair!r}: expected NAME=VALUE", EXIT_MALFORMED)
        if name in values:
            raise _fail(f"--param {name!r} given twice", EXIT_MALFORMED)
        try:
            spec = declaration.parameter(name)
        except KeyError as exc:
            raise _fail(f"{editor.path}: {exc.args[0]}", EXIT_INVALID) from None
        try:
            values[name] = parse_value(spec, text)
        except ValueError as exc:
            raise _fail(f"{editor.path}: skill {skill!r}: {exc}", EXIT_INVALID) from None
    return values


def register(task_app: typer.Typer) -> None:
    """Add the editor's commands to the ``fof task`` group."""
    task_app.command("new")(task_new)
    task_app.command("add")(task_add)
    task_app.command("add-demo")(task_add_demo)
    task_app.command("options")(task_options)
    task_app.command("check")(task_check)
    task_app.command("graph")(task_graph)
    task_app.add_typer(edit_app, name="edit")


def task_new(
    name: Annotated[str, typer.Argument(help="Task name: a letter, then letters, digits, _ or -.")],
    workcell: Annotated[
        Path, typer.Option("--workcell", "-w", help="The workcell (TTL) the task runs in.")
    ],
    out_path: Annotated[
        Path | None, typer.Option("--out", "-o", help="Task file to write (default: NAME.yaml).")
    ] = None,
    label: Annotated[str | None, typer.Option("--label", help="Human label of the task.")] = None,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing file.")] = False,
) -> None:
    """Create an empty task for a workcell (thesis 8.1.2: the user creates a new task).

    The workcell path is written relative to the task file.

    Examples:

      fof task new sort_housings --workcell ontology/workcells/variable_workstation.ttl

      fof task new stamping --workcell cell.ttl --out tasks/stamping.ttl --label "Stamp"
    """
    import os

    from ..files import OutputPathError, check_output
    from ..kb.taskfiles import YAML_SUFFIXES, save_task
    from ..tasks import TaskSpec
    from ..vocabulary import RDF_FORMATS

    target = out_path or Path(f"{name}.yaml")
    try:
        check_output(target, suffixes=(*YAML_SUFFIXES, *RDF_FORMATS), option="--out")
    except OutputPathError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    if target.exists() and not force:
        raise _fail(f"--out {target} exists; give --force to replace it", EXIT_MALFORMED)
    if not workcell.is_file():
        raise _fail(f"--workcell {workcell}: no such file", EXIT_MALFORMED)
    relative = os.path.relpath(workcell.resolve(), target.resolve().parent)
    try:
        spec = TaskSpec(name, (), label=label, workcell=Path(relative).as_posix())
    except ValueError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    try:
        save_task(spec, target)
    except OSError as exc:
        raise _fail(f"cannot write {target}: {exc}", EXIT_INVALID) from None
    out.print(f"wrote {escape(str(target))} (task {escape(name)}, no steps yet)")


def task_add(
    task: TaskArg,
    skill: Annotated[str, typer.Argument(help="A skill of `fof skills`.")],
    param: ParamOption = None,
    at: Annotated[
        int | None, typer.Option("--at", help="Insert as step I (default: append).")
    ] = None,
    label: Annotated[str | None, typer.Option("--label", help="Human label of the step.")] = None,
) -> None:
    """Add a skill instance; its values must be valid in the world before that step.

    Examples:

      fof task add task.yaml pick -p object=vw:HousingDesign -p storage=vw:housing_storage

      fof task add task.yaml place -p storage=vw:housing_storage -p place=vw:hs_place_3

      fof task add task.yaml move -p "target={from_step: 1, output: placed_at}" --at 2
    """

    def change(editor: TaskEditor) -> str:
        params = _params(editor, skill, param or [])
        if at is None:
            index = editor.append(skill, params, label=label)
        else:
            index = editor.insert(at, skill, params, label=label)
        return f"added step {index} ({skill})"

    _edit(task, change)


def task_add_demo(
    task: TaskArg,
    demo_file: Annotated[Path, typer.Argument(help="Demonstration file (KROCO .h5, CSV).")],
    index: Annotated[int, typer.Option("--index", "-i", help="Demonstration index.")] = 0,
    at: Annotated[
        int | None, typer.Option("--at", help="Insert at step I (default: append).")
    ] = None,
    whole_task: Annotated[
        bool | None,
        typer.Option(
            "--whole-task/--single-skill",
            help="Read it as a whole task (a skill sequence) or as one contact skill "
            "(default: a whole task when something is grasped or released in it).",
        ),
    ] = None,
    skill: Annotated[
        str | None,
        typer.Option("--skill", help="Single skill: this skill instead of the recognized one."),
    ] = None,
) -> None:
    """Add the steps one demonstration gives (segmented, recognised, parameterized).

    Each new step keeps its demonstration origin and the ranked alternative skills;
    `fof task edit TASK relabel I SKILL` picks another.

    Examples:

      fof task add-demo task.yaml demos.h5 --index 3

      fof task add-demo task.yaml demos.h5 --index 0 --at 1

      fof task add-demo task.yaml stamping.h5 --whole-task

      fof task add-demo task.yaml touch.h5 --skill touch
    """
    from ..demo.cli import read_file

    (demo,) = read_file(demo_file, index=index)

    def change(editor: TaskEditor) -> str:
        try:
            added = editor.add_from_demonstration(
                demo,
                file=str(demo_file),
                index=index,
                position=at,
                whole_task=whole_task,
                skill=skill,
            )
        except ModuleNotFoundError as exc:
            if "parameterization" not in str(exc):
                raise
            raise _fail(
                "programming by demonstration needs fof_framework.parameterization, which "
                "this installation does not have",
                EXIT_MALFORMED,
            ) from None
        lines = []
        for i in added:
            step = editor.steps[i]
            origin = step.origin
            if origin is None:
                continue
            ranked = ", ".join(f"{a.skill} {a.score:.2f}" for a in origin.alternatives[:3])
            lines.append(
                f"  step {i}: {step.skill} from samples {origin.start}–{origin.end} "
                f"(recognized as {origin.label}; ranked {ranked})"
            )
        lines.append(f"added steps {', '.join(map(str, added))} from {demo_file} #{index}")
        return "\n".join(lines)

    _edit(task, change)


def task_options(
    task: TaskArg,
    step: Annotated[int, typer.Argument(help="Step index (the step count: a step to append).")],
    parameter: Annotated[str, typer.Argument(help="Parameter name.")],
    skill: Annotated[
        str | None,
        typer.Option("--skill", "-s", help="Skill of a step about to be inserted at STEP."),
    ] = None,
    fmt: Annotated[str, typer.Option("--format", "-f", help="table or json")] = "table",
) -> None:
    """List the values a parameter may take in the world before a step (thesis 8.1.2).

    The world is the workcell as the earlier steps are anticipated to leave it: a
    picked artifact is in the gripper, a used place is taken.

    Examples:

      fof task options task.yaml 1 place

      fof task options task.yaml 2 object --skill pick --format json
    """
    from .editor import EditorError

    if fmt not in ("table", "json"):
        raise _fail(f"--format must be table or json, got {fmt!r}", EXIT_MALFORMED)
    editor = _open(task)
    try:
        options = editor.options(step, parameter, skill=skill)
    except EditorError as exc:
        raise _fail(f"{task}: {exc}", EXIT_INVALID) from None
    finally:
        editor.close()
    if fmt == "json":
        print(json.dumps(options.to_dict(editor.show), indent=2))
        return
    spec = options.parameter
    out.print(
        f"step {options.step} ({options.skill}), parameter {spec.name}: {spec.type}"
        + (f" [{spec.unit}]" if spec.unit else "")
        + ("" if spec.required else " (optional)")
    )
    if options.current is not None:
        out.print(f"current: {escape(editor.show(options.current))}")
    if options.default is not None:
        out.print(f"default: {options.default}")
    note = options.note(editor.show)
    if note:
        out.print(escape(note))
    table = Table("value", "label")
    for value in options.values:
        label = editor.kb.label(editor.kb.iri(str(value))) if not spec.is_literal else None
        table.add_row(escape(editor.show(value)), escape(label or ""))
    for ref in options.references:
        producer = editor.steps[ref.step].skill
        table.add_row(escape(editor.show(ref)), f"output of step {ref.step} ({producer})")
    if options.values or options.references:
        out.print(table)
    elif spec.is_literal:
        out.print(
            f"any {spec.type}" + (f" (default {spec.default})" if spec.default is not None else "")
        )
    else:
        out.print("no valid value in the world before this step")


def task_check(
    task: TaskArg,
    shacl: Annotated[
        bool, typer.Option("--shacl", help="Also validate the task against the SHACL shapes.")
    ] = False,
) -> None:
    """Check that every step fits the world the earlier steps leave (exit 1 if not).

    Examples:

      fof task check tasks/pick_and_place.yaml

      fof task check task.ttl --shacl
    """
    editor = _open(task)
    try:
        result = editor.validate(shacl=shacl)
    finally:
        editor.close()
    for warning in result.warnings:
        err.print(f"[yellow]warning:[/] {escape(warning)}")
    if not result.ok:
        for problem in result.problems:
            err.print(f"[bold red]error:[/] {escape(f'{task}: {problem}')}")
        if result.shacl:
            err.print(escape(result.shacl))
        raise typer.Exit(EXIT_INVALID)
    out.print(f"{escape(str(task))}: the {len(editor.steps)} steps fit their world")


# --------------------------------------------------------------------- fof task edit

edit_app = typer.Typer(
    help=(
        "Edit the steps of a task file in place: move, delete, duplicate, set, unset, "
        "relabel, label.\n\n"
        "Examples:\n\n"
        "  fof task edit task.yaml move 2 0\n\n"
        "  fof task edit task.yaml set 1 place=vw:hs_place_5\n\n"
        "  fof task edit task.yaml relabel 3 press"
    ),
    no_args_is_help=True,
)


@edit_app.callback()
def _edit_group(
    ctx: typer.Context,
    task: TaskArg,
) -> None:
    """Edit the steps of a task file in place (see the commands)."""
    ctx.obj = task


def _task_of(ctx: typer.Context) -> Path:
    task = ctx.obj
    assert isinstance(task, Path)
    return task


@edit_app.command("move")
def edit_move(
    ctx: typer.Context,
    index: Annotated[int, typer.Argument(help="Step to move.")],
    to: Annotated[int, typer.Argument(help="Its new position.")],
) -> None:
    """Move a step; output references are renumbered.

    Example:

      fof task edit task.yaml move 2 0
    """
    _edit(_task_of(ctx), lambda e: (e.move(index, to), f"moved step {index} to {to}")[1])


@edit_app.command("delete")
def edit_delete(
    ctx: typer.Context, index: Annotated[int, typer.Argument(help="Step to delete.")]
) -> None:
    """Delete a step (refused while a later step takes one of its outputs).

    Example:

      fof task edit task.yaml delete 1
    """
    _edit(_task_of(ctx), lambda e: f"deleted step {index} ({e.delete(index).skill})")


@edit_app.command("duplicate")
def edit_duplicate(
    ctx: typer.Context, index: Annotated[int, typer.Argument(help="Step to copy.")]
) -> None:
    """Insert a copy of a step right after it.

    Example:

      fof task edit task.yaml duplicate 0
    """
    _edit(_task_of(ctx), lambda e: f"copied step {index} to {e.duplicate(index)}")


@edit_app.command("set")
def edit_set(
    ctx: typer.Context,
    index: Annotated[int, typer.Argument(help="Step.")],
    assignment: Annotated[str, typer.Argument(help="NAME=VALUE (see `fof task add --help`).")],
) -> None:
    """Set a parameter of a step; refused unless valid in the world before the step.

    Examples:

      fof task edit task.yaml set 1 place=vw:hs_place_5

      fof task edit task.yaml set 0 velocity_scale=0.3

      fof task edit task.yaml set 2 "target={from_step: 1, output: placed_at}"
    """

    def change(editor: TaskEditor) -> str:
        skill = editor.step(index).skill
        ((name, value),) = _params(editor, skill, [assignment]).items()
        editor.set_param(index, name, value)
        return f"set {name} of step {index} ({skill})"

    _edit(_task_of(ctx), change)


@edit_app.command("unset")
def edit_unset(
    ctx: typer.Context,
    index: Annotated[int, typer.Argument(help="Step.")],
    name: Annotated[str, typer.Argument(help="Optional parameter to remove (default applies).")],
) -> None:
    """Remove an optional parameter of a step (its default applies again).

    Example:

      fof task edit task.yaml unset 1 place
    """
    _edit(
        _task_of(ctx),
        lambda e: (e.set_param(index, name, None), f"unset {name} of step {index}")[1],
    )


@edit_app.command("relabel")
def edit_relabel(
    ctx: typer.Context,
    index: Annotated[int, typer.Argument(help="Step.")],
    skill: Annotated[str, typer.Argument(help="The skill it becomes (e.g. a ranked alternative).")],
    param: ParamOption = None,
) -> None:
    """Replace a step's skill; parameters the new skill declares alike are kept.

    Examples:

      fof task edit task.yaml relabel 3 press

      fof task edit task.yaml relabel 3 press_and_slide -p length=0.05
    """

    def change(editor: TaskEditor) -> str:
        editor.relabel(index, skill, _params(editor, skill, param or []))
        return f"step {index} is a {skill} step now"

    _edit(_task_of(ctx), change)


@edit_app.command("label")
def edit_label(
    ctx: typer.Context,
    index: Annotated[int, typer.Argument(help="Step.")],
    text: Annotated[str, typer.Argument(help="The step's new human label ('' removes it).")],
) -> None:
    """Give a step another human label.

    Example:

      fof task edit task.yaml label 0 "Take the next housing"
    """
    _edit(
        _task_of(ctx),
        lambda e: (e.set_label(index, text or None), f"labelled step {index}")[1],
    )


def task_graph(
    path: Annotated[Path, typer.Argument(help="A TTL file holding a task graph.")],
    out_file: Annotated[
        Path, typer.Option("--out", "-o", help="The drawing: .svg (no Graphviz needed) or .dot.")
    ],
    task: Annotated[
        str | None,
        typer.Option("--task", help="IRI of the task graph when the file holds several."),
    ] = None,
) -> None:
    """Draw a task graph (thesis 7.3, Fig. 7.17h): start, decision states and end as
    nodes, the actions as labelled edges.

    Examples:

      fof task graph sorting.ttl --out sorting.svg

      fof task graph sorting.ttl --out sorting.dot && dot -Tpdf sorting.dot -o sorting.pdf
    """
    from ..files import OutputPathError, atomic_write_text, check_output
    from ..graph_render import to_dot, to_svg
    from ..kb import KnowledgeBase
    from ..kb.errors import KBError
    from ..kb.task_graphs import read_task_graph, task_graphs

    try:
        check_output(out_file, suffixes=(".svg", ".dot"), option="--out")
    except OutputPathError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    kb = KnowledgeBase()
    try:
        kb.load(path)
    except KBError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    graphs = task_graphs(kb)
    if task is not None:
        wanted = kb.iri(task)
        graphs = [g for g in graphs if g == wanted]
    if len(graphs) != 1:
        found = ", ".join(kb.qname(g) for g in graphs) or "none"
        raise _fail(
            f"{path}: expected one fof:TaskGraph (--task picks one), found {found}", EXIT_INVALID
        )
    try:
        graph = read_task_graph(kb, graphs[0])
        graph.check()
    except KBError as exc:
        raise _fail(f"{path}: {exc}", EXIT_INVALID) from None
    if out_file.suffix == ".svg":
        text = to_svg(graph.nodes(), graph.edges(), title=graph.name)
    else:
        text = to_dot(graph.nodes(), graph.edges(), name=graph.name)
    atomic_write_text(out_file, text)
    out.print(f"wrote {out_file}: {len(graph.states)} states, {len(graph.actions)} actions")
