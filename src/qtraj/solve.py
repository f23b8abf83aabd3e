"""``solve(problem, method, **options)``: one entry point for every method."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from . import classical
from .problems.base import Problem
from .problems.registry import get_problem
from .results import SearchResult

#: method name -> callable(problem, **options) -> SearchResult
METHODS: dict[str, Callable[..., SearchResult]] = {
    "exhaustive": classical.exhaustive,
    "random": classical.random_search,
    "hybrid": classical.hybrid,
    "dp": classical.dynamic_programming,
}


def register_method(name: str, func: Callable[..., SearchResult]) -> None:
    METHODS[name] = func


def solve(problem: Problem | str, method: str = "exhaustive", **options: Any) -> SearchResult:
    """Solve ``problem`` (a Problem or a preset name) with ``method``.

    Methods: ``exhaustive`` (I), ``random`` (II), ``hybrid`` (III), ``dp`` (separable
    problems), and, once :mod:`qtraj.durr_hoyer` is imported (``import qtraj`` does),
    ``durr-hoyer`` (IV), ``quantum-random`` (V), ``quantum-hybrid`` (VI).
    """
    if isinstance(problem, str):
        problem = get_problem(problem)
    try:
        func = METHODS[method]
    except KeyError:
        raise ValueError(f"method: unknown {method!r}; choose from {', '.join(METHODS)}") from None
    return func(problem, **options)
