"""``POST /v1/sweep``: a family of analyses over one or two parameters of a base system.

Each point is the base request with the swept fields replaced (``system.support.damping_ns_per_m``
...), validated by the same schemas as a single request. The result lists every point with its
status, a summary (what each number is computed from is in its description) and, unless
``include_results`` is false, the full analysis response; with two parameters also a grid (the
two-parameter stability map).
"""

from __future__ import annotations

import typing
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .afc import AfcResponse, HbmOptions, Method, TransientOptions, ZonesResponse
from .common import Integer, OutModel, SpeedRange, StrictModel, absent_or_null
from .jobs import JobOut, PointError
from .stability import StabilityResponse
from .system import SystemIn

#: Most values one parameter may take, and most points of a sweep (the product for two).
MAX_SWEEP_VALUES = 1000
MAX_SWEEP_POINTS = 2000
#: Most point-speeds (points x speed.points) whose full results a sweep returns: 25 full
#: 2000-speed AFCs, some tens of MB of JSON; summaries alone are not limited by it.
MAX_RESULT_SPEEDS = 50_000

SweepValue = float | str


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """The model classes inside a field's annotation (through unions, Optional, Annotated)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in _models_in(arg)]


def field_paths(model: type[BaseModel], prefix: str) -> list[str]:
    """Dotted paths of every scalar field of ``model``, over all the forms of its unions."""
    paths: list[str] = []
    for name, info in model.model_fields.items():
        subs = _models_in(info.annotation)
        if not subs:
            paths.append(f"{prefix}{name}")
        for sub in subs:
            paths += field_paths(sub, f"{prefix}{name}.")
    return list(dict.fromkeys(paths))


#: Every path a parameter may name; which exist depends on the base system's forms (a rigid
#: support has no stiffness): the request is checked against its own system.
SWEEP_PATHS = field_paths(SystemIn, "system.")


class SweepRange(StrictModel):
    """``points`` values from ``start`` to ``stop`` (both included), evenly spaced on a linear
    or a logarithmic scale (a log scale needs positive ends)."""

    model_config = ConfigDict(
        json_schema_extra={
            "oneOf": [
                {"title": "LinearRange", "properties": {"scale": {"const": "linear"}}},
                {
                    "title": "LogRange",
                    "required": ["scale"],
                    "properties": {
                        "scale": {"const": "log"},
                        "start": {"exclusiveMinimum": 0},
                        "stop": {"exclusiveMinimum": 0},
                    },
                },
            ]
        }
    )

    start: float
    stop: float
    points: Integer = Field(
        ge=1, le=MAX_SWEEP_VALUES, description="Number of values (1: start only)"
    )
    scale: Literal["linear", "log"] = "linear"

    @model_validator(mode="after")
    def _well_posed(self) -> SweepRange:
        if self.scale == "log" and (self.start <= 0 or self.stop <= 0):
            raise ValueError("range: a log scale needs start > 0 and stop > 0")
        return self


class SweepParameter(StrictModel):
    """One swept field: its path in the request and its values (a list or a range)."""

    model_config = ConfigDict(
        json_schema_extra={
            "oneOf": [
                # exactly one of values / range (a "required" here made openapi-python-client
                # drop the operation: each branch only says which of the two is null)
                {"title": "ByValues", "properties": {"range": absent_or_null("object")}},
                {"title": "ByRange", "properties": {"values": absent_or_null("array")}},
            ]
        }
    )  # fmt: skip

    path: str = Field(
        min_length=1,
        max_length=200,
        json_schema_extra={"enum": [*SWEEP_PATHS]},
        description="Field path in the request, e.g. system.support.damping_ns_per_m, "
        "system.oil.viscosity_pa_s, system.oil.grade (string values; give the base oil by grade "
        "and temperature), system.bearing.radial_clearance_m, system.rotor.unbalance_m",
    )
    values: list[SweepValue] | None = Field(
        None, min_length=1, max_length=MAX_SWEEP_VALUES, description="The values, in order"
    )
    range: SweepRange | None = Field(None, description="Instead of values: a range")

    @model_validator(mode="after")
    def _one_form(self) -> SweepParameter:
        if (self.values is None) == (self.range is None):
            raise ValueError("parameter: give exactly one of values or range")
        return self


class SweepRequest(StrictModel):
    """The base request (system, speed range and AFC options, as in ``/v1/afc``), the analysis
    done at every point, and the one or two parameters swept."""

    system: SystemIn
    analysis: Literal["afc", "stability", "zones"] = Field(
        description="afc: as POST /v1/afc; stability: as POST /v1/stability (method and its "
        "options unused); zones: the zones view of the AFC"
    )
    speed: SpeedRange
    method: Method = Field("auto", description="AFC method (afc, zones), as in /v1/afc")
    transient: TransientOptions = Field(default_factory=TransientOptions)
    hbm: HbmOptions = Field(default_factory=HbmOptions)
    parameters: list[SweepParameter] = Field(
        min_length=1, max_length=2, description="One parameter, or two (a grid of their values)"
    )
    include_results: bool = Field(
        True,
        description="Include each point's full analysis response (false: summaries only); "
        f"with it, points x speed.points may not exceed {MAX_RESULT_SPEEDS}",
    )


class PointSummary(OutModel):
    """The numbers of one point (null where the analysis does not give them)."""

    threshold_rpm: float | None = Field(
        description="stability: onset of instability of the linearised system (threshold_rpm "
        "of /v1/stability); null for afc/zones (not computed) or stable over the range"
    )
    threshold_above_range: bool | None = Field(
        description="stability: true when the system is stable over the whole speed range "
        "(threshold_rpm null: the threshold, if any, is above stop_rpm); null for afc/zones"
    )
    whirl_ratio: float | None = Field(
        description="stability: whirl frequency / spin at the threshold; afc/zones: the "
        "smallest whirl ratio of the first self-excited zone (null if the method gives none)"
    )
    onset_rpm: float | None = Field(description="afc/zones: whirl onset on run-up (onset_rpm)")
    extinction_rpm: float | None = Field(
        description="afc/zones: whirl extinction on run-down (extinction_rpm)"
    )
    peak_rotor_amplitude_m: float | None = Field(
        description="afc/zones: max of the run-up and run-down rotor amplitude; without runs "
        "(method paper) the max over the stable branch points"
    )
    peak_support_amplitude_m: float | None = Field(
        description="afc/zones: as peak_rotor_amplitude_m, of the support amplitude"
    )
    max_eccentricity_ratio: float | None = Field(
        description="afc/zones: max eccentricity ratio over the stable branch points; null when "
        "the AFC has a self-excited zone or an onset and no stable whirl branch gives the "
        "whirl's eccentricity (summary.max_eccentricity_ratio of /v1/afc): an optimisation "
        "constraint on it then counts as violated"
    )
    min_film_thickness_m: float | None = Field(
        description="afc/zones: C (1 - max_eccentricity_ratio), C the point's radial clearance"
    )


class SweepPointOut(OutModel):
    """One point: the parameter values, how it went, its summary and its full result."""

    values: list[SweepValue] = Field(description="The parameters' values, in parameter order")
    status: Literal["ok", "failed"]
    error: PointError | None
    summary: PointSummary | None
    result: AfcResponse | StabilityResponse | ZonesResponse | None


class SweepParameterOut(OutModel):
    path: str
    values: list[SweepValue]


class SweepGrid(OutModel):
    """Two-parameter maps, shaped ``[len(values1)][len(values2)]``; null where none in range
    or the point failed."""

    threshold_rpm: list[list[float | None]] | None = Field(
        description="stability: the threshold speed map"
    )
    onset_rpm: list[list[float | None]] | None = Field(description="afc/zones: the onset map")


class SweepResult(OutModel):
    """Every point of the sweep, in row-major order over the parameters' values."""

    analysis: str
    parameters: list[SweepParameterOut]
    points: list[SweepPointOut]
    grid: SweepGrid | None = Field(description="With two parameters: the maps")
    failed: int = Field(description="Points that gave no result")

    def csv_table(self) -> tuple[list[str], list[list[Any]]]:
        """One row per point: the parameters' values, its status, its summary, its error."""
        fields = list(PointSummary.model_fields)
        header = [p.path for p in self.parameters] + ["status", *fields, "error"]
        rows = [
            [
                *point.values,
                point.status,
                *(getattr(point.summary, f) if point.summary else None for f in fields),
                point.error.msg if point.error else None,
            ]
            for point in self.points
        ]
        return header, rows


class SweepJob(JobOut[SweepResult]):
    """A sweep job: status, progress (points done) and, once succeeded, the sweep's result."""
