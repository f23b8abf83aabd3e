r"""The brachistochrone (paper, Section 6.1).

A bead starts at rest at ``(x0, y0)`` and slides without friction to ``(x1, y1)``,
``y1 < y0``. Its speed after dropping to height ``y`` is ``sqrt(2 g (y0 - y))``, so the
travel time of a path ``y(x)`` is

.. math:: T[y] = \int_{x_0}^{x_1} \sqrt{\frac{1 + y'(x)^2}{2 g\,(y_0 - y(x))}}\,dx .

(The paper prints ``2 g y`` in the denominator; its numbers are reproduced only with
the drop ``y0 - y``, see ``PAPER-NOTES.md``.) The integrand is singular like
``1/sqrt(x - x0)`` at the start; the substitution ``x = x0 + s**2`` removes that and
makes the integrand smooth in ``s``, so Gauss-Legendre in ``s`` converges fast.

A path is *infeasible* (``T = +inf``) if it does not descend from the start
(``y'(x0) >= 0``: the bead never moves, or the integral diverges) or reaches the start
height again anywhere in ``(x0, x1]``.

Discretizations provided here:

* :class:`PolynomialBrachistochrone`: paths linear in the free variables,
  ``y(x) = c(x) + sum_k v_k B_k(x)`` with polynomial ``c, B_k``. Two families:
  global Lagrange interpolation through nodes (physical space, Examples A-C) and
  Chebyshev-bounded monomial coefficients (coefficient space, Example D).
* :class:`PiecewiseLinearBrachistochrone`: straight segments between nodes; the time
  is a sum of exact per-segment times, a separable cost.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from numpy.polynomial import Chebyshev

from ...space import SearchSpace
from .._quadrature import adaptive_gauss, gauss_legendre
from ..base import PaperRecord, Problem, Term
from .arithmetic_model import BrachistochroneArithmetic

__all__ = [
    "Brachistochrone",
    "Cycloid",
    "PathFamily",
    "PolynomialBrachistochrone",
    "PiecewiseLinearBrachistochrone",
    "lagrange_family",
    "coefficient_family",
    "chebyshev_coefficient_bounds",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

# ---------------------------------------------------------------------------
# physics
@dataclass(frozen=True)
class Cycloid:
    """The exact brachistochrone: ``x = x0 + R (t - sin t)``, ``y = y0 - R (1 - cos t)``."""

    x0: float
    y0: float
    radius: float
    theta_end: float
    g: float

    @property
    def time(self) -> float:
        """Travel time ``theta_end * sqrt(R / g)``."""
        return self.theta_end * math.sqrt(self.radius / self.g)

    def theta_of_x(self, x: Any) -> FloatArray:
        """Cycloid parameter at abscissa ``x`` (vectorized bisection, exact to rounding)."""
        u = (np.asarray(x, dtype=float) - self.x0) / self.radius
        lo = np.zeros_like(u)
        hi = np.full_like(u, 2 * math.pi)
        for _ in range(64):
            mid = 0.5 * (lo + hi)
            f = mid - np.sin(mid) - u
            lo = np.where(f < 0, mid, lo)
            hi = np.where(f < 0, hi, mid)
        return np.asarray(0.5 * (lo + hi), dtype=float)

    def y(self, x: Any) -> FloatArray:
        """The cycloid's height at abscissa ``x``."""
        return np.asarray(self.y0 - self.radius * (1 - np.cos(self.theta_of_x(x))), dtype=float)


@dataclass(frozen=True)
class Brachistochrone:
    """Boundary data and gravity: start ``(x0, y0)`` at rest, end ``(x1, y1)``."""

    start: tuple[float, float] = (0.0, 2.0)
    end: tuple[float, float] = (math.pi, 0.0)
    g: float = 9.8

    def __post_init__(self) -> None:
        if len(self.start) != 2 or len(self.end) != 2:
            raise ValueError(f"start, end: expected (x, y) pairs, got start={self.start}, end={self.end}")
        (x0, y0), (x1, y1) = self.start, self.end
        if not all(math.isfinite(v) for v in (x0, y0, x1, y1)):
            raise ValueError(f"start, end: coordinates must be finite, got start={self.start}, end={self.end}")
        if not x1 > x0:
            raise ValueError(f"end: need x1 > x0, got start={self.start}, end={self.end}")
        if not y1 < y0:
            raise ValueError(f"end: need y1 < y0 (the end below the start), got {self.start}, {self.end}")
        if not (self.g > 0 and math.isfinite(self.g)):
            raise ValueError(f"g: must be a positive finite number, got {self.g}")

    @property
    def span(self) -> float:
        return self.end[0] - self.start[0]

    def cycloid(self) -> Cycloid:
        """The exact solution through start and end (solves ``(t - sin t)/(1 - cos t) = dx/dh``)."""
        from scipy.optimize import brentq

        dx = self.end[0] - self.start[0]
        dh = self.start[1] - self.end[1]
        ratio = dx / dh
        th = brentq(lambda t: (t - math.sin(t)) - ratio * (1 - math.cos(t)), min(1e-2, ratio), 2 * math.pi - 1e-12, xtol=1e-15, rtol=1e-15)
        radius = dh / (1 - math.cos(th))
        return Cycloid(self.start[0], self.start[1], radius, th, self.g)

    def time_of_polynomial(self, path: Chebyshev, rtol: float = 1e-13) -> float:
        """Accurate travel time of a polynomial path through the start (``+inf`` if infeasible).

        With ``x = x0 + s^2`` and the depth quotient ``q(x) = (y0 - y(x)) / (x - x0)`` (a
        polynomial, formed by exact division so there is no cancellation near the start)
        the integrand is ``2 sqrt((1 + y'^2) / (2 g q))``, smooth on ``[0, sqrt(x1 - x0)]``.
        """
        q = depth_quotient(path, self.start)
        if not quotient_feasible(q, self.start, self.end):
            return math.inf
        dpath = path.deriv()
        x0 = self.start[0]
        c = 2.0 / math.sqrt(2 * self.g)

        def f(s: np.ndarray) -> np.ndarray:
            x = x0 + s * s
            yp = dpath(x)
            out: np.ndarray = c * np.sqrt((1 + yp * yp) / q(x))
            return out

        return adaptive_gauss(f, 0.0, math.sqrt(self.span), rtol=rtol)

    def segment_time(self, xa: float | FloatArray, ya: float | FloatArray, xb: float | FloatArray,
                     yb: float | FloatArray) -> np.ndarray:
        """Exact time along straight segments (vectorized), ``+inf`` where infeasible.

        With depths ``h = y0 - y`` and length ``l``: ``t = 2 l / (sqrt(2g) (sqrt(ha) + sqrt(hb)))``.
        """
        y0 = self.start[1]
        ha = y0 - np.asarray(ya, dtype=float)
        hb = y0 - np.asarray(yb, dtype=float)
        length = np.hypot(np.asarray(xb, dtype=float) - xa, np.asarray(yb, dtype=float) - ya)
        with np.errstate(invalid="ignore", divide="ignore"):
            t = 2.0 * length / (math.sqrt(2 * self.g) * (np.sqrt(np.maximum(ha, 0)) + np.sqrt(np.maximum(hb, 0))))
        bad = (ha < 0) | (hb < 0) | ((ha <= 0) & (hb <= 0))
        return np.where(bad, np.inf, t)


def depth_quotient(path: Chebyshev, start: tuple[float, float]) -> Chebyshev:
    """``q(x) = (y0 - y(x)) / (x - x0)`` as a polynomial (the remainder, ~rounding, is dropped)."""
    x0, y0 = start
    lin = Chebyshev.identity(domain=path.domain, window=path.window) - x0
    quo: Chebyshev
    quo, _ = divmod(y0 - path, lin)
    return quo


def quotient_feasible(q: Chebyshev, start: tuple[float, float], end: tuple[float, float]) -> bool:
    """True iff ``q > 0`` on ``[x0, x1]``: the path descends from the start (``q(x0) = -y'(x0)``)
    and never regains the start height. Checked by root finding and on a dense sample."""
    x0, x1 = start[0], end[0]
    L = x1 - x0
    if not q(x0) > 0:
        return False
    if q.degree() > 0:
        roots = q.roots()
        real = roots[np.abs(roots.imag) <= 1e-9 * (1 + np.abs(roots.real))].real
        if np.any((real >= x0 - 1e-12 * L) & (real <= x1 + 1e-12 * L)):
            return False
    xs = np.linspace(x0, x1, 2049)
    return bool(np.all(q(xs) > 0))


def polynomial_path_feasible(path: Chebyshev, start: tuple[float, float], end: tuple[float, float]) -> bool:
    """True iff ``y'(x0) < 0`` and ``y(x) < y0`` on ``(x0, x1]``."""
    return quotient_feasible(depth_quotient(path, start), start, end)


# ---------------------------------------------------------------------------
# path families (paths linear in the free variables)
@dataclass(frozen=True)
class PathFamily:
    """``y(x) = base(x) + sum_k v_k basis[k](x)`` with polynomial base and basis.

    ``kind`` is ``"lagrange"`` (free variables are node heights) or ``"coefficient"``
    (free variables are the Chebyshev-scaled coefficients ``b_2 .. b_n``).
    """

    kind: str
    base: Chebyshev
    basis: tuple[Chebyshev, ...]
    names: tuple[str, ...]
    nodes: tuple[float, ...] | None = None  # Lagrange abscissae (all, incl. fixed ends)

    def path(self, values: Sequence[float]) -> Chebyshev:
        v = np.asarray(values, dtype=float).reshape(-1)
        if v.size != len(self.basis):
            raise ValueError(f"values: expected {len(self.basis)} values, got {v.size}")
        p = self.base
        for vk, bk in zip(v, self.basis, strict=True):
            p = p + vk * bk
        return p


def lagrange_family(nodes: Sequence[float], start: tuple[float, float], end: tuple[float, float]) -> PathFamily:
    """Global Lagrange interpolation through ``nodes`` (first and last are the fixed ends)."""
    xn = np.asarray(nodes, dtype=float)
    if xn.ndim != 1 or xn.size < 3:
        raise ValueError("nodes: need at least 3 abscissae (two fixed ends and one free node)")
    if not np.all(np.diff(xn) > 0):
        raise ValueError("nodes: abscissae must be strictly increasing")
    if not (math.isclose(xn[0], start[0], abs_tol=1e-12) and math.isclose(xn[-1], end[0], abs_tol=1e-12)):
        raise ValueError(f"nodes: must start at x0={start[0]} and end at x1={end[0]}")
    n = xn.size - 1
    dom = [xn[0], xn[-1]]

    def card(k: int) -> Chebyshev:
        e = np.zeros(n + 1)
        e[k] = 1.0
        return Chebyshev.fit(xn, e, n, domain=dom, window=[-1, 1])

    base = start[1] * card(0) + end[1] * card(n)
    basis = tuple(card(k) for k in range(1, n))
    names = tuple(f"y({x:.6g})" for x in xn[1:-1])
    return PathFamily("lagrange", base, basis, names, tuple(float(x) for x in xn))


def chebyshev_coefficient_bounds(degree: int) -> FloatArray:
    """Bounds ``|b_j| <= B_j`` (j = 0..degree) for ``|sum b_j u^j| <= 1`` on ``[-1, 1]``.

    Paper, relations (6.6)-(6.7) (Rahman & Schmeisser, Theorems 16.3.1-2): coefficients of
    the same parity as ``degree`` are bounded by those of ``T_degree``, the others by
    those of ``T_{degree-1}``.
    """
    if degree < 2:
        raise ValueError(f"degree: need >= 2, got {degree}")
    tn = np.polynomial.chebyshev.cheb2poly([0] * degree + [1])
    tm = np.polynomial.chebyshev.cheb2poly([0] * (degree - 1) + [1])
    out = np.empty(degree + 1)
    for j in range(degree + 1):
        out[j] = abs(tn[j]) if (degree - j) % 2 == 0 else abs(tm[j])
    return out


def coefficient_family(degree: int, start: tuple[float, float], end: tuple[float, float],
                       bound: float = 2.0) -> PathFamily:
    """Coefficient space (paper, Section 6.1.2).

    ``y(x) / bound = sum_j b_j u^j`` with ``u = 2 (x - x0)/(x1 - x0) - 1`` mapping the span to
    ``[-1, 1]`` (the paper's ``b_n``; ``bound = 2`` is the paper's ``|y| <= 2``). ``b_0, b_1``
    follow from the boundary conditions, so ``b_2 .. b_degree`` are the free variables.
    """
    x0, y0 = start
    x1, y1 = end
    dom = [x0, x1]
    u = Chebyshev([0, 1], domain=dom)  # u(x) on [x0, x1] is T_1 of the mapped variable
    one = Chebyshev([1], domain=dom)
    base = bound * ((y1 + y0) / (2 * bound) * one + (y1 - y0) / (2 * bound) * u)
    basis = []
    for j in range(2, degree + 1):
        uj = Chebyshev(np.polynomial.chebyshev.poly2cheb([0] * j + [1]), domain=dom)
        even = 1.0 if j % 2 == 0 else 0.0
        odd = 1.0 - even
        basis.append(bound * (uj - even * one - odd * u))
    names = tuple(f"b{j}" for j in range(2, degree + 1))
    return PathFamily("coefficient", base, tuple(basis), names, None)


def monomial_coefficients(path: Chebyshev) -> np.ndarray:
    """Coefficients ``a_i`` of ``y(x) = sum a_i x^i`` (the paper's printed form)."""
    return path.convert(kind=np.polynomial.Polynomial, domain=[-1, 1], window=[-1, 1]).coef


# ---------------------------------------------------------------------------
class _BrachistochroneBase(Problem):
    objective_name = "time"
    maximize = False
    capabilities = frozenset({"reference", "figures"})

    def __init__(self, name: str, space: SearchSpace, physics: Brachistochrone, paper: PaperRecord | None = None):
        super().__init__(name, space, paper)
        self.physics = physics

    def reference(self) -> dict[str, Any]:
        c = self.physics.cycloid()
        return {"objective": c.time, "name": "cycloid", "radius": c.radius, "theta_end": c.theta_end}

    def report_lines(self, values: Any) -> list[tuple[str, str]]:
        """The state's RMSE against the cycloid and its monomial coefficients (when it has them)."""
        desc = self.describe(values)
        out: list[tuple[str, str]] = []
        for key, label in (("rmse_vs_cycloid", "rmse (cycloid)"), ("coefficients", "coefficients")):
            if key in desc:
                val = desc[key]
                out.append((label, ", ".join(f"{c:.6g}" for c in val) if isinstance(val, list) else f"{val:.6g}"))
        return out

    def plot(self, values: Any, path: str | os.PathLike[str]) -> list[Path]:
        """The state's path against the cycloid, as one PNG."""
        from .figures import plot_brachistochrone

        return plot_brachistochrone(self, values, path)

    def _errors(self, xs: np.ndarray, ys: np.ndarray, time: float) -> dict[str, Any]:
        cyc = self.physics.cycloid()
        rmse = float(np.sqrt(np.mean((ys - cyc.y(xs)) ** 2)))
        return {
            "time": time,
            "error_percent": 100.0 * (time - cyc.time) / cyc.time if np.isfinite(time) else math.inf,
            "rmse_vs_cycloid": rmse,
        }


class PolynomialBrachistochrone(_BrachistochroneBase):
    """Brachistochrone over a linear family of polynomial paths.

    The batch cost is Gauss-Legendre with ``quad_points`` nodes in ``s`` (``x = x0 + s^2``).
    For near-optimal paths (within 1 % of the optimum) it agrees with the accurate
    quadrature to better than 1e-9 at 32 nodes (tested); wiggly paths far from the
    optimum can be off by 1e-5 and more, which never matters for the ranking at the top.
    The finalists of every search are re-evaluated with :meth:`accurate_cost` (a
    root-finding feasibility check plus adaptive quadrature), and exhaustive search
    checks that its finalists include every state within ``batch_rtol`` of the best.
    """

    #: the cycloid, figures, the arithmetic oracle's cost model (:meth:`arithmetic_model`) and
    #: its circuit (:meth:`reversible_cost`)
    capabilities = frozenset({"reference", "figures", "arithmetic"})
    exhaustive_rate = 8e6
    parallel_inside = True
    # measured: <= 3e-10 relative for states within 1 % of the optimum at 32 nodes
    # (tests/test_brachistochrone.py); 1e-8 leaves a wide margin
    batch_rtol = 1e-8

    def __init__(
        self,
        name: str,
        space: SearchSpace,
        family: PathFamily,
        physics: Brachistochrone | None = None,
        paper: PaperRecord | None = None,
        quad_points: int = 32,
    ):
        physics = physics or Brachistochrone()
        super().__init__(name, space, physics, paper)
        if space.ndim != len(family.basis):
            raise ValueError(f"space: has {space.ndim} variables, the path family {len(family.basis)}")
        if quad_points < 4:
            raise ValueError(f"quad_points: need >= 4, got {quad_points}")
        self.family = family
        self.quad_points = int(quad_points)
        t, w = gauss_legendre(self.quad_points)
        S = math.sqrt(physics.span)
        s = 0.5 * (t + 1) * S
        x = physics.start[0] + s * s
        x0 = physics.start[0]
        # integrand in s: 2 sqrt((1 + y'^2) / (2 g q(x))), q the depth quotient (linear in v)
        self._wq = (w * 0.5 * S) * 2.0 / math.sqrt(2 * physics.g)
        self._xq = x
        xq1 = np.append(x, x0)  # column Q: q(x0) = -y'(x0), the start-slope check
        zero = Chebyshev([0.0], domain=family.base.domain, window=family.base.window)
        qbase = depth_quotient(family.base, physics.start)
        qbasis = [depth_quotient(b, (x0, 0.0)) - zero for b in family.basis]  # (0 - B_k)/(x - x0)
        self._BQ = np.array([qb(xq1) for qb in qbasis])  # (D, Q+1)
        self._BD = np.array([b.deriv()(x) for b in family.basis])  # (D, Q)
        self._cQ = qbase(xq1)
        self._cD = family.base.deriv()(x)
        self._tables: tuple[IntArray, FloatArray, FloatArray] | None = None

    def with_space(self, space: SearchSpace, name: str | None = None) -> PolynomialBrachistochrone:
        return PolynomialBrachistochrone(name or self.name, space, self.family, self.physics, None, self.quad_points)

    def arithmetic_model(self) -> BrachistochroneArithmetic:
        """The cost model of the reversible quadrature (capability ``"arithmetic"``; uniform grids only)."""
        return BrachistochroneArithmetic(self)

    def path(self, values: Sequence[float]) -> Chebyshev:
        return self.family.path(values)

    def reversible_cost(self, fraction_bits: int | None = None, **options: Any) -> Any:
        """The batch cost as a reversible fixed-point circuit (capability ``"arithmetic"``):
        a :class:`~.arithmetic.BrachistochroneReversibleCost` (options: ``tolerance``,
        ``cap_factor``; see :mod:`.arithmetic`)."""
        from .arithmetic import BrachistochroneReversibleCost

        unknown = set(options) - {"tolerance", "cap_factor"}
        if unknown:
            raise TypeError(f"reversible_cost: unknown option(s) {sorted(unknown)} (accepted: fraction_bits, tolerance, cap_factor)")
        return BrachistochroneReversibleCost(self, fraction_bits, **options)

    def cost_values(self, values: np.ndarray) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        if v.ndim != 2 or v.shape[1] != self.space.ndim:
            raise ValueError(f"values: expected shape (n, {self.space.ndim}), got {v.shape}")
        out = np.empty(v.shape[0])
        for lo in range(0, v.shape[0], 1 << 15):
            vb = v[lo : lo + (1 << 15)]
            Qd = self._cQ + vb @ self._BQ
            Dv = self._cD + vb @ self._BD
            ok = Qd.min(axis=1) > 0
            with np.errstate(invalid="ignore", divide="ignore"):
                T = np.sqrt((1 + Dv**2) / Qd[:, :-1]) @ self._wq
            out[lo : lo + vb.shape[0]] = np.where(ok, T, np.inf)
        return out

    def _kernel_tables(self) -> tuple[IntArray, FloatArray, FloatArray]:
        if self._tables is None:
            D = self.space.ndim
            Lmax = max(self.space.levels)
            Q = self.quad_points
            TQ = np.zeros((D, Lmax, Q + 1))
            TD = np.zeros((D, Lmax, Q))
            for k, vals in enumerate(self.space.values):
                TQ[k, : vals.size] = vals[:, None] * self._BQ[k]
                TD[k, : vals.size] = vals[:, None] * self._BD[k]
            self._tables = (np.array(self.space.levels, dtype=np.int64), TQ, TD)
        return self._tables

    def cost_range(self, start: int, stop: int) -> np.ndarray:
        if not self.space.small:
            return super().cost_range(start, stop)
        from ._kernels import linear_path_costs

        levels, TQ, TD = self._kernel_tables()
        out = np.empty(stop - start)
        linear_path_costs(int(start), int(stop - start), levels, TQ, TD, self._cQ, self._cD, self._wq, out)
        return out

    def range_topk(self, start: int, stop: int, k: int) -> tuple[np.ndarray, np.ndarray]:
        if not self.space.small:
            return super().range_topk(start, stop, k)
        from ._kernels import linear_path_topk

        levels, TQ, TD = self._kernel_tables()
        c, i = linear_path_topk(int(start), int(stop - start), levels, TQ, TD, self._cQ, self._cD, self._wq, int(k))
        keep = i >= 0
        return i[keep], c[keep]

    def accurate_cost(self, values: Any) -> float:
        return self.physics.time_of_polynomial(self.path(values))

    def describe(self, values: Any) -> dict[str, Any]:
        p = self.path(values)
        t = self.accurate_cost(values)
        xs = np.linspace(self.physics.start[0], self.physics.end[0], 1001)
        d = {"coefficients": monomial_coefficients(p).tolist()}
        if self.family.nodes is not None:
            d["nodes_x"] = list(self.family.nodes)
            d["nodes_y"] = [self.physics.start[1], *map(float, values), self.physics.end[1]]
        d.update(self._errors(xs, p(xs), t))
        return d

    def path_xy(self, values: Any, n: int = 401) -> tuple[np.ndarray, np.ndarray]:
        xs = np.linspace(self.physics.start[0], self.physics.end[0], n)
        return xs, self.path(values)(xs)


class PiecewiseLinearBrachistochrone(_BrachistochroneBase):
    """Straight segments between nodes ``x_0 < ... < x_n``; interior heights are free.

    ``T = sum_k t(x_k, y_k, x_{k+1}, y_{k+1})`` with the exact segment time, so the cost is
    separable over neighbouring nodes (:meth:`separable_terms`) and is solved exactly by
    dynamic programming (:func:`qtraj.classical.dynamic_programming`).
    """

    capabilities = frozenset({"separable", "reference", "figures"})

    exhaustive_rate = 2e7

    def __init__(self, name: str, space: SearchSpace, nodes: Sequence[float] | FloatArray, physics: Brachistochrone | None = None, paper: PaperRecord | None = None):
        physics = physics or Brachistochrone()
        super().__init__(name, space, physics, paper)
        xn = np.asarray(nodes, dtype=float)
        if xn.size != space.ndim + 2 or not np.all(np.diff(xn) > 0):
            raise ValueError(f"nodes: need {space.ndim + 2} increasing abscissae, got {xn.size}")
        self.nodes = xn

    def with_space(self, space: SearchSpace, name: str | None = None) -> PiecewiseLinearBrachistochrone:
        return PiecewiseLinearBrachistochrone(name or self.name, space, self.nodes, self.physics)

    def _full(self, values: np.ndarray) -> np.ndarray:
        n = values.shape[0]
        y = np.empty((n, values.shape[1] + 2))
        y[:, 0] = self.physics.start[1]
        y[:, -1] = self.physics.end[1]
        y[:, 1:-1] = values
        return y

    def cost_values(self, values: np.ndarray) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        if v.ndim != 2 or v.shape[1] != self.space.ndim:
            raise ValueError(f"values: expected shape (n, {self.space.ndim}), got {v.shape}")
        y = self._full(v)
        x = self.nodes
        t = self.physics.segment_time(x[:-1], y[:, :-1], x[1:], y[:, 1:])
        total: np.ndarray = t.sum(axis=1)
        return total

    def separable_terms(self) -> tuple[float, list[Term]]:
        """One unary term for the first and last segment, a pair term for each inner one."""
        x = self.nodes
        vals = self.space.values
        y0, y1 = self.physics.start[1], self.physics.end[1]
        D = self.space.ndim
        seg = self.physics.segment_time
        terms = [Term((0,), seg(x[0], y0, x[1], vals[0]))]
        for k in range(D - 1):
            terms.append(Term((k, k + 1), seg(x[k + 1], vals[k][:, None], x[k + 2], vals[k + 1][None, :])))
        terms.append(Term((D - 1,), seg(x[D], vals[D - 1], x[D + 1], y1)))
        if D == 1:  # both unary terms sit on variable 0
            terms = [Term((0,), terms[0].table + terms[1].table)]
        return 0.0, terms

    def describe(self, values: Any) -> dict[str, Any]:
        v = np.asarray(values, dtype=float).reshape(1, -1)
        y = self._full(v)[0]
        t = float(self.cost_values(v)[0])
        xs = np.linspace(self.nodes[0], self.nodes[-1], 1001)
        d = {"nodes_x": self.nodes.tolist(), "nodes_y": y.tolist()}
        d.update(self._errors(xs, np.interp(xs, self.nodes, y), t))
        return d

    def path_xy(self, values: Any, n: int = 401) -> tuple[np.ndarray, np.ndarray]:
        v = np.asarray(values, dtype=float).reshape(1, -1)
        return self.nodes.copy(), self._full(v)[0]


