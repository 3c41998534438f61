"""``GET /v1/oils``, ``GET /v1/presets``, ``GET /v1/presets/{name}``: catalogues (light, cached
by nothing but cheap)."""

from __future__ import annotations

from fastapi import APIRouter

from .. import analyses
from ..errors import documented_error
from ..schemas.catalogue import OilsResponse, PresetResponse, PresetsResponse

router = APIRouter(tags=["catalogue"])


@router.get("/oils", response_model=OilsResponse)
def oils() -> OilsResponse:
    """ISO VG grades with their ASTM D341 viscosity–temperature law, and the paper's fluids
    as the paper prints them (labelled so)."""
    return analyses.oil_catalogue()


@router.get("/presets", response_model=PresetsResponse)
def presets() -> PresetsResponse:
    """The named machines (the paper as printed, the paper interpreted, textbook cases)."""
    return analyses.preset_list()


@router.get(
    "/presets/{name}",
    response_model=PresetResponse,
    responses={404: documented_error("No preset of that name; error type not_found")},
)
def preset(name: str) -> PresetResponse:
    """One preset: its system as a request-ready body, a default speed range, and what it
    assumes."""
    return analyses.preset_detail(name)
