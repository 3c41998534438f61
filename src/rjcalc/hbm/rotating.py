"""Harmonic balance of a self-excited orbit in the frame turning with the spin (autonomous).

A vertical rotor (no static load, isotropic structure) is autonomous in the frame turning at
the spin ``omega``: with ``z = u e^{i omega t}`` (real form: ``i -> J``, the turn by +90°) the
equations of motion of :mod:`rjcalc.model` become (docs/methods.md, "whirl with unbalance")::

    M u'' + (C + 2 omega M J) u' + (K + omega C J - omega^2 M) u
        = T_g F(T_r u, T_r u' + omega J T_r u, omega) + m e_u omega^2 e_x(disk),

because the film force is rotation-covariant, ``F(R z, R z') = R F(z, z')``, and the unbalance
force is fixed in this frame. The synchronous unbalance orbit is an equilibrium of it; where
that equilibrium is unstable the machine settles on a periodic orbit of this autonomous
system: whirl plus the unbalance orbit, of unknown frequency ``Omega`` in this frame (its
harmonic ``k`` is seen in the fixed frame at ``omega + k Omega``). Without unbalance it is the
free circular whirl, ``u = Z e^{-i Omega t}``, ``Omega = omega - lambda``
(:mod:`rjcalc.characteristic.whirl`): the families are connected as ``e_u -> 0``.

Harmonic balance with an unknown frequency (Krack & Gross, *Harmonic Balance for Nonlinear
Vibration Problems*, Springer 2019, §2.4 "autonomous systems"; Seydel 2010, §7.1): ``u`` as a
Fourier series in ``tau = Omega t`` (:mod:`.aft`), coefficients ``X`` harmonic-major, and::

    R(X, Omega, omega) = S X - T_g F_hat(X) - f_u,
    S = I ⊗ K_r + Omega (D ⊗ C_r) + Omega^2 (D^2 ⊗ M),
    K_r = K + omega C J - omega^2 M,   C_r = C + 2 omega M J,

``F_hat`` by AFT in the turning frame (:func:`.aft.film_harmonics`), ``f_u`` on harmonic 0.
The orbit is free under a shift of time, so one phase condition closes the system: the sine
coefficient of harmonic 1 of the journal's relative ``x`` is zero. Unknowns ``[X / C, Omega /
omega_ref]``; the residual is scaled by a reference force. Every derivative is exact:
``dF_hat/dOmega`` through the velocity samples, and ``dF_hat/domega = (F_hat - Omega
dF_hat/dOmega)/omega`` because every film model is positively homogeneous of degree 1 in
(velocity, spin), so ``F_hat`` is in ``(Omega, omega)`` at fixed ``X``.

Stability by Hill's method (:mod:`.hill`) with base frequency ``Omega`` in the turning frame;
the phase mode (the exponent ``0``, neutral by time-shift invariance) is dropped.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from ..model import System
from .aft import (
    FourierBasis,
    carried_harmonics,
    film_harmonics,
    lift_to_coordinates,
    orbit_measures,
)
from .balance import AutonomousLayout, Residual
from .hill import floquet_exponents

_J = np.array([[0.0, -1.0], [1.0, 0.0]])  # multiplication by i in real form (x, y)

_Float = npt.NDArray[np.float64]


@dataclass(frozen=True)
class RotatingBalance(AutonomousLayout):
    """The autonomous harmonic-balance problem of ``system`` in the frame turning with the
    spin (module docstring), on ``basis``; residual in units of ``reference_force`` [N];
    unknowns ``[X / C (P 2N,), Omega / omega_ref]``."""

    system: System
    basis: FourierBasis
    reference_force: float
    omega_ref: float

    #: The adaptive truncation's limit (harmonics).
    most_harmonics: ClassVar[int] = 12
    #: Harmonics of the Hill matrix that decides stability (at most).
    hill_harmonics: ClassVar[int] = 6

    @cached_property
    def _operators(self) -> dict[str, _Float]:
        mass, damping, stiffness = self.system.real_structure
        turn = np.kron(np.eye(self.system.layout.n_coords), _J)
        eye_p, d = np.eye(self.basis.size), self.basis.derivative
        unbalance = np.zeros((self.basis.size, self.n_coords))
        unbalance[0, 2 * self.system.layout.disk] = (
            self.system.rotor.mass * self.system.rotor.unbalance
        )
        n = self.n_coords
        rel = self.system.relative(np.eye(n))  # T_r (2, 2N)
        phase = np.zeros((self.basis.size, n))
        phase[2] = rel[0]  # b_1 of the relative x coordinate
        return {
            "k": np.kron(eye_p, stiffness),
            "c_turn": np.kron(eye_p, damping @ turn),
            "m": np.kron(eye_p, mass),
            "d_c": np.kron(d, damping),
            "d_m_turn": np.kron(d, mass @ turn),
            "d2_m": np.kron(d @ d, mass),
            "d_m": np.kron(d, mass),
            "damping": np.kron(eye_p, damping),
            "m_turn": np.kron(eye_p, mass @ turn),
            "unbalance": unbalance.ravel(),  # times omega^2 [N]
            "phase": phase.ravel(),
            "rel": rel,
            "gen": self.system.film_to_coordinates(np.eye(2)),  # T_g (2N, 2)
        }

    @property
    def phase_row(self) -> _Float:
        """The phase condition's row on the orbit coefficients (P 2N,): ``b_1`` of the
        journal's relative ``x``."""
        return self._operators["phase"]

    @property
    def whirl_row(self) -> _Float:
        """The row (P 2N,) picking ``a_1`` of the journal's relative ``x``: with the phase
        condition, the signed size of the whirl (it changes sign only through zero, where the
        family meets the synchronous orbit)."""
        return np.roll(self.phase_row, -self.n_coords)

    def split(self, u: _Float) -> tuple[_Float, float]:
        """``(X / C (P 2N,), Omega [rad/s])`` of an unknown vector."""
        return u[: self.n_harmonic], float(u[-1]) * self.omega_ref

    def relative_coefficients(self, x: _Float) -> _Float:
        """Fourier coefficients (P, 2) of journal minus sleeve [m] from ``X / C`` (P 2N,)."""
        coeffs = x.reshape(self.basis.size, self.n_coords)
        return self.clearance * coeffs @ self._operators["rel"].T

    def max_eccentricity(self, u: _Float) -> float:
        """Largest eccentricity ratio over the AFT samples of the orbit ``u``."""
        z = self.basis.synthesis @ self.relative_coefficients(self.split(u)[0])
        return float(np.max(np.hypot(z[:, 0], z[:, 1]))) / self.clearance

    def structure(self, frequency: float, omega: float) -> _Float:
        """``S`` (P 2N, P 2N) [N/m] at orbit frequency ``frequency`` and spin ``omega``."""
        ops = self._operators
        k_r = ops["k"] + omega * ops["c_turn"] - omega**2 * ops["m"]
        c_r = ops["d_c"] + 2.0 * omega * ops["d_m_turn"]
        s: _Float = k_r + frequency * c_r + frequency**2 * ops["d2_m"]
        return s

    def _film(
        self, x: _Float, frequency: float, omega: float
    ) -> tuple[_Float, _Float, _Float, _Float]:
        """Film term by AFT in the turning frame: ``T_g F_hat`` (P 2N,) [N], its Jacobian
        (P 2N, P 2N) [N/m] with respect to ``X``, the projected velocity Jacobian [N s/m]
        (Hill's ``J1``) in relative coordinates (q, i, j, p) (lifted by :meth:`_lift` where
        Hill's method needs it) and ``T_g dF_hat/dOmega`` (P 2N,) [N s]."""
        bearing, viscosity = self.system.bearing, self.system.viscosity
        zh = self.relative_coefficients(x)
        f_hat, j_disp, j_v = film_harmonics(
            bearing, viscosity, self.basis, zh, frequency, omega, frame=omega
        )
        gen = self._operators["gen"]
        # d F_hat / d Omega = <dF/dv (dz/dtau)>: the velocity Jacobian on D zh
        df_dfreq = np.einsum("qijp,pj->qi", j_v @ self.basis.derivative, zh)
        return (
            (f_hat @ gen.T).ravel(),
            self._lift(j_disp),
            j_v,
            (df_dfreq @ gen.T).ravel(),
        )

    def _lift(self, j4: _Float) -> _Float:
        """Film Jacobian (q, i, j, p) in relative coordinates -> (P 2N, P 2N) in ``q``."""
        ops = self._operators
        return lift_to_coordinates(j4, ops["gen"], ops["rel"])

    def residual(self, u: _Float, omega: float) -> Residual:
        """``R`` (P 2N + 1,), ``dR/du`` (square) and ``dR/domega`` [s] of the scaled problem:
        harmonic balance (module docstring) and the phase condition (last row)."""
        ops = self._operators
        x, frequency = self.split(u)
        c = self.clearance
        big_x = c * x
        f_film, j_film, _, df_dfreq = self._film(x, frequency, omega)
        s = self.structure(frequency, omega)
        r = s @ big_x - f_film - omega**2 * ops["unbalance"]
        dr_dfreq = (ops["d_c"] + 2.0 * omega * ops["d_m_turn"]) @ big_x
        dr_dfreq += 2.0 * frequency * ops["d2_m"] @ big_x - df_dfreq
        ds_domega = ops["c_turn"] - 2.0 * omega * ops["m"] + 2.0 * frequency * ops["d_m_turn"]
        dr_domega = ds_domega @ big_x - (f_film - frequency * df_dfreq) / omega
        dr_domega -= 2.0 * omega * ops["unbalance"]
        scale = 1.0 / self.reference_force
        n = self.n_harmonic
        jac = np.zeros((n + 1, n + 1))
        jac[:n, :n] = (s - j_film) * (c * scale)
        jac[:n, n] = dr_dfreq * (self.omega_ref * scale)
        jac[n, :n] = ops["phase"]
        residual = np.append(r * scale, ops["phase"] @ x)
        return residual, jac, np.append(dr_domega * scale, 0.0)

    def floquet_exponents(self, u: _Float, omega: float) -> npt.NDArray[np.complex128]:
        """Floquet exponents [1/s] of the orbit ``u`` at spin ``omega`` by Hill's method in the
        turning frame, the phase mode dropped (the one member of the family ``i k Omega``
        nearest the imaginary axis)."""
        ops = self._operators
        x, frequency = self.split(u)
        _, j_film, j_vel, _ = self._film(x, frequency, omega)
        j0 = self.structure(frequency, omega) - j_film
        c_r = ops["damping"] + 2.0 * omega * ops["m_turn"]
        j1 = 2.0 * frequency * ops["d_m"] + c_r - self._lift(j_vel)
        exponents = np.asarray(
            floquet_exponents(j0, j1, ops["m"], self.basis, self.n_coords), complex
        )
        harmonic = exponents.imag / frequency
        off = np.abs(exponents.real) + frequency * np.abs(harmonic - np.round(harmonic))
        phase_mode = int(np.argmin(off))
        result: npt.NDArray[np.complex128] = np.delete(exponents, phase_mode)
        return result

    def measures(self, u: npt.NDArray[np.float64]) -> dict[str, _Float]:
        """Radii and eccentricity of orbits ``u`` (n, P 2N + 1) in the fixed frame: ``max
        |u(tau)|`` (:func:`.aft.orbit_measures` about the origin), arrays (n,)."""
        coeffs = u[:, : self.n_harmonic].reshape(-1, self.basis.size, self.n_coords)
        return orbit_measures(self.system, self.basis, coeffs * self.clearance, about_mean=False)

    def whirl_ratio(self, u: _Float, omega: float) -> float:
        """Fixed-frame frequency / spin of the orbit's strongest oscillating harmonic of the
        journal's relative motion: harmonic ``k`` of ``x + i y`` (``k = -H..H``, not 0) is seen
        at ``omega + k Omega`` in the fixed frame."""
        x, frequency = self.split(u)
        zh = self.relative_coefficients(x)
        a_x, b_x, a_y, b_y = zh[1::2, 0], zh[2::2, 0], zh[1::2, 1], zh[2::2, 1]
        plus = np.hypot(a_x + b_y, a_y - b_x)  # |2 c_{+k}|
        minus = np.hypot(a_x - b_y, a_y + b_x)  # |2 c_{-k}|
        k = np.arange(1, self.basis.harmonics + 1)
        orders = np.concatenate([k, -k])
        strongest = int(orders[int(np.argmax(np.concatenate([plus, minus])))])
        return (omega + strongest * frequency) / omega

    def oscillation(self, u: _Float) -> float:
        """Largest amplitude of the oscillating part of the journal's relative motion [x C]:
        0 on the synchronous orbit (the family ends there, at a Hopf point)."""
        zh = self.relative_coefficients(self.split(u)[0])
        z = self.basis.synthesis[:, 1:] @ zh[1:]
        return float(np.max(np.hypot(z[:, 0], z[:, 1]))) / self.clearance

    def checkable(self, u: _Float, omega: float) -> bool:
        """Every orbit may serve as a truncation check point."""
        return True

    def resized(self, basis: FourierBasis, u: _Float) -> tuple[RotatingBalance, _Float]:
        """The same problem on ``basis`` and ``u`` carried over (truncated or zero-padded)."""
        other = RotatingBalance(self.system, basis, self.reference_force, self.omega_ref)
        coeffs = u[: self.n_harmonic].reshape(self.basis.size, self.n_coords)
        return other, np.append(carried_harmonics(coeffs, basis.size).ravel(), u[-1])
