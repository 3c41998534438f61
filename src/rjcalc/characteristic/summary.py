"""The numbers of an AFC that studies compare: peaks, onset, extinction, eccentricity, film.

One definition, used by every sweep point, every optimisation objective and constraint, and the
``summary`` of ``/v1/afc`` (SI, speeds in rad/s):

* peak rotor / support amplitude [m]: the largest over the run-up and run-down; a method without
  runs: the largest over the stable branch points;
* largest eccentricity ratio: over the stable branch points; *unknown* (None) when the AFC has a
  self-excited zone and no stable whirl branch, because the method (harmonic balance beyond the
  onset, time integration) does not give the whirl's eccentricity, which is the largest one: a
  constraint on it then counts as violated rather than as met;
* smallest film thickness [m]: ``C (1 - eps_max)``, ``C`` the radial clearance;
* onset and extinction: those of the result; onset whirl ratio: the smallest whirl ratio of the
  first self-excited zone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .result import AfcResult


@dataclass(frozen=True)
class AfcSummary:
    """The study numbers of one AFC (module docstring); None where the method gives none.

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


def summarise(result: AfcResult, radial_clearance: float) -> AfcSummary:
    """The :class:`AfcSummary` of ``result`` for a bearing of ``radial_clearance`` [m]."""
    eps = _largest_eccentricity(result)
    return AfcSummary(
        onset=result.onset,
        extinction=result.extinction,
        onset_whirl_ratio=result.zones[0].whirl_ratio_min if result.zones else None,
        peak_rotor_amplitude=_peak(result, "rotor_amplitude"),
        peak_support_amplitude=_peak(result, "support_amplitude"),
        max_eccentricity_ratio=eps,
        min_film_thickness=None if eps is None else radial_clearance * (1.0 - eps),
    )


def _largest(values: list[npt.NDArray[np.float64]]) -> float | None:
    """The largest finite value of the arrays, None if there is none."""
    flat = np.concatenate([np.asarray(v, dtype=float).ravel() for v in values] or [np.empty(0)])
    flat = flat[np.isfinite(flat)]
    return float(flat.max()) if flat.size else None


def _stable_points(result: AfcResult, name: str) -> list[npt.NDArray[np.float64]]:
    return [np.asarray(getattr(b, name))[np.asarray(b.stable, bool)] for b in result.branches]


def _largest_eccentricity(result: AfcResult) -> float | None:
    whirl_known = any(b.kind == "whirl" and np.any(b.stable) for b in result.branches)
    if result.zones and not whirl_known:
        return None
    return _largest(_stable_points(result, "eccentricity_ratio"))


def _peak(result: AfcResult, name: str) -> float | None:
    runs = [r for r in (result.run_up, result.run_down) if r is not None]
    if runs:
        return _largest([getattr(r, name) for r in runs])
    return _largest(_stable_points(result, name))
