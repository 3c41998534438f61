"""Where a job's analyses compute: the local worker pool, or a Dask cluster.

:meth:`rjcalc_service.jobs.JobContext.evaluate` sends every sweep point and optimiser candidate
through one :class:`Executor`, chosen by :func:`executor` from the settings:

* :class:`LocalPool` (the default): the scheduler's worker pool, on the job slots, as a single
  request computes (``settings.time_limit_s`` counted from the submission);
* :class:`~rjcalc_service.dask_tasks.DaskCluster` (``RJCALC_DASK_SCHEDULER`` set): each point
  a task on the Dask cluster, computed in a process of the Dask worker's own pool, so that a
  cancel or the time limit can end it (:mod:`rjcalc_service.dask_tasks`). That module, and
  Dask with it (about a second of imports), is loaded only when the setting is.

Either way each point goes through the scheduler's result cache first (compute once: a cached
point costs nothing, identical points of concurrent jobs are computed once). Single requests
never come here: they keep the local pool and its hard time limit counted from the request,
with no round trip to a cluster and no queue behind other studies.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import partial
from typing import Protocol, TypeVar

from pydantic import BaseModel

from rjcalc.progress import ProgressCallback

from .cancellation import Watch
from .config import Settings
from .scheduler import Scheduler
from .schemas.common import OutModel

Req = TypeVar("Req", bound=BaseModel)
Out = TypeVar("Out", bound=OutModel)


class Executor(Protocol):
    """Where the points of one batch compute (:func:`executor`)."""

    #: Points of the batch worth computing at once.
    parallel: int

    def result(
        self,
        analysis: str,
        request: Req,
        run: Callable[[Req], Out],
        progress: ProgressCallback | None = None,
    ) -> Out:
        """``run(request)`` through the cache; raises what the computation raised. ``progress``
        gets the core's reports while it computes, where the executor can relay them."""
        ...


class LocalPool:
    """The server's own worker pool: the job slots and the time limit of the scheduler."""

    def __init__(self, scheduler: Scheduler, watch: Watch) -> None:
        self._scheduler = scheduler
        self._watch = watch
        self.parallel = scheduler.workers.size

    def result(
        self,
        analysis: str,
        request: Req,
        run: Callable[[Req], Out],
        progress: ProgressCallback | None = None,
    ) -> Out:
        value, _ = self._scheduler.result(
            analysis, request, partial(run, request), watch=self._watch, progress=progress
        )
        return value


@contextmanager
def executor(settings: Settings, scheduler: Scheduler, watch: Watch) -> Iterator[Executor]:
    """The executor of one batch of a job: the Dask cluster when ``settings.dask_scheduler``
    names one, else the local pool. :class:`ServiceBusy` if the cluster cannot be reached."""
    if not settings.dask_scheduler:
        yield LocalPool(scheduler, watch)
        return
    from . import dask_tasks  # imports Dask: only when a cluster is configured

    batch = dask_tasks.DaskCluster(
        dask_tasks.client(settings.dask_scheduler), scheduler, watch, settings.time_limit_s
    )
    try:
        yield batch
    finally:
        batch.close()
