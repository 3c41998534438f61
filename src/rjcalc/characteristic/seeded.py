"""Periodic and torus families started from a settled time integration or a period doubling.

Where a loaded rotor's sweep meets a speed with no stable synchronous orbit and no stable whirl
torus, :mod:`.loaded` integrates the motion in time until it has settled
(:func:`rjcalc.transient.settle`). What it settles on seeds a family of harmonic
balance, which then gives that state at every speed it reaches:

* a **periodic** motion of period ``m`` revolutions (``m = 2``: the whirl locked at half the
  spin, phase-locked inside its resonance tongue, where no torus with a free whirl frequency
  exists) is fitted by least squares on the Fourier basis in ``tau = omega t / m``, corrected
  by Newton's method (:class:`rjcalc.hbm.balance.HarmonicBalance` with ``period = m``) and
  continued both ways in speed through folds; stability by Hill's method, truncation checked
  by doubling, as for the synchronous orbit;
* a **quasi-periodic** motion is fitted on the torus basis with the whirl frequency of its
  spectrum (:class:`rjcalc.hbm.torus.TorusBalance`), corrected and traced as a whirl torus
  (:func:`.whirl_orbits.traced_family`).

The fit is exact up to the truncation for a settled motion; where Newton's method does not
converge from it the speed keeps the integration's values alone.

The period-2 family is also started, without integration, at a period-doubling point of the
synchronous orbit (:func:`period_doubled_family`): where the whirl is born locked at half the
spin.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ..hbm.aft import FourierBasis, default_samples, synthesis_matrix
from ..hbm.balance import (
    CONTINUATION_U_STEP,
    HarmonicBalance,
    HbmAfc,
    HbmBranch,
    Sweep,
    adapted_harmonics,
    bordered_newton,
    branch_of,
    joined,
    newton,
    reference_force,
    segment,
    truncation_change,
)
from ..model import System
from ..transient.integrate import TransientResult
from .whirl_orbits import START_HARMONICS, WhirlFamily, traced_family
from .whirl_tori import synchronous_mode, torus_problem

_Float = npt.NDArray[np.float64]

#: Harmonics of the spin per revolution of period kept at the start (H = this x m).
HARMONICS_PER_PERIOD = 3


def trajectory(system: System, result: TransientResult) -> tuple[_Float, _Float]:
    """The samples ``t`` (n,) [s] and all coordinates ``q`` (n, 2N) [m] of a transient run."""
    lay = system.layout
    q = np.zeros((result.t.size, lay.n_real))
    q[:, 2 * lay.disk : 2 * lay.disk + 2] = result.rotor_xy.T
    q[:, 2 * lay.journal : 2 * lay.journal + 2] = result.journal_xy.T
    if lay.support is not None and result.support_xy is not None:
        q[:, 2 * lay.support : 2 * lay.support + 2] = result.support_xy.T
    return result.t, q


def _both_ways(problem: HarmonicBalance, u0: _Float, omega: float, speeds: _Float) -> Sweep:
    """Continuation from ``u0`` at ``omega`` down to ``speeds[0]`` and up to ``speeds[-1]``,
    joined in arclength order (speed rising). A subharmonic family (period > 1) also ends
    where its subharmonics vanish (:data:`SUBHARMONIC_MIN`): it meets the synchronous orbit
    there, at a period doubling (and would come back on its mirror image, the same orbits
    shifted by one revolution)."""

    def meets_synchronous(u: _Float, lam: float) -> str | None:
        if problem.period > 1 and _subharmonic_size(problem, u) < SUBHARMONIC_MIN:
            return "the subharmonic vanishes: the family meets the synchronous orbit"
        return None

    down, up = (
        segment(problem, u0, speeds, omega, CONTINUATION_U_STEP, direction, guard=meets_synchronous)
        for direction in (-1.0, 1.0)
    )
    return joined(down, up)


#: Family = (branch, the problem it was computed on, its truncation change).
Family = tuple[HbmBranch, HarmonicBalance, float]
#: A period-doubled family is started with its first subharmonic at this size [x C] ...
PD_START_AMPLITUDE = 0.01
#: ... and is one while that subharmonic's radius stays above this [x C].
SUBHARMONIC_MIN = 1e-3


def _period_problem(
    system: System, harmonics: int, period: int, omega_ref: float
) -> HarmonicBalance:
    basis = FourierBasis(harmonics, default_samples(harmonics))
    return HarmonicBalance(system, basis, reference_force(system, omega_ref), period)


def periodic_family(
    system: System, result: TransientResult, period: int, speeds: _Float
) -> Family | None:
    """The family of period-``period`` orbits through the settled periodic motion ``result``
    (module docstring) over ``speeds`` [rad/s] (:func:`subharmonic_family`); None if Newton's
    method does not converge from the fit."""
    omega = result.speed
    h = HARMONICS_PER_PERIOD * period
    problem = _period_problem(system, h, period, float(speeds[-1]))
    t, q = trajectory(system, result)
    basis_at = synthesis_matrix(h, omega * t / period)
    coefficients = np.linalg.lstsq(basis_at, q, rcond=None)[0]
    first = newton(problem, coefficients.ravel() / problem.clearance, omega)
    return subharmonic_family(problem, first.u, omega, speeds) if first.converged else None


def period_doubled_family(
    system: System, hbm: HbmAfc, omega: float, speeds: _Float
) -> Family | None:
    """The period-2 family born at the period-doubling point ``omega`` [rad/s] of the
    synchronous orbit (the whirl locked at half the spin from its onset): started, by the
    flip-bifurcation theorem (Kuznetsov 2004, §4.4), as ``q = q_s(omega t) + a Re(e^{i omega
    t / 2} p(omega t))`` with the critical Floquet mode ``p`` (exponent ``i omega / 2``), on
    the basis in ``tau = omega t / 2``; corrected with the speed unknown and the first
    subharmonic's larger coefficient on the journal's relative ``x`` fixed at
    :data:`PD_START_AMPLITUDE` (:func:`rjcalc.hbm.balance.bordered_newton`); then
    :func:`subharmonic_family`. None if no such orbit is found."""
    found = synchronous_mode(system, hbm, omega)
    if found is None:
        return None
    u_sync, _, mode, sync = found
    h = min(2 * sync.basis.harmonics, 2 * HARMONICS_PER_PERIOD)
    problem = _period_problem(system, h, 2, float(speeds[-1]))
    tau = 2.0 * np.pi * np.arange(problem.basis.samples) / problem.basis.samples
    along = synthesis_matrix(sync.basis.harmonics, 2.0 * tau)
    orbit = along @ u_sync.reshape(sync.basis.size, sync.n_coords)
    shape = np.real(np.exp(1j * tau)[:, None] * (along @ mode))
    rel = system.relative(np.eye(problem.n_coords))[0]
    orbit_c = problem.basis.analysis @ orbit
    shape_c = problem.basis.analysis @ shape
    pick = int(np.argmax(np.abs([shape_c[1] @ rel, shape_c[2] @ rel]))) + 1
    size = float(shape_c[pick] @ rel)
    if size == 0.0:
        return None
    u0 = (orbit_c + PD_START_AMPLITUDE / size * shape_c).ravel()
    row = np.zeros((problem.basis.size, problem.n_coords))
    row[pick] = rel
    bounds = (float(speeds[0]), float(speeds[-1]))
    start = bordered_newton(problem, u0, omega, row.ravel(), PD_START_AMPLITUDE, bounds)
    if start is None or _subharmonic_size(problem, start[1]) < SUBHARMONIC_MIN:
        return None
    return subharmonic_family(problem, start[1], start[0], speeds)


def _subharmonic_size(problem: HarmonicBalance, u: _Float) -> float:
    """Largest coefficient pair [x C] of the harmonics that are not multiples of the spin."""
    zh = problem.relative_coefficients(u) / problem.clearance
    k = np.arange(1, problem.basis.harmonics + 1)
    sizes = np.hypot(np.hypot(zh[1::2, 0], zh[1::2, 1]), np.hypot(zh[2::2, 0], zh[2::2, 1]))
    return float(np.max(np.where(k % problem.period != 0, sizes, 0.0), initial=0.0))


def subharmonic_family(
    problem: HarmonicBalance, u0: _Float, omega: float, speeds: _Float
) -> Family | None:
    """The family through the orbit ``u0`` at ``omega`` of ``problem`` (period ``m``), continued
    both ways over ``speeds`` through folds, its truncation adapted and checked: its branch
    (kind ``"whirl"`` with the whirl ratio of its strongest harmonic that is not a multiple of
    the spin; ``"synchronous"`` for period 1), the problem and the truncation change; None if
    the adapted truncation loses the orbit."""
    sweep = _both_ways(problem, u0, omega, speeds)
    harmonics = adapted_harmonics(problem, sweep)
    if harmonics != problem.basis.harmonics:
        problem, u_start = problem.resized(problem.basis.with_harmonics(harmonics), u0)
        start = newton(problem, u_start, omega)
        if not start.converged:
            return None
        sweep = _both_ways(problem, start.u, omega, speeds)
    branch, _ = branch_of(problem, sweep)
    change = truncation_change(problem, sweep)
    period = problem.period
    ratio = 1.0 if period == 1 else _whirl_ratio(problem, sweep.u)
    family = HbmBranch(
        kind="synchronous" if period == 1 else "whirl",
        speeds=branch.speeds,
        rotor_amplitude=branch.rotor_amplitude,
        journal_amplitude=branch.journal_amplitude,
        support_amplitude=branch.support_amplitude,
        eccentricity_ratio=branch.eccentricity_ratio,
        whirl_ratio=np.full(branch.speeds.size, ratio),
        stable=branch.stable,
        growth_rate=branch.growth_rate,
        coefficients=branch.coefficients,
    )
    return family, problem, change


def _whirl_ratio(problem: HarmonicBalance, u: _Float) -> float:
    """Frequency / spin of the strongest harmonic of the journal's relative motion, over the
    family, that is not a multiple of the spin: ``k / m``."""
    zh = problem.relative_coefficients(u)  # (n, P, 2)
    size = np.sqrt(np.sum(zh[:, 1::2] ** 2 + zh[:, 2::2] ** 2, axis=-1)).max(axis=0)  # (H,)
    k = np.arange(1, problem.basis.harmonics + 1)
    size = np.where(k % problem.period != 0, size, -1.0)
    return float(k[int(np.argmax(size))]) / problem.period


def torus_family(system: System, result: TransientResult, speeds: _Float) -> WhirlFamily | None:
    """The whirl-torus family through the settled quasi-periodic motion ``result`` over
    ``speeds`` [rad/s]: the torus fitted with the spectrum's whirl frequency and the phase of
    its harmonic (0, 1) set by the phase condition, corrected, traced; None if Newton's
    method does not converge from the fit."""
    omega = result.speed
    whirl = result.whirl_frequency_ratio * omega
    if whirl <= 0.0:
        return None
    problem = torus_problem(system, START_HARMONICS, float(speeds[-1]))
    basis = problem.basis
    t, q = trajectory(system, result)
    rel = system.relative(np.eye(problem.n_coords))[0]
    j = basis.index(0, 1)
    shift = 0.0
    for _ in range(2):  # fit, then refit with the whirl's phase moved to the cosine
        angles = np.column_stack([omega * t, whirl * t - shift])
        coefficients = np.linalg.lstsq(basis.synthesis_at(angles), q, rcond=None)[0]
        shift += float(np.arctan2(coefficients[j + 1] @ rel, coefficients[j] @ rel))
    u0 = np.append(coefficients.ravel() / problem.clearance, whirl / problem.omega_ref)
    start = newton(problem, u0, omega)
    if not start.converged:
        return None
    return traced_family(problem, omega, start.u, speeds)
