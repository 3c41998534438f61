"""The price of a transient follows the machine's stiffness, so that a run whose integrator
would take minutes is refused before any work (422 ``budget_exceeded``)."""

from __future__ import annotations

from fastapi.testclient import TestClient

#: Found by schemathesis: a 1 µg rotor on a metre-long, 0.1 µm-clearance film at 1 rpm. Its
#: stiffness ratio is 2e7 (the presets stay below 1e5); 10 revolutions ran past 60 s, both before
#: and after the round-two redesign, and take about 20 s with the compiled integrator (2
#: revolutions: 5 s). Priced at the square of the ratio: 10 x 45 000 units, over the 60 000.
STIFF = {
    "direction": "up",
    "speed_rpm": 1.0,
    "system": {
        "oil": {"temperature_c": 0.0, "grade": "10"},
        "bearing": {"radial_clearance_m": 1e-07, "length_m": 1.0, "journal_diameter_m": 0.0001},
        "orientation": "vertical",
        "rotor": {"mass_kg": 1e-06, "damping_ns_per_m": 0.0, "unbalance_m": 0.0},
        "support": {"kind": "elastic", "stiffness_n_per_m": 1.0, "mass_kg": 0.0001},
    },
    "revolutions": 10,
    "steady_revolutions": 2,
}


def test_a_very_stiff_machine_is_priced_by_its_stiffness_and_refused(client: TestClient) -> None:
    response = client.post("/v1/transient", json=STIFF)
    assert response.status_code == 422, response.text
    (error,) = response.json()["detail"]
    assert error["type"] == "budget_exceeded"


def test_an_ordinary_machine_keeps_its_price(client: TestClient) -> None:
    # 20 revolutions of a preset: 20 units (about 10 ms of compiled integration)
    preset = client.get("/v1/presets/paper-interpreted").json()
    body = {
        "system": preset["system"],
        "speed_rpm": 3000.0,
        "revolutions": 20,
        "steady_revolutions": 5,
    }
    assert client.post("/v1/transient", json=body).status_code == 200
