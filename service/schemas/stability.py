"""``POST /v1/stability``: Campbell diagram, critical speeds, onset of instability."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import Field

from rjcalc.branches import e_folding_time
from rjcalc.model import rad_s_to_rpm

from .common import OutModel, Sanitiser, SpeedRange, StrictModel, optional
from .system import SystemIn

if TYPE_CHECKING:
    from rjcalc.linear.stability import StabilityResult

HZ_PER_RAD_S = 1.0 / (2.0 * np.pi)


class StabilityRequest(StrictModel):
    """Linear stability of ``system`` about its equilibrium over a speed range."""

    system: SystemIn
    speed: SpeedRange


class ModeTrack(OutModel):
    """One eigenvalue track over the speeds (columnar, same length as ``speed_rpm``)."""

    frequency_hz: list[float | None] = Field(description="Damped natural frequency [Hz]")
    log_decrement: list[float | None] = Field(description="Logarithmic decrement (< 0: unstable)")
    direction: list[str] = Field(description="forward | backward whirl (none: real eigenvalue)")


class Campbell(OutModel):
    """Campbell data: modes over speed."""

    speed_rpm: list[float]
    stable: list[bool] = Field(description="Whole system stable at each speed")
    growth_rate_per_s: list[float | None] = Field(description="Largest eigenvalue real part [1/s]")
    e_folding_time_s: list[float | None] = Field(
        description="Time in which a small departure from the unstable equilibrium grows by the "
        "factor e [s] (1 / growth rate); null where it is stable"
    )
    modes: list[ModeTrack]


class StabilityResponse(OutModel):
    """Onset of instability, its whirl ratio, damped critical speeds and the Campbell data."""

    threshold_rpm: float | None = Field(
        description="Onset of instability [rpm], refined to a root; null if stable over the range"
    )
    whirl_ratio: float | None = Field(description="Whirl frequency / spin at the onset")
    critical_speeds_rpm: list[float | None] = Field(description="Damped critical speeds [rpm]")
    campbell: Campbell
    status: int
    message: str
    warnings: list[str]

    @classmethod
    def from_core(
        cls, request: StabilityRequest, result: StabilityResult, warnings: list[str]
    ) -> StabilityResponse:
        clean = Sanitiser()
        modes = [
            ModeTrack(
                frequency_hz=clean.array(
                    "campbell.modes.frequency_hz", result.frequencies[:, k] * HZ_PER_RAD_S
                ),
                log_decrement=clean.array(
                    "campbell.modes.log_decrement", result.log_decrements[:, k]
                ),
                direction=[str(d) for d in result.directions[:, k]],
            )
            for k in range(result.frequencies.shape[1])
        ]
        threshold = None if result.threshold is None else float(rad_s_to_rpm(result.threshold))
        return cls(
            threshold_rpm=clean.scalar("threshold_rpm", threshold),
            whirl_ratio=clean.scalar("whirl_ratio", result.whirl_ratio),
            critical_speeds_rpm=clean.array(
                "critical_speeds_rpm", np.asarray(rad_s_to_rpm(np.asarray(result.critical_speeds)))
            ),
            campbell=Campbell(
                speed_rpm=[float(v) for v in np.asarray(rad_s_to_rpm(result.speeds))],
                stable=[bool(v) for v in result.stable],
                growth_rate_per_s=clean.array("campbell.growth_rate_per_s", result.growth_rate),
                e_folding_time_s=optional(e_folding_time(result.growth_rate)),
                modes=modes,
            ),
            status=result.status,
            message=result.message,
            warnings=warnings + clean.warnings(),
        )

    def csv_table(self) -> tuple[list[str], list[Sequence[Any]]]:
        """Long form: one row per (speed, mode)."""
        header = ["speed_rpm", "mode", "frequency_hz", "log_decrement", "direction", "stable"]
        c = self.campbell
        rows: list[Sequence[Any]] = [
            [c.speed_rpm[i], k, m.frequency_hz[i], m.log_decrement[i], m.direction[i], c.stable[i]]
            for k, m in enumerate(c.modes)
            for i in range(len(c.speed_rpm))
        ]
        return header, rows
