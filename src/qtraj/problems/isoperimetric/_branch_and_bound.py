"""Certified exact search of an isoperimetric grid by branch and bound.

:func:`branch_and_bound` (method ``branch-and-bound``; capability
``"branch-and-bound"`` of :class:`~qtraj.problems.isoperimetric.IsoperimetricLagrange`)
bounds boxes of digit space with a ratio of two norms (the exact ``sqrt(I)`` over the
length of an inscribed polygon) and discards those that cannot beat the incumbent; the
compiled trees are :func:`._kernels._bb_forest`.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import numba
import numpy as np

from ..._interrupt import interruptible
from ..._limits import check_memory
from ..._validation import check_int
from ...result import SearchResult, from_finalists
from .._quadrature import gauss_legendre
from ._kernels import _bb_forest
from .model import FEAS_TOL, THETA_END, THETA_START, IsoperimetricLagrange

__all__ = ["branch_and_bound"]


def _seed_states(problem: IsoperimetricLagrange, scales: int = 4000) -> np.ndarray:
    """Grid states nearest to multiples of the semicircle's node values (digits, deduplicated)."""
    u = -np.cos(problem.thetas[1:])
    digs = []
    vmax = min(float(v.max()) for v in problem.space.values)
    for t in np.linspace(0.02, 1.0, scales) * vmax / max(u.max(), 1e-300):
        row = []
        for k, vals in enumerate(problem.space.values):
            row.append(int(np.argmin(np.abs(vals - t * u[k]))))
        digs.append(row)
    return np.unique(np.array(digs, dtype=np.int64), axis=0)


def _buffers(R: int, capacity: int, n: int) -> tuple[np.ndarray, ...]:
    """Per root box: candidate areas, digits and certainty flags, candidate counts, best area, statistics."""
    return (np.full((R, capacity), -1.0), np.zeros((R, capacity, n), dtype=np.int64),
            np.zeros((R, capacity), dtype=np.int64), np.zeros(R, dtype=np.int64), np.zeros(R),
            np.zeros((R, 7), dtype=np.int64))


def _bb_task(tables: tuple[Any, ...], lo: np.ndarray, hi: np.ndarray, rho0: float, tau: float,
             capacity: int) -> tuple[np.ndarray, ...]:
    """One cluster task: the trees of a group of root boxes, from incumbent ``rho0``."""
    R, n = lo.shape
    cand_rho, cand_dig, cand_flag, ncand, rho_best, stats = _buffers(R, capacity, n)
    old = numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(1)
    t = time.perf_counter()
    try:
        vals, A, absA, CH, Bl, wl, Ql, Bh, wh, Qh, Bq = tables
        _bb_forest(lo, hi, vals, A, absA, CH, Bl, wl, Ql, Bh, wh, Qh, Bq, rho0, tau, FEAS_TOL,
                   cand_rho, cand_dig, cand_flag, ncand, rho_best, stats)
    finally:
        numba.set_parallel_chunksize(old)
    return cand_rho, cand_dig, cand_flag, ncand, rho_best, stats, np.array(time.perf_counter() - t)


@interruptible()
def branch_and_bound(
    problem: IsoperimetricLagrange,
    *,
    chords: int = 32,
    tau: float = 1e-9,
    root_depth: int = 10,
    capacity: int = 512,
    finalists: int = 16,
    incumbent: Any = None,
    batches: int = 1,
    progress: bool | None = None,
    client: Any = None,
) -> SearchResult:
    """The exact grid optimum of an isoperimetric problem, certified by branch and bound.

    The area is ``ell^2/2 * rho`` with ``rho = I / L^2``; ``sqrt(I) = ||v||_A`` (``A`` the
    exact Gram matrix of the Lagrange basis) is a Euclidean norm of the node values, and
    the length is bounded below by the length of the polygon inscribed at ``chords + 1``
    equally spaced angles, ``L_poly(v) = sum_j ||M_j v||`` (any inscribed polygon is
    shorter than the arc), a convex 1-homogeneous function of ``v``. So ``sqrt(rho) <=
    ||v||_A / L_poly(v)``, a ratio of two norms, and on a box ``|v - c| <= h`` of node values::

        ||v||_A - s L_poly(v) <= ||c||_A - s L_poly(c) + sum_k |G_k| h_k + h'|A|h / (2 ||c||_A),
        G = A c / ||c||_A - s grad L_poly(c)

    (the upper linearisation of a Euclidean norm plus its curvature term, and the convexity
    of ``L_poly``). A box is discarded when this is negative for ``s = sqrt(rho_inc)(1 -
    tau)``: every state in it then has ``rho < rho_inc (1 - tau)^2``. Other boxes are
    halved along the digit range with the largest ``|G_k| h_k``. Single states that the
    polygon does not exclude are evaluated (``I`` exact, the length by 24- and 48-point
    Gauss-Legendre, feasibility exactly); those within ``tau`` of the incumbent are kept
    and re-ranked with :meth:`accurate_cost`. Up to rounding (the bound compares with a
    relative margin of 1e-12), no state better than the result by a relative ``2 tau`` in
    area is missed. The bound ignores feasibility (safe: it only makes boxes look better).

    The incumbent starts as the best grid state nearest to a multiple of the semicircle
    (or ``incumbent``, the node values of a grid state, if better; values off the grid are
    refused, since their area need not be attained by any grid state and would prune the optimum); ``2**root_depth`` sub-boxes are searched in
    parallel, each raising its own incumbent; with ``batches > 1`` they run in that many
    consecutive groups, each starting from the best incumbent so far, with a progress bar
    over the groups (``progress=True``, or None: when stderr is a terminal). States on one
    ray (``v``, ``2 v``, ...) are
    the same curve and tie; the one reported is the accurate-cost winner among them.
    Leaves whose two length rules disagree by more than 1e-12 (wiggly curves) never raise
    the incumbent and are all re-evaluated with :meth:`accurate_cost`.
    A full candidate buffer drops its worst certain entries (the best ``capacity`` per
    sub-box are kept, which is all the re-ranking needs); ``info["certified"]`` is False
    only if an uncertain candidate had to be dropped (rerun with more ``capacity``).

    ``client``: a ``dask.distributed.Client`` (the optional ``cluster`` extra). The root
    boxes are the task unit: groups of consecutive roots (at least 4 groups a worker, and
    ``batches`` if more), every group from the seed incumbent. Each root's tree depends
    only on that incumbent, so the result is that of ``batches=1`` bit for bit (with
    ``batches > 1`` single-process runs raise the incumbent between groups: fewer boxes,
    the same optimum). Progress is over the roots as groups complete.

    Without a feasible state (no seed is feasible, so the incumbent area is 0, no box is
    pruned and every leaf's feasibility is decided) the result has ``success=False``,
    ``fun = inf`` and the message :data:`qtraj.result.NO_FEASIBLE_STATE` ("no feasible state
    exists on this grid"); ``x`` is then the seed state of smallest digits.
    """
    if not isinstance(problem, IsoperimetricLagrange):
        raise TypeError(f"problem: expected an IsoperimetricLagrange, got {type(problem).__name__}")
    chords = check_int("chords", chords, 8)
    root_depth = check_int("root_depth", root_depth, 0, 20)
    capacity = check_int("capacity", capacity, 1)
    finalists = check_int("finalists", finalists, 1)
    if not (0 <= tau < 0.01):
        raise ValueError(f"tau: expected 0 <= tau < 0.01, got {tau}")
    space = problem.space
    for k, v in enumerate(space.values):
        if np.any(np.diff(v) <= 0):
            raise ValueError(f"branch_and_bound: the values of variable {k} must increase with the digit")
    n = space.ndim
    t0 = time.perf_counter()
    const = problem._const
    # incumbent
    seeds = _seed_states(problem)
    seed_vals = space.values_of_digits(seeds)
    sc = problem.cost_values(seed_vals)
    if incumbent is not None:
        # a bound from a state off the grid could be better than every grid state and prune
        # the grid's optimum: only a state of the grid (its cost is attained) may seed the bound
        iv = problem._one(incumbent)
        try:
            iv = space.values_of_digits(space.digits_of_values(iv[None, :]))[0]
        except ValueError:
            raise ValueError(f"incumbent: expected node values on the grid (a state of it, to within 1e-9), "
                             f"got {', '.join(f'{v:.12g}' for v in iv)}") from None
        ic = problem.cost_values(iv[None, :])
        sc = np.concatenate([sc, ic])
    best_seed = float(np.min(sc))
    rho0 = -best_seed / const if np.isfinite(best_seed) else 0.0
    # tables
    Lmax = max(space.levels)
    vals = np.zeros((n, Lmax))
    for k, v in enumerate(space.values):
        vals[k, : v.size] = v
        vals[k, v.size :] = v[-1]
    A = np.ascontiguousarray(problem._gram)
    absA = np.abs(A)
    tj = np.linspace(THETA_START, THETA_END, chords + 1)
    Phi_t = np.array([b(tj) for b in problem.basis])  # (n, m+1)
    ex, ey = np.cos(tj), np.sin(tj)
    CH = np.empty((chords, 2, n))
    CH[:, 0, :] = (Phi_t[:, 1:] * ex[1:] - Phi_t[:, :-1] * ex[:-1]).T
    CH[:, 1, :] = (Phi_t[:, 1:] * ey[1:] - Phi_t[:, :-1] * ey[:-1]).T

    def gl_table(Q: int) -> tuple[np.ndarray, np.ndarray, int]:
        t, w = gauss_legendre(Q)
        half = 0.5 * (THETA_END - THETA_START)
        th = THETA_START + half * (t + 1)
        B = np.concatenate([np.array([b(th) for b in problem.basis]), np.array([b(th) for b in problem.dbasis])], axis=1)
        return np.ascontiguousarray(B), np.ascontiguousarray(w * half), Q

    Bl, wl, Ql = gl_table(max(24, 2 * n + 12))
    Bh, wh, Qh = gl_table(2 * max(24, 2 * n + 12))
    Bq = np.ascontiguousarray(problem._Bq)
    # root boxes: bisect the full box root_depth times (widest digit range first)
    roots = [(np.zeros(n, np.int64), np.array(space.levels, np.int64) - 1)]
    for _ in range(root_depth):
        nxt = []
        for lo, hi in roots:
            kk = int(np.argmax(hi - lo))
            if hi[kk] == lo[kk]:
                nxt.append((lo, hi))
                continue
            mid = (lo[kk] + hi[kk]) // 2
            h1 = hi.copy()
            h1[kk] = mid
            l2 = lo.copy()
            l2[kk] = mid + 1
            nxt += [(lo, h1), (l2, hi)]
        roots = nxt
    R = len(roots)
    roots_lo = np.array([r[0] for r in roots], dtype=np.int64)
    roots_hi = np.array([r[1] for r in roots], dtype=np.int64)
    check_memory(f"capacity={capacity:,}: candidate buffers for {R:,} root boxes", 8.0 * R * capacity * (n + 2),
                 hint="a smaller capacity (the default 512 is enough unless info['certified'] is False)")
    cand_rho, cand_dig, cand_flag, ncand, rho_best, stats = _buffers(R, capacity, n)
    batches = check_int("batches", batches, 1)
    n_workers = 0
    if client is not None:
        from ..._cluster import is_client

        if not is_client(client):
            raise TypeError(f"client: expected a dask.distributed.Client, got {type(client).__name__}")
        n_workers = max(1, len(client.nthreads()))
        groups = np.array_split(np.arange(R), min(R, max(batches, 4 * n_workers)))
    else:
        groups = np.array_split(np.arange(R), min(batches, R))
    bar = None
    if (progress if progress is not None else ((batches > 1 or client is not None) and sys.stderr.isatty())):
        from tqdm.auto import tqdm

        bar = tqdm(total=R, unit="roots", desc=f"branch-and-bound {problem.name}", file=sys.stderr)
    rho_run = rho0
    cluster_info: dict[str, Any] | None = None
    if client is not None:
        from ..._cluster import map_in_order

        tables = (vals, A, absA, CH, Bl, wl, Ql, Bh, wh, Qh, Bq)
        spans = [(int(g[0]), int(g[-1]) + 1) for g in groups]

        def done(j: int) -> None:
            if bar is not None:
                bar.update(spans[j][1] - spans[j][0])

        t_c = time.perf_counter()
        try:
            outs = map_in_order(client, _bb_task, [(roots_lo[a:b], roots_hi[a:b], rho0, float(tau), capacity)
                                                   for a, b in spans], shared=(tables,), on_done=done)
        finally:
            if bar is not None:
                bar.close()
                bar = None
        span = time.perf_counter() - t_c
        for (a, b), o in zip(spans, outs, strict=True):
            cand_rho[a:b], cand_dig[a:b], cand_flag[a:b], ncand[a:b], rho_best[a:b], stats[a:b] = o[:6]
        busy = float(sum(float(o[6]) for o in outs))
        cluster_info = {"workers": n_workers, "tasks": len(spans), "task_s_total": busy,
                        "overhead": 1.0 - busy / (n_workers * span) if span > 0 else 0.0}
        groups = []
    old = numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(1)
    try:
        for g in groups:
            a, b = int(g[0]), int(g[-1]) + 1
            _bb_forest(roots_lo[a:b], roots_hi[a:b], vals, A, absA, CH, Bl, wl, Ql, Bh, wh, Qh, Bq, rho_run,
                       float(tau), FEAS_TOL, cand_rho[a:b], cand_dig[a:b], cand_flag[a:b], ncand[a:b],
                       rho_best[a:b], stats[a:b])
            rho_run = max(rho_run, float(np.max(rho_best[a:b])))
            if bar is not None:
                bar.update(b - a)
                bar.set_postfix(area=f"{rho_run * const:.12f}", boxes=f"{int(stats[:b, 0].sum()):.3g}")
    finally:
        numba.set_parallel_chunksize(old)
        if bar is not None:
            bar.close()
    t_bb = time.perf_counter() - t0
    # gather candidates
    mask = np.arange(capacity)[None, :] < ncand[:, None]
    crho = cand_rho[mask]
    cdig = cand_dig[mask]
    cflag = cand_flag[mask]
    overflow = bool(np.any(ncand >= capacity))
    st = stats.sum(axis=0)
    if crho.size == 0:
        # nothing at least as good as the seed: the seed is optimal (or no feasible state)
        cdig = seeds[np.argsort(sc[: len(seeds)])[:finalists]]
        crho = -sc[np.argsort(sc[: len(seeds)])[:finalists]] / const
        cflag = np.ones(crho.size, dtype=np.int64)
    # finalists: every uncertain candidate, and the best certain ones by their batch value
    unc = np.flatnonzero(cflag == 0)
    cer = np.flatnonzero(cflag == 1)
    order = np.concatenate([unc, cer[np.argsort(-crho[cer], kind="stable")[: max(finalists, 1)]]])
    if order.size == 0:
        order = np.argsort(-crho, kind="stable")[: max(finalists, 1)]
    fin_d = cdig[order]
    rho_thr = float(np.max(rho_best))
    info: dict[str, Any] = {
        "N": space.size,
        "certified": bool(st[6] == 0),
        "tau": tau,
        "chords": chords,
        "roots": R,
        "boxes_bounded": int(st[0]),
        "boxes_pruned": int(st[1]),
        "leaves_bounded": int(st[2]),
        "leaves_evaluated": int(st[3]),
        "candidates": int(crho.size),
        "uncertain_leaves": int(st[5]),
        "candidate_overflow": overflow,
        "seed_area": float(-best_seed) if np.isfinite(best_seed) else math.nan,
        "threshold_area": rho_thr * const,
        "bb_wall_s": t_bb,
    }
    if cluster_info is not None:
        info["cluster"] = cluster_info
    stage = {"stage": "branch-and-bound", **{k: info[k] for k in ("boxes_bounded", "leaves_evaluated", "candidates")}}
    # the finalists in this order (uncertain first, then certain by batch value), re-ranked
    # by their accurate cost: the first of the best wins
    batch = -crho[order] * const
    res = from_finalists(problem, "branch-and-bound", batch, digits=fin_d, finalists=None,
                         nfev=int(st[0] + st[2]), wall_time_s=t_bb, history=(stage,), info=info)
    history = res.history
    if len(history) == 1:
        # one finalist: from_finalists records no ranking, this search always has
        top = {"index": res.index, "x": list(res.x), "fun": res.fun, "batch_fun": float(batch[0])}
        history = (stage, {"stage": "finalists", "top": [top]})
    # info exactly as this search has always reported it (the finalists are in the history);
    # the wall time includes the re-ranking of the finalists
    account = {k: res.info[k] for k in ("phases_s", "cost_evals")}
    return res.replace(history=history, info={**info, **account}, wall_time_s=time.perf_counter() - t0)
