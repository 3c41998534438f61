"""Scaling of a sweep on a Dask cluster against the local worker pool, measured in one run.

Run: ``.venv/bin/python benchmarks/cluster.py [--quick] [--repeat R] [--output FILE]``.
Prints one Markdown table (with ``--output`` also writes it to a file):

* the same 64-point sweep (``POST /v1/sweep``'s job, in this process: an 8 x 8 grid of support
  stiffness and damping, a vertical rotor's stability map at 2000 speeds each, about 0.1 s of
  computing a point) on the local pool (the default size, one process per core, of which the
  jobs get all but one), on a Dask cluster of one worker and on one of two (scheduler and
  workers started on 127.0.0.1 by scripts/dask_cluster.py, one thread each; both clusters run
  all along): wall-clock time of the job, each run with a new app (an empty cache), best of
  ``--repeat`` rounds in which the three take turns, so that each meets the same changes of
  load (these machines are noisy: the best run is the least disturbed), and the speed-up
  against the local pool;
* the per-task overhead: 64 tiny tasks (a bearing point, well under a millisecond of
  computing) through the same job path on the local pool and on one Dask worker; the
  wall-clock time per task, and Dask's extra time per task against the local pool.

Every point of every run must succeed and the Dask sweeps must equal the local one exactly (the
numbers are checked, not only timed). ``--quick`` (16 points, one run) is a smoke run.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from run import ROOT, machine, with_one_blas_thread

from rjcalc_service import analyses, dask_tasks, sweep
from rjcalc_service.config import Settings
from rjcalc_service.engine import Engine
from rjcalc_service.jobs import JobContext
from rjcalc_service.metrics import Metrics
from rjcalc_service.schemas.bearing import BearingRequest
from rjcalc_service.schemas.common import OutModel
from rjcalc_service.schemas.jobs import PointError
from rjcalc_service.schemas.sweep import SweepRequest, SweepResult

sys.path.insert(0, str(ROOT / "scripts"))
from dask_cluster import local_cluster  # noqa: E402 - scripts/ is not a package

#: The machine of tests/service/service_cases.py's VERTICAL_SYSTEM.
SYSTEM: dict[str, Any] = {
    "orientation": "vertical",
    "rotor": {"mass_kg": 5.0, "unbalance_m": 1.0e-5, "damping_ns_per_m": 6.59,
              "shaft": {"diameter_m": 0.02, "span_m": 0.65, "youngs_modulus_pa": 2.1e11},
              "journal_mass_kg": 0.05},
    "bearing": {"count": 2, "film_model": "short_half", "journal_diameter_m": 0.02,
                "length_m": 0.02, "radial_clearance_m": 6.0e-5},
    "oil": {"viscosity_pa_s": 0.02239},
    "support": {"kind": "elastic", "mass_kg": 0.075, "stiffness_n_per_m": 14500.0,
                "damping_ns_per_m": 21.0},
}  # fmt: skip
STIFFNESSES = [1e4, 2e4, 5e4, 1e5, 2e5, 5e5, 1e6, 2e6]
DAMPINGS = [0.0, 5.0, 10.0, 21.0, 50.0, 100.0, 200.0, 500.0]
SPEEDS = 2000
TINY_TASKS = 64
#: Seconds one job may take before the benchmark gives up (64 points of ~0.1 s on one process
#: take ~7 s; a loaded machine several times that).
JOB_TIMEOUT_S = 600.0


@dataclass(frozen=True)
class Plan:
    side: int  # the grid is side x side points
    repeat: int


FULL = Plan(side=8, repeat=3)
QUICK = Plan(side=4, repeat=1)


class Failures(OutModel):
    """The tiny-task job's result: its failed points' errors (there must be none)."""

    errors: list[str]


def sweep_request(side: int) -> SweepRequest:
    return SweepRequest.model_validate(
        {
            "system": SYSTEM,
            "analysis": "stability",
            "speed": {"start_rpm": 500.0, "stop_rpm": 15000.0, "points": SPEEDS},
            "include_results": False,
            "parameters": [
                {"path": "system.support.stiffness_n_per_m", "values": STIFFNESSES[:side]},
                {"path": "system.support.damping_ns_per_m", "values": DAMPINGS[:side]},
            ],
        }
    )


def timed_job(address: str, kind: str, request: Any, run: Callable[[JobContext], Any]) -> Any:
    """``(seconds, result)`` of one job on a new engine (empty cache): submit to finish."""
    engine = Engine(Settings(warm_presets=False, dask_scheduler=address), Metrics())
    started = time.perf_counter()
    job = engine.jobs.submit(kind, request, run, cost=1.0)
    if not job.finished.wait(JOB_TIMEOUT_S) or job.status != "succeeded":
        raise RuntimeError(f"the {kind} job did not succeed: {job.status} {job.error}")
    return time.perf_counter() - started, job.result


def sweep_run(address: str, side: int) -> tuple[float, SweepResult]:
    """One run of the sweep: ``(seconds, result)``; every point must succeed."""
    checked = sweep.plan(sweep_request(side))
    seconds, result = timed_job(address, "sweep", checked.request, checked.run)
    if result.failed:
        raise RuntimeError(f"{result.failed} sweep points failed")
    return seconds, result


def tiny_run(address: str) -> float:
    """Wall-clock time per task of TINY_TASKS bearing points through one job."""
    requests = [
        BearingRequest.model_validate({"system": SYSTEM, "speed_rpm": 1000.0 + 10.0 * i})
        for i in range(TINY_TASKS)
    ]

    def run(ctx: JobContext) -> Failures:
        outcomes = ctx.evaluate("bearing", requests, analyses.run_bearing)
        return Failures(
            errors=[f"{o.type}: {o.msg}" for o in outcomes if isinstance(o, PointError)]
        )

    seconds, result = timed_job(address, "tiny", requests[0], run)
    if result.errors:
        raise RuntimeError(f"{len(result.errors)} tiny tasks failed: {result.errors[:3]}")
    return seconds / TINY_TASKS


@dataclass(frozen=True)
class Place:
    """Where a sweep computes: ``address`` of a Dask scheduler, or "" for the local pool."""

    where: str
    address: str
    tiny: bool  # measure the tiny tasks here too


@dataclass(frozen=True)
class Measured:
    where: str
    sweep_s: float
    tiny_s: float | None


def measure(places: Sequence[Place], plan: Plan) -> list[Measured]:
    """Best of ``plan.repeat`` rounds at every place, after a warm-up sweep at each (pools
    started, kernels loaded). The places take turns within each round, so that every one meets
    the same changes of the machine's load; every sweep must equal the first one exactly."""
    for place in places:
        sweep_run(place.address, 2)
    sweeps: dict[Place, list[float]] = {place: [] for place in places}
    tinies: dict[Place, list[float]] = {place: [] for place in places}
    reference: SweepResult | None = None
    for _ in range(plan.repeat):
        for place in places:
            seconds, result = sweep_run(place.address, plan.side)
            reference = reference or result
            if result != reference:
                raise RuntimeError(f"the sweep on {place.where} differs from the first one")
            sweeps[place].append(seconds)
            if place.tiny:
                tinies[place].append(tiny_run(place.address))
    return [Measured(p.where, min(sweeps[p]), min(tinies[p]) if p.tiny else None) for p in places]


def table(rows: Sequence[Measured], points: int) -> str:
    local = rows[0]
    lines = [
        f"| {points}-point sweep on | wall-clock | per point | speed-up vs local pool |"
        " tiny task, wall-clock per task | Dask's overhead per task |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for row in rows:
        tiny = "–" if row.tiny_s is None else f"{row.tiny_s * 1e3:.2f} ms"
        extra = "–"
        if row.tiny_s is not None and row is not local and local.tiny_s is not None:
            extra = f"{(row.tiny_s - local.tiny_s) * 1e3:+.2f} ms"
        lines.append(
            f"| {row.where} | {row.sweep_s:.2f} s | {row.sweep_s / points * 1e3:.0f} ms "
            f"| {local.sweep_s / row.sweep_s:.2f}× | {tiny} | {extra} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="16 points, one run (smoke)")
    parser.add_argument("--repeat", type=int, help="runs of each sweep (the best is kept)")
    parser.add_argument("--output", help="also write the Markdown table to this file")
    args = parser.parse_args(argv)
    plan = QUICK if args.quick else FULL
    if args.repeat:
        plan = Plan(plan.side, args.repeat)
    started = machine()
    size = Engine(Settings(warm_presets=False), Metrics()).workers.size
    places = [Place(f"the local pool ({size} processes, jobs on {max(1, size - 1)})", "", True)]
    with tempfile.TemporaryDirectory(prefix="rjcalc-bench-dask-") as tmp, ExitStack() as stack:
        for workers in (1, 2):
            folder = Path(tmp) / f"workers-{workers}"
            folder.mkdir()
            cluster = stack.enter_context(local_cluster(workers, folder))
            where = f"Dask, {workers} worker{'s' if workers > 1 else ''} (1 thread each)"
            places.append(Place(where, cluster.address, tiny=workers == 1))
        stack.callback(dask_tasks.close_clients)  # before the schedulers go
        rows = measure(places, plan)
    text = (
        f"Started {started}.\n\n{table(rows, plan.side**2)}\n\nEnded with load average "
        + " ".join(Path("/proc/loadavg").read_text().split()[:3])
    )
    print(text)
    if args.output:
        Path(args.output).write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    with_one_blas_thread()
    sys.exit(main())
