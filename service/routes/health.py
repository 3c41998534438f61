"""Liveness, readiness and metrics: ``async def`` on purpose, so they run on the event loop and
answer while every threadpool thread is busy with heavy computations."""

from __future__ import annotations

from fastapi import APIRouter, Response
from fastapi.responses import JSONResponse

from ..deps import EngineDep
from ..metrics import CONTENT_TYPE
from ..schemas.health import Health

router = APIRouter(tags=["health"])


@router.get("/livez", response_model=Health)
async def livez() -> Health:
    """The process is up and its event loop answers."""
    return Health(status="ok")


@router.get(
    "/readyz",
    response_model=Health,
    responses={503: {"model": Health, "description": "Presets are still warming up"}},
)
async def readyz(engine: EngineDep) -> Response:
    """Ready once the presets' results are warm in the cache."""
    ready = engine.ready.is_set()
    body = Health(
        status="ready" if ready else "warming",
        failures=list(engine.warm_failures),
        warmup=engine.warmup_status,
    )
    return JSONResponse(body.model_dump(mode="json"), status_code=200 if ready else 503)


@router.get(
    "/metrics",
    response_class=Response,
    responses={200: {"content": {CONTENT_TYPE: {}}, "description": "Prometheus text format"}},
)
async def metrics(engine: EngineDep) -> Response:
    """Prometheus metrics: requests, latency, cache, compute time."""
    return Response(engine.metrics.render(), media_type=CONTENT_TYPE)
