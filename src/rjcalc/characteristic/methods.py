"""One entry point for the amplitude–frequency characteristic: :func:`afc`.

Like :func:`scipy.integrate.solve_ivp` it dispatches through one table, :data:`METHODS`, and
every method returns the same :class:`.result.AfcResult`:

============  =====================================================================  ==========
method        what it computes                                                        machines
============  =====================================================================  ==========
exact         exact circular orbits, continued through folds (:mod:`.circular`)       vertical
hbm           harmonic balance + Hill, time integration beyond the onset (:mod:`.loaded`)  any
paper         the paper's corrected estimator (:mod:`.paper`)                         elastic
transient     time integration alone, stepped run-up/run-down (:mod:`.stepped`)       any
============  =====================================================================  ==========

``auto`` picks ``exact`` for a vertical (unloaded, isotropic) rotor and ``hbm`` for a
horizontal one (docs/methods.md says why and how accurate each is).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..model import System
from ..progress import ProgressCallback, phase, reporting
from ..validity import bearing_warnings, near_contact_warning, shaft_range_warning
from .circular import vertical_afc
from .loaded import REVOLUTIONS, WHIRL_SAMPLES, loaded_afc
from .paper import paper_method
from .result import AfcResult
from .stepped import stepped_afc
from .summary import summarise

AUTO = "auto"


@dataclass(frozen=True)
class AfcOptions:
    """Settings of the methods (each reads its own).

    harmonics: HBM truncation (None: adaptive 3, 6, 12, 24); whirl_samples: speeds per sweep
    integrated in time to a settled state where method hbm finds no stable orbit or torus (0:
    none); whirl_revolutions: the cap of revolutions of each (the defaults are
    :func:`.loaded.loaded_afc`'s);
    revolutions / steady_revolutions: per speed of ``method="transient"``.
    """

    harmonics: int | None = None
    whirl_samples: int = WHIRL_SAMPLES
    whirl_revolutions: int = REVOLUTIONS
    revolutions: int = 100
    steady_revolutions: int = 30


def _exact(system: System, speeds: npt.NDArray[np.float64], options: AfcOptions) -> AfcResult:
    return vertical_afc(system, speeds)


def _hbm(system: System, speeds: npt.NDArray[np.float64], options: AfcOptions) -> AfcResult:
    return loaded_afc(
        system,
        speeds,
        harmonics=options.harmonics,
        whirl_samples=options.whirl_samples,
        revolutions=options.whirl_revolutions,
    )


def _paper(system: System, speeds: npt.NDArray[np.float64], options: AfcOptions) -> AfcResult:
    return paper_method(system, speeds)


def _transient(system: System, speeds: npt.NDArray[np.float64], options: AfcOptions) -> AfcResult:
    return stepped_afc(
        system,
        speeds,
        revolutions=options.revolutions,
        steady_revolutions=options.steady_revolutions,
    )


Method = Callable[[System, npt.NDArray[np.float64], AfcOptions], AfcResult]
#: The methods by name.
METHODS: dict[str, Method] = {
    "exact": _exact,
    "hbm": _hbm,
    "paper": _paper,
    "transient": _transient,
}


def resolve_method(system: System, method: str = AUTO) -> str:
    """``auto`` -> ``exact`` (vertical: unloaded, isotropic) or ``hbm`` (horizontal: loaded)."""
    if method == AUTO:
        return "exact" if system.orientation == "vertical" else "hbm"
    if method not in METHODS:
        known = ", ".join([AUTO, *METHODS])
        raise InputError("method", f"unknown method {method!r}; known: {known}")
    return method


def afc(
    system: System,
    speeds: npt.ArrayLike,
    method: str = AUTO,
    options: AfcOptions | None = None,
    progress: ProgressCallback | None = None,
) -> AfcResult:
    """The amplitude–frequency characteristic of ``system`` at ``speeds`` [rad/s] (S,), by
    ``method`` (module docstring), with the validity warnings of :mod:`rjcalc.validity` (the
    film model's geometry, near contact at the largest eccentricity of any branch or run point,
    and a shaft bent beyond the linear-shaft model on run-up or run-down) and the
    study numbers (:func:`.summary.summarise`). ``progress`` receives the method's phases
    (branch continuation, whirl searches, time integrations) and the speeds done in each
    (:mod:`rjcalc.progress`); it changes nothing in the result.

    Raises :class:`~rjcalc.errors.InputError` for an unknown method, a method that cannot
    answer the machine (``exact`` on a horizontal rotor, ``paper`` without an elastic element),
    or bad speeds.
    """
    name = resolve_method(system, method)
    grid = np.asarray(speeds, dtype=float)
    with reporting(progress), phase(f"AFC by method {name}", grid.size):
        result = METHODS[name](system, grid, options or AfcOptions())
    warnings = bearing_warnings(system) + near_contact_warning(_largest_eccentricity(result))
    runs = [r for r in (result.run_up, result.run_down) if r is not None]
    if runs:
        rotor = np.concatenate([r.rotor_amplitude for r in runs])
        journal = np.concatenate([r.journal_amplitude for r in runs])
        warnings += shaft_range_warning(system, rotor, journal)
    return replace(
        result,
        warnings=(*result.warnings, *warnings),
        summary=summarise(result, system.bearing.radial_clearance),
    )


def _largest_eccentricity(result: AfcResult) -> float | None:
    """The largest eccentricity ratio of any branch point or run point (None if none is
    finite): the runs carry the time-integrated motion that no branch represents."""
    columns = [b.eccentricity_ratio for b in result.branches]
    columns += [r.eccentricity_ratio for r in (result.run_up, result.run_down) if r is not None]
    values = np.concatenate([np.ravel(c) for c in columns] or [np.empty(0)])
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else None
