"""Whirl and whip of loaded rotors: the two-frequency harmonic balance and its AFC.

References, each independent of the harmonic balance under test:

* the DFT identity on the lattice and central finite differences of the residual (the exact
  Jacobians the continuation relies on);
* time integration of the full equations (:func:`rjcalc.transient.settle`, the compiled
  Radau IIA stepper) from a kicked state, run until settled by its stated criterion, then
  continued for a long window in which the amplitudes are read. Issue 11's acceptance:
  amplitudes within 2 % and whirl ratio within 0.005.

Amplitudes of the time integration are read as ``max |z - mean z|`` over a window of
:data:`WINDOW_REVOLUTIONS` revolutions: over a short window of a quasi-periodic motion the
sample mean is off by the whirl's incomplete periods (measured at 10 000 rpm: 1.7 % over the
25 revolutions of a settle chunk), over 400 revolutions by less than 0.2 %.
"""

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from rjcalc.characteristic.loaded import loaded_afc
from rjcalc.characteristic.whirl_tori import torus_problem
from rjcalc.hbm.torus import TorusBasis, diamond_lattice
from rjcalc.model import rpm_to_rad_s
from rjcalc.presets import get_preset
from rjcalc.transient import settle, simulate

sys.path.insert(0, str(Path(__file__).parent))
from test_whirl_orbits import free_whirl_state  # noqa: E402

WHIP = get_preset("jeffcott-oil-whip")
RIGID = get_preset("paper-interpreted-rigid")
RIGID_HORIZONTAL = dataclasses.replace(RIGID.system, orientation="horizontal")
LUND = get_preset("lund-rigid-rotor")
WINDOW_REVOLUTIONS = 400
AMPLITUDE_RTOL = 0.02  # issue 11's acceptance
WHIRL_RATIO_TOL = 0.005


def test_lattice_and_dft_are_exact():
    for h in (1, 3, 6):
        assert diamond_lattice(h).shape == (h * (h + 1), 2)
        basis = TorusBasis(h, 2 * h + 1)  # the smallest exact grid
        np.testing.assert_allclose(basis.analysis @ basis.synthesis, np.eye(basis.size), atol=1e-12)


def _state(problem, omega):
    """A torus-shaped state of moderate eccentricity: static sag, unbalance orbit, a whirl."""
    rng = np.random.default_rng(7)
    u = 0.02 * rng.standard_normal(problem.size)
    x = u[:-1].reshape(problem.basis.size, problem.n_coords)
    x[0, 1::2] -= 0.3  # sag of every body [x C]
    j = problem.basis.index(0, 1)
    x[j, 0::2] += 0.3
    x[j + 1, 1::2] += 0.3  # forward circular whirl
    u[-1] = 0.45 * omega / problem.omega_ref
    assert problem.max_eccentricity(u) < 0.9
    return u


def test_residual_jacobians_match_finite_differences():
    # central differences: truncation error ~h^2 |R'''| and rounding ~eps |R| / h, both below
    # 1e-6 of the Jacobian's scale for h = 1e-6 clearances; 1e-5 leaves a factor of 10
    omega = rpm_to_rad_s(7000.0)
    problem = torus_problem(WHIP.system, 3, omega)
    u = _state(problem, omega)
    r, jac, dr_dw = problem.residual(u, omega)
    h = 1e-6
    fd = np.empty_like(jac)
    for k in range(u.size):
        e = np.zeros(u.size)
        e[k] = h
        fd[:, k] = (problem.residual(u + e, omega)[0] - problem.residual(u - e, omega)[0]) / (2 * h)
    scale = np.max(np.abs(jac))
    assert np.max(np.abs(fd - jac)) < 1e-5 * scale
    dw = 1e-6 * omega
    fd_w = (problem.residual(u, omega + dw)[0] - problem.residual(u, omega - dw)[0]) / (2 * dw)
    assert np.max(np.abs(fd_w - dr_dw)) < 1e-5 * np.max(np.abs(dr_dw))


def settled_long(system, omega, kick=None, state=None):
    """A time integration from ``state``, or from the static equilibrium with the journal
    kicked by ``kick`` [x C], settled, then ``WINDOW_REVOLUTIONS`` more analysed as one
    window."""
    start_time = 0.0
    if state is None:
        start = simulate(system, omega, revolutions=2)
        state = start.final_state.copy()
        state[2 * system.layout.journal] += kick * system.bearing.radial_clearance
        start_time = start.final_time
    run = settle(
        system,
        omega,
        initial_state=state,
        start_time=start_time,
        max_revolutions=30000,
        chunk_revolutions=200,
    )
    assert run.settled, run.message
    last = run.result
    return simulate(
        system,
        omega,
        revolutions=WINDOW_REVOLUTIONS,
        steady_revolutions=WINDOW_REVOLUTIONS,
        initial_state=last.final_state,
        start_time=last.final_time,
    )


@pytest.fixture(scope="module")
def whip_afc():
    speeds = np.unique(
        np.concatenate([WHIP.speed.speeds(), rpm_to_rad_s(np.array([7000.0, 10000.0]))])
    )
    return loaded_afc(WHIP.system, speeds)


def shown(afc, rpm):
    run = afc.run_up
    i = int(np.argmin(np.abs(run.speeds - rpm_to_rad_s(rpm))))
    assert run.speeds[i] == pytest.approx(rpm_to_rad_s(rpm), rel=1e-12)
    return run, i


@pytest.mark.parametrize("rpm", [7000.0, 10000.0])
def test_whip_torus_matches_settled_time_integration(whip_afc, rpm):
    run, i = shown(whip_afc, rpm)
    assert run.excited[i]
    reference = settled_long(WHIP.system, float(run.speeds[i]), kick=0.3)
    assert reference.regime == "self_excited"
    assert run.rotor_amplitude[i] == pytest.approx(reference.rotor_amplitude, rel=AMPLITUDE_RTOL)
    assert run.journal_amplitude[i] == pytest.approx(
        reference.journal_amplitude, rel=AMPLITUDE_RTOL
    )
    assert run.eccentricity_ratio[i] == pytest.approx(
        reference.max_eccentricity_ratio, rel=AMPLITUDE_RTOL
    )
    assert abs(run.whirl_ratio[i] - reference.whirl_frequency_ratio) < WHIRL_RATIO_TOL


def test_every_speed_of_the_whip_afc_has_a_state(whip_afc):
    for run in (whip_afc.run_up, whip_afc.run_down):
        assert np.all(np.isfinite(run.rotor_amplitude))
        assert np.all(np.isfinite(run.whirl_ratio))
    # the whip is a torus family traced over the range, stable by the quasi-periodic Hill method
    whirl = [b for b in whip_afc.branches if b.kind == "whirl"]
    assert whirl and any(np.all(b.stable[b.speeds > rpm_to_rad_s(6000.0)]) for b in whirl)


def test_lund_half_speed_whirl_is_the_locked_period_two_orbit():
    # a rigid rotor in short bearings whirls at exactly half the spin: the whirl locks (a
    # periodic orbit of two revolutions, which no torus with a free whirl frequency is); the
    # AFC finds it from one settled integration and continues it by harmonic balance
    omega = rpm_to_rad_s(13000.0)
    speeds = np.unique(np.concatenate([LUND.speed.speeds(), [omega]]))
    afc = loaded_afc(LUND.system, speeds)
    run, i = shown(afc, 13000.0)
    assert run.excited[i]
    assert any("period-2" in n for n in afc.notes)
    reference = settled_long(LUND.system, omega, kick=0.3)
    assert run.rotor_amplitude[i] == pytest.approx(reference.rotor_amplitude, rel=AMPLITUDE_RTOL)
    assert abs(run.whirl_ratio[i] - reference.whirl_frequency_ratio) < WHIRL_RATIO_TOL
    assert np.all(np.isfinite(afc.run_up.rotor_amplitude))


@pytest.fixture(scope="module")
def rigid_horizontal():
    """The paper's rotor rigidly mounted and horizontal: its onset is a period doubling (the
    whirl at exactly half the spin), with no Neimark–Sacker point; the whip torus comes from
    the unloaded twin's whirl carried to the static load."""
    wanted = rpm_to_rad_s(np.array([6000.0, 10000.0, 15000.0, 20000.0]))
    starts = [free_whirl_state(RIGID.system, float(w)) for w in wanted]
    speeds = np.unique(np.concatenate([RIGID.speed.speeds(), [w for _, w in starts]]))
    return loaded_afc(RIGID_HORIZONTAL, speeds), starts


@pytest.mark.parametrize("k", range(4))
def test_rigid_horizontal_whip_matches_settled_time_integration(rigid_horizontal, k):
    # the integration starts from the free circular whirl of the unloaded rotor (no unbalance,
    # no gravity: a state the torus knows nothing of) and finds its attractor by itself
    afc, starts = rigid_horizontal
    state, omega = starts[k]
    run = afc.run_up
    i = int(np.argmin(np.abs(run.speeds - omega)))
    assert run.speeds[i] == pytest.approx(omega, rel=1e-12)
    assert run.excited[i]
    reference = settled_long(RIGID_HORIZONTAL, omega, state=state)
    assert reference.regime == "self_excited"
    assert run.rotor_amplitude[i] == pytest.approx(reference.rotor_amplitude, rel=AMPLITUDE_RTOL)
    assert run.eccentricity_ratio[i] == pytest.approx(
        reference.max_eccentricity_ratio, rel=AMPLITUDE_RTOL
    )
    assert abs(run.whirl_ratio[i] - reference.whirl_frequency_ratio) < WHIRL_RATIO_TOL


def test_rigid_horizontal_afc_has_a_state_at_every_speed(rigid_horizontal):
    afc, _ = rigid_horizontal
    for run in (afc.run_up, afc.run_down):
        assert np.all(np.isfinite(run.rotor_amplitude))
    assert any("unloaded twin" in n for n in afc.notes)


def test_period_two_balance_contains_the_synchronous_orbit():
    # the synchronous orbit repeats every revolution, so it is also a period-2 orbit: written on
    # the basis in omega t / 2 (its harmonic k becomes harmonic 2k), it must satisfy the
    # period-2 residual, whose rate, unbalance harmonic and film rate all differ from the
    # period-1 one (a check of the period scaling, to the Newton tolerance of the orbit)
    from rjcalc.hbm.aft import FourierBasis, default_samples
    from rjcalc.hbm.balance import HarmonicBalance, newton, reference_force

    system = LUND.system
    omega = rpm_to_rad_s(6000.0)
    force = reference_force(system, omega)
    one = HarmonicBalance(system, FourierBasis(3, default_samples(3)), force)
    start = np.zeros(one.size)
    start[: one.n_coords] = -0.4 * np.tile([0.0, 1.0], one.n_coords // 2)
    orbit = newton(one, start, omega)
    assert orbit.converged
    two = HarmonicBalance(system, FourierBasis(6, default_samples(6)), force, period=2)
    x1 = orbit.u.reshape(one.basis.size, one.n_coords)
    x2 = np.zeros((two.basis.size, two.n_coords))
    x2[0] = x1[0]
    for k in range(1, 4):
        x2[4 * k - 1 : 4 * k + 1] = x1[2 * k - 1 : 2 * k + 1]  # (a_k, b_k) -> (a_2k, b_2k)
    r2 = two.residual(x2.ravel(), omega)[0]
    r1 = one.residual(orbit.u, omega)[0]
    assert np.max(np.abs(r2)) < 1e-9
    assert np.max(np.abs(r1)) < 1e-9
