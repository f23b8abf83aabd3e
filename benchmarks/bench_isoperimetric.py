"""Isoperimetric problem (paper Examples G, H, I): timings of qtraj's searches.

    python benchmarks/bench_isoperimetric.py [--skip-h] [--i-bb] [--seeds 3]

Prints, per line, what ran and how long it took (wall seconds; the searches' own
``wall_time_s`` exclude compilation, which numba caches on disk after the first run):

* kernel rates: states/s of the top-k kernel (Method I's hot path) and of the exact
  ``cost_range`` kernel on a slice of paper-H, and of ``cost_values`` (batch of rows);
* paper-G: exhaustive (Method I, 101^3 states) and branch and bound;
* paper-H: branch and bound (seconds) and, unless --skip-h, exhaustive (101^5 =
  10,510,100,501 states; minutes, with a progress bar);
* paper-I: hybrid (Method III) over a few seeds and, with --i-bb, branch and bound
  (certified optimum of 101^7 states; tens of minutes);
* the scale-invariance counts: distinct curves (primitive digit vectors) per grid.

The machine's load average is printed too: the numbers are only comparable on an idle
machine.
"""

from __future__ import annotations

import argparse
import os
import time

import qtraj
import qtraj.problems.isoperimetric as iso
from qtraj.problems.registry import get_problem


def line(label: str, **kw) -> None:
    parts = [f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in kw.items()]
    print(f"{label:<28} " + "  ".join(parts), flush=True)


def kernel_rates() -> None:
    p = get_problem("paper-H")
    n = 1 << 22
    s = p.space.size // 2
    p.range_topk(s, s + 4096, 16)
    p.cost_range(s, s + 4096)
    best = min(_timed(lambda: p.range_topk(s, s + n, 16)) for _ in range(3))
    line("kernel top-k paper-H", states_per_s=n / best)
    best = min(_timed(lambda: p.cost_range(s, s + n)) for _ in range(3))
    line("kernel exact paper-H", states_per_s=n / best)
    V = p.space.values_of_digits(p.space.digits_range(s, s + (1 << 18)))
    p.cost_values(V[:10])
    best = min(_timed(lambda: p.cost_values(V)) for _ in range(3))
    line("cost_values paper-H", rows_per_s=V.shape[0] / best)


def _timed(f) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def show(label: str, res, problem) -> None:
    d = problem.describe(res.x)
    line(label, wall_s=res.wall_time_s, area=res.objective, error_percent=d["error_percent"],
         x=tuple(round(v, 4) for v in res.x), nfev=res.nfev)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--skip-h", action="store_true", help="skip the paper-H exhaustive search (minutes)")
    ap.add_argument("--i-bb", action="store_true", help="also run the paper-I branch and bound (tens of minutes)")
    ap.add_argument("--seeds", type=int, default=3, help="hybrid seeds on paper-I")
    args = ap.parse_args()
    line("machine", cpus=os.cpu_count(), loadavg=os.getloadavg()[0])
    for L, n in [(101, 3), (101, 5), (101, 7)]:
        dc = iso.distinct_curves(L, n)
        line(f"distinct curves {L}^{n}", states=dc["states"], curves=dc["curves"], fraction=dc["fraction"],
             max_digit_face=dc["max_digit_face"])
    kernel_rates()

    g = get_problem("paper-G")
    qtraj.exhaustive(get_problem("paper-G", levels=5))  # compile
    t = _timed(lambda: qtraj.exhaustive(g))
    res = qtraj.exhaustive(g)
    show("paper-G exhaustive", res, g)
    line("paper-G exhaustive call", wall_s=t)
    res = iso.branch_and_bound(g)
    show("paper-G branch-and-bound", res, g)

    h = get_problem("paper-H")
    res = iso.branch_and_bound(h)
    show("paper-H branch-and-bound", res, h)
    line("  bb stats", boxes=res.info["boxes_bounded"], leaves=res.info["leaves_evaluated"],
         certified=res.info["certified"])
    if not args.skip_h:
        res = qtraj.exhaustive(h, progress=True)
        show("paper-H exhaustive", res, h)

    i7 = get_problem("paper-I")
    for seed in range(args.seeds):
        res = qtraj.hybrid(i7, rng=seed)
        show(f"paper-I hybrid seed={seed}", res, i7)
        line("  refined", N=res.info["refined_N"], levels=str(res.info["refined_levels"]))
    if args.i_bb:
        res = iso.branch_and_bound(i7)
        show("paper-I branch-and-bound", res, i7)
        line("  bb stats", boxes=res.info["boxes_bounded"], leaves=res.info["leaves_evaluated"],
             certified=res.info["certified"])
    line("machine (end)", loadavg=os.getloadavg()[0])


if __name__ == "__main__":
    main()
