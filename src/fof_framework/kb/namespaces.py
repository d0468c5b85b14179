"""The IRI namespaces of :mod:`fof_framework.vocabulary` as rdflib terms."""

from __future__ import annotations

from rdflib import OWL, RDF, RDFS, SH, XSD, Namespace, URIRef

from .. import vocabulary

IRI = URIRef
"""The type of an entity's IRI as the KB hands it out (a ``str`` subclass).

Code outside :mod:`fof_framework.kb` holds IRIs it got from the KB, compares them and
passes them back; it does not build RDF terms. Use it in annotations and for telling an
IRI value from a string literal (``isinstance(value, IRI)``).
"""

FOF = Namespace(vocabulary.FOF)
"""The fof_framework TBox (``ontology/fof.ttl``)."""

CORA = Namespace(vocabulary.CORA)
"""IEEE 1872-2015 CORA, OWL rendering ``cora-bare.owl`` of the IEEE1872-owl project."""

VW = Namespace(vocabulary.VW)
"""Individuals of the shipped example workcell."""

TASK = Namespace(vocabulary.TASK)
"""Base for task individuals: ``TASK[f"{task_name}#{local}"]``."""

DEMO = Namespace(vocabulary.DEMO)
"""Base for recorded demonstrations: ``DEMO[f"{file_stem}/{index}"]``."""

PREFIXES: dict[str, Namespace] = {p: Namespace(ns) for p, ns in vocabulary.PREFIXES.items()}
"""Prefixes accepted for prefixed names on the CLI and bound in every KB graph."""

__all__ = [
    "CORA",
    "DEMO",
    "FOF",
    "IRI",
    "OWL",
    "PREFIXES",
    "RDF",
    "RDFS",
    "SH",
    "TASK",
    "VW",
    "XSD",
]
