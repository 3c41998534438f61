"""The web page at ``/``, driven in a real headless chromium against a live server with API keys.

Each test opens the page afresh in one browser (tests/service/browser.py: Chromium's DevTools
protocol), types the API key as a user would, and works the page through its own controls. The
numbers the page shows are compared with what the public API answers for the same request.
Screenshots are kept in ``tests/artifacts/web/`` (ignored by git). Without /usr/bin/chromium these
tests fail and say how to install it; they never skip.
"""

from __future__ import annotations

import base64
import json
import re
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from browser import Page, chromium
from fastapi import FastAPI

from rjcalc_service.config import Settings
from rjcalc_service.main import create_app

KEY = "web-page-test-key-0123456789"
ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts" / "web"
POINTS = "30"  # speeds per analysis: the tests stay fast
COMPUTE_TIMEOUT_S = 90
READY = "document.body.dataset.ready === 'true'"
PRESET_SHOWN = "document.getElementById('system-json').dataset.preset"
KEY_ERROR = "document.getElementById('err-header-x-api-key').textContent"
SET = """((path, value) => {
  const input = document.querySelector(`[data-path="${path}"]`);
  input.value = value;
  input.dispatchEvent(new Event("change"));
  return true;
})"""


@pytest.fixture(scope="module")
def server(live_server_factory: Callable[[FastAPI], Any]) -> Any:
    return live_server_factory(create_app(Settings(warm_presets=False, api_keys=KEY)))


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Page]:
    with chromium(tmp_path_factory.mktemp("chromium")) as page:
        yield page


@pytest.fixture
def page(browser: Page, server: Any) -> Iterator[Page]:
    """The page, opened afresh with the key typed in and the form built; no JavaScript error."""
    browser.errors.clear()
    browser.open(f"{server.url}/")
    browser.wait_for(f"{READY} || !!{KEY_ERROR}", 30, "the page started or asked for the key")
    if not browser.evaluate(READY):  # the first test: the key is not yet in the tab's session
        browser.evaluate(f"{SET}('header.x-api-key', {json.dumps(KEY)})")
    browser.wait_for(READY, 30, "the page ready")
    yield browser
    assert browser.errors == []


def _set(page: Page, path: str, value: str) -> None:
    page.evaluate(f"{SET}({json.dumps(path)}, {json.dumps(value)})")


def _choose(page: Page, value: str, select: str = "analysis") -> None:
    page.evaluate(
        f"""(() => {{ const select = document.getElementById({json.dumps(select)});
        select.value = {json.dumps(value)}; select.dispatchEvent(new Event("change"));
        return true; }})()"""
    )


def _run(page: Page, plot: str) -> None:
    _set(page, "speed.points", POINTS)
    page.evaluate("document.getElementById('run').click()")
    page.wait_for(f"!!document.querySelector('#{plot} .main-svg')", COMPUTE_TIMEOUT_S, plot)


def _figure(page: Page, plot: str) -> Any:
    """The plot's data and layout, as Plotly holds them."""
    return page.evaluate(
        f"(() => {{ const gd = document.getElementById('{plot}');"
        " return JSON.parse(JSON.stringify({data: gd.data, layout: gd.layout})); })()"
    )


def _text(page: Page, selector: str) -> str:
    return str(page.evaluate(f"document.querySelector({json.dumps(selector)}).textContent"))


def _shared_request(page: Page) -> dict[str, Any]:
    """The request the page's share link encodes (base64url JSON in the fragment)."""
    link = str(page.evaluate("document.getElementById('share').value"))
    encoded = link.split("#request=", 1)[1]
    decoded = json.loads(base64.urlsafe_b64decode(encoded + "=" * (-len(encoded) % 4)))
    return dict(decoded)


def _api(server: Any, method: str, path: str, body: Any, **headers: str) -> Any:
    answer = httpx.request(
        method, f"{server.url}{path}", json=body, headers={"X-API-Key": KEY, **headers}, timeout=120
    )
    return answer


def _shot(page: Page, name: str) -> None:
    page.evaluate("new Promise((done) => setTimeout(done, 300))")  # Plotly's last transition
    page.screenshot(ARTIFACTS / f"{name}.png")


def test_without_a_key_the_page_says_so_at_the_key_field(browser: Page, server: Any) -> None:
    browser.open(f"{server.url}/")
    browser.evaluate("sessionStorage.clear()")
    browser.open("about:blank")
    browser.errors.clear()
    browser.open(f"{server.url}/")
    message = browser.wait_for(
        "document.getElementById('err-header-x-api-key').textContent", 30, "401"
    )
    assert "API key is required" in message
    assert (
        browser.evaluate("document.getElementById('api-key').getAttribute('aria-invalid')")
        == "true"
    )
    _shot(browser, "01-no-key")
    assert browser.errors == []


def test_the_form_has_every_system_field_of_the_schema_each_labelled(
    page: Page, server: Any
) -> None:
    openapi = httpx.get(f"{server.url}/openapi.json", timeout=10).json()
    # every field path of a system, as the API lists them for sweeps
    paths = set(openapi["components"]["schemas"]["SweepParameter"]["properties"]["path"]["enum"])
    collect = "[...document.querySelectorAll('#inputs [data-path]')].map((e) => e.dataset.path)"
    seen = set(page.evaluate(collect))
    _shot(page, "02-start")
    # the other variants of the preset's support and shaft
    for chooser, label in (("system.support", "elastic"), ("system.rotor.shaft", "geometry")):
        page.evaluate(
            f"""(() => {{ const select = document.querySelector('select[data-path="{chooser}"]');
            const option = [...select.options]
              .find((o) => o.text.toLowerCase().includes("{label}"));
            select.value = option.value; select.dispatchEvent(new Event("change"));
            return true; }})()"""
        )
        seen |= set(page.evaluate(collect))
    assert paths - {"system.support.kind"} <= seen, paths - seen
    assert "system.support" in seen  # the kind is chosen by the variant selector
    unlabelled = page.evaluate(
        "[...document.querySelectorAll('input, select, textarea')]"
        ".filter((e) => e.labels.length === 0 && !e.getAttribute('aria-label')).map((e) => e.id)"
    )
    assert unlabelled == []
    choices = page.evaluate(
        "[...document.querySelector('[data-path=\"system.bearing.film_model\"]').options]"
        ".map((o) => o.value)"
    )
    film = openapi["components"]["schemas"]["BearingIn"]["properties"]["film_model"]
    assert choices == film["enum"]
    _shot(page, "02-form-other-variants")


def test_a_changed_preset_afc_shows_its_zones_onset_and_extinction(page: Page, server: Any) -> None:
    _set(page, "system.rotor.unbalance_m", "2e-5")
    _run(page, "afc-plot")
    request = _shared_request(page)
    assert request["analysis"] == "afc"
    assert request["request"]["system"]["rotor"]["unbalance_m"] == 2e-5
    expected = _api(server, "POST", "/v1/afc", request["request"]).json()
    assert expected["zones"], "the preset has self-excited zones"
    figure = _figure(page, "afc-plot")
    rectangles = [s for s in figure["layout"]["shapes"] if s["type"] == "rect"]
    assert [(r["x0"], r["x1"]) for r in rectangles] == [
        (zone["start_rpm"], zone["end_rpm"]) for zone in expected["zones"]
    ]
    labels = page.evaluate(
        "[...document.querySelectorAll('#afc-plot .annotation-text')].map((e) => e.textContent)"
    )
    assert "self-excited zone" in labels
    assert f"onset {expected['onset_rpm']:.0f} rpm" in labels
    assert f"extinction {expected['extinction_rpm']:.0f} rpm" in labels
    names = {trace["name"] for trace in figure["data"]}
    assert {"run-up", "run-down"} <= names
    for trace in figure["data"]:  # hover values carry their units
        assert "rpm" in trace["hovertemplate"] and "µm" in trace["hovertemplate"], trace["name"]
    axes = _text(page, "#afc-plot")
    assert "rotor speed [rpm]" in axes and "rotor [µm]" in axes and "support [µm]" in axes
    assert f"{expected['onset_rpm']:.0f} rpm" in _text(page, "#summary")
    _shot(page, "03-afc-zones")


def _wait_for_files(folder: Path, names: set[str], timeout_s: float = 20) -> None:
    """Until every download is complete (Chromium writes ``.crdownload`` files until then)."""
    deadline = time.monotonic() + timeout_s
    while {path.name for path in folder.iterdir()} != names:
        assert time.monotonic() < deadline, sorted(path.name for path in folder.iterdir())
        time.sleep(0.1)


def test_the_outputs_download_csv_png_and_both_json(
    page: Page, server: Any, tmp_path: Path
) -> None:
    page.downloads_to(tmp_path)
    _choose(page, "stability")
    _run(page, "campbell-plot")
    for button in ("csv", "png", "request", "response"):
        page.evaluate(f"document.getElementById('download-{button}').click()")
    expected = {
        "rjcalc-stability.csv",
        "rjcalc-campbell-plot.png",
        "rjcalc-stability-request.json",
        "rjcalc-stability-response.json",
    }
    _wait_for_files(tmp_path, expected)
    request = json.loads((tmp_path / "rjcalc-stability-request.json").read_text())
    assert request == _shared_request(page)["request"]
    api = _api(server, "POST", "/v1/stability", request, Accept="text/csv")
    assert (tmp_path / "rjcalc-stability.csv").read_bytes() == api.content
    response = json.loads((tmp_path / "rjcalc-stability-response.json").read_text())
    assert (
        response["threshold_rpm"]
        == _api(server, "POST", "/v1/stability", request).json()["threshold_rpm"]
    )
    assert (tmp_path / "rjcalc-campbell-plot.png").read_bytes().startswith(b"\x89PNG")


def test_an_uploaded_preset_file_fills_the_form_and_runs(
    page: Page, server: Any, tmp_path: Path
) -> None:
    # a preset as GET /v1/presets/{name} gives it (name, title, ... dropped), on elastic supports
    preset = _api(server, "GET", "/v1/presets/paper-interpreted", None).json()
    preset["speed"] = {"start_rpm": 200.0, "stop_rpm": 4000.0, "points": 20}
    upload = tmp_path / "preset.json"
    upload.write_text(json.dumps(preset))
    page.upload("#upload", upload)
    page.wait_for(
        "document.querySelector('[data-path=\"speed.stop_rpm\"]').value === '4000'", 10, "upload"
    )
    assert _system_of_page(page) == preset["system"]
    assert page.evaluate("!!document.querySelector('[data-path=\"system.support.mass_kg\"]')")
    page.evaluate("document.getElementById('run').click()")
    page.wait_for("!!document.querySelector('#afc-plot .main-svg')", COMPUTE_TIMEOUT_S, "AFC")
    assert _shared_request(page)["request"] == {
        "system": preset["system"],
        "speed": preset["speed"],
        "method": "auto",
    }


def test_the_share_link_reopens_the_request_and_runs_it(page: Page, server: Any) -> None:
    _choose(page, "stability")
    _run(page, "campbell-plot")
    link = str(page.evaluate("document.getElementById('share').value"))
    page.open("about:blank")  # a new load, not a jump within the page
    page.open(link)
    page.wait_for(
        "!!document.querySelector('#campbell-plot .main-svg')", COMPUTE_TIMEOUT_S, "rerun"
    )
    assert page.evaluate("document.getElementById('analysis').value") == "stability"
    assert page.evaluate("document.querySelector('[data-path=\"speed.points\"]').value") == POINTS
    expected = _api(server, "POST", "/v1/stability", _shared_request(page)["request"]).json()
    figure = _figure(page, "campbell-plot")
    names = [trace["name"] for trace in figure["data"]]
    assert names.count("running speed (1×)") == 1
    assert len([n for n in names if n.startswith("mode ")]) == len(expected["campbell"]["modes"])
    threshold = f"threshold {expected['threshold_rpm']:.0f} rpm"
    assert threshold in [a["text"] for a in figure["layout"]["annotations"]]
    _shot(page, "04-campbell")


def test_a_transient_shows_its_orbit_and_spectrum(page: Page, server: Any) -> None:
    _choose(page, "transient")
    _set(page, "speed_rpm", "8000")
    _run(page, "spectrum-plot")
    assert page.evaluate("!!document.querySelector('#orbit-plot .main-svg')")
    assert "x [µm]" in _text(page, "#orbit-plot") and "frequency [Hz]" in _text(
        page, "#spectrum-plot"
    )
    assert "regime" in _text(page, "#summary")
    _shot(page, "05-transient")


def test_a_422_is_shown_at_the_field_it_names_with_the_bound(page: Page, server: Any) -> None:
    _set(page, "system.rotor.mass_kg", "-5")
    page.evaluate("document.getElementById('run').click()")
    message = page.wait_for(
        "document.getElementById('err-system-rotor-mass_kg').textContent", 30, "422"
    )
    body = {
        "system": _system_of_page(page),
        "speed": {"start_rpm": 100, "stop_rpm": 200, "points": 2},
    }
    detail = _api(server, "POST", "/v1/stability", body).json()["detail"]
    assert message == detail[0]["msg"] and "greater than or equal to" in message
    assert page.evaluate("document.activeElement.dataset.path") == "system.rotor.mass_kg"
    assert page.evaluate("document.activeElement.getAttribute('aria-invalid')") == "true"
    assert "≥ 0.000001" in _text(page, "#f-system-rotor-mass_kg-hint")  # the bound, always shown
    _shot(page, "06-422-at-field")


def _system_of_page(page: Page) -> Any:
    return json.loads(str(page.evaluate("document.getElementById('system-json').value")))


def _sweep_setup(page: Page, analysis: str, second: str, start: str, stop: str) -> None:
    _choose(page, "sweep")
    _set(page, "analysis", analysis)
    _set(page, "parameters.1.path", second)
    _set(page, "parameters.1.range.start", start)
    _set(page, "parameters.1.range.stop", stop)


def _preset(page: Page, name: str) -> None:
    _choose(page, name, select="preset")
    page.wait_for(f"{KEY_ERROR} === '' && {json.dumps(name)} === {PRESET_SHOWN}", 30, name)


def test_a_two_parameter_sweep_shows_its_progress_and_its_map(page: Page, server: Any) -> None:
    # a loaded rotor on damped supports: its threshold moves with clearance and support damping
    _preset(page, "jeffcott-flexible-damped-supports")
    _sweep_setup(page, "stability", "system.support.damping_ns_per_m", "300", "30000")
    _set(page, "parameters.1.range.scale", "log")
    _run(page, "sweep-plot")
    assert re.fullmatch(r"15 / 15 points, succeeded", _text(page, "#progress-text"))
    assert page.evaluate("document.getElementById('progress').value") == 15
    request = _shared_request(page)["request"]
    job = _api(server, "POST", "/v1/sweep", request, Prefer="wait=30").json()
    figure = _figure(page, "sweep-plot")
    assert figure["data"][0]["type"] == "heatmap"
    assert figure["data"][0]["z"] == job["result"]["grid"]["threshold_rpm"]
    assert figure["data"][0]["y"] == job["result"]["parameters"][0]["values"]
    _shot(page, "07-sweep-map")


def test_a_one_parameter_sweep_plots_the_threshold_over_it(page: Page, server: Any) -> None:
    _preset(page, "jeffcott-flexible-damped-supports")
    _choose(page, "sweep")
    _set(page, "analysis", "stability")
    _run(page, "sweep-plot")
    request = _shared_request(page)["request"]
    assert [p["path"] for p in request["parameters"]] == ["system.bearing.radial_clearance_m"]
    job = _api(server, "POST", "/v1/sweep", request, Prefer="wait=30").json()
    (line,) = _figure(page, "sweep-plot")["data"]
    assert line["y"] == [point["summary"]["threshold_rpm"] for point in job["result"]["points"]]
    assert "5 / 5 points, succeeded" == _text(page, "#progress-text")
    _shot(page, "09-sweep-line")


def test_a_sweep_over_listed_values_of_a_choice(page: Page, server: Any) -> None:
    # film models can only be listed: the values are typed as JSON
    _preset(page, "jeffcott-flexible-damped-supports")
    _choose(page, "sweep")
    _set(page, "analysis", "stability")
    _set(page, "parameters.0.path", "system.bearing.film_model")
    _set(page, "parameters.0.values", '["short_half", "long_half"]')
    _run(page, "sweep-plot")
    request = _shared_request(page)["request"]
    listed = {"path": "system.bearing.film_model", "values": ["short_half", "long_half"]}
    assert request["parameters"] == [listed]
    (line,) = _figure(page, "sweep-plot")["data"]
    assert line["x"] == ["short_half", "long_half"]


def test_a_running_sweep_can_be_cancelled(page: Page, server: Any) -> None:
    # AFCs: seconds a point, so it is still running when cancelled
    _sweep_setup(page, "zones", "system.rotor.unbalance_m", "1e-6", "3e-5")
    _set(page, "speed.points", POINTS)
    page.evaluate("document.getElementById('run').click()")
    page.wait_for("!document.getElementById('cancel').hidden", 30, "cancel button")
    page.wait_for(
        "/ 15 points/.test(document.getElementById('progress-text').textContent)", 30, "progress"
    )
    # the core's report of the point computing: its phase and speeds done (job progress.phase)
    page.wait_for(
        "/analysis \\d+ of 15: /.test(document.getElementById('progress-text').textContent)",
        30,
        "the phase of a point",
    )
    _shot(page, "08-sweep-running")
    page.evaluate("document.getElementById('cancel').click()")
    page.wait_for("/cancelled/.test(document.getElementById('status').textContent)", 30, "cancel")
    assert "cancelled" in _text(page, "#progress-text")


def test_the_page_works_from_the_keyboard(page: Page, server: Any) -> None:
    _choose(page, "stability")
    _set(page, "speed.points", POINTS)
    page.evaluate("document.activeElement.blur()")
    visited = []
    for _ in range(120):
        page.press("Tab")
        visited.append(page.evaluate("document.activeElement.id"))
        if visited[-1] == "run":
            break
    assert visited[-1] == "run", visited
    assert "preset" in visited and "f-system-rotor-mass_kg" in visited
    page.press("Enter")
    page.wait_for("!!document.querySelector('#campbell-plot .main-svg')", COMPUTE_TIMEOUT_S, "plot")
    assert page.evaluate("document.activeElement.id") == "run"


def test_every_asset_comes_from_the_service_itself(page: Page, server: Any) -> None:
    loaded = page.evaluate("performance.getEntriesByType('resource').map((e) => e.name)")
    assert any(url.endswith("/web/plotly.min.js") for url in loaded)
    assert all(url.startswith(server.url) for url in loaded), loaded
