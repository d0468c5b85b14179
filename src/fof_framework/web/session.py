"""The task being edited through the web page: a :class:`~fof_framework.editor.TaskEditor`
with a revision number, saved to its file after every edit.

All editing goes through :meth:`EditorSession.edit`, under one lock (the editor
anticipates the world in KB transactions, which two requests must not interleave):

* every edit request names the revision the page last saw; another revision means
  another tab (or the command line, through the file) changed the task since, and the
  edit is refused with :class:`ConflictError` instead of silently overwriting theirs;
* after the edit the task is written to its file atomically, and only if the file is
  still what this session last wrote or read — an edit of the file from outside is a
  conflict too;
* an edit the editor refuses (:class:`~fof_framework.editor.EditorError`) leaves task,
  revision and file unchanged.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any, TypeVar

from ..editor import EditorError, TaskEditor
from ..files import OutputChangedError, file_state
from ..kb import KnowledgeBase
from ..skill import ParameterSpec
from ..tasks import OutputRef, Ref, StepSpec, TaskSpec, relation_to_dict

T = TypeVar("T")


class ConflictError(RuntimeError):
    """The task changed since the page last saw it (another tab, or the file)."""


class EditorSession:
    """The task of one ``fof serve``: editor, revision, file (see the module docstring).

    Args:
        editor: the editor (its ``path`` is where the task is saved after each edit).
        kb_files: extra RDF files loaded on top of the workcell (also loaded for runs).
        on_change: called with the new state after every edit (the event stream).
    """

    def __init__(
        self,
        editor: TaskEditor,
        *,
        kb_files: Iterable[Path] = (),
        on_change: Callable[[dict[str, Any]], None] | None = None,
    ) -> None:
        if editor.path is None:
            raise ValueError("the web editor needs a task file to save the task to")
        self.editor = editor
        self.kb_files = tuple(Path(p) for p in kb_files)
        self.on_change = on_change
        self.revision = 1
        self.lock = threading.RLock()
        self._file_state = file_state(editor.path)

    @classmethod
    def open(
        cls,
        task_path: Path,
        *,
        workcell: Path | None = None,
        kb_files: Iterable[Path] = (),
        name: str = "task",
    ) -> EditorSession:
        """The session of ``task_path``: opened when it exists, else a new empty task of
        ``workcell`` (written there at once, so a reload finds it).

        Raises:
            TaskFileError: the task file cannot be read or its workcell is missing.
            KBParseError: a workcell or extra KB file is malformed.
        """
        extras = tuple(Path(p) for p in kb_files)
        if task_path.exists():
            editor = _editor(task_path, extras)
        else:
            from ..resources import example_workcell

            spec = TaskSpec(name, (), workcell=str((workcell or example_workcell()).resolve()))
            editor = _editor(task_path, extras, spec)
            editor.save()
        return cls(editor, kb_files=extras)

    @property
    def kb(self) -> KnowledgeBase:
        """The KB of the workcell (the editor's)."""
        return self.editor.kb

    @property
    def path(self) -> Path:
        """The task file."""
        assert self.editor.path is not None
        return self.editor.path

    # ------------------------------------------------------------------ editing

    def check_revision(self, revision: int | None) -> None:
        """Refuse an edit made on an older revision of the task.

        Raises:
            ConflictError: ``revision`` is not the current one.
        """
        if revision is not None and revision != self.revision:
            raise ConflictError(
                f"the task changed in another tab or window since this page loaded it "
                f"(this page has revision {revision}, the task is at {self.revision}); your "
                "edit was not applied — reload to see the current task, then edit again"
            )

    def edit(self, revision: int | None, change: Callable[[TaskEditor], T]) -> T:
        """Apply ``change`` to the editor, save and publish; see the module docstring.

        Raises:
            ConflictError: stale ``revision`` or the file was changed from outside.
            EditorError: the editor refused the edit (nothing changed).
        """
        with self.lock:
            self.check_revision(revision)
            before = self.editor.task
            before_undo = len(self.editor.history)
            result = change(self.editor)
            if self.editor.task == before and len(self.editor.history) == before_undo:
                return result
            try:
                self.editor.save(unchanged_since=self._file_state)
            except OutputChangedError:
                self._restore(before)
                raise ConflictError(
                    f"{self.path} was changed outside this editor since it was read; your edit "
                    "was not applied and the file was left as it is — reload to continue "
                    "from the file"
                ) from None
            except OSError as exc:
                self._restore(before)
                raise EditorError(f"could not save {self.path}: {exc}") from None
            self._file_state = file_state(self.path)
            self.revision += 1
            state = self.state()
        if self.on_change is not None:
            self.on_change(state)
        return result

    def _restore(self, task: TaskSpec) -> None:
        """Put the editor back to ``task`` after an edit that could not be saved."""
        if self.editor.can_undo() and self.editor.task != task:
            self.editor.undo()

    def reload(self) -> None:
        """Read the task file again (after it changed outside, or to drop edits)."""
        with self.lock:
            fresh = _editor(self.path, self.kb_files)
            self.editor.close()
            self.editor = fresh
            self._file_state = file_state(self.path)
            self.revision += 1
            state = self.state()
        if self.on_change is not None:
            self.on_change(state)

    # ------------------------------------------------------------------ reading

    def state(self, *, shacl: bool = False) -> dict[str, Any]:
        """The task as the page shows it: steps, values as text, validation, history."""
        with self.lock:
            editor = self.editor
            validation = editor.validate(shacl=shacl)
            steps = [self._step(i, step) for i, step in enumerate(editor.steps)]
            task = editor.task
            return {
                "revision": self.revision,
                "name": task.name,
                "label": task.label,
                "comment": task.comment,
                "workcell": task.workcell,
                "path": str(self.path),
                "steps": steps,
                "validation": {
                    "ok": validation.ok,
                    "problems": [dataclasses.asdict(p) for p in validation.problems],
                    "warnings": list(validation.warnings),
                    "shacl": validation.shacl,
                },
                "history": editor.history,
                "can_undo": editor.can_undo(),
                "can_redo": editor.can_redo(),
            }

    def _step(self, index: int, step: StepSpec) -> dict[str, Any]:
        origin = step.origin
        return {
            "index": index,
            "skill": step.skill,
            "label": step.label,
            "params": {
                name: {"value": self.json_value(value), "text": self.editor.show(value)}
                for name, value in step.params.items()
            },
            "origin": None
            if origin is None
            else {
                "file": origin.file,
                "index": origin.index,
                "start": origin.start,
                "end": origin.end,
                "label": origin.label,
                "edited": origin.edited,
                "alternatives": [{"skill": a.skill, "score": a.score} for a in origin.alternatives],
            },
            "relation": None if step.relation is None else relation_to_dict(step.relation),
        }

    def json_value(self, value: Any) -> Any:
        """A task value as JSON: IRIs as prefixed names, references as mappings."""
        if isinstance(value, OutputRef):
            return {"from_step": value.step, "output": value.output}
        if isinstance(value, Ref):
            return self.editor.show(value)
        return value

    def options(self, step: int, parameter: str, skill: str | None = None) -> dict[str, Any]:
        """:meth:`TaskEditor.options` as JSON, with each IRI's label for the form."""
        with self.lock:
            options = self.editor.options(step, parameter, skill=skill)
            data = options.to_dict(self.editor.show)
            data["labels"] = {
                self.editor.show(v): self.kb.label(self.kb.iri(str(v)))
                for v in options.values
                if isinstance(v, Ref)
            }
            data["comment"] = options.parameter.comment
            data["label"] = options.parameter.label
            return data

    def task_value(self, skill: str, name: str, value: Any, step: int | None = None) -> Any:
        """A value from the page as the editor takes it: text of a literal parameter is
        read as that type (``"0.5"`` → 0.5); IRIs stay text; ``None`` removes.

        Raises:
            EditorError: unknown skill/parameter, or text that is no value of the type.
        """
        if value is None or isinstance(value, Mapping):
            return value
        spec = self._spec(skill, name)
        if isinstance(value, str) and spec.is_literal and spec.type != "str":
            from ..editor.cli import parse_value

            try:
                return parse_value(spec, value)
            except ValueError as exc:
                reason = str(exc).replace(f"parameter {name!r} ", "")
                raise EditorError(reason, step=step, skill=skill, parameter=name) from None
        return value

    def _spec(self, skill: str, name: str) -> ParameterSpec:
        try:
            return self.editor.registry.get(skill).parameter(name)
        except KeyError as exc:
            raise EditorError(str(exc.args[0]), skill=skill, parameter=name) from None

    def close(self) -> None:
        """Release the KB."""
        self.editor.close()


def _editor(path: Path, kb_files: tuple[Path, ...], spec: TaskSpec | None = None) -> TaskEditor:
    """An editor of the task at ``path`` (or ``spec``, about to be saved there) on a KB of
    its workcell with ``kb_files`` on top — all loaded before the editor sees the KB."""
    from ..kb.taskfiles import load_task, world_for_task

    spec = load_task(path) if spec is None else spec
    kb = world_for_task(spec, path)
    for extra in kb_files:
        kb.load(extra)
    return TaskEditor(kb, spec, path=path)
