"""The request-body size limit (``RJCALC_MAX_BODY_BYTES``), answered in the common error shape.

Starlette's own limiter (``FastAPI(max_body_size=...)``) answers a body announced too large with
a plain-text 413 that bypasses the error handlers; :class:`BodyLimitMiddleware` answers every
oversized body with ``{"detail": [{"loc", "msg", "type": "body_too_large"}], "request_id"}``:

* a ``Content-Length`` beyond the limit is refused before the app runs (nothing is read);
* a body without a declared length (chunked) is counted as it is read, and the read that passes
  the limit raises :class:`BodyTooLarge`, an HTTP 413 that the app's error map
  (:mod:`rjcalc_service.errors`) answers like any other.
"""

from __future__ import annotations

from starlette.datastructures import Headers
from starlette.exceptions import HTTPException
from starlette.requests import Request
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .errors import error_response, http_error_detail


class BodyTooLarge(HTTPException):
    """The request body is larger than the limit: 413, error type ``body_too_large``."""

    def __init__(self, limit_bytes: int) -> None:
        super().__init__(
            413,
            f"the request body is larger than this service's limit of {limit_bytes} bytes "
            "(RJCALC_MAX_BODY_BYTES)",
        )


def _declared_length(scope: Scope) -> int | None:
    value = Headers(scope=scope).get("content-length")
    return int(value) if value is not None and value.isdigit() else None


class BodyLimitMiddleware:
    """413 in the common error shape for any HTTP request body over ``max_body_bytes``."""

    def __init__(self, app: ASGIApp, max_body_bytes: int) -> None:
        self.app = app
        self.max_body_bytes = max_body_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = _declared_length(scope)
        if declared is not None and declared > self.max_body_bytes:
            detail = http_error_detail(BodyTooLarge(self.max_body_bytes))
            await error_response(Request(scope), 413, [detail])(scope, receive, send)
            return
        received = 0

        async def counted_receive() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_body_bytes:
                    raise BodyTooLarge(self.max_body_bytes)
            return message

        await self.app(scope, counted_receive, send)
