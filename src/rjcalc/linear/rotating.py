"""Linearisation in the frame turning with a circular orbit (one for every method).

In the frame turning with an orbit at ``Omega`` (``z = u e^{i Omega t}``) an isotropic,
unloaded rotor is autonomous, because the film force is rotation-covariant; a circular orbit is
an equilibrium there. Its linearisation uses the film's stiffness and damping at the orbit's
state (:mod:`rjcalc.film.linearisation`), and its eigenvalues decide stability. A mode's
fixed-frame whirl frequency is ``Omega ± Im(lambda)``, the sign chosen by whether the mode's
forward or backward circular part dominates (:func:`fixed_frame_frequency`).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ..film.linearisation import film_coefficients
from ..model import Bearing, Layout, System
from .reduction import first_order_matrix

_J = np.array([[0.0, -1.0], [1.0, 0.0]])  # multiplication by i in real form (x, y)

# --- stability in the rotating frame -------------------------------------------------------------

STABILITY_TOL = 1e-7  # Re(lambda) > STABILITY_TOL * omega counts as unstable (film ~1e-11)
COMPLEX_TOL = 1e-6  # |Im(lambda)| > COMPLEX_TOL * omega: an oscillatory (Hopf-capable) mode


def eigenvalues(
    system: System,
    eps: npt.ArrayLike,
    frame: npt.ArrayLike,
    spin: npt.ArrayLike,
    neutral: bool,
) -> np.ndarray:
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
    pairs: np.ndarray = np.sum(osc & (lam.real > STABILITY_TOL * omega[:, None]), axis=1)
    return pairs


def is_stable(lam: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """No eigenvalue with ``Re > STABILITY_TOL omega``, (P,) bool."""
    stable: np.ndarray = np.all(lam.real <= STABILITY_TOL * omega[:, None], axis=1)
    return stable


def orbit_film_coefficients(
    bearing: Bearing,
    viscosity: float,
    eps: npt.ArrayLike,
    frame: npt.ArrayLike,
    spin: npt.ArrayLike,
) -> tuple[np.ndarray, np.ndarray]:
    """Film stiffness and damping (P, 2, 2) [N/m, N s/m] of one bearing on circular orbits.

    State: journal at ``(eps C, 0)`` relative to its sleeve, velocity ``(0, frame eps C)``,
    spin ``spin`` [rad/s] (arrays (P,), broadcast); the orbit at any other phase gives the same
    eigenvalues (rotation covariance of the film and isotropy of the structure).
    ``F ~ F0 - K dz - D dz'`` by :func:`rjcalc.film.film_coefficients` (the one linearisation).
    """
    c = bearing.radial_clearance
    eps, frame, spin = (np.asarray(v, float) for v in np.broadcast_arrays(eps, frame, spin))
    zero = np.zeros_like(eps)
    return film_coefficients(bearing, viscosity, eps * c, zero, zero, frame * eps * c, spin)


def rotating_frame_matrix(
    structure: tuple[np.ndarray, np.ndarray, np.ndarray],
    layout: Layout,
    count: int,
    film_stiffness: np.ndarray,
    film_damping: np.ndarray,
    frame: npt.ArrayLike,
) -> np.ndarray:
    """State matrix (P, d, d) of the linearisation in the frame turning at ``frame`` [rad/s].

    structure: isotropic ``(M, C, K)`` (N, N) per complex coordinate (``M`` diagonal); layout:
    where the journal and sleeve sit (:attr:`~rjcalc.model.Layout.selection` ``B``); count:
    ``n`` bearings; film_stiffness, film_damping (P, 2, 2): ``K_f``, ``D_f`` of one bearing at
    the orbit; frame (P,). With ``z = u e^{i frame t}`` (real form, ``i -> J``) the perturbation
    obeys::

        M u'' + (C + 2 frame M J + n B^T D_f B) u'
              + (K + frame C J - frame^2 M + n B^T (K_f + frame D_f J) B) u = 0,

    reduced to first order by :func:`rjcalc.linear.reduction.first_order_matrix` (massless
    coordinates solved for their velocities): ``y = [u (2N), u'_massive]``.
    """
    mass, damping, stiffness = structure
    select = layout.selection  # (2, 2N)
    frame = np.broadcast_to(np.asarray(frame, float), film_stiffness.shape[:1])[:, None, None]
    m2 = np.kron(mass, np.eye(2))
    c_eff = np.kron(damping, np.eye(2)) + 2.0 * frame * np.kron(mass, _J)
    c_eff = c_eff + count * select.T @ film_damping @ select
    k_eff = np.kron(stiffness, np.eye(2)) + frame * np.kron(damping, _J) - frame**2 * m2
    k_eff = k_eff + count * select.T @ (film_stiffness + frame * film_damping @ _J) @ select
    return first_order_matrix(m2, c_eff, k_eff)


def rotating_state_matrix(
    system: System, eps: npt.ArrayLike, frame: npt.ArrayLike, spin: npt.ArrayLike
) -> np.ndarray:
    """:func:`rotating_frame_matrix` of ``system`` on circular orbits at ``eps`` (P,) turning at
    ``frame`` [rad/s] with spin ``spin`` [rad/s] (film by :func:`orbit_film_coefficients`)."""
    k_f, d_f = orbit_film_coefficients(system.bearing, system.viscosity, eps, frame, spin)
    return rotating_frame_matrix(
        system.structure,
        system.layout,
        system.n_bearings,
        k_f,
        d_f,
        np.broadcast_to(frame, np.shape(eps)),
    )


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
