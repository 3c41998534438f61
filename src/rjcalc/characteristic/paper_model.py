"""The paper's fast estimator, corrected (docs/physics.md §5, item 4–8; ``method = "paper"``).

Kydyrbekuly, Ibrayev & Rakhmatullayeva, "Nonlinear vibrations of the rotor – journal bearings
system", eqs. (9)–(12). Eq. (9) is eq. (2) with ``m0 = 0``, ``k2 = 0`` and no unbalance: a rotor
of mass ``m`` on a "shaft" of stiffness ``c`` and damping ``k1`` (the paper's lumped values: all
``n`` supports together) whose massless journals run in ``n`` rigid bearings::

    m z2'' + c (z2 - z3) + k1 (z2' - z3') = 0
    c (z2 - z3) + k1 (z2' - z3') = n (P_e - i P_phi) e^{i phi}          (n = 2 in the paper)

with ``z3 = e e^{i phi}`` the journal in its bearing and ``P_e = -F_r``, ``P_phi = F_t`` the film
force of one bearing (:func:`rjcalc.film.film_force_polar`). The circular whirl
``z2 = delta a e^{i(Omega t - gamma)}``, ``z3 = delta chi e^{i Omega t}`` makes the first line::

    (1 - alpha^2 + i D alpha) a e^{-i gamma} = (1 + i D alpha) chi,
    alpha = Omega / sqrt(c/m),   D = k1 / sqrt(c m)                          (eq. (11))

whose real and imaginary parts are the paper's (11) (with these definitions; the printed
``D = k1/(m Omega)`` does not give (11), and the printed ``alpha = 1/sqrt(1 - D^2)`` is not a
definition but the onset, below). Its unique solution (the printed (12) is
wrong, see :func:`printed_eq12`) is::

    a^2 = chi^2 (1 + D^2 alpha^2) / ((1 - alpha^2)^2 + D^2 alpha^2),
    tan gamma = D alpha^3 / (1 - alpha^2 + D^2 alpha^2),   0 < gamma < pi.    (corrected (12))

(12) leaves ``chi`` and ``Omega`` open. The second line of (9) closes it: with the first line it
reads ``m Omega^2 delta a e^{-i gamma} = n (P_e - i P_phi)``, i.e. the phase
``tan gamma = P_phi / P_e`` and the magnitude ``m Omega^2 delta a = n |P_e - i P_phi|``. On a
circular orbit (``eps' = 0``, ``phi' = Omega``) every film model gives forces proportional to
``w = omega - 2 Omega`` times a function of ``chi`` (for ``w > 0``), so for each ``chi`` the phase
fixes ``alpha`` (a cubic with one positive root) and the magnitude then gives the spin explicitly::

    omega(chi) = 2 Omega + m Omega^2 delta a / (n |P_e - i P_phi|_{w=1})

This is the self-excited whirl branch, parametrised by ``chi``; ``chi -> 0`` is its onset (the
Hopf point of the centred journal, whirl at ``alpha = 1/sqrt(1 - D^2)``: the paper's
"definition" of ``alpha`` is this onset). The branch is an *exact* circular orbit of the
equivalent model; the estimator's approximation lies in the mapping of a real system onto that
model (:func:`equivalent_model`) and in superposing the linear synchronous response on it.

Also here: the whirl orbits' stability (eigenvalues in the frame turning with the whirl), the
centred journal's linear eigenvalues (synchronous branch stability, zones), the linear unbalance
response, and the run-up / run-down a user would see (:class:`PaperResponse`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..film.forces import film_force_polar
from ..film.linearisation import film_coefficients
from ..linear.rotating import orbit_film_coefficients, rotating_frame_matrix
from ..model import FILM_MODELS, Bearing, Layout, System

#: The paper's film model for eq. (9): infinitely long bearing, Gümbel half film.
PAPER_FILM_MODEL = "long_half"
#: Parameter points on the whirl branch, ``chi = ECCENTRICITY_LIMIT t^2``, t uniform in (0, 1].
BRANCH_POINTS = 1500
#: An eigenvalue counts as unstable when its real part exceeds this many times the computed
#: phase-mode eigenvalue (its exact value is 0: the computed one measures the numerical error) ...
_NEUTRAL_MARGIN = 10.0
#: ... plus this fraction of the whirl speed (round-off floor).
_STABILITY_FLOOR = 1e-12
_BISECTIONS = 60  # halvings of the alpha bracket: 2^-60 relative, below double precision
_MAX_DOUBLINGS = 200  # of the alpha bracket (2^200: far beyond any physical alpha)
_SECANT_ITERATIONS = 40
_SPEED_RTOL = (
    1e-12  # relative residual in spin of a sampled orbit (noise floor ~1e-13 near contact)
)
_BRACKET_ULPS = 4.0  # a bracket this many ulp wide in chi has converged
_FLAT_RTOL = 1e-12  # relative change in spin below which a branch step counts as flat
_Num = float | np.ndarray  # a scalar or an array of them, broadcast
#: Coordinates of the eq. (9) model: rotor ``z2`` (0), massless journal ``z3`` (1), rigid bearings.
LAYOUT = Layout(n_coords=2, disk=0, journal=1, support=None)


# --- eqs. (11) and (12) --------------------------------------------------------------------------


def eq11_residual(
    a: _Num, gamma: _Num, chi: _Num, alpha: _Num, damping: _Num
) -> tuple[np.ndarray, np.ndarray]:
    """Residuals of the paper's eq. (11) (both lines), dimensionless, arrays broadcast.

    ``-a alpha^2 cos g + a cos g - chi + D a alpha sin g`` and
    ``a alpha^2 sin g - a sin g - D alpha chi + D a alpha cos g``: the real and imaginary parts of
    ``(1 - alpha^2 + i D alpha) a e^{-i g} - (1 + i D alpha) chi`` (module docstring).
    """
    c, s = np.cos(gamma), np.sin(gamma)
    r1 = -a * alpha**2 * c + a * c - chi + damping * a * alpha * s
    r2 = a * alpha**2 * s - a * s - damping * alpha * chi + damping * a * alpha * c
    return r1, r2


def corrected_eq12(
    chi: npt.ArrayLike, alpha: npt.ArrayLike, damping: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """The unique solution ``(a, gamma)`` of eq. (11) (docs/physics.md §5, item 6), broadcast.

    ``a = chi sqrt((1 + D^2 alpha^2)/((1 - alpha^2)^2 + D^2 alpha^2))`` (rotor amplitude / delta),
    ``gamma = atan2(D alpha^3, 1 - alpha^2 + D^2 alpha^2)`` [rad], the rotor's phase lag behind the
    journal, in ``[0, pi)``. ``alpha = Omega/sqrt(c/m)``, ``D = k1/sqrt(c m)``.
    """
    chi, alpha, damping = (np.asarray(v, float) for v in (chi, alpha, damping))
    da2 = (damping * alpha) ** 2
    a = chi * np.sqrt((1.0 + da2) / ((1.0 - alpha**2) ** 2 + da2))
    gamma = np.arctan2(damping * alpha**3, 1.0 - alpha**2 + da2)
    return a, gamma


def printed_eq12(
    chi: npt.ArrayLike, alpha: npt.ArrayLike, damping: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """The paper's eq. (12) **as printed — wrong**, kept only to show the error.

    ``a = chi^2 (1 + D^2 alpha^2)/((1 - alpha^2)^2 + D^2 alpha^2)`` (the right ``a^2``, not
    ``a``) and ``gamma = (a/chi) D alpha^3/(1 + D^2 alpha^2)`` (neither the angle nor its
    tangent). It does not satisfy eq. (11) (see the tests); use :func:`corrected_eq12`.
    """
    chi, alpha, damping = (np.asarray(v, float) for v in (chi, alpha, damping))
    da2 = (damping * alpha) ** 2
    a = chi**2 * (1.0 + da2) / ((1.0 - alpha**2) ** 2 + da2)
    gamma = a / chi * damping * alpha**3 / (1.0 + da2)
    return a, gamma


def whirl_alpha(tan_gamma: npt.ArrayLike, damping: npt.ArrayLike) -> np.ndarray:
    """Whirl frequency ratio ``alpha`` whose corrected-(12) phase has tangent ``tan_gamma``.

    Solves ``D alpha^3 cos g - sin g (1 - (1 - D^2) alpha^2) = 0`` for ``alpha > 0`` (``g`` in
    ``(0, pi/2]``; ``tan_gamma = inf`` allowed): the left side is ``-sin g`` at 0 and increasing
    where it vanishes, so the root is unique (Descartes). Returns NaN where no root exists
    (``tan_gamma = inf`` with ``D >= 1``, or ``D = 0``). Arrays broadcast; bisection to 2^-60.
    """
    t, d = np.broadcast_arrays(np.asarray(tan_gamma, float), np.asarray(damping, float))
    g = np.arctan(t)
    cg = np.where(np.isinf(t), 0.0, np.cos(g))  # exactly 0 at 90°: no cubic term
    sg = np.sin(g)

    def cubic(x: np.ndarray) -> np.ndarray:
        value: np.ndarray = d * x**3 * cg - sg * (1.0 - (1.0 - d**2) * x**2)
        return value

    # upper bracket: grow until the cubic is positive (it is for large x unless no root exists)
    hi = np.ones_like(g)
    exists = (d > 0.0) & ((cg > 0.0) | (d < 1.0))
    for _ in range(_MAX_DOUBLINGS):
        grow = exists & (cubic(hi) <= 0.0)
        if not np.any(grow):
            break
        hi = np.where(grow, 2.0 * hi, hi)
    lo = np.zeros_like(g)
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        below = cubic(mid) <= 0.0
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return np.where(exists, 0.5 * (lo + hi), np.nan)


# --- the equivalent model ------------------------------------------------------------------------


@dataclass(frozen=True)
class EquivalentModel:
    """The paper's eq. (9) model a :class:`~rjcalc.model.System` is mapped onto.

    mass ``m`` [kg]; stiffness ``c`` and damping ``k1`` of the elastic element between rotor and
    journals, all ``n`` bearings together [N/m], [N s/m]; bearing (its ``film_model`` is the one
    used), viscosity [Pa s]; support_stiffness / support_damping: per support [N/m], [N s/m]
    (``None``: rigid supports; used to split the motion into support and journal parts);
    unbalance ``e_u`` [m] for the synchronous part; notes: what the mapping assumed or dropped.
    """

    mass: float
    stiffness: float
    damping: float
    bearing: Bearing
    viscosity: float
    support_stiffness: float | None
    support_damping: float
    unbalance: float
    notes: tuple[str, ...] = ()

    @property
    def natural_frequency(self) -> float:
        """``sqrt(c/m)`` [rad/s], the scale of ``alpha``."""
        return float(np.sqrt(self.stiffness / self.mass))

    @property
    def damping_ratio(self) -> float:
        """The paper's ``D = k1/sqrt(c m)`` (twice the usual damping ratio)."""
        return float(self.damping / np.sqrt(self.stiffness * self.mass))

    @property
    def count(self) -> int:
        return self.bearing.count

    @cached_property
    def film_coefficient(self) -> float:
        """:func:`centred_film_coefficient` of this model [N s/m], computed once."""
        return centred_film_coefficient(self)


def equivalent_model(system: System, film_model: str = PAPER_FILM_MODEL) -> EquivalentModel:
    """Map ``system`` onto the eq. (9) model (docs/physics.md §5, item 4). SI in and out.

    * rigid shaft on elastic supports (the paper's own case, eq. (2) with ``m0 = 0``): rotor
      mass ``m + n mj``, ``c = n c_s``, ``k1 = n k1_s``; the support mass is dropped.
    * flexible shaft on rigid supports: ``c = ks``, ``k1 = 0`` (model.py has no shaft damping,
      so ``D = 0`` and the estimator finds no circular whirl); journal masses dropped.
    * flexible shaft on elastic supports: ``c`` = series combination ``ks n c_s/(ks + n c_s)``,
      ``k1 = n k1_s (ks/(ks + n c_s))^2`` (the series spring–damper's loss to first order in
      ``k1_s``); journal and support masses dropped.
    * rigid shaft on rigid supports has no elastic element: :class:`InputError`.

    Always dropped: the disk's external damping ``k2`` (eq. (9) has ``k2 = 0``) and gravity (the
    estimator assumes an unloaded, vertical rotor). ``film_model`` defaults to the paper's long
    half film (eq. (9)); any of :data:`~rjcalc.model.FILM_MODELS` may be chosen.
    """
    if film_model not in FILM_MODELS:
        raise InputError("film_model", f"must be one of {FILM_MODELS}")
    rotor, support, n = system.rotor, system.support, system.n_bearings
    notes = ["external disk damping k2 dropped (eq. (9) has k2 = 0)"]
    if system.orientation == "horizontal":
        notes.append("gravity dropped: the estimator assumes an unloaded (vertical) rotor")
    ks = rotor.shaft_stiffness
    if ks is None and support is None:
        raise InputError(
            "support",
            "the paper's estimator needs an elastic element: a flexible shaft or elastic supports",
        )
    if ks is None:
        assert support is not None
        mass, c, k1 = system.rotating_mass, n * support.stiffness, n * support.damping
        notes.append("rigid shaft: c = n c_support, k1 = n k1_support, support mass dropped")
    elif support is None:
        mass, c, k1 = rotor.mass, ks, 0.0
        notes.append("flexible shaft on rigid supports: c = ks, k1 = 0, journal masses dropped")
    else:
        c_sup = n * support.stiffness
        share = ks / (ks + c_sup)
        mass, c, k1 = rotor.mass, c_sup * share, n * support.damping * share**2
        notes.append(
            "shaft and supports in series: c = ks n c_s/(ks + n c_s), "
            "k1 = n k1_s (ks/(ks + n c_s))^2; journal and support masses dropped"
        )
    b = system.bearing
    bearing = Bearing(b.diameter, b.length, b.radial_clearance, b.count, film_model)
    return EquivalentModel(
        mass=mass,
        stiffness=c,
        damping=k1,
        bearing=bearing,
        viscosity=system.viscosity,
        support_stiffness=None if support is None else support.stiffness,
        support_damping=0.0 if support is None else support.damping,
        unbalance=rotor.unbalance,
        notes=tuple(notes),
    )


# --- the whirl branch ----------------------------------------------------------------------------


@dataclass(frozen=True)
class WhirlOrbits:
    """Circular whirl orbits of the equivalent model, one per eccentricity ratio, arrays (k,).

    chi: journal eccentricity ratio; alpha: ``Omega/sqrt(c/m)``; whirl: ``Omega`` [rad/s];
    speed: the spin ``omega`` [rad/s] at which the orbit exists; a, gamma: corrected (12);
    rotor, journal, support: complex amplitudes [m] at ``t = 0`` (journal absolute; the journal
    relative to its sleeve is ``delta chi``, real).
    """

    chi: np.ndarray
    alpha: np.ndarray
    whirl: np.ndarray
    speed: np.ndarray
    a: np.ndarray
    gamma: np.ndarray
    rotor: np.ndarray
    journal: np.ndarray
    support: np.ndarray


def _unit_force(model: EquivalentModel, chi: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """``(P_e, P_phi)`` of one bearing [N] on a circular orbit at ``w = omega - 2 Omega = 1``."""
    f_r, f_t = film_force_polar(model.bearing, model.viscosity, chi, 0.0, 0.0, 1.0)
    return -f_r, f_t


def whirl_orbits(model: EquivalentModel, chi: npt.ArrayLike) -> WhirlOrbits:
    """The self-excited whirl branch at eccentricity ratios ``chi`` (k,) (module docstring).

    Phase ``tan gamma = P_phi/P_e`` -> ``alpha`` (:func:`whirl_alpha`); corrected (12) -> ``a``;
    magnitude ``m Omega^2 delta a = n |P_e - i P_phi|`` -> spin. NaN where no orbit exists.
    """
    chi = np.asarray(chi, float)
    p_e, p_phi = _unit_force(model, chi)
    tan_gamma = np.divide(p_phi, p_e, out=np.full_like(chi, np.inf), where=p_e > 0.0)
    d = model.damping_ratio
    alpha = whirl_alpha(tan_gamma, d)
    a, gamma = corrected_eq12(chi, alpha, d)
    whirl = alpha * model.natural_frequency
    delta = model.bearing.radial_clearance
    inertia = model.mass * whirl**2 * delta * a  # = n |P| (w) at the orbit
    speed = 2.0 * whirl + inertia / (model.count * np.hypot(p_e, p_phi))
    rotor = delta * a * np.exp(-1j * gamma)
    relative = delta * chi + 0j
    if model.support_stiffness is None:
        support = np.zeros_like(rotor)
    else:
        impedance = model.support_stiffness + 1j * whirl * model.support_damping
        with np.errstate(invalid="ignore"):  # NaN (no orbit) stays NaN, quietly
            support = model.mass * whirl**2 * rotor / (model.count * impedance)
    return WhirlOrbits(chi, alpha, whirl, speed, a, gamma, rotor, support + relative, support)


def whirl_onset(model: EquivalentModel) -> tuple[float, float] | None:
    """Hopf point ``(omega_0, Omega_0)`` [rad/s] where the whirl branch meets the centre.

    The limit ``chi -> 0`` of :func:`whirl_orbits`: the film's phase tends to 90° (half films:
    ``P_e = O(chi^2)``, ``P_phi = O(chi)``; full films: ``P_e = 0``), so ``alpha_0 =
    1/sqrt(1 - D^2)`` (the paper's "definition" of ``alpha``), corrected (12) gives
    ``A_0 = a/chi = sqrt(1 - D^2)/D`` and the magnitude closure
    ``omega_0 = 2 Omega_0 + m Omega_0^2 A_0/(n k_t)`` (:func:`centred_film_coefficient`).
    ``None`` for ``D = 0`` or ``D >= 1`` (no finite onset).
    """
    d = model.damping_ratio
    if not 0.0 < d < 1.0:
        return None
    whirl = model.natural_frequency / np.sqrt(1.0 - d**2)
    amplitude = np.sqrt(1.0 - d**2) / d
    kt = model.film_coefficient
    speed = 2.0 * whirl + model.mass * whirl**2 * amplitude / (model.count * kt)
    return float(speed), float(whirl)


def monotone_pieces(values: np.ndarray) -> list[slice]:
    """Slices of ``values`` (finite, (k,)) on which it is monotone, sharing end points.

    Steps below ``_FLAT_RTOL`` of the values are round-off (a branch can be flat to O(chi^4) at
    its Hopf point, e.g. the long full film) and take the direction of the step before them.
    """
    diff = np.diff(values)
    step = np.where(np.abs(diff) > _FLAT_RTOL * np.abs(values[1:]), np.sign(diff), 0.0)
    moving = np.flatnonzero(step)
    if moving.size == 0:
        return [slice(0, len(values))]
    # each flat step takes the direction of the last moving one (leading flat steps: the first)
    last = np.maximum.accumulate(np.where(step != 0.0, np.arange(step.size), -1))
    step = step[np.where(last >= 0, last, moving[0])]
    turns = np.flatnonzero(step[1:] != step[:-1]) + 1
    bounds = [0, *turns.tolist(), len(values) - 1]
    return [slice(lo, hi + 1) for lo, hi in zip(bounds[:-1], bounds[1:], strict=True) if hi > lo]


def branch_vertex(x: np.ndarray, y: np.ndarray, i: int) -> float:
    """Extreme value of the parabola through points ``i - 1, i, i + 1`` (a refined fold)."""
    (x0, x1, x2), (y0, y1, y2) = x[i - 1 : i + 2], y[i - 1 : i + 2]
    d01, d12 = (y1 - y0) / (x1 - x0), (y2 - y1) / (x2 - x1)
    curvature = (d12 - d01) / (x2 - x0)
    slope_at_x1 = d01 + curvature * (x1 - x0)
    return float(y1 - slope_at_x1**2 / (4.0 * curvature))


def solve_chi(
    model: EquivalentModel,
    chi_lo: np.ndarray,
    chi_hi: np.ndarray,
    speed_lo: np.ndarray,
    speed_hi: np.ndarray,
    targets: np.ndarray,
) -> np.ndarray:
    """Vectorised Illinois regula falsi for ``omega(chi) = target`` in ``[chi_lo, chi_hi]``.

    Stops when every residual is below ``_SPEED_RTOL`` of its target speed or its bracket has
    shrunk to round-off (``omega(chi)`` is steep near contact: a one-ulp step in ``chi`` can move
    it by more than ``_SPEED_RTOL``).
    """
    f_lo, f_hi = speed_lo - targets, speed_hi - targets
    side = np.zeros_like(targets)
    for _ in range(_SECANT_ITERATIONS):
        denom = np.where(f_hi != f_lo, f_hi - f_lo, 1.0)
        chi: np.ndarray = np.clip(chi_hi - f_hi * (chi_hi - chi_lo) / denom, chi_lo, chi_hi)
        f = whirl_orbits(model, chi).speed - targets
        collapsed = chi_hi - chi_lo <= _BRACKET_ULPS * np.spacing(chi_hi)
        if np.all((np.abs(f) <= _SPEED_RTOL * targets) | collapsed):
            break
        left = np.sign(f) == np.sign(f_lo)
        chi_lo, f_lo = np.where(left, chi, chi_lo), np.where(left, f, f_lo)
        chi_hi, f_hi = np.where(left, chi_hi, chi), np.where(left, f_hi, f)
        # Illinois: halve the stale end's value when the same end moved last time too
        f_hi = np.where(left & (side > 0), 0.5 * f_hi, f_hi)
        f_lo = np.where(~left & (side < 0), 0.5 * f_lo, f_lo)
        side = np.where(left, 1.0, -1.0)
    return chi


# --- linear parts: centred journal ---------------------------------------------------------------


def centred_film_coefficient(model: EquivalentModel) -> float:
    """``k_t`` [N s/m] of the centred journal: ``F = i k_t (omega - 2 Omega) z`` on small
    circular orbits, i.e. the linear film ``F = i k_t omega z - 2 k_t z'`` (cross-coupled
    stiffness ``k_t omega``, damping ``2 k_t``). Long half film: ``3 pi mu R^3 L / C^3``.
    Radial force is O(chi^2) at the centre for half films and zero on circular orbits for full
    films, so this is the whole linear part along circular (modal) motions. It is ``K_xy`` of
    the one film linearisation (:func:`rjcalc.film.film_coefficients`) at the centre, unit spin.
    """
    stiffness, _ = film_coefficients(model.bearing, model.viscosity, 0.0, 0.0, 0.0, 0.0, 1.0)
    return float(stiffness[0, 1])


def centred_eigenvalues(model: EquivalentModel, speeds: npt.ArrayLike) -> np.ndarray:
    """Eigenvalues ``s`` [1/s] (k, 3) of the equivalent model linearised about the centre.

    Massless journal, film ``F = i k_t omega z - 2 k_t z'`` (:func:`centred_film_coefficient`):
    ``m s^2 (S + B) + S B = 0`` with ``S = c + k1 s``, ``B = n k_t (2 s - i omega)``, a complex
    cubic (isotropic system: ``Im s > 0`` forward, ``< 0`` backward modes), solved as the
    eigenvalues of its companion matrices. It is the complex form of
    :func:`rjcalc.linear.rotating.rotating_frame_matrix` at ``frame = 0`` with the centred film
    (whose real eigenvalues are these and their conjugates; tested). Exact for full films
    (linear at the centre); a half film has no linearisation at the centre (its force is only
    positively homogeneous), so there the cubic is exact for neutral circular modes, i.e. at the
    onset, and a model elsewhere.
    """
    w = np.atleast_1d(np.asarray(speeds, float))
    m, c, k1, n = model.mass, model.stiffness, model.damping, model.count
    kt = model.film_coefficient
    lead = m * (k1 + 2.0 * n * kt)
    coeffs = [
        np.full_like(w, lead) + 0j,
        m * c - 1j * m * n * kt * w + 2.0 * n * kt * k1,
        2.0 * n * kt * c - 1j * n * kt * k1 * w,
        -1j * n * kt * c * w,
    ]
    companion = np.zeros((w.size, 3, 3), complex)
    companion[:, 0, :] = -np.stack([coeffs[1], coeffs[2], coeffs[3]], axis=1) / coeffs[0][:, None]
    companion[:, 1, 0] = companion[:, 2, 1] = 1.0
    eigenvalues: np.ndarray = np.linalg.eigvals(companion)
    return eigenvalues


def synchronous_response(
    model: EquivalentModel, speeds: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Linear unbalance response of the equivalent model, complex amplitudes [m], each (k,).

    Rotor ``Z2 = m e_u w^2 / (-m w^2 + S nH/(S + nH))``, journal relative ``Zj = S Z2/(S + nH)``,
    support ``Zs = H Zj/(c_s + i w k1_s)`` with ``S = c + i k1 w`` and the centred film on a
    synchronous orbit ``F = -H z``, ``H = i k_t w`` (:func:`centred_film_coefficient`, ``Omega =
    w``). Valid while ``|Zj| << C``. Returns ``(rotor, journal_relative, support)``.
    """
    w = np.asarray(speeds, float)
    m, n = model.mass, model.count
    stiff = model.stiffness + 1j * model.damping * w
    film = 1j * model.film_coefficient * w
    rotor = m * model.unbalance * w**2 / (-m * w**2 + stiff * n * film / (stiff + n * film))
    relative = stiff * rotor / (stiff + n * film)
    if model.support_stiffness is None:
        support = np.zeros_like(rotor)
    else:
        support = film * relative / (model.support_stiffness + 1j * w * model.support_damping)
    return rotor, relative, support


# --- whirl-orbit stability -----------------------------------------------------------------------


def structure(model: EquivalentModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(M, C, K)`` (2, 2) of eq. (9) per complex coordinate ``[z2, z3]`` (rotor, massless
    journal): ``M = diag(m, 0)``, ``C = k1 [[1, -1], [-1, 1]]``, ``K = c [[1, -1], [-1, 1]]``
    [kg, N s/m, N/m], the film ``+n F`` acting on the journal (rigid bearings)."""
    link = np.array([[1.0, -1.0], [-1.0, 1.0]])
    return np.diag([model.mass, 0.0]), model.damping * link, model.stiffness * link


def whirl_eigenvalues(model: EquivalentModel, orbits: WhirlOrbits) -> np.ndarray:
    """Eigenvalues [1/s] (k, 5) of each whirl orbit, linearised in the frame turning at ``Omega``.

    :func:`rotating_eigenvalues` without the neutral phase mode.
    """
    return rotating_eigenvalues(model, orbits)[:, 1:]


def whirl_stable(model: EquivalentModel, orbits: WhirlOrbits) -> np.ndarray:
    """Linear stability (k,) bool of each whirl orbit: no eigenvalue with positive real part.

    "Positive" beyond the numerical error, measured by the computed phase-mode eigenvalue
    (exactly 0 in exact arithmetic): ``Re > _NEUTRAL_MARGIN |lambda_phase|``. Near a Hopf point
    or a fold the amplitude mode is small (O(chi^2) or O(distance)) and a fixed tolerance would
    misjudge it.
    """
    eig = rotating_eigenvalues(model, orbits)
    noise = _NEUTRAL_MARGIN * np.abs(eig[:, 0]) + _STABILITY_FLOOR * orbits.whirl
    stable: np.ndarray = np.max(eig[:, 1:].real, axis=1) <= noise
    return stable


def whirl_growth_rate(model: EquivalentModel, orbits: WhirlOrbits) -> np.ndarray:
    """Largest real part [1/s] (k,) of each whirl orbit's rotating-frame eigenvalues, the
    neutral phase mode dropped (:func:`rotating_eigenvalues`)."""
    rate: np.ndarray = np.max(rotating_eigenvalues(model, orbits)[:, 1:].real, axis=1)
    return rate


def rotating_eigenvalues(model: EquivalentModel, orbits: WhirlOrbits) -> np.ndarray:
    """All eigenvalues [1/s] (k, 6) of each whirl orbit in the frame turning at ``Omega``,
    the (numerically) neutral phase mode first, then by increasing modulus.

    With ``z = R(Omega t) u`` the orbit is an equilibrium of the autonomous rotating-frame
    equations (rotation invariance of the film force)::

        m (u'' + 2 Omega J u' - Omega^2 u) + c (u - v) + k1 (u' - v' + Omega J (u - v)) = 0
        c (u - v) + k1 (u' - v' + Omega J (u - v)) + n F(v, v' + Omega J v) = 0

    (``J`` = rotation by 90°, ``v`` the massless journal): the rotating-frame linearisation
    :func:`rjcalc.linear.rotating.rotating_frame_matrix` of :func:`structure`, with the film
    coefficients at the orbit (:func:`rjcalc.linear.rotating.orbit_film_coefficients`). State
    ``[du, dv, du']`` (6); the orbit's phase (``du = J u``, ``dv = J v``) is a neutral mode,
    taken as the eigenvalue of smallest modulus.
    """
    k_f, d_f = orbit_film_coefficients(
        model.bearing, model.viscosity, orbits.chi, orbits.whirl, orbits.speed
    )
    matrix = rotating_frame_matrix(structure(model), LAYOUT, model.count, k_f, d_f, orbits.whirl)
    eig = np.linalg.eigvals(matrix)
    return np.take_along_axis(eig, np.argsort(np.abs(eig), axis=1), axis=1)
