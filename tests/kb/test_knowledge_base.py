"""KnowledgeBase: loading, atomic saving, SPARQL with bound variables, named queries."""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import pytest
from rdflib import Graph, Literal, URIRef
from rdflib.compare import isomorphic

from fof_framework import files as files_module
from fof_framework.kb import (
    FOF,
    VW,
    KBError,
    KBParseError,
    KBQueryError,
    KnowledgeBase,
    SkillError,
    UnknownEntityError,
    UnknownPrefixError,
    WorldStateError,
    available_backends,
    create_backend,
)
from fof_framework.resources import example_workcell, ontology_dir
from tests.conftest import FIXTURES


def test_malformed_ttl_names_file_and_line_and_adds_nothing(
    tmp_path: Path, kb: KnowledgeBase
) -> None:
    bad = tmp_path / "bad.ttl"
    bad.write_text('@prefix ex: <http://e/> .\nex:a ex:b ex:c .\nex:a ex:b "unterminated ;\n')
    size = len(kb)
    with pytest.raises(KBParseError) as info:
        kb.load(bad)
    assert info.value.line == 3
    assert str(bad) in str(info.value)
    assert len(kb) == size


def test_missing_file_is_a_parse_error(tmp_path: Path) -> None:
    with pytest.raises(KBParseError, match="no such file"):
        KnowledgeBase(skills=False).load(tmp_path / "nope.ttl")


def test_other_rdf_formats_load(tmp_path: Path, kb: KnowledgeBase) -> None:
    nt = tmp_path / "cell.nt"
    kb.save(nt)
    fresh = KnowledgeBase(skills=False)
    fresh.load(nt)
    assert fresh.world_pose("vw:housing_1").is_close(kb.world_pose("vw:housing_1"))


def test_save_round_trips_without_tbox(tmp_path: Path, kb: KnowledgeBase) -> None:
    out = tmp_path / "saved.ttl"
    kb.save(out)
    original = Graph().parse(example_workcell())
    saved = Graph().parse(out)
    # mesh paths are rewritten for the new folder (see the test below); all else is equal
    for graph in (original, saved):
        graph.remove((None, FOF.meshFile, None))
    assert isomorphic(original, saved)
    assert (FOF.Artifact, None, None) not in saved  # TBox stays out of saved ABox files


def test_save_is_atomic(tmp_path: Path, kb: KnowledgeBase, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "cell.ttl"
    out.write_text("# previous content\n")

    def crash(src: str, dst: str) -> None:
        raise OSError("simulated crash during rename")

    monkeypatch.setattr(files_module.os, "replace", crash)
    with pytest.raises(OSError, match="simulated"):
        kb.save(out)
    assert out.read_text() == "# previous content\n"
    assert os.listdir(tmp_path) == ["cell.ttl"]  # no temporary file left behind


def test_query_binds_variables_and_never_pastes_them(kb: KnowledgeBase) -> None:
    rows = kb.query(
        "SELECT ?a WHERE { ?a fof:idealizedByDesign ?design } ORDER BY ?a", design=VW.HousingDesign
    )
    assert [kb.qname(r["a"]) for r in rows] == [
        "vw:housing_1",
        "vw:housing_2",
        "vw:housing_3",
    ]
    hostile = '" } ; DROP ALL ; SELECT * { ?s ?p "'
    result = kb.query("SELECT ?s WHERE { ?s rdfs:label ?name }", name=hostile)
    assert len(result) == 0
    assert kb.query("ASK { ?s rdfs:label ?name }", name=Literal(hostile)).boolean is False


def test_sparql_syntax_error_is_clear(kb: KnowledgeBase) -> None:
    with pytest.raises(KBQueryError, match="SPARQL syntax error at line 1, column 1"):
        kb.query("SELEC ?x WHERE { ?x ?p ?o }")


def test_sparql_errors_point_into_the_users_text_not_the_prefix_header(
    kb: KnowledgeBase,
) -> None:
    # fof: and vw: make the KB prepend two PREFIX lines the user never wrote
    with pytest.raises(KBQueryError) as info:
        kb.query("SELECT ?a\nWHERE { ?a fof:idealizedByDesign vw:HousingDesign\n  LIMIT 2")
    message = str(info.value)
    assert message.startswith("SPARQL syntax error at line 3, column 3")
    assert message.splitlines()[1:] == ["    LIMIT 2", "    ^"]


def test_sparql_evaluation_errors_are_query_errors(kb: KnowledgeBase) -> None:
    # rdflib evaluates while the rows are read; that must not escape as a re.error
    with pytest.raises(KBQueryError, match=r"invalid regular expression '\(' in REGEX"):
        kb.query('SELECT * WHERE { ?s ?p ?o FILTER(REGEX(STR(?o), "(")) }')


def test_iri_resolution(kb: KnowledgeBase) -> None:
    assert kb.iri("vw:table") == VW.table
    assert kb.iri(f"<{VW.table}>") == VW.table
    assert kb.iri(str(VW.table)) == VW.table
    with pytest.raises(UnknownPrefixError, match="unknown prefix 'nope'"):
        kb.iri("nope:thing")
    assert kb.qname(VW.table) == "vw:table"


def test_named_queries(kb: KnowledgeBase) -> None:
    stored = kb.artifacts_of_design("vw:HousingDesign", "vw:housing_storage")
    assert [(kb.qname(s.artifact), kb.qname(s.place)) for s in stored] == [
        ("vw:housing_1", "vw:hs_place_1"),
        ("vw:housing_2", "vw:hs_place_2"),
        ("vw:housing_3", "vw:hs_place_4"),
    ]
    assert [kb.qname(p) for p in kb.free_places("vw:housing_storage")] == [
        "vw:hs_place_3",
        "vw:hs_place_5",
    ]
    assert [kb.qname(p) for p in kb.free_places("vw:box_staple")] == ["vw:p12"]
    nxt = kb.next_artifact("vw:HousingDesign", "vw:housing_storage")
    assert nxt is not None and kb.qname(nxt.artifact) == "vw:housing_1"
    anywhere = kb.next_artifact("vw:HousingDesign")
    assert anywhere is not None and kb.qname(anywhere.storage) == "vw:housing_storage"
    assert kb.next_artifact("vw:HousingDesign", "vw:box_staple") is None
    all_housings = kb.artifacts_of_design("vw:HousingDesign")
    assert len(all_housings) == 3


def test_grasp_set_has_paths_relative_to_object(kb: KnowledgeBase) -> None:
    (grasp,) = kb.grasp_set("vw:HousingDesign")
    assert grasp.width is not None and grasp.width > 0
    assert len(grasp.approach) >= 1 and len(grasp.departure) >= 1
    # Approach waypoints end above the grasp pose, the last one closest to it.
    heights = [w.position[2] for w in grasp.approach]
    assert heights == sorted(heights, reverse=True)
    assert heights[-1] > grasp.pose.position[2]


def test_named_queries_reject_wrong_kinds(kb: KnowledgeBase) -> None:
    with pytest.raises(UnknownEntityError, match="vw:table is not a fof:Design"):
        kb.grasp_set("vw:table")
    with pytest.raises(UnknownEntityError, match="fof:StorageDevice"):
        kb.free_places("vw:HousingDesign")
    with pytest.raises(KBQueryError, match="unknown named query"):
        kb.named_query("nope")


def test_skill_library_is_in_the_kb(kb: KnowledgeBase) -> None:
    library = {s["name"]: s for s in kb.skill_library()}
    assert {"move", "pick", "place", "touch", "insert", "haptic_exploration"} <= set(library)
    pick = library["pick"]["parameters"]
    assert pick["object"]["type"] == FOF.Design and not pick["object"]["required"]
    assert library["place"]["parameters"]["storage"]["required"]
    assert pick["velocity_scale"]["default"] == 0.5
    rows = kb.query(
        "SELECT ?name WHERE { fof:PickSkill fof:declaresParameter ?p . ?p fof:parameterName ?name }"
    )
    assert {str(n) for n in rows.column("name")} == {
        "object",
        "artifact",
        "storage",
        "velocity_scale",
    }


def test_backend_registry() -> None:
    assert "memory" in available_backends()
    with pytest.raises(KBError, match="unknown knowledge-base backend 'nope'"):
        create_backend("nope")
    kb = KnowledgeBase(backend=create_backend("memory"), skills=False)
    assert kb.exists(FOF.world)


def test_builtin_triples_stay_out_of_abox(kb: KnowledgeBase) -> None:
    abox = kb.abox()
    assert (URIRef(FOF.PickSkill), FOF.declaresParameter, None) not in abox
    assert (VW.table, None, None) in abox


def test_design_properties_for_simulation(kb: KnowledgeBase) -> None:
    housing = kb.design("vw:HousingDesign")
    assert housing.geometry.kind == "box" and housing.geometry.size == pytest.approx(
        (0.05, 0.05, 0.04)
    )
    assert housing.mass > 0 and housing.friction is not None and housing.rgba is not None
    motor = kb.design(kb.design_of("vw:motor_1"))
    assert motor.geometry.kind == "cylinder" and motor.geometry.radius > 0
    assert kb.design("vw:TableDesign").mass == 0.0
    assert kb.design_of("vw:robot") is None
    artifacts = {kb.qname(a) for a in kb.artifacts()}
    assert {"vw:housing_1", "vw:table", "vw:robot", "vw:gripper", "vw:box_staple"} <= artifacts
    with pytest.raises(UnknownEntityError, match="not a fof:Design"):
        kb.design("vw:housing_1")


def test_a_saved_kb_finds_its_meshes_from_another_folder(tmp_path: Path) -> None:
    kb = KnowledgeBase()
    kb.load(example_workcell())
    saved = tmp_path / "deep" / "er" / "world.ttl"
    saved.parent.mkdir(parents=True)
    kb.save(saved)
    again = KnowledgeBase()
    again.load(saved)
    mesh = Path(again.design("vw:BoredHousingDesign").geometry.mesh_file)
    assert mesh.is_file() and mesh.name == "housing_with_bore.obj"
    assert mesh.resolve() == Path(kb.design("vw:BoredHousingDesign").geometry.mesh_file).resolve()


def test_adding_a_task_twice_reuses_it_and_a_different_one_is_refused() -> None:
    from fof_framework.kb.taskfiles import load_task
    from fof_framework.resources import shipped_dir
    from fof_framework.tasks import StepSpec

    spec = load_task(shipped_dir("tasks") / "pick_and_place_housing.yaml")
    kb = KnowledgeBase()
    kb.load(example_workcell())
    first = kb.add_task(spec)
    assert kb.add_task(spec) == first
    assert len(kb.read_task(first).steps) == len(spec.steps)
    other = replace(spec, steps=(*spec.steps[:2], StepSpec("open_gripper")))
    with pytest.raises(SkillError, match=r"already exists .* differ from step 2 on"):
        kb.add_task(other)


def test_design_without_geometry_is_reported() -> None:
    kb = KnowledgeBase(skills=False)
    kb.load_data(
        "@prefix fof: <https://w3id.org/fof_framework/ontology#> .\n"
        "@prefix ex: <http://example.org/d#> .\nex:D a fof:Design ; fof:mass 1.0 ."
    )
    with pytest.raises(KBError, match="ex:D has no fof:hasGeometry"):
        kb.design("ex:D")


def test_places_in_index_order(kb: KnowledgeBase) -> None:
    assert [kb.qname(p) for p in kb.places("vw:housing_storage")] == [
        f"vw:hs_place_{i}" for i in range(1, 6)
    ]
    assert [kb.qname(p) for p in kb.places("vw:box_staple")] == [
        "vw:p12",
        "vw:p11",
        "vw:p22",
        "vw:p21",
    ]


def test_mechanism_joint(tmp_path) -> None:

    fixture = FIXTURES / "shacl" / "pass_mechanism.ttl"
    kb = KnowledgeBase(skills=False)
    kb.load(fixture)
    info = kb.mechanism("ex:valve")
    assert info.axis == (0.0, 0.0, 1.0) and info.position == 0.5 and info.upper == 1.5
    kb.set_joint_position("ex:valve", 1.2)
    assert kb.mechanism("ex:valve").position == 1.2
    with pytest.raises(WorldStateError, match="outside its limits"):
        kb.set_joint_position("ex:valve", 3.0)
    with pytest.raises(UnknownEntityError, match="not a fof:RevoluteMechanism"):
        kb.mechanism("ex:table")


def test_compliant_designs_carry_their_contact_stiffness(tmp_path: Path) -> None:
    """The teaching sponge and pad are compliant (issue 11); a rigid design reads None,
    and half a compliance is an error naming the design."""
    kb = KnowledgeBase()
    kb.load(example_workcell())
    kb.load(Path(ontology_dir(), "workcells", "teaching", "tools.ttl"))
    sponge, pad = kb.design("vw:TeachingSpongeDesign"), kb.design("vw:TeachingPadDesign")
    assert sponge.contact_stiffness is not None and pad.contact_stiffness is not None
    assert sponge.contact_stiffness < pad.contact_stiffness
    assert sponge.contact_damping is not None and sponge.contact_damping > 0
    bar = kb.design("vw:TeachingBarDesign")
    assert bar.contact_stiffness is None and bar.contact_damping is None
    half = tmp_path / "half.ttl"
    half.write_text(
        "@prefix vw: <https://w3id.org/fof_framework/workcells/variable_workstation#> .\n"
        "@prefix fof: <https://w3id.org/fof_framework/ontology#> .\n"
        "vw:TeachingBarDesign fof:contactStiffness 500.0 .\n",
        encoding="utf-8",
    )
    kb.load(half)
    with pytest.raises(KBError, match=r"TeachingBarDesign.*stated together"):
        kb.design("vw:TeachingBarDesign")
