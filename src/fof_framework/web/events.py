"""Server-sent events from worker threads to every open page.

The run and the streaming recognition work in threads; each page listens on one
``GET /api/events`` stream. :class:`EventHub` hands an event published in any thread to
the asyncio queue of every subscriber (``loop.call_soon_threadsafe``), so a publisher
never waits for a slow page: a subscriber whose queue is full loses its oldest pose
updates first (they are superseded anyway), never a step status.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import threading
from collections.abc import AsyncIterator
from dataclasses import dataclass, field
from typing import Any

QUEUE_LIMIT = 2000
"""Events buffered per page before superseded ones (poses, samples) are dropped."""

DROPPABLE = frozenset({"poses"})
"""Event kinds a newer event of the same kind supersedes."""


@dataclass
class _Subscriber:
    loop: asyncio.AbstractEventLoop
    queue: asyncio.Queue[tuple[str, str] | None] = field(
        default_factory=lambda: asyncio.Queue(QUEUE_LIMIT)
    )


class EventHub:
    """Publish ``(kind, data)`` events to all subscribers (see the module docstring)."""

    def __init__(self) -> None:
        self._subscribers: list[_Subscriber] = []
        self._lock = threading.Lock()
        self.published = 0

    def publish(self, kind: str, data: Any) -> None:
        """Send an event to every page (from any thread)."""
        text = json.dumps(data, separators=(",", ":"))
        with self._lock:
            subscribers = list(self._subscribers)
            self.published += 1
        for sub in subscribers:
            try:
                sub.loop.call_soon_threadsafe(self._put, sub, kind, text)
            except RuntimeError:  # its loop is closed: the page went away
                self._remove(sub)

    @staticmethod
    def _put(sub: _Subscriber, kind: str, text: str) -> None:
        if sub.queue.full():
            if kind in DROPPABLE:
                return
            sub.queue.get_nowait()
        sub.queue.put_nowait((kind, text))

    def _remove(self, sub: _Subscriber) -> None:
        with self._lock:
            if sub in self._subscribers:
                self._subscribers.remove(sub)

    async def stream(self, *, keepalive: float = 15.0) -> AsyncIterator[str]:
        """The SSE text of the events published from now on (one page's stream)."""
        sub = _Subscriber(asyncio.get_running_loop())
        with self._lock:
            self._subscribers.append(sub)
        try:
            yield "retry: 1000\n\n"
            while True:
                try:
                    item = await asyncio.wait_for(sub.queue.get(), timeout=keepalive)
                except TimeoutError:
                    yield ": keepalive\n\n"
                    continue
                if item is None:
                    return
                kind, text = item
                yield f"event: {kind}\ndata: {text}\n\n"
        finally:
            self._remove(sub)

    def close(self) -> None:
        """End every stream (server shutdown)."""
        with self._lock:
            subscribers = list(self._subscribers)
        for sub in subscribers:
            with contextlib.suppress(RuntimeError):  # its loop is gone already
                sub.loop.call_soon_threadsafe(sub.queue.put_nowait, None)
