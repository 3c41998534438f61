"""Fixtures of the service tests: an app with warm-up off (fast, deterministic) and its client
(request bodies live in service_cases.py)."""

from __future__ import annotations

import sys
from collections.abc import Iterator

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from rjcalc_service.config import Settings
from rjcalc_service.main import create_app


@pytest.fixture
def settings() -> Settings:
    return Settings(warm_presets=False)


@pytest.fixture
def app(settings: Settings) -> FastAPI:
    return create_app(settings)


@pytest.fixture
def client(app: FastAPI) -> Iterator[TestClient]:
    with TestClient(app) as test_client:
        assert app.state.engine.ready.wait(5.0)
        yield test_client


@pytest.fixture(autouse=True, scope="session")
def _service_folder_is_never_imported_as_service() -> Iterator[None]:
    """The folder ``service/`` is the package ``rjcalc_service``: importing it as ``service``
    too (``from service...``, with the repository root on ``sys.path``) would make a second
    copy of every module, with its own settings, caches and exception classes."""
    yield
    assert "service" not in sys.modules, "something imported the folder as `service`"
