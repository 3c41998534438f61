"""The job store: long computations (sweeps, optimisations) run in the background, with progress.

A job is one call of ``run(ctx)`` in its own coordinator thread. ``run`` does the light work
itself and hands the heavy analyses to :meth:`JobContext.evaluate`, which computes them in
parallel on the worker pool, each through the scheduler's cache (compute once; a cached point
costs nothing). Its return value is the job's result; an error it raises fails the job with that
error's ``{loc, msg, type}``; cancelling (``DELETE``) or running past ``job_time_limit_s`` stops
the outstanding work (queued tasks dropped, running worker processes ended).

:class:`JobStore` (``engine.jobs``) keeps at most ``settings.max_jobs`` jobs and starts each
canonical request once; a :class:`Job` is one job's record (status, progress, result or error,
its :class:`~rjcalc_service.cancellation.Watch`). The records live in a
:class:`~rjcalc_service.storage.JobRecords`: this process's memory by default, or Redis, where
every replica answers about every job. The HTTP answers about jobs are
:mod:`rjcalc_service.job_http`'s.

Progress: ``run`` reports the units done (:meth:`JobContext.progress`: sweep points,
evaluations), and every analysis that :meth:`JobContext.evaluate` hands to a worker reports the
core's progress back (:mod:`rjcalc_service.progress_relay`): the phase it is in and the share of
it done. The job's ``fraction`` counts the units done plus the shares of those computing, and
never goes back; its ``phase`` is the latest point's report.
"""

from __future__ import annotations

import logging
import threading
import time
import uuid
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor
from concurrent.futures import wait as wait_futures
from dataclasses import dataclass, field
from datetime import UTC, datetime
from functools import partial
from typing import Any, Literal, TypeVar

from pydantic import BaseModel

from rjcalc.progress import Progress

from . import cluster
from .cache import canonical_key
from .cancellation import Watch
from .config import Settings
from .errors import NotFound, WorkCancelled, error_detail
from .limits import Limits
from .scheduler import Scheduler
from .schemas.common import OutModel
from .schemas.jobs import JobError, JobOut, JobProgress, JobStatus, PointError
from .storage import FINISHED, JobRecords

logger = logging.getLogger("service.jobs")
Req = TypeVar("Req", bound=BaseModel)
Out = TypeVar("Out", bound=OutModel)

__all__ = ["Job", "JobContext", "JobStopped", "JobStore", "PointError"]

#: How often a waiting coordinator looks at its job's cancellation and deadline [s].
POLL_S = 0.05
#: The error of a job whose service process stopped before the job finished.
INTERRUPTED = JobError(
    loc=[],
    msg="the service process running this job stopped (shutdown, restart or crash) before it "
    "finished; submit the request again (the points already computed are cached)",
    type="interrupted",
)


class JobStopped(Exception):
    """The job was cancelled or ran past its deadline; its outstanding work was stopped."""

    def __init__(self, reason: Literal["cancelled", "deadline"]) -> None:
        super().__init__(reason)
        self.reason = reason


def _now() -> datetime:
    return datetime.now(UTC)


@dataclass
class Job:
    """One job's state (read it through :meth:`view`). ``result`` is the result model, or its
    JSON form when the record was read back from a shared store."""

    id: str
    kind: str
    key: str
    total: int
    created_at: datetime = field(default_factory=_now)
    status: JobStatus = "queued"
    done: int = 0
    message: str = ""
    fraction: float = 0.0
    phase: str = ""
    #: Share done of each analysis computing now, by its index in the running evaluate call.
    partial: dict[int, float] = field(default_factory=dict)
    started_at: datetime | None = None
    finished_at: datetime | None = None
    error: JobError | None = None
    result: OutModel | dict[str, Any] | None = None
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
                progress=JobProgress(
                    done=self.done,
                    total=self.total,
                    message=self.message,
                    fraction=self.fraction,
                    phase=self.phase,
                ),
                created_at=self.created_at,
                started_at=self.started_at,
                finished_at=self.finished_at,
                error=self.error,
                result=self.result,
            )

    def start(self) -> bool:
        """Move from queued to running; False if the job already finished (cancelled)."""
        with self.lock:
            if self.status in FINISHED:
                return False
            self.status, self.started_at = "running", _now()
            return True

    def finish(
        self, status: JobStatus, *, result: OutModel | None = None, error: JobError | None = None
    ) -> bool:
        """Move to a final state once (a cancelled job stays cancelled); True if it moved."""
        with self.lock:
            if self.status in FINISHED:
                return False
            self.status, self.result, self.error = status, result, error
            self.finished_at = _now()
            self.partial.clear()
            self.phase = ""
            if status == "succeeded":
                self.fraction = 1.0
        self.finished.set()
        return True

    def advance(self) -> None:
        """Recompute ``fraction`` from the units done and the shares computing, never lower
        (caller holds the lock)."""
        if self.total > 0:
            share = (self.done + sum(self.partial.values())) / self.total
            self.fraction = max(self.fraction, min(1.0, share))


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
            self._job.advance()

    def _point_progress(self, index: int, count: int, report: Progress) -> None:
        """A report of the core from the analysis ``index`` (of ``count``) computing now."""
        where = f"analysis {index + 1} of {count}: " if count > 1 else ""
        branch = f" [{report.branch}]" if report.branch else ""
        speeds = f" ({report.done}/{report.total})" if report.total > 1 else ""
        with self._job.lock:
            if self._job.status in FINISHED or index not in self._job.partial:
                return  # a late report of a finished point
            self._job.partial[index] = report.fraction
            self._job.phase = f"{where}{report.phase}{branch}{speeds}"
            self._job.advance()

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
                threads.submit(self._one, executor, analysis, request, run, i, len(requests)): i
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
                        index = pending.pop(future)
                        results[index] = future.result()
                        with self._job.lock:
                            self._job.partial.pop(index, None)
                            if not self._job.partial:
                                self._job.phase = ""
                        if on_point is not None:
                            on_point(len(requests) - len(pending), len(requests))
            except BaseException:
                self._job.watch.cancel()
                raise
            finally:
                threads.shutdown(wait=False, cancel_futures=True)
                with self._job.lock:
                    self._job.partial.clear()
                    self._job.phase = ""
        return results  # type: ignore[return-value]

    def _one(
        self,
        executor: cluster.Executor,
        analysis: str,
        request: Req,
        run: Callable[[Req], Out],
        index: int,
        count: int,
    ) -> Out | PointError:
        with self._job.lock:
            self._job.partial[index] = 0.0
        try:
            return executor.result(
                analysis, request, run, progress=partial(self._point_progress, index, count)
            )
        except WorkCancelled:
            raise JobStopped("cancelled") from None  # only this job's own cancel reaches here
        except Exception as exc:
            detail = error_detail(exc)
            if detail is None:
                raise
            return PointError.model_validate(detail)


class JobStore:
    """The jobs of one app (``engine.jobs``), kept in ``records``."""

    def __init__(
        self, settings: Settings, scheduler: Scheduler, limits: Limits, records: JobRecords
    ) -> None:
        self._settings = settings
        self._scheduler = scheduler
        self._limits = limits
        self.records = records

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
        new = Job(id=uuid.uuid4().hex, kind=kind, key=canonical_key(kind, request), total=total)
        job = self.records.add(new, self._settings.max_jobs)
        if job is new:
            thread = threading.Thread(
                target=self._coordinate,
                args=(job, run),
                name=f"rjcalc-job-{job.id[:8]}",
                daemon=True,
            )
            thread.start()
        return job

    def _coordinate(self, job: Job, run: Callable[[JobContext], OutModel]) -> None:
        if not self.records.start(job):  # cancelled before it started
            return
        try:
            result = run(JobContext(self._settings, self._scheduler, job))
        except JobStopped as stop:
            self.records.finish(
                job,
                "failed" if stop.reason == "deadline" else "cancelled",
                error=self._stopped_error(stop),
            )
        except Exception as exc:
            self.records.finish(job, "failed", error=self._failure(job, exc))
        else:
            self.records.finish(job, "succeeded", result=result)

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
        job = self.records.get(job_id)
        if job is None or job.kind != kind:
            raise NotFound(
                ("path", "job_id"),
                f"no {kind} job {job_id!r} (unknown, or dropped: the service keeps the "
                f"{self._settings.max_jobs} most recent)",
            )
        return job

    def current(self, job: Job) -> Job:
        """The latest record of ``job`` (the same live object in memory), or ``job`` itself
        if it was dropped meanwhile."""
        return self.records.get(job.id) or job

    def cancel(self, kind: str, job_id: str) -> Job:
        """Cancel a queued or running job (its work is stopped); a finished job is unchanged."""
        job = self.get(kind, job_id)
        error = self._stopped_error(JobStopped("cancelled"))
        if self.records.finish(job, "cancelled", error=error):
            job.watch.cancel()
        return self.current(job)

    def shutdown(self) -> None:
        """Stop every unfinished job of this process (app shutdown): it fails as
        :data:`INTERRUPTED`, which a shared store keeps for every replica to report."""
        for job in self.records.running_here():
            if self.records.finish(job, "failed", error=INTERRUPTED):
                job.watch.cancel()
        self.records.close()
