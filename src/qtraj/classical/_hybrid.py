"""Method III: random search, then exhaustive search of a refined grid around its best."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._two_stage import two_stage
from .._validation import accepts_seed
from ..problems.base import Problem
from ..result import SearchResult
from ._exhaustive import exhaustive
from ._random import random_search

__all__ = ["hybrid"]


@accepts_seed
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

    def first(p: Problem, n: int, gen: np.random.Generator) -> SearchResult:
        return random_search(p, n, gen)

    def second(fine: Problem, gen: np.random.Generator) -> SearchResult:
        return exhaustive(fine, progress=progress, max_seconds=max_seconds)

    return two_stage(problem, "hybrid", first, second, n_samples=n_samples, radius=radius, step=step,
                     refine_budget=refine_budget, rng=rng, stage_names=("random", "refined-exhaustive"))
