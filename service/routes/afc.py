"""``POST /v1/afc`` and ``POST /v1/zones`` (the zones are a view of the same cached AFC)."""

from __future__ import annotations

from functools import partial
from typing import Annotated

from fastapi import APIRouter, Body, Request, Response

from .. import analyses
from ..analysis_http import respond
from ..deps import EngineDep
from ..schemas.afc import AfcRequest, AfcResponse, ZonesResponse
from . import examples
from .curves import CURVE_OPENAPI, CURVE_RESPONSES, JSON_OPENAPI, JSON_RESPONSES

router = APIRouter(tags=["afc"])


@router.post(
    "/afc", response_model=AfcResponse, responses=CURVE_RESPONSES, openapi_extra=CURVE_OPENAPI
)
def afc(
    body: Annotated[AfcRequest, Body(openapi_examples=examples.AFC)],
    http: Request,
    engine: EngineDep,
) -> Response:
    """Amplitude–frequency characteristic: every branch found (synchronous, whirl) with its
    stability, the events (hopf, fold, neimark_sacker), the run-up and run-down response and
    the self-excited zones. ``method_used`` says which method answered."""
    engine.limits.check_speeds(body.speed)
    return respond(
        http, engine, "afc", body, partial(analyses.run_afc, body), cost=analyses.afc_cost(body)
    )


@router.post(
    "/zones", response_model=ZonesResponse, responses=JSON_RESPONSES, openapi_extra=JSON_OPENAPI
)
def zones(
    body: Annotated[AfcRequest, Body(openapi_examples=examples.AFC)],
    http: Request,
    engine: EngineDep,
) -> Response:
    """Self-excited zones ``[start_rpm, end_rpm]`` with whirl ratios and amplitudes, the onset
    on run-up and the extinction on run-down (from the same computation as ``/v1/afc``)."""
    engine.limits.check_speeds(body.speed)

    def compute() -> ZonesResponse:
        full, _ = engine.result("afc", body, partial(analyses.run_afc, body))
        return full.zones_view()

    cost = analyses.afc_cost(body)
    return respond(http, engine, "zones", body, compute, cost=cost, curve=False, local=True)
