"""Before/after timing of a code change: the same searches on two source trees, interleaved.

    python benchmarks/bench_redesign.py --before /path/to/old/src [--repeats 3] [--only SUBSTRINGS] [--quick]

Runs each search in a fresh interpreter per tree and repeat (``PYTHONPATH`` set to the tree's
``src``), alternating the trees so that a noisy shared machine affects both alike, and prints
each search's median wall time on both trees and their ratio (after / before; 1.00 = no
change). Make the old tree with ``git worktree add /tmp/qtraj-old <commit>``. The searches
use only API calls that both trees share: ``qtraj.exhaustive``, ``qtraj.solve``,
``qtraj.durr_hoyer``, ``qtraj.dh_statistics``, and the moon landing's ``exact_search``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

WORKER = r"""
import json, os, sys, time
import qtraj
out = {}
ONLY = [w for w in os.environ.get("QTRAJ_BENCH_ONLY", "").split(",") if w]
def timed(name, f):
    if ONLY and not any(w in name for w in ONLY):
        return
    f()  # compile / warm caches
    t0 = time.perf_counter(); r = f(); out[name] = [time.perf_counter() - t0, repr(getattr(r, "x", None))]
A = qtraj.get_problem("paper-A")
timed("paper-A exhaustive (2.8e6 states)", lambda: qtraj.exhaustive(A))
timed("paper-D exhaustive (8.6e7 states)", lambda: qtraj.exhaustive(qtraj.get_problem("paper-D")))
timed("paper-G exhaustive (1.0e6 states)", lambda: qtraj.exhaustive(qtraj.get_problem("paper-G")))
timed("paper-H branch and bound", lambda: qtraj.solve(qtraj.get_problem("paper-H"), "branch-and-bound", progress=False))
timed("paper-moon exact (1491^3)", lambda: qtraj.get_problem("paper-moon").exact_search())
timed("paper-A hybrid (Method III)", lambda: qtraj.solve(A, "hybrid", rng=1))
timed("paper-A durr-hoyer ideal (Method IV)", lambda: qtraj.durr_hoyer(A, backend="ideal", rng=1))
small = qtraj.get_problem("paper-A", levels=[4, 8], nodes=2)
timed("32-state durr-hoyer on Aer, 3 seeds",
      lambda: [qtraj.durr_hoyer(small, backend="aer", rng=s, strategy="table") for s in range(3)][-1])
print(json.dumps(out))
"""


def run(src: Path, only: str = "") -> dict[str, list]:
    env = dict(os.environ, PYTHONPATH=str(src), QTRAJ_BENCH_ONLY=only)
    p = subprocess.run([sys.executable, "-c", WORKER], env=env, capture_output=True, text=True, check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, type=Path, help="the old tree's src folder")
    ap.add_argument("--after", type=Path, default=HERE.parent / "src", help="the new tree's src folder (default: this one)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--only", default="", help="comma-separated substrings of the searches to run (default: all); "
                    "'paper-A exhaustive,paper-G exhaustive' is the small-search check of issue 20")
    ap.add_argument("--quick", action="store_true", help="paper-A and paper-G exhaustive only, 3 repeats")
    args = ap.parse_args()
    if args.quick:
        args.only = args.only or "paper-A exhaustive,paper-G exhaustive"
    times: dict[str, dict[str, list[float]]] = {"before": {}, "after": {}}
    states: dict[str, dict[str, str]] = {"before": {}, "after": {}}
    for rep in range(args.repeats):
        for label, src in (("before", args.before), ("after", args.after)):
            for name, (t, x) in run(src, args.only).items():
                times[label].setdefault(name, []).append(t)
                states[label][name] = x
            print(f"repeat {rep + 1}/{args.repeats}: {label} done", file=sys.stderr, flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs; medians of {args.repeats} interleaved runs")
    print(f"{'search':<42} {'before [s]':>11} {'after [s]':>11} {'after/before':>13}  same state")
    for name in times["before"]:
        b = statistics.median(times["before"][name])
        a = statistics.median(times["after"][name])
        same = states["before"][name] == states["after"][name]
        print(f"{name:<42} {b:>11.4f} {a:>11.4f} {a / b:>13.2f}  {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
