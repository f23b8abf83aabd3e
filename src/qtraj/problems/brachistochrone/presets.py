"""The brachistochrone presets of the paper (Examples A-F) and piecewise-linear variants.

Each preset records what the paper reports beside the builder of its grid; the
registry (:mod:`qtraj.problems.registry`) collects :data:`PRESETS` of every family.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..._limits import MAX_LAGRANGE_NODES, SizeLimitError
from ..._validation import ArgumentTypeError, check_float, check_int, check_levels
from ...space import SearchSpace
from ..base import PaperRecord, Preset, Problem, SearchDefaults
from .model import (
    Brachistochrone,
    PiecewiseLinearBrachistochrone,
    PolynomialBrachistochrone,
    chebyshev_coefficient_bounds,
    coefficient_family,
    lagrange_family,
)

__all__ = ["PRESETS"]

_ALL: list[Preset] = []


def _add(preset: Preset) -> None:
    _ALL.append(preset)


# ----------------------------------------------------------------- helpers
def _physics(g: float | None = None, start: Sequence[float] | None = None, end: Sequence[float] | None = None) -> Brachistochrone:
    kw: dict[str, Any] = {}
    if g is not None:
        kw["g"] = check_float("g", g)
    for key, val in (("start", start), ("end", end)):
        if val is not None:
            if isinstance(val, (str, bytes)) or not isinstance(val, (Sequence, np.ndarray)):
                raise ArgumentTypeError(f"{key}: expected an (x, y) pair, got {val!r}")
            kw[key] = tuple(check_float(key, v) for v in val)
    return Brachistochrone(**kw)


def _levels_list(levels: Any, D: int, default: Sequence[int]) -> list[int]:
    return check_levels(levels, D, default)


def _check_node_count(n: int, max_nodes: int | None) -> None:
    if n < 1:
        raise ValueError(f"nodes: need at least one free node, got {n}")
    if max_nodes is not None and n > max_nodes:
        raise SizeLimitError(f"nodes: at most {max_nodes} free nodes for a global polynomial path (interpolation "
                             f"through more is ill-conditioned; the piecewise-linear presets pwl-* take hundreds), got {n}")


def _interior_nodes(nodes: Any, default: Sequence[float], ph: Brachistochrone, max_nodes: int | None = None) -> list[float]:
    """``nodes`` = an int (that many evenly spaced free nodes) or the free abscissae."""
    x0, x1 = ph.start[0], ph.end[0]
    if nodes is None:
        return list(default)
    if isinstance(nodes, numbers.Integral) and not isinstance(nodes, bool):
        n = check_int("nodes", nodes, 1)
        _check_node_count(n, max_nodes)
        return [x0 + (x1 - x0) * k / (n + 1) for k in range(1, n + 1)]
    if isinstance(nodes, (str, bytes, numbers.Number)) or not isinstance(nodes, (Sequence, np.ndarray)):
        raise ArgumentTypeError(f"nodes: expected a node count (an integer) or a sequence of free abscissae, got {nodes!r}")
    try:
        xs = [check_float("nodes", v) for v in nodes]
    except TypeError:
        raise ArgumentTypeError(f"nodes: expected a node count (an integer) or a sequence of free abscissae, got {nodes!r}") from None
    _check_node_count(len(xs), max_nodes)
    full = [x0, *xs, x1]
    if not xs or any(b <= a for a, b in zip(full[:-1], full[1:], strict=True)):
        raise ValueError(f"nodes: free abscissae must be increasing and inside ({x0}, {x1})")
    return xs


def _lagrange_preset(name: str, default_interior: Sequence[float], default_levels: int, lo: float, hi: float, paper: PaperRecord | None, defaults: SearchDefaults | None = None) -> Callable[..., Problem]:
    def build(levels: int | Sequence[int] | None = None, nodes: int | Sequence[float] | None = None, g: float | None = None,
              start: Sequence[float] | None = None, end: Sequence[float] | None = None, quad_points: int = 32) -> Problem:
        ph = _physics(g, start, end)
        scale = (ph.end[0] - ph.start[0]) / math.pi  # presets are written for the span [0, pi]
        interior = [ph.start[0] + scale * x for x in default_interior] if nodes is None else _interior_nodes(nodes, default_interior, ph, MAX_LAGRANGE_NODES)
        xn = [ph.start[0], *interior, ph.end[0]]
        D = len(interior)
        L = _levels_list(levels, D, [default_levels] * D)
        space = SearchSpace.uniform([lo] * D, [hi] * D, L, names=[f"y{k + 1}" for k in range(D)])
        fam = lagrange_family(xn, ph.start, ph.end)
        pristine = levels is None and nodes is None and g is None and start is None and end is None
        prob = PolynomialBrachistochrone(name, space, fam, ph, paper if pristine else None, quad_points=quad_points)
        if defaults is not None and pristine:
            prob.search_defaults = defaults
        return prob

    return build


def _coefficient_preset(name: str, default_degree: int, default_levels: Sequence[int], paper: PaperRecord | None, half_open: bool = False) -> Callable[..., Problem]:
    def build(levels: int | Sequence[int] | None = None, degree: int | None = None, g: float | None = None,
              start: Sequence[float] | None = None, end: Sequence[float] | None = None, quad_points: int = 32) -> Problem:
        ph = _physics(g, start, end)
        # past ~40 the coefficient bounds and the Chebyshev fit overflow (the Lagrange nodes' limit)
        deg = default_degree if degree is None else check_int("degree", degree, 2, MAX_LAGRANGE_NODES)
        D = deg - 1
        dflt = list(default_levels) if deg == default_degree else [81] * D
        L = _levels_list(levels, D, dflt)
        B = chebyshev_coefficient_bounds(deg)[2:]
        names = [f"b{j}" for j in range(2, deg + 1)]
        if half_open and levels is None and deg == default_degree:
            # [-B, B) in L equal steps, the way the paper writes its other grids (Example F)
            space = SearchSpace([np.round(-b + 2 * b * np.arange(n) / n, 12) for b, n in zip(B, L, strict=True)], names)
        else:
            space = SearchSpace.uniform(-B, B, L, names=names)
        fam = coefficient_family(deg, ph.start, ph.end, bound=2.0)
        pristine = levels is None and degree is None and g is None and start is None and end is None
        return PolynomialBrachistochrone(name, space, fam, ph, paper if pristine else None, quad_points=quad_points)

    return build


def _example_f_space(levels: int | Sequence[int] | None = None) -> SearchSpace:
    """The paper's Example F grid as printed: 4 x 4 x 20 x 20 = 6400 states."""
    ranges = [(0.80, 0.95, 4), (0.45, 0.60, 4), (0.20, 0.39, 20), (0.00, 0.19, 20)]
    L = _levels_list(levels, 4, [r[2] for r in ranges])
    vals = [np.round(np.linspace(a, b, n), 12) if n > 1 else [0.5 * (a + b)] for (a, b, _), n in zip(ranges, L, strict=True)]
    return SearchSpace(vals, names=["y1", "y2", "y3", "y4"])


def _pwl_preset(name: str, segments: int, default_levels: int, lo: float, hi: float) -> Callable[..., Problem]:
    def build(levels: int | Sequence[int] | None = None, nodes: int | Sequence[float] | None = None, g: float | None = None,
              start: Sequence[float] | None = None, end: Sequence[float] | None = None) -> Problem:
        ph = _physics(g, start, end)
        x0, x1 = ph.start[0], ph.end[0]
        default = [x0 + (x1 - x0) * k / segments for k in range(1, segments)]
        interior = _interior_nodes(nodes, default, ph)
        D = len(interior)
        L = _levels_list(levels, D, [default_levels] * D)
        space = SearchSpace.uniform([lo] * D, [hi] * D, L, names=[f"y{k + 1}" for k in range(D)])
        return PiecewiseLinearBrachistochrone(name, space, [x0, *interior, x1], ph)

    return build


# ------------------------------------------------------------- the presets
_PI = math.pi
_PAPER_A = PaperRecord(
    example="A",
    size=2825761,
    objective=1.00946330885,
    error_percent=0.6,
    x=(0.95, 0.50, 0.20, 0.05),
    rmse=0.0431602981808,
    extra={
        "coefficients": [2, -2.72552840044871, 2.37999238659866, -1.34381393471665, 0.387647767429487, -0.0425490057689243],
        "example_E_random": {"samples": 5000, "objective": 1.00993422472, "error_percent": 0.7,
                             "coefficients": [2, -3.09025847836764, 2.99741834941916, -1.62937439584393, 0.427749260611848, 0.0425490057689243],
                             "x": (0.90, 0.55, 0.30, 0.10),
                             "note": "a5 printed +0.0425...; the sign must be negative (with +, y(pi) = 26)"},
        "example_F_hybrid": {"nfev": 8249, "objective": 1.00852712176, "error_percent": 0.5, "x": (0.90, 0.50, 0.21, 0.04),
                             "coefficients": [2, -3.05046974259466, 2.96364462153838, -1.7066436970901, 0.481217918188328, -0.0510588069227091],
                             "note": "text counts 3249 refined states; the grid as printed has 4*4*20*20 = 6400"},
        "quantum_cost_formula": {"IV": 4135, "V": 174, "VI": 314, "epsilon": 2.46},
    },
    notes="Table tab:title, Method I (physical space) and Examples E, F on the same grid",
)
_PAPER_B = PaperRecord("B", 2825761, 1.00960568357, 0.6, (1.05, 0.60, 0.10, 0.05), 0.0441659854713,
                       {"coefficients": [2, -2.72732233702330, 2.08090516797775, -0.962129500276245, 0.229887380333958, -0.0213407110121635]})
_C_X = (0.05, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 2.25, 2.5, 2.75, 2.9, 3.05)
_PAPER_C = PaperRecord("C", "201^12", 1.00436810144, 0.08, (1.78, 1.39, 1.07, 0.84, 0.65, 0.36, 0.16, 0.10, 0.05, 0.02, 0.01, 0.0),
                       0.00839381927831, {}, notes="last node printed as x = 3.14; qtraj uses the boundary x = pi")
_PAPER_D = PaperRecord("D", 85562001, 1.01067460259, 0.7, None, None,
                       {"coefficients": [2, -3.1831, 2.7559, -1.4449, 0.3942, -0.0418]},
                       notes="coefficients printed to 4 decimals; a1 follows from y(pi) = 0 (relation 6.8)")
_PAPER_D3 = PaperRecord("D (remark, cubic)", 1600, None, 1.4, None, None, {},
                        notes="degree-3 variant; the grid is not printed. qtraj reads 1600 = 40 x 40 as the half-open "
                              "grids b2 in {-2, -1.9, .., 1.9}, b3 in {-4, -3.8, .., 3.8}, which gives 1.36 % (paper: 1.4 %)")
_PAPER_F = PaperRecord("F", "3249 (text) / 6400 (grid as printed)", 1.00852712176, 0.5, (0.90, 0.50, 0.21, 0.04), None,
                       {"coefficients": _PAPER_A.extra["example_F_hybrid"]["coefficients"]})

_LAG_OVR = ("levels", "nodes", "g", "start", "end", "quad_points")

_add(Preset("paper-A", "Example A: Lagrange through x_k = k pi/5, 41 heights in [0, 2] per free node",
                _lagrange_preset("paper-A", [k * _PI / 5 for k in range(1, 5)], 41, 0.0, 2.0, _PAPER_A,
                                 SearchDefaults(samples=5000, radius=0.1, step=(0.05, 0.05, 0.01, 0.01))),
                _LAG_OVR, _PAPER_A))
_add(Preset("paper-B", "Example B: Lagrange through x = 0, 0.5, 1, 2.25, 2.5, pi; 41 heights in [0, 2]",
                _lagrange_preset("paper-B", [0.5, 1.0, 2.25, 2.5], 41, 0.0, 2.0, _PAPER_B), _LAG_OVR, _PAPER_B))
_add(Preset("paper-C", "Example C: 14 nodes, 201 heights in [0, 2] per free node (201^12 states)",
                _lagrange_preset("paper-C", list(_C_X), 201, 0.0, 2.0, _PAPER_C,
                                 SearchDefaults(samples=5000)), _LAG_OVR, _PAPER_C))
_add(Preset("paper-D", "Example D: degree-5 coefficient space, b2,b4 in [-8,8] (81), b3 in [-20,20] (81), b5 in [-16,16] (161)",
                _coefficient_preset("paper-D", 5, [81, 81, 81, 161], _PAPER_D), ("levels", "degree", "g", "start", "end", "quad_points"), _PAPER_D))
_add(Preset("paper-D3", "Remark after Example D: degree-3 coefficient space, b2 in [-2,2), b3 in [-4,4), 40 x 40 = 1600 states",
                _coefficient_preset("paper-D3", 3, [40, 40], _PAPER_D3, half_open=True), ("levels", "degree", "g", "start", "end", "quad_points"), _PAPER_D3))


def _build_f(levels: int | Sequence[int] | None = None, g: float | None = None, quad_points: int = 32) -> Problem:
    ph = _physics(g)
    fam = lagrange_family([k * ph.span / 5 for k in range(6)], ph.start, ph.end)
    pristine = levels is None and g is None
    return PolynomialBrachistochrone("paper-F", _example_f_space(levels), fam, ph, _PAPER_F if pristine else None, quad_points=quad_points)


_add(Preset("paper-F", "Example F fine grid as printed: y1 in {.80..0.95}, y2 in {.45..0.60} (step .05), y3 in {.20..0.39}, y4 in {.00..0.19} (step .01)",
                _build_f, ("levels", "g", "quad_points"), _PAPER_F))
_PWL_OVR = ("levels", "nodes", "g", "start", "end")
_add(Preset("pwl-5", "piecewise linear, 5 segments (x_k = k pi/5), 41 heights in [0, 2]: the Example A grid with straight pieces",
                _pwl_preset("pwl-5", 5, 41, 0.0, 2.0), _PWL_OVR, None, tags=("separable",)))
_add(Preset("pwl-20", "piecewise linear, 20 segments, 201 heights in [0, 2] (201^19 states: DP only)",
                _pwl_preset("pwl-20", 20, 201, 0.0, 2.0), _PWL_OVR, None, tags=("separable",)))
_add(Preset("pwl-50", "piecewise linear, 50 segments, 201 heights in [0, 2] (201^49 states: DP only; --polish for the continuous optimum)",
                _pwl_preset("pwl-50", 50, 201, 0.0, 2.0), _PWL_OVR, None, tags=("separable",)))
_add(Preset("pwl-200", "piecewise linear, 200 segments, 201 heights in [0, 2] (201^199 states: DP only; --polish for the continuous optimum)",
                _pwl_preset("pwl-200", 200, 201, 0.0, 2.0), _PWL_OVR, None, tags=("separable",)))
_add(Preset("pwl-small", "piecewise linear, 4 segments, 8 heights in [0, 2] (512 states, 9 index qubits)",
                _pwl_preset("pwl-small", 4, 8, 0.0, 2.0), _PWL_OVR, None, tags=("separable",)))

#: the brachistochrone presets, in the order ``qtraj list`` shows them
PRESETS: tuple[Preset, ...] = tuple(_ALL)
