"""``fof serve``: the web editor on 127.0.0.1 (imports FastAPI only when it runs)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape

err = Console(stderr=True)
out = Console()

DEFAULT_PORT = 8765


def serve(
    workcell: Annotated[
        Path | None,
        typer.Option(
            "--workcell", "-w", help="Workcell of a new task (default: the example workcell)."
        ),
    ] = None,
    task: Annotated[
        Path | None,
        typer.Option(
            "--task",
            "-t",
            help="Task file to edit (YAML or TTL; created when missing; default: "
            "WORKSPACE/task.yaml).",
        ),
    ] = None,
    kb_files: Annotated[
        list[Path] | None,
        typer.Option(
            "--kb", "-k", help="Extra RDF file loaded on top of the workcell (repeatable)."
        ),
    ] = None,
    workspace: Annotated[
        Path | None,
        typer.Option(
            "--workspace",
            help="Folder the page may read and write: uploads, saved tasks, run results "
            "(default: the task's folder, else the current folder).",
        ),
    ] = None,
    port: Annotated[int, typer.Option("--port", "-p", help="TCP port (0: any free one).")] = (
        DEFAULT_PORT
    ),
    host: Annotated[
        str,
        typer.Option("--host", help="Address to bind; other than 127.0.0.1 exposes the editor."),
    ] = "127.0.0.1",
    max_upload_mb: Annotated[
        float, typer.Option("--max-upload-mb", help="Largest demonstration upload, MiB.")
    ] = 64.0,
) -> None:
    """Serve the web editor for one task: skill palette, valid-value forms, demonstrations
    with live recognition, runs in the pybullet simulation (thesis 8.1.2).

    Open the address it prints in a browser. The HTTP API is documented at /docs.

    Examples:

      fof serve

      fof serve --task tasks/pick_and_place.yaml --port 8080

      fof serve --workcell my_cell.ttl --task work/new_task.yaml

      fof serve --kb ontology/workcells/scenarios/full_housing_storage.ttl
    """
    from ..cli import EXIT_INVALID, EXIT_MALFORMED

    if not 0 <= port <= 65535:
        err.print(f"[red]error[/]: --port must be 0..65535, got {port}")
        raise typer.Exit(EXIT_MALFORMED)
    if max_upload_mb <= 0:
        err.print(f"[red]error[/]: --max-upload-mb must be positive, got {max_upload_mb}")
        raise typer.Exit(EXIT_MALFORMED)
    for option, path in [("--workcell", workcell), *[("--kb", p) for p in kb_files or []]]:
        if path is not None and not path.is_file():
            err.print(f"[red]error[/]: {option} {escape(str(path))}: no such file")
            raise typer.Exit(EXIT_MALFORMED)
    root = (workspace or (task.parent if task is not None else Path.cwd())).resolve()
    task_path = (task if task is not None else root / "task.yaml").resolve()
    if task_path.suffix.lower() not in (".yaml", ".yml", ".ttl"):
        err.print(f"[red]error[/]: --task {escape(str(task))}: expected .yaml, .yml or .ttl")
        raise typer.Exit(EXIT_MALFORMED)
    if host not in ("127.0.0.1", "localhost", "::1"):
        err.print(
            f"[yellow]warning[/]: binding to {escape(host)}: anyone who reaches this address "
            "can edit and run the task"
        )

    import socket

    import uvicorn

    from ..kb.errors import KBError
    from ..tasks import TaskFileError
    from .app import ServerConfig, create_app

    config = ServerConfig(
        workspace=root,
        task=task_path,
        workcell=workcell.resolve() if workcell is not None else None,
        kb_files=tuple(p.resolve() for p in kb_files or []),
        max_upload_bytes=int(max_upload_mb * 1024 * 1024),
    )
    with err.status("loading the workcell and the skill library"):
        try:
            application = create_app(config)
        except (TaskFileError, KBError) as exc:
            err.print(f"[red]error[/]: {escape(str(exc))}")
            raise typer.Exit(EXIT_INVALID) from None
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        err.print(f"[red]error[/]: cannot listen on {escape(host)}:{port}: {exc.strerror or exc}")
        raise typer.Exit(EXIT_INVALID) from None
    bound = sock.getsockname()[1]
    shown = f"[{host}]" if ":" in host else host
    # Tests and scripts wait for this line (with the real port when --port 0).
    out.print(f"serving {task_path} at http://{shown}:{bound}/ (Ctrl-C stops)", soft_wrap=True)
    server = uvicorn.Server(uvicorn.Config(application, log_level="warning", lifespan="on"))
    server.run(sockets=[sock])
