"""Health check bodies."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from .common import OutModel


class Health(OutModel):
    """``ok`` (alive), ``ready`` or ``warming`` (presets not yet in the cache)."""

    status: Literal["ok", "ready", "warming"]
    failures: list[str] = Field(
        default_factory=list, description="Presets whose warm-up computation failed"
    )
    warmup: str | None = Field(
        None,
        description="The presets' warm-up now: running (since when, at which computation, and "
        "whether readiness stopped waiting for it) or finished (in how long); null when the "
        "service warms nothing",
    )
