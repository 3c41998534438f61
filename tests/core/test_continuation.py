"""Pseudo-arclength continuation on problems with known answers.

References: the circle x^2 + lam^2 = 1 (fold at lam = 1 by inspection); the 1-D Bratu problem
-u'' = lam e^u, u(0) = u(1) = 0, whose fold is at lam* = 3.513830719125161 (the root of
lam = 8 theta^2 / cosh^2 theta with theta tanh theta = 1; Bratu 1914, e.g. Boyd 1986,
Appl. Math. Comput. 19); the single-harmonic Duffing response, whose folds are the double roots
of a cubic in amplitude^2 (Nayfeh & Mook 1979, §4.1), found here from its discriminant.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from rjcalc.continuation.arclength import continue_branch, newton
from rjcalc.continuation.grid import continue_on_grid, vector_newton
from rjcalc.errors import InputError


def circle(u, lam):
    return np.array([u[0] ** 2 + lam**2 - 1.0]), np.array([[2.0 * u[0]]]), np.array([2.0 * lam])


def test_circle_passes_its_fold():
    br = continue_branch(circle, [-1.0], 0.0, (0.0, 2.0), ds=0.05, ds_max=0.2)
    assert br.status == 0, br.message
    # every point on the circle to the corrector tolerance (1e-10 on the update -> 1e-9 here)
    assert_allclose(br.u[:, 0] ** 2 + br.lam**2, 1.0, atol=1e-9)
    # the branch turns at lam = 1 and leaves through lam = 0 on the other side, at x = +1
    assert len(br.folds) == 1
    assert_allclose(br.fold_lam, [1.0], atol=1e-9)
    assert_allclose(br.fold_u[:, 0], [0.0], atol=1e-5)  # x ~ sqrt(lam error): 1e-9 -> 3e-5
    assert_allclose([br.lam[-1], br.u[-1, 0]], [0.0, 1.0], atol=1e-10)
    assert br.u[br.folds[0], 0] < 0.0 < br.u[br.folds[0] + 1, 0]


def bratu(n):
    """Second-order finite differences on n interior nodes, h = 1/(n+1)."""
    h = 1.0 / (n + 1)
    lap = (2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)) / h**2

    def residual(u, lam):
        ex = np.exp(u)
        return lap @ u - lam * ex, lap - lam * np.diag(ex), -ex

    return residual


def bratu_fold(n):
    br = continue_branch(
        bratu(n),
        np.zeros(n),
        0.0,
        (0.0, 4.0),
        ds=0.1,
        ds_max=0.5,
        stop=lambda u, lam: "upper branch" if u.max() > 3.0 else None,
    )
    assert br.status == 2, br.message
    assert len(br.folds) == 1
    return br.fold_lam[0], br


BRATU_FOLD = 3.513830719125161


def test_bratu_fold_converges_to_the_known_value():
    lam_h, br = bratu_fold(39)  # h = 1/40
    lam_h2, _ = bratu_fold(79)  # h = 1/80
    # the scheme is O(h^2): each raw value within c h^2 (c ~ 1.8 for this problem; 3 h^2
    # allows for it without admitting an O(h) error) ...
    assert abs(lam_h - BRATU_FOLD) < 3.0 / 40**2
    assert abs(lam_h2 - BRATU_FOLD) < 0.3 * abs(lam_h - BRATU_FOLD)  # ratio -> 1/4
    # ... and Richardson's extrapolation removes the h^2 term, leaving O(h^4) (~ 1e-7 here;
    # the bound 1e-6 is 10x the raw h = 1/80 error reduced by the expected h^2 factor 1/300)
    assert abs((4.0 * lam_h2 - lam_h) / 3.0 - BRATU_FOLD) < 1e-6
    # the fold point itself: the continuum u(1/2) = 2 ln cosh t*, t* tanh t* = 1 (same
    # source); the discrete value is O(h^2) off, |error| < 3 h^2 as for lam
    t_star = brentq(lambda t: t * math.tanh(t) - 1.0, 0.5, 2.0, xtol=1e-15)
    assert_allclose(8.0 * t_star**2 / math.cosh(t_star) ** 2, BRATU_FOLD, rtol=1e-14)
    assert abs(br.fold_u[0].max() - 2.0 * math.log(math.cosh(t_star))) < 3.0 / 40**2
    assert br.lam[-1] < br.fold_lam[0]


ZETA, GAMMA, FORCE = 0.05, 1.0, 0.1
KAPPA = 0.75 * GAMMA


def duffing(u, lam):
    """x'' + 2 zeta x' + x + gamma x^3 = f cos(lam t), x ~ p cos + q sin (one harmonic)."""
    p, q = u
    a2 = p * p + q * q
    d = 1.0 - lam**2 + KAPPA * a2
    c = 2.0 * ZETA * lam
    r = np.array([d * p + c * q - FORCE, d * q - c * p])
    jac = np.array(
        [
            [d + 2 * KAPPA * p * p, c + 2 * KAPPA * p * q],
            [2 * KAPPA * p * q - c, d + 2 * KAPPA * q * q],
        ]
    )
    dl = np.array([-2 * lam * p + 2 * ZETA * q, -2 * lam * q - 2 * ZETA * p])
    return r, jac, dl


def duffing_folds_from_cubic():
    """Folds: double roots y = a^2 of k^2 y^3 + 2 k D y^2 + (D^2 + c^2) y - f^2, D = 1 - lam^2."""

    def discriminant(lam):
        d, c = 1.0 - lam**2, 2.0 * ZETA * lam
        a, b, cc, dd = KAPPA**2, 2 * KAPPA * d, d * d + c * c, -(FORCE**2)
        return (
            18 * a * b * cc * dd - 4 * b**3 * dd + b**2 * cc**2 - 4 * a * cc**3 - 27 * a**2 * dd**2
        )

    grid = np.linspace(0.5, 2.5, 4001)
    vals = discriminant(grid)
    idx = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0]
    return np.array([brentq(discriminant, grid[i], grid[i + 1], xtol=1e-15) for i in idx])


def test_duffing_folds_match_the_cubic_discriminant():
    ref = duffing_folds_from_cubic()
    assert len(ref) == 2  # hardening: the jump-up and the jump-down speed
    br = continue_branch(duffing, [FORCE / 0.75, 0.0], 0.5, (0.5, 2.5), ds=0.05, ds_max=0.2)
    assert br.status == 0, br.message
    # fold refined to dlam/ds = 0 by Brent (xtol 1e-12 on s) with a 1e-10 corrector: the
    # parameter is stationary there, so lam is good to ~1e-10; rtol 1e-8 leaves margin
    assert_allclose(np.sort(br.fold_lam), ref, rtol=1e-8)
    # every point satisfies the amplitude equation to the corrector's accuracy
    a2 = (br.u**2).sum(axis=1)
    g = a2 * ((1 - br.lam**2 + KAPPA * a2) ** 2 + (2 * ZETA * br.lam) ** 2) - FORCE**2
    assert np.max(np.abs(g)) < 1e-9
    assert br.nfev < 2000  # work cap: the S-curve takes a few hundred calls


def test_guard_and_step_limit_statuses():
    br = continue_branch(
        circle, [-1.0], 0.0, (0.0, 2.0), stop=lambda u, lam: "x>0" if u[0] > 0 else None
    )
    assert br.status == 2 and "x>0" in br.message
    assert br.u[-1, 0] > 0 >= br.u[-2, 0]
    br = continue_branch(circle, [-1.0], 0.0, (0.0, 2.0), max_steps=3)
    assert br.status == 1 and len(br.lam) <= 4


def test_failure_is_reported_not_raised():
    # no solution of x^2 + lam^2 = 1 exists at lam0 = 1.5
    br = continue_branch(circle, [0.3], 1.5, (0.0, 2.0))
    assert br.status == -1 and not br.success and br.u.shape == (0, 1)


def test_newton_and_input_checks():
    u, _ = newton(circle, [0.5], math.sqrt(0.5))
    assert_allclose(u, [math.sqrt(0.5)], rtol=1e-12)
    with pytest.raises(InputError):
        continue_branch(circle, [0.0], 3.0, (0.0, 2.0))
    with pytest.raises(InputError):
        continue_branch(circle, [0.0], 0.0, (1.0, 0.0))


def duffing_vectorised(u, lam):
    """:func:`duffing`'s residual for many (u, lam) at once: (P, 2)."""
    p, q = u[:, 0], u[:, 1]
    d = 1.0 - lam**2 + KAPPA * (p * p + q * q)
    c = 2.0 * ZETA * lam
    return np.column_stack([d * p + c * q - FORCE, d * q - c * p])


def test_vector_newton_solves_many_problems_at_once():
    lam = np.linspace(0.5, 0.9, 5)  # below the folds: one solution each
    u, ok = vector_newton(duffing_vectorised, np.zeros((5, 2)), lam)
    assert ok.all()
    # scalar reference: the same problems one by one with the analytic-Jacobian Newton
    for k in range(5):
        ref, _ = newton(duffing, np.zeros(2), lam[k], tol=1e-13)
        assert_allclose(u[k], ref, rtol=1e-10, atol=1e-13)
    with np.errstate(invalid="ignore"):
        _, ok = vector_newton(lambda u, lam: np.log(u - 10.0), np.zeros((2, 1)), np.zeros(2))
    assert not ok.any()  # a non-finite residual is reported, not raised


def test_continue_on_grid_resamples_the_s_curve():
    ref = duffing_folds_from_cubic()
    grid = np.linspace(0.5, 2.5, 201)
    br = continue_on_grid(duffing_vectorised, np.array([FORCE / 0.75, 0.0]), 0.5, grid)
    assert br.status == 0, br.message
    # the folds are vertices of the resampled branch, refined as in continue_branch
    assert_allclose(np.sort(br.lam[br.fold]), ref, rtol=1e-8)
    on = br.grid >= 0
    assert_allclose(br.lam[on], grid[br.grid[on]], rtol=0, atol=0)
    # every grid point on the branch solves the amplitude cubic to Newton's tolerance
    a2 = (br.u[on] ** 2).sum(axis=1)
    lam = br.lam[on]
    g = a2 * ((1 - lam**2 + KAPPA * a2) ** 2 + (2 * ZETA * lam) ** 2) - FORCE**2
    assert np.max(np.abs(g)) < 1e-12
    # three solutions at each grid value between the folds, one outside (cubic's roots)
    hits = np.bincount(br.grid[on], minlength=len(grid))
    inside = (grid > ref[0]) & (grid < ref[1])
    assert np.all(hits[inside] == 3) and np.all(hits[~inside] == 1)
    # segments: lower/upper/lower branch pieces between the two folds
    assert list(np.unique(br.segment)) == [0, 1, 2]
