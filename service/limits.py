"""This deployment's limits (``RJCALC_MAX_POINTS``, ``RJCALC_MAX_RPM``, the work budgets).

Checked before any work starts, so a request beyond them costs nothing: each check raises
:class:`~rjcalc_service.errors.LimitExceeded` (422 ``limit_exceeded`` / ``budget_exceeded``)
naming the offending field. They protect a shared server; the schemas hold the physical bounds.
"""

from __future__ import annotations

from .config import Settings
from .errors import LimitExceeded
from .schemas.common import SpeedRange


class Limits:
    """The limit checks of one app, over its settings."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings

    def check_speeds(self, speed: SpeedRange, loc: tuple[str, ...] = ("body", "speed")) -> None:
        """Refuse a speed range beyond this service's point and rpm limits."""
        if speed.points > self.settings.max_points:
            raise LimitExceeded(
                (*loc, "points"),
                f"speed.points ({speed.points}) exceeds this service's limit "
                f"of {self.settings.max_points}",
            )
        self.check_rpm(speed.stop_rpm, (*loc, "stop_rpm"))

    def check_rpm(self, rpm: float, loc: tuple[str, ...]) -> None:
        """Refuse a rotor speed above this service's rpm limit."""
        if rpm > self.settings.max_rpm:
            raise LimitExceeded(
                loc,
                f"{loc[-1]} ({rpm}) exceeds this service's limit of {self.settings.max_rpm} rpm",
            )

    def check_budget(self, cost: float, what: str) -> None:
        """Refuse a request whose work (cost units of about 1 ms) exceeds the budget."""
        if cost > self.settings.work_budget:
            raise LimitExceeded(
                ("body",),
                f"this request would take about {cost:.0f} work units ({what}); the budget is "
                f"{self.settings.work_budget:.0f}: ask for fewer speeds, fewer revolutions or "
                "a cheaper method",
                kind="budget_exceeded",
            )

    def check_job_budget(self, cost: float, kind: str) -> None:
        """Refuse a job (sweep, optimisation) whose work exceeds the job budget."""
        if cost > self.settings.job_work_budget:
            raise LimitExceeded(
                ("body",),
                f"this {kind} would take about {cost:.0f} work units; the job budget is "
                f"{self.settings.job_work_budget:.0f}: ask for fewer points or a cheaper analysis",
                kind="budget_exceeded",
            )
