"""Complete amplitude–frequency characteristic of a loaded (horizontal) rotor.

Harmonic balance (:func:`rjcalc.hbm.hbm_afc`) gives the synchronous unbalance orbit and its
Floquet stability over the whole range, through folds. Where that orbit is unstable (beyond a
Neimark–Sacker point: oil whirl / oil whip) the machine shows a quasi-periodic motion that no
periodic method represents; there the response comes from time integration of the full
equations (:func:`rjcalc.transient.stepped_run`), run up and run down through a sample of the
requested speeds so that a whirl persisting below its onset on run-down (hysteresis) is seen
(docs/methods.md; issue 3 item 4).

What a user sees (``run_up``/``run_down``, :class:`.result.Run`):

* on a stable part of the synchronous branch, its orbit at the requested speeds (harmonics
  interpolated between continuation points, then corrected by Newton's method: exact HBM);
  at a fold the run-up stays on the first branch segment that covers the speed and the
  run-down on the last one, i.e. each jumps where its segment ends;
* on an unstable part, the steady amplitudes of the transient sweep at the sampled speeds
  (:data:`WHIRL_SAMPLES` at most per sweep; the speeds in between are not reported).

The run-down also probes :data:`HYSTERESIS_PROBES` requested speeds below the lowest onset.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..branches import AfcBranch
from ..errors import InputError
from ..hbm.aft import FourierBasis, orbit_measures
from ..hbm.balance import (
    HarmonicBalance,
    HbmAfc,
    HbmBranch,
    HbmEvent,
    hbm_afc,
    newton,
    reference_force,
)
from ..model import System
from ..transient.runs import SteppedRun, stepped_run
from .result import AfcResult, Event, Run, build_zones, onset_and_extinction

#: Largest number of speeds integrated in time per sweep direction in unstable regions.
WHIRL_SAMPLES = 8
#: Requested speeds below the lowest onset probed on run-down for a persisting whirl.
HYSTERESIS_PROBES = 3
#: Relative tolerance at which a branch end point counts as covering a requested speed.
GRID_RTOL = 1e-9
#: Default transient run per speed (revolutions, analysed last revolutions).
REVOLUTIONS = 80
STEADY_REVOLUTIONS = 20


@dataclass(frozen=True)
class LoadedDetails:
    """What the loaded-rotor AFC computed besides its :class:`.result.AfcResult`:
    hbm: the harmonic-balance result (harmonics, samples, truncation change, its events with
    their whirl frequencies); up / down: the transient runs beyond the onset (None when nothing
    is unstable or no speed was integrated)."""

    hbm: HbmAfc
    up: SteppedRun | None
    down: SteppedRun | None


def _segments(speeds: np.ndarray) -> list[slice]:
    """Pieces of a branch on which the speed increases (arclength order)."""
    turns = np.flatnonzero(np.diff(np.sign(np.diff(speeds))) != 0) + 1
    edges = [0, *turns.tolist(), speeds.size - 1]
    return [slice(a, b + 1) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]


def _on_branch(
    branch: HbmBranch, speeds: np.ndarray, last: bool, problem: HarmonicBalance | None = None
) -> dict[str, np.ndarray]:
    """Branch values at ``speeds`` (S,) on the first (``last=False``) or last segment covering
    each speed; NaN where none covers it. With ``problem`` (the HBM problem of the branch) each
    orbit is corrected by Newton's method from the interpolated harmonics, so the amplitudes are
    the exact HBM solution at that speed (plain interpolation along a coarse branch errs by
    percents on a curved response); without, or where Newton fails, they are interpolated.
    ``stable``: the interpolated largest Floquet real part is negative (it is continuous along
    the branch and changes sign between the two points that bracket a stability change)."""
    names = ("rotor_amplitude", "journal_amplitude", "support_amplitude", "eccentricity_ratio")
    out = {k: np.full(speeds.size, np.nan) for k in names}
    out["stable"] = np.zeros(speeds.size, bool)
    done = np.zeros(speeds.size, bool)
    segments = _segments(branch.speeds)
    for seg in reversed(segments) if last else segments:
        w = branch.speeds[seg]
        order = np.argsort(w)
        w = w[order]
        # the branch's end points are the grid's ends up to rounding (rpm <-> rad/s)
        take = ~done & (speeds >= w[0] * (1.0 - GRID_RTOL)) & (speeds <= w[-1] * (1.0 + GRID_RTOL))
        if not take.any():
            continue
        for k in names:
            out[k][take] = np.interp(speeds[take], w, getattr(branch, k)[seg][order])
        growth = np.interp(speeds[take], w, branch.growth_rate[seg][order])
        out["stable"][take] = growth < 0.0
        if problem is not None:
            coeffs = branch.coefficients[seg][order]
            for i in np.flatnonzero(take):
                _correct(problem, w, coeffs, float(speeds[i]), out, int(i))
        done |= take
    return out


def _correct(
    problem: HarmonicBalance,
    w: np.ndarray,
    coeffs: np.ndarray,
    omega: float,
    out: dict[str, np.ndarray],
    i: int,
) -> None:
    """Newton-correct the orbit at ``omega`` from the harmonics interpolated between the branch
    points ``w`` (m,) with ``coeffs`` (m, P, 2N) [m]; write its measures into ``out[...][i]``."""
    c = problem.clearance
    k = int(np.clip(np.searchsorted(w, omega), 1, w.size - 1)) if w.size > 1 else 0
    if w.size > 1:
        t = (omega - w[k - 1]) / (w[k] - w[k - 1])
        guess = (1.0 - t) * coeffs[k - 1] + t * coeffs[k]
    else:
        guess = coeffs[0]
    result = newton(problem, guess.ravel() / c, omega)
    if not result.converged:
        return
    shape = (1, problem.basis.size, problem.n_coords)
    m = orbit_measures(problem.system, problem.basis, result.u.reshape(shape) * c)
    for name, key in (
        ("rotor_amplitude", "rotor"),
        ("journal_amplitude", "journal"),
        ("support_amplitude", "support"),
        ("eccentricity_ratio", "eccentricity"),
    ):
        out[name][i] = m[key][0]


def _sync_response(
    hbm: HbmAfc, speeds: np.ndarray, last: bool, problem: HarmonicBalance
) -> dict[str, np.ndarray]:
    """The synchronous response at ``speeds`` from the first branch that covers each."""
    merged: dict[str, np.ndarray] | None = None
    for branch in hbm.branches:
        vals = _on_branch(branch, speeds, last, problem)
        if merged is None:
            merged = vals
            continue
        free = np.isnan(merged["rotor_amplitude"])
        for k, v in vals.items():
            merged[k][free] = v[free]
    if merged is None:
        nan = np.full(speeds.size, np.nan)
        merged = {
            k: nan.copy()
            for k in (
                "rotor_amplitude",
                "journal_amplitude",
                "support_amplitude",
                "eccentricity_ratio",
            )
        }
        merged["stable"] = np.zeros(speeds.size, bool)
    return merged


def _sample(speeds: np.ndarray, count: int) -> np.ndarray:
    """At most ``count`` of ``speeds`` (sorted), evenly spread, ends included."""
    if speeds.size <= count:
        return speeds
    sample: np.ndarray = speeds[
        np.unique(np.linspace(0, speeds.size - 1, count).round().astype(int))
    ]
    return sample


def _response(speeds: np.ndarray, sync: dict[str, np.ndarray], run: SteppedRun | None) -> Run:
    """Stable synchronous points plus the transient points of ``run``, in ascending speed."""
    keep = sync["stable"] & np.isfinite(sync["rotor_amplitude"])
    columns = {
        "speeds": speeds[keep],
        "rotor_amplitude": sync["rotor_amplitude"][keep],
        "journal_amplitude": sync["journal_amplitude"][keep],
        "support_amplitude": sync["support_amplitude"][keep],
        "eccentricity_ratio": sync["eccentricity_ratio"][keep],
        "whirl_ratio": np.ones(keep.sum()),
        "regime": np.array(["synchronous"] * int(keep.sum()), dtype=object),
    }
    if run is not None:
        transient = {
            "speeds": run.speed,
            "rotor_amplitude": run.rotor_amplitude,
            "journal_amplitude": run.journal_amplitude,
            "support_amplitude": run.support_amplitude,
            "eccentricity_ratio": run.max_eccentricity_ratio,
            "whirl_ratio": np.where(run.regime == "self_excited", run.whirl_frequency_ratio, 1.0),
            "regime": run.regime.astype(object),
        }
        # a transient point replaces the synchronous one at the same speed
        dup = np.isin(columns["speeds"], run.speed)
        columns = {k: np.concatenate([v[~dup], transient[k]]) for k, v in columns.items()}
    order = np.argsort(columns["speeds"], kind="stable")
    return Run(**{k: v[order] for k, v in columns.items()})


def _whirl_branch(run: SteppedRun | None) -> AfcBranch | None:
    if run is None:
        return None
    hit = run.regime == "self_excited"
    if not hit.any():
        return None
    order = np.argsort(run.speed[hit])
    return AfcBranch(
        kind="whirl",
        speeds=run.speed[hit][order],
        rotor_amplitude=run.rotor_amplitude[hit][order],
        journal_amplitude=run.journal_amplitude[hit][order],
        support_amplitude=run.support_amplitude[hit][order],
        eccentricity_ratio=run.max_eccentricity_ratio[hit][order],
        whirl_ratio=run.whirl_frequency_ratio[hit][order],
        stable=np.ones(int(hit.sum()), bool),
        growth_rate=np.full(int(hit.sum()), np.nan),  # settled states: no exponents computed
    )


def loaded_afc(
    system: System,
    speeds: npt.ArrayLike,
    *,
    harmonics: int | None = None,
    samples: int | None = None,
    whirl_samples: int = WHIRL_SAMPLES,
    revolutions: int = REVOLUTIONS,
    steady_revolutions: int = STEADY_REVOLUTIONS,
) -> AfcResult:
    """AFC of a loaded rotor over ``speeds`` (S,) [rad/s]: HBM, plus time integration where the
    synchronous orbit is unstable (module docstring). ``harmonics``/``samples`` go to
    :func:`rjcalc.hbm.hbm_afc`; ``revolutions``/``steady_revolutions`` to the transient runs;
    ``whirl_samples = 0`` skips them (harmonic balance only: unstable parts are then missing
    from ``run_up``/``run_down``)."""
    if not isinstance(whirl_samples, int) or whirl_samples < 0:
        raise InputError("whirl_samples", f"must be an integer >= 0, got {whirl_samples!r}")
    speeds = np.sort(np.asarray(speeds, dtype=float).ravel())
    hbm = hbm_afc(system, speeds, harmonics=harmonics, samples=samples)
    # the problem hbm_afc solved (same truncation and residual scale), to correct orbits
    problem = HarmonicBalance(
        system, FourierBasis(hbm.harmonics, hbm.samples), reference_force(system, speeds[-1])
    )
    sync_up = _sync_response(hbm, speeds, last=False, problem=problem)
    sync_down = _sync_response(hbm, speeds, last=True, problem=problem)
    # unstable on the run-up path, or no periodic orbit at all (beyond a near-contact stop)
    unstable = ~sync_up["stable"]
    options = {"revolutions": revolutions, "steady_revolutions": steady_revolutions}
    up = down = None
    onset = None
    if unstable.any():
        # the stability change that precedes the first unstable grid speed
        onsets = [e.speed for e in hbm.events if e.kind in ("neimark_sacker", "period_doubling")]
        first = float(speeds[np.argmax(unstable)])
        onset = max((w for w in onsets if w <= first * (1 + GRID_RTOL)), default=first)
    if unstable.any() and whirl_samples > 0:
        hot = _sample(speeds[unstable], whirl_samples)
        up = stepped_run(system, hot, direction="up", **options)
        below = speeds[(speeds < hot[0]) & ~unstable][-HYSTERESIS_PROBES:]
        down = stepped_run(system, np.concatenate([below, hot]), direction="down", **options)
    run_up = _response(speeds, sync_up, up)
    run_down = _response(speeds, sync_down, down)
    whirl = _whirl_branch(up)
    branches = (*hbm.branches, *([whirl] if whirl is not None else []))
    events = tuple(Event(e.kind, e.speed, 0, _ratio(e)) for e in hbm.events)
    zones = build_zones(run_up, run_down, events)
    zone_onset, zone_extinction = onset_and_extinction(zones)
    message = (
        hbm.message
        if up is None or down is None
        else (
            f"{hbm.message}; beyond the onset: time integration at {up.speed.size} speeds "
            f"(run-up) and {down.speed.size} (run-down), {revolutions} revolutions each"
        )
    )
    change = "n/a" if hbm.truncation_change is None else f"{hbm.truncation_change:.2g}"
    notes = (
        f"harmonic balance with {hbm.harmonics} harmonics and {hbm.samples} AFT samples; "
        f"doubling both changed the amplitudes by {change} (relative); stability by Hill's method",
        "where the synchronous orbit is unstable the run-up/run-down show time integration of the "
        f"full equations at up to {whirl_samples} speeds per sweep "
        f"({revolutions} revolutions each); speeds in between are not reported",
    )
    return AfcResult(
        method="hbm",
        branches=branches,
        events=events,
        run_up=run_up,
        run_down=run_down,
        zones=tuple(zones),
        # where the run-up shows no self-excited motion (no time integration beyond the
        # onset, or a whirl not yet grown there) the onset is still the stability change
        onset=zone_onset if zone_onset is not None else onset,
        extinction=zone_extinction,
        notes=notes,
        status=hbm.status,
        message=message,
        details=LoadedDetails(hbm, up, down),
    )


def _ratio(event: HbmEvent) -> float | None:
    """Whirl ratio of a Neimark–Sacker or period-doubling event (None for a fold)."""
    return event.whirl_frequency / event.speed if event.whirl_frequency > 0.0 else None
