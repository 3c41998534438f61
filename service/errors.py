"""The single map from errors to HTTP answers (STYLE §3.4).

Every error body has the same shape, FastAPI's own: ``{"detail": [{"loc", "msg", "type"}],
"request_id"}`` with ``loc`` the JSON path of the offending request field.

* request validation (pydantic)   -> 422; malformed JSON -> 400
* a service limit or the budget   -> 422 (``limit_exceeded`` / ``budget_exceeded``)
* core :class:`~rjcalc.InputError` -> 422 naming the field (core names mapped to API paths)
* core :class:`~rjcalc.ConvergenceError`, :class:`~rjcalc.ContactError`, any other
  :class:`~rjcalc.RjcalcError` -> 422 with its ``type`` (nothing was computed)
* a computation past its wall-clock limit -> 504 (``deadline_exceeded``; the work was stopped)
* all kept jobs still running        -> 503 with ``Retry-After`` (``busy``)
* Redis (``RJCALC_REDIS_URL``) not answering -> 503 with ``Retry-After``
  (``dependency_unavailable``)
* a body over the size limit         -> 413 (``body_too_large``, :mod:`rjcalc_service.body_limit`)
* anything else is a bug: :class:`rjcalc_service.logging.RequestContextMiddleware` logs it with the
  request id and its traceback and answers :func:`internal_error` (500, no internals). Tests show
  that no route produces it.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from rjcalc.errors import ContactError, ConvergenceError, InputError, RjcalcError

from .schemas.common import ErrorBody
from .schemas.stability import UNION_TAGS

logger = logging.getLogger("service.errors")

#: Core field segment -> API field name (the unit-suffixed names of docs/conventions.md).
_API_NAMES = {
    "mass": "mass_kg",
    "unbalance": "unbalance_m",
    "damping": "damping_ns_per_m",
    "stiffness": "stiffness_n_per_m",
    "journal_mass": "journal_mass_kg",
    "journal_diameter": "journal_diameter_m",
    "length": "length_m",
    "radial_clearance": "radial_clearance_m",
    "viscosity": "viscosity_pa_s",
    "diameter": "diameter_m",
    "span": "span_m",
    "youngs_modulus": "youngs_modulus_pa",
    "temperature": "temperature_c",
}
_SYSTEM_PARTS = ("rotor", "bearing", "oil", "support", "orientation", "bearings")

#: OpenAPI header of the 503 ``busy`` answers.
RETRY_AFTER_HEADER: dict[str, object] = {
    "description": "Seconds to wait before retrying",
    "required": True,
    "schema": {"type": "integer", "minimum": 0},
}


def documented_error(
    description: str, headers: dict[str, object] | None = None
) -> dict[str, object]:
    """The OpenAPI response of an error answer: the common error body (:class:`ErrorBody`),
    so that a generated client parses it (``error`` in openapi-fetch, ``parsed`` in Python)."""
    entry: dict[str, object] = {"model": ErrorBody, "description": description}
    if headers:
        entry["headers"] = headers
    return entry


#: OpenAPI responses of every route that takes a JSON body, as the handlers below send them.
BODY_ERRORS: dict[int | str, dict[str, object]] = {
    400: documented_error("The body is not well-formed JSON; error type json_invalid"),
    413: documented_error(
        "The body is larger than this service's limit (RJCALC_MAX_BODY_BYTES); error type "
        "body_too_large"
    ),
    422: documented_error(
        "Refused before any work: `loc` names the field and `msg` the allowed range or form; "
        "`type` says what kind (pydantic's own for one field, relation_error for two fields "
        "that disagree, limit_exceeded / budget_exceeded for this service's limits, "
        "convergence_error / contact_error when the physics has no answer)"
    ),
}

#: OpenAPI response of a 503 ``busy`` (:class:`ServiceBusy`), with its ``Retry-After``.
BUSY_RESPONSE: dict[int | str, dict[str, object]] = {
    503: documented_error(
        "Busy: the work could not be taken now; error type busy, retry after Retry-After s",
        {"Retry-After": RETRY_AFTER_HEADER},
    )
}


class LimitExceeded(Exception):
    """A request within the physical bounds but beyond this service's configured limits."""

    def __init__(self, loc: tuple[str, ...], message: str, kind: str = "limit_exceeded") -> None:
        super().__init__(message)
        self.loc = loc
        self.message = message
        self.kind = kind


class NotFound(Exception):
    """A named resource (a preset) that does not exist."""

    def __init__(self, loc: tuple[str, ...], message: str) -> None:
        super().__init__(message)
        self.loc = loc
        self.message = message


class DeadlineExceeded(Exception):
    """A computation ran past its wall-clock limit and was stopped (its worker ended)."""

    def __init__(self, limit_s: float, what: str) -> None:
        self.limit_s = limit_s
        self.what = what
        self.message = (
            f"{what} ran past this service's time limit of {limit_s:g} s and was stopped: ask "
            "for fewer speeds, fewer revolutions or a cheaper method, or split the work into a "
            "sweep job (POST /v1/sweep), which computes its points in parallel"
        )
        super().__init__(self.message)

    def __reduce__(self) -> tuple[type, tuple[float, str]]:
        return type(self), (self.limit_s, self.what)


class WorkCancelled(Exception):
    """A computation was cancelled before it finished (its job was cancelled or ran out of
    time); callers that did not ask for the cancellation retry it."""


class ServiceBusy(Exception):
    """Every slot of a bounded resource is taken by unfinished work, or a service this one
    needs does not answer (``kind`` ``dependency_unavailable``): 503 with Retry-After."""

    def __init__(self, message: str, retry_after_s: int, kind: str = "busy") -> None:
        super().__init__(message)
        self.message = message
        self.retry_after_s = retry_after_s
        self.kind = kind

    def __reduce__(self) -> tuple[type, tuple[str, int]]:  # raised on Dask workers too
        return type(self), (self.message, self.retry_after_s)


def api_location(core_field: str) -> list[str | int]:
    """JSON path of a core field name, e.g. ``bearing.radial_clearance`` ->
    ``["body", "system", "bearing", "radial_clearance_m"]``, ``rotor.shaft[2].length_m`` ->
    ``["body", "system", "rotor", "shaft", 2, "length_m"]``."""
    parts = core_field.split(".")
    parts[-1] = _API_NAMES.get(parts[-1], parts[-1])
    prefix = ["body", "system"] if parts[0].split("[")[0] in _SYSTEM_PARTS else ["body"]
    return prefix + [item for part in parts for item in _indexed(part)]


def location_text(loc: list[str | int]) -> str:
    """A body location as text, without its leading ``body``: ``system.rotor.shaft[2].length_m``."""
    text = ""
    for part in loc[1:]:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


def _indexed(part: str) -> list[str | int]:
    """``"shaft[2]"`` -> ``["shaft", 2]`` (a list item, as pydantic locates it); else ``[part]``."""
    name, bracket, rest = part.partition("[")
    return [name, int(rest.rstrip("]"))] if bracket else [part]


def request_id(request: Request) -> str | None:
    """The id the request middleware gave this request (``X-Request-ID``)."""
    return getattr(request.state, "request_id", None)


def error_response(request: Request, status: int, errors: list[dict[str, object]]) -> JSONResponse:
    """The common error body."""
    return JSONResponse(
        status_code=status, content={"detail": errors, "request_id": request_id(request)}
    )


def without_tags(loc: Iterable[str | int]) -> list[str | int]:
    """A validation error's location without the tags of tagged unions (pydantic puts the
    chosen member's tag in the path: ``system.finite_element.rotor...``), so that ``loc`` is the
    JSON path of the field in the body."""
    return [part for part in loc if part not in UNION_TAGS]


def _validation(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, RequestValidationError)
    # keep loc/msg/type only: `input` and `ctx` may hold NaN or objects that are not JSON
    errors = [
        {
            "loc": without_tags(err.get("loc", ())),
            "msg": str(err.get("msg", "")),
            "type": err["type"],
        }
        for err in exc.errors()
    ]
    malformed = any(err["type"] == "json_invalid" for err in errors)
    return error_response(request, 400 if malformed else 422, errors)


_CORE_TYPES: tuple[tuple[type[RjcalcError], str], ...] = (
    (ConvergenceError, "convergence_error"),
    (ContactError, "contact_error"),
    (RjcalcError, "rjcalc_error"),
)


def error_detail(exc: BaseException) -> dict[str, object] | None:
    """``{"loc", "msg", "type"}`` of a deliberate error (service limit, time limit, core
    error), as the HTTP answers and the jobs report it; None for anything else (a bug)."""
    if isinstance(exc, LimitExceeded):
        return {"loc": list(exc.loc), "msg": exc.message, "type": exc.kind}
    if isinstance(exc, NotFound):
        return {"loc": list(exc.loc), "msg": exc.message, "type": "not_found"}
    if isinstance(exc, DeadlineExceeded):
        return {"loc": ["body"], "msg": exc.message, "type": "deadline_exceeded"}
    if isinstance(exc, ServiceBusy):
        return {"loc": [], "msg": exc.message, "type": exc.kind}
    if isinstance(exc, InputError):
        loc = api_location(exc.field)
        return {"loc": loc, "msg": f"`{location_text(loc)}`: {exc.message}", "type": "input_error"}
    if isinstance(exc, RjcalcError):
        kind = next(name for cls, name in _CORE_TYPES if isinstance(exc, cls))
        return {"loc": ["body"], "msg": str(exc), "type": kind}
    return None


def _answer(status: int) -> Callable[[Request, Exception], JSONResponse]:
    """The handler answering ``status`` with :func:`error_detail` of the exception."""

    def handler(request: Request, exc: Exception) -> JSONResponse:
        detail = error_detail(exc)
        assert detail is not None
        return error_response(request, status, [detail])

    return handler


def _core_failure(request: Request, exc: Exception) -> JSONResponse:
    detail = error_detail(exc)
    assert detail is not None
    logger.info(
        "computation refused (%s): %s",
        detail["type"],
        exc,
        extra={"request_id": request_id(request)},
    )
    return error_response(request, 422, [detail])


def _busy(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, ServiceBusy)
    response = error_response(request, 503, [{"loc": [], "msg": exc.message, "type": exc.kind}])
    response.headers["Retry-After"] = str(exc.retry_after_s)
    return response


#: ``type`` of the errors Starlette and FastAPI raise themselves, by status.
_HTTP_TYPES = {
    400: "malformed_body",
    404: "not_found",
    405: "method_not_allowed",
    413: "body_too_large",
}


def http_error_detail(exc: StarletteHTTPException) -> dict[str, object]:
    """``{"loc", "msg", "type"}`` of an HTTP-level error: Starlette's own (unknown path, wrong
    method, unparsable body) or the body-size limit's (:mod:`rjcalc_service.body_limit`)."""
    kind = _HTTP_TYPES.get(exc.status_code, "http_error")
    return {"loc": [], "msg": str(exc.detail), "type": kind}


def _http(request: Request, exc: Exception) -> JSONResponse:
    """An HTTP-level error in the common shape, keeping its headers (``Allow`` on a 405)."""
    assert isinstance(exc, StarletteHTTPException)
    response = error_response(request, exc.status_code, [http_error_detail(exc)])
    response.headers.update(exc.headers or {})
    return response


def internal_error(request_id_value: str | None) -> JSONResponse:
    """The answer to a bug: 500 without internals (the middleware logs the traceback)."""
    return JSONResponse(
        status_code=500,
        content={
            "detail": [
                {"loc": [], "msg": "internal error; quote the request id", "type": "internal_error"}
            ],
            "request_id": request_id_value,
        },
    )


def install(app: FastAPI) -> None:
    """Register the handlers on ``app`` (most specific first)."""
    app.add_exception_handler(RequestValidationError, _validation)
    app.add_exception_handler(StarletteHTTPException, _http)
    app.add_exception_handler(LimitExceeded, _answer(422))
    app.add_exception_handler(NotFound, _answer(404))
    app.add_exception_handler(DeadlineExceeded, _answer(504))
    app.add_exception_handler(ServiceBusy, _busy)
    app.add_exception_handler(InputError, _answer(422))
    app.add_exception_handler(RjcalcError, _core_failure)
    # any other exception: rjcalc_service.logging.RequestContextMiddleware -> internal_error
