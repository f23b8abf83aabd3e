"""Method II (the paper's Algorithm 1): random search over distinct states."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._interrupt import interruptible
from .._limits import check_memory, fmt_count
from .._validation import accepts_seed, check_positive_int, seeded
from ..problems.base import Problem
from ..result import RunClock, SearchResult, from_finalists

__all__ = ["random_search"]


@accepts_seed
@interruptible()
def random_search(problem: Problem, n_samples: int | None = None, rng: Any = None, *, finalists: int = 8) -> SearchResult:
    """Method II (the paper's Algorithm 1): ``n_samples`` distinct states drawn uniformly.

    The running minimum is kept as in Algorithm 1 (the draw order is recorded in
    ``history``); costs are evaluated in batches. Without a feasible sample the result has
    ``success=False`` and the message "no feasible state found among the n sampled states
    (of N = ...)" ("no feasible state exists on this grid" when all N states were drawn).
    """
    clock = RunClock()
    n = check_positive_int("n_samples", problem.search_defaults.n_samples(n_samples, problem.space.size))
    if n > problem.space.size:
        raise ValueError(f"n_samples: {n:,} exceeds the number of states N = {fmt_count(problem.space.size)}")
    # the drawn indices, their digits and values, the costs and the running minimum
    check_memory(f"n_samples={n:,}", 8 * n * (2 * problem.space.ndim + 8), hint="draw fewer samples")
    seed, gen = seeded(rng)
    with clock.phase("search"):
        idx = problem.space.sample(n, gen)
        costs = problem.cost(idx)
    running = np.minimum.accumulate(costs)
    improved = np.flatnonzero(np.r_[True, running[1:] < running[:-1]])
    trace = [{"draw": int(i) + 1, "fun": float(running[i])} for i in improved]
    return from_finalists(
        problem, "random", costs, index=np.asarray(idx), finalists=check_positive_int("finalists", finalists),
        nfev=n, seed=seed, clock=clock, history=[{"stage": "random", "samples": n, "improvements": trace}],
        searched=n,
    )
