"""The result cache and the job records in Redis (``RJCALC_REDIS_URL``), shared by replicas.

Keys (all under ``rjcalc:``):

* ``cache:<sha256>``: a finished result, pickled and zlib-compressed, with a TTL
  (``redis_cache_ttl_s``); one larger than ``redis_max_value_bytes`` is not cached.
  ``lease:<sha256>``: the process computing that key (``SET NX`` with an expiry of the time
  limit plus :data:`LEASE_SLACK_S`, so that a process that died frees it): the others wait for
  its value, which makes compute-once hold across replicas.
* ``job:<id>``: a job's record (a hash: status, progress, times, error, the replica running
  it), ``job:<id>:result`` its result (compressed JSON, within ``redis_max_value_bytes``: a
  larger result fails the job rather than living in the API's memory), both with a TTL
  (``redis_job_ttl_s``); ``jobkey:<sha256>`` the job of a canonical request; ``jobs`` a sorted
  set of ids by age, for the ``max_jobs`` bound.
* ``replica:<id>``: a heartbeat of every replica (renewed every :data:`TICK_S`, expiring after
  :data:`HEARTBEAT_TTL_MS`). A record whose replica's heartbeat has expired (the process
  stopped without saying so) is reported ``failed`` with type ``interrupted``, so a job is
  never lost: it is finished, running, or failed with a reason.

One :class:`Connection` per app holds the client and a circuit breaker: a failed command marks
Redis down, and while it is down every call fails at once with a 503 (``Retry-After``,
``dependency_unavailable``), without waiting on the network; the keeper thread (every
:data:`TICK_S`) beats the heartbeat, pushes the progress of this process's jobs, picks up a
``DELETE`` made on another replica, and marks Redis up again as soon as it answers. Redis is
trusted like the worker processes: cached values are pickles.
"""

from __future__ import annotations

import hashlib
import json
import logging
import pickle
import threading
import time
import uuid
import zlib
from collections.abc import Callable
from datetime import UTC, datetime
from functools import partial
from typing import Any, TypeVar, cast

import redis
from redis.exceptions import RedisError, WatchError

from .config import Settings
from .errors import ServiceBusy
from .jobs import INTERRUPTED, Job
from .schemas.common import OutModel
from .schemas.jobs import JobError, JobStatus
from .storage import FINISHED, REUSABLE, Stores, all_running

logger = logging.getLogger("service.redis")
R = TypeVar("R")

PREFIX = "rjcalc:"
#: Period of the keeper thread: heartbeat, progress, remote cancels, recovery [s].
TICK_S = 0.25
#: A replica whose heartbeat is this old has stopped [ms] (12 missed beats).
HEARTBEAT_TTL_MS = 3000
#: Extra life of a lease past the computation's own time limit [s].
LEASE_SLACK_S = 5.0
#: How often a process waiting for another's computation looks for its value [s].
WAIT_POLL_S = 0.05
#: ``Retry-After`` while Redis does not answer [s].
UNAVAILABLE_RETRY_AFTER_S = 2
#: Client timeouts [s]: Redis on the same network answers in well under a millisecond.
CONNECT_TIMEOUT_S = 0.5
COMMAND_TIMEOUT_S = 2.0
#: zlib level of stored values: level 1 compresses JSON of numbers ~3-5x at ~100 MB/s.
COMPRESSION = 1
#: Delete a lease only if this process still holds it (it may have expired and been retaken).
_RELEASE = "if redis.call('get', KEYS[1]) == ARGV[1] then return redis.call('del', KEYS[1]) end"


def _digest(key: str) -> str:
    return hashlib.sha256(key.encode()).hexdigest()


class Connection:
    """The Redis client of one app, with the circuit breaker (module docstring)."""

    def __init__(self, url: str) -> None:
        self.client = redis.Redis.from_url(
            url, socket_connect_timeout=CONNECT_TIMEOUT_S, socket_timeout=COMMAND_TIMEOUT_S
        )
        self.up = True

    def run(self, command: Callable[[redis.Redis], R], *, probe: bool = False) -> R:
        """``command(client)``; :class:`ServiceBusy` (503) when Redis does not answer, at once
        while it is known to be down (``probe``: try anyway, the keeper's check)."""
        if not (self.up or probe):
            raise self._unavailable()
        try:
            result = command(self.client)
        except RedisError as exc:
            if self.up:
                logger.error("Redis stopped answering: %s", exc)
            self.up = False
            raise self._unavailable() from None
        if not self.up:
            logger.warning("Redis answers again")
            self.up = True
        return result

    def is_up(self) -> bool:
        """Whether Redis answered the last command (no I/O: health checks call it)."""
        return self.up

    @staticmethod
    def _unavailable() -> ServiceBusy:
        return ServiceBusy(
            "the shared store (Redis, RJCALC_REDIS_URL) does not answer; retry shortly",
            UNAVAILABLE_RETRY_AFTER_S,
            kind="dependency_unavailable",
        )


class RedisCache:
    """:class:`~rjcalc_service.storage.CacheStore` in Redis: values with a TTL, a lease per key."""

    def __init__(self, connection: Connection, settings: Settings, owner: str) -> None:
        self._redis = connection
        self._ttl_s = settings.redis_cache_ttl_s
        self._max_bytes = settings.redis_max_value_bytes
        self._lease_ms = int((settings.time_limit_s + LEASE_SLACK_S) * 1000)
        self._owner = owner
        self._release = connection.client.register_script(_RELEASE)

    @staticmethod
    def _value_key(key: str) -> str:
        return f"{PREFIX}cache:{_digest(key)}"

    @staticmethod
    def _lease_key(key: str) -> str:
        return f"{PREFIX}lease:{_digest(key)}"

    def get(self, key: str) -> Any:
        data = self._redis.run(lambda r: r.get(self._value_key(key)))
        return None if data is None else pickle.loads(zlib.decompress(data))

    def put(self, key: str, value: Any) -> None:
        data = zlib.compress(pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL), COMPRESSION)
        if len(data) > self._max_bytes:
            logger.info("not cached: %d bytes > RJCALC_REDIS_MAX_VALUE_BYTES", len(data))
            return
        self._redis.run(lambda r: r.set(self._value_key(key), data, ex=self._ttl_s))

    def __contains__(self, key: object) -> bool:
        return bool(self._redis.run(lambda r: r.exists(self._value_key(str(key)))))

    def __len__(self) -> int:
        pattern = f"{PREFIX}cache:*"
        return self._redis.run(lambda r: sum(1 for _ in r.scan_iter(match=pattern, count=1000)))

    def claim(self, key: str) -> bool:
        lease = self._lease_key(key)
        return bool(
            self._redis.run(lambda r: r.set(lease, self._owner, nx=True, px=self._lease_ms))
        )

    def release(self, key: str) -> None:
        self._redis.run(lambda r: self._release(keys=[self._lease_key(key)], args=[self._owner]))

    def wait_for(self, key: str) -> None:
        value, lease = self._value_key(key), self._lease_key(key)
        while True:
            has_value, leased = self._redis.run(
                lambda r: r.pipeline().exists(value).exists(lease).execute()
            )
            if has_value or not leased:
                return
            time.sleep(WAIT_POLL_S)


def _time(text: str) -> datetime | None:
    return datetime.fromisoformat(text) if text else None


class RedisJobs:
    """:class:`~rjcalc_service.storage.JobRecords` in Redis (module docstring). The jobs this
    process runs are also kept live in ``_local`` until they finish (their progress, their
    :class:`~rjcalc_service.cancellation.Watch`); finished results live only in Redis."""

    def __init__(self, connection: Connection, settings: Settings, owner: str) -> None:
        self._redis = connection
        self._ttl_s = settings.redis_job_ttl_s
        self._max_bytes = settings.redis_max_value_bytes
        self._owner = owner
        self._local: dict[str, Job] = {}
        #: Final states of local jobs that Redis was down to take (the keeper retries them).
        self._unsaved: dict[str, tuple[dict[str, str | int], bytes | None]] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._keeper = threading.Thread(target=self._keep, name="rjcalc-redis", daemon=True)
        self._keeper.start()

    # --- keys and fields -------------------------------------------------------------------

    @staticmethod
    def _record(job_id: str) -> str:
        return f"{PREFIX}job:{job_id}"

    def _fields(self, job: Job) -> dict[str, str | int]:
        return {
            "id": job.id,
            "kind": job.kind,
            "key": job.key,
            "status": job.status,
            "done": job.done,
            "total": job.total,
            "message": job.message,
            "created_at": job.created_at.isoformat(),
            "started_at": job.started_at.isoformat() if job.started_at else "",
            "owner": self._owner,
        }

    @staticmethod
    def _job(fields: dict[bytes, bytes], result: bytes | None) -> tuple[Job, str]:
        """A job and its owner from a stored record."""
        text = {name.decode(): value.decode() for name, value in fields.items()}
        error = text.get("error", "")
        job = Job(
            id=text["id"],
            kind=text["kind"],
            key=text["key"],
            total=int(text["total"]),
            created_at=datetime.fromisoformat(text["created_at"]),
            status=text["status"],  # type: ignore[arg-type]  # written from JobStatus only
            done=int(text["done"]),
            message=text["message"],
            started_at=_time(text["started_at"]),
            finished_at=_time(text.get("finished_at", "")),
            error=JobError.model_validate_json(error) if error else None,
            result=json.loads(zlib.decompress(result)) if result else None,
        )
        if job.status in FINISHED:
            job.finished.set()
        return job, text["owner"]

    # --- JobRecords ------------------------------------------------------------------------

    def add(self, job: Job, max_jobs: int) -> Job:
        by_key = f"{PREFIX}jobkey:{_digest(job.key)}"
        job.key = _digest(job.key)
        existing_id = self._redis.run(lambda r: r.get(by_key))
        existing = self.get(existing_id.decode()) if existing_id else None
        if existing is not None and existing.status in REUSABLE:
            return existing
        self._make_room(max_jobs)
        record = self._record(job.id)
        with self._lock:
            self._local[job.id] = job

        def store(r: redis.Redis) -> None:
            pipe = r.pipeline()
            pipe.hset(record, mapping=self._fields(job)).expire(record, self._ttl_s)
            pipe.set(by_key, job.id, ex=self._ttl_s)
            pipe.zadd(f"{PREFIX}jobs", {job.id: job.created_at.timestamp()})
            pipe.execute()

        try:
            self._redis.run(store)
        except ServiceBusy:
            with self._lock:
                del self._local[job.id]
            raise
        return job

    def _make_room(self, max_jobs: int) -> None:
        """Drop finished (or vanished) records, oldest first, until one more fits."""
        index = f"{PREFIX}jobs"
        ids = [i.decode() for i in self._redis.run(lambda r: r.zrange(index, 0, -1))]
        excess = len(ids) - max_jobs + 1
        for job_id in ids:
            if excess <= 0:
                return
            job = self.get(job_id)
            if job is None or job.status in FINISHED:
                self._redis.run(partial(self._drop, job_id))
                excess -= 1
        if excess > 0:
            raise all_running(max_jobs)

    def _drop(self, job_id: str, r: redis.Redis) -> None:
        record = self._record(job_id)
        r.pipeline().delete(record, f"{record}:result").zrem(f"{PREFIX}jobs", job_id).execute()

    def __len__(self) -> int:
        return int(self._redis.run(lambda r: r.zcard(f"{PREFIX}jobs")))

    def get(self, job_id: str) -> Job | None:
        """The record in Redis; for a job running here, the live job (fresher progress),
        stopped first if the record says another replica cancelled it."""
        record = self._record(job_id)
        fields, result = self._redis.run(
            lambda r: r.pipeline().hgetall(record).get(f"{record}:result").execute()
        )
        with self._lock:
            local = self._local.get(job_id)
        if not fields:
            return local
        job, owner = self._job(fields, result)
        if local is not None:
            if job.status not in FINISHED or local.status in FINISHED:
                return local  # running here, or finished here and not yet written
            self._stop_local(local, job.status)
        elif job.status not in FINISHED and not self._alive(owner):
            self.finish(job, "failed", error=INTERRUPTED)
        return job

    def _stop_local(self, job: Job, status: JobStatus) -> None:
        """A job running here whose record another replica finished (a ``DELETE``)."""
        job.finish(status)
        job.watch.cancel()
        with self._lock:
            self._local.pop(job.id, None)

    def _alive(self, owner: str) -> bool:
        return owner == self._owner or bool(
            self._redis.run(lambda r: r.exists(f"{PREFIX}replica:{owner}"))
        )

    def start(self, job: Job) -> bool:
        if not job.start():
            return False
        assert job.started_at is not None
        fields: dict[str, str | int] = {
            "status": "running",
            "started_at": job.started_at.isoformat(),
        }
        try:
            found = self._redis.run(lambda r: self._transition(r, job.id, fields, None))
        except ServiceBusy:
            return True  # it runs; the record says "queued" until its final state is written
        if found is None:
            return True
        self.finish(job, "cancelled")  # cancelled on another replica before it started
        return False

    def finish(
        self,
        job: Job,
        status: JobStatus,
        *,
        result: OutModel | None = None,
        error: JobError | None = None,
    ) -> bool:
        data = None
        if result is not None:
            data = zlib.compress(result.model_dump_json().encode(), COMPRESSION)
            if len(data) > self._max_bytes:
                status, result, error = "failed", None, self._too_large(len(data))
                data = None
        fields: dict[str, str | int] = {
            "status": status,
            "done": job.done,
            "total": job.total,
            "message": job.message,
            "finished_at": datetime.now(UTC).isoformat(),
            "error": error.model_dump_json() if error else "",
        }
        with self._lock:
            local = job.id in self._local
        try:
            moved = self._redis.run(lambda r: self._transition(r, job.id, fields, data)) is None
        except ServiceBusy:
            if not local:
                raise  # a DELETE on a replica that does not run the job: 503
            with self._lock:  # the job's own end: kept here until Redis takes it
                self._unsaved[job.id] = (fields, data)
            return job.finish(status, result=result, error=error)
        job.finish(status, result=result, error=error)
        with self._lock:
            self._local.pop(job.id, None)
        return moved

    def _too_large(self, size: int) -> JobError:
        return JobError(
            loc=[],
            msg=f"the result is {size} bytes compressed, more than this service keeps "
            f"({self._max_bytes} bytes, RJCALC_REDIS_MAX_VALUE_BYTES): ask for fewer points",
            type="result_too_large",
        )

    def _transition(
        self, r: redis.Redis, job_id: str, fields: dict[str, str | int], result: bytes | None
    ) -> str | None:
        """Write ``fields`` (and the result) unless the record is final or gone: None if
        written, else the status found (``""``: no record). Optimistic (``WATCH``): a
        ``DELETE`` on one replica and the end of the job on another cannot both win."""
        record = self._record(job_id)
        with r.pipeline() as pipe:
            while True:
                try:
                    pipe.watch(record)
                    found = pipe.hget(record, "status")
                    status = found.decode() if found else ""
                    if status in FINISHED or not status:
                        return status
                    pipe.multi()
                    pipe.hset(record, mapping=fields).expire(record, self._ttl_s)
                    if result is not None:
                        pipe.set(f"{record}:result", result, ex=self._ttl_s)
                    pipe.execute()
                    return None
                except WatchError:
                    continue

    def running_here(self) -> list[Job]:
        with self._lock:
            return [job for job in self._local.values() if job.status not in FINISHED]

    def close(self) -> None:
        self._stop.set()
        self._keeper.join(COMMAND_TIMEOUT_S + TICK_S)

    # --- the keeper ------------------------------------------------------------------------

    def _keep(self) -> None:
        while not self._stop.wait(TICK_S):
            try:
                self._redis.run(self._sync, probe=True)
            except ServiceBusy:
                continue  # Redis down: logged once by the connection; tried again next tick

    def _sync(self, r: redis.Redis) -> None:
        """Heartbeat; the final states Redis missed; progress of the running local jobs out,
        and their status in (a ``DELETE`` on another replica stops the job here)."""
        r.set(f"{PREFIX}replica:{self._owner}", 1, px=HEARTBEAT_TTL_MS)
        with self._lock:
            unsaved = list(self._unsaved.items())
        for job_id, (fields, data) in unsaved:
            self._transition(r, job_id, fields, data)
            with self._lock:
                del self._unsaved[job_id]
                self._local.pop(job_id, None)
        running = self.running_here()
        pipe = r.pipeline()
        for job in running:
            with job.lock:
                progress = {"done": job.done, "total": job.total, "message": job.message}
            pipe.hset(self._record(job.id), mapping=progress)
            pipe.hget(self._record(job.id), "status")
        statuses = pipe.execute()[1::2]
        for job, found in zip(running, statuses, strict=True):
            status = found.decode() if found else ""
            if status in FINISHED:
                self._stop_local(job, cast(JobStatus, status))


def open_redis(settings: Settings) -> Stores:
    """The Redis stores of one app (one connection, one replica id)."""
    connection = Connection(settings.redis_url)
    owner = uuid.uuid4().hex
    return Stores(
        cache=RedisCache(connection, settings, owner),
        jobs=RedisJobs(connection, settings, owner),
        dependencies={"redis": connection.is_up},
    )
