"""Hill's method on constant-coefficient systems, whose Floquet exponents are known exactly."""

import numpy as np
from numpy.testing import assert_allclose

from rjcalc.hbm.aft import FourierBasis
from rjcalc.hbm.hill import floquet_exponents, hill_eigenvalues, spectral_centroid


def hill_matrices(mass, damping, stiffness, basis: FourierBasis, omega: float):
    """Hill's J0, J1, J2 (rjcalc.hill docstring) of ``M y'' + C y' + K y = 0`` seen as a
    periodic system of period 2 pi/omega, assembled here from the formulas."""
    eye, d = np.eye(basis.size), basis.derivative
    j0 = np.kron(eye, stiffness) + omega * np.kron(d, damping) + omega**2 * np.kron(d @ d, mass)
    j1 = 2 * omega * np.kron(d, mass) + np.kron(eye, damping)
    return j0, j1, np.kron(eye, mass)


def test_oscillator_exponents_and_their_copies():
    # m y'' + c y' + k y = 0: exponents are the roots of m l^2 + c l + k; Hill's full spectrum
    # is those roots shifted by i k omega, |k| <= H, each once. Rounding-level tolerances.
    m, c, k, omega = 2.0, 3.0, 500.0, 40.0
    basis = FourierBasis(3, 16)
    mats = hill_matrices(*(np.array([[x]]) for x in (m, c, k)), basis, omega)
    roots = np.roots([m, c, k])
    exps = floquet_exponents(*mats, basis, 1)
    assert_allclose(np.sort_complex(exps), np.sort_complex(roots), rtol=1e-12)
    values, _ = hill_eigenvalues(*mats)
    shifts = 1j * omega * np.arange(-3, 4)
    expected = (roots[:, None] + shifts[None, :]).ravel()

    def by_imag(z):  # all real parts are equal: order by the imaginary part
        return z[np.argsort(z.imag)]

    assert_allclose(by_imag(values), by_imag(expected), rtol=1e-11, atol=1e-9)


def test_massless_coordinate_gives_first_order_exponents():
    # Coordinate 2 massless (a damper-spring chain): det(l^2 M + l C + K) is a cubic; its
    # roots (numpy.roots on the polynomial written out here) are the exponents.
    m, c1, c2, k1, k2, omega = 1.0, 0.5, 2.0, 100.0, 50.0, 30.0
    mass = np.diag([m, 0.0])
    damping = np.array([[c1, 0.0], [0.0, c2]])
    stiffness = np.array([[k1 + k2, -k2], [-k2, k2]])
    # det = (m l^2 + c1 l + k1 + k2)(c2 l + k2) - k2^2
    poly = np.polysub(np.polymul([m, c1, k1 + k2], [c2, k2]), [k2**2])
    basis = FourierBasis(2, 16)
    exps = floquet_exponents(*hill_matrices(mass, damping, stiffness, basis, omega), basis, 2)
    assert_allclose(np.sort_complex(exps), np.sort_complex(np.roots(poly)), rtol=1e-11)


def test_centroid_of_pure_exponentials():
    # p(tau) = e^{i k tau} (a_k = 1, b_k = i) has centroid +k; its conjugate -k; a constant 0.
    basis = FourierBasis(3, 16)
    vectors = np.zeros((basis.size, 3), complex)
    vectors[3, 0], vectors[4, 0] = 1.0, 1j  # k = 2
    vectors[3, 1], vectors[4, 1] = 1.0, -1j  # k = -2
    vectors[0, 2] = 1.0
    assert_allclose(spectral_centroid(vectors, basis, 1), [2.0, -2.0, 0.0], atol=1e-15)
