"""Sweeps and jobs on a real Dask cluster (``RJCALC_DASK_SCHEDULER``): a ``dask scheduler`` and
two ``dask worker`` processes on 127.0.0.1, started for this module as a deployment starts
them (scripts/dask_cluster.py) and stopped after it.

They show: a sweep and a seeded optimisation on Dask equal the same on the local pool exactly
(every number, compared as JSON, whose floats round-trip exactly), one Dask task per point and
none for points already cached; cancelling a job ends the processes that compute its tasks on
the workers, and so does a point's time limit; an unreachable scheduler fails the job with
``busy``; a worker killed (SIGKILL) in the middle of a sweep leaves the sweep finishing with
the same results. The sweep's points are stability maps of a vertical rotor (about 50 ms each).
"""

from __future__ import annotations

import importlib.util
import os
import signal
import socket
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import distributed
import psutil
import pytest
from fastapi.testclient import TestClient
from service_cases import HORIZONTAL_RIGID, VERTICAL_SYSTEM

from rjcalc_service import analyses, dask_tasks
from rjcalc_service.config import Settings
from rjcalc_service.engine import Engine
from rjcalc_service.jobs import JobContext
from rjcalc_service.main import create_app
from rjcalc_service.metrics import Metrics
from rjcalc_service.schemas.common import OutModel
from rjcalc_service.schemas.jobs import PointError
from rjcalc_service.schemas.transient import TransientRequest

ROOT = Path(__file__).resolve().parents[2]
#: A 6 x 6 grid of support stiffness and damping, 1000 speeds each: 36 stability maps of about
#: 50 ms, 1-2 s of computing per worker (long enough to kill a worker in the middle).
SWEEP: dict[str, Any] = {
    "system": VERTICAL_SYSTEM,
    "analysis": "stability",
    "speed": {"start_rpm": 500.0, "stop_rpm": 15000.0, "points": 1000},
    "parameters": [
        {"path": "system.support.stiffness_n_per_m", "values": [1e4, 2e4, 5e4, 1e5, 2e5, 5e5]},
        {"path": "system.support.damping_ns_per_m",
         "values": [0.0, 10.0, 21.0, 50.0, 200.0, 500.0]},
    ],
}  # fmt: skip
POINTS = 36
#: Seconds a job may take on this shared, loaded machine (its points need a few).
JOB_WAIT_S = 120
#: Seconds for the workers' processes to react to a cancel or a kill (they poll at 0.1 s; the
#: bound only keeps a failing test from hanging).
REACT_S = 60.0
POLL_S = 0.02


def _load_dask_cluster() -> Any:
    spec = importlib.util.spec_from_file_location("dask_cluster", ROOT / "scripts/dask_cluster.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["dask_cluster"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """A scheduler and two workers (one thread each) for this module."""
    with _load_dask_cluster().local_cluster(2, tmp_path_factory.mktemp("dask")) as running:
        yield running
        dask_tasks.close_clients()  # the service's client, before its scheduler goes


@pytest.fixture(scope="module")
def client(cluster: Any) -> Iterator[distributed.Client]:
    """The test's own view of the cluster (the service has its own client)."""
    with distributed.Client(cluster.address, set_as_default=False) as view:
        yield view


def _settings(cluster: Any | None) -> Settings:
    return Settings(warm_presets=False, dask_scheduler=cluster.address if cluster else "")


def _run_sweep(app_client: TestClient, wait_s: int = JOB_WAIT_S) -> dict[str, Any]:
    response = app_client.post("/v1/sweep", json=SWEEP, headers={"prefer": f"wait={wait_s}"})
    assert response.status_code in (200, 202), response.text
    return response.json()


def _finished(app_client: TestClient, job: dict[str, Any]) -> dict[str, Any]:
    """The job once finished (polled with ``Prefer: wait``)."""
    deadline = time.monotonic() + JOB_WAIT_S
    while job["status"] in ("queued", "running") and time.monotonic() < deadline:
        job = app_client.get(f"/v1/sweep/{job['id']}", headers={"prefer": "wait=10"}).json()
    assert job["status"] == "succeeded", job["error"]
    return job


@pytest.fixture(scope="module")
def local_result() -> dict[str, Any]:
    """The sweep on the local pool: the reference."""
    with TestClient(create_app(_settings(None))) as app_client:
        job = _finished(app_client, _run_sweep(app_client))
    assert job["result"]["failed"] == 0 and len(job["result"]["points"]) == POINTS
    return job["result"]


def _tasks_by_worker(stream: Any) -> dict[str, int]:
    counts: dict[str, int] = {}
    for task in stream.data:
        if task["key"].startswith("rjcalc-stability-"):
            counts[task["worker"]] = counts.get(task["worker"], 0) + 1
    return counts


def test_a_sweep_on_dask_equals_the_local_pool_exactly(
    cluster: Any, client: distributed.Client, local_result: dict[str, Any]
) -> None:
    with TestClient(create_app(_settings(cluster))) as app_client:
        with distributed.get_task_stream(client) as stream:
            job = _finished(app_client, _run_sweep(app_client))
        assert job["result"] == local_result  # bit for bit: same code, same process kind
        progress = {"done": POINTS, "total": POINTS, "message": "points computed"}
        assert job["progress"] == progress | {"fraction": 1.0, "phase": ""}
        by_worker = _tasks_by_worker(stream)
        assert sum(by_worker.values()) == POINTS  # one task a point, on both workers
        assert len(by_worker) == 2, by_worker
        # compute once: a new job over the same points is answered by the cache, no task runs
        changed = {**SWEEP, "include_results": False}
        with distributed.get_task_stream(client) as again:
            response = app_client.post("/v1/sweep", json=changed, headers={"prefer": "wait=60"})
        assert response.json()["status"] == "succeeded" and not _tasks_by_worker(again)


def _optimize(app_client: TestClient) -> dict[str, Any]:
    """A seeded optimisation of the support damping for the threshold (a few stability maps of
    20 speeds a generation), run to the end."""
    system = app_client.get("/v1/presets/jeffcott-flexible-damped-supports").json()["system"]
    system["support"]["stiffness_n_per_m"] = 5.0e6
    body = {
        "system": system,
        "speed": {"start_rpm": 500.0, "stop_rpm": 30000.0, "points": 20},
        "variables": [{"path": "system.support.damping_ns_per_m", "lower": 1e4, "upper": 3e4}],
        "objective": {"kind": "threshold_speed"},
        "options": {"population": 5, "max_generations": 6, "seed": 7},
    }
    response = app_client.post("/v1/optimize", json=body, headers={"prefer": "wait=60"})
    job = response.json()
    assert response.status_code == 200 and job["status"] == "succeeded", job
    return job


def test_an_optimisation_on_dask_equals_the_local_pool_exactly(
    cluster: Any, client: distributed.Client
) -> None:
    with TestClient(create_app(_settings(None))) as app_client:
        local = _optimize(app_client)
    with TestClient(create_app(_settings(cluster))) as app_client:
        with distributed.get_task_stream(client) as stream:
            on_dask = _optimize(app_client)
    assert on_dask["result"] == local["result"] and on_dask["progress"] == local["progress"]
    tasks = [t for t in stream.data if t["key"].startswith("rjcalc-stability-")]
    assert len(tasks) == local["result"]["evaluations"]  # every design's map was a Dask task


def _slow_transient(revolutions: int) -> TransientRequest:
    """About 0.4 ms a revolution of the compiled integrator."""
    return TransientRequest.model_validate(
        {"system": HORIZONTAL_RIGID, "speed_rpm": 3000, "revolutions": revolutions}
    )


class Nothing(OutModel):
    """A test job's (unused) result."""


def _pool_processes(worker_pid: int) -> set[int]:
    """The pids of a Dask worker's pool: the children of its forkserver."""
    worker = psutil.Process(worker_pid)
    return {
        child.pid
        for server in worker.children()
        if "forkserver" in " ".join(server.cmdline())
        for child in server.children()
    }


def _executing(client: distributed.Client) -> int:
    """Tasks running on the workers now (cancelled ones still running included)."""
    counts = client.run(lambda dask_worker: len(dask_worker.state.executing))
    return sum(counts.values())


def _wait_for(condition: Any, what: str) -> None:
    deadline = time.monotonic() + REACT_S
    while not condition():
        assert time.monotonic() < deadline, what
        time.sleep(POLL_S)


def test_cancel_ends_the_processes_computing_the_tasks(
    cluster: Any, client: distributed.Client
) -> None:
    engine = Engine(_settings(cluster), Metrics())
    # 2 x 20000 revolutions (~8 s each) and two long queued ones behind them
    requests = [_slow_transient(20000 - i) for i in range(4)]

    def run(ctx: JobContext) -> Nothing:
        ctx.evaluate("transient", requests, analyses.run_transient)
        return Nothing()

    job = engine.jobs.submit("test", requests[0], run, cost=1.0)
    _wait_for(lambda: _executing(client) == 2, "both workers computing")
    computing = set().union(*map(_pool_processes, client.run(os.getpid).values()))
    assert computing
    engine.jobs.cancel("test", job.id)
    assert job.status == "cancelled"
    _wait_for(lambda: _executing(client) == 0, "the workers' tasks ended")
    _wait_for(lambda: not any(map(psutil.pid_exists, computing)), "computing processes ended")
    # a finished task keeps its process (pebble reuses it), so only a cancel ends it; the
    # queued tasks never started, and the workers are free for the next work
    assert job.finished.wait(REACT_S)
    assert not client.processing() or not any(client.processing().values())


class Failures(OutModel):
    """A test job's result: its points' error types."""

    types: list[str]


def test_a_point_past_the_time_limit_is_stopped_on_the_worker(
    cluster: Any, client: distributed.Client
) -> None:
    settings = Settings(warm_presets=False, dask_scheduler=cluster.address, time_limit_s=1.0)
    engine = Engine(settings, Metrics())
    slow = _slow_transient(20000)  # ~8 s against the 1 s limit

    def run(ctx: JobContext) -> Failures:
        outcomes = ctx.evaluate("transient", [slow], analyses.run_transient)
        return Failures(types=[o.type for o in outcomes if isinstance(o, PointError)])

    job = engine.jobs.submit("test", slow, run, cost=1.0)
    assert job.finished.wait(REACT_S) and job.status == "succeeded", job.error
    assert job.result.types == ["deadline_exceeded"]  # type: ignore[union-attr]
    _wait_for(lambda: _executing(client) == 0, "the worker's task ended")


def test_a_worker_killed_mid_sweep_leaves_the_same_results(
    cluster: Any, client: distributed.Client, local_result: dict[str, Any]
) -> None:
    with TestClient(create_app(_settings(cluster))) as app_client:  # a new app: cold cache
        job = _run_sweep(app_client, wait_s=0)
        pids = client.run(os.getpid)

        def busy_victim() -> str | None:
            """A worker computing a point of the job, once a few points are done."""
            done = app_client.get(f"/v1/sweep/{job['id']}").json()["progress"]["done"]
            processing = client.processing()
            return next((w for w in pids if done >= 4 and processing.get(w)), None)

        _wait_for(lambda: busy_victim() is not None, "a worker computing the sweep")
        victim = busy_victim()
        assert victim is not None
        os.kill(pids[victim], signal.SIGKILL)
        assert app_client.get(f"/v1/sweep/{job['id']}").json()["status"] == "running"
        finished = _finished(app_client, job)
    assert finished["result"] == local_result
    assert victim not in client.run(os.getpid)  # it was really lost (its nanny starts anew)


def test_an_unreachable_scheduler_fails_the_job_with_busy() -> None:
    with socket.socket() as sock:  # a port nobody listens on: bound, never listening
        sock.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{sock.getsockname()[1]}"
        settings = Settings(warm_presets=False, dask_scheduler=address)
        with TestClient(create_app(settings)) as app_client:
            job = _run_sweep(app_client, wait_s=30)
    assert job["status"] == "failed", job
    assert job["error"]["type"] == "busy" and address in job["error"]["msg"]
