"""Native skill-instance and task constraints give pySHACL's report, in linear time.

The reference is pySHACL itself (``validate_graph(..., native=False)``): on every SHACL
fixture and on randomly generated, mostly broken tasks the two reports are equal.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rdflib import RDF, RDFS, XSD, BNode, Graph, Literal, Namespace
from rdflib.term import Node

from fof_framework import resources
from fof_framework.kb import KnowledgeBase
from fof_framework.kb.namespaces import FOF, SH
from fof_framework.kb.native_constraints import query_digest, solver_for
from fof_framework.kb.validation import load_shapes, validate_graph

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "shacl"
EX = Namespace("http://example.org/native#")
SHAPES = Namespace("https://w3id.org/fof_framework/shapes#")

pytestmark = pytest.mark.filterwarnings(
    "ignore:Serializing weird numerical:UserWarning",
    "ignore:Failed to convert Literal:UserWarning",
)


@cache
def _tbox() -> Graph:
    return KnowledgeBase().abox(include_builtin=True)


def _with_tbox(abox: Graph) -> Graph:
    graph = Graph()
    graph += _tbox()
    graph += abox
    return graph


@cache
def _shapes(*names: str) -> Graph:
    """Some shapes files: pySHACL on these alone is the reference at a fraction of the
    cost of all shapes (the shapes of other files are not affected)."""
    return load_shapes([p for p in resources.shapes_files() if p.name in names])


def _task_shapes() -> Graph:
    return _shapes("skills.ttl", "tasks.ttl")


def _world_shapes() -> Graph:
    return _shapes("spatial.ttl", "storage.ttl")


_NATIVE_FIXTURE_PREFIXES = (
    "pass_",
    "fail_skill",
    "fail_step",
    "fail_task",
    "fail_spatial",
    "fail_tree",
    "fail_world",
    "fail_second",
    "fail_transform",
    "fail_tcp",
    "fail_place_",
    "fail_occupation",
    "fail_storage",
)
"""Fixtures of the shapes with native evaluators; the others (designs, grasps,
recognition ...) run in the slow tier, where they show that nothing else changed."""


def _fixture_params() -> list[object]:
    return [
        pytest.param(
            path.name,
            marks=() if path.name.startswith(_NATIVE_FIXTURE_PREFIXES) else pytest.mark.slow,
        )
        for path in sorted(FIXTURES.glob("*.ttl"))
    ]


@pytest.mark.parametrize("fixture", _fixture_params())
def test_every_fixture_gets_the_same_report_as_pyshacl(fixture: str) -> None:
    graph = _with_tbox(Graph().parse(FIXTURES / fixture, format="turtle"))
    for shapes in (_task_shapes(), _world_shapes()):
        assert validate_graph(graph, shapes) == validate_graph(graph, shapes, native=False)


@pytest.mark.parametrize(
    "fixture", ["pass_skill_variants.ttl", "fail_skill_output_reference_later_step.ttl"]
)
def test_all_shapes_give_the_same_report_as_pyshacl(fixture: str) -> None:
    graph = _with_tbox(Graph().parse(FIXTURES / fixture, format="turtle"))
    assert validate_graph(graph) == validate_graph(graph, native=False)


NATIVE_SHAPES = (
    SHAPES.SkillInstanceShape,
    SHAPES.TaskShape,
    SHAPES.SpatialThingShape,
    SHAPES.WorldFrameShape,
    SHAPES.SpatialTreeShape,
    SHAPES.TransformShape,
    SHAPES.PlaceShape,
    SHAPES.OccupationShape,
)
"""Shapes whose focus nodes grow with a task or a workcell: all their SPARQL
constraints have native evaluators."""


def test_the_shipped_constraints_of_growing_shapes_all_have_a_native_evaluator() -> None:
    """An edited query in the shapes files loses its evaluator (pySHACL runs it,
    slowly); this test says so, so that the evaluator is checked and re-registered."""
    shapes = load_shapes()
    for shape in NATIVE_SHAPES:
        constraints = list(shapes.objects(shape, SH.sparql))
        assert constraints, shape
        for constraint in constraints:
            select = str(shapes.value(constraint, SH.select))
            assert solver_for(shape, select) is not None, (
                f"{shape}: no native evaluator for the query with digest "
                f"{query_digest(select)[:16]}:\n{select}"
            )


def test_a_changed_query_falls_back_to_pyshacl() -> None:
    """Without the "different steps" filter every step repeats its own index: only
    pySHACL running the edited text reports the single step of ``fail_task_gap``."""
    shapes = Graph()
    shapes += load_shapes()
    constraint = next(
        c
        for c in shapes.objects(SHAPES.TaskShape, SH.sparql)
        if "sameTerm" in str(shapes.value(c, SH.select))
    )
    select = str(shapes.value(constraint, SH.select))
    edited = select.replace("FILTER (!sameTerm(?first, ?second))", "")
    assert edited != select
    assert solver_for(SHAPES.TaskShape, edited) is None
    shapes.set((constraint, SH.select, Literal(edited)))
    graph = _with_tbox(Graph().parse(FIXTURES / "pass_minimal_world.ttl", format="turtle"))
    report = validate_graph(graph, shapes)
    assert report == validate_graph(graph, shapes, native=False)
    assert any("several steps with fof:stepIndex" in v.message for v in report.violations)


# ------------------------------------------------------------ random broken tasks

_EQUIVALENCE = settings(
    max_examples=60,
    deadline=None,
    derandomize=True,  # the same examples in CI and here; unseeded sweeps are run by hand
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

_NAMES = ("target", "force", "height_offset", "thing", "x")
_SKILL_TYPES = (EX.Produce, EX.Consume, EX.Sub, EX.Untyped)
_VALUES: tuple[Node, ...] = (
    EX.part,
    EX.place,
    EX.nothing,
    Literal(1.5),
    Literal(2),
    Literal("0.5", datatype=XSD.decimal),
    Literal("3.0", datatype=XSD.float),
    Literal(math.nan),
    Literal(math.inf),
    Literal("abc", datatype=XSD.double),
    Literal("text"),
    Literal("text", lang="en"),
    Literal(True),
    Literal("1e400", datatype=XSD.double),
    BNode("b0"),
)
_INDICES: tuple[Node, ...] = (
    Literal(0),
    Literal(1),
    Literal(2),
    Literal(3),
    Literal(1.0),
    Literal("1"),
    Literal(-1),
    Literal("01", datatype=XSD.integer),
    EX.notAnIndex,
)


def _declarations() -> Graph:
    """Skill types with required/optional, literal/IRI parameters and an output."""
    graph = Graph()
    for node, triples in (
        (EX.Part, [(RDFS.subClassOf, FOF.SpatialThing)]),
        (EX.part, [(RDF.type, EX.Part)]),
        (EX.place, [(RDF.type, FOF.SpatialThing)]),
    ):
        for predicate, obj in triples:
            graph.add((node, predicate, obj))
    graph.add((EX.Produce, RDFS.subClassOf, FOF.Skill))
    graph.add((EX.Consume, RDFS.subClassOf, FOF.Skill))
    graph.add((EX.Sub, RDFS.subClassOf, EX.Consume))
    declarations = (
        (EX.Consume, "target", True, None, EX.Part),
        (EX.Consume, "force", False, XSD.double, None),
        (EX.Sub, "height_offset", True, XSD.double, None),
        (EX.Produce, "x", False, XSD.string, None),
    )
    for number, (skill, name, required, datatype, range_class) in enumerate(declarations):
        declaration = EX[f"declaration{number}"]
        graph.add((skill, FOF.declaresParameter, declaration))
        graph.add((declaration, FOF.parameterName, Literal(name)))
        graph.add((declaration, FOF.required, Literal(required)))
        if datatype is not None:
            graph.add((declaration, FOF.parameterDatatype, datatype))
        if range_class is not None:
            graph.add((declaration, FOF.parameterRange, range_class))
    output = EX.output
    graph.add((EX.Produce, FOF.declaresOutput, output))
    graph.add((output, FOF.parameterName, Literal("thing")))
    graph.add((output, FOF.parameterRange, FOF.SpatialThing))
    return graph


_step = st.fixed_dictionaries(
    {
        "type": st.sampled_from(_SKILL_TYPES),
        "indices": st.lists(st.sampled_from(_INDICES), min_size=0, max_size=2),
        "in_task": st.sampled_from((0, 0, 0, 1, None)),
        "parameters": st.lists(
            st.fixed_dictionaries(
                {
                    "names": st.lists(st.sampled_from((*_NAMES, "")), min_size=0, max_size=2),
                    "values": st.lists(st.sampled_from(_VALUES), min_size=0, max_size=2),
                    "references": st.lists(
                        st.tuples(
                            st.one_of(st.none(), st.integers(0, 3)),
                            st.sampled_from((None, "thing", "other")),
                        ),
                        max_size=1,
                    ),
                }
            ),
            max_size=3,
        ),
    }
)


def _abox(steps: list[dict]) -> Graph:
    graph = _declarations()
    tasks = (EX.task0, EX.task1)
    for task in tasks:
        graph.add((task, RDF.type, FOF.Task))
    for number, step in enumerate(steps):
        node = EX[f"step{number}"]
        if step["type"] != EX.Untyped:
            graph.add((node, RDF.type, step["type"]))
        if step["in_task"] is not None:
            graph.add((tasks[step["in_task"]], FOF.hasStep, node))
        for index in step["indices"]:
            graph.add((node, FOF.stepIndex, index))
        for p_number, parameter in enumerate(step["parameters"]):
            p_node = EX[f"step{number}_p{p_number}"]
            graph.add((node, FOF.hasParameter, p_node))
            for name in parameter["names"]:
                graph.add((p_node, FOF.parameterName, Literal(name)))
            for value in parameter["values"]:
                graph.add((p_node, FOF.value, value))
            for r_number, (of_step, output) in enumerate(parameter["references"]):
                ref = EX[f"step{number}_p{p_number}_r{r_number}"]
                graph.add((p_node, FOF.fromOutput, ref))
                if of_step is not None:
                    graph.add((ref, FOF.ofStep, EX[f"step{of_step}"]))
                if output is not None:
                    graph.add((ref, FOF.outputName, Literal(output)))
    return graph


@_EQUIVALENCE
@given(st.lists(_step, min_size=1, max_size=4))
def test_random_tasks_get_the_same_report_as_pyshacl(steps: list[dict]) -> None:
    graph = _with_tbox(_abox(steps))
    native = validate_graph(graph, _task_shapes())
    reference = validate_graph(graph, _task_shapes(), native=False)
    assert native == reference


def test_a_5000_step_task_is_validated_and_its_two_defects_found() -> None:
    """5 000 steps: every step and every parameter is looked at a bounded number of
    times (the pySHACL queries ran once per step, the task ones over all step pairs)."""
    graph = _declarations()
    steps = 5000
    for number in range(steps):
        node = EX[f"step{number}"]
        graph.add((EX.task0, FOF.hasStep, node))
        graph.add((node, RDF.type, EX.Consume))
        graph.add((node, FOF.stepIndex, Literal(number if number != 17 else 4999)))
        parameter = EX[f"step{number}_target"]
        graph.add((node, FOF.hasParameter, parameter))
        graph.add((parameter, FOF.parameterName, Literal("target")))
        graph.add((parameter, FOF.value, EX.part))
    graph.add((EX.task0, RDF.type, FOF.Task))
    report = validate_graph(_with_tbox(graph))
    texts = [v.message for v in report.violations]
    assert any("several steps with fof:stepIndex 4999" in t for t in texts), texts
    assert any("fof:stepIndex 18, but no step has the index before it" in t for t in texts)


# ------------------------------------------------------- random broken worlds

_FRAMES = tuple(EX[f"frame{i}"] for i in range(5))
_NUMBERS: tuple[Node, ...] = (
    Literal(0.0),
    Literal(1.0),
    Literal(1),
    Literal("0.5", datatype=XSD.decimal),
    Literal(0.7071068),
    Literal(math.nan),
    Literal("abc", datatype=XSD.double),
    Literal("x"),
)

_frame = st.fixed_dictionaries(
    {
        "types": st.lists(
            st.sampled_from((FOF.SpatialThing, FOF.Artifact, FOF.WorldFrame, FOF.Place)),
            max_size=2,
        ),
        "parents": st.lists(st.sampled_from((*_FRAMES, FOF.world, EX.elsewhere)), max_size=2),
        "quaternions": st.lists(
            st.tuples(*(st.sampled_from(_NUMBERS) for _ in range(4))), max_size=2
        ),
        "storages": st.lists(st.sampled_from(_FRAMES[:2]), max_size=2),
        "listed_by": st.lists(st.sampled_from(_FRAMES[:2]), max_size=1),
        "place_index": st.lists(st.sampled_from((Literal(0), Literal(1))), max_size=1),
        "occupations": st.lists(
            st.tuples(st.sampled_from(("o1", "o2", "o3")), st.sampled_from(_FRAMES)),
            max_size=2,
        ),
    }
)


def _world(frames: list[dict]) -> Graph:
    graph = Graph()
    for number, frame in enumerate(frames):
        node = _FRAMES[number]
        for cls in frame["types"]:
            graph.add((node, RDF.type, cls))
        for parent in frame["parents"]:
            graph.add((node, FOF.spatialParent, parent))
        for q_number, quaternion in enumerate(frame["quaternions"]):
            transform = EX[f"t{number}_{q_number}"]
            graph.add((node, FOF.transform, transform))
            for predicate, value in zip((FOF.qx, FOF.qy, FOF.qz, FOF.qw), quaternion, strict=True):
                graph.add((transform, predicate, value))
        for storage in frame["storages"]:
            graph.add((node, FOF.placeOf, storage))
        for storage in frame["listed_by"]:
            graph.add((storage, FOF.hasPlace, node))
        for value in frame["place_index"]:
            graph.add((node, FOF.placeIndex, value))
        for occupation, place in frame["occupations"]:
            graph.add((node, FOF.causes, EX[occupation]))
            graph.add((EX[occupation], FOF.ofPlace, place))
    return graph


@_EQUIVALENCE
@given(st.lists(_frame, min_size=1, max_size=5))
def test_random_worlds_get_the_same_report_as_pyshacl(frames: list[dict]) -> None:
    graph = _with_tbox(_world(frames))
    native = validate_graph(graph, _world_shapes())
    reference = validate_graph(graph, _world_shapes(), native=False)
    assert native == reference
