"""The web editor's HTTP API and page (thesis 8.1.2's HFI), built with FastAPI.

:func:`create_app` serves, for one task file in one workspace folder:

* ``/`` — the page (static files shipped in the package, no build step);
* ``/api/…`` — the HTTP API the page uses, documented by its OpenAPI schema at
  ``/openapi.json`` and ``/docs``; every answer the page shows comes from the
  :class:`~fof_framework.editor.TaskEditor` (valid values, validation, parameterized
  steps), the page computes none of it;
* ``/api/events`` — one server-sent-event stream per page: ``task`` (the task changed,
  e.g. in another tab), ``run`` and ``poses`` (a simulated run), ``recognition`` (a
  demonstration replayed through the online recognition).

Refused requests answer with ``{"detail": …}`` and, for an edit, the step, skill and
parameter concerned; 409 is a conflict (another tab changed the task, a run is busy).
"""

from __future__ import annotations

import threading
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fastapi import FastAPI, HTTPException, Request
from fastapi.responses import FileResponse, JSONResponse, PlainTextResponse, StreamingResponse
from fastapi.staticfiles import StaticFiles

from .. import __version__
from ..editor import EditorError, TaskEditor
from ..files import atomic_write_bytes
from . import models
from .demos import RECORDINGS, DemoError, DemoStore
from .events import EventHub
from .runs import RunBusyError, RunManager
from .session import ConflictError, EditorSession
from .workspace import DEMO_SUFFIXES, TASK_SUFFIXES, Workspace, WorkspacePathError

STATIC = Path(__file__).with_name("static")


@dataclass
class ServerConfig:
    """What ``fof serve`` was started with.

    Attributes:
        workspace: the folder the page may read and write (uploads, task files).
        task: the task file (inside the workspace; created when missing).
        workcell: the workcell of a new task (default: the shipped example workcell).
        kb_files: extra RDF files loaded on top of the workcell (and for runs).
        max_upload_bytes: largest demonstration upload.
    """

    workspace: Path
    task: Path
    workcell: Path | None = None
    kb_files: tuple[Path, ...] = ()
    max_upload_bytes: int = 64 * 1024 * 1024
    recognition_speed: float = 1.0
    extra: dict[str, Any] = field(default_factory=dict)


class Server:
    """The state behind the API: session, events, demonstrations, runs, 3D view."""

    def __init__(self, config: ServerConfig) -> None:
        self.config = config
        self.workspace = Workspace(config.workspace, max_upload_bytes=config.max_upload_bytes)
        self.hub = EventHub()
        self.session = EditorSession.open(
            config.task, workcell=config.workcell, kb_files=config.kb_files
        )
        self.session.on_change = self._publish_task
        self.demos = DemoStore(self.workspace, self.hub)
        self.runs = RunManager(self.hub, self.workspace.root / "runs", scene_of=_scene_view)
        self._view: Any = None
        self._view_lock = threading.Lock()
        # Built now, in this thread: pybullet clients are not thread-safe, and afterwards
        # the geometry is cached and needs no pybullet call while a run steps its world.
        self.view().geometry()

    def _publish_task(self, state: dict[str, Any]) -> None:
        self.hub.publish("task", {"revision": state["revision"]})

    def view(self) -> Any:
        """The 3D view of the workcell as the task was opened (a headless simulation)."""
        with self._view_lock:
            if self._view is None:
                from ..sim.world import SimWorld

                with self.session.lock:
                    self._view = _scene_view(SimWorld(self.session.kb))
            return self._view

    def reset_view(self) -> None:
        """Build the 3D view again, of the session's (new) workcell."""
        if self.runs.running:
            return  # pybullet is busy in the run's thread; the old view stays until later
        with self._view_lock:
            old, self._view = self._view, None
        if old is not None:
            old.world.close()
        self.view().geometry()

    def close(self) -> None:
        self.hub.close()
        self.runs.stop()
        self.runs.wait(30.0)
        if self._view is not None:
            self._view.world.close()
        self.session.close()


def _scene_view(world: Any) -> Any:
    from .scene import SceneView

    return SceneView(world)


def _frames(node: Any, kb: Any) -> dict[str, Any]:
    return {
        "id": kb.qname(node.iri),
        "label": node.label,
        "kind": None if node.kind is None else kb.qname(node.kind),
        "children": [_frames(c, kb) for c in node.children],
    }


def create_app(config: ServerConfig) -> FastAPI:
    """The web editor for ``config`` (see the module docstring)."""
    server = Server(config)

    @asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        yield
        server.close()

    app = FastAPI(
        title="fof_framework web editor",
        version=__version__,
        description="Skill-based task editing, programming by demonstration and simulated "
        "runs for one task file (thesis 8.1.2). Every edit names the task revision it is "
        "based on; a stale one is refused with 409.",
        lifespan=lifespan,
    )
    app.state.server = server
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    session = lambda: server.session  # noqa: E731 - the session is replaced on open

    @app.exception_handler(EditorError)
    async def _editor_error(_: Request, exc: EditorError) -> JSONResponse:
        body = models.ErrorBody(
            detail=str(exc),
            reason=exc.reason,
            step=exc.step,
            skill=exc.skill,
            parameter=exc.parameter,
        )
        return JSONResponse(body.model_dump(), status_code=400)

    @app.exception_handler(ConflictError)
    async def _conflict(_: Request, exc: ConflictError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=409)

    @app.exception_handler(RunBusyError)
    async def _busy(_: Request, exc: RunBusyError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=409)

    @app.exception_handler(WorkspacePathError)
    async def _path(_: Request, exc: WorkspacePathError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=400)

    @app.exception_handler(DemoError)
    async def _demo(_: Request, exc: DemoError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=400)

    errors: dict[int | str, dict[str, Any]] = {
        400: {"model": models.ErrorBody, "description": "Refused: the message says why."},
        409: {"model": models.ErrorBody, "description": "Conflict: the task changed elsewhere."},
    }

    # ------------------------------------------------------------------ page

    @app.get("/", include_in_schema=False)
    def index() -> FileResponse:
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-cache"})

    @app.get("/api/health")
    def health() -> dict[str, Any]:
        """Liveness: version and task file."""
        return {"ok": True, "version": __version__, "task": str(session().path)}

    @app.get("/api/events", include_in_schema=True)
    async def events() -> StreamingResponse:
        """Server-sent events: ``task``, ``run``, ``poses``, ``scene``, ``recognition``."""
        return StreamingResponse(
            server.hub.stream(),
            media_type="text/event-stream",
            headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"},
        )

    # ------------------------------------------------------------------ workcell

    @app.get("/api/workcell")
    def workcell() -> dict[str, Any]:
        """The frame tree, the artifacts (design, place) and the storages with their
        places and occupations, of the workcell as the task starts."""
        s = session()
        with s.lock:
            kb = s.kb
            tree = _frames(kb.frame_tree(), kb)
            artifacts = []
            for artifact in kb.artifacts():
                design = kb.design_of(artifact)
                parent = kb.local_pose(artifact)[0] if kb.exists(artifact) else None
                artifacts.append(
                    {
                        "id": kb.qname(artifact),
                        "label": kb.label(artifact),
                        "design": None if design is None else kb.qname(design),
                        "parent": None if parent is None else kb.qname(parent),
                    }
                )
            storages = []
            for storage in kb.instances_of("fof:StorageDevice"):
                places = [
                    {
                        "id": kb.qname(p),
                        "label": kb.label(p),
                        "occupied_by": [kb.qname(a) for a in kb.artifacts_on(p)],
                    }
                    for p in kb.places(storage)
                ]
                storages.append(
                    {"id": kb.qname(storage), "label": kb.label(storage), "places": places}
                )
        return {"frames": tree, "artifacts": artifacts, "storages": storages}

    @app.get("/api/scene")
    def scene(run: bool = False) -> JSONResponse:
        """The 3D scene (bodies and robot links at their world poses); with ``run``, the
        world of the running (or last) run."""
        if run:
            geometry = server.runs.scene()
            if geometry is None:
                raise HTTPException(404, "no run has started yet")
        else:
            view = server.view()
            with server._view_lock:
                geometry = view.geometry()
        # straight to JSON: the generic encoder would walk every vertex of every mesh
        return JSONResponse(geometry)

    # ------------------------------------------------------------------ skills

    @app.get("/api/skills", response_model=list[models.SkillInfo])
    def skills() -> list[dict[str, Any]]:
        """The skill palette: every skill of the library with its parameters."""
        return [
            {
                "name": d.name,
                "label": d.label,
                "comment": d.comment,
                "kind": d.kind,
                "parameters": [
                    {
                        "name": p.name,
                        "type": p.type,
                        "label": p.label,
                        "comment": p.comment,
                        "unit": p.unit,
                        "required": p.required,
                        "default": p.default,
                    }
                    for p in d.parameters
                ],
                "outputs": [{"name": o.name, "type": o.type, "label": o.label} for o in d.outputs],
            }
            for d in session().editor.skills()
        ]

    # ------------------------------------------------------------------ task

    @app.get("/api/task", response_model=models.TaskState)
    def task(shacl: bool = False) -> dict[str, Any]:
        """The task: steps, values, validation (with ``shacl``: also the SHACL report)."""
        return session().state(shacl=shacl)

    def edited(revision: int | None, change: Any) -> dict[str, Any]:
        s = session()
        s.edit(revision, change)
        return s.state()

    @app.post("/api/task/steps", response_model=models.TaskState, responses=errors)
    def add_step(body: models.AddStep) -> dict[str, Any]:
        """Insert (``at``) or append a step; its values must be valid there."""
        s = session()
        at = len(s.editor.steps) if body.at is None else body.at
        params = {k: s.task_value(body.skill, k, v, at) for k, v in body.params.items()}

        def change(editor: TaskEditor) -> None:
            if body.at is None:
                editor.append(body.skill, params, label=body.label)
            else:
                editor.insert(body.at, body.skill, params, label=body.label)

        return edited(body.revision, change)

    @app.get(
        "/api/task/steps/{index}/options/{parameter}",
        response_model=models.Options,
        responses=errors,
    )
    def options(index: int, parameter: str, skill: str | None = None) -> dict[str, Any]:
        """The values ``parameter`` of step ``index`` may take in the world before it
        (``skill``: of a step about to be inserted at ``index``)."""
        return session().options(index, parameter, skill)

    @app.put(
        "/api/task/steps/{index}/params/{name}", response_model=models.TaskState, responses=errors
    )
    def set_param(index: int, name: str, body: models.SetParam) -> dict[str, Any]:
        """Set a parameter (null removes an optional one); refused unless valid there."""
        s = session()
        skill = s.editor.step(index).skill
        value = s.task_value(skill, name, body.value, index)
        return edited(body.revision, lambda e: e.set_param(index, name, value))

    @app.delete("/api/task/steps/{index}", response_model=models.TaskState, responses=errors)
    def delete_step(index: int, revision: int | None = None) -> dict[str, Any]:
        """Delete a step (refused while a later step takes one of its outputs)."""
        return edited(revision, lambda e: e.delete(index))

    @app.post("/api/task/steps/{index}/move", response_model=models.TaskState, responses=errors)
    def move_step(index: int, body: models.MoveStep) -> dict[str, Any]:
        """Move a step to position ``to``."""
        return edited(body.revision, lambda e: e.move(index, body.to))

    @app.post(
        "/api/task/steps/{index}/duplicate", response_model=models.TaskState, responses=errors
    )
    def duplicate_step(index: int, body: models.Edit) -> dict[str, Any]:
        """Insert a copy of the step after it."""
        return edited(body.revision, lambda e: e.duplicate(index))

    @app.post("/api/task/steps/{index}/relabel", response_model=models.TaskState, responses=errors)
    def relabel_step(index: int, body: models.Relabel) -> dict[str, Any]:
        """Make the step another skill (e.g. a ranked alternative of its demonstration)."""
        return edited(body.revision, lambda e: e.relabel(index, body.skill))

    @app.put("/api/task/steps/{index}/label", response_model=models.TaskState, responses=errors)
    def label_step(index: int, body: models.StepLabel) -> dict[str, Any]:
        """Set or clear the step's label."""
        return edited(body.revision, lambda e: e.set_label(index, body.label or None))

    @app.post("/api/task/undo", response_model=models.TaskState, responses=errors)
    def undo(body: models.Edit) -> dict[str, Any]:
        """Undo the last edit."""
        return edited(body.revision, lambda e: e.undo())

    @app.post("/api/task/redo", response_model=models.TaskState, responses=errors)
    def redo(body: models.Edit) -> dict[str, Any]:
        """Redo the last undone edit."""
        return edited(body.revision, lambda e: e.redo())

    @app.post("/api/task/reload", response_model=models.TaskState, responses=errors)
    def reload_task() -> dict[str, Any]:
        """Read the task file again (after it was changed outside the editor)."""
        from ..kb.errors import KBError
        from ..tasks import TaskFileError

        s = session()
        try:
            s.reload()
        except (TaskFileError, KBError) as exc:
            raise EditorError(f"the task file cannot be read as it is now: {exc}") from None
        return s.state()

    @app.get("/api/task/download", response_class=PlainTextResponse, responses=errors)
    def download_task(format: str = "yaml") -> PlainTextResponse:
        """The task file as YAML (``format=yaml``) or Turtle (``format=ttl``)."""
        from ..kb import KnowledgeBase
        from ..kb.taskfiles import task_text

        s = session()
        with s.lock:
            if format == "yaml":
                text, media = s.editor.to_yaml(), "application/yaml"
            elif format == "ttl":
                kb = KnowledgeBase(skills=s.editor.registry)
                text, media = task_text(s.editor.task, Path("task.ttl"), kb), "text/turtle"
            else:
                raise HTTPException(400, f"format is yaml or ttl, not {format!r}")
        name = f"{s.editor.task.name}.{format}"
        return PlainTextResponse(
            text,
            media_type=media,
            headers={"Content-Disposition": f'attachment; filename="{name}"'},
        )

    @app.get("/api/task/files")
    def task_files() -> dict[str, Any]:
        """The task files of the workspace, and the one being edited."""
        return {
            "workspace": str(server.workspace.root),
            "current": server.workspace.relative(session().path),
            "files": server.workspace.task_files(),
        }

    @app.post("/api/task/save-as", response_model=models.TaskState, responses=errors)
    def save_as(body: models.SaveAs) -> dict[str, Any]:
        """Save the task to another workspace file (YAML or TTL) and go on editing that one."""
        target = server.workspace.resolve(body.path, suffixes=TASK_SUFFIXES)
        s = session()
        with s.lock:
            s.check_revision(body.revision)
            if target.exists() and target != s.path:
                raise WorkspacePathError(
                    f"{body.path} exists already; open it, or save under another name"
                )
            if not target.parent.is_dir():
                raise WorkspacePathError(f"{body.path}: no folder {target.parent.name!r} there")
            try:
                s.editor.save(target)
            except OSError as exc:
                raise EditorError(f"could not save {body.path}: {exc.strerror or exc}") from None
        return open_file(target)

    @app.post("/api/task/open", response_model=models.TaskState, responses=errors)
    def open_task(body: models.OpenTask) -> dict[str, Any]:
        """Edit another task file of the workspace."""
        target = server.workspace.resolve(body.path, suffixes=TASK_SUFFIXES)
        if not target.is_file():
            raise WorkspacePathError(f"{body.path}: no such task file in the workspace")
        return open_file(target)

    def open_file(target: Path) -> dict[str, Any]:
        from ..kb.errors import KBError
        from ..tasks import TaskFileError

        old = server.session
        try:
            new = EditorSession.open(target, kb_files=config.kb_files)
        except (TaskFileError, KBError) as exc:
            raise EditorError(str(exc)) from None
        new.revision = old.revision + 1
        new.on_change = server._publish_task
        server.session = new
        old.close()
        server.reset_view()
        state = new.state()
        server._publish_task(state)
        return state

    # ------------------------------------------------------------------ demonstrations

    @app.get("/api/demonstrations", response_model=list[models.DemoFileInfo])
    def demo_files() -> list[dict[str, Any]]:
        """The demonstration files read so far."""
        return [f.summary(server.workspace) for f in server.demos.files()]

    @app.get("/api/demonstrations/recordings")
    def recordings() -> dict[str, str]:
        """What the teaching simulator can record (kind → description)."""
        return dict(RECORDINGS)

    @app.post("/api/demonstrations", response_model=models.DemoFileInfo, responses=errors)
    async def upload(request: Request, filename: str) -> dict[str, Any]:
        """Upload a demonstration file (the request body: HDF5, KROCO or sequence layout)."""
        path = server.workspace.upload_path(filename)
        limit = server.workspace.max_upload_bytes
        declared = request.headers.get("content-length")
        if declared is not None and declared.isdigit() and int(declared) > limit:
            raise HTTPException(413, f"{filename}: larger than the upload limit of {limit} bytes")
        data = bytearray()
        async for chunk in request.stream():
            data.extend(chunk)
            if len(data) > limit:
                raise HTTPException(
                    413, f"{filename}: larger than the upload limit of {limit} bytes"
                )
        if not data:
            raise HTTPException(400, f"{filename}: the upload is empty")
        atomic_write_bytes(path, bytes(data), unchanged_since=None)
        try:
            return server.demos.add(path).summary(server.workspace)
        except DemoError:
            path.unlink(missing_ok=True)  # a file nobody can use stays out of the workspace
            raise

    @app.post("/api/demonstrations/record", response_model=models.DemoFileInfo, responses=errors)
    def record(body: models.Record) -> dict[str, Any]:
        """Record a demonstration with the teaching simulator (a simulated person)."""
        return server.demos.record(body.kind, body.seed).summary(server.workspace)

    @app.post("/api/demonstrations/open", response_model=models.DemoFileInfo, responses=errors)
    def open_demo(body: models.OpenTask) -> dict[str, Any]:
        """Read a demonstration file already in the workspace."""
        path = server.workspace.resolve(body.path, suffixes=DEMO_SUFFIXES)
        if not path.is_file():
            raise WorkspacePathError(f"{body.path}: no such file in the workspace")
        return server.demos.add(path).summary(server.workspace)

    @app.get("/api/demonstrations/{file_id}/{index}/samples", responses=errors)
    def demo_samples(file_id: int, index: int) -> dict[str, Any]:
        """Every sample's position, force, torque, gripper width and grasp status, and the
        skills the last recognition found."""
        demo = server.demos.get(file_id, index)
        return {
            "sample_rate": demo.sample_rate,
            "samples": server.demos.samples(file_id, index),
            "skills": server.demos.result(file_id, index),
        }

    @app.post("/api/demonstrations/{file_id}/{index}/recognize", responses=errors)
    def recognize(file_id: int, index: int, body: models.Recognize) -> dict[str, Any]:
        """Replay the demonstration through the online recognition; the results arrive
        as ``recognition`` events."""
        server.demos.recognize(file_id, index, speed=body.speed)
        return {"started": True}

    @app.post(
        "/api/demonstrations/{file_id}/{index}/accept",
        response_model=models.AddedSteps,
        responses=errors,
    )
    def accept(file_id: int, index: int, body: models.Accept) -> dict[str, Any]:
        """Add the steps the demonstration gives (segmented, recognised, parameterized)."""
        demo = server.demos.get(file_id, index)
        name = server.workspace.relative(server.demos.file(file_id).path)
        s = session()
        added = s.edit(
            body.revision,
            lambda e: e.add_from_demonstration(
                demo,
                file=name,
                index=index,
                position=body.at,
                whole_task=body.whole_task,
                skill=body.skill,
            ),
        )
        return {"added": added, "task": s.state()}

    # ------------------------------------------------------------------ runs

    @app.post("/api/run", response_model=models.RunState, responses=errors)
    def run(body: models.Edit) -> dict[str, Any]:
        """Run the task (as saved) in the pybullet simulation; progress as ``run`` events."""
        s = session()
        with s.lock:
            s.check_revision(body.revision)
            steps = [
                {"index": i, "skill": st.skill, "label": st.label}
                for i, st in enumerate(s.editor.steps)
            ]
            if not steps:
                raise EditorError("the task has no steps to run; add some first")
            return server.runs.start(s.path, steps, kb_files=s.kb_files)

    @app.get("/api/run", response_model=models.RunState)
    def run_state() -> dict[str, Any]:
        """The current (or last) run: status per step, the trace when it ended."""
        return server.runs.state()

    @app.post("/api/run/stop", response_model=models.RunState)
    def stop_run() -> dict[str, Any]:
        """Stop the run after its current step."""
        server.runs.stop()
        return server.runs.state()

    @app.get("/api/run/kb.ttl", response_class=FileResponse)
    def run_kb() -> FileResponse:
        """The KB after the last run (world, task and execution trace) as Turtle."""
        path = server.runs.result_kb()
        if path is None or not path.is_file():
            raise HTTPException(404, "no run has ended yet")
        return FileResponse(path, media_type="text/turtle", filename=path.name)

    return app
