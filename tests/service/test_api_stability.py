"""``POST /v1/stability``: same numbers as the core, contract fields, physics sanity, CSV and
plots, limits and the budget, and the cache (hit/miss, ETag, 304)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fastapi.testclient import TestClient
from service_cases import HORIZONTAL_RIGID, number, parse_csv, strict_json, system

from rjcalc.linear import stability
from rjcalc.model import rad_s_to_rpm, rpm_to_rad_s
from rjcalc_service import analyses
from rjcalc_service.config import Settings
from rjcalc_service.main import create_app
from rjcalc_service.schemas.system import SystemIn

SPEED = {"start_rpm": 1000.0, "stop_rpm": 20000.0, "points": 120}
HORIZONTAL = {"system": HORIZONTAL_RIGID, "speed": SPEED}


def test_matches_core_and_contract(client: TestClient) -> None:
    response = client.post("/v1/stability", json=HORIZONTAL)
    assert response.status_code == 200
    body = strict_json(response.text)
    assert {"threshold_rpm", "whirl_ratio", "critical_speeds_rpm", "campbell"} <= body.keys()
    assert {"speed_rpm", "modes"} <= body["campbell"].keys()
    assert {"frequency_hz", "log_decrement", "direction"} == set(body["campbell"]["modes"][0])
    speeds = rpm_to_rad_s(np.linspace(1000.0, 20000.0, 120))
    core = stability.stability_map(SystemIn.model_validate(HORIZONTAL_RIGID).to_core(), speeds)
    assert body["threshold_rpm"] == pytest.approx(rad_s_to_rpm(core.threshold), rel=1e-14)
    assert body["whirl_ratio"] == core.whirl_ratio
    modes = body["campbell"]["modes"]
    assert len(modes) == core.frequencies.shape[1]
    for k, mode in enumerate(modes):
        assert len(mode["frequency_hz"]) == 120
        for got, want in zip(mode["frequency_hz"], core.frequencies[:, k], strict=True):
            # Hz = (rad/s) / 2 pi; null exactly where the core has no finite value
            assert (got is None) == (not math.isfinite(want))
            if got is not None:
                assert got == pytest.approx(want / (2 * math.pi), rel=1e-14)
    # e-folding time of the unstable equilibrium: 1 / growth rate beyond the threshold, null
    # where it is stable
    campbell = body["campbell"]
    for rate, time, stable in zip(
        campbell["growth_rate_per_s"], campbell["e_folding_time_s"], campbell["stable"], strict=True
    ):
        assert (time is None) == stable
        if time is not None:
            assert time == pytest.approx(1.0 / rate, rel=1e-15)


def test_light_load_whirl_ratio_is_one_half(client: TestClient) -> None:
    # docs/physics.md: a rigid rotor in short half-film bearings, lightly loaded, whirls at ~0.5x
    # at onset. At the onset found here (~11700 rpm) eps ~ 0.02, so 0.5 within a few percent.
    body = client.post("/v1/stability", json=HORIZONTAL).json()
    assert 1000.0 < body["threshold_rpm"] < 20000.0
    assert body["whirl_ratio"] == pytest.approx(0.5, rel=0.03)
    stable = body["campbell"]["stable"]
    speeds = body["campbell"]["speed_rpm"]
    # stable below the onset, unstable above it (the onset is a root, not a grid point)
    assert all(s for s, v in zip(stable, speeds, strict=True) if v < body["threshold_rpm"])
    assert not any(s for s, v in zip(stable, speeds, strict=True) if v > body["threshold_rpm"])


def test_vertical_rotor_is_unstable_from_the_start(client: TestClient) -> None:
    # docs/physics.md §3-4: an unloaded plain bearing has no direct stiffness at the centre, so the
    # centred position is unstable at every speed: the onset is the range start.
    # rigid rotor on rigid supports, vertical (elastic damped supports could stabilise it)
    vertical = system(HORIZONTAL_RIGID, orientation="vertical")
    body = client.post("/v1/stability", json={"system": vertical, "speed": SPEED}).json()
    assert body["threshold_rpm"] == pytest.approx(1000.0, rel=1e-9)
    assert not any(body["campbell"]["stable"])


def test_real_eigenvalues_are_null_and_flagged(client: TestClient) -> None:
    # at low speed the rigid rotor has an overdamped (real) mode: no frequency/log decrement
    body = strict_json(client.post("/v1/stability", json=HORIZONTAL).text)
    decrements = [v for m in body["campbell"]["modes"] for v in m["log_decrement"]]
    assert None in decrements
    assert any(w.startswith("non_finite") and "log_decrement" in w for w in body["warnings"])


def test_csv_parses_back_to_the_json(client: TestClient) -> None:
    body = client.post("/v1/stability", json=HORIZONTAL).json()
    response = client.post("/v1/stability", json=HORIZONTAL, headers={"accept": "text/csv"})
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/csv")
    header, rows = parse_csv(response.text)
    assert header == ["speed_rpm", "mode", "frequency_hz", "log_decrement", "direction", "stable"]
    modes = body["campbell"]["modes"]
    assert len(rows) == 120 * len(modes)
    for row in rows[::17]:
        k, i = int(row["mode"]), body["campbell"]["speed_rpm"].index(float(row["speed_rpm"]))
        assert number(row["frequency_hz"]) == modes[k]["frequency_hz"][i]  # repr round-trips
        assert number(row["log_decrement"]) == modes[k]["log_decrement"][i]
        assert row["stable"] == ("true" if body["campbell"]["stable"][i] else "false")


@pytest.mark.parametrize(
    ("accept", "magic"), [("image/png", b"\x89PNG\r\n\x1a\n"), ("image/svg+xml", b"<?xml")]
)
def test_plots(client: TestClient, accept: str, magic: bytes) -> None:
    response = client.post("/v1/stability", json=HORIZONTAL, headers={"accept": accept})
    assert response.status_code == 200
    assert response.headers["content-type"] == accept
    assert response.content.startswith(magic)
    assert len(response.content) > 20_000  # two panels, curves, legend: not an empty canvas
    if accept == "image/svg+xml":
        assert b"rpm" in response.content and b"Hz" in response.content


def test_speed_range_errors(client: TestClient) -> None:
    bad = {"start_rpm": 5000.0, "stop_rpm": 1000.0, "points": 10}
    response = client.post("/v1/stability", json={"system": HORIZONTAL_RIGID, "speed": bad})
    assert response.status_code == 422
    error = response.json()["detail"][0]
    assert error["loc"] == ["body", "speed"] and "stop_rpm" in error["msg"]
    one = {"start_rpm": 1000.0, "stop_rpm": 2000.0, "points": 1}
    response = client.post("/v1/stability", json={"system": HORIZONTAL_RIGID, "speed": one})
    assert response.json()["detail"][0]["loc"] == ["body", "speed", "points"]


def test_settings_limits_and_budget_refuse_before_work(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = []
    monkeypatch.setattr(analyses, "run_stability", lambda body: calls.append(body))
    app = create_app(Settings(warm_presets=False, max_points=50, work_budget=2.0, max_rpm=1e4))
    with TestClient(app) as client:
        many = {"system": HORIZONTAL_RIGID, "speed": {**SPEED, "points": 51}}
        response = client.post("/v1/stability", json=many)
        assert response.status_code == 422
        assert response.json()["detail"][0]["loc"] == ["body", "speed", "points"]
        fast = {"system": HORIZONTAL_RIGID, "speed": {**SPEED, "points": 10}}
        response = client.post("/v1/stability", json=fast)
        assert response.json()["detail"][0]["loc"] == ["body", "speed", "stop_rpm"]
        costly = {"system": HORIZONTAL_RIGID, "speed": {**SPEED, "stop_rpm": 9000, "points": 50}}
        response = client.post("/v1/stability", json=costly)  # 50 x 0.1 units > budget 2
        assert response.status_code == 422
        assert response.json()["detail"][0]["type"] == "budget_exceeded"
        assert "budget" in response.json()["detail"][0]["msg"]
    assert calls == []  # nothing was computed


def test_cache_hit_etag_and_304(client: TestClient) -> None:
    first = client.post("/v1/stability", json=HORIZONTAL)
    assert first.headers["x-cache"] == "miss"
    # same request spelled differently (key order, ints for floats): same entry
    reordered = {"speed": {"points": 120, "stop_rpm": 20000, "start_rpm": 1000}, **HORIZONTAL}
    reordered["speed"] = {"points": 120, "stop_rpm": 20000, "start_rpm": 1000}
    second = client.post("/v1/stability", json=reordered)
    assert second.headers["x-cache"] == "hit"
    assert second.headers["etag"] == first.headers["etag"]
    assert second.content == first.content
    not_modified = client.post(
        "/v1/stability", json=HORIZONTAL, headers={"if-none-match": first.headers["etag"]}
    )
    assert not_modified.status_code == 304
    assert not_modified.content == b""
    csv_answer = client.post("/v1/stability", json=HORIZONTAL, headers={"accept": "text/csv"})
    assert csv_answer.headers["etag"] != first.headers["etag"]  # another representation
    assert csv_answer.headers["x-cache"] == "hit"  # same computation
    other = client.post("/v1/stability", json={**HORIZONTAL, "speed": {**SPEED, "points": 121}})
    assert other.headers["x-cache"] == "miss"
    metrics = client.get("/metrics").text
    assert 'rjcalc_cache_lookups_total{result="hit"}' in metrics
    assert 'rjcalc_compute_seconds_count{analysis="stability"} 2.0' in metrics
