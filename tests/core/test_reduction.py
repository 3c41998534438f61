"""The one reduction of massless rows (rjcalc.linear.reduction) against the descriptor pencil."""

import numpy as np
import scipy.linalg
from numpy.testing import assert_allclose

from rjcalc.linear.reduction import first_order_matrix


def _random_system(seed: int, n: int, massless: list[int]):
    rng = np.random.default_rng(seed)
    mass = np.diag(rng.uniform(1.0, 5.0, n))
    mass[massless, massless] = 0.0
    damping = rng.normal(size=(n, n)) + 5.0 * np.eye(n)  # non-symmetric (film, gyroscopic)
    stiffness = rng.normal(size=(n, n)) * 10.0 + 50.0 * np.eye(n)
    return mass, damping, stiffness


def test_first_order_matrix_matches_descriptor_pencil():
    # E x' = F x, x = [q, v], E = diag(I, M) (singular), F = [[0, I], [-K, -C]]: finite
    # generalised eigenvalues by scipy.linalg.eig(F, E) (QZ, an independent method) equal the
    # reduced matrix's eigenvalues; one infinite eigenvalue per massless coordinate. Both
    # backward stable on well-conditioned random data: rtol 1e-9.
    for seed, massless in [(0, []), (1, [2]), (2, [1, 4]), (3, [0, 1, 2])]:
        n = 6
        mass, damping, stiffness = _random_system(seed, n, massless)
        reduced = np.linalg.eigvals(first_order_matrix(mass, damping[None], stiffness[None]))[0]
        pencil_f = np.block([[np.zeros((n, n)), np.eye(n)], [-stiffness, -damping]])
        pencil_e = scipy.linalg.block_diag(np.eye(n), mass)
        alpha, beta = scipy.linalg.eig(pencil_f, pencil_e, right=False, homogeneous_eigvals=True)
        finite = np.abs(beta) > 1e-12 * np.abs(alpha)
        reference = alpha[finite] / beta[finite]
        assert (~finite).sum() == len(massless)
        assert reduced.size == reference.size == 2 * n - len(massless)
        nearest = reduced[np.argmin(np.abs(reduced[:, None] - reference[None]), axis=0)]
        assert_allclose(nearest, reference, rtol=1e-9, atol=1e-9 * np.abs(reference).max())


def test_first_order_matrix_is_vectorised():
    mass, damping, stiffness = _random_system(5, 4, [3])
    stack_c = np.stack([damping, 2.0 * damping])
    stack_k = np.stack([stiffness, 0.5 * stiffness])
    both = first_order_matrix(mass, stack_c, stack_k)
    for i in range(2):
        one = first_order_matrix(mass, stack_c[i : i + 1], stack_k[i : i + 1])[0]
        assert_allclose(both[i], one, rtol=1e-14, atol=1e-14)
