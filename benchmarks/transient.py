"""Time per revolution of the compiled transient against SciPy's BDF, measured in the same run.

Run: ``.venv/bin/python benchmarks/transient.py [--quick] [--revolutions N] [--output FILE]``.

For each case, ``rjcalc.simulate`` with its defaults (rtol 1e-6, atol 1e-8 scaled by ``C`` and
``C omega``, 64 samples a revolution) integrates the same revolutions from the same start twice:
``method="auto"`` (the compiled Radau IIA stepper; best of 5 runs, after one warm-up run) and
``method="BDF"`` (SciPy stepped from Python; one run). The table gives milliseconds per
revolution, the ratio BDF / auto, the steps per revolution of each, and how far the steady rotor
amplitudes differ (both integrate the same equations to the same tolerance).

Then the compiled kernels' start-up, each in a fresh process: ``import numba`` alone; the first
run with an empty cache (``NUMBA_CACHE_DIR`` a new temporary directory: every kernel compiled);
and the first run again with that cache filled (the kernels loaded). ``--quick`` (the smoke
test) runs 4 revolutions a case and skips the compile.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from run import machine, with_one_blas_thread

from rjcalc.model import System, rpm_to_rad_s
from rjcalc.presets import get_preset
from rjcalc.transient import TransientResult, simulate

ROOT = Path(__file__).resolve().parents[1]


def massless_jeffcott() -> System:
    """jeffcott-oil-whip with massless journals (no preset has them)."""
    system = get_preset("jeffcott-oil-whip").system
    return replace(system, rotor=replace(system.rotor, journal_mass=0.0))


#: (label, system, rpm): every preset kind the compiled path covers, synchronous and whirling.
CASES = (
    ("paper-interpreted (vertical, elastic supports), 3000 rpm",
     get_preset("paper-interpreted").system, 3000.0),
    ("paper-interpreted, 1300 rpm (self-excited)", get_preset("paper-interpreted").system, 1300.0),
    ("lund-rigid-rotor (horizontal rigid), 6000 rpm", get_preset("lund-rigid-rotor").system,
     6000.0),
    ("jeffcott-oil-whip (flexible shaft), 4000 rpm", get_preset("jeffcott-oil-whip").system,
     4000.0),
    ("jeffcott-oil-whip, 8000 rpm (oil whip)", get_preset("jeffcott-oil-whip").system, 8000.0),
    ("jeffcott, massless journals, 4000 rpm", massless_jeffcott(), 4000.0),
)  # fmt: skip


@dataclass(frozen=True)
class Timing:
    seconds_per_revolution: float
    steps_per_revolution: float
    run: TransientResult


def timed(system: System, omega: float, revolutions: int, method: str, repeat: int) -> Timing:
    best, run = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        run = simulate(system, omega, revolutions=revolutions, method=method)
        best = min(best, time.perf_counter() - t0)
    assert run is not None
    return Timing(best / revolutions, run.nsteps / revolutions, run)


def case_rows(revolutions: int) -> list[str]:
    simulate(CASES[0][1], float(rpm_to_rad_s(CASES[0][2])), revolutions=1)  # load the kernels
    rows = []
    for label, system, rpm in CASES:
        omega = float(rpm_to_rad_s(rpm))
        fast = timed(system, omega, revolutions, "auto", repeat=5)
        bdf = timed(system, omega, revolutions, "BDF", repeat=1)
        gap = abs(fast.run.rotor_amplitude - bdf.run.rotor_amplitude) / bdf.run.rotor_amplitude
        rows.append(
            f"| {label} | {revolutions} | {1e3 * fast.seconds_per_revolution:.3f} ms "
            f"| {1e3 * bdf.seconds_per_revolution:.2f} ms "
            f"| {bdf.seconds_per_revolution / fast.seconds_per_revolution:.0f}x "
            f"| {fast.steps_per_revolution:.0f} / {bdf.steps_per_revolution:.0f} "
            f"| {fast.run.regime} / {bdf.run.regime} | {gap:.1e} |"
        )
    return rows


def process_seconds(code: str, env: dict[str, str]) -> float:
    """Spawn to exit of ``python -c code`` [s], and the number it prints."""
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=env, check=True, timeout=900,
        capture_output=True,
    )  # fmt: skip
    return time.perf_counter() - t0


FIRST_RUN = (
    "import time; t = time.perf_counter(); from rjcalc.transient import compiled; "
    "compiled.warm_up(); print(time.perf_counter() - t)"
)


def start_rows() -> list[str]:
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    numba_import = process_seconds("import numba", env) - process_seconds("pass", env)
    with tempfile.TemporaryDirectory(prefix="rjcalc-numba-bench-") as cache:
        cold_env = {**env, "NUMBA_CACHE_DIR": cache}
        cold = process_seconds(FIRST_RUN, cold_env)
        warm = process_seconds(FIRST_RUN, cold_env)
    base = process_seconds("import rjcalc.transient", env)
    return [
        f"| `import numba` (in a fresh process, less the interpreter's start) | "
        f"{numba_import:.2f} s |",
        f"| first compiled run, empty cache (all kernels compiled), spawn to exit | {cold:.1f} s |",
        f"| first compiled run, cache filled (kernels loaded), spawn to exit | {warm:.2f} s |",
        f"| `import rjcalc.transient` alone, spawn to exit (before numba) | {base:.2f} s |",
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="4 revolutions, no compile timing")
    parser.add_argument("--revolutions", type=int, help="revolutions a case (default 50)")
    parser.add_argument("--output", help="also write the Markdown to this file")
    args = parser.parse_args(argv)
    revolutions = args.revolutions or (4 if args.quick else 50)
    lines = [
        f"Started {machine()}.",
        "",
        "| case | revolutions | auto (compiled Radau IIA) per rev | BDF per rev | ratio BDF / auto "
        "| steps/rev auto / BDF | regime auto / BDF | steady amplitude gap |",
        "|---|---:|---:|---:|---:|---:|---|---:|",
        *case_rows(revolutions),
    ]
    if not args.quick:
        lines += ["", "| start-up of the compiled kernels | time |", "|---|---:|", *start_rows()]
    lines += ["", "Ended with load average " + " ".join(
        Path("/proc/loadavg").read_text().split()[:3])]  # fmt: skip
    text = "\n".join(lines)
    print(text)
    if args.output:
        Path(args.output).write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    with_one_blas_thread()
    sys.exit(main())
