"""Named SPARQL queries of the knowledge base, in one place.

Each query is parsed once (``prepareQuery``) and evaluated with bound variables; user
input never becomes part of a query string. The text is kept as a module constant so it
can be shown (``fof query --named``) and sent unchanged to a remote SPARQL endpoint.
"""

from __future__ import annotations

from rdflib.plugins.sparql.sparql import Query

from . import parse_cache
from .namespaces import PREFIXES

_PREFIX_HEADER = "\n".join(
    f"PREFIX {p}: <{ns}>" for p, ns in PREFIXES.items() if p in ("fof", "rdf", "rdfs", "owl", "xsd")
)

ARTIFACTS_OF_DESIGN_IN_STORAGE = """
SELECT ?artifact ?place ?index WHERE {
    ?place fof:placeOf ?storage .
    ?occupation fof:ofPlace ?place .
    ?artifact fof:causes ?occupation ;
              fof:idealizedByDesign ?design .
    OPTIONAL { ?place fof:placeIndex ?index }
} ORDER BY ?index ?place
"""
"""Artifacts of ``?design`` stored in ``?storage`` with their places, in place order."""

ARTIFACTS_OF_DESIGN = """
SELECT ?artifact ?place ?storage ?index WHERE {
    ?artifact fof:idealizedByDesign ?design .
    OPTIONAL {
        ?artifact fof:causes ?occupation .
        ?occupation fof:ofPlace ?place .
        ?place fof:placeOf ?storage .
        OPTIONAL { ?place fof:placeIndex ?index }
    }
} ORDER BY ?storage ?index ?artifact
"""
"""All artifacts of ``?design``, with place and storage when they are stored."""

FREE_PLACES = """
SELECT ?place ?index WHERE {
    ?place fof:placeOf ?storage .
    FILTER NOT EXISTS { ?occupation fof:ofPlace ?place }
    OPTIONAL { ?place fof:placeIndex ?index }
} ORDER BY ?index ?place
"""
"""Places of ``?storage`` that no occupation refers to, in place order."""

NEXT_ARTIFACT_IN_STORAGE = ARTIFACTS_OF_DESIGN_IN_STORAGE.rstrip() + " LIMIT 1\n"
"""The stored artifact of ``?design`` on the lowest-index place of ``?storage``."""

NEXT_ARTIFACT = """
SELECT ?artifact ?place ?storage ?index WHERE {
    ?artifact fof:idealizedByDesign ?design ;
              fof:causes ?occupation .
    ?occupation fof:ofPlace ?place .
    ?place fof:placeOf ?storage .
    ?storage a/rdfs:subClassOf* fof:StorageDevice .
    FILTER NOT EXISTS { ?storage a fof:Fixture }
    OPTIONAL { ?place fof:placeIndex ?index }
} ORDER BY ?storage ?index ?place LIMIT 1
"""
"""The stored artifact of ``?design`` on the lowest-index place of any storage that is not
a fixture (an artifact clamped in a fixture is a work piece, not supply); storages are
taken in IRI order."""

GRASP_SET = """
SELECT ?grasp ?width ?pathKind ?waypoint ?seq WHERE {
    ?design fof:hasGraspSet ?graspSet .
    ?graspSet fof:hasGrasp ?grasp .
    OPTIONAL { ?grasp fof:graspWidth ?width }
    OPTIONAL {
        VALUES ?pathKind { fof:approachPath fof:departurePath }
        ?grasp ?pathKind ?path .
        ?path fof:hasWaypoint ?waypoint .
        ?waypoint fof:sequenceIndex ?seq .
    }
} ORDER BY ?grasp ?pathKind ?seq
"""
"""Grasps of ``?design`` with their width and approach/departure waypoints."""

SKILL_LIBRARY = """
SELECT ?skill ?name ?label ?comment ?kind ?param ?paramName ?paramLabel ?datatype ?range
       ?default ?required ?unit ?order WHERE {
    ?skill fof:skillName ?name ;
           rdfs:subClassOf ?kind .
    FILTER (?kind IN (fof:ContactSkill, fof:ManipulationSkill, fof:Skill))
    OPTIONAL { ?skill rdfs:label ?label }
    OPTIONAL { ?skill rdfs:comment ?comment }
    OPTIONAL {
        ?skill fof:declaresParameter ?param .
        ?param fof:parameterName ?paramName .
        OPTIONAL { ?param rdfs:label ?paramLabel }
        OPTIONAL { ?param fof:parameterDatatype ?datatype }
        OPTIONAL { ?param fof:parameterRange ?range }
        OPTIONAL { ?param fof:defaultValue ?default }
        OPTIONAL { ?param fof:required ?required }
        OPTIONAL { ?param fof:unit ?unit }
        OPTIONAL { ?param fof:sequenceIndex ?order }
    }
} ORDER BY ?name ?order ?paramName
"""
"""Skill types with their declared parameters (one row per parameter)."""

PARAMETER_DEFAULTS = """
SELECT ?name ?default WHERE {
    ?skill fof:skillName ?skillName ;
           fof:declaresParameter ?param .
    ?param fof:parameterName ?name ;
           fof:defaultValue ?default .
} ORDER BY ?name
"""
"""Default values of the optional parameters of the skill type named ``?skillName``."""

TASK_STEPS = """
SELECT ?step ?index ?skill ?name ?label WHERE {
    ?task fof:hasStep ?step .
    ?step fof:stepIndex ?index ;
          a ?skill .
    ?skill fof:skillName ?name .
    OPTIONAL { ?step rdfs:label ?label }
} ORDER BY ?index
"""
"""Ordered steps of ``?task``: skill instance, index, skill class and short name."""

STEP_PARAMETERS = """
SELECT ?name ?value ?fromIndex ?output WHERE {
    ?step fof:hasParameter ?parameter .
    ?parameter fof:parameterName ?name .
    OPTIONAL { ?parameter fof:value ?value }
    OPTIONAL {
        ?parameter fof:fromOutput ?reference .
        ?reference fof:ofStep ?producer ;
                   fof:outputName ?output .
        ?producer fof:stepIndex ?fromIndex .
    }
} ORDER BY ?name
"""
"""Parameter values of skill instance ``?step``: a ``?value``, or ``?fromIndex`` and
``?output`` naming an output of an earlier step."""

INSTANCES_OF = """
ASK { ?entity a/rdfs:subClassOf* ?class }
"""
"""Whether ``?entity`` is an instance of ``?class`` (or of a subclass)."""

NAMED_QUERIES: dict[str, str] = {
    "artifacts_of_design_in_storage": ARTIFACTS_OF_DESIGN_IN_STORAGE,
    "artifacts_of_design": ARTIFACTS_OF_DESIGN,
    "free_places": FREE_PLACES,
    "next_artifact_in_storage": NEXT_ARTIFACT_IN_STORAGE,
    "next_artifact": NEXT_ARTIFACT,
    "grasp_set": GRASP_SET,
    "skill_library": SKILL_LIBRARY,
    "parameter_defaults": PARAMETER_DEFAULTS,
    "task_steps": TASK_STEPS,
    "step_parameters": STEP_PARAMETERS,
    "instance_of": INSTANCES_OF,
}
"""All named queries by name; their free variables are bound by the caller."""


def with_prefixes(sparql: str) -> str:
    """The query text with the standard PREFIX declarations prepended."""
    return f"{_PREFIX_HEADER}\n{sparql}"


def prepared(name: str) -> Query:
    """The parsed form of named query ``name`` (parsed once, :mod:`.parse_cache`)."""
    return parse_cache.prepare(with_prefixes(NAMED_QUERIES[name]))
