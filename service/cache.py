"""A bounded, thread-safe LRU cache of results that computes each key once, and its ETags.

Keys are canonical strings (:func:`canonical_key`): the analysis name, the validated request as
sorted-key JSON, and the model version (:mod:`rjcalc_service.version`), so equal requests written
differently (key order, ``1`` vs ``1.0``, defaults omitted) share an entry, and a change of the
core or of the service invalidates all. Concurrent requests for a key being computed wait for
that computation (a per-key future) instead of starting their own. An entity tag (:func:`etag`)
names one representation of one entry; :func:`entity_tags` reads a client's ``If-None-Match``.
"""

from __future__ import annotations

import hashlib
import json
import threading
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any, Generic, TypeVar

from pydantic import BaseModel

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
    """LRU cache of at most ``maxsize`` results (0: nothing kept, concurrent calls still merged)."""

    def __init__(self, maxsize: int) -> None:
        self.maxsize = maxsize
        self._store: OrderedDict[str, T] = OrderedDict()
        self._pending: dict[str, Future[T]] = {}
        self._lock = threading.Lock()

    def __len__(self) -> int:
        with self._lock:
            return len(self._store)

    def __contains__(self, key: str) -> bool:
        with self._lock:
            return key in self._store

    def get_or_compute(self, key: str, compute: Callable[[], T]) -> tuple[T, bool]:
        """``(value, hit)``: the stored value, a running computation's value, or a new one.

        ``hit`` is False only for the call that computed. An exception in ``compute`` reaches
        every waiting caller and nothing is stored.
        """
        with self._lock:
            if key in self._store:
                self._store.move_to_end(key)
                return self._store[key], True
            pending = self._pending.get(key)
            if pending is None:
                future: Future[T] = Future()
                self._pending[key] = future
        if pending is not None:
            return pending.result(), True
        try:
            value = compute()
        except BaseException as exc:
            with self._lock:
                self._pending.pop(key, None)
            future.set_exception(exc)
            raise
        with self._lock:  # store and retire the future together: no window for a recompute
            self._pending.pop(key, None)
            self._store_value(key, value)
        future.set_result(value)
        return value, False

    def _store_value(self, key: str, value: Any) -> None:
        if self.maxsize == 0:
            return
        self._store[key] = value
        self._store.move_to_end(key)
        while len(self._store) > self.maxsize:
            self._store.popitem(last=False)
