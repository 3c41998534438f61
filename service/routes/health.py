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
    responses={
        503: {
            "model": Health,
            "description": "Presets are still warming up, or a dependency (Redis) is down",
        }
    },
)
async def readyz(engine: EngineDep) -> Response:
    """Ready once the presets' results are warm in the cache and every dependency answers
    (``dependencies`` names each and its state; none is called: the state is the last known)."""
    dependencies = {name: "up" if up() else "down" for name, up in engine.dependencies.items()}
    warm = engine.ready.is_set()
    status = (
        "warming" if not warm else "unavailable" if "down" in dependencies.values() else "ready"
    )
    body = Health(
        status=status,  # type: ignore[arg-type]  # one of the literals above
        failures=list(engine.warm_failures),
        dependencies=dependencies,  # type: ignore[arg-type]
        warmup=engine.warmup_status,
    )
    return JSONResponse(body.model_dump(mode="json"), status_code=200 if status == "ready" else 503)


@router.get(
    "/metrics",
    response_class=Response,
    responses={200: {"content": {CONTENT_TYPE: {}}, "description": "Prometheus text format"}},
)
async def metrics(engine: EngineDep) -> Response:
    """Prometheus metrics: requests, latency, cache, compute time."""
    return Response(engine.metrics.render(), media_type=CONTENT_TYPE)
