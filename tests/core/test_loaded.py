"""Complete AFC of a loaded rotor: harmonic balance of the synchronous orbit and of the whip.

References: the linear threshold of :mod:`rjcalc.stability` (eigenvalues of the linearisation,
an independent method) for the onset, and the classic oil-whip picture (Newkirk & Taylor 1925;
Muszynska 2005): above about twice the first natural frequency a flexible rotor whips with its
whirl locked onto that natural frequency, whatever the speed.
"""

import math

import numpy as np
import pytest

from rjcalc.branches import AfcBranch
from rjcalc.characteristic.loaded import _on_branch, loaded_afc
from rjcalc.hbm.balance import HbmBranch
from rjcalc.linear.stability import threshold_speed
from rjcalc.model import rpm_to_rad_s
from rjcalc.presets import get_preset
from rjcalc.transient.integrate import simulate


@pytest.fixture(scope="module")
def whip():
    system = get_preset("jeffcott-oil-whip").system
    speeds = rpm_to_rad_s(np.linspace(2000.0, 11000.0, 13))
    return (
        system,
        speeds,
        loaded_afc(system, speeds),
    )


def test_onset_is_the_linear_threshold(whip):
    # With the preset's small unbalance the Neimark–Sacker point sits within 2e-4 of the linear
    # threshold (measured); issue 3 asks for 0.5 %, 1e-3 keeps a factor 5 over the measured.
    system, speeds, afc = whip
    linear = threshold_speed(system, float(speeds[0]), float(speeds[-1]))
    assert afc.onset == pytest.approx(linear.speed, rel=1e-3)
    assert afc.zones and afc.zones[0].start <= afc.onset * (1 + 1e-12)


def test_whip_locks_onto_the_first_natural_frequency(whip):
    system, speeds, afc = whip
    omega_n = math.sqrt(system.rotor.shaft_stiffness / system.rotor.mass)  # rigid bearings
    up = afc.run_up
    deep = up.excited & (up.speeds > 2.2 * omega_n)
    assert deep.sum() >= 2
    # whirl frequency = ratio x spin stays at omega_n (the film's flexibility lowers it by ~1 %,
    # measured 0.6 %): 3 % band, while the spin changes by tens of percent
    np.testing.assert_allclose(up.whirl_ratio[deep] * up.speeds[deep], omega_n, rtol=3e-2)
    assert np.all(up.whirl_ratio[deep] < 0.45)


def test_below_onset_the_response_is_the_stable_hbm_orbit(whip):
    system, _, afc = whip
    up = afc.run_up
    below = up.speeds < afc.onset
    assert below.any() and set(up.regime[below]) == {"synchronous"}
    # second method: the steady state of a time integration at a grid speed well below the
    # onset (near it the free motion decays too slowly to settle in a short run; the run-up
    # value there is interpolated along the HBM branch); issue 3 asks for 0.5 %
    k = int(np.argmin(np.where(below, np.abs(up.speeds - 0.8 * afc.onset), np.inf)))
    run = simulate(system, float(up.speeds[k]), revolutions=150, steady_revolutions=20)
    assert run.regime == "synchronous"
    np.testing.assert_allclose(up.rotor_amplitude[k], run.rotor_amplitude, rtol=5e-3)
    assert any(b.kind == "whirl" for b in afc.branches)
    for resp in (afc.run_up, afc.run_down):
        assert np.all(np.diff(resp.speeds) >= 0)
        assert set(resp.regime) <= {"synchronous", "self_excited", "near_contact"}


def test_branch_ends_cover_the_grid_ends_up_to_rounding():
    # A branch that starts a rounding error above the first requested speed (rpm -> rad/s ->
    # rpm) still gives that speed its stable synchronous value, not "no orbit" (which would
    # fake an unstable point and an onset at the start of the range).
    speeds = np.array([100.0, 200.0, 300.0])
    branch = AfcBranch(
        "synchronous",
        speeds * (1 + 1e-15),
        np.array([1.0, 2.0, 3.0]),
        np.zeros(3),
        np.zeros(3),
        np.zeros(3),
        np.ones(3),
        np.ones(3, bool),
        -np.ones(3),
    )
    branch = HbmBranch(**branch.__dict__, coefficients=np.zeros(3))
    values = _on_branch(branch, speeds, last=False)
    assert np.all(values["stable"])
    np.testing.assert_allclose(values["rotor_amplitude"], [1.0, 2.0, 3.0], rtol=1e-12)
