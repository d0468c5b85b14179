"""Demonstrations on the page: uploaded or recorded files, and their live recognition.

A demonstration file (KROCO or sequence layout, HDF5) is uploaded into the workspace or
recorded there by the teaching simulator (:data:`RECORDINGS`). Recognising one of its
demonstrations replays it sample by sample through the online recognition of thesis
Sec. 5.2.5 (Algorithm 3, :class:`~fof_framework.recognition.sequence.online.
OnlineSequenceRecognizer`) in a worker thread: every chunk of samples goes to the page as
a ``recognition`` event with the samples (for the plot) and the task-representation
updates they caused, coloured by consolidation state (Fig. 5.4: preliminary, symbolic,
consolidated), each recognized skill with its decision scores (the ranked alternatives).
Accepting adds the parameterized steps through
:meth:`~fof_framework.editor.TaskEditor.add_from_demonstration` (not here: the session).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .events import EventHub
from .workspace import Workspace

CHUNK = 5
"""Samples per recognition event (0.1 s at 50 Hz: the page updates ten times a second)."""

PLOT_COLUMNS = [0, 1, 2, 7, 8, 9, 10, 11, 12, 13, 14]
"""Columns of a sample the plot shows: position, force, torque, gripper width, grasp."""

RECORDINGS: dict[str, str] = {
    "touch": "a touch on the housing storage (thesis 8.2.1)",
    "insert": "a motor insertion into the housing (thesis 8.2.2)",
    "stamping": "a whole stamping task: pick, place, press, pick, place (thesis 5.4.2)",
}
"""What the teaching simulator can record from the page."""


class DemoError(ValueError):
    """An unknown demonstration, or one that cannot be read."""


@dataclass
class DemoFile:
    """One demonstration file of the workspace and what it holds."""

    id: int
    path: Path
    demos: list[Any]
    skipped: list[str] = field(default_factory=list)

    def summary(self, workspace: Workspace) -> dict[str, Any]:
        """JSON form: file, and per demonstration its samples, duration, label, kind."""
        from ..parameterization import is_whole_task

        return {
            "id": self.id,
            "file": workspace.relative(self.path),
            "skipped": self.skipped,
            "demonstrations": [
                {
                    "index": i,
                    "name": demo.name,
                    "label": demo.label,
                    "samples": len(demo),
                    "duration": len(demo) / demo.sample_rate,
                    "whole_task": bool(is_whole_task(demo)),
                }
                for i, demo in enumerate(self.demos)
            ],
        }


class DemoStore:
    """The demonstration files of a session and the recognition streams over them."""

    def __init__(self, workspace: Workspace, hub: EventHub) -> None:
        self.workspace = workspace
        self.hub = hub
        self._files: dict[int, DemoFile] = {}
        self._lock = threading.Lock()
        self._streams: dict[tuple[int, int], threading.Event] = {}
        self._threads: dict[tuple[int, int], threading.Thread] = {}
        self._results: dict[tuple[int, int], list[dict[str, Any]]] = {}

    def files(self) -> list[DemoFile]:
        """The files read so far, oldest first."""
        with self._lock:
            return list(self._files.values())

    def add(self, path: Path) -> DemoFile:
        """Read a demonstration file of the workspace.

        Raises:
            DemoError: the file holds no readable demonstration (the message says why).
        """
        from ..demo.io import read_demonstrations
        from ..demo.model import DemonstrationError

        errors: list[tuple[str, str]] = []
        name = self.workspace.relative(path)
        try:
            demos = read_demonstrations(path, errors=errors)
        except (DemonstrationError, OSError) as exc:
            raise DemoError(f"{name}: {exc}") from None
        if not demos:
            why = "; ".join(m for _, m in errors) or "it contains no demonstrations"
            raise DemoError(f"{name}: no demonstration could be read ({why})")
        with self._lock:
            demo_file = DemoFile(len(self._files) + 1, path, demos, [m for _, m in errors])
            self._files[demo_file.id] = demo_file
        return demo_file

    def get(self, file_id: int, index: int) -> Any:
        """Demonstration ``index`` of file ``file_id``.

        Raises:
            DemoError: no such file or demonstration.
        """
        with self._lock:
            demo_file = self._files.get(file_id)
        if demo_file is None:
            raise DemoError(f"no demonstration file {file_id}; upload or record one first")
        if not 0 <= index < len(demo_file.demos):
            raise DemoError(
                f"{self.workspace.relative(demo_file.path)} has demonstrations "
                f"0..{len(demo_file.demos) - 1}, not {index}"
            )
        return demo_file.demos[index]

    def file(self, file_id: int) -> DemoFile:
        """The file ``file_id`` (see :meth:`get`)."""
        with self._lock:
            demo_file = self._files.get(file_id)
        if demo_file is None:
            raise DemoError(f"no demonstration file {file_id}; upload or record one first")
        return demo_file

    def record(self, kind: str, seed: int = 0) -> DemoFile:
        """Record a demonstration with the teaching simulator into the workspace.

        Raises:
            DemoError: an unknown kind.
        """
        from .. import scenarios
        from ..demo.io import write_kroco, write_sequence

        if kind not in RECORDINGS:
            raise DemoError(f"the teaching simulator records {', '.join(RECORDINGS)}, not {kind!r}")
        path = self.workspace.upload_path(f"{kind}-seed{seed}.h5")
        if kind == "touch":
            write_kroco(path, [scenarios.touch_demonstration(seed)])
        elif kind == "insert":
            demo, _ = scenarios.insert_demonstration(seed)
            write_kroco(path, [demo])
        else:
            write_sequence(path, [scenarios.stamping_demonstration(seed)])
        return self.add(path)

    # ------------------------------------------------------------------ recognition

    def samples(self, file_id: int, index: int) -> list[list[float]]:
        """The plotted columns of every sample (:data:`PLOT_COLUMNS`)."""
        demo = self.get(file_id, index)
        return _rows(np.asarray(demo.data)[:, PLOT_COLUMNS])

    def result(self, file_id: int, index: int) -> list[dict[str, Any]] | None:
        """The recognized skills of the last finished stream over that demonstration."""
        return self._results.get((file_id, index))

    def recognize(
        self,
        file_id: int,
        index: int,
        *,
        speed: float = 1.0,
        recognizer: Any = None,
        clock: Callable[[], float] = time.time,
    ) -> None:
        """Stream the demonstration through the online recognition (module docstring).

        Args:
            speed: replay speed (1: real time at the demonstration's rate; 0: as fast as
                the recognition goes).
            recognizer: a fitted sequence recognizer (default: the shipped one).
            clock: wall-clock time in seconds since the epoch; each event carries
                ``due``, the time the first of its samples was due in the replay, so that
                the page can tell how late a recognition update arrives (the target is
                200 ms, ``benchmarks/bench_web.py``).

        Raises:
            DemoError: no such demonstration.
        """
        demo = self.get(file_id, index)
        key = (file_id, index)
        with self._lock:
            previous = self._streams.get(key)
            if previous is not None:
                previous.set()  # a new replay replaces the running one
            cancel = threading.Event()
            self._streams[key] = cancel
        thread = threading.Thread(
            target=self._stream,
            args=(demo, key, float(speed), recognizer, cancel, clock),
            name="fof-recognition",
            daemon=True,
        )
        self._threads[key] = thread
        thread.start()

    def wait(self, file_id: int, index: int, timeout: float | None = None) -> None:
        """Wait until the replay of that demonstration has ended (tests, scripts)."""
        thread = self._threads.get((file_id, index))
        if thread is not None:
            thread.join(timeout)

    def _stream(
        self,
        demo: Any,
        key: tuple[int, int],
        speed: float,
        recognizer: Any,
        cancel: threading.Event,
        clock: Callable[[], float],
    ) -> None:
        from ..parameterization import is_whole_task

        file_id, index = key
        base = {"file": file_id, "index": index}
        try:
            if is_whole_task(demo):
                from ..recognition.sequence.defaults import default_sequence_recognizer

                online: Any = (recognizer or default_sequence_recognizer()).stream(
                    sample_rate=demo.sample_rate
                )
            else:
                online = ContactStream(demo, recognizer)
        except Exception as exc:  # no model: say so on the page
            self.hub.publish("recognition", {**base, "error": str(exc), "done": True})
            return
        data = np.asarray(demo.data)
        # a sample "arrives" at its time in the replay; a chunk is recognized when its last
        # sample has arrived, as a stream from the robot would be
        dt = 0.0 if speed <= 0 else 1.0 / (demo.sample_rate * speed)
        self.hub.publish("recognition", {**base, "start": True, "samples_total": len(data)})
        skills: list[dict[str, Any]] = []
        started = clock()
        for lo in range(0, len(data), CHUNK):
            hi = min(lo + CHUNK, len(data))
            wait = started + (hi - 1) * dt - clock()
            if cancel.wait(wait) if wait > 0 else cancel.is_set():
                return
            due = started + lo * dt if dt else clock()
            updates = []
            try:
                for row in data[lo:hi]:
                    updates.extend(online.push(row))
                if hi == len(data):
                    updates.extend(online.finish())
            except Exception as exc:
                self.hub.publish("recognition", {**base, "error": str(exc), "done": True})
                return
            for update in updates:
                skills[update.first :] = [s.to_dict() for s in update.skills]
            self.hub.publish(
                "recognition",
                {
                    **base,
                    "first_sample": lo,
                    "samples": _rows(data[lo:hi, PLOT_COLUMNS]),
                    "updates": [
                        {"first": u.first, "skills": [s.to_dict() for s in u.skills]}
                        for u in updates
                    ],
                    "done": hi == len(data),
                    "due": due,
                },
            )
        self._results[key] = skills


class ContactStream:
    """Live recognition of a single-skill demonstration, the way accepting it reads it.

    A single-skill demonstration is parameterized from its contacts, recognized by the
    contact segmentation and SVM of thesis 4.2 (:class:`~fof_framework.recognition.
    pipeline.SkillRecognizer`), not by the skill-sequence recognition (which reads a
    short touch inside a long motion as motion). So that the page shows what "accept"
    will use, every chunk runs that recognizer on the samples so far: a contact still
    open at the newest sample is *preliminary*, one that ended is *symbolic*, and at the
    end all are *consolidated*. Each chunk costs one recognition of the prefix — fine for
    single skills (seconds long), which is all this is used for.
    """

    def __init__(self, demo: Any, recognizer: Any = None) -> None:
        from ..parameterization import default_recognizer

        self.demo = demo
        self.recognizer = recognizer or default_recognizer()
        self._n = 0

    def push(self, sample: Any) -> list[Any]:
        """Take the next sample (they are the demonstration's own, in order)."""
        self._n += 1
        return [] if self._n % CHUNK and self._n != len(self.demo) else self._update(False)

    def finish(self) -> list[Any]:
        """The final recognition of all samples."""
        return self._update(True)

    def _update(self, final: bool) -> list[Any]:
        from ..demo.model import DemonstrationError
        from ..recognition.sequence.online import SequenceUpdate
        from ..recognition.sequence.result import ConsolidationState, RecognizedSkill

        try:
            found = self.recognizer.recognize(self.demo.slice(0, self._n))
        except (DemonstrationError, ValueError):
            return []  # too few samples yet
        skills = []
        for r in found:
            state: ConsolidationState = (
                "consolidated"
                if final
                else "preliminary"
                if r.segment.end >= self._n
                else "symbolic"
            )
            scores = dict(r.ranking)
            skills.append(RecognizedSkill(r.segment.start, r.segment.end, r.skill, scores, state))
        return [SequenceUpdate(0, tuple(skills))]


def _rows(block: np.ndarray) -> list[list[float]]:
    return np.round(block.astype(float), 5).tolist()
