"""The one linearisation of the film force: its stiffness and damping at any state.

``F(z + dz, z' + dz') ~ F - K dz - D dz'`` per bearing, ``K = -dF/dz`` [N/m] and ``D = -dF/dz'``
[N s/m] (2, 2) in the axes of :mod:`rjcalc.film.forces` (x horizontal, y up). Every analysis
that needs the film's derivatives asks this module (the equilibrium coefficients, the linear
stability, the rotating-frame linearisation of circular orbits, the harmonic-balance and
transient Jacobians, the paper's estimator), so that there is one finite-difference policy.
"""

from __future__ import annotations

import numpy as np

from ..model import Bearing
from .forces import film_force


def film_coefficients(bearing: Bearing, viscosity: float, x, y, vx, vy, omega, rel_step=1e-6):
    """Linearised film: stiffness ``K`` [N/m] and damping ``D`` [N s/m], each (..., 2, 2).

    ``F(z + dz, z' + dz') ~ F - K dz - D dz'``, i.e. ``K_ij = -dF_i/dz_j``, ``D_ij = -dF_i/dz'_j``
    (axes x, y of the state), for states broadcast from ``x, y, vx, vy`` (and ``omega``) in one
    vectorised film call. Central differences with steps ``h = rel_step * C`` in displacement
    and ``h * max(|omega|, 1)`` in velocity, at ``h`` and ``2h`` combined as ``2 D(h) - D(2h)``
    (Richardson): the half films' radial force is ``x|x|``-like at the centre, where a plain
    central difference leaves an error ``O(h)``; the combination is exact there and ``O(h^2)``
    elsewhere. Verified against the closed-form coefficients (Friswell et al. 2010, §5.5).
    """
    c = bearing.radial_clearance
    state = np.stack(np.broadcast_arrays(*(np.asarray(v, float) for v in (x, y, vx, vy))))
    h_q = rel_step * c
    h_v = h_q * max(float(np.max(np.abs(omega))), 1.0)
    steps = np.array([h_q, h_q, h_v, h_v]).reshape(4, 1, *([1] * (state.ndim - 1)))
    unit = np.eye(4).reshape(4, 4, *([1] * (state.ndim - 1)))
    shifted = np.concatenate([state[None] + k * steps * unit for k in (1.0, -1.0, 2.0, -2.0)])
    fx, fy = film_force(bearing, viscosity, *np.moveaxis(shifted, 1, 0), omega)
    force = np.stack([fx, fy]).reshape(2, 4, 4, *state.shape[1:])  # (comp, shift, var, ...)
    steps = steps[:, 0]
    slope_h = (force[:, 0] - force[:, 1]) / (2.0 * steps)
    slope_2h = (force[:, 2] - force[:, 3]) / (4.0 * steps)
    jac = np.moveaxis(-(2.0 * slope_h - slope_2h), (0, 1), (-2, -1))  # (..., 2, 4)
    return jac[..., :2], jac[..., 2:]
