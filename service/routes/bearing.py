"""``POST /v1/bearing``."""

from __future__ import annotations

from functools import partial
from typing import Annotated

from fastapi import APIRouter, Body, Request, Response

from .. import analyses
from ..analysis_http import respond
from ..deps import EngineDep
from ..schemas.bearing import BearingRequest, BearingResponse
from . import examples
from .curves import JSON_OPENAPI, JSON_RESPONSES

router = APIRouter(tags=["bearing"])


@router.post(
    "/bearing", response_model=BearingResponse, responses=JSON_RESPONSES, openapi_extra=JSON_OPENAPI
)
def bearing(
    body: Annotated[BearingRequest, Body(openapi_examples=examples.BEARING)],
    http: Request,
    engine: EngineDep,
) -> Response:
    """One bearing at one speed: equilibrium, Sommerfeld number, film thickness, friction, and
    the 8 linear coefficients (per bearing; axes x horizontal, y up)."""
    engine.limits.check_rpm(body.speed_rpm, ("body", "speed_rpm"))
    return respond(
        http,
        engine,
        "bearing",
        body,
        partial(analyses.run_bearing, body),
        cost=analyses.BEARING_COST,
        curve=False,
    )
