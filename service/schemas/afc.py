"""``POST /v1/afc`` and ``POST /v1/zones``: amplitude–frequency characteristic, self-excited zones.

The response maps the core's one AFC result (:class:`rjcalc.AfcResult`, SI and rad/s) onto
rpm and the unit-suffixed fields of the API; every number is computed by the core.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from rjcalc.branches import e_folding_time
from rjcalc.characteristic import AfcResult, AfcSummary, Run, Zone
from rjcalc.model import rad_s_to_rpm

from .common import (
    Integer,
    OutModel,
    Sanitiser,
    SpeedRange,
    StrictModel,
    integral,
    optional,
    relation_error,
)
from .system import SystemIn

Method = Literal["auto", "exact", "hbm", "paper", "transient"]
Regime = Literal["synchronous", "self_excited", "near_contact"]


class TransientOptions(StrictModel):
    """Run length per speed of a transient sweep."""

    revolutions: Integer = Field(100, ge=10, description="Revolutions simulated at each speed")
    steady_revolutions: Integer = Field(
        30, ge=2, description="Last revolutions analysed (steady window)"
    )


class HbmOptions(StrictModel):
    """Truncation of method=hbm, and its time integration where no stable state is found."""

    harmonics: int | None = Field(
        None,
        ge=1,
        le=24,
        description="Harmonics of the spin kept; null: adaptive (3, 6, 12, 24 until doubling "
        "changes the amplitudes by < 0.1 %). A fixed value bounds the work",
    )
    # Integer | None would lose its bounds in the JSON schema (pydantic 2.14 writes "ge"/"le")
    _harmonics_integral = field_validator("harmonics", mode="before")(integral)
    whirl_samples: Integer = Field(
        3,
        ge=0,
        le=16,
        description="Speeds per sweep direction integrated in time to a settled state where "
        "neither the synchronous orbit nor a whirl torus is stable (each also seeds the search "
        "for the family through it); 0: no self-excited search at all (the synchronous orbit "
        "only, no state where it is unstable)",
    )
    whirl_revolutions: Integer = Field(
        4000,
        ge=20,
        le=20000,
        description="Most revolutions of each of those time integrations (it stops when settled)",
    )


class AfcRequest(StrictModel):
    """AFC of ``system`` over a speed range by ``method``."""

    system: SystemIn
    speed: SpeedRange
    method: Method = Field(
        "auto",
        description="auto: exact for a vertical rotor, hbm for a horizontal one; exact: circular "
        "orbits (vertical only); hbm: harmonic balance; paper: the paper's corrected estimator "
        "(needs a flexible shaft or elastic supports); transient: time integration, "
        "quasi-static run-up and run-down",
    )
    transient: TransientOptions = Field(
        default_factory=TransientOptions, description="Options of method=transient"
    )
    hbm: HbmOptions = Field(default_factory=HbmOptions, description="Options of method=hbm")

    @model_validator(mode="after")
    def _method_fits_the_machine(self) -> AfcRequest:
        """Which machines a method can answer (docs/methods.md; the core checks the same)."""
        if self.method == "exact" and self.system.orientation != "vertical":
            raise relation_error(
                "method 'exact' (circular orbits) needs system.orientation 'vertical' (an "
                "unloaded, isotropic rotor); use 'hbm' or 'transient' for a horizontal one"
            )
        if self.method == "paper" and not self.system.has_elastic_element():
            raise relation_error(
                "method 'paper' needs an elastic element: a flexible shaft (system.rotor.shaft) "
                "or elastic supports (system.support.kind 'elastic')"
            )
        return self


def rpm(values: Any) -> list[float]:
    """rad/s -> rpm as a list."""
    return [float(v) for v in np.atleast_1d(rad_s_to_rpm(np.asarray(values, dtype=float)))]


def rpm_or_none(value: float | None) -> float | None:
    return None if value is None else float(rad_s_to_rpm(value))


class BranchOut(OutModel):
    """One solution branch, columnar arrays of equal length."""

    kind: Literal["synchronous", "whirl"]
    speed_rpm: list[float | None]
    rotor_amplitude_m: list[float | None]
    journal_amplitude_m: list[float | None]
    support_amplitude_m: list[float | None]
    eccentricity_ratio: list[float | None]
    whirl_ratio: list[float | None]
    stable: list[bool]
    growth_rate_per_s: list[float | None] = Field(
        description="Largest real part of the orbit's exponents [1/s] (eigenvalues of a circular "
        "orbit, Floquet exponents of a periodic one; > 0: unstable); null where the method "
        "computes none (states found by time integration)"
    )
    e_folding_time_s: list[float | None] = Field(
        description="Time in which a small departure from an unstable orbit grows by the factor "
        "e [s] (1 / growth rate): how fast a whirl develops from it; null where the orbit is "
        "stable or its growth rate unknown"
    )

    @classmethod
    def from_core(cls, branch: Any, index: int, clean: Sanitiser) -> BranchOut:
        def col(name: str, values: Any) -> list[float | None]:
            return clean.array(f"branches[{index}].{name}", values)

        return cls(
            kind=branch.kind,
            speed_rpm=col("speed_rpm", rad_s_to_rpm(np.asarray(branch.speeds, dtype=float))),
            rotor_amplitude_m=col("rotor_amplitude_m", branch.rotor_amplitude),
            journal_amplitude_m=col("journal_amplitude_m", branch.journal_amplitude),
            support_amplitude_m=col("support_amplitude_m", branch.support_amplitude),
            eccentricity_ratio=col("eccentricity_ratio", branch.eccentricity_ratio),
            whirl_ratio=col("whirl_ratio", branch.whirl_ratio),
            stable=[bool(s) for s in branch.stable],
            growth_rate_per_s=optional(branch.growth_rate),
            e_folding_time_s=optional(e_folding_time(branch.growth_rate)),
        )


class EventOut(OutModel):
    """A bifurcation: hopf (whirl onset on a circular orbit), fold (jump), neimark_sacker (whirl
    onset of a loaded rotor's periodic orbit), period_doubling."""

    kind: str
    speed_rpm: float


class RunOut(OutModel):
    """The response a user sees on a slow run-up or run-down (columnar)."""

    speed_rpm: list[float | None]
    rotor_amplitude_m: list[float | None]
    support_amplitude_m: list[float | None]
    whirl_ratio: list[float | None] = Field(
        description="Frequency of the motion shown / spin (its whirl component when self-excited)"
    )
    regime: list[Regime]

    @classmethod
    def from_core(cls, run: Run, name: str, clean: Sanitiser) -> RunOut:
        return cls(
            speed_rpm=clean.array(f"{name}.speed_rpm", rpm(run.speeds)),
            rotor_amplitude_m=clean.array(f"{name}.rotor_amplitude_m", run.rotor_amplitude),
            support_amplitude_m=clean.array(f"{name}.support_amplitude_m", run.support_amplitude),
            whirl_ratio=clean.array(f"{name}.whirl_ratio", run.whirl_ratio),
            regime=[str(r) for r in run.regime],  # type: ignore[misc]
        )


class ZoneOut(OutModel):
    """A speed interval of self-excited motion."""

    start_rpm: float
    end_rpm: float
    whirl_ratio_min: float | None = Field(description="Smallest whirl ratio in the zone")
    whirl_ratio_max: float | None = Field(description="Largest whirl ratio in the zone")
    max_rotor_amplitude_m: float | None = Field(description="Largest rotor amplitude in the zone")
    onset_rpm: float | None = Field(
        None,
        description="Where run-up enters the zone [rpm] (null: run-up not self-excited in it)",
    )
    extinction_rpm: float | None = Field(
        None, description="Where run-down leaves the zone [rpm] (null: not self-excited there)"
    )


def _zone_out(zone: Zone, clean: Sanitiser) -> ZoneOut:
    """A core zone in rpm."""
    return ZoneOut(
        start_rpm=float(rad_s_to_rpm(zone.start)),
        end_rpm=float(rad_s_to_rpm(zone.end)),
        whirl_ratio_min=clean.scalar("zones.whirl_ratio_min", zone.whirl_ratio_min),
        whirl_ratio_max=clean.scalar("zones.whirl_ratio_max", zone.whirl_ratio_max),
        max_rotor_amplitude_m=clean.scalar("zones.max_rotor_amplitude_m", zone.max_rotor_amplitude),
        onset_rpm=rpm_or_none(zone.onset),
        extinction_rpm=rpm_or_none(zone.extinction),
    )


class AfcSummaryOut(OutModel):
    """The numbers studies compare (:mod:`rjcalc.characteristic.summary` defines each)."""

    onset_rpm: float | None = Field(description="Whirl onset on run-up (as onset_rpm)")
    extinction_rpm: float | None = Field(description="Whirl extinction on run-down")
    onset_whirl_ratio: float | None = Field(
        description="Smallest whirl ratio of the first self-excited zone (null: none given)"
    )
    peak_rotor_amplitude_m: float | None = Field(
        description="Max of the run-up and run-down rotor amplitude; without runs, the max over "
        "the stable branch points"
    )
    peak_support_amplitude_m: float | None = Field(
        description="As peak_rotor_amplitude_m, of the support amplitude"
    )
    max_eccentricity_ratio: float | None = Field(
        description="Max eccentricity ratio over the stable branch points; null (unknown) when "
        "the AFC has a self-excited zone or an onset and no stable whirl branch gives the "
        "whirl's eccentricity (transient; hbm without time integration beyond its onset; paper "
        "where no stable whirl orbit exists)"
    )
    min_film_thickness_m: float | None = Field(
        description="C (1 - max_eccentricity_ratio), C the radial clearance"
    )

    @classmethod
    def from_core(cls, summary: AfcSummary, clean: Sanitiser) -> AfcSummaryOut:
        def number(name: str, value: float | None) -> float | None:
            return clean.scalar(f"summary.{name}", value)

        return cls(
            onset_rpm=rpm_or_none(summary.onset),
            extinction_rpm=rpm_or_none(summary.extinction),
            onset_whirl_ratio=number("onset_whirl_ratio", summary.onset_whirl_ratio),
            peak_rotor_amplitude_m=number("peak_rotor_amplitude_m", summary.peak_rotor_amplitude),
            peak_support_amplitude_m=number(
                "peak_support_amplitude_m", summary.peak_support_amplitude
            ),
            max_eccentricity_ratio=number("max_eccentricity_ratio", summary.max_eccentricity_ratio),
            min_film_thickness_m=number("min_film_thickness_m", summary.min_film_thickness),
        )


class ZonesResponse(OutModel):
    """Self-excited zones with their whirl ratios and amplitudes; onset and extinction."""

    method_used: str
    zones: list[ZoneOut]
    onset_rpm: float | None = Field(description="Whirl onset on run-up [rpm]")
    extinction_rpm: float | None = Field(description="Whirl extinction on run-down [rpm]")
    warnings: list[str]


class AfcResponse(OutModel):
    """Branches, events, run-up/run-down response and the self-excited zones."""

    method_used: Literal["exact", "hbm", "paper", "transient"]
    branches: list[BranchOut]
    events: list[EventOut]
    run_up: RunOut | None = Field(description="Response on a slow run-up (null: not computed)")
    run_down: RunOut | None = Field(description="Response on a slow run-down")
    zones: list[ZoneOut]
    onset_rpm: float | None
    extinction_rpm: float | None
    notes: list[str] = Field(description="What the method assumes and how the run went")
    summary: AfcSummaryOut | None = Field(
        None, description="The numbers sweeps and optimisations compare (null: not computed)"
    )
    status: int
    message: str
    warnings: list[str]

    @classmethod
    def from_core(cls, result: AfcResult) -> AfcResponse:
        """The core's AFC result in rpm; non-finite numbers become null with a warning."""
        clean = Sanitiser()
        runs = {
            name: None if run is None else RunOut.from_core(run, name, clean)
            for name, run in (("run_up", result.run_up), ("run_down", result.run_down))
        }
        return cls(
            method_used=result.method,  # type: ignore[arg-type]
            branches=[BranchOut.from_core(b, i, clean) for i, b in enumerate(result.branches)],
            events=[
                EventOut(kind=e.kind, speed_rpm=float(rad_s_to_rpm(e.speed))) for e in result.events
            ],
            run_up=runs["run_up"],
            run_down=runs["run_down"],
            zones=[_zone_out(z, clean) for z in result.zones],
            onset_rpm=clean.scalar("onset_rpm", rpm_or_none(result.onset)),
            extinction_rpm=clean.scalar("extinction_rpm", rpm_or_none(result.extinction)),
            notes=list(result.notes),
            summary=None
            if result.summary is None
            else AfcSummaryOut.from_core(result.summary, clean),
            status=result.status,
            message=result.message,
            warnings=list(result.warnings) + clean.warnings(),
        )

    def zones_view(self) -> ZonesResponse:
        return ZonesResponse(
            method_used=self.method_used,
            zones=self.zones,
            onset_rpm=self.onset_rpm,
            extinction_rpm=self.extinction_rpm,
            warnings=self.warnings,
        )

    def csv_table(self) -> tuple[list[str], list[Sequence[Any]]]:
        """Long form: one row per branch point, then the run-up and run-down points, then each
        event (``curve`` = ``event``, ``kind`` its bifurcation) and each self-excited zone's
        speeds (``curve`` = ``zone``, ``index`` the zone, ``kind`` = ``start``, ``end``,
        ``onset``, ``extinction``; each row carries the zone's largest rotor amplitude and its
        whirl-ratio range)."""
        header = [
            "curve", "index", "kind", "speed_rpm", "rotor_amplitude_m", "journal_amplitude_m",
            "support_amplitude_m", "eccentricity_ratio", "whirl_ratio", "stable", "regime",
            "growth_rate_per_s", "whirl_ratio_min", "whirl_ratio_max",
        ]  # fmt: skip
        rows: list[Sequence[Any]] = []
        for i, b in enumerate(self.branches):
            for k in range(len(b.speed_rpm)):
                rows.append([
                    "branch", i, b.kind, b.speed_rpm[k], b.rotor_amplitude_m[k],
                    b.journal_amplitude_m[k], b.support_amplitude_m[k], b.eccentricity_ratio[k],
                    b.whirl_ratio[k], b.stable[k], None, b.growth_rate_per_s[k], None, None,
                ])  # fmt: skip
        for name, run in (("run_up", self.run_up), ("run_down", self.run_down)):
            if run is None:
                continue
            for k in range(len(run.speed_rpm)):
                rows.append([
                    name, 0, None, run.speed_rpm[k], run.rotor_amplitude_m[k], None,
                    run.support_amplitude_m[k], None, None, None, run.regime[k], None, None, None,
                ])  # fmt: skip
        for i, event in enumerate(self.events):
            rows.append(["event", i, event.kind, event.speed_rpm, *[None] * 10])
        for i, zone in enumerate(self.zones):
            for kind, speed in (
                ("start", zone.start_rpm),
                ("end", zone.end_rpm),
                ("onset", zone.onset_rpm),
                ("extinction", zone.extinction_rpm),
            ):
                if speed is not None:
                    rows.append([
                        "zone", i, kind, speed, zone.max_rotor_amplitude_m, *[None] * 5,
                        "self_excited", None, zone.whirl_ratio_min, zone.whirl_ratio_max,
                    ])  # fmt: skip
        return header, rows
