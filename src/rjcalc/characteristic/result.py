"""The one AFC result of every method, and the one builder of its zones.

:func:`.afc` returns an :class:`AfcResult` whatever the method (exact circular orbits,
harmonic balance with time integration beyond the onset, the paper's estimator, time
integration alone). SI throughout, speeds in rad/s, amplitudes [m] zero-to-peak
(``max |z - mean z|`` over the orbit; rotor = disk, journal absolute, support = sleeve; see
docs/conventions.md).

* :class:`AfcBranch`: a solution branch (synchronous unbalance orbit, or self-excited whirl),
  columnar; methods add fields by subclassing (Floquet exponents, Fourier coefficients, ...).
* :class:`Event`: a bifurcation on a branch (hopf, fold, neimark_sacker, period_doubling).
* :class:`Run`: what a slow run-up or run-down shows at each requested speed, with its regime.
* :class:`Zone`: a self-excited speed interval with its whirl ratios, largest amplitude, and
  where run-up enters it (onset) and run-down leaves it (extinction).

Each method builds its branches, events and runs; :func:`build_zones` turns the runs into zones
for all of them, so that a zone means the same thing whichever method computed it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from ..branches import AfcBranch

FloatArray = npt.NDArray[np.float64]

#: Event kinds at which a self-excited motion can start (a pair of eigenvalues or Floquet
#: multipliers crossing into instability).
ONSET_EVENTS = ("hopf", "neimark_sacker", "period_doubling")
REGIMES = ("synchronous", "self_excited", "near_contact")


@dataclass(frozen=True)
class Event:
    """A bifurcation: ``kind`` ``"hopf"`` (a circular orbit's rotating-frame pair crosses),
    ``"fold"`` (turning point: a jump), ``"neimark_sacker"`` (a periodic orbit's complex
    Floquet pair leaves the unit circle: whirl onset of a loaded rotor) or
    ``"period_doubling"``; ``speed`` [rad/s]; ``branch``: index into
    :attr:`AfcResult.branches` (None where the method does not say); ``whirl_ratio``: fixed-
    frame frequency of the critical mode / spin, where known."""

    kind: str
    speed: float
    branch: int | None = None
    whirl_ratio: float | None = None


@dataclass(frozen=True)
class Run:
    """What a user sees on a slow run-up or run-down, columnar (S,) in ascending speed.

    regime: ``"synchronous"``, ``"self_excited"`` or ``"near_contact"`` (object array of str);
    whirl_ratio: of the motion shown (its whirl component when self-excited); NaN amplitudes
    where the method has no bounded motion to show. whirl_floor: where the point lies on a
    whirl branch, the lowest speed [rad/s] of that branch's piece (where run-down loses it);
    NaN elsewhere.
    """

    speeds: FloatArray
    rotor_amplitude: FloatArray
    journal_amplitude: FloatArray
    support_amplitude: FloatArray
    eccentricity_ratio: FloatArray
    whirl_ratio: FloatArray
    regime: npt.NDArray[np.object_]
    self_excited: npt.NDArray[np.bool_] | None = None
    whirl_floor: FloatArray | None = None

    @property
    def excited(self) -> npt.NDArray[np.bool_]:
        """(S,) True where the motion is self-excited (:attr:`self_excited`, else the regime)."""
        if self.self_excited is not None:
            return self.self_excited
        return np.asarray(self.regime == "self_excited", dtype=bool)


@dataclass(frozen=True)
class Zone:
    """A self-excited speed interval [rad/s] (on run-up or run-down) with the whirl ratios
    and the largest rotor amplitude [m] shown there; onset: where run-up enters it,
    extinction: where run-down leaves it (None where that sweep is not self-excited in it)."""

    start: float
    end: float
    whirl_ratio_min: float | None
    whirl_ratio_max: float | None
    max_rotor_amplitude: float | None
    onset: float | None
    extinction: float | None


@dataclass(frozen=True)
class AfcSummary:
    """The study numbers of one AFC (:mod:`.summary` defines them); None where not given.

    onset, extinction [rad/s]; onset_whirl_ratio; peak_rotor_amplitude, peak_support_amplitude
    [m]; max_eccentricity_ratio; min_film_thickness [m].
    """

    onset: float | None
    extinction: float | None
    onset_whirl_ratio: float | None
    peak_rotor_amplitude: float | None
    peak_support_amplitude: float | None
    max_eccentricity_ratio: float | None
    min_film_thickness: float | None


@dataclass(frozen=True)
class AfcResult:
    """The amplitude–frequency characteristic by one method (:func:`.afc`).

    method: the method that ran (``exact``, ``hbm``, ``paper``, ``transient``); branches,
    events; run_up / run_down (None where a method has no run picture); zones; onset: lowest
    speed where run-up enters a self-excited zone; extinction: lowest speed where run-down
    leaves one (below the onset after a sub-critical onset: hysteresis), None where none;
    notes: what the method assumes and shows; warnings: where the result is near the model's
    validity limit; status: 0 everything traced over the range, 1 some branch stopped early,
    -1 a part failed; message: how the run went; details: the method's own result (its extra
    numbers: truncation, transient runs, the paper's equivalent model); summary: the numbers
    studies compare (:class:`.summary.AfcSummary`: peaks, eccentricity, film thickness).
    """

    method: str
    branches: tuple[AfcBranch, ...]
    events: tuple[Event, ...]
    run_up: Run | None
    run_down: Run | None
    zones: tuple[Zone, ...]
    onset: float | None
    extinction: float | None
    notes: tuple[str, ...]
    status: int
    message: str
    warnings: tuple[str, ...] = ()
    details: Any = field(default=None, repr=False)
    summary: AfcSummary | None = None  # set by :func:`.methods.afc`


def build_zones(up: Run, down: Run, events: tuple[Event, ...] | list[Event]) -> list[Zone]:
    """Zones: maximal runs of speeds that are self-excited on run-up or on run-down, each
    starting at the lowest of its first self-excited speed, its onset and its extinction.

    The two runs are laid on the union of their speeds (a speed one of them does not visit
    counts as not self-excited there). In each zone the whirl ratios (other than 1) and the
    largest rotor amplitude come from the self-excited points of both runs; the onset is the
    first self-excited speed on run-up, refined to the first onset event (:data:`ONSET_EVENTS`)
    in the step before it; the extinction is the lowest self-excited speed on run-down, refined
    to the lower end of the whirl branch shown there (:attr:`Run.whirl_floor`) or, on another
    motion, to an onset event, when that lies in the step below it. Each refinement brackets
    with that run's own previous speed (the runs may visit different speeds). A zone with no
    finite amplitude (the whirl grows to the wall) has ``max_rotor_amplitude`` None.
    """
    speeds = np.union1d(up.speeds, down.speeds)
    at_up, at_down = _positions(speeds, up), _positions(speeds, down)
    mask_up = _on_grid(at_up, up.excited)
    mask_down = _on_grid(at_down, down.excited)
    mask = mask_up | mask_down
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    onsets = sorted(e.speed for e in events if e.kind in ONSET_EVENTS)
    zones = []
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        lo, hi = float(speeds[a]), float(speeds[b - 1])
        (ratio_up, amp_up), (ratio_down, amp_down) = _inside(up, lo, hi), _inside(down, lo, hi)
        whirl = np.concatenate([ratio_up, ratio_down])
        whirl = whirl[np.isfinite(whirl) & (whirl != 1.0)]
        amp = np.concatenate([amp_up, amp_down])
        onset = _onset(speeds, mask_up, at_up, up, onsets, a, b)
        extinction = _extinction(speeds, mask_down, at_down, down, onsets, a, b)
        zones.append(
            Zone(
                min(lo, *(s for s in (onset, extinction) if s is not None)),
                hi,
                float(whirl.min()) if whirl.size else None,
                float(whirl.max()) if whirl.size else None,
                float(np.nanmax(amp)) if np.isfinite(amp).any() else None,
                onset,
                extinction,
            )
        )
    return zones


def onset_and_extinction(zones: list[Zone] | tuple[Zone, ...]) -> tuple[float | None, float | None]:
    """The lowest onset and the lowest extinction over the zones (None where none)."""
    onsets = [z.onset for z in zones if z.onset is not None]
    extinctions = [z.extinction for z in zones if z.extinction is not None]
    return min(onsets, default=None), min(extinctions, default=None)


def _positions(grid: FloatArray, run: Run) -> npt.NDArray[np.intp]:
    """Index into ``run`` of each grid speed, -1 where the run does not visit it."""
    where = np.searchsorted(run.speeds, grid)
    where = np.minimum(where, max(run.speeds.size - 1, 0))
    hit = run.speeds.size > 0 and np.asarray(run.speeds[where] == grid)
    return np.where(hit, where, -1)


def _on_grid(at: npt.NDArray[np.intp], values: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    return np.where(at >= 0, values[np.maximum(at, 0)] if values.size else False, False)


def _inside(run: Run, lo: float, hi: float) -> tuple[FloatArray, FloatArray]:
    """Whirl ratios and rotor amplitudes of the run's self-excited points in [lo, hi]."""
    pick = run.excited & (run.speeds >= lo) & (run.speeds <= hi)
    return run.whirl_ratio[pick], run.rotor_amplitude[pick]


def _onset(
    speeds: FloatArray,
    excited_up: npt.NDArray[np.bool_],
    at_up: npt.NDArray[np.intp],
    up: Run,
    onsets: list[float],
    a: int,
    b: int,
) -> float | None:
    """First self-excited speed on run-up in ``speeds[a:b]``, refined to the first onset event
    in the run-up's step before it (from the previous speed the run-up visited)."""
    hit = a + np.flatnonzero(excited_up[a:b])
    if hit.size == 0:
        return None
    i = int(hit[0])
    j = int(at_up[i])
    if j == 0:
        return float(speeds[i])
    inside = [s for s in onsets if up.speeds[j - 1] < s <= speeds[i]]
    return float(min(inside)) if inside else float(speeds[i])


def _extinction(
    speeds: FloatArray,
    excited_down: npt.NDArray[np.bool_],
    at_down: npt.NDArray[np.intp],
    down: Run,
    onsets: list[float],
    a: int,
    b: int,
) -> float | None:
    """Lowest self-excited speed on run-down in ``speeds[a:b]``, refined to the end of the
    whirl branch shown there, or to an onset event where the synchronous orbit recovers."""
    hit = a + np.flatnonzero(excited_down[a:b])
    if hit.size == 0:
        return None
    i = int(hit[0])
    j = int(at_down[i])
    if j == 0:
        return float(speeds[i])
    floor = np.nan if down.whirl_floor is None else float(down.whirl_floor[j])
    ends = [floor] if np.isfinite(floor) else onsets
    inside = [s for s in ends if down.speeds[j - 1] <= s <= speeds[i]]
    return max(inside) if inside else float(speeds[i])
