"""Quasi-static run-up / run-down (each speed from the previous end state) and a true
run-up / run-down with the speed ramped linearly in time: time integration of the full
equations (:mod:`rjcalc.transient.integrate`) over a sequence of speeds."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..model import System
from ..progress import ProgressCallback, phase, reporting, step
from .equations import Equations
from .integrate import (
    Record,
    TransientResult,
    check_options,
    integrate_steps,
    resolved_method,
    simulate,
    solver_options,
    starting_state,
)
from .spectrum import (
    orbit_amplitude,
)

# --- quasi-static run-up / run-down --------------------------------------------------------------


@dataclass(frozen=True)
class SteppedRun:
    """Quasi-static run-up or run-down by transient integration, one entry per speed.

    speed (n,) [rad/s] in integration order; ``rotor_amplitude``, ``journal_amplitude``,
    ``support_amplitude`` (n,) [m]; ``max_eccentricity_ratio``, ``dominant_frequency_ratio``,
    ``whirl_frequency_ratio``, ``subsynchronous_fraction``, ``steady_change`` (n,); ``regime``
    (n,) str and ``status`` (n,) int as in :class:`TransientResult`; ``direction``; ``nfev`` in
    total.
    """

    speed: npt.NDArray[np.float64]
    rotor_amplitude: npt.NDArray[np.float64]
    journal_amplitude: npt.NDArray[np.float64]
    support_amplitude: npt.NDArray[np.float64]
    max_eccentricity_ratio: npt.NDArray[np.float64]
    dominant_frequency_ratio: npt.NDArray[np.float64]
    whirl_frequency_ratio: npt.NDArray[np.float64]
    subsynchronous_fraction: npt.NDArray[np.float64]
    steady_change: npt.NDArray[np.float64]
    regime: npt.NDArray[np.str_]
    status: npt.NDArray[np.int_]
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


def stepped_run(
    system: System,
    speeds: npt.ArrayLike,
    *,
    direction: str = "up",
    initial_state: npt.ArrayLike | None = None,
    progress: ProgressCallback | None = None,
    **options: Any,
) -> SteppedRun:
    """Run-up (``"up"``: ascending speeds) or run-down (``"down"``) through ``speeds`` (n,)
    [rad/s]: each speed is integrated by :func:`simulate` (``options`` passed on) from the
    previous speed's final state, with the unbalance phase carried on continuously
    (``start_time = (omega_prev t_end mod 2 pi) / omega``). This follows the branch the machine
    is on, so a whirl that set in on run-up can persist on run-down (hysteresis). After a
    near-contact stop the next speed starts again from :func:`default_initial_state`.
    ``progress`` receives each speed done (:mod:`rjcalc.progress`).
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
    with reporting(progress), phase(f"run-{direction}: time integration", order.size):
        for omega in order:
            result = simulate(
                system, float(omega), initial_state=state, start_time=start_time, **options
            )
            results.append(result)
            step(len(results))
            if result.status == 0:
                state = result.final_state
                start_time = math.fmod(result.speed * result.final_time, 2.0 * math.pi) / omega
            else:
                state, start_time = None, 0.0
    columns = {name: np.array([getattr(r, name) for r in results]) for name in _SWEEP_FIELDS}
    return SteppedRun(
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

    t: npt.NDArray[np.float64]
    speed: npt.NDArray[np.float64]
    rotor_xy: npt.NDArray[np.float64]
    journal_xy: npt.NDArray[np.float64]
    support_xy: npt.NDArray[np.float64] | None
    eccentricity_ratio: npt.NDArray[np.float64]
    revolution_speed: npt.NDArray[np.float64]
    rotor_amplitude: npt.NDArray[np.float64]
    journal_amplitude: npt.NDArray[np.float64]
    support_amplitude: npt.NDArray[np.float64]
    max_eccentricity_ratio: npt.NDArray[np.float64]
    final_state: npt.NDArray[np.float64]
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
    initial_state: npt.ArrayLike | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-8,
    method: str = "auto",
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
    check_options(revolutions, 1, samples_per_revolution, method, rtol, atol, max_step)
    for field, speed in (("start_speed", start_speed), ("stop_speed", stop_speed)):
        if not (math.isfinite(speed) and speed > 0.0):
            raise InputError(field, f"must be a positive finite angular velocity, got {speed!r}")
    duration = 4.0 * math.pi * revolutions / (start_speed + stop_speed)
    eq = Equations(system, start_speed, (stop_speed - start_speed) / duration)
    fastest_period = 2.0 * math.pi / max(start_speed, stop_speed)
    y0 = starting_state(eq, initial_state)
    # uniform in spin phase: theta_j = 2 pi j / samples_per_revolution, t from
    # theta = omega t + a t^2 / 2 solved as t = 2 theta / (omega + sqrt(omega^2 + 2 a theta))
    theta = 2.0 * math.pi * np.arange(revolutions * samples_per_revolution + 1)
    theta /= samples_per_revolution
    grid = 2.0 * theta / (start_speed + np.sqrt(start_speed**2 + 2.0 * eq.acceleration * theta))
    grid[-1] = duration
    speed_scale = max(start_speed, stop_speed)
    method = resolved_method(system, method)
    options = solver_options(eq, method, rtol, atol, speed_scale, fastest_period, max_step)
    record = integrate_steps(eq, y0, grid, fastest_period, method, options)
    return _summarise_ramp(eq, record, samples_per_revolution)


def _summarise_ramp(eq: Equations, record: Record, samples_per_revolution: int) -> RampResult:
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

    def per_revolution(xy: npt.NDArray[np.float64] | None) -> npt.NDArray[np.float64]:
        if xy is None:
            return np.zeros(len(members))
        return np.array([orbit_amplitude(xy[:, idx]) for idx in members])

    final = eq.full_state(float(t[-1]), y[:, -1])
    return RampResult(
        t=t,
        speed=eq.omega + eq.acceleration * t,
        # cast: the disk and the journal always exist (Layout.disk, .journal are ints)
        rotor_xy=cast("npt.NDArray[np.float64]", bodies["rotor"]),
        journal_xy=cast("npt.NDArray[np.float64]", bodies["journal"]),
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
