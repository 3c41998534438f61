"""The system model: validation, structure matrices and structural natural frequencies.

References are hand formulas for one- and two-mass systems written out in each test.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from rjcalc.errors import InputError
from rjcalc.model import (
    STANDARD_GRAVITY,
    Bearing,
    Rotor,
    Support,
    System,
    check_speeds,
    rad_s_to_rpm,
    rpm_to_rad_s,
    shaft_stiffness_from_geometry,
    speed_text,
)

BEARING = Bearing(diameter=0.02, length=0.02, radial_clearance=6e-5)


def test_shaft_stiffness_formula():
    # 48 E I / l^3, I = pi d^4/64: steel 20 mm x 650 mm -> 48*2.1e11*7.853982e-9/0.274625
    ks = shaft_stiffness_from_geometry(0.02, 0.65, 2.1e11)
    assert ks == pytest.approx(48 * 2.1e11 * math.pi * 0.02**4 / 64 / 0.65**3, rel=1e-14)
    assert ks == pytest.approx(2.8827e5, rel=1e-4)


def test_rpm_round_trip():
    assert rpm_to_rad_s(60.0) == pytest.approx(2 * math.pi)
    assert rad_s_to_rpm(rpm_to_rad_s(12345.0)) == pytest.approx(12345.0)


@pytest.mark.parametrize(
    ("factory", "field"),
    [
        (lambda: Rotor(mass=-1.0), "rotor.mass"),
        (lambda: Rotor(mass=1.0, unbalance=math.nan), "rotor.unbalance"),
        (lambda: Rotor(mass=1.0, shaft_stiffness=0.0), "rotor.shaft.stiffness"),
        (lambda: Bearing(0.02, 0.02, 0.011), "bearing.radial_clearance"),
        (lambda: Bearing(0.02, 0.02, 6e-5, count=0), "bearing.count"),
        (lambda: Bearing(0.02, 0.02, 6e-5, film_model="magic"), "bearing.film_model"),
        (lambda: Support(mass=1.0, stiffness=-5.0), "support.stiffness"),
        (lambda: System(Rotor(1.0), BEARING, viscosity=0.0), "oil.viscosity"),
        (lambda: System(Rotor(1.0), BEARING, 0.02, orientation="diagonal"), "orientation"),
    ],
)
def test_invalid_input_names_the_field(factory, field):
    with pytest.raises(InputError) as info:
        factory()
    assert info.value.field == field


def test_layouts():
    rigid = System(Rotor(5.0), BEARING, 0.02)
    assert (rigid.layout.n_coords, rigid.layout.journal, rigid.layout.support) == (1, 0, None)
    flex_elastic = System(
        Rotor(5.0, shaft_stiffness=1e5, journal_mass=0.05),
        BEARING,
        0.02,
        support=Support(0.075, 1.45e4, 21.0),
    )
    lay = flex_elastic.layout
    assert (lay.n_coords, lay.disk, lay.journal, lay.support) == (3, 0, 1, 2)


def test_structure_matrices_flexible_shaft_elastic_supports():
    m, mj, ks, k2 = 5.0, 0.05, 1e5, 6.59
    m0, c, k1, n = 0.075, 1.45e4, 21.0, 2
    s = System(
        Rotor(m, damping=k2, shaft_stiffness=ks, journal_mass=mj),
        BEARING,
        0.02,
        support=Support(m0, c, k1),
    )
    mass, damping, stiffness = s.structure
    assert_allclose(mass, np.diag([m, n * mj, n * m0]))
    assert_allclose(damping, np.diag([k2, 0.0, n * k1]))
    assert_allclose(stiffness, [[ks, -ks, 0], [-ks, ks, 0], [0, 0, n * c]])
    big_m, _, big_k = s.real_structure
    assert big_m.shape == (6, 6) and big_k[0, 2] == -ks and big_k[1, 3] == -ks


def test_rigid_bearing_frequencies_hand_formulas():
    m, mj, ks, m0, c, n = 5.0, 0.05, 1e5, 0.075, 1.45e4, 2
    # rigid shaft on elastic supports: one mode sqrt(n c / (m + n mj + n m0))
    s1 = System(Rotor(m, journal_mass=mj), BEARING, 0.02, support=Support(m0, c))
    assert_allclose(
        s1.natural_frequencies_rigid_bearings(), [math.sqrt(n * c / (m + n * mj + n * m0))]
    )
    # flexible shaft on rigid supports: sqrt(ks/m)
    s2 = System(Rotor(m, shaft_stiffness=ks, journal_mass=mj), BEARING, 0.02)
    assert_allclose(s2.natural_frequencies_rigid_bearings(), [math.sqrt(ks / m)])
    # flexible shaft on elastic supports: two-mass chain m --ks-- M2 --n c-- ground
    s3 = System(
        Rotor(m, shaft_stiffness=ks, journal_mass=mj), BEARING, 0.02, support=Support(m0, c)
    )
    m2, k2 = n * (mj + m0), n * c
    # det([[ks - w2 m, -ks], [-ks, ks + k2 - w2 m2]]) = 0
    a, b, cc = m * m2, -(ks * m2 + (ks + k2) * m), ks * k2
    roots = np.sort((-b + np.array([-1, 1]) * math.sqrt(b * b - 4 * a * cc)) / (2 * a))
    assert_allclose(s3.natural_frequencies_rigid_bearings(), np.sqrt(roots), rtol=1e-12)
    # rigid shaft on rigid supports: nothing elastic is left
    assert System(Rotor(m), BEARING, 0.02).natural_frequencies_rigid_bearings().size == 0


def test_loads_and_forces():
    s = System(
        Rotor(5.0, unbalance=1e-5, journal_mass=0.05),
        BEARING,
        0.02,
        support=Support(0.075, 1.45e4),
        orientation="horizontal",
    )
    assert s.static_load_per_bearing == pytest.approx(5.1 * STANDARD_GRAVITY / 2)
    g = s.gravity_force()
    assert_allclose(g, [0, -5.1 * STANDARD_GRAVITY, 0, -0.15 * STANDARD_GRAVITY])
    f = s.unbalance_force(100.0, np.array([0.0, math.pi / 200]))
    assert_allclose(f[:2], [[5e-5 * 1e4, 0.0], [0.0, 5e-5 * 1e4]], atol=1e-12)
    assert_allclose(f[2:], 0.0)
    film = np.array([1.0, 2.0])
    assert_allclose(s.film_to_coordinates(film), [2.0, 4.0, -2.0, -4.0])
    q = np.array([3.0, 4.0, 1.0, 1.5])
    assert_allclose(s.relative(q), [2.0, 2.5])
    assert System(Rotor(5.0), BEARING, 0.02).static_load_per_bearing == 0.0


@pytest.mark.parametrize(
    ("speeds", "minimum"),
    [([], 1), ([100.0], 2), ([100.0, 100.0], 1), ([-1.0, 5.0], 1), ([1.0, math.inf], 1),
     ([[1.0, 2.0]], 1)],
)  # fmt: skip
def test_check_speeds_rejects_bad_ranges(speeds, minimum):
    with pytest.raises(InputError) as info:
        check_speeds(speeds, minimum)
    assert info.value.field == "speeds"


def test_check_speeds_accepts_a_scalar_and_an_increasing_range():
    assert_allclose(check_speeds(5.0), [5.0])
    assert_allclose(check_speeds([1.0, 2.0, 3.0], minimum=2), [1.0, 2.0, 3.0])


def test_speed_text_gives_both_units() -> None:
    # 5000 rpm = 5000 * 2 pi / 60 rad/s = 523.599 rad/s (6 significant digits)
    assert speed_text(5000 * 2 * np.pi / 60) == "523.599 rad/s (5000 rpm)"
