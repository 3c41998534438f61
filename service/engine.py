"""How every analysis request is served: limits, budget, cache, ETag, content negotiation.

One :class:`Engine` per app (``app.state.engine``). A route hands it the validated request, the
analysis name, the work the request would take and a function that computes the response model;
:meth:`Engine.respond` then

1. picks the representation from ``Accept`` (JSON, or CSV/SVG/PNG for curve results; 406 if
   none is acceptable),
2. refuses work beyond the budget (422) before anything starts,
3. answers 304 when ``If-None-Match`` holds this representation's ETag (the ETag hashes the
   canonical request and the model version, so it is known without computing),
4. looks the result up in the LRU cache, computing it once (concurrent identical requests wait
   for the same computation) in a worker process (:mod:`rjcalc_service.workers`) under the
   heavy-computation semaphore, within ``settings.time_limit_s`` (past it: 504, work stopped),
5. renders it, with headers ``ETag``, ``X-Cache: hit|miss`` and ``Vary: Accept``.

A computation is a picklable task without arguments (``functools.partial(analyses.run_afc,
body)``); only views of other cached results (``/v1/zones``) compute in the server's process.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from typing import TYPE_CHECKING, TypeVar

from fastapi import Request, Response
from fastapi.responses import JSONResponse
from pydantic import BaseModel

from . import render, workers
from .cache import ResultCache, canonical_key, etag
from .config import Settings
from .errors import DeadlineExceeded, LimitExceeded, WorkCancelled, error_response
from .metrics import Metrics
from .schemas.common import OutModel, SpeedRange

if TYPE_CHECKING:
    from .jobs import JobStore

logger = logging.getLogger("service.engine")
M = TypeVar("M", bound=OutModel)

JSON = "application/json"
#: Shortest time limit a worker task is given, when the request has waited nearly its whole limit.
MIN_TASK_S = 0.05
#: Representations of curve results, in the server's order of preference.
CURVE_MEDIA = (JSON, render.CSV, render.SVG, render.PNG)


def _accept_ranges(header: str) -> list[tuple[str, float]]:
    """``Accept`` header -> [(media range, q)] (RFC 9110 §12.5.1; other parameters ignored)."""
    ranges = []
    for part in header.split(","):
        fields = [f.strip() for f in part.split(";")]
        if not fields[0]:
            continue
        q = 1.0
        for param in fields[1:]:
            name, _, value = param.partition("=")
            if name.strip().lower() == "q":
                try:
                    q = float(value)
                except ValueError:
                    q = 0.0
        ranges.append((fields[0].lower(), q))
    return ranges


def _quality(media: str, ranges: list[tuple[str, float]]) -> float:
    """q of ``media`` under the most specific matching range (0 when none matches)."""
    kind = media.split("/")[0]
    best = (-1, 0.0)
    for pattern, q in ranges:
        if pattern == media:
            specificity = 2
        elif pattern == f"{kind}/*":
            specificity = 1
        elif pattern == "*/*":
            specificity = 0
        else:
            continue
        best = max(best, (specificity, q))
    return best[1]


def negotiate(accept: str | None, offered: tuple[str, ...]) -> str | None:
    """The offered media type the client prefers (ties: the server's order), or None."""
    if not accept:
        return offered[0]
    ranges = _accept_ranges(accept)
    scored = [(_quality(media, ranges), -i, media) for i, media in enumerate(offered)]
    q, _, media = max(scored)
    return media if q > 0 else None


class Watch:
    """The worker tasks started on behalf of one job: :meth:`cancel` stops them all (queued
    ones are dropped, running ones have their worker process ended)."""

    def __init__(self) -> None:
        self.cancelled = threading.Event()
        self._futures: set[Future[object]] = set()
        self._lock = threading.Lock()

    def track(self, future: Future[object]) -> None:
        with self._lock:
            if self.cancelled.is_set():
                future.cancel()
                return
            self._futures.add(future)
        future.add_done_callback(self._forget)

    def _forget(self, future: Future[object]) -> None:
        with self._lock:
            self._futures.discard(future)

    def cancel(self) -> None:
        with self._lock:
            self.cancelled.set()
            futures = list(self._futures)
        for future in futures:
            future.cancel()


class Engine:
    """Limits, cache, worker pool, jobs, metrics and readiness of one app instance."""

    def __init__(self, settings: Settings, metrics: Metrics) -> None:
        from .jobs import JobStore  # jobs builds on the engine

        self.settings = settings
        self.metrics = metrics
        self.cache: ResultCache[OutModel] = ResultCache(settings.cache_size)
        self.heavy = threading.BoundedSemaphore(settings.heavy_concurrency)
        self.workers = workers.shared(settings.workers)
        #: Worker tasks of all jobs together: one worker stays free for single requests.
        self.job_slots = threading.BoundedSemaphore(max(1, self.workers.size - 1))
        self.jobs: JobStore = JobStore(self)
        self.ready = threading.Event()
        self.warm_failures: list[str] = []

    # --- limits ---------------------------------------------------------------------------

    def check_speeds(self, speed: SpeedRange, loc: tuple[str, ...] = ("body", "speed")) -> None:
        """Refuse a speed range beyond this service's point and rpm limits."""
        if speed.points > self.settings.max_points:
            raise LimitExceeded(
                (*loc, "points"),
                f"speed.points ({speed.points}) exceeds this service's limit "
                f"of {self.settings.max_points}",
            )
        self.check_rpm(speed.stop_rpm, (*loc, "stop_rpm"))

    def check_rpm(self, rpm: float, loc: tuple[str, ...]) -> None:
        if rpm > self.settings.max_rpm:
            raise LimitExceeded(
                loc,
                f"{loc[-1]} ({rpm}) exceeds this service's limit of {self.settings.max_rpm} rpm",
            )

    def check_budget(self, cost: float, what: str) -> None:
        """Refuse a request whose work (cost units of about 1 ms) exceeds the budget."""
        if cost > self.settings.work_budget:
            raise LimitExceeded(
                ("body",),
                f"this request would take about {cost:.0f} work units ({what}); the budget is "
                f"{self.settings.work_budget:.0f}: ask for fewer speeds, fewer revolutions or "
                "a cheaper method",
                kind="budget_exceeded",
            )

    # --- computing ------------------------------------------------------------------------

    def result(
        self,
        analysis: str,
        request: BaseModel,
        compute: Callable[[], M],
        *,
        local: bool = False,
        watch: Watch | None = None,
    ) -> tuple[M, bool]:
        """``(response model, cache hit)`` for a validated request.

        ``compute`` runs in a worker process (a picklable task), or here when ``local`` (a view
        of other cached results). ``watch``: the job this work is for (:class:`Watch`); without
        one the computation takes a slot of the heavy-computation semaphore. A computation
        this caller shared but did not cancel itself (another job's) is computed again.
        """
        key = canonical_key(analysis, request)
        while True:
            try:
                value, hit = self.cache.get_or_compute(
                    key, lambda: self._run(analysis, compute, local, watch)
                )
            except WorkCancelled:
                if watch is not None and watch.cancelled.is_set():
                    raise
                continue
            self.metrics.cache.labels(result="hit" if hit else "miss").inc()
            return value, hit  # type: ignore[return-value]

    def _run(self, analysis: str, compute: Callable[[], M], local: bool, watch: Watch | None) -> M:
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
            future = self.workers.submit(compute, max(deadline - time.monotonic(), MIN_TASK_S))
            if watch is not None:
                watch.track(future)
            return workers.wait(future, deadline, limit, what)
        finally:
            slot.release()
            self.metrics.compute.labels(analysis=analysis).observe(time.perf_counter() - started)
            self.metrics.heavy_running.dec()

    def respond(
        self,
        http: Request,
        analysis: str,
        request: BaseModel,
        compute: Callable[[], M],
        *,
        cost: float,
        curve: bool = True,
        local: bool = False,
    ) -> Response:
        """Serve one analysis request (module docstring, steps 1–5); ``local``: ``compute`` is
        a view of other cached results, computed here (:meth:`result`)."""
        offered = CURVE_MEDIA if curve else (JSON,)
        media = negotiate(http.headers.get("accept"), offered)
        if media is None:
            return error_response(
                http,
                406,
                [
                    {
                        "loc": ["header", "accept"],
                        "msg": f"can answer {', '.join(offered)}",
                        "type": "not_acceptable",
                    }
                ],
            )
        self.check_budget(cost, analysis)
        key = canonical_key(analysis, request)
        tag = etag(key, media)
        headers = {"ETag": tag, "Vary": "Accept"}
        client_tags = _entity_tags(http.headers.get("if-none-match"))
        if tag in client_tags or "*" in client_tags:
            headers["X-Cache"] = "hit" if key in self.cache else "miss"
            return Response(status_code=304, headers=headers)
        value, hit = self.result(analysis, request, compute, local=local)
        headers["X-Cache"] = "hit" if hit else "miss"
        if media == JSON:
            return JSONResponse(value.model_dump(mode="json"), headers=headers)
        body = render.render(value, media)
        return Response(body, media_type=media, headers=headers)


def _entity_tags(header: str | None) -> set[str]:
    """Tags listed in ``If-None-Match`` (weak compare equal to strong: RFC 9110 §13.1.2)."""
    if not header:
        return set()
    return {tag.strip().removeprefix("W/") for tag in header.split(",")}
