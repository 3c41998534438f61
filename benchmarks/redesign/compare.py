"""Old tree against new tree, every analysis of case.py, measured in the same run.

    python benchmarks/redesign/compare.py OLD_TREE NEW_TREE [--rounds 3] [--repeat 5]
        [--cases a,b] [--output FILE]

Each tree needs its own venv with rjcalc installed editable (``python3 -m venv .venv &&
.venv/bin/pip install -e ".[dev]"`` in the tree); ``TREE/.venv/bin/python`` runs ``case.py`` (this
directory's, the same script for both trees), so each tree is measured with its own code and
its own installed packages. ``OPENBLAS_NUM_THREADS=1`` is set for every child and
``PYTHONDONTWRITEBYTECODE`` is removed (with it set, every command compiles rjcalc's sources
again, and the larger new tree pays more for that than for its analyses).

Two figures per analysis, both old and new interleaved case by case and round by round (the
order old/new alternates between rounds, so drift of the machine's speed hits both):

* **in process**: ``case.py CASE --warmup 1 --repeat N``: the analysis alone, one warm-up call,
  the best of N ``time.perf_counter`` timings; the figure is the best over the rounds.
* **whole command**: ``case.py CASE --warmup 0 --repeat 1``, spawn to exit
  (``time.perf_counter`` around ``subprocess.run``): interpreter start, imports, inputs and one
  cold call; the figure is the median over the rounds, the ratio the median of the per-round
  ratios (old/new; > 1: the new tree is faster).

The table is Markdown; the load average (``os.getloadavg``) is printed at the start, after every
case and at the end, with the commit of each tree.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

HERE = Path(__file__).resolve().parent
CASE = HERE / "case.py"
CASES = [
    ("vertical_afc", "exact vertical AFC, paper-interpreted, 2000 speeds"),
    ("threshold_speed", "threshold_speed, lund-rigid-rotor"),
    ("stability_map", "stability_map, lund-rigid-rotor, 400 speeds"),
    ("hbm_afc", "hbm_afc, jeffcott-flexible-damped-supports, 400 speeds"),
    ("simulate", "simulate, lund-rigid-rotor, 6000 rpm, 40 rev"),
    ("paper_afc", "paper_afc, paper-interpreted, 2000 speeds"),
    ("service_afc_vertical", "service run_afc, paper-interpreted preset (auto: exact)"),
    (
        "service_afc_horizontal",
        "service run_afc, jeffcott-flexible-damped-supports preset (auto: hbm)",
    ),
]


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def commit(tree: Path) -> str:
    out = subprocess.run(
        ["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    )
    return out.stdout.strip() or "?"


def run_case(tree: Path, case: str, warmup: int, repeat: int) -> tuple[float, dict]:
    python = tree / ".venv" / "bin" / "python"
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # whole commands as installed: from cached bytecode
    cmd = [str(python), str(CASE), case, "--warmup", str(warmup), "--repeat", str(repeat)]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tree)
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{out.stderr}")
    record = json.loads(out.stdout.strip().splitlines()[-1])
    if not Path(record["rjcalc"]).resolve().is_relative_to(tree.resolve()):
        raise SystemExit(f"{python} imported rjcalc from {record['rjcalc']}, not from {tree}")
    return wall, record


def fmt(seconds: float) -> str:
    return f"{seconds * 1e3:.1f} ms" if seconds < 1 else f"{seconds:.3f} s"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old", type=Path, help="tree before the redesign (with .venv)")
    parser.add_argument("new", type=Path, help="tree after the redesign (with .venv)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--repeat", type=int, default=5, help="timed calls per in-process run")
    parser.add_argument(
        "--cases", help="comma-separated subset of: " + ", ".join(c for c, _ in CASES)
    )
    parser.add_argument("--output", type=Path, help="also write the table here")
    args = parser.parse_args()
    chosen = [c for c in CASES if not args.cases or c[0] in args.cases.split(",")]
    args.old, args.new = args.old.resolve(), args.new.resolve()
    trees = {"old": args.old, "new": args.new}
    lines = [
        f"Started {datetime.now(UTC):%Y-%m-%d %H:%M} UTC, {os.cpu_count()} cores, load average "
        f"{load()}, OPENBLAS_NUM_THREADS=1; old {commit(args.old)}, new {commit(args.new)}; "
        f"{args.rounds} rounds, in process best of {args.repeat} after 1 warm-up",
        "",
        "| analysis | in process old | in process new | ratio old/new | whole command old "
        "| whole command new | ratio old/new | check (old / new) | load average after |",
        "|---|---:|---:|---:|---:|---:|---:|---|---|",
    ]
    print(lines[0], file=sys.stderr)
    for case, label in chosen:
        best = {"old": float("inf"), "new": float("inf")}
        whole = {"old": [], "new": []}
        checks = {}
        for r in range(args.rounds):
            order = ("old", "new") if r % 2 == 0 else ("new", "old")
            for side in order:
                _, rec = run_case(trees[side], case, 1, args.repeat)
                best[side] = min(best[side], rec["best_s"])
                checks[side] = rec["check"]
            for side in order:
                wall, _ = run_case(trees[side], case, 0, 1)
                whole[side].append(wall)
        ratios = [o / n for o, n in zip(whole["old"], whole["new"], strict=True)]
        same = (
            checks["old"]
            if checks["old"] == checks["new"]
            else f"{checks['old']} / {checks['new']}"
        )
        row = (
            f"| {label} | {fmt(best['old'])} | {fmt(best['new'])} "
            f"| {best['old'] / best['new']:.2f} "
            f"| {fmt(statistics.median(whole['old']))} | {fmt(statistics.median(whole['new']))} "
            f"| {statistics.median(ratios):.2f} | {same} | {load()} |"
        )
        lines.append(row)
        print(row, file=sys.stderr)
    lines += ["", f"Ended {datetime.now(UTC):%H:%M} UTC, load average {load()}"]
    text = "\n".join(lines)
    print(text)
    if args.output:
        args.output.write_text(text + "\n")


if __name__ == "__main__":
    main()
