"""The two-stage driver shared by the hybrid methods (paper, Methods III and VI).

Stage one searches ``n_samples`` states drawn at random (classically, Method II, or by
Dürr–Høyer over the subset, Method V); stage two searches a refined grid around its
result (:meth:`SearchSpace.refine`: exhaustively, or by Dürr–Høyer). The refinement
windows default to the preset's (:class:`~qtraj.problems.SearchDefaults`: Example F's on
``paper-A``), otherwise to at most ``refine_budget`` refined states (see
:func:`default_refinement`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ._limits import MAX_LEVELS, SizeLimitError, fmt_count
from ._validation import check_floats, check_positive_int, seeded
from .problems.base import Problem
from .result import RunClock, SearchResult, combine_stages

__all__ = ["default_refinement", "refinement_windows", "two_stage"]


def default_refinement(problem: Problem, budget: int = 10**6) -> tuple[np.ndarray, np.ndarray]:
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


def refinement_windows(problem: Problem, radius: Any, step: Any, refine_budget: int) -> tuple[np.ndarray, np.ndarray]:
    """``(radius, step)`` per variable: the arguments, else the preset's, else the generic default."""
    d = problem.search_defaults
    dr, ds = default_refinement(problem, check_positive_int("refine_budget", refine_budget))
    D = problem.space.ndim
    r = check_floats("radius", radius, D) if radius is not None else (d.radius if d.radius is not None else dr)
    s = check_floats("step", step, D) if step is not None else (d.step if d.step is not None else ds)
    rad, stp = np.broadcast_to(np.asarray(r, dtype=float), (D,)), np.broadcast_to(np.asarray(s, dtype=float), (D,))
    # the refined grid's size before any work (at most 2 radius / step + 1 levels a variable, cut to the box)
    for k, v in enumerate(problem.space.values):
        span = min(2.0 * float(rad[k]), float(np.max(v) - np.min(v)))
        levels = span / float(stp[k]) + 1.0
        if not levels <= MAX_LEVELS:
            raise SizeLimitError(f"step: the refined grid would have about {levels:.3g} levels for variable "
                                 f"{problem.space.names[k]!r} (radius {float(rad[k]):g}, step {float(stp[k]):g}); "
                                 f"at most {MAX_LEVELS:,} per variable")
    if radius is None and step is None and d.radius is None and 2**D > max(refine_budget, 2):
        raise SizeLimitError(f"refine_budget: the smallest refined grid, 2 levels for each of the {D} variables, "
                             f"holds {fmt_count(2**D)} states, over the budget of {fmt_count(refine_budget)}; give "
                             "radius and step (a radius below the step keeps a variable's value) or use method "
                             "'random' / 'quantum-random'")
    return rad, stp


def two_stage(
    problem: Problem,
    method: str,
    first: Callable[[Problem, int, np.random.Generator], SearchResult],
    second: Callable[[Problem, np.random.Generator], SearchResult],
    *,
    n_samples: int | None,
    radius: Any,
    step: Any,
    refine_budget: int,
    rng: Any,
    stage_names: tuple[str, str],
) -> SearchResult:
    """Run ``first(problem, n_samples, gen)``, then ``second(refined_problem, gen)`` on the
    grid refined around the first stage's state; combine them (:func:`combine_stages`).

    The history has one record per stage (``N``, ``x``, ``fun``, oracle calls, wall time;
    the refined grid's levels and windows); ``info['stage_info']`` keeps each stage's info.

    The refined grid is cut to the original grid's bounds (:meth:`SearchSpace.refine`), so
    the answer always lies inside the original box, and it contains the first stage's state,
    so the refined stage's exhaustive search can only improve on it. The answer may be a
    state of the refined grid and not of the original one: ``info['on_original_grid']``
    says which, ``info['refined_grid']`` gives the refined grid (levels, N, bounds and step
    per variable) and the message says so (see :func:`~qtraj.result.combine_stages`).
    """
    clock = RunClock()
    n = problem.search_defaults.n_samples(n_samples, problem.space.size)
    rad, stp = refinement_windows(problem, radius, step, refine_budget)
    seed, gen = seeded(rng)
    one = first(problem, n, gen)
    with clock.phase("refine"):
        fine_space = problem.space.refine(one.x, rad, stp)
        fine = problem.with_space(fine_space, name=f"{problem.name}/refined")
    two = second(fine, gen)
    history = (
        {"stage": stage_names[0], "samples": n, "N": one.info.get("N", problem.space.size),
         "oracle_calls": one.oracle_calls, "x": list(one.x), "fun": one.fun, "wall_time_s": one.wall_time_s},
        {"stage": stage_names[1], "levels": list(fine_space.levels), "N": fine_space.size,
         "radius": rad.tolist(), "step": stp.tolist(), "oracle_calls": two.oracle_calls,
         "x": list(two.x), "fun": two.fun, "wall_time_s": two.wall_time_s},
    )
    info: dict[str, Any] = {"N": problem.space.size, "refined_N": fine_space.size,
                            "refined_levels": list(fine_space.levels),
                            "refined_grid": {"levels": list(fine_space.levels), "N": fine_space.size,
                                             "bounds": [list(b) for b in fine_space.bounds], "step": stp.tolist(),
                                             "center": list(one.x)},
                            "stage_info": [one.info, two.info]}
    if "backend" in two.info:
        info["backend"] = two.info["backend"]
    return combine_stages(one, two, problem=problem.name, method=method, seed=seed, history=history, info=info,
                          coarse_space=problem.space, refined_space=fine_space, phases_s=clock.phases,
                          wall_time_s=clock.elapsed())
