"""The classical side of a resource estimate: qtraj's exhaustive search timed, and the grid's best two states.

:func:`measure_classical` runs (or extrapolates) Method I on the instance the quantum run is
priced on; :func:`best_two` finds the grid's best state and its best state of a different
cost, from which the arithmetic oracle's fixed-point width follows
(:func:`qtraj.quantum.counts.arithmetic_precision`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..problems.base import Problem

__all__ = ["measure_classical", "best_two", "distinct_two", "finalists"]

# ====================================================================== the classical side
def distinct_two(cands: Sequence[tuple[float, Sequence[int]]]) -> list[list[int]] | None:
    """The first two candidates (sorted by batch cost) whose costs differ (relative > 1e-12)."""
    ordered = sorted(((c, tuple(int(x) for x in d)) for c, d in cands if math.isfinite(c)), key=lambda t: t[0])
    if not ordered:
        return None
    c0, d0 = ordered[0]
    for c, d in ordered[1:]:
        if c - c0 > 1e-12 * max(1.0, abs(c0)):
            return [list(d0), list(d)]
    return None


def finalists(problem: Problem, res: Any) -> list[tuple[float, list[int]]]:
    """The finalists a search kept (its ``finalists`` stage): ``(batch cost, digits)`` pairs."""
    top: list[dict[str, Any]] = next((h["top"] for h in reversed(res.history) if h.get("stage") == "finalists"), [])
    out = []
    for t in top:
        out.append((float(t["batch_fun"]), [int(x) for x in problem.space.digits(int(t["index"]))]))
    return out


def _window_two(problem: Problem, digits: Sequence[int], radius: int = 2) -> list[list[int]] | None:
    """The best two distinct costs among the states within ``radius`` grid steps of ``digits``."""
    from ..space import SearchSpace

    lows, vals = [], []
    for k, (v, dk) in enumerate(zip(problem.space.values, digits, strict=True)):
        lo, hi = max(0, int(dk) - radius), min(v.size - 1, int(dk) + radius)
        lows.append(lo)
        vals.append(v[lo:hi + 1])
        del k
    win = problem.with_space(SearchSpace(vals, names=problem.space.names), name=f"{problem.name}/window")
    costs = win.cost_range(0, win.space.size)
    order = np.argsort(costs)[:32]
    cands = [(float(costs[i]), [int(x) + lo for x, lo in zip(win.space.digits(int(i)), lows, strict=True)]) for i in order]
    return distinct_two(cands)


def measure_classical(problem: Problem, *, max_seconds: float = 60.0, sample_states: int = 1 << 22) -> dict[str, Any]:
    """qtraj's classical exhaustive search (Method I) on ``problem``: measured, or extrapolated.

    When qtraj's own estimate (``N / problem.exhaustive_rate``) is within ``max_seconds`` the
    search is run and timed (``measured: True``; the result's finalists are kept). Otherwise
    the states per second of the same kernel (``range_topk``) are measured on the first
    ``sample_states`` states (at most about 2 s of them by qtraj's estimate) and ``N``
    divided by that rate (``measured: False``).
    """
    from ..classical import exhaustive

    N = problem.space.size
    if N / float(problem.exhaustive_rate) <= max_seconds:
        res = exhaustive(problem, progress=False, max_seconds=max(max_seconds * 10, 60.0))
        # the whole run but the kernels' one-time compile (cached for later runs), as the extrapolation below
        t = float(res.wall_time_s) - float(res.info.get("phases_s", {}).get("compile", 0.0))
        return {"time_s": t, "measured": True, "method": "exhaustive (Method I), measured",
                "states_per_s": N / t if t > 0 else math.inf, "N": N, "result": res}
    n = min(N, int(sample_states), max(1 << 16, int(2.0 * float(problem.exhaustive_rate))))  # about 2 s
    problem.range_topk(0, min(N, 2), 2)  # compile outside the timing
    t0 = time.perf_counter()
    problem.range_topk(0, n, 16)
    dt = time.perf_counter() - t0
    rate = n / dt if dt > 0 else math.inf
    return {"time_s": N / rate, "measured": False,
            "method": f"extrapolated: N / the measured rate of Method I's kernel on {n:,} states", "states_per_s": rate,
            "N": N, "result": None}


def best_two(problem: Problem, *, reference: Sequence[float] | None = None,
              classical: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The grid's best state and its best state of a different cost (digits), and how they were found.

    From the finalists of an exhaustive search where one ran or takes at most a minute by qtraj's
    estimate (exact); else from the ``+-2``-step
    window around ``reference`` (the best state's values) or around the best state of the
    problem's own exact search or branch and bound (or, failing those, a hybrid search): the
    second state is then the window's (its gap is an upper bound on the grid's, so the width
    derived from it is a lower bound).
    """
    res = None if classical is None else classical.get("result")
    if res is None and reference is None and problem.space.size / float(problem.exhaustive_rate) <= 60.0:
        from ..classical import exhaustive

        res = exhaustive(problem, progress=False)
    if res is not None:
        two = distinct_two(finalists(problem, res))
        if two is not None:
            return {"digits": two, "how": "the two best distinct costs of the exhaustive search (exact)", "exact": True}
    if reference is not None:
        center = [int(x) for x in problem.space.digits_of_values(np.asarray(reference, dtype=float))]
        how = "the reference state and the best other cost within 2 grid steps (a lower bound on the width)"
    else:
        from ..classical import hybrid

        if problem.supports("exact"):
            method, r = "exact", problem.exact_search(progress=False)
        elif problem.supports("branch-and-bound") and problem.space.size <= 10**11:
            method, r = "branch-and-bound", problem.branch_and_bound(progress=False)
        else:
            method, r = "hybrid", hybrid(problem, rng=0)
        # the nearest grid state (a hybrid search's refined grid lies between the grid's values)
        center = [int(np.argmin(np.abs(v - x))) for v, x in zip(problem.space.values, r.x, strict=True)]
        how = f"the {method} optimum and the best other cost within 2 grid steps (a lower bound on the width)"
    two = _window_two(problem, center)
    if two is None:
        raise ValueError(f"{problem.name}: no two distinct feasible costs near the best state")
    return {"digits": two, "how": how, "exact": False}
