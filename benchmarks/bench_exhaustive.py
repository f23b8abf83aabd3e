"""Method I throughput: qtraj's exhaustive search against scipy.optimize.brute.

    python benchmarks/bench_exhaustive.py [--repeats 5] [--skip-d]

Prints, for paper-A (41^4 = 2,825,761 paths): qtraj's search time (median of the
repeats) and paths/s; scipy.optimize.brute's paths/s on the same batch cost, one path per
call, over an 11^4 sub-grid of the same grid; their ratio. Then paper-D (85,562,001 paths):
search time and the peak RSS of a process that runs it.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import brute

import qtraj


def median_search_time(problem, repeats):
    qtraj.exhaustive(problem)  # compile and warm caches
    times = []
    res = None
    for _ in range(repeats):
        res = qtraj.exhaustive(problem)
        times.append(res.wall_time_s)
    return statistics.median(times), res


def brute_rate(problem, sub_levels=11, repeats=3):
    vals = problem.space.values
    # an evenly spread sub-grid of the same grid values, as brute's ranges (slices of step 4)
    step = (problem.space.levels[0] - 1) // (sub_levels - 1)
    ranges = tuple(slice(v[0], v[-1] + 1e-9, step * (v[1] - v[0])) for v in vals)

    def f(x):
        return float(problem.cost_values(np.asarray(x)[None, :])[0])

    n = sub_levels ** problem.space.ndim
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        brute(f, ranges, finish=None)
        times.append(time.perf_counter() - t0)
    return n / statistics.median(times), n


def peak_rss_of(preset: str) -> tuple[float, float]:
    code = (
        f"import resource, qtraj, json; r = qtraj.exhaustive(qtraj.get_problem({preset!r}));"
        "print(json.dumps([r.wall_time_s, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024]))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    wall, rss_mb = json.loads(out.strip().splitlines()[-1])
    return wall, rss_mb


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--skip-d", action="store_true", help="skip the 85.6M-path paper-D run")
    args = ap.parse_args(argv)

    a = qtraj.get_problem("paper-A")
    t_a, res_a = median_search_time(a, args.repeats)
    rate_q = a.space.size / t_a
    rate_b, n_b = brute_rate(a)
    print(f"paper-A  N={a.space.size:,}  qtraj exhaustive: median {t_a:.3f} s over {args.repeats} runs "
          f"-> {rate_q:,.0f} paths/s  (optimum {res_a.x}, T = {res_a.objective:.10f} s)")
    print(f"         scipy.optimize.brute, same cost, {n_b:,}-path sub-grid: {rate_b:,.0f} paths/s")
    print(f"         throughput ratio qtraj / brute = {rate_q / rate_b:,.0f}x   (target >= 200x; search time target <= 0.5 s)")
    if not args.skip_d:
        wall, rss = peak_rss_of("paper-D")
        print(f"paper-D  N=85,562,001  qtraj exhaustive: {wall:.2f} s search time, peak RSS {rss:.0f} MiB "
              "(targets <= 10 s, < 1024 MiB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
