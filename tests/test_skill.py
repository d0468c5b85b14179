"""Skill library: declarations, discovery from directories, instance validation."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from fof_framework.kb import FOF, KnowledgeBase, SkillError
from fof_framework.plugins import PluginError
from fof_framework.primitive import Primitive, PrimitiveRegistry, Status
from fof_framework.skill import (
    NotParameterizableError,
    OutputSpec,
    ParameterSpec,
    SkillDeclaration,
    SkillPlan,
    SkillRegistry,
)
from fof_framework.tasks import TaskSpec

GLUE = """
from fof_framework.skill import ParameterSpec, Skill, SkillDeclaration, SkillPlan


class Glue(Skill[SkillPlan]):
    def expand(self, params, kb):
        return SkillPlan(params=params, calls=())

    declaration = SkillDeclaration(
        name="glue",
        label="Glue",
        comment="Apply glue along a seam.",
        kb_class="fof:GlueSkill",
        kind="fof:ContactSkill",
        parameters=(ParameterSpec("part", "fof:Artifact", "Part"),
                    ParameterSpec("force", "float", "Force", required=False, default=5.0)),
    )
"""


def test_shipped_skills_are_discovered() -> None:
    registry = SkillRegistry.discover()
    assert {"move", "pick", "place"} <= {d.name for d in registry}
    assert registry.get("pick").parameter("object").type == "fof:Design"
    assert registry.origin("pick").endswith("pick.py")


def test_user_skill_directory_via_env_and_argument(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "glue.py").write_text(GLUE)
    assert "glue" in SkillRegistry.discover([tmp_path])
    monkeypatch.setenv("FOF_SKILL_PATH", str(tmp_path))
    registry = SkillRegistry.discover()
    assert "glue" in registry
    kb = KnowledgeBase(skills=registry)
    assert kb.is_instance(kb.iri("fof:GlueSkill"), FOF.Class) is False  # classes are not instances
    assert kb.query("ASK { fof:GlueSkill rdfs:subClassOf fof:ContactSkill }").boolean
    assert {s["name"] for s in kb.skill_library()} >= {"glue", "pick"}


def test_duplicate_and_broken_skill_files(tmp_path: Path) -> None:
    (tmp_path / "a.py").write_text(GLUE)
    (tmp_path / "b.py").write_text(GLUE)
    with pytest.raises(PluginError, match="skill 'glue' defined twice"):
        SkillRegistry.discover([tmp_path], include_shipped=False)
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "oops.py").write_text("this is not python(\n")
    with pytest.raises(PluginError, match=r"oops.py: import failed: SyntaxError"):
        SkillRegistry.discover([broken], include_shipped=False)


def test_declaration_validation() -> None:
    with pytest.raises(ValueError, match="snake_case"):
        ParameterSpec("Bad Name", "float", "x")
    with pytest.raises(ValueError, match="must be one of"):
        ParameterSpec("x", "complex", "x")
    with pytest.raises(ValueError, match="takes no default"):
        ParameterSpec("x", "float", "x", default=1.0)
    with pytest.raises(TypeError, match="expects float"):
        ParameterSpec("x", "float", "x", required=False, default="fast")
    with pytest.raises(ValueError, match="declares parameters twice"):
        SkillDeclaration("s", "S", "", "fof:S", parameters=(ParameterSpec("a", "int", "a"),) * 2)
    with pytest.raises(ValueError, match="declares outputs twice"):
        SkillDeclaration("s", "S", "", "fof:S", outputs=(OutputSpec("a", "int", "a"),) * 2)
    with pytest.raises(ValueError, match="only numeric parameters have a unit"):
        ParameterSpec("x", "str", "x", unit="m")
    assert ParameterSpec("f", "float", "Force", "Pressing force.", "N").unit == "N"


def test_an_abstract_skill_class_is_an_error_not_dropped(tmp_path: Path) -> None:
    # A skill file with a declaration but no expand() used to vanish from the library.
    (tmp_path / "lazy.py").write_text(GLUE.replace("def expand", "def expanded"))
    with pytest.raises(PluginError, match=r"skill class Glue is abstract: .* expand\(\)"):
        SkillRegistry.discover([tmp_path], include_shipped=False)
    # a base class without a declaration is a base for others: skipped quietly
    bases = tmp_path / "bases"
    bases.mkdir()
    (bases / "base.py").write_text(
        "from fof_framework.skill import Skill\n\nclass Base(Skill):\n    pass\n"
    )
    assert SkillRegistry.discover([bases], include_shipped=False).names() == []


def test_plans_name_their_calls_uniquely() -> None:
    from fof_framework.primitive import PrimitiveCall

    with pytest.raises(ValueError, match=r"two primitive calls labelled \['open'\]"):
        SkillPlan(params={}, calls=(PrimitiveCall("open_gripper", {}, "open"),) * 2)
    plan = SkillPlan(
        params={}, calls=[PrimitiveCall("open_gripper"), PrimitiveCall("move", {}, "go")]
    )
    assert plan.labels == ("open_gripper", "go") and plan.call("go").name == "move"
    with pytest.raises(KeyError, match="labels: open_gripper, go"):
        plan.call("nope")


def test_parameterize_says_when_a_skill_has_no_mapping(kb: KnowledgeBase) -> None:
    registry = SkillRegistry.default()
    equip = registry.skill_class("equip_device")()
    assert not type(equip).parameterizable()
    with pytest.raises(
        NotParameterizableError, match="'equip_device' declares no parameterization"
    ):
        equip.parameterize(None, kb)  # type: ignore[arg-type]
    # every skill the recognizers can output has a mapping (issue 13)
    for name in ("touch", "press", "press_and_slide", "contour", "insert", "turn", "push"):
        assert registry.skill_class(name).parameterizable(), name
    for name in ("hand_over", "pick", "place", "move", "open_gripper", "close_gripper"):
        assert registry.skill_class(name).parameterizable(), name


def test_skill_library_in_the_kb_comes_from_the_declarations(kb: KnowledgeBase) -> None:
    registry = SkillRegistry.default()
    library = {entry["name"]: entry for entry in kb.skill_library()}
    for declaration in registry:
        entry = library[declaration.name]
        assert entry["label"] == declaration.label  # one source: the skill file
        assert entry["comment"] == declaration.comment
        for spec in declaration.parameters:
            assert entry["parameters"][spec.name]["unit"] == (spec.unit or None)
            assert entry["parameters"][spec.name]["default"] == spec.default
    assert library["press"]["parameters"]["force"]["unit"] == "N"
    # declared in the ontology, not implemented: reported, not silent
    assert kb.unimplemented_skill_types() == ["haptic_exploration"]


def test_a_loaded_ontology_cannot_redescribe_a_declared_skill(tmp_path: Path) -> None:
    ontology = tmp_path / "mine.ttl"
    ontology.write_text(
        "@prefix fof: <https://w3id.org/fof_framework/ontology#> .\n"
        "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        'fof:PressSkill rdfs:label "stamp"@en .\n'
    )
    kb = KnowledgeBase(skills=False)
    kb.load(ontology)
    kb.export_skill_library(SkillRegistry.default())
    labels = [
        str(r["label"]) for r in kb.query("SELECT ?label { fof:PressSkill rdfs:label ?label }")
    ]
    assert labels == ["Press"]


def _task(kb: KnowledgeBase) -> object:
    return kb.add_task(TaskSpec(name="t", steps=()))


def test_add_skill_instance_validates_against_declaration_and_world(
    kb: KnowledgeBase, validated
) -> None:
    task = _task(kb)
    step = kb.add_skill_instance(
        task, "pick", {"object": "vw:HousingDesign", "velocity_scale": 0.2}
    )
    kb.add_skill_instance(task, "place", {"storage": "vw:housing_storage"})
    assert kb.read_task(task).steps[0].params["velocity_scale"] == 0.2
    assert kb.is_instance(step, FOF.PickSkill)
    validated(kb, "task with two steps")
    cases = [
        ("fly", {}, "unknown skill 'fly'"),
        ("place", {}, "missing required parameter\\(s\\) storage"),
        ("pick", {"object": "vw:HousingDesign", "speed": 1.0}, "no parameter 'speed'"),
        ("pick", {"object": "vw:HousingDesign", "velocity_scale": "fast"}, "expects float"),
        ("pick", {"object": "vw:housing_1"}, "is not a fof:Design"),
        ("pick", {"object": "vw:NoSuchDesign"}, "is not in the knowledge base"),
        ("pick", {"object": 3}, "expects an IRI"),
        ("pick", {"object": "zz:Thing"}, "unknown prefix 'zz'"),
    ]
    size = len(kb)
    for skill, params, message in cases:
        with pytest.raises(SkillError, match=message):
            kb.add_skill_instance(task, skill, params)
    assert len(kb) == size


class _Wave(Primitive):
    name = "wave"

    def update(self) -> Status:
        return Status.SUCCESS if self.params.get("times", 1) > 0 else self.fail("no waving")


def test_primitive_registry_and_lifecycle(tmp_path: Path) -> None:
    (tmp_path / "beep.py").write_text(
        textwrap.dedent(
            """
            from fof_framework.primitive import Primitive, Status

            class Beep(Primitive):
                name = "beep"
                writes = ("nothing",)

                def update(self):
                    return Status.SUCCESS
            """
        )
    )
    registry = PrimitiveRegistry.discover([tmp_path])
    assert "beep" in registry
    registry.register(_Wave)
    with pytest.raises(PluginError, match="defined twice"):
        registry.register(_Wave)
    wave = registry.get("wave")(times=0)
    wave.setup(None, None, None)  # type: ignore[arg-type]
    assert wave.update() is Status.FAILURE and wave.failure_reason == "no waving"
    with pytest.raises(KeyError, match="unknown primitive 'nope'"):
        registry.get("nope")
