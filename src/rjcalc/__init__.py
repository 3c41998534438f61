"""rjcalc: nonlinear vibrations of rotors in journal (fluid-film) bearings.

The calculation core: numpy/scipy only, SI units, speeds and frequencies in rad/s. The public
names are re-exported here; each lives in the module of its concept (see README.md, "Using the
core from Python").
"""

from .circular import CircularAfc, vertical_afc
from .continuation import Branch, continue_branch
from .equilibrium import BearingPoint, bearing_point, static_equilibrium
from .errors import ContactError, ConvergenceError, InputError, RjcalcError
from .film import film_coefficients, film_force, film_force_polar
from .hbm import HbmAfc, hbm_afc
from .loaded import LoadedAfc, loaded_afc
from .model import (
    FILM_MODELS,
    Bearing,
    Rotor,
    Support,
    System,
    rad_s_to_rpm,
    rpm_to_rad_s,
    shaft_stiffness_from_geometry,
)
from .oils import dynamic_viscosity, iso_vg
from .optimize import DesignResult, Evaluation, Variable, minimize_design
from .paper import PaperResult, paper_afc
from .presets import Preset, get_preset, preset_names
from .stability import StabilityResult, Threshold, modes, stability_map, threshold_speed
from .transient import TransientResult, TransientSweep, simulate, sweep

__all__ = [
    "FILM_MODELS",
    "Bearing",
    "BearingPoint",
    "Branch",
    "CircularAfc",
    "ContactError",
    "DesignResult",
    "Evaluation",
    "ConvergenceError",
    "HbmAfc",
    "InputError",
    "LoadedAfc",
    "PaperResult",
    "Preset",
    "RjcalcError",
    "Rotor",
    "StabilityResult",
    "Support",
    "System",
    "Threshold",
    "TransientResult",
    "TransientSweep",
    "Variable",
    "bearing_point",
    "continue_branch",
    "dynamic_viscosity",
    "film_coefficients",
    "film_force",
    "film_force_polar",
    "get_preset",
    "hbm_afc",
    "iso_vg",
    "loaded_afc",
    "minimize_design",
    "modes",
    "paper_afc",
    "preset_names",
    "rad_s_to_rpm",
    "rpm_to_rad_s",
    "shaft_stiffness_from_geometry",
    "simulate",
    "stability_map",
    "static_equilibrium",
    "sweep",
    "threshold_speed",
    "vertical_afc",
]
