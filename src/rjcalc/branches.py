"""The solution-branch record every AFC method returns (:class:`AfcBranch`).

It lives below both the harmonic balance (:mod:`rjcalc.hbm`) and the AFC methods
(:mod:`rjcalc.characteristic`), which extend it, so that neither imports the other's package.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class AfcBranch:
    """One solution branch, columnar arrays of equal length (P,).

    kind: ``"synchronous"`` (unbalance orbit) or ``"whirl"`` (self-excited motion); speeds
    [rad/s]; rotor/journal/support_amplitude [m]; eccentricity_ratio: largest ``|z_j - z_s|/C``
    over the orbit; whirl_ratio: orbit frequency / spin (1 for synchronous); stable: by the
    method's stability analysis (its module says which); growth_rate [1/s]: the largest real
    part of the orbit's exponents in that analysis (eigenvalues of a circular orbit or an
    equilibrium, Floquet exponents of a periodic orbit), NaN where the method computes none
    (a state found by time integration). Methods add fields by subclassing.
    """

    kind: str
    speeds: FloatArray
    rotor_amplitude: FloatArray
    journal_amplitude: FloatArray
    support_amplitude: FloatArray
    eccentricity_ratio: FloatArray
    whirl_ratio: FloatArray
    stable: npt.NDArray[np.bool_]
    growth_rate: FloatArray


def e_folding_time(growth_rate: npt.ArrayLike) -> FloatArray:
    """Time [s] in which a small departure from an unstable orbit grows by the factor e,
    ``1 / growth_rate`` for a positive growth rate [1/s]; NaN where the orbit is not unstable
    (or its rate is unknown). It says how fast a whirl develops from that orbit."""
    rate = np.asarray(growth_rate, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out: FloatArray = np.where(rate > 0.0, 1.0 / rate, np.nan)
    return out
