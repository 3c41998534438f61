"""Load on the service: requests/s and p50/p99 latency of a cached and an uncached AFC, by wrk.

Run: ``make load`` (or ``.venv/bin/python benchmarks/load.py [--duration S] [--output FILE]``).
Needs Debian's ``wrk`` (``apt-get install -y wrk``); without it the script says so and exits 2.

The script starts its own server (``uvicorn rjcalc_service.main:app``) on 127.0.0.1 and a free port,
never any other address, and stops it (and its worker processes) at the end. Then:

1. it waits for ``/readyz`` and takes the AFC body of a preset (``GET /v1/presets/{name}``:
   system and default speed range) and answers it once, so that it is in the cache;
2. **cached**: wrk posts that same body for ``--duration`` seconds (every answer a cache hit);
3. **uncached**: wrk posts a body that changes per request (the unbalance grows by 1e-9 of
   itself per request, per wrk thread, so no two requests share a cache entry), so every answer
   is computed;
4. it reads the server's memory (VmRSS of ``/proc/<pid>/status``, the server and, separately,
   its worker processes) before phase 2 and after each phase.

Errors are counted: wrk's socket errors (connect, read, write, timeout) plus every answer whose
status is not 2xx (counted by the Lua script; wrk's own count skips 1xx and 3xx). They must be
zero. The preset warm-up is off by default (``RJCALC_WARM_PRESETS=false``) so that it does not
compete with the load for the CPU; ``--warm`` keeps it.

Bounded: each wrk run lasts ``--duration`` seconds (its process is killed 30 s later at the
latest) and stops after ``--max-requests`` answers, each request times out after ``--timeout``
seconds, every wait has a deadline. A default
run (2 threads, 8 connections, 15 s per phase) takes well under a minute.
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LOOPBACK = "127.0.0.1"  # the only address this script ever serves or loads
WRK_INSTALL = "apt-get install -y wrk"  # Debian's package (`make wrk` runs it as root)
AFC_PATH = "/v1/afc"
DEFAULT_PRESET = "paper-interpreted"  # vertical rotor: method auto answers by exact orbits
UNBALANCE_STEP = 1e-9  # relative change of the unbalance per uncached request
STARTUP_TIMEOUT_S = 60.0
READY_TIMEOUT_S = 60.0
STOP_TIMEOUT_S = 15.0
POLL_S = 0.01
WRK_GRACE_S = 30.0  # wrk is killed this long after its --duration at the latest
#: Settings of a benchmark server: one BLAS thread (small matrices), no API keys (local only).
SERVER_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "RJCALC_API_KEYS": ""}


# --- the server ---------------------------------------------------------------------------------


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now (the kernel's pick for port 0)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind((LOOPBACK, 0))
        return sock.getsockname()[1]


def rss_kib(pid: int) -> int:
    """Resident set size of process ``pid`` [KiB] (VmRSS of /proc/<pid>/status; 0 if gone)."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return 0
    match = re.search(r"^VmRSS:\s+(\d+)\s+kB", text, re.MULTILINE)
    return int(match.group(1)) if match else 0


def descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (children of all its threads, recursively)."""
    found: list[int] = []
    for children in Path(f"/proc/{pid}/task").glob("*/children"):
        try:
            kids = [int(c) for c in children.read_text().split()]
        except OSError:
            continue
        for kid in kids:
            found += [kid, *descendants(kid)]
    return found


@dataclass(frozen=True)
class Memory:
    """RSS [MiB] of the server process, and summed over all its descendants (the worker
    processes, their forkserver, multiprocessing's resource tracker). Pages shared after a fork
    count in each process's RSS, so the sum overstates the memory they take together."""

    server_mib: float
    children_mib: float
    children: int

    def __str__(self) -> str:
        return (
            f"{self.server_mib:.0f} MiB (+ {self.children_mib:.0f} MiB in "
            f"{self.children} child processes)"
        )


@dataclass
class Server:
    """A ``uvicorn rjcalc_service.main:app`` subprocess on 127.0.0.1 (its own session and group)."""

    process: subprocess.Popen
    port: int
    log_path: Path

    def log_tail(self, lines: int = 15) -> str:
        """The last lines of the server's output (for error messages)."""
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-lines:])
        except OSError:
            return "(no log)"

    @property
    def url(self) -> str:
        return f"http://{LOOPBACK}:{self.port}"

    def connection(self, timeout_s: float = 60.0) -> http.client.HTTPConnection:
        return http.client.HTTPConnection(LOOPBACK, self.port, timeout=timeout_s)

    def memory(self) -> Memory:
        kids = descendants(self.process.pid)
        workers = sum(rss_kib(k) for k in kids)
        return Memory(rss_kib(self.process.pid) / 1024, workers / 1024, len(kids))

    def stop(self) -> None:
        """SIGTERM (graceful: the app ends its worker pool), then SIGKILL to what is left of the
        server's process group."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                pass
        try:
            os.killpg(self.process.pid, signal.SIGKILL)  # the group is the server's own session
        except ProcessLookupError:
            pass
        self.process.wait(STOP_TIMEOUT_S)


def spawn_server(settings: dict[str, str], log_path: Path) -> Server:
    """Start the server (do not wait for it): ``settings`` are extra environment variables."""
    port = free_port()
    env = {**os.environ, **SERVER_ENV, **settings}
    command = [sys.executable, "-m", "uvicorn", "rjcalc_service.main:app", "--host", LOOPBACK]
    command += ["--port", str(port), "--log-level", "warning"]
    with open(log_path, "ab") as log:
        process = subprocess.Popen(
            command,
            cwd=ROOT,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    return Server(process, port, log_path)


def get_json(server: Server, path: str, timeout_s: float = 10.0) -> tuple[int, dict]:
    conn = server.connection(timeout_s)
    try:
        conn.request("GET", path)
        response = conn.getresponse()
        return response.status, json.loads(response.read() or b"{}")
    finally:
        conn.close()


def wait_answering(server: Server, timeout_s: float = STARTUP_TIMEOUT_S) -> None:
    """Wait until the server accepts connections and answers ``/livez``."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if server.process.poll() is not None:
            raise RuntimeError(
                f"the server exited during start-up (code {server.process.poll()}); its log "
                f"ends:\n{server.log_tail()}"
            )
        try:
            if get_json(server, "/livez")[0] == 200:
                return
        except OSError:
            time.sleep(POLL_S)
    raise RuntimeError(f"the server did not answer /livez within {timeout_s:g} s")


def wait_ready(server: Server, timeout_s: float = READY_TIMEOUT_S) -> None:
    """Wait until ``/readyz`` answers 200 (the preset warm-up is done or disabled)."""
    wait_answering(server)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if get_json(server, "/readyz")[0] == 200:
            return
        time.sleep(10 * POLL_S)
    raise RuntimeError(f"the server was not ready within {timeout_s:g} s")


@contextmanager
def running_server(settings: dict[str, str], log_path: Path) -> Iterator[Server]:
    """A ready server for the block; stopped (with its workers) however the block ends."""
    server = spawn_server(settings, log_path)
    try:
        wait_ready(server)
        yield server
    finally:
        server.stop()


def preset_afc_body(server: Server, preset: str, points: int | None = None) -> dict:
    """The AFC request body of ``preset``: its system and default speed range, as served, with
    ``points`` speeds over that range when given (fewer: a cheaper request)."""
    status, detail = get_json(server, f"/v1/presets/{preset}")
    if status != 200:
        raise RuntimeError(f"GET /v1/presets/{preset} answered {status}: {detail}")
    speed = detail["speed"] if points is None else {**detail["speed"], "points": points}
    return {"system": detail["system"], "speed": speed}


def with_unbalance(body: dict, factor: float) -> dict:
    """``body`` with its unbalance multiplied by ``factor`` (a new cache entry)."""
    rotor = {**body["system"]["rotor"]}
    rotor["unbalance_m"] = rotor["unbalance_m"] * factor
    return {**body, "system": {**body["system"], "rotor": rotor}}


def post_json(
    conn: http.client.HTTPConnection, path: str, body: dict
) -> tuple[int, str | None, float]:
    """POST ``body``; ``(status, X-Cache header, wall time [s])`` with the answer read whole."""
    payload = json.dumps(body).encode()
    started = time.perf_counter()
    conn.request("POST", path, payload, {"Content-Type": "application/json"})
    response = conn.getresponse()
    response.read()
    return response.status, response.getheader("X-Cache"), time.perf_counter() - started


# --- wrk ----------------------------------------------------------------------------------------

LUA_TEMPLATE = """-- by benchmarks/load.py: POST the AFC body (uncached: a new unbalance each)
prefix = [==[{prefix}]==]
suffix = [==[{suffix}]==]
base = {base!r}
vary = {vary}
step = {step!r}
headers = {{["Content-Type"] = "application/json"}}
limit = {limit}
threads = {{}}
counter = 0
answered = 0
bad = 0
capped = 0

function setup(thread)
  table.insert(threads, thread)
  thread:set("id", #threads)
end

function request()
  local u = base
  if vary then
    counter = counter + 1
    u = base * (1 + (id * 1000000 + counter) * step)
  end
  return wrk.format("POST", "{path}", headers, prefix .. string.format("%.17g", u) .. suffix)
end

function response(status, headers, body)
  if status < 200 or status > 299 then bad = bad + 1 end
  answered = answered + 1
  if answered >= limit then
    capped = 1
    wrk.thread:stop()
  end
end

function done(summary, latency, requests)
  local total, stopped = 0, 0
  for _, t in ipairs(threads) do
    total = total + t:get("bad")
    stopped = stopped + t:get("capped")
  end
  io.write(string.format("rjcalc-non-2xx %d\\nrjcalc-capped %d\\n", total, stopped))
end
"""

MARKER = "__RJCALC_UNBALANCE__"


def lua_script(body: dict, vary: bool, limit: int) -> str:
    """wrk script posting ``body`` to the AFC; ``vary``: the unbalance changes per request;
    each wrk thread stops after ``limit`` answers."""
    template = with_unbalance(body, 1.0)
    base = float(template["system"]["rotor"]["unbalance_m"])
    template["system"]["rotor"]["unbalance_m"] = MARKER
    prefix, suffix = json.dumps(template).split(f'"{MARKER}"')
    return LUA_TEMPLATE.format(
        prefix=prefix,
        suffix=suffix,
        base=base,
        vary="true" if vary else "false",
        step=UNBALANCE_STEP,
        path=AFC_PATH,
        limit=limit,
    )


@dataclass(frozen=True)
class WrkResult:
    """One wrk run: throughput, latency percentiles [s], counts."""

    requests: int
    requests_per_s: float
    p50_s: float
    p99_s: float
    socket_errors: int
    non_2xx: int
    capped: bool  # a thread stopped at its request cap (requests/s then counts idle time)

    @property
    def errors(self) -> int:
        return self.socket_errors + self.non_2xx


TIME_UNITS = {"us": 1e-6, "ms": 1e-3, "s": 1.0, "m": 60.0, "h": 3600.0}


def _seconds(text: str) -> float:
    match = re.fullmatch(r"([\d.]+)(us|ms|s|m|h)", text)
    if not match:
        raise ValueError(f"not a wrk duration: {text!r}")
    return float(match.group(1)) * TIME_UNITS[match.group(2)]


def _field(pattern: str, output: str) -> re.Match:
    match = re.search(pattern, output, re.MULTILINE)
    if not match:
        raise ValueError(f"wrk output lacks {pattern!r}:\n{output}")
    return match


def parse_wrk(output: str) -> WrkResult:
    """Parse wrk's ``--latency`` report (and the Lua script's non-2xx line)."""
    socket_errors = 0
    errors = re.search(
        r"Socket errors: connect (\d+), read (\d+), write (\d+), timeout (\d+)", output
    )
    if errors:
        socket_errors = sum(int(g) for g in errors.groups())
    return WrkResult(
        requests=int(_field(r"^\s*(\d+) requests in", output).group(1)),
        requests_per_s=float(_field(r"^Requests/sec:\s+([\d.]+)", output).group(1)),
        p50_s=_seconds(_field(r"^\s+50%\s+(\S+)", output).group(1)),
        p99_s=_seconds(_field(r"^\s+99%\s+(\S+)", output).group(1)),
        socket_errors=socket_errors,
        non_2xx=int(_field(r"^rjcalc-non-2xx (\d+)", output).group(1)),
        capped=int(_field(r"^rjcalc-capped (\d+)", output).group(1)) > 0,
    )


def require_wrk() -> str:
    """Path of wrk, or exit 2 with the install command (no fallback to another tool)."""
    path = shutil.which("wrk")
    if path is None:
        print(
            f"wrk is not installed; install Debian's package: {WRK_INSTALL} "
            "(as root; `make wrk` does it)",
            file=sys.stderr,
        )
        sys.exit(2)
    return path


@dataclass(frozen=True)
class Load:
    """wrk's settings; ``max_requests``: answers per phase at most (split over the threads)."""

    threads: int
    connections: int
    duration_s: int
    timeout_s: int
    max_requests: int

    @property
    def per_thread(self) -> int:
        return -(-self.max_requests // self.threads)


def run_wrk(wrk: str, server: Server, script: Path, load: Load) -> WrkResult:
    command = [wrk, f"-t{load.threads}", f"-c{load.connections}", f"-d{load.duration_s}s"]
    command += [f"--timeout={load.timeout_s}s", "--latency", "-s", str(script)]
    command.append(server.url + AFC_PATH)
    done = subprocess.run(
        command, capture_output=True, text=True, timeout=load.duration_s + WRK_GRACE_S
    )
    if done.returncode != 0:
        raise RuntimeError(f"wrk failed ({done.returncode}): {done.stderr}{done.stdout}")
    return parse_wrk(done.stdout)


# --- the run ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Phase:
    name: str
    result: WrkResult
    memory_after: Memory


def run_load(
    preset: str, load: Load, warm: bool, workdir: Path, points: int | None = None
) -> tuple[Memory, list[Phase]]:
    """Memory before, then the cached and uncached phases against a fresh server."""
    wrk = require_wrk()
    settings = {} if warm else {"RJCALC_WARM_PRESETS": "false"}
    with running_server(settings, workdir / "server.log") as server:
        body = preset_afc_body(server, preset, points)
        conn = server.connection()
        status, _, _ = post_json(conn, AFC_PATH, body)  # into the cache
        conn.close()
        if status != 200:
            raise RuntimeError(f"the preset's AFC answered {status}")
        before = server.memory()
        phases = []
        for name, vary in (("cached", False), ("uncached", True)):
            script = workdir / f"{name}.lua"
            script.write_text(lua_script(body, vary, load.per_thread))
            result = run_wrk(wrk, server, script, load)
            phases.append(Phase(name, result, server.memory()))
    return before, phases


def table(preset: str, load: Load, before: Memory, phases: list[Phase]) -> str:
    lines = [
        f"AFC of preset {preset} (POST {AFC_PATH}), wrk {load.threads} threads, "
        f"{load.connections} connections, {load.duration_s} s per phase; "
        f"server memory before: {before}",
        "",
        "| AFC request | requests | requests/s | p50 [ms] | p99 [ms] | errors | memory after |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for p in phases:
        r = p.result
        cap = " (cap)" if r.capped else ""
        lines.append(
            f"| {p.name} | {r.requests}{cap} | {r.requests_per_s:.1f} | {1e3 * r.p50_s:.1f} "
            f"| {1e3 * r.p99_s:.1f} | {r.errors} | {p.memory_after} |"
        )
    if any(p.result.capped for p in phases):
        lines += [
            "",
            f"(cap): stopped at --max-requests {load.max_requests} before the end of "
            "the phase; wrk's requests/s divides by the whole phase, so it is understated.",
        ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default=DEFAULT_PRESET, help="preset whose AFC is posted")
    parser.add_argument("--duration", type=int, default=15, help="seconds per phase")
    parser.add_argument("--threads", type=int, default=2, help="wrk threads")
    parser.add_argument("--connections", type=int, default=8, help="wrk connections")
    parser.add_argument("--timeout", type=int, default=10, help="per-request timeout [s]")
    parser.add_argument(
        "--max-requests", type=int, default=20_000, help="answers per phase at most"
    )
    parser.add_argument(
        "--points", type=int, help="speeds of the AFC (default: the preset's own range)"
    )
    parser.add_argument("--warm", action="store_true", help="keep the preset warm-up on")
    parser.add_argument("--output", help="also write the Markdown table to this file")
    args = parser.parse_args(argv)
    load = Load(args.threads, args.connections, args.duration, args.timeout, args.max_requests)
    with tempfile.TemporaryDirectory(prefix="rjcalc-load-") as tmp:
        before, phases = run_load(args.preset, load, args.warm, Path(tmp), args.points)
    text = table(args.preset, load, before, phases)
    print(text)
    if args.output:
        Path(args.output).write_text(text + "\n", encoding="utf-8")
    errors = sum(p.result.errors for p in phases)
    if errors:
        print(f"{errors} requests failed (must be 0)", file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
