"""Dynamic programming (Viterbi) over chain-separable costs: the exact classical baseline
for separable problems such as the piecewise-linear brachistochrone."""

from __future__ import annotations

import time

import numpy as np

from .._interrupt import interruptible
from .._limits import check_memory
from ..problems.base import Problem
from ..result import RunClock, SearchResult, from_finalists

__all__ = ["dynamic_programming"]


@interruptible()
def dynamic_programming(problem: Problem) -> SearchResult:
    """Exact minimum of a chain-separable cost by dynamic programming (Viterbi).

    Needs ``problem.separable_terms()`` with terms on single variables or on
    neighbouring pairs ``(k, k+1)``. Cost: ``sum_k L_k L_{k+1}`` table lookups.
    """
    clock = RunClock()
    lv = [int(v) for v in problem.space.levels]
    # the pair tables (built by separable_terms), their sums and the stage matrices: ~24 bytes an entry
    check_memory(f"dp over levels={max(lv):,}", 24 * sum(a * b for a, b in zip(lv, lv[1:], strict=False)) + 8 * sum(lv),
                 hint="use fewer levels")
    with clock.phase("tabulation"):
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
    t0 = time.perf_counter()  # the search: the Viterbi sweep over the tables
    V = unary[0].copy()
    back = []
    nfev = sum(t.table.size for t in terms)
    for k in range(D - 1):
        pk = pair[k]
        M = V[:, None] + (pk if pk is not None else 0.0)
        arg = np.argmin(M, axis=0)
        back.append(arg)
        V = M[arg, np.arange(M.shape[1])] + unary[k + 1]
    digits = np.empty(D, dtype=np.int64)
    digits[-1] = int(np.argmin(V))
    for k in range(D - 2, -1, -1):
        digits[k] = back[k][digits[k + 1]]
    clock.add("search", time.perf_counter() - t0)
    fun = float(V[digits[-1]] + const)
    return from_finalists(
        problem, "dp", [fun], digits=digits[None, :], nfev=int(nfev), clock=clock,
        cost_evals={"tabulation": int(nfev)},
        history=({"stage": "dp", "table_entries": int(nfev)},),
    )
