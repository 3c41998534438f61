"""The ``rjcalc`` console script, run in a subprocess as a user runs it.

The reference for every analysis is the HTTP API itself (``TestClient`` on ``create_app()``):
the CLI promises the API's numbers for the same request body, without a server. The physics
behind those numbers is tested against closed forms and published values in ``tests/core``
and the routes' tests; here we test that the CLI is the same service, and its exit codes.
"""

from __future__ import annotations

import csv
import io
import json
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient
from service_cases import VERTICAL_SYSTEM

from rjcalc_service.config import Settings
from rjcalc_service.main import create_app

RJCALC = Path(sys.executable).with_name("rjcalc")  # the console script declared in pyproject
CLI_TIMEOUT_S = 120
SERVE_STARTUP_S = 30.0
HORIZONTAL_SYSTEM: dict[str, Any] = {
    "orientation": "horizontal",
    "rotor": {"mass_kg": 10.0, "unbalance_m": 1.0e-5},
    "bearing": {"journal_diameter_m": 0.05, "length_m": 0.025, "radial_clearance_m": 5.0e-5},
    "oil": {"viscosity_pa_s": 0.02},
    "support": {"kind": "rigid"},
}
BEARING_BODY = {"system": HORIZONTAL_SYSTEM, "speed_rpm": 3000.0}
STABILITY_BODY = {
    "system": HORIZONTAL_SYSTEM,
    "speed": {"start_rpm": 500.0, "stop_rpm": 20000.0, "points": 40},
}


@dataclass(frozen=True)
class Run:
    returncode: int
    raw_stdout: bytes  # exact bytes (CSV has \r\n line ends)
    stdout: str
    stderr: str


AFC_BODY = {
    "system": VERTICAL_SYSTEM,
    "speed": {"start_rpm": 500.0, "stop_rpm": 12000.0, "points": 60},
    "method": "paper",
}


def run_cli(*args: str, stdin: str | None = None) -> Run:
    assert RJCALC.exists(), f"{RJCALC} missing: `pip install -e .` installs the console script"
    done = subprocess.run(
        [str(RJCALC), *args],
        input=None if stdin is None else stdin.encode(),
        capture_output=True,
        timeout=CLI_TIMEOUT_S,
    )
    out = done.stdout.decode()
    return Run(done.returncode, done.stdout, out, done.stderr.decode())


def write_json(path: Path, body: Any) -> str:
    path.write_text(json.dumps(body))
    return str(path)


@pytest.fixture(scope="module")
def api() -> TestClient:
    # No preset warm-up: it would only compete for the CPU with the CLI runs under test.
    with TestClient(create_app(Settings(warm_presets=False))) as client:
        yield client


def test_bearing_gives_the_api_answer(tmp_path: Path, api: TestClient) -> None:
    done = run_cli("bearing", write_json(tmp_path / "spec.json", BEARING_BODY))
    assert done.returncode == 0, done.stderr
    expected = api.post("/v1/bearing", json=BEARING_BODY).json()
    assert json.loads(done.stdout) == expected  # same code path, same floats: exact


def test_afc_gives_the_api_answer(tmp_path: Path, api: TestClient) -> None:
    done = run_cli("afc", write_json(tmp_path / "spec.json", AFC_BODY))
    assert done.returncode == 0, done.stderr
    expected = api.post("/v1/afc", json=AFC_BODY)
    assert expected.status_code == 200
    result = json.loads(done.stdout)
    assert result == expected.json()
    assert result["method_used"] == "paper"


def test_presets_are_the_api_catalogue(api: TestClient) -> None:
    done = run_cli("presets")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == api.get("/v1/presets").json()


def test_afc_of_a_preset_gives_the_api_answer(tmp_path: Path, api: TestClient) -> None:
    shown = run_cli("presets", "paper-interpreted")
    assert shown.returncode == 0, shown.stderr
    preset = json.loads(shown.stdout)
    assert preset == api.get("/v1/presets/paper-interpreted").json()
    body = {"system": preset["system"], "speed": preset["speed"], "method": "auto"}
    done = run_cli("afc", write_json(tmp_path / "afc.json", body))
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == api.post("/v1/afc", json=body).json()


def test_unknown_preset_exits_2_with_the_404_body(api: TestClient) -> None:
    done = run_cli("presets", "no-such-machine")
    assert done.returncode == 2
    answer = api.get("/v1/presets/no-such-machine")
    assert answer.status_code == 404
    assert json.loads(done.stderr)["detail"] == answer.json()["detail"]


def test_transient_gives_the_api_answer(tmp_path: Path, api: TestClient) -> None:
    # A short run (40 revolutions) at one speed: the CLI must match the API exactly.
    body = {
        "system": HORIZONTAL_SYSTEM,
        "speed_rpm": 3000.0,
        "revolutions": 40,
        "steady_revolutions": 10,
    }
    done = run_cli("transient", write_json(tmp_path / "spec.json", body))
    assert done.returncode == 0, done.stderr
    expected = api.post("/v1/transient", json=body)
    assert expected.status_code == 200
    result = json.loads(done.stdout)
    assert result == expected.json()
    assert result["regime"] in {"synchronous", "self_excited", "near_contact"}


def test_stability_csv_is_the_api_csv(tmp_path: Path, api: TestClient) -> None:
    spec = write_json(tmp_path / "spec.json", STABILITY_BODY)
    done = run_cli("stability", spec, "--format", "csv")
    assert done.returncode == 0, done.stderr
    expected = api.post("/v1/stability", json=STABILITY_BODY, headers={"Accept": "text/csv"})
    assert done.raw_stdout == expected.content
    rows = list(csv.DictReader(io.StringIO(done.stdout)))
    assert rows and "speed_rpm" in rows[0]


def test_output_file_and_stdin(tmp_path: Path, api: TestClient) -> None:
    out = tmp_path / "out.json"
    done = run_cli("stability", "-", "-o", str(out), stdin=json.dumps(STABILITY_BODY))
    assert done.returncode == 0, done.stderr
    assert done.stdout == ""
    assert f"wrote {out}" in done.stderr
    assert json.loads(out.read_text()) == api.post("/v1/stability", json=STABILITY_BODY).json()


def test_progress_bar_goes_to_stderr_only(tmp_path: Path) -> None:
    spec = write_json(tmp_path / "spec.json", STABILITY_BODY)
    done = run_cli("stability", spec, "--progress")
    assert done.returncode == 0, done.stderr
    assert "rjcalc stability" in done.stderr and "40/40" in done.stderr
    json.loads(done.stdout)  # stdout stays pure JSON


def test_invalid_input_exits_2_with_the_422_body(tmp_path: Path, api: TestClient) -> None:
    bad = json.loads(json.dumps(BEARING_BODY))
    bad["system"]["bearing"]["radial_clearance_m"] = 0.03  # larger than the 25 mm radius
    done = run_cli("bearing", write_json(tmp_path / "bad.json", bad))
    assert done.returncode == 2
    assert done.stdout == ""
    detail = json.loads(done.stderr)["detail"]
    answer = api.post("/v1/bearing", json=bad)
    assert answer.status_code == 422
    assert detail == answer.json()["detail"]
    assert "radial_clearance_m" in detail[0]["msg"]


def test_missing_field_names_the_field(tmp_path: Path) -> None:
    bad = {"system": HORIZONTAL_SYSTEM}
    done = run_cli("bearing", write_json(tmp_path / "bad.json", bad))
    assert done.returncode == 2
    detail = json.loads(done.stderr)["detail"]
    assert detail == [{"loc": ["body", "speed_rpm"], "msg": "Field required", "type": "missing"}]


def test_valid_input_that_cannot_be_computed_exits_3(api: TestClient) -> None:
    # 1 MN on a 50 mm bearing at 10 rpm: the film cannot carry it (eccentricity beyond 0.98).
    body = {**BEARING_BODY, "speed_rpm": 10.0, "load_n": 1.0e6}
    done = run_cli("bearing", "-", stdin=json.dumps(body))
    assert done.returncode == 3
    detail = json.loads(done.stderr)["detail"]
    answer = api.post("/v1/bearing", json=body)
    assert answer.status_code == 422
    assert detail == answer.json()["detail"]
    assert detail[0]["type"] == "contact_error"


@pytest.mark.parametrize(
    ("args", "stdin", "kind"),
    [
        (("bearing", "-"), "{not json", "json_invalid"),
        (("bearing", "/nonexistent/spec.json"), None, "file"),
        (("bearing", "-", "--format", "csv"), json.dumps(BEARING_BODY), "format"),
    ],
)
def test_unusable_input_exits_2(args: tuple[str, ...], stdin: str | None, kind: str) -> None:
    done = run_cli(*args, stdin=stdin)
    assert done.returncode == 2
    assert json.loads(done.stderr)["detail"][0]["type"] == kind


def test_unknown_command_is_a_usage_error() -> None:
    done = run_cli("frobnicate")
    assert done.returncode == 2  # argparse's usage error
    assert "invalid choice" in done.stderr


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def test_serve_answers_livez_on_the_given_port() -> None:
    port = _free_port()
    server = subprocess.Popen(
        [str(RJCALC), "serve", "--host", "127.0.0.1", "--port", str(port)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + SERVE_STARTUP_S
        while True:
            assert server.poll() is None, f"rjcalc serve exited: {server.stderr.read()}"
            try:
                answer = httpx.get(f"http://127.0.0.1:{port}/livez", timeout=2)
                break
            except httpx.TransportError:
                assert time.monotonic() < deadline, "rjcalc serve did not start in time"
                time.sleep(0.1)
        assert answer.status_code == 200
    finally:
        server.terminate()
        server.wait(timeout=15)
