"""The study numbers of an AFC (rjcalc.characteristic.summary) and the band constraint
(rjcalc.studies.constraints), on hand-made results whose answers follow from the definitions."""

from __future__ import annotations

import numpy as np
import pytest

from rjcalc.branches import AfcBranch
from rjcalc.characteristic.result import AfcResult, Event, Run, Zone
from rjcalc.characteristic.summary import summarise
from rjcalc.studies.constraints import band_overlap

CLEARANCE = 60e-6


def _branch(kind: str, eps: list[float], stable: list[bool]) -> AfcBranch:
    n = len(eps)
    amplitude = np.linspace(1e-6, 2e-6, n)
    return AfcBranch(
        kind, np.linspace(100.0, 200.0, n), amplitude, amplitude, amplitude / 2,
        np.array(eps), np.ones(n), np.array(stable), np.where(stable, -1.0, 1.0),
    )  # fmt: skip


def _result(
    branches: list[AfcBranch], zones: list[Zone], runs: bool = False, onset: float | None = None
) -> AfcResult:
    run = None
    if runs:
        run = Run(
            np.array([100.0, 150.0]), np.array([3e-6, np.nan]), np.array([3e-6, np.nan]),
            np.array([1e-6, 4e-6]), np.array([0.2, np.nan]), np.ones(2),
            np.array(["synchronous", "near_contact"], dtype=object),
        )  # fmt: skip
    if onset is None and zones:
        onset = min(z.onset for z in zones if z.onset is not None)
    events = () if onset is None else (Event("neimark_sacker", onset, 0, 0.47),)
    return AfcResult("hbm", tuple(branches), events, run, run, tuple(zones), onset, None, (), 0, "")


SYNC = _branch("synchronous", [0.3, 0.76, 0.5], [True, True, False])
ZONE = Zone(150.0, 160.0, 0.45, 0.48, 1e-5, 150.0, 140.0)


def test_largest_eccentricity_is_over_stable_points_and_unknown_without_the_whirl() -> None:
    # jeffcott-oil-whip whirls at 1.5 mm beyond its onset while its synchronous branch peaks at
    # eps 0.76: with a zone and no stable whirl branch the largest eccentricity is unknown
    alone = summarise(_result([SYNC], []), CLEARANCE)
    assert alone.max_eccentricity_ratio == 0.76  # the unstable 0.5 point does not count
    assert alone.min_film_thickness == pytest.approx(CLEARANCE * 0.24, rel=1e-15)
    unknown = summarise(_result([SYNC], [ZONE]), CLEARANCE)
    assert unknown.max_eccentricity_ratio is None and unknown.min_film_thickness is None
    whirl = _branch("whirl", [0.9, 0.95], [True, True])
    both = summarise(_result([SYNC, whirl], [ZONE]), CLEARANCE)
    assert both.max_eccentricity_ratio == 0.95
    assert both.onset_whirl_ratio == 0.45  # the zone the run-up enters at the onset
    # an onset with no zone (harmonic balance without time integration beyond it): the whirl
    # is not given, so the eccentricity is unknown; the whirl ratio is the onset event's
    onset_only = summarise(_result([SYNC], [], onset=120.0), CLEARANCE)
    assert onset_only.max_eccentricity_ratio is None
    assert onset_only.onset_whirl_ratio == 0.47


def test_peaks_come_from_the_runs_when_there_are_runs() -> None:
    without = summarise(_result([SYNC], []), CLEARANCE)
    assert without.peak_rotor_amplitude == pytest.approx(1.5e-6)  # stable points 1e-6, 1.5e-6
    with_runs = summarise(_result([SYNC], [], runs=True), CLEARANCE)
    assert with_runs.peak_rotor_amplitude == 3e-6  # NaN (no bounded motion) is skipped
    assert with_runs.peak_support_amplitude == 4e-6


@pytest.mark.parametrize(
    ("zones", "covered", "violation"),
    [
        ([(0.0, 10.0)], 0.0, -10.0 / 100.0),  # nearest zone 10 below the band [20, 120]
        ([(30.0, 50.0)], 20.0, 20.0 / 100.0),  # inside: its length over the width
        ([(115.0, 300.0)], 5.0, 5.0 / 100.0),  # overlapping the top end
        ([(70.0, 70.0)], 2.0, 2.0 / 100.0),  # one grid speed counts one step
        ([], 0.0, -1.0),  # no zone at all: the gap is the width
    ],
)
def test_band_overlap(zones: list[tuple[float, float]], covered: float, violation: float) -> None:
    assert band_overlap(zones, (20.0, 120.0), 2.0) == pytest.approx((covered, violation))
