"""The requests whose responses are pinned by ``test_outputs_regression.py``.

Every preset x every analysis and AFC method the preset admits, built from the preset's own
request-ready body (``GET /v1/presets/{name}``), with speed ranges and run lengths cut so that
the whole set computes in about a minute. Regenerate the pinned responses with
``python scripts/record_regression.py`` -- only for a deliberate, documented change.
"""

from __future__ import annotations

from typing import Any

#: Speeds of the horizontal (harmonic balance) AFCs: enough to cross every preset's onset.
HBM_POINTS = 30
#: Speeds and run length of the transient-based cases (a regression guard, not a settled run).
TRANSIENT_POINTS = 2
TRANSIENT_REVOLUTIONS = 10


def _mid_rpm(speed: dict[str, Any]) -> float:
    return 0.5 * (speed["start_rpm"] + speed["stop_rpm"])


def cases(preset: dict[str, Any]) -> dict[str, tuple[str, dict[str, Any]]]:
    """``{case name: (path, body)}`` for one preset body."""
    system, speed = preset["system"], preset["speed"]
    vertical = system["orientation"] == "vertical"
    afc_speed = speed if vertical else {**speed, "points": HBM_POINTS}
    short = {**speed, "points": TRANSIENT_POINTS}
    hbm = {"whirl_samples": 1, "whirl_revolutions": 20}
    out: dict[str, tuple[str, dict[str, Any]]] = {
        "bearing": ("/v1/bearing", {"system": system, "speed_rpm": _mid_rpm(speed)}),
        "stability": ("/v1/stability", {"system": system, "speed": speed}),
        "afc_auto": ("/v1/afc", {"system": system, "speed": afc_speed, "hbm": hbm}),
        "zones": ("/v1/zones", {"system": system, "speed": afc_speed, "hbm": hbm}),
        "afc_paper": ("/v1/afc", {"system": system, "speed": speed, "method": "paper"}),
        "afc_transient": (
            "/v1/afc",
            {
                "system": system,
                "speed": short,
                "method": "transient",
                "transient": {"revolutions": TRANSIENT_REVOLUTIONS, "steady_revolutions": 3},
            },
        ),
        "transient": (
            "/v1/transient",
            {
                "system": system,
                "speed_rpm": _mid_rpm(speed),
                "revolutions": TRANSIENT_REVOLUTIONS,
                "steady_revolutions": 3,
            },
        ),
    }
    if vertical:
        out["afc_exact"] = ("/v1/afc", {"system": system, "speed": speed, "method": "exact"})
        out["afc_hbm"] = (
            "/v1/afc",
            {
                "system": system,
                "speed": {**speed, "points": HBM_POINTS},
                "method": "hbm",
                "hbm": hbm,
            },
        )
    return out


def sweep_case(preset: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """A small stability sweep over support damping (elastic supports) or clearance."""
    system = preset["system"]
    if system["support"]["kind"] == "elastic":
        path, values = "system.support.damping_ns_per_m", [10.0, 100.0, 1000.0]
    else:
        path, values = "system.bearing.radial_clearance_m", [40e-6, 60e-6, 80e-6]
    body = {
        "system": system,
        "speed": {**preset["speed"], "points": 50},
        "analysis": "stability",
        "parameters": [{"path": path, "values": values}],
    }
    return "/v1/sweep", body
