"""The core's progress reports (:mod:`rjcalc.progress`) from the worker processes to the server.

A computation runs in a worker process (:mod:`rjcalc_service.workers`), but whoever waits for it
(a job's coordinator, :class:`~rjcalc_service.jobs.JobContext`) lives in the server process. The
relay carries the reports across: one queue of a :class:`multiprocessing.managers.SyncManager`
per worker pool, started on first use. A task that wants progress is given a :class:`Channel`
(the queue's proxy and a token, both picklable); in the worker the core's reports, throttled to
one per :data:`REPORT_INTERVAL_S` (a phase's start and end always pass), are put on the queue
as ``(token, Progress)``; a listener thread in the server takes them off and calls the callback
registered under that token.

A manager queue rather than a :class:`multiprocessing.Queue`: every put is a round trip to the
manager process on the worker's own connection, so a worker ended in the middle of one (time
limit, cancellation) breaks only that connection, never a lock or a pipe that the other workers
share. Reports are best effort: one that cannot be sent is dropped, and the computation goes on.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import uuid
from dataclasses import dataclass
from multiprocessing.context import BaseContext
from multiprocessing.managers import SyncManager
from typing import Any

from rjcalc.progress import Progress, ProgressCallback

logger = logging.getLogger("service.progress")

#: Shortest time between two reports one computation sends [s] (phase ends always pass).
REPORT_INTERVAL_S = 0.2


@dataclass(frozen=True)
class Channel:
    """Where one task's reports go: the relay's queue (a manager proxy) and the task's token."""

    queue: Any
    token: str

    def send(self, report: Progress) -> None:
        """Put ``report`` on the queue (in the worker); dropped if the relay has gone."""
        with contextlib.suppress(OSError, EOFError):
            self.queue.put((self.token, report))


class ProgressRelay:
    """The queue, its listener thread and the callbacks by token, of one worker pool."""

    def __init__(self, context: BaseContext) -> None:
        self._context = context
        self._manager: SyncManager | None = None
        self._queue: Any = None
        self._listener: threading.Thread | None = None
        self._callbacks: dict[str, ProgressCallback] = {}
        self._lock = threading.Lock()

    def open(self, callback: ProgressCallback) -> Channel:
        """A channel whose reports reach ``callback`` (in the listener thread)."""
        with self._lock:
            if self._manager is None:
                self._start()
            token = uuid.uuid4().hex
            self._callbacks[token] = callback
            return Channel(self._queue, token)

    def close(self, channel: Channel) -> None:
        """No more reports for this channel (its task has finished)."""
        with self._lock:
            self._callbacks.pop(channel.token, None)

    def stop(self) -> None:
        """End the listener and the manager process."""
        with self._lock:
            manager, queue, listener = self._manager, self._queue, self._listener
            self._manager = self._queue = self._listener = None
            self._callbacks.clear()
        if manager is None or listener is None:
            return
        with contextlib.suppress(OSError, EOFError):
            queue.put(None)
        listener.join()
        manager.shutdown()

    def _start(self) -> None:
        """Start the manager and the listener (caller holds the lock)."""
        manager = SyncManager(ctx=self._context)
        manager.start()
        self._manager, self._queue = manager, manager.Queue()
        self._listener = threading.Thread(
            target=self._listen, args=(self._queue,), name="rjcalc-progress", daemon=True
        )
        self._listener.start()

    def _listen(self, queue: Any) -> None:
        while True:
            try:
                item = queue.get()
            except (OSError, EOFError):  # the manager has gone
                return
            if item is None:
                return
            token, report = item
            with self._lock:
                callback = self._callbacks.get(token)
            if callback is not None:
                try:
                    callback(report)
                except Exception:  # a bug in a callback must not end the relay
                    logger.exception("progress callback failed")
