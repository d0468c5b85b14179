"""Exceptions raised by the knowledge base. Every message names the file or entity."""

from __future__ import annotations

from collections.abc import Sequence


class KBError(Exception):
    """Base class of all knowledge-base errors."""


class KBParseError(KBError):
    """A file could not be read or parsed; nothing was added to the knowledge base."""

    def __init__(self, path: str, message: str, line: int | None = None) -> None:
        self.path = path
        self.line = line
        self.reason = message
        where = f"{path}:{line}" if line is not None else path
        super().__init__(f"{where}: {message}")


class KBQueryError(KBError):
    """A SPARQL query or update is malformed or failed."""


class UnknownEntityError(KBError):
    """An IRI does not name an entity of the expected kind in the knowledge base."""


class UnknownPrefixError(KBError):
    """A prefixed name uses a prefix the knowledge base does not know."""


class FrameError(KBError):
    """A transform chain cannot be resolved."""


class CyclicFrameError(FrameError):
    """The spatialParent chain of an entity loops back on itself."""

    def __init__(self, chain: Sequence[str]) -> None:
        self.chain = list(chain)
        super().__init__("spatialParent cycle: " + " -> ".join(self.chain))


class DanglingParentError(FrameError):
    """An entity's spatialParent chain ends somewhere other than the world frame."""

    def __init__(self, entity: str, parent: str, reason: str) -> None:
        self.entity = entity
        self.parent = parent
        super().__init__(f"{entity}: spatial parent {parent} {reason}")


class WorldStateError(KBError):
    """A world-state update would break the world model (e.g. placing on an occupied place)."""


class InvalidWorldError(KBError):
    """The knowledge base violates the SHACL shapes; the message lists the violations."""

    def __init__(self, what: str, lines: Sequence[str]) -> None:
        self.lines = list(lines)
        listed = "\n".join(f"  {line}" for line in self.lines)
        super().__init__(f"{what} violates the shapes ({len(self.lines)} violation(s)):\n{listed}")


class SkillError(KBError):
    """An unknown skill, or a skill instance whose parameters do not fit its declaration."""


class ReasonerUnavailableError(KBError):
    """The OWL reasoner cannot run here (HermiT needs a Java runtime)."""


class SequenceError(KBError, ValueError):
    """A recognized task or an edit of it that does not fit (an index out of range, a
    split point outside the skill, segments that do not tile the demonstration, an
    unknown label …); nothing was changed. Also a ``ValueError``, like the argument
    errors of :mod:`fof_framework.kb.recognition`."""
