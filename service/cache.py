"""A bounded, thread-safe LRU cache of results that computes each key once, and its ETags.

Keys are canonical strings (:func:`canonical_key`): the analysis name, the validated request as
sorted-key JSON, and the model version (:mod:`rjcalc_service.version`), so equal requests written
differently (key order, ``1`` vs ``1.0``, defaults omitted) share an entry, and a change of the
core or of the service invalidates all. Concurrent requests for a key being computed wait for
that computation (a per-key future) instead of starting their own; with a shared store
(:mod:`rjcalc_service.storage`: Redis) a lease per key makes that hold across processes too.
An entity tag (:func:`etag`) names one representation of one entry; :func:`entity_tags` reads
a client's ``If-None-Match``.
"""

from __future__ import annotations

import hashlib
import json
import threading
from collections.abc import Callable
from concurrent.futures import Future
from typing import Generic, TypeVar

from pydantic import BaseModel

from .storage import CacheStore, MemoryCache
from .version import MODEL_VERSION

T = TypeVar("T")


def canonical_key(analysis: str, request: BaseModel) -> str:
    """Sorted-key JSON of the analysis, the validated request (defaults filled) and the model."""
    payload = {
        "analysis": analysis,
        "model_version": MODEL_VERSION,
        "request": request.model_dump(mode="json"),
    }
    return json.dumps(payload, sort_keys=True, separators=(",", ":"))


def etag(key: str, media_type: str) -> str:
    """Strong entity tag of one representation of a cached result."""
    return '"' + hashlib.sha256(f"{key}|{media_type}".encode()).hexdigest()[:32] + '"'


def entity_tags(header: str | None) -> set[str]:
    """Tags listed in ``If-None-Match`` (weak compare equal to strong: RFC 9110 §13.1.2)."""
    if not header:
        return set()
    return {tag.strip().removeprefix("W/") for tag in header.split(",")}


class ResultCache(Generic[T]):
    """Results by key, computed once: in an in-memory LRU of at most ``maxsize`` results (0:
    nothing kept, concurrent calls still merged), or in ``store`` (Redis, shared by replicas)."""

    def __init__(self, maxsize: int = 0, *, store: CacheStore[T] | None = None) -> None:
        self._store: CacheStore[T] = MemoryCache(maxsize) if store is None else store
        self._pending: dict[str, Future[T]] = {}
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._store)

    def __contains__(self, key: str) -> bool:
        return key in self._store

    def get_or_compute(self, key: str, compute: Callable[[], T]) -> tuple[T, bool]:
        """``(value, hit)``: the stored value, a running computation's value, or a new one.

        ``hit`` is False only for the call that computed. An exception in ``compute`` reaches
        every caller waiting in this process, and nothing is stored.
        """
        with self._lock:
            pending = self._pending.get(key)
            if pending is None:
                future: Future[T] = Future()
                self._pending[key] = future
        if pending is not None:
            return pending.result(), True
        try:
            value, hit = self._stored_or_computed(key, compute)
        except BaseException as exc:
            with self._lock:
                self._pending.pop(key, None)
            future.set_exception(exc)
            raise
        with self._lock:  # retired after the store holds the value: no window for a recompute
            self._pending.pop(key, None)
        future.set_result(value)
        return value, hit

    def _stored_or_computed(self, key: str, compute: Callable[[], T]) -> tuple[T, bool]:
        """The stored value, or ``compute()`` under the key's lease (another process holding
        it computes the same key: wait for its value, or for the lease to end)."""
        while True:
            value = self._store.get(key)
            if value is not None:
                return value, True
            if self._store.claim(key):
                try:
                    value = compute()
                    self._store.put(key, value)
                finally:
                    self._store.release(key)
                return value, False
            self._store.wait_for(key)
