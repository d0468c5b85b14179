"""The solution pool of a conditional task in the KB (thesis 7.2, Fig. 7.2a).

A task learned by sequential batch programming is one ``learned_solutions`` step whose
parameters name the model file and its SHA-256. Next to the step the KB describes the
pool the file holds, so it can be queried and validated without opening the file::

    :step0 fof:usesSolutionPool :step0_pool .
    :step0_pool a fof:SolutionPool ; fof:modelFile "/abs/cartons.npz" ;
        fof:modelSha256 "3f…" ; fof:anomalyThreshold 6.0 ; fof:consecutiveSteps 30 ;
        fof:nominalStrategy "shortest" ; fof:hasSolution :step0_pool_solution_0 , … .
    :step0_pool_solution_0 a fof:Solution ; fof:solutionName "full_carton" ;
        fof:solutionIndex 0 ; fof:demonstrationIndex 0 , 2 , 4 ;
        fof:sampleCount 512 ; fof:duration 10.24 .

``fofsh:SolutionPoolShape`` and ``fofsh:SolutionShape`` check it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rdflib import Literal, URIRef
from rdflib.term import Node

from .backend import Triple
from .core import KBCore, _python
from .errors import KBError
from .namespaces import FOF, RDF

__all__ = ["SolutionPoolRecord", "SolutionRecord", "read_solution_pool", "solution_pool_triples"]


@dataclass(frozen=True)
class SolutionRecord:
    """One solution of a pool: its name, the demonstrations it was learned from (batch
    indices), its length in samples and its duration (s)."""

    name: str
    demonstrations: tuple[int, ...]
    samples: int
    duration: float


@dataclass(frozen=True)
class SolutionPoolRecord:
    """What the KB says of a step's solution pool (see the module docstring)."""

    model_file: str
    sha256: str
    threshold: float
    consecutive: int
    strategy: str
    solutions: tuple[SolutionRecord, ...]
    nominal: str | None = None


def solution_pool_triples(step: URIRef, pool: SolutionPoolRecord) -> list[Triple]:
    """The triples of ``pool`` for the skill instance ``step``."""
    node = URIRef(f"{step}_pool")
    triples: list[Triple] = [
        (step, FOF.usesSolutionPool, node),
        (node, RDF.type, FOF.SolutionPool),
        (node, FOF.modelFile, Literal(pool.model_file)),
        (node, FOF.modelSha256, Literal(pool.sha256)),
        (node, FOF.anomalyThreshold, Literal(float(pool.threshold))),
        (node, FOF.consecutiveSteps, Literal(int(pool.consecutive))),
        (node, FOF.nominalStrategy, Literal(pool.strategy)),
    ]
    if pool.nominal is not None:
        triples.append((node, FOF.nominalSolution, Literal(pool.nominal)))
    for index, solution in enumerate(pool.solutions):
        item = URIRef(f"{node}_solution_{index}")
        triples += [
            (node, FOF.hasSolution, item),
            (item, RDF.type, FOF.Solution),
            (item, FOF.solutionName, Literal(solution.name)),
            (item, FOF.solutionIndex, Literal(index)),
            (item, FOF.sampleCount, Literal(int(solution.samples))),
            (item, FOF.duration, Literal(float(solution.duration))),
        ]
        triples += [
            (item, FOF.demonstrationIndex, Literal(int(i))) for i in solution.demonstrations
        ]
    return triples


def read_solution_pool(kb: KBCore, step: Node) -> SolutionPoolRecord | None:
    """The solution pool a step uses (inverse of :func:`solution_pool_triples`), if any.

    Raises:
        KBError: an incomplete pool description.
    """
    node = kb.backend.value(step, FOF.usesSolutionPool)
    if node is None:
        return None
    where = f"step {kb.qname(step)}: solution pool {kb.qname(node)}"

    def value(subject: Node, predicate: URIRef) -> Any:
        found = kb.backend.value(subject, predicate)
        if found is None:
            raise KBError(f"{where} lacks {kb.qname(predicate)}")
        return _python(found)

    solutions = []
    for _, _, item in kb.backend.triples((node, FOF.hasSolution, None)):
        indices = kb.backend.triples((item, FOF.demonstrationIndex, None))
        demos = sorted(int(_python(o)) for _, _, o in indices)
        solutions.append(
            (
                int(value(item, FOF.solutionIndex)),
                SolutionRecord(
                    str(value(item, FOF.solutionName)),
                    tuple(demos),
                    int(value(item, FOF.sampleCount)),
                    float(value(item, FOF.duration)),
                ),
            )
        )
    solutions.sort(key=lambda pair: pair[0])
    nominal = kb.backend.value(node, FOF.nominalSolution)
    return SolutionPoolRecord(
        model_file=str(value(node, FOF.modelFile)),
        sha256=str(value(node, FOF.modelSha256)),
        threshold=float(value(node, FOF.anomalyThreshold)),
        consecutive=int(value(node, FOF.consecutiveSteps)),
        strategy=str(value(node, FOF.nominalStrategy)),
        solutions=tuple(s for _, s in solutions),
        nominal=None if nominal is None else str(nominal),
    )
