"""``POST /v1/stability``."""

from __future__ import annotations

from functools import partial
from typing import Annotated

from fastapi import APIRouter, Body, Request, Response

from .. import analyses
from ..analysis_http import respond
from ..deps import EngineDep
from ..schemas.stability import StabilityRequest, StabilityResponse
from . import examples
from .curves import CURVE_OPENAPI, CURVE_RESPONSES

router = APIRouter(tags=["stability"])


@router.post(
    "/stability",
    response_model=StabilityResponse,
    responses=CURVE_RESPONSES,
    openapi_extra=CURVE_OPENAPI,
)
def stability(
    body: Annotated[StabilityRequest, Body(openapi_examples=examples.STABILITY)],
    http: Request,
    engine: EngineDep,
) -> Response:
    """Linear stability over a speed range: Campbell diagram (frequencies, log decrements,
    whirl directions), damped critical speeds, the onset of instability and its whirl ratio."""
    engine.limits.check_speeds(body.speed)
    return respond(
        http,
        engine,
        "stability",
        body,
        partial(analyses.run_stability, body),
        cost=analyses.stability_cost(body),
    )
