"""Frames: world/relative poses through spatialParent chains, caching, cycle errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fof_framework.geometry import Pose
from fof_framework.kb import (
    FOF,
    CyclicFrameError,
    DanglingParentError,
    FrameError,
    KnowledgeBase,
    UnknownEntityError,
)

HEADER = """
@prefix fof: <https://w3id.org/fof_framework/ontology#> .
@prefix ex: <http://example.org/frames#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
"""


def transform_ttl(pose: Pose) -> str:
    x, y, z = (repr(float(v)) for v in pose.position)
    qx, qy, qz, qw = (repr(float(v)) for v in pose.quaternion)
    return (
        f'[ a fof:Transform ; fof:x "{x}"^^xsd:double ; fof:y "{y}"^^xsd:double ; '
        f'fof:z "{z}"^^xsd:double ; fof:qx "{qx}"^^xsd:double ; fof:qy "{qy}"^^xsd:double ; '
        f'fof:qz "{qz}"^^xsd:double ; fof:qw "{qw}"^^xsd:double ]'
    )


def chain_ttl(poses: list[Pose], parents: list[str]) -> str:
    lines = [HEADER, "ex:cell a fof:Workcell ; fof:spatialParent fof:world ;"]
    lines.append(f"  fof:transform {transform_ttl(Pose.identity())} .")
    for i, (pose, parent) in enumerate(zip(poses, parents, strict=True)):
        lines.append(f"ex:n{i} a fof:SpatialThing ; fof:spatialParent {parent} ;")
        lines.append(f"  fof:transform {transform_ttl(pose)} .")
    return "\n".join(lines)


coordinate = st.floats(-5.0, 5.0, allow_nan=False)
component = st.floats(-1.0, 1.0, allow_nan=False)


@st.composite
def poses(draw: st.DrawFn) -> Pose:
    q = np.array([draw(component) for _ in range(4)])
    q = q / np.linalg.norm(q) if np.linalg.norm(q) > 1e-3 else np.array([0.0, 0, 0, 1])
    return Pose.from_xyz_quat([draw(coordinate) for _ in range(3)], q)


@st.composite
def trees(draw: st.DrawFn) -> tuple[list[Pose], list[int]]:
    """A random tree: node i's parent is a random earlier node (-1 = the workcell)."""
    n = draw(st.integers(1, 8))
    parent_index = [draw(st.integers(-1, i - 1)) for i in range(n)]
    return [draw(poses()) for _ in range(n)], parent_index


@given(trees())
@settings(max_examples=60, deadline=None)
def test_world_pose_of_random_trees_matches_numpy(tree: tuple[list[Pose], list[int]]) -> None:
    local, parent_index = tree
    parents = ["ex:cell" if p < 0 else f"ex:n{p}" for p in parent_index]
    kb = KnowledgeBase(skills=False)
    kb.load_data(chain_ttl(local, parents))
    expected: list[np.ndarray] = []
    for i, pose in enumerate(local):
        base = np.eye(4) if parent_index[i] < 0 else expected[parent_index[i]]
        expected.append(base @ pose.as_matrix())
    for i in range(len(local)):
        np.testing.assert_allclose(kb.world_pose(f"ex:n{i}").as_matrix(), expected[i], atol=1e-9)
    # relative_pose(a, b) = world(b)^-1 world(a)
    a, b = f"ex:n{len(local) - 1}", "ex:n0"
    np.testing.assert_allclose(
        kb.relative_pose(a, b).as_matrix(),
        np.linalg.inv(expected[0]) @ expected[-1],
        atol=1e-9,
    )


def test_example_chain_goes_through_place_and_storage(kb: KnowledgeBase) -> None:
    place_parent, _ = kb.local_pose("vw:housing_1")
    storage_parent, _ = kb.local_pose(place_parent)
    assert kb.qname(place_parent) == "vw:hs_place_1"
    assert kb.qname(storage_parent) == "vw:housing_storage"
    manual = (
        kb.world_pose("vw:housing_storage")
        @ kb.local_pose("vw:hs_place_1")[1]
        @ kb.local_pose("vw:housing_1")[1]
    )
    assert kb.world_pose("vw:housing_1").is_close(manual)
    # Resting on the storage: the housing's bottom face lies on the storage's top face.
    assert kb.relative_pose("vw:housing_1", "vw:hs_place_1").position[2] > 0


def test_cache_is_invalidated_on_write(kb: KnowledgeBase) -> None:
    before = kb.world_pose("vw:housing_1")
    assert kb.world_pose("vw:housing_1") is before  # cached
    lifted = Pose.from_xyz_quat([0.0, 0.0, 0.1])
    kb.set_pose("vw:housing_storage", "vw:table", kb.local_pose("vw:housing_storage")[1] @ lifted)
    after = kb.world_pose("vw:housing_1")
    np.testing.assert_allclose(after.position - before.position, [0, 0, 0.1], atol=1e-12)


def test_cycle_is_reported_with_the_entities() -> None:
    kb = KnowledgeBase(skills=False)
    identity = transform_ttl(Pose.identity())
    kb.load_data(
        HEADER
        + f"ex:a fof:spatialParent ex:b ; fof:transform {identity} .\n"
        + f"ex:b fof:spatialParent ex:c ; fof:transform {identity} .\n"
        + f"ex:c fof:spatialParent ex:a ; fof:transform {identity} .\n"
    )
    with pytest.raises(CyclicFrameError, match=r"ex:a -> ex:b -> ex:c -> ex:a"):
        kb.world_pose("ex:a")


def test_dangling_parent_is_reported() -> None:
    kb = KnowledgeBase(skills=False)
    kb.load_data(
        HEADER
        + f"ex:a fof:spatialParent ex:ghost ; fof:transform {transform_ttl(Pose.identity())} ."
    )
    with pytest.raises(
        DanglingParentError, match=r"ex:a: spatial parent ex:ghost is not in the knowledge base"
    ):
        kb.world_pose("ex:a")
    with pytest.raises(UnknownEntityError, match="ex:nothing"):
        kb.world_pose("ex:nothing")


def test_broken_transform_names_the_entity() -> None:
    kb = KnowledgeBase(skills=False)
    kb.load_data(
        HEADER
        + "ex:a fof:spatialParent fof:world ; fof:transform [ fof:x 0.0 ; fof:y 0.0 ; fof:z 0.0 ;"
        + " fof:qx 0.0 ; fof:qy 0.0 ; fof:qz 0.0 ; fof:qw 2.0 ] ."
    )
    with pytest.raises(FrameError, match=r"ex:a: invalid transform: .*not unit"):
        kb.world_pose("ex:a")


def test_set_pose_refuses_cycles_and_unknown_parents(kb: KnowledgeBase) -> None:
    with pytest.raises(CyclicFrameError, match="vw:housing_storage"):
        kb.set_pose("vw:housing_storage", "vw:hs_place_1", Pose.identity())
    with pytest.raises(UnknownEntityError, match="vw:ghost"):
        kb.set_pose("vw:housing_1", "vw:ghost", Pose.identity())
    assert kb.qname(kb.local_pose("vw:housing_storage")[0]) == "vw:table"


def test_frame_tree_covers_every_spatial_thing(kb: KnowledgeBase) -> None:
    tree = kb.frame_tree()
    seen = []

    def walk(node) -> None:
        seen.append(node.iri)
        for child in node.children:
            walk(child)

    walk(tree)
    assert tree.iri == FOF.world
    spatial = kb.query("SELECT DISTINCT ?s WHERE { ?s fof:spatialParent ?p }").column("s")
    assert set(spatial) <= set(seen)
