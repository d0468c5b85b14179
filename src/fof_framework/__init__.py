"""fof_framework: intuitive robot programming with force-based skills and task structures.

The knowledge base (:mod:`fof_framework.kb`) is the centre of the system; see
``docs/concepts.md`` for the ontology and the data flows.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
