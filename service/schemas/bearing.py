"""``POST /v1/bearing``: static equilibrium and linear coefficients of one bearing."""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from rjcalc.linear.equilibrium import BearingPoint
from rjcalc.model import rpm_to_rad_s

from .common import MIN_RPM, OutModel, Sanitiser, StrictModel
from .system import SystemIn

MAX_LOAD_N = 1.0e9


class BearingRequest(StrictModel):
    """One bearing of ``system`` at one speed, under its share of the weight (or ``load_n``)."""

    system: SystemIn
    speed_rpm: float = Field(ge=MIN_RPM, description="Rotor speed [rpm]")
    load_n: float | None = Field(
        None,
        ge=0,
        le=MAX_LOAD_N,
        description="Static load of one bearing along -y [N]; default: the system's weight "
        "share (0 for a vertical rotor)",
    )

    def speed_rad_s(self) -> float:
        return float(rpm_to_rad_s(self.speed_rpm))


class Matrix2(OutModel):
    """A 2x2 matrix by entries, axes x horizontal, y up (load along -y)."""

    xx: float | None
    xy: float | None
    yx: float | None
    yy: float | None

    @classmethod
    def from_array(cls, field: str, matrix: np.ndarray, clean: Sanitiser) -> Matrix2:
        m = np.asarray(matrix, dtype=float).reshape(2, 2)
        names = ("xx", "xy", "yx", "yy")
        return cls(
            **{n: clean.scalar(f"{field}.{n}", v) for n, v in zip(names, m.ravel(), strict=True)}
        )


class Position(OutModel):
    """Journal centre relative to the bearing centre [m]."""

    x_m: float | None
    y_m: float | None


class BearingResponse(OutModel):
    """Equilibrium of one bearing (per-bearing values)."""

    speed_rpm: float
    load_n: float = Field(description="Load carried by this one bearing [N]")
    eccentricity_ratio: float | None = Field(description="e / C")
    attitude_angle_deg: float | None = Field(
        description="Angle between the load line and the line of centres [deg]"
    )
    sommerfeld_number: float | None = Field(
        description="S = mu N L D / W (R/C)^2, N in rev/s; null when the load is 0"
    )
    min_film_thickness_m: float | None
    journal_position_m: Position
    stiffness_n_per_m: Matrix2 = Field(description="K in F ~ F0 - K dz - D dz' [N/m]")
    damping_ns_per_m: Matrix2 = Field(description="D in F ~ F0 - K dz - D dz' [N s/m]")
    friction_torque_nm: float | None = Field(
        description="Friction torque of this one bearing [N m] (null where the film model gives "
        "none)"
    )
    power_loss_w: float | None = Field(
        description="Friction power of this one bearing, torque x angular speed [W]"
    )
    near_contact: bool
    status: int
    message: str
    warnings: list[str]

    @classmethod
    def from_core(
        cls, request: BearingRequest, point: BearingPoint, warnings: list[str]
    ) -> BearingResponse:
        clean = Sanitiser()
        x, y = point.journal_position
        out = cls(
            speed_rpm=request.speed_rpm,
            load_n=point.load,
            eccentricity_ratio=clean.scalar("eccentricity_ratio", point.eccentricity_ratio),
            attitude_angle_deg=clean.scalar(
                "attitude_angle_deg", math.degrees(point.attitude_angle)
            ),
            sommerfeld_number=clean.scalar("sommerfeld_number", point.sommerfeld_number),
            min_film_thickness_m=clean.scalar("min_film_thickness_m", point.min_film_thickness),
            journal_position_m=Position(
                x_m=clean.scalar("journal_position_m.x_m", x),
                y_m=clean.scalar("journal_position_m.y_m", y),
            ),
            stiffness_n_per_m=Matrix2.from_array("stiffness_n_per_m", point.stiffness, clean),
            damping_ns_per_m=Matrix2.from_array("damping_ns_per_m", point.damping, clean),
            friction_torque_nm=clean.scalar("friction_torque_nm", point.friction_torque),
            power_loss_w=clean.scalar("power_loss_w", point.power_loss),
            near_contact=point.near_contact,
            status=point.status,
            message=point.message,
            warnings=[],
        )
        return out.model_copy(update={"warnings": warnings + clean.warnings()})
