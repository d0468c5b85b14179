"""``fof sequence``: show and edit the tasks recognized in whole-task demonstrations in a
KB file (issue 12; :mod:`fof_framework.kb.sequence`).

Every edit (``relabel``, ``delete``, ``merge``, ``split``, ``undo``, ``redo``) loads the
file, makes the edit through the :class:`~fof_framework.kb.KnowledgeBase` API (which
validates the task against the SHACL shapes and refuses what does not fit) and only then
writes the file again, atomically; the edit history lives in the file, so ``undo`` works
in a later command. On an error nothing is written.

Import-light on purpose (``fof --help`` imports it): the KB is imported inside the
commands.

Exit codes: 0 success; 1 the file is readable but the task or the edit does not fit (an
unknown task, an index out of range, a split point outside the skill, nothing to undo,
a record violating the shapes); 2 unreadable or malformed file, bad usage, or the file
could not be written.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from .errors import KBError, KBParseError

if TYPE_CHECKING:
    from ..files import FileState
    from .knowledge_base import KnowledgeBase
    from .sequence import RecognizedStep, SequenceEdit

EXIT_INVALID = 1
EXIT_MALFORMED = 2

sequence_app = typer.Typer(
    help=(
        "Recognized skill sequences in a KB file: show them; relabel, delete, merge and "
        "split skills; undo and redo (the history is kept in the file).\n\n"
        "  fof sequence show kb.ttl                      # the recognized tasks\n\n"
        "  fof sequence show kb.ttl stamping             # one task's skills\n\n"
        "  fof sequence relabel kb.ttl stamping 3 press\n\n"
        "  fof sequence split kb.ttl stamping 2 410 --label slide\n\n"
        "  fof sequence undo kb.ttl stamping"
    ),
    no_args_is_help=True,
)


def _out() -> Console:
    # made per use, not at import: the terminal width is read when the command runs
    return Console(soft_wrap=True, highlight=False)


def _err() -> Console:
    return Console(stderr=True, soft_wrap=True, highlight=False)


KbFile = Annotated[
    Path,
    typer.Argument(help="RDF file (e.g. .ttl) holding the recognized task; edits rewrite it."),
]
TaskName = Annotated[
    str, typer.Argument(help="Task name (e.g. stamping) or IRI (task:stamping#task).")
]
SkillIndex = Annotated[int, typer.Argument(help="Skill index, 0 first (as `show` lists them).")]
FormatOption = Annotated[str, typer.Option("--format", "-f", help="text or json")]


def _fail(message: str, code: int) -> typer.Exit:
    _err().print(f"[bold red]error:[/] {escape(message)}")
    return typer.Exit(code)


def _check_format(fmt: str) -> None:
    if fmt not in ("text", "json"):
        raise _fail(f"--format must be text or json, got {fmt!r}", EXIT_MALFORMED)


def _open(path: Path) -> tuple[KnowledgeBase, FileState | None]:
    """The KB of ``path`` and the file's state before it was read (for the write)."""
    from ..files import file_state
    from ..plugins import PluginError
    from .knowledge_base import KnowledgeBase

    state = file_state(path)
    try:
        kb = KnowledgeBase()
        kb.load(path)
    except KBParseError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    except PluginError as exc:
        raise _fail(str(exc), EXIT_MALFORMED) from None
    return kb, state


def _seconds(step: RecognizedStep, rate: float) -> str:
    return f"{step.start / rate:.2f}–{step.end / rate:.2f}"


def _skills_table(steps: list[RecognizedStep], rate: float) -> Table:
    table = Table("#", "start", "end", "seconds", "label", "skill", "best score", "state")
    for step in steps:
        best = step.best
        state = step.state + (" (edited)" if step.edited else "")
        table.add_row(
            str(step.index),
            str(step.start),
            str(step.end),
            _seconds(step, rate),
            step.label,
            step.skill,
            "—" if best is None else f"{best[0]} {best[1]:.3g}",
            state,
        )
    return table


def _step_json(step: RecognizedStep, rate: float) -> dict[str, Any]:
    data = step.to_dict()
    data["start_seconds"] = step.start / rate
    data["end_seconds"] = step.end / rate
    return data


def _show_task(kb: KnowledgeBase, path: Path, task: str, fmt: str) -> None:
    info = kb.recognized_task_info(task)
    steps = kb.recognized_skills(info.iri)
    if fmt == "json":
        payload = {
            "file": str(path),
            "task": info.to_dict(),
            "skills": [_step_json(s, info.sample_rate) for s in steps],
        }
        _out().print_json(json.dumps(payload))
        return
    header = f"[bold]task {escape(info.name)}[/]" + (
        f" — {escape(info.label)}" if info.label else ""
    )
    _out().print(header)
    digest = (info.data_sha256 or "no SHA-256")[:12]
    _out().print(
        f"demonstration {escape(kb.qname(info.demonstration))}: {escape(info.data_file)} "
        f"#{info.demo_index}, {info.num_samples} samples at {info.sample_rate:g} Hz "
        f"(SHA-256 {escape(digest)}…)"
    )
    _out().print(_skills_table(steps, info.sample_rate))
    _out().print(f"{info.edits} edit(s) to undo, {info.undone} to redo")


@sequence_app.command("show")
def show(
    file: KbFile,
    task: Annotated[
        str | None, typer.Argument(help="Task name or IRI; without it, list the tasks.")
    ] = None,
    fmt: FormatOption = "text",
) -> None:
    """List the recognized tasks of a KB file, or one task's skills.

    For a task: index, start and end sample, seconds, label, library skill, best score
    and consolidation state of each skill, and how many edits can be undone and redone.

    Examples:

      fof sequence show kb.ttl

      fof sequence show kb.ttl stamping --format json
    """
    _check_format(fmt)
    kb, _ = _open(file)
    try:
        if task is not None:
            _show_task(kb, file, task, fmt)
            return
        infos = [kb.recognized_task_info(t) for t in kb.recognized_tasks()]
    except KBError as exc:
        raise _fail(f"{file}: {exc}", EXIT_INVALID) from None
    if fmt == "json":
        _out().print_json(json.dumps({"file": str(file), "tasks": [i.to_dict() for i in infos]}))
        return
    if not infos:
        _out().print(f"no recognized tasks in {escape(str(file))}")
        return
    table = Table("task", "skills", "samples", "seconds", "data file", "edits", "undone")
    for info in infos:
        table.add_row(
            escape(info.name),
            str(info.steps),
            str(info.num_samples),
            f"{info.num_samples / info.sample_rate:.2f}",
            escape(f"{info.data_file} #{info.demo_index}"),
            str(info.edits),
            str(info.undone),
        )
    _out().print(table)


def _edit(
    file: Path,
    task: str,
    fmt: str,
    action: Callable[[KnowledgeBase], SequenceEdit],
    verb: str = "edit",
) -> None:
    """Load, edit, write (only after the edit succeeded), report."""
    from ..files import OutputChangedError

    _check_format(fmt)
    kb, state = _open(file)
    try:
        edit = action(kb)
        info = kb.recognized_task_info(task)
        steps = kb.recognized_skills(info.iri)
    except KBError as exc:  # SequenceError, UnknownEntityError, InvalidWorldError …
        raise _fail(f"{file}: {exc}", EXIT_INVALID) from None
    try:
        kb.save(file, unchanged_since=state)
    except OutputChangedError as exc:
        raise _fail(f"{file}: not written: {exc}", EXIT_MALFORMED) from None
    except OSError as exc:
        raise _fail(f"{file}: not written: {exc.strerror or exc}", EXIT_MALFORMED) from None
    if fmt == "json":
        payload = {
            "file": str(file),
            "task": info.name,
            "action": verb,
            "edit": edit.to_dict(),
            "skills": [_step_json(s, info.sample_rate) for s in steps],
        }
        _out().print_json(json.dumps(payload))
        _err().print(f"wrote {escape(str(file))}")
        return
    done = {"edit": "edit", "undo": "undid edit", "redo": "redid edit"}[verb]
    _out().print(f"{done} {edit.index}: {escape(edit.description)}")
    _out().print(_skills_table(steps, info.sample_rate))
    _out().print(f"wrote {escape(str(file))}")


@sequence_app.command("relabel")
def relabel(
    file: KbFile,
    task: TaskName,
    index: SkillIndex,
    label: Annotated[str, typer.Argument(help="The new label (a sequence label).")],
    fmt: FormatOption = "text",
) -> None:
    """Give skill INDEX another label.

    LABEL is a sequence label: move, pick, place, open_gripper, close_gripper, press,
    slide, contour, peg_in_hole or user. The skill keeps its samples and scores; it
    becomes consolidated and edited.

    Example:

      fof sequence relabel kb.ttl stamping 3 press
    """
    _edit(file, task, fmt, lambda kb: kb.relabel_skill(task, index, label))


@sequence_app.command("delete")
def delete(
    file: KbFile,
    task: TaskName,
    index: SkillIndex,
    into: Annotated[
        str,
        typer.Option(
            "--into",
            help="previous or next: which neighbour takes the samples (the first skill's "
            "always go to the next one, the last's to the previous one).",
        ),
    ] = "previous",
    fmt: FormatOption = "text",
) -> None:
    """Delete skill INDEX; its samples go to the previous skill.

    With --into next they go to the next one. The skill that takes them loses its scores
    (they were for its old samples).

    Examples:

      fof sequence delete kb.ttl stamping 4

      fof sequence delete kb.ttl stamping 4 --into next
    """
    if into not in ("previous", "next"):
        raise _fail(f"--into must be previous or next, got {into!r}", EXIT_MALFORMED)
    side: Literal["previous", "next"] = "previous" if into == "previous" else "next"
    _edit(file, task, fmt, lambda kb: kb.delete_skill(task, index, into=side))


LabelOption = Annotated[
    str | None, typer.Option("--label", "-l", help="Label of the resulting skill.")
]


@sequence_app.command("merge")
def merge(
    file: KbFile,
    task: TaskName,
    index: SkillIndex,
    label: LabelOption = None,
    fmt: FormatOption = "text",
) -> None:
    """Merge skills INDEX and INDEX + 1 into one.

    The merged skill is labelled as skill INDEX unless --label is given.

    Examples:

      fof sequence merge kb.ttl stamping 2

      fof sequence merge kb.ttl stamping 2 --label press
    """
    _edit(file, task, fmt, lambda kb: kb.merge_skills(task, index, label=label))


@sequence_app.command("split")
def split(
    file: KbFile,
    task: TaskName,
    index: SkillIndex,
    sample: Annotated[
        int, typer.Argument(help="First sample of the second part (strictly inside the skill).")
    ],
    label: LabelOption = None,
    fmt: FormatOption = "text",
) -> None:
    """Split skill INDEX in two at SAMPLE.

    The first part keeps the label, the second gets --label (default: the same label).

    Example:

      fof sequence split kb.ttl stamping 2 410 --label slide
    """
    _edit(file, task, fmt, lambda kb: kb.split_skill(task, index, sample, label=label))


@sequence_app.command("undo")
def undo(file: KbFile, task: TaskName, fmt: FormatOption = "text") -> None:
    """Undo the latest edit of TASK (also one an earlier command made).

    Example:

      fof sequence undo kb.ttl stamping
    """
    _edit(file, task, fmt, lambda kb: kb.undo(task), "undo")


@sequence_app.command("redo")
def redo(file: KbFile, task: TaskName, fmt: FormatOption = "text") -> None:
    """Redo the earliest undone edit of TASK.

    A new edit discards the undone ones.

    Example:

      fof sequence redo kb.ttl stamping
    """
    _edit(file, task, fmt, lambda kb: kb.redo(task), "redo")


@sequence_app.command("history")
def history(file: KbFile, task: TaskName, fmt: FormatOption = "text") -> None:
    """List the edits of TASK, oldest first, with those undone marked.

    Example:

      fof sequence history kb.ttl stamping --format json
    """
    _check_format(fmt)
    kb, _ = _open(file)
    try:
        info = kb.recognized_task_info(task)
        edits = kb.edit_history(info.iri)
    except KBError as exc:
        raise _fail(f"{file}: {exc}", EXIT_INVALID) from None
    if fmt == "json":
        payload = {"file": str(file), "task": info.name, "edits": [e.to_dict() for e in edits]}
        _out().print_json(json.dumps(payload))
        return
    if not edits:
        _out().print(f"task {escape(info.name)} in {escape(str(file))} has no edits")
        return
    table = Table("#", "kind", "what", "undone", "time (UTC)")
    for edit in edits:
        table.add_row(
            str(edit.index),
            edit.kind,
            escape(edit.description),
            "undone" if edit.undone else "",
            escape(edit.time or ""),
        )
    _out().print(table)


__all__ = ["sequence_app"]
