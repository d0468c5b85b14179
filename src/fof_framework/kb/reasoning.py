"""Optional OWL consistency check with owlready2's bundled HermiT reasoner.

HermiT is a Java program; owlready2 starts it with the ``java`` found on ``PATH`` (or the
one given). Without Java the check is reported as unavailable rather than silently passed.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

from rdflib import Graph

from .errors import ReasonerUnavailableError


def find_java(java: str | None = None) -> str:
    """Path of a working Java runtime; raises :class:`ReasonerUnavailableError` if none."""
    candidate = java or shutil.which("java")
    if not candidate:
        raise ReasonerUnavailableError(
            "OWL consistency check needs a Java runtime for HermiT, but 'java' is not on PATH; "
            "install one (e.g. `apt-get install default-jre-headless`) or skip --reason"
        )
    try:
        subprocess.run([candidate, "-version"], capture_output=True, check=True, timeout=30)
    except (OSError, subprocess.SubprocessError) as exc:
        raise ReasonerUnavailableError(f"Java runtime {candidate!r} does not run: {exc}") from exc
    return candidate


def check_consistency(graph: Graph, *, java: str | None = None) -> tuple[bool, str]:
    """Run HermiT on ``graph`` (TBox + ABox).

    Returns:
        ``(True, "consistent")`` or ``(False, <reasoner explanation>)``.

    Raises:
        WorkspaceError: the graph has ``owl:imports``, which owlready2 would fetch from
            the network, and the workspace policy does not allow the network.
    """
    from rdflib.namespace import OWL

    from ..workspace import check_network

    for _, _, imported in graph.triples((None, OWL.imports, None)):
        check_network(f"owl:imports <{imported}> (the reasoner loads imported ontologies)")
    import owlready2

    owlready2.JAVA_EXE = find_java(java)
    with tempfile.TemporaryDirectory(prefix="fof-owl-") as tmp:
        path = Path(tmp) / "kb.nt"
        graph.serialize(path, format="nt", encoding="utf-8")
        world = owlready2.World()
        try:
            world.get_ontology(path.as_uri()).load()
        except Exception as exc:  # owlready2 raises plain exceptions on unsupported input
            return False, f"owlready2 could not load the KB: {type(exc).__name__}: {exc}"
        try:
            with world:
                owlready2.sync_reasoner_hermit(world, infer_property_values=False, debug=0)
        except owlready2.OwlReadyInconsistentOntologyError as exc:
            return False, f"inconsistent: {exc}"
        except (owlready2.OwlReadyJavaError, OSError, subprocess.SubprocessError) as exc:
            raise ReasonerUnavailableError(f"HermiT failed to run: {exc}") from exc
        inconsistent = list(world.inconsistent_classes())
        if inconsistent:
            names = ", ".join(sorted(str(c) for c in inconsistent)[:10])
            return True, f"consistent, but unsatisfiable classes: {names}"
    return True, "consistent"
