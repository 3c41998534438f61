"""Sweep points as tasks on a Dask cluster (``RJCALC_DASK_SCHEDULER``), both sides of it.

In the service, :class:`DaskCluster` is the executor of one batch of a job
(:func:`rjcalc_service.cluster.executor`): each point a Dask task, waited for by the job's
thread through the scheduler's cache. On a Dask worker, the task, :func:`run_task`, runs the
same picklable computation (a module-level function of :mod:`rjcalc_service.analyses` and a
validated request) in a process of the Dask worker's own
:class:`~rjcalc_service.workers.WorkerPool`, the pool the server uses: the same code in the
same kind of process gives the same bits, and a task can really be stopped. A Dask worker runs
its tasks in threads, which cannot be ended; a child process can. The task polls a Dask
:class:`~distributed.Event` named for the batch: cancelling the job sets it and the task ends
its child process at once; past ``settings.time_limit_s`` of running the child is ended too
(the point fails with ``deadline_exceeded``, as on the local pool). Queued tasks are cancelled
on the Dask scheduler. A Dask worker lost mid-task (killed, out of memory) has its tasks rerun
by the Dask scheduler on another worker: the computation is deterministic, so the point's
result is the same.

A Dask worker loads this module as a preload (``dask worker --preload
rjcalc_service.dask_tasks``, :func:`dask_setup`): its pool starts and the compiled kernels load
in each of its processes before the first task, instead of during it.
"""

from __future__ import annotations

import atexit
import logging
import multiprocessing
import threading
import time
import uuid
from collections.abc import Callable
from concurrent.futures import CancelledError, Future
from concurrent.futures import wait as wait_futures
from functools import partial
from typing import Any, TypeVar

import distributed
from pydantic import BaseModel

from rjcalc.progress import ProgressCallback

from . import analyses, workers
from .cancellation import Watch
from .errors import ServiceBusy, WorkCancelled
from .scheduler import Scheduler
from .schemas.common import OutModel
from .warmup import TRANSIENT_WARM_TIMEOUT_S

logger = logging.getLogger("service.dask_tasks")
T = TypeVar("T")
Req = TypeVar("Req", bound=BaseModel)
Out = TypeVar("Out", bound=OutModel)

#: Seconds to wait for the Dask scheduler when the service first connects to it (a job waits
#: that long before it fails with ``busy`` when the scheduler is down).
CONNECT_TIMEOUT_S = 5.0
#: How often a task on a Dask worker looks at its batch's cancel event [s] (one small message
#: to the Dask scheduler per running task).
CANCEL_POLL_S = 0.1
#: How long a batch's cancel event stays set on the Dask scheduler [s]: long enough for every
#: running task to see it (they look every CANCEL_POLL_S), then it is cleared (which deletes it).
CANCEL_EVENT_TTL_S = 60.0
#: Tasks a batch keeps on the cluster per worker thread: one running, the others queued, so
#: that a worker never waits for the round trips that bring it the next point (per tiny task on
#: one worker, measured on the loaded 2-core box: 23 ms with 1, 16 with 2, 8.7 with 4 and 8).
TASKS_PER_THREAD = 4
#: ``Retry-After`` when the Dask scheduler cannot be reached or lost a task [s].
CLUSTER_RETRY_AFTER_S = 5


class DaskCluster:
    """A batch of tasks on a Dask cluster (module docstring); :meth:`close` when done."""

    def __init__(
        self, client: distributed.Client, scheduler: Scheduler, watch: Watch, limit_s: float
    ) -> None:
        self._client = client
        self._scheduler = scheduler
        self._watch = watch
        self._limit_s = limit_s
        self._cancel = f"rjcalc-cancel-{uuid.uuid4().hex}"
        self._tasks: set[distributed.Future[Any]] = set()
        self._lock = threading.Lock()
        threads = sum(client.nthreads().values())
        self.parallel = TASKS_PER_THREAD * max(1, threads)
        # the watch cancels futures: this one stands for the whole batch on the cluster
        self._token: Future[None] = Future()
        self._token.add_done_callback(self._on_token)
        watch.track(self._token)

    def result(
        self,
        analysis: str,
        request: Req,
        run: Callable[[Req], Out],
        progress: ProgressCallback | None = None,
    ) -> Out:
        """``run(request)`` as a Dask task, through the cache. ``progress`` is not relayed: a
        point on the cluster reports when it is done, not while it computes."""
        value, _ = self._scheduler.result(
            analysis,
            request,
            partial(self._remote, analysis, partial(run, request)),
            local=True,  # "computed here" is waiting for the cluster: no local worker slot
            watch=self._watch,
        )
        return value

    def _remote(self, analysis: str, task: Callable[[], Out]) -> Out:
        """``task()`` as one Dask task, waited for; observed in the compute-time metric."""
        what = f"the {analysis} computation"
        started = time.perf_counter()
        future: distributed.Future[Out] = self._client.submit(
            run_task,
            task,
            self._limit_s,
            self._cancel,
            what,
            key=f"rjcalc-{analysis}-{uuid.uuid4().hex}",
            pure=False,
        )
        with self._lock:
            if self._watch.cancelled.is_set():
                future.cancel()
                raise WorkCancelled(what)
            self._tasks.add(future)
        try:
            return self._wait(future, what)
        finally:
            with self._lock:
                self._tasks.discard(future)
            self._scheduler.metrics.compute.labels(analysis=analysis).observe(
                time.perf_counter() - started
            )

    def _wait(self, future: distributed.Future[Out], what: str) -> Out:
        try:
            value = future.result()
        except CancelledError:  # by our cancel, or the cluster lost the task
            if self._watch.cancelled.is_set():
                raise WorkCancelled(what) from None
            raise _lost(what, "the Dask scheduler dropped it") from None
        except distributed.KilledWorker:
            raise _lost(what, "every Dask worker that ran it died") from None
        return value

    def _on_token(self, token: Future[None]) -> None:
        """The job was cancelled: stop its tasks from a thread of its own (two messages to the
        Dask scheduler, which the canceller, e.g. a ``DELETE``, need not wait for)."""
        if token.cancelled():
            threading.Thread(target=self._stop, name="rjcalc-dask-cancel", daemon=True).start()

    def _stop(self) -> None:
        """Cancel the batch: queued tasks are dropped, running ones end their child process."""
        with self._lock:
            tasks = list(self._tasks)
        try:
            distributed.Event(self._cancel, client=self._client).set()
            self._client.cancel(tasks)
        except Exception as exc:  # noqa: BLE001 - the scheduler is gone: so are its tasks
            logger.error("cancelling tasks on the Dask cluster failed: %s", exc)
            return
        timer = threading.Timer(CANCEL_EVENT_TTL_S, self._clear_event)
        timer.daemon = True
        timer.start()

    def _clear_event(self) -> None:
        if self._client.status != "running":  # closed: this process is ending
            return
        try:
            distributed.Event(self._cancel, client=self._client).clear()
        except Exception as exc:  # noqa: BLE001 - a scheduler restart dropped it anyway
            logger.warning("clearing a cancel event on the Dask cluster failed: %s", exc)

    def close(self) -> None:
        """The batch is over: the watch forgets it (a later cancel of the job finds nothing)."""
        if not self._token.done():
            self._token.set_result(None)


def _lost(what: str, why: str) -> ServiceBusy:
    return ServiceBusy(
        f"{what} did not come back from the Dask cluster ({why}); try again",
        CLUSTER_RETRY_AFTER_S,
    )


_clients: dict[str, distributed.Client] = {}
_clients_lock = threading.Lock()


def client(address: str) -> distributed.Client:
    """This process's client of the Dask scheduler at ``address``, connected on first use."""
    with _clients_lock:
        known = _clients.get(address)
        if known is not None and known.status in ("running", "connecting"):
            return known
        try:
            made = distributed.Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise ServiceBusy(
                f"the Dask scheduler at {address} (RJCALC_DASK_SCHEDULER) cannot be reached: {exc}",
                CLUSTER_RETRY_AFTER_S,
            ) from None
        _clients[address] = made
        return made


@atexit.register
def close_clients() -> None:
    """Close this process's Dask clients (interpreter exit)."""
    with _clients_lock:
        clients = list(_clients.values())
        _clients.clear()
    for each in clients:
        each.close()


# --- on the Dask workers ------------------------------------------------------------------------


def _local_pool() -> workers.WorkerPool:
    """This Dask worker's pool: one process per Dask worker thread."""
    return workers.shared(distributed.get_worker().state.nthreads)


def run_task(task: Callable[[], T], limit_s: float, cancel: str, what: str) -> T:
    """On a Dask worker: ``task()`` in a process of this worker's pool, ended when the event
    ``cancel`` is set or past ``limit_s`` s of running (:class:`WorkCancelled`,
    :class:`~rjcalc_service.errors.DeadlineExceeded`, as on the server's pool)."""
    future = _local_pool().submit(task, limit_s)
    event: distributed.Event | None = None  # asked only after a poll: a short task never asks
    while not wait_futures([future], timeout=CANCEL_POLL_S).done:
        event = event or distributed.Event(cancel)
        if event.is_set():
            future.cancel()
            raise WorkCancelled(what)
    return workers.wait(future, time.monotonic() + limit_s, limit_s, what)


def dask_setup(worker: distributed.Worker) -> None:
    """Dask's preload hook: start this worker's pool and load the compiled kernels in each of
    its processes, in the background (a task that comes first waits for its process)."""
    if multiprocessing.current_process().daemon:
        raise RuntimeError(
            "this Dask worker runs as a daemonic process, which cannot start the processes "
            "rjcalc computes in: start it with DASK_DISTRIBUTED__WORKER__DAEMON=False "
            "(or dask worker --no-nanny)"
        )
    pool = workers.shared(worker.state.nthreads)
    threading.Thread(target=_warm, args=(pool,), name="rjcalc-dask-warm", daemon=True).start()


def _warm(pool: workers.WorkerPool) -> None:
    """One kernel warm-up per process of ``pool``, all at once (each takes one process)."""
    futures = [
        pool.submit(analyses.warm_transient, TRANSIENT_WARM_TIMEOUT_S) for _ in range(pool.size)
    ]
    for future in futures:
        try:
            future.result()
        except Exception as exc:  # noqa: BLE001 - the first task that needs them loads them
            logger.error("warm-up of the compiled kernels on a Dask worker failed: %s", exc)
