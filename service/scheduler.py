"""Where and when a computation runs: once per canonical request, on the worker pool, in time.

:meth:`Scheduler.result` looks the request up in the LRU cache and otherwise computes it once
(concurrent identical requests wait for the same computation) in a worker process
(:mod:`rjcalc_service.workers`), within ``settings.time_limit_s`` (past it: 504, work stopped).
Single requests take a slot of the heavy-computation semaphore; the tasks of jobs share the job
slots instead (one worker stays free for single requests) and are registered with their job's
:class:`~rjcalc_service.cancellation.Watch`, so cancelling the job stops them.

A computation is a picklable task without arguments (``functools.partial(analyses.run_afc,
body)``); only views of other cached results (``/v1/zones``) compute in the server's process.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

from pydantic import BaseModel

from rjcalc.progress import ProgressCallback

from . import workers
from .cache import ResultCache, canonical_key
from .cancellation import Watch
from .config import Settings
from .errors import DeadlineExceeded, WorkCancelled
from .metrics import Metrics
from .schemas.common import OutModel
from .storage import CacheStore

M = TypeVar("M", bound=OutModel)

#: Shortest time limit a worker task is given, when the request has waited nearly its whole limit.
MIN_TASK_S = 0.05


class Scheduler:
    """The result cache, the worker pool and the slots that share it out, of one app."""

    def __init__(
        self,
        settings: Settings,
        metrics: Metrics,
        pool: workers.WorkerPool,
        store: CacheStore[Any],
    ) -> None:
        self.settings = settings
        self.metrics = metrics
        self.cache: ResultCache[OutModel] = ResultCache(store=store)
        self.workers = pool
        self.heavy = threading.BoundedSemaphore(settings.heavy_concurrency)
        #: Worker tasks of all jobs together: one worker stays free for single requests.
        self.job_slots = threading.BoundedSemaphore(max(1, pool.size - 1))

    def result(
        self,
        analysis: str,
        request: BaseModel,
        compute: Callable[[], M],
        *,
        local: bool = False,
        watch: Watch | None = None,
        progress: ProgressCallback | None = None,
    ) -> tuple[M, bool]:
        """``(response model, cache hit)`` for a validated request.

        ``compute`` runs in a worker process (a picklable task), or here when ``local`` (a view
        of other cached results). ``watch``: the job this work is for (:class:`Watch`); without
        one the computation takes a slot of the heavy-computation semaphore. A computation
        this caller shared but did not cancel itself (another job's) is computed again.
        ``progress`` receives the core's reports while this caller's computation runs (not
        when it waits for another caller's).
        """
        key = canonical_key(analysis, request)
        while True:
            try:
                value, hit = self.cache.get_or_compute(
                    key, lambda: self._run(analysis, compute, local, watch, progress)
                )
            except WorkCancelled:
                if watch is not None and watch.cancelled.is_set():
                    raise
                continue
            self.metrics.cache.labels(result="hit" if hit else "miss").inc()
            return value, hit  # type: ignore[return-value]

    def _run(
        self,
        analysis: str,
        compute: Callable[[], M],
        local: bool,
        watch: Watch | None,
        progress: ProgressCallback | None,
    ) -> M:
        if local:
            return compute()
        # the time limit counts from here: waiting for a slot and for a worker counts too
        limit = self.settings.time_limit_s
        deadline = time.monotonic() + limit
        what = f"the {analysis} computation"
        slot = self.heavy if watch is None else self.job_slots
        if not slot.acquire(timeout=limit):
            raise DeadlineExceeded(limit, f"{what} (waiting for a free worker)")
        self.metrics.heavy_running.inc()
        started = time.perf_counter()
        try:
            timeout = max(deadline - time.monotonic(), MIN_TASK_S)
            future = self.workers.submit(compute, timeout, progress)
            if watch is not None:
                watch.track(future)
            return workers.wait(future, deadline, limit, what)
        finally:
            slot.release()
            self.metrics.compute.labels(analysis=analysis).observe(time.perf_counter() - started)
            self.metrics.heavy_running.dec()
