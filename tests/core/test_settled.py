"""Settled time integration (rjcalc.transient.settle) against exact orbits and long runs.

References, independent of the criterion under test:
* the exact synchronous circular orbit of the vertical rotor (rjcalc.characteristic.circular,
  algebraic: no time integration);
* the same integration continued far past the point where the criterion stopped it.
"""

from __future__ import annotations

import numpy as np
import pytest

from rjcalc.characteristic.circular import vertical_afc
from rjcalc.errors import InputError
from rjcalc.model import rpm_to_rad_s
from rjcalc.presets import get_preset
from rjcalc.transient import Criterion, settle, simulate

PAPER = get_preset("paper-interpreted").system
PAPER_C = PAPER.bearing.radial_clearance


def exact_synchronous_amplitude(omega: float) -> float:
    """Rotor amplitude [m] of the stable synchronous circular orbit at ``omega`` (unique)."""
    afc = vertical_afc(PAPER, np.array([omega, 1.001 * omega]))
    hits = [
        b.rotor_amplitude[0]
        for b in afc.branches
        if b.kind == "synchronous" and np.isclose(b.speeds[0], omega) and b.stable[0]
    ]
    assert len(hits) == 1
    return float(hits[0])


def test_lightly_damped_rotor_settles_on_the_exact_orbit():
    # paper-interpreted at 10000 rpm: a lightly damped synchronous orbit, whose start transient
    # a plain 200-revolution run leaves 40 % off (measured). The section criterion runs until
    # the section's change and the distance still to go (geometric tail of the map's
    # contraction) are below 1e-5 C, so the orbit is the exact one to 1e-5 C plus the
    # integration's own error (rtol 1e-6 of the ~0.15 C orbit): measured 4e-7 C, after 700
    # revolutions.
    omega = float(rpm_to_rad_s(10000.0))
    exact = exact_synchronous_amplitude(omega)
    plain = simulate(PAPER, omega, revolutions=200)
    assert abs(plain.rotor_amplitude - exact) > 1e-2 * PAPER_C  # 200 revolutions: not settled
    run = settle(PAPER, omega)
    assert run.settled and run.kind == "periodic" and run.period_revolutions == 1, run.message
    assert run.revolutions > 200
    assert abs(run.result.rotor_amplitude - exact) <= 1e-5 * PAPER_C + 1e-6 * exact
    assert run.change[-1] <= 1e-5
    assert run.result.regime == "synchronous"


def test_settle_tolerance_sets_how_close_the_orbit_gets():
    # A looser tolerance stops earlier and farther from the exact orbit, but within it.
    omega = float(rpm_to_rad_s(10000.0))
    exact = exact_synchronous_amplitude(omega)
    loose = settle(PAPER, omega, criterion=Criterion(tolerance=1e-3))
    tight = settle(PAPER, omega, criterion=Criterion(tolerance=1e-6))
    assert loose.settled and tight.settled
    assert loose.revolutions < tight.revolutions
    assert abs(loose.result.rotor_amplitude - exact) <= 1e-3 * PAPER_C
    assert abs(tight.result.rotor_amplitude - exact) <= 1e-6 * PAPER_C + 1e-6 * exact


@pytest.mark.slow
def test_growing_whip_runs_until_its_limit_cycle_not_for_a_fixed_count():
    # jeffcott-oil-whip at 8000 rpm from its static equilibrium: the whip grows over thousands
    # of revolutions towards a limit cycle of ~170 C disk amplitude (the shaft bends; the
    # journals stay inside) with the unbalance orbit on it (quasi-periodic). Its early chunks
    # grow by far more than the tolerance, so the run goes on until the growth still to come
    # is within 1e-3 of the amplitude: 3400 revolutions (measured). Continued 1000 revolutions
    # more, the amplitude stays within 1e-3 of the settled one (measured 5e-4 after 6000
    # more). Started again from its end, the same criterion settles within a few chunks (400
    # revolutions measured, four chunks at least): the count follows the motion, not a fixed
    # number.
    system = get_preset("jeffcott-oil-whip").system
    omega = float(rpm_to_rad_s(8000.0))
    run = settle(system, omega)
    assert run.settled and run.kind == "quasi_periodic", run.message
    assert run.result.regime == "self_excited"
    assert run.revolutions >= 1000
    assert run.change[0] > 1e-2  # the first chunks are far from settled
    later = simulate(
        system,
        omega,
        revolutions=1000,
        steady_revolutions=50,
        initial_state=run.result.final_state,
        start_time=run.result.final_time,
    )
    assert abs(later.rotor_amplitude - run.result.rotor_amplitude) <= 1e-3 * later.rotor_amplitude
    assert abs(later.whirl_frequency_ratio - run.result.whirl_frequency_ratio) <= 1e-3
    again = settle(
        system, omega, initial_state=run.result.final_state, start_time=run.result.final_time
    )
    assert again.settled and 4 * 50 <= again.revolutions <= run.revolutions // 4


def test_subharmonic_whirl_settles_as_a_period_two_orbit():
    # lund-rigid-rotor at 12000 rpm whirls locked at exactly half the spin: the section repeats
    # every two revolutions (a fixed point of the two-fold map), not every one.
    system = get_preset("lund-rigid-rotor").system
    run = settle(system, float(rpm_to_rad_s(12000.0)))
    assert run.settled and run.kind == "periodic" and run.period_revolutions == 2, run.message
    assert abs(run.result.whirl_frequency_ratio - 0.5) < 1e-3


def test_a_run_that_cannot_settle_within_the_cap_says_so():
    system = get_preset("jeffcott-oil-whip").system
    run = settle(system, float(rpm_to_rad_s(8000.0)), max_revolutions=100)
    assert not run.settled and run.kind is None
    assert run.revolutions == 100
    assert "not settled after 100 revolutions" in run.message


def test_a_chunk_stopped_near_contact_ends_the_run_unsettled():
    # 0.01 rad/s: the lund rotor's bearings cannot carry its weight; it sinks to eps 0.98.
    system = get_preset("lund-rigid-rotor").system
    run = settle(system, 0.01, initial_state=np.zeros(4))
    assert not run.settled and run.result.regime == "near_contact"
    assert "near contact" in run.message


def test_bad_criteria_are_refused_naming_the_field():
    with pytest.raises(InputError) as info:
        Criterion(kind="fixed_count")
    assert info.value.field == "criterion.kind"
    with pytest.raises(InputError) as info:
        Criterion(tolerance=0.0)
    assert info.value.field == "criterion.tolerance"
    with pytest.raises(InputError) as info:
        settle(PAPER, 300.0, chunk_revolutions=4)
    assert info.value.field == "chunk_revolutions"
