"""Join ordering for rdflib's SPARQL engine that sees bound variables.

rdflib orders the triple patterns of a basic graph pattern once, when the query is
parsed, by how many constants each pattern contains. Variables bound at evaluation time
(``initBindings``, or by an enclosing join) are invisible to that ordering, so a named
query such as "artifacts of design D in storage S" would start from *every* occupation
in the world. This evaluator, installed through rdflib's documented ``CUSTOM_EVALS``
extension point, re-orders each BGP greedily at evaluation time: next comes the pattern
with the fewest matches, counted (up to :data:`COUNT_CAP`) with the values bound so far,
and patterns joined to already chosen ones are preferred. Results are unchanged; only
the order of evaluation differs (see tests/kb/test_named_queries.py and
docs/decisions/0003-bgp-join-order.md).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from typing import cast

from rdflib.plugins.sparql import CUSTOM_EVALS
from rdflib.plugins.sparql.evaluate import evalBGP
from rdflib.plugins.sparql.parserutils import CompValue
from rdflib.plugins.sparql.sparql import QueryContext
from rdflib.term import Identifier, Node, Variable

COUNT_CAP = 200
"""Patterns are counted up to this many matches; beyond it they count as 'large'."""

_NAME = "fof_bound_bgp_order"

TriplePattern = tuple[Identifier, Identifier, Identifier]


def _matches(ctx: QueryContext, pattern: TriplePattern) -> int:
    graph = ctx.graph
    if graph is None:  # no active graph: nothing can match
        return 0
    # rdflib annotates QueryContext.__getitem__ as str | Path; at evaluation it holds terms
    s, p, o = (cast("Node | None", ctx[t]) if isinstance(t, Variable) else t for t in pattern)
    return len(list(itertools.islice(graph.triples((s, p, o)), COUNT_CAP)))


def order_patterns(ctx: QueryContext, triples: Sequence[TriplePattern]) -> list[TriplePattern]:
    """Greedy evaluation order of a BGP's patterns under the bindings in ``ctx``.

    Each pattern is counted once with the current bindings; a variable that an already
    chosen pattern binds divides the estimate by ten.
    """
    counts = {t: _matches(ctx, t) for t in triples}
    unbound = {t: {v for v in t if isinstance(v, Variable) and ctx[v] is None} for t in triples}
    remaining = list(triples)
    ordered: list[TriplePattern] = []
    joined: set[Variable] = set()
    while remaining:
        best = min(remaining, key=lambda t: counts[t] / 10.0 ** len(unbound[t] & joined))
        remaining.remove(best)
        ordered.append(best)
        joined |= unbound[best]
    return ordered


def _evaluate(ctx: QueryContext, part: CompValue) -> Iterable[object]:
    if part.name != "BGP" or len(part.triples) < 2:
        raise NotImplementedError  # CUSTOM_EVALS protocol: let rdflib evaluate this part
    return evalBGP(ctx, order_patterns(ctx, part.triples))


def install() -> None:
    """Register the evaluator with rdflib (idempotent)."""
    CUSTOM_EVALS[_NAME] = _evaluate


def uninstall() -> None:
    """Remove the evaluator (used by tests to compare against rdflib's own order)."""
    CUSTOM_EVALS.pop(_NAME, None)
