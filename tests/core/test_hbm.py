"""Harmonic balance of loaded rotors against independent references.

(a) the residual's Jacobian against central differences of the whole residual; (b) the linear
limit against the linear FRF built from ``film_coefficients`` at the closed-form equilibrium;
(c) a vertical rotor against the exact circular orbit from the circular force balance; (d) the
Neimark–Sacker speed at vanishing unbalance against the linear threshold from eigenvalues;
(e) convergence in the number of harmonics.
"""

import math

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from numpy.testing import assert_allclose

from rjcalc.errors import ContactError, InputError
from rjcalc.film.forces import film_force, film_force_polar
from rjcalc.film.linearisation import film_coefficients
from rjcalc.hbm.aft import FourierBasis, orbit_measures
from rjcalc.hbm.balance import (
    CONVERGENCE_RTOL,
    HILL_MARGIN,
    HarmonicBalance,
    hbm_afc,
    newton,
    reference_force,
)
from rjcalc.linear.equilibrium import static_equilibrium
from rjcalc.linear.stability import threshold_speed
from rjcalc.model import (
    STANDARD_GRAVITY,
    Bearing,
    Rotor,
    Support,
    System,
    shaft_stiffness_from_geometry,
)
from rjcalc.transient.integrate import simulate

MU = 0.02  # Pa s
C = 6e-5  # m


def bearing(model: str = "short_half") -> Bearing:
    return Bearing(diameter=0.02, length=0.02, radial_clearance=C, film_model=model)


def rigid_rotor(unbalance: float, orientation: str = "horizontal", model="short_half") -> System:
    rotor = Rotor(mass=3.0, unbalance=unbalance, damping=5.0)
    return System(rotor, bearing(model), MU, orientation=orientation)


def flexible_rotor(
    unbalance: float, journal_mass: float, orientation: str = "horizontal", model="short_half"
) -> System:
    rotor = Rotor(
        mass=3.0, unbalance=unbalance, damping=10.0, shaft_stiffness=2e5, journal_mass=journal_mass
    )
    return System(rotor, bearing(model), MU, Support(1.0, 3e5, 50.0), orientation)


def problem_at(system: System, omega: float, harmonics: int = 3) -> HarmonicBalance:
    basis = FourierBasis(harmonics, 32)
    return HarmonicBalance(system, basis, reference_force(system, omega))


def short_half_equilibrium(omega: float, load: float) -> np.ndarray:
    """Journal position (x, y) [m] under load ``load`` along -y, from the closed forms of
    docs/physics.md: ``W = (mu omega R L^3/(4 C^2)) eps sqrt(pi^2(1-eps^2) + 16 eps^2)/(1-eps^2)^2``
    and ``tan psi = pi sqrt(1-eps^2)/(4 eps)``; the journal sits at ``psi`` from the load line
    in the direction of rotation."""
    r, length = 0.01, 0.02

    def load_of(eps):
        q = 1 - eps**2
        return (
            MU
            * omega
            * r
            * length**3
            / (4 * C**2)
            * eps
            * math.sqrt(math.pi**2 * q + 16 * eps**2)
            / q**2
            - load
        )

    eps = scipy.optimize.brentq(load_of, 1e-9, 0.999, xtol=1e-15)
    psi = math.atan2(math.pi * math.sqrt(1 - eps**2), 4 * eps)
    phi = -math.pi / 2 + psi
    return eps * C * np.array([math.cos(phi), math.sin(phi)])


# --- (a) Jacobians ---------------------------------------------------------------------------


@pytest.mark.parametrize("model", ["short_half", "short_full", "long_half", "long_full"])
@pytest.mark.parametrize("kind", ["rigid", "flexible_massless"])
def test_jacobian_matches_finite_differences(model, kind):
    # Central differences of the whole residual, step 1e-6 clearance: truncation ~1e-12 and
    # rounding ~1e-10 relative; the AFT chain rule uses the film linearisation (analytic, or
    # differences of that order for long_half). Tolerance 1e-6 of the largest entry leaves
    # margin and still catches any wrong term (a missing factor changes entries by O(1)).
    system = (
        rigid_rotor(8e-6, model=model)
        if kind == "rigid"
        else flexible_rotor(8e-6, 0.0, model=model)
    )
    omega = 400.0
    prob = problem_at(system, omega)
    rng = np.random.default_rng(1)
    u = rng.normal(scale=0.1, size=prob.size)
    u[: prob.n_coords] = static_equilibrium(system, omega) / C
    r, jac, dr_dw = prob.residual(u, omega)
    h = 1e-6
    fd = np.empty_like(jac)
    for k in range(prob.size):
        e = np.zeros(prob.size)
        e[k] = h
        fd[:, k] = (prob.residual(u + e, omega)[0] - prob.residual(u - e, omega)[0]) / (2 * h)
    assert_allclose(jac, fd, rtol=0, atol=1e-6 * np.max(np.abs(jac)))
    dw = 1e-6 * omega
    fd_w = (prob.residual(u, omega + dw)[0] - prob.residual(u, omega - dw)[0]) / (2 * dw)
    assert_allclose(dr_dw, fd_w, rtol=0, atol=1e-6 * np.max(np.abs(dr_dw)))


# --- (b) linear limit ------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["rigid", "flexible_massless", "flexible_massive"])
def test_small_unbalance_matches_linear_frf(kind):
    # e_u = 1e-10 m gives orbits ~1e-6 C. The nonlinearity feeds the first harmonic at third
    # order (~1e-12 relative); film_coefficients is analytic for short_half. Tolerance
    # 1e-8 on the first harmonic (observed 5e-11).
    # The mean position must equal the closed-form short-bearing equilibrium (Brent to 1e-15
    # in eps; the unbalance shifts it at second order, ~1e-10): rtol 1e-7.
    e_u = 1e-10
    system = {
        "rigid": lambda: rigid_rotor(e_u),
        "flexible_massless": lambda: flexible_rotor(e_u, 0.0),
        "flexible_massive": lambda: flexible_rotor(e_u, 0.05),
    }[kind]()
    omega = 500.0
    prob = problem_at(system, omega)
    u0 = np.zeros(prob.size)
    u0[: prob.n_coords] = static_equilibrium(system, omega) / C
    result = newton(prob, u0, omega)
    assert result.converged
    coeffs = result.u.reshape(prob.basis.size, prob.n_coords) * C

    rel_ref = short_half_equilibrium(omega, system.static_load_per_bearing)
    assert_allclose(system.relative(coeffs[0]), rel_ref, rtol=1e-7)

    k_film, d_film = film_coefficients(system.bearing, MU, *rel_ref, 0.0, 0.0, omega)
    mass, damping, stiffness = system.real_structure
    t_r = system.relative(np.eye(prob.n_coords))
    t_g = system.film_to_coordinates(np.eye(2))
    dyn = -(omega**2) * mass + 1j * omega * damping + stiffness
    dyn = dyn + t_g @ (k_film + 1j * omega * d_film) @ t_r
    force = np.zeros(prob.n_coords, complex)
    amp = system.rotor.mass * e_u * omega**2
    force[0], force[1] = amp, -1j * amp  # m e w^2 (cos, sin) = Re(m e w^2 (1, -i) e^{i w t})
    q1 = np.linalg.solve(dyn, force)
    assert_allclose(coeffs[1] - 1j * coeffs[2], q1, rtol=0, atol=1e-8 * np.max(np.abs(q1)))


def test_static_equilibrium_balances_the_weight():
    # The film force at the computed position must carry W = (m + n mj) g / n upwards
    # (film_force is tested against quadrature in test_film.py); rounding-level tolerance.
    system = flexible_rotor(0.0, 0.05)
    q = static_equilibrium(system, 300.0)
    fx, fy = film_force(system.bearing, MU, *system.relative(q), 0.0, 0.0, 300.0)
    w = system.rotating_mass * STANDARD_GRAVITY / 2
    assert_allclose([fx, fy], [0.0, w], atol=1e-9 * w)
    with pytest.raises(ContactError):  # needs eps > 0.98
        static_equilibrium(rigid_rotor(0.0), 1e-3)


# --- (c) vertical rotor: exact circular orbit ---------------------------------------------------


def circular_orbit(system: System, omega: float, guess: np.ndarray) -> np.ndarray:
    """Complex amplitudes Z (N,) of the exact circular orbit ``z_k = Z_k e^{i omega t}``:
    ``(-w^2 M + i w C + K) Z = T (F_r + i F_t) e^{i phi} + m e_u w^2`` (disk), with the film
    of a circular orbit (``eps' = 0``, ``phi' = omega``) from ``film_force_polar``."""
    mass, damping, stiffness = system.structure
    dyn = -(omega**2) * mass + 1j * omega * damping + stiffness
    lay = system.layout
    n = system.n_bearings

    def balance(x):
        z = x[::2] + 1j * x[1::2]
        rel = z[lay.journal] - (0.0 if lay.support is None else z[lay.support])
        eps = abs(rel) / C
        f_r, f_t = film_force_polar(system.bearing, MU, eps, 0.0, omega, omega)
        film = (float(f_r) + 1j * float(f_t)) * rel / abs(rel)
        rhs = np.zeros(lay.n_coords, complex)
        rhs[lay.disk] += system.rotor.mass * system.rotor.unbalance * omega**2
        rhs[lay.journal] += n * film
        if lay.support is not None:
            rhs[lay.support] -= n * film
        res = (dyn @ z - rhs) / (n * C * 1e6)
        return np.column_stack((res.real, res.imag)).ravel()

    x = scipy.optimize.fsolve(
        balance, np.column_stack((guess.real, guess.imag)).ravel(), xtol=1e-13
    )
    assert np.max(np.abs(balance(x))) < 1e-10
    return x[::2] + 1j * x[1::2]


@pytest.mark.parametrize("kind", ["rigid", "flexible_massless"])
def test_vertical_rotor_is_the_exact_circular_orbit(kind):
    # The HBM orbit must be circular: mean 0, harmonics >= 2 zero, first harmonic = the exact
    # circular solution (fsolve on the independent force balance, xtol 1e-13). Tolerance 1e-8
    # relative: both solvers converge to ~1e-10.
    e_u = 1e-4
    system = (
        rigid_rotor(e_u, "vertical")
        if kind == "rigid"
        else flexible_rotor(e_u, 0.0, orientation="vertical")
    )
    speeds = np.linspace(250.0, 450.0, 5)
    afc = hbm_afc(system, speeds, harmonics=3)
    assert afc.status == 0, afc.message
    branch = afc.branches[0]
    assert np.max(branch.eccentricity_ratio) > 0.15  # a genuinely nonlinear orbit
    for k in range(0, branch.speeds.size, max(1, branch.speeds.size // 4)):
        coeffs = branch.coefficients[k]  # (P, 2N)
        scale = np.max(np.abs(coeffs))
        assert np.max(np.abs(coeffs[0])) < 1e-8 * scale
        assert np.max(np.abs(coeffs[3:])) < 1e-8 * scale
        # z = Z e^{i tau}: x = Re Z cos - Im Z sin, y = Im Z cos + Re Z sin, so
        # Z = a_x - i b_x and a_y - i b_y = -i Z (a forward circle)
        z1 = coeffs[1, ::2] - 1j * coeffs[2, ::2]
        assert_allclose(coeffs[1, 1::2] - 1j * coeffs[2, 1::2], -1j * z1, rtol=1e-8, atol=0)
        exact = circular_orbit(system, float(branch.speeds[k]), z1)
        assert_allclose(z1, exact, rtol=1e-8)
        assert_allclose(branch.rotor_amplitude[k], abs(exact[system.layout.disk]), rtol=1e-6)


# --- (d) Neimark–Sacker point at vanishing unbalance = linear threshold --------------------------


def linear_growth(system: System, omega: float) -> complex:
    """Eigenvalue of largest real part of the linearised rigid rotor at the closed-form
    equilibrium: ``(m + n mj) z'' + k2 z' = -n (K z + D z')``."""
    rel = short_half_equilibrium(omega, system.static_load_per_bearing)
    k_film, d_film = film_coefficients(system.bearing, MU, *rel, 0.0, 0.0, omega)
    m = system.rotating_mass
    n = system.n_bearings
    a = np.block(
        [
            [np.zeros((2, 2)), np.eye(2)],
            [-n * k_film / m, -(n * d_film + system.rotor.damping * np.eye(2)) / m],
        ]
    )
    values = scipy.linalg.eig(a, right=False)
    return complex(values[np.argmax(values.real)])


def test_neimark_sacker_at_vanishing_unbalance_is_the_linear_threshold():
    # The reference threshold is a Brent root of the linear growth rate (xtol 1e-9 rad/s).
    # With e_u = 1e-9 m (orbit ~5e-5 C) the periodic orbit's exponents differ from the
    # equilibrium's at second order (~1e-9); the event is refined to EVENT_XTOL = 1e-7. The
    # brief asks for 0.5 %; the test uses rtol 1e-6 (observed 2e-9 in speed, 1e-8 in whirl).
    system = rigid_rotor(1e-9)
    threshold = scipy.optimize.brentq(
        lambda w: linear_growth(system, w).real, 900.0, 1600.0, xtol=1e-9
    )
    whirl = abs(linear_growth(system, threshold).imag)
    afc = hbm_afc(system, np.linspace(900.0, 1600.0, 41), harmonics=2)
    assert afc.status == 0, afc.message
    ns = [e for e in afc.events if e.kind == "neimark_sacker"]
    assert len(ns) == 1
    assert_allclose(ns[0].speed, threshold, rtol=1e-6)
    assert_allclose(ns[0].whirl_frequency, whirl, rtol=1e-6)
    branch = afc.branches[0]
    assert np.all(branch.stable[branch.speeds < 0.99 * threshold])
    assert not np.any(branch.stable[branch.speeds > 1.01 * threshold])
    assert np.all(branch.whirl_ratio == 1.0)


def test_hill_exponents_equal_linear_eigenvalues_at_equilibrium():
    # Zero unbalance: the orbit is the equilibrium and Hill's sorted exponents must be the
    # eigenvalues of the linearised system (no shifted copies i k omega): rtol 1e-6 (both
    # from the one film linearisation; the Hill eigen-solve's conditioning sets the margin).
    system = rigid_rotor(0.0)
    omega = 1200.0
    prob = problem_at(system, omega, harmonics=4)
    u0 = np.zeros(prob.size)
    u0[:2] = static_equilibrium(system, omega) / C
    exps = np.sort_complex(prob.floquet_exponents(newton(prob, u0, omega).u, omega))
    rel = short_half_equilibrium(omega, system.static_load_per_bearing)
    k_film, d_film = film_coefficients(system.bearing, MU, *rel, 0.0, 0.0, omega)
    m = system.rotating_mass
    a = np.block(
        [[np.zeros((2, 2)), np.eye(2)], [-2 * k_film / m, -(2 * d_film + 5.0 * np.eye(2)) / m]]
    )
    ref = np.sort_complex(scipy.linalg.eig(a, right=False))
    assert_allclose(exps, ref, rtol=1e-6)


# --- (e) truncation ------------------------------------------------------------------------------


def test_doubling_harmonics_changes_amplitudes_below_tolerance():
    # A loaded rotor with unbalance half the clearance: its orbit has visible higher harmonics
    # (H = 3 is not enough, so the adaptive choice must go further). The choice must satisfy
    # the brief's criterion, re-checked here at every 5th point by a separate solve with 2H
    # harmonics and twice the samples.
    system = rigid_rotor(3e-5)
    speeds = np.linspace(200.0, 1200.0, 30)
    afc = hbm_afc(system, speeds)
    assert afc.status == 0, afc.message
    assert afc.harmonics > 3
    assert afc.truncation_change < CONVERGENCE_RTOL
    branch = afc.branches[0]
    h, n = afc.harmonics, afc.samples
    fine_basis = FourierBasis(2 * h, 2 * n)
    coarse_basis = FourierBasis(h, n)
    for k in range(0, branch.speeds.size, 5):
        omega = float(branch.speeds[k])
        prob = HarmonicBalance(system, coarse_basis, reference_force(system, omega))
        fine, u0 = prob.resized(fine_basis, branch.coefficients[k].ravel() / C)
        result = newton(fine, u0, omega)
        assert result.converged
        ref = orbit_measures(system, fine_basis, result.u.reshape(1, fine_basis.size, -1) * C)
        for key, mine in (
            ("rotor", branch.rotor_amplitude),
            ("journal", branch.journal_amplitude),
            ("support", branch.support_amplitude),
            ("eccentricity", branch.eccentricity_ratio),
        ):
            assert abs(mine[k] - ref[key][0]) <= CONVERGENCE_RTOL * ref[key][0]


def test_one_harmonic_is_not_enough_for_a_strongly_nonlinear_orbit():
    # The check must be able to fail: with H = 1 the same orbit changes by more than 0.1 %.
    afc = hbm_afc(rigid_rotor(3e-5), np.linspace(200.0, 1200.0, 30), harmonics=1)
    assert afc.truncation_change > CONVERGENCE_RTOL
    assert "truncation not converged" in afc.message


def test_overloaded_bearing_is_reported_not_raised():
    # At 0.01 rad/s the film cannot carry the weight below eps = 0.98: no orbit, status 2.
    afc = hbm_afc(rigid_rotor(1e-6), np.array([0.01, 0.02]))
    assert afc.status == 2 and afc.branches == [] and "static load" in afc.message


def test_bad_input_raises_input_error():
    with pytest.raises(InputError):
        hbm_afc(rigid_rotor(1e-6), np.array([300.0, 200.0]))
    with pytest.raises(InputError):
        hbm_afc(rigid_rotor(1e-6), np.array([300.0, 400.0]), harmonics=0)
    with pytest.raises(InputError):
        hbm_afc(rigid_rotor(1e-6), np.array([300.0, 400.0]), harmonics=4, samples=8)


# --- cross-check against time integration --------------------------------------------------------


def loaded_system(kind: str, unbalance: float) -> System:
    """The two loaded systems of the cross-checks: a rigid rotor on elastic supports, and a
    flexible shaft with light journals (0.05 kg) in rigid supports."""
    if kind == "elastic_support":
        rotor = Rotor(mass=3.0, unbalance=unbalance, damping=5.0)
        return System(rotor, bearing(), MU, Support(1.0, 3e5, 50.0), "horizontal")
    rotor = Rotor(
        mass=3.0, unbalance=unbalance, damping=10.0, shaft_stiffness=2e5, journal_mass=0.05
    )
    return System(rotor, bearing(), MU, None, "horizontal")


#: Unbalance of each cross-check system [m]: orbits up to eps ~ 0.25-0.35, and for the
#: flexible shaft H = 6 > HILL_HARMONICS, so the screening path is exercised.
CROSS_CHECK_UNBALANCE = {"elastic_support": 1.5e-5, "flexible_shaft": 5e-6}


@pytest.fixture(scope="module", params=["elastic_support", "flexible_shaft"])
def loaded_afc(request):
    system = loaded_system(request.param, CROSS_CHECK_UNBALANCE[request.param])
    return system, hbm_afc(system, np.linspace(150.0, 700.0, 12))


@pytest.mark.parametrize("kind", ["elastic_support", "flexible_shaft", "flexible_massless"])
def test_whirl_onset_matches_the_stability_module(kind):
    # rjcalc.stability (independent code: equilibrium, linearisation, eigenvalues, refined
    # root) gives the linear threshold; at e_u = 1e-9 m the first instability of the HBM branch
    # must be a Neimark–Sacker point there. Tolerance 1e-6 (brief: 0.5 %): the tiny orbit moves
    # the exponents at second order (~1e-9); the roots are refined to 1e-12 (stability) and
    # 1e-7 (HBM). Observed <= 2.3e-9.
    if kind == "flexible_massless":
        system, hi = flexible_rotor(1e-9, 0.0), 1500.0
    else:
        system, hi = loaded_system(kind, 1e-9), 700.0
    onset = threshold_speed(system, 150.0, hi)
    afc = hbm_afc(system, np.linspace(150.0, hi, 25))
    first = min(afc.events, key=lambda e: e.speed)
    assert first.kind == "neimark_sacker"
    assert_allclose(first.speed, onset.speed, rtol=1e-6)
    assert_allclose(first.whirl_frequency / first.speed, onset.whirl_ratio, rtol=1e-6)


def test_screened_stability_agrees_with_full_hill(loaded_afc):
    # Where H > HILL_HARMONICS the growth rates come from a screening Hill matrix: its error
    # must be far below the margin (HILL_MARGIN omega) inside which the full matrix decides,
    # so no verdict can flip. Reference: the full-H Hill exponents at every 20th point.
    system, afc = loaded_afc
    branch = afc.branches[0]
    basis = FourierBasis(afc.harmonics, afc.samples)
    for k in range(0, branch.speeds.size, 20):
        omega = float(branch.speeds[k])
        prob = HarmonicBalance(system, basis, reference_force(system, omega))
        full = prob.floquet_exponents(branch.coefficients[k].ravel() / C, omega).real.max()
        assert abs(branch.growth_rate[k] - full) < 0.1 * HILL_MARGIN * omega


@pytest.mark.slow
def test_stable_orbit_matches_time_integration(loaded_afc):
    # rjcalc.transient integrates the full nonlinear equations (LSODA, rtol 1e-9), started on
    # the HBM orbit at t = 0 and run 30 revolutions, amplitudes over the last 10: the fast
    # method must agree within the brief's 0.5 % (observed: < 0.07 %, the transient's own
    # settling and sampling).
    system, afc = loaded_afc
    branch = afc.branches[0]
    k = branch.speeds.size // 2
    assert branch.stable[k]
    omega = float(branch.speeds[k])
    coeffs = branch.coefficients[k]
    basis = FourierBasis(afc.harmonics, afc.samples)
    at_zero = basis.synthesis[0]  # tau = 0
    state = np.concatenate((at_zero @ coeffs, omega * at_zero @ (basis.derivative @ coeffs)))
    run = simulate(
        system,
        omega,
        revolutions=30,
        steady_revolutions=10,
        initial_state=state,
        rtol=1e-9,
        atol=1e-11,
    )
    assert run.status == 0 and run.regime == "synchronous", run.message
    assert_allclose(run.rotor_amplitude, branch.rotor_amplitude[k], rtol=5e-3)
    assert_allclose(run.journal_amplitude, branch.journal_amplitude[k], rtol=5e-3)
    assert_allclose(run.support_amplitude, branch.support_amplitude[k], rtol=5e-3)
    assert_allclose(run.max_eccentricity_ratio, branch.eccentricity_ratio[k], rtol=5e-3)


def test_branch_stops_cleanly_near_contact(monkeypatch):
    # The guard must end the branch with status 2 and a reason, keeping only orbits below the
    # limit. The film itself keeps these orbits below eps ~ 0.6, so the limit is lowered to
    # 0.4 here to reach it (the mechanism, not the value, is under test).
    import rjcalc.hbm.balance

    monkeypatch.setattr(rjcalc.hbm.balance, "ECCENTRICITY_LIMIT", 0.4)
    system = rigid_rotor(1e-4, "vertical")
    afc = hbm_afc(system, np.linspace(100.0, 3000.0, 30), harmonics=4)
    assert afc.status == 2
    assert "near contact" in afc.message
    branch = afc.branches[0]
    assert np.all(branch.eccentricity_ratio < 0.4)
    assert branch.eccentricity_ratio[-1] > 0.35
    assert branch.speeds[-1] < 3000.0


def jeffcott_modulus(system: System, eps: float, omega: float) -> float:
    """Circular synchronous orbit of a vertical Jeffcott rotor on rigid supports, with the disk
    eliminated: ``Z_j (ks - w^2 n mj - ks^2/P - n phi) = ks m e_u w^2 / P``, ``P = ks - w^2 m +
    i w k2``, ``phi = (F_r + i F_t)/(eps C)``; returns the modulus residual ``h / (ks C)``."""
    rotor, n = system.rotor, system.n_bearings
    ks = rotor.shaft_stiffness
    f_r, f_t = film_force_polar(system.bearing, system.viscosity, eps, 0.0, omega, omega)
    p = ks - omega**2 * rotor.mass + 1j * omega * rotor.damping
    x = ks - omega**2 * n * rotor.journal_mass - ks**2 / p - n * complex(f_r + 1j * f_t) / (eps * C)
    return (eps * C * abs(x) - ks * rotor.mass * rotor.unbalance * omega**2 / abs(p)) / (ks * C)


def test_folds_of_a_vertical_jeffcott_rotor_match_the_circular_force_balance():
    # A lightly damped Jeffcott rotor (the circular-orbit tests' case) has an S-shaped resonance:
    # the continuation must pass both folds. Reference: a fold is where h(eps, w) = 0 and
    # dh/deps = 0 (dw/deps = 0 along the curve), solved by fsolve (xtol 1e-12; dh/deps by
    # central differences, step 1e-7). The fold speed is stationary in eps, so both sides agree
    # to ~1e-9; rtol 1e-6.
    ks = shaft_stiffness_from_geometry(0.02, 0.65, 2.1e11)
    rotor = Rotor(5.0, 3e-5, 1.0, shaft_stiffness=ks, journal_mass=0.05)
    system = System(rotor, bearing(), 0.02239)
    afc = hbm_afc(system, np.linspace(200.0, 300.0, 100), harmonics=2)
    assert afc.status == 0, afc.message
    folds = [e for e in afc.events if e.kind == "fold"]
    assert len(folds) == 2
    branch = afc.branches[0]
    assert np.any(np.diff(branch.speeds) < 0)  # the branch turns back between the folds
    h = 1e-7

    def conditions(x):
        eps, w = x
        slope = (jeffcott_modulus(system, eps + h, w) - jeffcott_modulus(system, eps - h, w)) / (
            2 * h
        )
        return [jeffcott_modulus(system, eps, w), slope]

    heading = np.sign(np.diff(branch.speeds))
    turns = np.flatnonzero(heading[1:] != heading[:-1]) + 1  # branch points at the folds
    assert turns.size == 2
    for fold in folds:
        k = turns[np.argmin(np.abs(branch.speeds[turns] - fold.speed))]
        eps_ref, w_ref = scipy.optimize.fsolve(
            conditions, [branch.eccentricity_ratio[k] + 2e-3, 1.0002 * fold.speed], xtol=1e-12
        )  # started off the HBM values, so the reference is reached on its own
        h_ref, slope_ref = conditions([eps_ref, w_ref])
        assert abs(h_ref) < 1e-9 and abs(slope_ref) < 1e-6  # slope: FD rounding ~1e-16/h
        assert_allclose(fold.speed, w_ref, rtol=1e-6)
        assert fold.whirl_frequency == 0.0
    # between the folds the middle (saddle) orbits are unstable, outside them stable
    assert not np.any(branch.stable[turns[0] + 1 : turns[1]])
    assert np.all(branch.stable[: turns[0] - 1]) and np.all(branch.stable[turns[1] + 2 :])
