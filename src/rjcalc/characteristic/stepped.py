"""``method = "transient"``: the AFC by time integration alone.

A quasi-static run-up and run-down (:func:`rjcalc.transient.runs.stepped_run`): at each
requested speed the full nonlinear equations are integrated from the previous speed's end
state, and the steady window gives the amplitudes, the whirl frequency and the regime. No
solution branches: a transient run shows the attracting motion only. Zones come from the
common builder (:func:`.result.build_zones`); with no events, onset and extinction
are grid speeds, not refined.
"""

from __future__ import annotations

import numpy as np

from ..model import System
from ..transient.runs import SteppedRun, stepped_run
from .result import AfcResult, Run, build_zones, onset_and_extinction

NOTES = (
    "time integration of the full nonlinear equations at each speed, started from the "
    "previous speed's end state; onset/extinction are grid speeds, not refined",
    "no solution branches: a transient run shows the attracting motion only",
)


def stepped_afc(
    system: System, speeds: np.ndarray, *, revolutions: int, steady_revolutions: int
) -> AfcResult:
    """Run-up and run-down over ``speeds`` (S,) [rad/s], ``revolutions`` per speed of which the
    last ``steady_revolutions`` are analysed; ``details`` holds both :class:`SteppedRun`."""
    runs = {
        d: stepped_run(
            system,
            speeds,
            direction=d,
            revolutions=revolutions,
            steady_revolutions=steady_revolutions,
        )
        for d in ("up", "down")
    }
    up, down = _run(runs["up"]), _run(runs["down"])
    zones = build_zones(up, down, ())
    onset, extinction = onset_and_extinction(zones)
    return AfcResult(
        method="transient",
        branches=(),
        events=(),
        run_up=up,
        run_down=down,
        zones=tuple(zones),
        onset=onset,
        extinction=extinction,
        notes=NOTES,
        status=-1 if any(np.any(r.status < 0) for r in runs.values()) else 0,
        message=f"quasi-static run-up and run-down over {len(speeds)} speeds",
        details=runs,
    )


def _run(run: SteppedRun) -> Run:
    """A stepped run in ascending speed, as the other methods report runs."""
    order = np.argsort(run.speed)
    return Run(
        run.speed[order],
        run.rotor_amplitude[order],
        run.journal_amplitude[order],
        run.support_amplitude[order],
        run.max_eccentricity_ratio[order],
        run.whirl_frequency_ratio[order],
        run.regime[order].astype(object),
    )
