"""Tests of the paper's corrected estimator (rjcalc.paper; docs/physics.md §5, item 4-8)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq, minimize_scalar, root

from rjcalc import transient
from rjcalc.characteristic import paper, paper_model
from rjcalc.errors import InputError
from rjcalc.film.forces import film_force, film_force_polar
from rjcalc.model import Bearing, Rotor, Support, System, rpm_to_rad_s

SEED = 20261212  # every test draws from its own generator: results do not depend on test order
BEARING = Bearing(
    diameter=0.02, length=0.02, radial_clearance=6e-5, count=2, film_model="long_half"
)
MU = 0.02239  # Pa s, the paper's turbine oil


def rigid_on_elastic(stiffness=14500.0, damping=21.0, journal_mass=0.05, unbalance=1e-5):
    """The paper's own layout: rigid rotor on elastic supports (per-support values)."""
    return System(
        rotor=Rotor(mass=5.0, unbalance=unbalance, damping=6.59, journal_mass=journal_mass),
        bearing=BEARING,
        viscosity=MU,
        support=Support(mass=0.075, stiffness=stiffness, damping=damping),
    )


def model_with_damping(d: float) -> paper_model.EquivalentModel:
    """Equivalent model with m = 5 kg, c = 29 kN/m and the paper's ``D = d``."""
    k1 = d * np.sqrt(29000.0 * 5.0)
    system = System(
        rotor=Rotor(mass=5.0), bearing=BEARING, viscosity=MU, support=Support(0.1, 14500.0, k1 / 2)
    )
    return paper_model.equivalent_model(system)


# --- eqs. (11) and (12) --------------------------------------------------------------------------


def _random_parameters(size=2000):
    rng = np.random.default_rng(SEED)
    chi = rng.uniform(0.01, 0.99, size)
    alpha = rng.uniform(0.05, 5.0, size)
    damping = rng.uniform(0.01, 2.0, size)
    return chi, alpha, damping


def _residual_scale(a, chi, alpha, damping):
    # size of the largest term of (11): the residual is compared with it
    return a * (1.0 + alpha**2 + damping * alpha) + chi * (1.0 + damping * alpha)


def test_corrected_eq12_satisfies_eq11():
    chi, alpha, damping = _random_parameters()
    a, gamma = paper_model.corrected_eq12(chi, alpha, damping)
    r1, r2 = paper_model.eq11_residual(a, gamma, chi, alpha, damping)
    scale = _residual_scale(a, chi, alpha, damping)
    # closed form in double precision: a few ulp of the largest term
    assert np.max(np.abs(r1) / scale) < 1e-12
    assert np.max(np.abs(r2) / scale) < 1e-12


def test_printed_eq12_does_not_satisfy_eq11():
    chi, alpha, damping = _random_parameters()
    a, gamma = paper_model.printed_eq12(chi, alpha, damping)
    r1, r2 = paper_model.eq11_residual(a, gamma, chi, alpha, damping)
    relative = np.hypot(r1, r2) / _residual_scale(a, chi, alpha, damping)
    # the printed formulas miss (11) by O(1) of its terms, not by round-off
    assert np.median(relative) > 0.1
    assert np.mean(relative > 1e-3) > 0.99


def test_corrected_eq12_is_the_unique_solution():
    # (11) is linear in (p, q) = (a cos gamma, a sin gamma):
    #   (1 - alpha^2) p + D alpha q = chi,   D alpha p - (1 - alpha^2) q = D alpha chi,
    # determinant -((1 - alpha^2)^2 + D^2 alpha^2) != 0: one solution, found here by LAPACK
    chi, alpha, damping = _random_parameters(200)
    da = damping * alpha
    matrix = np.stack([np.stack([1 - alpha**2, da], -1), np.stack([da, alpha**2 - 1], -1)], -2)
    p, q = np.linalg.solve(matrix, np.stack([chi, da * chi], -1)[..., None])[..., 0].T
    a, gamma = paper_model.corrected_eq12(chi, alpha, damping)
    assert_allclose(a, np.hypot(p, q), rtol=1e-12)  # conditioning of the 2x2 solve
    assert_allclose(gamma, np.arctan2(q, p), rtol=1e-12, atol=1e-14)


def test_whirl_alpha_inverts_the_phase():
    _, alpha, damping = _random_parameters(500)
    _, gamma = paper_model.corrected_eq12(0.5, alpha, damping)
    keep = gamma < np.pi / 2  # the film's phase lies in (0, 90°]
    found = paper_model.whirl_alpha(np.tan(gamma[keep]), damping[keep])
    assert_allclose(found, alpha[keep], rtol=1e-12)  # bisection to 2^-60
    # 90° phase: alpha = 1/sqrt(1 - D^2), the paper's printed "definition", for D < 1 only
    assert_allclose(paper_model.whirl_alpha(np.inf, 0.6), 1 / np.sqrt(1 - 0.36), rtol=1e-14)
    assert np.isnan(paper_model.whirl_alpha(np.inf, 1.5))
    assert np.isnan(paper_model.whirl_alpha(1.0, 0.0))


# --- the closure: whirl orbits -------------------------------------------------------------------


def _direct_orbit(
    model: paper_model.EquivalentModel, speed: float, guess: np.ndarray
) -> np.ndarray:
    """Circular whirl orbit of the eq. (9) model at spin ``speed`` solved directly.

    Unknowns ``[chi, Omega, Re a, Im a]`` with rotor ``delta a``, journal ``delta chi`` (real at
    t = 0); equations: rotor ``(-m Omega^2 + S) Z2 = S Zj`` and journal ``S (Z2 - Zj) + n F = 0``,
    ``S = c + i k1 Omega``, film force from ``film_force_polar`` on the orbit. No use of (12) or
    of the phase/magnitude closure.
    """
    delta = model.bearing.radial_clearance

    def residual(u):
        chi, whirl, a_re, a_im = u
        stiff = model.stiffness + 1j * model.damping * whirl
        rotor, journal = delta * (a_re + 1j * a_im), delta * chi
        f_r, f_t = film_force_polar(model.bearing, model.viscosity, chi, 0.0, whirl, speed)
        r1 = ((-model.mass * whirl**2 + stiff) * rotor - stiff * journal) / (stiff * delta)
        r2 = (stiff * (rotor - journal) + model.count * (f_r + 1j * f_t)) / (stiff * delta)
        return [r1.real, r1.imag, r2.real, r2.imag]

    sol = root(residual, guess, method="hybr", options={"xtol": 1e-13})
    # hybr may stop on "no further improvement" at round-off: judge it by its residual, whose
    # terms are O(1) here (scaled by S delta)
    assert np.max(np.abs(sol.fun)) < 1e-12, sol.message
    return sol.x


@pytest.mark.parametrize("chi", [0.05, 0.3, 0.6, 0.85])
def test_whirl_orbits_agree_with_direct_orbit_solve(chi):
    model = paper_model.equivalent_model(rigid_on_elastic())
    orbit = paper_model.whirl_orbits(model, np.array([chi]))
    expected = np.array(
        [
            chi,
            orbit.whirl[0],
            orbit.a[0] * np.cos(orbit.gamma[0]),
            -orbit.a[0] * np.sin(orbit.gamma[0]),
        ]
    )
    guess = expected * np.array([1.01, 0.99, 1.02, 0.98])  # a start off the answer
    found = _direct_orbit(model, orbit.speed[0], guess)
    # both exact for the model: agreement to the root solver's tolerance (1e-14 on a
    # well-conditioned 4x4 system) with margin for the film's own Newton root (1e-13 rad)
    assert_allclose(found, expected, rtol=1e-9)


def test_paper_afc_samples_orbits_at_the_requested_speeds():
    system = rigid_on_elastic()
    model = paper_model.equivalent_model(system)
    lo, hi = paper.paper_afc(system, [100.0]).whirl_speed_range
    speeds = np.linspace(lo, hi, 7)[1:-1]
    result = paper.paper_afc(system, speeds)
    assert len(result.whirl) == 1
    branch = result.whirl[0]
    assert_allclose(np.sort(branch.speeds), np.sort(speeds), rtol=2e-12)  # solver stops at 1e-12
    for speed, chi, ratio in zip(
        branch.speeds, branch.eccentricity_ratio, branch.whirl_ratio, strict=True
    ):
        guess = np.array([chi, ratio * speed, 0.5, -0.5])
        orbit = paper_model.whirl_orbits(model, np.array([chi]))
        guess[2:] = orbit.a[0] * np.array([np.cos(orbit.gamma[0]), -np.sin(orbit.gamma[0])]) * 1.02
        found = _direct_orbit(model, speed, guess)
        assert_allclose(found[:2], [chi, ratio * speed], rtol=1e-9)


def test_rigid_shaft_journal_moves_with_rotor():
    # rigid shaft: the journal is the rotor; the support displacement from the support's own
    # equation must make journal (= support + relative) equal to the rotor
    result = paper.paper_afc(rigid_on_elastic(), rpm_to_rad_s(np.linspace(200, 2000, 50)))
    for branch in result.branches:
        assert_allclose(branch.journal_amplitude, branch.rotor_amplitude, rtol=1e-10)


# --- onset: Hopf point against the linear eigenvalues ---------------------------------------------


def test_centred_film_coefficient_long_half_closed_form():
    # docs/physics.md long half film: F_t = (6 pi mu L R^3/C^2) eps w/((2+eps^2)sqrt(1-eps^2))
    # -> k_t = 3 pi mu L R^3 / C^3 at eps -> 0 (error O(eps^2) = 1e-12 at eps = 1e-6)
    model = paper_model.equivalent_model(rigid_on_elastic())
    r, length, c = BEARING.radius, BEARING.length, BEARING.radial_clearance
    assert_allclose(
        paper_model.centred_film_coefficient(model),
        3 * np.pi * MU * length * r**3 / c**3,
        rtol=1e-10,
    )


@pytest.mark.parametrize("support_damping", [5.0, 21.0, 80.0])
def test_onset_is_the_eigenvalue_crossing(support_damping):
    system = rigid_on_elastic(damping=support_damping)
    model = paper_model.equivalent_model(system)
    onset, whirl = paper_model.whirl_onset(model)

    def growth(speed):
        return np.max(paper_model.centred_eigenvalues(model, [speed]).real)

    crossing = brentq(growth, 0.5 * onset, 2.0 * onset, xtol=1e-12, rtol=1e-14)
    # two routes to the same neutral circular mode: the eigenvalue root (brentq to 1e-14) and
    # the closure's chi -> 0 limit in closed form
    assert_allclose(crossing, onset, rtol=1e-10)
    critical = paper_model.centred_eigenvalues(model, [crossing])[0]
    assert_allclose(critical[np.argmax(critical.real)].imag, whirl, rtol=1e-8)
    # the parametrised branch tends to the same point (error O(chi) at chi = 1e-7)
    start = paper_model.whirl_orbits(model, np.array([1e-7]))
    assert_allclose([start.speed[0], start.whirl[0]], [onset, whirl], rtol=1e-5)


def test_onset_limit_of_small_damping():
    # D -> 0: the whirl locks onto w_n and the onset grows like 1/D. Asymptotics of the centred
    # linear system (massless journal: the bearing is a "negative damper" n 2 k_t (Omega -
    # omega/2) in series with c, k1): omega_0 = 2 w_n + m w_n^2/(n k_t D) (1 + O(D^2)).
    # Checked against the eigenvalue crossing found by brentq, not against whirl_onset's formula.
    for d in (1e-2, 1e-3):
        model = model_with_damping(d)
        wn, kt = model.natural_frequency, paper_model.centred_film_coefficient(model)
        asymptote = 2 * wn + model.mass * wn**2 / (2 * kt * d)

        def growth(speed, model=model):
            return np.max(paper_model.centred_eigenvalues(model, [speed]).real)

        crossing = brentq(growth, 0.5 * asymptote, 2.0 * asymptote, xtol=1e-10, rtol=1e-14)
        assert_allclose(crossing, asymptote, rtol=d**2)  # the O(D^2) correction, with margin
        onset, whirl = paper_model.whirl_onset(model)
        assert_allclose(onset, crossing, rtol=1e-10)
        assert_allclose(whirl, wn, rtol=d**2)  # 1/sqrt(1-D^2) - 1 ~ D^2/2


def test_no_whirl_without_damping_of_the_elastic_element():
    # flexible shaft on rigid supports: c = ks, k1 = 0 -> D = 0, no circular whirl orbit
    system = System(Rotor(5.0, 1e-5, 6.59, shaft_stiffness=3e5), BEARING, MU, None)
    result = paper.paper_afc(system, rpm_to_rad_s(np.linspace(100, 20000, 50)))
    assert result.model.damping_ratio == 0.0
    assert result.whirl == () and result.onset is None and result.whirl_speed_range is None
    assert result.status == 0 and "no circular whirl" in result.message


def test_no_onset_for_heavy_damping():
    model = model_with_damping(1.5)
    assert paper_model.whirl_onset(model) is None


# --- stability of the whirl orbits ---------------------------------------------------------------


def test_whirl_eigenvalues_near_hopf_follow_the_normal_form():
    # For a smooth film (short full film: linear at the centre) the whirl orbits near the Hopf
    # point obey the normal form z' = lambda(omega) z + c |z|^2 z: in the rotating frame the orbit
    # keeps the centred eigenvalues shifted by -i Omega (and their conjugates: real system), the
    # critical pair becomes the neutral phase mode (removed) and an amplitude mode at
    # -2 Re lambda(omega). Checked against centred_eigenvalues (fixed frame, a separate
    # formulation); relative error O(chi^2) = 1e-4 at chi = 1e-2, plus the 1e-10 of the
    # finite-difference film Jacobian.
    model = paper_model.equivalent_model(rigid_on_elastic(), film_model="short_full")
    orbit = paper_model.whirl_orbits(model, np.array([1e-2]))
    eig = paper_model.whirl_eigenvalues(model, orbit)[0]
    centred = paper_model.centred_eigenvalues(model, orbit.speed)[0]
    critical = np.argmax(centred.real)
    amplitude_mode = eig[np.argmin(np.abs(eig))]
    assert_allclose(amplitude_mode, -2 * centred[critical].real, rtol=1e-3)
    others = np.delete(centred, critical) - 1j * orbit.whirl[0]
    expected = np.sort_complex(np.concatenate([others, others.conj()]))
    rest = np.sort_complex(np.delete(eig, np.argmin(np.abs(eig))))
    assert_allclose(rest, expected, rtol=1e-3)


def test_whirl_eigenvalues_drop_only_the_phase_mode():
    model = paper_model.equivalent_model(rigid_on_elastic())
    orbits = paper_model.whirl_orbits(model, np.array([0.2, 0.5, 0.8]))
    eig = paper_model.whirl_eigenvalues(model, orbits)
    assert eig.shape == (3, 5)
    # the remaining eigenvalues are well away from 0 (the phase mode was the one at 0)
    assert np.min(np.abs(eig)) > 1e-3 * np.min(orbits.whirl)


# --- synchronous part ----------------------------------------------------------------------------


def test_synchronous_response_stiff_film_limit():
    # very viscous oil: the film is rigid compared with the spring, so the rotor is a mass on the
    # spring-damper (c, k1): Z = m e w^2/(-m w^2 + c + i k1 w); error ~ |S|/(n k_t w) ~ 1e-6
    system = System(
        Rotor(5.0, 1e-5, 0.0, journal_mass=0.0), BEARING, 1e3, Support(0.075, 14500.0, 21.0)
    )
    model = paper_model.equivalent_model(system)
    w = rpm_to_rad_s(np.linspace(200, 3000, 30))
    rotor, _, _ = paper_model.synchronous_response(model, w)
    expected = 5.0 * 1e-5 * w**2 / (-5.0 * w**2 + 29000.0 + 1j * 42.0 * w)
    assert_allclose(rotor, expected, rtol=1e-5)


def test_zones_are_the_unstable_runs():
    speeds = rpm_to_rad_s(np.linspace(100, 3000, 300))
    result = paper.paper_afc(rigid_on_elastic(), speeds)
    assert len(result.zones) == 1
    start, end = result.zones[0]
    unstable = speeds[~result.synchronous.stable]
    assert start == unstable.min() and end == unstable.max()
    # the zone ends at the Hopf point (within one grid step)
    assert abs(end - result.onset) <= speeds[1] - speeds[0]
    assert result.events[0] == ("hopf", result.onset)


# --- mapping -------------------------------------------------------------------------------------


def test_equivalent_model_mappings():
    rigid = paper_model.equivalent_model(rigid_on_elastic(journal_mass=0.05))
    assert_allclose([rigid.mass, rigid.stiffness, rigid.damping], [5.1, 29000.0, 42.0])
    ks = 3e5
    flexible = System(Rotor(5.0, shaft_stiffness=ks), BEARING, MU, Support(0.075, 14500.0, 21.0))
    series = paper_model.equivalent_model(flexible)
    assert_allclose(series.stiffness, 1 / (1 / ks + 1 / 29000.0), rtol=1e-14)
    assert_allclose(series.damping, 42.0 * (ks / (ks + 29000.0)) ** 2, rtol=1e-14)
    with pytest.raises(InputError) as err:
        paper_model.equivalent_model(System(Rotor(5.0), BEARING, MU, None))
    assert err.value.field == "support"
    with pytest.raises(InputError):
        paper_model.equivalent_model(rigid_on_elastic(), film_model="infinite")


def test_paper_afc_rejects_bad_speeds():
    with pytest.raises(InputError):
        paper.paper_afc(rigid_on_elastic(), [])
    with pytest.raises(InputError):
        paper.paper_afc(rigid_on_elastic(), [-1.0, 10.0])


def test_paper_afc_reports_itself():
    result = paper.paper_afc(rigid_on_elastic(), rpm_to_rad_s(np.linspace(100, 20000, 200)))
    assert result.method == "paper" and result.status == 0
    assert any("fast estimator" in note for note in result.notes)
    assert any("long_half" in note for note in result.notes)


def test_run_up_and_run_down_follow_the_rules():
    preset_like = rigid_on_elastic()
    speeds = rpm_to_rad_s(np.linspace(100, 3000, 300))
    result = paper.paper_afc(preset_like, speeds)
    sync = result.synchronous
    stable_whirl = {}
    for branch in result.whirl:
        for speed, amp, ok in zip(
            branch.speeds, branch.rotor_amplitude, branch.stable, strict=True
        ):
            if ok:
                stable_whirl.setdefault(round(speed, 6), []).append(amp)
    for response, ascending in ((result.run_up, True), (result.run_down, False)):
        assert np.all(np.diff(response.speeds) > 0) == ascending
        for speed, rotor, regime in zip(
            response.speeds, response.rotor_amplitude, response.regime, strict=True
        ):
            i = int(np.argmin(np.abs(speeds - speed)))
            if regime == "synchronous":
                assert sync.stable[i] and rotor == sync.rotor_amplitude[i]
            elif regime == "self_excited":
                whirl = stable_whirl[round(speed, 6)]
                assert np.min(np.abs(np.array(whirl) + sync.rotor_amplitude[i] - rotor)) == 0
            else:
                assert not sync.stable[i] and np.isnan(rotor)
    # where the synchronous response is unstable and a stable whirl orbit exists, both runs whirl
    for response in (result.run_up, result.run_down):
        for speed, regime in zip(response.speeds, response.regime, strict=True):
            i = int(np.argmin(np.abs(speeds - speed)))
            if not sync.stable[i] and round(speed, 6) in stable_whirl:
                assert regime == "self_excited"
    assert "self_excited" in result.run_up.regime and "synchronous" in result.run_up.regime


def test_stable_whirl_orbit_attracts_a_time_integration():
    # Independent check of an orbit and of its stability: rjcalc.transient integrates the full
    # equations of a System equal to the equivalent model (rigid rotor, k2 = 0, no unbalance,
    # near-massless sleeves m0 = 1 g on c, k1; the film model of both: short half film). Started
    # 3 % off the estimator's stable whirl orbit, it must come back to it: the slowest rotating
    # frame eigenvalue (-1.59 1/s) leaves 3 % exp(-1.59 * 2.1 s) = 0.1 % after 50 revolutions
    # (asserted < 0.3 %: margin for the other modes' transient and the 1 g sleeve mass, whose
    # inertia changes the orbit by m0 Omega^2/c ~ 4e-4).
    system = System(
        rotor=Rotor(mass=5.0),
        bearing=Bearing(0.02, 0.02, 6e-5, 2, "short_half"),
        viscosity=MU,
        support=Support(mass=1e-3, stiffness=14500.0, damping=21.0),
    )
    model = paper_model.equivalent_model(system, film_model="short_half")
    lo, hi = paper.paper_afc(system, [100.0], film_model="short_half").whirl_speed_range
    speed = 0.5 * (lo + hi)
    branch = paper.paper_afc(system, [speed], film_model="short_half").whirl[0]
    assert branch.stable[0]
    orbit = paper_model.whirl_orbits(model, branch.eccentricity_ratio)
    rotor, sleeve = 1.03 * orbit.rotor[0], 1.03 * orbit.support[0]
    velocity = 1j * orbit.whirl[0] * np.array([rotor, sleeve])
    start = np.array([rotor.real, rotor.imag, sleeve.real, sleeve.imag])
    start = np.concatenate([start, np.column_stack([velocity.real, velocity.imag]).ravel()])
    run = transient.simulate(
        system, speed, revolutions=50, steady_revolutions=5, initial_state=start, rtol=1e-8
    )
    assert run.status == 0
    z = run.rotor_xy[0] + 1j * run.rotor_xy[1]
    last = slice(-64, None)  # the last spin revolution
    assert np.max(np.abs(np.abs(z[last]) / np.abs(orbit.rotor[0]) - 1)) < 3e-3
    # whirl frequency from the phase slope over that revolution (0.1 % margin as above)
    slope = np.polyfit(run.t[last], np.unwrap(np.angle(z[last])), 1)[0]
    assert_allclose(slope, orbit.whirl[0], rtol=1e-3)


@pytest.mark.parametrize("film_model", ["short_half", "short_full", "long_half", "long_full"])
def test_any_film_model_runs_cleanly(film_model):
    # D = 3.5 (the printed support values): no Hopf point for any film; with full films no whirl
    # orbit at all (their phase is 90°, reachable only for D < 1). No floating-point warnings.
    system = rigid_on_elastic(stiffness=14.5, damping=21.0)
    with np.errstate(all="raise"):
        result = paper.paper_afc(
            system, rpm_to_rad_s(np.linspace(100, 20000, 50)), film_model=film_model
        )
    assert result.onset is None and result.status == 0
    assert (result.whirl_speed_range is None) == film_model.endswith("full")


def _direct_rotating_jacobian(
    model: paper_model.EquivalentModel, orbit: paper_model.WhirlOrbits
) -> np.ndarray:
    """Jacobian (6, 6) of the full nonlinear rotating-frame field, by central differences.

    State ``[u, u', v]`` (rotor, its rate, journal) in the frame turning at ``Omega``; the
    massless journal's rate ``v'`` is solved from its force balance by Newton's method at every
    evaluation. Shares nothing with whirl_eigenvalues but film_force.
    """
    jmat = np.array([[0.0, -1.0], [1.0, 0.0]])
    m, c, k1, n = model.mass, model.stiffness, model.damping, model.count
    whirl, spin, chi = orbit.whirl[0], orbit.speed[0], orbit.chi[0]
    delta = model.bearing.radial_clearance
    rate_scale = delta * chi * abs(spin - 2 * whirl)

    def film(v, vdot):
        fx, fy = film_force(model.bearing, model.viscosity, *v, *vdot, spin)
        return np.array([float(fx), float(fy)])

    def field(state):
        u, p, v = state[:2], state[2:4], state[4:]

        def balance(vdot):
            rel = u - v
            return (
                c * rel
                + k1 * (p - vdot + whirl * jmat @ rel)
                + n * film(v, vdot + whirl * jmat @ v)
            )

        vdot = np.zeros(2)
        for _ in range(50):
            jac = np.column_stack(
                [
                    (balance(vdot + d) - balance(vdot - d)) / (2 * d.max())
                    for d in np.eye(2) * 1e-7 * rate_scale
                ]
            )
            step = np.linalg.solve(jac, -balance(vdot))
            vdot = vdot + step
            if np.max(np.abs(step)) < 1e-15 * rate_scale:
                break
        pdot = -2 * whirl * jmat @ p + whirl**2 * u + (n / m) * film(v, vdot + whirl * jmat @ v)
        return np.concatenate([p, pdot, vdot])

    rotor = np.array([orbit.rotor[0].real, orbit.rotor[0].imag])
    start = np.concatenate([rotor, np.zeros(2), [delta * chi, 0.0]])
    steps = 1e-6 * delta * chi * np.array([1, 1, whirl, whirl, 1, 1])
    return np.column_stack(
        [
            (field(start + d) - field(start - d)) / (2 * h)
            for d, h in zip(np.diag(steps), steps, strict=True)
        ]
    )


@pytest.mark.parametrize("chi", [0.5, 0.93])
def test_whirl_eigenvalues_match_a_direct_jacobian(chi):
    # Near contact the whirl ratio tends to 1/2, w = omega - 2 Omega -> 0 and the half-film force
    # bends on the scale eps |w|: the finite-difference steps must follow it (a step scaled by
    # omega once gave a spurious unstable eigenvalue here). Independent route: the Jacobian of
    # the full nonlinear rotating-frame field with the journal rate solved by Newton. Both are
    # central differences with relative steps 1e-5..1e-6 (observed agreement 1e-7 of the largest
    # eigenvalue near contact, 2e-9 at chi = 0.5): asserted to 1e-6; the direct route also keeps
    # the phase mode at 0 (observed 2e-9).
    system = System(
        Rotor(5.0), Bearing(0.02, 0.02, 6e-5, 2, "short_half"), MU, Support(1e-3, 14500.0, 21.0)
    )
    model = paper_model.equivalent_model(system, film_model="short_half")
    orbit = paper_model.whirl_orbits(model, np.array([chi]))
    direct = np.linalg.eigvals(_direct_rotating_jacobian(model, orbit))
    phase = np.argmin(np.abs(direct))
    scale = np.max(np.abs(direct))
    assert abs(direct[phase]) < 1e-6 * scale
    expected = np.sort_complex(np.delete(direct, phase))
    found = np.sort_complex(paper_model.whirl_eigenvalues(model, orbit)[0])
    assert_allclose(found, expected, atol=1e-6 * scale)
    assert np.all(found.real < 0)  # stable, as the time integration and rjcalc.circular say


def test_fold_of_the_whirl_branch():
    # Light damping (D = 0.035, stiff support, short half film): the branch leaves the Hopf point
    # towards higher speed and turns back at a fold (subcritical Hopf: hysteresis). Between the
    # Hopf point and the fold the centre is stable, the small orbit unstable, the large one
    # stable: stability exchanges at the fold and at the Hopf point.
    system = rigid_on_elastic(stiffness=145000.0, damping=21.0)
    model = paper_model.equivalent_model(system, film_model="short_half")
    result = paper.paper_afc(system, [100.0], film_model="short_half")
    folds = [speed for kind, speed in result.events if kind == "fold"]
    assert len(folds) == 1 and folds[0] > result.onset
    # the fold is the branch's highest speed: independent bounded scalar search on omega(chi)
    search = minimize_scalar(
        lambda chi: -paper_model.whirl_orbits(model, np.array([chi])).speed[0],
        bounds=(1e-5, 0.05),
        method="bounded",
        options={"xatol": 1e-12},
    )
    # parabolic vertex on the 1500-point grid: O(h^3) with h ~ 4e-5 here
    assert_allclose(folds[0], -search.fun, rtol=1e-12)
    speed = 0.5 * (result.onset + folds[0])
    between = paper.paper_afc(system, [speed], film_model="short_half")
    assert between.synchronous.stable[0]
    orbits = sorted(between.whirl, key=lambda b: b.eccentricity_ratio[0])
    assert len(orbits) == 2
    assert not orbits[0].stable[0] and orbits[1].stable[0]
    for branch in orbits:
        chi, ratio = branch.eccentricity_ratio[0], branch.whirl_ratio[0]
        orbit = paper_model.whirl_orbits(model, np.array([chi]))
        expected = np.array(
            [
                chi,
                ratio * speed,
                orbit.a[0] * np.cos(orbit.gamma[0]),
                -orbit.a[0] * np.sin(orbit.gamma[0]),
            ]
        )
        found = _direct_orbit(model, speed, expected * np.array([1.001, 0.999, 1.002, 0.998]))
        assert_allclose(found, expected, rtol=1e-8)  # conditioning worsens near the fold


def test_flat_branch_has_no_spurious_folds():
    # Long full film: |F| ~ chi (1 + O(chi^4)), so omega(chi) is flat to O(chi^4) at the Hopf
    # point and round-off wiggles there must not read as folds. The branch is then monotone:
    # omega(chi) - 2 Omega_0 is proportional to (2 + chi^2) sqrt(1 - chi^2), decreasing in chi.
    result = paper.paper_afc(rigid_on_elastic(), [154.0], film_model="long_full")
    assert [kind for kind, _ in result.events] == ["hopf"]
    assert len(result.whirl) == 1


def test_horizontal_rotor_is_flagged_as_unloaded():
    horizontal = System(
        Rotor(5.0, 1e-5), BEARING, MU, Support(0.075, 14500.0, 21.0), orientation="horizontal"
    )
    result = paper.paper_afc(horizontal, [150.0])
    assert result.message.startswith("horizontal rotor treated as unloaded")
    assert any("gravity dropped" in note for note in result.notes)
    # gravity is the only difference: the vertical twin gives the same numbers
    vertical = paper.paper_afc(rigid_on_elastic(journal_mass=0.0), [150.0])
    assert result.onset == vertical.onset


def test_without_hopf_point_the_branch_reaches_infinite_speed():
    # D = 3.5 (the printed support values), long half film: alpha -> inf as chi -> 0, so the
    # whirl speed 2 Omega (and the spin) grows without bound along the branch
    result = paper.paper_afc(rigid_on_elastic(stiffness=14.5), [100.0])
    low, high = result.whirl_speed_range
    assert result.onset is None and math.isinf(high) and 0 < low < 100.0
    model = result.model
    orbits = paper_model.whirl_orbits(model, np.array([1e-4, 1e-6, 1e-8]))
    assert np.all(np.diff(orbits.speed) > 0) and orbits.speed[-1] > 1e3 * orbits.speed[0]


def test_centred_eigenvalues_are_the_fixed_frame_rotating_linearisation():
    # centred_eigenvalues (a complex cubic) is rotating_frame_matrix at frame 0 with the film's
    # centre linearisation, in complex form: the real 6 x 6 state matrix has these roots and
    # their conjugates (the massless journal's rows are first order: 3 complex roots).
    from rjcalc.film.linearisation import film_coefficients
    from rjcalc.linear.rotating import rotating_frame_matrix

    model = model_with_damping(0.3)
    speeds = np.array([300.0, 900.0, 2500.0])
    cubic = paper_model.centred_eigenvalues(model, speeds)
    k_f, d_f = film_coefficients(model.bearing, model.viscosity, 0.0, 0.0, 0.0, 0.0, speeds)
    matrix = rotating_frame_matrix(
        paper_model.structure(model), paper_model.LAYOUT, model.count, k_f, d_f, 0.0
    )
    real = np.linalg.eigvals(matrix)
    for i in range(speeds.size):
        expected = np.concatenate([cubic[i], np.conj(cubic[i])])
        nearest = real[i][np.argmin(np.abs(real[i][:, None] - expected[None]), axis=0)]
        assert_allclose(nearest, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
