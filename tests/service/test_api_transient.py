"""``POST /v1/transient`` and ``/v1/afc`` with method=transient: the same numbers as the core
integrator called directly (it is deterministic), contract fields, CSV and plots. Runs are
kept short (tens of revolutions): the integrator itself is tested in tests/core."""

from __future__ import annotations

import numpy as np
import pytest
from fastapi.testclient import TestClient
from service_cases import VERTICAL_SYSTEM, number, parse_csv, strict_json

from rjcalc import transient
from rjcalc.model import rpm_to_rad_s
from rjcalc_service.schemas.system import SystemIn

SHORT = {"revolutions": 16, "steady_revolutions": 6}
CONTRACT = {
    "rotor_amplitude_m",
    "journal_amplitude_m",
    "support_amplitude_m",
    "max_eccentricity_ratio",
    "dominant_frequency_ratio",
    "subsynchronous_fraction",
    "regime",
}


@pytest.fixture(scope="module")
def one_speed() -> tuple[dict, object]:
    """The request and the core's own result for it."""
    request = {"system": VERTICAL_SYSTEM, "speed_rpm": 3000.0, **SHORT}
    core = transient.simulate(
        SystemIn.model_validate(VERTICAL_SYSTEM).to_core(),
        float(rpm_to_rad_s(3000.0)),
        revolutions=16,
        steady_revolutions=6,
        samples_per_revolution=64,
    )
    return request, core


def test_one_speed_matches_core(client: TestClient, one_speed: tuple[dict, object]) -> None:
    request, core = one_speed
    body = strict_json(client.post("/v1/transient", json=request).text)
    assert CONTRACT <= body.keys()
    # the same integration twice; rel 1e-9 and not equality: an integration's last bits can
    # depend on the linear-algebra threads (seen across processes at ~1e-15 relative)
    assert body["rotor_amplitude_m"] == pytest.approx(core.rotor_amplitude, rel=1e-9)
    assert body["support_amplitude_m"] == pytest.approx(core.support_amplitude, rel=1e-9)
    assert body["max_eccentricity_ratio"] == pytest.approx(core.max_eccentricity_ratio, rel=1e-9)
    assert body["regime"] == core.regime
    series = body["time_series"]
    assert series["time_s"] == pytest.approx(list(core.t), rel=1e-12)  # below the cap: all
    assert series["rotor_x_m"] == pytest.approx(list(core.rotor_xy[0]), rel=1e-9, abs=1e-18)
    # physics sanity, independent of the code: the amplitude is max |z - mean z| over the
    # steady window of the returned orbit; the sampled maximum is below the refined one by
    # at most the parabola's correction, O((2 pi / 64)^2) ~ 1 % of the radius
    x, y = np.array(series["rotor_x_m"]), np.array(series["rotor_y_m"])
    steady = np.array(series["time_s"]) >= series["steady_from_s"]
    z = x[steady] + 1j * y[steady]
    assert np.max(np.abs(z - z.mean())) == pytest.approx(body["rotor_amplitude_m"], rel=0.01)
    assert body["sweep"] is None


def test_one_speed_csv_and_plot(client: TestClient, one_speed: tuple[dict, object]) -> None:
    request, core = one_speed
    response = client.post("/v1/transient", json=request, headers={"accept": "text/csv"})
    header, rows = parse_csv(response.text)
    assert header[:3] == ["time_s", "rotor_x_m", "rotor_y_m"]
    assert "support_x_m" in header  # elastic supports
    assert len(rows) == len(core.t)
    assert number(rows[7]["rotor_y_m"]) == pytest.approx(core.rotor_xy[1][7], rel=1e-9)
    png = client.post("/v1/transient", json=request, headers={"accept": "image/png"})
    assert png.headers["content-type"] == "image/png" and len(png.content) > 20_000


def test_sweep_and_transient_afc(client: TestClient) -> None:
    speed = {"start_rpm": 2000.0, "stop_rpm": 6000.0, "points": 2}
    body = client.post(
        "/v1/transient", json={"system": VERTICAL_SYSTEM, "speed": speed, **SHORT}
    ).json()
    system = SystemIn.model_validate(VERTICAL_SYSTEM).to_core()
    speeds = np.asarray(rpm_to_rad_s(np.array([2000.0, 6000.0])))
    up = transient.stepped_run(system, speeds, direction="up", revolutions=16, steady_revolutions=6)
    assert body["sweep"]["rotor_amplitude_m"] == pytest.approx(list(up.rotor_amplitude), rel=1e-9)
    assert body["sweep"]["regime"] == [str(r) for r in up.regime]
    assert body["rotor_amplitude_m"] == pytest.approx(up.rotor_amplitude[-1], rel=1e-9)
    assert body["time_series"] is None
    afc = client.post(
        "/v1/afc",
        json={"system": VERTICAL_SYSTEM, "speed": speed, "method": "transient", "transient": SHORT},
    ).json()
    assert afc["method_used"] == "transient"
    assert afc["run_up"]["rotor_amplitude_m"] == pytest.approx(list(up.rotor_amplitude), rel=1e-9)
    assert afc["run_down"]["speed_rpm"] == pytest.approx([2000.0, 6000.0], rel=1e-14)


def test_request_errors(client: TestClient) -> None:
    both = {"system": VERTICAL_SYSTEM, "speed_rpm": 3000.0,
            "speed": {"start_rpm": 1, "stop_rpm": 2, "points": 2}}  # fmt: skip
    assert client.post("/v1/transient", json=both).status_code == 422
    window = {"system": VERTICAL_SYSTEM, "speed_rpm": 3000.0, "revolutions": 20,
              "steady_revolutions": 20}  # fmt: skip
    response = client.post("/v1/transient", json=window)
    assert (
        response.status_code == 422 and "steady_revolutions" in response.json()["detail"][0]["msg"]
    )
    long = {"system": VERTICAL_SYSTEM, "speed_rpm": 3000.0, "revolutions": 100_000}
    response = client.post("/v1/transient", json=long)
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "revolutions"]


def test_an_unsettled_run_is_flagged() -> None:
    # core result stand-ins: the rule reads the regime, the non-synchronous share and how much
    # the orbit still changes over the window (a slow drift the spectrum puts in its mean)
    from types import SimpleNamespace

    from rjcalc_service.analyses import unsettled_warning

    def run(regime: str, share: float, change: float) -> SimpleNamespace:
        return SimpleNamespace(regime=regime, nonsynchronous_fraction=share, steady_change=change)

    assert unsettled_warning(run("synchronous", 0.6, 0.0))
    assert unsettled_warning(run("synchronous", 0.0, 0.7))  # paper-as-printed, 12000 rpm
    assert not unsettled_warning(run("synchronous", 0.0, 1e-6))
    assert not unsettled_warning(run("self_excited", 0.9, 0.5))
