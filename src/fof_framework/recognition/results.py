"""Recognition results in the knowledge base (thesis 4.2.5, Fig. 4.13).

After a demonstration is segmented and classified (:class:`~.pipeline.SkillRecognizer`),
the demonstration, each contact segment with the ranked decision scores of every skill and,
once the user accepted or corrected it, the final skill are recorded in the knowledge base
(``fof:Demonstration``, ``fof:Segment``, ``fof:SkillScore``; see
:mod:`fof_framework.kb.recognition`). :func:`record_recognition` does that in one
transaction: a segment the KB refuses leaves no part of the demonstration behind.

Only the public :class:`~fof_framework.kb.KnowledgeBase` API is used (``begin``,
``add_demonstration``, ``add_segment``, ``commit``, ``rollback``; no rdflib here), so this
module does not depend on how the KB stores its triples.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import quote

from ..demo.model import Demonstration
from .pipeline import RecognizedSegment

if TYPE_CHECKING:
    from ..kb import KnowledgeBase

__all__ = ["demonstration_iri", "record_recognition"]


def demonstration_iri(data_file: str | os.PathLike[str], index: int) -> str:
    """The name of demonstration ``index`` of ``data_file`` in the KB: ``demo:<stem>/<index>``.

    ``kb.iri`` resolves it with the KB's built-in ``demo:`` prefix (which a loaded file
    cannot rebind) to ``https://w3id.org/fof_framework/demonstrations/<stem>/<index>``. The
    file stem is percent-encoded where it has characters an IRI cannot hold (space, ``<``,
    ``#``, …), so ``one.h5`` gives ``demo:one/0``.
    """
    if isinstance(index, bool) or not isinstance(index, int) or index < 0:
        raise ValueError(f"index must be an integer >= 0, got {index!r}")
    return f"demo:{quote(Path(data_file).stem, safe='-._~')}/{index}"


def record_recognition(
    kb: KnowledgeBase,
    demo: Demonstration,
    results: Sequence[RecognizedSegment],
    *,
    data_file: str | os.PathLike[str],
    index: int,
    accepted: Sequence[str | None] | None = None,
    iri: str | None = None,
) -> str:
    """Record ``demo`` and its recognized segments in ``kb`` in one transaction (4.2.5).

    Args:
        kb: the knowledge base to write to.
        demo: the demonstration the segments were found in (its length and sample rate
            are recorded).
        results: the recognized segments (:meth:`.SkillRecognizer.recognize`): sample
            range, and the ranked scores of every skill (``fof:rank``, the first becomes
            ``fof:recognizedSkill``).
        data_file, index: where the demonstration is stored (``fof:dataFile``,
            ``fof:demoIndex``).
        accepted: per segment, the skill the user accepted or corrected to
            (``fof:acceptedSkill``), or ``None`` while undecided; default: all undecided.
        iri: the demonstration's IRI (full ``<...>`` or prefixed); default
            :func:`demonstration_iri`.

    Returns:
        The demonstration's IRI (an ``rdflib.URIRef``, i.e. a ``str``).

    Raises:
        ValueError: ``accepted`` does not have one entry per segment, or the KB refuses a
            segment (a range outside the demonstration, unordered scores, …); nothing is
            recorded then.
        fof_framework.kb.errors.KBError: e.g. the demonstration is already in the KB
            (``WorldStateError``) or a skill is unknown to it (``UnknownEntityError``);
            nothing is recorded then either.
    """
    finals = list(accepted) if accepted is not None else [None] * len(results)
    if len(finals) != len(results):
        raise ValueError(
            f"accepted has {len(finals)} entries for {len(results)} recognized segments of "
            f"demonstration {index} of {data_file} (expected one per segment)"
        )
    name = iri if iri is not None else demonstration_iri(data_file, index)
    token = kb.begin()
    try:
        demonstration = kb.add_demonstration(
            name,
            data_file=str(data_file),
            index=index,
            num_samples=len(demo),
            sample_rate=demo.sample_rate,
        )
        for result, final in zip(results, finals, strict=True):
            kb.add_segment(
                demonstration,
                result.segment.start,
                result.segment.end,
                result.ranking,
                accepted=final,
            )
    except BaseException:
        kb.rollback(token)
        raise
    kb.commit(token)
    return demonstration
