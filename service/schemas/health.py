"""Health check bodies."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from .common import OutModel


class Health(OutModel):
    """``ok`` (alive), ``ready``, ``warming`` (presets not yet in the cache) or ``unavailable``
    (a service this one needs does not answer: see ``dependencies``)."""

    status: Literal["ok", "ready", "warming", "unavailable"]
    failures: list[str] = Field(
        default_factory=list, description="Presets whose warm-up computation failed"
    )
    warmup: str | None = Field(
        None,
        description="The presets' warm-up now: running (since when, at which computation, and "
        "whether readiness stopped waiting for it) or finished (in how long); null when the "
        "service warms nothing",
    )
    dependencies: dict[str, Literal["up", "down"]] = Field(
        default_factory=dict,
        description="External services the app uses (redis with RJCALC_REDIS_URL) and whether "
        "each answers; empty when it uses none",
    )
