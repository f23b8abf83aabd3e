"""Method I: exhaustive search of every state, chunked, memory-bounded, on all cores."""

from __future__ import annotations

import math
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from .._interrupt import interruptible
from .._limits import SizeLimitError, check_memory, fmt_count, fmt_levels, fmt_seconds, seconds_for
from .._validation import check_float, check_positive_int
from ..problems.base import Problem
from ..result import RunClock, SearchResult, from_finalists

__all__ = ["exhaustive", "ExhaustiveTooLarge"]


class ExhaustiveTooLarge(SizeLimitError):
    """An exhaustive search was refused because it could not finish in the allowed time."""


def _progress_wanted(progress: bool | None, est_seconds: float) -> bool:
    if progress is not None:
        return bool(progress)
    return est_seconds > 3.0 and sys.stderr.isatty()


def _estimate_seconds(problem: Problem, n: int) -> float:
    return seconds_for(n, problem.exhaustive_rate)


def _keep_best(c: np.ndarray, i: np.ndarray, K: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``K`` smallest by (cost, index), sorted so: independent of the merge order and grouping."""
    order = np.lexsort((i, c))[:K]
    return c[order], i[order]


def _topk_block(problem: Problem, K: int, a: int, b: int, chunk_size: int) -> tuple[np.ndarray, np.ndarray, float]:
    """One cluster task: the ``K`` best of states ``[a, b)``, walked in the single-process chunks."""
    t = time.perf_counter()
    c = np.empty(0)
    i = np.empty(0, dtype=np.int64)
    for lo in range(a, b, chunk_size):
        fi, fc = problem.range_topk(lo, min(b, lo + chunk_size), K)
        c, i = _keep_best(np.concatenate([c, fc]), np.concatenate([i, np.asarray(fi, dtype=np.int64)]), K)
    return c, i, time.perf_counter() - t


def _cluster_tasks(problem: Problem, N: int, chunk_size: int, workers: int,
                   target_s: float = 2.0) -> list[tuple[int, int]]:
    """Index ranges of whole chunks (the single-process chunks, so that every kernel call
    is the same), at most ~``target_s`` of work on one worker each (scheduling costs ~3 ms
    a task: < 1 %), at least 4 tasks a worker where N allows (a lost worker costs little),
    and of the sizes allowed the one whose last wave leaves the fewest workers idle
    (largest on ties)."""
    W = max(1, workers)
    nchunks = -(-N // chunk_size)
    per_worker_rate = float(problem.exhaustive_rate) / W
    by_time = max(1, math.ceil(target_s * per_worker_rate / chunk_size))
    by_balance = max(1, -(-nchunks // (4 * W)))

    def efficiency(g: int) -> float:
        waves = math.ceil(math.ceil(nchunks / g) / W)
        return round(nchunks / (W * waves * g), 2)

    g = max(range(1, min(by_time, by_balance) + 1), key=lambda g: (efficiency(g), g)) * chunk_size
    return [(a, min(N, a + g)) for a in range(0, N, g)]


@interruptible()  # Ctrl-C inside a numba kernel: KeyboardInterrupt, not SystemError
def exhaustive(
    problem: Problem,
    *,
    top_k: int = 1,
    chunk_size: int = 1 << 22,
    progress: bool | None = None,
    max_seconds: float = 1800.0,
    finalists: int = 16,
    client: Any = None,
) -> SearchResult:
    """Method I: evaluate every state; return the global minimum of the grid.

    Memory is bounded by ``chunk_size`` (states are walked in consecutive index ranges
    and only the ``max(top_k, finalists)`` best are kept). Problems with a compiled
    ``cost_range`` use all cores inside it; others are spread over a thread pool.

    Raises :class:`ExhaustiveTooLarge` (a ``ValueError``) up front when the estimated
    time exceeds ``max_seconds``, giving N and the estimate.

    A grid without a feasible state gives ``success=False``, ``fun = inf`` and the message
    ``"no feasible state exists on this grid"`` (:data:`qtraj.result.NO_FEASIBLE_STATE`);
    ``x`` is then a state of the grid (see :func:`qtraj.result.from_finalists`).

    ``client``: a ``dask.distributed.Client`` (the optional ``cluster`` extra): the
    index range is split into tasks of whole chunks (see :func:`_cluster_tasks`), each
    returning its block's best, merged by (cost, index) exactly as here, so the result is
    the single-process one bit for bit; the time estimate assumes each worker as fast as
    this machine. ``info["cluster"]`` gives workers, tasks and the measured scheduling
    overhead (1 - task time / (workers x wall)).
    """
    clock = RunClock()
    if not isinstance(problem, Problem):
        raise TypeError(f"problem: expected a qtraj Problem, got {type(problem).__name__}")
    top_k = check_positive_int("top_k", top_k)
    finalists = check_positive_int("finalists", finalists)
    chunk_size = check_positive_int("chunk_size", chunk_size)
    max_seconds = check_float("max_seconds", max_seconds, minimum=0.0, open_minimum=True)  # NaN: no guard at all
    space = problem.space
    N = space.size
    est = _estimate_seconds(problem, N)
    n_workers = 0
    if client is not None:
        from .._cluster import is_client

        if not is_client(client):
            raise TypeError(f"client: expected a dask.distributed.Client, got {type(client).__name__}")
        n_workers = max(1, len(client.nthreads()))
        est /= n_workers
    if est > max_seconds:
        raise ExhaustiveTooLarge(
            f"exhaustive: N = {fmt_count(N)} states ({fmt_levels(space.levels)}) would take "
            f"{fmt_seconds(est)} at ~{problem.exhaustive_rate:.3g} states/s (max_seconds={max_seconds:g}); "
            "use method 'hybrid' or 'random', a coarser grid (levels=...), or raise max_seconds"
            + "".join(f"; or method {m!r} (this problem's own exact search)"
                      for m in ("exact", "branch-and-bound") if problem.supports(m))
            + ("; or method 'dp' (exact for this separable cost)" if problem.supports("separable") else "")
        )
    K = min(max(top_k, finalists), N)  # never more candidates than states
    # each block's K best, the running K best and the merge's temporaries: ~64 bytes a candidate
    check_memory(f"top_k={top_k:,} with chunk_size={chunk_size:,}", 64 * K + 16 * chunk_size,
                 hint="ask for fewer best states or smaller chunks")
    if client is None:  # compile (or load the cached kernels) before the timed search: its own phase
        with clock.phase("compile"):
            problem.range_topk(0, min(N, 2), K)
    best_c = np.empty(0)
    best_i = np.empty(0, dtype=np.int64)

    def merge(found: tuple[np.ndarray, np.ndarray]) -> None:
        # the K best by (cost, index): ties resolve the same whatever the order of the merges
        nonlocal best_c, best_i
        best_c, best_i = _keep_best(np.concatenate([best_c, found[1]]),
                                    np.concatenate([best_i, np.asarray(found[0], dtype=np.int64)]), K)

    chunks = list(space.chunks(chunk_size))
    bar = None
    if _progress_wanted(progress, est):
        from tqdm.auto import tqdm

        bar = tqdm(total=N, unit="states", unit_scale=True, desc=f"exhaustive {problem.name}", file=sys.stderr)
    t0 = time.perf_counter()
    workers = 1 if problem.parallel_inside else (os.cpu_count() or 1)
    cluster_info: dict[str, Any] | None = None
    if client is not None:
        from .._cluster import map_in_order

        tasks = _cluster_tasks(problem, N, chunk_size, n_workers)

        def done(j: int) -> None:
            if bar is not None:
                bar.update(tasks[j][1] - tasks[j][0])

        outs = map_in_order(client, _topk_block, [(K, a, b, chunk_size) for a, b in tasks],
                            shared=(problem,), on_done=done)
        for c_, i_, _ in outs:
            merge((i_, c_))
        busy = float(sum(o[2] for o in outs))
        span = time.perf_counter() - t0
        cluster_info = {"workers": n_workers, "tasks": len(tasks), "task_states": tasks[0][1] - tasks[0][0],
                        "task_s_total": busy,
                        "overhead": 1.0 - busy / (n_workers * span) if span > 0 else 0.0}
    elif workers == 1:
        for a, b in chunks:
            merge(problem.range_topk(a, b, K))
            if bar is not None:
                bar.update(b - a)
    else:
        with ThreadPoolExecutor(workers) as ex:
            window = 2 * workers
            for w0 in range(0, len(chunks), window):
                part = chunks[w0 : w0 + window]
                for (a, b), found in zip(part, ex.map(lambda ab: problem.range_topk(ab[0], ab[1], K), part), strict=True):
                    merge(found)
                    if bar is not None:
                        bar.update(b - a)
    wall = time.perf_counter() - t0
    clock.add("search", wall)
    if bar is not None:
        bar.close()
    best_c, best_i = _keep_best(best_c, best_i, K)
    # the finite costs only: compiled kernels leave infeasible states out, the default keeps them
    # as +inf. Fewer than K feasible states kept means every feasible state of the grid was kept
    # (none at all: the grid has no feasible state, and from_finalists says so).
    srt = np.sort(best_c[np.isfinite(best_c)])
    margin = 2.0 * problem.batch_rtol * abs(srt[0]) if srt.size else 0.0
    covered = best_c.size >= N or srt.size < K or srt[-1] > srt[0] + margin
    res = from_finalists(
        problem, "exhaustive", best_c, index=best_i, finalists=K, nfev=N, clock=clock,
        history=[{"stage": "exhaustive", "N": N}],
        info={"states_per_s": N / wall if wall > 0 else math.inf, "finalists_cover_margin": bool(covered),
              **({"cluster": cluster_info} if cluster_info is not None else {})},
    )
    if not covered:
        res = res.replace(message=(
            f"more than {K} states lie within the batch cost's error margin ({margin:.2e}) of the best; "
            "raise finalists= to re-evaluate them all"))
    return res
