"""``POST /v1/bearing``: the same numbers as the core called directly, the contract's field
names, and every kind of input error (422 naming the field, 400, 413, non-finite)."""

from __future__ import annotations

import json
import math

import pytest
from fastapi.testclient import TestClient
from service_cases import HORIZONTAL_RIGID, VERTICAL_SYSTEM, system

from rjcalc.linear import equilibrium
from rjcalc.model import STANDARD_GRAVITY, Bearing, rpm_to_rad_s
from rjcalc_service.config import Settings
from rjcalc_service.main import create_app

CONTRACT_FIELDS = {
    "eccentricity_ratio",
    "attitude_angle_deg",
    "sommerfeld_number",
    "min_film_thickness_m",
    "load_n",
    "stiffness_n_per_m",
    "damping_ns_per_m",
}


def test_horizontal_bearing_matches_core(client: TestClient) -> None:
    response = client.post("/v1/bearing", json={"system": HORIZONTAL_RIGID, "speed_rpm": 3000})
    assert response.status_code == 200
    body = response.json()
    assert CONTRACT_FIELDS <= body.keys()
    assert set(body["stiffness_n_per_m"]) == {"xx", "xy", "yx", "yy"}
    # the core directly, SI: 10 kg on 2 bearings, W = m g / 2
    bearing = Bearing(diameter=0.05, length=0.025, radial_clearance=5e-5)
    load = 10.0 * STANDARD_GRAVITY / 2
    point = equilibrium.bearing_point(bearing, 0.02, float(rpm_to_rad_s(3000.0)), load)
    # identical computation on both sides: equal to the last bit
    assert body["load_n"] == pytest.approx(load, rel=1e-15)
    assert body["eccentricity_ratio"] == point.eccentricity_ratio
    assert body["attitude_angle_deg"] == pytest.approx(math.degrees(point.attitude_angle), 1e-15)
    assert body["sommerfeld_number"] == point.sommerfeld_number
    assert body["stiffness_n_per_m"]["xy"] == point.stiffness[0, 1]
    assert body["damping_ns_per_m"]["yx"] == point.damping[1, 0]
    assert body["min_film_thickness_m"] == pytest.approx(5e-5 * (1 - point.eccentricity_ratio))
    # physics sanity, independent of the code: Sommerfeld number S = mu N L D / W (R/C)^2
    n_rev_s = 3000.0 / 60.0
    sommerfeld = 0.02 * n_rev_s * 0.025 * 0.05 / load * (0.025 / 5e-5) ** 2
    assert body["sommerfeld_number"] == pytest.approx(sommerfeld, rel=1e-12)
    # short bearing at L/D = 0.5: no validity warning
    assert body["warnings"] == []


def test_vertical_bearing_is_centred_and_warns_about_l_over_d(client: TestClient) -> None:
    body = client.post("/v1/bearing", json={"system": VERTICAL_SYSTEM, "speed_rpm": 3000}).json()
    assert body["load_n"] == 0.0
    assert body["eccentricity_ratio"] == 0.0
    assert body["sommerfeld_number"] is None  # undefined at zero load
    assert any(w.startswith("film_model") for w in body["warnings"])  # L/D = 1 short bearing


@pytest.mark.parametrize(
    ("diameter_m", "clearance_m", "side"),
    [(0.02, 9e-3, "above"), (0.05, 1e-5, "below"), (0.025, 4e-5, "above")],
)
def test_clearance_outside_real_bearings_is_flagged(
    client: TestClient, diameter_m: float, clearance_m: float, side: str
) -> None:
    """A relative clearance 2C/d outside ISO 12129-1's 0.56-3.15 per mille is warned of, with
    the range and the value stated: 9 mm on a 20 mm journal (900 per mille: a unit slip), 10 um
    on 50 mm (0.4), and the Jeffcott rig's 40 um on 25 mm (3.2, just above)."""
    changes = {"bearing.journal_diameter_m": diameter_m, "bearing.radial_clearance_m": clearance_m}
    changes["bearing.length_m"] = diameter_m / 2  # L/D = 0.5: no film-model warning
    # vertical: no static load, so the film carries even the 9 mm clearance
    body = client.post("/v1/bearing", json={"system": system(VERTICAL_SYSTEM, **changes),
                                            "speed_rpm": 3000}).json()  # fmt: skip
    (warning,) = [w for w in body["warnings"] if w.startswith("clearance:")]
    psi = 2 * clearance_m / diameter_m
    assert f"2C/d = {1e3 * psi:.3g} per mille" in warning
    assert f"{side} 0.56-3.15 per mille" in warning


def test_explicit_load_near_contact_is_flagged(client: TestClient) -> None:
    body = client.post(
        "/v1/bearing", json={"system": HORIZONTAL_RIGID, "speed_rpm": 60, "load_n": 2000.0}
    ).json()
    assert body["near_contact"] is True
    assert any(w.startswith("near_contact") for w in body["warnings"])


@pytest.mark.parametrize(
    ("changes", "loc_end", "words"),
    [
        ({"rotor.mass_kg": -1.0}, ["rotor", "mass_kg"], "greater than or equal to 0.000001"),
        ({"rotor.mass_kg": 0.0}, ["rotor", "mass_kg"], "greater than or equal to 0.000001"),
        ({"rotor.journal_mass_kg": 1e-9}, ["rotor"], "must be 0 (massless journals)"),
        (
            {"bearing.radial_clearance_m": 1e-300},
            ["bearing", "radial_clearance_m"],
            "greater than or equal to 0.0000001",
        ),
        ({"rotor.unbalance_m": -1e-6}, ["rotor", "unbalance_m"], "greater than or equal"),
        ({"bearing.radial_clearance_m": 0.03}, ["bearing"], "smaller than the journal radius"),
        ({"bearing.count": 0}, ["bearing", "count"], "greater than or equal to 1"),
        ({"bearing.film_model": "magic"}, ["bearing", "film_model"], "short_half"),
        (
            {"oil": {"viscosity_pa_s": 0.02, "grade": "VG32", "temperature_c": 40}},
            ["oil"],
            "either viscosity_pa_s",
        ),
        ({"oil": {}}, ["oil"], "either viscosity_pa_s"),
        # an unknown grade is answered with the grades that exist, not with the field's regex
        ({"oil": {"grade": "VG 33", "temperature_c": 40}}, ["oil", "grade"], "ISO VG 10, 15, 22"),
        ({"oil": {"grade": "SAE 30", "temperature_c": 40}}, ["oil", "grade"], "SAE grades are"),
        (
            {"support": {"kind": "elastic", "mass_kg": 1.0}},
            ["support", "elastic", "stiffness_n_per_m"],
            "required",
        ),
        ({"support": {"kind": "floating"}}, ["support"], "rigid"),
        (
            {"rotor.shaft": {"diameter_m": 0.02, "span_m": 0.5}},
            ["rotor", "shaft", "geometry", "youngs_modulus_pa"],
            "required",
        ),
        (
            {"rotor.shaft": {"stiffness_n_per_m": -5.0}},
            ["rotor", "shaft", "stiffness", "stiffness_n_per_m"],
            "greater than or equal to 0.001",
        ),
        ({"orientation": "sideways"}, ["orientation"], "vertical"),
        ({"rotor.colour": "red"}, ["rotor", "colour"], "Extra inputs"),
    ],
)
def test_bounds_are_422_naming_the_field(
    client: TestClient, changes: dict, loc_end: list[str], words: str
) -> None:
    response = client.post(
        "/v1/bearing", json={"system": system(HORIZONTAL_RIGID, **changes), "speed_rpm": 3000}
    )
    assert response.status_code == 422, response.text
    errors = response.json()["detail"]
    matching = [e for e in errors if e["loc"][: 2 + len(loc_end)] == ["body", "system", *loc_end]]
    assert matching, errors
    assert any(words in e["msg"] for e in matching), matching


def test_speed_bounds(client: TestClient) -> None:
    for speed in (0.0, -10.0):
        response = client.post("/v1/bearing", json={"system": HORIZONTAL_RIGID, "speed_rpm": speed})
        assert response.status_code == 422
        assert response.json()["detail"][0]["loc"] == ["body", "speed_rpm"]
    too_fast = client.post("/v1/bearing", json={"system": HORIZONTAL_RIGID, "speed_rpm": 1e7})
    assert too_fast.status_code == 422
    assert too_fast.json()["detail"][0]["type"] == "limit_exceeded"
    assert "speed_rpm" in too_fast.json()["detail"][0]["msg"]


def test_core_input_error_names_the_api_field(client: TestClient) -> None:
    # a grade's viscosity law holds over a temperature range the core checks: refused by name
    body = {
        "system": system(HORIZONTAL_RIGID, oil={"grade": "VG 32", "temperature_c": 300}),
        "speed_rpm": 3000,
    }
    response = client.post("/v1/bearing", json=body)
    assert response.status_code == 422
    error = response.json()["detail"][0]
    assert error["type"] == "input_error"
    assert error["loc"][:3] == ["body", "system", "oil"]


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e999"])
def test_non_finite_numbers_are_422(client: TestClient, literal: str) -> None:
    text = json.dumps({"system": HORIZONTAL_RIGID, "speed_rpm": 3000}).replace("3000", literal)
    response = client.post(
        "/v1/bearing", content=text, headers={"content-type": "application/json"}
    )
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "speed_rpm"]
    assert "finite" in response.json()["detail"][0]["msg"]


def test_malformed_json_is_400(client: TestClient) -> None:
    response = client.post(
        "/v1/bearing", content=b'{"system": {', headers={"content-type": "application/json"}
    )
    assert response.status_code == 400
    assert response.json()["detail"][0]["type"] == "json_invalid"


def test_oversized_body_is_413(caplog: pytest.LogCaptureFixture) -> None:
    app = create_app(Settings(warm_presets=False, max_body_bytes=2048))
    padding = {"system": HORIZONTAL_RIGID, "speed_rpm": 3000, "pad": "x" * 4096}
    with TestClient(app) as client:
        assert client.post("/v1/bearing", json=padding).status_code == 413
        # also when the client does not announce the length (chunked upload)
        chunks = iter([json.dumps(padding).encode()[i : i + 512] for i in range(0, 5000, 512)])
        response = client.post(
            "/v1/bearing", content=chunks, headers={"content-type": "application/json"}
        )
        assert response.status_code == 413
    # a refused body is the client's error, not a server bug: nothing logged as unhandled
    assert not [r for r in caplog.records if r.getMessage() == "unhandled error"]


def test_oversized_body_is_the_common_error_body() -> None:
    app = create_app(Settings(warm_presets=False, max_body_bytes=2048))
    body = json.dumps({"system": HORIZONTAL_RIGID, "speed_rpm": 3000, "pad": "x" * 4096}).encode()
    chunks = [body[i : i + 512] for i in range(0, len(body), 512)]
    with TestClient(app) as client:
        announced = client.post(
            "/v1/bearing", content=body, headers={"content-type": "application/json"}
        )
        chunked = client.post(  # no Content-Length: counted while it is read
            "/v1/bearing",
            content=iter(chunks),
            headers={"content-type": "application/json", "x-request-id": "big-1"},
        )
    for response in (announced, chunked):
        assert response.status_code == 413
        assert response.headers["content-type"] == "application/json"
        body_out = response.json()
        assert set(body_out) == {"detail", "request_id"}
        assert body_out["request_id"] == response.headers["x-request-id"]
        (error,) = body_out["detail"]
        assert error["type"] == "body_too_large" and set(error) == {"loc", "msg", "type"}
        assert "2048 bytes" in error["msg"]
    assert chunked.json()["request_id"] == "big-1"
    assert announced.json()["detail"] == chunked.json()["detail"]  # one answer, either way
    documented = app.openapi()["paths"]["/v1/bearing"]["post"]["responses"]["413"]
    assert documented["content"]["application/json"]["schema"] == {
        "$ref": "#/components/schemas/ErrorBody"
    }


def test_json_only_result_refuses_csv(client: TestClient) -> None:
    response = client.post(
        "/v1/bearing",
        json={"system": HORIZONTAL_RIGID, "speed_rpm": 3000},
        headers={"accept": "text/csv"},
    )
    assert response.status_code == 406
