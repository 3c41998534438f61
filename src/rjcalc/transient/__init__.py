"""Time integration of the full nonlinear equations: one speed, stepped and ramped runs."""

from .equations import SELF_EXCITED_SHARE
from .integrate import TransientResult, simulate, stiffness_ratio
from .runs import RampResult, SteppedRun, ramp, stepped_run

__all__ = [
    "SELF_EXCITED_SHARE",
    "RampResult",
    "SteppedRun",
    "TransientResult",
    "ramp",
    "simulate",
    "stepped_run",
    "stiffness_ratio",
]
