"""Classical search: Methods I-III of the paper (Section 4), and dynamic programming.

* :func:`exhaustive` (Method I): every state, chunked and memory-bounded, on all cores.
* :func:`random_search` (Method II, Algorithm 1): ``n`` distinct states drawn uniformly.
* :func:`hybrid` (Method III): random search, then exhaustive search of a finer grid
  around the best state found.
* :func:`dynamic_programming`: the exact minimum of a chain-separable cost
  (``cost = sum_k t_k(v_k, v_{k+1})``) in ``O(D L^2)``, the classical baseline for
  separable problems such as the piecewise-linear brachistochrone.

Every search ranks states by the problem's batch cost, then re-evaluates a few
finalists with :meth:`Problem.accurate_cost` and reports the best of those; the
batch cost's error (about 1e-12 relative for the brachistochrone) is far below the
gaps between neighbouring grid states, and the re-evaluation also removes any
state that the batch cost's node-wise feasibility check let through.
"""

from __future__ import annotations

import math
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from ._util import as_generator, check_positive_int, seed_of
from .problems.base import Problem
from .results import SearchResult

__all__ = ["exhaustive", "random_search", "hybrid", "dynamic_programming", "ExhaustiveTooLarge"]


class ExhaustiveTooLarge(ValueError):
    """An exhaustive search was refused because it could not finish in the allowed time."""


# --------------------------------------------------------------------- helpers
def _finalize(
    problem: Problem,
    method: str,
    cand_index: np.ndarray,
    cand_cost: np.ndarray,
    *,
    nfev: int,
    seed: int | None,
    wall: float,
    history: list[dict],
    info: dict,
    finalists: int,
) -> SearchResult:
    """Re-evaluate the best ``finalists`` candidates accurately; build the result."""
    order = np.argsort(cand_cost, kind="stable")[:finalists]
    idx = cand_index[order]
    values = problem.space.to_values(idx)
    accurate = np.array([problem.accurate_cost(v) if np.isfinite(c) else math.inf for v, c in zip(values, cand_cost[order], strict=True)])
    rank = np.argsort(accurate, kind="stable")
    best = rank[0]
    fun = float(accurate[best])
    info = dict(info)
    info.setdefault("N", problem.space.size)
    info["finalists_reevaluated"] = int(len(order))
    msg = "" if np.isfinite(fun) else "no feasible state found"
    return SearchResult(
        problem=problem.name,
        method=method,
        x=tuple(values[best]),
        index=int(idx[best]),
        fun=fun,
        objective=float(problem.objective(fun)),
        objective_name=problem.objective_name,
        nfev=int(nfev),
        seed=seed,
        wall_time_s=wall,
        success=bool(np.isfinite(fun)),
        message=msg,
        history=tuple(history)
        + (
            {
                "stage": "finalists",
                "top": [
                    {"index": int(idx[r]), "x": values[r].tolist(), "fun": float(accurate[r]), "batch_fun": float(cand_cost[order][r])}
                    for r in rank
                ],
            },
        ),
        info=info,
    )


def _progress_wanted(progress: bool | None, est_seconds: float) -> bool:
    if progress is not None:
        return bool(progress)
    return est_seconds > 3.0 and sys.stderr.isatty()


def _estimate_seconds(problem: Problem, n: int) -> float:
    return n / float(problem.exhaustive_rate)


# ------------------------------------------------------------------ Method I
def exhaustive(
    problem: Problem,
    *,
    top_k: int = 1,
    chunk_size: int = 1 << 22,
    progress: bool | None = None,
    max_seconds: float = 1800.0,
    finalists: int = 16,
) -> SearchResult:
    """Method I: evaluate every state; return the global minimum of the grid.

    Memory is bounded by ``chunk_size`` (states are walked in consecutive index ranges
    and only the ``max(top_k, finalists)`` best are kept). Problems with a compiled
    ``cost_range`` use all cores inside it; others are spread over a thread pool.

    Raises :class:`ExhaustiveTooLarge` (a ``ValueError``) up front when the estimated
    time exceeds ``max_seconds``, giving N and the estimate.
    """
    if not isinstance(problem, Problem):
        raise TypeError(f"problem: expected a qtraj Problem, got {type(problem).__name__}")
    top_k = check_positive_int("top_k", top_k)
    solver = getattr(problem, "exhaustive_solver", None)
    if callable(solver):  # a problem-specific exact method (e.g. the moon landing's proven pruning)
        return solver(top_k=top_k, progress=progress, max_seconds=max_seconds, finalists=finalists)
    chunk_size = check_positive_int("chunk_size", chunk_size)
    space = problem.space
    N = space.size
    est = _estimate_seconds(problem, N)
    if est > max_seconds:
        raise ExhaustiveTooLarge(
            f"exhaustive: N = {N:,} states ({' x '.join(map(str, space.levels))}) would take about "
            f"{est:.3g} s at ~{problem.exhaustive_rate:.3g} states/s (max_seconds={max_seconds:g}); "
            "use method 'hybrid' or 'random', a coarser grid (levels=...), or raise max_seconds"
        )
    K = max(top_k, finalists)
    problem.range_topk(0, min(N, 2), K)  # compile / warm up outside the timed search
    best_c = np.empty(0)
    best_i = np.empty(0, dtype=np.int64)

    def merge(found: tuple[np.ndarray, np.ndarray]) -> None:
        nonlocal best_c, best_i
        c = np.concatenate([best_c, found[1]])
        i = np.concatenate([best_i, found[0]])
        if c.size > K:
            keep = np.argpartition(c, K - 1)[:K]
            c, i = c[keep], i[keep]
        best_c, best_i = c, i

    chunks = list(space.chunks(chunk_size))
    bar = None
    if _progress_wanted(progress, est):
        from tqdm.auto import tqdm

        bar = tqdm(total=N, unit="states", unit_scale=True, desc=f"exhaustive {problem.name}", file=sys.stderr)
    t0 = time.perf_counter()
    workers = 1 if problem.parallel_inside else (os.cpu_count() or 1)
    if workers == 1:
        for a, b in chunks:
            merge(problem.range_topk(a, b, K))
            if bar is not None:
                bar.update(b - a)
    else:
        with ThreadPoolExecutor(workers) as ex:
            window = 2 * workers
            for w0 in range(0, len(chunks), window):
                part = chunks[w0 : w0 + window]
                for (a, b), found in zip(part, ex.map(lambda ab: problem.range_topk(*ab, K), part), strict=True):
                    merge(found)
                    if bar is not None:
                        bar.update(b - a)
    wall = time.perf_counter() - t0
    if bar is not None:
        bar.close()
    srt = np.sort(best_c)
    margin = 2.0 * problem.batch_rtol * abs(srt[0]) if np.isfinite(srt[0]) else 0.0
    covered = best_c.size >= N or not np.isfinite(srt[0]) or srt[-1] > srt[0] + margin
    res = _finalize(
        problem, "exhaustive", best_i, best_c, nfev=N, seed=None, wall=wall,
        history=[{"stage": "exhaustive", "N": N}],
        info={"states_per_s": N / wall if wall > 0 else math.inf, "finalists_cover_margin": bool(covered)},
        finalists=K,
    )
    if not covered:
        res = res.replace(message=(
            f"more than {K} states lie within the batch cost's error margin ({margin:.2e}) of the best; "
            "raise finalists= to re-evaluate them all"))
    return res


# ----------------------------------------------------------------- Method II
def random_search(problem: Problem, n_samples: int | None = None, rng: Any = None, *, finalists: int = 8) -> SearchResult:
    """Method II (the paper's Algorithm 1): ``n_samples`` distinct states drawn uniformly.

    The running minimum is kept as in Algorithm 1 (the draw order is recorded in
    ``history``); costs are evaluated in batches.
    """
    if n_samples is None:
        n_samples = min(int(problem.defaults.get("random", {}).get("samples", 5000)), problem.space.size)
    n = check_positive_int("n_samples", n_samples)
    if n > problem.space.size:
        raise ValueError(f"n_samples: {n} exceeds the number of states N = {problem.space.size:,}")
    seed = seed_of(rng)
    gen = as_generator(rng)
    t0 = time.perf_counter()
    idx = problem.space.sample(n, gen)
    costs = problem.cost(idx)
    wall = time.perf_counter() - t0
    running = np.minimum.accumulate(costs)
    improved = np.flatnonzero(np.r_[True, running[1:] < running[:-1]])
    trace = [{"draw": int(i) + 1, "fun": float(running[i])} for i in improved]
    return _finalize(
        problem, "random", np.asarray(idx), costs, nfev=n, seed=seed, wall=wall,
        history=[{"stage": "random", "samples": n, "improvements": trace}], info={}, finalists=finalists,
    )


# ---------------------------------------------------------------- Method III
def _default_refinement(problem: Problem, budget: int = 10**6) -> tuple[np.ndarray, np.ndarray]:
    """``m`` levels per variable with ``m**D <= budget`` (2..20): a window of two grid
    spacings either side (one when ``m < 5``) cut into ``m`` equal steps."""
    D = problem.space.ndim
    m = int(max(2, min(20, math.floor(budget ** (1.0 / D) + 1e-9))))
    spacing = []
    for v in problem.space.values:
        s = np.sort(v)
        spacing.append(float(np.median(np.diff(s))) if s.size > 1 else 1.0)
    radius = np.array(spacing) * (2.0 if m >= 5 else 1.0)
    return radius, 2.0 * radius / m


def hybrid(
    problem: Problem,
    n_samples: int | None = None,
    radius: Any = None,
    step: Any = None,
    rng: Any = None,
    *,
    progress: bool | None = None,
    max_seconds: float = 1800.0,
    refine_budget: int = 10**6,
) -> SearchResult:
    """Method III: random search, then exhaustive search of a refined grid around its best.

    The refined grid is :meth:`SearchSpace.refine` with ``radius`` and ``step`` (per
    variable). Defaults: the preset's (on ``paper-A`` the paper's Example F procedure:
    5000 samples, ``radius = 0.1``, ``step = (0.05, 0.05, 0.01, 0.01)``), otherwise
    at most ``refine_budget`` refined states: ``m = min(20, floor(budget**(1/D)))`` levels
    per variable over a window of two grid spacings either side (one spacing when ``m < 5``);
    for four variables that is 20 levels, a fifth of a spacing apart.
    """
    d = problem.defaults.get("hybrid", {})
    if n_samples is None:
        n_samples = min(int(d.get("samples", 5000)), problem.space.size)
    dr, ds = _default_refinement(problem, check_positive_int("refine_budget", refine_budget))
    radius = np.broadcast_to(np.asarray(d.get("radius", dr) if radius is None else radius, dtype=float), (problem.space.ndim,))
    step = np.broadcast_to(np.asarray(d.get("step", ds) if step is None else step, dtype=float), (problem.space.ndim,))
    seed = seed_of(rng)
    gen = as_generator(rng)
    first = random_search(problem, n_samples, gen)
    fine_space = problem.space.refine(first.x, radius, step)
    fine = problem.with_space(fine_space, name=f"{problem.name}/refined")
    second = exhaustive(fine, progress=progress, max_seconds=max_seconds)
    best = second if second.fun <= first.fun else None
    history = [
        {"stage": "random", "samples": first.nfev, "x": list(first.x), "fun": first.fun, "wall_time_s": first.wall_time_s},
        {"stage": "refined-exhaustive", "levels": list(fine_space.levels), "N": fine_space.size,
         "radius": radius.tolist(), "step": step.tolist(), "x": list(second.x), "fun": second.fun,
         "wall_time_s": second.wall_time_s},
    ]
    chosen = best or first
    return SearchResult(
        problem=problem.name,
        method="hybrid",
        x=chosen.x,
        index=chosen.index,
        fun=chosen.fun,
        objective=chosen.objective,
        objective_name=problem.objective_name,
        nfev=first.nfev + second.nfev,
        seed=seed,
        wall_time_s=first.wall_time_s + second.wall_time_s,
        success=chosen.success,
        message="" if best is not None else "the refined grid did not improve on the random stage; index refers to the coarse grid",
        history=tuple(history),
        info={"N": problem.space.size, "refined_N": fine_space.size, "refined_levels": list(fine_space.levels),
              "index_space": "refined" if best is not None else "coarse"},
    )


# ------------------------------------------------------------ separable: DP
def dynamic_programming(problem: Problem) -> SearchResult:
    """Exact minimum of a chain-separable cost by dynamic programming (Viterbi).

    Needs ``problem.separable_terms()`` with terms on single variables or on
    neighbouring pairs ``(k, k+1)``. Cost: ``sum_k L_k L_{k+1}`` table lookups.
    """
    sep = problem.separable_terms()
    if sep is None:
        raise ValueError(f"dp: problem {problem.name!r} has no separable structure")
    const, terms = sep
    space = problem.space
    D = space.ndim
    unary = [np.zeros(L) for L in space.levels]
    pair: list[np.ndarray | None] = [None] * max(D - 1, 0)
    for t in terms:
        if len(t.variables) == 1:
            unary[t.variables[0]] = unary[t.variables[0]] + t.table
        else:
            i, j = t.variables
            if j != i + 1:
                raise ValueError(f"dp: term on variables {t.variables} is not a chain (k, k+1) term")
            pair[i] = t.table if pair[i] is None else pair[i] + t.table
    t0 = time.perf_counter()
    V = unary[0].copy()
    back = []
    nfev = sum(t.table.size for t in terms)
    for k in range(D - 1):
        M = V[:, None] + (pair[k] if pair[k] is not None else 0.0)
        arg = np.argmin(M, axis=0)
        back.append(arg)
        V = M[arg, np.arange(M.shape[1])] + unary[k + 1]
    digits = np.empty(D, dtype=np.int64)
    digits[-1] = int(np.argmin(V))
    for k in range(D - 2, -1, -1):
        digits[k] = back[k][digits[k + 1]]
    wall = time.perf_counter() - t0
    fun = float(V[digits[-1]] + const)
    x = space.values_of_digits(digits)
    idx = space.index(digits)
    return SearchResult(
        problem=problem.name, method="dp", x=tuple(x), index=int(idx), fun=fun,
        objective=float(problem.objective(fun)), objective_name=problem.objective_name,
        nfev=int(nfev), wall_time_s=wall, success=bool(np.isfinite(fun)),
        message="" if np.isfinite(fun) else "no feasible state",
        history=({"stage": "dp", "table_entries": int(nfev)},), info={"N": space.size},
    )
