"""Whirl with unbalance of the vertical rotor (autonomous harmonic balance in the frame turning
with the spin) against independent references.

(a) the residual's Jacobians against central differences;
(b) without unbalance the free circular whirl of the exact method (a closed-form circular
    orbit, :mod:`rjcalc.characteristic.whirl`) solves the turning-frame balance exactly, and its
    Floquet exponents are the eigenvalues of the whirl's own turning frame
    (:func:`rjcalc.linear.rotating.eigenvalues`, a different linearisation);
(c) a family born at a Hopf point of the synchronous orbit ends where the synchronous orbit's
    rotating-frame eigenvalues cross the axis;
(d) a whirl quenched by the unbalance: started on the free whirl, a time integration decays
    to the synchronous orbit, as the exact method says;
(e) the values on the requested speeds (interpolated between continuation points) against the
    exact harmonic balance there.
"""

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from rjcalc import afc
from rjcalc.branches import e_folding_time
from rjcalc.characteristic import whirl_orbits
from rjcalc.characteristic.circular import vertical_afc
from rjcalc.characteristic.circular_orbits import CONTINUATION, Scaled, traced_curve
from rjcalc.characteristic.whirl import whirl_curves
from rjcalc.characteristic.whirl_orbits import free_whirl_start
from rjcalc.hbm.aft import FourierBasis, default_samples
from rjcalc.hbm.balance import newton, reference_force
from rjcalc.hbm.rotating import RotatingBalance
from rjcalc.linear.rotating import eigenvalues
from rjcalc.model import Support, rpm_to_rad_s
from rjcalc.presets import get_preset
from rjcalc.transient import simulate

sys.path.insert(0, str(Path(__file__).parent))
from test_circular import BEARING, MU, jeffcott, rotating_eigenvalues  # noqa: E402

RIGID = get_preset("paper-interpreted-rigid")
ELASTIC = get_preset("paper-interpreted")


def free_whirl(system, speeds):
    """The exact method's free-whirl curves of ``system`` (its unbalance ignored)."""
    sc = Scaled.of(system, float(speeds[-1]))
    curves = whirl_curves(sc, speeds / sc.omega_ref, **CONTINUATION)
    return sc, [traced_curve(c, c.u[:, 0]) for c in curves]


def free_whirl_state(system, omega):
    """``[q, q']`` on the free circular whirl (its unbalance ignored) at the requested speed
    nearest ``omega`` [rad/s] of 100-20 000 rpm, in the fixed frame at t = 0 (``z = Z``,
    ``z' = i lambda Z``), and that speed."""
    speeds = rpm_to_rad_s(np.linspace(100.0, 20000.0, 400))
    sc, curves = free_whirl(system, speeds)
    points = [(c, k) for c in curves for k in range(c.nu.size)]
    c, k = min(points, key=lambda p: abs(p[0].nu[p[1]] * sc.omega_ref - omega))
    eps, whirl = c.eps[k : k + 1], c.u[k : k + 1, 1]
    z = sc.orbit(eps.astype(complex), whirl, sc.film_ratio(eps, whirl, c.nu[k : k + 1]), False)[0]
    z = z * system.bearing.radial_clearance
    rate = 1j * whirl[0] * sc.omega_ref * z
    q = np.column_stack([z.real, z.imag]).ravel()
    v = np.column_stack([rate.real, rate.imag]).ravel()
    return np.concatenate([q, v]), float(c.nu[k] * sc.omega_ref)


def problem_of(system, sc, harmonics=3):
    basis = FourierBasis(harmonics, default_samples(harmonics))
    return RotatingBalance(system, basis, reference_force(system, sc.omega_ref), sc.omega_ref)


def without_unbalance(system):
    return dataclasses.replace(system, rotor=dataclasses.replace(system.rotor, unbalance=0.0))


def rigid_whirl_point(harmonics=3):
    """The free whirl of the rigidly mounted interpreted rotor near 10 000 rpm."""
    speeds = RIGID.speed.speeds()
    sc, curves = free_whirl(RIGID.system, speeds)
    curve = curves[0]
    k = int(np.argmin(np.abs(curve.nu * sc.omega_ref - 1047.0)))
    problem = problem_of(RIGID.system, sc, harmonics)
    omega = float(curve.nu[k] * sc.omega_ref)
    return sc, curve, k, problem, omega, free_whirl_start(sc, problem, curve, k)


def test_residual_jacobians_match_central_differences():
    _, _, _, problem, omega, u0 = rigid_whirl_point()
    u = u0 + 0.01 * np.random.default_rng(1).standard_normal(u0.size)
    _, jac, dr_dw = problem.residual(u, omega)
    h = 1e-7
    numeric = np.column_stack(
        [
            (problem.residual(u + h * e, omega)[0] - problem.residual(u - h * e, omega)[0])
            / (2 * h)
            for e in np.eye(u.size)
        ]
    )
    # unknowns and residual are O(1): central differences err by ~1e-9 (rounding / h), far
    # below this; a wrong term (the turning frame's Coriolis or its film velocity) is O(1)
    assert_allclose(numeric, jac, atol=1e-6 * np.abs(jac).max())
    dw = 1e-7 * omega
    numeric_w = (problem.residual(u, omega + dw)[0] - problem.residual(u, omega - dw)[0]) / (2 * dw)
    assert_allclose(numeric_w, dr_dw, atol=1e-6 * np.abs(dr_dw).max())


@pytest.mark.parametrize("harmonics", [1, 3])
def test_free_whirl_solves_the_turning_frame_balance_exactly(harmonics):
    sc, curve, k, problem, omega, u0 = rigid_whirl_point(harmonics)
    free = dataclasses.replace(problem, system=without_unbalance(RIGID.system))
    residual = free.residual(u0, omega)[0]
    # the circular whirl is a single harmonic: its balance holds to the exact method's own
    # Newton tolerance (1e-12 on O(1) scaled unknowns); 1e-9 of the scaled residual
    assert np.max(np.abs(residual)) < 1e-9
    # its fixed-frame frequency is the whirl's
    assert free.whirl_ratio(u0, omega) == pytest.approx(curve.u[k, 1] / curve.nu[k], rel=1e-12)


def test_free_whirl_floquet_exponents_are_its_turning_frame_eigenvalues():
    sc, curve, k, problem, omega, u0 = rigid_whirl_point(harmonics=3)
    free = dataclasses.replace(problem, system=without_unbalance(RIGID.system))
    exponents = free.floquet_exponents(u0, omega)
    whirl = curve.u[k, 1] * sc.omega_ref
    lam = eigenvalues(RIGID.system, curve.eps[k : k + 1], whirl, omega, neutral=True)[0]
    # the same orbit seen from two frames: Floquet exponents (mod i Omega) = eigenvalues;
    # Hill's truncation is exact for a one-harmonic orbit: agreement to rounding of the
    # eigenproblems, 1e-6 of the largest rate
    tol = 1e-6 * np.abs(lam).max()
    assert np.max(exponents.real) == pytest.approx(np.max(lam.real), abs=tol)
    slow = np.sort(lam.real)[-3:]
    assert_allclose(np.sort(exponents.real)[-3:], slow, atol=tol)


def test_small_unbalance_family_tends_to_the_free_whirl():
    sc, curve, k, problem, omega, u0 = rigid_whirl_point()
    tiny = dataclasses.replace(
        problem,
        system=dataclasses.replace(
            RIGID.system, rotor=dataclasses.replace(RIGID.system.rotor, unbalance=1e-10)
        ),
    )
    result = newton(tiny, u0, omega)
    assert result.converged
    free_radius = problem.measures(u0[None])["rotor"][0]
    # e_u = 1e-10 m against a whirl of millimetres: the orbit moves by O(e_u / whirl)
    assert problem.measures(result.u[None])["rotor"][0] == pytest.approx(free_radius, rel=1e-5)


def test_hopf_born_family_ends_at_the_synchronous_hopf_point():
    speeds = RIGID.speed.speeds()
    afc = vertical_afc(RIGID.system, speeds)
    hopf = [e.speed for e in afc.events if e.kind == "hopf"]
    assert len(hopf) == 1
    near_wall = [b for b in afc.branches if b.kind == "whirl" and b.speeds.min() < hopf[0]]
    assert len(near_wall) == 1
    branch = near_wall[0]
    assert "shrinks onto the synchronous orbit" in branch.message
    # it ends where its whirl has shrunk to 1e-3 C: O(1e-6) of the speed from the Hopf point
    # of a smooth family; the last point on the grid is within one grid step (50 rpm)
    step = speeds[1] - speeds[0]
    on_grid = branch.speeds[branch.grid >= 0]
    assert np.min(np.abs(on_grid - hopf[0])) < step
    # born at half speed (the whirl ratio of the Hopf eigenvalue, 0.499 in the report)
    closest = np.argmin(np.abs(branch.speeds - hopf[0]))
    assert branch.whirl_ratio[closest] == pytest.approx(0.5, abs=0.01)
    # subcritical: it folds back below the Hopf point, unstable there, stable above the fold
    folds = [e.speed for e in afc.events if e.kind == "fold"]
    assert any(f < hopf[0] for f in folds)
    assert not branch.stable[branch.speeds < min(folds)].any()


def test_unbalance_quenches_the_free_whirl_as_time_integration_shows():
    # elastic damped supports: the free whirl exists from 894 rad/s, but with 10 um of
    # unbalance no whirl orbit survives below the synchronous orbit's Hopf point (1682 rad/s)
    system = jeffcott(support=Support(0.075, 14500.0, 21.0))
    speeds = np.linspace(600.0, 2100.0, 301)
    afc = vertical_afc(system, speeds)
    at = int(np.argmin(np.abs(speeds - 1300.0)))
    assert afc.run_down.regime[at] == "synchronous"
    # time integration started on the free whirl at 1300 rad/s decays onto the synchronous
    # orbit: after 600 revolutions the orbit is within 0.2 % of the exact one (its slowest
    # mode decays by ~e^-1.3 per 100 revolutions: measured 43.9, 16.0, 11.9, 11.29,
    # 11.20, 11.185 um per 100 revolutions, converging on 11.18)
    start, omega = free_whirl_state(system, 1300.0)
    run = simulate(system, omega, revolutions=600, steady_revolutions=20, initial_state=start)
    assert run.regime == "synchronous"
    shown = np.interp(omega, speeds, afc.run_down.rotor_amplitude)
    assert run.rotor_amplitude == pytest.approx(shown, rel=2e-3)


@pytest.mark.parametrize("preset", [RIGID, ELASTIC], ids=["rigid", "elastic"])
def test_grid_values_converge_with_the_continuation_step(preset, monkeypatch):
    # the values on the requested speeds are interpolated between continuation points: with
    # four times finer steps (error / 16 or better for a smooth family) they must agree to the
    # bound. Measured: 1.3e-3 on the rigid mount's near-wall whirl (few, long steps where it
    # nears the wall; 4e-3 there with linear interpolation), below 3e-4 elsewhere. Compared
    # on each whirl branch's requested speeds away from its ends (two grid points): where a
    # family ends (Hopf, fold, wall) the two step sizes end it at slightly different speeds,
    # which is not interpolation error. The truncation is held at 6 harmonics in both (adapted,
    # the two could settle on different H, whose amplitudes differ by up to the 1e-3 of the
    # truncation criterion: a different error)
    monkeypatch.setattr(RotatingBalance, "most_harmonics", whirl_orbits.START_HARMONICS)
    speeds = preset.speed.speeds()
    coarse = vertical_afc(preset.system, speeds)
    monkeypatch.setattr(whirl_orbits, "SPEED_PIECES", 4 * whirl_orbits.SPEED_PIECES)
    fine = vertical_afc(preset.system, speeds)

    def interior(branch):
        on_grid = branch.grid >= 0
        keep = on_grid.copy()
        for piece in np.unique(branch.segment):
            points = np.flatnonzero(on_grid & (branch.segment == piece))
            keep[points[:2]] = keep[points[-2:]] = False
        return {
            (int(g), int(s)): float(r)
            for g, s, r, k in zip(
                branch.grid, branch.segment, branch.rotor_amplitude, keep, strict=True
            )
            if k
        }

    compared = 0
    for a in (b for b in coarse.branches if b.kind == "whirl"):
        mine = interior(a)
        for b in (b for b in fine.branches if b.kind == "whirl"):
            theirs = interior(b)
            common = set(mine) & set(theirs)
            if not common:
                continue
            worst = max(abs(mine[k] / theirs[k] - 1.0) for k in common)
            assert worst < 2e-3, worst
            compared += len(common)
    assert compared > 10


def test_growth_rates_say_how_fast_the_whirl_develops():
    # the unstable synchronous orbit of the rigidly mounted rotor beyond its Hopf point: its
    # growth rate is the largest real part of its rotating-frame eigenvalues, assembled in the
    # test from film_coefficients (test_circular.rotating_eigenvalues, written for the same
    # bearing and oil as the paper presets'); 1e-9 relative: two assemblies of one matrix
    speeds = RIGID.speed.speeds()
    afc = vertical_afc(RIGID.system, speeds)
    sync = next(b for b in afc.branches if b.kind == "synchronous")
    assert (RIGID.system.bearing, RIGID.system.viscosity) == (BEARING, MU)
    largest = [
        rotating_eigenvalues(RIGID.system, eps, w, w).real.max()
        for eps, w in zip(sync.eccentricity_ratio, sync.speeds, strict=True)
    ]
    assert_allclose(sync.growth_rate, largest, rtol=1e-9, atol=1e-9)
    assert np.all((sync.growth_rate > 0) == ~sync.stable)
    unstable = np.flatnonzero(~sync.stable)
    assert unstable.size
    assert_allclose(e_folding_time(sync.growth_rate)[unstable], 1.0 / sync.growth_rate[unstable])
    assert np.all(np.isnan(e_folding_time(sync.growth_rate)[sync.stable]))


def test_a_whip_of_millimetres_is_flagged_outside_the_linear_shaft():
    # 4.8 mm whip orbit on a 20 mm shaft: beyond 0.1 d of deflection; the elastic twin's
    # largest orbit (0.28 mm) is not
    warned = vertical_afc_with_warnings(RIGID)
    assert any(w.startswith("shaft_range:") for w in warned)
    assert not any(w.startswith("shaft_range:") for w in vertical_afc_with_warnings(ELASTIC))


def vertical_afc_with_warnings(preset):
    return afc(preset.system, preset.speed.speeds()).warnings
