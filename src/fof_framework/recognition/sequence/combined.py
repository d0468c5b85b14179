"""Combined recognition of a whole-task demonstration (thesis Sec. 5.2.4, Fig. 5.3 (2)–(4)).

The symbolic pipeline (Algorithm 1, :mod:`.symbolic`) gives reliable gripper skills and
abstract contacts; the data-driven one (Algorithm 2, :mod:`.windowed`) gives a skill per
sample, over-segmented. :func:`combine` merges them:

1. **Segments pool** (stage 2). The gripper skills are fixed: the pool is built for each
   stretch between them (a *region*), so that no candidate crosses a gripper skill (rule
   3). Candidates: every segment of either source (clipped to the region); both parts of
   a segment split at a segmentation point of the other source (rule 1); the
   concatenation of two neighbours from the same source (rule 2) — of two *contact*
   skills only (the thesis' example is press and slide, its purpose skills "composed of
   multiple steps, such as peg-in-hole"): a move joined to a contact is mostly move to
   the SVM and, inserted first, swallowed the contact (stamping presses were lost that
   way); and — an addition of this project — the *elementary pieces* between
   consecutive points of both sources, so that any stretch left over by the greedy
   selection can still be filled.
2. **Scoring** (stage 3): the segment SVM, trained on complete skills only, gives every
   candidate its decision scores z_s (Eq. 5.1); its skill is the argmax (Eq. 5.2) —
   except that a candidate mostly inside a symbolic contact cannot be ``move`` (the
   thesis' definition of move; :data:`CONTACT_SHARE`).
3. **Greedy insertion**: the best-scoring candidate enters the task representation and
   every candidate overlapping it leaves the pool, until the region is covered.
4. **Finalisation** (stage 4): the gripper skills are put in (they overwrite), equal
   neighbours are joined, and every skill shorter than the minimum length (0.4 s, Table
   5.2) is split in the middle and its halves merged into the skills before and after;
   then two neighbouring contact skills are joined when the SVM scores the whole as one
   of them, and every skill takes the label of its own scores.
   Gripper skills are never moved (the fixed points of Sec. 5.2.5), so a short skill
   next to one goes wholly to its other neighbour; a stretch before a gripper skill that
   is shorter than the minimum length as a whole becomes part of that gripper skill.

Every stage is local to a region, which is what lets the online path (:mod:`.online`)
consolidate everything before a gripper skill as soon as it is detected and still end
with exactly the batch result.
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
from numpy.typing import NDArray

from ...constants import SAMPLE_RATE
from ...demo.model import Segment
from ..features import MIN_SAMPLES
from .result import ConsolidationState, RecognizedSkill
from .sequence_features import segments_features
from .symbolic import GRIPPER_SKILLS
from .windowed import WindowRecognizer

__all__ = [
    "MIN_SKILL_SECONDS",
    "Candidate",
    "absorb_short_region",
    "combine",
    "combine_region",
    "fixed_gripper_skills",
    "merge_short",
    "regions",
    "segments_pool",
]

MIN_SKILL_SECONDS = 0.4
"""Minimum skill length before merging, s (thesis Table 5.2)."""


@dataclass(frozen=True, slots=True)
class Candidate:
    """A segment candidate of the pool: samples ``start`` … ``end − 1``."""

    start: int
    end: int


def _clip(segments: Sequence[Segment], lo: int, hi: int) -> list[Segment]:
    out = []
    for s in segments:
        a, b = max(s.start, lo), min(s.end, hi)
        if a < b:
            out.append(Segment(a, b, s.label))
    return out


def _points(segments: Sequence[Segment]) -> list[int]:
    return [s.start for s in segments[1:]]


def segments_pool(
    symbolic: Sequence[Segment], data_driven: Sequence[Segment], lo: int, hi: int
) -> list[Candidate]:
    """The segment candidates of the region ``[lo, hi)`` (stage 2; rules 1 and 2 of Sec.
    5.2.4, and the elementary pieces), sorted by start then end, without duplicates.

    ``symbolic`` and ``data_driven`` are each source's segments; both are clipped to the
    region (rule 3: the region holds no gripper skill).
    """
    sources = [_clip(symbolic, lo, hi), _clip(data_driven, lo, hi)]
    points = [_points(src) for src in sources]
    pool: set[tuple[int, int]] = set()
    for k, src in enumerate(sources):
        other = points[1 - k]
        for i, seg in enumerate(src):
            pool.add((seg.start, seg.end))
            for p in other:  # rule 1
                if seg.start < p < seg.end:
                    pool.add((seg.start, p))
                    pool.add((p, seg.end))
            after = src[i + 1] if i + 1 < len(src) else None
            if after is not None and "move" not in (seg.label, after.label):  # rule 2
                pool.add((seg.start, after.end))
    cuts = sorted({lo, hi, *points[0], *points[1]})
    pool.update(pairwise(cuts))
    return [Candidate(a, b) for a, b in sorted(pool)]


def _scores(
    classifier: WindowRecognizer,
    samples: NDArray,
    candidates: Sequence[Candidate],
    rate: float,
    offset: int = 0,
) -> NDArray:
    """Decision scores (m, classes) of the candidates (Eq. 5.1); rows of unscorable (too
    short) candidates are −inf. ``samples`` start at demonstration index ``offset``."""
    z = np.full((len(candidates), len(classifier.classes_)), -np.inf)
    rows = [i for i, c in enumerate(candidates) if c.end - c.start >= MIN_SAMPLES]
    if rows:
        bounds = [(candidates[i].start - offset, candidates[i].end - offset) for i in rows]
        z[rows] = classifier.decision_function(segments_features(samples, bounds, sample_rate=rate))
    return z


CONTACT_SHARE = 0.5
"""A candidate more than this share of whose samples lie in the symbolic recognition's
contacts cannot be ``move`` (see :func:`_no_move_in_contact`)."""


def _no_move_in_contact(
    z: NDArray,
    candidates: Sequence[Candidate],
    symbolic: Sequence[Segment],
    lo: int,
    hi: int,
    classes: Sequence[str],
) -> None:
    """Take ``move`` out of the running for candidates that are mostly in contact.

    The thesis defines *move* as "in motion without physical contact" (Sec. 5.2.1), and
    the symbolic contact (‖f‖ > 5 N or ‖ϱ‖ > 2 Nm) is what says there is contact. The SVM
    alone does not know that: a steady press harder than every press it was trained on
    lies far from all of them in feature space, where the RBF SVM's decision falls back
    on its bias — in the teaching simulator, towards the much larger ``move`` class; a
    21 N press was recognized as a move. The rule is this project's addition.
    """
    if "move" not in classes or len(classes) < 2:
        return
    in_contact = np.zeros(hi - lo + 1)
    for seg in symbolic:
        a, b = max(seg.start, lo), min(seg.end, hi)
        if seg.label == "contact" and a < b:
            in_contact[a - lo + 1 : b - lo + 1] = 1.0
    covered = np.cumsum(in_contact)
    move = classes.index("move")
    for i, c in enumerate(candidates):
        share = (covered[c.end - lo] - covered[c.start - lo]) / (c.end - c.start)
        if share > CONTACT_SHARE and np.isfinite(z[i]).all():
            z[i, move] = -np.inf
            if not np.isfinite(z[i]).any():  # pragma: no cover - needs a single class
                z[i, move] = 0.0


def _greedy(candidates: Sequence[Candidate], z: NDArray, lo: int, hi: int) -> list[Segment]:
    """Stage 3: best-first insertion of non-overlapping candidates (Eq. 5.2)."""
    best = z.max(axis=1)
    taken = np.zeros(hi - lo, dtype=bool)
    chosen: list[tuple[Candidate, int]] = []
    # ties: the longer candidate first, then the earlier (a deterministic order)
    order = sorted(
        range(len(candidates)),
        key=lambda i: (-best[i], -(candidates[i].end - candidates[i].start), candidates[i].start),
    )
    for i in order:
        if not np.isfinite(best[i]):
            break
        c = candidates[i]
        if taken[c.start - lo : c.end - lo].any():
            continue
        taken[c.start - lo : c.end - lo] = True
        chosen.append((c, int(np.argmax(z[i]))))
        if taken.all():
            break
    return [Segment(c.start, c.end, str(k)) for c, k in sorted(chosen, key=lambda t: t[0].start)]


def _fill_gaps(segments: list[Segment], lo: int, hi: int) -> list[Segment]:
    """Samples no scored candidate covers (pieces too short for features) go to the
    skill before them (after them at the region's start); an empty region is ``move``."""
    if not segments:
        return [Segment(lo, hi, "move")]
    out: list[Segment] = []
    cursor = lo
    for seg in segments:
        if seg.start > cursor:
            if out:
                out[-1] = Segment(out[-1].start, seg.start, out[-1].label)
            else:
                seg = Segment(cursor, seg.end, seg.label)
        out.append(seg)
        cursor = seg.end
    if cursor < hi:
        out[-1] = Segment(out[-1].start, hi, out[-1].label)
    return out


def _join_equal(segments: list[Segment]) -> list[Segment]:
    out: list[Segment] = []
    for seg in segments:
        if out and out[-1].label == seg.label and out[-1].end == seg.start:
            out[-1] = Segment(out[-1].start, seg.end, seg.label)
        else:
            out.append(seg)
    return out


def _join_contact_neighbours(
    segments: list[Segment],
    classifier: WindowRecognizer,
    samples: NDArray,
    symbolic: Sequence[Segment],
    lo: int,
    hi: int,
    rate: float,
    offset: int,
) -> list[Segment]:
    """Join two neighbouring contact skills (no move between them) into one when the
    segment SVM scores the whole as one of the two.

    The greedy insertion prefers the clearer parts: a slide begun with a pause in place
    (a careful teacher's) came out as ``press, slide``. Rule 2 already puts the joined
    candidate into the pool; this step gives it the final say over its own parts — the
    thesis' purpose of rule 2, skills "composed of multiple steps".
    """
    classes = [str(c) for c in classifier.classes_]
    segs = list(segments)
    joined = True
    while joined and len(segs) > 1:
        joined = False
        for i in range(len(segs) - 1):
            a, b = segs[i], segs[i + 1]
            if "move" in (a.label, b.label):
                continue
            whole = [Candidate(a.start, b.end)]
            z = _scores(classifier, samples, whole, rate, offset)
            _no_move_in_contact(z, whole, symbolic, lo, hi, classes)
            best = classes[int(np.argmax(z[0]))]
            if best in (a.label, b.label):
                segs[i : i + 2] = [Segment(a.start, b.end, best)]
                joined = True
                break
    return segs


def merge_short(segments: list[Segment], min_samples: int) -> list[Segment]:
    """Split every skill shorter than ``min_samples`` in the middle and merge the halves
    into its neighbours (stage 4's post-processing), shortest first, within one region
    (the list's first and last skill border gripper skills or the demonstration's ends,
    which do not move). A region of one short skill keeps it."""
    segs = _join_equal(list(segments))
    while len(segs) > 1:
        short = [i for i, s in enumerate(segs) if len(s) < min_samples]
        if not short:
            break
        i = min(short, key=lambda k: (len(segs[k]), k))
        seg = segs[i]
        if i == 0:
            segs[1] = Segment(seg.start, segs[1].end, segs[1].label)
        elif i == len(segs) - 1:
            segs[i - 1] = Segment(segs[i - 1].start, seg.end, segs[i - 1].label)
        else:
            middle = (seg.start + seg.end) // 2
            segs[i - 1] = Segment(segs[i - 1].start, middle, segs[i - 1].label)
            segs[i + 1] = Segment(middle, segs[i + 1].end, segs[i + 1].label)
        del segs[i]
        segs = _join_equal(segs)
    return segs


def combine_region(
    samples: NDArray,
    symbolic: Sequence[Segment],
    data_driven: Sequence[Segment],
    lo: int,
    hi: int,
    classifier: WindowRecognizer,
    *,
    sample_rate: float = SAMPLE_RATE,
    min_skill: float = MIN_SKILL_SECONDS,
    state: ConsolidationState = "consolidated",
    offset: int = 0,
) -> list[RecognizedSkill]:
    """Stages 2–4 for the region ``[lo, hi)`` between gripper skills.

    Args:
        samples: the demonstration's samples from index ``offset`` on, covering
            ``[lo, hi)`` and the sample on either side of it where the demonstration has
            one (the velocities at the region's ends are central differences, as in the
            whole demonstration's).
        symbolic, data_driven: each source's segments (any extent; clipped here).
        classifier: the segment SVM (trained on complete skills; Eq. 5.1).

    Returns:
        The region's skills in time order, tiling ``[lo, hi)``, each with the decision
        scores of its final segment.
    """
    classes = [str(c) for c in classifier.classes_]
    pool = segments_pool(symbolic, data_driven, lo, hi)
    z = _scores(classifier, samples, pool, sample_rate, offset)
    _no_move_in_contact(z, pool, symbolic, lo, hi, classes)
    picked = _greedy(pool, z, lo, hi)
    labelled = [Segment(s.start, s.end, classes[int(s.label)]) for s in picked]
    min_samples = max(1, round(min_skill * sample_rate))
    final = merge_short(_fill_gaps(labelled, lo, hi), min_samples)
    final = _join_contact_neighbours(
        final, classifier, samples, symbolic, lo, hi, sample_rate, offset
    )
    # a merged skill is labelled by its own scores (those it is shown with), not by the
    # piece it grew from; relabelling can make neighbours equal, so join and score again
    for _ in range(2):
        final_pool = [Candidate(s.start, s.end) for s in final]
        scores = _scores(classifier, samples, final_pool, sample_rate, offset)
        ranked = scores.copy()
        _no_move_in_contact(ranked, final_pool, symbolic, lo, hi, classes)
        final = _join_equal(
            [
                Segment(s.start, s.end, classes[int(np.argmax(r))]) if np.isfinite(r).any() else s
                for s, r in zip(final, ranked, strict=True)
            ]
        )
    final_pool = [Candidate(s.start, s.end) for s in final]
    scores = _scores(classifier, samples, final_pool, sample_rate, offset)
    return [
        RecognizedSkill(
            s.start,
            s.end,
            s.label,
            dict(zip(classes, row, strict=True)) if np.isfinite(row).all() else {},
            state,
        )
        for s, row in zip(final, scores, strict=True)
    ]


def absorb_short_region(lo: int, gripper: Segment, min_samples: int) -> Segment:
    """The gripper skill, begun at ``lo`` when the stretch ``[lo, gripper.start)`` before
    it (since the previous gripper skill or the start) is shorter than the minimum skill
    length: too short for a skill of its own, and its one neighbour that can still
    change is this gripper skill (e.g. a demonstration that starts with a grasp)."""
    if 0 < gripper.start - lo < min_samples:
        return Segment(lo, gripper.end, gripper.label)
    return gripper


def fixed_gripper_skills(
    symbolic: Sequence[Segment], min_samples: int
) -> list[tuple[Segment, bool]]:
    """The symbolic gripper skills as the combined recognition fixes them (each begun
    earlier when :func:`absorb_short_region` says so), and whether a stretch to
    consolidate lies before each."""
    out, cursor = [], 0
    for g in (s for s in symbolic if s.label in GRIPPER_SKILLS):
        fixed = absorb_short_region(cursor, g, min_samples)
        out.append((fixed, fixed.start > cursor))
        cursor = g.end
    return out


def regions(n_samples: int, gripper: Sequence[Segment]) -> list[tuple[int, int]]:
    """The stretches ``[lo, hi)`` of ``n_samples`` between the gripper skills."""
    out, cursor = [], 0
    for g in sorted(gripper, key=lambda s: s.start):
        if g.start > cursor:
            out.append((cursor, g.start))
        cursor = max(cursor, g.end)
    if cursor < n_samples:
        out.append((cursor, n_samples))
    return out


def combine(
    samples: NDArray,
    symbolic: Sequence[Segment],
    data_driven: Sequence[Segment],
    classifier: WindowRecognizer,
    *,
    sample_rate: float = SAMPLE_RATE,
    min_skill: float = MIN_SKILL_SECONDS,
) -> list[RecognizedSkill]:
    """The combined recognition (stages 2–4) of a whole demonstration.

    Args:
        samples: the (n, 15) demonstration.
        symbolic: Algorithm 1's segments (gripper skills, ``contact``, ``move``).
        data_driven: Algorithm 2's segments (classified skills).
        classifier: the segment SVM.

    Returns:
        The task representation: skills tiling the demonstration, in time order.
    """
    min_samples = max(1, round(min_skill * sample_rate))
    gripper = [g for g, _ in fixed_gripper_skills(symbolic, min_samples)]
    pieces = [RecognizedSkill(g.start, g.end, g.label) for g in gripper]
    n = len(samples)
    for lo, hi in regions(n, gripper):
        first = max(0, lo - 1)  # the sample before the region: its central differences
        pieces += combine_region(
            samples[first : min(n, hi + 1)],
            _overlapping(symbolic, lo, hi),
            _overlapping(data_driven, lo, hi),
            lo,
            hi,
            classifier,
            sample_rate=sample_rate,
            min_skill=min_skill,
            offset=first,
        )
    return sorted(pieces, key=lambda s: s.start)


def _overlapping(segments: Sequence[Segment], lo: int, hi: int) -> list[Segment]:
    """The segments (in time order) that overlap ``[lo, hi)``."""
    starts = [s.start for s in segments]
    i = max(0, bisect_right(starts, lo) - 1)
    j = bisect_left(starts, hi)
    return [s for s in segments[i:j] if s.end > lo]
