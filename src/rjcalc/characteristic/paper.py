"""``method = "paper"``: the paper's corrected estimator as an AFC result.

The equations, the equivalent model and the whirl orbits are in :mod:`.paper_model`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ..branches import AfcBranch
from ..errors import InputError
from ..film.forces import (
    ECCENTRICITY_LIMIT,
    NEAR_CONTACT_ECCENTRICITY,
)
from ..model import System, speed_text
from .paper_model import (
    BRANCH_POINTS,
    PAPER_FILM_MODEL,
    EquivalentModel,
    WhirlOrbits,
    branch_vertex,
    centred_eigenvalues,
    equivalent_model,
    monotone_pieces,
    solve_chi,
    synchronous_response,
    whirl_growth_rate,
    whirl_onset,
    whirl_orbits,
    whirl_stable,
)
from .result import AfcResult, Event, Run, build_zones, onset_and_extinction

# --- the result ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class PaperResult:
    """The paper's estimator over a speed range (``method = "paper"``).

    speeds (k,) [rad/s]; synchronous: the linear unbalance response; whirl: the self-excited
    branch sampled at the requested speeds, one :class:`~.result.AfcBranch` per piece on
    which the spin is monotone along the branch (stable: the centred journal's eigenvalues for
    the synchronous branch, rotating-frame eigenvalues for whirl orbits); events:
    ``(kind, speed)`` with kinds ``"hopf"`` (onset) and ``"fold"`` (turning points of the whirl
    branch), over the whole branch; onset: Hopf speed
    [rad/s] where the whirl branch meets the centre, or ``None``; onset_whirl_ratio;
    whirl_speed_range: ``(lowest, highest)`` spin [rad/s] at which a whirl orbit with
    ``chi <= ECCENTRICITY_LIMIT`` exists (highest ``inf`` without a Hopf point), or ``None``;
    zones: ``(start, end)`` [rad/s] runs of the requested speeds where the centred journal is
    linearly unstable (self-excited motion); run_up, run_down: :class:`PaperResponse`; model:
    the equivalent model used; notes; status (0 computed) and message.
    """

    speeds: np.ndarray
    synchronous: AfcBranch
    whirl: tuple[AfcBranch, ...]
    events: tuple[tuple[str, float], ...]
    onset: float | None
    onset_whirl_ratio: float | None
    whirl_speed_range: tuple[float, float] | None
    zones: tuple[tuple[float, float], ...]
    run_up: PaperResponse
    run_down: PaperResponse
    model: EquivalentModel
    notes: tuple[str, ...]
    status: int
    message: str
    method: str = field(default="paper")

    @property
    def branches(self) -> tuple[AfcBranch, ...]:
        return (self.synchronous, *self.whirl)


@dataclass(frozen=True)
class PaperResponse:
    """What a slow run-up or run-down would show, by the estimator, arrays (k,) in run order.

    speeds [rad/s]; rotor_amplitude, journal_amplitude, support_amplitude [m] (NaN where the
    estimator has no bounded orbit); eccentricity_ratio: largest ``|z_j - z_s|/C``; whirl_ratio:
    of the motion shown (the whirl orbit's when self-excited); regime: ``"synchronous"``,
    ``"self_excited"`` or ``"near_contact"``. Self-excited: a stable whirl orbit with the
    synchronous response superposed (radii add: the largest radius of two circular motions of
    different frequency). Rules: the rotor stays on the synchronous response while it is stable
    and takes a stable whirl orbit where it is not; once whirling it stays on a stable whirl
    orbit (the one nearest in amplitude) while one exists (hysteresis); with neither it is near
    contact.
    """

    speeds: np.ndarray
    rotor_amplitude: np.ndarray
    journal_amplitude: np.ndarray
    support_amplitude: np.ndarray
    eccentricity_ratio: np.ndarray
    whirl_ratio: np.ndarray
    regime: np.ndarray


#: Columns of a stable whirl orbit and of a response point, in this order.
_COLUMNS = ("rotor_amplitude", "journal_amplitude", "support_amplitude", "eccentricity_ratio")


def _stable_whirl_at(
    n: int, pieces: list[tuple[AfcBranch, np.ndarray]]
) -> list[list[tuple[float, ...]]]:
    """Per requested speed, the ``(rotor, journal, support, eccentricity, whirl ratio)`` of its
    stable whirl orbits."""
    found: list[list[tuple[float, ...]]] = [[] for _ in range(n)]
    for branch, index in pieces:
        ok = branch.stable
        columns = [getattr(branch, c)[ok].tolist() for c in (*_COLUMNS, "whirl_ratio")]
        for i, *orbit in zip(index[ok].tolist(), *columns, strict=True):
            found[i].append(tuple(orbit))  # plain floats: this loop runs once per speed
    return found


def _response(
    sync: AfcBranch, whirl: list[list[tuple[float, ...]]], descending: bool
) -> PaperResponse:
    order = np.argsort(sync.speeds)
    order = order[::-1] if descending else order
    state, previous = "synchronous", None
    rows, regime = [], []
    # plain floats and bools: this loop runs once per speed
    columns: list[list[float]] = np.column_stack([getattr(sync, c) for c in _COLUMNS]).tolist()
    stable: list[bool] = np.asarray(sync.stable, bool).tolist()
    for i in order.tolist():
        synchronous = columns[i]
        if whirl[i] and (state != "synchronous" or not stable[i]):
            # entering from the synchronous response: the smallest orbit; from contact: the
            # largest; already whirling: the orbit nearest in amplitude
            start = 0.0 if state == "synchronous" else np.inf
            target = start if previous is None else previous
            orbit = min(whirl[i], key=lambda amp: abs(amp[0] - target))
            state, previous = "self_excited", orbit[0]
            rows.append([w + v for w, v in zip(orbit[:4], synchronous, strict=True)] + [orbit[4]])
            regime.append(state)
        elif stable[i]:
            state, previous = "synchronous", None
            rows.append([*synchronous, 1.0])
            near = synchronous[3] >= NEAR_CONTACT_ECCENTRICITY  # the eccentricity column
            regime.append("near_contact" if near else "synchronous")
        else:
            state, previous = "near_contact", None
            rows.append([np.nan] * 5)
            regime.append(state)
    cols = np.array(rows, dtype=float).reshape(-1, 5).T
    return PaperResponse(
        sync.speeds[order], cols[0], cols[1], cols[2], cols[3], cols[4], regime=np.array(regime)
    )


_ASSUMPTIONS = (
    "fast estimator: the paper's eqs. (9)-(12), corrected (docs/physics.md §5, items 4-7)",
    "assumptions: massless journals, support mass m0 = 0, external damping k2 = 0, unloaded "
    "rotor, single-harmonic (circular) motions, whirl and unbalance response superposed",
    "synchronous branch: linear response about the centred journal (valid while the "
    "eccentricity ratio is small)",
)


def _synchronous_branch(model: EquivalentModel, speeds: np.ndarray) -> AfcBranch:
    rotor, relative, support = synchronous_response(model, speeds)
    growth = np.max(centred_eigenvalues(model, speeds).real, axis=1)
    return AfcBranch(
        kind="synchronous",
        speeds=speeds,
        rotor_amplitude=np.abs(rotor),
        journal_amplitude=np.abs(support + relative),
        support_amplitude=np.abs(support),
        eccentricity_ratio=np.abs(relative) / model.bearing.radial_clearance,
        whirl_ratio=np.ones_like(speeds),
        stable=growth < 0.0,
        growth_rate=growth,
    )


def _whirl_branch(model: EquivalentModel, orbits: WhirlOrbits) -> AfcBranch:
    return AfcBranch(
        kind="whirl",
        speeds=orbits.speed,
        rotor_amplitude=np.abs(orbits.rotor),
        journal_amplitude=np.abs(orbits.journal),
        support_amplitude=np.abs(orbits.support),
        eccentricity_ratio=orbits.chi,
        whirl_ratio=orbits.whirl / orbits.speed,
        stable=whirl_stable(model, orbits),
        growth_rate=whirl_growth_rate(model, orbits),
    )


def _sample_branch(
    model: EquivalentModel, grid: WhirlOrbits, speeds: np.ndarray
) -> tuple[list[tuple[WhirlOrbits, np.ndarray]], list[float]]:
    """Whirl orbits at the requested ``speeds`` per monotone piece, each with the indices of its
    speeds in ``speeds``, and the fold speeds."""
    finite = np.flatnonzero(np.isfinite(grid.speed))
    if finite.size < 2:
        return [], []
    chi, spin = grid.chi[finite], grid.speed[finite]
    pieces = monotone_pieces(spin)
    folds = [branch_vertex(chi, spin, p.stop - 1) for p in pieces[:-1]]
    sampled: list[tuple[WhirlOrbits, np.ndarray]] = []
    for piece in pieces:
        c, s = chi[piece], spin[piece]
        order = np.argsort(s)
        index = np.flatnonzero((speeds >= s.min()) & (speeds <= s.max()))
        if index.size == 0:
            continue
        inside = speeds[index]
        cell = np.clip(np.searchsorted(s[order], inside) - 1, 0, s.size - 2)
        lo, hi = order[cell], order[cell + 1]
        lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
        root = solve_chi(model, c[lo], c[hi], s[lo], s[hi], inside)
        along = np.argsort(root)  # ordered along the branch
        sampled.append((whirl_orbits(model, root[along]), index[along]))
    return sampled, folds


def _unstable_runs(speeds: np.ndarray, stable: np.ndarray) -> tuple[tuple[float, float], ...]:
    """``(first, last)`` speeds of each run of consecutive unstable points, speeds ascending."""
    order = np.argsort(speeds)
    bad = np.concatenate([[False], ~stable[order], [False]]).astype(int)
    starts, stops = np.flatnonzero(np.diff(bad) == 1), np.flatnonzero(np.diff(bad) == -1) - 1
    s = speeds[order]
    return tuple((float(s[a]), float(s[b])) for a, b in zip(starts, stops, strict=True))


_LOADED_PREFIX = "horizontal rotor treated as unloaded (gravity dropped): "


def _summary(
    onset: tuple[float, float] | None,
    whirl_range: tuple[float, float] | None,
    model: EquivalentModel,
) -> str:
    if whirl_range is None:
        return f"no circular whirl orbit exists (D = {model.damping_ratio:.3g})"
    if onset is None:
        return (
            f"whirl orbits exist from {speed_text(whirl_range[0])} up: the branch does not reach "
            f"the centre (no Hopf point: D = {model.damping_ratio:.3g} >= 1), it recedes to "
            "infinite speed as chi -> 0"
        )
    text = f"whirl orbits exist from {speed_text(whirl_range[0])} to {speed_text(whirl_range[1])}"
    return f"Hopf point at {speed_text(onset[0])}, whirl ratio {onset[1] / onset[0]:.4g}; {text}"


def paper_afc(
    system: System, speeds: npt.ArrayLike, *, film_model: str = PAPER_FILM_MODEL
) -> PaperResult:
    """The paper's (corrected) estimator for ``system`` at spins ``speeds`` [rad/s] (k,).

    Maps the system onto eq. (9) (:func:`equivalent_model`, which says what is dropped), gives
    the linear synchronous response and the self-excited whirl branch (exact circular orbits of
    the equivalent model) with their stability, the Hopf point and the folds.
    """
    speeds = np.asarray(speeds, float)
    if speeds.ndim != 1 or speeds.size == 0 or not np.all(np.isfinite(speeds)):
        raise InputError("speeds", "must be a non-empty 1-D array of finite speeds")
    if np.any(speeds <= 0.0):
        raise InputError("speeds", "must be > 0 rad/s")
    model = equivalent_model(system, film_model)
    chi_grid = ECCENTRICITY_LIMIT * np.linspace(0.0, 1.0, BRANCH_POINTS + 1)[1:] ** 2
    grid = whirl_orbits(model, chi_grid)
    onset = whirl_onset(model)
    sampled, folds = _sample_branch(model, grid, speeds)
    synchronous = _synchronous_branch(model, speeds)
    whirl = [(_whirl_branch(model, orbit), index) for orbit, index in sampled]
    stable_whirl = _stable_whirl_at(speeds.size, whirl)
    exists = np.isfinite(grid.speed)
    whirl_range = None
    if np.any(exists):
        # without a Hopf point (D >= 1) the branch recedes to infinite speed as chi -> 0
        top = float(grid.speed[exists].max()) if onset is not None else math.inf
        whirl_range = (float(grid.speed[exists].min()), top)
    notes = [*_ASSUMPTIONS, f"film model {film_model}", *model.notes]
    if np.any(grid.chi[exists] >= NEAR_CONTACT_ECCENTRICITY):
        notes.append(
            f"the whirl branch reaches eccentricity ratio {NEAR_CONTACT_ECCENTRICITY} (near "
            f"contact); it is followed up to {ECCENTRICITY_LIMIT}"
        )
    if np.any(synchronous.eccentricity_ratio >= NEAR_CONTACT_ECCENTRICITY):
        notes.append(
            "the linear synchronous response reaches eccentricity ratio "
            f"{NEAR_CONTACT_ECCENTRICITY}: it is not meaningful there (marked near_contact)"
        )
    hopf = [] if onset is None else [("hopf", onset[0])]
    prefix = _LOADED_PREFIX if system.orientation == "horizontal" else ""
    return PaperResult(
        speeds=speeds,
        synchronous=synchronous,
        whirl=tuple(branch for branch, _ in whirl),
        events=tuple(hopf + [("fold", f) for f in folds]),
        onset=None if onset is None else onset[0],
        onset_whirl_ratio=None if onset is None else onset[1] / onset[0],
        whirl_speed_range=whirl_range,
        zones=_unstable_runs(speeds, synchronous.stable),
        run_up=_response(synchronous, stable_whirl, descending=False),
        run_down=_response(synchronous, stable_whirl, descending=True),
        model=model,
        notes=tuple(notes),
        status=0,
        message=prefix + _summary(onset, whirl_range, model),
    )


def paper_method(system: System, speeds: npt.ArrayLike) -> AfcResult:
    """The estimator as an :class:`.result.AfcResult` (``method = "paper"``): its
    branches and events, the run-up and run-down it predicts (in ascending speed) and the zones
    of :func:`.result.build_zones`; ``details`` is the :class:`PaperResult`."""
    result = paper_afc(system, speeds)
    runs = [_run(result.run_up), _run(result.run_down)]
    events = tuple(Event(kind, speed) for kind, speed in result.events)
    zones = build_zones(runs[0], runs[1], events)
    onset, extinction = onset_and_extinction(zones)
    return AfcResult(
        method="paper",
        branches=result.branches,
        events=events,
        run_up=runs[0],
        run_down=runs[1],
        zones=tuple(zones),
        onset=onset,
        extinction=extinction,
        notes=result.notes,
        status=result.status,
        message=result.message,
        details=result,
    )


def _run(response: PaperResponse) -> Run:
    """A run of the estimator in ascending speed; self-excited also where it is near contact
    because the centred journal is unstable with no stable whirl orbit to take (the whirl grows
    to the wall), not where a stable synchronous response is merely large."""
    order = np.argsort(response.speeds, kind="stable")
    bounded = np.isfinite(response.rotor_amplitude[order])
    return Run(
        response.speeds[order],
        response.rotor_amplitude[order],
        response.journal_amplitude[order],
        response.support_amplitude[order],
        response.eccentricity_ratio[order],
        response.whirl_ratio[order],
        response.regime[order].astype(object),
        self_excited=(response.regime[order] == "self_excited") | ~bounded,
    )
