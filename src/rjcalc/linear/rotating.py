"""Linearisation in the frame turning with a circular orbit (one for every method).

In the frame turning with an orbit at ``Omega`` (``z = u e^{i Omega t}``) an isotropic,
unloaded rotor is autonomous, because the film force is rotation-covariant; a circular orbit is
an equilibrium there. Its linearisation uses the film's stiffness and damping at the orbit's
state (:mod:`rjcalc.film.linearisation`), and its eigenvalues decide stability. A mode's
fixed-frame whirl frequency is ``Omega ± Im(lambda)``, the sign chosen by whether the mode's
forward or backward circular part dominates (:func:`fixed_frame_frequency`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..film.linearisation import film_coefficients
from ..model import System

if TYPE_CHECKING:  # the scaled system is built by rjcalc.characteristic.circular_orbits
    pass


_J = np.array([[0.0, -1.0], [1.0, 0.0]])  # multiplication by i in real form (x, y)
# relative FD step of the film K, D: O(h^2) error where eps >> h, O(h) at the centre (the half
# film is not smooth there: a spurious direct stiffness ~ h), rounding ~1e-16/h
FILM_STEP = 1e-8
# --- stability in the rotating frame -------------------------------------------------------------

STABILITY_TOL = 1e-7  # Re(lambda) > STABILITY_TOL * omega counts as unstable (FD film ~1e-10)
COMPLEX_TOL = 1e-6  # |Im(lambda)| > COMPLEX_TOL * omega: an oscillatory (Hopf-capable) mode


def eigenvalues(system: System, eps, frame, spin, neutral: bool) -> np.ndarray:
    """Rotating-frame eigenvalues (P, d) [1/s] at circular orbits; ``neutral`` drops the one
    nearest zero (the free whirl's phase mode, neutral by rotation invariance)."""
    lam = np.linalg.eigvals(rotating_state_matrix(system, eps, frame, spin))
    if neutral:
        drop = np.argmin(np.abs(lam), axis=1)
        lam = np.delete(lam.reshape(-1), drop + lam.shape[1] * np.arange(len(lam)))
        lam = lam.reshape(len(drop), -1)
    return lam


def unstable_pairs(lam: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Number of oscillatory eigenvalue pairs with positive real part, (P,)."""
    osc = lam.imag > COMPLEX_TOL * omega[:, None]
    return np.sum(osc & (lam.real > STABILITY_TOL * omega[:, None]), axis=1)


def is_stable(lam: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """No eigenvalue with ``Re > STABILITY_TOL omega``, (P,) bool."""
    return np.all(lam.real <= STABILITY_TOL * omega[:, None], axis=1)


def _film_jacobian(system: System, eps, frame, spin) -> tuple[np.ndarray, np.ndarray]:
    """Film stiffness and damping (P, 2, 2) [N/m, N s/m] at the circular-orbit state.

    State: journal at ``(eps C, 0)`` relative to its sleeve, velocity ``(0, frame eps C)``,
    spin ``spin`` [rad/s]; the orbit at any other phase gives the same eigenvalues (rotation
    covariance of the film and isotropy of the structure). ``F ~ F0 - K dz - D dz'``, by
    :func:`rjcalc.film.film_coefficients` with steps ``FILM_STEP C``.
    """
    c = system.bearing.radial_clearance
    eps, frame, spin = (np.asarray(v, float) for v in np.broadcast_arrays(eps, frame, spin))
    zero = np.zeros_like(eps)
    return film_coefficients(
        system.bearing, system.viscosity, eps * c, zero, zero, frame * eps * c, spin,
        rel_step=FILM_STEP,
    )  # fmt: skip


def rotating_state_matrix(system: System, eps, frame, spin) -> np.ndarray:
    """State matrix (P, d, d) of the linearisation in the frame turning at ``frame`` [rad/s].

    With ``z = u e^{i frame t}`` (real form, ``i -> J``) the perturbation obeys::

        M u'' + (C + 2 frame M J + n B D_f B^T) u'
              + (K + frame C J - frame^2 M + n B (K_f + frame D_f J) B^T) u = 0,

    ``B = b ⊗ I_2``, ``K_f, D_f`` the film coefficients at the orbit (:func:`_film_jacobian`).
    Massless coordinates (``mj = 0``) have first-order rows, solved for their velocities, so
    the state is ``y = [u (2N), u'_massive]`` and ``d = 2N + 2 N_massive``.
    """
    mass, damping, stiffness = system.structure
    lay = system.layout
    n = system.n_bearings
    b = np.zeros(lay.n_coords)
    b[lay.journal] = 1.0
    if lay.support is not None:
        b[lay.support] = -1.0
    bb = np.kron(b[:, None], np.eye(2))  # (2N, 2)
    frame = np.broadcast_to(np.asarray(frame, float), np.shape(eps))[:, None, None]
    k_f, d_f = _film_jacobian(system, eps, frame[:, 0, 0], spin)
    m2 = np.kron(mass, np.eye(2))
    c_eff = np.kron(damping, np.eye(2)) + 2.0 * frame * np.kron(mass, _J)
    c_eff = c_eff + n * bb @ d_f @ bb.T
    k_eff = np.kron(stiffness, np.eye(2)) + frame * np.kron(damping, _J) - frame**2 * m2
    k_eff = k_eff + n * bb @ (k_f + frame * d_f @ _J) @ bb.T
    heavy = np.flatnonzero(np.repeat(system.massive, 2))
    light = np.flatnonzero(~np.repeat(system.massive, 2))
    size, nh = 2 * lay.n_coords, heavy.size
    dim = size + nh
    pts = c_eff.shape[0]
    vel = np.zeros((pts, size, dim))  # u' = vel @ y
    vel[:, heavy, size + np.arange(nh)] = 1.0
    if light.size:
        # C_ll u'_l + C_lh u'_h + K_l u = 0  ->  u'_l = -C_ll^-1 (K_l u + C_lh u'_h)
        rhs = np.concatenate([k_eff[:, light, :], c_eff[:, light][:, :, heavy]], axis=2)
        vel[:, light, :] = -np.linalg.solve(c_eff[:, light][:, :, light], rhs)
    disp = np.zeros((size, dim))
    disp[:, :size] = np.eye(size)
    force = k_eff[:, heavy, :] @ disp + c_eff[:, heavy, :] @ vel
    acc = -np.linalg.solve(m2[np.ix_(heavy, heavy)], force)
    return np.concatenate([vel, acc], axis=1)


def fixed_frame_frequency(displacement: np.ndarray, eigenvalue: complex, frame: float) -> float:
    """Fixed-frame whirl frequency [rad/s] of a rotating-frame mode (signed: > 0 forward).

    ``displacement`` (2N,): the displacement part of the eigenvector. A real mode
    ``Re(v e^{lam t})`` has, in each complex coordinate ``x + i y``, a forward part
    ``(v_x + i v_y)/2 e^{lam t}`` (rotating-frame frequency ``+Im lam``) and a backward part
    ``conj(v_x - i v_y)/2 e^{conj(lam) t}`` (``-Im lam``); in the fixed frame they turn at
    ``frame ± Im lam``. The dominant part (summed over the coordinates) names the frequency.
    """
    vx, vy = displacement[0::2], displacement[1::2]
    fwd = np.sum(np.abs(vx + 1j * vy) ** 2)
    bwd = np.sum(np.abs(vx - 1j * vy) ** 2)
    return float(frame + (eigenvalue.imag if fwd >= bwd else -eigenvalue.imag))
