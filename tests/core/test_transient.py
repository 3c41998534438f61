"""Transient integration (rjcalc.transient, rjcalc.spectrum) against independent references.

References, each computed here without the code under test:
* a synthetic orbit with known whirl components (spectrum);
* the linear frequency response ``(-w^2 M + i w C + K) Z = F`` assembled by hand from the model
  matrices and the film coefficients at the closed-form short-bearing equilibrium;
* the exact circular orbit of a vertical rigid rotor, solved algebraically with scipy.optimize;
* the linear stability threshold from an eigenvalue scan of the same linearisation;
* the classic oil-whip picture (Newkirk & Taylor 1925; Muszynska 2005): whirl locked near the
  shaft's natural frequency above about twice it;
* the massless-journal limit as the limit of a tiny journal mass;
* the sub-critical whirl of a rigid rotor (Lund 1987): persistence on run-down (hysteresis);
* the bearing capacity in closed form (near contact), and agreement between the four solvers.
Tolerances are set from the integration tolerance (rtol 1e-6, atol 1e-8 C by default) and from
what each reference neglects; each is explained where it is used.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import optimize

from rjcalc.errors import InputError
from rjcalc.film.forces import ECCENTRICITY_LIMIT, film_force, film_force_polar
from rjcalc.film.linearisation import film_coefficients
from rjcalc.linear.equilibrium import static_equilibrium
from rjcalc.model import FILM_MODELS, STANDARD_GRAVITY, Bearing, Rotor, Support, System
from rjcalc.transient.equations import Equations
from rjcalc.transient.integrate import simulate
from rjcalc.transient.runs import ramp, stepped_run
from rjcalc.transient.spectrum import harmonic_mask, nonperiodic_trend, orbit_change, orbit_spectrum

MU = 0.02  # Pa s
C = 50e-6  # radial clearance [m]
BEARING = Bearing(diameter=0.04, length=0.02, radial_clearance=C)  # short_half, 2 bearings
N_BEARINGS = BEARING.count


def vertical_rigid(unbalance: float = 20e-6) -> System:
    return System(Rotor(mass=10.0, unbalance=unbalance, damping=50.0), BEARING, MU)


# --- spectrum ------------------------------------------------------------------------------------


def test_spectrum_recovers_forward_and_backward_components():
    # Synthetic orbit: forward 1x (on a bin), backward -1x (on a bin) and a forward 0.437x whirl
    # between bins. A tone on a bin is read exactly; Grandke's Hann interpolation is exact for an
    # isolated tone. What remains is the other tones' leakage: Hann side lobes fall like
    # 1/(pi k^3) at k bins, i.e. ~1e-5 of the whirl amplitude at the 22 bins between 0.437x
    # and 1x (rtol 2e-5 on the on-bin tones), and up to ~1e-3 relative for the weak whirl peak
    # next to the strong 1x tone (rtol 2e-3; frequency atol 1e-3 of spin, a 25th of a bin).
    omega, spr, revs = 100.0, 64, 40
    t = np.arange(spr * revs) * 2 * np.pi / (omega * spr)
    z = 3.0 * np.exp(1j * omega * t) + 0.5 * np.exp(-1j * omega * t)
    z = z + 1.2 * np.exp(1j * (0.437 * omega * t + 0.3)) + (2.0 - 1.0j)  # plus an offset
    spec = orbit_spectrum(z, t[1] - t[0])
    on_bin = {1.0: 3.0, -1.0: 0.5}
    for ratio, amplitude in on_bin.items():
        k = np.argmin(np.abs(spec.frequency - ratio * omega))
        assert_allclose(spec.amplitude[k], amplitude, rtol=2e-5)
    whirl = np.abs(spec.frequency) < 0.9 * omega
    freq, amp = spec.peak(whirl)
    assert_allclose(freq / omega, 0.437, atol=1e-3)
    assert_allclose(amp, 1.2, rtol=2e-3)
    assert_allclose(spec.peak()[0], omega, rtol=1e-6)
    # Parseval: the energy share of a tone is its amplitude^2 share whatever its bin offset;
    # rtol 2e-3 for the side-lobe overlap of the three tones.
    share = spec.energy_share(whirl)
    assert_allclose(share, 1.2**2 / (3.0**2 + 0.5**2 + 1.2**2), rtol=2e-3)
    assert_allclose(spec.tone_amplitude(whirl), 1.2, rtol=2e-3)
    sync = harmonic_mask(spec, omega, 0.05 * omega)
    assert_allclose(spec.energy_share(~sync), share, rtol=2e-3)


def test_nonperiodic_trend_measures_the_decay_of_the_whirl_only():
    # z = 1x orbit with a 2x harmonic (periodic: cancels in d) + a 0.43x whirl decaying at
    # sigma: d(t) = z(t) - z(t - T) keeps the whirl times a constant, so the ratio of its rms
    # over the two halves is exp(-sigma * half length) (rtol 1e-3: the halves' rms of an
    # oscillating envelope-weighted sine, exact to a fraction of a whirl period over 10 periods).
    omega, spr, revs, sigma = 100.0, 64, 20, 3.0
    t = np.arange(spr * revs) * 2 * np.pi / (omega * spr)
    periodic = 2.0 * np.exp(1j * omega * t) + 0.3 * np.exp(2j * omega * t)
    whirl = 0.1 * np.exp((-sigma + 0.43j * omega) * t)
    xy = np.array([(periodic + whirl).real, (periodic + whirl).imag])
    half_length = (spr * (revs - 1) // 2) * (t[1] - t[0])
    assert_allclose(nonperiodic_trend(xy, spr), math.exp(-sigma * half_length), rtol=1e-3)


def test_orbit_change_sees_amplitude_and_centre_changes_between_the_halves():
    # Whole revolutions of exact circles (a sample at angle 0 each revolution), so the closed
    # forms hold to rounding: a steady circle -> 0; radius r1 then r2 -> |r2 - r1| / max(r1, r2);
    # centre 0 then c (along x) -> |c| / (r + |c| / 2) (the window's amplitude about its mean
    # c / 2 is r + |c| / 2, reached at a sample). rtol 1e-12: nothing but rounding.
    spr, revs = 64, 10
    phase = np.exp(2j * np.pi * np.arange(spr * revs) / spr)
    half = spr * revs // 2

    def xy(z: np.ndarray) -> np.ndarray:
        return np.array([z.real, z.imag])

    assert orbit_change(xy(2.0 * phase), spr) < 1e-12
    radii = np.where(np.arange(phase.size) < half, 2.0, 2.5)
    assert_allclose(orbit_change(xy(radii * phase), spr), 0.5 / 2.5, rtol=1e-12)
    centre = np.where(np.arange(phase.size) < half, 0.0, 0.4)
    assert_allclose(orbit_change(xy(2.0 * phase + centre), spr), 0.4 / 2.2, rtol=1e-12)


# --- exact circular orbit of a vertical rotor ----------------------------------------------------


def circular_orbit_radius(system: System, omega: float) -> float:
    """Algebraic synchronous orbit z = A e^{i omega t} of a rigid rotor on rigid supports.

    -(m + n mj) omega^2 A + i omega k2 A = n F + m e_u omega^2, with the film force steady in
    the frame turning at omega: F = (F_r + i F_t) A/|A|, (F_r, F_t) at eps = |A|/C, eps' = 0,
    phi' = omega (docs/methods.md). Started from the film-free solution.
    """
    m, k2 = system.rotating_mass, system.rotor.damping
    force = system.rotor.mass * system.rotor.unbalance * omega**2

    def residual(p):  # p = A / C
        a = C * complex(p[0], p[1])
        f_r, f_t = film_force_polar(system.bearing, MU, abs(a) / C, 0.0, omega, omega)
        lhs = (-m * omega**2 + 1j * omega * k2) * a
        rhs = N_BEARINGS * complex(f_r, f_t) * a / abs(a) + force
        return [(lhs - rhs).real / force, (lhs - rhs).imag / force]

    guess = force / (-m * omega**2 + 1j * omega * k2)
    sol = optimize.root(residual, [guess.real / C, guess.imag / C], tol=1e-12)
    assert np.max(np.abs(residual(sol.x))) < 1e-10
    return C * math.hypot(*sol.x)


def test_vertical_rigid_rotor_matches_exact_circular_orbit():
    # The synchronous response of an unloaded isotropic rotor is an exact circle. The brief asks
    # for < 0.1 %; with rtol 1e-6, atol 1e-8 C the global error over the run stays within ten
    # times rtol (measured 1.5e-6), so rtol 1e-5, and the orbit is a circle to the same level
    # over the steady window (radius spread < 1e-5; the start transient has decayed by then).
    system, omega = vertical_rigid(), 600.0
    result = simulate(system, omega, revolutions=120, steady_revolutions=30)
    assert result.status == 0 and result.regime == "synchronous"
    reference = circular_orbit_radius(system, omega)
    assert_allclose(result.rotor_amplitude, reference, rtol=1e-5)
    radius = np.hypot(*result.rotor_xy[:, result.steady])
    assert np.ptp(radius) / np.mean(radius) < 1e-5
    assert_allclose(result.dominant_frequency_ratio, 1.0, atol=1e-6)
    assert result.subsynchronous_fraction < 1e-6


def circular_orbit_state(system: System, omega: float) -> np.ndarray:
    """``[q, q']`` on the exact circular orbit at t = 0: z = A, z' = i omega A."""
    radius = circular_orbit_radius(system, omega)
    m, k2 = system.rotating_mass, system.rotor.damping
    force = system.rotor.mass * system.rotor.unbalance * omega**2
    f_r, f_t = film_force_polar(system.bearing, MU, radius / C, 0.0, omega, omega)
    # phase of A from the balance (-(m w^2) + i w k2 - n (F_r + i F_t)/|A|) A = m e w^2
    a = force / (-m * omega**2 + 1j * omega * k2 - N_BEARINGS * complex(f_r, f_t) / radius)
    assert_allclose(abs(a), radius, rtol=1e-9)
    v = 1j * omega * a
    return np.array([a.real, a.imag, v.real, v.imag])


def test_slow_ramp_follows_the_exact_circular_orbits():
    # A true run-up 550 -> 650 rad/s over 100 revolutions, started on the exact orbit at
    # 550 rad/s: each revolution's radius follows the exact orbit at that revolution's mean
    # speed, up to the quasi-static lag, which is first order in the ramp rate (measured max
    # 0.28 %, 0.14 %, 0.07 % over 50, 100, 200 revolutions, largest just after the start):
    # rtol 3e-3 here, and 1e-3 over the last half, where the start transient has gone.
    system = vertical_rigid()
    run = ramp(system, 550.0, 650.0, 100, initial_state=circular_orbit_state(system, 550.0))
    assert run.status == 0 and run.revolution_speed.size == 100
    assert_allclose(run.speed[[0, -1]], [550.0, 650.0], rtol=1e-12)
    reference = np.array([circular_orbit_radius(system, w) for w in run.revolution_speed])
    assert_allclose(run.rotor_amplitude, reference, rtol=3e-3)
    assert_allclose(run.rotor_amplitude[50:], reference[50:], rtol=1e-3)


def test_flexible_vertical_rotor_on_elastic_supports_orbits_are_circles():
    # Same exactness for every body of a flexible rotor with massive journals on damped elastic
    # supports: each orbit radius is constant over the steady window to the integration
    # tolerance (spread < 2e-5: rtol 1e-6, atol 1e-8 C on orbits of a few % of C; measured
    # 3e-6), the spectrum a single forward 1x line. (At 600 rad/s the same machine is unstable:
    # a 0.5x whirl grows out of the circle.)
    rotor = Rotor(mass=10.0, unbalance=20e-6, damping=50.0, shaft_stiffness=2e6, journal_mass=0.5)
    system = System(rotor, BEARING, MU, Support(mass=5.0, stiffness=5e6, damping=2e3))
    result = simulate(system, 300.0, revolutions=120, steady_revolutions=30)
    assert result.regime == "synchronous"
    for xy in (result.rotor_xy, result.journal_xy, result.support_xy):
        radius = np.hypot(*xy[:, result.steady])
        assert np.ptp(radius) / np.mean(radius) < 2e-5
    assert_allclose(result.dominant_frequency_ratio, 1.0, atol=1e-6)
    assert result.nonsynchronous_fraction < 1e-6


# --- horizontal rotor: equilibrium, linear limit, threshold ---------------------------------------


def short_half_equilibrium(load: float, omega: float) -> np.ndarray:
    """Journal position (2,) [m] under a downward load [N]: closed-form short half film
    (docs/physics.md)
    ``W = (mu omega R L^3 / (4 C^2)) eps sqrt(pi^2 (1-eps^2) + 16 eps^2) / (1-eps^2)^2``,
    attitude ``tan psi = pi sqrt(1-eps^2) / (4 eps)`` from the load line (-y) towards the spin."""
    r, length = BEARING.radius, BEARING.length

    def capacity(eps):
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
        )

    eps = optimize.brentq(lambda e: capacity(e) - load, 1e-9, 0.999, xtol=1e-15)
    psi = math.atan2(math.pi * math.sqrt(1 - eps**2), 4 * eps)
    return eps * C * np.array([math.sin(psi), -math.cos(psi)])


def horizontal_flexible(unbalance: float) -> System:
    rotor = Rotor(
        mass=10.0, unbalance=unbalance, damping=50.0, shaft_stiffness=2e6, journal_mass=0.5
    )
    return System(rotor, BEARING, MU, Support(5.0, 5e6, 2e3), orientation="horizontal")


def test_static_equilibrium_matches_closed_form_and_force_balance():
    # Film offset against the closed-form short half-film equilibrium (rtol 1e-9: both exact,
    # root-finding tolerance 1e-14); bodies from the hand-written static balance (rtol 1e-12).
    system, omega = horizontal_flexible(0.0), 300.0
    q = static_equilibrium(system, omega)
    g = STANDARD_GRAVITY
    load = system.rotating_mass * g / N_BEARINGS
    rel = short_half_equilibrium(load, omega)
    support_y = -(load + system.support.mass * g) / system.support.stiffness
    disk_y = support_y + rel[1] - system.rotor.mass * g / system.rotor.shaft_stiffness
    assert_allclose(q[4:6] - 0.0, [0.0, support_y], rtol=1e-12, atol=1e-18)
    assert_allclose(q[2:4] - q[4:6], rel, rtol=1e-9)
    assert_allclose(q[:2], [q[2], disk_y], rtol=1e-9)


def linear_response(system: System, omega: float, rel: np.ndarray) -> list[float]:
    """Zero-to-peak radii of disk, journal, support under unbalance, linearised at ``rel``.

    (-w^2 M + i w (C + n R^T D R) + (K + n R^T K_f R)) X = F, 2N x 2N real form, F = m e w^2
    (1, -i) on the disk (so that f(t) = Re(F e^{iwt}) = m e w^2 (cos, sin)); each body's orbit
    x = Re(X_x e^{iwt}), y = Re(X_y e^{iwt}) is an ellipse whose radius is maximised by sampling.
    """
    mass, damping, stiffness = system.real_structure
    sel = system.relative(np.eye(mass.shape[0]))
    k_f, d_f = film_coefficients(BEARING, MU, rel[0], rel[1], 0.0, 0.0, omega)
    k_tot = stiffness + N_BEARINGS * sel.T @ k_f @ sel
    c_tot = damping + N_BEARINGS * sel.T @ d_f @ sel
    force = np.zeros(mass.shape[0], complex)
    amp = system.rotor.mass * system.rotor.unbalance * omega**2
    force[0], force[1] = amp, -1j * amp
    x = np.linalg.solve(-(omega**2) * mass + 1j * omega * c_tot + k_tot, force)
    phase = np.exp(1j * np.linspace(0.0, 2 * np.pi, 20001))
    return [
        float(np.max(np.hypot((x[2 * k] * phase).real, (x[2 * k + 1] * phase).real)))
        for k in range(3)
    ]


def test_small_unbalance_matches_linear_frequency_response():
    # Disk orbit ~1e-3 C: the nonlinear response differs from the linear one by O(a/C) at most
    # (a 2x harmonic and a mean shift of order (a/C) a enter max|z - mean z|); measured 1e-6 to
    # 7e-6 over the three bodies, growing with the unbalance (half the unbalance: 0.4e-6 to
    # 3e-6). Tight integration (rtol 1e-8, atol 1e-11 C) keeps the solver error below 1e-6
    # (at the default atol 1e-8 C it is ~1e-7 C absolute, 1e-4 of these tiny orbits).
    # rtol 3e-5.
    system, omega = horizontal_flexible(4e-8), 300.0
    load = system.rotating_mass * STANDARD_GRAVITY / N_BEARINGS
    reference = linear_response(system, omega, short_half_equilibrium(load, omega))
    result = simulate(system, omega, revolutions=120, steady_revolutions=30, rtol=1e-8, atol=1e-11)
    assert result.regime == "synchronous"
    amplitudes = [result.rotor_amplitude, result.journal_amplitude, result.support_amplitude]
    assert_allclose(amplitudes, reference, rtol=3e-5)
    # the orbit centre is the static equilibrium (shift O(a^2/C) ~ 1e-9 C: atol 1e-3 of a)
    load = system.rotating_mass * STANDARD_GRAVITY / N_BEARINGS
    centre = result.journal_xy[:, result.steady].mean(axis=1)
    support = result.support_xy[:, result.steady].mean(axis=1)
    assert_allclose(centre - support, short_half_equilibrium(load, omega), atol=1e-3 * reference[1])


def rigid_horizontal(mass: float = 10.0) -> System:
    return System(Rotor(mass=mass), BEARING, MU, orientation="horizontal")


def linear_growth_rate(system: System, omega: float) -> float:
    """Largest real part [1/s] of the eigenvalues of the rigid rotor linearised at the
    closed-form equilibrium: (m + n mj) z'' = -n (K_f z + D_f z')."""
    load = system.rotating_mass * STANDARD_GRAVITY / N_BEARINGS
    rel = short_half_equilibrium(load, omega)
    k_f, d_f = film_coefficients(BEARING, MU, rel[0], rel[1], 0.0, 0.0, omega)
    m = system.rotating_mass
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-N_BEARINGS * k_f / m, -N_BEARINGS * d_f / m]])
    return float(np.max(np.linalg.eigvals(a).real))


def test_free_motion_decays_below_linear_threshold_and_grows_above():
    # Threshold from the eigenvalue scan (root of the growth rate, bracketed on a coarse grid).
    # Free motion from the equilibrium offset by 1e-3 C: at 0.8x threshold it must have decayed
    # (the linear decay rate predicts a factor < 0.1 over the run), at 1.25x it must have grown
    # (linear growth > 10x over the run); factors 0.5 and 2 leave room for the nonlinearity.
    system = rigid_horizontal()
    grid = np.linspace(400.0, 3000.0, 27)
    rates = [linear_growth_rate(system, w) for w in grid]
    k = int(np.argmax(np.array(rates) > 0))
    threshold = optimize.brentq(lambda w: linear_growth_rate(system, w), grid[k - 1], grid[k])
    for factor, grows in ((0.8, False), (1.25, True)):
        omega = factor * threshold
        rate = linear_growth_rate(system, omega)
        equilibrium = static_equilibrium(system, omega)
        start = np.concatenate([equilibrium + [1e-3 * C, 0.0], [0.0, 0.0]])
        revolutions = 60
        duration = revolutions * 2 * np.pi / omega
        assert (math.exp(rate * duration) > 10) if grows else (math.exp(rate * duration) < 0.1)
        result = simulate(
            system, omega, revolutions=revolutions, steady_revolutions=5, initial_state=start
        )
        deviation = np.hypot(*(result.rotor_xy[:, result.steady] - equilibrium[:, None])).max()
        if grows:
            assert deviation > 2e-3 * C
        else:
            assert deviation < 0.5e-3 * C


# --- oil whip ------------------------------------------------------------------------------------


def jeffcott_horizontal(journal_mass: float = 0.2) -> System:
    rotor = Rotor(
        mass=10.0, unbalance=2e-6, damping=20.0, shaft_stiffness=1e6, journal_mass=journal_mass
    )
    return System(rotor, BEARING, MU, orientation="horizontal")


def test_jeffcott_rotor_whips_locked_on_its_natural_frequency():
    # Newkirk & Taylor (1925), Muszynska (2005): above about twice the first natural frequency
    # a flexible rotor in plain bearings whips at its natural frequency whatever the speed:
    # ratio ~ omega_n / omega, well below 0.5. omega_n is the rigid-bearing value sqrt(ks/m)
    # written by hand; the whirl within 3 % of it (the film's flexibility lowers the whip
    # frequency by a few %) at 2.5 and 3 omega_n. Below onset (1.5 omega_n) the response is
    # synchronous or an oil whirl near 0.45-0.5x. A run-up: each speed from the previous one.
    system = jeffcott_horizontal()
    omega_n = math.sqrt(1e6 / 10.0)
    factors = np.array([1.5, 2.5, 3.0])
    run = stepped_run(system, factors * omega_n, revolutions=80, steady_revolutions=20)
    below = run.regime[0] == "synchronous" or 0.4 < run.whirl_frequency_ratio[0] <= 0.5
    assert below
    assert list(run.regime[1:]) == ["self_excited", "self_excited"]
    assert_allclose(run.dominant_frequency_ratio[1:] * factors[1:], 1.0, rtol=3e-2)
    assert np.all(run.dominant_frequency_ratio[1:] < 0.45)
    assert np.all(run.subsynchronous_fraction[1:] > 0.9)


@pytest.mark.parametrize("model", FILM_MODELS)
def test_massless_journal_velocity_balances_the_shaft_force(model):
    # The algebraic journal row: film force at the solved velocity = shaft force / n, for every
    # film model (affine full films, piecewise-smooth half films), at a state where the shaft
    # pushes hard (residual rtol 1e-8: Newton stops on a velocity step of 1e-10 C omega).
    bearing = Bearing(0.04, 0.02, C, film_model=model)
    rotor = Rotor(mass=10.0, shaft_stiffness=1e6, journal_mass=0.0)
    system = System(rotor, bearing, MU, Support(5.0, 5e6, 2e3), orientation="horizontal")
    eq = Equations(system, 300.0)
    q = C * np.array([0.3, -0.4, 0.2, -0.1, 0.05, 0.02])  # disk, journal, support
    v_massive = C * 300.0 * np.array([0.1, -0.2, 0.03, 0.04])  # disk, support
    v = eq.velocities(q, v_massive, 300.0)
    rel, rel_v = q[2:4] - q[4:6], v[2:4] - v[4:6]
    force = np.array(film_force(bearing, MU, *rel, *rel_v, 300.0))
    shaft = rotor.shaft_stiffness * (q[2:4] - q[:2]) / N_BEARINGS
    assert_allclose(force, shaft, rtol=1e-8)


def test_massless_journal_is_the_limit_of_a_tiny_journal_mass():
    # Journal mass 1e-4 of the disk mass moves the journal mode to ~100x the others; its effect
    # on the steady orbits is O(mj/m) ~ 1e-4, plus the integration error at the default
    # tolerances (~1e-7 C absolute on orbits of ~0.1 C): rtol 1e-3.
    omega = 300.0
    light = simulate(jeffcott_horizontal(1e-3), omega, revolutions=60, steady_revolutions=15)
    massless = simulate(jeffcott_horizontal(0.0), omega, revolutions=60, steady_revolutions=15)
    for name in ("rotor_amplitude", "journal_amplitude", "max_eccentricity_ratio"):
        assert_allclose(getattr(massless, name), getattr(light, name), rtol=1e-3)
    assert massless.regime == light.regime


# --- near contact, sweeps, inputs ----------------------------------------------------------------


def short_half_capacity(eps: float, omega: float) -> float:
    """Closed-form short half-film load capacity [N] (docs/physics.md)."""
    q = 1 - eps**2
    scale = MU * omega * BEARING.radius * BEARING.length**3 / (4 * C**2)
    return scale * eps * math.sqrt(math.pi**2 * q + 16 * eps**2) / q**2


CREEP_SPEED = 0.01  # rad/s: the bearing carries less than the rotor's weight below eps 0.98


def test_overloaded_journal_sinks_to_the_limit_and_stops_near_contact():
    # At 0.01 rad/s the closed-form capacity at eps = 0.98 (~8 N) is below the 49 N per
    # bearing: released at the centre, the journal sinks onto the limit. The run stops at the
    # event eps = ECCENTRICITY_LIMIT, located on the dense output by Brent's method (time
    # tolerance ~1e-12 relative: rtol 1e-9 on eps); nothing is raised.
    system = rigid_horizontal()
    assert short_half_capacity(ECCENTRICITY_LIMIT, CREEP_SPEED) < 10 * STANDARD_GRAVITY / 2
    result = simulate(system, CREEP_SPEED, revolutions=1, initial_state=np.zeros(4))
    assert result.regime == "near_contact" and result.status == 1
    assert "near contact" in result.message
    assert_allclose(result.eccentricity_ratio[-1], ECCENTRICITY_LIMIT, rtol=1e-9)
    assert_allclose(result.max_eccentricity_ratio, ECCENTRICITY_LIMIT, rtol=1e-9)
    assert_allclose(np.hypot(*result.final_state[:2]) / C, ECCENTRICITY_LIMIT, rtol=1e-9)
    assert result.t[-1] < 2 * np.pi / CREEP_SPEED
    assert result.journal_xy[1, -1] < 0.0  # it sank (gravity along -y)


def test_static_overload_gives_near_contact_result():
    # Same overload from the default start (the static equilibrium, which lies beyond the
    # limit): a near-contact result with no samples, not an exception.
    result = simulate(rigid_horizontal(), CREEP_SPEED, revolutions=1)
    assert result.regime == "near_contact" and result.status == 1
    assert result.t.size == 0 and result.rotor_amplitude == 0.0


def test_all_methods_agree_and_an_over_long_trial_step_is_not_a_contact():
    # One revolution from the equilibrium of the Jeffcott rotor with every solver at tight
    # tolerances (rtol 1e-8, atol 1e-10 C): final positions agree to 1e-6 C (the accumulated
    # error of rtol 1e-8 on states of ~2 C is far below). DOP853's first trial step puts the
    # journal through the wall (an explicit method on a stiff start): the run must retry with a
    # smaller step and finish (status 0), not report a contact.
    system = jeffcott_horizontal()
    finals = {}
    for method in ("BDF", "LSODA", "Radau", "DOP853"):
        run = simulate(
            system, 300.0, revolutions=1, steady_revolutions=1, method=method, rtol=1e-8, atol=1e-10
        )
        assert run.status == 0 and run.regime != "near_contact", (method, run.message)
        finals[method] = run.final_state[:4]  # disk and journal positions
    for method, final in finals.items():
        assert_allclose(final, finals["BDF"], rtol=0, atol=1e-6 * C, err_msg=method)


@pytest.mark.parametrize(
    ("field", "kwargs"),
    [
        ("method", {"method": "RK23"}),
        ("revolutions", {"revolutions": 0}),
        ("steady_revolutions", {"revolutions": 10, "steady_revolutions": 11}),
        ("samples_per_revolution", {"samples_per_revolution": 4}),
        ("rtol", {"rtol": -1.0}),
        ("max_step", {"max_step": 0.0}),
        ("initial_state", {"initial_state": np.zeros(3)}),
        ("initial_state", {"initial_state": np.array([C, 0.0, 0.0, 0.0])}),
    ],
)
def test_bad_options_raise_input_error_naming_the_field(field, kwargs):
    with pytest.raises(InputError) as info:
        simulate(vertical_rigid(), 300.0, **kwargs)
    assert info.value.field == field


def test_sweep_continues_each_speed_like_one_continuous_integration():
    # Two 20-revolution runs chained by sweep (final state and unbalance phase carried on) must
    # reproduce one 40-revolution run over the same steady window: any error in the hand-over
    # (state, phase, time origin) would restart the transient (relative effect ~1e-2 after 20
    # revolutions here). Solver restarts change the step sequence only: rtol 1e-5 (10x rtol).
    system, omega = horizontal_flexible(2e-6), 300.0
    single = simulate(system, omega, revolutions=40, steady_revolutions=10)
    chained = stepped_run(system, [omega, omega], revolutions=20, steady_revolutions=10)
    assert_allclose(chained.rotor_amplitude[1], single.rotor_amplitude, rtol=1e-5)
    assert_allclose(chained.journal_amplitude[1], single.journal_amplitude, rtol=1e-5)
    assert list(chained.status) == [0, 0]


def test_run_down_from_whip_returns_to_synchronous():
    # The whip test's rotor on a run-down: whip at 2.5 omega_n (locked near omega_n, 3 % as
    # above), synchronous again at 1.5 omega_n; arrays follow the integration order.
    system = jeffcott_horizontal()
    omega_n = math.sqrt(1e6 / 10.0)
    run = stepped_run(
        system,
        omega_n * np.array([1.5, 2.5]),
        direction="down",
        revolutions=80,
        steady_revolutions=20,
    )
    assert run.direction == "down"
    assert_allclose(run.speed, omega_n * np.array([2.5, 1.5]), rtol=1e-15)
    assert list(run.regime) == ["self_excited", "synchronous"]
    assert_allclose(run.whirl_frequency_ratio[0] * 2.5, 1.0, rtol=3e-2)
    assert run.rotor_amplitude[0] > 100 * run.rotor_amplitude[1]


def test_whirl_persists_on_run_down_below_the_threshold():
    # Hysteresis of the rigid rotor in light-loaded short half-film bearings (sub-critical
    # Hopf point: Lund 1987; Muszynska 2005): at 0.95x the linear threshold (eigenvalue scan as
    # above, 1222 rad/s) the run-up (from 0.8x, where the start transient dies out quickly)
    # stays synchronous (unbalance orbit ~0.006 C) while the
    # run-down keeps the 0.5x whirl it had at 1.3x (~0.7 C). Two consecutive run-down stops at
    # 0.95x give the same whirl amplitude within 5 % (measured 2.7 %: the orbit still settles
    # from the larger 1.3x cycle), where a decaying whirl would lose ~85 % over a stop (the
    # linear decay rate there, -4.4 1/s, over 80 revolutions): it persists.
    system = System(Rotor(mass=10.0, unbalance=1e-6), BEARING, MU, orientation="horizontal")
    grid = np.linspace(1000.0, 1500.0, 6)
    rates = [linear_growth_rate(system, w) for w in grid]
    k = int(np.argmax(np.array(rates) > 0))
    threshold = optimize.brentq(lambda w: linear_growth_rate(system, w), grid[k - 1], grid[k])
    options = {"revolutions": 80, "steady_revolutions": 20}
    up = stepped_run(system, threshold * np.array([0.8, 0.95, 1.3]), direction="up", **options)
    down = stepped_run(system, threshold * np.array([0.95, 0.95, 1.3]), direction="down", **options)
    assert list(up.regime) == ["synchronous", "synchronous", "self_excited"]
    assert list(down.regime) == ["self_excited"] * 3
    assert np.all((down.whirl_frequency_ratio > 0.45) & (down.whirl_frequency_ratio < 0.55))
    assert down.rotor_amplitude[1] > 50 * up.rotor_amplitude[1]
    assert_allclose(down.rotor_amplitude[2], down.rotor_amplitude[1], rtol=5e-2)


def test_jacobian_matches_differences_of_the_right_hand_side():
    # The Jacobian (film part from the one film linearisation) against
    # central differences of the whole right-hand side with an independent step (1e-5 of each
    # state's scale): both O(h^2) accurate, rtol 1e-5 of the largest entry of each block row.
    system = horizontal_flexible(2e-6)
    omega = 300.0
    eq = Equations(system, omega)
    rng = np.random.default_rng(7)
    q = static_equilibrium(system, omega) + 0.05 * C * rng.standard_normal(eq.n_real)
    v = 0.05 * C * omega * rng.standard_normal(eq.n_real)
    y = np.concatenate([q, v])
    scales = np.concatenate([np.full(eq.n_real, C), np.full(eq.n_real, C * omega)])
    reference = np.empty((y.size, y.size))
    for k in range(y.size):
        h = 1e-5 * scales[k]
        plus, minus = y.copy(), y.copy()
        plus[k] += h
        minus[k] -= h
        reference[:, k] = (eq.rhs(0.1, plus) - eq.rhs(0.1, minus)) / (2 * h)
    jac = eq.jacobian(0.1, y)
    for row in range(y.size):
        assert_allclose(jac[row], reference[row], atol=1e-5 * np.max(np.abs(reference[row])))


def test_unbalance_force_of_an_accelerating_rotor_is_minus_m_times_mass_centre_acceleration():
    # The disk's mass centre sits at z_d + e_u e^{i theta(t)}: relative to the disk it
    # accelerates as e_u d2/dt2 e^{i theta}, so the disk feels -m e_u d2/dt2 e^{i theta}.
    # Reference: that second derivative by central differences (step 1e-5 s, error ~1e-9
    # relative) at a large angular acceleration, where the theta'' term is 30 % of the force.
    system = System(Rotor(mass=3.0, unbalance=1e-5), BEARING, MU)
    eq = Equations(system, 100.0, 3000.0)
    t, h = 0.0123, 1e-5

    def centre(tau: float) -> complex:
        theta = 100.0 * tau + 0.5 * 3000.0 * tau**2
        return 1e-5 * complex(math.cos(theta), math.sin(theta))

    accel = (centre(t + h) - 2 * centre(t) + centre(t - h)) / h**2
    force = eq.unbalance(t)
    assert_allclose(force[:2], [-3.0 * accel.real, -3.0 * accel.imag], rtol=1e-6)
