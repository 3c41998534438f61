"""Structured JSON logs and the per-request context (request id, timing, metrics).

:class:`RequestContextMiddleware` is a plain ASGI middleware (no ``BaseHTTPMiddleware``, so it
does not disturb streaming or the threadpool): it takes ``X-Request-ID`` from the request (or
makes one), puts it in ``request.state.request_id`` and echoes it, writes one JSON log line per
request (method, path, route, status, duration, request id, cache), records the Prometheus
metrics, and turns any exception that escaped the handlers into a 500 without internals.
"""

from __future__ import annotations

import json
import logging
import re
import sys
import time
import uuid
from datetime import UTC, datetime
from typing import Any

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .errors import internal_error
from .metrics import Metrics

REQUEST_ID_HEADER = "x-request-id"
_VALID_REQUEST_ID = re.compile(r"^[A-Za-z0-9._:\-]{1,128}$")
#: LogRecord fields copied into the JSON line when set via ``extra=``.
_EXTRA_FIELDS = (
    "request_id",
    "method",
    "path",
    "route",
    "status",
    "duration_ms",
    "cache",
    "client",
)
access_logger = logging.getLogger("service.access")
error_logger = logging.getLogger("service.errors")


class JsonFormatter(logging.Formatter):
    """One JSON object per line: time, level, logger, message and the request fields."""

    def format(self, record: logging.LogRecord) -> str:
        line: dict[str, Any] = {
            "time": datetime.fromtimestamp(record.created, UTC).isoformat(timespec="milliseconds"),
            "level": record.levelname,
            "logger": record.name,
            "message": record.getMessage(),
        }
        for field in _EXTRA_FIELDS:
            value = getattr(record, field, None)
            if value is not None:
                line[field] = value
        if record.exc_info:
            line["exception"] = self.formatException(record.exc_info)
        return json.dumps(line, ensure_ascii=False)


def configure_logging(level: str) -> None:
    """Send the ``service`` loggers to stderr as JSON lines at ``level``."""
    root = logging.getLogger("service")
    root.setLevel(level)
    if not any(getattr(h, "_rjcalc", False) for h in root.handlers):
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(JsonFormatter())
        handler._rjcalc = True  # type: ignore[attr-defined]
        root.addHandler(handler)
    root.propagate = False


def _header(scope: Scope, name: str) -> str | None:
    raw = name.encode("latin-1")
    headers: list[tuple[bytes, bytes]] = scope.get("headers", [])
    for key, value in headers:
        if key.lower() == raw:
            return value.decode("latin-1")
    return None


def _request_id(scope: Scope) -> str:
    given = _header(scope, REQUEST_ID_HEADER)
    if given and _VALID_REQUEST_ID.match(given):
        return given
    return uuid.uuid4().hex


def _route_template(scope: Scope) -> str | None:
    """The matched route's path template with its router prefixes (``/v1/afc``), or None.

    FastAPI keeps the prefixed template in its effective route context (routers included
    into routers); ``scope["route"].path`` is the router-local one.
    """
    context = scope.get("fastapi", {}).get("effective_route_context")
    template = getattr(context, "path_format", None)
    return template or getattr(scope.get("route"), "path", None)


class RequestContextMiddleware:
    """Request id, access log line, metrics and the last-resort 500 (see module docstring)."""

    def __init__(self, app: ASGIApp, metrics: Metrics) -> None:
        self.app = app
        self.metrics = metrics

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        rid = _request_id(scope)
        scope.setdefault("state", {})["request_id"] = rid
        started = time.perf_counter()
        status = 500
        cache: str | None = None
        response_started = False

        async def send_with_id(message: Message) -> None:
            nonlocal status, cache, response_started
            if message["type"] == "http.response.start":
                response_started = True
                status = message["status"]
                headers = list(message.get("headers", []))
                headers.append((b"x-request-id", rid.encode("latin-1")))
                cache = next((v.decode() for k, v in headers if k.lower() == b"x-cache"), None)
                message = {**message, "headers": headers}
            await send(message)

        try:
            await self.app(scope, receive, send_with_id)
        except Exception as exc:  # the last resort: every exception here is a bug
            error_logger.error("unhandled error", exc_info=exc, extra={"request_id": rid})
            if response_started:
                raise
            await internal_error(rid)(scope, receive, send_with_id)
        finally:
            self._record(scope, rid, status, time.perf_counter() - started, cache)

    def _record(
        self, scope: Scope, rid: str, status: int, seconds: float, cache: str | None
    ) -> None:
        route = _route_template(scope)
        # route templates keep the label set small; unmatched paths (404s) share one label
        template = route or ("unmatched" if status == 404 else scope["path"])
        self.metrics.observe_request(scope["method"], template, status, seconds)
        client = scope.get("client")
        access_logger.info(
            "request",
            extra={
                "request_id": rid,
                "method": scope["method"],
                "path": scope["path"],
                "route": template,
                "status": status,
                "duration_ms": round(1000.0 * seconds, 3),
                "cache": cache,
                "client": client[0] if client else None,
            },
        )
