"""Where the result cache and the job records live: the two small interfaces, their in-memory
implementation (the default), and :func:`open_stores`, which picks it or Redis by the settings.

Without ``RJCALC_REDIS_URL`` everything stays in the process, as it always has: an LRU of live
result objects (:class:`MemoryCache`) and the live :class:`~rjcalc_service.jobs.Job` objects
(:class:`MemoryJobs`). With it, :mod:`rjcalc_service.redis_storage` keeps both in Redis, shared
by every replica: :class:`~rjcalc_service.cache.ResultCache` and
:class:`~rjcalc_service.jobs.JobStore` work the same over either.

* A :class:`CacheStore` holds finished values and, for compute-once across processes, a lease
  per key being computed (:meth:`~CacheStore.claim`): in memory the cache's own per-key futures
  already merge concurrent callers, so the lease is always granted.
* A :class:`JobRecords` holds job records: the job started for a canonical request, status,
  progress, result or error. In memory the record *is* the live job; in Redis it is a copy that
  any replica reads, and a ``DELETE`` on one replica reaches the process running the job.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

from .config import Settings
from .errors import ServiceBusy

if TYPE_CHECKING:
    from .jobs import Job
    from .schemas.common import OutModel
    from .schemas.jobs import JobError, JobStatus

T = TypeVar("T")

#: ``Retry-After`` when every kept job is still running [s].
BUSY_RETRY_AFTER_S = 10
FINISHED: frozenset[str] = frozenset({"succeeded", "failed", "cancelled"})
#: A job an identical request is given instead of a new one: a failed or cancelled one (which
#: may have failed on a busy machine, past its deadline) is started again.
REUSABLE: frozenset[str] = frozenset({"queued", "running", "succeeded"})


class CacheStore(Protocol[T]):
    """Finished results by canonical key, and the leases of keys being computed."""

    def get(self, key: str) -> T | None:
        """The stored value, or None."""

    def put(self, key: str, value: T) -> None:
        """Store ``value`` (a store may decline: too large, or no room)."""

    def __contains__(self, key: object) -> bool:
        """Whether ``key`` has a value (no value is read)."""

    def __len__(self) -> int:
        """Values stored (tests, diagnostics)."""

    def claim(self, key: str) -> bool:
        """True: the caller computes ``key`` and must :meth:`release` it; False: another
        process computes it now (wait with :meth:`wait_for`)."""

    def release(self, key: str) -> None:
        """End the caller's lease on ``key`` (after :meth:`put`, or on failure)."""

    def wait_for(self, key: str) -> None:
        """Return once ``key`` has a value or nobody computes it any more."""


class JobRecords(Protocol):
    """The job records of one deployment (one process in memory, all replicas in Redis)."""

    def add(self, job: Job, max_jobs: int) -> Job:
        """Keep ``job``, or return the job already kept for the same canonical request
        (:data:`REUSABLE`); drops finished jobs, oldest first, to keep at most ``max_jobs``;
        :class:`~rjcalc_service.errors.ServiceBusy` when all of them still run."""

    def __len__(self) -> int:
        """Jobs kept."""

    def get(self, job_id: str) -> Job | None:
        """The job's current record, or None (unknown, dropped or expired)."""

    def start(self, job: Job) -> bool:
        """Mark the job running (its coordinator starts); False if it already finished."""

    def finish(
        self,
        job: Job,
        status: JobStatus,
        *,
        result: OutModel | None = None,
        error: JobError | None = None,
    ) -> bool:
        """Move the job to a final state once (a cancelled job stays cancelled); True if it
        moved."""

    def running_here(self) -> list[Job]:
        """The unfinished jobs this process runs (to stop at shutdown)."""

    def close(self) -> None:
        """Stop any background work (app shutdown)."""


class MemoryCache:
    """An LRU of at most ``maxsize`` live values (0: nothing kept), for one process."""

    def __init__(self, maxsize: int) -> None:
        self.maxsize = maxsize
        self._values: OrderedDict[str, Any] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: str) -> Any:
        with self._lock:
            if key not in self._values:
                return None
            self._values.move_to_end(key)
            return self._values[key]

    def put(self, key: str, value: Any) -> None:
        if self.maxsize == 0:
            return
        with self._lock:
            self._values[key] = value
            self._values.move_to_end(key)
            while len(self._values) > self.maxsize:
                self._values.popitem(last=False)

    def __contains__(self, key: object) -> bool:
        with self._lock:
            return key in self._values

    def __len__(self) -> int:
        with self._lock:
            return len(self._values)

    def claim(self, key: str) -> bool:
        return True  # one process: ResultCache's per-key futures already merge callers

    def release(self, key: str) -> None:
        return None

    def wait_for(self, key: str) -> None:
        return None  # never called: claim always succeeds


class MemoryJobs:
    """The live jobs of this process, at most ``max_jobs`` (finished ones dropped first)."""

    def __init__(self) -> None:
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._by_key: dict[str, str] = {}
        self._lock = threading.Lock()

    def add(self, job: Job, max_jobs: int) -> Job:
        with self._lock:
            existing = self._jobs.get(self._by_key.get(job.key, ""))
            if existing is not None and existing.status in REUSABLE:
                return existing
            self._make_room(max_jobs)
            self._jobs[job.id] = job
            self._by_key[job.key] = job.id
        return job

    def _make_room(self, max_jobs: int) -> None:
        """Drop finished jobs, oldest first, until one more fits (caller holds the lock)."""
        while len(self._jobs) >= max_jobs:
            oldest = next((j for j in self._jobs.values() if j.status in FINISHED), None)
            if oldest is None:
                raise all_running(max_jobs)
            del self._jobs[oldest.id]
            if self._by_key.get(oldest.key) == oldest.id:
                del self._by_key[oldest.key]

    def __len__(self) -> int:
        with self._lock:
            return len(self._jobs)

    def get(self, job_id: str) -> Job | None:
        with self._lock:
            return self._jobs.get(job_id)

    def start(self, job: Job) -> bool:
        return job.start()

    def finish(
        self,
        job: Job,
        status: JobStatus,
        *,
        result: OutModel | None = None,
        error: JobError | None = None,
    ) -> bool:
        return job.finish(status, result=result, error=error)

    def running_here(self) -> list[Job]:
        with self._lock:
            return [job for job in self._jobs.values() if job.status not in FINISHED]

    def close(self) -> None:
        return None


def all_running(max_jobs: int) -> ServiceBusy:
    """The 503 when every kept job still runs."""
    return ServiceBusy(
        f"all {max_jobs} jobs this service keeps are still running; retry later or cancel one "
        "(DELETE)",
        BUSY_RETRY_AFTER_S,
    )


@dataclass
class Stores:
    """What :func:`open_stores` gives the engine: the result store, the job records, and the
    external services they depend on, each with a check that says whether it answers now."""

    cache: CacheStore[Any]
    jobs: JobRecords
    dependencies: dict[str, Callable[[], bool]] = field(default_factory=dict)


def open_stores(settings: Settings) -> Stores:
    """The stores the settings ask for: in memory without ``redis_url``, in Redis with it."""
    if not settings.redis_url:
        return Stores(MemoryCache(settings.cache_size), MemoryJobs())
    from .redis_storage import open_redis  # redis-py is imported only when it is used

    return open_redis(settings)
