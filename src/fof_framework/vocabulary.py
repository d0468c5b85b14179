"""The IRI namespaces fof_framework uses, as plain strings: the one table of them.

Task files, the CLI and the knowledge base accept prefixed names with these prefixes.
:mod:`fof_framework.kb.namespaces` makes RDF terms of them; everything below the KB (task
files, skill declarations) uses the strings, so it does not depend on the KB.
"""

from __future__ import annotations

FOF = "https://w3id.org/fof_framework/ontology#"
"""The fof_framework TBox (``ontology/fof.ttl``)."""

CORA = "http://purl.org/ieee1872-owl/cora-bare#"
"""IEEE 1872-2015 CORA, OWL rendering ``cora-bare.owl`` of the IEEE1872-owl project."""

VW = "https://w3id.org/fof_framework/workcells/variable_workstation#"
"""Individuals of the shipped example workcell."""

TASK = "https://w3id.org/fof_framework/tasks/"
"""Base for task individuals: ``f"{TASK}{task_name}#{local}"``."""

DEMO = "https://w3id.org/fof_framework/demonstrations/"
"""Base for recorded demonstrations: ``f"{DEMO}{file_stem}/{index}"``."""

PREFIXES: dict[str, str] = {
    "fof": FOF,
    "demo": DEMO,
    "cora": CORA,
    "vw": VW,
    "task": TASK,
    "rdf": "http://www.w3.org/1999/02/22-rdf-syntax-ns#",
    "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
    "owl": "http://www.w3.org/2002/07/owl#",
    "xsd": "http://www.w3.org/2001/XMLSchema#",
    "sh": "http://www.w3.org/ns/shacl#",
}
"""Prefixes accepted for prefixed names everywhere and bound in every KB graph."""

RDF_FORMATS: dict[str, str] = {
    ".ttl": "turtle",
    ".turtle": "turtle",
    ".nt": "nt",
    ".n3": "n3",
    ".rdf": "xml",
    ".owl": "xml",
    ".xml": "xml",
    ".jsonld": "json-ld",
    ".json": "json-ld",
    ".trig": "trig",
    ".nq": "nquads",
}
"""RDF file suffixes and the rdflib format each is read and written in."""
