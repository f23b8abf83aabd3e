r"""The exact searches of the moon-landing grid (method ``exact``, the paper's Method I).

Exact search of the grid (Method I)
-----------------------------------
:meth:`MoonLanding.exact_search` returns the true optimum of the grid without
evaluating all ``N`` states. For a prefix ``(a2, a3)`` (and switching times) the
landing candidates in intervals 1-3 do not depend on ``a4``. For a landing in interval
4, with ``G(tau, a4)`` the function ``G_4`` of :mod:`._kernels`:

(a) ``dG/da4 > 0`` at fixed ``tau > t3``: raising ``a4`` with ``m(tau)`` held by (1) lowers
    ``m1`` by ``(tau - t3) da4`` and every ``m(x)``, ``x < tau``, which raises ``h(tau)``.
(b) Along the solution curve (implicit function theorem on ``v(tau) = h(tau) = 0``)
    ``dm1/da4 = -J4/J1 < 0`` and ``dtau/da4 = (k/m)((tau - t3) - J4/J1)/v'(tau) > 0``,
    ``J1 = int_0^tau (dm/dm1)/m``, ``J4 = int_{t3}^tau (x - t3)/m`` (``J4 < (tau - t3) J1``).
(c) The set ``E`` of ``a4`` with a root is an interval: "root below ``min(t4, tau_fuel)``"
    is ``a4 <= alpha_hi`` by (a); "``G > 0`` at the left end" is ``a4 >= alpha_lo``
    because ``G(max(t3, tau_s(a4)), a4)`` is non-decreasing in ``a4`` (constant while
    ``tau_s <= t3``, then ``d/da4 = dG/da4 > 0`` since ``dG/dtau = 0`` at ``tau_s``).
(d) Feasibility is ``m1 <= m0`` (``a1 <= 0``), ``m1 >= m0 - mu t1`` and "``h > 0`` on
    ``[0, t3]``"; the last holds for ``m1`` below a threshold, because ``h(t)`` falls
    strictly with ``m1`` at every ``t > 0``.

By (b)-(d) the feasible ``a4`` form one interval of ``E`` and ``tau`` increases with ``a4``
on it, so the prefix's best state is its *smallest feasible* ``a4``. The predicate
``P(a4)`` = "no root because ``G`` is still positive at the right end (or the falling
branch is empty), or (root, ``m1 <= m0`` and ``h > 0`` before ``tau``)" is monotone
(false, then true) in ``a4``. Its first true grid value is the best ``a4`` if it is
feasible, and otherwise proves that no ``a4`` of the prefix is feasible. It is found by
a galloping search from the answer of the previous ``a3`` (answers move little between
neighbouring prefixes), then bisection: a few root solves per prefix (at most
``~2 log2(L4)``) instead of ``L4``. On the paper's grid: 8.2e6 root solves for 3.3e9
states, about 5 s on 2 cores. Tests compare with brute force on reduced, irregular and
re-timed grids (touchdown in each of the four intervals).

A second exact strategy, ``strategy="certify"``, uses only per-state bounds: with an
incumbent ``tau_b`` (from a coarse sub-grid), a state can beat it only if
``G(min(tau_b, t4, tau_fuel)) <= 0`` (``G`` falls on its branch) and
``R(max(t3, tau_s)) <= m0`` and ``R(min(tau_b, ...)) >= m0 - mu t1`` (``R`` rises on the
branch, so any root would have ``a1 > 0`` or ``a1 < -mu``); the few other states are
solved in full. It visits every state and is used to cross-check (about 100 s on the
paper's grid). ``strategy="all"`` solves every state in full, without any bound.

Structure
---------
:func:`exact_search` validates its options, then runs one loop over the switching-time
combinations (one combination unless the times are searched): the interval-1 candidate,
which depends on no searched control, is tried first; otherwise the compiled kernel
(:func:`._kernels._exact_kernel`, told the strategy by :data:`STRATEGY_CODES`) gives the
best state per ``a2``. The ``finalists`` best candidates by ``tau`` are re-ranked by
:func:`qtraj.result.from_finalists`, the one way results are built from candidates.
"""

from __future__ import annotations

import math
import numbers
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from ..._interrupt import interruptible
from ..._validation import ArgumentTypeError, check_float, check_int
from ...result import SearchResult, from_finalists
from ...space import SearchSpace
from ._kernels import ALL, BISECT, CERTIFY, _exact_kernel, _solve_interval
from .physics import FloatArray

if TYPE_CHECKING:
    from .model import IntArray, MoonLanding

__all__ = ["exact_search", "STRATEGIES", "OPTIONS", "STRATEGY_CODES"]

#: the exact strategies, the default first
STRATEGIES = ("bisect", "certify", "all")
#: every option :func:`exact_search` (and :meth:`MoonLanding.exact_search`) accepts
OPTIONS = ("strategy", "progress", "finalists", "seed_tau")
#: strategy -> its code in the compiled kernel ``_exact_kernel(kcode, A2, A3, A4, t1, t2, t3, t4,
#: par, seed_tau, out_tau, out_i3, out_i4, out_m1, out_solves)``: the best state per position in ``A2``
STRATEGY_CODES: dict[str, int] = {"bisect": BISECT, "certify": CERTIFY, "all": ALL}

#: a candidate: touchdown time and the digits (controls, then switching times)
_Candidate = tuple[float, tuple[int, ...]]


def _check_options(strategy: Any, progress: Any, finalists: Any, seed_tau: Any) -> tuple[int, float | None]:
    """Validate the options; return ``finalists`` and ``seed_tau`` as numbers."""
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy: expected 'bisect', 'certify' or 'all', got {strategy!r}")
    if progress is not None and not isinstance(progress, (bool, np.bool_)):
        raise ArgumentTypeError(f"progress: expected True, False or None, got {progress!r}")
    finalists = check_int("finalists", finalists, 1)
    if seed_tau is None:
        return finalists, None
    if strategy != "certify":
        raise ValueError(f"seed_tau: only strategy 'certify' starts from an incumbent, got strategy={strategy!r}")
    if isinstance(seed_tau, numbers.Real) and not isinstance(seed_tau, bool) and seed_tau == math.inf:
        return finalists, math.inf  # no incumbent: nothing pruned by the bound
    return finalists, check_float("seed_tau", seed_tau, minimum=0.0, open_minimum=True)


@interruptible()
def exact_search(problem: MoonLanding, strategy: str = "bisect", *, progress: bool | None = None,
                 finalists: int = 8, seed_tau: float | None = None) -> SearchResult:
    """The true optimum of ``problem``'s grid (see the module docstring for the proofs).

    ``strategy``: ``"bisect"`` (default), ``"certify"`` or ``"all"``; ``progress``: a tqdm
    bar over the switching-time combinations; ``finalists``: candidates kept (the best per
    ``a2`` and combination, by ``tau``) and re-ranked by ``problem.accurate_cost``;
    ``seed_tau``: the incumbent touchdown time of ``certify`` (default: the best state of
    a coarse sub-grid; only ``certify`` takes one). ``nfev`` counts root solves. The
    result's method is ``"exact"``. Without a feasible state (the pruning is a proof, see the
    module docstring) ``success`` is False, ``fun`` is ``inf`` and the message is
    :data:`qtraj.result.NO_FEASIBLE_STATE` ("no feasible state exists on this grid"); ``x`` is
    then the grid's first state. A user's ``seed_tau`` that nothing beats proves nothing (it
    may lie below the optimum): the search then runs again from the coarse sub-grid's
    incumbent, a real state's touchdown time, and the message says so.
    """
    finalists, seed_tau = _check_options(strategy, progress, finalists, seed_tau)
    t0 = time.perf_counter()
    A2, D2 = _in_bounds(problem, 0)
    A3, D3 = _in_bounds(problem, 1)
    A4, D4 = _in_bounds(problem, 2)
    combos = _time_combos(problem)
    user_seed = strategy == "certify" and seed_tau is not None and seed_tau != math.inf
    if strategy == "certify" and seed_tau is None:
        seed_tau = _coarse_seed(problem)
    kcode = STRATEGY_CODES[strategy]
    tb = float(seed_tau) * (1 + 1e-12) if strategy == "certify" and seed_tau is not None else math.inf  # only certify reads it
    cands, solves = _search(problem, kcode, tb, combos, (A2, D2), (A3, D3), (A4, D4), finalists, progress)
    message = ""
    if user_seed and not cands:
        # nothing beat the user's incumbent: it is below the grid's optimum (or no state is
        # feasible), and a bound that pruned everything proves nothing. Search again from an
        # incumbent that is a real state's touchdown time (an upper bound of the optimum).
        coarse = _coarse_seed(problem)
        cands, more = _search(problem, kcode, coarse * (1 + 1e-12), combos, (A2, D2), (A3, D3), (A4, D4),
                              finalists, progress)
        solves += more
        message = (f"seed_tau {seed_tau:.12g} is below every feasible touchdown time: searched again from the "
                   f"coarse sub-grid's incumbent {coarse:.12g}")
        seed_tau = coarse
    wall = time.perf_counter() - t0
    cands.sort(key=lambda c: c[0])
    cands = cands[:finalists]
    N = problem.space.size
    ndim = problem.space.ndim
    digits = np.array([dig[:ndim] for _, dig in cands], dtype=np.int64).reshape(-1, ndim)
    batch = [float(-problem.physics.mass_at_touchdown(tau)) for tau, _ in cands]
    return from_finalists(
        problem, "exact", batch, digits=digits, finalists=None, nfev=solves, wall_time_s=wall,
        history=({"stage": "exact", "strategy": strategy, "time_combos": len(combos), "root_solves": solves},),
        info={"N": N, "strategy": f"exact-{strategy}", "root_solves": solves,
              "states_per_s": N / wall if wall > 0 else math.inf,
              "seed_tau": seed_tau if strategy == "certify" else None},
        message=message if cands else "",
    )


def _search(problem: MoonLanding, kcode: int, tb: float, combos: list[Any], c2: tuple[FloatArray, IntArray],
            c3: tuple[FloatArray, IntArray], c4: tuple[FloatArray, IntArray], finalists: int,
            progress: bool | None) -> tuple[list[_Candidate], int]:
    """One pass of the kernel over the switching-time combinations, pruning with incumbent ``tb``:
    the best candidates per ``a2`` (touchdown time and digits) and the number of root solves."""
    (A2, D2), (A3, D3), (A4, D4) = c2, c3, c4
    par = problem._par
    t4 = problem.switch_times[3]
    mu = problem.physics.mu
    cands: list[_Candidate] = []
    solves = 0
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(combos), desc=f"exact {problem.name}", unit="time-combo")
    try:
        for (t1, t2, t3), tdig in combos:
            n2 = A2.shape[0]
            if n2 == 0 or A3.shape[0] == 0:
                break
            # interval 1 does not depend on any searched control
            code, tau1, a1 = _solve_interval(0, -1.0, -1.0, -1.0, t1, t2, t3, t4, par)
            if code == 0 and -mu <= a1 <= 0.0 and A4.shape[0] > 0:
                cands.append((tau1, (int(D2[0]), int(D3[0]), int(D4[0]), *tdig)))
                solves += 1
            else:
                o_tau, o_i3, o_i4 = np.empty(n2), np.empty(n2, dtype=np.int64), np.empty(n2, dtype=np.int64)
                o_m1, o_s = np.empty(n2), np.empty(n2, dtype=np.int64)
                _exact_kernel(kcode, A2, A3, A4, t1, t2, t3, t4, par, tb, o_tau, o_i3, o_i4, o_m1, o_s)
                solves += int(o_s.sum())
                fin = np.flatnonzero(np.isfinite(o_tau))
                for i2 in fin[np.argsort(o_tau[fin], kind="stable")[:finalists]]:
                    i3, i4 = int(o_i3[i2]), int(o_i4[i2])
                    d4 = int(D4[i4]) if i4 >= 0 else (int(D4[0]) if A4.shape[0] else 0)  # -1: a4 unused
                    cands.append((float(o_tau[i2]), (int(D2[i2]), int(D3[i3]), d4, *tdig)))
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return cands, solves


def _time_combos(problem: MoonLanding) -> list[tuple[tuple[float, float, float], tuple[int, int, int]]]:
    """The increasing switching-time combinations ``(t1, t2, t3)`` of the grid, with their digits."""
    if not problem.free_times:
        t1, t2, t3, _ = problem.switch_times
        return [((t1, t2, t3), (0, 0, 0))]
    out = []
    T1, T2, T3 = (problem.space.values[k] for k in (3, 4, 5))
    t4 = problem.switch_times[3]
    for d3, c in enumerate(T3):
        for d2, b in enumerate(T2):
            for d1, a in enumerate(T1):
                if 0 < a < b < c < t4:
                    out.append(((float(a), float(b), float(c)), (d1, d2, d3)))
    return out


def _in_bounds(problem: MoonLanding, k: int) -> tuple[FloatArray, IntArray]:
    """In-bound values of control variable ``k``, ascending, and their digits."""
    vals = problem.space.values[k]
    ok = np.flatnonzero((vals >= -problem.physics.mu) & (vals <= 0.0))
    order = ok[np.argsort(vals[ok], kind="stable")]
    return np.ascontiguousarray(vals[order]), order.astype(np.int64)


def _coarse_seed(problem: MoonLanding) -> float:
    """Incumbent tau for ``certify``: the best state of a strided sub-grid (upper bound)."""
    space = problem.space
    sub = []
    for k in range(space.ndim):
        vals = space.values[k]
        stride = max(1, vals.size // 40)
        sub.append(vals[::stride])
    coarse = SearchSpace(sub, space.names)
    V = coarse.to_values(np.arange(coarse.size)) if coarse.size <= 5_000_000 else coarse.to_values(coarse.sample(5_000_000, 0))
    tau = problem.solve(V)["tau"]
    fin = tau[np.isfinite(tau)]
    return float(fin.min()) if fin.size else float(min(problem.switch_times[3], problem.physics.tau_fuel))
