"""Regenerate the figures of the paper's section 4 (Figs 3–13) for both paper presets.

Kydyrbekuly, Ibrayev & Rakhmatullayeva, "Nonlinear vibrations of the rotor – journal bearings
system", section 4: rigid against elastic mounting (Fig. 3), then rotor and support amplitudes
against oil viscosity (Figs 4, 5), support mass (6, 7), support damping k1 (8, 9), support
stiffness c (10, 11) and radial clearance delta (12, 13), from 0 to 20 000 rpm.

Every curve is rjcalc's exact vertical-rotor AFC (:func:`rjcalc.vertical_afc`: circular
unbalance orbits and whirl-with-unbalance orbits continued in speed, stability in the rotating
frame), drawn as the response a slow run-up shows (thick line, self-excited amplitudes
included) over the branches it comes from (thin: stable solid, unstable dotted). Fig. 3 adds
the paper's own estimator, corrected (:func:`rjcalc.paper_afc`, its run-up), and a few time
integrations of the full nonlinear equations (:func:`rjcalc.simulate`) as the independent check.

The paper's ``m0``, ``c``, ``k1`` are both supports lumped; the legends give them so (rjcalc's
:class:`~rjcalc.model.Support` is per support: half of each). Where the paper does not state the
swept values they are chosen around the caption value (see ``STUDIES``).

Usage (from the repository root)::

    .venv/bin/python examples/paper/make_figures.py [--out DIR] [--quick]
        [--preset paper-as-printed|paper-interpreted|all]

writes ``DIR/<preset>/fig03.png`` ... ``fig13.png`` and ``DIR/<preset>/summary.json`` (the numbers
REPORT.md quotes). ``--quick``: fewer speeds, no time integrations, Fig. 3 only.
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 (after the backend is chosen)
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

import rjcalc as rj  # noqa: E402

PRESETS = ("paper-as-printed", "paper-interpreted")
HERE = Path(__file__).resolve().parent
DEFAULT_OUT = HERE / "figures"
START_RPM, STOP_RPM = 100.0, 20000.0  # the paper: "0 to 20000 rpm" (0 itself has no orbit)
POINTS, QUICK_POINTS = 800, 200  # speeds per AFC (an exact AFC of 800 takes 0.3-3 s here)
MICRONS = 1e6
AMPLITUDE_FLOOR_UM = 0.1  # lower end of the log amplitude axis [um]
FIGURE_SIZE_IN = (10.0, 5.0)  # room for the legend right of the axes
BAR_BASE, BAR_STEP = 0.015, 0.018  # self-excited bars: height of the first, spacing [axes]
#: Time-integration checks of Fig. 3 per preset: (mounting, speed [rpm], simulated time [s]),
#: one or more in each regime the exact AFC shows. Settling is set by physical time constants:
#: at 12000 rpm elastic, 1.5 s left the amplitude 17 % high and 5 s settles it to 0.01 %; the
#: rigid whip orbits grow slowly (at 12000 rpm 5 s left them 8 % low, 7.5 s 0.9 %).
TRANSIENT_POINTS = {
    # the printed orbit's instability is slow at 3000 rpm (e-folding ~40 s): 20 s show that the
    # run settles near it first; at 12000 rpm (e-folding ~3 s) 5 s show the growth
    "paper-as-printed": (
        ("elastic", 3000.0, 20.0),
        ("elastic", 12000.0, 5.0),
        ("rigid", 6000.0, 5.0),
    ),
    "paper-interpreted": (
        ("elastic", 1300.0, 12.0),  # 5 s left the whirl still growing (5 % in the window)
        ("elastic", 5000.0, 5.0),
        ("elastic", 12000.0, 5.0),
        ("elastic", 18000.0, 5.0),
        ("rigid", 2000.0, 5.0),
        # the near-wall half-speed whirl settles slowly: 6 s left it 2 % low, 30 s within 0.1 %
        ("rigid", 3500.0, 30.0),
        ("rigid", 4000.0, 10.0),  # between the whirl's wall end and the whip: no stable orbit
        ("rigid", 6000.0, 10.0),
        ("rigid", 12000.0, 12.0),
    ),
}
MIN_REVOLUTIONS = 120  # at least this many, whatever the simulated time
#: A run counts as settled when its disk orbit radius changes by less than this between the two
#: halves of the steady window (a growing or decaying orbit changes by far more: 1.5 s at
#: 12000 rpm left a 17 % error that was still decaying).
SETTLED_RTOL = 0.01
WORKERS = 2  # time integrations run in parallel (the machine has 2 cores)
#: Colours of the swept values, in order; the paper draws the first red and the last black.
COLOURS = ("tab:red", "tab:orange", "tab:green", "tab:blue", "black")
MOUNTING_COLOURS = {"rigid": "tab:red", "elastic": "tab:blue"}  # as the paper's Fig. 3


# --- the studies ---------------------------------------------------------------------------------


def _support(system: rj.System, **changes: float) -> rj.System:
    """``system`` with per-support values changed (from the paper's lumped ones: / count)."""
    n = system.bearing.count
    per_support = {k: v / n for k, v in changes.items()}
    return replace(system, support=replace(system.support, **per_support))


@dataclass(frozen=True)
class Study:
    """One parameter of section 4: how to set it and which values to sweep.

    values: in the legend's unit, the paper's lumped value for support parameters; when
    ``relative`` they are factors on the preset's own value (the paper states only that one).
    apply(system, value in SI) -> system; si: legend unit -> SI.
    """

    key: str
    symbol: str
    unit: str
    si: float
    values: tuple[float, ...]
    apply: Callable[[rj.System, float], rj.System]
    base: Callable[[rj.System], float]
    relative: bool = False
    stated: str = ""

    def swept(self, system: rj.System) -> tuple[float, ...]:
        """The swept values in the legend's unit for this preset's ``system``."""
        if not self.relative:
            return self.values
        return tuple(f * self.base(system) / self.si for f in self.values)


STUDIES = {
    "viscosity": Study(
        "viscosity",
        "mu",
        "mPa s",
        1e-3,
        (14.99, 22.39, 40.0),
        lambda s, v: replace(s, viscosity=v),
        lambda s: s.viscosity,
        stated="all three stated (glycerol 14.99, turbine oil 22.39, fuel oil 40 mPa s)",
    ),
    "support_mass": Study(
        "support_mass",
        "m0",
        "kg",
        1.0,
        (0.15, 0.3, 0.5, 1.0),
        lambda s, v: _support(s, mass=v),
        lambda s: s.support.mass * s.bearing.count,
        stated="0.15 and 1 kg stated; 0.3 and 0.5 kg chosen between them",
    ),
    "support_damping": Study(
        "support_damping",
        "k1",
        "N s/m",
        1.0,
        (10.0, 21.0, 42.0, 84.0, 168.0),
        lambda s, v: _support(s, damping=v),
        lambda s: s.support.damping * s.bearing.count,
        stated="only 42 N s/m stated; 10 ... 168 chosen (quarter to four times)",
    ),
    "support_stiffness": Study(
        "support_stiffness",
        "c",
        "N/m",
        1.0,
        (0.25, 0.5, 1.0, 2.0, 4.0),
        lambda s, v: _support(s, stiffness=v),
        lambda s: s.support.stiffness * s.bearing.count,
        relative=True,
        stated="only the caption value stated; a quarter to four times it chosen",
    ),
    "clearance": Study(
        "clearance",
        "delta",
        "mm",
        1e-3,
        (0.04, 0.05, 0.06, 0.08, 0.1),
        lambda s, v: replace(s, bearing=replace(s.bearing, radial_clearance=v)),
        lambda s: s.bearing.radial_clearance,
        stated="only 0.06 mm stated; 0.04 ... 0.1 mm chosen",
    ),
}


@dataclass(frozen=True)
class Figure:
    number: int
    study: str  # "mounting" or a key of STUDIES
    quantity: str  # "rotor" or "support"
    title: str


FIGURES = (
    Figure(3, "mounting", "rotor", "Rotor amplitudes, elastic and rigid mounting"),
    Figure(4, "viscosity", "rotor", "Rotor amplitudes, oil viscosity"),
    Figure(5, "viscosity", "support", "Support amplitudes, oil viscosity"),
    Figure(6, "support_mass", "rotor", "Rotor amplitudes, support mass"),
    Figure(7, "support_mass", "support", "Support amplitudes, support mass"),
    Figure(8, "support_damping", "rotor", "Rotor amplitudes, support damping k1"),
    Figure(9, "support_damping", "support", "Support amplitudes, support damping k1"),
    Figure(10, "support_stiffness", "rotor", "Rotor amplitudes, support stiffness c"),
    Figure(11, "support_stiffness", "support", "Support amplitudes, support stiffness c"),
    Figure(12, "clearance", "rotor", "Rotor amplitudes, radial clearance delta"),
    # the paper's caption of Fig. 13 says "Rotor"; as the pair of Fig. 12 it is the support
    Figure(13, "clearance", "support", "Support amplitudes, radial clearance delta"),
)


def _format_value(value: float) -> str:
    return f"{value:.4g}"


def variants(study: str, system: rj.System) -> list[tuple[str, rj.System]]:
    """(legend label, system) for each swept value of ``study`` on the preset's ``system``."""
    if study == "mounting":
        return [("rigid", replace(system, support=None)), ("elastic", system)]
    st = STUDIES[study]
    unit = st.unit
    values = st.swept(system)
    if st.key == "support_stiffness" and min(values) >= 1e3:  # the interpreted kN/m
        return [(f"c = {_format_value(v / 1e3)} kN/m", st.apply(system, v * st.si)) for v in values]
    return [
        (f"{st.symbol} = {_format_value(v)} {unit}", st.apply(system, v * st.si)) for v in values
    ]


# --- computing -----------------------------------------------------------------------------------


def _rpm(omega: float | None) -> float | None:
    return None if omega is None else round(float(rj.rad_s_to_rpm(omega)), 1)


def _um(value: float) -> float | None:
    return round(float(value) * MICRONS, 3) if np.isfinite(value) else None


def resonance_peaks(response, quantity: str, dips: bool = False) -> list[tuple[float, float]]:
    """(speed [rpm], amplitude [um]) of the local maxima (``dips``: minima) of the run-up where
    it and both neighbours are synchronous: the resonance peaks (anti-resonances) passed."""
    amp = getattr(response, f"{quantity}_amplitude")
    amp = -amp if dips else amp
    sync = response.regime == "synchronous"
    rpm = rj.rad_s_to_rpm(response.speeds)
    inner = np.arange(1, len(amp) - 1)
    is_peak = (
        sync[inner - 1]
        & sync[inner]
        & sync[inner + 1]
        & (amp[inner] > amp[inner - 1])
        & (amp[inner] >= amp[inner + 1])
    )
    return [(round(float(rpm[i]), 1), _um(abs(amp[i]))) for i in inner[is_peak]]


def stable_orbit(afc: rj.CircularAfc) -> np.ndarray:
    """Per requested speed: does any branch (synchronous or whirl) have a stable orbit there?
    Where none does, the run-up's self-excited or near-contact point is not a steady orbit (the
    core then shows the nearest end of a whirl branch at the wall)."""
    has = np.zeros(len(afc.run_up.speeds), dtype=bool)
    for branch in afc.branches:
        on_grid = (branch.grid >= 0) & branch.stable
        has[branch.grid[on_grid]] = True
    return has


def _runs(rpm: np.ndarray, mask: np.ndarray) -> list[list[float]]:
    """[first, last] speeds [rpm] of each run of consecutive True entries of ``mask``."""
    flag = np.concatenate([[0], mask.astype(int), [0]])
    edges = np.flatnonzero(np.diff(flag))
    return [[round(float(rpm[a]), 1), round(float(rpm[b - 1]), 1)] for a, b in edges.reshape(-1, 2)]


def whirl_branches(afc: rj.CircularAfc) -> list[dict]:
    """Extent, folds, stable speeds (requested speeds where the branch has a stable point),
    largest amplitude (and the range of its stable points) and eccentricity of each whirl
    branch."""
    grid_rpm = rj.rad_s_to_rpm(afc.run_up.speeds)
    out = []
    for branch in afc.branches:
        if branch.kind != "whirl":
            continue
        rpm = rj.rad_s_to_rpm(branch.speeds)
        stable = np.zeros(len(grid_rpm), dtype=bool)
        stable[branch.grid[(branch.grid >= 0) & branch.stable]] = True
        out.append(
            {
                "rpm_min": round(float(rpm.min()), 1),
                "rpm_max": round(float(rpm.max()), 1),
                "fold_rpm": [round(float(v), 1) for v in rpm[branch.fold]],
                "stable_rpm": _runs(grid_rpm, stable),
                "max_rotor_amplitude_um": _um(np.nanmax(branch.rotor_amplitude)),
                "stable_rotor_amplitude_um": [
                    _um(np.min(branch.rotor_amplitude[branch.stable], initial=np.inf)),
                    _um(np.max(branch.rotor_amplitude[branch.stable], initial=-np.inf)),
                ],
                "max_eccentricity_ratio": round(float(np.nanmax(branch.eccentricity_ratio)), 4),
                "whirl_ratio_min": round(float(np.nanmin(branch.whirl_ratio)), 3),
                "whirl_ratio_max": round(float(np.nanmax(branch.whirl_ratio)), 3),
                "message": branch.message,
            }
        )
    return out


#: speeds [rpm] at which the summary gives the synchronous orbit's e-folding time (the nearest
#: requested speed is used)
E_FOLDING_RPM = (3000.0, 6000.0, 12000.0, 20000.0)


def synchronous_e_folding(afc: rj.CircularAfc) -> list[list[float | None]]:
    """[speed [rpm], e-folding time [s]] of the synchronous orbit at the requested speeds
    nearest to ``E_FOLDING_RPM`` (the largest growth rate of its points there; None where
    it is stable): how fast a departure from it grows, i.e. how fast a whirl develops."""
    grid_rpm = rj.rad_s_to_rpm(afc.run_up.speeds)
    out: list[list[float | None]] = []
    for target in E_FOLDING_RPM:
        i = int(np.argmin(np.abs(grid_rpm - target)))
        rates = [
            float(np.max(b.growth_rate[b.grid == i]))
            for b in afc.branches
            if b.kind == "synchronous" and np.any(b.grid == i)
        ]
        rate = max(rates, default=math.nan)
        e_fold = round(1.0 / rate, 4) if rate > 0.0 else None
        out.append([round(float(grid_rpm[i]), 1), e_fold])
    return out


def afc_summary(system: rj.System, afc: rj.CircularAfc, paper) -> dict:
    """The numbers REPORT.md quotes for one curve (speeds in rpm, amplitudes in um)."""
    up = afc.run_up
    up_rpm = rj.rad_s_to_rpm(up.speeds)
    crit = system.natural_frequencies_rigid_bearings()
    out = {
        "critical_speeds_journals_locked_rpm": [_rpm(w) for w in crit],
        "status": afc.status,
        "message": afc.message,
        "onset_rpm": _rpm(afc.onset),
        "extinction_rpm": _rpm(afc.extinction),
        "zones": [
            {
                "start_rpm": _rpm(z.start),
                "end_rpm": _rpm(z.end),
                "onset_rpm": _rpm(z.onset),
                "extinction_rpm": _rpm(z.extinction),
                "whirl_ratio_min": z.whirl_ratio_min and round(z.whirl_ratio_min, 3),
                "whirl_ratio_max": z.whirl_ratio_max and round(z.whirl_ratio_max, 3),
                "max_rotor_amplitude_um": _um(z.max_rotor_amplitude),
            }
            for z in afc.zones
        ],
        "hopf": [
            {"speed_rpm": _rpm(e.speed), "whirl_ratio": e.whirl_ratio and round(e.whirl_ratio, 3)}
            for e in afc.events
            if e.kind == "hopf"
        ],
        "rotor_peaks_rpm_um": resonance_peaks(up, "rotor"),
        "support_peaks_rpm_um": resonance_peaks(up, "support"),
        "max_run_up_rotor_um": _um(np.nanmax(up.rotor_amplitude)),
        "max_run_up_support_um": _um(np.nanmax(up.support_amplitude)),
        "max_synchronous_run_up_rotor_um": _um(
            np.max(up.rotor_amplitude[up.regime == "synchronous"], initial=-np.inf)
        ),
        "rotor_dips_rpm_um": resonance_peaks(up, "rotor", dips=True),
        "not_synchronous_on_run_up_rpm": _runs(up_rpm, up.regime != "synchronous"),
        "near_contact_on_run_up_rpm": _runs(up_rpm, up.regime == "near_contact"),
        "no_stable_orbit_on_run_up_rpm": _runs(up_rpm, ~stable_orbit(afc)),
        "whirl_branches": whirl_branches(afc),
        "synchronous_e_folding_s": synchronous_e_folding(afc),
        "notes": list(afc.notes),
    }
    if paper is not None:
        out["paper_estimator"] = {
            "message": paper.message,
            "onset_rpm": _rpm(paper.onset),
            "onset_whirl_ratio": paper.onset_whirl_ratio and round(paper.onset_whirl_ratio, 3),
            "unstable_centre_rpm": [[_rpm(a), _rpm(b)] for a, b in paper.zones],
        }
    return out


def paper_estimate(system: rj.System, speeds: np.ndarray):
    """The paper's corrected estimator, or None where it has no elastic element to map onto
    (a rigid shaft on rigid supports)."""
    try:
        return rj.paper_afc(system, speeds)
    except rj.InputError:
        return None


def steady_growth(run) -> float:
    """Relative change of the disk orbit radius ``max |z - mean z|`` from the first to the second
    half of the run's steady window (NaN when the window has too few samples)."""
    z = run.rotor_xy[0, run.steady] + 1j * run.rotor_xy[1, run.steady]
    half = z.size // 2
    if half < 2:
        return math.nan
    first, second = z[:half], z[half:]
    radius = [np.max(np.abs(w - w.mean())) for w in (first, second)]
    return float(radius[1] / radius[0] - 1.0)


def transient_point(args: tuple[str, str, float, float]) -> dict:
    """One time integration of Fig. 3 (in a worker process): preset, mounting, rpm, seconds."""
    preset, mounting, rpm, seconds = args
    system = dict(variants("mounting", rj.get_preset(preset).system))[mounting]
    started = time.perf_counter()
    revolutions = max(MIN_REVOLUTIONS, round(seconds * rpm / 60.0))
    run = rj.simulate(system, rj.rpm_to_rad_s(rpm), revolutions=revolutions)
    return {
        "mounting": mounting,
        "speed_rpm": rpm,
        "rotor_amplitude_um": _um(run.rotor_amplitude),
        "support_amplitude_um": _um(run.support_amplitude),
        "max_eccentricity_ratio": round(run.max_eccentricity_ratio, 4),
        "dominant_frequency_ratio": round(run.dominant_frequency_ratio, 3),
        "whirl_frequency_ratio": round(run.whirl_frequency_ratio, 3),
        "regime": run.regime,
        "steady_window_growth": round(steady_growth(run), 4),
        "settled": run.status == 0 and abs(steady_growth(run)) < SETTLED_RTOL,
        "status": run.status,
        "message": run.message,
        "revolutions": revolutions,
        "seconds": round(time.perf_counter() - started, 1),
    }


def _with_afc(point: dict, afc: rj.CircularAfc) -> dict:
    """A time-integration record with the exact AFC's run-up at its speed (a grid speed)
    beside it: amplitudes, eccentricity, regime and whirl ratio."""
    up = afc.run_up
    i = int(np.argmin(np.abs(rj.rad_s_to_rpm(up.speeds) - point["speed_rpm"])))
    return {
        **point,
        "afc_speed_rpm": _rpm(up.speeds[i]),
        "afc_rotor_amplitude_um": _um(up.rotor_amplitude[i]),
        "afc_support_amplitude_um": _um(up.support_amplitude[i]),
        "afc_eccentricity_ratio": round(float(up.eccentricity_ratio[i]), 4),
        "afc_regime": str(up.regime[i]),
        "afc_whirl_ratio": round(float(up.whirl_ratio[i]), 3),
    }


# --- drawing -------------------------------------------------------------------------------------


def _masked(values: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """``values`` in um where ``keep``, NaN elsewhere (matplotlib breaks the line there);
    each kept run is extended by one point so that stable and unstable pieces meet."""
    grown = keep | np.concatenate([keep[1:], [False]]) | np.concatenate([[False], keep[:-1]])
    return np.where(grown, values * MICRONS, np.nan)


def draw_curve(ax, afc: rj.CircularAfc, quantity: str, colour: str, label: str, row: int) -> None:
    """Run-up response (thick) over the branches (thin; stable solid, unstable dotted), and a
    bar at the foot of the axes (row ``row``) over the speeds where run-up is self-excited:
    solid where a stable whirl orbit is shown, faint where no stable orbit exists (the motion
    then grows to the wall or is not periodic; the thick line is left out)."""
    field = f"{quantity}_amplitude"
    for branch in afc.branches:
        rpm = rj.rad_s_to_rpm(branch.speeds)
        amp = getattr(branch, field)
        ax.plot(rpm, _masked(amp, branch.stable), color=colour, lw=0.8)
        ax.plot(rpm, _masked(amp, ~branch.stable), color=colour, lw=0.8, ls=":")
    up = afc.run_up
    rpm = rj.rad_s_to_rpm(up.speeds)
    excited = up.regime != "synchronous"
    # no stable orbit at all: the core shows the unstable synchronous orbit (whirl ratio 1) or
    # the nearest wall end of a whirl branch (near contact); neither is a steady state
    orbitless = excited & ~stable_orbit(afc)
    amp = getattr(up, field) * MICRONS
    ax.plot(rpm, np.where(orbitless, np.nan, amp), color=colour, lw=2.4, alpha=0.45, label=label)
    level = BAR_BASE + BAR_STEP * row
    bar = {"transform": ax.get_xaxis_transform(), "color": colour, "lw": 3.0}
    ax.plot(rpm, np.where(excited & ~orbitless, level, np.nan), solid_capstyle="butt", **bar)
    ax.plot(rpm, np.where(orbitless, level, np.nan), alpha=0.3, solid_capstyle="butt", **bar)


TRANSIENT_MARKERS = {
    "synchronous": ("o", "settled, synchronous"),
    "self_excited": ("s", "settled, self-excited"),
    "unsettled": ("^", "growing or near contact"),
}


def _transient_marker(point: dict) -> str:
    return TRANSIENT_MARKERS[point["regime"] if point["settled"] else "unsettled"][0]


def draw_figure(fig_spec: Figure, preset: str, curves, extras, out: Path) -> Path:
    """One PNG: ``curves`` = [(label, afc)], ``extras`` = (paper estimates, transient points)."""
    fig, ax = plt.subplots(figsize=FIGURE_SIZE_IN)
    colours = (
        [MOUNTING_COLOURS[label] for label, _ in curves]
        if fig_spec.study == "mounting"
        else list(COLOURS[: len(curves) - 1]) + [COLOURS[-1]]
    )
    for row, ((label, afc), colour) in enumerate(zip(curves, colours, strict=True)):
        draw_curve(ax, afc, fig_spec.quantity, colour, label, row)
    handles, _ = ax.get_legend_handles_labels()
    handles += [
        Line2D([], [], color="grey", lw=2.4, alpha=0.45, label="run-up response"),
        Line2D([], [], color="grey", lw=0.8, label="branch, stable"),
        Line2D([], [], color="grey", lw=0.8, ls=":", label="branch, unstable"),
        Line2D([], [], color="grey", lw=3.0, label="bar: self-excited on run-up"),
        Line2D([], [], color="grey", lw=3.0, alpha=0.3, label="bar: no stable orbit"),
    ]
    paper_runs, transients = extras
    for label, paper in paper_runs:
        amp = getattr(paper.run_up, f"{fig_spec.quantity}_amplitude") * MICRONS
        ax.plot(rj.rad_s_to_rpm(paper.run_up.speeds), amp, color="tab:purple", lw=1.0, ls="-.")
        handles.append(
            Line2D([], [], color="tab:purple", lw=1.0, ls="-.", label=f"paper estimator ({label})")
        )
    if transients:
        for point in transients:
            amp = point[f"{fig_spec.quantity}_amplitude_um"]
            if amp:
                marker = _transient_marker(point)
                colour = MOUNTING_COLOURS[point["mounting"]]
                ax.plot(point["speed_rpm"], amp, marker, mfc="none", mec=colour, ms=8, mew=1.5)
        handles += [
            Line2D([], [], ls="", marker=m, mfc="none", mec="k", label=f"transient, {text}")
            for m, text in TRANSIENT_MARKERS.values()
        ]
    ax.set_yscale("log")
    ax.set_xlim(0.0, STOP_RPM)
    ax.set_ylim(AMPLITUDE_FLOOR_UM, ax.get_ylim()[1])  # one floor for every figure
    ax.set_xlabel("rotor speed [rpm]")
    ax.set_ylabel(f"{fig_spec.quantity} amplitude, zero-to-peak [µm]")
    ax.set_title(f"Fig. {fig_spec.number}: {fig_spec.title} ({preset})", fontsize=10)
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    path = out / f"fig{fig_spec.number:02d}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# --- the run -------------------------------------------------------------------------------------


def run_preset(preset: str, out: Path, quick: bool, pending=None) -> dict:
    """All figures of one preset into ``out/<preset>``; returns its summary. ``pending``: the
    results (an iterator) of its time integrations, or None for none."""
    system = rj.get_preset(preset).system
    points = QUICK_POINTS if quick else POINTS
    # the time-integration speeds are grid points, so the AFC is compared at the same speed
    checked = [rpm for _, rpm, _ in TRANSIENT_POINTS[preset]]
    speeds = rj.rpm_to_rad_s(np.union1d(np.linspace(START_RPM, STOP_RPM, points), checked))
    target = out / preset
    target.mkdir(parents=True, exist_ok=True)
    figures = FIGURES[:1] if quick else FIGURES
    summary: dict = {"preset": preset, "speeds_rpm": [START_RPM, STOP_RPM, points, checked]}
    summary["figures"] = {}
    studies: dict[str, list] = {}
    for spec in figures:
        if spec.study not in studies:
            studies[spec.study] = [
                (label, s, rj.vertical_afc(s, speeds)) for label, s in variants(spec.study, system)
            ]
        curves = studies[spec.study]
        paper_runs = []
        if spec.study == "mounting":
            paper_runs = [
                (label, p)
                for label, s, _ in curves
                if (p := paper_estimate(s, speeds)) is not None
                and np.isfinite(p.run_up.rotor_amplitude).any()
            ]
        transients = None
        if spec.study == "mounting" and pending is not None:
            afcs = {label: afc for label, _, afc in curves}
            transients = [_with_afc(p, afcs[p["mounting"]]) for p in pending]
            summary["transient"] = transients
        draw_figure(
            spec, preset, [(lb, afc) for lb, _, afc in curves], (paper_runs, transients), target
        )
        summary["figures"][f"fig{spec.number:02d}"] = {
            "study": spec.study,
            "quantity": spec.quantity,
            "values_stated": STUDIES[spec.study].stated if spec.study in STUDIES else "as stated",
        }
    for study, curves in studies.items():
        summary.setdefault("studies", {})[study] = {
            label: afc_summary(s, afc, paper_estimate(s, speeds)) for label, s, afc in curves
        }
    (target / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    return summary


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--preset", choices=(*PRESETS, "all"), default="all")
    parser.add_argument(
        "--out",
        type=Path,
        help=f"output directory (default {DEFAULT_OUT}; with --quick a new temporary directory, "
        "so that a quick look never overwrites the committed figures)",
    )
    parser.add_argument(
        "--quick", action="store_true", help="Fig. 3 only, fewer speeds, no time integrations"
    )
    args = parser.parse_args(argv)
    if args.out is None:
        args.out = Path(tempfile.mkdtemp(prefix="rjcalc-paper-")) if args.quick else DEFAULT_OUT
    presets = PRESETS if args.preset == "all" else (args.preset,)
    started = time.perf_counter()
    if args.quick:
        for preset in presets:
            run_preset(preset, args.out, True)
    else:
        with ProcessPoolExecutor(max_workers=WORKERS) as pool:
            pending = {  # all time integrations start at once, the AFCs run meanwhile
                preset: pool.map(transient_point, [(preset, *p) for p in TRANSIENT_POINTS[preset]])
                for preset in presets
            }
            for preset in presets:
                run_preset(preset, args.out, False, pending[preset])
    elapsed = time.perf_counter() - started
    print(f"figures of {', '.join(presets)} written to {args.out} in {elapsed:.0f} s")


if __name__ == "__main__":
    main()
