"""Result records shared by the AFC methods (exact circular, harmonic balance, the paper's
estimator, the loaded-rotor combination): what DESIGN.md §5 calls a branch, a run-up/run-down
response and a self-excited zone. SI throughout, speeds in rad/s, amplitudes [m] zero-to-peak
(``max |z - mean z|`` over the orbit; rotor = disk, journal absolute, support = sleeve)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AfcBranch:
    """One solution branch, columnar arrays of equal length (P,).

    kind: ``"synchronous"`` (unbalance orbit) or ``"whirl"`` (self-excited motion); speeds
    [rad/s]; rotor/journal/support_amplitude [m]; eccentricity_ratio: largest ``|z_j - z_s|/C``
    over the orbit; whirl_ratio: orbit frequency / spin (1 for synchronous); stable: by the
    method's stability analysis (its module says which). Methods add fields by subclassing.
    """

    kind: str
    speeds: np.ndarray
    rotor_amplitude: np.ndarray
    journal_amplitude: np.ndarray
    support_amplitude: np.ndarray
    eccentricity_ratio: np.ndarray
    whirl_ratio: np.ndarray
    stable: np.ndarray


@dataclass(frozen=True)
class Response:
    """What a user sees on a slow run-up or run-down, columnar (S,) in ascending speed.

    regime: ``"synchronous"``, ``"self_excited"`` or ``"near_contact"`` (object array of str);
    whirl_ratio: of the motion shown (its whirl component when self-excited). Which motion is
    shown in a self-excited regime is the method's choice, stated in its module.
    """

    speeds: np.ndarray
    rotor_amplitude: np.ndarray
    journal_amplitude: np.ndarray
    support_amplitude: np.ndarray
    eccentricity_ratio: np.ndarray
    whirl_ratio: np.ndarray
    regime: np.ndarray


@dataclass(frozen=True)
class Zone:
    """A self-excited speed interval [rad/s] (on run-up or run-down) with the whirl ratios
    and the largest rotor amplitude [m] shown there; onset: where run-up enters it,
    extinction: where run-down leaves it (None where that sweep is not self-excited in it)."""

    start: float
    end: float
    whirl_ratio_min: float | None
    whirl_ratio_max: float | None
    max_rotor_amplitude: float
    onset: float | None
    extinction: float | None
