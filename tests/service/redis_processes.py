"""Real processes for the shared-state tests: a ``redis-server`` and rjcalc replicas (uvicorn
server processes) that share it, started and stopped by the tests (a plain module: its names
are imported explicitly by test_redis.py and the benchmark).

A replica listens on a socket this module binds (port 0: the kernel picks a free one) and hands
to uvicorn (``--fd``), so there is no race for its port. ``redis-server`` cannot take a socket,
so its port is picked free just before it starts; it keeps that port across a restart, as the
replicas' ``RJCALC_REDIS_URL`` names it.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx

LOOPBACK = "127.0.0.1"
REDIS_SERVER = "/usr/bin/redis-server"
UVICORN = Path(sys.executable).with_name("uvicorn")
#: A replica imports the service and starts its worker pool: ~3-8 s on the loaded 2-core box.
START_TIMEOUT_S = 60.0
#: A replica's graceful stop (the lifespan shutdown ends its workers) [s].
STOP_TIMEOUT_S = 30.0
POLL_S = 0.05


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind((LOOPBACK, 0))
        port: int = sock.getsockname()[1]
        return port


def wait_until(check: object, timeout_s: float, what: str) -> None:
    """Poll ``check()`` until it is true; fail naming ``what`` after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while not check():  # type: ignore[operator]
        if time.monotonic() > deadline:
            raise AssertionError(f"{what} not within {timeout_s} s")
        time.sleep(POLL_S)


class RedisServer:
    """``redis-server`` on 127.0.0.1, in memory only (no snapshots), bounded (``maxmemory``)."""

    def __init__(self) -> None:
        assert shutil.which(REDIS_SERVER), (
            f"{REDIS_SERVER} is missing: `make redis` installs Debian's redis-server"
        )
        self.port = free_port()
        self.url = f"redis://{LOOPBACK}:{self.port}/0"
        self._process: subprocess.Popen[bytes] | None = None

    def start(self) -> None:
        self._process = subprocess.Popen(
            [REDIS_SERVER, "--bind", LOOPBACK, "--port", str(self.port), "--save", "",
             "--appendonly", "no", "--maxmemory", "256mb", "--maxmemory-policy", "volatile-lru"],
            stdout=subprocess.DEVNULL,
        )  # fmt: skip
        wait_until(self._answers, START_TIMEOUT_S, "redis-server answering")

    def _answers(self) -> bool:
        try:
            with socket.create_connection((LOOPBACK, self.port), timeout=1.0) as sock:
                sock.sendall(b"PING\r\n")
                return sock.recv(16).startswith(b"+PONG")
        except OSError:
            return False

    def stop(self) -> None:
        if self._process is not None:
            self._process.terminate()
            self._process.wait(STOP_TIMEOUT_S)
            self._process = None


class Replica:
    """One rjcalc server process (uvicorn, one worker process) using ``redis_url``."""

    def __init__(self, redis_url: str, name: str) -> None:
        self.name = name
        self.env = os.environ | {
            "RJCALC_REDIS_URL": redis_url,
            "RJCALC_WARM_PRESETS": "false",
            "RJCALC_WORKERS": "1",
            "OPENBLAS_NUM_THREADS": "1",
            "OMP_NUM_THREADS": "1",
        }
        self._process: subprocess.Popen[bytes] | None = None
        self.url = ""

    def start(self) -> None:
        sock = socket.socket()
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        # as on the sockets uvicorn binds itself (connections inherit it): a short answer is
        # not held for the client's delayed acknowledgement (40 ms) between its two writes
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.bind((LOOPBACK, 0))
        sock.listen(64)
        self.url = f"http://{LOOPBACK}:{sock.getsockname()[1]}"
        command = [str(UVICORN), "rjcalc_service.main:app", "--fd", str(sock.fileno()),
                   "--no-access-log", "--log-level", "warning"]  # fmt: skip
        self._process = subprocess.Popen(
            command, env=self.env, pass_fds=[sock.fileno()], start_new_session=True
        )
        sock.close()  # the server holds its own copy
        wait_until(self._live, START_TIMEOUT_S, f"replica {self.name} answering /livez")

    def _live(self) -> bool:
        assert self._process is not None and self._process.poll() is None, "replica exited"
        try:
            return httpx.get(f"{self.url}/livez", timeout=2.0).status_code == 200
        except httpx.TransportError:
            return False

    def client(self, timeout_s: float = 60.0) -> httpx.Client:
        return httpx.Client(base_url=self.url, timeout=timeout_s)

    def stop(self, sig: signal.Signals = signal.SIGTERM) -> None:
        """Stop the server and wait for it: SIGTERM is graceful, as a restart; SIGKILL is a
        crash of the whole replica (its session: the server, its forkserver and workers, as
        when a container dies), so that no orphaned worker computes on."""
        if self._process is not None:
            if sig == signal.SIGKILL:
                os.killpg(self._process.pid, sig)
            else:
                self._process.send_signal(sig)
            self._process.wait(STOP_TIMEOUT_S)
            self._process = None

    def computations(self, analysis: str) -> float:
        """Computations this replica ran for ``analysis`` (its /metrics compute count)."""
        text = httpx.get(f"{self.url}/metrics", timeout=10.0).text
        label = f'rjcalc_compute_seconds_count{{analysis="{analysis}"}}'
        return sum(float(line.split()[-1]) for line in text.splitlines() if line.startswith(label))
