"""Complete amplitude–frequency characteristic of a loaded (horizontal) rotor.

Every state is computed, none sampled (docs/methods.md §5):

* **synchronous orbit** by harmonic balance (:func:`rjcalc.hbm.hbm_afc`), continued through
  folds, stability by Hill's method; at the requested speeds its harmonics are interpolated
  between continuation points and corrected by Newton's method (exact HBM);
* **whirl and whip** beyond each Neimark–Sacker point: the quasi-periodic tori of
  two-frequency harmonic balance (:mod:`.whirl_tori`), traced through folds and across the
  wall, stability by the quasi-periodic Hill method;
* **the whirl locked at half the spin** beyond each period-doubling point: period-2 orbits
  (:func:`.seeded.period_doubled_family`);
* **run-up and run-down** follow them by continuity (:func:`.walk.walk`): synchronous while
  stable, the stable whirl nearest in eccentricity when it is lost, the whirl kept while it
  stays stable (hysteresis), the nearest wall end where the motion runs into the wall;
* **where a sweep still shows no stable state**: first the whirl torus carried from the
  unloaded twin (:func:`.whirl_tori.unloaded_twin_start`), then, at up to ``whirl_samples``
  speeds per sweep, time integration to a settled state (:func:`rjcalc.transient.settle`)
  whose motion seeds a family (:mod:`.seeded`) or, failing that, gives that speed its values.
  The notes say which method produced which states.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .. import progress
from ..branches import AfcBranch
from ..errors import InputError, RjcalcError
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
from ..model import System, speed_text
from ..transient.integrate import TransientResult
from ..transient.settled import SettledRun, settle
from .result import AfcResult, Event, Run, build_zones, onset_and_extinction
from .seeded import period_doubled_family, periodic_family, torus_family
from .walk import OrbitBranch, family_branch, sweep_response, walk
from .whirl_orbits import START_HARMONICS, WhirlFamily, traced_family
from .whirl_tori import torus_families, torus_problem, unloaded_twin_start

#: Largest number of speeds per sweep integrated in time (to a settled state) where no stable
#: orbit or torus is found.
WHIRL_SAMPLES = 3
#: What ``whirl_samples = 0`` gives.
NO_SEARCH_NOTE = (
    "whirl_samples = 0: the synchronous orbit only, no search for self-excited states; where "
    "it is unstable no state is shown"
)
#: A Neimark–Sacker point whose whirl ratio is this close to 1/2 also starts a period-2 family.
NEAR_HALF = 1e-3
#: Relative tolerance at which a branch end point counts as covering a requested speed.
GRID_RTOL = 1e-9
#: Default cap of revolutions of each of those time integrations ...
REVOLUTIONS = 4000
#: ... integrated in chunks of this many (fewer when the cap is smaller) until settled.
SETTLE_CHUNK = 50
MIN_REVOLUTIONS = 20
_MEASURES = ("rotor_amplitude", "journal_amplitude", "support_amplitude", "eccentricity_ratio")


@dataclass(frozen=True)
class LoadedDetails:
    """What the loaded-rotor AFC computed besides its :class:`.result.AfcResult`:
    hbm: the harmonic-balance result (harmonics, samples, truncation change, its events with
    their whirl frequencies); tori: the whirl/whip families born at its Neimark–Sacker
    points."""

    hbm: HbmAfc
    tori: tuple[WhirlFamily, ...]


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
            corrected = {
                int(i): _correct(problem, w, coeffs, float(speeds[i])) for i in np.flatnonzero(take)
            }
            _write_measures(problem, {i: u for i, u in corrected.items() if u is not None}, out)
        done |= take
    return out


def _correct(
    problem: HarmonicBalance, w: np.ndarray, coeffs: np.ndarray, omega: float
) -> np.ndarray | None:
    """The orbit (P 2N,) [scaled] at ``omega``, Newton-corrected from the harmonics interpolated
    between the branch points ``w`` (m,) with ``coeffs`` (m, P, 2N) [m]; None if Newton fails."""
    c = problem.clearance
    k = int(np.clip(np.searchsorted(w, omega), 1, w.size - 1)) if w.size > 1 else 0
    if w.size > 1:
        t = (omega - w[k - 1]) / (w[k] - w[k - 1])
        guess = (1.0 - t) * coeffs[k - 1] + t * coeffs[k]
    else:
        guess = coeffs[0]
    result = newton(problem, guess.ravel() / c, omega)
    return result.u if result.converged else None


def _write_measures(
    problem: HarmonicBalance, orbits: dict[int, np.ndarray], out: dict[str, np.ndarray]
) -> None:
    """The measures of the corrected ``orbits`` (index -> scaled orbit), evaluated together,
    into ``out[...][index]``."""
    if not orbits:
        return
    index = np.fromiter(orbits, int)
    shape = (index.size, problem.basis.size, problem.n_coords)
    u = np.stack(list(orbits.values())).reshape(shape) * problem.clearance
    m = orbit_measures(problem.system, problem.basis, u)
    for name, key in (
        ("rotor_amplitude", "rotor"),
        ("journal_amplitude", "journal"),
        ("support_amplitude", "support"),
        ("eccentricity_ratio", "eccentricity"),
    ):
        out[name][index] = m[key]


def _grid_branches(
    branches: list[HbmBranch], speeds: npt.NDArray[np.float64], problem: HarmonicBalance
) -> list[OrbitBranch]:
    """Each harmonic-balance branch (solved by ``problem``) on the requested speeds
    (:func:`_on_branch`, orbits corrected by Newton's method): its pieces between folds in
    arclength order, each piece's covered speeds in its direction, as an
    :class:`.walk.OrbitBranch` of the same kind and whirl ratio for :func:`.walk.walk`."""
    out = []
    for branch in branches:
        columns: dict[str, list[npt.NDArray[np.generic]]] = {
            k: [] for k in (*_MEASURES, "stable", "grid", "segment", "growth_rate")
        }
        for number, seg in enumerate(_segments(branch.speeds)):
            w = branch.speeds[seg]
            order = np.argsort(w)
            inside = np.flatnonzero(
                (speeds >= w[order[0]] * (1.0 - GRID_RTOL))
                & (speeds <= w[order[-1]] * (1.0 + GRID_RTOL))
            )
            if w[-1] < w[0]:
                inside = inside[::-1]
            piece = _piece(branch, seg, speeds[inside], problem)
            for key in (*_MEASURES, "stable", "growth_rate"):
                columns[key].append(piece[key])
            columns["grid"].append(inside)
            columns["segment"].append(np.full(inside.size, number))
        merged = {k: np.concatenate(v) if v else np.zeros(0) for k, v in columns.items()}
        grid = merged["grid"].astype(int)
        out.append(
            OrbitBranch(
                branch.kind,
                speeds[grid],
                merged["rotor_amplitude"],
                merged["journal_amplitude"],
                merged["support_amplitude"],
                merged["eccentricity_ratio"],
                np.full(grid.size, branch.whirl_ratio[0] if branch.whirl_ratio.size else 1.0),
                merged["stable"].astype(bool),
                fold=np.zeros(grid.size, bool),
                grid=grid,
                segment=merged["segment"].astype(int),
                growth_rate=merged["growth_rate"],
                status=0,
                message="",
            )
        )
    return out


def _piece(
    branch: HbmBranch, seg: slice, at: npt.NDArray[np.float64], problem: HarmonicBalance
) -> dict[str, npt.NDArray[np.float64]]:
    """Measures, growth rate and stability of the piece ``seg`` of ``branch`` at the speeds
    ``at`` (:func:`_on_branch` on that piece alone)."""
    piece = HbmBranch(
        kind=branch.kind,
        speeds=branch.speeds[seg],
        rotor_amplitude=branch.rotor_amplitude[seg],
        journal_amplitude=branch.journal_amplitude[seg],
        support_amplitude=branch.support_amplitude[seg],
        eccentricity_ratio=branch.eccentricity_ratio[seg],
        whirl_ratio=branch.whirl_ratio[seg],
        stable=branch.stable[seg],
        growth_rate=branch.growth_rate[seg],
        coefficients=branch.coefficients[seg],
    )
    values = _on_branch(piece, at, last=False, problem=problem)
    w = piece.speeds
    order = np.argsort(w)
    values["growth_rate"] = np.interp(at, w[order], piece.growth_rate[order])
    return values


def _unresolved(
    branches: list[OrbitBranch], shown: list[tuple[int, int] | None], excited: npt.NDArray[np.bool_]
) -> npt.NDArray[np.bool_]:
    """Speeds at which a sweep shows no stable state: nothing, or an unstable orbit that is
    not a wall end (the walk's last resort)."""
    out = np.zeros(len(shown), bool)
    for i, point in enumerate(shown):
        if point is None:
            out[i] = True
            continue
        branch = branches[point[0]]
        out[i] = excited[i] and not branch.stable[point[1]] and point[1] not in branch.wall_ends
    return out


@dataclass
class _Sweep:
    """One sweep's walk through the branches, the speeds at which it integrated in time and
    the settled integrations that seeded no family (their values are those speeds' states)."""

    direction: str
    order: npt.NDArray[np.int_]
    shown: list[tuple[int, int] | None] = field(default_factory=list)
    excited: npt.NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, bool))
    tried: set[int] = field(default_factory=set)
    integrated: dict[int, TransientResult] = field(default_factory=dict)


def _seed(
    system: System, run: SettledRun, speeds: npt.NDArray[np.float64]
) -> tuple[list[AfcBranch], list[OrbitBranch], str] | None:
    """The family through a settled motion (:mod:`.seeded`): its reported branches, its
    branches on the grid and a note; None if none is found."""
    result = run.result
    if run.kind == "periodic":
        found = periodic_family(system, result, run.period_revolutions, speeds)
        if found is None:
            return None
        branch, problem, change = found
        what = "synchronous orbit" if problem.period == 1 else f"period-{problem.period} whirl"
        note = (
            f"{what} found by time integration at {speed_text(result.speed)}, continued by "
            f"harmonic balance ({problem.basis.harmonics} harmonics of omega/{problem.period}; "
            f"{_doubling(change, 'them')}), stability by Hill's method"
        )
        return [branch], _grid_branches([branch], speeds, problem), note
    if run.kind == "quasi_periodic":
        family = torus_family(system, result, speeds)
        if family is None:
            return None
        note = (
            f"whirl torus found by time integration at {speed_text(result.speed)}, traced by "
            "two-frequency harmonic balance"
        )
        torus = family_branch(family)
        return [torus], [torus], note
    return None


def _period_doubled(
    system: System,
    hbm: HbmAfc,
    speeds: npt.NDArray[np.float64],
    branches: list[OrbitBranch],
    reported: list[AfcBranch],
) -> list[str]:
    """The period-2 families born at the period-doubling points of ``hbm``, and at its
    Neimark–Sacker points whose whirl ratio is within :data:`NEAR_HALF` of 1/2 (a whirl born
    there locks at half the spin: a rigid rotor in short bearings)
    (:func:`.seeded.period_doubled_family`), added to ``branches`` (on the grid) and
    ``reported``; notes on what was found."""
    notes = []
    for event in hbm.events:
        near_half = abs(event.whirl_frequency / event.speed - 0.5) < NEAR_HALF
        if not (event.kind == "period_doubling" or (event.kind == "neimark_sacker" and near_half)):
            continue
        where = speed_text(event.speed)
        try:
            found = period_doubled_family(system, hbm, event.speed, speeds)
        except (RjcalcError, np.linalg.LinAlgError) as exc:
            notes.append(f"the period-2 search from {where} failed ({exc})")
            continue
        if found is None:
            if event.kind == "period_doubling":  # a near-half whirl may just not lock
                notes.append(f"no period-2 orbit found from {where}")
            continue
        branch, problem, change = found
        reported.append(branch)
        branches += _grid_branches([branch], speeds, problem)
        what = "period doubling" if event.kind == "period_doubling" else "Neimark–Sacker point"
        notes.append(
            f"whirl locked at half the spin from the {what} at {where}: period-2 "
            f"orbits by harmonic balance ({problem.basis.harmonics} harmonics of omega/2; "
            f"{_doubling(change, 'them')}), stability by Hill's method"
        )
    return notes


def _walked(branches: list[OrbitBranch], sweep: _Sweep, speeds: npt.NDArray[np.float64]) -> None:
    sweep.shown, sweep.excited = walk(branches, sweep.order, speeds)


def _from_twin(
    system: System,
    speeds: npt.NDArray[np.float64],
    branches: list[OrbitBranch],
    reported: list[AfcBranch],
    sweeps: list[_Sweep],
) -> list[str]:
    """Where a sweep shows no stable state: the whirl torus carried from the unloaded twin
    (:func:`.whirl_tori.unloaded_twin_start`) at the highest such speed, traced, added to
    ``branches``/``reported`` and the sweeps walked again. Returns notes."""
    todo = np.zeros(speeds.size, bool)
    for sweep in sweeps:
        todo |= _unresolved(branches, sweep.shown, sweep.excited)
    if not todo.any():
        return []
    omega = float(speeds[np.flatnonzero(todo)[-1]])
    try:
        start = unloaded_twin_start(system, omega, speeds)
        if start is None:
            return [f"no whirl torus reached from the unloaded twin at {speed_text(omega)}"]
        problem = torus_problem(system, START_HARMONICS, float(speeds[-1]))
        family = traced_family(problem, *start, speeds)
    except (RjcalcError, np.linalg.LinAlgError) as exc:
        return [f"the whirl search from the unloaded twin failed ({exc})"]
    if family is None:
        return [f"the whirl torus from the unloaded twin at {speed_text(omega)} has no point"]
    branch = family_branch(family)
    reported.append(branch)
    branches.append(branch)
    for sweep in sweeps:
        _walked(branches, sweep, speeds)
    return [
        f"whirl torus carried from the unloaded twin's whirl at {speed_text(start[0])} by a "
        f"homotopy in the static load (lattice order {family.harmonics}; "
        f"{_doubling(family.truncation_change, 'it')})"
    ]


def _resolve(
    system: System,
    speeds: npt.NDArray[np.float64],
    branches: list[OrbitBranch],
    reported: list[AfcBranch],
    sweeps: list[_Sweep],
    samples: int,
    revolutions: int,
) -> list[str]:
    """Settled time integrations where a sweep shows no stable state, at most ``samples`` per
    sweep, each at the first such speed in sweep order: the family through each settled
    motion is added to ``branches``/``reported`` and the sweeps walked again; a motion that
    seeds none gives that speed its values directly. Returns notes."""
    notes: list[str] = []
    for number, sweep in enumerate(sweeps):
        for sample in range(samples):
            progress.step(number * samples + sample)
            todo = _unresolved(branches, sweep.shown, sweep.excited)
            todo[list(sweep.tried)] = False
            pending = [int(i) for i in sweep.order if todo[i]]
            if not pending:
                break
            i = pending[0]
            sweep.tried.add(i)
            chunk = min(SETTLE_CHUNK, revolutions)
            run = settle(
                system, float(speeds[i]), chunk_revolutions=chunk, max_revolutions=revolutions
            )
            seeded = _seed(system, run, speeds) if run.settled else None
            if seeded is None:
                where = f"{sweep.direction}: time integration at {speed_text(float(speeds[i]))}"
                if run.settled:  # its values are that speed's state
                    sweep.integrated[i] = run.result
                    notes.append(f"{where} settled in {run.revolutions} revolutions")
                else:  # a motion still changing is no state to show
                    notes.append(f"{where} not settled in {run.revolutions} revolutions")
                continue
            reported += seeded[0]
            branches += seeded[1]
            notes.append(seeded[2])
            for other in sweeps:
                _walked(branches, other, speeds)
    return notes


def _run(branches: list[OrbitBranch], speeds: npt.NDArray[np.float64], sweep: _Sweep) -> Run:
    """The sweep's :class:`.result.Run`: the walk's points, the direct integrations over
    them, and no amplitudes where no stable state was found."""
    run = sweep_response(branches, speeds, sweep.shown, sweep.excited)
    missing = _unresolved(branches, sweep.shown, sweep.excited)
    columns = {
        "rotor_amplitude": run.rotor_amplitude.copy(),
        "journal_amplitude": run.journal_amplitude.copy(),
        "support_amplitude": run.support_amplitude.copy(),
        "eccentricity_ratio": run.eccentricity_ratio.copy(),
        "whirl_ratio": run.whirl_ratio.copy(),
    }
    regime, excited = run.regime.copy(), run.excited.copy()
    for values in columns.values():
        values[missing] = np.nan
    for i, result in sweep.integrated.items():
        columns["rotor_amplitude"][i] = result.rotor_amplitude
        columns["journal_amplitude"][i] = result.journal_amplitude
        columns["support_amplitude"][i] = result.support_amplitude
        columns["eccentricity_ratio"][i] = result.max_eccentricity_ratio
        whirling = result.regime == "self_excited"
        columns["whirl_ratio"][i] = result.whirl_frequency_ratio if whirling else 1.0
        regime[i], excited[i] = result.regime, result.regime != "synchronous"
    return Run(
        run.speeds, regime=regime, self_excited=excited, whirl_floor=run.whirl_floor, **columns
    )


def loaded_afc(
    system: System,
    speeds: npt.ArrayLike,
    *,
    harmonics: int | None = None,
    samples: int | None = None,
    whirl_samples: int = WHIRL_SAMPLES,
    revolutions: int = REVOLUTIONS,
) -> AfcResult:
    """AFC of a loaded rotor over ``speeds`` (S,) [rad/s] (module docstring).
    ``harmonics``/``samples`` go to :func:`rjcalc.hbm.hbm_afc`; ``whirl_samples`` bounds the
    speeds per sweep integrated in time where no stable state is found, ``revolutions`` the
    revolutions of each; ``whirl_samples = 0`` searches no self-excited state at all (the
    synchronous orbit only: where it is unstable there are no amplitudes)."""
    if not isinstance(whirl_samples, int) or whirl_samples < 0:
        raise InputError("whirl_samples", f"must be an integer >= 0, got {whirl_samples!r}")
    if not isinstance(revolutions, int) or revolutions < MIN_REVOLUTIONS:
        raise InputError("revolutions", f"must be an integer >= {MIN_REVOLUTIONS}")
    speeds = np.sort(np.asarray(speeds, dtype=float).ravel())
    hbm = hbm_afc(system, speeds, harmonics=harmonics, samples=samples)
    # the problem hbm_afc solved (same truncation and residual scale), to correct orbits
    problem = HarmonicBalance(
        system, FourierBasis(hbm.harmonics, hbm.samples), reference_force(system, speeds[-1])
    )
    with progress.phase("synchronous orbit on the requested speeds", 1):
        branches = _grid_branches(hbm.branches, speeds, problem)
    search = whirl_samples > 0
    with progress.phase("whirl search: tori from the Neimark-Sacker points", speeds.size):
        tori, failed = torus_families(system, hbm, speeds) if search else ([], [])
    branches += [family_branch(f) for f in tori]
    reported: list[AfcBranch] = [*hbm.branches, *branches[len(hbm.branches) :]]
    with progress.phase("whirl search: period doubling", speeds.size):
        locked = _period_doubled(system, hbm, speeds, branches, reported) if search else []
    index = np.arange(speeds.size)
    sweeps = [_Sweep("run-up", index), _Sweep("run-down", index[::-1])]
    for sweep in sweeps:
        _walked(branches, sweep, speeds)
    with progress.phase("whirl search: from the unloaded rotor's whirl", speeds.size):
        twin = _from_twin(system, speeds, branches, reported, sweeps) if search else []
    with progress.phase("time integration where no stable state is known", 2 * whirl_samples):
        seeded = _resolve(system, speeds, branches, reported, sweeps, whirl_samples, revolutions)
    if not search:
        seeded.append(NO_SEARCH_NOTE)
    run_up, run_down = (_run(branches, speeds, sweep) for sweep in sweeps)
    events = [Event(e.kind, e.speed, 0, _ratio(e)) for e in hbm.events]
    for k, branch in enumerate(reported):  # the folds of the traced whirl tori
        if isinstance(branch, OrbitBranch):
            events += [Event("fold", float(w), k) for w in branch.speeds[branch.fold]]
    events.sort(key=lambda e: e.speed)
    zones = build_zones(run_up, run_down, events)
    onset, extinction = onset_and_extinction(zones)
    if onset is None:  # no zone shown: the onset is still the stability change
        onset = next((e.speed for e in hbm.events if e.kind == "neimark_sacker"), None)
    missing = [
        f"{sweep.direction}: no stable state found at {n} speeds (no amplitudes there)"
        for sweep, run in zip(sweeps, (run_up, run_down), strict=True)
        if (n := int(np.sum(np.isnan(run.rotor_amplitude))))
    ]
    return AfcResult(
        method="hbm",
        branches=tuple(reported),
        events=tuple(events),
        run_up=run_up,
        run_down=run_down,
        zones=tuple(zones),
        onset=onset,
        extinction=extinction,
        notes=(
            _hbm_note(hbm),
            *_torus_notes(tori, failed, hbm),
            *locked,
            *twin,
            *seeded,
            *missing,
        ),
        status=hbm.status,
        message=hbm.message,
        details=LoadedDetails(hbm, tuple(tori)),
    )


def _hbm_note(hbm: HbmAfc) -> str:
    change = "n/a" if hbm.truncation_change is None else f"{hbm.truncation_change:.2g}"
    return (
        f"synchronous orbit: harmonic balance with {hbm.harmonics} harmonics and {hbm.samples} "
        f"AFT samples; doubling both changed the amplitudes by {change} (relative); stability "
        "by Hill's method"
    )


def _torus_notes(tori: list[WhirlFamily], failed: list[str], hbm: HbmAfc) -> list[str]:
    """What the whirl search covered and found."""
    if not any(e.kind == "neimark_sacker" for e in hbm.events):
        return []
    notes = [
        "whirl/whip searched from every Neimark–Sacker point of the synchronous orbit, and "
        "beyond each wall end of a family born there"
    ]
    if tori:
        orders = "/".join(map(str, sorted({f.harmonics for f in tori})))
        change = max(f.truncation_change for f in tori)
        notes.append(
            "whirl/whip: quasi-periodic tori by two-frequency harmonic balance (lattice order "
            f"{orders}; {_doubling(change, 'it')}), stability by the "
            "quasi-periodic Hill method"
        )
    notes += [f"a whirl search failed ({reason})" for reason in failed]
    return notes


def _doubling(change: float, it: str) -> str:
    """What the truncation check found: the relative change of the amplitudes when the
    truncation is doubled, or that the doubled problem lost an orbit (inf)."""
    if np.isfinite(change):
        return f"doubling {it} changes the amplitudes by {change:.2g}"
    return (
        f"not verified: doubling {it} lost an orbit at a check point (near the 1:2 resonance or "
        "the wall, where the series converges slowly)"
    )


def _ratio(event: HbmEvent) -> float | None:
    """Whirl ratio of a Neimark–Sacker or period-doubling event (None for a fold)."""
    return event.whirl_frequency / event.speed if event.whirl_frequency > 0.0 else None
