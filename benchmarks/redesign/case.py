"""One analysis of the redesign comparison, timed inside the process (see README.md here).

Run it with the Python of the tree to be measured (its own venv, rjcalc installed editable):

    OPENBLAS_NUM_THREADS=1 TREE/.venv/bin/python benchmarks/redesign/case.py CASE \
        [--warmup 1] [--repeat 5]

It imports only names both trees have (``from rjcalc import ...``; the service module is
``rjcalc_service.analyses`` after the redesign, ``service.analyses`` before it), builds the
inputs once, calls the analysis ``--warmup`` times untimed, then ``--repeat`` times under
``time.perf_counter``, and prints one JSON line: best and median seconds, every time, a small
``check`` of the result (so a reader can see both trees did the same work) and where rjcalc was
imported from. ``--list`` prints the case names.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import rjcalc  # noqa: E402
from rjcalc import (  # noqa: E402
    get_preset,
    hbm_afc,
    paper_afc,
    rpm_to_rad_s,
    simulate,
    stability_map,
    threshold_speed,
    vertical_afc,
)


def _speeds(start_rpm: float, stop_rpm: float, points: int) -> np.ndarray:
    return rpm_to_rad_s(np.linspace(start_rpm, stop_rpm, points))


def _branches_check(result) -> str:
    branches = list(getattr(result, "branches", []) or [])
    points = sum(len(getattr(b, "speeds", getattr(b, "speed_rpm", ()))) for b in branches)
    return f"{len(branches)} branches, {points} points"


def _service_afc(preset: str):
    try:
        from rjcalc_service import analyses  # after the redesign
        from rjcalc_service.schemas.afc import AfcRequest
    except ImportError:
        from service import analyses  # before the redesign
        from service.schemas.afc import AfcRequest
    detail = analyses.preset_detail(preset)
    request = AfcRequest(
        system=detail.system, speed=detail.speed
    )  # as the preset warm-up builds it
    return lambda: analyses.run_afc(request)


def build(case: str):
    """(call, check) for ``case``: ``call()`` runs the analysis, ``check(result)`` summarises it."""
    if case == "vertical_afc":
        system = get_preset("paper-interpreted").system
        speeds = _speeds(100.0, 20000.0, 2000)
        return (lambda: vertical_afc(system, speeds)), _branches_check
    if case == "threshold_speed":
        system = get_preset("lund-rigid-rotor").system
        lo, hi = rpm_to_rad_s(500.0), rpm_to_rad_s(20000.0)
        return (lambda: threshold_speed(system, lo, hi)), (
            lambda r: "none" if r is None else f"threshold {getattr(r, 'speed', r)!s:.12}"
        )
    if case == "stability_map":
        system = get_preset("lund-rigid-rotor").system
        speeds = _speeds(500.0, 20000.0, 400)
        return (lambda: stability_map(system, speeds)), (
            lambda r: f"stable {int(np.sum(r.stable))}/{len(r.stable)}"
        )
    if case == "hbm_afc":
        system = get_preset("jeffcott-flexible-damped-supports").system
        speeds = _speeds(500.0, 15000.0, 400)
        return (lambda: hbm_afc(system, speeds)), _branches_check
    if case == "simulate":
        system = get_preset("lund-rigid-rotor").system
        omega = float(rpm_to_rad_s(6000.0))
        return (lambda: simulate(system, omega, revolutions=40)), (
            lambda r: f"{r.regime}, rotor amplitude {r.rotor_amplitude:.6e}, {len(r.t)} samples"
        )
    if case == "paper_afc":
        system = get_preset("paper-interpreted").system
        speeds = _speeds(100.0, 20000.0, 2000)
        return (lambda: paper_afc(system, speeds)), _branches_check
    if case == "service_afc_vertical":
        return _service_afc("paper-interpreted"), _branches_check
    if case == "service_afc_horizontal":
        return _service_afc("jeffcott-flexible-damped-supports"), _branches_check
    raise SystemExit(f"unknown case {case!r}; known: {', '.join(CASES)}")


CASES = [
    "vertical_afc",
    "threshold_speed",
    "stability_map",
    "hbm_afc",
    "simulate",
    "paper_afc",
    "service_afc_vertical",
    "service_afc_horizontal",
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("case", nargs="?")
    parser.add_argument("--warmup", type=int, default=1, help="untimed calls first (default 1)")
    parser.add_argument("--repeat", type=int, default=5, help="timed calls (default 5)")
    parser.add_argument("--list", action="store_true", help="print the case names and exit")
    parser.add_argument("--profile", metavar="FILE", help="cProfile the timed calls into FILE")
    args = parser.parse_args()
    if args.list or not args.case:
        print("\n".join(CASES))
        return
    call, check = build(args.case)
    result = None
    for _ in range(args.warmup):
        result = call()
    profiler = None
    if args.profile:
        import cProfile

        profiler = cProfile.Profile()
    times = []
    for _ in range(max(1, args.repeat)):
        if profiler:
            profiler.enable()
        t0 = time.perf_counter()
        result = call()
        times.append(time.perf_counter() - t0)
        if profiler:
            profiler.disable()
    if profiler:
        profiler.dump_stats(args.profile)
    print(
        json.dumps(
            {
                "case": args.case,
                "best_s": min(times),
                "median_s": statistics.median(times),
                "times_s": times,
                "warmup": args.warmup,
                "check": check(result),
                "rjcalc": os.path.dirname(rjcalc.__file__),
                "python": sys.executable,
            }
        )
    )


if __name__ == "__main__":
    main()
