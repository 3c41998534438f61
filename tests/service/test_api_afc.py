"""``POST /v1/afc`` and ``/v1/zones``: same numbers as the core per method, the contract's field
names, CSV parse-back, plots, and zones served from the same cached computation."""

from __future__ import annotations

import numpy as np
import pytest
from fastapi.testclient import TestClient
from service_cases import HORIZONTAL_RIGID, VERTICAL_SYSTEM, number, parse_csv, strict_json

from rjcalc.characteristic import circular, loaded, paper
from rjcalc.hbm import balance
from rjcalc.model import rpm_to_rad_s
from rjcalc_service import analyses
from rjcalc_service.schemas.afc import AfcRequest
from rjcalc_service.schemas.system import SystemIn

SPEED = {"start_rpm": 500.0, "stop_rpm": 20000.0, "points": 60}
BRANCH_FIELDS = {
    "kind",
    "speed_rpm",
    "rotor_amplitude_m",
    "journal_amplitude_m",
    "support_amplitude_m",
    "eccentricity_ratio",
    "whirl_ratio",
    "stable",
    "growth_rate_per_s",
    "e_folding_time_s",
}
RUN_FIELDS = {"speed_rpm", "rotor_amplitude_m", "support_amplitude_m", "whirl_ratio", "regime"}
ZONE_FIELDS = {
    "start_rpm",
    "end_rpm",
    "whirl_ratio_min",
    "whirl_ratio_max",
    "max_rotor_amplitude_m",
    "onset_rpm",
    "extinction_rpm",
}


def _speeds() -> np.ndarray:
    return np.asarray(rpm_to_rad_s(np.linspace(500.0, 20000.0, 60)))


def _check_contract(body: dict) -> None:
    assert {"method_used", "branches", "events", "run_up", "run_down"} <= body.keys()
    for branch in body["branches"]:
        assert set(branch) == BRANCH_FIELDS
        lengths = {len(branch[k]) for k in BRANCH_FIELDS - {"kind"}}
        assert len(lengths) == 1  # columnar arrays of equal length
    for run in (body["run_up"], body["run_down"]):
        if run is not None:
            assert set(run) == RUN_FIELDS
            assert set(run["regime"]) <= {"synchronous", "self_excited", "near_contact"}
    for zone in body["zones"]:
        assert set(zone) == ZONE_FIELDS
    for event in body["events"]:
        assert {"kind", "speed_rpm"} <= set(event)


def _assert_branch_equal(got: dict, want: object) -> None:
    # the service only converts units: rad/s -> rpm is the one rounding step (1e-15 relative)
    assert got["kind"] == want.kind
    assert got["speed_rpm"] == pytest.approx(list(want.speeds * 60 / (2 * np.pi)), rel=1e-14)
    for name in ("rotor_amplitude", "journal_amplitude", "support_amplitude"):
        assert got[f"{name}_m"] == list(np.asarray(getattr(want, name), float))
    assert got["eccentricity_ratio"] == list(np.asarray(want.eccentricity_ratio, float))
    assert got["stable"] == [bool(s) for s in want.stable]
    # growth rates: the core's, null where it has none; the e-folding time is their inverse
    # where positive, null elsewhere (and an unstable point is one with a positive rate)
    rates = np.asarray(want.growth_rate, float)
    assert got["growth_rate_per_s"] == [float(r) if np.isfinite(r) else None for r in rates]
    for rate, time, stable in zip(rates, got["e_folding_time_s"], want.stable, strict=True):
        if np.isfinite(rate) and rate > 0.0:
            assert time == pytest.approx(1.0 / rate, rel=1e-15)
        else:
            assert time is None
        if np.isfinite(rate) and not stable:
            assert rate > 0.0


def test_paper_method_matches_core(client: TestClient) -> None:
    request = {"system": VERTICAL_SYSTEM, "speed": SPEED, "method": "paper"}
    response = client.post("/v1/afc", json=request)
    assert response.status_code == 200
    body = strict_json(response.text)
    _check_contract(body)
    assert body["method_used"] == "paper"
    core = paper.paper_afc(SystemIn.model_validate(VERTICAL_SYSTEM).to_core(), _speeds())
    assert len(body["branches"]) == len(core.branches)
    for got, want in zip(body["branches"], core.branches, strict=True):
        _assert_branch_equal(got, want)
    assert [e["kind"] for e in body["events"]] == [k for k, _ in core.events]
    # onset: where the estimator's run-up enters a self-excited zone (the one zone builder)
    result = paper.paper_method(SystemIn.model_validate(VERTICAL_SYSTEM).to_core(), _speeds())
    assert body["onset_rpm"] == pytest.approx(result.onset * 60 / (2 * np.pi), rel=1e-14)
    assert body["run_up"]["regime"] == list(result.run_up.regime)
    assert any("fast estimator" in note for note in body["notes"])
    # physics sanity: the synchronous whirl ratio is 1 and amplitudes are radii (>= 0)
    synchronous = body["branches"][0]
    assert synchronous["kind"] == "synchronous"
    assert set(synchronous["whirl_ratio"]) == {1.0}
    assert min(synchronous["rotor_amplitude_m"]) >= 0.0


def test_auto_is_exact_for_vertical_and_matches_core(client: TestClient) -> None:
    body = strict_json(
        client.post("/v1/afc", json={"system": VERTICAL_SYSTEM, "speed": SPEED}).text
    )
    _check_contract(body)
    assert body["method_used"] == "exact"
    core = circular.vertical_afc(SystemIn.model_validate(VERTICAL_SYSTEM).to_core(), _speeds())
    assert len(body["branches"]) == len(core.branches)
    for got, want in zip(body["branches"], core.branches, strict=True):
        _assert_branch_equal(got, want)
    for name in ("run_up", "run_down"):
        run, want = body[name], getattr(core, name)
        assert run["regime"] == [str(r) for r in want.regime]
        assert run["rotor_amplitude_m"] == list(want.rotor_amplitude)
    assert [z["start_rpm"] for z in body["zones"]] == pytest.approx(
        [z.start * 60 / (2 * np.pi) for z in core.zones], rel=1e-14
    )
    for got, want in zip(body["zones"], core.zones, strict=True):  # per-zone hysteresis
        for key, value in (("onset_rpm", want.onset), ("extinction_rpm", want.extinction)):
            expected = None if value is None else pytest.approx(value * 60 / (2 * np.pi))
            assert got[key] == expected
    # physics sanity: the free whirl of a vertical rotor in short half-film bearings turns at
    # just under half the spin (docs/physics.md §3-4: whirl ratio -> 0.5 at light load)
    for branch in body["branches"]:
        if branch["kind"] == "whirl":
            assert all(0.3 < w <= 0.5 + 1e-9 for w in branch["whirl_ratio"] if w is not None)
    # a self-excited regime on run-up lies inside a reported zone
    for v, r in zip(body["run_up"]["speed_rpm"], body["run_up"]["regime"], strict=True):
        if r == "self_excited":
            assert any(z["start_rpm"] - 1e-6 <= v <= z["end_rpm"] + 1e-6 for z in body["zones"])


def test_auto_is_hbm_for_horizontal_and_matches_core(client: TestClient) -> None:
    request = {"system": HORIZONTAL_RIGID, "speed": SPEED}
    body = strict_json(client.post("/v1/afc", json=request).text)
    _check_contract(body)
    assert body["method_used"] == "hbm"
    options = AfcRequest.model_validate(request).hbm
    core = loaded.loaded_afc(
        SystemIn.model_validate(HORIZONTAL_RIGID).to_core(),
        _speeds(),
        whirl_samples=options.whirl_samples,
        revolutions=options.whirl_revolutions,
    )
    for got, want in zip(body["branches"], core.branches, strict=True):
        _assert_branch_equal(got, want)
    assert [e["speed_rpm"] for e in body["events"]] == pytest.approx(
        [e.speed * 60 / (2 * np.pi) for e in core.events], rel=1e-14
    )
    # beyond the onset the run-up shows the whirl (self-excited, or near contact where its
    # eccentricity passes 0.9), inside a zone; below it the synchronous orbit
    assert body["onset_rpm"] == pytest.approx(core.onset * 60 / (2 * np.pi), rel=1e-14)
    up = body["run_up"]
    assert "self_excited" in up["regime"]
    for v, r in zip(up["speed_rpm"], up["regime"], strict=True):
        if r != "synchronous":
            assert any(z["start_rpm"] - 1e-6 <= v <= z["end_rpm"] + 1e-6 for z in body["zones"])
        else:
            assert v < body["onset_rpm"]


def afc_computations(client: TestClient) -> float:
    """AFC computations so far (the compute-time histogram's count; they run in workers)."""
    for line in client.get("/metrics").text.splitlines():
        if line.startswith('rjcalc_compute_seconds_count{analysis="afc"}'):
            return float(line.split()[-1])
    return 0.0


def test_zones_are_a_view_of_the_cached_afc(client: TestClient) -> None:
    request = {"system": VERTICAL_SYSTEM, "speed": SPEED, "method": "paper"}
    afc = client.post("/v1/afc", json=request).json()
    zones = client.post("/v1/zones", json=request)
    assert zones.status_code == 200
    assert zones.headers["x-cache"] == "miss"  # the zones entry is new ...
    assert afc_computations(client) == 1  # ... but the AFC was not recomputed
    body = zones.json()
    assert body["zones"] == afc["zones"] and body["onset_rpm"] == afc["onset_rpm"]
    assert {"zones", "onset_rpm", "extinction_rpm"} <= body.keys()
    assert client.post("/v1/zones", json=request).headers["x-cache"] == "hit"


def test_csv_parses_back(client: TestClient) -> None:
    request = {"system": VERTICAL_SYSTEM, "speed": SPEED, "method": "paper"}
    body = client.post("/v1/afc", json=request).json()
    header, rows = parse_csv(
        client.post("/v1/afc", json=request, headers={"accept": "text/csv"}).text
    )
    assert {"curve", "kind", "speed_rpm", "rotor_amplitude_m", "stable", "regime"} <= set(header)
    branch_rows = [r for r in rows if r["curve"] == "branch"]
    assert len(branch_rows) == sum(len(b["speed_rpm"]) for b in body["branches"])
    first = body["branches"][0]
    for k, row in enumerate(r for r in branch_rows if r["index"] == "0"):
        assert number(row["speed_rpm"]) == first["speed_rpm"][k]
        assert number(row["rotor_amplitude_m"]) == first["rotor_amplitude_m"][k]
        assert row["stable"] == ("true" if first["stable"][k] else "false")
    # the events and the zones are in the table too (they were not: issue "client experience")
    assert body["events"] and body["zones"]  # the paper's vertical rotor whirls
    events = [(r["kind"], number(r["speed_rpm"])) for r in rows if r["curve"] == "event"]
    assert events == [(e["kind"], e["speed_rpm"]) for e in body["events"]]
    zones = [r for r in rows if r["curve"] == "zone"]
    for i, zone in enumerate(body["zones"]):
        mine = {r["kind"]: r for r in zones if r["index"] == str(i)}
        for kind in ("start", "end", "onset", "extinction"):
            speed = zone[f"{kind}_rpm"]
            assert (number(mine[kind]["speed_rpm"]) if kind in mine else None) == speed
        row = mine["start"]
        assert number(row["rotor_amplitude_m"]) == zone["max_rotor_amplitude_m"]
        assert number(row["whirl_ratio_min"]) == zone["whirl_ratio_min"]
        assert number(row["whirl_ratio_max"]) == zone["whirl_ratio_max"]


@pytest.mark.parametrize("accept", ["image/png", "image/svg+xml"])
def test_plots(client: TestClient, accept: str) -> None:
    request = {"system": VERTICAL_SYSTEM, "speed": SPEED, "method": "paper"}
    response = client.post("/v1/afc", json=request, headers={"accept": accept})
    assert response.status_code == 200
    assert response.headers["content-type"] == accept
    assert len(response.content) > 20_000
    if accept == "image/svg+xml":
        assert "µm".encode() in response.content and b"rpm" in response.content


def test_method_enum_and_budget(client: TestClient) -> None:
    bad = client.post("/v1/afc", json={"system": VERTICAL_SYSTEM, "speed": SPEED, "method": "x"})
    assert bad.status_code == 422
    assert bad.json()["detail"][0]["loc"] == ["body", "method"]
    # harmonic balance over 2000 speeds: 16000 units, inside the default budget of 60000;
    # a transient sweep of 2000 speeds x 100 revolutions x 2 sweeps is far beyond it
    costly = {
        "system": HORIZONTAL_RIGID,
        "speed": {**SPEED, "points": 2000},
        "method": "transient",
    }
    response = client.post("/v1/afc", json=costly)
    assert response.status_code == 422
    assert response.json()["detail"][0]["type"] == "budget_exceeded"


def test_hbm_fixed_truncation_matches_core(client: TestClient) -> None:
    request = {"system": HORIZONTAL_RIGID, "speed": {**SPEED, "points": 20}, "method": "hbm",
               "hbm": {"harmonics": 2, "whirl_samples": 0}}  # fmt: skip
    body = client.post("/v1/afc", json=request).json()
    speeds = np.asarray(rpm_to_rad_s(np.linspace(500.0, 20000.0, 20)))
    core = balance.hbm_afc(SystemIn.model_validate(HORIZONTAL_RIGID).to_core(), speeds, harmonics=2)
    # the synchronous branches come first; the whirl families traced beyond the onset follow
    synchronous = body["branches"][: len(core.branches)]
    assert all(b["kind"] == "synchronous" for b in synchronous)
    for got, want in zip(synchronous, core.branches, strict=True):
        _assert_branch_equal(got, want)
    assert any("2 harmonics" in note for note in body["notes"])


def test_hbm_cost_grows_with_the_truncation() -> None:
    # a flexible shaft on elastic supports (6 real coordinates) at H = 24 over 400 speeds:
    # 8 x (24/3)^2 x (6/2)^2 x 400 = 1.8e6 units, far over the default budget of 6e4
    big = AfcRequest.model_validate(
        {"system": VERTICAL_SYSTEM | {"orientation": "horizontal"},
         "speed": {**SPEED, "points": 400}, "method": "hbm",
         "hbm": {"harmonics": 24, "whirl_samples": 0}}
    )  # fmt: skip
    small = big.model_copy(update={"hbm": big.hbm.model_copy(update={"harmonics": 3})})
    assert analyses.afc_cost(big) == pytest.approx(8.0 * 64 * 9 * 400)
    assert analyses.afc_cost(big) / analyses.afc_cost(small) == pytest.approx(64.0)
    # the whirl search and the time integration where no stable state is found are charged on
    # top, as an upper bound
    whirl = big.model_copy(update={"hbm": big.hbm.model_copy(update={"whirl_samples": 3})})
    runs = 2 * 3
    assert analyses.afc_cost(whirl) - analyses.afc_cost(big) == pytest.approx(
        analyses.EXACT_WHIRL_SEARCH_COST
        + analyses.TRANSIENT_COST_PER_REVOLUTION * whirl.hbm.whirl_revolutions * runs
    )


def test_every_presets_default_afc_fits_the_default_budget() -> None:
    # the README's flow (GET a preset, POST its system and speed to /v1/afc) must not be
    # refused for any preset with the default settings
    from rjcalc.presets import preset_names
    from rjcalc_service.config import Settings

    budget = Settings().work_budget
    for name in preset_names():
        detail = analyses.preset_detail(name)
        request = AfcRequest(system=detail.system, speed=detail.speed)
        assert analyses.afc_cost(request) <= budget, name
