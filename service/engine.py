"""The parts of one app instance (``app.state.engine``), assembled once and handed to routes.

:class:`Engine` only composes; each part does one job in its own module: the deployment's
limits (:mod:`~rjcalc_service.limits`), the cache and worker pool that compute each request once
and in time (:mod:`~rjcalc_service.scheduler`), the background jobs
(:mod:`~rjcalc_service.jobs`), both kept where :func:`~rjcalc_service.storage.open_stores`
says (memory, or Redis), the metrics, and the readiness that the warm-up sets. The HTTP
answers built on them live above, in :mod:`~rjcalc_service.analysis_http` and
:mod:`~rjcalc_service.job_http`.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

from . import workers
from .config import Settings
from .jobs import JobStore
from .limits import Limits
from .metrics import Metrics
from .scheduler import Scheduler
from .storage import open_stores


class Engine:
    """Settings, limits, scheduler (cache, worker pool), jobs, metrics and readiness of one app."""

    def __init__(self, settings: Settings, metrics: Metrics) -> None:
        self.settings = settings
        self.metrics = metrics
        self.limits = Limits(settings)
        self.workers = workers.shared(settings.workers)
        stores = open_stores(settings)
        self.scheduler = Scheduler(settings, metrics, self.workers, stores.cache)
        #: The scheduler's entry point, for the callers that need a result, not an answer
        #: (the warm-up, the views of cached results, the tests).
        self.result = self.scheduler.result
        self.jobs = JobStore(settings, self.scheduler, self.limits, stores.jobs)
        #: External services this app needs, by name, each with a check "answers now"
        #: (``/readyz`` lists those that do not).
        self.dependencies: dict[str, Callable[[], bool]] = stores.dependencies
        self.ready = threading.Event()
        self.warm_failures: list[str] = []
        #: What the warm-up is doing, in words (:mod:`rjcalc_service.warmup`); None: no warm-up.
        self.warmup_status: str | None = None
