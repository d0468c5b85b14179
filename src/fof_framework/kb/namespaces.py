"""Every IRI namespace fof_framework uses, in one place."""

from __future__ import annotations

from rdflib import OWL, RDF, RDFS, SH, XSD, Namespace, URIRef

IRI = URIRef
"""The type of an entity's IRI as the KB hands it out (a ``str`` subclass).

Code outside :mod:`fof_framework.kb` holds IRIs it got from the KB, compares them and
passes them back; it does not build RDF terms. Use it in annotations and for telling an
IRI value from a string literal (``isinstance(value, IRI)``).
"""

FOF = Namespace("https://w3id.org/fof_framework/ontology#")
"""The fof_framework TBox (``ontology/fof.ttl``)."""

CORA = Namespace("http://purl.org/ieee1872-owl/cora-bare#")
"""IEEE 1872-2015 CORA, OWL rendering ``cora-bare.owl`` of the IEEE1872-owl project."""

VW = Namespace("https://w3id.org/fof_framework/workcells/variable_workstation#")
"""Individuals of the shipped example workcell."""

TASK = Namespace("https://w3id.org/fof_framework/tasks/")
"""Base for task individuals: ``TASK[f"{task_name}#{local}"]``."""

DEMO = Namespace("https://w3id.org/fof_framework/demonstrations/")
"""Base for recorded demonstrations: ``DEMO[f"{file_stem}/{index}"]``."""

PREFIXES: dict[str, Namespace] = {
    "fof": FOF,
    "demo": DEMO,
    "cora": CORA,
    "vw": VW,
    "task": TASK,
    "rdf": Namespace(str(RDF)),
    "rdfs": Namespace(str(RDFS)),
    "owl": Namespace(str(OWL)),
    "xsd": Namespace(str(XSD)),
    "sh": Namespace(str(SH)),
}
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
