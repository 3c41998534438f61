"""Whirl and whip of a loaded rotor: the quasi-periodic families of the harmonic-balance AFC.

Where the synchronous unbalance orbit of a loaded rotor loses stability at a Neimark–Sacker
point, a family of invariant tori (spin and whirl frequency, :mod:`rjcalc.hbm.torus`) is born
there (Neimark–Sacker theorem; Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed.
2004, §4.7). Each family is

* started at its Neimark–Sacker point with the shape and frequency of the critical Floquet mode
  (:func:`neimark_sacker_start`), then corrected at a small whirl amplitude with the speed
  unknown (:func:`.whirl_orbits.amplitude_fixed`);
* traced both ways in speed through its folds, its truncation adapted and checked, and its
  stability decided by the quasi-periodic Hill method, by the same code as the whirl of a
  vertical rotor (:func:`.whirl_orbits.traced_family`): a subcritical family runs back from
  its birth, folds and comes back as the large whip, which is what the machine shows;
* followed across the wall: where it stops at the eccentricity limit (the whip of a flexible
  rotor touches it over a band of speeds above its onset, then shrinks again as the whirl
  locks onto the rotor's critical speed), it is continued with the limit raised to
  :data:`TUNNEL_LIMIT` (the film model is still defined there) until it is back below
  :data:`RETURN_ECCENTRICITY`, and traced afresh from there. The orbits beyond the limit are
  not reported: the machine's model stops at the wall.

A whip torus not connected to a Neimark–Sacker point (a rotor whose onset is a period
doubling, or a whip born beyond the wall) is started from the rotor's unloaded twin
(:func:`unloaded_twin_start`): the vertical rotor's whirl with unbalance, carried to the static
load by a homotopy.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import numpy.typing as npt

from .. import progress
from ..errors import RjcalcError
from ..hbm.aft import FourierBasis, synthesis_matrix
from ..hbm.balance import HarmonicBalance, HbmAfc, newton, reference_force, segment
from ..hbm.hill import CENTROID_WINDOW, hill_eigenvalues, spectral_centroid
from ..hbm.rotating import RotatingBalance
from ..hbm.torus import TorusBalance, TorusBasis, torus_samples
from ..model import System, speed_text
from .circular_orbits import CONTINUATION, Scaled, traced_curve
from .whirl import whirl_curves
from .whirl_orbits import (
    FAMILY_STEPS,
    FAMILY_U_STEP,
    SEED_ECCENTRICITY_MAX,
    SPEED_PIECES,
    START_HARMONICS,
    WhirlFamily,
    add_unbalance,
    amplitude_fixed,
    free_whirl_start,
    rotating_problem,
    same_family,
    traced_family,
)

_Float = npt.NDArray[np.float64]

#: A family is started from its Neimark–Sacker point with its relative whirl at this size [x C].
NS_START_AMPLITUDE = 0.01
#: Two Neimark–Sacker points this close (share of the range) are the ends of one family.
SAME_POINT_SHARE = 0.02
#: Beyond a wall end a family is followed up to this eccentricity ratio ...
TUNNEL_LIMIT = 0.995
#: ... until it is back below this one, where its next piece is traced.
RETURN_ECCENTRICITY = 0.97


def torus_problem(system: System, harmonics: int, omega_ref: float) -> TorusBalance:
    """The torus problem of ``system`` on the lattice of order ``harmonics`` (default grid)."""
    basis = TorusBasis(harmonics, torus_samples(harmonics))
    return TorusBalance(system, basis, reference_force(system, omega_ref), omega_ref)


def _synchronous_orbit(
    problem: HarmonicBalance, hbm: HbmAfc, omega: float
) -> npt.NDArray[np.float64] | None:
    """Unknowns of the synchronous orbit at ``omega`` [rad/s] by Newton's method from the branch
    points that bracket it (linear interpolation); None if no branch covers it or Newton fails."""
    c = problem.clearance
    for branch in hbm.branches:
        w = branch.speeds
        for k in np.flatnonzero((w[:-1] - omega) * (w[1:] - omega) <= 0.0):
            t = (omega - w[k]) / (w[k + 1] - w[k]) if w[k + 1] != w[k] else 0.0
            guess = (1.0 - t) * branch.coefficients[k] + t * branch.coefficients[k + 1]
            result = newton(problem, guess.ravel() / c, omega)
            if result.converged:
                return result.u
    return None


def _critical_mode(
    problem: HarmonicBalance, u: _Float, omega: float
) -> tuple[complex, npt.NDArray[np.complex128]] | None:
    """The critical Floquet exponent ``lambda`` (``Im lambda > 0``) of the synchronous orbit and
    its eigenvector (P, 2N) on the orbit's basis: of the Hill eigenvalues centred on harmonic 0
    (:mod:`rjcalc.hbm.hill`), the oscillating one of largest real part."""
    values, vectors = hill_eigenvalues(*problem.hill_matrices(u, omega))
    centred = np.abs(spectral_centroid(vectors, problem.basis, problem.n_coords)) <= CENTROID_WINDOW
    candidates = np.flatnonzero(centred & (np.imag(values) > 1e-6 * omega))
    if candidates.size == 0:
        return None
    k = int(candidates[np.argmax(np.real(values[candidates]))])
    mode = vectors[:, k].reshape(problem.basis.size, problem.n_coords)
    return complex(values[k]), mode


def synchronous_mode(
    system: System, hbm: HbmAfc, omega: float
) -> tuple[_Float, complex, npt.NDArray[np.complex128], HarmonicBalance] | None:
    """At a stability change ``omega`` [rad/s] of the synchronous orbit of ``hbm``: the orbit's
    unknowns, its critical Floquet exponent and mode (P, 2N) (:func:`_critical_mode`) and the
    problem they belong to; None if either is not found."""
    basis = FourierBasis(hbm.harmonics, hbm.samples)
    sync = HarmonicBalance(system, basis, reference_force(system, omega))
    u_sync = _synchronous_orbit(sync, hbm, omega)
    if u_sync is None:
        return None
    critical = _critical_mode(sync, u_sync, omega)
    return None if critical is None else (u_sync, *critical, sync)


def neimark_sacker_start(
    system: System, hbm: HbmAfc, omega: float, bounds: tuple[float, float]
) -> tuple[float, _Float] | None:
    """A small torus of the family born at the Neimark–Sacker point ``omega`` [rad/s] of the
    synchronous orbit, as ``(speed [rad/s], unknowns)`` of :func:`torus_problem` at order
    :data:`.whirl_orbits.START_HARMONICS`; None if none is found.

    By the Neimark–Sacker theorem the torus is born as ``q = q_s(theta_1) + a Re(e^{i theta_2}
    p(theta_1))``, ``theta_2 = beta t``, with ``q_s`` the synchronous orbit and ``(i beta, p)``
    its critical Floquet exponent and mode (``p`` periodic in ``theta_1 = omega t``). Both are
    sampled on the torus grid and projected on its lattice; ``p`` is turned and scaled so that
    harmonic (0, 1) of the journal's relative ``x`` is ``a cos theta_2`` (the phase condition
    holds), ``a`` = :data:`NS_START_AMPLITUDE`; then :func:`.whirl_orbits.amplitude_fixed`."""
    found = synchronous_mode(system, hbm, omega)
    if found is None:
        return None
    u_sync, value, mode, sync = found
    problem = torus_problem(system, START_HARMONICS, bounds[1])
    basis = problem.basis
    along = synthesis_matrix(hbm.harmonics, basis.angles[:, 0])  # (G, P_s) in theta_1
    turn = np.exp(1j * basis.angles[:, 1])[:, None]  # e^{i theta_2}
    orbit = basis.project(along @ u_sync.reshape(sync.basis.size, sync.n_coords))
    shapes = [basis.project(np.real(turn * (along @ (f * mode)))) for f in (1.0, 1j)]
    rel = system.relative(np.eye(problem.n_coords))[0]
    j = basis.index(0, 1)
    pairs = np.array([[s[j] @ rel, s[j + 1] @ rel] for s in shapes])  # (a, b) for p, i p
    try:
        alpha, beta = np.linalg.solve(pairs.T, np.array([NS_START_AMPLITUDE, 0.0]))
    except np.linalg.LinAlgError:
        return None
    coefficients = orbit + alpha * shapes[0] + beta * shapes[1]
    u = np.append(coefficients.ravel(), value.imag / problem.omega_ref)
    return amplitude_fixed(problem, u, omega, NS_START_AMPLITUDE, bounds)


#: Steps of the homotopy in the static load from the unloaded twin (halved where one fails).
LOAD_STEP = 0.25
LOAD_HALVINGS = 4


def unloaded_twin_start(
    system: System, omega: float, speeds: _Float
) -> tuple[float, _Float] | None:
    """A whirl torus of the loaded ``system`` near ``omega`` [rad/s], carried from its
    unloaded (vertical) twin's whirl with unbalance; ``(speed [rad/s], unknowns)`` of
    :func:`torus_problem`, or None.

    The twin's whirl is exact on the free circular whirl and carried to the unbalance
    (:func:`.whirl_orbits.free_whirl_start`, :func:`.whirl_orbits.add_unbalance`), at the point
    of its free-whirl curves nearest ``omega`` away from the wall. It is periodic, ``u(tau)``,
    in the frame turning with the spin, so in the fixed frame ``q(t) = R(omega t) u(Omega_r t)``
    lies on a torus: with the whirl seen at ``omega + k Omega_r`` (``k = +-1``, its strongest
    harmonic), ``theta_2 = (omega + k Omega_r) t`` and ``Omega_r t = k (theta_2 - theta_1)``.
    It is sampled on the torus grid, projected on the lattice and shifted to the phase
    condition; then the static load is switched on by Newton's method at shares
    :data:`LOAD_STEP` apart (halved where one fails)."""
    twin = dataclasses.replace(system, orientation="vertical")
    sc = Scaled.of(twin, float(speeds[-1]))
    nu = speeds / sc.omega_ref
    rotating = rotating_problem(twin, START_HARMONICS, sc.omega_ref)
    for branch in whirl_curves(sc, nu, **CONTINUATION):
        curve = traced_curve(branch, branch.u[:, 0])
        ok = np.flatnonzero((curve.grid >= 0) & (curve.eps < SEED_ECCENTRICITY_MAX))
        if ok.size == 0:
            continue
        point = int(ok[np.argmin(np.abs(curve.nu[ok] * sc.omega_ref - omega))])
        speed = float(curve.nu[point] * sc.omega_ref)
        u_rot = add_unbalance(rotating, free_whirl_start(sc, rotating, curve, point), speed)
        if u_rot is None:
            continue
        torus = _from_turning_frame(system, rotating, u_rot, speed, speeds)
        loaded = _load_homotopy(torus[0], torus[1], speed)
        if loaded is not None:
            return speed, loaded
    return None


def _from_turning_frame(
    system: System, rotating: RotatingBalance, u: _Float, omega: float, speeds: _Float
) -> tuple[TorusBalance, _Float]:
    """The torus unknowns (unloaded) of the turning-frame orbit ``u`` at ``omega``
    (:func:`unloaded_twin_start`)."""
    problem = dataclasses.replace(
        torus_problem(system, START_HARMONICS, float(speeds[-1])), load=0.0
    )
    basis = problem.basis
    x, frequency = rotating.split(u)
    k = int(round((rotating.whirl_ratio(u, omega) - 1.0) * omega / frequency))
    k = 1 if k >= 0 else -1
    theta1, theta2 = basis.angles[:, 0], basis.angles[:, 1]
    tau = k * (theta2 - theta1)
    coeffs = x.reshape(rotating.basis.size, rotating.n_coords) * rotating.clearance
    turning = synthesis_matrix(rotating.basis.harmonics, np.mod(tau, 2.0 * np.pi)) @ coeffs
    c, s = np.cos(theta1)[:, None], np.sin(theta1)[:, None]
    fixed = np.empty_like(turning)
    fixed[:, 0::2] = c * turning[:, 0::2] - s * turning[:, 1::2]
    fixed[:, 1::2] = s * turning[:, 0::2] + c * turning[:, 1::2]
    projected = basis.project(fixed) / problem.clearance
    rel = system.relative(np.eye(problem.n_coords))[0]
    j = basis.index(0, 1)
    projected = basis.shifted(
        projected, float(np.arctan2(projected[j + 1] @ rel, projected[j] @ rel))
    )
    whirl = omega + k * frequency
    return problem, np.append(projected.ravel(), whirl / problem.omega_ref)


def _load_homotopy(problem: TorusBalance, u: _Float, omega: float) -> _Float | None:
    """``u`` carried from ``problem.load`` to the full static load by Newton's method at
    shares :data:`LOAD_STEP` apart (halved where one fails, at most :data:`LOAD_HALVINGS`
    times); None if the path is lost."""
    start = newton(problem, u, omega)
    if not start.converged:
        return None
    u, done, step, halvings = start.u, problem.load, LOAD_STEP, 0
    while done < 1.0:
        target = min(1.0, done + step)
        result = newton(dataclasses.replace(problem, load=target), u, omega)
        if result.converged:
            u, done = result.u, target
            continue
        halvings += 1
        if halvings > LOAD_HALVINGS:
            return None
        step *= 0.5
    return u


def across_the_wall(
    system: System, family: WhirlFamily, speeds: _Float
) -> list[tuple[float, _Float]]:
    """Where ``family`` comes back inside the clearance limit beyond each of its wall ends:
    continued from the end (same heading in speed) with the limit raised to
    :data:`TUNNEL_LIMIT` until its eccentricity is below :data:`RETURN_ECCENTRICITY`; the
    orbits ``(speed [rad/s], unknowns)`` found there, on the family's truncation."""
    problem = torus_problem(system, family.harmonics, float(speeds[-1]))
    unit = float(speeds[-1] - speeds[0]) / SPEED_PIECES
    found: list[tuple[float, _Float]] = []
    for speed, u, heading in family.wall_states:

        def back(v: _Float, omega: float) -> str | None:
            if problem.max_eccentricity(v) >= RETURN_ECCENTRICITY:
                return None
            found.append((omega, v.copy()))
            return "back inside the clearance limit"

        segment(
            problem,
            u,
            speeds,
            speed,
            FAMILY_U_STEP,
            heading,
            speed_unit=unit,
            guard=back,
            max_steps=FAMILY_STEPS,
            eccentricity_limit=TUNNEL_LIMIT,
        )
    return found


def torus_families(
    system: System, hbm: HbmAfc, speeds: _Float
) -> tuple[list[WhirlFamily], list[str]]:
    """The whirl/whip families born at the Neimark–Sacker points of ``hbm`` on ``speeds``
    [rad/s] and their pieces beyond the wall (:func:`across_the_wall`), each once (a point on
    which a traced family already ends is not started again, a family found twice is kept
    once), and notes on the searches that failed."""
    bounds = (float(speeds[0]), float(speeds[-1]))
    near = SAME_POINT_SHARE * (bounds[1] - bounds[0])
    families: list[WhirlFamily] = []
    failed: list[str] = []

    def add(problem: TorusBalance, start: tuple[float, _Float]) -> WhirlFamily | None:
        family = traced_family(problem, *start, speeds)
        if family is None or same_family(family, families):
            return None
        families.append(family)
        return family

    for event in hbm.events:
        if event.kind != "neimark_sacker":
            continue
        if any(abs(h - event.speed) < near for f in families for h in f.hopf_ends):
            continue
        where = f"from the Neimark–Sacker point at {speed_text(event.speed)}"
        try:
            with progress.phase("whirl search: torus family", speeds.size, branch=where):
                start = neimark_sacker_start(system, hbm, event.speed, bounds)
                if start is None:
                    failed.append(f"{where}: no small torus found")
                    continue
                born = add(torus_problem(system, START_HARMONICS, bounds[1]), start)
                if born is None:
                    continue
                for beyond in across_the_wall(system, born, speeds):
                    add(torus_problem(system, born.harmonics, bounds[1]), beyond)
        except (RjcalcError, np.linalg.LinAlgError) as exc:
            failed.append(f"{where}: {exc}")
    return families, failed
