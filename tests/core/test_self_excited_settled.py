"""The exact method's self-excited regimes against time integrations run until settled.

Issue 11's acceptance: amplitudes within 2 % and whirl ratio within 0.005 of a time integration
of the full equations, settled by :func:`rjcalc.transient.settle`'s stated criterion (not by a
number of revolutions). The integrations start from the free circular whirl at that speed (a
motion the exact method knows nothing of with unbalance) or from the default start, so they find
their attractor by themselves. What is compared is what a user sees: ``run_up`` / ``run_down``.

Radii are compared as ``max |z|`` over the settled window: a vertical rotor's orbit is centred on
the bearing centre, and over a finite window of a quasi-periodic motion the sample mean that
``max |z - mean z|`` subtracts is off by the whirl's incomplete periods (a 25-revolution window of
a 0.38 whirl leaves 2-3 % of the radius; started on the harmonic-balance orbit itself, the
integration keeps its eccentricity to 1e-9 and its whirl ratio to 1e-11, while ``max |z - mean
z|`` over 100 revolutions reads 0.28 % high). The tolerances are tighter than the acceptance
where the measured agreement allows: the truncation (doubling ``H`` changes amplitudes by
< 1e-3) and the settle criterion's envelope tolerance (1e-3) bound the difference.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

from rjcalc.characteristic.circular import vertical_afc
from rjcalc.model import rpm_to_rad_s
from rjcalc.presets import get_preset
from rjcalc.transient import settle

sys.path.insert(0, str(Path(__file__).parent))
from test_whirl_orbits import free_whirl_state  # noqa: E402

RIGID = get_preset("paper-interpreted-rigid")
ELASTIC = get_preset("paper-interpreted")
AMPLITUDE_RTOL = 5e-3
WHIRL_RATIO_TOL = 0.005


def shown(afc, omega):
    """(rotor amplitude, support amplitude, whirl ratio, regime) on run-up at ``omega``."""
    i = int(np.argmin(np.abs(afc.run_up.speeds - omega)))
    assert afc.run_up.speeds[i] == pytest.approx(omega, rel=1e-12)
    run = afc.run_up
    return run.rotor_amplitude[i], run.support_amplitude[i], run.whirl_ratio[i], run.regime[i]


def settled_at(system, omega, state):
    """The settled run's last chunk and its radii ``max |z|`` (rotor, support) over the window."""
    run = settle(system, omega, initial_state=state, max_revolutions=30000, chunk_revolutions=200)
    assert run.settled, run.message
    assert run.kind == "quasi_periodic"
    result = run.result
    window = result.steady

    def radius(xy):
        return 0.0 if xy is None else float(np.max(np.hypot(*xy[:, window])))

    return result, radius(result.rotor_xy), radius(result.support_xy)


@pytest.mark.parametrize("rpm", [6000.0, 10000.0, 15000.0, 20000.0])
def test_rigid_whip_orbit_matches_settled_time_integration(rpm):
    system = RIGID.system
    state, omega = free_whirl_state(system, rpm_to_rad_s(rpm))
    afc = vertical_afc(
        system, np.unique([RIGID.speed.speeds()[0], omega, RIGID.speed.speeds()[-1]])
    )
    rotor, _, ratio, regime = shown(afc, omega)
    assert regime == "self_excited"
    run, radius, _ = settled_at(system, omega, state)
    assert radius == pytest.approx(rotor, rel=AMPLITUDE_RTOL)
    assert abs(run.whirl_frequency_ratio - ratio) < WHIRL_RATIO_TOL


@pytest.mark.parametrize("rpm", [1300.0, 18000.0, 20000.0])
def test_elastic_whirl_with_unbalance_matches_settled_time_integration_in_both_zones(rpm):
    system = ELASTIC.system
    omega = rpm_to_rad_s(rpm)
    speeds = np.array([ELASTIC.speed.speeds()[0], omega, ELASTIC.speed.speeds()[-1]])
    afc = vertical_afc(system, np.unique(np.concatenate([ELASTIC.speed.speeds(), speeds])))
    rotor, support, ratio, regime = shown(afc, omega)
    assert regime == "self_excited"
    state, _ = free_whirl_state(system, omega)
    run, radius, support_radius = settled_at(system, omega, state)
    assert radius == pytest.approx(rotor, rel=AMPLITUDE_RTOL)
    assert support_radius == pytest.approx(support, rel=AMPLITUDE_RTOL)
    assert abs(run.whirl_frequency_ratio - ratio) < WHIRL_RATIO_TOL


def test_near_wall_whirl_of_the_rigid_mount_matches_time_integration_at_3500_rpm():
    system = RIGID.system
    omega = rpm_to_rad_s(3500.0)
    afc = vertical_afc(system, np.unique(np.append(RIGID.speed.speeds(), omega)))
    near_wall = [
        b for b in afc.branches if b.kind == "whirl" and b.speeds.min() < omega < b.speeds.max()
    ]
    assert near_wall, "the near-wall whirl is a branch"
    rotor, _, ratio, _ = shown(afc, omega)
    run, radius, _ = settled_at(system, omega, None)  # from the default start: it grows by itself
    assert radius == pytest.approx(rotor, rel=0.02)
    assert abs(run.whirl_frequency_ratio - ratio) < WHIRL_RATIO_TOL
