"""Under concurrent load, over real HTTP (live uvicorn server, computations in worker
processes): identical requests compute once, the health check stays fast while heavy uncached
AFCs and transients run, and a computation past the time limit answers 504 quickly, its worker
replaced."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import httpx
from service_cases import HORIZONTAL_RIGID, VERTICAL_SYSTEM

from rjcalc_service.config import Settings
from rjcalc_service.main import create_app

#: /livez must answer within this while heavy computations run [s] (issue 6 item 3): the work
#: is in other processes, the event loop only shares the GIL with request threads that wait.
#: Checked on the 90th percentile of the polls: a loop blocked by a computation delays every
#: poll made during it (a second or more each), while one poll delayed by the operating system
#: on a busy two-core machine (0.47 s once in CI, beside a median of 7 ms) says nothing about
#: the service.
LIVEZ_DEADLINE_S = 0.1
#: /livez poll period while the heavy requests are in flight [s].
POLL_S = 0.02
#: A request past the time limit must be answered within the limit plus this [s] (pebble's
#: loops poll at 0.1 s; ending a process and answering take a few ms more).
DEADLINE_SLACK_S = 1.5


def _transient(speed_rpm: float, revolutions: int) -> dict[str, Any]:
    """One speed of the horizontal rigid rotor: ~0.3-0.5 ms per revolution in a worker (the
    compiled integrator)."""
    return {
        "system": HORIZONTAL_RIGID,
        "speed_rpm": speed_rpm,
        "revolutions": revolutions,
        "steady_revolutions": 10,
    }


def _afc(stop_rpm: float) -> dict[str, Any]:
    """Exact vertical AFC over 400 speeds (~0.2 s)."""
    speed = {"start_rpm": 500, "stop_rpm": stop_rpm, "points": 400}
    return {"system": VERTICAL_SYSTEM, "speed": speed, "method": "exact"}


def _computations(client: httpx.Client, analysis: str) -> float:
    """Computations done for ``analysis`` (count of the compute-time histogram)."""
    prefix = f'rjcalc_compute_seconds_count{{analysis="{analysis}"}}'
    for line in client.get("/metrics").text.splitlines():
        if line.startswith(prefix):
            return float(line.split()[-1])
    return 0.0


def _start(
    server: Any, calls: list[tuple[str, dict[str, Any]]]
) -> tuple[list[httpx.Response | None], list[threading.Thread]]:
    """POST every ``(route, body)`` at once, each from its own client thread; the answers
    fill in as the threads finish."""
    answers: list[httpx.Response | None] = [None] * len(calls)

    def post(i: int) -> None:
        route, body = calls[i]
        with server.client(timeout_s=60.0) as client:
            answers[i] = client.post(route, json=body)

    threads = [threading.Thread(target=post, args=(i,)) for i in range(len(calls))]
    for thread in threads:
        thread.start()
    return answers, threads


def _join(threads: list[threading.Thread]) -> None:
    for thread in threads:
        thread.join(60.0)


def test_identical_concurrent_requests_compute_once(live_server_factory: Callable) -> None:
    server = live_server_factory(create_app(Settings(warm_presets=False)))
    body = _transient(3100, 3000)  # ~1-1.5 s: every client arrives while it computes
    answers, threads = _start(server, [("/v1/transient", body)] * 6)
    _join(threads)
    assert [a.status_code for a in answers if a] == [200] * 6
    assert sorted(a.headers["x-cache"] for a in answers if a) == ["hit"] * 5 + ["miss"]
    assert len({a.content for a in answers if a}) == 1
    with server.client() as client:
        assert _computations(client, "transient") == 1


def test_livez_stays_fast_while_heavy_requests_run(live_server_factory: Callable) -> None:
    server = live_server_factory(create_app(Settings(warm_presets=False)))
    heavy = [("/v1/transient", _transient(2900 + 10 * i, 3000)) for i in range(3)]
    heavy += [("/v1/afc", _afc(7000 + 100 * i)) for i in range(3)]
    latencies: list[float] = []
    running_seen = 0.0
    with server.client() as client:
        answers, threads = _start(server, heavy)
        while any(t.is_alive() for t in threads):
            started = time.perf_counter()
            assert client.get("/livez").status_code == 200
            latencies.append(time.perf_counter() - started)
            time.sleep(POLL_S)
            if len(latencies) % 10 == 1:
                running_seen = max(running_seen, _running(client))
        _join(threads)
        assert [a.status_code for a in answers if a] == [200] * len(heavy)
        assert [a.headers["x-cache"] for a in answers if a] == ["miss"] * len(heavy)
        assert _computations(client, "transient") == 3 and _computations(client, "afc") == 3
    assert len(latencies) > 20  # polled throughout (the heavy work lasts seconds)
    p90 = sorted(latencies)[int(0.9 * len(latencies))]
    assert p90 < LIVEZ_DEADLINE_S, sorted(latencies)[-10:]
    assert running_seen >= 1  # heavy work was in flight while /livez answered


def _running(client: httpx.Client) -> float:
    for line in client.get("/metrics").text.splitlines():
        if line.startswith("rjcalc_heavy_computations_running "):
            return float(line.split()[-1])
    return 0.0


#: Follow-up requests allowed for a replacement worker to start and answer within the limit.
REPLACEMENT_ATTEMPTS = 5


def test_past_the_time_limit_504_quickly_and_the_worker_is_replaced(
    live_server_factory: Callable,
) -> None:
    # 2 s: long enough for a replacement worker to start and answer a light computation on a
    # loaded machine (in CI it took over 0.5 s), far below the 7-10 s of the slow request
    limit = 2.0
    server = live_server_factory(create_app(Settings(warm_presets=False, time_limit_s=limit)))
    with server.client() as client:
        started = time.perf_counter()
        answer = client.post("/v1/transient", json=_transient(3000, 20000))  # ~7-10 s of work
        elapsed = time.perf_counter() - started
        assert answer.status_code == 504
        assert elapsed < limit + DEADLINE_SLACK_S
        error = answer.json()["detail"][0]
        assert error["type"] == "deadline_exceeded" and "2 s" in error["msg"]
        assert "fewer" in error["msg"] and answer.json()["request_id"]
        assert _running(client) == 0  # the stopped computation holds no slot
        # the ended worker was replaced: the pool serves the next computation (the paper
        # estimator: a transient would first load the compiled kernels in the new worker)
        speed = {"start_rpm": 500, "stop_rpm": 5000, "points": 40}
        estimate = {"system": VERTICAL_SYSTEM, "speed": speed, "method": "paper"}
        # Bounded by attempts, not by the machine's speed: on a machine with a load average of
        # 17 the replacement worker's start (its imports) alone passed the 2 s limit, so the
        # first follow-up may be stopped too; a started worker answers it within a few tries.
        for _ in range(REPLACEMENT_ATTEMPTS):
            follow = client.post("/v1/afc", json=estimate)
            if follow.status_code != 504:
                break
        assert follow.status_code == 200 and follow.headers["x-cache"] == "miss"
