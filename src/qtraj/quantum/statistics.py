"""Dürr–Høyer over many seeds on one instance: oracle-call statistics (Method IV's cost).

The backend (the circuits, or every state's cost for ``ideal``) is built once by
:func:`~qtraj.quantum.minimum_finding.prepare_search` and every seed's run is exactly
``durr_hoyer(problem, backend=..., rng=seed)``. :func:`rank_model_statistics` gives the
exact statistics of ``N`` states with distinct costs without evaluating any cost.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validation import check_positive_int
from ..problems.base import Problem
from .constants import DEFAULT_LAMBDA, DEFAULT_MAX_VALUE_BITS
from .layout import IndexLayout, ProductLayout
from .minimum_finding import (
    Comparison,
    LazyComparison,
    RankComparison,
    dh_budget,
    prepare_search,
    run_durr_hoyer,
)
from .samplers import QuantumBackend, RankBackend

__all__ = ["DHStatistics", "dh_statistics", "rank_model_statistics", "calls_summary"]


def calls_summary(found: Any, first_found: Any, spent: Any) -> dict[str, Any]:
    """Per-seed oracle calls -> fraction found, mean / median / p90 / standard error of the calls
    to first find the minimum (over the seeds that found it), mean / median calls spent."""
    found = np.asarray(found, dtype=bool)
    ff = np.asarray(first_found, dtype=float)[found]
    spent = np.asarray(spent, dtype=float)
    return {
        "fraction_found": float(np.mean(found)) if found.size else math.nan,
        "found": int(np.sum(found)),
        "mean_calls_to_find": float(np.mean(ff)) if ff.size else None,
        "median_calls_to_find": float(np.median(ff)) if ff.size else None,
        "p90_calls_to_find": float(np.percentile(ff, 90)) if ff.size else None,
        "sem_calls_to_find": float(np.std(ff, ddof=1) / math.sqrt(ff.size)) if ff.size > 1 else None,
        "mean_calls_spent": float(np.mean(spent)),
        "median_calls_spent": float(np.median(spent)),
    }


@dataclass(frozen=True)
class DHStatistics:
    """Dürr–Høyer over many seeds on one instance (the backend is built once).

    Per seed: ``found`` (the run ended at the minimum of the searched set),
    ``first_found`` (oracle calls, i.e. Grover rotations, spent when the final state was
    first measured), ``spent`` (oracle calls under the stopping rule), ``rounds``
    (circuits run), ``value`` (the final comparison value).
    """

    N: int
    backend: str
    budget: float
    seeds: tuple[int, ...]
    found: np.ndarray
    first_found: np.ndarray
    spent: np.ndarray
    rounds: np.ndarray
    value: np.ndarray
    minimum: float
    histories: tuple[tuple[dict[str, Any], ...], ...]
    wall_time_s: float
    info: dict[str, Any]

    @property
    def fraction_found(self) -> float:
        return float(np.mean(self.found)) if self.found.size else math.nan

    def summary(self) -> dict[str, Any]:
        """Mean / median oracle calls to first find the minimum (over the seeds that found it),
        the calls spent under the stopping rule, and the fraction of seeds that found it."""
        ff = self.first_found[self.found]
        return {
            "N": self.N, "backend": self.backend, "seeds": len(self.seeds), "budget": self.budget,
            **calls_summary(self.found, self.first_found, self.spent),
            "mean_rounds": float(np.mean(self.rounds)),
            "mean_calls_to_find_over_sqrtN": float(np.mean(ff)) / math.sqrt(self.N) if ff.size else None,
            "wall_time_s": self.wall_time_s,
        }


def _statistics(be: QuantumBackend, value: Comparison | RankComparison, seeds: Any, lam: float, budget: float | None,
                keep_histories: int, info: dict[str, Any], progress: Callable[[int, int], None] | None = None) -> DHStatistics:
    seeds = tuple(int(s) for s in (range(seeds) if isinstance(seeds, (int, np.integer)) else seeds))
    if not seeds:
        raise ValueError("seeds: need at least one seed")
    minimum = value.min()
    found, ff, spent, rounds, vals, hist = [], [], [], [], [], []
    t0 = time.perf_counter()
    for i, s in enumerate(seeds):
        run = run_durr_hoyer(be, value, s, lam=lam, budget=budget)
        found.append(run.value <= minimum)
        ff.append(run.first_found)
        spent.append(run.oracle_calls)
        rounds.append(run.rounds)
        vals.append(run.value)
        if i < keep_histories:
            hist.append(run.history)
        if progress is not None:
            progress(i + 1, len(seeds))
    N = value.N
    return DHStatistics(
        N=N, backend=be.name, budget=dh_budget(N) if budget is None else float(budget), seeds=seeds,
        found=np.array(found, dtype=bool), first_found=np.array(ff, dtype=float), spent=np.array(spent, dtype=float),
        rounds=np.array(rounds, dtype=float), value=np.array(vals, dtype=float), minimum=minimum,
        histories=tuple(hist), wall_time_s=time.perf_counter() - t0, info=info)


def dh_statistics(problem: Problem, seeds: Any = 100, *, backend: Any = "ideal", lam: float = DEFAULT_LAMBDA,
                  strategy: str = "auto", resolution: float | None = None, max_value_bits: int = DEFAULT_MAX_VALUE_BITS,
                  budget: float | None = None, layout: IndexLayout | None = None, keep_histories: int = 0,
                  progress: Any = None, max_memory_bytes: int | None = None) -> DHStatistics:
    """Method IV over many seeds (``seeds``: a count, meaning ``0 .. seeds-1``, or the seeds).

    Each seed's run is exactly ``durr_hoyer(problem, backend=..., rng=seed)``; the backend
    (the circuits, or every state's cost for ``ideal``) is built once. ``progress``: a
    callable ``(done, total)``.
    """
    if not lam > 1:
        raise ValueError(f"lam: the growth factor must be > 1, got {lam}")
    layout = ProductLayout(problem.space) if layout is None else layout
    setup = prepare_search(problem, layout, backend, strategy=strategy, resolution=resolution,
                           max_value_bits=max_value_bits, max_memory_bytes=max_memory_bytes)
    if isinstance(setup.comparison, LazyComparison):
        raise ValueError("strategy 'arithmetic': the statistics need every state's cost (how often the true minimum "
                         "was found); run durr_hoyer with oracle='arithmetic' per seed instead")
    return _statistics(setup.sampler, setup.comparison, seeds, lam, budget, keep_histories, setup.info(), progress)


def rank_model_statistics(N: int, seeds: Any = 100, *, lam: float = DEFAULT_LAMBDA, budget: float | None = None,
                          keep_histories: int = 0, progress: Any = None) -> DHStatistics:
    """Dürr–Høyer's exact statistics on ``N`` states with distinct costs (:class:`RankBackend`).

    No cost is evaluated; use it for spaces the ideal backend cannot hold. It is exact for
    distinct costs only: ties (e.g. many infeasible states of equal cost) change the
    statistics of the real instance.
    """
    N = check_positive_int("N", N)
    return _statistics(RankBackend(N), RankComparison(N), seeds, lam, budget, keep_histories,
                       {"model": "distinct costs; states are cost ranks"}, progress)
