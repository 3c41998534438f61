"""A Python client generated from ``openapi/openapi.json`` works against a live server.

This is what an engineer's script does: ``openapi-python-client generate`` on the checked-in
document (offline, into a temp dir, warnings treated as errors), then the generated functions and
models against the service over real HTTP on 127.0.0.1. The generated models must parse every
answer back to exactly the JSON the server sent, and the function names are the clean operation
ids (``afc``, ``preset``, ...).
"""

from __future__ import annotations

import importlib
import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import httpx
import pytest

ROOT = Path(__file__).resolve().parents[2]
OPENAPI = ROOT / "openapi" / "openapi.json"
GENERATOR = Path(sys.executable).with_name("openapi-python-client")
PACKAGE = "rjcalc_api_client"
# No post hooks: they only reformat the generated code (ruff), which the test does not need.
GENERATOR_CONFIG = f"package_name_override: {PACKAGE}\npost_hooks: []\n"
GENERATE_TIMEOUT_S = 120
BEARING_BODY: dict[str, Any] = {
    "system": {
        "orientation": "horizontal",
        "rotor": {"mass_kg": 10.0, "unbalance_m": 1.0e-5},
        "bearing": {"journal_diameter_m": 0.05, "length_m": 0.025, "radial_clearance_m": 5.0e-5},
        "oil": {"viscosity_pa_s": 0.02},
        "support": {"kind": "rigid"},
    },
    "speed_rpm": 3000.0,
}


@pytest.fixture(scope="module")
def generated(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ModuleType]:
    """The generated client package, imported from a temp dir (and unloaded afterwards)."""
    workdir = tmp_path_factory.mktemp("client")
    config = workdir / "config.yaml"
    config.write_text(GENERATOR_CONFIG)
    done = subprocess.run(
        [
            str(GENERATOR),
            "generate",
            "--path",
            str(OPENAPI),
            "--meta",
            "none",
            "--output-path",
            str(workdir / PACKAGE),
            "--config",
            str(config),
            "--fail-on-warning",
        ],
        capture_output=True,
        text=True,
        timeout=GENERATE_TIMEOUT_S,
    )
    assert done.returncode == 0, f"client generation failed:\n{done.stdout}\n{done.stderr}"
    sys.path.insert(0, str(workdir))
    try:
        yield importlib.import_module(PACKAGE)
    finally:
        sys.path.remove(str(workdir))
        for name in [m for m in sys.modules if m == PACKAGE or m.startswith(f"{PACKAGE}.")]:
            del sys.modules[name]


def operation(package: ModuleType, operation_id: str) -> ModuleType:
    """The generated module of one operation: ``<package>.api.<tag>.<operation_id>``."""
    document = json.loads(OPENAPI.read_text())
    for item in document["paths"].values():
        for op in item.values():
            if op["operationId"] == operation_id:
                tag = op["tags"][0].replace("-", "_").lower()
                return importlib.import_module(f"{package.__name__}.api.{tag}.{operation_id}")
    raise AssertionError(f"no operation {operation_id!r} in {OPENAPI}")


@pytest.fixture(scope="module")
def client(generated: ModuleType, live_server) -> Any:
    return generated.Client(base_url=live_server.url, raise_on_unexpected_status=True)


def test_operation_modules_are_named_by_clean_ids(generated: ModuleType) -> None:
    document = json.loads(OPENAPI.read_text())
    ids = {op["operationId"] for item in document["paths"].values() for op in item.values()}
    assert {"afc", "preset", "presets", "bearing", "livez", "readyz"} <= ids
    for operation_id in ids:
        assert hasattr(operation(generated, operation_id), "sync_detailed"), operation_id


def test_bearing_point_through_the_generated_client(generated, client, live_server) -> None:
    models = importlib.import_module(f"{PACKAGE}.models")
    body = models.BearingRequest.from_dict(BEARING_BODY)
    answer = operation(generated, "bearing").sync_detailed(client=client, body=body)
    assert answer.status_code == 200
    assert isinstance(answer.parsed, models.BearingResponse)
    # The typed model holds exactly what the server sent (nothing dropped or renamed).
    raw = httpx.post(f"{live_server.url}/v1/bearing", json=BEARING_BODY, timeout=30).json()
    assert answer.parsed.to_dict() == raw
    assert json.loads(answer.content) == raw
    assert 0.0 < answer.parsed.eccentricity_ratio < 1.0


def test_afc_of_a_preset_through_the_generated_client(generated, client, live_server) -> None:
    models = importlib.import_module(f"{PACKAGE}.models")
    shown = operation(generated, "preset").sync_detailed(name="paper-interpreted", client=client)
    assert shown.status_code == 200
    preset = shown.parsed
    assert isinstance(preset, models.PresetResponse) and preset.name == "paper-interpreted"
    # The preset's typed system and speed go straight into a typed AFC request.
    body = models.AfcRequest(system=preset.system, speed=preset.speed)
    answer = operation(generated, "afc").sync_detailed(client=client, body=body)
    assert answer.status_code == 200
    afc = answer.parsed
    assert isinstance(afc, models.AfcResponse)
    raw = httpx.post(f"{live_server.url}/v1/afc", json=body.to_dict(), timeout=60).json()
    assert afc.to_dict() == raw
    assert afc.method_used == "exact"  # auto picks the exact method for a vertical rotor
    synchronous = [branch for branch in afc.branches if branch.kind == "synchronous"]
    assert synchronous
    for branch in afc.branches:
        n = len(branch.speed_rpm)
        assert n > 0 and len(branch.rotor_amplitude_m) == n and len(branch.stable) == n


def test_invalid_request_is_a_parsed_422(generated, client) -> None:  # the common ErrorBody
    models = importlib.import_module(f"{PACKAGE}.models")
    bad = json.loads(json.dumps(BEARING_BODY))
    bad["system"]["rotor"]["mass_kg"] = -1.0
    # The generated models do not validate bounds: the server does, and says where.
    answer = operation(generated, "bearing").sync_detailed(
        client=client, body=models.BearingRequest.from_dict(bad)
    )
    assert answer.status_code == 422
    assert isinstance(answer.parsed, models.ErrorBody)
    locations = [list(error.loc) for error in answer.parsed.detail]
    assert ["body", "system", "rotor", "mass_kg"] in locations
