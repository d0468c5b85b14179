"""References inside files stay in the workspace and nothing reaches the network unless
allowed (issue 10, "reach outside the workspace")."""

from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from fof_framework.demo.io import read_demonstrations
from fof_framework.demo.model import DemonstrationError
from fof_framework.kb import KBError, KBParseError, KBQueryError, KnowledgeBase
from fof_framework.resources import example_workcell
from fof_framework.workspace import (
    AccessPolicy,
    WorkspaceError,
    check_network,
    check_reference,
    policy,
)

from .demo.helpers import samples

SECRET = "s3cr3t-first-token"


@pytest.fixture
def elsewhere(tmp_path: Path) -> Path:
    """A folder next to the workspace holding a file nobody should read."""
    folder = tmp_path / "elsewhere"
    folder.mkdir()
    (folder / "secret.ttl").write_text(f"{SECRET} and more\n")
    return folder


@pytest.fixture
def workspace(tmp_path: Path) -> Path:
    folder = tmp_path / "project"
    folder.mkdir()
    return folder


def test_references_resolve_inside_the_referring_folder(workspace: Path, elsewhere: Path) -> None:
    (workspace / "meshes").mkdir()
    inside = check_reference("meshes/a.obj", base=workspace, what="mesh file")
    assert inside == (workspace / "meshes" / "a.obj").resolve()
    with pytest.raises(WorkspaceError, match=r"mesh file '\.\./elsewhere/secret.ttl' leads to"):
        check_reference("../elsewhere/secret.ttl", base=workspace, what="mesh file")
    with pytest.raises(WorkspaceError, match="outside the workspace"):
        check_reference(str(elsewhere / "secret.ttl"), base=workspace, what="mesh file")
    # a symbolic link cannot smuggle a path out
    (workspace / "link").symlink_to(elsewhere)
    with pytest.raises(WorkspaceError, match="outside the workspace"):
        check_reference("link/secret.ttl", base=workspace, what="mesh file")
    # the installed resources are part of every workspace; --allow-path adds folders
    assert check_reference(str(example_workcell()), base=workspace, what="workcell")
    with policy(AccessPolicy(allowed_roots=(elsewhere.resolve(),))):
        assert check_reference("../elsewhere/secret.ttl", base=workspace, what="x")


def test_the_network_is_off_unless_allowed(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("FOF_ALLOW_NETWORK", raising=False)
    with pytest.raises(WorkspaceError, match="would reach the network"):
        check_network("a request")
    with policy(AccessPolicy(allow_network=True)):
        check_network("a request")
    monkeypatch.setenv("FOF_ALLOW_NETWORK", "1")
    check_network("a request")


def test_a_task_cannot_read_a_workcell_outside_and_leaks_nothing(
    workspace: Path, elsewhere: Path
) -> None:
    from fof_framework.cli import app

    task = workspace / "task.yaml"
    task.write_text("task: t\nworkcell: ../elsewhere/secret.ttl\nsteps: []\n")
    for command in (["task", "show", str(task)], ["validate", str(task)], ["run", str(task)]):
        result = CliRunner().invoke(app, command)
        assert result.exit_code == 2, (command, result.output)
        assert "outside the workspace" in result.stderr
        assert SECRET not in result.output
    allowed = CliRunner().invoke(app, ["--allow-path", str(elsewhere), "task", "show", str(task)])
    assert "outside the workspace" not in allowed.output  # now it is read (and malformed)


def test_a_mesh_file_outside_the_workspace_is_refused(workspace: Path) -> None:
    cell = workspace / "cell.ttl"
    cell.write_text(
        "@prefix fof: <https://w3id.org/fof_framework/ontology#> .\n"
        "@prefix ex: <http://example.org/cell#> .\n"
        "ex:D a fof:Design ; fof:mass 1.0 ; fof:hasGeometry ex:G .\n"
        'ex:G a fof:Mesh ; fof:meshFile "/etc/passwd" .\n'
    )
    kb = KnowledgeBase(skills=False)
    kb.load(cell)
    with pytest.raises(KBError, match=r"ex:D: mesh file '/etc/passwd' leads to /etc/passwd"):
        kb.design("ex:D")


def test_sparql_service_and_from_are_refused_offline(kb: KnowledgeBase) -> None:
    with pytest.raises(KBQueryError, match=r"SERVICE <http://127.0.0.1:9/s> would reach"):
        kb.query("SELECT * WHERE { SERVICE <http://127.0.0.1:9/s> { ?s ?p ?o } }")
    with pytest.raises(KBQueryError, match=r"FROM <file:///etc/passwd>"):
        kb.query("SELECT * FROM <file:///etc/passwd> WHERE { ?s ?p ?o }")
    # the words alone, in a literal, are no reason to refuse
    assert len(kb.query('SELECT ?s WHERE { ?s rdfs:label "SERVICE FROM" }')) == 0
    with policy(AccessPolicy(allow_network=True)):  # allowed: rdflib tries, port 9 refuses
        with pytest.raises(KBQueryError) as info:
            kb.query("SELECT * WHERE { SERVICE <http://127.0.0.1:9/s> { ?s ?p ?o } }")
        assert "would reach the network" not in str(info.value)


@pytest.mark.filterwarnings("ignore:ConjunctiveGraph is deprecated:DeprecationWarning")
def test_json_ld_contexts_are_not_fetched(workspace: Path, elsewhere: Path) -> None:
    remote = workspace / "remote.jsonld"
    remote.write_text('{"@context": "http://127.0.0.1:9/c.jsonld", "@id": "http://e/a"}')
    local = workspace / "local.jsonld"
    local.write_text(
        '{"@context": ["file://' + str(elsewhere / "secret.ttl") + '"], "@id": "http://e/a"}'
    )
    kb = KnowledgeBase(skills=False)
    with pytest.raises(KBParseError, match=r"JSON-LD @context <http://127\.0\.0\.1:9/c\.jsonld>"):
        kb.load(remote)
    with pytest.raises(KBParseError, match="outside the workspace") as info:
        kb.load(local)
    assert SECRET not in str(info.value)
    inline = workspace / "inline.jsonld"
    inline.write_text('{"@context": {"n": "http://e/n"}, "@id": "http://e/a", "n": "x"}')
    kb.load(inline)


def test_hdf5_links_to_other_folders_are_not_followed(workspace: Path, elsewhere: Path) -> None:
    target = elsewhere / "target.h5"
    with h5py.File(target, "w") as handle:
        handle["secret"] = samples(20)
    linked = workspace / "linked.h5"
    with h5py.File(linked, "w") as handle:
        handle.create_group("data")["0"] = h5py.ExternalLink(str(target), "/secret")
        handle["data/0"].attrs["label"] = 1
    with pytest.raises(DemonstrationError, match=r"HDF5 external link /data/0 → .* outside"):
        read_demonstrations(linked)
    with policy(AccessPolicy(allowed_roots=(elsewhere.resolve(),))):
        (demo,) = read_demonstrations(linked)
    np.testing.assert_allclose(demo.position, samples(20)[:, :3])


def test_owl_imports_are_not_fetched_by_the_reasoner(kb: KnowledgeBase) -> None:
    kb.load_data(
        "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
        "<http://e/o> a owl:Ontology ; owl:imports <http://127.0.0.1:9/o.owl> ."
    )
    with pytest.raises(WorkspaceError, match=r"owl:imports <http://127.0.0.1:9/o.owl>"):
        kb.check_consistency()


def test_environment_roots(monkeypatch: pytest.MonkeyPatch, workspace: Path, elsewhere: Path):
    monkeypatch.setenv("FOF_ALLOW_PATHS", os.pathsep.join([str(elsewhere), ""]))
    assert check_reference("../elsewhere/secret.ttl", base=workspace, what="x")
