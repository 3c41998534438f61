"""``POST /v1/transient``."""

from __future__ import annotations

from functools import partial
from typing import Annotated

from fastapi import APIRouter, Body, Request, Response

from .. import analyses
from ..analysis_http import respond
from ..deps import EngineDep
from ..errors import LimitExceeded
from ..schemas.transient import TransientRequest, TransientResponse
from . import examples
from .curves import CURVE_OPENAPI, CURVE_RESPONSES

router = APIRouter(tags=["transient"])


@router.post(
    "/transient",
    response_model=TransientResponse,
    responses=CURVE_RESPONSES,
    openapi_extra=CURVE_OPENAPI,
)
def transient(
    body: Annotated[TransientRequest, Body(openapi_examples=examples.TRANSIENT)],
    http: Request,
    engine: EngineDep,
) -> Response:
    """Time integration of the full nonlinear equations at one speed (orbit, spectrum,
    classification) or a quasi-static run-up/run-down through a speed range."""
    if body.speed is not None:
        engine.limits.check_speeds(body.speed)
    else:
        assert body.speed_rpm is not None
        engine.limits.check_rpm(body.speed_rpm, ("body", "speed_rpm"))
    limit = engine.settings.max_transient_revolutions
    if body.revolutions > limit:
        raise LimitExceeded(
            ("body", "revolutions"),
            f"revolutions ({body.revolutions}) exceeds this service's limit of {limit}",
        )
    return respond(
        http,
        engine,
        "transient",
        body,
        partial(analyses.run_transient, body),
        cost=analyses.transient_cost(body),
    )
