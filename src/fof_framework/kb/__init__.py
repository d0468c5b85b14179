"""The knowledge base: the only place in fof_framework that speaks RDF (thesis 8.1.4).

The names below are imported on first use, so that ``from fof_framework.kb import
KBError`` (the CLI's error handling, skill code) does not load rdflib; the first
``KnowledgeBase`` does.

Examples:
    >>> from fof_framework.kb import KnowledgeBase
    >>> from fof_framework.resources import example_workcell
    >>> kb = KnowledgeBase()
    >>> kb.load(example_workcell())
    >>> [kb.qname(p) for p in kb.free_places("vw:housing_storage")]
    ['vw:hs_place_3', 'vw:hs_place_5']
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy_exports import lazy_exports
from .errors import (
    CyclicFrameError,
    DanglingParentError,
    FrameError,
    InvalidWorldError,
    KBError,
    KBParseError,
    KBQueryError,
    ReasonerUnavailableError,
    SkillError,
    UnknownEntityError,
    UnknownPrefixError,
    WorldStateError,
)

if TYPE_CHECKING:
    from .backend import (
        Backend,
        MemoryBackend,
        available_backends,
        create_backend,
        register_backend,
    )
    from .core import QueryResult, guess_format
    from .frames import FrameNode
    from .knowledge_base import KnowledgeBase
    from .library import TaskStep
    from .namespaces import CORA, DEMO, FOF, IRI, PREFIXES, VW
    from .world import DesignInfo, Geometry, Grasp, MechanismInfo, StoredArtifact

_LAZY: dict[str, str] = {
    "Backend": "backend",
    "MemoryBackend": "backend",
    "available_backends": "backend",
    "create_backend": "backend",
    "register_backend": "backend",
    "QueryResult": "core",
    "guess_format": "core",
    "FrameNode": "frames",
    "KnowledgeBase": "knowledge_base",
    "TaskStep": "library",
    "CORA": "namespaces",
    "DEMO": "namespaces",
    "FOF": "namespaces",
    "IRI": "namespaces",
    "PREFIXES": "namespaces",
    "VW": "namespaces",
    "DesignInfo": "world",
    "Geometry": "world",
    "Grasp": "world",
    "MechanismInfo": "world",
    "StoredArtifact": "world",
}


__getattr__, __dir__ = lazy_exports(__name__, _LAZY)


__all__ = [
    "CORA",
    "DEMO",
    "FOF",
    "IRI",
    "PREFIXES",
    "VW",
    "Backend",
    "CyclicFrameError",
    "DanglingParentError",
    "DesignInfo",
    "FrameError",
    "FrameNode",
    "Geometry",
    "Grasp",
    "InvalidWorldError",
    "KBError",
    "KBParseError",
    "KBQueryError",
    "KnowledgeBase",
    "MechanismInfo",
    "MemoryBackend",
    "QueryResult",
    "ReasonerUnavailableError",
    "SkillError",
    "StoredArtifact",
    "TaskStep",
    "UnknownEntityError",
    "UnknownPrefixError",
    "WorldStateError",
    "available_backends",
    "create_backend",
    "guess_format",
    "register_backend",
]
