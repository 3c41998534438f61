"""Cancellation of a job's worker tasks: one :class:`Watch` per job.

The scheduler registers every worker task it starts for a job with the job's watch; cancelling
the watch (``DELETE``, or the job's deadline) stops them all at once, whichever thread started
them. It sits below both the scheduler and the job store, which share it.
"""

from __future__ import annotations

import threading
from concurrent.futures import Future
from typing import Any


class Watch:
    """The worker tasks started on behalf of one job: :meth:`cancel` stops them all (queued
    ones are dropped, running ones have their worker process ended)."""

    def __init__(self) -> None:
        self.cancelled = threading.Event()
        self._futures: set[Future[Any]] = set()
        self._lock = threading.Lock()

    def track(self, future: Future[Any]) -> None:
        """Stop ``future`` with the others on :meth:`cancel` (at once if already cancelled)."""
        with self._lock:
            if self.cancelled.is_set():
                future.cancel()
                return
            self._futures.add(future)
        future.add_done_callback(self._forget)

    def _forget(self, future: Future[Any]) -> None:
        with self._lock:
            self._futures.discard(future)

    def cancel(self) -> None:
        """Mark the job cancelled and stop every task still tracked."""
        with self._lock:
            self.cancelled.set()
            futures = list(self._futures)
        for future in futures:
            future.cancel()
