"""Background warm-up: the presets' AFC and stability go into the cache at start-up.

:func:`start` runs every job of :func:`rjcalc_service.analyses.preset_jobs` once through the engine
(so later requests for a preset are cache hits), from one daemon thread that keeps all worker
processes but one busy (one job per worker at a time, the cheap ones first: the free worker
serves requests meanwhile, which would otherwise queue behind long preset AFCs), then sets
``engine.ready`` (``/readyz`` answers 200 from then on). A job that fails is logged and listed
in ``engine.warm_failures``. A warm-up still running after ``settings.warm_timeout_s`` is no
failure: readiness then stops waiting for it (the jobs go on in the background), so one slow
preset cannot keep the service unready forever. ``engine.warmup_status`` says, for ``/readyz``,
what the warm-up is doing now: running (for how long, at what, and whether readiness stopped
waiting), then finished (in how long).

After readiness, one worker loads the compiled transient's kernels
(:func:`rjcalc_service.analyses.warm_transient`): from numba's on-disk cache in about a second,
or, on a machine whose cache is empty (a new container), by compiling them (15-30 s), which
writes the cache that every other worker then loads from. It does not hold readiness back: until
it is done, the first transient request of a worker pays that load itself.
"""

from __future__ import annotations

import logging
import threading
import time
from concurrent.futures import ThreadPoolExecutor

from . import analyses
from .engine import Engine

logger = logging.getLogger("service.warmup")
#: Time limit of the transient warm-up [s]: a compile with an empty cache takes 15-30 s on the
#: shared 2-core machine (measured); loading from the cache about 1 s.
TRANSIENT_WARM_TIMEOUT_S = 120.0


class Warmup:
    """The warm-up thread; :meth:`stop` makes it skip the jobs it has not started."""

    def __init__(self, engine: Engine) -> None:
        self.engine = engine
        self._stopping = threading.Event()
        self._started = time.monotonic()
        self._started_utc = time.strftime("%H:%M:%S", time.gmtime())
        self._gave_up = False
        self.current: str | None = None
        self.thread = threading.Thread(target=self._run, name="rjcalc-warmup", daemon=True)
        self.timer = threading.Timer(engine.settings.warm_timeout_s, self._give_up)
        self.timer.daemon = True

    def _run(self) -> None:
        if self.engine.settings.warm_presets:
            self.engine.warmup_status = "running"
        jobs = analyses.preset_jobs() if self.engine.settings.warm_presets else []
        # leave a worker and a heavy slot free for requests
        limits = (self.engine.workers.size, self.engine.settings.heavy_concurrency)
        parallel = max(1, min(limits) - 1)
        with ThreadPoolExecutor(parallel, "rjcalc-warmup") as executor:
            list(executor.map(self._warm, jobs))
        if self._stopping.is_set():
            return
        self.current = None
        self.timer.cancel()
        elapsed = time.monotonic() - self._started
        logger.info("presets warm (%d jobs, %d failed)", len(jobs), len(self.engine.warm_failures))
        if self.engine.settings.warm_presets:
            self.engine.warmup_status = (
                f"finished in {elapsed:.0f} s ({len(jobs)} preset computations, "
                f"{len(self.engine.warm_failures)} failed)"
            )
        self.engine.ready.set()
        if self.engine.settings.warm_presets and not self._stopping.is_set():
            self._warm_transient()

    def _warm_transient(self) -> None:
        """Load (or compile) the compiled transient's kernels in one worker process."""
        self.current = "transient kernels"
        try:
            seconds = self.engine.workers.run(
                analyses.warm_transient, TRANSIENT_WARM_TIMEOUT_S, "the transient warm-up"
            )
        except Exception as exc:  # the first transient request will compile them instead
            logger.error("warm-up of the transient kernels failed", exc_info=exc)
            self.engine.warm_failures.append(f"transient kernels: {exc}")
            return
        finally:
            self.current = None
        logger.info("transient kernels loaded in a worker (%.2f s)", seconds)

    def _warm(self, job: analyses.WarmupJob) -> None:
        if self._stopping.is_set():
            return
        self.current = job.name
        self._describe_running()
        try:
            self.engine.result(job.analysis, job.request, job.compute)
        except Exception as exc:  # a failing preset is a bug to report, not a reason to hang
            logger.error("warm-up of %s failed", job.name, exc_info=exc)
            self.engine.warm_failures.append(f"{job.name}: {exc}")

    def _describe_running(self) -> None:
        """``engine.warmup_status`` while the warm-up runs (it changes with each computation)."""
        waited = (
            f"; ready without it after {self.engine.settings.warm_timeout_s:g} s"
            if self._gave_up
            else ""
        )
        at = f" (at {self.current})" if self.current else ""
        self.engine.warmup_status = f"running since {self._started_utc} UTC{at}{waited}"

    def _give_up(self) -> None:
        if self.engine.ready.is_set():
            return
        self._gave_up = True
        self._describe_running()
        logger.warning("warm-up %s", self.engine.warmup_status)
        self.engine.ready.set()

    def stop(self) -> None:
        self._stopping.set()
        self.timer.cancel()


def start(engine: Engine) -> Warmup:
    """Start warming the presets in the background."""
    worker = Warmup(engine)
    worker.thread.start()
    worker.timer.start()
    return worker
