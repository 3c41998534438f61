"""Whirl with unbalance of the vertical rotor: the self-excited orbits of the exact method.

Where the synchronous unbalance orbit of a vertical rotor is unstable, the machine settles on
whirl plus that orbit: a periodic orbit in the frame turning with the spin, computed by
autonomous harmonic balance (:mod:`rjcalc.hbm.rotating`). Each family is

* started from the free circular whirl (:mod:`.whirl`, no unbalance), where it is exact on one
  harmonic, and carried to the machine's unbalance by a homotopy in ``e_u`` (Newton's method
  at a few fractions of it, the step halved where one fails);
* continued both ways in speed by pseudo-arclength continuation through folds
  (:func:`rjcalc.hbm.balance.segment`) until it leaves the range, reaches the wall, shrinks onto
  the synchronous orbit (a Hopf point of it: the whirl's amplitude vanishes) or turns
  synchronous (its frequency in the turning frame vanishes);
* truncated adaptively (``H = 3, 6, 12`` until doubling ``H`` changes its amplitudes by less
  than :data:`rjcalc.hbm.balance.CONVERGENCE_RTOL`);
* judged stable by Hill's method in the turning frame at every continuation point.

On the requested speeds its amplitudes, whirl ratio and largest Floquet real part are
interpolated (monotone cubic) between the continuation points (steps of at most
1/:data:`SPEED_PIECES` of the range), so stability changes are located to a continuation step.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

import numpy as np
import numpy.typing as npt
from scipy.interpolate import PchipInterpolator

from ..errors import ContactError
from ..hbm.aft import FourierBasis, default_samples
from ..hbm.balance import (
    Sweep,
    Truncated,
    adapted_harmonics,
    bordered_newton,
    joined,
    newton,
    reference_force,
    segment,
    truncation_change,
)
from ..hbm.rotating import RotatingBalance
from ..linear.rotating import COMPLEX_TOL, rotating_state_matrix
from ..model import System
from .circular_orbits import Curve, Scaled, synchronous_phase

START_HARMONICS = 3
#: Continuation points of a family whose Floquet exponents are computed in a first pass.
HILL_POINTS = 24
#: Continuation step bound in speed: the range over this many pieces ...
SPEED_PIECES = 100
#: ... and in the orbit's coefficients [x C] (a whirl's path is tens of clearances long).
FAMILY_U_STEP = 0.25
#: Continuation steps of one family in each direction, at most.
FAMILY_STEPS = 1500
#: A family stopped at the wall is continued to it with steps this many times smaller.
WALL_REFINEMENT = 16
#: Step of the homotopy from the free whirl, as a fraction of the unbalance (halved where
#: Newton's method fails).
HOMOTOPY_STEP = 0.25
HOMOTOPY_HALVINGS = 3
#: The family ends on the synchronous orbit when its whirl shrinks below this [x C] ...
OSCILLATION_MIN = 1e-3
SHRINKS = "the whirl shrinks onto the synchronous orbit (Hopf point)"
#: ... or turns synchronous when its frequency in the turning frame falls below this [x spin].
FREQUENCY_MIN = 1e-3
#: Where on a free-whirl curve (quantiles of its requested speeds) a family start is tried.
START_QUANTILES = (0.5, 1.0, 0.0)
#: Free-whirl start points are taken at most this close to the wall (Newton conditioning).
SEED_ECCENTRICITY_MAX = 0.9
#: Two families are the same when a start's rotor amplitude is within this (relative) of the
#: other's at that speed.
SAME_ORBIT_RTOL = 1e-3
#: A start lies on a traced family when its rotor amplitude is within this of the family's
#: (interpolated) value at its speed.
START_RTOL = 1e-2

_Float = npt.NDArray[np.float64]


class WhirlProblem(Truncated[Any], Protocol):
    """What tracing a family of self-excited orbits needs of its harmonic-balance problem:
    the whirl with unbalance of a vertical rotor (:class:`rjcalc.hbm.rotating.RotatingBalance`,
    periodic in the turning frame) or the whirl torus of a loaded one
    (:class:`rjcalc.hbm.torus.TorusBalance`). Unknowns ``[coefficients, whirl frequency]``.

    ``most_harmonics``: the adaptive truncation's limit; ``hill_harmonics``: the largest
    truncation on which Hill's method decides stability."""

    most_harmonics: ClassVar[int]
    hill_harmonics: ClassVar[int]

    @property
    def omega_ref(self) -> float: ...

    @property
    def whirl_row(self) -> _Float: ...

    def split(self, u: _Float) -> tuple[_Float, float]: ...

    def oscillation(self, u: _Float) -> float: ...

    def whirl_ratio(self, u: _Float, omega: float) -> float: ...

    def floquet_exponents(self, u: _Float, omega: float) -> npt.NDArray[np.complex128]: ...


@dataclass(frozen=True)
class WhirlFamily:
    """A traced family of whirl-with-unbalance orbits on the requested speeds.

    Columnar (P,) in arclength order: speeds [rad/s]; rotor/journal/support_amplitude [m]
    (largest fixed-frame radius over the orbit); eccentricity_ratio (largest); whirl_ratio
    (fixed-frame frequency of the strongest oscillating harmonic / spin); growth_rate [1/s]
    (largest Floquet real part, phase mode dropped); grid: index of the requested speed (-1 at
    a fold); fold; segment (pieces between folds); wall_ends: the end points (0 and/or P-1)
    where the continuation stopped at the eccentricity limit; hopf_ends: speeds [rad/s] where
    it shrank onto the synchronous orbit (its Hopf points); wall_states: at each wall end, the
    last orbit as ``(speed [rad/s], unknowns, heading in speed)``. harmonics: the truncation;
    truncation_change: relative change of the amplitudes when it is doubled; status/message
    of the continuation.
    """

    speeds: _Float
    rotor_amplitude: _Float
    journal_amplitude: _Float
    support_amplitude: _Float
    eccentricity_ratio: _Float
    whirl_ratio: _Float
    growth_rate: _Float
    grid: npt.NDArray[np.int_]
    fold: npt.NDArray[np.bool_]
    segment: npt.NDArray[np.int_]
    wall_ends: tuple[int, ...]
    hopf_ends: tuple[float, ...]
    harmonics: int
    truncation_change: float
    status: int
    message: str
    wall_states: tuple[tuple[float, _Float, float], ...] = ()


def rotating_problem(system: System, harmonics: int, omega_ref: float) -> RotatingBalance:
    """The turning-frame problem of ``system`` on ``harmonics`` (default samples)."""
    basis = FourierBasis(harmonics, default_samples(harmonics))
    return RotatingBalance(system, basis, reference_force(system, omega_ref), omega_ref)


def free_whirl_start(sc: Scaled, problem: RotatingBalance, curve: Curve, point: int) -> _Float:
    """Unknowns of the free circular whirl at ``point`` of ``curve`` in the turning frame:
    ``u_k = Z_k e^{-i Omega t}``, ``Omega = omega - lambda`` (harmonic 1 of ``tau = Omega t``:
    ``x = Re Z cos + Im Z sin``, ``y = Im Z cos - Re Z sin``); exact without unbalance."""
    eps, om, nu = curve.eps[point : point + 1], curve.u[point : point + 1, 1], curve.nu[point]
    z = sc.orbit(eps.astype(complex), om, sc.film_ratio(eps, om, np.array([nu])), forced=False)[0]
    coeffs = np.zeros((problem.basis.size, problem.n_coords))
    coeffs[1, 0::2], coeffs[2, 0::2] = z.real, z.imag
    coeffs[1, 1::2], coeffs[2, 1::2] = z.imag, -z.real
    frequency = (nu - om[0]) * sc.omega_ref / problem.omega_ref
    return np.append(coeffs.ravel(), frequency)


def _with_unbalance(system: System, fraction: float) -> System:
    rotor = dataclasses.replace(system.rotor, unbalance=fraction * system.rotor.unbalance)
    return dataclasses.replace(system, rotor=rotor)


def add_unbalance(problem: RotatingBalance, u_free: _Float, omega: float) -> _Float | None:
    """The orbit with the machine's unbalance, from the free whirl ``u_free`` at ``omega``, by
    Newton's method at fractions of ``e_u`` :data:`HOMOTOPY_STEP` apart (a failed one is
    approached in halved steps); None if no path is found."""
    u, done, step = u_free, 0.0, HOMOTOPY_STEP
    halvings = 0
    while done < 1.0:
        target = min(1.0, done + step)
        scaled = dataclasses.replace(problem, system=_with_unbalance(problem.system, target))
        result = newton(scaled, u, omega)
        if result.converged and _is_whirl(problem, result.u, omega):
            u, done = result.u, target
            continue
        halvings += 1
        if halvings > HOMOTOPY_HALVINGS:
            return None
        step *= 0.5
    return u


def _is_whirl(problem: WhirlProblem, u: _Float, omega: float) -> bool:
    """A genuine whirl: oscillating, with a turning-frame frequency away from 0."""
    frequency = problem.split(u)[1]
    return problem.oscillation(u) > OSCILLATION_MIN and abs(frequency) > FREQUENCY_MIN * omega


@dataclass(frozen=True)
class Ends:
    """How a traced family ended: at the eccentricity limit (first end, last end), the
    speeds [rad/s] where it shrank onto the synchronous orbit (its Hopf points), and the
    last orbit at each wall end (:attr:`WhirlFamily.wall_states`)."""

    wall: tuple[bool, bool]
    hopf: tuple[float, ...]
    states: tuple[tuple[float, _Float, float], ...]


def _trace(problem: WhirlProblem, u0: _Float, start: float, speeds: _Float) -> tuple[Sweep, Ends]:
    """Continue from ``u0`` at ``start`` down and up to the ends of ``speeds``; the two runs
    joined in arclength order (speed rising along the start's tangent), and how they ended."""
    unit = float(speeds[-1] - speeds[0]) / SPEED_PIECES
    du = FAMILY_U_STEP
    side = np.sign(problem.whirl_row @ u0[:-1])
    ended: list[str] = []

    def guard(u: _Float, omega: float) -> str | None:
        reason = None
        if problem.oscillation(u) <= OSCILLATION_MIN or np.sign(problem.whirl_row @ u[:-1]) != side:
            reason = SHRINKS
        elif abs(problem.split(u)[1]) <= FREQUENCY_MIN * omega:
            reason = "the whirl turns synchronous"
        if reason is not None:
            ended.append(reason)
        return reason

    runs, wall, hopf, states = [], [], [], []
    for direction in (-1.0, 1.0):
        ended.clear()
        run = segment(
            problem,
            u0,
            speeds,
            start,
            du,
            direction,
            speed_unit=unit,
            guard=guard,
            max_steps=FAMILY_STEPS,
        )
        wall.append(run.status == 2 and not ended)
        if wall[-1] and run.speeds.size > 1:
            run = _up_to_the_wall(problem, run, speeds, unit, du)
            heading = float(np.sign(run.speeds[-1] - run.speeds[-2])) or direction
            states.append((float(run.speeds[-1]), run.u[-1], heading))
        runs.append(run)
        if ended and ended[-1] == SHRINKS and run.speeds.size:
            hopf.append(float(run.speeds[-1]))
    return joined(*runs), Ends((wall[0], wall[1]), tuple(hopf), tuple(states))


def _up_to_the_wall(
    problem: WhirlProblem, run: Sweep, speeds: _Float, unit: float, du: float
) -> Sweep:
    """``run``, which stopped at the eccentricity limit, continued from its last point with
    steps :data:`WALL_REFINEMENT` times smaller, so that the family ends within that share of
    a step of the limit (the step that crossed it is dropped, and it may be long)."""
    heading = float(np.sign(run.speeds[-1] - run.speeds[-2])) or 1.0
    scale = 1.0 / WALL_REFINEMENT
    tail = segment(
        problem,
        run.u[-1],
        speeds,
        float(run.speeds[-1]),
        du * scale,
        heading,
        speed_unit=unit * scale,
        max_steps=4 * WALL_REFINEMENT,
    )
    if tail.speeds.size < 2 or tail.folds.size:
        return run
    return Sweep(
        np.concatenate([run.speeds, tail.speeds[1:]]),
        np.concatenate([run.u, tail.u[1:]]),
        run.folds,
        run.fold_speeds,
        run.status,
        run.message,
    )


def _pieces(sweep: Sweep) -> list[slice]:
    """Vertex ranges between folds (monotone in speed), in arclength order."""
    edges = [0, *(sweep.folds + 1).tolist(), sweep.speeds.size - 1]
    return [slice(a, b + 1) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]


def _vertex_values(problem: WhirlProblem, sweep: Sweep) -> dict[str, _Float]:
    """Measures, whirl ratio and largest Floquet real part [1/s] at every continuation point
    (:func:`_growth_rates`)."""
    measures = problem.measures(sweep.u)
    pairs = list(zip(sweep.u, sweep.speeds.tolist(), strict=True))
    return {
        "rotor_amplitude": measures["rotor"],
        "journal_amplitude": measures["journal"],
        "support_amplitude": measures["support"],
        "eccentricity_ratio": measures["eccentricity"],
        "whirl_ratio": np.array([problem.whirl_ratio(u, w) for u, w in pairs]),
        "growth_rate": _growth_rates(problem, sweep),
    }


def _interpolate(w: _Float, values: _Float, at: _Float) -> _Float:
    """``values`` at the continuation speeds ``w`` (increasing) interpolated to ``at``: the
    monotone piecewise-cubic Hermite interpolant (Fritsch & Carlson 1980, SIAM J. Numer. Anal.
    17), third order on smooth stretches and without overshoot near a fold, where the family
    turns steeply; linear on fewer than three points or where ``w`` repeats."""
    if w.size < 3 or np.any(np.diff(w) <= 0.0):
        out: _Float = np.interp(at, w, values)
        return out
    return np.asarray(PchipInterpolator(w, values)(at), dtype=float)


def _growth_rates(problem: WhirlProblem, sweep: Sweep) -> _Float:
    """Largest Floquet real part [1/s] along the sweep: computed (:func:`_growth_rate`) at
    every continuation point where it decides something, interpolated elsewhere.

    First at :data:`HILL_POINTS` points spread along the sweep (and its ends and folds, where
    stability changes); wherever two neighbouring computed values differ in sign, at every
    point between them, so that each stability change is located to one continuation step,
    as if all were computed. In between, linear interpolation along the sweep."""
    n = sweep.speeds.size
    rates = np.full(n, np.nan)
    picks = set(np.linspace(0, n - 1, min(n, HILL_POINTS)).round().astype(int).tolist())
    picks |= set((sweep.folds + 1).tolist()) | set(sweep.folds.tolist())
    todo = sorted(picks)
    while todo:
        for k in todo:
            rates[k] = _growth_rate(problem, sweep.u[k], float(sweep.speeds[k]))
        known = np.flatnonzero(np.isfinite(rates))
        flips = np.flatnonzero(np.sign(rates[known[:-1]]) != np.sign(rates[known[1:]]))
        todo = [k for f in flips for k in range(known[f] + 1, known[f + 1])]
    known = np.flatnonzero(np.isfinite(rates))
    filled: _Float = np.interp(np.arange(n), known, rates[known])
    return filled


def _growth_rate(problem: WhirlProblem, u: _Float, omega: float) -> float:
    """Largest Floquet real part [1/s] of the orbit ``u``, by Hill's method on at most
    ``problem.hill_harmonics`` of its harmonics (Hill's eigenproblem grows as ``H^3``; the
    orbit's higher harmonics, which the truncation check adds at the 0.1 % level, move the
    exponents by as little: checked in the tests)."""
    if problem.basis.harmonics > problem.hill_harmonics:
        small, u_small = problem.resized(problem.basis.truncated(problem.hill_harmonics), u)
        try:
            return float(np.max(small.floquet_exponents(u_small, omega).real, initial=-np.inf))
        except ContactError:  # the truncated orbit of one at the wall may pass it
            pass
    return float(np.max(problem.floquet_exponents(u, omega).real, initial=-np.inf))


def _on_grid(
    sweep: Sweep, values: dict[str, _Float], speeds: _Float
) -> dict[str, npt.NDArray[np.generic]]:
    """The family at the requested speeds: on every piece between folds, each covered speed
    (in the piece's direction) with the values interpolated between the continuation points
    (:func:`_interpolate`; steps of at most 1/:data:`SPEED_PIECES` of the range: the tests bound
    the error), then the fold vertex closing the piece (grid -1)."""
    columns: dict[str, list[npt.NDArray[np.generic]]] = {
        k: [] for k in ("speeds", *values, "grid", "fold", "segment")
    }
    pieces = _pieces(sweep)
    for number, piece in enumerate(pieces):
        w = sweep.speeds[piece]
        order = np.argsort(w)
        inside = np.flatnonzero((speeds >= w[order[0]]) & (speeds <= w[order[-1]]))
        if w[-1] < w[0]:
            inside = inside[::-1]
        fold = number < len(pieces) - 1
        at = np.append(speeds[inside], w[-1]) if fold else speeds[inside]
        columns["speeds"].append(at)
        for key, value in values.items():
            column = _interpolate(w[order], value[piece][order], at)
            if fold:
                column[-1] = value[piece][-1]
            columns[key].append(column)
        columns["grid"].append(np.append(inside, -1) if fold else inside)
        columns["fold"].append(np.arange(at.size) == inside.size)
        columns["segment"].append(np.full(at.size, number))
    return {k: np.concatenate(v) for k, v in columns.items()}


def traced_family(
    problem: WhirlProblem, omega: float, u0: _Float, speeds: _Float
) -> WhirlFamily | None:
    """The family through the orbit ``u0`` at ``omega`` [rad/s] on the requested ``speeds``:
    continued both ways, its truncation adapted and checked, its values on the grid; None
    if it has no point on the grid."""
    sweep, ends = _trace(problem, u0, omega, speeds)
    if sweep.speeds.size < 2:
        return None
    harmonics = adapted_harmonics(problem, sweep, most=problem.most_harmonics)
    if harmonics != problem.basis.harmonics:
        problem, u0 = problem.resized(problem.basis.with_harmonics(harmonics), u0)
        u0 = newton(problem, u0, omega).u
        sweep, ends = _trace(problem, u0, omega, speeds)
    points = _on_grid(sweep, _vertex_values(problem, sweep), speeds)
    if points["speeds"].size == 0:
        return None
    last = (0, points["speeds"].size - 1)
    return WhirlFamily(
        **points,  # type: ignore[arg-type]
        wall_ends=tuple(i for i, hit in zip(last, ends.wall, strict=True) if hit),
        hopf_ends=ends.hopf,
        wall_states=ends.states,
        harmonics=harmonics,
        truncation_change=truncation_change(problem, sweep),
        status=sweep.status,
        message=sweep.message,
    )


def free_whirl_family(
    sc: Scaled, curve: Curve, speeds: _Float, known: list[WhirlFamily]
) -> tuple[WhirlFamily | None, bool]:
    """The family through the free-whirl ``curve`` (module docstring) on ``speeds`` [rad/s]
    and whether a start was found: (None, True) when its start lies on one of ``known``,
    (None, False) when the unbalance homotopy fails at every start tried."""
    problem = rotating_problem(sc.system, START_HARMONICS, sc.omega_ref)
    start = _start(sc, problem, curve)
    if start is None:
        return None, False
    omega, u0 = start
    rotor = float(problem.measures(u0[None])["rotor"][0])
    if any(_passes(f, omega, rotor) for f in known):
        return None, True
    return traced_family(problem, omega, u0, speeds), True


def _passes(family: WhirlFamily, omega: float, rotor: float) -> bool:
    """Has ``family`` an orbit at the requested speed ``omega`` [rad/s] whose rotor amplitude
    is within :data:`START_RTOL` of ``rotor`` [m] (interpolated values: a looser test than
    :func:`same_family`)?"""
    at = (family.grid >= 0) & np.isclose(family.speeds, omega, rtol=1e-12, atol=0.0)
    return bool(np.any(np.abs(family.rotor_amplitude[at] - rotor) <= START_RTOL * rotor))


def hopf_family(sc: Scaled, eps: float, omega: float, speeds: _Float) -> WhirlFamily | None:
    """The family born at the Hopf point ``(eps, omega)`` of the synchronous orbit
    (:func:`hopf_start`) on ``speeds`` [rad/s]; None if none is found."""
    problem = rotating_problem(sc.system, START_HARMONICS, sc.omega_ref)
    start = hopf_start(sc, problem, eps, omega, (float(speeds[0]), float(speeds[-1])))
    return None if start is None else traced_family(problem, *start, speeds)


def _start(sc: Scaled, problem: RotatingBalance, curve: Curve) -> tuple[float, _Float] | None:
    """A start of the family on ``curve``: its requested speeds whose orbit is not close to
    the wall, tried at :data:`START_QUANTILES` of them until the unbalance homotopy succeeds
    (it fails where the unbalance quenches the whirl: there the family does not exist)."""
    ok = np.flatnonzero((curve.grid >= 0) & (curve.eps < SEED_ECCENTRICITY_MAX))
    if ok.size == 0:
        return None
    tried = dict.fromkeys(int(ok[round(q * (ok.size - 1))]) for q in START_QUANTILES)
    for point in tried:
        omega = float(curve.nu[point] * sc.omega_ref)
        u = add_unbalance(problem, free_whirl_start(sc, problem, curve, point), omega)
        if u is not None:
            return omega, u
    return None


def same_family(family: WhirlFamily, known: list[WhirlFamily]) -> bool:
    """Is ``family`` one of ``known``: an orbit at a requested speed with the same rotor
    amplitude (within :data:`SAME_ORBIT_RTOL`) as one of theirs?"""
    for other in known:
        common, mine, theirs = np.intersect1d(family.grid, other.grid, return_indices=True)
        mine, theirs = mine[common >= 0], theirs[common >= 0]
        a, b = family.rotor_amplitude[mine], other.rotor_amplitude[theirs]
        if np.any(np.abs(a - b) <= SAME_ORBIT_RTOL * np.maximum(a, b)):
            return True
    return False


# --- families born at a Hopf point of the synchronous orbit --------------------------------------

#: A family is started from a Hopf point with its relative whirl at this amplitude [x C].
HOPF_START_AMPLITUDE = 0.01


def hopf_start(
    sc: Scaled, problem: RotatingBalance, eps: float, omega: float, bounds: tuple[float, float]
) -> tuple[float, _Float] | None:
    """A small orbit of the family born at a Hopf point of the synchronous orbit (``eps`` at
    ``omega`` [rad/s], close to the crossing), as ``(speed [rad/s], unknowns)``; None if none
    is found.

    Hopf's theorem (e.g. Seydel 2010, §7.4): the orbit is born with the shape and frequency of
    the critical rotating-frame mode ``(v, i beta)``: ``u = u_s + a Re(v e^{i tau})``,
    ``Omega = beta``. The mode is computed with the relative orbit on +x
    (:func:`rjcalc.linear.rotating.rotating_state_matrix`), so it is turned by the orbit's
    phase; its time origin is set by the phase condition (``v`` real on the relative ``x``).
    Newton's method then corrects the orbit with the speed unknown and the whirl's cosine
    coefficient on the relative ``x`` fixed at :data:`HOPF_START_AMPLITUDE`
    (:func:`amplitude_fixed`).
    """
    nu = np.array([omega / sc.omega_ref])
    x, phi = synchronous_phase(sc, np.array([eps]), nu)
    z_sync = sc.orbit(x, nu, phi, forced=True)[0]  # Z/C (N,), unbalance along +x
    vals, vecs = np.linalg.eig(rotating_state_matrix(sc.system, np.array([eps]), omega, omega)[0])
    osc = np.flatnonzero(vals.imag > COMPLEX_TOL * omega)
    if osc.size == 0:
        return None
    k = osc[np.argmax(vals[osc].real)]
    pairs = vecs[: problem.n_coords, k].reshape(-1, 2)  # (N, 2) complex (x, y) per coordinate
    c, s_ = x[0].real / abs(x[0]), x[0].imag / abs(x[0])
    turned = np.column_stack(
        [c * pairs[:, 0] - s_ * pairs[:, 1], s_ * pairs[:, 0] + c * pairs[:, 1]]
    )
    mode = turned.ravel()  # (2N,) complex
    rel_x = problem.system.relative(np.eye(problem.n_coords))[0] @ mode
    if abs(rel_x) == 0.0:
        return None
    mode = mode / rel_x  # relative x of the mode: 1 (real): the phase condition holds
    coeffs = np.zeros((problem.basis.size, problem.n_coords))
    coeffs[0, 0::2], coeffs[0, 1::2] = z_sync.real, z_sync.imag
    coeffs[1] = HOPF_START_AMPLITUDE * mode.real
    coeffs[2] = -HOPF_START_AMPLITUDE * mode.imag
    u = np.append(coeffs.ravel(), float(vals[k].imag) / problem.omega_ref)
    return amplitude_fixed(problem, u, omega, HOPF_START_AMPLITUDE, bounds)


def amplitude_fixed(
    problem: WhirlProblem,
    u: _Float,
    speed: float,
    amplitude: float,
    bounds: tuple[float, float],
) -> tuple[float, _Float] | None:
    """The orbit near ``(u, speed)`` whose whirl (``problem.whirl_row``) has the size
    ``amplitude`` [x C], the speed unknown (:func:`rjcalc.hbm.balance.bordered_newton`; a
    family leaves its Hopf or Neimark–Sacker point nearly vertically in speed, so the
    amplitude, not the speed, fixes a point on it); None unless it is a genuine whirl."""
    row = np.append(problem.whirl_row, 0.0)
    found = bordered_newton(problem, u, speed, row, amplitude, bounds)
    if found is None or not _is_whirl(problem, found[1], found[0]):
        return None
    return found
