"""``POST /v1/transient``: time integration at one speed, or a quasi-static run-up/run-down."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal

import numpy as np
from pydantic import ConfigDict, Field, model_validator

from rjcalc.model import rpm_to_rad_s

from .common import (
    MIN_RPM,
    Integer,
    OutModel,
    Sanitiser,
    SpeedRange,
    StrictModel,
    absent_or_null,
    relation_error,
)
from .system import SystemIn

HZ_PER_RAD_S = 1.0 / (2.0 * np.pi)
RPM_PER_RAD_S = 60.0 * HZ_PER_RAD_S
#: Response field <- core attribute, for the scalar results.
_SCALARS = (
    ("rotor_amplitude_m", "rotor_amplitude"),
    ("journal_amplitude_m", "journal_amplitude"),
    ("support_amplitude_m", "support_amplitude"),
    ("max_eccentricity_ratio", "max_eccentricity_ratio"),
    ("dominant_frequency_ratio", "dominant_frequency_ratio"),
    ("subsynchronous_fraction", "subsynchronous_fraction"),
    ("steady_change", "steady_change"),
)
#: Spectrum lines kept: |frequency| up to this many times the spin (higher content is tiny).
SPECTRUM_MAX_ORDER = 4.0


class TransientRequest(StrictModel):
    """One speed (``speed_rpm``) or a run (``speed`` range, ``direction``): exactly one."""

    # the document states the choice _consistent enforces: exactly one of the two is null
    model_config = ConfigDict(
        json_schema_extra={
            "oneOf": [
                {"title": "OneSpeed", "properties": {"speed": absent_or_null("object")}},
                {"title": "SpeedRun", "properties": {"speed_rpm": absent_or_null("number")}},
            ]
        }
    )

    system: SystemIn
    speed_rpm: float | None = Field(None, ge=MIN_RPM, description="One rotor speed [rpm]")
    speed: SpeedRange | None = Field(
        None, description="A quasi-static sweep: each speed starts from the previous end state"
    )
    direction: Literal["up", "down"] = Field("up", description="Sweep direction (with speed)")
    revolutions: Integer = Field(200, ge=10, description="Revolutions simulated (per speed)")
    steady_revolutions: Integer = Field(
        50, ge=2, description="Last revolutions analysed (steady window); < revolutions"
    )
    samples_per_revolution: Integer = Field(64, ge=16, le=512, description="Output sampling")
    max_output_points: Integer = Field(
        4000, ge=100, le=100_000, description="Time series are decimated to at most this"
    )

    @model_validator(mode="after")
    def _consistent(self) -> TransientRequest:
        if (self.speed_rpm is None) == (self.speed is None):
            raise ValueError("give exactly one of speed_rpm (one speed) or speed (a sweep)")
        if not self.steady_revolutions < self.revolutions:
            raise relation_error(
                f"steady_revolutions ({self.steady_revolutions}) must be smaller than "
                f"revolutions ({self.revolutions})"
            )
        return self

    def speed_rad_s(self) -> float:
        assert self.speed_rpm is not None
        return float(rpm_to_rad_s(self.speed_rpm))


class TimeSeries(OutModel):
    """Decimated orbit time series (columnar) [s, m]; support null for rigid supports."""

    time_s: list[float | None]
    rotor_x_m: list[float | None]
    rotor_y_m: list[float | None]
    journal_x_m: list[float | None]
    journal_y_m: list[float | None]
    support_x_m: list[float | None] | None
    support_y_m: list[float | None] | None
    eccentricity_ratio: list[float | None]
    steady_from_s: float = Field(description="Start of the steady (analysed) window [s]")


class SpectrumOut(OutModel):
    """Two-sided amplitude spectrum of the disk orbit z = x + iy (negative: backward whirl)."""

    frequency_hz: list[float | None]
    amplitude_m: list[float | None]


class SweepOut(OutModel):
    """Per-speed results of a quasi-static run (columnar)."""

    direction: Literal["up", "down"]
    speed_rpm: list[float | None]
    rotor_amplitude_m: list[float | None]
    journal_amplitude_m: list[float | None]
    support_amplitude_m: list[float | None]
    max_eccentricity_ratio: list[float | None]
    dominant_frequency_ratio: list[float | None]
    subsynchronous_fraction: list[float | None]
    steady_change: list[float | None]
    regime: list[Literal["synchronous", "self_excited", "near_contact"]]


class TransientResponse(OutModel):
    """The steady response at ``speed_rpm`` (for a sweep: at its last speed) and its series."""

    speed_rpm: float
    rotor_amplitude_m: float | None
    journal_amplitude_m: float | None
    support_amplitude_m: float | None
    max_eccentricity_ratio: float | None
    dominant_frequency_ratio: float | None = Field(description="Largest spectral peak / spin")
    subsynchronous_fraction: float | None = Field(
        description="Share of spectral energy below 0.9x spin"
    )
    steady_change: float | None = Field(
        description="How much the disk orbit still changes over the steady window: the larger "
        "change of its amplitude and of its centre between the window's halves, over its "
        "amplitude (~1e-6 when settled; above 0.01 the response carries a not-settled warning)"
    )
    regime: Literal["synchronous", "self_excited", "near_contact"]
    time_series: TimeSeries | None = Field(description="Decimated orbit (null for a sweep)")
    spectrum: SpectrumOut | None = Field(description="Disk orbit spectrum (null for a sweep)")
    sweep: SweepOut | None = Field(description="Per-speed results of a run (null: one speed)")
    status: int
    message: str
    warnings: list[str]

    @classmethod
    def from_run(
        cls, request: TransientRequest, result: Any, warnings: list[str]
    ) -> TransientResponse:
        """One speed (:class:`rjcalc.transient.TransientResult`)."""
        clean = Sanitiser()
        scalars = {name: clean.scalar(name, getattr(result, attr)) for name, attr in _SCALARS}
        return cls(
            speed_rpm=float(result.speed * RPM_PER_RAD_S),
            **scalars,
            regime=result.regime,
            time_series=_series(result, request.max_output_points, clean),
            spectrum=_spectrum(result, clean),
            sweep=None,
            status=result.status,
            message=result.message,
            warnings=warnings + clean.warnings(),
        )

    @classmethod
    def from_sweep(cls, sweep: Any, warnings: list[str]) -> TransientResponse:
        """A run (:class:`rjcalc.transient.TransientSweep`): scalars of its last speed."""
        clean = Sanitiser()
        scalars = {name: clean.scalar(name, getattr(sweep, attr)[-1]) for name, attr in _SCALARS}
        failed = int(np.count_nonzero(np.asarray(sweep.status) < 0))
        return cls(
            speed_rpm=float(sweep.speed[-1] * RPM_PER_RAD_S),
            **scalars,
            regime=str(sweep.regime[-1]),  # type: ignore[arg-type]
            time_series=None,
            spectrum=None,
            sweep=_sweep(sweep, clean),
            status=-1 if failed else 0,
            message=f"{len(sweep.speed)} speeds, {failed} solver failures",
            warnings=warnings + clean.warnings(),
        )

    def csv_table(self) -> tuple[list[str], list[Sequence[Any]]]:
        """The decimated time series, one row per sample; for a sweep, one row per speed."""
        if self.sweep is not None:
            fields = [f for f in SweepOut.model_fields if f != "direction"]
            values = [getattr(self.sweep, f) for f in fields]
            return fields, [list(row) for row in zip(*values, strict=True)]
        ts = self.time_series
        assert ts is not None
        columns = {
            "time_s": ts.time_s,
            "rotor_x_m": ts.rotor_x_m,
            "rotor_y_m": ts.rotor_y_m,
            "journal_x_m": ts.journal_x_m,
            "journal_y_m": ts.journal_y_m,
            "eccentricity_ratio": ts.eccentricity_ratio,
        }
        if ts.support_x_m is not None and ts.support_y_m is not None:
            columns |= {"support_x_m": ts.support_x_m, "support_y_m": ts.support_y_m}
        header = list(columns)
        return header, [list(row) for row in zip(*columns.values(), strict=True)]


def _series(result: Any, max_points: int, clean: Sanitiser) -> TimeSeries:
    n = len(result.t)
    step = max(1, -(-n // max_points))  # ceil: at most max_points samples
    pick = slice(0, n, step)

    def col(name: str, values: np.ndarray) -> list[float | None]:
        return clean.array(f"time_series.{name}", np.asarray(values)[pick])

    support = result.support_xy
    steady = np.asarray(result.steady)
    return TimeSeries(
        time_s=col("time_s", result.t),
        rotor_x_m=col("rotor_x_m", result.rotor_xy[0]),
        rotor_y_m=col("rotor_y_m", result.rotor_xy[1]),
        journal_x_m=col("journal_x_m", result.journal_xy[0]),
        journal_y_m=col("journal_y_m", result.journal_xy[1]),
        support_x_m=None if support is None else col("support_x_m", support[0]),
        support_y_m=None if support is None else col("support_y_m", support[1]),
        eccentricity_ratio=col("eccentricity_ratio", result.eccentricity_ratio),
        steady_from_s=float(result.t[steady][0]) if steady.any() else 0.0,
    )


def _spectrum(result: Any, clean: Sanitiser) -> SpectrumOut:
    freq = np.asarray(result.spectrum.frequency)
    keep = np.abs(freq) <= SPECTRUM_MAX_ORDER * result.speed
    return SpectrumOut(
        frequency_hz=clean.array("spectrum.frequency_hz", freq[keep] * HZ_PER_RAD_S),
        amplitude_m=clean.array(
            "spectrum.amplitude_m", np.asarray(result.spectrum.amplitude)[keep]
        ),
    )


def _sweep(sweep: Any, clean: Sanitiser) -> SweepOut:
    def col(name: str, values: Any) -> list[float | None]:
        return clean.array(f"sweep.{name}", values)

    return SweepOut(
        direction=sweep.direction,
        speed_rpm=col("speed_rpm", np.asarray(sweep.speed) * RPM_PER_RAD_S),
        rotor_amplitude_m=col("rotor_amplitude_m", sweep.rotor_amplitude),
        journal_amplitude_m=col("journal_amplitude_m", sweep.journal_amplitude),
        support_amplitude_m=col("support_amplitude_m", sweep.support_amplitude),
        max_eccentricity_ratio=col("max_eccentricity_ratio", sweep.max_eccentricity_ratio),
        dominant_frequency_ratio=col("dominant_frequency_ratio", sweep.dominant_frequency_ratio),
        subsynchronous_fraction=col("subsynchronous_fraction", sweep.subsynchronous_fraction),
        steady_change=col("steady_change", sweep.steady_change),
        regime=[str(r) for r in sweep.regime],  # type: ignore[misc]
    )
