"""From validated requests to core calls and back: the work behind each analysis route.

Each ``run_*`` function takes a request model, calls the core (SI, rad/s) and returns the
response model (rpm, Hz). Routes stay thin: they hand these functions to the engine together
with the request's work estimate (``*_cost``, in units of about 1 ms of compute).
:func:`preset_jobs` lists what the warm-up computes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np
from pydantic import BaseModel

from rjcalc import oils, presets, transient
from rjcalc.afc import circular, loaded, paper
from rjcalc.errors import InputError
from rjcalc.film.forces import NEAR_CONTACT_ECCENTRICITY
from rjcalc.linear import equilibrium, stability

from .errors import NotFound
from .schemas.afc import AfcParts, AfcRequest, AfcResponse
from .schemas.bearing import BearingRequest, BearingResponse
from .schemas.catalogue import (
    OilsResponse,
    PresetResponse,
    PresetsResponse,
    PresetSummary,
)
from .schemas.common import OutModel, SpeedRange
from .schemas.stability import StabilityRequest, StabilityResponse
from .schemas.system import OilIn, SystemIn
from .schemas.transient import TransientRequest, TransientResponse

#: L/D above which the short-bearing (Ocvirk) film is a rough approximation.
SHORT_BEARING_MAX_L_OVER_D = 0.5
#: L/D below which the infinitely-long (Sommerfeld/Gümbel) film is a rough approximation.
LONG_BEARING_MIN_L_OVER_D = 2.0


@dataclass(frozen=True)
class Job:
    """One warm-up computation: ``engine.result(analysis, request, compute)`` (``compute`` a
    picklable task for the worker pool)."""

    name: str
    analysis: str
    request: BaseModel
    compute: Callable[[], OutModel]


def model_warnings(system: SystemIn) -> list[str]:
    """Where the chosen film model is used outside the geometry it was derived for."""
    bearing = system.bearing
    ratio = bearing.length_m / bearing.journal_diameter_m
    if bearing.film_model.startswith("short") and ratio > SHORT_BEARING_MAX_L_OVER_D:
        return [
            f"film_model: the short-bearing film is derived for L/D -> 0 and is approximate at "
            f"L/D = {ratio:.3g} (> {SHORT_BEARING_MAX_L_OVER_D}); it overestimates the film force"
        ]
    if bearing.film_model.startswith("long") and ratio < LONG_BEARING_MIN_L_OVER_D:
        return [
            f"film_model: the long-bearing film is derived for L/D -> infinity and is "
            f"approximate at L/D = {ratio:.3g} (< {LONG_BEARING_MIN_L_OVER_D}); it "
            "overestimates the film force"
        ]
    return []


def near_contact_warning(max_eps: float | None) -> list[str]:
    """A warning when the eccentricity ratio reaches the near-contact bound."""
    if max_eps is not None and max_eps >= NEAR_CONTACT_ECCENTRICITY:
        return [
            f"near_contact: eccentricity ratio reaches {max_eps:.3g} (>= "
            f"{NEAR_CONTACT_ECCENTRICITY}): the film is thin, the isoviscous rigid-surface "
            "model is at its limit"
        ]
    return []


# --- bearing point -------------------------------------------------------------------------------

BEARING_COST = 1.0


def run_bearing(request: BearingRequest) -> BearingResponse:
    """Equilibrium of one bearing (:func:`rjcalc.equilibrium.bearing_point`)."""
    system = request.system.to_core()
    load = system.static_load_per_bearing if request.load_n is None else request.load_n
    point = equilibrium.bearing_point(system.bearing, system.viscosity, request.speed_rad_s(), load)
    warnings = model_warnings(request.system) + near_contact_warning(point.eccentricity_ratio)
    return BearingResponse.from_core(request, point, warnings)


# --- linear stability ----------------------------------------------------------------------------

#: Work of one speed of a stability map [cost units ~ 1 ms]: measured 0.025-0.08 ms per speed
#: (rigid rotor 2 modes - flexible shaft on elastic supports 6 modes), rounded up.
STABILITY_COST_PER_SPEED = 0.1


def stability_cost(request: StabilityRequest) -> float:
    return STABILITY_COST_PER_SPEED * request.speed.points


def run_stability(request: StabilityRequest) -> StabilityResponse:
    """Campbell data and onset (:func:`rjcalc.stability.stability_map`)."""
    result = stability.stability_map(request.system.to_core(), request.speed.rad_s())
    return StabilityResponse.from_core(request, result, model_warnings(request.system))


# --- amplitude-frequency characteristic ---------------------------------------------------------

#: Work of one speed by method [cost units ~ 1 ms], measured on 2-6 coordinate systems and
#: rounded up: exact circular orbits ~0.3 ms (2000 speeds in 0.6 s), paper ~0.03-0.3 ms, harmonic
#: balance ~6 ms (with Hill stability and the truncation check); transient: per simulated
#: revolution, both sweeps.
AFC_COST_PER_SPEED = {"exact": 1.0, "paper": 0.5, "hbm": 8.0}
HBM_START_HARMONICS = 3
TRANSIENT_COST_PER_REVOLUTION = 40.0  # measured 20-27 ms per revolution (one BLAS thread)
TRANSIENT_SWEEPS = 2  # run-up and run-down


def resolve_method(request: AfcRequest) -> str:
    """``auto`` -> exact (vertical, unloaded) or hbm (horizontal, loaded)."""
    if request.method != "auto":
        return request.method
    return "exact" if request.system.orientation == "vertical" else "hbm"


def afc_cost(request: AfcRequest) -> float:
    method = resolve_method(request)
    points = request.speed.points
    if method == "transient":
        revolutions = request.transient.revolutions
        return TRANSIENT_COST_PER_REVOLUTION * TRANSIENT_SWEEPS * revolutions * points
    if method == "hbm":
        return AFC_COST_PER_SPEED["hbm"] * hbm_work_factor(request) * points + hbm_whirl_cost(
            request
        )
    return AFC_COST_PER_SPEED[method] * points


def hbm_work_factor(request: AfcRequest) -> float:
    """Harmonic balance work relative to the measured case (H = 3, 2 real coordinates): the
    dense Jacobian solves grow like the square of the unknowns per speed (the cube per solve,
    fewer steps), i.e. like ``(H/3)^2 (n_real/2)^2``. An adaptive run is costed at its start
    (H = 3): it usually converges there, but can grow to H = 24."""
    harmonics = request.hbm.harmonics or HBM_START_HARMONICS
    n_real = request.system.to_core().layout.n_real
    return (harmonics / HBM_START_HARMONICS) ** 2 * (n_real / 2) ** 2


def hbm_whirl_cost(request: AfcRequest) -> float:
    """Upper bound of the time integration beyond the onset (charged up front: whether the
    orbit is unstable is known only afterwards): run-up and run-down samples plus the run-down's
    hysteresis probes (:mod:`rjcalc.loaded`)."""
    samples = request.hbm.whirl_samples
    if samples == 0:
        return 0.0
    runs = TRANSIENT_SWEEPS * samples + loaded.HYSTERESIS_PROBES
    return TRANSIENT_COST_PER_REVOLUTION * request.hbm.whirl_revolutions * runs


def unstable_intervals(speeds: np.ndarray, stable: np.ndarray) -> list[tuple[float, float]]:
    """Runs of consecutive unstable points ``[(first speed, last speed)]`` (rad/s)."""
    intervals: list[tuple[float, float]] = []
    start = None
    for i, ok in enumerate(np.asarray(stable, dtype=bool)):
        if not ok and start is None:
            start = i
        if start is not None and (ok or i == len(stable) - 1):
            stop = i if not ok else i - 1
            intervals.append((float(speeds[start]), float(speeds[stop])))
            start = None
    return intervals


def _paper_parts(request: AfcRequest) -> AfcParts:
    result = paper.paper_afc(request.system.to_core(), request.speed.rad_s())
    whirl_range = result.whirl_speed_range
    return AfcParts(
        method_used="paper",
        branches=result.branches,
        events=result.events,
        run_up=None,
        run_down=None,
        zones=result.zones,
        onset=result.onset,
        # on run-down the whirl persists while a whirl orbit exists: down to its lowest speed
        extinction=None if whirl_range is None else whirl_range[0],
        status=result.status,
        message=result.message,
        notes=list(result.notes),
    )


def _hbm_parts(request: AfcRequest) -> AfcParts:
    result = loaded.loaded_afc(
        request.system.to_core(),
        request.speed.rad_s(),
        harmonics=request.hbm.harmonics,
        whirl_samples=request.hbm.whirl_samples,
        revolutions=request.hbm.whirl_revolutions,
        steady_revolutions=max(2, request.hbm.whirl_revolutions // 4),
    )
    hbm = result.hbm
    change = "n/a" if hbm.truncation_change is None else f"{hbm.truncation_change:.2g}"
    notes = [
        f"harmonic balance with {hbm.harmonics} harmonics and {hbm.samples} AFT samples; "
        f"doubling both changed the amplitudes by {change} (relative); stability by Hill's method",
        "where the synchronous orbit is unstable the run-up/run-down show time integration of the "
        f"full equations at up to {request.hbm.whirl_samples} speeds per sweep "
        f"({request.hbm.whirl_revolutions} revolutions each); speeds in between are not reported",
    ]
    return _parts(result, "hbm", notes)


def _parts(result: Any, method: str, notes: list[str]) -> AfcParts:
    """:class:`AfcParts` of a core AFC result with branches, events, runs, zones and
    onset/extinction (:mod:`rjcalc.circular`, :mod:`rjcalc.loaded`)."""
    return AfcParts(
        method_used=method,
        branches=result.branches,
        events=[(e.kind, e.speed) for e in result.events],
        run_up=result.run_up,
        run_down=result.run_down,
        zones=result.zones,
        onset=result.onset,
        extinction=result.extinction,
        status=result.status,
        message=result.message,
        notes=notes,
    )


def _exact_parts(request: AfcRequest) -> AfcParts:
    result = circular.vertical_afc(request.system.to_core(), request.speed.rad_s())
    notes = [
        "exact circular orbits of the unloaded isotropic rotor, continued through folds; "
        "stability from the rotating-frame eigenvalues",
        "in a self-excited regime the run-up/run-down amplitudes are those of the free "
        "circular whirl (no unbalance)",
    ]
    return _parts(result, "exact", notes)


@dataclass(frozen=True)
class _Run:
    """A transient sweep in the shape of an AFC run-up/run-down."""

    speeds: np.ndarray
    rotor_amplitude: np.ndarray
    support_amplitude: np.ndarray
    whirl_ratio: np.ndarray
    regime: np.ndarray


def _as_run(sweep: Any) -> _Run:
    order = np.argsort(sweep.speed)  # ascending speed, as the other methods report runs
    return _Run(
        sweep.speed[order], sweep.rotor_amplitude[order], sweep.support_amplitude[order],
        sweep.whirl_frequency_ratio[order], sweep.regime[order],
    )  # fmt: skip


def _transient_parts(request: AfcRequest) -> AfcParts:
    system = request.system.to_core()
    options = {
        "revolutions": request.transient.revolutions,
        "steady_revolutions": request.transient.steady_revolutions,
    }
    runs = {d: transient.stepped_run(system, request.speed.rad_s(), direction=d, **options)
            for d in ("up", "down")}  # fmt: skip
    up, down = _as_run(runs["up"]), _as_run(runs["down"])
    zones = [
        z
        for run in (up, down)
        for z in unstable_intervals(run.speeds, run.regime != "self_excited")
    ]
    up_excited = up.speeds[up.regime == "self_excited"]
    down_excited = down.speeds[down.regime == "self_excited"]
    return AfcParts(
        method_used="transient",
        branches=[],
        events=[],
        run_up=up,
        run_down=down,
        zones=_merge(zones),
        # first self-excited speed on the way up, last one on the way down
        onset=float(up_excited.min()) if up_excited.size else None,
        extinction=float(down_excited.min()) if down_excited.size else None,
        status=-1 if any(np.any(r.status < 0) for r in runs.values()) else 0,
        message=f"quasi-static run-up and run-down over {request.speed.points} speeds",
        notes=[
            "time integration of the full nonlinear equations at each speed, started from the "
            "previous speed's end state; onset/extinction are grid speeds, not refined",
            "no solution branches: a transient run shows the attracting motion only",
        ],
    )


def _merge(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Union of overlapping speed intervals, sorted."""
    merged: list[tuple[float, float]] = []
    for start, end in sorted(intervals):
        if merged and start <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(end, merged[-1][1]))
        else:
            merged.append((start, end))
    return merged


AFC_METHODS = {
    "exact": _exact_parts,
    "transient": _transient_parts,
    "paper": _paper_parts,
    "hbm": _hbm_parts,
}


def run_afc(request: AfcRequest) -> AfcResponse:
    """The AFC by the requested (or automatically chosen) method."""
    method = resolve_method(request)
    if method not in AFC_METHODS:
        raise InputError("method", f"method {method!r} is not available in this build")
    parts = AFC_METHODS[method](request)
    largest_eps = [float(np.nanmax(b.eccentricity_ratio)) for b in parts.branches if len(b.speeds)]
    warnings = model_warnings(request.system) + near_contact_warning(
        max(largest_eps) if largest_eps else None
    )
    return AfcResponse.from_parts(parts, warnings)


# --- transient -----------------------------------------------------------------------------------


def transient_cost(request: TransientRequest) -> float:
    speeds = 1 if request.speed is None else request.speed.points
    return TRANSIENT_COST_PER_REVOLUTION * request.revolutions * speeds


#: A synchronous run whose orbit still changes by more than this over the steady window
#: (``steady_change``, relative) is not settled: twice the 0.5 % agreement the fast methods are
#: held to, so that a warned-of run is one whose amplitude cannot serve as a reference.
SETTLED_CHANGE = 0.01


def unsettled_warning(result: Any) -> list[str]:
    """A run called synchronous whose steady window still carries a large non-synchronous share,
    or whose orbit still changes over the window (a slow drift, e.g. of a soft support, that the
    spectrum puts in its mean), is a start transient that has not died out (the regime rule of
    :mod:`rjcalc.transient` calls decaying content synchronous): its amplitudes are not yet the
    steady ones."""
    if result.regime != "synchronous":
        return []
    share, change = result.nonsynchronous_fraction, result.steady_change
    if share > transient.SELF_EXCITED_SHARE:
        return [
            f"not settled: {share:.0%} of the steady window's motion is non-synchronous and "
            "decaying; amplitudes are not steady yet: simulate more revolutions"
        ]
    if change > SETTLED_CHANGE:
        return [
            f"not settled: the orbit still changes by {change:.1%} over the steady window; "
            "amplitudes are not steady yet: simulate more revolutions"
        ]
    return []


def run_transient(request: TransientRequest) -> TransientResponse:
    """One speed (:func:`rjcalc.transient.simulate`) or a run (:func:`rjcalc.transient.sweep`)."""
    system = request.system.to_core()
    options = {
        "revolutions": request.revolutions,
        "steady_revolutions": request.steady_revolutions,
        "samples_per_revolution": request.samples_per_revolution,
    }
    warnings = model_warnings(request.system)
    if request.speed is None:
        result = transient.simulate(system, request.speed_rad_s(), **options)
        warnings += near_contact_warning(result.max_eccentricity_ratio) + unsettled_warning(result)
        return TransientResponse.from_run(request, result, warnings)
    sweep = transient.stepped_run(
        system, request.speed.rad_s(), direction=request.direction, **options
    )
    warnings += near_contact_warning(float(np.nanmax(sweep.max_eccentricity_ratio)))
    return TransientResponse.from_sweep(sweep, warnings)


# --- catalogues -----------------------------------------------------------------------------------


def oil_catalogue() -> OilsResponse:
    """ISO VG grades and the paper's fluids (:func:`rjcalc.oils.catalogue`)."""
    grades, fluids = oils.catalogue()
    return OilsResponse.from_core(grades, fluids)


def preset_list() -> PresetsResponse:
    return PresetsResponse(
        presets=[
            PresetSummary(name=p.name, title=p.title, description=p.description)
            for p in map(presets.get_preset, presets.preset_names())
        ]
    )


def preset_detail(name: str) -> PresetResponse:
    """A preset as a request-ready body: oil by grade where the preset names one."""
    if name not in presets.preset_names():
        known = ", ".join(presets.preset_names())
        raise NotFound(("path", "name"), f"no preset named {name!r}; known: {known}")
    p = presets.get_preset(name)
    body = SystemIn.from_core(p.system)
    if p.oil_grade is not None:
        oil = OilIn(grade=p.oil_grade, temperature_c=p.oil_temperature_c)
        body = body.model_copy(update={"oil": oil})
    return PresetResponse(
        name=p.name,
        title=p.title,
        description=p.description,
        source=p.source,
        assumptions=list(p.assumptions),
        system=body,
        speed=SpeedRange(
            start_rpm=p.speed.start_rpm, stop_rpm=p.speed.stop_rpm, points=p.speed.points
        ),
    )


def preset_jobs() -> list[Job]:
    """The presets' stability and AFC (method auto) over their default speed ranges, built
    exactly as a client would send them, so that those requests hit the cache."""
    stability_jobs: list[Job] = []
    afc_jobs: list[Job] = []
    for name in presets.preset_names():
        detail = preset_detail(name)
        stab = StabilityRequest(system=detail.system, speed=detail.speed)
        afc = AfcRequest(system=detail.system, speed=detail.speed)
        stability_jobs.append(
            Job(f"{name}/stability", "stability", stab, partial(run_stability, stab))
        )
        afc_jobs.append(Job(f"{name}/afc", "afc", afc, partial(run_afc, afc)))
    jobs = stability_jobs + afc_jobs  # the cheap ones first
    return jobs
