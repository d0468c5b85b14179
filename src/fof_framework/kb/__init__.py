"""The knowledge base: the only place in fof_framework that speaks RDF (thesis 8.1.4).

Examples:
    >>> from fof_framework.kb import KnowledgeBase
    >>> from fof_framework.resources import example_workcell
    >>> kb = KnowledgeBase()
    >>> kb.load(example_workcell())
    >>> [kb.qname(p) for p in kb.free_places("vw:housing_storage")]
    ['vw:hs_place_3', 'vw:hs_place_5']
"""

from .backend import Backend, MemoryBackend, available_backends, create_backend, register_backend
from .core import QueryResult, atomic_write_text, guess_format
from .errors import (
    CyclicFrameError,
    DanglingParentError,
    FrameError,
    KBError,
    KBParseError,
    KBQueryError,
    ReasonerUnavailableError,
    SkillError,
    UnknownEntityError,
    UnknownPrefixError,
    WorldStateError,
)
from .frames import FrameNode
from .knowledge_base import KnowledgeBase
from .library import TaskStep
from .namespaces import CORA, DEMO, FOF, IRI, PREFIXES, VW
from .world import DesignInfo, Geometry, Grasp, MechanismInfo, StoredArtifact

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
    "atomic_write_text",
    "available_backends",
    "create_backend",
    "guess_format",
    "register_backend",
]
