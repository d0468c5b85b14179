"""Task files in both forms: YAML (:mod:`fof_framework.tasks`) and RDF (TTL and friends).

Conversion is lossless both ways: YAML → TTL → YAML gives the same
:class:`~fof_framework.tasks.TaskSpec`, TTL → YAML → TTL an isomorphic graph.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from rdflib import Graph, URIRef

from ..files import atomic_write_text
from ..skill import SkillRegistry
from ..tasks import (
    TaskFileError,
    TaskSpec,
    default_prefixes,
    load_task_yaml,
    task_to_yaml,
    used_prefixes,
)
from ..workspace import WorkspaceError, check_reference
from .core import guess_format
from .errors import KBError, KBParseError, SkillError
from .knowledge_base import KnowledgeBase
from .library import _step_iri, task_triples
from .serializer import serializer_format
from .solutions import SolutionPoolRecord, solution_pool_triples

YAML_SUFFIXES = (".yaml", ".yml")


def is_yaml(path: str | Path) -> bool:
    """Whether a path names a YAML task file (by extension)."""
    return Path(path).suffix.lower() in YAML_SUFFIXES


def resolve_workcell(spec: TaskSpec, task_path: str | Path) -> Path | None:
    """Absolute path of the task's workcell file (relative paths are relative to the task).

    Raises:
        TaskFileError: the path leads outside the workspace (:mod:`fof_framework.workspace`;
            the file is not opened, so nothing of it appears in the message).
    """
    if spec.workcell is None:
        return None
    return workspace_reference(spec.workcell, task_path, "workcell")


def workspace_reference(target: str, referrer: str | Path, what: str) -> Path:
    """A path written in the task or RDF file ``referrer``, checked against the workspace."""
    try:
        return check_reference(target, base=Path(referrer).parent, what=what)
    except WorkspaceError as exc:
        raise TaskFileError(str(referrer), str(exc), malformed=True) from None


def world_for_task(
    spec: TaskSpec, task_path: str | Path, registry: SkillRegistry | None = None
) -> KnowledgeBase:
    """A KB with the ontology, the skill library and the task's workcell (if it names one)."""
    kb = KnowledgeBase(skills=registry or True)
    workcell = resolve_workcell(spec, task_path)
    if workcell is not None:
        if not workcell.is_file():
            raise TaskFileError(
                str(task_path), f"workcell file {spec.workcell!r} not found (looked at {workcell})"
            )
        kb.load(workcell)
    return kb


def task_graph(
    kb: KnowledgeBase,
    spec: TaskSpec,
    *,
    check_world: bool = True,
    pools: Mapping[int, SolutionPoolRecord] | None = None,
) -> Graph:
    """The RDF form of a task alone (no workcell), with prefixes bound for readable TTL.

    ``pools`` describes the solution pool of a step (by index) of a conditional task
    (:mod:`.solutions`, thesis 7.2)."""
    iri, triples = task_triples(kb, spec, check_world=check_world)
    for index, pool in (pools or {}).items():
        triples += solution_pool_triples(_step_iri(iri, index), pool)
    graph = Graph()
    for prefix, namespace in {**default_prefixes(), **spec.prefixes}.items():
        graph.bind(prefix, namespace, override=True)
    # The task's own individuals read best with the empty prefix (":step0").
    graph.bind("", str(task_iri_of(spec)).rsplit("#", 1)[0] + "#", override=True)
    for triple in triples:
        graph.add(triple)
    return graph


def load_task(
    path: str | Path,
    registry: SkillRegistry | None = None,
    *,
    task: str | None = None,
) -> TaskSpec:
    """Read a task file of either form.

    Args:
        task: IRI (or prefixed name) of the task when an RDF file holds several.

    Raises:
        TaskFileError: malformed file, no task, several tasks, or invalid steps.
    """
    if is_yaml(path):
        return load_task_yaml(path, registry)
    kb = KnowledgeBase(skills=registry or True)
    try:
        kb.load(path)
    except KBParseError as exc:
        raise TaskFileError(str(path), exc.reason, exc.line, malformed=True) from None
    tasks = kb.tasks()
    try:
        if task is not None:
            chosen = kb.iri(task)
        elif len(tasks) == 1:
            chosen = tasks[0]
        else:
            found = ", ".join(kb.qname(t) for t in tasks) or "none"
            raise TaskFileError(
                str(path), f"expected exactly one fof:Task, found {len(tasks)}: {found}"
            )
        spec = kb.read_task(chosen)
    except (KBError, SkillError) as exc:
        raise TaskFileError(str(path), str(exc)) from None
    # The file's own prefix declarations, minus the defaults and the task's empty prefix.
    defaults = default_prefixes()
    declared = Graph(bind_namespaces="none").parse(path, format=guess_format(path))
    extra = {
        str(prefix): str(namespace)
        for prefix, namespace in declared.namespaces()
        if prefix and prefix not in defaults
    }
    used = used_prefixes(spec.steps, extra)
    return TaskSpec(
        name=spec.name,
        steps=spec.steps,
        label=spec.label,
        comment=spec.comment,
        workcell=spec.workcell,
        prefixes=used,
    )


def rebase_workcell(spec: TaskSpec, source: str | Path, target: str | Path) -> TaskSpec:
    """The same task with a relative workcell path rewritten for a file at ``target``."""
    if spec.workcell is None or Path(spec.workcell).is_absolute():
        return spec
    absolute = (Path(source).parent / spec.workcell).resolve()
    relative = os.path.relpath(absolute, Path(target).resolve().parent)
    return TaskSpec(
        name=spec.name,
        steps=spec.steps,
        label=spec.label,
        comment=spec.comment,
        workcell=Path(relative).as_posix(),
        prefixes=spec.prefixes,
    )


def task_text(
    spec: TaskSpec,
    path: str | Path,
    kb: KnowledgeBase | None = None,
    *,
    pools: Mapping[int, SolutionPoolRecord] | None = None,
) -> str:
    """Serialise a task in the form given by ``path``'s extension (``pools``: RDF only;
    the YAML form names the model file in the step's parameters)."""
    if is_yaml(path):
        return task_to_yaml(spec)
    kb = kb or KnowledgeBase()
    return task_graph(kb, spec, check_world=False, pools=pools).serialize(
        format=serializer_format(guess_format(path))
    )


def save_task(
    spec: TaskSpec,
    path: str | Path,
    kb: KnowledgeBase | None = None,
    *,
    pools: Mapping[int, SolutionPoolRecord] | None = None,
) -> None:
    """Write a task file atomically (form by extension)."""
    atomic_write_text(Path(path), task_text(spec, path, kb, pools=pools))


def check_task(spec: TaskSpec, task_path: str | Path, registry: SkillRegistry | None = None) -> Any:
    """Check a task against its workcell: returns the KB holding workcell + task.

    Raises:
        TaskFileError: a step does not fit its declaration or the world.
    """
    kb = world_for_task(spec, task_path, registry)
    try:
        kb.add_task(spec, check_world=spec.workcell is not None)
    except SkillError as exc:
        raise TaskFileError(str(task_path), str(exc)) from None
    return kb


def task_iri_of(spec: TaskSpec) -> URIRef:
    """IRI the task gets in the KB."""
    from .library import task_iri

    return task_iri(spec.name)
