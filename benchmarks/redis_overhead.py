"""What Redis (``RJCALC_REDIS_URL``) adds to a cached request: the same cache hits answered by a
replica that keeps its cache in memory and by one that keeps it in Redis.

Run: ``.venv/bin/python benchmarks/redis_overhead.py [--requests N] [--output FILE]`` (about
30 s). Needs Debian's ``redis-server`` (``make redis`` installs it). It starts a
``redis-server`` and two servers on 127.0.0.1 (the process helpers of the Redis tests,
``tests/service/redis_processes.py``), and stops them at the end. Then, for each of two cached
requests, a bearing (a small result) and the AFC of the preset ``paper-interpreted`` over its
default speed range (a large one):

1. it answers the request once on each server, so that it is cached there;
2. it sends it ``--requests`` times, one after another on one kept-alive connection, to each
   server in turn (alternating, so that load from elsewhere hits both alike), checking that
   every answer is a hit;
3. it reports the median and the 90th percentile of the latency on each, and the difference
   of the medians: what Redis adds (a GET of the compressed pickle, decompression and
   unpickling; the rest of the request is the same). The goal: a few milliseconds at most.

The first line states the machine and the load average; bounded: N requests per case, each
with a 60 s timeout. Both servers answer the same way but for the cache's store, so load from
elsewhere and the loopback's own costs (the small bearing request pays TCP's delayed
acknowledgement on some runs) appear on both and cancel in the difference.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import httpx

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "service"))  # the Redis tests' process helpers

from redis_processes import RedisServer, Replica  # noqa: E402

PRESET = "paper-interpreted"
BEARING = {
    "system": {
        "orientation": "horizontal",
        "rotor": {"mass_kg": 10.0, "unbalance_m": 2.0e-6},
        "bearing": {"journal_diameter_m": 0.05, "length_m": 0.025, "radial_clearance_m": 5.0e-5},
        "oil": {"viscosity_pa_s": 0.02},
        "support": {"kind": "rigid"},
    },
    "speed_rpm": 3000.0,
}
#: "A few milliseconds" (the issue's goal for what Redis adds to a cached request).
GOAL_MS = 3.0


def _latencies(client: httpx.Client, path: str, body: dict[str, Any], count: int) -> list[float]:
    """Milliseconds of ``count`` hits of ``body``, one after another."""
    out = []
    for _ in range(count):
        started = time.perf_counter()
        answer = client.post(path, json=body)
        out.append((time.perf_counter() - started) * 1000.0)
        assert answer.status_code == 200 and answer.headers["x-cache"] == "hit", answer.text
    return out


def _case(
    clients: dict[str, httpx.Client], path: str, body: dict[str, Any], count: int
) -> dict[str, list[float]]:
    for client in clients.values():
        assert client.post(path, json=body).status_code == 200  # now cached there
    samples: dict[str, list[float]] = {name: [] for name in clients}
    for _ in range(count // 10):  # alternate in tens
        for name, client in clients.items():
            samples[name] += _latencies(client, path, body, 10)
    return samples


def _p90(values: list[float]) -> float:
    return statistics.quantiles(values, n=10)[-1]


def _row(what: str, samples: dict[str, list[float]]) -> str:
    memory, redis = samples["memory"], samples["redis"]
    added = statistics.median(redis) - statistics.median(memory)
    met = "met" if added <= GOAL_MS else "missed"
    return (
        f"| {what} | {statistics.median(memory):.2f} / {_p90(memory):.2f} ms | "
        f"{statistics.median(redis):.2f} / {_p90(redis):.2f} ms | {added:+.2f} ms | "
        f"<= {GOAL_MS:g} ms | {met} |"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=300, help="hits per case and server")
    parser.add_argument("--output", type=Path, help="also write the table here")
    args = parser.parse_args(argv)
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT
    ).stdout.strip()
    lines = [
        f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}, commit "
        f"{commit}, {args.requests} hits per case and server",
        "",
        "| cached request | in memory: median / p90 | in Redis: median / p90 | added | goal "
        "| met |",
        "|---|---:|---:|---:|---|---|",
    ]
    redis_server = RedisServer()
    redis_server.start()
    servers = {"memory": Replica("", "memory"), "redis": Replica(redis_server.url, "redis")}
    for server in servers.values():
        server.env["RJCALC_LOG_LEVEL"] = "WARNING"  # no access line per request
    try:
        for server in servers.values():
            server.start()
        clients = {name: server.client() for name, server in servers.items()}
        preset = clients["memory"].get(f"/v1/presets/{PRESET}").json()
        afc = {"system": preset["system"], "speed": preset["speed"]}
        lines.append(_row("bearing", _case(clients, "/v1/bearing", BEARING, args.requests)))
        points = afc["speed"]["points"]
        lines.append(_row(f"AFC, {points} speeds", _case(clients, "/v1/afc", afc, args.requests)))
        for client in clients.values():
            client.close()
    finally:
        for server in servers.values():
            server.stop()
        redis_server.stop()
    lines.append(f"\nload average at the end: {os.getloadavg()[0]:.1f}")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if args.output:
        args.output.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
