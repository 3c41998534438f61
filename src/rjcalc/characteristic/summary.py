"""The numbers of an AFC that studies compare: peaks, onset, extinction, eccentricity, film.

One definition, used by every sweep point, every optimisation objective and constraint, and the
``summary`` of ``/v1/afc`` (SI, speeds in rad/s):

* peak rotor / support amplitude [m]: the largest over the run-up and run-down; a method without
  runs: the largest over the stable branch points;
* largest eccentricity ratio: over the stable branch points; *unknown* (None) when the AFC has a
  self-excited zone or an onset and no stable whirl branch, because the method (time
  integration alone, harmonic balance without time integration beyond its onset, the paper's
  estimator where no stable whirl orbit exists) does not give the whirl's eccentricity, which is
  the largest one: a constraint on it then counts as violated rather than as met;
* smallest film thickness [m]: ``C (1 - eps_max)``, ``C`` the radial clearance;
* onset and extinction: those of the result; onset whirl ratio: the smallest whirl ratio of the
  zone the run-up enters at the onset, else the whirl ratio of the onset event.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .result import ONSET_EVENTS, AfcResult, AfcSummary


def summarise(result: AfcResult, radial_clearance: float) -> AfcSummary:
    """The :class:`AfcSummary` of ``result`` for a bearing of ``radial_clearance`` [m]."""
    eps = _largest_eccentricity(result)
    return AfcSummary(
        onset=result.onset,
        extinction=result.extinction,
        onset_whirl_ratio=_onset_whirl_ratio(result),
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
    if (result.zones or result.onset is not None) and not whirl_known:
        return None
    return _largest(_stable_points(result, "eccentricity_ratio"))


def _peak(result: AfcResult, name: str) -> float | None:
    runs = [r for r in (result.run_up, result.run_down) if r is not None]
    if runs:
        return _largest([getattr(r, name) for r in runs])
    return _largest(_stable_points(result, name))


def _onset_whirl_ratio(result: AfcResult) -> float | None:
    if result.onset is None:
        return None
    for zone in result.zones:
        if zone.onset == result.onset:
            return zone.whirl_ratio_min
    at = [
        e.whirl_ratio for e in result.events if e.kind in ONSET_EVENTS and e.speed == result.onset
    ]
    return next((r for r in at if r is not None), None)
