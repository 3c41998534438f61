"""Many small problems at once, and branches resampled on a speed grid.

Vectorised Newton over a stack of small systems (one per speed), and :func:`continue_on_grid`:
pseudo-arclength continuation (:mod:`rjcalc.continuation.arclength`) of a small problem whose
vertices are then resampled at the requested speeds by Newton's method, with folds refined.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TypedDict

import numpy as np
import numpy.typing as npt

from .arclength import (
    JAC_STEP,
    NEWTON_ITER,
    NEWTON_TOL,
    Branch,
    Residual,
    StopGuard,
    continue_branch,
)

#: A vectorised problem ``fun(u (P, n), lam (P,)) -> R (P, n)``.
VectorFun = Callable[[npt.NDArray[np.float64], npt.NDArray[np.float64]], npt.NDArray[np.float64]]

# --- many small problems at once, and branches resampled on a grid -------------------------------


def vector_newton(
    fun: VectorFun, u: npt.ArrayLike, lam: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Newton's method on ``fun(u (P, n), lam (P,)) -> (P, n)`` for all P problems at once.

    For problems posed in scaled unknowns. Forward-difference Jacobian (step ``JAC_STEP``);
    returns (u, converged (P,) bool), converged when ``max |update| < NEWTON_TOL``. A problem
    whose residual turns non-finite is marked not converged.
    """
    u = np.array(u, dtype=float)
    p, n = u.shape
    done = np.zeros(p, bool)
    for _ in range(NEWTON_ITER):
        act = ~done
        if not act.any():
            break
        ua, la = u[act], lam[act]
        stack = np.concatenate([ua] + [ua + JAC_STEP * np.eye(n)[k] for k in range(n)])
        vals = fun(stack, np.tile(la, n + 1)).reshape(n + 1, -1, n)
        r = vals[0]
        jac = np.stack([(vals[k + 1] - r) / JAC_STEP for k in range(n)], axis=-1)
        bad = ~np.all(np.isfinite(r), axis=1) | ~np.all(np.isfinite(jac), axis=(1, 2))
        jac[bad] = np.eye(n)
        bad |= np.linalg.det(jac) == 0.0
        jac[bad] = np.eye(n)
        du = -np.linalg.solve(jac, np.where(bad[:, None], 0.0, r)[..., None])[..., 0]
        u[act] = ua + du
        idx = np.flatnonzero(act)
        done[idx[~bad & (np.max(np.abs(du), axis=1) < NEWTON_TOL)]] = True
        u[idx[bad]] = np.nan
        done[idx[bad]] = True
    ok = done & np.all(np.isfinite(u), axis=1)
    return u, ok


def fd_residual(fun: VectorFun) -> Residual:
    """Adapt a vectorised ``fun(u (P, n), lam (P,))`` to the continuation protocol
    ``(u (n,), lam) -> (R, dR/du, dR/dlam)`` with central differences (step ``JAC_STEP``)."""

    def residual(
        u: npt.NDArray[np.float64], lam: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        n = u.size
        h = JAC_STEP
        eye = np.eye(n)
        us = np.vstack([u, u + h * eye, u - h * eye, u, u])
        lams = np.full(2 * n + 3, float(lam))
        lams[-2:] += (h, -h)
        vals = fun(us, lams)
        jac = (vals[1 : n + 1] - vals[n + 1 : 2 * n + 1]).T / (2.0 * h)
        return vals[0], jac, (vals[-2] - vals[-1]) / (2.0 * h)

    return residual


@dataclass(frozen=True)
class GridBranch:
    """A continued branch in arclength order, resampled on a parameter grid.

    u (P, n) solutions; lam (P,) parameters; grid (P,) index into the grid, -1 for a fold or an
    end point off the grid; fold (P,) marks the refined folds; segment (P,) numbers the
    pieces between folds (monotone in ``lam``). status/message: of the continuation (the worse
    of the two directions); nfev: residual calls of the continuation.
    """

    u: npt.NDArray[np.float64]
    lam: npt.NDArray[np.float64]
    grid: npt.NDArray[np.int_]
    fold: npt.NDArray[np.bool_]
    segment: npt.NDArray[np.int_]
    status: int
    message: str
    nfev: int


def _vertices(branch: Branch) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Branch points with the refined folds inserted: x (K, n+1) and fold mask (K,)."""
    x = np.column_stack([branch.u, branch.lam])
    folds = np.column_stack([branch.fold_u, branch.fold_lam])
    if folds.size:
        x = np.insert(x, branch.folds + 1, folds, axis=0)
    mask = np.zeros(len(x), bool)
    mask[branch.folds + 1 + np.arange(len(branch.folds))] = True
    return x, mask


#: How a message of this module names a value of the continuation parameter.
_LAM_IN_MESSAGE = re.compile(r"lam = ([-+.0-9eE]+)")


def describe_lam(message: str, describe: Callable[[float], str]) -> str:
    """``message`` with each ``lam = <value>`` it contains replaced by ``describe(value)``:
    callers whose parameter is a scaled speed report it in physical units."""
    return _LAM_IN_MESSAGE.sub(lambda m: describe(float(m.group(1))), message)


class GridOptions(TypedDict, total=False):
    """Continuation settings of :func:`continue_on_grid` (keyword arguments)."""

    stretch: float
    ds: float
    ds_max: float
    tol: float


class _BranchOptions(TypedDict):
    """The settings :func:`continue_on_grid` passes to both continuations."""

    ds: float
    ds_max: float
    tol: float
    stop: StopGuard | None


def continue_on_grid(
    fun: VectorFun,
    u0: Sequence[float] | npt.NDArray[np.float64],
    lam0: float,
    grid: npt.NDArray[np.float64],
    *,
    stop: StopGuard | None = None,
    stretch: float = 1.0,
    ds: float = 0.05,
    ds_max: float = 1.0,
    tol: float = 1e-9,
) -> GridBranch:
    """Continue ``fun(u, lam) = 0`` from ``(u0, lam0)`` both ways over ``[grid[0], grid[-1]]``
    and resample it on ``grid`` (increasing, (S,)).

    ``fun(u (P, n), lam (P,)) -> (P, n)`` is vectorised (scaled unknowns); the continuation
    runs in ``stretch * lam`` (a larger weight of the parameter in the arclength keeps close
    folds apart) with the central-difference Jacobian of :func:`fd_residual`. On each monotone
    piece between folds the solutions at the grid values are found by :func:`vector_newton`
    from the piecewise-linear interpolant of the continuation's vertices.
    """
    residual = fd_residual(lambda u, lam: fun(u, lam / stretch))
    bounds = (stretch * float(grid[0]), stretch * float(grid[-1]))
    start = stretch * lam0
    opts: _BranchOptions = {"ds": ds, "ds_max": ds_max, "tol": tol, "stop": stop}
    fwd = continue_branch(residual, u0, start, bounds, direction=1.0, **opts)
    if fwd.u.size == 0:
        empty = np.zeros(0, int)
        return GridBranch(
            np.zeros((0, len(u0))),
            np.zeros(0),
            empty,
            empty.astype(bool),
            empty,
            fwd.status,
            fwd.message,
            fwd.nfev,
        )
    x, fold = _vertices(fwd)
    status, message, nfev = fwd.status, fwd.message, fwd.nfev
    if fwd.success and start > bounds[0]:
        bwd = continue_branch(residual, fwd.u[0], start, bounds, direction=-1.0, **opts)
        xb, fb = _vertices(bwd)
        x, fold = np.vstack([xb[::-1], x[1:]]), np.concatenate([fb[::-1], fold[1:]])
        status = -1 if min(status, bwd.status) < 0 else max(status, bwd.status)
        nfev += bwd.nfev
        message = f"up: {message}; down: {bwd.message}"
    x[:, -1] /= stretch
    return _resample(fun, x, fold, grid, status, message, nfev)


def _resample(
    fun: VectorFun,
    x: npt.NDArray[np.float64],
    fold: npt.NDArray[np.bool_],
    lam_grid: npt.NDArray[np.float64],
    status: int,
    message: str,
    nfev: int,
) -> GridBranch:
    """Solutions at the grid values on each monotone piece of the vertex polyline ``x``."""
    n = x.shape[1] - 1
    cuts = np.concatenate([[0], np.flatnonzero(fold), [len(x) - 1]])
    us, lams, grids, folds, segs = [], [], [], [], []
    for seg, (a, b) in enumerate(zip(cuts[:-1], cuts[1:], strict=True)):
        piece = x[a : b + 1]
        lam = piece[:, -1]
        order = np.argsort(lam)
        lo, hi = lam[order[0]], lam[order[-1]]
        inside = np.flatnonzero((lam_grid >= lo) & (lam_grid <= hi))
        if lam[-1] < lam[0]:
            inside = inside[::-1]
        guess = np.column_stack(
            [np.interp(lam_grid[inside], lam[order], piece[order, k]) for k in range(n)]
        ).reshape(len(inside), n)
        u, ok = vector_newton(fun, guess, lam_grid[inside])
        span = np.ptp(piece[:, :-1], axis=0) + 1e-9
        ok &= np.all(np.abs(u - guess) <= span, axis=1)  # same piece: not the root past a fold
        start = [] if seg else [(piece[0, :-1], lam[0], -1, False)]
        pts = start + [
            (u[k], lam_grid[i], i, False)
            for k, i in zip(np.flatnonzero(ok), inside[ok], strict=True)
        ]
        pts.append((piece[-1, :-1], lam[-1], -1, bool(fold[b])))
        for uu, ll, gi, ff in pts:
            us.append(uu)
            lams.append(ll)
            grids.append(gi)
            folds.append(ff)
            segs.append(seg)
    u_arr, lam_arr, grid = np.array(us), np.array(lams), np.array(grids)
    # an end vertex that coincides with a grid speed is already there as that grid point
    dup = (grid < 0) & ~np.array(folds) & np.isin(lam_arr, lam_grid)
    keep = ~dup
    return GridBranch(
        u_arr[keep],
        lam_arr[keep],
        grid[keep],
        np.array(folds)[keep],
        np.array(segs)[keep],
        status,
        message,
        nfev,
    )
