"""OpenAPI description of the answers of the analysis routes besides their JSON result: the
alternative representations of curve results, and the errors every analysis route can give.

422 (invalid input, a relation between fields, a service limit, the work budget, a computation
with no answer) is documented by FastAPI itself for every route with a body.
"""

from __future__ import annotations

from typing import Any

from .. import render
from ..schemas.common import ErrorBody

#: Errors of every analysis route (shared by the curve and the JSON-only ones).
ERROR_RESPONSES: dict[int | str, dict[str, Any]] = {
    304: {"description": "Not modified (If-None-Match matched the ETag)"},
    400: {"model": ErrorBody, "description": "The body is not well-formed JSON"},
    406: {"model": ErrorBody, "description": "None of the Accept types can be produced"},
    413: {
        "model": ErrorBody,
        "description": "The body is larger than the service's limit (RJCALC_MAX_BODY_BYTES); "
        "error type body_too_large",
    },
    504: {
        "model": ErrorBody,
        "description": "The computation passed the service's time limit and was stopped",
    },
}

#: The representations besides JSON (the analysis routes' and the job routes' 200).
CURVE_CONTENT: dict[str, Any] = {
    render.CSV: {"schema": {"type": "string"}},
    render.SVG: {"schema": {"type": "string"}},
    render.PNG: {"schema": {"type": "string", "format": "binary"}},
}

CURVE_RESPONSES: dict[int | str, dict[str, Any]] = {
    200: {
        "description": "JSON by default; CSV (long form) or a plot with the Accept header",
        "content": CURVE_CONTENT,
    },
    **ERROR_RESPONSES,
}

JSON_RESPONSES: dict[int | str, dict[str, Any]] = dict(ERROR_RESPONSES)
