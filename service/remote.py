"""The jobs of a running rjcalc server, for the command line: submit, status, cancel.

A thin :mod:`httpx` client of the public job routes (``POST /v1/{kind}``, ``GET`` and
``DELETE /v1/{kind}/{id}``), with the API key as ``X-API-Key``. An answer the server gives as an
error body (4xx: invalid request, unknown job, missing key) raises :class:`RemoteRefused` with
that body's ``detail``; no answer or a 5xx raises :class:`RemoteFailed`.
"""

from __future__ import annotations

from typing import Any

import httpx

#: Seconds to wait for one answer (a POST validates every point before it answers).
TIMEOUT_S = 60.0


class RemoteRefused(Exception):
    """The server refused the request (4xx): its error body's ``detail`` list."""

    def __init__(self, status: int, detail: list[dict[str, Any]]) -> None:
        super().__init__(detail)
        self.status = status
        self.detail = detail


class RemoteFailed(Exception):
    """No usable answer: the server is unreachable, or failed (5xx)."""


class JobClient:
    """The job routes of the server at ``server`` (e.g. ``http://127.0.0.1:8000``)."""

    def __init__(self, server: str, api_key: str | None) -> None:
        headers = {} if not api_key else {"X-API-Key": api_key}
        self._http = httpx.Client(base_url=server.rstrip("/"), headers=headers, timeout=TIMEOUT_S)

    def __enter__(self) -> JobClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self._http.close()

    def submit(self, kind: str, body: Any) -> dict[str, Any]:
        """Start a job (``POST /v1/{kind}``): the job, as the server answers it."""
        return self._call("POST", f"/v1/{kind}", json=body)

    def get(self, kind: str, job_id: str) -> dict[str, Any]:
        """The job's state (``GET /v1/{kind}/{id}``)."""
        return self._call("GET", f"/v1/{kind}/{job_id}")

    def cancel(self, kind: str, job_id: str) -> dict[str, Any]:
        """Cancel the job (``DELETE /v1/{kind}/{id}``)."""
        return self._call("DELETE", f"/v1/{kind}/{job_id}")

    def _call(self, method: str, path: str, json: Any = None) -> dict[str, Any]:
        try:
            answer = self._http.request(method, path, json=json)
        except httpx.HTTPError as exc:
            raise RemoteFailed(f"{method} {path}: no answer from the server ({exc})") from exc
        if answer.status_code >= 500:
            raise RemoteFailed(f"{method} {path}: the server answered {answer.status_code}")
        try:
            body: dict[str, Any] = answer.json()
        except ValueError as exc:
            raise RemoteFailed(f"{method} {path}: the answer is not JSON") from exc
        if answer.status_code >= 400:
            detail = body.get("detail")
            if not isinstance(detail, list):
                detail = [{"loc": [], "msg": str(detail), "type": "http_error"}]
            raise RemoteRefused(answer.status_code, detail)
        return body
