"""One access line per request, the service's JSON one, however the server is started.

Each launcher (``rjcalc serve``, ``make serve``, the container's ``CMD``) is run as a real server
process from its own command line (the Makefile's recipe and the Dockerfile's ``CMD`` are read
from those files, with a free port), is sent one request, and is stopped; its whole output
(stdout and stderr) must name that request exactly once, in the JSON line of ``service.access``.
uvicorn's plain access line would be a second one.
"""

from __future__ import annotations

import json
import os
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

ROOT = Path(__file__).resolve().parents[2]
STARTUP_S = 30.0
PATH = "/v1/oils"
REQUEST_ID = "access-log-count-1"
UVICORN = [sys.executable, "-m", "uvicorn"]


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _make_serve(port: int) -> list[str]:
    """The ``make serve`` recipe's command line, with this venv's uvicorn."""
    recipe = re.search(r"^serve:.*\n\t(.+)$", (ROOT / "Makefile").read_text(), re.MULTILINE)
    assert recipe, "no serve recipe in the Makefile"
    words = recipe.group(1).replace("$(HOST)", "127.0.0.1").replace("$(PORT)", str(port)).split()
    assert words[0] == "$(BIN)/uvicorn", words
    return UVICORN + words[1:]


def _container_cmd(port: int) -> list[str]:
    """The Dockerfile's ``CMD`` (exec form), on 127.0.0.1 and ``port``."""
    cmd = next(
        line for line in (ROOT / "Dockerfile").read_text().splitlines() if line[:4] == "CMD "
    )
    words = json.loads(cmd[4:])
    assert words[0] == "uvicorn", words
    words = [{"0.0.0.0": "127.0.0.1", "8000": str(port)}.get(word, word) for word in words]
    return UVICORN + words[1:]


def _cli_serve(port: int) -> list[str]:
    rjcalc = Path(sys.executable).with_name("rjcalc")  # the console script of pyproject
    return [str(rjcalc), "serve", "--host", "127.0.0.1", "--port", str(port)]


LAUNCHERS = {"rjcalc serve": _cli_serve, "make serve": _make_serve, "container": _container_cmd}


def _output_of_one_request(command: list[str], port: int, tmp_path: Path) -> list[str]:
    """Start the server, wait until it answers, send one request, stop it: its output lines."""
    log = tmp_path / "server.log"
    env = os.environ | {"RJCALC_WARM_PRESETS": "false", "RJCALC_WORKERS": "1"}
    with log.open("w") as out:
        server = subprocess.Popen(command, cwd=tmp_path, env=env, stdout=out, stderr=out)
    try:
        deadline = time.monotonic() + STARTUP_S
        while True:
            assert server.poll() is None, f"the server exited:\n{log.read_text()}"
            try:
                httpx.get(f"http://127.0.0.1:{port}/livez", timeout=2)
                break
            except httpx.TransportError:
                assert time.monotonic() < deadline, f"no answer in time:\n{log.read_text()}"
                time.sleep(0.1)
        answer = httpx.get(f"http://127.0.0.1:{port}{PATH}", headers={"X-Request-ID": REQUEST_ID})
        assert answer.status_code == 200
    finally:
        server.terminate()
        server.wait(timeout=15)
    return log.read_text().splitlines()


@pytest.mark.parametrize("launcher", LAUNCHERS, ids=list(LAUNCHERS))
def test_each_request_is_logged_once_as_json(launcher: str, tmp_path: Path) -> None:
    port = _free_port()
    lines = _output_of_one_request(LAUNCHERS[launcher](port), port, tmp_path)
    about_it = [line for line in lines if PATH in line]
    assert len(about_it) == 1, "\n".join(lines)
    record = json.loads(about_it[0])
    assert record["logger"] == "service.access"
    assert record["request_id"] == REQUEST_ID and record["status"] == 200
