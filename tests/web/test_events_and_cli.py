"""Server-sent events from worker threads, recording from the page, and ``fof serve``."""

from __future__ import annotations

import asyncio
import threading
from pathlib import Path
from typing import Any

import pytest

from fof_framework.web.events import EventHub
from fof_framework.web.workspace import Workspace, WorkspacePathError

from ..conftest import run_fof


def test_events_published_in_a_thread_reach_every_stream_in_order() -> None:
    hub = EventHub()

    async def listen(count: int) -> list[str]:
        stream = hub.stream(keepalive=5.0)
        assert (await anext(stream)).startswith("retry:")
        ready.set()
        got = [await anext(stream) for _ in range(count)]
        await stream.aclose()
        return got

    async def main() -> list[list[str]]:
        listeners = [asyncio.create_task(listen(3)) for _ in range(2)]
        await asyncio.get_running_loop().run_in_executor(None, ready.wait)
        await asyncio.sleep(0.05)  # both subscribed
        worker = threading.Thread(target=lambda: [hub.publish("run", {"n": n}) for n in range(3)])
        worker.start()
        worker.join()
        return await asyncio.gather(*listeners)

    ready = threading.Event()
    results: list[list[list[str]]] = []
    # a loop of its own in a thread: Playwright's sync API may own this thread's loop
    runner = threading.Thread(target=lambda: results.append(asyncio.run(main())))
    runner.start()
    runner.join(60)
    assert results, "the streams did not finish"
    for events in results[0]:
        assert events == [f'event: run\ndata: {{"n":{n}}}\n\n' for n in range(3)]
    assert hub.published == 3


def test_workspace_refuses_paths_out_of_it(tmp_path: Path) -> None:
    workspace = Workspace(tmp_path / "ws")
    assert workspace.resolve("a/b.yaml", suffixes=(".yaml",)) == workspace.root / "a" / "b.yaml"
    (tmp_path / "outside").mkdir()
    (workspace.root / "link").symlink_to(tmp_path / "outside")
    for bad in ("../x.yaml", "link/x.yaml", "/etc/x.yaml", "", "x\x00.yaml"):
        with pytest.raises(WorkspacePathError):
            workspace.resolve(bad, suffixes=(".yaml",))
    first = workspace.upload_path("../../t.h5")
    assert first.parent == workspace.uploads and first.name == "t.h5"
    first.write_bytes(b"1")
    assert workspace.upload_path("t.h5").name == "t-2.h5"  # never replaces an upload
    with pytest.raises(WorkspacePathError, match="HDF5"):
        workspace.upload_path("t.csv")


@pytest.mark.sim
def test_recording_a_whole_task_streams_all_consolidation_states(client: Any) -> None:
    """The teaching simulator records a stamping task from the page (a sequence file);
    its replay goes through Algorithm 3 and accepting it adds the recognized steps."""
    server = client.app.state.server
    events: list[dict[str, Any]] = []
    server.demos.hub = type("Collect", (), {"publish": lambda _, k, d: events.append(d)})()
    info = client.post("/api/demonstrations/record", json={"kind": "stamping", "seed": 0})
    assert info.status_code == 200, info.text
    demo = info.json()["demonstrations"][0]
    assert demo["whole_task"] is True and info.json()["file"].endswith(".h5")
    client.post(f"/api/demonstrations/{info.json()['id']}/0/recognize", json={"speed": 0})
    server.demos.wait(info.json()["id"], 0)
    assert events[-1]["done"] and "error" not in events[-1], events[-1]
    states = {s["state"] for e in events for u in e.get("updates", []) for s in u["skills"]}
    assert states == {"preliminary", "symbolic", "consolidated"}
    added = client.post(
        f"/api/demonstrations/{info.json()['id']}/0/accept", json={"revision": 1}
    ).json()
    skills = [s["skill"] for s in added["task"]["steps"]]
    assert "press" in skills and "pick" in skills and "place" in skills
    unknown = client.post("/api/demonstrations/record", json={"kind": "juggling"})
    assert unknown.status_code == 400 and "touch" in unknown.json()["detail"]


def test_fof_serve_help_and_bad_options(tmp_path: Path) -> None:
    help_text = run_fof("serve", "--help").stdout
    assert "--workcell" in help_text and "--port" in help_text and "Examples" in help_text
    bad = run_fof("serve", "--port", "70000")
    assert bad.returncode == 2 and "--port" in bad.stderr
    missing = run_fof("serve", "--workcell", str(tmp_path / "none.ttl"))
    assert missing.returncode == 2 and "none.ttl" in missing.stderr
    wrong = run_fof("serve", "--task", str(tmp_path / "task.txt"))
    assert wrong.returncode == 2 and ".yaml" in wrong.stderr
    broken = tmp_path / "broken.yaml"
    broken.write_text("task: [unclosed\n")
    refused = run_fof("serve", "--task", str(broken), "--port", "0")
    assert refused.returncode == 1 and "broken.yaml" in refused.stderr
