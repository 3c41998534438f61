"""Time integration of the full nonlinear equations of motion (DESIGN.md §1, §4 "Transient").

The equations of :mod:`rjcalc.model` in real coordinates ``q`` (2N,), first-order form::

    M q'' + C q' + K q = n R^T F(R q, R q', omega) + g + f_u(t)

``R`` (2, 2N) picks the journal minus its sleeve (:meth:`System.relative`), ``F`` is the film
force of one bearing (:func:`rjcalc.film.film_force`), ``g`` the weight and ``f_u`` the
unbalance. ``M`` is diagonal. The state is ``y = [q, v_m]``: all positions and the velocities of
the coordinates that carry mass.

Massless journals (flexible shaft, ``journal_mass == 0``) make the journal rows algebraic,
``K_j q = n F(R q, R q', omega)``: the shaft force fixes the film force and so the journal
velocity. At every evaluation the relative velocity ``u = R q'`` is solved from
``F(R q, u, omega) = K_j q / n`` by Newton's method with a forward-difference velocity Jacobian,
warm-started from the previous solution (and its Jacobian); the film force itself is then
``K_j q / n``, no further evaluation. The full-film forces are affine in ``u`` (one step is
exact); the half-film forces are continuously differentiable in ``u`` (the pressure vanishes at
the moving film boundary, so the boundary terms of the derivative drop out) and positively
homogeneous of degree 1 in ``(u, eps omega)``: Newton converges in a few steps.

Integration uses the SciPy ODE solver classes (``LSODA``, ``Radau``, ``BDF``, ``DOP853``) stepped
one step at a time, so a run that approaches the bearing wall keeps what it computed: each step's
end is checked against ``film.ECCENTRICITY_LIMIT`` (the crossing located on the dense output, as
a terminal event). A trial stage that reaches the wall (the film raises
:class:`~rjcalc.errors.ContactError`) is an over-long step, not yet a contact: the solver restarts
from the last accepted state with a smaller step, and only when that step has shrunk to nothing
does the run stop. Both stops give ``regime = "near_contact"``.

Public entry points: :func:`simulate` (one speed: series, steady amplitudes, spectrum, regime),
:func:`sweep` (quasi-static run-up/run-down, each speed from the previous end state) and
:func:`ramp` (a true run-up/run-down, speed linear in time).

References: Hairer & Wanner, *Solving ODEs II* (1996), §VI.1 (index-1 algebraic rows solved for
the fast variable); Childs, *Turbomachinery Rotordynamics* (1993), §3 (film forces).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import integrate, optimize

from .equilibrium import static_equilibrium
from .errors import ContactError, ConvergenceError, InputError
from .film import ECCENTRICITY_LIMIT, film_force
from .model import System
from .spectrum import (
    Spectrum,
    harmonic_mask,
    nonperiodic_trend,
    orbit_amplitude,
    orbit_change,
    orbit_spectrum,
)

#: Solver classes offered by :func:`simulate` (scipy.integrate).
METHODS = {
    "LSODA": integrate.LSODA,
    "Radau": integrate.Radau,
    "BDF": integrate.BDF,
    "DOP853": integrate.DOP853,
}
_STIFF = ("LSODA", "Radau", "BDF")  # solvers that use a Jacobian
REGIMES = ("synchronous", "self_excited", "near_contact")
#: Whirl below this fraction of spin counts as sub-synchronous.
SUBSYNCHRONOUS_RATIO = 0.9
#: Half-width of the band around each spin harmonic k*omega counted as synchronous [x spin].
HARMONIC_BAND = 0.05
#: A run is self-excited when more than this share of the orbit's energy is non-synchronous ...
SELF_EXCITED_SHARE = 0.05
#: ... and the non-synchronous rms amplitude exceeds this fraction of the radial clearance.
SELF_EXCITED_AMPLITUDE = 1e-3
#: ... and it is sustained: its rms over the second half of the window is at least this share
#: of the first half's (a decaying start transient is not a self-excited regime).
SUSTAINED_RATIO = 0.95
#: Offset of the default starting point of a vertical rotor from the centre [x clearance].
VERTICAL_START_OFFSET = 0.01
_NEWTON_VELOCITY_TOL = 1e-10  # massless journal velocity tolerance [x C omega]
_NEWTON_MAX_ITER = 30
_NEWTON_MIN_RATE = 0.01  # floor of the remembered contraction rate (FD Jacobian error)
_CONTACT_RETRY_FACTOR = 0.1  # first step after a trial stage touched the wall [x last step]
_CONTACT_MIN_STEP = 1e-7  # below this step [revolutions] a wall contact is taken as real
_VELOCITY_STEP = 1e-7  # forward-difference step of the velocity Jacobian [x C omega]
_JACOBIAN_STEP = 1e-6  # central-difference step of the film Jacobian [x C, x C omega]


# --- the equations of motion ---------------------------------------------------------------------


class Equations:
    """First-order equations of motion of ``system`` at spin ``omega + acceleration * t``.

    ``omega`` [rad/s], ``acceleration`` [rad/s^2] (0: constant speed). ``rhs(t, y)`` and
    ``jacobian(t, y)`` for ``y = [q, v_m]`` (2N + 2N_m,), see the module docstring.
    ``full_state(t, y)`` returns ``[q, q']`` (4N,) with the massless velocities solved.
    """

    def __init__(self, system: System, omega: float, acceleration: float = 0.0) -> None:
        self.system = system
        self.omega = float(omega)
        self.acceleration = float(acceleration)
        mass, self.damping, self.stiffness = system.real_structure
        self.n_real = system.layout.n_real
        self.massive = np.repeat(system.massive, 2)
        self.inverse_mass = 1.0 / np.diag(mass)[self.massive]
        self.selector = system.relative(np.eye(self.n_real))  # R, (2, 2N)
        self.gravity = system.gravity_force()
        self.nfev = 0
        self.njev = 0
        self._velocity_guess = np.zeros(2)
        self._velocity_jacobian: np.ndarray | None = None
        self._newton_rate = 1.0  # contraction rate of the last solve (1: unknown)
        massless = ~self.massive
        if np.any(massless):
            if np.any(self.damping[massless]):
                raise InputError("rotor.journal_mass", "a massless coordinate must be undamped")
            self._shaft_rows = self.stiffness[massless] / system.n_bearings  # (2, 2N)

    @property
    def n_state(self) -> int:
        return self.n_real + int(np.count_nonzero(self.massive))

    def spin(self, t: float) -> float:
        """Spin speed [rad/s] at time ``t`` [s]."""
        return self.omega + self.acceleration * t

    def unbalance(self, t: float) -> np.ndarray:
        """Unbalance force (2N,) [N] at ``t``: the disk's mass centre ``z_d + e_u e^{i theta}``,
        ``theta = omega t + acceleration t^2 / 2``, moves the disk with
        ``m e_u (theta'^2 - i theta'') e^{i theta}``, i.e. ``m e_u (theta'^2 (cos, sin) theta +
        theta'' (sin, -cos) theta)`` (an accelerating unbalance lags: its reaction pulls the disk
        backwards); at constant speed ``m e_u omega^2 (cos, sin) omega t``."""
        theta = (self.omega + 0.5 * self.acceleration * t) * t
        rate2, accel = self.spin(t) ** 2, self.acceleration
        c, s = math.cos(theta), math.sin(theta)
        force = np.zeros(self.n_real)
        d = self.system.layout.disk
        me = self.system.rotor.mass * self.system.rotor.unbalance
        force[2 * d] = me * (rate2 * c + accel * s)
        force[2 * d + 1] = me * (rate2 * s - accel * c)
        return force

    def film(self, rel: np.ndarray, rel_velocity: np.ndarray, spin: float) -> np.ndarray:
        """Film force (2, ...) [N] of one bearing at relative state ``rel``, ``rel_velocity``."""
        fx, fy = film_force(
            self.system.bearing,
            self.system.viscosity,
            rel[0],
            rel[1],
            rel_velocity[0],
            rel_velocity[1],
            spin,
        )
        return np.array([fx, fy])

    def velocities(self, q: np.ndarray, v_massive: np.ndarray, spin: float) -> np.ndarray:
        """All velocities ``q'`` (2N,) from the massive ones, solving the massless rows."""
        v = np.zeros(self.n_real)
        v[self.massive] = v_massive
        if np.all(self.massive):
            return v
        # only the journal can be massless; its sleeve velocity is known
        minus_sleeve_velocity = self.selector @ v  # journal entries still 0
        rel_velocity = self._solve_film_velocity(self.selector @ q, self._shaft_rows @ q, spin)
        v[~self.massive] = rel_velocity - minus_sleeve_velocity
        return v

    def _solve_film_velocity(self, rel: np.ndarray, target: np.ndarray, spin: float) -> np.ndarray:
        """Relative velocity ``u`` (2,) [m/s] with ``F(rel, u, omega) = target`` (Newton).

        Warm-started from the previous solution: the first step uses that solve's velocity
        Jacobian ``dF/du`` (one film evaluation), later steps a fresh forward-difference one
        (one vectorised evaluation of three points). Stops when the step, or the error left
        after it estimated from the contraction rate ``rho`` as ``|step| rho / (1 - rho)``
        (Hairer & Wanner 1996, §IV.8, eq. (8.10)), is below ``_NEWTON_VELOCITY_TOL * C omega``;
        the first step uses the rate of the previous solve.
        """
        scale = self.system.bearing.radial_clearance * max(spin, 1.0)
        h = _VELOCITY_STEP * scale
        tol = _NEWTON_VELOCITY_TOL * scale
        u = self._velocity_guess.copy()
        jac = self._velocity_jacobian
        rate, previous = self._newton_rate, math.inf
        for iteration in range(_NEWTON_MAX_ITER):
            if jac is None:
                probes = u[:, None] + np.array([[0.0, h, 0.0], [0.0, 0.0, h]])
                forces = self.film(np.repeat(rel[:, None], 3, axis=1), probes, spin)
                jac = (forces[:, 1:] - forces[:, :1]) / h
                force = forces[:, 0]
            else:
                force = self.film(rel, u, spin)
            try:
                step = np.linalg.solve(jac, target - force)
            except np.linalg.LinAlgError as exc:
                raise ConvergenceError("massless journal: singular film velocity Jacobian") from exc
            u = u + step
            size = float(np.max(np.abs(step)))
            if iteration > 0:
                rate = size / previous
            if size <= tol or (rate < 1.0 and size * rate / (1.0 - rate) <= tol):
                self._velocity_guess, self._velocity_jacobian = u, jac
                self._newton_rate = max(rate, _NEWTON_MIN_RATE) if iteration > 0 else rate
                return u
            previous, jac = size, None
        raise ConvergenceError("massless journal: film velocity Newton iteration did not converge")

    def generalised_force(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Right-hand side ``n R^T F + g + f_u(t) - C v - K q`` (2N,) [N].

        With massless journals ``F = K_j q / n`` (their rows, solved by :meth:`velocities`).
        """
        if np.all(self.massive):
            film = self.film(self.selector @ q, self.selector @ v, self.spin(t))
        else:
            film = self._shaft_rows @ q
        n = self.system.n_bearings
        return (
            n * self.selector.T @ film
            + self.gravity
            + self.unbalance(t)
            - self.damping @ v
            - self.stiffness @ q
        )

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """``y' = [q', M_m^-1 f_m]`` (n_state,)."""
        self.nfev += 1
        q = y[: self.n_real]
        v = self.velocities(q, y[self.n_real :], self.spin(t))
        acceleration = self.inverse_mass * self.generalised_force(t, q, v)[self.massive]
        return np.concatenate([v, acceleration])

    def jacobian(self, t: float, y: np.ndarray) -> np.ndarray:
        """``dy'/dy`` (n_state, n_state) for systems without massless coordinates.

        Film part by central differences of the film force in the relative state (one vectorised
        call of 8 points); structure part exact: ``d a/dq = M^-1 (n R^T dF/dr R - K)``,
        ``d a/dv = M^-1 (n R^T dF/du R - C)``.
        """
        self.njev += 1
        nq = self.n_real
        q, v = y[:nq], y[nq:]
        c = self.system.bearing.radial_clearance
        spin = self.spin(t)
        steps = _JACOBIAN_STEP * np.array([c, c, c * spin, c * spin])
        base = np.concatenate([self.selector @ q, self.selector @ v])
        probes = base[:, None] + np.concatenate([np.diag(steps), -np.diag(steps)], axis=1)
        force = self.film(probes[:2], probes[2:], spin)
        d_film = (force[:, :4] - force[:, 4:]) / (2.0 * steps)  # (2, 4)
        n = self.system.n_bearings
        r = self.selector
        d_q = n * r.T @ d_film[:, :2] @ r - self.stiffness
        d_v = n * r.T @ d_film[:, 2:] @ r - self.damping
        jac = np.zeros((self.n_state, self.n_state))
        jac[:nq, nq:] = np.eye(nq)
        jac[nq:, :nq] = self.inverse_mass[:, None] * d_q
        jac[nq:, nq:] = self.inverse_mass[:, None] * d_v
        return jac

    def eccentricity(self, y: np.ndarray) -> np.ndarray:
        """Eccentricity ratio of ``y`` (n_state, ...) -> (...)."""
        rel = np.tensordot(self.selector, y[: self.n_real], axes=1)
        return np.hypot(rel[0], rel[1]) / self.system.bearing.radial_clearance

    def full_state(self, t: float, y: np.ndarray) -> np.ndarray:
        """``[q, q']`` (4N,) of state ``y`` at time ``t``."""
        q = y[: self.n_real]
        return np.concatenate([q, self.velocities(q, y[self.n_real :], self.spin(t))])

    def reduced_state(self, full: np.ndarray) -> np.ndarray:
        """``y`` (n_state,) from ``[q, q']`` (4N,): massless velocities dropped."""
        q, v = full[: self.n_real], full[self.n_real :]
        return np.concatenate([q, v[self.massive]])


# --- static equilibrium and starting states ------------------------------------------------------


def default_initial_state(system: System, omega: float) -> np.ndarray:
    """Starting state ``[q, q']`` (4N,): the static equilibrium at rest (horizontal), or every
    rotor coordinate offset by ``VERTICAL_START_OFFSET * C`` along +x at rest (vertical)."""
    n_real = system.layout.n_real
    q = static_equilibrium(system, omega)
    if system.orientation == "vertical":
        offset = VERTICAL_START_OFFSET * system.bearing.radial_clearance
        lay = system.layout
        for k in {lay.disk, lay.journal}:
            q[2 * k] = offset
    return np.concatenate([q, np.zeros(n_real)])


# --- results -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TransientResult:
    """One transient run at spin ``speed`` [rad/s]; all SI.

    Time series on the uniform output grid (``samples_per_revolution`` a revolution, plus the
    stopping point of a near-contact run): ``t`` (n,) [s]; ``rotor_xy``, ``journal_xy`` (2, n)
    [m]; ``support_xy`` (2, n) [m] or None (rigid supports); ``eccentricity_ratio`` (n,).

    Steady window = the last ``steady_revolutions`` revolutions integrated. ``*_amplitude`` [m]
    are ``max |z - mean z|`` over it (DESIGN §5; 0 for rigid supports), refined between samples
    by a parabola through the three samples around the maximum; ``max_eccentricity_ratio`` is
    the largest ``eps`` in it. ``spectrum`` is the disk orbit's (:mod:`rjcalc.spectrum`);
    ``dominant_frequency_ratio`` is its largest peak / spin (signed: < 0 backward whirl);
    ``whirl_frequency_ratio`` the largest non-synchronous peak / spin (0 when the
    non-synchronous content is below ``SELF_EXCITED_AMPLITUDE * C`` rms);
    ``subsynchronous_fraction`` the share of the spectral *energy* with ``|nu| < 0.9 omega``;
    ``nonsynchronous_fraction`` the share outside ``|nu - k omega| <= 0.05 omega`` (k integer);
    ``steady_change`` how far the disk orbit still changes over the window
    (:func:`~rjcalc.spectrum.orbit_change`, relative: ~1e-6 for a settled orbit).

    ``regime``: ``"near_contact"`` if the run stopped at ``eps = film.ECCENTRICITY_LIMIT`` (or a
    trial stage touched the wall); else ``"self_excited"`` if the non-synchronous share exceeds
    ``SELF_EXCITED_SHARE``, its rms amplitude ``SELF_EXCITED_AMPLITUDE * C``, and it is
    sustained (:func:`nonperiodic_trend` >= ``SUSTAINED_RATIO``); else ``"synchronous"`` (which
    then includes a start transient still dying out).

    ``final_state`` ``[q, q']`` (4N,) at ``final_time`` chains runs. ``status``: 0 end reached,
    1 stopped near contact, -1 solver failure; ``message``; ``nfev``, ``njev``, ``nsteps``.
    """

    speed: float
    t: np.ndarray
    rotor_xy: np.ndarray
    journal_xy: np.ndarray
    support_xy: np.ndarray | None
    eccentricity_ratio: np.ndarray
    rotor_amplitude: float
    journal_amplitude: float
    support_amplitude: float
    max_eccentricity_ratio: float
    spectrum: Spectrum
    dominant_frequency_ratio: float
    whirl_frequency_ratio: float
    subsynchronous_fraction: float
    nonsynchronous_fraction: float
    steady_change: float
    regime: str
    final_state: np.ndarray
    final_time: float
    status: int
    message: str
    nfev: int
    njev: int
    nsteps: int

    steady_start: float

    @property
    def success(self) -> bool:
        return self.status >= 0

    @property
    def steady(self) -> np.ndarray:
        """Boolean mask (n,) of the samples in the steady window."""
        return self.t >= self.steady_start


# --- integration ---------------------------------------------------------------------------------


@dataclass
class _Record:
    """What a run produced: samples ``y`` (n_state, n) at ``t`` (n,), the first ``n_uniform``
    of them on the uniform grid, and how it ended."""

    t: np.ndarray
    y: np.ndarray
    n_uniform: int
    status: int
    message: str
    nsteps: int


def _check_options(
    revolutions, steady_revolutions, samples_per_revolution, method, rtol, atol, max_step
):
    if method not in METHODS:
        raise InputError("method", f"must be one of {tuple(METHODS)}, got {method!r}")
    if not (isinstance(revolutions, int) and revolutions >= 1):
        raise InputError("revolutions", f"must be an integer >= 1, got {revolutions!r}")
    if not (isinstance(steady_revolutions, int) and 1 <= steady_revolutions <= revolutions):
        raise InputError("steady_revolutions", "must be an integer in [1, revolutions]")
    if not (isinstance(samples_per_revolution, int) and samples_per_revolution >= 8):
        raise InputError("samples_per_revolution", "must be an integer >= 8")
    if max_step is not None and not max_step > 0.0:
        raise InputError("max_step", f"must be > 0 [s], got {max_step!r}")
    for name, value in (("rtol", rtol), ("atol", atol)):
        if not (math.isfinite(value) and value > 0.0):
            raise InputError(name, f"must be a positive finite number, got {value!r}")


def _integrate(
    eq: Equations,
    y0: np.ndarray,
    grid: np.ndarray,
    period: float,
    method: str,
    solver_options: dict[str, Any],
) -> _Record:
    """Step ``method`` from ``grid[0]`` to ``grid[-1]``, sampling the dense output on ``grid``.

    Stops at ``eps = ECCENTRICITY_LIMIT`` (crossing located by Brent's method on the step's
    dense output: a terminal event). A trial stage that reaches the wall
    (:class:`ContactError`) restarts the solver from the last accepted state with a first step
    ``_CONTACT_RETRY_FACTOR`` times the last one; once that step falls below
    ``_CONTACT_MIN_STEP`` revolutions the run stops near contact.
    """
    solver = METHODS[method](eq.rhs, grid[0], y0, grid[-1], **solver_options)
    samples = np.empty((y0.size, grid.size))
    samples[:, 0] = y0
    filled, nsteps, last_step = 1, 0, period / 8.0
    while solver.status == "running":
        t_old, y_old = solver.t, solver.y.copy()
        try:
            message = solver.step()
        except ContactError as exc:
            last_step *= _CONTACT_RETRY_FACTOR
            if last_step < _CONTACT_MIN_STEP * period:
                return _Record(grid[:filled], samples[:, :filled], filled, 1, str(exc), nsteps)
            options = {**solver_options, "first_step": last_step}
            solver = METHODS[method](eq.rhs, t_old, y_old, grid[-1], **options)
            continue
        except ConvergenceError as exc:
            return _Record(grid[:filled], samples[:, :filled], filled, -1, str(exc), nsteps)
        nsteps += 1
        if solver.status == "failed":
            return _Record(grid[:filled], samples[:, :filled], filled, -1, str(message), nsteps)
        last_step = solver.t - t_old
        dense = solver.dense_output()
        t_new = solver.t
        contact = eq.eccentricity(solver.y) >= ECCENTRICITY_LIMIT
        if contact:
            t_new = optimize.brentq(
                lambda s, sol=dense: eq.eccentricity(sol(s)) - ECCENTRICITY_LIMIT,
                t_old,
                solver.t,
            )
        stop = int(np.searchsorted(grid, t_new, side="right"))
        if stop > filled:
            samples[:, filled:stop] = dense(grid[filled:stop])
            filled = stop
        if contact:
            t = np.append(grid[:filled], t_new)
            y = np.column_stack([samples[:, :filled], dense(t_new)])
            message = (
                f"eccentricity ratio reached {ECCENTRICITY_LIMIT} at t = {t_new:.6g} s: "
                "stopped near contact"
            )
            return _Record(t, y, filled, 1, message, nsteps)
    return _Record(grid[:filled], samples[:, :filled], filled, 0, "end of the run reached", nsteps)


def _initial_state(eq: Equations, initial_state: np.ndarray | None) -> np.ndarray:
    """Validated ``[q, q']`` (4N,) -> solver state ``y`` (n_state,)."""
    system = eq.system
    if initial_state is None:
        full = default_initial_state(system, eq.omega)
    else:
        full = np.asarray(initial_state, dtype=float)
        if full.shape != (2 * eq.n_real,) or not np.all(np.isfinite(full)):
            raise InputError("initial_state", f"must be {2 * eq.n_real} finite numbers [q, q']")
    y0 = eq.reduced_state(full)
    if eq.eccentricity(y0) >= ECCENTRICITY_LIMIT:
        raise InputError("initial_state", f"eccentricity ratio must be < {ECCENTRICITY_LIMIT}")
    return y0


def _solver_options(
    eq: Equations,
    method: str,
    rtol: float,
    atol: float,
    speed: float,
    period: float,
    max_step: float | None,
) -> dict[str, Any]:
    """``solve_ivp`` options: ``atol`` scaled by ``C`` (positions) and ``C speed`` (velocities),
    the largest step an eighth of ``period`` unless given, the semi-analytic Jacobian for the
    stiff methods when no journal is massless."""
    c = eq.system.bearing.radial_clearance
    n_massive = eq.n_state - eq.n_real
    options: dict[str, Any] = {
        "rtol": rtol,
        "atol": atol * c * np.concatenate([np.ones(eq.n_real), np.full(n_massive, speed)]),
        "max_step": period / 8.0 if max_step is None else max_step,
    }
    if method in _STIFF and n_massive == eq.n_real:
        options["jac"] = eq.jacobian
    return options


def simulate(
    system: System,
    speed: float,
    *,
    revolutions: int = 200,
    steady_revolutions: int | None = None,
    initial_state: np.ndarray | None = None,
    start_time: float = 0.0,
    rtol: float = 1e-6,
    atol: float = 1e-8,
    method: str = "BDF",
    samples_per_revolution: int = 64,
    max_step: float | None = None,
) -> TransientResult:
    """Integrate the nonlinear equations of motion of ``system`` at spin ``speed`` [rad/s].

    Parameters
    ----------
    revolutions, steady_revolutions : run length and steady (analysed) window, in revolutions;
        the window defaults to the last quarter of the run.
    initial_state : array_like (4N,), ``[q, q']`` [m, m/s]; default :func:`default_initial_state`
        (static equilibrium of a horizontal rotor, offset centre of a vertical one). Velocities
        of massless journals are ignored (the film fixes them).
    start_time : initial time [s] (sets the unbalance phase ``omega t``; chains runs).
    rtol, atol : solver tolerances; ``atol`` is relative to the clearance ``C`` for positions and
        to ``C * speed`` for velocities.
    method : one of :data:`METHODS`. Default BDF: the film damping makes the equations
        moderately stiff, and BDF was the steadiest in cost over the cases measured (LSODA can
        stay in its non-stiff mode at stability-limited steps). The stiff ones get the
        semi-analytic Jacobian (:meth:`Equations.jacobian`) unless a journal is massless (then
        the solver's own differences).
    samples_per_revolution : output (and spectrum) sampling of the uniform grid.
    max_step : largest solver step [s]; default an eighth of a revolution.

    Returns a :class:`TransientResult`; a run stopped near contact or by a solver failure is
    returned with its ``status`` and ``message``, not raised. A horizontal rotor whose static
    load needs ``eps`` beyond the limit gives a near-contact result with no samples.
    """
    if steady_revolutions is None and isinstance(revolutions, int):
        steady_revolutions = max(1, revolutions // 4)
    _check_options(
        revolutions, steady_revolutions, samples_per_revolution, method, rtol, atol, max_step
    )
    if not (math.isfinite(speed) and speed > 0.0):
        raise InputError("speed", f"must be a positive finite angular velocity, got {speed!r}")
    eq = Equations(system, speed)
    period = 2.0 * math.pi / speed
    try:
        y0 = _initial_state(eq, initial_state)
    except ContactError as exc:
        return _no_run(eq, start_time, str(exc))
    n_samples = revolutions * samples_per_revolution
    grid = start_time + period * np.arange(n_samples + 1) / samples_per_revolution
    options = _solver_options(eq, method, rtol, atol, speed, period, max_step)
    record = _integrate(eq, y0, grid, period, method, options)
    return _summarise(eq, record, samples_per_revolution, steady_revolutions)


def _no_run(eq: Equations, start_time: float, message: str) -> TransientResult:
    """Near-contact result of a run that could not start (no samples)."""
    empty = _Record(np.zeros(0), np.zeros((eq.n_state, 0)), 0, 1, message, 0)
    return _summarise(eq, empty, 8, 1, final=np.zeros(2 * eq.n_real), final_time=start_time)


def _summarise(
    eq: Equations,
    record: _Record,
    samples_per_revolution: int,
    steady_revolutions: int,
    final: np.ndarray | None = None,
    final_time: float | None = None,
) -> TransientResult:
    """Series, steady-window amplitudes, spectrum and regime of a run (see TransientResult)."""
    system, omega = eq.system, eq.omega
    lay = system.layout
    t, y = record.t, record.y
    window_length = steady_revolutions * samples_per_revolution
    uniform_start = max(record.n_uniform - window_length, 0)
    steady_start = float(t[uniform_start]) if t.size else 0.0
    steady = slice(uniform_start, None)  # with the stopping point of a near-contact run
    uniform = slice(uniform_start, record.n_uniform)

    def body(k: int | None) -> np.ndarray | None:
        return None if k is None else y[2 * k : 2 * k + 2]

    rotor, journal, support = body(lay.disk), body(lay.journal), body(lay.support)
    eps = eq.eccentricity(y)
    dt = 2.0 * math.pi / (omega * samples_per_revolution)
    spectrum = orbit_spectrum(rotor[0, uniform] + 1j * rotor[1, uniform], dt)
    synchronous = harmonic_mask(spectrum, omega, HARMONIC_BAND * omega)
    subsynchronous = np.abs(spectrum.frequency) < SUBSYNCHRONOUS_RATIO * omega
    nonsynchronous_fraction = spectrum.energy_share(~synchronous)
    whirl_present = (
        spectrum.tone_amplitude(~synchronous)
        > SELF_EXCITED_AMPLITUDE * system.bearing.radial_clearance
    )
    if record.status == 1:
        regime = "near_contact"
    elif (
        whirl_present
        and nonsynchronous_fraction > SELF_EXCITED_SHARE
        and nonperiodic_trend(rotor[:, uniform], samples_per_revolution) >= SUSTAINED_RATIO
    ):
        regime = "self_excited"
    else:
        regime = "synchronous"
    if final is None:
        final = eq.full_state(float(t[-1]), y[:, -1])
    return TransientResult(
        speed=omega,
        t=t,
        rotor_xy=rotor,
        journal_xy=journal,
        support_xy=support,
        eccentricity_ratio=eps,
        rotor_amplitude=orbit_amplitude(rotor[:, steady]),
        journal_amplitude=orbit_amplitude(journal[:, steady]),
        support_amplitude=0.0 if support is None else orbit_amplitude(support[:, steady]),
        max_eccentricity_ratio=float(eps[steady].max()) if eps.size else 0.0,
        spectrum=spectrum,
        dominant_frequency_ratio=spectrum.peak()[0] / omega,
        whirl_frequency_ratio=spectrum.peak(~synchronous)[0] / omega if whirl_present else 0.0,
        subsynchronous_fraction=spectrum.energy_share(subsynchronous),
        nonsynchronous_fraction=nonsynchronous_fraction,
        steady_change=orbit_change(rotor[:, uniform], samples_per_revolution),
        regime=regime,
        final_state=final,
        final_time=float(t[-1]) if final_time is None else final_time,
        status=record.status,
        message=record.message,
        nfev=eq.nfev,
        njev=eq.njev,
        nsteps=record.nsteps,
        steady_start=steady_start,
    )


# --- quasi-static run-up / run-down --------------------------------------------------------------


@dataclass(frozen=True)
class TransientSweep:
    """Quasi-static run-up or run-down by transient integration, one entry per speed.

    speed (n,) [rad/s] in integration order; ``rotor_amplitude``, ``journal_amplitude``,
    ``support_amplitude`` (n,) [m]; ``max_eccentricity_ratio``, ``dominant_frequency_ratio``,
    ``whirl_frequency_ratio``, ``subsynchronous_fraction``, ``steady_change`` (n,); ``regime``
    (n,) str and ``status`` (n,) int as in :class:`TransientResult`; ``direction``; ``nfev`` in
    total.
    """

    speed: np.ndarray
    rotor_amplitude: np.ndarray
    journal_amplitude: np.ndarray
    support_amplitude: np.ndarray
    max_eccentricity_ratio: np.ndarray
    dominant_frequency_ratio: np.ndarray
    whirl_frequency_ratio: np.ndarray
    subsynchronous_fraction: np.ndarray
    steady_change: np.ndarray
    regime: np.ndarray
    status: np.ndarray
    direction: str
    nfev: int


_SWEEP_FIELDS = (
    "rotor_amplitude",
    "journal_amplitude",
    "support_amplitude",
    "max_eccentricity_ratio",
    "dominant_frequency_ratio",
    "whirl_frequency_ratio",
    "subsynchronous_fraction",
    "steady_change",
)


def sweep(
    system: System,
    speeds: np.ndarray,
    *,
    direction: str = "up",
    initial_state: np.ndarray | None = None,
    **options: Any,
) -> TransientSweep:
    """Run-up (``"up"``: ascending speeds) or run-down (``"down"``) through ``speeds`` (n,)
    [rad/s]: each speed is integrated by :func:`simulate` (``options`` passed on) from the
    previous speed's final state, with the unbalance phase carried on continuously
    (``start_time = (omega_prev t_end mod 2 pi) / omega``). This follows the branch the machine
    is on, so a whirl that set in on run-up can persist on run-down (hysteresis). After a
    near-contact stop the next speed starts again from :func:`default_initial_state`.
    """
    if direction not in ("up", "down"):
        raise InputError("direction", f"must be 'up' or 'down', got {direction!r}")
    order = np.sort(np.asarray(speeds, dtype=float).ravel())
    if order.size == 0:
        raise InputError("speeds", "must hold at least one speed")
    if direction == "down":
        order = order[::-1]
    results: list[TransientResult] = []
    state, start_time = initial_state, 0.0
    for omega in order:
        result = simulate(
            system, float(omega), initial_state=state, start_time=start_time, **options
        )
        results.append(result)
        if result.status == 0:
            state = result.final_state
            start_time = math.fmod(result.speed * result.final_time, 2.0 * math.pi) / omega
        else:
            state, start_time = None, 0.0
    columns = {name: np.array([getattr(r, name) for r in results]) for name in _SWEEP_FIELDS}
    return TransientSweep(
        speed=order,
        regime=np.array([r.regime for r in results]),
        status=np.array([r.status for r in results]),
        direction=direction,
        nfev=sum(r.nfev for r in results),
        **columns,
    )


# --- true run-up / run-down: speed ramped linearly in time ---------------------------------------


@dataclass(frozen=True)
class RampResult:
    """A run through a linear speed ramp; all SI.

    Series sampled uniformly in spin phase (``samples_per_revolution`` a revolution, so that
    the mean over a revolution is exact for a circle): ``t`` (n,) [s], ``speed`` (n,) [rad/s],
    ``rotor_xy``,
    ``journal_xy`` (2, n) [m], ``support_xy`` (2, n) or None, ``eccentricity_ratio`` (n,).
    Per complete spin revolution ``k`` (phase in ``[2 pi k, 2 pi (k+1))``): ``revolution_speed``
    (m,) [rad/s] its mean speed, ``rotor_amplitude``, ``journal_amplitude``,
    ``support_amplitude`` (m,) [m] ``max |z - mean z|`` over it, ``max_eccentricity_ratio`` (m,).
    ``status`` 0 end reached, 1 stopped near contact, -1 solver failure; ``message``; counters.
    """

    t: np.ndarray
    speed: np.ndarray
    rotor_xy: np.ndarray
    journal_xy: np.ndarray
    support_xy: np.ndarray | None
    eccentricity_ratio: np.ndarray
    revolution_speed: np.ndarray
    rotor_amplitude: np.ndarray
    journal_amplitude: np.ndarray
    support_amplitude: np.ndarray
    max_eccentricity_ratio: np.ndarray
    final_state: np.ndarray
    status: int
    message: str
    nfev: int
    njev: int
    nsteps: int


def ramp(
    system: System,
    start_speed: float,
    stop_speed: float,
    revolutions: int,
    *,
    initial_state: np.ndarray | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-8,
    method: str = "BDF",
    samples_per_revolution: int = 64,
    max_step: float | None = None,
) -> RampResult:
    """Run-up (or run-down) with the spin ramped linearly from ``start_speed`` to
    ``stop_speed`` [rad/s] over ``revolutions`` spin revolutions.

    Duration ``T = 4 pi revolutions / (start + stop)``, angular acceleration
    ``(stop - start) / T``; the unbalance includes its tangential part ``m e_u theta''``
    (:meth:`Equations.unbalance`). The start defaults to :func:`default_initial_state` at
    ``start_speed``; options as in :func:`simulate`. Raises :class:`ContactError` when that
    default start (a static equilibrium) lies beyond ``film.ECCENTRICITY_LIMIT``; a ramp that
    reaches the limit stops there with ``status`` 1.
    """
    _check_options(revolutions, 1, samples_per_revolution, method, rtol, atol, max_step)
    for field, speed in (("start_speed", start_speed), ("stop_speed", stop_speed)):
        if not (math.isfinite(speed) and speed > 0.0):
            raise InputError(field, f"must be a positive finite angular velocity, got {speed!r}")
    duration = 4.0 * math.pi * revolutions / (start_speed + stop_speed)
    eq = Equations(system, start_speed, (stop_speed - start_speed) / duration)
    fastest_period = 2.0 * math.pi / max(start_speed, stop_speed)
    y0 = _initial_state(eq, initial_state)
    # uniform in spin phase: theta_j = 2 pi j / samples_per_revolution, t from
    # theta = omega t + a t^2 / 2 solved as t = 2 theta / (omega + sqrt(omega^2 + 2 a theta))
    theta = 2.0 * math.pi * np.arange(revolutions * samples_per_revolution + 1)
    theta /= samples_per_revolution
    grid = 2.0 * theta / (start_speed + np.sqrt(start_speed**2 + 2.0 * eq.acceleration * theta))
    grid[-1] = duration
    speed_scale = max(start_speed, stop_speed)
    options = _solver_options(eq, method, rtol, atol, speed_scale, fastest_period, max_step)
    record = _integrate(eq, y0, grid, fastest_period, method, options)
    return _summarise_ramp(eq, record, samples_per_revolution)


def _summarise_ramp(eq: Equations, record: _Record, samples_per_revolution: int) -> RampResult:
    """Series and per-revolution amplitudes of a ramp (see RampResult)."""
    lay = eq.system.layout
    t, y = record.t, record.y
    bodies = {
        name: None if k is None else y[2 * k : 2 * k + 2]
        for name, k in (("rotor", lay.disk), ("journal", lay.journal), ("support", lay.support))
    }
    eps = eq.eccentricity(y)
    spr = samples_per_revolution
    complete = (record.n_uniform - 1) // spr  # revolutions with all their samples
    members = [np.arange(k * spr, (k + 1) * spr) for k in range(complete)]

    def per_revolution(xy: np.ndarray | None) -> np.ndarray:
        if xy is None:
            return np.zeros(len(members))
        return np.array([orbit_amplitude(xy[:, idx]) for idx in members])

    final = eq.full_state(float(t[-1]), y[:, -1])
    return RampResult(
        t=t,
        speed=eq.omega + eq.acceleration * t,
        rotor_xy=bodies["rotor"],
        journal_xy=bodies["journal"],
        support_xy=bodies["support"],
        eccentricity_ratio=eps,
        revolution_speed=np.array([np.mean(eq.omega + eq.acceleration * t[i]) for i in members]),
        rotor_amplitude=per_revolution(bodies["rotor"]),
        journal_amplitude=per_revolution(bodies["journal"]),
        support_amplitude=per_revolution(bodies["support"]),
        max_eccentricity_ratio=np.array([eps[idx].max() for idx in members]),
        final_state=final,
        status=record.status,
        message=record.message,
        nfev=eq.nfev,
        njev=eq.njev,
        nsteps=record.nsteps,
    )
