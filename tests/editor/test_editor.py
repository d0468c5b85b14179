"""TaskEditor: options in the anticipated world, edits, undo/redo, validation, saving."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fof_framework.editor import EditorError, TaskEditor
from fof_framework.kb import KnowledgeBase
from fof_framework.kb.taskfiles import load_task
from fof_framework.resources import example_workcell
from fof_framework.tasks import OutputRef, Ref, SkillRelation, StepSpec, TaskSpec, load_task_yaml

from ..conftest import REPO

PICK = {"object": "vw:HousingDesign", "storage": "vw:housing_storage"}


def names(editor: TaskEditor, options) -> list[str]:
    return [editor.show(v) for v in options.values]


@pytest.fixture
def editor(kb: KnowledgeBase) -> TaskEditor:
    return TaskEditor(kb, TaskSpec("edited", (), workcell=str(example_workcell())))


def test_options_follow_the_earlier_steps(editor: TaskEditor) -> None:
    before = names(editor, editor.options(0, "artifact", skill="pick"))
    assert "vw:housing_1" in before and "vw:robot" not in before and "vw:gripper" not in before
    assert names(editor, editor.options(0, "tool", skill="equip_device")) == ["vw:gripper"]
    editor.append("pick", {"artifact": "vw:housing_1"})
    # housing_1 is in the gripper after step 0: not offered for a second pick
    assert "vw:housing_1" not in names(editor, editor.options(1, "artifact", skill="pick"))
    # its place became free; places offered for the held housing only
    assert names(editor, editor.options(1, "place", skill="place")) == [
        "vw:hs_place_1",
        "vw:hs_place_3",
        "vw:hs_place_5",
    ]
    editor.append("place", {"storage": "vw:housing_storage", "place": "vw:hs_place_3"})
    editor.append("pick", PICK)  # housing_2 now, the next one
    assert "vw:hs_place_3" not in names(editor, editor.options(3, "place", skill="place"))
    # step 1 still sees the world before it
    assert "vw:hs_place_3" in names(editor, editor.options(1, "place"))


def test_output_references_are_symbolic(editor: TaskEditor) -> None:
    editor.append("pick", PICK)
    editor.append("place", {"storage": "vw:housing_storage"})
    editor.append("move", {"target": OutputRef(1, "placed_at")})
    options = editor.options(2, "target")
    assert options.current == OutputRef(1, "placed_at")
    assert (
        editor.show(Ref(str(options.resolved))) == "vw:hs_place_1"
    )  # place 1 is free after the pick
    assert "comes from step 1" in options.note()
    assert OutputRef(0, "picked_artifact") in options.references
    with pytest.raises(EditorError, match=r"step 2 .move., parameter 'target'.*not an earlier"):
        editor.set_param(2, "target", {"from_step": 2, "output": "placed_at"})


def test_a_touch_is_anticipated_as_the_kb_believes(kb: KnowledgeBase) -> None:
    spec = load_task(REPO / "tasks" / "touch_and_pick.yaml")
    editor = TaskEditor(kb, spec)
    options = editor.options(1, "artifact")
    assert options.current == OutputRef(0, "touched_artifact")
    assert editor.show(Ref(str(options.resolved))) == "vw:housing_1"  # first on the row
    after_pick = editor.options(2, "place")
    assert "vw:hs_place_1" in [editor.show(Ref(str(v))) for v in after_pick.values]
    assert editor.validate().ok


def test_an_output_only_the_run_measures_makes_the_world_approximate(
    kb: KnowledgeBase,
) -> None:
    measured = StepSpec("press", {"target": Ref(str(kb.iri("vw:paper")))})
    wired = StepSpec(
        "move", {"target": Ref(str(kb.iri("vw:table"))), "height_offset": OutputRef(0, "max_force")}
    )
    editor = TaskEditor(kb, TaskSpec("measured", (measured, wired)))
    options = editor.options(1, "height_offset")
    assert options.current == OutputRef(0, "max_force")
    assert options.resolved is None and "comes from step 0" in options.note()


def test_invalid_value_is_refused_and_the_task_unchanged(editor: TaskEditor) -> None:
    editor.append("pick", PICK)
    editor.append("place", {"storage": "vw:housing_storage", "place": "vw:hs_place_3"})
    before = editor.task
    with pytest.raises(EditorError) as caught:
        editor.set_param(1, "place", "vw:hs_place_2")  # occupied by housing_2
    message = str(caught.value)
    assert "step 1 (place), parameter 'place'" in message
    assert "vw:hs_place_2" in message and "vw:hs_place_1, vw:hs_place_3, vw:hs_place_5" in message
    assert (caught.value.step, caught.value.skill, caught.value.parameter) == (1, "place", "place")
    with pytest.raises(EditorError, match=r"expects float"):
        editor.set_param(1, "velocity_scale", "fast")
    with pytest.raises(EditorError, match=r"no parameter 'colour'"):
        editor.set_param(1, "colour", 1)
    with pytest.raises(EditorError, match=r"does not fit.*holds vw:housing_1"):
        editor.insert(1, "pick", {"object": "vw:BoxDesign"})
    assert editor.task == before and len(editor.history) == 2


def test_options_for_a_missing_step_say_which_steps_exist(editor: TaskEditor) -> None:
    editor.append("pick", PICK)
    with pytest.raises(EditorError, match=r"has steps 0..0; there is no step 5"):
        editor.options(5, "object")
    with pytest.raises(EditorError, match=r"a new step can go at 0..1"):
        editor.options(3, "object", skill="pick")
    with pytest.raises(EditorError, match=r"no parameter 'size'"):
        editor.options(0, "size")


def test_move_delete_duplicate_renumber_references(editor: TaskEditor) -> None:
    editor.append("pick", PICK)
    editor.append("place", {"storage": "vw:housing_storage"})
    editor.append("move", {"target": OutputRef(1, "placed_at")})
    editor.insert(0, "move", {"target": "vw:table"})
    assert editor.steps[3].params["target"] == OutputRef(2, "placed_at")
    editor.duplicate(0)
    assert [s.skill for s in editor.steps] == ["move", "move", "pick", "place", "move"]
    assert editor.steps[4].params["target"] == OutputRef(3, "placed_at")
    editor.move(0, 4)
    assert editor.steps[3].params["target"] == OutputRef(2, "placed_at")
    with pytest.raises(EditorError, match=r"takes output 'placed_at' of step 2.*deleted"):
        editor.delete(2)
    with pytest.raises(EditorError, match=r"at 3, not before it"):
        editor.move(2, 3)
    deleted = editor.delete(4)
    assert deleted.skill == "move" and len(editor.steps) == 4
    # a move that breaks the world is accepted; validate says why
    editor.move(2, 0)
    problems = editor.validate().problems
    assert problems and problems[0].step == 0 and "holds nothing" in problems[0].message


def test_edits_keep_the_relation_tree_a_causal_tree(kb: KnowledgeBase) -> None:
    """Relation parents (thesis Algorithm 5) are renumbered like output references; a
    deleted parent hands its children to its own parent with the composed translation;
    a parent cannot move behind its child (Eq. 6.4)."""
    table = {"target": "vw:table"}
    steps = (
        StepSpec("move", table, relation=SkillRelation(None, (0.5, 0.0, 1.0))),
        StepSpec("move", table, relation=SkillRelation(0, (0.0, 0.1, 0.0))),
        StepSpec("move", table, relation=SkillRelation(1, (0.0, 0.0, -0.2))),
    )
    editor = TaskEditor(kb, TaskSpec("related", steps, workcell=str(example_workcell())))
    editor.insert(0, "move", table)
    assert [s.relation and s.relation.parent for s in editor.steps[2:]] == [1, 2]
    with pytest.raises(EditorError, match=r"hangs from step 2 .* at 3, not before it"):
        editor.move(2, 3)
    editor.delete(2)
    assert editor.steps[2].relation == SkillRelation(1, (0.0, 0.1, -0.2))
    editor.delete(1)
    assert editor.steps[1].relation == SkillRelation(None, (0.5, 0.1, 0.8))
    editor.undo()
    editor.undo()
    editor.undo()
    assert editor.steps == steps


def test_undo_redo(editor: TaskEditor) -> None:
    original = editor.task
    editor.append("pick", PICK)
    editor.set_param(0, "velocity_scale", 0.2)
    editor.set_label(0, "Take one")
    assert editor.undo() == "label step 0 (pick) 'Take one'"
    assert editor.steps[0].label is None and editor.can_redo()
    assert editor.redo() == "label step 0 (pick) 'Take one'"
    assert editor.steps[0].label == "Take one"
    while editor.can_undo():
        editor.undo()
    assert editor.task == original
    with pytest.raises(EditorError, match=r"nothing to undo"):
        editor.undo()
    editor.redo()
    editor.append("move", {"target": "vw:table"})
    assert not editor.can_redo()  # a new edit drops the redo stack


def test_relabel_keeps_fitting_parameters_and_marks_the_origin(kb: KnowledgeBase) -> None:
    from fof_framework.tasks import DemonstrationOrigin, RankedSkill

    origin = DemonstrationOrigin(
        "demo.h5", 0, 10, 90, "press", (RankedSkill("press", 1.0), RankedSkill("move", 0.2))
    )
    spec = TaskSpec(
        "t", (StepSpec("press", {"target": Ref(str(kb.iri("vw:ink_pad")))}, None, origin),)
    )
    editor = TaskEditor(kb, spec)
    editor.relabel(0, "move")
    step = editor.steps[0]
    assert step.skill == "move" and step.params["target"] == spec.steps[0].params["target"]
    assert step.origin is not None and step.origin.edited
    with pytest.raises(EditorError, match=r"missing required parameter.*mechanism"):
        editor.relabel(0, "turn")
    editor.undo()
    assert editor.task == spec


def test_save_yaml_round_trip_and_ttl_validates(editor: TaskEditor, tmp_path: Path) -> None:
    editor.append("pick", PICK, label="Take the next housing")
    editor.append("place", {"storage": "vw:housing_storage", "velocity_scale": 0.3})
    editor.append("move", {"target": {"from_step": 1, "output": "placed_at"}})
    assert editor.validate(shacl=True).ok
    yaml_path = editor.save(tmp_path / "t.yaml")
    assert load_task_yaml(yaml_path) == editor.task
    ttl_path = editor.save(tmp_path / "t.ttl")
    assert load_task(ttl_path).steps == editor.task.steps
    world = KnowledgeBase()
    world.load(example_workcell())
    world.load(ttl_path)
    assert world.validate().conforms


def test_add_from_demonstration_inserts_the_steps_as_one_edit(
    editor: TaskEditor, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The wiring only: the parameterization itself is tested with its module."""
    from types import SimpleNamespace

    import fof_framework.parameterization as parameterization
    from fof_framework.tasks import DemonstrationOrigin

    calls = []
    origin = DemonstrationOrigin("demo.h5", 2, 0, 50, "move")
    found = [
        SimpleNamespace(
            step=StepSpec("pick", {"object": Ref(str(editor.kb.iri("vw:BoxDesign")))}, None, origin)
        ),
        SimpleNamespace(
            step=StepSpec("move", {"target": OutputRef(0, "picked_artifact")}, None, origin)
        ),
    ]

    def fake(demo, kb, *, file=None, index=None, skill=None):
        calls.append((demo, file, index, kb.held_artifact("vw:gripper")))
        return found

    monkeypatch.setattr(parameterization, "steps_from_demonstration", fake)
    editor.append("move", {"target": "vw:table"})
    editor.append("move", {"target": "vw:housing_storage"})
    added = editor.add_from_demonstration(
        "DEMO", file="demo.h5", index=2, position=1, whole_task=False
    )
    assert added == [1, 2]
    assert calls == [("DEMO", "demo.h5", 2, None)]
    assert [s.skill for s in editor.steps] == ["move", "pick", "move", "move"]
    assert editor.steps[2].params["target"] == OutputRef(1, "picked_artifact")  # shifted
    assert editor.steps[1].origin == origin
    assert editor.history[-1] == "add 2 step(s) from demo.h5 #2 at 1"
    editor.undo()
    assert [s.skill for s in editor.steps] == ["move", "move"]


def test_the_kb_is_given_back_unchanged(kb: KnowledgeBase) -> None:
    before = len(kb)
    with TaskEditor(kb, TaskSpec("t", ())) as editor:
        editor.append("pick", PICK)
        editor.options(1, "place", skill="place")
        assert kb.held_artifact("vw:gripper") is not None  # the world before step 1
    assert kb.held_artifact("vw:gripper") is None and len(kb) == before


EDITS = st.lists(
    st.tuples(
        st.sampled_from(["append", "insert", "delete", "move", "duplicate", "set", "label"]),
        st.integers(0, 4),
        st.integers(0, 4),
    ),
    max_size=8,
)


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(edits=EDITS)
def test_undo_of_any_edit_sequence_restores_the_original(kb: KnowledgeBase, edits) -> None:
    original = TaskSpec(
        "prop",
        (
            StepSpec("pick", {k: Ref(str(kb.iri(v))) for k, v in PICK.items()}),
            StepSpec("place", {"storage": Ref(str(kb.iri("vw:housing_storage")))}),
            StepSpec("move", {"target": OutputRef(1, "placed_at")}),
        ),
    )
    editor = TaskEditor(kb, original)
    states = [editor.task]
    for kind, i, j in edits:
        try:
            if kind == "append":
                editor.append("move", {"target": "vw:table", "height_offset": 0.1 * (i + 1)})
            elif kind == "insert":
                editor.insert(i, "move", {"target": "vw:housing_storage"})
            elif kind == "delete":
                editor.delete(i)
            elif kind == "move":
                editor.move(i, j)
            elif kind == "duplicate":
                editor.duplicate(i)
            elif kind == "set":
                editor.set_param(i, "velocity_scale", 0.1 * (j + 1))
            else:
                editor.set_label(i, f"label {j}")
        except EditorError:
            assert editor.task == states[-1]  # a refused edit changes nothing
            continue
        states.append(editor.task)
    assert len(editor.history) == len(states) - 1
    while editor.can_undo():
        editor.undo()
        states.pop()
        assert editor.task == states[-1]
    assert editor.task == original
    editor.close()
