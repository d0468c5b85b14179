"""The 3D scene the page's viewer draws (web/scene.py), on the shipped example workcell."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator

import numpy as np
import pybullet as pb
import pytest

from fof_framework.geometry import Pose
from fof_framework.kb import KnowledgeBase
from fof_framework.resources import example_workcell
from fof_framework.sim.world import SimWorld
from fof_framework.web import scene as scene_module
from fof_framework.web.scene import MAX_MESH_VERTICES, SceneView, decimate

pytestmark = pytest.mark.sim

# a configuration away from zero, so link frames, inertial frames and visual frames differ
ARM = (0.4, -0.5, 0.3, -2.0, 0.5, 1.8, -0.7)
PANDA_LINKS = (
    "panda_link0",
    "panda_link1",
    "panda_link2",
    "panda_link3",
    "panda_link4",
    "panda_link5",
    "panda_link6",
    "panda_link7",
    "panda_hand",
    "panda_leftfinger",
    "panda_rightfinger",
)
SHAPES = {"box", "cylinder", "sphere", "mesh"}


def _example() -> KnowledgeBase:
    kb = KnowledgeBase()
    kb.load(example_workcell())
    return kb


def _pose_arm(world: SimWorld) -> None:
    assert world.robot_id is not None
    for joint, angle in enumerate(ARM):
        pb.resetJointState(world.robot_id, joint, angle, physicsClientId=world.client)


@pytest.fixture(scope="module")
def world() -> Iterator[SimWorld]:
    with SimWorld(_example()) as w:
        _pose_arm(w)
        yield w


@pytest.fixture(scope="module")
def view(world: SimWorld) -> SceneView:
    return SceneView(world)


@pytest.fixture(scope="module")
def objects(view: SceneView) -> dict[str, dict]:
    return {obj["id"]: obj for obj in view.geometry()["objects"]}


def _matrix(pose: list[float]) -> tuple[np.ndarray, np.ndarray]:
    rotation = np.array(pb.getMatrixFromQuaternion(pose[3:7])).reshape(3, 3)
    return rotation, np.array(pose[:3])


def _world_vertices(obj: dict, pose: list[float] | None = None) -> np.ndarray:
    """Mesh vertices of an object in the world (object pose · part offset · vertex)."""
    rotation, translation = _matrix(pose or obj["pose"])
    points = []
    for part in obj["parts"]:
        if part["shape"] != "mesh":
            continue
        r, t = _matrix(part["offset"])
        local = np.array(part["vertices"]).reshape(-1, 3) @ r.T + t
        points.append(local @ rotation.T + translation)
    return np.vstack(points)


def _same_pose(a: list[float], b: Pose | tuple, tol: float = 2e-4) -> bool:
    position, quaternion = (b.position, b.quaternion) if isinstance(b, Pose) else b
    q = np.asarray(quaternion)
    return bool(
        np.allclose(a[:3], position, atol=tol) and abs(abs(float(np.dot(a[3:], q))) - 1) < tol
    )


def test_every_artifact_with_a_design_is_an_object(world: SimWorld, objects: dict) -> None:
    kb = world.kb
    expected = [a for a in kb.artifacts() if kb.design_of(a) is not None and a != world.robot_iri]
    assert expected
    for artifact in expected:
        obj = objects[kb.qname(artifact)]
        assert obj["label"] == (kb.label(artifact) or kb.qname(artifact))
        assert obj["group"] == kb.qname(artifact)
        assert obj["kind"] in {"artifact", "fixture", "tool"}
        assert obj["parts"], obj["id"]
    assert objects["vw:table"]["kind"] == "fixture"
    assert objects["vw:fixture"]["kind"] == "fixture"
    assert objects["vw:housing_1"]["kind"] == "artifact"
    assert "vw:valve/link1" in objects  # the mechanism's handle moves on its own


def test_parts_have_valid_shapes(objects: dict) -> None:
    for obj in objects.values():
        assert obj["kind"] in {"artifact", "robot", "tool", "fixture"}
        assert len(obj["pose"]) == 7
        for part in obj["parts"]:
            assert part["shape"] in SHAPES
            offset = part["offset"]
            assert len(offset) == 7 and math.isclose(np.linalg.norm(offset[3:]), 1, abs_tol=1e-4)
            assert len(part["color"]) == 4 and all(0 <= c <= 1 for c in part["color"])
            if part["shape"] == "box":
                assert len(part["size"]) == 3 and min(part["size"]) > 0
            elif part["shape"] == "cylinder":
                assert part["radius"] > 0 and part["length"] > 0
            elif part["shape"] == "sphere":
                assert part["radius"] > 0
            else:
                vertices, indices = part["vertices"], part["indices"]
                assert vertices and len(vertices) % 3 == 0
                assert indices and len(indices) % 3 == 0
                assert min(indices) >= 0 and max(indices) < len(vertices) // 3
                assert all(isinstance(i, int) for i in indices)


def test_primitives_match_the_designs(world: SimWorld, objects: dict) -> None:
    kb = world.kb
    for qname, obj in objects.items():
        if "/" in qname:
            continue
        design_iri = kb.design_of(kb.iri(qname))
        assert design_iri is not None
        geometry = kb.design(design_iri).geometry
        (part,) = obj["parts"]
        if geometry.kind == "box":
            assert part["shape"] == "box"
            assert np.allclose(part["size"], geometry.size, atol=1e-5)
        elif geometry.kind == "cylinder":
            assert part["shape"] == "cylinder"
            assert math.isclose(part["radius"], geometry.radius, abs_tol=1e-5)
            assert math.isclose(part["length"], geometry.height, abs_tol=1e-5)
        else:
            assert part["shape"] == "mesh"  # the housing with a bore: its own triangles
            assert len(part["indices"]) >= 3 * 100


def test_artifact_poses_match_the_simulation(
    world: SimWorld, view: SceneView, objects: dict
) -> None:
    poses = view.poses()
    for artifact in world.bodies:
        if artifact == world.robot_iri:
            continue
        qname = world.kb.qname(artifact)
        assert _same_pose(objects[qname]["pose"], world.pose_of(artifact)), qname
        assert _same_pose(poses[qname], world.pose_of(artifact)), qname
    assert set(poses) == set(objects)


def test_poses_follow_the_simulation(world: SimWorld, view: SceneView) -> None:
    body = world.body_of("vw:housing_1")
    before = world.pose_of(body)
    turn = np.array([0.0, 0.0, math.sin(math.pi / 8), math.cos(math.pi / 8)])
    moved = Pose(before.position + np.array([0.05, 0.02, 0.1]), turn)
    try:
        world.set_pose(body, moved)
        assert _same_pose(view.poses()["vw:housing_1"], moved)
    finally:
        world.set_pose(body, before)


def test_robot_links_are_objects(world: SimWorld, objects: dict) -> None:
    robot = world.kb.qname(world.robot_iri)
    for link in PANDA_LINKS:
        obj = objects[f"{robot}/{link}"]
        assert obj["kind"] == "robot" and obj["group"] == robot
        assert obj["parts"] and all(p["shape"] == "mesh" for p in obj["parts"])
    assert f"{robot}/panda_grasptarget" not in objects  # a frame without geometry
    # the visual meshes carry their material colours (white shells, dark joints)
    colours = {tuple(p["color"][:3]) for p in objects[f"{robot}/panda_hand"]["parts"]}
    assert len(colours) >= 2


def test_robot_link_poses_are_pybullets_link_frames(world: SimWorld, view: SceneView) -> None:
    assert world.robot_id is not None
    robot = world.kb.qname(world.robot_iri)
    poses = view.poses()
    for name, index in world.link_index.items():
        key = f"{robot}/{name}"
        if key not in poses:
            continue
        state = pb.getLinkState(
            world.robot_id, index, computeForwardKinematics=True, physicsClientId=world.client
        )
        assert _same_pose(poses[key], (state[4], state[5])), name
    # the base's link frame is the robot's frame (not its centre of mass, 5 cm higher)
    base = poses[f"{robot}/panda_link0"]
    assert _same_pose(base, world.pose_of(world.robot_id))
    assert _same_pose(base, world.kb.world_pose(world.robot_iri))


def test_robot_meshes_land_where_pybullet_puts_the_links(
    world: SimWorld, view: SceneView, objects: dict
) -> None:
    """The visual meshes, placed as the viewer places them, cover pybullet's collision
    meshes of the same links (collision vertices in the link's centre-of-mass frame)."""
    assert world.robot_id is not None
    robot, c = world.kb.qname(world.robot_iri), world.client
    poses = view.poses()
    for name in PANDA_LINKS:
        index = world.link_index.get(name, -1)
        if index < 0:
            com = pb.getBasePositionAndOrientation(world.robot_id, physicsClientId=c)
        else:
            state = pb.getLinkState(
                world.robot_id, index, computeForwardKinematics=True, physicsClientId=c
            )
            com = (state[0], state[1])
        rotation, translation = _matrix([*com[0], *com[1]])
        collision = np.array(pb.getMeshData(world.robot_id, index, physicsClientId=c)[1])
        collision = collision @ rotation.T + translation
        visual = _world_vertices(objects[f"{robot}/{name}"], poses[f"{robot}/{name}"])
        # visual and collision meshes of the Panda differ by a few millimetres
        assert np.abs(visual.min(axis=0) - collision.min(axis=0)).max() < 0.006, name
        assert np.abs(visual.max(axis=0) - collision.max(axis=0)).max() < 0.006, name
        if name == "panda_link1":
            # had the visual frame been taken relative to the inertial frame, link 1
            # would be 6.4 cm off: the test tells the two conventions apart
            inertial = np.array(pb.getDynamicsInfo(world.robot_id, index, physicsClientId=c)[3])
            assert np.linalg.norm(inertial) > 0.05


def test_scene_is_json_and_small(view: SceneView) -> None:
    text = json.dumps(view.geometry(), allow_nan=False, separators=(",", ":"))
    assert len(text) < 2_000_000
    assert json.loads(text) == view.geometry()
    assert json.loads(json.dumps(view.poses(), allow_nan=False)) == view.poses()


def test_meshes_respect_the_vertex_cap(world: SimWorld, view: SceneView) -> None:
    for obj in view.geometry()["objects"]:
        for part in obj["parts"]:
            if part["shape"] == "mesh":
                assert len(part["vertices"]) // 3 <= view.max_mesh_vertices <= MAX_MESH_VERTICES
    small = SceneView(world, max_mesh_vertices=300)
    robot = world.kb.qname(world.robot_iri)
    for obj in small.geometry()["objects"]:
        meshes = [p for p in obj["parts"] if p["shape"] == "mesh"]
        assert sum(len(p["vertices"]) // 3 for p in meshes) <= 300 + 4 * len(meshes)
        if obj["group"] == robot:
            assert meshes and all(p["indices"] for p in meshes)
    with pytest.raises(ValueError):
        SceneView(world, max_mesh_vertices=MAX_MESH_VERTICES + 1)


def test_decimate_keeps_the_shape() -> None:
    # a fine UV sphere (~10 000 vertices) reduced to 500
    rings, segments = 100, 100
    theta = np.linspace(0, np.pi, rings + 1)
    phi = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    vertices = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1)
    vertices = vertices.reshape(-1, 3)
    faces = []
    for i in range(rings):
        for j in range(segments):
            a, b = i * segments + j, i * segments + (j + 1) % segments
            faces += [[a, a + segments, b + segments], [a, b + segments, b]]
    v, f = decimate(vertices, np.array(faces), 500)
    assert 100 < len(v) <= 500 and len(f) > 200
    radii = np.linalg.norm(v, axis=1)
    assert radii.min() > 0.9 and radii.max() < 1.0001
    assert f.max() < len(v)


def test_geometry_is_cached(view: SceneView) -> None:
    assert view.geometry() is view.geometry()
    assert not view.stale


def test_geometry_follows_bodies_added_and_removed(kb: KnowledgeBase) -> None:
    with SimWorld(kb) as world:
        view = SceneView(world)
        first = view.geometry()
        design = kb.design_of(kb.iri("vw:box_1"))
        assert design is not None
        kb.add_artifact("vw:extra_box", design, "fof:world", Pose.from_xyz_quat([0.3, 0.3, 0.8]))
        world.sync_from_kb()
        assert view.stale
        assert "vw:extra_box" not in view.poses()  # not drawn yet: no geometry sent
        second = view.geometry()
        assert second is not first
        assert "vw:extra_box" in {obj["id"] for obj in second["objects"]}
        assert _same_pose(view.poses()["vw:extra_box"], world.pose_of("vw:extra_box"))
        kb.remove_artifact("vw:extra_box")
        world.sync_from_kb()
        assert "vw:extra_box" not in view.poses()
        assert "vw:extra_box" not in {obj["id"] for obj in view.geometry()["objects"]}


def test_without_mesh_files_the_collision_geometry_is_shown(
    world: SimWorld, objects: dict, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(scene_module, "_safe_mesh_file", lambda name: None)
    fallback = {obj["id"]: obj for obj in SceneView(world).geometry()["objects"]}
    assert set(fallback) == set(objects)
    robot = world.kb.qname(world.robot_iri)
    for name in PANDA_LINKS:
        obj = fallback[f"{robot}/{name}"]
        assert obj["parts"] and all(p["shape"] == "mesh" for p in obj["parts"])
        # convex hulls of the collision meshes: same extent as the visual meshes
        hull, visual = _world_vertices(obj), _world_vertices(objects[f"{robot}/{name}"])
        assert np.abs(hull.min(axis=0) - visual.min(axis=0)).max() < 0.006, name
    # pybullet keeps no triangles of the static concave housing: its bounds are shown
    (part,) = fallback["vw:target_housing"]["parts"]
    assert part["shape"] == "box"
    assert np.allclose(part["size"], [0.05, 0.05, 0.04], atol=0.005)


def test_only_mesh_files_are_read(tmp_path) -> None:
    text = tmp_path / "notes.txt"
    text.write_text("v 0 0 0\n")
    assert scene_module._safe_mesh_file(str(text)) is None
    assert scene_module._safe_mesh_file(str(tmp_path)) is None
    assert scene_module._safe_mesh_file(str(tmp_path / "missing.obj")) is None
    assert scene_module._safe_mesh_file("unknown_file") is None
    # an OBJ's material library must lie beside it
    inner = tmp_path / "inner"
    inner.mkdir()
    (tmp_path / "outside.mtl").write_text("newmtl red\nKd 1 0 0\n")
    (inner / "beside.mtl").write_text("newmtl red\nKd 1 0 0\n")
    obj = inner / "tri.obj"
    obj.write_text("mtllib ../outside.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert scene_module._safe_mesh_file(str(obj)) == obj
    (mesh,) = scene_module._read_obj(obj)
    assert mesh.rgba == (1.0, 1.0, 1.0, 1.0)
    obj.write_text("mtllib beside.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (mesh,) = scene_module._read_obj(obj)
    assert mesh.rgba == (1.0, 0.0, 0.0, 1.0)
