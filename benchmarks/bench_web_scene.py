"""Web 3D view benchmarks: the scene of the example workcell for the page's viewer.

Run:  python benchmarks/bench_web_scene.py [--repeat 50] [--check]
 or:  pytest benchmarks/bench_web_scene.py -n0      (pytest-benchmark statistics)

Times :class:`~fof_framework.web.scene.SceneView` on a headless ``SimWorld`` of the
shipped example workcell (Panda in a ready pose):

* ``geometry()`` first call, cold: every body's visual shapes, the Panda's visual meshes
  read, reduced and colour-split (a fresh ``SceneView``, the mesh cache cleared);
* ``geometry()`` first call, warm: a fresh ``SceneView`` (as every run makes) with the
  reduced meshes still in the module's cache;
* ``geometry()`` cached: the call a page load makes once the scene exists;
* ``poses()``: the world poses sent ~10 times a second while a task runs;
* ``json.dumps(geometry())``: serialising the scene for the page.

Targets (2-core machine): ``poses()`` <= 5 ms (it runs between simulation steps of the
run thread), ``geometry()`` first call <= 2 s cold and <= 50 ms warm, cached <= 1 ms.
The scene's JSON size is printed as well (target < 2 MB). ``--check`` exits 1 when a
target is missed.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pybullet as pb
import pytest
from rich.console import Console

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _report import measure, print_table
from fof_framework.kb import KnowledgeBase
from fof_framework.resources import example_workcell
from fof_framework.sim.world import SimWorld
from fof_framework.web.scene import SceneView, clear_mesh_cache

READY = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)
"""Panda joint angles of the benchmark (a ready pose above the table)."""

MAX_JSON_BYTES = 2_000_000


def example_world() -> SimWorld:
    """A headless world of the example workcell with the arm in :data:`READY`."""
    kb = KnowledgeBase()
    kb.load(example_workcell())
    world = SimWorld(kb)
    assert world.robot_id is not None
    for joint, angle in enumerate(READY):
        pb.resetJointState(world.robot_id, joint, angle, physicsClientId=world.client)
    return world


def scene_bytes(view: SceneView) -> int:
    """Size of the scene as the page receives it (compact JSON), bytes."""
    return len(json.dumps(view.geometry(), separators=(",", ":")).encode())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeat", type=int, default=50, help="repetitions per measurement")
    parser.add_argument("--check", action="store_true", help="exit 1 when a target is missed")
    args = parser.parse_args(argv)
    console = Console(width=110)
    with example_world() as world:
        view = SceneView(world)
        size = scene_bytes(view)
        scene = view.geometry()
        meshes = [p for o in scene["objects"] for p in o["parts"] if p["shape"] == "mesh"]
        vertices = sum(len(p["vertices"]) // 3 for p in meshes)
        console.print(
            f"scene: {len(scene['objects'])} objects, {len(meshes)} meshes, {vertices} mesh "
            f"vertices, JSON {size / 1e6:.3f} MB (target < {MAX_JSON_BYTES / 1e6:.0f} MB)"
        )
        cold = measure(
            lambda: SceneView(world).geometry(), max(1, args.repeat // 10), clear_mesh_cache
        )
        warm = measure(lambda: SceneView(world).geometry(), args.repeat)
        cached = measure(view.geometry, args.repeat)
        poses = measure(view.poses, args.repeat)
        dumps = measure(lambda: json.dumps(view.geometry()), max(1, args.repeat // 10))
        count = len(view.poses())
    rows: list[tuple[str, float, float, float | None]] = [
        ("geometry() first call, cold", *cold, 2.0),
        ("geometry() first call, warm", *warm, 50e-3),
        ("geometry() cached", *cached, 1e-3),
        (f"poses() ({count} objects)", *poses, 5e-3),
        ("json.dumps(geometry())", *dumps, None),
    ]
    failed = print_table(console, "fof_framework web 3D view", rows)
    failed += size >= MAX_JSON_BYTES
    return 1 if failed and args.check else 0


# ---------------------------------------------------------------- pytest-benchmark


@pytest.fixture(scope="module")
def world() -> Iterator[SimWorld]:
    with example_world() as w:
        yield w


def test_geometry_first_call_cold(benchmark: Any, world: SimWorld) -> None:
    scene = benchmark.pedantic(
        lambda: SceneView(world).geometry(), setup=clear_mesh_cache, rounds=5, iterations=1
    )
    assert scene["objects"]


def test_geometry_first_call_warm(benchmark: Any, world: SimWorld) -> None:
    SceneView(world).geometry()
    scene = benchmark(lambda: SceneView(world).geometry())
    assert scene["objects"]


def test_geometry_cached(benchmark: Any, world: SimWorld) -> None:
    view = SceneView(world)
    view.geometry()
    benchmark.extra_info["json_bytes"] = scene_bytes(view)
    assert benchmark(view.geometry) is view.geometry()


def test_poses(benchmark: Any, world: SimWorld) -> None:
    view = SceneView(world)
    view.geometry()
    poses = benchmark(view.poses)
    assert set(poses) == {obj["id"] for obj in view.geometry()["objects"]}


if __name__ == "__main__":
    sys.exit(main())
