"""Bearing equilibrium, coefficients and friction against published values and closed forms.

References (docs/physics.md §3): the short half-film (Ocvirk, half-Sommerfeld) bearing's attitude
angle,
modified Sommerfeld number and load; the dimensionless coefficients printed by Friswell, Penny,
Garvey & Lees, *Dynamics of Rotating Machines* (2010), §5.5 and their closed forms (same section;
also Childs 1993, ch. 3); Sommerfeld's long full-film load and friction; Petroff's law.
Axes: x horizontal, y up, load along -y, spin from +x to +y.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import quad

from rjcalc.errors import ContactError, InputError
from rjcalc.film.forces import film_force
from rjcalc.film.linearisation import film_coefficients
from rjcalc.linear.equilibrium import bearing_point, static_equilibrium, static_film
from rjcalc.model import STANDARD_GRAVITY, Bearing, Rotor, Support, System

MU = 0.02239  # Pa s
R, L, C = 0.01, 0.02, 6e-5
OMEGA = 300.0  # rad/s


def bearing(model: str = "short_half") -> Bearing:
    return Bearing(diameter=2 * R, length=L, radial_clearance=C, film_model=model)


def short_half_load(eps: float, omega: float = OMEGA) -> float:
    """docs/physics.md: W = (mu omega R L^3/(4 C^2)) eps sqrt(pi^2 (1-eps^2) + 16
    eps^2)/(1-eps^2)^2."""
    q = 1 - eps**2
    return MU * omega * R * L**3 / (4 * C**2) * eps * math.sqrt(math.pi**2 * q + 16 * eps**2) / q**2


def short_half_coefficients(eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form dimensionless coefficients of the short half-film bearing.

    Friswell et al. (2010), §5.5 (the short-bearing a_ij, b_ij; Childs 1993, §3), with
    h0 = 1/(pi^2 (1-eps^2) + 16 eps^2)^(3/2); x horizontal, y up; K = (W/C) k, D = (W/(C w)) c.
    """
    pi2, q = math.pi**2, 1 - eps**2
    h0 = 1 / (pi2 * q + 16 * eps**2) ** 1.5
    sq = math.sqrt(q)
    k = h0 * np.array(
        [
            [
                4 * (pi2 * (2 - eps**2) + 16 * eps**2),
                math.pi * (pi2 * q**2 - 16 * eps**4) / (eps * sq),
            ],
            [
                -math.pi * (pi2 * q * (1 + 2 * eps**2) + 32 * eps**2 * (1 + eps**2)) / (eps * sq),
                4 * (pi2 * (1 + 2 * eps**2) + 32 * eps**2 * (1 + eps**2) / q),
            ],
        ]
    )
    c_xy = -8 * (pi2 * (1 + 2 * eps**2) - 16 * eps**2)
    c = h0 * np.array(
        [
            [2 * math.pi * sq * (pi2 * (1 + 2 * eps**2) - 16 * eps**2) / eps, c_xy],
            [c_xy, 2 * math.pi * (pi2 * q**2 + 48 * eps**2) / (eps * sq)],
        ]
    )
    return k, c


def test_short_half_published_point():
    # docs/physics.md / Friswell §5.5 at eps = 0.5: attitude 53.68 deg, S (L/D)^2 = 0.10605 (printed
    # digits: atol half a unit of the last digit).
    load = short_half_load(0.5)
    point = bearing_point(bearing(), MU, OMEGA, load)
    assert point.eccentricity_ratio == pytest.approx(0.5, abs=1e-13)  # exact root of exact W
    assert math.degrees(point.attitude_angle) == pytest.approx(53.68, abs=0.005)
    assert point.sommerfeld_number * (L / (2 * R)) ** 2 == pytest.approx(0.10605, abs=5e-6)
    k = point.stiffness / (load / C)
    c = point.damping / (load / (C * OMEGA))
    assert_allclose(k, [[2.2099, 0.8577], [-3.9766, 2.9233]], atol=5e-5)
    assert_allclose(c, [[3.0539, -2.2450], [-2.2450, 6.6148]], atol=5e-5)


@pytest.mark.parametrize("eps", [0.05, 0.2, 0.5, 0.7, 0.85, 0.95])
def test_short_half_closed_forms(eps):
    # Closed forms are exact, and so is the analytic linearisation up to rounding (observed
    # <= 1.2e-14 of the largest entry; the former central differences erred by up to 1.7e-9):
    # rtol 1e-12. Attitude:
    # tan psi = pi sqrt(1-eps^2)/(4 eps);
    # S (L/D)^2 = (1-eps^2)^2/(pi eps sqrt(pi^2 (1-eps^2) + 16 eps^2)).
    load = short_half_load(eps)
    point = bearing_point(bearing(), MU, OMEGA, load)
    q = 1 - eps**2
    assert point.eccentricity_ratio == pytest.approx(eps, rel=1e-12)
    assert math.tan(point.attitude_angle) == pytest.approx(
        math.pi * math.sqrt(q) / (4 * eps), rel=1e-10
    )
    modified_s = q**2 / (math.pi * eps * math.sqrt(math.pi**2 * q + 16 * eps**2))
    assert point.sommerfeld_number * (L / (2 * R)) ** 2 == pytest.approx(modified_s, rel=1e-10)
    k, c = short_half_coefficients(eps)
    scale = np.abs(k).max()
    assert_allclose(point.stiffness / (load / C), k, rtol=1e-12, atol=1e-12 * scale)
    scale = np.abs(c).max()
    assert_allclose(point.damping / (load / (C * OMEGA)), c, rtol=1e-12, atol=1e-12 * scale)


@pytest.mark.parametrize("eps", [0.1, 0.4, 0.8, 0.95])
def test_long_full_sommerfeld(eps):
    # Sommerfeld: attitude 90 deg, S = (2+eps^2) sqrt(1-eps^2)/(12 pi^2 eps); exact forms.
    q = 1 - eps**2
    load = 12 * math.pi * MU * L * R**3 / C**2 * eps * OMEGA / ((2 + eps**2) * math.sqrt(q))
    point = bearing_point(bearing("long_full"), MU, OMEGA, load)
    assert point.eccentricity_ratio == pytest.approx(eps, rel=1e-12)
    assert point.attitude_angle == pytest.approx(math.pi / 2, abs=1e-12)
    s = (2 + eps**2) * math.sqrt(q) / (12 * math.pi**2 * eps)
    assert point.sommerfeld_number == pytest.approx(s, rel=1e-10)
    # Sommerfeld's friction torque on the journal (Cameron, Basic Lubrication Theory, ch. 6;
    # Hamrock et al. 2004, §10): T = 4 pi mu w R^3 L (1+2 eps^2)/(C (2+eps^2) sqrt(1-eps^2)).
    torque = (
        4 * math.pi * MU * OMEGA * R**3 * L * (1 + 2 * eps**2) / (C * (2 + eps**2) * math.sqrt(q))
    )
    assert point.friction_torque == pytest.approx(torque, rel=1e-12)
    assert point.power_loss == pytest.approx(torque * OMEGA, rel=1e-12)


def test_short_full_ocvirk_load():
    # docs/physics.md table: full film F_r = 0, F_t = (pi mu R L^3/(2 C^2)) eps w/(1-eps^2)^(3/2).
    eps = 0.6
    load = math.pi * MU * R * L**3 / (2 * C**2) * eps * OMEGA / (1 - eps**2) ** 1.5
    point = bearing_point(bearing("short_full"), MU, OMEGA, load)
    assert point.eccentricity_ratio == pytest.approx(eps, rel=1e-12)
    assert point.attitude_angle == pytest.approx(math.pi / 2, abs=1e-12)


@pytest.mark.parametrize("model", ["short_half", "short_full", "long_half", "long_full"])
def test_film_force_balances_load(model):
    # Independent of the root finder: the nonlinear force at the reported position is (0, W).
    load = 40.0
    point = bearing_point(bearing(model), MU, OMEGA, load)
    fx, fy = film_force(bearing(model), MU, *point.journal_position, 0.0, 0.0, OMEGA)
    assert_allclose([fx, fy], [0.0, load], atol=1e-11 * load)
    x, y = point.journal_position
    eps = point.eccentricity_ratio
    assert math.hypot(x, y) == pytest.approx(eps * C, rel=1e-12)
    assert point.min_film_thickness == pytest.approx(C * (1 - eps), rel=1e-12)
    # below the centre, displaced in the sense of rotation (+x for spin from +x to +y)
    assert y < 0.0 and x >= -1e-15 * C
    # the vectorised coefficients equal film.film_coefficients' scalar ones (same scheme)
    k_ref, d_ref = film_coefficients(bearing(model), MU, x, y, 0.0, 0.0, OMEGA)
    assert_allclose(point.stiffness, k_ref, rtol=1e-9, atol=1e-9 * np.abs(k_ref).max())
    assert_allclose(point.damping, d_ref, rtol=1e-9, atol=1e-9 * np.abs(d_ref).max())


def test_unloaded_centred_journal():
    # At the centre the short half film is F = -d z' + i (d w/2) z, d = pi mu R L^3/(2 C^3)
    # (docs/physics.md formulas at eps -> 0: F_t = (pi/4)(mu R L^3/C^2) eps w, squeeze over half the
    # circumference): K = [[0, d w/2], [-d w/2, 0]], D = d I. Petroff: T = 2 pi mu w R^3 L / C.
    point = bearing_point(bearing(), MU, OMEGA, 0.0)
    d = math.pi * MU * R * L**3 / (2 * C**3)
    assert point.eccentricity_ratio == 0.0
    assert point.sommerfeld_number is None
    assert_allclose(point.journal_position, [0.0, 0.0], atol=0.0)
    k_ref = np.array([[0.0, d * OMEGA / 2], [-d * OMEGA / 2, 0.0]])
    # The radial half-film force ~ -eps^2 e_r is x|x|-like at the centre: a plain central
    # difference would leave a direct stiffness of 1.3e-6 of the cross-coupled one; the
    # Richardson-combined differences are exact for it, leaving rounding (~1e-10).
    assert_allclose(point.stiffness, k_ref, atol=1e-9 * d * OMEGA / 2)
    assert_allclose(point.damping, d * np.eye(2), atol=1e-9 * d)
    assert point.attitude_angle == pytest.approx(math.pi / 2, abs=1e-8)  # limit eps -> 0
    petroff = 2 * math.pi * MU * OMEGA * R**3 * L / C
    assert point.friction_torque == pytest.approx(petroff, rel=1e-14)


def test_near_contact_flag_and_contact_error():
    point = bearing_point(bearing(), MU, OMEGA, short_half_load(0.93))
    assert point.near_contact and point.status == 1 and "near contact" in point.message
    assert not bearing_point(bearing(), MU, OMEGA, short_half_load(0.5)).near_contact
    with pytest.raises(ContactError, match="cannot carry"):
        bearing_point(bearing(), MU, OMEGA, short_half_load(0.985))


@pytest.mark.parametrize(("speed", "load", "field"), [(0.0, 1.0, "speed"), (1.0, -1.0, "load")])
def test_bad_input(speed, load, field):
    with pytest.raises(InputError) as info:
        bearing_point(bearing(), MU, speed, load)
    assert info.value.field == field


def test_static_film_vectorised_shape():
    film = static_film(bearing(), MU, np.linspace(0.0, 0.9, 5))
    assert film.stiffness.shape == film.damping.shape == (5, 2, 2)
    assert film.position(C).shape == (2, 5)


def test_static_equilibrium_balances_all_forces():
    # Independent check: K q = gravity + n B^T F(z_j - z_s) at the reported coordinates, with the
    # nonlinear film force evaluated directly (flexible shaft, journal mass, elastic supports).
    system = System(
        Rotor(mass=8.0, shaft_stiffness=3e5, journal_mass=0.4),
        bearing(),
        MU,
        Support(mass=2.0, stiffness=5e5, damping=100.0),
        orientation="horizontal",
    )
    q = static_equilibrium(system, OMEGA)
    rel = system.relative(q)
    film = np.array(film_force(system.bearing, MU, rel[0], rel[1], 0.0, 0.0, OMEGA))
    _, _, stiffness = system.real_structure
    residual = stiffness @ q - system.gravity_force() - system.film_to_coordinates(film)
    weight = system.rotating_mass * STANDARD_GRAVITY
    assert_allclose(residual, 0.0, atol=1e-10 * weight)
    assert q[1] < q[3] < 0.0  # the disk sags below the journal


def test_static_equilibrium_vertical_is_centred():
    system = System(Rotor(mass=8.0), bearing(), MU)
    assert_allclose(static_equilibrium(system, OMEGA), 0.0, atol=0.0)
    with pytest.raises(InputError):
        static_equilibrium(system, -1.0)


def test_short_half_friction_by_quadrature():
    # Journal shear tau = mu w R/h + (h/2)(1/R) dp/dtheta (Couette + pressure flow; Hamrock et
    # al. 2004, §10) integrated directly: Couette over the whole circumference, pressure term
    # over the film (0, pi) with the short-bearing pressure p = A(z) g(theta),
    # ∫A dz = mu eps w L^3/(2 C^2), g = sin/(1 + eps cos)^3 (docs/physics.md). quad is good to
    # ~1e-13 here: rtol 1e-10.
    eps = 0.6
    point = bearing_point(bearing(), MU, OMEGA, short_half_load(eps))
    couette = (
        MU * OMEGA * R**3 * L / C * quad(lambda t: 1 / (1 + eps * math.cos(t)), 0, 2 * math.pi)[0]
    )

    def h_dg(t: float) -> float:  # h(theta) * dg/dtheta
        u = 1 + eps * math.cos(t)
        return C * u * (math.cos(t) / u**3 + 3 * eps * math.sin(t) ** 2 / u**4)

    pressure = 0.5 * R * MU * eps * OMEGA * L**3 / (2 * C**2) * quad(h_dg, 0, math.pi)[0]
    assert point.friction_torque == pytest.approx(couette + pressure, rel=1e-10)
