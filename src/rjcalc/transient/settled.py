"""Time integration until the motion has settled, by a stated criterion (docs/methods.md §7).

:func:`settle` integrates in chunks (:func:`rjcalc.transient.integrate.simulate`, each chunk
from the previous one's final state and time, so the unbalance phase runs on) until the motion is
stationary, and returns the last chunk's :class:`~rjcalc.transient.integrate.TransientResult`
with the revolutions it took and whether it settled. "Settled" is decided by one of two criteria
on the *Poincaré section* (the stroboscopic map: the positions of every body sampled once a
revolution, at the same unbalance phase), never by a number of revolutions:

* **periodic** (synchronous motion, or a subharmonic of period ``m`` revolutions, ``m`` up to
  :data:`MAX_PERIOD`): the section is a fixed point of the ``m``-fold map. In a chunk of ``N``
  revolutions, ``d_k = max |P_k - P_{k-m}| / C`` (the largest change of any coordinate between
  section points ``m`` revolutions apart, relative to the clearance ``C``). Over its last two
  windows of ``L = (N - m) // 2`` revolutions, ``d_new`` (the largest ``d_k`` of the last
  window) and ``d_old`` (of the one before) give the contraction rate of the map
  ``rho = (d_new / d_old)^(m / L)``, and the distance still to go to the fixed point by the
  geometric tail ``d_new rho / (1 - rho)`` (the estimate of the contraction-mapping theorem; the
  same as Newton's stopping rule, Hairer & Wanner 1996, §IV.8). Settled when ``d_new`` and that
  distance are both within ``tolerance``; a change already below :data:`NOISE_SHARE` of the
  tolerance counts as settled whatever its trend (the integration's own noise, ~rtol of the
  orbit, lies there). A lightly damped orbit (``rho`` near 1) therefore runs until its last
  changes are ``(1 - rho)`` times smaller, not merely small.
* **quasi-periodic** (a self-excited whirl with the unbalance orbit riding on it: the section is a
  closed curve, never a point): per chunk, the rotor's amplitude ``max |z - mean z|`` over its
  second half and the radius of its section curve there (the rms distance of the section points from
  their centroid), both relative to ``s = max(amplitude, C)``, and the whirl frequency ratio (the
  dominant non-synchronous spectral peak over the spin). Over the last three chunks, all self-
  excited: the whirl ratio changes by at most ``frequency_tolerance``, and for the amplitude and the
  radius the last change ``D`` and, where the last two changes have one sign (a trend, not the
  sampling's fluctuation), the tail ``D rho / (1 - rho)`` with ``rho`` their ratio, are within
  ``envelope_tolerance``; settled when that holds at two successive chunks. A whirl still growing
  towards its limit cycle (``rho`` near 1) so runs on until the growth left is within the tolerance.

``criterion="auto"`` (default) accepts either; ``"periodic"`` or ``"quasi_periodic"`` only
the one named. The run stops unsettled at ``max_revolutions`` (reported, with the last
measured change), or where a chunk stops near contact or fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..model import System
from .integrate import TransientResult, simulate

CRITERIA = ("auto", "periodic", "quasi_periodic")
#: Longest period (in revolutions) of a periodic motion the section criterion looks for.
MAX_PERIOD = 4
#: Section changes below this share of the tolerance count as settled whatever their trend.
NOISE_SHARE = 0.01


@dataclass(frozen=True)
class Criterion:
    """What "settled" means (module docstring).

    ``tolerance``: the Poincaré-section criterion's bound on the last section changes and the
    distance to the fixed point, relative to the clearance ``C``. ``envelope_tolerance``: the
    quasi-periodic criterion's bound on the change (still to come) of the amplitude and of the
    section radius, relative to ``max(amplitude, C)``. ``frequency_tolerance``: its bound on
    the change of the whirl frequency ratio (times the spin). ``kind``: one of :data:`CRITERIA`.
    """

    tolerance: float = 1e-5
    envelope_tolerance: float = 1e-3
    frequency_tolerance: float = 1e-3
    kind: str = "auto"

    def __post_init__(self) -> None:
        if self.kind not in CRITERIA:
            raise InputError("criterion.kind", f"must be one of {CRITERIA}, got {self.kind!r}")
        for name in ("tolerance", "envelope_tolerance", "frequency_tolerance"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise InputError(f"criterion.{name}", f"must be > 0, got {value!r}")


@dataclass(frozen=True)
class SettledRun:
    """A run integrated until settled (:func:`settle`).

    ``result``: the last chunk (its steady window is its second half); ``revolutions``: all the
    revolutions integrated; ``settled``; ``kind``: ``"periodic"``, ``"quasi_periodic"`` or
    ``None`` (not settled); ``period_revolutions``: the period ``m`` of a settled periodic
    motion (1: synchronous), else 0; ``change``: per chunk, the measure the criterion compared
    (periodic: the larger of the last section change and the distance still to go, relative
    to ``C``; quasi-periodic: the change still to come, relative to ``max(amplitude, C)``; inf
    where undecided); ``message``.
    """

    result: TransientResult
    revolutions: int
    settled: bool
    kind: str | None
    period_revolutions: int
    change: tuple[float, ...] = field(default_factory=tuple)
    message: str = ""


@dataclass(frozen=True)
class _Window:
    """What the quasi-periodic criterion compares of one chunk."""

    amplitude: float  # [m]
    radius: float  # of the section curve [m]
    clearance: float
    whirl_ratio: float
    self_excited: bool


def section(result: TransientResult, samples_per_revolution: int) -> npt.NDArray[np.float64]:
    """The Poincaré section of a run that reached its end: positions [m] of every body (rotor,
    journal if distinct, support if any) at each whole revolution of its uniform grid, shape
    (revolutions + 1, k)."""
    bodies = [result.rotor_xy]
    if not np.shares_memory(result.journal_xy, result.rotor_xy):
        bodies.append(result.journal_xy)
    if result.support_xy is not None:
        bodies.append(result.support_xy)
    points: npt.NDArray[np.float64] = np.vstack(bodies)[:, ::samples_per_revolution].T.copy()
    return points


def periodic_change(
    points: npt.NDArray[np.float64], clearance: float, period: int, tolerance: float
) -> tuple[float, bool]:
    """(measure, settled) of the periodic criterion for section ``points`` and a period of
    ``period`` revolutions (module docstring): the measure is ``max(d_new, d_new rho / (1 -
    rho))`` relative to ``clearance`` (inf when the changes do not shrink); settled when it is
    within ``tolerance``, or ``d_new`` within :data:`NOISE_SHARE` of it."""
    d = np.max(np.abs(points[period:] - points[:-period]), axis=1) / clearance
    window = d.size // 2
    if window < 1:
        return math.inf, False
    d_new, d_old = float(np.max(d[-window:])), float(np.max(d[-2 * window : -window]))
    if d_new <= NOISE_SHARE * tolerance:
        return d_new, True
    if d_old == 0.0:
        return math.inf, False
    rho = (d_new / d_old) ** (period / window)
    measure = max(d_new, d_new * rho / (1.0 - rho)) if rho < 1.0 else math.inf
    return measure, measure <= tolerance


def settle(
    system: System,
    speed: float,
    *,
    initial_state: npt.ArrayLike | None = None,
    start_time: float = 0.0,
    criterion: Criterion | None = None,
    chunk_revolutions: int = 50,
    max_revolutions: int = 20000,
    samples_per_revolution: int = 64,
    **options: Any,
) -> SettledRun:
    """Integrate ``system`` at ``speed`` [rad/s] in chunks of ``chunk_revolutions`` until the
    motion has settled by ``criterion`` (default :class:`Criterion`; module docstring), at most
    ``max_revolutions`` (then reported unsettled).

    ``initial_state`` ``[q, q']`` (4N,) and ``start_time`` [s] start the first chunk as in
    :func:`~rjcalc.transient.integrate.simulate`; ``options`` (``rtol``, ``atol``,
    ``method``, ``max_step``) go to every chunk. Each chunk's steady window (its amplitudes,
    spectrum and regime) is its second half, the part whose section changes the periodic
    criterion judges.
    A chunk that stops near contact or fails ends the run, unsettled, with its message.
    """
    criterion = Criterion() if criterion is None else criterion
    if not (isinstance(chunk_revolutions, int) and chunk_revolutions >= 4 * MAX_PERIOD):
        raise InputError("chunk_revolutions", f"must be an integer >= {4 * MAX_PERIOD}")
    if not (isinstance(max_revolutions, int) and max_revolutions >= chunk_revolutions):
        raise InputError("max_revolutions", "must be an integer >= chunk_revolutions")
    clearance = system.bearing.radial_clearance
    state, time = initial_state, start_time
    revolutions = 0
    changes: list[float] = []
    windows: list[_Window] = []
    while True:
        result = simulate(
            system,
            speed,
            revolutions=chunk_revolutions,
            steady_revolutions=chunk_revolutions // 2,
            initial_state=state,
            start_time=time,
            samples_per_revolution=samples_per_revolution,
            **options,
        )
        revolutions += chunk_revolutions
        if result.status != 0:
            changes.append(math.inf)
            return SettledRun(result, revolutions, False, None, 0, tuple(changes), result.message)
        points = section(result, samples_per_revolution)
        measures = [math.inf]
        if criterion.kind in ("auto", "periodic"):
            for period in range(1, MAX_PERIOD + 1):
                measure, settled = periodic_change(points, clearance, period, criterion.tolerance)
                measures.append(measure)
                if settled:
                    changes.append(measure)
                    period = _least_period(points, clearance, period, criterion.tolerance)
                    message = (
                        f"settled: periodic, period {period} revolution(s); Poincaré section "
                        f"change {measure:.2e} C <= {criterion.tolerance:g} C after "
                        f"{revolutions} revolutions"
                    )
                    return SettledRun(
                        result, revolutions, True, "periodic", period, tuple(changes), message
                    )
        if criterion.kind in ("auto", "quasi_periodic"):
            windows.append(_window(result, points, clearance))
            measures.append(_quasi_periodic_change(windows[-3:]))
            if _quasi_periodic(windows[-3:], criterion) and _quasi_periodic(
                windows[-4:-1], criterion
            ):
                changes.append(measures[-1])
                message = (
                    f"settled: quasi-periodic; amplitude, section radius and whirl frequency "
                    f"stationary over the last 4 chunks of {chunk_revolutions} revolutions "
                    f"(within {criterion.envelope_tolerance:g} of the amplitude and "
                    f"{criterion.frequency_tolerance:g} x spin) after {revolutions} revolutions"
                )
                return SettledRun(
                    result, revolutions, True, "quasi_periodic", 0, tuple(changes), message
                )
        changes.append(min(measures))
        if revolutions + chunk_revolutions > max_revolutions:
            message = (
                f"not settled after {revolutions} revolutions (cap {max_revolutions}); last "
                f"change {changes[-1]:.2e}"
            )
            return SettledRun(result, revolutions, False, None, 0, tuple(changes), message)
        state, time = result.final_state, result.final_time


def _least_period(
    points: npt.NDArray[np.float64], clearance: float, period: int, tolerance: float
) -> int:
    """The smallest divisor ``p`` of a settled ``period`` whose last section change over ``p``
    revolutions is within ``2 tolerance`` (two points each within ``tolerance`` of a fixed
    point of the ``p``-fold map): a decaying mode whose multiplier is near -1 settles the
    two-fold map first, but the orbit it leaves is the synchronous one."""
    for p in range(1, period):
        if period % p == 0:
            last = float(np.max(np.abs(points[-1] - points[-1 - p]))) / clearance
            if last <= 2.0 * tolerance:
                return p
    return period


def _window(result: TransientResult, points: npt.NDArray[np.float64], clearance: float) -> _Window:
    rotor = points[points.shape[0] // 2 :, :2]  # the second half, as the steady window
    radius = float(np.sqrt(np.mean(np.sum((rotor - rotor.mean(axis=0)) ** 2, axis=1))))
    return _Window(
        amplitude=result.rotor_amplitude,
        radius=radius,
        clearance=clearance,
        whirl_ratio=result.whirl_frequency_ratio,
        self_excited=result.regime == "self_excited",
    )


def _trend_change(values: list[float], scale: float) -> float:
    """Change still to come of the last of three chunk values, relative to ``scale``: the last
    change, or its geometric tail where the last two changes have one sign (module docstring)."""
    first, last = values[1] - values[0], values[2] - values[1]
    if first * last <= 0.0 or abs(last) == 0.0:  # fluctuating (or stationary): no trend
        return abs(last) / scale
    rho = abs(last) / abs(first)
    if rho >= 1.0:
        return math.inf
    return abs(last) * max(1.0, rho / (1.0 - rho)) / scale


def _quasi_periodic_change(last: list[_Window]) -> float:
    """The quasi-periodic criterion's measure over the last three chunks (inf: undecided)."""
    if len(last) < 3:
        return math.inf
    scale = max(last[-1].amplitude, last[-1].clearance)
    return max(
        _trend_change([w.amplitude for w in last], scale),
        _trend_change([w.radius for w in last], scale),
    )


def _quasi_periodic(last: list[_Window], criterion: Criterion) -> bool:
    """The quasi-periodic criterion over the last three chunks (module docstring)."""
    if len(last) < 3 or not all(w.self_excited for w in last):
        return False
    for a, b in zip(last[:-1], last[1:], strict=True):
        if abs(b.whirl_ratio - a.whirl_ratio) > criterion.frequency_tolerance:
            return False
    return _quasi_periodic_change(last) <= criterion.envelope_tolerance
