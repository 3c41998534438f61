"""Pseudo-arclength continuation of a solution branch ``R(u, lam) = 0`` (generic, no physics).

A branch is a curve ``x(s) = (u(s), lam(s))`` in ``R^(n+1)`` parametrised by its arclength. Each
step (Keller 1977; Seydel 2010, *Practical Bifurcation and Stability Analysis*, §4.4–4.6;
Allgower & Georg 2003, *Introduction to Numerical Continuation Methods*, ch. 2):

1. tangent ``t`` from the bordered system (Seydel eq. 4.8)::

       [ R_u      R_lam ] t = [0]
       [   t_prev^T     ]     [1],   then t <- t / |t|

   (``t_prev`` fixes the orientation, so the branch is followed through folds);
2. predictor ``x_p = x + ds t``;
3. corrector: Newton on the bordered system that keeps the step on the hyperplane through
   ``x_p`` normal to ``t`` (Seydel eq. 4.14, the "pseudo-arclength" condition)::

       R(u, lam) = 0,   t^T (x - x_p) = 0;

4. step control: reject and halve a step whose corrector fails, whose tangent turns by more
   than ~37° or whose correction exceeds ``MAX_CORRECTION`` times the step (the predictor left
   the branch: near a fold it could land on the other sheet); shrink after slow convergence,
   grow after fast convergence. The tangent at an accepted point reuses the corrector's last
   Jacobian.

A fold (turning point in ``lam``) is a sign change of ``dlam/ds``, the last component of the
oriented tangent, between two accepted points; it is refined to ``dlam/ds = 0`` by Brent's
method on the step length from the earlier point. Problems should be posed in scaled
variables (``u`` and ``lam`` of order one): the arclength treats all components alike.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import cast

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq

from .. import progress
from ..errors import ContactError, InputError

logger = logging.getLogger(__name__)

#: ``residual(u, lam) -> (R (n,), dR/du (n, n), dR/dlam (n,))``
Residual = Callable[
    [npt.NDArray[np.float64], float],
    tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]],
]
#: ``stop(u, lam) -> reason | None``: a user guard that ends the branch cleanly.
StopGuard = Callable[[npt.NDArray[np.float64], float], "str | None"]
#: ``(R_u (n, n), R_lam (n,))`` at one branch point.
_Jacobian = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]

GROW = 1.5  # step growth factor after a fast corrector
SHRINK = 0.5  # step reduction after a failed or slow corrector
FAST_ITERATIONS = 3  # corrector iterations at or below which the step grows
SLOW_ITERATIONS = 6  # corrector iterations above which the next step shrinks
MAX_TURN_COS = 0.8  # reject a step whose tangent turns by more than ~37° (branch jumping)
MAX_CORRECTION = 0.2  # reject a step whose corrector moves farther than this times ds
FOLD_XTOL = 1e-12  # Brent tolerance on the step length when refining a fold
JAC_STEP = 1e-7  # central/forward-difference step of the vectorised helpers (scaled unknowns)
NEWTON_TOL = 1e-12  # vectorised Newton: max |update| (scaled unknowns)
NEWTON_ITER = 30


@dataclass(frozen=True)
class Branch:
    """A continued branch.

    u: (n_points, n) solutions; lam: (n_points,) parameter values, in arclength order.
    folds: indices ``k`` such that a fold lies between points ``k`` and ``k + 1``;
    fold_u (n_folds, n) and fold_lam (n_folds,): the refined fold points (``dlam/ds = 0``).
    status: 0 end of the parameter interval reached, 1 step limit, 2 stopped by the guard,
    -1 failed (step below ``ds_min``); message says which. nfev: residual evaluations;
    njev: bordered-system factorisations (each residual call also returns the Jacobian).
    """

    u: npt.NDArray[np.float64]
    lam: npt.NDArray[np.float64]
    folds: npt.NDArray[np.int_]
    fold_u: npt.NDArray[np.float64]
    fold_lam: npt.NDArray[np.float64]
    status: int
    message: str
    nfev: int
    njev: int

    @property
    def success(self) -> bool:
        return self.status >= 0


class _Counter:
    """Wraps the residual, counting calls and bordered solves."""

    def __init__(self, residual: Residual) -> None:
        self.residual = residual
        self.nfev = 0
        self.njev = 0

    def __call__(
        self, u: npt.NDArray[np.float64], lam: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        self.nfev += 1
        r, ju, jl = self.residual(u, lam)
        return np.asarray(r, float), np.atleast_2d(ju), np.asarray(jl, float)

    def solve(
        self, mat: npt.NDArray[np.float64], rhs: npt.NDArray[np.float64]
    ) -> npt.NDArray[np.float64]:
        self.njev += 1
        return cast("npt.NDArray[np.float64]", np.linalg.solve(mat, rhs))  # stubs: floating[Any]


def _bordered(
    ju: npt.NDArray[np.float64], jl: npt.NDArray[np.float64], row: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """The (n+1, n+1) matrix ``[[R_u, R_lam], [row]]``."""
    return np.vstack([np.column_stack([ju, jl]), row])


def _tangent(
    fun: _Counter, jac: _Jacobian, prev: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """Unit tangent for the Jacobian ``jac = (R_u, R_lam)`` at a branch point, oriented along
    ``prev`` (Seydel eq. 4.8)."""
    rhs = np.zeros(prev.size)
    rhs[-1] = 1.0
    t = fun.solve(_bordered(*jac, prev), rhs)
    return t / np.linalg.norm(t)


def _safe_tangent(
    fun: _Counter, jac: _Jacobian, prev: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64] | None:
    """:func:`_tangent`, or None where the bordered matrix is singular or not finite."""
    try:
        t = _tangent(fun, jac, prev)
    except np.linalg.LinAlgError:
        return None
    return t if np.all(np.isfinite(t)) else None


def _jacobian_at(fun: _Counter, x: npt.NDArray[np.float64]) -> _Jacobian:
    _, ju, jl = fun(x[:-1], x[-1])
    return ju, jl


def _correct(
    fun: _Counter,
    x_pred: npt.NDArray[np.float64],
    normal: npt.NDArray[np.float64],
    tol: float,
    max_iter: int,
) -> tuple[npt.NDArray[np.float64] | None, int, _Jacobian | None]:
    """Newton on ``R = 0, normal·(x - x_pred) = 0``: (solution or None, iterations used,
    the Jacobian ``(R_u, R_lam)`` of the last iterate).

    Converged when the Newton update is below ``tol`` (max norm) and the residual is finite;
    the last Jacobian is then taken within ``tol`` of the solution and serves for its tangent
    (one residual call saved per step). A singular matrix, a non-finite residual or a
    :class:`ContactError` from the residual (the problem's domain ends there) count as a
    failed step.
    """
    x = x_pred.copy()
    ju = jl = None
    for it in range(1, max_iter + 1):
        try:
            r, ju, jl = fun(x[:-1], x[-1])
            if not np.all(np.isfinite(r)):
                return None, it, None
            rhs = -np.append(r, normal @ (x - x_pred))
            dx = fun.solve(_bordered(ju, jl, normal), rhs)
        except (np.linalg.LinAlgError, ContactError):
            return None, it, None
        x = x + dx
        if np.max(np.abs(dx)) < tol:
            return x, it, (ju, jl)
    return None, max_iter, None


def newton(
    residual: Residual, u0: npt.ArrayLike, lam: float, tol: float = 1e-10, max_iter: int = 30
) -> tuple[npt.NDArray[np.float64] | None, int]:
    """Newton's method on ``R(u, lam) = 0`` at fixed ``lam``: (solution or None, residual calls).

    Converged when the update is below ``tol`` (max norm).
    """
    u = np.array(u0, dtype=float)
    for it in range(1, max_iter + 1):
        try:
            r, ju, _ = residual(u, lam)
            du = np.linalg.solve(np.atleast_2d(ju), -np.asarray(r, float))
        except (np.linalg.LinAlgError, ContactError):
            return None, it
        if not np.all(np.isfinite(du)):
            return None, it
        u = u + du
        if np.max(np.abs(du)) < tol:
            return u, it
    return None, max_iter


def _refine_fold(
    fun: _Counter,
    x: npt.NDArray[np.float64],
    t: npt.NDArray[np.float64],
    ds: float,
    tol: float,
    max_iter: int,
) -> npt.NDArray[np.float64] | None:
    """Fold between ``x`` (tangent ``t``) and the point a step ``ds`` further: the point of
    the branch, reached by predictor–corrector from ``x`` with step ``s`` in ``(0, ds]``,
    where the oriented tangent has ``dlam/ds = 0`` (Brent on ``s``)."""

    def point(s: float) -> tuple[npt.NDArray[np.float64], _Jacobian]:
        y, _, jac = _correct(fun, x + s * t, t, tol, max_iter)
        if y is None:
            raise ArithmeticError("corrector failed while refining a fold")
        return y, cast("_Jacobian", jac)  # _correct gives a Jacobian with every solution

    def lam_rate(s: float) -> float:
        return float(_tangent(fun, point(s)[1], t)[-1]) if s > 0.0 else float(t[-1])

    try:
        s_fold = brentq(lam_rate, 0.0, ds, xtol=FOLD_XTOL * max(ds, 1.0))
        return point(s_fold)[0]
    except (ArithmeticError, ValueError, np.linalg.LinAlgError):
        return None


def _crossing(
    fun: _Counter,
    x0: npt.NDArray[np.float64],
    x1: npt.NDArray[np.float64],
    lam_end: float,
    tol: float,
    max_iter: int,
) -> npt.NDArray[np.float64] | None:
    """The branch point at ``lam = lam_end`` between ``x0`` and ``x1`` (natural Newton from
    the linear interpolant)."""
    frac = (lam_end - x0[-1]) / (x1[-1] - x0[-1])
    guess = x0[:-1] + frac * (x1[:-1] - x0[:-1])
    u, _ = newton(fun, guess, lam_end, tol, max_iter)
    return None if u is None else np.append(u, lam_end)


def _covered(lam: float, lam_bounds: tuple[float, float], direction: float) -> float:
    """The share of ``lam_bounds`` behind ``lam`` in the starting ``direction`` (progress)."""
    lo, hi = lam_bounds
    behind = lam - lo if direction > 0 else hi - lam
    return behind / (hi - lo)


def continue_branch(
    residual: Residual,
    u0: npt.ArrayLike,
    lam0: float,
    lam_bounds: tuple[float, float],
    *,
    direction: float = 1.0,
    ds: float = 0.02,
    ds_min: float = 1e-8,
    ds_max: float = 0.1,
    max_steps: int = 1000,
    tol: float = 1e-10,
    max_iter: int = 10,
    stop: StopGuard | None = None,
) -> Branch:
    """Follow the branch of ``residual(u, lam) = 0`` through ``(u0, lam0)``.

    Parameters
    ----------
    residual : ``(u (n,), lam) -> (R (n,), dR/du (n, n), dR/dlam (n,))``.
    u0 : array_like, shape (n,), a guess of the solution at ``lam0`` (corrected first by
        Newton at fixed ``lam0``).
    lam_bounds : ``(lam_lo, lam_hi)``; the branch ends where it leaves this interval (the exit
        point is located exactly on the bound).
    direction : the sign of ``dlam/ds`` at the start.
    ds, ds_min, ds_max : initial, smallest and largest arclength step.
    max_steps : step limit (accepted and rejected steps).
    tol, max_iter : corrector tolerance (max norm of the Newton update) and iteration limit.
    stop : optional guard ``stop(u, lam) -> str | None`` checked at each accepted point; a
        string ends the branch (status 2) with that point kept as the last one.

    Returns
    -------
    Branch (see its docstring).
    """
    lo, hi = lam_bounds
    if not lo < hi:
        raise InputError("lam_bounds", f"must be increasing, got {lam_bounds!r}")
    if not lo <= lam0 <= hi:
        raise InputError("lam0", f"{lam0!r} lies outside lam_bounds {lam_bounds!r}")
    if not 0.0 < ds_min <= ds <= ds_max:
        raise InputError("ds", "need 0 < ds_min <= ds <= ds_max")
    fun = _Counter(residual)
    u_start, _ = newton(fun, np.asarray(u0, float), lam0, tol, 2 * max_iter)
    empty = np.zeros((0, np.size(u0)))
    if u_start is None:
        return Branch(
            empty,
            np.zeros(0),
            np.zeros(0, int),
            empty,
            np.zeros(0),
            -1,
            f"no solution found at lam0 = {lam0:.6g}",
            fun.nfev,
            fun.njev,
        )
    x = np.append(u_start, lam0)
    seed = np.zeros(x.size)
    seed[-1] = np.sign(direction) or 1.0
    t = _tangent(fun, _jacobian_at(fun, x), seed)
    points = [x]
    folds: list[int] = []
    fold_points: list[npt.NDArray[np.float64]] = []
    status, message = 1, f"step limit {max_steps} reached"
    for _ in range(max_steps):
        x_new, its, jac = _correct(fun, x + ds * t, t, tol, max_iter)
        # cast: _correct gives a Jacobian with every solution
        t_new = None if x_new is None else _safe_tangent(fun, cast("_Jacobian", jac), t)
        if (
            x_new is None
            or t_new is None
            or t_new @ t < MAX_TURN_COS
            or np.linalg.norm(x_new - x - ds * t) > MAX_CORRECTION * ds
        ):
            ds *= SHRINK
            if ds < ds_min:
                status, message = -1, f"step below ds_min at lam = {x[-1]:.6g}"
                break
            continue
        if its > SLOW_ITERATIONS:
            ds = max(ds * SHRINK, ds_min)
        elif its <= FAST_ITERATIONS:
            ds = min(ds * GROW, ds_max)
        lam_new = x_new[-1]
        if lam_new < lo or lam_new > hi:
            end = _crossing(fun, x, x_new, hi if lam_new > hi else lo, tol, 2 * max_iter)
            if end is not None:
                points.append(end)
                status, message = 0, f"reached lam = {end[-1]:.6g}"
                break
            ds *= SHRINK
            continue
        if np.sign(t_new[-1]) != np.sign(t[-1]):
            fold = _refine_fold(fun, x, t, float((x_new - x) @ t), tol, max_iter)
            folds.append(len(points) - 1)
            fold_points.append(fold if fold is not None else 0.5 * (x + x_new))
        points.append(x_new)
        x, t = x_new, t_new
        progress.fraction(_covered(x[-1], lam_bounds, direction))
        if stop is not None and (reason := stop(x[:-1], float(x[-1]))):
            status, message = 2, f"stopped at lam = {x[-1]:.6g}: {reason}"
            break
    arr = np.array(points)
    fold_arr = np.array(fold_points).reshape(-1, x.size)
    logger.debug("continuation: %d points, status %d (%s)", len(arr), status, message)
    return Branch(
        arr[:, :-1],
        arr[:, -1],
        np.array(folds, int),
        fold_arr[:, :-1],
        fold_arr[:, -1],
        status,
        message,
        fun.nfev,
        fun.njev,
    )
