"""``POST /v1/stability``."""

from __future__ import annotations

from functools import partial

from fastapi import APIRouter, Request, Response

from .. import analyses
from ..analysis_http import respond
from ..deps import EngineDep
from ..errors import DEADLINE_RESPONSES
from ..schemas.stability import StabilityRequest, StabilityResponse
from .curves import CURVE_RESPONSES

router = APIRouter(tags=["stability"])


@router.post(
    "/stability", response_model=StabilityResponse, responses=DEADLINE_RESPONSES | CURVE_RESPONSES
)
def stability(body: StabilityRequest, http: Request, engine: EngineDep) -> Response:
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
