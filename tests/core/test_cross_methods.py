"""Cross-method checks: the fast methods against time integration of the full equations.

Acceptance of the core (issue 2): on stable speeds the exact circular AFC of a vertical rotor and
the steady state of :func:`rjcalc.transient.simulate` agree within 0.5 %; where the exact method
says the synchronous orbit is unstable, the integration shows self-excited whirl; the linear
threshold of :mod:`rjcalc.stability` is bracketed by integrations that decay at 0.97x and grow at
1.03x of it. Each method here is an independent implementation of the same equations (algebraic
circular orbits / eigenvalues of a linearisation / implicit time stepping), so agreement is a real
check of each.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from rjcalc.characteristic.circular import vertical_afc
from rjcalc.linear.equilibrium import static_equilibrium
from rjcalc.linear.stability import modes, threshold_speed
from rjcalc.model import Bearing, Rotor, Support, System
from rjcalc.presets import get_preset
from rjcalc.transient.integrate import simulate

MU = 0.02
BEARING = Bearing(diameter=0.04, length=0.02, radial_clearance=6e-5)
#: Issue 2 accepts 0.5 %; measured agreement is 2e-5 at worst (rigid rotor at 300 rad/s, where
#: the start transient decays slowest) and ~1e-6 elsewhere, from the integration tolerance (rtol
#: 1e-6 over 160 revolutions) and the residue of the start transient. 1e-4 is five times the
#: worst measured and still fails on any modelling difference between the two methods.
AMPLITUDE_RTOL = 1e-4

VERTICAL_SYSTEMS = {
    # rigid rotor on rigid supports, external damping
    "rigid": (System(Rotor(mass=5.0, unbalance=2e-5, damping=50.0), BEARING, MU), [300.0, 500.0]),
    # flexible rotor, massive journals, damped elastic supports (unstable at 600 rad/s)
    "flexible-elastic": (
        System(
            Rotor(mass=10.0, unbalance=20e-6, damping=50.0, shaft_stiffness=2e6, journal_mass=0.5),
            BEARING,
            MU,
            Support(mass=5.0, stiffness=5e6, damping=2e3),
        ),
        [250.0, 300.0],
    ),
}


def synchronous_point(afc, omega: float):
    """(branch, index) of the stable synchronous solution at speed ``omega`` (unique here)."""
    hits = [
        (b, i)
        for b in afc.branches
        if b.kind == "synchronous"
        for i in np.flatnonzero(np.isclose(b.speeds, omega, rtol=1e-12))
        if b.stable[i]
    ]
    assert len(hits) == 1, f"expected one stable synchronous orbit at {omega} rad/s"
    return hits[0]


@pytest.mark.parametrize("name", VERTICAL_SYSTEMS)
def test_exact_vertical_afc_matches_time_integration_on_stable_speeds(name):
    system, speeds = VERTICAL_SYSTEMS[name]
    afc = vertical_afc(system, np.array(speeds))
    for omega in speeds:
        branch, i = synchronous_point(afc, omega)
        run = simulate(system, omega, revolutions=160, steady_revolutions=20)
        assert run.regime == "synchronous"
        np.testing.assert_allclose(
            run.rotor_amplitude, branch.rotor_amplitude[i], rtol=AMPLITUDE_RTOL
        )
        np.testing.assert_allclose(
            run.journal_amplitude, branch.journal_amplitude[i], rtol=AMPLITUDE_RTOL
        )
        np.testing.assert_allclose(
            run.support_amplitude, branch.support_amplitude[i], rtol=AMPLITUDE_RTOL, atol=1e-12
        )
        np.testing.assert_allclose(
            run.max_eccentricity_ratio, branch.eccentricity_ratio[i], rtol=AMPLITUDE_RTOL
        )


def test_transient_whirls_where_the_exact_method_says_unstable():
    system, _ = VERTICAL_SYSTEMS["flexible-elastic"]
    omega = 600.0
    afc = vertical_afc(system, np.array([550.0, omega]))
    sync = [b for b in afc.branches if b.kind == "synchronous"]
    at = [b.stable[np.flatnonzero(np.isclose(b.speeds, omega))] for b in sync]
    assert not np.any(np.concatenate(at)), "the exact method must call 600 rad/s unstable"
    assert afc.run_up.regime[-1] == "self_excited"
    run = simulate(system, omega, revolutions=200, steady_revolutions=40)
    assert run.regime in ("self_excited", "near_contact")
    if run.regime == "self_excited":
        # sub-synchronous whirl (oil whirl below 0.5x)
        assert 0.0 < run.whirl_frequency_ratio < 0.55


def deviation_growth(system: System, omega: float, revolutions: int) -> float:
    """Ratio of the disk's deviation from equilibrium, last 5 revolutions over the first 5,
    for free motion (no unbalance) started 1e-3 C off the static equilibrium."""
    c = system.bearing.radial_clearance
    q0 = static_equilibrium(system, omega)
    start = np.concatenate([q0 + np.tile([1e-3 * c, 0.0], q0.size // 2), np.zeros(q0.size)])
    run = simulate(
        system,
        omega,
        revolutions=revolutions,
        steady_revolutions=5,
        initial_state=start,
        rtol=1e-8,
        atol=1e-11,
    )
    assert run.status == 0
    dev = np.hypot(*(run.rotor_xy - q0[:2, None]))
    per_rev = dev.size // revolutions
    return dev[-5 * per_rev :].max() / dev[: 5 * per_rev].max()


THRESHOLD_SYSTEMS = ["lund-rigid-rotor", "jeffcott-oil-whip"]


@pytest.mark.parametrize("name", THRESHOLD_SYSTEMS)
def test_linear_threshold_is_bracketed_by_transients(name):
    preset = get_preset(name)
    system = replace(preset.system, rotor=replace(preset.system.rotor, unbalance=0.0))
    speeds = preset.speed.speeds()
    onset = threshold_speed(system, float(speeds[0]), float(speeds[-1]))
    assert onset is not None and not onset.at_range_start
    for factor, grows in ((0.97, False), (1.03, True)):
        omega = factor * onset.speed
        rate = modes(system, omega).growth_rate
        # run long enough for the linear envelope to change by e^{+-1.5} at least
        revolutions = int(min(600, max(40, 1.5 / abs(rate) / (2 * math.pi / omega))))
        ratio = deviation_growth(system, omega, revolutions)
        assert (ratio > 1.0) if grows else (ratio < 1.0), (factor, rate, revolutions, ratio)
