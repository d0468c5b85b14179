"""Running the edited task in the pybullet simulation for the page.

One run at a time, in a worker thread: the task file (the session saves it after every
edit) is opened by :func:`~fof_framework.execution.session.open_session` in a fresh KB and
simulation, exactly as ``fof run`` does. While it runs, the page gets

* ``run`` events: the status of every step (``pending``, ``running``, ``succeeded``,
  ``failed`` with the skill's message, ``not run`` after a failure or stop);
* ``poses`` events: the world poses of the simulated bodies and robot links, at most
  :data:`POSE_INTERVAL` apart (the 3D view moves with the run).

Afterwards the execution trace (the report ``fof run --report`` writes) and the resulting
KB as Turtle are kept for download.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .events import EventHub

POSE_INTERVAL = 0.1
"""Seconds of wall-clock time between two pose updates sent to the page."""

RUN_STATES = ("idle", "starting", "running", "succeeded", "failed", "stopped", "error")
STEP_STATES = ("pending", "running", "succeeded", "failed", "not run")


class RunBusyError(RuntimeError):
    """A run was asked for while another one runs."""


class RunManager:
    """The page's simulated runs (see the module docstring).

    Args:
        hub: where events go.
        output_dir: where the KB after each run is saved (``run-N.ttl``).
        scene_of: builds the 3D-view object of a simulated world (``SceneView``).
    """

    def __init__(
        self,
        hub: EventHub,
        output_dir: Path,
        scene_of: Callable[[Any], Any] | None = None,
    ) -> None:
        self.hub = hub
        self.output_dir = output_dir
        self.scene_of = scene_of
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._executor: Any = None
        self._state: dict[str, Any] = {"status": "idle", "run": 0, "steps": []}
        self._kb_file: Path | None = None
        self._scene: dict[str, Any] | None = None
        self._count = 0

    @property
    def running(self) -> bool:
        """Whether a run is in progress."""
        return self._thread is not None and self._thread.is_alive()

    def state(self) -> dict[str, Any]:
        """The current (or last) run: status, steps, report."""
        with self._lock:
            return _copy(self._state)

    def scene(self) -> dict[str, Any] | None:
        """The 3D geometry of the running (or last) run's world."""
        return self._scene

    def result_kb(self) -> Path | None:
        """The Turtle file of the KB after the last run (``None`` before one ended)."""
        return self._kb_file

    def start(
        self, task_file: Path, steps: list[dict[str, Any]], *, kb_files: tuple[Path, ...] = ()
    ) -> dict[str, Any]:
        """Start running ``task_file`` (whose steps are ``steps``: index, skill, label).

        Raises:
            RunBusyError: a run is in progress.
        """
        with self._lock:
            if self.running:
                raise RunBusyError("a run is in progress; stop it or wait until it ends")
            self._count += 1
            self._kb_file = None
            self._state = {
                "status": "starting",
                "run": self._count,
                "task_file": str(task_file),
                "message": None,
                "steps": [
                    {
                        "index": s["index"],
                        "skill": s["skill"],
                        "label": s.get("label"),
                        "state": "pending",
                        "reason": None,
                        "outputs": {},
                        "duration": None,
                    }
                    for s in steps
                ],
                "report": None,
            }
            snapshot = _copy(self._state)
            self._thread = threading.Thread(
                target=self._run, args=(task_file, kb_files), name="fof-run", daemon=True
            )
            self._thread.start()
        self.hub.publish("run", snapshot)
        return snapshot

    def stop(self) -> None:
        """Stop the run after its current step."""
        executor = self._executor
        if executor is not None:
            executor.request_stop()

    def wait(self, timeout: float | None = None) -> None:
        """Wait for the run thread (tests, shutdown)."""
        thread = self._thread
        if thread is not None:
            thread.join(timeout)

    # ------------------------------------------------------------------ worker

    def _update(self, **changes: Any) -> None:
        with self._lock:
            self._state.update(changes)
            snapshot = _copy(self._state)
        self.hub.publish("run", snapshot)

    def _set_step(self, index: int, **changes: Any) -> None:
        with self._lock:
            for step in self._state["steps"]:
                if step["index"] == index:
                    step.update(changes)
            snapshot = _copy(self._state)
        self.hub.publish("run", snapshot)

    def _run(self, task_file: Path, kb_files: tuple[Path, ...]) -> None:
        from ..execution.session import open_session

        try:
            session = open_session(task_file, kb_files=kb_files, on_step=self._finished)
        except Exception as exc:  # a bad world or task: the page shows why
            self._update(status="error", message=str(exc))
            return
        try:
            with session:
                view = self.scene_of(session.world) if self.scene_of is not None else None
                if view is not None:
                    self._scene = view.geometry()
                    self.hub.publish("scene", {"run": self._count})
                last = [-1, 0.0]

                def tick(call: Any) -> None:
                    index = session.executor.current_step
                    if index != last[0]:
                        last[0] = index
                        self._set_step(index, state="running")
                    now = time.monotonic()
                    if view is not None and now - last[1] >= POSE_INTERVAL:
                        last[1] = now
                        self.hub.publish(
                            "poses", {"run": self._count, "poses": view.poses(), "step": index}
                        )

                session.executor.on_tick = tick
                self._executor = session.executor
                self._update(status="running")
                report = session.run()
                self._executor = None
                if view is not None:
                    self.hub.publish("poses", {"run": self._count, "poses": view.poses()})
                self.output_dir.mkdir(parents=True, exist_ok=True)
                kb_file = self.output_dir / f"run-{self._count}.ttl"
                session.kb.save(kb_file)
                self._kb_file = kb_file
                status = {"success": "succeeded", "stopped": "stopped"}.get(
                    report.outcome, "failed"
                )
                with self._lock:
                    for step in self._state["steps"]:
                        if step["state"] in ("pending", "running"):
                            step["state"] = "not run"
                self._update(status=status, message=report.reason, report=report.to_dict())
        except Exception as exc:  # the simulation itself failed; keep the server up
            self._executor = None
            self._update(status="error", message=f"the run failed: {exc}")

    def _finished(self, record: Any) -> None:
        self._set_step(
            record.index,
            state="succeeded" if record.outcome == "success" else "failed",
            reason=record.reason,
            outputs=dict(record.outputs),
            duration=record.end_time - record.start_time,
        )


def _copy(state: dict[str, Any]) -> dict[str, Any]:
    return {**state, "steps": [dict(s) for s in state.get("steps", [])]}
