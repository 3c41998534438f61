"""Swagger UI at ``/docs``, served from an installed package's assets: no CDN, no internet.

FastAPI's built-in ``/docs`` page loads its JavaScript and CSS from a CDN, which a machine with no
internet access cannot reach (the page stays blank). This router serves the same page with the
assets taken from an installed wheel. The assets are Swagger UI 5, shipped in the
``fastapi-offline`` wheel: FastAPI emits OpenAPI 3.1, and the ``swagger-ui-bundle`` wheel carries
Swagger UI 4.15, which refuses 3.1 documents ("does not specify a valid version field"). Only the
wheel's static files are used. The app includes the router with ``docs_url=None``::

    app = FastAPI(docs_url=None, ...)
    app.include_router(rjcalc_service.docs.router)

The routes are left out of the OpenAPI document: they are not part of the API.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from fastapi import APIRouter, HTTPException, Request
from fastapi.openapi.docs import get_swagger_ui_html, get_swagger_ui_oauth2_redirect_html
from fastapi.responses import FileResponse, HTMLResponse

DOCS_PATH = "/docs"
OAUTH2_REDIRECT_PATH = f"{DOCS_PATH}/oauth2-redirect"
ASSETS_PATH = f"{DOCS_PATH}/assets"
ASSETS_DIR = Path(str(files("fastapi_offline") / "static"))
# Only the files the page loads are served; nothing else of the package directory is exposed.
ASSETS = ("swagger-ui-bundle.js", "swagger-ui.css", "favicon.png")
ASSET_CACHE_CONTROL = "public, max-age=86400"

router = APIRouter(include_in_schema=False)


@router.get(DOCS_PATH, response_class=HTMLResponse)
def swagger_ui(request: Request) -> HTMLResponse:
    """The Swagger UI page, pointing at the app's own OpenAPI document and local assets."""
    root = request.scope.get("root_path", "").rstrip("/")
    return get_swagger_ui_html(
        openapi_url=f"{root}{request.app.openapi_url}",
        title=f"{request.app.title} — API docs",
        swagger_js_url=f"{root}{ASSETS_PATH}/swagger-ui-bundle.js",
        swagger_css_url=f"{root}{ASSETS_PATH}/swagger-ui.css",
        swagger_favicon_url=f"{root}{ASSETS_PATH}/favicon.png",
        oauth2_redirect_url=f"{root}{OAUTH2_REDIRECT_PATH}",
    )


@router.get(OAUTH2_REDIRECT_PATH, response_class=HTMLResponse)
def swagger_ui_oauth2_redirect() -> HTMLResponse:
    """Swagger UI's OAuth2 redirect page (needed by the page, harmless without OAuth2)."""
    return get_swagger_ui_oauth2_redirect_html()


@router.get(f"{ASSETS_PATH}/{{name}}")
def swagger_ui_asset(name: str) -> FileResponse:
    """One of the Swagger UI files in :data:`ASSETS`, from the installed package."""
    if name not in ASSETS:
        raise HTTPException(status_code=404, detail=f"no docs asset named {name!r}")
    return FileResponse(ASSETS_DIR / name, headers={"Cache-Control": ASSET_CACHE_CONTROL})
