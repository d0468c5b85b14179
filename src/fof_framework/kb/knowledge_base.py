"""The knowledge base: ontology, world model, skill library and tasks (thesis 8.1.4).

:class:`KnowledgeBase` is the only entry point other modules use to read or change the
world. It is composed of the parts it is made of, one module each:

* :mod:`.core` — the store backend, files, IRIs, SPARQL with bound variables,
  transactions, SHACL validation and OWL consistency;
* :mod:`.frames` — poses through ``fof:spatialParent`` chains;
* :mod:`.world` — artifacts, designs, grasp sets, storages, places, occupations,
  mechanisms and the world-state updates;
* :mod:`.library` — the skill library generated from the skill declarations, tasks of
  skill instances, their outputs and execution traces;
* :mod:`.recognition` — demonstrations and recognized segments;
* :mod:`.sequence` — tasks recognized in whole-task demonstrations and their undoable
  edits.
"""

from __future__ import annotations

from typing import Any

from .backend import Backend
from .library import SkillLibrary
from .recognition import RecognitionResults
from .sequence import RecognizedTasks
from .world import WorldState


class KnowledgeBase(RecognizedTasks, RecognitionResults, SkillLibrary, WorldState):
    """RDF knowledge base with frames, named queries, world-state updates and validation.

    Args:
        backend: name of a registered store backend (``"memory"`` by default) or a
            :class:`~fof_framework.kb.backend.Backend` instance.
        ontology: load the fof TBox (``fof.ttl`` and the CORA alignment).
        skills: export a skill library into the KB (``True``: the default registry;
            or a :class:`~fof_framework.skill.SkillRegistry`; ``False``: none).
        backend_options: passed to the backend factory.

    Examples:
        >>> from fof_framework.resources import example_workcell
        >>> kb = KnowledgeBase()
        >>> kb.load(example_workcell())
        >>> kb.world_pose("vw:table").position.round(3).tolist()
        [0.0, 0.0, 0.375]
    """

    def __init__(
        self,
        backend: str | Backend = "memory",
        *,
        ontology: bool = True,
        skills: Any = True,
        **backend_options: Any,
    ) -> None:
        super().__init__(backend, ontology=ontology, **backend_options)
        if skills is not False:
            from ..skill import SkillRegistry

            registry = SkillRegistry.default() if skills is True else skills
            self.export_skill_library(registry)


__all__ = ["KnowledgeBase"]
