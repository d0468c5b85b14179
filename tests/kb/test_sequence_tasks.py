"""Recognized skill sequences as tasks in the KB, their edits and undo (issue 12;
``fof_framework.kb.sequence``, ``ontology/shapes/sequences.ttl``)."""

from __future__ import annotations

import math
import random
from functools import cache
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rdflib import RDF, RDFS, XSD, Graph, Literal, Namespace, URIRef

from fof_framework import resources
from fof_framework.demo.io import SEQUENCE_LABELS
from fof_framework.kb import KnowledgeBase
from fof_framework.kb.errors import InvalidWorldError, SequenceError, SkillError, UnknownEntityError
from fof_framework.kb.namespaces import FOF, SH
from fof_framework.kb.native_constraints import query_digest, solver_for
from fof_framework.kb.sequence import (
    CONSOLIDATION_STATES,
    EDIT_KINDS,
    SEQUENCE_SKILLS,
    canonical_label,
)
from fof_framework.kb.validation import load_shapes, validate_graph
from fof_framework.recognition.sequence.result import CONSOLIDATION_STATES as RESULT_STATES
from fof_framework.recognition.sequence.result import RecognizedSkill
from fof_framework.skill import SkillRegistry

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "shacl"
SHAPES = Namespace("https://w3id.org/fof_framework/shapes#")
SHA = "9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08"

pytestmark = pytest.mark.filterwarnings("ignore:Failed to convert Literal:UserWarning")

SKILLS = (
    RecognizedSkill(0, 100, "move", {"move": 1.5, "press": -0.25}, "consolidated"),
    RecognizedSkill(100, 160, "close_gripper", {}, "symbolic"),
    RecognizedSkill(160, 300, "press", {"press": 0.1 + 0.2, "slide": -1.0e-3}, "preliminary"),
    RecognizedSkill(300, 400, "move", {"move": 2.0}, "consolidated"),
)


def _kb(skills=SKILLS, name: str = "stamping", num_samples: int = 400) -> KnowledgeBase:
    kb = KnowledgeBase()
    kb.add_recognized_task(
        name, skills, data_file="demos/stamping.h5", data_sha256=SHA, num_samples=num_samples
    )
    return kb


def _record(kb: KnowledgeBase, task: str = "stamping") -> list[tuple]:
    return [
        (s.start, s.end, s.label, dict(s.scores), s.state, s.edited)
        for s in kb.recognized_skills(task)
    ]


def _original() -> list[tuple]:
    return [(s.start, s.end, s.label, dict(s.scores), s.state, False) for s in SKILLS]


def _reloaded(kb: KnowledgeBase, tmp_path: Path, name: str = "kb.ttl") -> KnowledgeBase:
    path = tmp_path / name
    kb.save(path)
    fresh = KnowledgeBase()
    fresh.load(path)
    return fresh


def _triples(kb: KnowledgeBase) -> set:
    """Everything the KB holds (to show that a refused edit changed nothing)."""
    return set(kb.backend.triples((None, None, None)))


# ---------------------------------------------------------------- vocabulary


def test_every_sequence_label_maps_to_a_skill_of_the_library() -> None:
    assert tuple(SEQUENCE_SKILLS) == SEQUENCE_LABELS
    names = set(SkillRegistry.default().names())
    assert set(SEQUENCE_SKILLS.values()) <= names
    assert len(set(SEQUENCE_SKILLS.values())) == len(SEQUENCE_SKILLS)  # one-to-one
    assert SEQUENCE_SKILLS["peg_in_hole"] == "insert"
    assert SEQUENCE_SKILLS["slide"] == "press_and_slide"
    assert SEQUENCE_SKILLS["user"] == "hand_over"
    assert CONSOLIDATION_STATES == RESULT_STATES
    assert canonical_label("insert") == "peg_in_hole" and canonical_label("press") == "press"
    with pytest.raises(SequenceError, match="unknown skill label 'contact'"):
        canonical_label("contact")


def test_the_shape_lists_the_skill_classes_of_the_table() -> None:
    """fofsh:RecognizedSkillInstanceShape's sh:in is the table's skill classes."""
    from rdflib.collection import Collection

    shapes = load_shapes()
    kb = KnowledgeBase()
    classes = {str(row["skill"]): str(row["name"]) for row in kb.named_query("skill_library")}
    listed = None
    for prop in shapes.objects(SHAPES.RecognizedSkillInstanceShape, SH.property):
        if shapes.value(prop, SH.path) == FOF.skillType:
            listed = [str(c) for c in Collection(shapes, shapes.value(prop, SH["in"]))]
    assert listed is not None
    assert [classes[c] for c in listed] == list(SEQUENCE_SKILLS.values())
    states = None
    for prop in shapes.objects(SHAPES.RecognizedSkillInstanceShape, SH.property):
        if shapes.value(prop, SH.path) == FOF.consolidationState:
            states = [str(c) for c in Collection(shapes, shapes.value(prop, SH["in"]))]
    assert tuple(states or ()) == CONSOLIDATION_STATES
    kinds = None
    for prop in shapes.objects(SHAPES.SequenceEditShape, SH.property):
        if shapes.value(prop, SH.path) == FOF.editKind:
            kinds = [str(c) for c in Collection(shapes, shapes.value(prop, SH["in"]))]
    assert tuple(kinds or ()) == EDIT_KINDS


def test_the_tbox_documents_the_new_terms() -> None:
    graph = Graph().parse(resources.ontology_file(), format="turtle")
    for local in (
        "RecognizedTask",
        "RecognizedSkillInstance",
        "SequenceEdit",
        "fromDemonstration",
        "demonstratedBy",
        "skillType",
        "consolidationState",
        "editedByUser",
        "dataSha256",
        "hasEdit",
        "editIndex",
        "editKind",
        "editTime",
        "skillsBefore",
        "skillsAfter",
        "undone",
    ):
        term = FOF[local]
        assert graph.value(term, RDFS.label) is not None, local
        assert graph.value(term, RDFS.comment) is not None, local
    assert (FOF.RecognizedSkillInstance, RDFS.subClassOf, FOF.Skill) in graph
    assert (FOF.RecognizedTask, RDFS.subClassOf, FOF.Task) in graph


# ---------------------------------------------------------------- add and read back


def test_a_recognized_sequence_becomes_a_task_and_reads_back(tmp_path: Path) -> None:
    kb = _kb()
    assert kb.recognized_tasks() == [kb.iri("task:stamping#task")]
    steps = kb.recognized_skills("stamping")
    assert [RecognizedSkill.from_dict(s.to_dict()) for s in steps] == list(SKILLS)
    assert [s.skill for s in steps] == ["move", "close_gripper", "press", "move"]
    assert [s.index for s in steps] == [0, 1, 2, 3]
    assert steps[2].scores == {"press": 0.1 + 0.2, "slide": -1.0e-3}
    assert steps[0].best == ("move", 1.5) and steps[1].best is None
    assert str(steps[0].iri).endswith("stamping#step0")
    info = kb.recognized_task_info("stamping")
    assert (info.name, info.data_file, info.data_sha256, info.num_samples) == (
        "stamping",
        "demos/stamping.h5",
        SHA,
        400,
    )
    assert (info.sample_rate, info.demo_index, info.steps, info.edits, info.undone) == (
        50.0,
        0,
        4,
        0,
        0,
    )
    assert kb.validate().conforms, kb.validate()
    assert kb.validate_recognized_task("stamping").conforms
    # the same record after a save and a load (the scores' doubles exactly)
    fresh = _reloaded(kb, tmp_path)
    assert _record(fresh) == _record(kb)
    assert fresh.recognized_task_info("stamping") == info


def test_a_recognized_task_is_a_task_whose_steps_await_their_parameters() -> None:
    kb = _kb()
    assert kb.iri("task:stamping#task") in kb.tasks()
    assert kb.task_steps("task:stamping#task") == []  # no skill type as rdf:type yet
    with pytest.raises(SkillError, match="has 4 steps but only 0"):
        kb.read_task("task:stamping#task")


def test_parameters_attach_to_the_recognized_instance() -> None:
    """The parameterization adds rdf:type <skill type> and fof:hasParameter to the same
    individual: the step becomes executable, the record stays valid, edits stop."""
    kb = _kb()
    step = kb.recognized_skills("stamping")[0].iri
    kb.load_data(
        f"""
        @prefix fof: <https://w3id.org/fof_framework/ontology#> .
        <{step}> a fof:MoveSkill ; fof:hasParameter <{step}_target> .
        <{step}_target> a fof:Parameter ; fof:parameterName "target" ; fof:value fof:world .
        """
    )
    assert kb.validate_recognized_task("stamping").conforms
    assert [s.skill for s in kb.task_steps("task:stamping#task")] == ["move"]
    assert kb.recognized_skills("stamping")[0].label == "move"
    before = _triples(kb)
    with pytest.raises(SequenceError, match=r"skill 0: .* is parameterized already"):
        kb.relabel_skill("stamping", 1, "pick")
    assert _triples(kb) == before
    kb.load_data(f"<{step}> a <https://w3id.org/fof_framework/ontology#PressSkill> .")
    report = kb.validate_recognized_task("stamping")
    assert any("is an instance of the skill type" in v.message for v in report.violations)


def test_mappings_and_skill_names_are_accepted_and_kept_apart_from_contact_segments() -> None:
    kb = KnowledgeBase()
    demo = kb.add_demonstration("demo:stamping/0", data_file="stamping.h5", index=0, num_samples=50)
    kb.add_segment(demo, 10, 20, [("press", 1.0), ("touch", 0.5)])
    kb.add_recognized_task(
        "mapped",
        [
            {"start": 0, "end": 30, "label": "insert", "scores": {"insert": 1.0, "touch": 0.2}},
            {"start": 30, "end": 50, "label": "user", "state": "symbolic"},
        ],
        data_file="stamping.h5",
        data_sha256=SHA.upper(),
        num_samples=50,
        demonstration="demo:stamping/0",
    )
    steps = kb.recognized_skills("mapped")
    assert [(s.label, s.skill, s.state) for s in steps] == [
        ("peg_in_hole", "insert", "consolidated"),
        ("user", "hand_over", "symbolic"),
    ]
    assert steps[0].scores == {"peg_in_hole": 1.0, "touch": 0.2}
    info = kb.recognized_task_info("mapped")
    assert info.demonstration == demo and info.data_sha256 == SHA
    assert [(r.start, r.end) for r in kb.recognition_results(demo)] == [(10, 20)]
    assert kb.validate().conforms, kb.validate()
    with pytest.raises(SequenceError, match="another data file"):
        kb.add_recognized_task(
            "other",
            [{"start": 0, "end": 50, "label": "move"}],
            data_file="else.h5",
            data_sha256=SHA,
            num_samples=50,
            demonstration="demo:stamping/0",
        )


@pytest.mark.parametrize(
    ("skills", "num_samples", "message"),
    [
        ([], 400, "at least one skill"),
        (
            [(0, 100, "move"), (110, 400, "press")],
            400,
            r"skill 1 \(press\) starts at sample 110, "
            r"but skill 0 ends at sample 100 \(a gap\)",
        ),
        ([(0, 100, "move"), (90, 400, "press")], 400, r"\(an overlap\)"),
        ([(5, 400, "move")], 400, "the demonstration starts at sample 0"),
        ([(0, 300, "move")], 400, "ends at sample 300, but the demonstration has 400 samples"),
        ([(0, 500, "move")], 400, "has 400 samples"),
        ([(0, 400, "fly")], 400, "skill 0: unknown skill label 'fly'"),
        ([(0, 400, "move", {}, "final")], 400, "consolidation state 'final'"),
        ([(0, 400, "move", {"move": math.nan})], 400, "not a finite number"),
        ([(0, 400, "move", {"fly": 1.0})], 400, "the score of 'fly' is for no skill type"),
        ([(0, 400, "move", {"insert": 1.0, "peg_in_hole": 2.0})], 400, "scored twice"),
        ([(3, 3, "move")], 400, "0 <= start < end"),
        ([(0.0, 400, "move")], 400, "start must be an integer"),
    ],
)
def test_bad_records_are_refused_and_leave_the_kb_unchanged(
    skills: list, num_samples: int, message: str
) -> None:
    kb = KnowledgeBase()
    before = len(kb)
    records = [
        {"start": s[0], "end": s[1], "label": s[2], "scores": s[3] if len(s) > 3 else {}}
        | ({"state": s[4]} if len(s) > 4 else {})
        for s in skills
    ]
    with pytest.raises(SequenceError, match=message):
        kb.add_recognized_task(
            "bad", records, data_file="d.h5", data_sha256=SHA, num_samples=num_samples
        )
    assert len(kb) == before and kb.recognized_tasks() == []


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"name": "2fast"}, "must start with a letter"),
        ({"data_sha256": "abc"}, "64 hexadecimal digits"),
        ({"data_sha256": None}, "64 hexadecimal digits"),
        ({"data_file": ""}, "data_file must be a non-empty string"),
        ({"sample_rate": 0.0}, "sample_rate must be a positive"),
    ],
)
def test_bad_arguments_are_refused(changes: dict, message: str) -> None:
    kb = KnowledgeBase()
    arguments = {"data_file": "d.h5", "data_sha256": SHA, "num_samples": 400} | {
        k: v for k, v in changes.items() if k != "name"
    }
    with pytest.raises(SequenceError, match=message):
        kb.add_recognized_task(changes.get("name", "ok"), SKILLS, **arguments)
    assert kb.recognized_tasks() == []


def test_a_task_name_is_used_once() -> None:
    kb = _kb()
    with pytest.raises(SequenceError, match="already exists"):
        kb.add_recognized_task(
            "stamping", SKILLS, data_file="d.h5", data_sha256=SHA, num_samples=400
        )


def test_unknown_tasks_are_named_with_the_known_ones() -> None:
    kb = _kb()
    with pytest.raises(UnknownEntityError, match=r"no recognized task 'stamp'.*tasks: stamping"):
        kb.recognized_skills("stamp")
    assert kb.recognized_skills("task:stamping#task") == kb.recognized_skills("stamping")


# ---------------------------------------------------------------- edits


def test_relabel_keeps_bounds_and_scores_and_marks_the_skill_edited() -> None:
    kb = _kb()
    edit = kb.relabel_skill("stamping", 2, "slide")
    assert (edit.index, edit.kind, edit.undone) == (0, "relabel", False)
    assert edit.description == "relabel skill 2 from press to slide"
    step = kb.recognized_skills("stamping")[2]
    assert (step.start, step.end, step.label, step.skill) == (160, 300, "slide", "press_and_slide")
    assert (step.state, step.edited) == ("consolidated", True)
    assert step.scores == SKILLS[2].scores
    kb.relabel_skill("stamping", 2, "insert")  # a skill name stands for its label
    assert kb.recognized_skills("stamping")[2].label == "peg_in_hole"
    with pytest.raises(SequenceError, match="skill 2: is peg_in_hole already"):
        kb.relabel_skill("stamping", 2, "peg_in_hole")


@pytest.mark.parametrize(
    ("index", "into", "bounds", "taker"),
    [
        (1, "previous", [(0, 160), (160, 300), (300, 400)], 0),
        (1, "next", [(0, 100), (100, 300), (300, 400)], 1),
        (0, "previous", [(0, 160), (160, 300), (300, 400)], 0),  # the first goes to the next
        (3, "next", [(0, 100), (100, 160), (160, 400)], 2),  # the last goes to the previous
    ],
)
def test_delete_gives_the_samples_to_a_neighbour(
    index: int, into: str, bounds: list, taker: int
) -> None:
    kb = _kb()
    kb.delete_skill("stamping", index, into=into)  # type: ignore[arg-type]
    steps = kb.recognized_skills("stamping")
    assert [(s.start, s.end) for s in steps] == bounds
    assert steps[taker].edited and steps[taker].scores == {}
    assert sum(s.edited for s in steps) == 1
    assert kb.validate_recognized_task("stamping").conforms


def test_merge_and_split() -> None:
    kb = _kb()
    merged = kb.merge_skills("stamping", 1)
    assert merged.description == (
        "merge skills 1 (close_gripper [100, 160)) and 2 (press [160, 300)) into "
        "close_gripper [100, 300)"
    )
    kb.merge_skills("stamping", 0, label="press")
    assert [(s.start, s.end, s.label) for s in kb.recognized_skills("stamping")] == [
        (0, 300, "press"),
        (300, 400, "move"),
    ]
    kb.split_skill("stamping", 0, 120, label="slide")
    kb.split_skill("stamping", 0, 60)
    assert [(s.start, s.end, s.label, s.edited) for s in kb.recognized_skills("stamping")] == [
        (0, 60, "press", True),
        (60, 120, "press", True),
        (120, 300, "slide", True),
        (300, 400, "move", False),
    ]
    assert [e.kind for e in kb.edit_history("stamping")] == ["merge", "merge", "split", "split"]


INVALID_EDITS = [
    (
        lambda kb: kb.relabel_skill("stamping", 4, "move"),
        "there is no skill 4; the task has "
        r"4 skill\(s\), indices 0..3",
    ),
    (lambda kb: kb.relabel_skill("stamping", -1, "move"), "there is no skill -1"),
    (lambda kb: kb.relabel_skill("stamping", True, "move"), "skill index must be an integer"),
    (lambda kb: kb.relabel_skill("stamping", 0, "contact"), "skill 0: unknown skill label"),
    (lambda kb: kb.merge_skills("stamping", 3), "skill 3: is the last skill"),
    (lambda kb: kb.merge_skills("stamping", 0, label="fly"), "unknown skill label 'fly'"),
    (
        lambda kb: kb.split_skill("stamping", 1, 100),
        r"cannot split close_gripper \[100, "
        r"160\) at sample 100; the split sample must lie strictly inside, 101..159",
    ),
    (lambda kb: kb.split_skill("stamping", 1, 160), "strictly inside"),
    (lambda kb: kb.split_skill("stamping", 1, 130.5), "split sample must be an integer"),
    (lambda kb: kb.delete_skill("stamping", 9), "there is no skill 9"),
    (lambda kb: kb.delete_skill("stamping", 0, into="up"), "into must be 'previous' or"),
    (lambda kb: kb.undo("stamping"), "task 'stamping' has no edit to undo"),
    (lambda kb: kb.redo("stamping"), "task 'stamping' has no undone edit to redo"),
]


def test_invalid_edits_name_task_and_index_and_change_nothing() -> None:
    kb = _kb()
    before = _triples(kb)
    for edit, message in INVALID_EDITS:
        with pytest.raises(SequenceError, match=message) as raised:
            edit(kb)
        assert "task 'stamping'" in str(raised.value)
        assert _triples(kb) == before, message


def test_the_only_skill_cannot_be_deleted_and_a_one_sample_skill_not_split() -> None:
    kb = _kb([RecognizedSkill(0, 1, "move")], name="tiny", num_samples=1)
    with pytest.raises(SequenceError, match="is the task's only skill"):
        kb.delete_skill("tiny", 0)
    with pytest.raises(SequenceError, match="is one sample long"):
        kb.split_skill("tiny", 0, 0)


def test_an_edit_the_shapes_refuse_is_rolled_back(tmp_path: Path) -> None:
    """A hand-written record without the data file's hash: the Python checks pass, the
    SHACL validation of the edit does not, and nothing changes."""
    kb = _kb()
    path = tmp_path / "kb.ttl"
    kb.save(path)
    text = path.read_text()
    assert f'fof:dataSha256 "{SHA}" ;' in text
    path.write_text(text.replace(f'fof:dataSha256 "{SHA}" ;', ""))
    broken = KnowledgeBase()
    broken.load(path)
    assert broken.recognized_task_info("stamping").data_sha256 is None
    before = _triples(broken)
    with pytest.raises(InvalidWorldError, match="needs exactly one fof:dataSha256"):
        broken.relabel_skill("stamping", 0, "pick")
    assert _triples(broken) == before


# ---------------------------------------------------------------- undo and redo


def test_undo_and_redo_work_across_save_and_load(tmp_path: Path) -> None:
    kb = _kb()
    kb.relabel_skill("stamping", 0, "pick")
    kb.split_skill("stamping", 2, 200, label="slide")
    after = _record(kb)
    kb = _reloaded(kb, tmp_path, "1.ttl")  # another process
    assert [e.kind for e in kb.edit_history("stamping")] == ["relabel", "split"]
    undone = kb.undo("stamping")
    assert (undone.index, undone.kind, undone.undone) == (1, "split", True)
    kb = _reloaded(kb, tmp_path, "2.ttl")
    kb.undo("stamping")
    assert _record(kb) == _original()
    assert [e.undone for e in kb.edit_history("stamping")] == [True, True]
    assert kb.recognized_task_info("stamping").undone == 2
    with pytest.raises(SequenceError, match="no edit to undo"):
        kb.undo("stamping")
    kb = _reloaded(kb, tmp_path, "3.ttl")
    assert kb.redo("stamping").kind == "relabel"
    assert kb.redo("stamping").kind == "split"
    assert _record(kb) == after
    assert kb.validate().conforms


def test_a_new_edit_discards_the_undone_ones() -> None:
    kb = _kb()
    kb.relabel_skill("stamping", 0, "pick")
    kb.relabel_skill("stamping", 1, "pick")
    kb.undo("stamping")
    kb.merge_skills("stamping", 2)
    history = kb.edit_history("stamping")
    assert [(e.index, e.kind, e.undone) for e in history] == [
        (0, "relabel", False),
        (1, "merge", False),
    ]
    with pytest.raises(SequenceError, match="no undone edit to redo"):
        kb.redo("stamping")
    kb.undo("stamping")
    kb.undo("stamping")
    assert _record(kb) == _original()


def test_undo_refuses_a_task_changed_outside_its_history(tmp_path: Path) -> None:
    kb = _kb()
    kb.relabel_skill("stamping", 0, "pick")
    path = tmp_path / "kb.ttl"
    kb.save(path)
    text = path.read_text()
    assert text.count("fof:skillType fof:PickSkill") == 1
    path.write_text(text.replace("fof:skillType fof:PickSkill", "fof:skillType fof:PlaceSkill"))
    edited = KnowledgeBase()
    edited.load(path)
    before = _triples(edited)
    with pytest.raises(SequenceError, match="changed outside its edit history since edit 0"):
        edited.undo("stamping")
    assert _triples(edited) == before


_EDITS = settings(
    max_examples=6,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def _random_edit(kb: KnowledgeBase, data: st.DataObject) -> None:
    """One valid edit of task 'stamping', drawn from what its skills allow now."""
    steps = kb.recognized_skills("stamping")
    n = len(steps)
    kinds = ["relabel"] + (["delete", "merge"] if n > 1 else [])
    kinds += ["split"] if any(len(s) > 1 for s in steps) else []
    kind = data.draw(st.sampled_from(kinds))
    if kind == "relabel":
        i = data.draw(st.integers(0, n - 1))
        label = data.draw(st.sampled_from([x for x in SEQUENCE_LABELS if x != steps[i].label]))
        kb.relabel_skill("stamping", i, label)
    elif kind == "delete":
        into = data.draw(st.sampled_from(["previous", "next"]))
        kb.delete_skill("stamping", data.draw(st.integers(0, n - 1)), into=into)
    elif kind == "merge":
        label = data.draw(st.one_of(st.none(), st.sampled_from(SEQUENCE_LABELS)))
        kb.merge_skills("stamping", data.draw(st.integers(0, n - 2)), label=label)
    else:
        i = data.draw(st.sampled_from([s.index for s in steps if len(s) > 1]))
        at = data.draw(st.integers(steps[i].start + 1, steps[i].end - 1))
        label = data.draw(st.one_of(st.none(), st.sampled_from(SEQUENCE_LABELS)))
        kb.split_skill("stamping", i, at, label=label)


@_EDITS
@given(st.integers(1, 4), st.data())
def test_any_valid_edits_followed_by_as_many_undos_give_the_original(
    count: int, data: st.DataObject
) -> None:
    kb = _kb()
    states = [_record(kb)]
    for _ in range(count):
        _random_edit(kb, data)
        states.append(_record(kb))
    text = kb.abox().serialize(format="fof-turtle")  # as kb.save writes it, for a later process
    kb = KnowledgeBase()
    kb.load_data(text)
    for expected in reversed(states[:-1]):
        kb.undo("stamping")
        assert _record(kb) == expected
    assert _record(kb) == _original()
    for expected in states[1:]:
        kb.redo("stamping")
        assert _record(kb) == expected


# ---------------------------------------------------------------- SHACL


@cache
def _sequence_shapes() -> Graph:
    return load_shapes(
        [p for p in resources.shapes_files() if p.name in ("recognition.ttl", "sequences.ttl")]
    )


@cache
def _schema() -> Graph:
    """The class hierarchy and skill names of the TBox with the skill library."""
    graph = Graph()
    for triple in KnowledgeBase().abox(include_builtin=True):
        if triple[1] in (RDFS.subClassOf, FOF.skillName):
            graph.add(triple)
    return graph


NATIVE_SHAPES = (
    SHAPES.SegmentShape,
    SHAPES.SkillScoreShape,
    SHAPES.RecognizedTaskShape,
    SHAPES.RecognizedSkillInstanceShape,
)


def test_the_constraints_of_growing_recognition_shapes_have_native_evaluators() -> None:
    shapes = load_shapes()
    for shape in NATIVE_SHAPES:
        constraints = list(shapes.objects(shape, SH.sparql))
        assert constraints, shape
        for constraint in constraints:
            select = str(shapes.value(constraint, SH.select))
            assert solver_for(shape, select) is not None, (
                f"{shape}: no native evaluator for {query_digest(select)[:16]}:\n{select}"
            )


def _fixture(name: str) -> Graph:
    graph = Graph()
    graph += _schema()
    graph.parse(FIXTURES / name, format="turtle")
    return graph


@pytest.mark.parametrize(
    "fixture",
    sorted(
        p.name for p in FIXTURES.glob("*.ttl") if p.name.startswith(("sequence_", "recognition_"))
    ),
)
def test_native_evaluators_give_pyshacls_report_on_the_fixtures(fixture: str) -> None:
    graph = _fixture(fixture)
    shapes = _sequence_shapes()
    assert validate_graph(graph, shapes) == validate_graph(graph, shapes, native=False)


@pytest.mark.parametrize(
    ("fixture", "focus", "message"),
    [
        ("sequence_fail_gap.ttl", "seq", "without gaps or overlaps"),
        ("sequence_fail_overlap.ttl", "seq", "ends at sample 150; the segments must tile"),
        ("sequence_fail_unknown_state.ttl", "seq_step2", "fof:consolidationState"),
        ("sequence_fail_outside_demo.ttl", "seq_step2", "[320, 420), outside the 400 samples"),
        ("sequence_fail_no_hash.ttl", "seq", "needs exactly one fof:dataSha256"),
    ],
)
def test_pyshacl_reports_broken_records_with_the_shapes_message(
    fixture: str, focus: str, message: str
) -> None:
    """pySHACL itself (no native evaluators) names the broken part."""
    report = validate_graph(_fixture(fixture), _sequence_shapes(), native=False)
    assert not report.conforms
    assert any(
        v.focus_node == f"http://example.org/fixture#{focus}" and message in v.message
        for v in report.violations
    ), str(report)
    assert validate_graph(_fixture("sequence_pass.ttl"), _sequence_shapes(), native=False).conforms


_NUMBERS = (
    Literal(0),
    Literal(1),
    Literal(150),
    Literal(320),
    Literal(400),
    Literal(401),
    Literal(2.0),
    Literal("x"),
    Literal("1", datatype=XSD.decimal),
    Literal("abc", datatype=XSD.integer),
)
_MUTATED = (
    FOF.startSample,
    FOF.endSample,
    FOF.stepIndex,
    FOF.editIndex,
    FOF.numSamples,
    FOF.rank,
)


@settings(
    max_examples=10,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(st.integers(0, 2**32 - 1))
def test_native_evaluators_give_pyshacls_report_on_broken_records(seed: int) -> None:
    """A valid record with random triples dropped, numbers replaced, flags flipped and
    skill types swapped: the two reports agree."""
    rng = random.Random(seed)
    record = Graph().parse(FIXTURES / "sequence_pass.ttl", format="turtle")
    kept = Graph()
    kept += _schema()
    types = [FOF.MoveSkill, FOF.PressSkill, FOF.TouchSkill, FOF.ContactSkill, FOF.world]
    for s, p, o in record:
        roll = rng.random()
        if roll < 0.08:
            continue
        if p in _MUTATED and roll < 0.35:
            o = rng.choice(_NUMBERS)
        elif p == FOF.undone and roll < 0.5:
            o = Literal(rng.random() < 0.5)
        elif p in (FOF.skillType, FOF.forSkill, FOF.recognizedSkill) and roll < 0.4:
            o = rng.choice(types)
        elif p == FOF.fromDemonstration and roll < 0.2:
            o = URIRef("http://example.org/fixture#elsewhere")
        kept.add((s, p, o))
        if roll > 0.97:  # a duplicate value
            kept.add((s, p, rng.choice(_NUMBERS)))
    if rng.random() < 0.3:
        kept.add((URIRef("http://example.org/fixture#seq_step1"), RDF.type, FOF.MoveSkill))
    shapes = _sequence_shapes()
    assert validate_graph(kept, shapes) == validate_graph(kept, shapes, native=False)


def test_a_long_recognized_task_validates_and_edits() -> None:
    """120 skills: the tiling constraints hold over a long task, and an edit re-validates
    it (how long that takes is benchmark business, not a test's)."""
    skills = [
        RecognizedSkill(10 * i, 10 * i + 10, ("move", "press", "pick")[i % 3], {"move": 0.5})
        for i in range(120)
    ]
    kb = _kb(skills, name="long", num_samples=1200)
    kb.relabel_skill("long", 100, "slide")
    assert kb.recognized_skills("long")[100].label == "slide"
    kb.load_data(
        f"""
        @prefix fof: <https://w3id.org/fof_framework/ontology#> .
        <{kb.recognized_skills("long")[90].segment}> fof:startSample 899 .
        """
    )
    lines = "\n".join(kb.validate_recognized_task("long").lines())
    assert "without gaps or overlaps" in lines
