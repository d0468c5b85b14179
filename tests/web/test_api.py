"""The web editor's HTTP API, without a browser (FastAPI's test client)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from fof_framework.kb.taskfiles import load_task as load_task_file


def _task(client: Any) -> dict[str, Any]:
    response = client.get("/api/task")
    assert response.status_code == 200
    return response.json()


def _add(client: Any, revision: int, skill: str, params: dict[str, Any], **extra: Any) -> Any:
    body = {"revision": revision, "skill": skill, "params": params, **extra}
    return client.post("/api/task/steps", json=body)


def test_a_new_task_is_written_at_once_and_starts_empty(client: Any) -> None:
    task = _task(client)
    assert task["steps"] == [] and task["revision"] == 1
    assert Path(task["path"]).is_file()
    assert client.get("/api/health").json()["ok"] is True


def test_openapi_documents_the_api(client: Any) -> None:
    schema = client.get("/openapi.json").json()
    for path in (
        "/api/task",
        "/api/task/steps",
        "/api/task/steps/{index}/options/{parameter}",
        "/api/demonstrations/{file_id}/{index}/accept",
        "/api/run",
    ):
        assert path in schema["paths"], path
    assert "TaskState" in schema["components"]["schemas"]


def test_the_palette_lists_the_skill_library(client: Any) -> None:
    skills = {s["name"]: s for s in client.get("/api/skills").json()}
    assert {"pick", "place", "touch", "equip_device", "insert"} <= set(skills)
    touch = {p["name"]: p for p in skills["touch"]["parameters"]}
    assert touch["storage"]["type"] == "fof:StorageDevice" and touch["storage"]["required"]
    assert touch["speed"]["default"] == pytest.approx(0.03)


def test_options_offer_only_the_values_valid_at_the_step(client: Any) -> None:
    options = client.get("/api/task/steps/0/options/tool", params={"skill": "equip_device"}).json()
    assert options["values"] == ["vw:gripper"] and options["labels"]["vw:gripper"]
    task = _add(client, 1, "equip_device", {"tool": "vw:gripper"}).json()
    assert task["revision"] == 2
    # every place of the housing storage is believed occupied; after the pick of the
    # first housing, its place is the one free place a housing fits (anticipated world)
    assert _add(client, 2, "pick", {"object": "vw:HousingDesign"}).status_code == 200
    place = client.get("/api/task/steps/2/options/place", params={"skill": "place"}).json()
    assert place["values"] == ["vw:hs_place_1"] and place["exact"]
    # outputs of earlier steps of a fitting type are offered as references
    touch = client.get("/api/task/steps/2/options/object", params={"skill": "touch"}).json()
    assert touch["type"] == "fof:Design" and "vw:HousingDesign" in touch["values"]
    assert client.get("/api/task/steps/9/options/object").status_code == 400


def test_an_invalid_value_is_refused_with_step_skill_and_parameter(client: Any) -> None:
    _add(client, 1, "equip_device", {"tool": "vw:gripper"})
    response = _add(client, 2, "touch", {"storage": "vw:housing_storage", "object": "vw:nothing"})
    assert response.status_code == 400
    body = response.json()
    assert body["step"] == 1 and body["skill"] == "touch" and "vw:nothing" in body["detail"]
    added = _add(
        client, 2, "touch", {"storage": "vw:housing_storage", "object": "vw:HousingDesign"}
    )
    assert added.status_code == 200
    wrong = client.put(
        "/api/task/steps/1/params/speed", json={"revision": 3, "value": "fast"}
    ).json()
    assert wrong["parameter"] == "speed" and "float" in wrong["detail"]
    assert _task(client)["revision"] == 3  # nothing changed
    ok = client.put("/api/task/steps/1/params/speed", json={"revision": 3, "value": "0.02"})
    assert ok.json()["steps"][1]["params"]["speed"]["value"] == pytest.approx(0.02)


def test_a_stale_revision_is_a_conflict_and_changes_nothing(client: Any) -> None:
    _add(client, 1, "equip_device", {"tool": "vw:gripper"})
    # a second tab still at revision 1 edits: refused, the first tab's step stays
    response = _add(client, 1, "move", {})
    assert response.status_code == 409 and "another tab" in response.json()["detail"]
    task = _task(client)
    assert [s["skill"] for s in task["steps"]] == ["equip_device"] and task["revision"] == 2


def test_an_edit_of_the_file_from_outside_is_a_conflict(client: Any) -> None:
    task = _task(client)
    path = Path(task["path"])
    path.write_text(path.read_text() + "# edited by hand\n")
    response = _add(client, 1, "equip_device", {"tool": "vw:gripper"})
    assert response.status_code == 409 and "changed outside" in response.json()["detail"]
    assert path.read_text().endswith("# edited by hand\n")
    assert _task(client)["steps"] == []
    # reading the file again ends the conflict
    reloaded = client.post("/api/task/reload").json()
    assert _add(client, reloaded["revision"], "equip_device", {"tool": "vw:gripper"}).is_success
    path.write_text("task: [broken\n")
    broken = client.post("/api/task/reload")
    assert broken.status_code == 400 and "cannot be read" in broken.json()["detail"]
    assert len(_task(client)["steps"]) == 1  # the session keeps what it had


def test_edits_move_duplicate_delete_undo_and_save_to_the_file(client: Any) -> None:
    _add(client, 1, "equip_device", {"tool": "vw:gripper"})
    assert _add(client, 2, "move", {"target": "vw:housing_storage"}).status_code == 200
    r = client.post("/api/task/steps/1/duplicate", json={"revision": 3}).json()
    assert [s["skill"] for s in r["steps"]] == ["equip_device", "move", "move"]
    r = client.post("/api/task/steps/0/move", json={"revision": 4, "to": 2}).json()
    assert [s["skill"] for s in r["steps"]] == ["move", "move", "equip_device"]
    r = client.delete("/api/task/steps/0", params={"revision": 5}).json()
    assert [s["skill"] for s in r["steps"]] == ["move", "equip_device"]
    r = client.post("/api/task/undo", json={"revision": 6}).json()
    assert len(r["steps"]) == 3 and r["can_redo"]
    saved = load_task_file(Path(r["path"]))
    assert [s.skill for s in saved.steps] == ["move", "move", "equip_device"]


def test_save_as_and_open_stay_inside_the_workspace(client: Any, tmp_path: Path) -> None:
    _add(client, 1, "equip_device", {"tool": "vw:gripper"})
    for outside in ("../escape.yaml", str(tmp_path / "elsewhere.yaml"), "/etc/passwd"):
        response = client.post("/api/task/save-as", json={"path": outside, "revision": 2})
        assert response.status_code == 400 and "outside the workspace" in response.json()["detail"]
    assert not (tmp_path / "escape.yaml").exists()
    bad = client.post("/api/task/save-as", json={"path": "notes.txt", "revision": 2})
    assert bad.status_code == 400 and ".yaml" in bad.json()["detail"]
    ttl = client.post("/api/task/save-as", json={"path": "copies/t.ttl", "revision": 2})
    assert ttl.status_code == 400  # no such folder: nothing created
    saved = client.post("/api/task/save-as", json={"path": "copy.ttl", "revision": 2}).json()
    assert saved["path"].endswith("copy.ttl") and saved["revision"] == 3
    assert [s.skill for s in load_task_file(Path(saved["path"])).steps] == ["equip_device"]
    files = client.get("/api/task/files").json()
    assert files["current"] == "copy.ttl" and "task.yaml" in files["files"]
    opened = client.post("/api/task/open", json={"path": "task.yaml"}).json()
    assert opened["path"].endswith("task.yaml") and opened["revision"] == 4
    missing = client.post("/api/task/open", json={"path": "none.yaml"})
    assert missing.status_code == 400


def test_downloads_as_yaml_and_turtle(client: Any) -> None:
    _add(client, 1, "equip_device", {"tool": "vw:gripper"})
    text = client.get("/api/task/download", params={"format": "yaml"}).text
    assert yaml.safe_load(text)["steps"][0]["skill"] == "equip_device"
    ttl = client.get("/api/task/download", params={"format": "ttl"})
    assert ttl.status_code == 200 and "EquipDeviceSkill" in ttl.text
    assert client.get("/api/task/download", params={"format": "exe"}).status_code == 400


def test_the_workcell_lists_frames_artifacts_and_occupations(client: Any) -> None:
    data = client.get("/api/workcell").json()
    assert data["frames"]["id"] == "fof:world" and data["frames"]["children"]
    storages = {s["id"]: s for s in data["storages"]}
    places = {p["id"]: p for p in storages["vw:housing_storage"]["places"]}
    assert places["vw:hs_place_3"]["occupied_by"] == ["vw:housing_4"]
    artifacts = {a["id"]: a for a in data["artifacts"]}
    assert artifacts["vw:housing_4"]["design"] == "vw:HousingDesign"


# ---------------------------------------------------------------------- uploads


def test_uploads_are_size_limited_checked_and_kept_in_the_workspace(
    client: Any, touch_demo_file: Path
) -> None:
    big = client.post(
        "/api/demonstrations", params={"filename": "big.h5"}, content=b"\0" * (3 * 1024 * 1024)
    )
    assert big.status_code == 413 and "upload limit" in big.json()["detail"]
    junk = client.post("/api/demonstrations", params={"filename": "junk.h5"}, content=b"nope")
    assert junk.status_code == 400 and "junk.h5" in junk.json()["detail"]
    wrong = client.post("/api/demonstrations", params={"filename": "x.exe"}, content=b"1")
    assert wrong.status_code == 400 and ".h5" in wrong.json()["detail"]
    sneaky = client.post(
        "/api/demonstrations",
        params={"filename": "../../sneaky.h5"},
        content=touch_demo_file.read_bytes(),
    )
    assert sneaky.status_code == 200
    kept = Path(client.get("/api/task").json()["path"]).parent / "demonstrations"
    assert sorted(p.name for p in kept.iterdir()) == ["sneaky.h5"]  # the junk was not kept
    info = sneaky.json()
    assert info["demonstrations"][0]["samples"] > 100
    assert info["demonstrations"][0]["whole_task"] is False


class _Collect:
    """An event hub stand-in that keeps what is published (the real hub needs a loop)."""

    def __init__(self) -> None:
        self.events: list[tuple[str, Any]] = []

    def publish(self, kind: str, data: Any) -> None:
        self.events.append((kind, data))


def test_recognition_streams_updates_then_accept_adds_a_parameterized_touch(
    client: Any, touch_demo_file: Path
) -> None:
    server = client.app.state.server
    info = client.post(
        "/api/demonstrations",
        params={"filename": "touch0.h5"},
        content=touch_demo_file.read_bytes(),
    ).json()
    collect = _Collect()
    server.demos.hub = collect
    assert client.post(f"/api/demonstrations/{info['id']}/0/recognize", json={"speed": 0}).json()
    server.demos.wait(info["id"], 0)
    events = [data for kind, data in collect.events if kind == "recognition"]
    assert events[-1]["done"] and "error" not in events[-1]
    states = {s["state"] for e in events for u in e.get("updates", []) for s in u["skills"]}
    assert "consolidated" in states and len(states) >= 2  # it changed while streaming
    assert sum(len(e.get("samples", [])) for e in events) == info["demonstrations"][0]["samples"]
    final = client.get(f"/api/demonstrations/{info['id']}/0/samples").json()["skills"]
    assert final and all(s["state"] == "consolidated" and s["scores"] for s in final)

    _add(client, 1, "equip_device", {"tool": "vw:gripper"})
    accepted = client.post(f"/api/demonstrations/{info['id']}/0/accept", json={"revision": 2})
    assert accepted.status_code == 200, accepted.text
    body = accepted.json()
    assert body["added"] == [1]
    step = body["task"]["steps"][1]
    assert step["skill"] == "touch" and step["params"]["storage"]["value"] == "vw:housing_storage"
    assert step["origin"]["file"] == "demonstrations/touch0.h5" and step["origin"]["alternatives"]
    # correcting the recognition: a ranked alternative replaces the skill
    other = next(a["skill"] for a in step["origin"]["alternatives"] if a["skill"] != "touch")
    relabel = client.post("/api/task/steps/1/relabel", json={"revision": 3, "skill": other})
    assert relabel.status_code in (200, 400)  # 400 names why that skill does not fit here
    if relabel.status_code == 400:
        assert relabel.json()["step"] == 1
    missing = client.post("/api/demonstrations/99/0/accept", json={"revision": 3})
    assert missing.status_code == 400 and "no demonstration file 99" in missing.json()["detail"]


# ---------------------------------------------------------------------- runs


@pytest.mark.sim
def test_a_run_reports_every_step_and_offers_the_resulting_kb(
    client: Any, touch_demo_file: Path
) -> None:
    server = client.app.state.server
    collect = _Collect()
    server.runs.hub = collect
    assert client.post("/api/run", json={"revision": 1}).status_code == 400  # no steps yet
    _add(client, 1, "equip_device", {"tool": "vw:gripper"})
    _add(client, 2, "touch", {"storage": "vw:housing_storage", "object": "vw:HousingDesign"})
    pick = {"artifact": {"from_step": 1, "output": "touched_artifact"}}
    assert _add(client, 3, "pick", pick).status_code == 200
    started = client.post("/api/run", json={"revision": 4}).json()
    assert [s["state"] for s in started["steps"]] == ["pending"] * 3
    assert client.post("/api/run", json={"revision": 4}).status_code == 409  # one at a time
    server.runs.wait(300)
    state = client.get("/api/run").json()
    assert state["status"] == "succeeded", state
    assert [s["state"] for s in state["steps"]] == ["succeeded"] * 3
    assert (
        state["steps"][2]["outputs"]["picked_artifact"]
        == state["steps"][1]["outputs"]["touched_artifact"]
    )
    assert state["report"]["outcome"] == "success"
    kinds = [kind for kind, _ in collect.events]
    assert "poses" in kinds and "scene" in kinds
    seen = [
        (s["index"], s["state"]) for kind, d in collect.events if kind == "run" for s in d["steps"]
    ]
    assert (1, "running") in seen  # live status, not only the end
    kb = client.get("/api/run/kb.ttl")
    assert kb.status_code == 200 and "vw:housing_1" in kb.text and "fof:Execution" in kb.text
    scene = client.get("/api/scene", params={"run": True}).json()
    assert any(o["kind"] == "robot" for o in scene["objects"])


@pytest.mark.sim
def test_a_failing_run_says_which_step_and_why(client: Any) -> None:
    server = client.app.state.server
    # a touch 15 cm beside the row of housings finds nothing to touch
    touch = {"storage": "vw:housing_storage", "object": "vw:HousingDesign", "lateral_offset": 0.15}
    assert _add(client, 1, "touch", touch).status_code == 200
    _add(client, 2, "pick", {"artifact": {"from_step": 0, "output": "touched_artifact"}})
    client.post("/api/run", json={"revision": 3})
    server.runs.wait(300)
    state = client.get("/api/run").json()
    assert state["status"] == "failed", state
    assert state["steps"][0]["state"] == "failed" and state["steps"][0]["reason"]
    assert state["steps"][1]["state"] == "not run"
    assert "step 0 (touch)" in state["message"]
