"""The job store: long computations (sweeps, optimisations) run in the background, with progress.

A job is one call of ``run(ctx)`` in its own coordinator thread. ``run`` does the light work
itself and hands the heavy analyses to :meth:`JobContext.evaluate`, which computes them in
parallel on the worker pool, each through the scheduler's cache (compute once; a cached point
costs nothing). Its return value is the job's result; an error it raises fails the job with that
error's ``{loc, msg, type}``; cancelling (``DELETE``) or running past ``job_time_limit_s`` stops
the outstanding work (queued tasks dropped, running worker processes ended).

:class:`JobStore` (``engine.jobs``) keeps at most ``settings.max_jobs`` jobs and starts each
canonical request once; a :class:`Job` is one job's record (status, progress, result or error,
its :class:`~rjcalc_service.cancellation.Watch`). The HTTP answers about jobs are
:mod:`rjcalc_service.job_http`'s.
"""

from __future__ import annotations

import logging
import threading
import time
import uuid
from collections import OrderedDict
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor
from concurrent.futures import wait as wait_futures
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Any, Literal, TypeVar

from pydantic import BaseModel

from . import cluster
from .cache import canonical_key
from .cancellation import Watch
from .config import Settings
from .errors import NotFound, ServiceBusy, WorkCancelled, error_detail
from .limits import Limits
from .scheduler import Scheduler
from .schemas.common import OutModel
from .schemas.jobs import JobError, JobOut, JobProgress, JobStatus, PointError

logger = logging.getLogger("service.jobs")
Req = TypeVar("Req", bound=BaseModel)
Out = TypeVar("Out", bound=OutModel)

__all__ = ["Job", "JobContext", "JobStopped", "JobStore", "PointError"]

#: How often a waiting coordinator looks at its job's cancellation and deadline [s].
POLL_S = 0.05
#: ``Retry-After`` when every kept job is still running [s].
BUSY_RETRY_AFTER_S = 10
FINISHED: frozenset[str] = frozenset({"succeeded", "failed", "cancelled"})
#: A job an identical request is given instead of a new one: a failed or cancelled one (which
#: may have failed on a busy machine, past its deadline) is started again.
REUSABLE: frozenset[str] = frozenset({"queued", "running", "succeeded"})


class JobStopped(Exception):
    """The job was cancelled or ran past its deadline; its outstanding work was stopped."""

    def __init__(self, reason: Literal["cancelled", "deadline"]) -> None:
        super().__init__(reason)
        self.reason = reason


def _now() -> datetime:
    return datetime.now(UTC)


@dataclass
class Job:
    """One job's state (read it through :meth:`view`)."""

    id: str
    kind: str
    key: str
    total: int
    created_at: datetime = field(default_factory=_now)
    status: JobStatus = "queued"
    done: int = 0
    message: str = ""
    started_at: datetime | None = None
    finished_at: datetime | None = None
    error: JobError | None = None
    result: OutModel | None = None
    watch: Watch = field(default_factory=Watch)
    finished: threading.Event = field(default_factory=threading.Event)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def view(self, model: type[JobOut[Any]]) -> JobOut[Any]:
        """The job as its kind's response model."""
        with self.lock:
            return model(
                id=self.id,
                kind=self.kind,
                status=self.status,
                progress=JobProgress(done=self.done, total=self.total, message=self.message),
                created_at=self.created_at,
                started_at=self.started_at,
                finished_at=self.finished_at,
                error=self.error,
                result=self.result,
            )

    def finish(
        self, status: JobStatus, *, result: OutModel | None = None, error: JobError | None = None
    ) -> bool:
        """Move to a final state once (a cancelled job stays cancelled); True if it moved."""
        with self.lock:
            if self.status in FINISHED:
                return False
            self.status, self.result, self.error = status, result, error
            self.finished_at = _now()
        self.finished.set()
        return True


class JobContext:
    """What ``run`` gets: parallel evaluation on the worker pool, progress, the deadline."""

    def __init__(self, settings: Settings, scheduler: Scheduler, job: Job) -> None:
        self._settings = settings
        self._scheduler = scheduler
        self._job = job
        self.deadline = time.monotonic() + settings.job_time_limit_s

    def check(self) -> None:
        """Raise :class:`JobStopped` when the job was cancelled or is past its deadline."""
        if self._job.watch.cancelled.is_set():
            raise JobStopped("cancelled")
        if time.monotonic() > self.deadline:
            raise JobStopped("deadline")

    def progress(self, done: int, total: int, message: str = "") -> None:
        """Report ``done`` of ``total`` units."""
        with self._job.lock:
            self._job.done, self._job.total, self._job.message = done, total, message

    def evaluate(
        self,
        analysis: str,
        requests: Sequence[Req],
        run: Callable[[Req], Out],
        *,
        on_point: Callable[[int, int], None] | None = None,
    ) -> list[Out | PointError]:
        """``run(request)`` for every request, in parallel on the worker pool (at most one task
        per worker at a time, so that other requests keep their turn) or, with
        ``dask_scheduler`` set, on the Dask cluster (:mod:`rjcalc_service.cluster`), each
        through the scheduler's cache. ``run`` must be a module-level function (it is pickled).

        A request that fails on its own (core error, service limit, per-analysis time limit)
        comes back as a :class:`PointError`; ``on_point(done, total)`` is called as each one
        finishes. Raises :class:`JobStopped` when the job is cancelled or past its deadline
        (the outstanding work is stopped first)."""
        self.check()
        results: list[Out | PointError | None] = [None] * len(requests)
        with cluster.executor(self._settings, self._scheduler, self._job.watch) as executor:
            threads = ThreadPoolExecutor(
                max_workers=max(1, min(executor.parallel, len(requests))),
                thread_name_prefix=f"rjcalc-job-{self._job.id[:8]}",
            )
            pending = {
                threads.submit(self._one, executor, analysis, request, run): i
                for i, request in enumerate(requests)
            }
            try:
                while pending:
                    self.check()
                    timeout = max(0.0, min(POLL_S, self.deadline - time.monotonic()))
                    finished, _ = wait_futures(
                        pending, timeout=timeout, return_when=FIRST_COMPLETED
                    )
                    for future in finished:
                        results[pending.pop(future)] = future.result()
                        if on_point is not None:
                            on_point(len(requests) - len(pending), len(requests))
            except BaseException:
                self._job.watch.cancel()
                raise
            finally:
                threads.shutdown(wait=False, cancel_futures=True)
        return results  # type: ignore[return-value]

    @staticmethod
    def _one(
        executor: cluster.Executor, analysis: str, request: Req, run: Callable[[Req], Out]
    ) -> Out | PointError:
        try:
            return executor.result(analysis, request, run)
        except WorkCancelled:
            raise JobStopped("cancelled") from None  # only this job's own cancel reaches here
        except Exception as exc:
            detail = error_detail(exc)
            if detail is None:
                raise
            return PointError.model_validate(detail)


class JobStore:
    """The jobs of one app (``engine.jobs``)."""

    def __init__(self, settings: Settings, scheduler: Scheduler, limits: Limits) -> None:
        self._settings = settings
        self._scheduler = scheduler
        self._limits = limits
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._by_key: dict[str, str] = {}
        self._lock = threading.Lock()

    def submit(
        self,
        kind: str,
        request: BaseModel,
        run: Callable[[JobContext], OutModel],
        *,
        cost: float,
        total: int = 0,
    ) -> Job:
        """Start ``run`` in the background, or return the job already started for the same
        canonical request (unless that one failed or was cancelled). Refuses ``cost`` beyond the job
        budget (422) and a new job when all ``max_jobs`` kept ones still run (503)."""
        self._limits.check_job_budget(cost, kind)
        key = canonical_key(kind, request)
        with self._lock:
            existing = self._jobs.get(self._by_key.get(key, ""))
            if existing is not None and existing.status in REUSABLE:
                return existing
            self._make_room(self._settings.max_jobs)
            job = Job(id=uuid.uuid4().hex, kind=kind, key=key, total=total)
            self._jobs[job.id] = job
            self._by_key[key] = job.id
        thread = threading.Thread(
            target=self._coordinate, args=(job, run), name=f"rjcalc-job-{job.id[:8]}", daemon=True
        )
        thread.start()
        return job

    def _make_room(self, max_jobs: int) -> None:
        """Drop finished jobs, oldest first, until one more fits (caller holds the lock)."""
        while len(self._jobs) >= max_jobs:
            oldest = next((j for j in self._jobs.values() if j.status in FINISHED), None)
            if oldest is None:
                raise ServiceBusy(
                    f"all {max_jobs} jobs this service keeps are still running; retry later "
                    "or cancel one (DELETE)",
                    BUSY_RETRY_AFTER_S,
                )
            del self._jobs[oldest.id]
            if self._by_key.get(oldest.key) == oldest.id:
                del self._by_key[oldest.key]

    def _coordinate(self, job: Job, run: Callable[[JobContext], OutModel]) -> None:
        with job.lock:
            if job.status in FINISHED:  # cancelled before it started
                return
            job.status, job.started_at = "running", _now()
        try:
            result = run(JobContext(self._settings, self._scheduler, job))
        except JobStopped as stop:
            job.finish(
                "failed" if stop.reason == "deadline" else "cancelled",
                error=self._stopped_error(stop),
            )
        except Exception as exc:
            job.finish("failed", error=self._failure(job, exc))
        else:
            job.finish("succeeded", result=result)

    def _stopped_error(self, stop: JobStopped) -> JobError:
        if stop.reason == "cancelled":
            return JobError(loc=[], msg="cancelled at the client's request", type="cancelled")
        limit = self._settings.job_time_limit_s
        return JobError(
            loc=[],
            msg=f"the job ran past this service's job time limit of {limit:g} s and was "
            "stopped: ask for fewer points or a cheaper analysis",
            type="deadline_exceeded",
        )

    @staticmethod
    def _failure(job: Job, exc: Exception) -> JobError:
        detail = error_detail(exc)
        if detail is not None:
            return JobError.model_validate(detail)
        logger.error("job %s (%s) failed", job.id, job.kind, exc_info=exc)
        return JobError(loc=[], msg="internal error; quote the job id", type="internal_error")

    def get(self, kind: str, job_id: str) -> Job:
        """The job ``job_id`` of ``kind``; :class:`NotFound` (404) if this service has none."""
        with self._lock:
            job = self._jobs.get(job_id)
        if job is None or job.kind != kind:
            raise NotFound(
                ("path", "job_id"),
                f"no {kind} job {job_id!r} (unknown, or dropped: the service keeps the "
                f"{self._settings.max_jobs} most recent)",
            )
        return job

    def cancel(self, kind: str, job_id: str) -> Job:
        """Cancel a queued or running job (its work is stopped); a finished job is unchanged."""
        job = self.get(kind, job_id)
        if job.finish("cancelled", error=self._stopped_error(JobStopped("cancelled"))):
            job.watch.cancel()
        return job

    def shutdown(self) -> None:
        """Cancel every unfinished job (app shutdown)."""
        with self._lock:
            jobs = list(self._jobs.values())
        for job in jobs:
            if job.finish("cancelled", error=self._stopped_error(JobStopped("cancelled"))):
                job.watch.cancel()
