"""Dependencies of the routes, as ``Annotated`` aliases (STYLE §2 A.2)."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from .config import Settings
from .engine import Engine


def get_engine(request: Request) -> Engine:
    """The app's :class:`~rjcalc_service.engine.Engine` (limits, cache, metrics, readiness)."""
    engine: Engine = request.app.state.engine  # Starlette types the app's state as Any
    return engine


def get_app_settings(request: Request) -> Settings:
    """The settings this app was built with."""
    return get_engine(request).settings


EngineDep = Annotated[Engine, Depends(get_engine)]
SettingsDep = Annotated[Settings, Depends(get_app_settings)]
