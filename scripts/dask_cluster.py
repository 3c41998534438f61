"""A Dask cluster on 127.0.0.1 for rjcalc, as processes: a ``dask scheduler`` and N ``dask worker``.

``python scripts/dask_cluster.py --workers 2`` starts one and prints its address until Ctrl-C;
then ``RJCALC_DASK_SCHEDULER=<address> make serve`` computes sweeps and optimisations on it.
The tests (tests/service/test_dask.py) and benchmarks/cluster.py start theirs with
:func:`local_cluster`. The workers are started as a deployment starts them (README, "Dask
cluster"): the nanny, one thread each, this package preloaded (``--preload
rjcalc_service.dask_tasks``), ``DASK_DISTRIBUTED__WORKER__DAEMON=False`` (the worker process starts
the processes rjcalc computes in) and one BLAS thread. Every port is chosen by the kernel (port
0; the scheduler writes its address to a scheduler file), so runs never collide.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager, suppress
from dataclasses import dataclass
from pathlib import Path

DASK = Path(sys.executable).with_name("dask")
HOST = "127.0.0.1"
#: Seconds for the scheduler to write its file and for the workers to register (each worker
#: imports numpy, scipy and the service, then starts its pool: a few seconds on a loaded box).
START_TIMEOUT_S = 90.0
#: Seconds a process has to exit after SIGTERM before its process group is killed.
STOP_TIMEOUT_S = 20.0
POLL_S = 0.1
#: The environment of every worker (module docstring).
WORKER_ENV = {
    "DASK_DISTRIBUTED__WORKER__DAEMON": "False",
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
}


@dataclass
class LocalCluster:
    """A running cluster: its scheduler's address and its processes (each its own session)."""

    address: str
    scheduler: subprocess.Popen[bytes]
    workers: list[subprocess.Popen[bytes]]


def scheduler_command(scheduler_file: Path) -> list[str]:
    """``dask scheduler`` on 127.0.0.1, a free port, no dashboard."""
    return [str(DASK), "scheduler", "--host", HOST, "--port", "0", "--no-dashboard",
            "--scheduler-file", str(scheduler_file)]  # fmt: skip


def worker_command(scheduler_file: Path, name: str) -> list[str]:
    """``dask worker`` as rjcalc needs it: one thread, the service preloaded, no dashboard."""
    return [str(DASK), "worker", "--scheduler-file", str(scheduler_file), "--host", HOST,
            "--nthreads", "1", "--preload", "rjcalc_service.dask_tasks", "--no-dashboard",
            "--name", name]  # fmt: skip


def _spawn(command: list[str], log: Path, env: dict[str, str]) -> subprocess.Popen[bytes]:
    with log.open("ab") as out:  # the child keeps its own copy of the descriptor
        return subprocess.Popen(
            command, stdout=out, stderr=subprocess.STDOUT, env={**os.environ, **env},
            start_new_session=True,  # its own process group: stop() ends its children too
        )  # fmt: skip


def stop(process: subprocess.Popen[bytes]) -> None:
    """SIGTERM, then SIGKILL to what is left of the process's group (its children: the
    nanny's worker, the worker's pool), whether or not it exited in time."""
    try:
        os.killpg(process.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    try:
        process.wait(STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        pass
    with suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)
    process.wait()


def _address(scheduler_file: Path, scheduler: subprocess.Popen[bytes], log: Path) -> str:
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        if scheduler.poll() is not None:
            raise RuntimeError(f"dask scheduler exited ({scheduler.returncode}); see {log}")
        try:
            return str(json.loads(scheduler_file.read_text())["address"])
        except (FileNotFoundError, json.JSONDecodeError, KeyError):
            time.sleep(POLL_S)
    raise RuntimeError(f"dask scheduler wrote no address within {START_TIMEOUT_S} s; see {log}")


def wait_for_workers(address: str, count: int) -> None:
    """Block until ``count`` workers are registered with the scheduler at ``address``."""
    import distributed

    with distributed.Client(address, timeout=START_TIMEOUT_S) as client:
        client.wait_for_workers(count, timeout=START_TIMEOUT_S)


@contextmanager
def local_cluster(workers: int, log_dir: Path) -> Iterator[LocalCluster]:
    """A scheduler and ``workers`` workers for the block; their output goes to ``log_dir``."""
    scheduler_file = log_dir / "scheduler.json"
    scheduler_file.unlink(missing_ok=True)
    with ExitStack() as stack:
        log = log_dir / "scheduler.log"
        scheduler = _spawn(scheduler_command(scheduler_file), log, {})
        stack.callback(stop, scheduler)
        address = _address(scheduler_file, scheduler, log)
        started = []
        for i in range(workers):
            name = f"rjcalc-worker-{i}"
            command = worker_command(scheduler_file, name)
            started.append(_spawn(command, log_dir / f"{name}.log", WORKER_ENV))
            stack.callback(stop, started[-1])
        wait_for_workers(address, workers)
        yield LocalCluster(address=address, scheduler=scheduler, workers=started)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2, help="dask worker processes")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="rjcalc-dask-") as tmp:
        with local_cluster(args.workers, Path(tmp)) as cluster:
            print(f"RJCALC_DASK_SCHEDULER={cluster.address}  (logs in {tmp}; Ctrl-C stops)")
            try:
                cluster.scheduler.wait()
            except KeyboardInterrupt:
                pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
