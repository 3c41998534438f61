"""Shared state in Redis (``RJCALC_REDIS_URL``), with a real ``redis-server`` and two real rjcalc
replicas (separate server processes, each with its own worker pool), as behind a load balancer:

* a job posted on replica A is polled and cancelled on replica B (its work really stops on A);
* a result computed on A is a cache hit on B, and identical requests sent to A and B at once
  compute once (the compute counters of both replicas' /metrics sum to one);
* after every API process restarts (one stopped gracefully, one killed), a finished job is
  still there with its result, and a job that was running is reported failed with the reason
  (``interrupted``), never lost;
* with Redis stopped, requests that need it answer 503 with ``Retry-After``, ``/readyz`` names
  redis as down while ``/livez`` stays up, and the service recovers by itself once Redis is back;
* a result larger than ``RJCALC_REDIS_MAX_VALUE_BYTES`` is not cached, and a job's fails the
  job (``result_too_large``) rather than staying in the API's memory.

The replicas and Redis are shared by the module's tests (starting them costs seconds); each test
uses request bodies of its own, so no test depends on another's cache entries.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from functools import partial
from typing import Any

import httpx
import pytest
from redis_processes import RedisServer, Replica, wait_until
from service_cases import HORIZONTAL_RIGID, VERTICAL_SYSTEM, system

from rjcalc_service import analyses
from rjcalc_service.config import Settings
from rjcalc_service.engine import Engine
from rjcalc_service.metrics import Metrics
from rjcalc_service.schemas.common import OutModel
from rjcalc_service.schemas.stability import StabilityRequest

#: A job of four time-integration points of ~20 s each on one worker (much longer than
#: :data:`STOP_S`, so that a stop within it is the cancel's doing, not the point's end).
SLOW_POINTS = {"revolutions": 400, "steady_revolutions": 100}
#: A job finishing must be seen within this [s] (generous: a loaded 2-core machine).
JOB_WAIT_S = 60.0
#: A cancel, a Redis outage or its end must reach the other replica within this [s]: the
#: replicas' keeper threads look every 0.25 s.
PROPAGATION_S = 10.0
#: A cancelled job's running worker must be gone within this [s]: the cancel reaches it within
#: 0.25 s, then pebble sends SIGTERM, which Python handles only once the compiled integrator
#: returns to the interpreter, and SIGKILL 3 s later; the rest is slack for a loaded machine.
STOP_S = 15.0


@pytest.fixture(scope="module")
def redis_server() -> Iterator[RedisServer]:
    server = RedisServer()
    server.start()
    yield server
    server.stop()


@pytest.fixture(scope="module")
def replicas(redis_server: RedisServer) -> Iterator[tuple[Replica, Replica]]:
    pair = (Replica(redis_server.url, "A"), Replica(redis_server.url, "B"))
    for replica in pair:
        replica.start()
    yield pair
    for replica in pair:
        replica.stop()


def _slow_sweep(unbalances: list[float]) -> dict[str, Any]:
    return {
        "system": VERTICAL_SYSTEM,
        "analysis": "afc",
        "method": "transient",
        "transient": SLOW_POINTS,
        "speed": {"start_rpm": 1000.0, "stop_rpm": 3000.0, "points": 3},
        "parameters": [{"path": "system.rotor.unbalance_m", "values": unbalances}],
    }


def _quick_sweep(dampings: list[float]) -> dict[str, Any]:
    return {
        "system": VERTICAL_SYSTEM,
        "analysis": "stability",
        "speed": {"start_rpm": 500.0, "stop_rpm": 15000.0, "points": 30},
        "parameters": [{"path": "system.support.damping_ns_per_m", "values": dampings}],
    }


def _bearing(speed_rpm: float) -> dict[str, Any]:
    return {"system": HORIZONTAL_RIGID, "speed_rpm": speed_rpm}


def _status(client: httpx.Client, location: str) -> str:
    status: str = client.get(location).json()["status"]
    return status


def _is_running(client: httpx.Client, location: str) -> bool:
    return _status(client, location) == "running"


def test_a_job_posted_on_a_is_polled_and_cancelled_on_b(
    replicas: tuple[Replica, Replica],
) -> None:
    a, b = replicas
    with a.client() as on_a, b.client() as on_b:
        accepted = on_a.post("/v1/sweep", json=_slow_sweep([1e-6, 2e-6, 3e-6, 4e-6]))
        assert accepted.status_code == 202, accepted.text
        location = accepted.headers["location"]
        polled = on_b.get(location)
        assert polled.status_code == 202 and polled.json()["id"] == accepted.json()["id"]
        assert polled.json()["progress"]["total"] == 4
        wait_until(lambda: _status(on_b, location) == "running", JOB_WAIT_S, "running on B")
        cancelled = on_b.delete(location)
        assert cancelled.status_code == 200, cancelled.text
        assert cancelled.json()["status"] == "cancelled"
        assert cancelled.json()["error"]["type"] == "cancelled"
        assert _status(on_a, location) == "cancelled"
        # A really stops the work: its heavy-computation gauge drops to zero
        wait_until(lambda: _running(on_a) == 0, STOP_S, "A's workers stopped")


def _running(client: httpx.Client) -> float:
    for line in client.get("/metrics").text.splitlines():
        if line.startswith("rjcalc_heavy_computations_running "):
            return float(line.split()[-1])
    return 0.0


def test_a_result_computed_on_a_is_a_hit_on_b(replicas: tuple[Replica, Replica]) -> None:
    a, b = replicas
    with a.client() as on_a, b.client() as on_b:
        first = on_a.post("/v1/bearing", json=_bearing(3100.0))
        assert first.status_code == 200 and first.headers["x-cache"] == "miss", first.text
        second = on_b.post("/v1/bearing", json=_bearing(3100.0))
        assert second.status_code == 200 and second.headers["x-cache"] == "hit"
        assert second.json() == first.json() and second.headers["etag"] == first.headers["etag"]


def test_identical_requests_on_a_and_b_at_once_compute_once(
    replicas: tuple[Replica, Replica],
) -> None:
    a, b = replicas
    # ~1-3 s of time integration: both requests arrive while the first one computes
    body = {"system": system(HORIZONTAL_RIGID, **{"rotor.mass_kg": 11.0}), "speed_rpm": 3000.0,
            "revolutions": 3000}  # fmt: skip
    before = a.computations("transient") + b.computations("transient")
    answers: dict[str, httpx.Response] = {}

    def post(replica: Replica) -> None:
        with replica.client() as client:
            answers[replica.name] = client.post("/v1/transient", json=body)

    threads = [threading.Thread(target=post, args=(replica,)) for replica in replicas]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(JOB_WAIT_S)
    assert {name: r.status_code for name, r in answers.items()} == {"A": 200, "B": 200}
    assert sorted(r.headers["x-cache"] for r in answers.values()) == ["hit", "miss"]
    assert answers["A"].json() == answers["B"].json()
    assert a.computations("transient") + b.computations("transient") == before + 1


def _interrupted(client: httpx.Client, location: str) -> bool:
    job = client.get(location).json()
    return job["status"] == "failed" and job["error"]["type"] == "interrupted"


def test_jobs_survive_a_restart_of_every_api_process(replicas: tuple[Replica, Replica]) -> None:
    a, b = replicas
    with a.client() as on_a, b.client() as on_b:
        done = on_a.post("/v1/sweep", json=_quick_sweep([3.0, 6.0]), headers={"prefer": "wait=60"})
        assert done.status_code == 200 and done.json()["status"] == "succeeded", done.text
        crashed = on_a.post("/v1/sweep", json=_slow_sweep([5e-6, 6e-6, 7e-6, 8e-6]))
        stopped = on_b.post("/v1/sweep", json=_slow_sweep([9e-6, 1.1e-5, 1.2e-5, 1.3e-5]))
        for accepted in (crashed, stopped):
            assert accepted.status_code == 202, accepted.text
            running = partial(_is_running, on_b, accepted.headers["location"])
            wait_until(running, JOB_WAIT_S, "running")
    a.stop(signal.SIGKILL)  # a crash: nothing written, its heartbeat expires (3 s)
    b.stop()  # a graceful stop: it writes its running job's end itself
    for replica in replicas:
        replica.start()
    with b.client() as on_b:
        again = on_b.get(done.headers["location"])
        assert again.status_code == 200 and again.json() == done.json()
        assert _interrupted(on_b, stopped.headers["location"])
        message = on_b.get(stopped.headers["location"]).json()["error"]["msg"]
        assert "submit the request again" in message
        location = crashed.headers["location"]
        wait_until(lambda: _interrupted(on_b, location), PROPAGATION_S, "the crash reported")


def test_without_redis_a_clear_503_and_recovery_by_itself(
    redis_server: RedisServer, replicas: tuple[Replica, Replica]
) -> None:
    a, _ = replicas
    with a.client() as on_a:
        assert on_a.get("/readyz").json()["dependencies"] == {"redis": "up"}
        redis_server.stop()
        try:
            refused = on_a.post("/v1/bearing", json=_bearing(3200.0))
            assert refused.status_code == 503, refused.text
            assert int(refused.headers["retry-after"]) > 0
            assert refused.json()["detail"][0]["type"] == "dependency_unavailable"
            assert "Redis" in refused.json()["detail"][0]["msg"]
            ready = on_a.get("/readyz")
            assert ready.status_code == 503
            assert ready.json()["status"] == "unavailable"
            assert ready.json()["dependencies"] == {"redis": "down"}
            assert on_a.get("/livez").status_code == 200  # alive: a restart would not help
        finally:
            redis_server.start()
        wait_until(lambda: on_a.get("/readyz").status_code == 200, PROPAGATION_S, "ready again")
        answered = on_a.post("/v1/bearing", json=_bearing(3200.0))
        assert answered.status_code == 200 and answered.headers["x-cache"] == "miss"


class _Large(OutModel):
    """A job result of some kilobytes (numbers that do not compress away)."""

    values: list[float]


def test_results_beyond_the_size_limit_stay_out_of_redis(redis_server: RedisServer) -> None:
    # in this process, an engine on the same Redis with the smallest value limit (1 KiB)
    engine = Engine(
        Settings(warm_presets=False, redis_url=redis_server.url, redis_max_value_bytes=1024),
        Metrics(),
    )
    try:
        speed = {"start_rpm": 500.0, "stop_rpm": 15000.0, "points": 120}
        request = StabilityRequest.model_validate({"system": VERTICAL_SYSTEM, "speed": speed})
        compute = partial(analyses.run_stability, request)
        assert engine.result("stability", request, compute)[1] is False
        assert engine.result("stability", request, compute)[1] is False  # not cached: too large
        large = _Large(values=[i * 1.2345678901 for i in range(3000)])
        job = engine.jobs.submit("test", request, lambda ctx: large, cost=1.0)
        assert job.finished.wait(JOB_WAIT_S)
        record = engine.jobs.get("test", job.id)
        assert record.status == "failed" and record.result is None
        assert record.error is not None and record.error.type == "result_too_large"
        assert "RJCALC_REDIS_MAX_VALUE_BYTES" in record.error.msg
    finally:
        engine.jobs.shutdown()
