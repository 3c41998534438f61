"""The exact vertical-rotor AFC: branches of circular orbits, their stability and events.

The orbits and their continuation are in :mod:`.circular_orbits` (synchronous) and
:mod:`.whirl` (free whirl); this module turns the traced curves into branches with
amplitudes and rotating-frame stability (:mod:`rjcalc.linear.rotating`), finds the Hopf and fold
events, and hands them to the common run-up/run-down and zone builder.
"""

from __future__ import annotations

import numpy as np

from .. import progress
from ..continuation.grid import describe_lam, vector_newton
from ..errors import RjcalcError
from ..linear.rotating import (
    COMPLEX_TOL,
    eigenvalues,
    fixed_frame_frequency,
    is_stable,
    rotating_state_matrix,
    unstable_pairs,
)
from ..model import System, check_speeds, speed_text
from .circular_orbits import (
    CONTINUATION,
    HOPF_ROUNDS,
    HOPF_SUBDIVISIONS,
    NEAR_CONTACT_REASON,
    SPEED_STRETCH,
    Curve,
    Scaled,
    check_vertical,
    synchronous_curves,
    synchronous_phase,
    synchronous_residual,
    traced_curve,
)
from .result import AfcResult, Event, build_zones, onset_and_extinction
from .walk import OrbitBranch, family_branch, sweep_response, walk
from .whirl import whirl_curves
from .whirl_orbits import (
    SPEED_PIECES,
    WhirlFamily,
    free_whirl_family,
    hopf_family,
    same_family,
)

#: What the exact method assumes and shows (the notes of its result).
NOTES = (
    "exact circular orbits of the unloaded isotropic rotor, continued through folds; "
    "stability from the rotating-frame eigenvalues",
)
#: What it says of a rotor without unbalance, whose self-excited orbit is the free whirl.
FREE_WHIRL_NOTE = "self-excited orbits: the free circular whirl (no unbalance), exact"


def _amplitudes(sc: Scaled, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orbit radii [m] of disk, journal and support from scaled amplitudes ``Z/C`` (P, N)."""
    lay = sc.system.layout
    c = sc.system.bearing.radial_clearance
    support = np.zeros(len(z)) if lay.support is None else c * np.abs(z[:, lay.support])
    return c * np.abs(z[:, lay.disk]), c * np.abs(z[:, lay.journal]), support


def _orbit_branch(sc: Scaled, curve: Curve, kind: str) -> tuple[OrbitBranch, np.ndarray]:
    """Amplitudes and stability of a traced curve; also returns its eigenvalues (P, d)."""
    eps, nu = curve.eps, curve.nu
    spin = nu * sc.omega_ref
    if kind == "synchronous":
        x, phi = synchronous_phase(sc, eps, nu)
        z = sc.orbit(x, nu, phi, forced=True)
        frame, ratio = spin, np.ones_like(nu)
    else:
        om = curve.u[:, 1]
        z = sc.orbit(eps.astype(complex), om, sc.film_ratio(eps, om, nu), forced=False)
        frame, ratio = om * sc.omega_ref, om / nu
    lam = eigenvalues(sc.system, eps, frame, spin, neutral=kind == "whirl")
    rotor, journal, support = _amplitudes(sc, z)
    branch = OrbitBranch(
        kind,
        spin,
        rotor,
        journal,
        support,
        eps,
        ratio,
        is_stable(lam, spin),
        fold=curve.fold,
        grid=curve.grid,
        segment=curve.segment,
        growth_rate=np.max(lam.real, axis=1, initial=-np.inf),
        status=curve.status,
        # the continuation runs in SPEED_STRETCH * omega / omega_ref: report speeds
        message=describe_lam(curve.message, lambda s: speed_text(s / SPEED_STRETCH * sc.omega_ref)),
    )
    return branch, lam


def _crossing_rates(
    sc: Scaled, u: np.ndarray, nu: np.ndarray, k: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """At synchronous orbits near ``u`` (P, 1) for speeds ``nu`` (P,): the real part of the
    ``k``-th most unstable oscillatory eigenvalue (P,; NaN where no orbit is found), its
    index, and the eigenvalues and eigenvectors (P, d), (P, d, d). Without unbalance the
    orbit is the centred journal."""
    if sc.forcing == 0.0:
        eps, ok = np.zeros(len(nu)), np.ones(len(nu), bool)
    else:
        u, ok = vector_newton(synchronous_residual(sc), u, nu)
        eps = np.where(ok, np.exp(np.where(ok, u[:, 0], 0.0)), 0.0)
    omega = nu * sc.omega_ref
    vals, vecs = np.linalg.eig(rotating_state_matrix(sc.system, eps, omega, omega))
    osc_re = np.where(vals.imag > COMPLEX_TOL * omega[:, None], vals.real, -np.inf)
    order = np.argsort(-osc_re, axis=1)
    pick = order[np.arange(len(nu)), np.minimum(k, vals.shape[1] - 1)]
    rate = np.where(ok, osc_re[np.arange(len(nu)), pick], np.nan)
    return rate, pick, vals, vecs


def _hopf_events(sc: Scaled, curve: Curve, lam: np.ndarray, index: int) -> list[Event]:
    """Hopf points of the synchronous curve: an oscillatory pair crossing ``Re = 0`` between
    neighbours of one segment. Refined by nested sub-grids (all Hopf points at once,
    :data:`HOPF_SUBDIVISIONS` points per round, then linear interpolation of the crossing real
    part): the bracket shrinks by that factor per round, the final interpolation error is
    second order in the last sub-cell. A bracket whose sub-grid shows no clean sign change
    (an orbit not found there) keeps its last width."""
    omega = curve.nu * sc.omega_ref
    count = unstable_pairs(lam, omega)
    idx = np.flatnonzero((count[1:] != count[:-1]) & (curve.segment[1:] == curve.segment[:-1]))
    if idx.size == 0:
        return []
    k = np.minimum(count[idx], count[idx + 1])
    lo, hi = curve.nu[idx], curve.nu[idx + 1]
    u_lo, u_hi = curve.u[idx, 0], curve.u[idx + 1, 0]
    r_lo = r_hi = np.full(len(idx), np.nan)
    frac = np.linspace(0.0, 1.0, HOPF_SUBDIVISIONS)
    rows = np.arange(len(idx))
    for _ in range(HOPF_ROUNDS):
        nus = lo[:, None] + frac * (hi - lo)[:, None]  # (H, S)
        us = u_lo[:, None] + frac * (u_hi - u_lo)[:, None]
        rate = _crossing_rates(sc, us.reshape(-1, 1), nus.reshape(-1), np.repeat(k, frac.size))[0]
        rate = rate.reshape(nus.shape)
        with np.errstate(invalid="ignore"):
            change = (rate[:, :-1] * rate[:, 1:]) <= 0.0  # False where NaN
        found = change.any(axis=1)
        cell = np.argmax(change, axis=1)
        lo = np.where(found, nus[rows, cell], lo)
        hi = np.where(found, nus[rows, cell + 1], hi)
        u_lo, u_hi = (
            np.where(found, us[rows, cell], u_lo),
            np.where(found, us[rows, cell + 1], u_hi),
        )
        r_lo = np.where(found, rate[rows, cell], r_lo)
        r_hi = np.where(found, rate[rows, cell + 1], r_hi)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.clip(np.nan_to_num(r_lo / (r_lo - r_hi), nan=0.5), 0.0, 1.0)
    nu_h = lo + t * (hi - lo)
    rate, pick, vals, vecs = _crossing_rates(sc, (u_lo + t * (u_hi - u_lo))[:, None], nu_h, k)
    n_disp = 2 * sc.system.layout.n_coords
    events = []
    for h in range(len(idx)):
        omega_h = float(nu_h[h] * sc.omega_ref)
        ratio = None
        if np.isfinite(rate[h]):
            val, vec = vals[h, pick[h]], vecs[h, :n_disp, pick[h]]
            ratio = float(fixed_frame_frequency(vec, val, omega_h) / omega_h)
        events.append(Event("hopf", omega_h, index, ratio))
    return events


def _whirl_branches(
    sc: Scaled, sync: list[Curve], events: list[Event], speeds: np.ndarray
) -> tuple[list[OrbitBranch], list[str]]:
    """The self-excited branches and what to say about them.

    Without unbalance: the free circular whirl. With it: the whirl-with-unbalance families
    (:mod:`.whirl_orbits`) born at every Hopf point of the synchronous orbit and through every
    free-whirl curve, each once (a Hopf point another family already ends on, a curve whose
    start lies on a traced family, are not traced again). A free-whirl curve from which no
    orbit with the machine's unbalance is reached (the unbalance quenches that whirl) gives
    no branch, and the notes say so.
    """
    nu = speeds / sc.omega_ref
    free = [traced_curve(c, c.u[:, 0]) for c in whirl_curves(sc, nu, **CONTINUATION)]
    if sc.forcing == 0.0:
        return [_orbit_branch(sc, c, "whirl")[0] for c in free], [FREE_WHIRL_NOTE]
    near = 2.0 * float(speeds[-1] - speeds[0]) / SPEED_PIECES  # two continuation steps
    families: list[WhirlFamily] = []
    failed: list[str] = []
    for event in events:
        if event.kind != "hopf" or event.branch is None:
            continue
        if any(abs(h - event.speed) < near for f in families for h in f.hopf_ends):
            continue
        eps = _synchronous_eps(sc, sync[event.branch], event.speed)
        try:
            family = None if eps is None else hopf_family(sc, eps, event.speed, speeds)
        except (RjcalcError, np.linalg.LinAlgError) as exc:
            failed.append(f"from the Hopf point at {speed_text(event.speed)}: {exc}")
            continue
        if family is not None and not same_family(family, families):
            families.append(family)
    quenched = []
    for curve in free:
        try:
            family, started = free_whirl_family(sc, curve, speeds, families)
        except (RjcalcError, np.linalg.LinAlgError) as exc:
            failed.append(f"from a free whirl: {exc}")
            continue
        if family is not None and not same_family(family, families):
            families.append(family)
        elif not started:
            quenched.append(curve)
    notes = _whirl_notes(sc, families, quenched)
    notes += [f"a self-excited search failed ({reason})" for reason in failed]
    return [family_branch(f) for f in families], notes


def _whirl_notes(sc: Scaled, families: list[WhirlFamily], quenched: list[Curve]) -> list[str]:
    """What the self-excited search found and covered (:func:`_whirl_branches`)."""
    notes = [
        "self-excited orbits searched from every Hopf point of the synchronous orbit and from "
        "every free circular whirl (no unbalance) carried to the unbalance"
    ]
    if families:
        harmonics = "/".join(map(str, sorted({f.harmonics for f in families})))
        change = max(f.truncation_change for f in families)
        notes.append(
            "self-excited orbits: whirl with unbalance, periodic in the frame turning with the "
            f"spin (autonomous harmonic balance, {harmonics} harmonics; doubling them changes "
            f"the amplitudes by {change:.2g}), stability by Hill's method"
        )
    for curve in quenched:
        low, high = (speed_text(float(v) * sc.omega_ref) for v in (curve.nu.min(), curve.nu.max()))
        notes.append(
            f"the free whirl between {low} and {high} is not a state of this rotor: no orbit "
            "with its unbalance was reached from it (the unbalance quenches that whirl)"
        )
    return notes


def _synchronous_eps(sc: Scaled, curve: Curve, omega: float) -> float | None:
    """Eccentricity of the synchronous orbit of ``curve`` at ``omega`` [rad/s] (Newton from
    the nearest point of the curve); None if not found."""
    nu = omega / sc.omega_ref
    k = int(np.argmin(np.abs(curve.nu - nu)))
    u, ok = vector_newton(synchronous_residual(sc), curve.u[k : k + 1], np.array([nu]))
    return float(np.exp(u[0, 0])) if ok[0] else None


def vertical_afc(system: System, speeds: np.ndarray) -> AfcResult:
    """Amplitude–frequency characteristic of a vertical rotor by exact circular orbits.

    Synchronous unbalance orbits and free circular whirl orbits (module docstring), continued
    in speed through their folds, with rotating-frame stability, Hopf and fold events, the
    run-up and run-down responses and the self-excited zones (docs/methods.md).

    Parameters
    ----------
    system : a vertical :class:`~rjcalc.model.System` (raises InputError otherwise).
    speeds : array_like, shape (S,), increasing spin speeds [rad/s].
    """
    check_vertical(system)
    speeds = check_speeds(speeds, minimum=2)
    sc = Scaled.of(system, float(speeds[-1]))
    nu = speeds / sc.omega_ref
    branches: list[OrbitBranch] = []
    events: list[Event] = []
    with progress.phase("synchronous orbits (exact circular)", speeds.size):
        sync = synchronous_curves(sc, nu)
    for curve in sync:
        br, lam = _orbit_branch(sc, curve, "synchronous")
        events += [Event("fold", float(s), len(branches)) for s in br.speeds[br.fold]]
        events += _hopf_events(sc, curve, lam, len(branches))
        branches.append(br)
    with progress.phase("whirl search: circular whirl and its families", speeds.size):
        whirls, notes = _whirl_branches(sc, sync, events, speeds)
    for br in whirls:
        events += [Event("fold", float(s), len(branches)) for s in br.speeds[br.fold]]
        branches.append(br)
    events.sort(key=lambda e: e.speed)
    up_shown, up_exc = walk(branches, np.arange(len(speeds)), speeds)
    down_shown, down_exc = walk(branches, np.arange(len(speeds))[::-1], speeds)
    run_up = sweep_response(branches, speeds, up_shown, up_exc)
    run_down = sweep_response(branches, speeds, down_shown, down_exc)
    zones = build_zones(run_up, run_down, events)
    onset, extinction = onset_and_extinction(zones)
    # a whirl branch ending on the centre is a complete branch; contact and failures are not
    incomplete = [
        f"{b.kind} branch {k}: {b.message}"
        for k, b in enumerate(branches)
        if b.status < 0 or (b.status == 2 and NEAR_CONTACT_REASON in b.message)
    ]
    if not any(b.kind == "synchronous" for b in branches):
        incomplete.append("no synchronous orbit inside the clearance at any speed")
    return AfcResult(
        method="exact",
        branches=tuple(branches),
        events=tuple(events),
        run_up=run_up,
        run_down=run_down,
        zones=tuple(zones),
        onset=onset,
        extinction=extinction,
        notes=NOTES + tuple(notes),
        status=1 if incomplete else 0,
        message="; ".join(incomplete) or "all branches traced over the range",
    )
