"""Tests of rjcalc.presets: every preset builds, and its documented numbers follow hand formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from rjcalc import oils, presets
from rjcalc.characteristic import paper
from rjcalc.errors import InputError
from rjcalc.model import STANDARD_GRAVITY, System, rad_s_to_rpm


def _two_dof_frequencies(m1, m2, k_shaft, k_support):
    """Undamped frequencies [rad/s] of disk m1 on k_shaft to mass m2 on k_support (ground)."""
    # det([[k - w2 m1, -k], [-k, k + ks - w2 m2]]) = 0, a quadratic in w2
    a = m1 * m2
    b = -(m1 * (k_shaft + k_support) + m2 * k_shaft)
    c = k_shaft * k_support
    disc = math.sqrt(b * b - 4 * a * c)
    return np.sqrt([(-b - disc) / (2 * a), (-b + disc) / (2 * a)])


@pytest.mark.parametrize("name", presets.preset_names())
def test_every_preset_builds_and_is_consistent(name):
    preset = presets.get_preset(name)
    assert preset.name == name and isinstance(preset.system, System)
    assert preset.title and preset.description and preset.source and preset.assumptions
    speed = preset.speed
    assert 0 < speed.start_rpm < speed.stop_rpm and speed.points >= 2
    assert_allclose(rad_s_to_rpm(speed.speeds()[[0, -1]]), [speed.start_rpm, speed.stop_rpm])
    if preset.oil_grade is not None:
        # the viscosity is the named oil's at the named temperature
        mu = oils.dynamic_viscosity(preset.oil_grade, preset.oil_temperature_c)
        assert preset.system.viscosity == mu


def test_unknown_preset():
    with pytest.raises(InputError) as err:
        presets.get_preset("paper")
    assert err.value.field == "preset"


def test_paper_as_printed_values_and_support_modes():
    system = presets.get_preset("paper-as-printed").system
    n = system.n_bearings
    support = system.support
    # lumped printed values recovered from the per-support ones
    assert_allclose(
        [n * support.mass, n * support.stiffness, n * support.damping], [0.15, 29.0, 42.0]
    )
    assert system.rotor.rigid_shaft and system.bearing.film_model == "long_full"
    assert system.bearing.radial_clearance == 0.06e-3 and system.viscosity == 22.39e-3
    # docs/physics.md §5, item 8: the printed c puts the support modes at ~20-130 rpm.
    # rotor + supports on c (journal locked): sqrt(29/5.15); supports alone: sqrt(29/0.15)
    locked = rad_s_to_rpm(system.natural_frequencies_rigid_bearings())
    assert_allclose(locked, [rad_s_to_rpm(math.sqrt(29.0 / 5.15))], rtol=1e-12)
    assert_allclose(locked, [22.660], rtol=1e-4)  # hand value to 5 digits
    alone = rad_s_to_rpm(math.sqrt(n * support.stiffness / (n * support.mass)))
    assert_allclose(alone, 132.77, rtol=1e-4)
    assert 20 < locked[0] < alone < 135


def test_paper_interpreted_shaft_and_modes():
    system = presets.get_preset("paper-interpreted").system
    # ks = 48 E I / l^3 with I = pi d^4 / 64: 48 * 2.1e11 * pi * 0.02^4 / 64 / 0.65^3
    ks_hand = 48 * 2.1e11 * math.pi * 0.02**4 / 64 / 0.65**3
    assert_allclose(system.rotor.shaft_stiffness, ks_hand, rtol=1e-14)
    assert_allclose(ks_hand, 2.8828e5, rtol=1e-4)
    n = system.n_bearings
    assert_allclose(n * system.support.stiffness, 29e3)
    assert_allclose(n * system.rotor.journal_mass, 0.1)
    assert system.bearing.film_model == "short_half" and system.rotor.unbalance == 10e-6
    expected = _two_dof_frequencies(
        5.0, n * (system.support.mass + system.rotor.journal_mass), ks_hand, 29e3
    )
    assert_allclose(system.natural_frequencies_rigid_bearings(), expected, rtol=1e-10)
    # the description's numbers ("about 679 and 10980 rpm"), to their printed digits
    assert_allclose(rad_s_to_rpm(expected), [679, 10980], rtol=5e-4)
    rigid = presets.get_preset("paper-interpreted-rigid")
    wn = math.sqrt(ks_hand / 5.0)
    assert_allclose(rigid.system.natural_frequencies_rigid_bearings(), [wn], rtol=1e-12)
    assert_allclose(rad_s_to_rpm(wn), 2293, rtol=5e-4)


def test_jeffcott_first_critical_is_a_few_thousand_rpm():
    system = presets.get_preset("jeffcott-oil-whip").system
    d, span, e = presets.JEFFCOTT_SHAFT
    ks = 48 * e * math.pi * d**4 / 64 / span**3
    wn = math.sqrt(ks / system.rotor.mass)  # journals on rigid bearings: disk on ks
    assert_allclose(system.natural_frequencies_rigid_bearings(), [wn], rtol=1e-12)
    assert_allclose(rad_s_to_rpm(wn), 2857, rtol=5e-4)  # "about 2857 rpm" in the description
    # whip expected near 2 w_n: inside the preset's speed range
    assert presets.get_preset("jeffcott-oil-whip").speed.stop_rpm > 2 * rad_s_to_rpm(wn)


def test_flexible_supports_modes():
    system = presets.get_preset("jeffcott-flexible-damped-supports").system
    n = system.n_bearings
    expected = _two_dof_frequencies(
        system.rotor.mass,
        n * (system.support.mass + system.rotor.journal_mass),
        system.rotor.shaft_stiffness,
        n * system.support.stiffness,
    )
    assert_allclose(system.natural_frequencies_rigid_bearings(), expected, rtol=1e-10)
    assert_allclose(rad_s_to_rpm(expected), [1813, 4537], rtol=5e-4)  # as described


def test_lund_case_is_below_the_stability_eccentricity():
    # short half film load capacity (docs/physics.md):
    # W = (mu w R L^3/(4 C^2)) eps sqrt(pi^2 (1 - eps^2) + 16 eps^2)/(1 - eps^2)^2
    preset = presets.get_preset("lund-rigid-rotor")
    system, b = preset.system, preset.system.bearing
    load = system.rotor.mass * STANDARD_GRAVITY / b.count
    assert_allclose(system.static_load_per_bearing, load, rtol=1e-15)
    w = preset.speed.speeds()[preset.speed.points // 2]

    def excess(eps):
        scale = system.viscosity * w * b.radius * b.length**3 / (4 * b.radial_clearance**2)
        root = math.sqrt(math.pi**2 * (1 - eps**2) + 16 * eps**2)
        return scale * eps * root / (1 - eps**2) ** 2 - load

    eps = brentq(excess, 1e-9, 0.999)
    # docs/physics.md: a threshold exists only below eps ~ 0.756
    assert eps < 0.756


@pytest.mark.parametrize("name", ["paper-as-printed", "paper-interpreted"])
def test_paper_presets_run_the_paper_method(name):
    preset = presets.get_preset(name)
    result = paper.paper_afc(preset.system, preset.speed.speeds())
    assert result.status == 0 and result.method == "paper"


def test_textbook_presets_behave_as_described():
    # The descriptions' claims, checked with the linear stability module (rjcalc.linear.stability):
    # the Lund case has a threshold with whirl ratio near 1/2 (Lund 1987); the Jeffcott rotor
    # goes unstable near twice its first critical (Newkirk & Taylor: 'about twice'; the damped
    # film lowers it somewhat); flexible damped supports raise the threshold (Lund 1965).
    from rjcalc.linear import stability  # local: the only cross-module check of this file

    def threshold(name):
        preset = presets.get_preset(name)
        return stability.stability_map(preset.system, preset.speed.speeds())

    lund = threshold("lund-rigid-rotor")
    assert lund.threshold is not None and 0.45 < lund.whirl_ratio < 0.55
    whip = threshold("jeffcott-oil-whip")
    wn = presets.get_preset("jeffcott-oil-whip").system.natural_frequencies_rigid_bearings()[0]
    assert whip.threshold is not None and 1.5 < whip.threshold / wn < 2.5
    supported = threshold("jeffcott-flexible-damped-supports")
    assert supported.threshold is None or supported.threshold > 1.5 * whip.threshold
