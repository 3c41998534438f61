"""The plots show what matters without covering it: the legend lies outside every axes, every
event is labelled by its readable name and speed (close ones share one label), and a sweep or an
optimisation is drawn too. Drawn with matplotlib's Agg canvas from real results."""

from __future__ import annotations

from typing import Any

import pytest
from fastapi.testclient import TestClient
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from service_cases import VERTICAL_SYSTEM

from rjcalc_service import render
from rjcalc_service.schemas.afc import AfcResponse, EventOut
from rjcalc_service.schemas.stability import StabilityResponse

SPEED = {"start_rpm": 100.0, "stop_rpm": 20000.0, "points": 400}


def _drawn(value: Any) -> Figure:
    fig = Figure(figsize=render.FIGURE_SIZE_IN, layout="constrained")
    render.PLOTTERS[type(value).__name__](value, fig)
    FigureCanvasAgg(fig).draw()
    return fig


def _legend_covers_nothing(fig: Figure) -> None:
    (legend,) = fig.legends
    box = legend.get_window_extent()
    for ax in fig.axes:
        assert not box.overlaps(ax.get_window_extent()), "the legend lies over a plot"


@pytest.fixture
def afc(client: TestClient) -> AfcResponse:
    body = client.post("/v1/afc", json={"system": VERTICAL_SYSTEM, "speed": SPEED}).json()
    return AfcResponse.model_validate(body)


def test_afc_plot_names_every_event_and_keeps_the_legend_off_the_curves(afc: AfcResponse) -> None:
    kinds = [e.kind for e in afc.events]
    assert kinds.count("hopf") >= 2  # the case the complaint was about: Hopf lines unlabelled
    fig = _drawn(afc)
    _legend_covers_nothing(fig)
    labels = " ".join(t.get_text() for t in fig.axes[0].texts)
    for event in afc.events:
        assert f"{render.EVENT_NAMES[event.kind]} {event.speed_rpm:.0f}" in labels
    assert "_" not in labels  # no raw names (neimark_sacker)


def test_stability_plot_keeps_the_legend_off_the_curves(client: TestClient) -> None:
    body = client.post("/v1/stability", json={"system": VERTICAL_SYSTEM, "speed": SPEED}).json()
    _legend_covers_nothing(_drawn(StabilityResponse.model_validate(body)))


def test_close_events_share_one_label_far_ones_do_not() -> None:
    events = [EventOut(kind="fold", speed_rpm=864.0), EventOut(kind="hopf", speed_rpm=883.0),
              EventOut(kind="neimark_sacker", speed_rpm=16066.0)]  # fmt: skip
    # span 20000 rpm: 19 rpm apart share a label; 15000 rpm apart do not
    assert render.event_labels(events, 20000.0) == [
        (864.0, "fold 864, Hopf 883 rpm"),
        (16066.0, "Neimark–Sacker 16066 rpm"),
    ]
    # on a 200 rpm axis the first two are far apart (19 rpm > 5 % of 200)
    assert len(render.event_labels(events[:2], 200.0)) == 2
