"""Service settings, read from the environment with the ``RJCALC_`` prefix.

Every limit the service enforces lives here, so that tests and deployments change them the same
way (``RJCALC_MAX_POINTS=500``; in tests ``create_app(Settings(max_points=5))``).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Literal

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    """Limits and operational knobs of one service instance."""

    model_config = SettingsConfigDict(env_prefix="RJCALC_", extra="ignore")

    cache_size: int = Field(256, ge=0, description="Entries kept in the result LRU cache")
    max_points: int = Field(
        2000, ge=2, le=100_000, description="Largest number of speeds in one speed range"
    )
    max_rpm: float = Field(
        1.0e6, gt=0, description="Largest rotor speed a request may ask for [rpm]"
    )
    max_body_bytes: int = Field(
        1_000_000, ge=1024, description="Largest request body [bytes]; larger gets 413"
    )
    work_budget: float = Field(
        60_000.0,
        gt=0,
        description="Largest work of one request in cost units (about 1 ms each): "
        "speeds x method cost; larger is refused with 422 before any work starts",
    )
    heavy_concurrency: int = Field(
        2,
        ge=1,
        le=32,  # AnyIO's threadpool has 40 threads: leave room for health checks and light routes
        description="Heavy computations running at once (others queue)",
    )
    log_level: Literal["DEBUG", "INFO", "WARNING", "ERROR"] = "INFO"
    warm_presets: bool = Field(
        True, description="Compute the presets' AFC and stability in the background at start"
    )
    warm_timeout_s: float = Field(
        30.0,  # all presets but the HBM of the Jeffcott ones warm in ~3 s (measured)
        gt=0,
        description="Readiness waits at most this long for the warm-up [s]; presets still "
        "computing then are listed by /readyz and finish in the background",
    )
    max_transient_revolutions: int = Field(
        20_000,
        ge=10,
        description="Largest number of simulated revolutions per speed (about 10 s of the "
        "compiled integrator; a whip that grows with an e-folding time of a second needs "
        "thousands)",
    )
    workers: int = Field(
        0,
        ge=0,
        le=64,
        description="Worker processes that compute analyses (0: one per CPU core); a computation "
        "past its time limit is stopped by ending its process",
    )
    time_limit_s: float = Field(
        120.0,
        gt=0,
        description="Wall-clock limit of one analysis computation [s], counted from the request "
        "(time queued behind other work included); past it the work is stopped and the request "
        "answered 504",
    )
    job_time_limit_s: float = Field(
        900.0, gt=0, description="Wall-clock limit of one sweep or optimisation job [s]"
    )
    job_work_budget: float = Field(
        3_000_000.0,
        gt=0,
        description="Largest work of one sweep or optimisation job in cost units (about 1 ms "
        "each, summed over its analyses); larger is refused with 422 before any work starts",
    )
    max_jobs: int = Field(
        64,
        ge=1,
        description="Sweep/optimisation jobs kept (finished ones are dropped oldest first)",
    )
    dask_scheduler: str = Field(
        "",
        pattern=r"^$|^[a-z]+://\S+$",
        description="Address of a Dask scheduler (tcp://host:8786): sweep points and optimiser "
        "candidates compute as tasks on its workers; empty: on this process's worker pool. "
        "Single requests always compute on the local pool",
    )
    api_keys: str = Field(
        "",
        description="Comma-separated API keys; when set, every route but /livez, /readyz, "
        "/docs and /openapi.json needs one (header X-API-Key or Authorization: Bearer); "
        "empty: no authentication",
    )
    cors_origins: str = Field(
        "",
        description="Comma-separated origins allowed by CORS (* for any); empty: CORS off",
    )
    redis_url: str = Field(
        "",
        description="Redis holding the result cache and the job records, shared by every "
        "replica (redis://host:6379/0); empty: both in this process's memory",
    )
    redis_cache_ttl_s: int = Field(
        86_400, ge=1, description="How long a cached result stays in Redis [s]"
    )
    redis_job_ttl_s: int = Field(
        86_400, ge=60, description="How long a job record stays in Redis after its last change [s]"
    )
    redis_max_value_bytes: int = Field(
        16_000_000,
        ge=1024,
        le=500_000_000,  # Redis's own limit of one value is 512 MB
        description="Largest compressed result kept in Redis [bytes]: a larger cached result is "
        "not cached, a larger job result fails its job (result_too_large)",
    )


@lru_cache
def get_settings() -> Settings:
    """The process-wide settings (read once from the environment)."""
    return Settings()
