"""Stability of a harmonic-balance periodic orbit by Hill's method, with eigenvalue sorting.

A perturbation of the periodic orbit ``q*(t)`` is sought as ``y(t) = e^{lambda t} p(t)`` with
``p`` periodic and expanded on the same Fourier basis as the orbit. Substituting in the
linearised equations ``M y'' + C y' + K y = dF/dq y + dF/dq' y'`` and balancing harmonics gives
the quadratic Hill eigenproblem (von Groll & Ewins 2001, J. Sound Vib. 241; Lazarus & Thomas
2010, C. R. Mécanique 338, 510–517; Peletan et al. 2013, Nonlinear Dyn. 72, compare it with
Floquet's monodromy on rotor problems)::

    (J0 + lambda J1 + lambda^2 J2) p_hat = 0,
    J0 = dR/dX (the harmonic-balance Jacobian),
    J1 = 2 omega (D ⊗ M) + I ⊗ C - <dF/dq'>,       J2 = I ⊗ M,

with ``D`` the ``d/dtau`` matrix on coefficients and ``<dF/dq'>`` the Galerkin projection of the
film's velocity Jacobian. The ``P (2 n_mass + n_massless)`` eigenvalues (per real coordinate
with and without inertia) are the Floquet exponents repeated as ``lambda + i k omega``;
truncation spoils those whose eigenvectors sit on the highest harmonics. Of each family the one
whose eigenvector's spectrum is centred on harmonic 0 is kept (the symmetry criterion of
Lazarus & Thomas 2010; robust where the "smallest imaginary part" rule fails, e.g. oil whirl
at ``Im lambda ~ omega/2``).
The orbit is asymptotically stable when every kept exponent has a negative real part.
"""

from __future__ import annotations

from typing import cast

import numpy as np
import numpy.typing as npt

from .aft import FourierBasis

#: Eigenvectors centred within this many harmonics of 0 are family representatives (each
#: family ``lambda + i k omega`` has centroids spaced by one, so one member lies within 1/2).
CENTROID_WINDOW = 0.55


def hill_eigenvalues(
    j0: npt.NDArray[np.float64], j1: npt.NDArray[np.float64], j2: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.complex128 | np.float64], npt.NDArray[np.complex128]]:
    """All finite eigenvalues ``lambda`` (2 n_m + n_l,) and the displacement parts of their
    eigenvectors (n, 2 n_m + n_l) of ``(J0 + lambda J1 + lambda^2 J2) p = 0``, matrices (n, n).

    ``J2`` is diagonal (lumped masses); its ``n_m`` nonzero entries mark unknowns with inertia,
    the ``n_l`` others (massless journals) are first order. With ``v = lambda p_m`` and
    ``G = J1_ll^{-1}`` the pencil is reduced to the standard eigenproblem ``lambda x = A x``,
    ``x = [p_m, v, p_l]``::

        lambda p_l = -G (J0_lm p_m + J0_ll p_l + J1_lm v)
        lambda v   = -J2_mm^{-1} (J0_mm p_m + J0_ml p_l + J1_mm v + J1_ml lambda p_l)

    (no infinite eigenvalues, and a smaller matrix than the generalised companion form).
    Raises ``numpy.linalg.LinAlgError`` if ``J1_ll`` (the film damping seen by massless
    journals) is singular.
    """
    n = j0.shape[0]
    m = np.flatnonzero(np.diag(j2) != 0.0)
    ll = np.flatnonzero(np.diag(j2) == 0.0)
    g0 = np.linalg.solve(j1[np.ix_(ll, ll)], j0[ll])  # G J0_l.  (n_l, n)
    g1 = np.linalg.solve(j1[np.ix_(ll, ll)], j1[np.ix_(ll, m)])  # G J1_lm  (n_l, n_m)
    # rows m with lambda p_l substituted: J0_m. - J1_ml G J0_l.  and  J1_mm - J1_ml G J1_lm
    e0 = j0[m] - j1[np.ix_(m, ll)] @ g0
    e1 = j1[np.ix_(m, m)] - j1[np.ix_(m, ll)] @ g1
    inv_mass = 1.0 / np.diag(j2)[m]
    n_m, n_l = m.size, ll.size
    a = np.zeros((2 * n_m + n_l, 2 * n_m + n_l))
    a[:n_m, n_m : 2 * n_m] = np.eye(n_m)
    a[n_m : 2 * n_m, :n_m] = -inv_mass[:, None] * e0[:, m]
    a[n_m : 2 * n_m, n_m : 2 * n_m] = -inv_mass[:, None] * e1
    a[n_m : 2 * n_m, 2 * n_m :] = -inv_mass[:, None] * e0[:, ll]
    a[2 * n_m :, :n_m] = -g0[:, m]
    a[2 * n_m :, n_m : 2 * n_m] = -g1
    a[2 * n_m :, 2 * n_m :] = -g0[:, ll]
    # eig gives a real array when every eigenvalue is real, else complex
    values: npt.NDArray[np.complex128 | np.float64]
    values, vectors = np.linalg.eig(a)
    disp = np.zeros((n, values.size), dtype=complex)
    disp[m] = vectors[:n_m]
    disp[ll] = vectors[2 * n_m :]
    return values, disp


def spectral_centroid(
    vectors: npt.NDArray[np.complex128], basis: FourierBasis, n_coords: int
) -> npt.NDArray[np.float64]:
    """Mean harmonic order of each eigenvector in complex-exponential form, (m,).

    ``vectors`` (P n_coords, m) in the harmonic-major order of the orbit's coefficients. With
    ``(a_k, b_k)`` the complex cos/sin parts, ``c_{+k} = (a_k - i b_k)/2``,
    ``c_{-k} = (a_k + i b_k)/2``; the centroid is ``sum k |c_k|^2 / sum |c_k|^2``, ``k = -H..H``.
    """
    p = vectors.reshape(basis.size, n_coords, -1)
    a, b = p[1::2], p[2::2]  # (H, n_coords, m)
    w_plus = np.sum(np.abs(a - 1j * b) ** 2, axis=1) / 4.0
    w_minus = np.sum(np.abs(a + 1j * b) ** 2, axis=1) / 4.0
    k = np.arange(1, basis.harmonics + 1)[:, None]
    total = np.sum(np.abs(p[0]) ** 2, axis=0) + np.sum(w_plus + w_minus, axis=0)
    return cast(
        "npt.NDArray[np.float64]", np.sum(k * (w_plus - w_minus), axis=0) / total
    )  # sum(axis) is Any


def floquet_exponents(
    j0: npt.NDArray[np.float64],
    j1: npt.NDArray[np.float64],
    j2: npt.NDArray[np.float64],
    basis: FourierBasis,
    n_coords: int,
) -> npt.NDArray[np.complex128 | np.float64]:
    """The Floquet exponents [1/s] of a periodic orbit, sorted out of Hill's eigenvalues.

    ``j0, j1, j2`` (P n_coords, P n_coords): the Hill matrices of the module docstring (any
    common row scaling). Returns (m,) complex, ordered by ``|centroid|``: every eigenvalue
    whose eigenvector's spectral centroid lies within ``CENTROID_WINDOW`` of harmonic 0, and
    at least the ``(2 n_m + n_l) / P`` most centred ones (Lazarus & Thomas 2010). The window
    is used rather than a fixed count because a mode much faster than the spin (a light
    journal on a stiff film, ``|lambda| >> H omega``) is not resolved by ``H`` harmonics: it
    shows as several real eigenvalues, each with a symmetric (centroid 0) eigenvector, that
    would crowd a fixed count; they lie deep in the stable half-plane, so keeping them does
    not change the stability verdict, while dropping a slow whirl mode would.
    """
    values, vectors = hill_eigenvalues(j0, j1, j2)
    centroid = np.abs(spectral_centroid(vectors, basis, n_coords))
    order = np.argsort(centroid, kind="stable")
    count = max(values.size // basis.size, int(np.sum(centroid <= CENTROID_WINDOW)))
    return values[order[:count]]
