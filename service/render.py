"""CSV, SVG and PNG representations of curve results (``Accept`` header).

CSV: one header row, then one row per point, in long form (a ``branch`` or ``mode`` column
where a result has several curves), so any CSV reader gets the whole result back; empty cells
stand for null. Plots: matplotlib with the Agg backend, imported only when a plot is asked for:
axes with units (rpm, µm, Hz), stable parts solid and unstable parts dashed, self-excited zones
shaded, a legend.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Sequence
from typing import Any, Protocol, runtime_checkable

CSV = "text/csv"
SVG = "image/svg+xml"
PNG = "image/png"
MICRONS_PER_M = 1.0e6
FIGURE_SIZE_IN = (8.0, 5.0)
PNG_DPI = 110


@runtime_checkable
class Curve(Protocol):
    """A response model that has a table form."""

    def csv_table(self) -> tuple[list[str], list[Sequence[Any]]]: ...


#: Response model class name -> function drawing it on a matplotlib Figure.
PLOTTERS: dict[str, Callable[[Any, Any], None]] = {}


def plotter(name: str) -> Callable[[Callable[[Any, Any], None]], Callable[[Any, Any], None]]:
    """Register a drawing function for the response model class ``name``."""

    def register(draw: Callable[[Any, Any], None]) -> Callable[[Any, Any], None]:
        PLOTTERS[name] = draw
        return draw

    return register


def to_csv(value: Curve) -> bytes:
    """The result's table as CSV (RFC 4180, ``\\r\\n`` line ends), null as an empty cell."""
    header, rows = value.csv_table()
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(header)
    for row in rows:
        writer.writerow(["" if cell is None else _cell(cell) for cell in row])
    return buffer.getvalue().encode()


def _cell(value: Any) -> Any:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # shortest exact round-trip form
    return value


def to_image(value: Any, media: str) -> bytes:
    """SVG or PNG plot of the result (matplotlib, Agg backend, imported here on first use)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIGURE_SIZE_IN, layout="constrained")
    PLOTTERS[type(value).__name__](value, fig)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="svg" if media == SVG else "png", dpi=PNG_DPI)
    return buffer.getvalue()


def render(value: Any, media: str) -> bytes:
    """``value`` in ``media`` (one of :data:`CSV`, :data:`SVG`, :data:`PNG`)."""
    if media == CSV:
        return to_csv(value)
    return to_image(value, media)


def segments(stable: Sequence[bool]) -> list[tuple[int, int, bool]]:
    """Runs of equal stability ``[(start, stop_inclusive, stable)]``; neighbouring runs share
    their boundary point so that the drawn curve has no gap."""
    runs: list[tuple[int, int, bool]] = []
    start = 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[start]:
            runs.append((start, min(i, len(stable) - 1), bool(stable[start])))
            start = i
    return runs


def microns(values: Sequence[float | None]) -> list[float]:
    """Metres -> µm for plotting, null -> NaN (matplotlib leaves a gap)."""
    return [float("nan") if v is None else v * MICRONS_PER_M for v in values]


# --- plots -------------------------------------------------------------------------------------

UNSTABLE_SHADE = {"color": "tab:red", "alpha": 0.12, "linewidth": 0}


def _shade_runs(ax: Any, x: Sequence[float], flags: Sequence[bool], label: str) -> None:
    """Shade from the first to the last x of each run of True ``flags`` (one legend entry)."""
    first = True
    for start, stop, flag in segments(flags):
        if flag:
            last = stop if flags[stop] else stop - 1  # the run's own last point
            ax.axvspan(x[start], x[last], label=label if first else None, **UNSTABLE_SHADE)
            first = False


def _stability_lines(
    ax: Any,
    x: Sequence[float],
    y: Sequence[float],
    stable: Sequence[bool],
    color: str,
    label: str | None,
) -> None:
    """A curve drawn solid where ``stable`` and dashed elsewhere; its legend entry is solid."""
    if label is not None:
        ax.plot([], [], color=color, linestyle="-", label=label)
    for start, stop, ok in segments(stable):
        ax.plot(
            x[start : stop + 1], y[start : stop + 1], color=color, linestyle="-" if ok else "--"
        )


#: Log decrements shown [-]: overdamped modes reach 1e5 and would flatten the interesting range.
LOG_DECREMENT_VIEW = (-2.0, 5.0)


def _log_decrement_limits(modes: Sequence[Any]) -> tuple[float, float]:
    values = [v for m in modes for v in m.log_decrement if v is not None]
    if not values:
        return LOG_DECREMENT_VIEW
    lo = max(min(min(values), -0.1), LOG_DECREMENT_VIEW[0])
    hi = min(max(max(values), 0.1), LOG_DECREMENT_VIEW[1])
    pad = 0.05 * (hi - lo)
    return lo - pad, hi + pad


@plotter("StabilityResponse")
def plot_stability(value: Any, fig: Any) -> None:
    """Campbell diagram (frequency over speed, 1x and 0.5x lines) above the log decrements."""
    c = value.campbell
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    speeds = c.speed_rpm
    for ax in (top, bottom):
        _shade_runs(ax, speeds, [not s for s in c.stable], "unstable speeds")
    for k, mode in enumerate(c.modes):
        # a real eigenvalue (no log decrement) is no oscillation: not drawn on the Campbell plot
        freq = [
            float("nan") if f is None or d is None else f
            for f, d in zip(mode.frequency_hz, mode.log_decrement, strict=True)
        ]
        logdec = [float("nan") if v is None else v for v in mode.log_decrement]
        stable_mode = [d is not None and d > 0 for d in mode.log_decrement]
        color = f"C{k % 10}"
        name = f"mode {k + 1} ({mode.direction[len(speeds) // 2]})"
        _stability_lines(top, speeds, freq, stable_mode, color, name)
        bottom.plot(speeds, logdec, color=color)
    spin_hz = [s / 60.0 for s in speeds]
    top.plot(speeds, spin_hz, color="0.4", linewidth=0.8, linestyle=":", label="1x spin")
    top.plot(
        speeds,
        [0.5 * f for f in spin_hz],
        color="0.6",
        linewidth=0.8,
        linestyle="-.",
        label="0.5x spin",
    )
    if value.threshold_rpm is not None:
        for ax in (top, bottom):
            ax.axvline(value.threshold_rpm, color="tab:red", linewidth=1.0)
        top.annotate(
            f"onset {value.threshold_rpm:.0f} rpm",
            (value.threshold_rpm, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(4, -14),
            textcoords="offset points",
            color="tab:red",
        )
    bottom.axhline(0.0, color="k", linewidth=0.6)
    bottom.set_ylim(*_log_decrement_limits(c.modes))
    top.set_ylabel("frequency [Hz]")
    top.set_title("Campbell diagram (solid: damped mode, dashed: growing mode)")
    top.legend(fontsize="small", loc="upper left", ncols=2)
    bottom.set_ylabel("log decrement [-]")
    bottom.set_xlabel("rotor speed [rpm]")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)


BRANCH_COLORS = {"synchronous": "tab:blue", "whirl": "tab:orange"}
RUN_STYLES = {"run_up": ("tab:green", "^", "run-up"), "run_down": ("tab:purple", "v", "run-down")}
RUN_MARKERS = 25  # markers along a run-up/run-down curve (direction cue, not every point)
NEAR_CONTACT_LINE = 0.9  # film.NEAR_CONTACT_ECCENTRICITY, drawn as a reference line


def _none_to_nan(values: Sequence[float | None]) -> list[float]:
    return [float("nan") if v is None else v for v in values]


@plotter("AfcResponse")
def plot_afc(value: Any, fig: Any) -> None:
    """Rotor amplitude [µm] over speed by branch (solid stable, dashed unstable), the run-up and
    run-down seen by a user, self-excited zones shaded, events marked; eccentricity below."""
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1.4))
    for ax in (top, bottom):
        for i, zone in enumerate(value.zones):
            label = "self-excited zone" if i == 0 and ax is top else None
            ax.axvspan(zone.start_rpm, zone.end_rpm, label=label, **UNSTABLE_SHADE)
    labelled: set[str] = set()
    for branch in value.branches:
        speeds = _none_to_nan(branch.speed_rpm)
        color = BRANCH_COLORS[branch.kind]
        label = None if branch.kind in labelled else f"{branch.kind} branch"
        labelled.add(branch.kind)
        _stability_lines(
            top, speeds, microns(branch.rotor_amplitude_m), branch.stable, color, label
        )
        _stability_lines(
            bottom, speeds, _none_to_nan(branch.eccentricity_ratio), branch.stable, color, None
        )
    for name in ("run_up", "run_down"):
        run = getattr(value, name)
        if run is None:
            continue
        color, marker, label = RUN_STYLES[name]
        top.plot(
            _none_to_nan(run.speed_rpm),
            microns(run.rotor_amplitude_m),
            color=color,
            marker=marker,
            markersize=4,
            markevery=max(1, len(run.speed_rpm) // RUN_MARKERS),
            linewidth=0.8,
            label=label,
        )
    for i, event in enumerate(value.events):
        top.axvline(event.speed_rpm, color="0.3", linewidth=0.7, linestyle=":")
        top.annotate(
            event.kind,
            (event.speed_rpm, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(3, -12 - 11 * (i % 3)),  # staggered: close events stay readable
            textcoords="offset points",
            fontsize="small",
            color="0.3",
        )
    bottom.axhline(
        NEAR_CONTACT_LINE, color="tab:red", linewidth=0.8, linestyle="-.", label="near contact"
    )
    top.set_ylabel("rotor amplitude [µm] (0-peak)")
    top.set_title(
        f"Amplitude–frequency characteristic (method: {value.method_used}; "
        "solid stable, dashed unstable)"
    )
    top.legend(fontsize="small", loc="upper left")
    bottom.set_ylabel("eccentricity ratio [-]")
    bottom.set_xlabel("rotor speed [rpm]")
    bottom.set_ylim(0.0, 1.0)
    bottom.legend(fontsize="small", loc="upper left")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)


REGIME_COLORS = {"synchronous": "tab:blue", "self_excited": "tab:red", "near_contact": "black"}
MS_PER_S = 1.0e3


@plotter("TransientResponse")
def plot_transient(value: Any, fig: Any) -> None:
    """One speed: the steady orbits, the time series and the spectrum; a sweep: amplitude over
    speed coloured by regime."""
    if value.sweep is not None:
        _plot_sweep(value.sweep, fig)
        return
    ts, spectrum = value.time_series, value.spectrum
    grid = fig.add_gridspec(2, 2, width_ratios=(1, 1.4))
    orbit, series, lines = (fig.add_subplot(grid[:, 0]), fig.add_subplot(grid[0, 1]),
                            fig.add_subplot(grid[1, 1]))  # fmt: skip
    time = _none_to_nan(ts.time_s)
    steady = [t >= ts.steady_from_s for t in time]
    for name, x, y in (("rotor", ts.rotor_x_m, ts.rotor_y_m),
                       ("journal", ts.journal_x_m, ts.journal_y_m),
                       ("support", ts.support_x_m, ts.support_y_m)):  # fmt: skip
        if x is None or y is None:
            continue
        xs = [v for v, keep in zip(microns(x), steady, strict=True) if keep]
        ys = [v for v, keep in zip(microns(y), steady, strict=True) if keep]
        orbit.plot(xs, ys, linewidth=0.8, label=name)
    orbit.set_aspect("equal", adjustable="datalim")
    orbit.set_xlabel("x [µm]")
    orbit.set_ylabel("y [µm]")
    orbit.set_title(f"steady orbits at {value.speed_rpm:.0f} rpm ({value.regime})")
    orbit.legend(fontsize="small")
    time_ms = [t * MS_PER_S for t in time]
    series.plot(time_ms, microns(ts.rotor_x_m), linewidth=0.6, label="rotor x")
    series.plot(time_ms, microns(ts.rotor_y_m), linewidth=0.6, label="rotor y")
    if time_ms:  # a run stopped at its start (contact) has no series to shade
        series.axvspan(ts.steady_from_s * MS_PER_S, time_ms[-1], color="0.9", label="steady window")
    series.set_xlabel("time [ms]")
    series.set_ylabel("displacement [µm]")
    series.legend(fontsize="small", ncols=3, loc="upper right")
    spin_hz = value.speed_rpm / 60.0
    order = [f / spin_hz if f is not None else float("nan") for f in spectrum.frequency_hz]
    lines.plot(order, microns(spectrum.amplitude_m), color="tab:blue", linewidth=0.8)
    for mark, style in ((1.0, ":"), (0.5, "-.")):
        lines.axvline(mark, color="0.5", linestyle=style, linewidth=0.8, label=f"{mark:g}x spin")
    lines.set_xlabel("whirl frequency / spin [-] (negative: backward)")
    lines.set_ylabel("amplitude [µm]")
    lines.legend(fontsize="small")
    for ax in (orbit, series, lines):
        ax.grid(True, alpha=0.3)


def _plot_sweep(sweep: Any, fig: Any) -> None:
    ax = fig.subplots()
    speeds = _none_to_nan(sweep.speed_rpm)
    amplitude = microns(sweep.rotor_amplitude_m)
    ax.plot(speeds, amplitude, color="0.6", linewidth=0.8)
    for regime, color in REGIME_COLORS.items():
        picked = [(s, a) for s, a, r in zip(speeds, amplitude, sweep.regime, strict=True)
                  if r == regime]  # fmt: skip
        if picked:
            xs, ys = zip(*picked, strict=True)
            ax.scatter(xs, ys, color=color, s=14, label=regime.replace("_", "-"), zorder=3)
    _shade_runs(ax, speeds, [r == "self_excited" for r in sweep.regime], "self-excited")
    ax.set_xlabel("rotor speed [rpm]")
    ax.set_ylabel("rotor amplitude [µm] (0-peak)")
    ax.set_title(f"transient run-{sweep.direction}: steady amplitude at each speed")
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
