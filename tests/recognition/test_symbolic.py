"""Symbolic recognition of the logic skills (thesis Sec. 5.2.2, Algorithm 1)."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

from fof_framework.recognition.sequence import (
    LOGIC_SKILLS,
    SymbolicRecognizer,
    symbolic_segments,
)


def _phase(n: int, *, g0: float, g1: float, h: list[int] | int, force: float = 0.0, torque=0.0):
    data = np.zeros((n, 15))
    data[:, 6] = 1.0
    data[:, 13] = np.linspace(g0, g1, n)
    data[:, 14] = h if isinstance(h, int) else np.array(h)
    data[:, 9] = -force
    data[:, 12] = torque
    return data


def _task() -> tuple[np.ndarray, list[tuple[int, int, str]]]:
    """move · close empty · move · open empty · press · move · pick · move · place · move."""
    phases = [
        ("move", _phase(20, g0=1.0, g1=1.0, h=-1)),
        ("close_gripper", _phase(10, g0=0.9, g1=0.0, h=[-1] * 10)),
        ("move", _phase(15, g0=0.0, g1=0.0, h=-1)),
        ("open_gripper", _phase(10, g0=0.1, g1=1.0, h=-1)),
        ("move", _phase(10, g0=1.0, g1=1.0, h=-1)),
        ("contact", _phase(25, g0=1.0, g1=1.0, h=-1, force=12.0)),
        ("move", _phase(15, g0=1.0, g1=1.0, h=-1)),
        # closing on an object: the status reads 0 while the fingers move, 1 once they hold
        ("pick", _phase(8, g0=0.9, g1=0.45, h=[0] * 8)),
        ("move", _phase(20, g0=0.44, g1=0.44, h=1)),
        ("place", _phase(8, g0=0.5, g1=1.0, h=[0] * 8)),
        ("move", _phase(20, g0=1.0, g1=1.0, h=-1)),
    ]
    data = np.vstack([p for _, p in phases])
    bounds, t = [], 0
    for label, part in phases:
        bounds.append((t, t + len(part), label))
        t += len(part)
    return data, bounds


def test_the_logic_skills_of_a_task_are_found_where_they_happen():
    data, truth = _task()
    found = symbolic_segments(data)
    # contiguous, in time order, covering every sample
    assert found[0].start == 0 and found[-1].end == len(data)
    assert all(a.end == b.start for a, b in pairwise(found))
    assert {s.label for s in found} <= set(LOGIC_SKILLS)
    labels = [s.label for s in found if s.label != "move"]
    assert labels == ["close_gripper", "open_gripper", "contact", "pick", "place"]
    for seg in found:
        if seg.label == "move":
            continue
        (start, end, _), *_ = [b for b in truth if b[2] == seg.label]
        # a skill starts at the first sample its precondition holds on and ends where
        # its postcondition does: within two samples of the phase
        assert abs(seg.start - start) <= 2 and abs(seg.end - end) <= 2, (seg, start, end)


def test_streaming_gives_the_batch_segments_as_they_complete():
    data, _ = _task()
    recognizer = SymbolicRecognizer()
    streamed, completed_at = [], []
    for t, sample in enumerate(data):
        for seg in recognizer.push(sample):
            streamed.append(seg)
            completed_at.append(t)
    streamed += recognizer.finish()
    assert tuple(streamed) == symbolic_segments(data)
    # a skill is reported the moment it is DONE, not at the end
    contact = next(i for i, s in enumerate(streamed) if s.label == "contact")
    assert completed_at[contact] == streamed[contact].end


def test_contact_edges_follow_the_thesis_equations():
    quiet = _phase(10, g0=1.0, g1=1.0, h=-1)
    twist = _phase(10, g0=1.0, g1=1.0, h=-1, torque=3.0)  # torque alone: 3 Nm > 2 Nm
    light = _phase(10, g0=1.0, g1=1.0, h=-1, force=4.0)  # 4 N: below 5 N, no contact
    found = symbolic_segments(np.vstack([quiet, twist, quiet, light, quiet]))
    assert [(s.start, s.end, s.label) for s in found] == [
        (0, 10, "move"),
        (10, 20, "contact"),
        (20, 50, "move"),
    ]


def test_the_first_skill_done_resets_the_others():
    """A pick completed during a contact (gripping while pressing) wins; the contact,
    still ACTIVE, is reset (Algorithm 1), so its samples before the pick are move."""
    base = _phase(10, g0=1.0, g1=1.0, h=-1)
    pressing = _phase(10, g0=1.0, g1=1.0, h=-1, force=10.0)
    gripping = _phase(8, g0=0.9, g1=0.45, h=[0] * 8, force=10.0)
    held = _phase(10, g0=0.44, g1=0.44, h=1, force=10.0)
    lifted = _phase(10, g0=0.44, g1=0.44, h=1)
    found = symbolic_segments(np.vstack([base, pressing, gripping, held, lifted]))
    assert [s.label for s in found] == ["move", "pick", "move"]


def test_bad_samples_are_refused_with_a_reason():
    data, _ = _task()
    with pytest.raises(ValueError, match=r"shape \(n, 15\)"):
        symbolic_segments(data[:, :14])
    data[5, 9] = np.inf
    with pytest.raises(ValueError, match="demonstration has a non-finite value"):
        symbolic_segments(data)
    with pytest.raises(ValueError, match="sample has a non-finite value"):
        SymbolicRecognizer().push(data[5])


def test_a_contact_flicker_does_not_reset_a_pick():
    """The squeeze on an object reads 5.4 N for one sample (seen in a simulated assembly):
    a contact shorter than MIN_CONTACT is dropped instead of winning over the pick."""
    base = _phase(10, g0=1.0, g1=1.0, h=-1)
    closing = _phase(8, g0=0.9, g1=0.45, h=[0] * 8)
    closing[3, 9] = -5.4
    held = _phase(10, g0=0.44, g1=0.44, h=1)
    found = symbolic_segments(np.vstack([base, closing, held]))
    assert [s.label for s in found] == ["move", "pick", "move"]
    three = closing.copy()
    three[3:7, 9] = -5.4  # 4 samples: a contact, DONE first; the pick, reset, starts
    found = symbolic_segments(np.vstack([base, three, held]))  # again as the fingers go on
    assert [s.label for s in found] == ["move", "contact", "move", "pick", "move"]
