"""Time integration of the full nonlinear equations: one speed, until settled, stepped and ramped
runs."""

from .equations import SELF_EXCITED_SHARE
from .integrate import TransientResult, simulate, stiffness_ratio
from .runs import RampResult, SteppedRun, ramp, stepped_run
from .settled import Criterion, SettledRun, settle

__all__ = [
    "SELF_EXCITED_SHARE",
    "Criterion",
    "SettledRun",
    "RampResult",
    "SteppedRun",
    "TransientResult",
    "ramp",
    "settle",
    "simulate",
    "stepped_run",
    "stiffness_ratio",
]
