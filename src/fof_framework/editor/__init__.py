"""Offline skill-based programming (thesis 8.1.2): the skill-sequence editor.

:class:`TaskEditor` edits a task (skill instances with parameters) against the world of
its workcell: it lists the skill library, offers for each parameter only the values valid
in the world *before that step* (anticipated from the earlier steps, see
:mod:`fof_framework.editor.world`), inserts, moves, deletes, duplicates and relabels
steps, sets parameters with undo and redo, validates the task and saves it as YAML or TTL.
The ``fof task new|add|add-demo|options|check|edit`` commands (:mod:`fof_framework.editor.cli`)
are its command-line front end.

The names below are imported on first use, so that registering the commands (importing
``editor.cli``) loads neither numpy nor rdflib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy_exports import lazy_exports

if TYPE_CHECKING:
    from .editor import Edit, EditorError, Problem, TaskEditor, Validation
    from .options import Options

_LAZY: dict[str, str] = {
    "Edit": "editor",
    "EditorError": "editor",
    "Problem": "editor",
    "TaskEditor": "editor",
    "Validation": "editor",
    "Options": "options",
}

__getattr__, __dir__ = lazy_exports(__name__, _LAZY)

__all__ = ["Edit", "EditorError", "Options", "Problem", "TaskEditor", "Validation"]
