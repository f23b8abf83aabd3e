"""Global, then local: polish a grid optimum with a bounded gradient method.

``polish_result(problem, result)`` takes the best grid state of any search (any method,
any problem family) and runs ``scipy.optimize.minimize`` (L-BFGS-B by default, or
SLSQP) on the *same parametrization*, from that state, inside the grid's per-variable
bounds (:attr:`qtraj.space.SearchSpace.bounds`). The cost minimized and reported is the
family's accurate cost (:meth:`qtraj.problems.Problem.accurate_cost`); a state where it
is not finite (infeasible: the moon landing's fuel, the isoperimetric's ``r >= 0``, a
custom problem's constraint) is never accepted.
When a line search stops early (a noisy quadrature, a feasibility wall) the local solve
restarts from where it got, alternating with the other bounded method (SLSQP after
L-BFGS-B); ``info["polish"]["method"]`` names the methods used.

The gradient is the family's own ``cost_gradient(values)`` when it has one (an optional
method, not a capability), else central finite differences (one-sided at a bound) of the
batch cost when the family's batch cost is exact (``batch_rtol == 0``), else of the
accurate cost.

The polished state lies off the grid by design. The returned result keeps the grid
state's ``index``; ``x``/``fun``/``objective`` are the polished values, and
``x_grid``/``fun_grid`` plus ``info["grid"]`` (``x``, ``fun``, ``objective``) and
``info["polish"]`` (the local solver's record) keep the grid optimum. Polishing never
makes the result worse: when the local solve does not improve on the grid state's
accurate cost, the grid state is kept (``x == x_grid``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import minimize

from .problems.base import Problem
from .result import SearchResult

__all__ = ["polish_result", "POLISH_METHODS", "finite_difference_gradient"]

#: the scipy.optimize.minimize methods polish accepts (both take bounds)
POLISH_METHODS = ("L-BFGS-B", "SLSQP")

_STEP = float(np.finfo(float).eps) ** (1.0 / 3.0)


def _batch_or_accurate(problem: Problem) -> Callable[[np.ndarray], np.ndarray]:
    """Cost of a stack of states ``(n, D) -> (n,)``: the batch cost when it is exact, else accurate_cost."""
    if problem.batch_rtol == 0.0:
        return lambda V: np.asarray(problem.cost_values(V), dtype=float)
    return lambda V: np.array([problem.accurate_cost(v) for v in V], dtype=float)


def finite_difference_gradient(costs: Callable[[np.ndarray], np.ndarray], v: np.ndarray,
                               lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Central differences of ``costs`` at ``v`` (one-sided where a bound is within a step)."""
    D = v.size
    h = _STEP * np.maximum(1.0, np.abs(v))
    up = np.minimum(v + h, hi)
    dn = np.maximum(v - h, lo)
    P = np.repeat(v[None, :], 2 * D, axis=0)
    idx = np.arange(D)
    P[idx, idx] = up
    P[D + idx, idx] = dn
    c = costs(P)
    width = up - dn
    g = np.where(width > 0, (c[:D] - c[D:]) / np.where(width > 0, width, 1.0), 0.0)
    g[~np.isfinite(g)] = 0.0
    return np.asarray(g, dtype=float)


def polish_result(problem: Problem, result: SearchResult, method: str = "L-BFGS-B",
                  maxiter: int = 5000, ftol: float = 1e-15, gtol: float = 1e-11, restarts: int = 20) -> SearchResult:
    """The grid optimum ``result`` polished by a bounded local method (see the module docstring)."""
    if method not in POLISH_METHODS:
        raise ValueError(f"polish method: choose from {', '.join(POLISH_METHODS)}, got {method!r}")
    t0 = time.perf_counter()
    x0 = np.asarray(result.x, dtype=float)
    bounds = problem.space.bounds
    lo = np.array([b[0] for b in bounds], dtype=float)
    hi = np.array([b[1] for b in bounds], dtype=float)
    x0 = np.clip(x0, lo, hi)
    f0 = float(problem.accurate_cost(x0))
    grid = {"x": [float(v) for v in result.x], "fun": float(result.fun),
            "objective": float(result.objective), "index": int(result.index)}
    record: dict[str, Any] = {"method": method, "gradient": "none", "nit": 0, "nfev": 0,
                              "success": False, "message": "", "wall_time_s": 0.0, "improved": False}
    if not math.isfinite(f0) or x0.size == 0:
        record["message"] = "grid state infeasible or no free variables: nothing to polish"
        return _finish(problem, result, x0, f0, grid, record, t0)

    penalty = abs(f0) * 10.0 + 1e3  # where the accurate cost is infinite (infeasible)
    nfev = [0]

    def fun(v: np.ndarray) -> float:
        nfev[0] += 1
        c = float(problem.accurate_cost(v))
        return c if math.isfinite(c) else penalty

    grad_fn: Callable[[np.ndarray], np.ndarray]
    fun_and_grad: Callable[[np.ndarray], tuple[float, np.ndarray]] | None = None
    analytic = getattr(problem, "cost_gradient", None)
    if callable(analytic):
        record["gradient"] = "analytic"

        def grad_fn(v: np.ndarray) -> np.ndarray:
            return np.asarray(analytic(v), dtype=float)
    else:
        batch = _batch_or_accurate(problem)
        record["gradient"] = "central differences of the " + ("batch" if problem.batch_rtol == 0.0 else "accurate") + " cost"

        def costs(V: np.ndarray) -> np.ndarray:
            nfev[0] += V.shape[0]
            c = batch(V)
            return np.where(np.isfinite(c), c, penalty)

        def grad_fn(v: np.ndarray) -> np.ndarray:
            return finite_difference_gradient(costs, np.asarray(v, dtype=float), lo, hi)

        if problem.batch_rtol == 0.0:
            # the batch cost is exact: the value and its differences in one batch call
            def fun_and_grad(v: np.ndarray) -> tuple[float, np.ndarray]:
                va = np.asarray(v, dtype=float)
                c0 = float(costs(va[None, :])[0])
                return c0, finite_difference_gradient(costs, va, lo, hi)

    opts = _options(method, ftol, gtol, maxiter, f0)
    blist = list(zip(lo, hi, strict=True))
    x1, f1, nit = x0, f0, 0
    # a line search that stops early (noisy quadrature, a feasibility wall) restarts from where it got,
    # alternating with the other bounded method; the best accurate cost is kept
    used = [method]
    current = method
    for _ in range(restarts + 1):
        o = opts if current == method else _options(current, ftol, gtol, maxiter, f1)
        if fun_and_grad is not None:
            res = minimize(fun_and_grad, x1, jac=True, method=current, bounds=blist, options=o)
        else:
            res = minimize(fun, x1, jac=grad_fn, method=current, bounds=blist, options=o)
        nit += int(getattr(res, "nit", 0))
        xt = np.clip(np.asarray(res.x, dtype=float), lo, hi)
        ft = float(problem.accurate_cost(xt))
        better = math.isfinite(ft) and ft < f1 - 1e-15 * max(1.0, abs(f1))
        if better:
            x1, f1 = xt, ft
        if res.success and (current == method or not better):
            break
        if not res.success or not better:
            current = POLISH_METHODS[1 - POLISH_METHODS.index(current)]
            if current not in used:
                used.append(current)
            elif not better:
                break
    record["method"] = "+".join(used)
    record.update(nit=nit, nfev=int(nfev[0]), success=bool(res.success), message=str(res.message))
    if math.isfinite(f1) and f1 < f0:
        record["improved"] = True
        return _finish(problem, result, x1, f1, grid, record, t0)
    return _finish(problem, result, x0, f0, grid, record, t0)


def _options(method: str, ftol: float, gtol: float, maxiter: int, f: float) -> dict[str, Any]:
    """scipy options: L-BFGS-B's ftol is relative, SLSQP's absolute (scaled by the cost)."""
    opts: dict[str, Any] = {"maxiter": int(maxiter)}
    if method == "L-BFGS-B":
        opts.update(ftol=ftol, gtol=gtol)
    else:
        opts.update(ftol=ftol * max(1.0, abs(f)))
    return opts


def _finish(problem: Problem, result: SearchResult, x: np.ndarray, f: float, grid: dict[str, Any],
            record: dict[str, Any], t0: float) -> SearchResult:
    record["wall_time_s"] = time.perf_counter() - t0
    fun_grid = float(result.fun)
    if record["improved"]:
        note = (f"polished ({record['method']}, {record['gradient']}): {problem.objective_name} "
                f"{float(problem.objective(f)):.12g} off the grid by design (grid optimum {float(result.objective):.12g}; "
                f"index is the grid state's)")
    else:
        note = f"polish ({record['method']}) found no better state than the grid optimum: {record['message']}"
    message = f"{result.message}; {note}" if result.message else note
    info = dict(result.info)
    info["grid"] = grid
    info["polish"] = record
    # the account: polish is a phase of the run, its evaluations are cost evaluations
    info["phases_s"] = {**info.get("phases_s", {"search": result.wall_time_s}), "polish": record["wall_time_s"]}
    info["cost_evals"] = {**info.get("cost_evals", {"search": result.nfev}), "polish": int(record["nfev"])}
    return result.replace(x=tuple(float(v) for v in x), fun=float(f), objective=float(problem.objective(f)),
                          x_grid=tuple(grid["x"]), fun_grid=fun_grid, message=message, info=info,
                          nfev=int(result.nfev) + int(record["nfev"]),
                          wall_time_s=float(result.wall_time_s) + float(record["wall_time_s"]))
