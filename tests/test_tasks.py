"""Task files: YAML ↔ TTL round trips, and clear errors for bad task files."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rdflib import Graph
from rdflib.compare import isomorphic

from fof_framework.kb import SkillError
from fof_framework.kb.taskfiles import check_task, load_task, save_task
from fof_framework.resources import shipped_dir
from fof_framework.skill import SkillRegistry
from fof_framework.tasks import (
    OutputRef,
    Ref,
    SkillRelation,
    StepSpec,
    TaskFileError,
    TaskSpec,
    default_prefixes,
    expand_iri,
    parse_task_yaml,
    task_to_yaml,
    used_prefixes,
)

TASKS = shipped_dir("tasks")
TASK_FILES = sorted(p for p in TASKS.iterdir() if p.suffix in (".yaml", ".yml", ".ttl"))


@pytest.mark.parametrize("path", TASK_FILES, ids=lambda p: p.name)
def test_every_shipped_task_loads_and_validates(path: Path, validated) -> None:
    spec = load_task(path)
    kb = check_task(spec, path)
    validated(kb, str(path))


def test_yaml_and_ttl_forms_of_the_example_agree() -> None:
    assert load_task(TASKS / "pick_and_place_housing.yaml") == load_task(
        TASKS / "pick_and_place_housing.ttl"
    )


@pytest.mark.parametrize(
    "path", [p for p in TASK_FILES if p.suffix == ".yaml"], ids=lambda p: p.name
)
def test_yaml_ttl_yaml_round_trip(path: Path, tmp_path: Path) -> None:
    spec = load_task(path)
    ttl = tmp_path / "task.ttl"
    save_task(spec, ttl)
    assert load_task(ttl) == spec
    again = tmp_path / "task.yaml"
    save_task(load_task(ttl), again)
    assert load_task(again) == spec


@pytest.mark.parametrize(
    "path", [p for p in TASK_FILES if p.suffix == ".ttl"], ids=lambda p: p.name
)
def test_ttl_yaml_ttl_round_trip_is_isomorphic(path: Path, tmp_path: Path) -> None:
    yaml_file = tmp_path / "task.yaml"
    save_task(load_task(path), yaml_file)
    ttl = tmp_path / "task.ttl"
    save_task(load_task(yaml_file), ttl)
    assert isomorphic(Graph().parse(path), Graph().parse(ttl))


def test_extra_prefixes_survive_round_trip(tmp_path: Path) -> None:
    text = """
task: custom
prefixes: {ex: "http://example.org/cell#"}
steps:
  - skill: move
    params: {target: ex:spot, height_offset: 0.2}
"""
    spec = parse_task_yaml(text, SkillRegistry.default())
    assert spec.steps[0].params["target"] == Ref("http://example.org/cell#spot")
    ttl = tmp_path / "custom.ttl"
    save_task(spec, ttl)
    assert load_task(ttl) == spec
    assert "ex:spot" in task_to_yaml(load_task(ttl))


BAD_TASKS = [
    ("task: t\nsteps: [\n", "malformed YAML", None),
    ("", "empty task file", None),
    ("- just\n- a list\n", "must be a mapping", 1),
    ("task: t\nsteps: []\ncolour: red\n", "unknown key 'colour'", 3),
    ("task: t\n", "missing required key 'steps'", 1),
    ("task: 3\nsteps: []\n", "'task' must be a string", 1),
    ("task: t\nsteps:\n  - skill: fly\n", "unknown skill 'fly'", 3),
    ("task: t\nsteps:\n  - skil: pick\n", "unknown key 'skil'", 3),
    ("task: t\nsteps:\n  - skill: place\n", "missing required parameter\\(s\\) storage", 3),
    (
        "task: t\nsteps:\n  - skill: pick\n    params:\n      object: vw:HousingDesign\n"
        "      speed: 2\n",
        "no parameter 'speed'",
        6,
    ),
    (
        "task: t\nsteps:\n  - skill: pick\n    params:\n      object: vw:HousingDesign\n"
        "      velocity_scale: fast\n",
        "expects float, got str",
        6,
    ),
    ("task: t\nsteps:\n  - skill: pick\n    params:\n      object: 12\n", "expects an IRI", 5),
    ("task: t\nsteps:\n  - skill: pick\n    params:\n      object: zz:x\n", "prefixes", 5),
    ("task: t\nsteps: []\nsteps: []\n", "duplicate key 'steps'", 3),
    ("task: !!python/object:os.system ls\nsteps: []\n", "malformed YAML", 1),
    (
        "task: t\nsteps:\n  - skill: pick\n    params:\n      object: vw:HousingDesign\n"
        "      velocity_scale: .nan\n",
        "expects a finite number, got nan",
        6,
    ),
    (
        "task: t\nsteps:\n  - skill: pick\n    params:\n      object: vw:HousingDesign\n"
        "      velocity_scale: -.inf\n",
        "expects a finite number, got -inf",
        6,
    ),
    (
        "task: t\nsteps:\n  - skill: pick\n    params:\n      object: vw:HousingDesign\n"
        f"      velocity_scale: {'x' * 400}\n",
        r"expects float, got str 'x{30,}\.\.\.x+'$",
        6,
    ),
    (
        "task: t\nsteps:\n  - skill: pick\n    params:\n      object: vw:HousingDesign\n"
        f"      velocity_scale: {'9' * 400}\n",
        "expects a finite number, got an integer of 400 digits",
        6,
    ),
]


def _alias_bomb(levels: int = 9) -> str:
    anchors = "&a0 [x, x, x, x, x, x, x, x, x]" + "".join(
        f", &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, levels + 1)
    )
    return (
        f"task: t\nlabel: [{anchors}]\nsteps:\n  - skill: press\n    params:\n"
        f"      force: *a{levels}\n"
    )


BAD_TASKS += [
    (_alias_bomb(), "YAML aliases expand to 8.34e\\+09 nodes, more than 1,000,000", None),
    (
        "task: t\nsteps:\n  - skill: press\n    params:\n      force: &x [1, *x]\n",
        "a YAML alias refers to a node that contains it",
        None,
    ),
    (
        f"task: t\nsteps:\n  - skill: press\n    params:\n      force: {'9' * 5000}\n",
        "malformed YAML: cannot read this value \\(Exceeds the limit",
        5,
    ),
]


@pytest.mark.parametrize(("text", "message", "line"), BAD_TASKS)
def test_bad_task_files_name_the_line_and_the_expected_form(
    text: str, message: str, line: int | None
) -> None:
    with pytest.raises(TaskFileError, match=message) as info:
        parse_task_yaml(text, SkillRegistry.default(), path="bad.yaml")
    assert str(info.value).startswith("bad.yaml")
    if line is not None:
        assert info.value.line == line


def test_exponent_floats_read_as_numbers() -> None:
    """YAML 1.2 reads ``1e-1`` as a float; PyYAML's YAML 1.1 default would read a string."""
    text = (
        "task: t\nsteps:\n  - skill: pick\n    params:\n      object: vw:HousingDesign\n"
        "      velocity_scale: 1e-1\n"
    )
    spec = parse_task_yaml(text, SkillRegistry.default(), path="t.yaml")
    assert spec.steps[0].params["velocity_scale"] == pytest.approx(0.1)


def test_world_check_catches_missing_individuals(tmp_path: Path) -> None:
    workcell = shipped_dir("ontology") / "workcells" / "variable_workstation.ttl"
    path = tmp_path / "t.yaml"
    path.write_text(
        f"task: t\nworkcell: {workcell}\nsteps:\n"
        "  - skill: pick\n    params: {object: vw:Unicorn}\n"
    )
    with pytest.raises(
        TaskFileError, match="step 0: skill 'pick': parameter 'object' = vw:Unicorn is not in"
    ):
        check_task(load_task(path), path)


# ------------------------------------------------------------------ property tests

_IRIS = ["vw:HousingDesign", "vw:housing_storage", "vw:hs_place_3", "ex:thing", "<urn:x:y>"]
_EXTRA = {"ex": "http://example.org/cell#"}


@st.composite
def task_specs(draw: st.DrawFn) -> TaskSpec:
    registry = SkillRegistry.default()
    prefixes = {**default_prefixes(), **_EXTRA}
    steps = []
    for _ in range(draw(st.integers(0, 5))):
        declaration = draw(st.sampled_from(list(registry)))
        params = {}
        for spec in declaration.parameters:
            if not spec.required and draw(st.booleans()):
                continue
            if spec.is_literal:
                params[spec.name] = draw(
                    {
                        "float": st.floats(-1e6, 1e6, allow_nan=False),
                        "int": st.integers(-(10**6), 10**6),
                        "bool": st.booleans(),
                        "str": st.text(min_size=0, max_size=20),
                    }[spec.type]
                )
            else:
                params[spec.name] = Ref(expand_iri(draw(st.sampled_from(_IRIS)), prefixes))
        label = draw(st.none() | st.text(max_size=30))
        steps.append(StepSpec(declaration.name, params, label))
    return TaskSpec(
        name=draw(st.from_regex(r"[A-Za-z][A-Za-z0-9_-]{0,12}", fullmatch=True)),
        steps=tuple(steps),
        label=draw(st.none() | st.text(max_size=30)),
        comment=draw(st.none() | st.text(max_size=60)),
        workcell=draw(st.none() | st.just("../ontology/workcells/variable_workstation.ttl")),
        prefixes=used_prefixes(tuple(steps), _EXTRA),
    )


@given(spec=task_specs())
@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
def test_any_task_survives_yaml_and_ttl(spec: TaskSpec, tmp_path: Path) -> None:
    registry = SkillRegistry.default()
    assert parse_task_yaml(task_to_yaml(spec), registry) == spec
    ttl = tmp_path / "t.ttl"
    save_task(spec, ttl)
    assert load_task(ttl) == spec


WIRED = """
task: wired
steps:
  - skill: pick
    params: {object: vw:HousingDesign}
  - skill: place
    params: {storage: vw:housing_storage}
  - skill: move
    params:
      target: {from_step: 1, output: placed_at}
"""


def test_output_references_round_trip(tmp_path: Path, kb) -> None:
    spec = parse_task_yaml(WIRED, SkillRegistry.default())
    assert spec.steps[2].params["target"] == OutputRef(1, "placed_at")
    ttl = tmp_path / "wired.ttl"
    save_task(spec, ttl)
    assert load_task(ttl) == spec
    assert parse_task_yaml(task_to_yaml(spec), SkillRegistry.default()) == spec
    task = kb.add_task(spec)
    assert kb.read_task(task) == spec
    assert kb.validate().conforms


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("{from_step: 2, output: placed_at}", "from_step must be the index of an earlier step"),
        ("{from_step: 0, output: placed_at}", "step 0 \\(pick\\) has no output 'placed_at'"),
        ("{from_step: 1, output: placed_at, extra: 1}", "an output reference is"),
    ],
)
def test_bad_output_references(value: str, message: str) -> None:
    text = WIRED.replace("{from_step: 1, output: placed_at}", value)
    with pytest.raises(TaskFileError, match=message):
        parse_task_yaml(text, SkillRegistry.default())


def test_output_type_must_fit_the_parameter(kb) -> None:
    spec = TaskSpec(
        name="mismatch",
        steps=(
            StepSpec("pick", {"object": Ref(str(kb.iri("vw:HousingDesign")))}),
            StepSpec("place", {"storage": OutputRef(0, "picked_artifact")}),
        ),
    )
    with pytest.raises(
        SkillError, match="expects a fof:StorageDevice, but output 'picked_artifact'"
    ):
        kb.add_task(spec)


DEMONSTRATED = """
task: demonstrated
steps:
  - skill: touch
    params: {storage: vw:housing_storage, object: vw:HousingDesign, reverse: true}
    demonstration:
      file: demos/touch.h5
      index: 3
      start: 120
      end: 161
      label: touch
      alternatives:
        - {skill: touch, score: 1.7}
        - {skill: press, score: 0.4}
  - skill: pick
    params:
      artifact: {from_step: 0, output: touched_artifact}
"""


def test_demonstration_origin_round_trips_through_yaml_ttl_and_kb(tmp_path: Path, kb) -> None:
    registry = SkillRegistry.default()
    spec = parse_task_yaml(DEMONSTRATED, registry)
    origin = spec.steps[0].origin
    assert origin is not None
    assert (origin.file, origin.index, origin.start, origin.end) == ("demos/touch.h5", 3, 120, 161)
    assert origin.ranked() == ["touch", "press"]
    assert spec.steps[1].origin is None
    assert parse_task_yaml(task_to_yaml(spec), registry) == spec
    ttl = tmp_path / "demonstrated.ttl"
    save_task(spec, ttl)
    assert load_task(ttl) == spec
    task = kb.add_task(spec)
    assert kb.read_task(task) == spec
    assert kb.validate().conforms


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("end: 161", "end: 120", r"end \(120, exclusive\) must be after start \(120\)"),
        ("{skill: press, score: 0.4}", "{skill: knead, score: 0.4}", "alternative 2.*knead"),
        ("{skill: press, score: 0.4}", "{skill: touch, score: 0.4}", "more than once"),
        ("index: 3", "index: -1", "'index' must be an integer >= 0"),
        ("      label: touch\n", "", "missing required key\\(s\\) label"),
        ("score: 1.7", "score: .nan", "score must be finite"),
    ],
)
def test_bad_demonstration_origins_are_rejected(old: str, new: str, message: str) -> None:
    assert old in DEMONSTRATED
    with pytest.raises(TaskFileError, match=message):
        parse_task_yaml(DEMONSTRATED.replace(old, new, 1), SkillRegistry.default())


RELATED = """
task: related
steps:
  - skill: touch
    params: {storage: vw:housing_storage, object: vw:HousingDesign}
    relation: {translation: [0.4, -0.2, 0.9]}
  - skill: pick
    params:
      artifact: {from_step: 0, output: touched_artifact}
    relation: {parent: 0, translation: [0.0, 0.0, -0.05]}
  - skill: touch
    params: {storage: vw:housing_storage, object: vw:HousingDesign}
    relation: {parent: 1, translation: [0.1, 0.0, 0.0]}
"""


def test_relation_tree_round_trips_through_yaml_ttl_and_kb(tmp_path: Path, kb) -> None:
    """The relation tree of a learned task (thesis Algorithm 5) is part of the task: the
    YAML form, the TTL form and the KB (fof:SkillRelation, SHACL-validated) keep it."""
    registry = SkillRegistry.default()
    spec = parse_task_yaml(RELATED, registry)
    relations = [s.relation for s in spec.steps]
    assert relations == [
        SkillRelation(None, (0.4, -0.2, 0.9)),
        SkillRelation(0, (0.0, 0.0, -0.05)),
        SkillRelation(1, (0.1, 0.0, 0.0)),
    ]
    assert parse_task_yaml(task_to_yaml(spec), registry) == spec
    ttl = tmp_path / "related.ttl"
    save_task(spec, ttl)
    assert load_task(ttl) == spec
    task = kb.add_task(spec)
    assert kb.read_task(task) == spec
    assert kb.validate().conforms
    rows = kb.query(
        "SELECT ?child ?parent WHERE { ?task fof:hasStep ?step . ?step fof:stepIndex ?child ; "
        "fof:hasRelation ?r . OPTIONAL { ?r fof:relationParent/fof:stepIndex ?parent } } "
        "ORDER BY ?child",
        task=task,
    )
    found = [(r["child"].toPython(), r["parent"]) for r in rows]
    assert [(c, None if p is None else p.toPython()) for c, p in found] == [
        (0, None),
        (1, 0),
        (2, 1),
    ]


def test_a_relation_parent_after_its_child_fails_shacl(kb) -> None:
    """Eq. 6.4 is causal: the SHACL shape reports a parent that is not an earlier step."""
    from rdflib import URIRef

    from fof_framework.kb.namespaces import FOF

    task = kb.add_task(parse_task_yaml(RELATED, SkillRegistry.default()))
    steps = {int(s.index): s.iri for s in kb.task_steps(task)}
    relation = URIRef(f"{steps[1]}_relation")
    kb.backend.apply(
        remove=[(relation, FOF.relationParent, steps[0])],
        add=[(relation, FOF.relationParent, steps[2])],
    )
    report = kb.validate()
    assert not report.conforms
    assert "not an earlier step of the same task" in str(report)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("{parent: 0, translation", "{parent: 1, translation", r"earlier step \(0..0\)"),
        ("{parent: 0, translation", "{parent: -1, translation", "earlier step"),
        ("[0.0, 0.0, -0.05]", "[0.0, 0.0]", "three finite numbers"),
        ("[0.0, 0.0, -0.05]", "[0.0, .nan, 0.0]", "three finite numbers"),
        ("{parent: 0, translation: [0.0, 0.0, -0.05]}", "{parent: 0}", "missing required key"),
        ("{translation: [0.4", "{offset: 1, translation: [0.4", "offset"),
    ],
)
def test_bad_relations_are_rejected(old: str, new: str, message: str) -> None:
    assert old in RELATED
    with pytest.raises(TaskFileError, match=message):
        parse_task_yaml(RELATED.replace(old, new, 1), SkillRegistry.default())


@pytest.mark.parametrize("text", ["0E0", "1e5", "-2E-3", ".5e3", "1.5", "true", "~"])
def test_strings_that_read_as_other_scalars_are_written_quoted(text: str) -> None:
    spec = TaskSpec("quoted", (), label=text, comment=text)
    assert parse_task_yaml(task_to_yaml(spec), SkillRegistry.default()) == spec
