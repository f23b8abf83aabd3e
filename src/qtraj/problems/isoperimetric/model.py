r"""The isoperimetric problem (paper, Section 6.2, Examples G, H, I).

A curve in polar coordinates, ``r = r(theta)`` for ``theta`` in ``[pi/2, pi]``, starts
at the origin (``r(pi/2) = 0``) and ends on the line ``theta = pi``. Its length is
fixed,

.. math:: \int_{\pi/2}^{\pi} \sqrt{r^2 + r'(\theta)^2}\,d\theta = \ell = \pi/3 ,

and the area between the curve and the line, :math:`A = \int_{\pi/2}^{\pi} r^2/2\,d\theta`,
is maximized. The exact optimum is the semicircle on the line, ``r = -d cos(theta)``
with diameter ``d = 2 ell / pi``: area ``ell^2 / (2 pi) = pi/18`` for ``ell = pi/3``.

**Node layout** (the one that reproduces the paper's printed coefficient lists, see
``PAPER-NOTES.md``; the text's ``theta_k = k pi / zeta`` does not match its tables)::

    theta_k = pi/2 + k pi / (2 (n + 1)),   k = 0 .. n;   n = 3, 5, 7 for G, H, I.

``r(theta_0) = r(pi/2) = 0`` is fixed; the ``n`` node values ``v_1 .. v_n`` are free,
each in ``{0, b/L, ..., b}`` (``b = 1``, ``L = 100``: 101 levels), so the grids have
``101^3, 101^5, 101^7`` states (the paper's ``101^4, 101^6, 101^8`` count the fixed
node too). ``theta = pi`` is *not* a node: the curve runs on from ``theta_n`` to ``pi``
along the interpolating polynomial ``p(theta) = sum_k v_k phi_k(theta)`` (degree n).
The scale ``c = ell / L[p]`` makes the length exactly ``ell``: ``r = c p``.

**Cost.** With ``I[p] = int p^2`` and ``L[p] = int sqrt(p^2 + p'^2)`` the area after
scaling is ``A = (ell^2 / 2) I[p] / L[p]^2``; the cost minimized is ``-A``
(``maximize = True``, ``objective_name = "area"``). ``A`` is invariant under
``v -> a v`` (``a > 0``): states on one ray through the origin are the *same curve*,
and ``b`` does not matter at all (it rescales every state).

**Feasibility** (``+inf`` cost otherwise):

* ``r(theta) >= 0`` on all of ``[pi/2, pi]``, not just at the nodes. ``r`` is a polar
  radius: where ``r < 0`` the point ``(r cos t, r sin t)`` lies in the opposite
  quadrant, below the line ``theta = pi``, the curve crosses the line, and
  ``int r^2/2`` no longer is the area between the curve and the line (it counts the
  swept area on the wrong side as positive). ``r >= 0`` also makes the closed curve
  (arc plus the segment of the line) simple, since every ray meets the arc once.
  Touching zero is allowed (``r(pi) = 0`` closes the curve at the origin, still on the
  line). Checked exactly: ``p = (theta - pi/2) q`` and ``q >= 0`` is certified on the
  Bernstein coefficients of ``q`` with de Casteljau subdivision; a tolerance of
  ``1e-12 * max|beta|`` allows round-off-sized dips.
* The all-zero state has no length (no curve, ``c`` undefined): infeasible.
* Negative node values (possible on refined grids of the hybrid methods) make
  ``r < 0`` at a node, so they are infeasible by the first rule.

**Batch vs accurate.** The batch cost (numba kernels behind ``cost_values``,
``cost_range``, ``range_topk``) integrates ``p^2`` and ``sqrt(p^2 + p'^2)`` with
``quad_points`` Gauss-Legendre nodes (default ``max(16, 2n + 8)``; ``p^2`` exactly). The
length integrand is smooth, and constant for the semicircle, so near the optimum the
rule is accurate to ``batch_rtol = 1e-7`` relative (measured: <= 4e-11 on paper-G,
<= 4e-8 on paper-H for states within 1% of pi/18); for wiggly curves far from the
optimum (near-double roots of ``p^2 + p'^2``) it can be off by ~1e-2, which never moves
such a state near the top. :meth:`accurate_cost` integrates ``p^2`` exactly (polynomial
antiderivative) and the length adaptively (``rtol = 1e-14``), and applies the same
feasibility test; the searches re-rank their finalists with it.

**Method I's hot path** is :meth:`IsoperimetricLagrange.range_topk`: an odometer over
the digits with partial sums (as the brachistochrone kernels), vectorized across the
101 values of the innermost node, which first screens each state by a rigorous upper
bound of its area (exact ``I`` over the squared length of an inscribed 8-chord polygon,
which is shorter than the curve) and runs the quadrature and the feasibility test only
for states that can still enter the running top-k. Every state is visited; ~1e-4 of
them reach the quadrature. ``cost_range`` gives exact costs of every state (slower: it
must decide feasibility everywhere).

**Scale invariance.** The area is a function of the ray of ``v`` only (``b`` and any
positive factor drop out); the kernels compute ``I / L^2`` in one pass and never solve
for ``c``. Rays = primitive digit vectors: :func:`distinct_curves` counts them (83% of
101^3, 96% of 101^5, 99% of 101^7 states: enumerating only those saves little). The
"normalised" states (largest digit = L) are 3, 5, 7% of the grids but miss most rays,
so they are not an exact reduction (on paper-G their best is 0.0092% below pi/18, the
grid's 0.0024%). What the structure does buy is the branch and bound.

**Exact search beyond brute force.**
:func:`~qtraj.problems.isoperimetric.branch_and_bound` (module
:mod:`~qtraj.problems.isoperimetric._branch_and_bound`; capability ``"branch-and-bound"``,
:meth:`IsoperimetricLagrange.branch_and_bound`) finds the grid optimum
with a certificate: ``sqrt(I)`` is a Euclidean norm of ``v`` and the length is bounded
below by the (convex, 1-homogeneous) length of an inscribed polygon, so ``sqrt(A)`` is
bounded by a ratio of two norms and boxes of digit space can be bounded rigorously and
discarded: paper-H (1.05e10 states) in 1.6 s, paper-I (1.07e14) in 25 min (2.4e9 boxes
bounded, 2 cores, a shared machine; brute force would take ~11 days at 1.1e8 states/s).

**Layout of the package.** This module holds the physics and the problem class; the
compiled kernels are in :mod:`._kernels`, the branch and bound in
:mod:`._branch_and_bound`, the figures in :mod:`.figures` and the paper's presets in
:mod:`.presets`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.polynomial import Chebyshev, Polynomial

from ..._validation import check_int
from ...result import SearchResult
from ...space import SearchSpace
from .._quadrature import adaptive_gauss, gauss_legendre
from ..base import PaperRecord, Problem
from ._kernels import _bern_nonneg, _bern_scratch, _iso_range, _iso_rows, _iso_topk
from .arithmetic_model import IsoperimetricArithmetic

__all__ = [
    "Isoperimetric",
    "Semicircle",
    "IsoperimetricLagrange",
    "paper_thetas",
    "distinct_curves",
    "bernstein_nonnegative",
]

THETA_START = 0.5 * math.pi
THETA_END = math.pi
#: relative tolerance of the r >= 0 test (on the Bernstein coefficients)
FEAS_TOL = 1e-12
#: sub-intervals with precomputed Bernstein coefficients for exact batch costs
_PIECES = 8
#: chords of the polygon that screens states in the top-k kernel
_FILTER_CHORDS = 8
#: the paper's printed maximum areas (Table tab:title_area)
_PAPER_AREA = {"G": 0.174442279371647, "H": 0.174481616034558, "I": 0.174531915079274}


# ---------------------------------------------------------------------------
# physics
@dataclass(frozen=True)
class Semicircle:
    """The exact optimum: ``r = -d cos(theta)`` on ``[pi/2, pi]`` (diameter ``d`` on the line)."""

    diameter: float

    @property
    def length(self) -> float:
        return 0.5 * math.pi * self.diameter

    @property
    def area(self) -> float:
        return math.pi * self.diameter**2 / 8.0

    def r(self, theta: Any) -> np.ndarray:
        r: np.ndarray = -self.diameter * np.cos(np.asarray(theta, dtype=float))
        return r


@dataclass(frozen=True)
class Isoperimetric:
    """Fixed length ``length`` (the paper: ``pi/3``) between ``theta = pi/2`` and the line ``theta = pi``."""

    length: float = math.pi / 3

    def __post_init__(self) -> None:
        if isinstance(self.length, bool) or not (isinstance(self.length, (int, float)) and math.isfinite(self.length) and self.length > 0):
            raise ValueError(f"length: must be a positive finite number, got {self.length!r}")

    def semicircle(self) -> Semicircle:
        return Semicircle(2.0 * self.length / math.pi)

    @property
    def area_constant(self) -> float:
        """``ell^2 / 2``: the area is ``area_constant * I[p] / L[p]^2``."""
        return 0.5 * self.length**2

    def reference(self) -> dict[str, Any]:
        s = self.semicircle()
        return {"objective": s.area, "name": "semicircle", "diameter": s.diameter, "length": self.length,
                "r": f"-{s.diameter:.15g} cos(theta)", "formula": "length^2 / (2 pi)"}


def paper_thetas(n: int) -> np.ndarray:
    """All nodes ``theta_k = pi/2 + k pi/(2(n+1))``, ``k = 0..n`` (``theta_0 = pi/2`` fixed)."""
    n = check_int("nodes", n, 1)
    return np.array([THETA_START + k * math.pi / (2 * (n + 1)) for k in range(n + 1)])


# ---------------------------------------------------------------------------
# feasibility
def bernstein_nonnegative(beta: Any, tol: float = FEAS_TOL) -> bool:
    """True iff ``sum_j beta_j B_{j,m}(t) >= -tol * max|beta|`` on ``[0, 1]`` (certified)."""
    b = np.ascontiguousarray(beta, dtype=float).reshape(-1)
    if b.size == 0 or not np.all(np.isfinite(b)):
        raise ValueError("beta: need a non-empty vector of finite Bernstein coefficients")
    atol = tol * float(np.max(np.abs(b)))
    _, stack, depth = _bern_scratch(b.size)
    return bool(_bern_nonneg(b, atol, stack, depth))


# ---------------------------------------------------------------------------
# the problem
def _chebyshev_basis(thetas_all: np.ndarray) -> list[Chebyshev]:
    """Lagrange cardinal polynomials phi_1..phi_n through all nodes (phi_0 is not needed: r_0 = 0)."""
    n = thetas_all.size - 1
    dom = [THETA_START, THETA_END]
    out = []
    for k in range(1, n + 1):
        e = np.zeros(n + 1)
        e[k] = 1.0
        out.append(Chebyshev.fit(thetas_all, e, n, domain=dom, window=[-1, 1]))
    return out


def _bernstein_of(q: Chebyshev, degree: int, a: float = THETA_START, b: float = THETA_END) -> np.ndarray:
    """Bernstein coefficients (degree ``degree``) of ``q`` on [a, b]."""
    mono = q.convert(kind=Polynomial, domain=[a, b], window=[0.0, 1.0]).coef
    c = np.zeros(degree + 1)
    c[: min(mono.size, degree + 1)] = mono[: degree + 1]
    beta = np.zeros(degree + 1)
    for j in range(degree + 1):
        beta[j] = sum(math.comb(j, i) / math.comb(degree, i) * c[i] for i in range(j + 1))
    return beta


class IsoperimetricLagrange(Problem):
    """Isoperimetric problem over global Lagrange polynomials through the nodes.

    Parameters
    ----------
    name, space:
        The problem's name and its grid (one variable per free node, values ``r_k >= 0``
        before scaling; any value sets work, e.g. the refined grids of the hybrid methods).
    thetas:
        The free nodes ``theta_1 < ... < theta_n`` in ``(pi/2, pi]`` (default: the paper's
        layout ``pi/2 + k pi/(2(n+1))``). ``theta_0 = pi/2`` with ``r = 0`` is always added.
    spec:
        :class:`Isoperimetric`, the fixed length (default ``pi/3``); kept as ``self.spec``
        (not ``physics``, which the plotting helpers read as a brachistochrone's).
    quad_points:
        Gauss-Legendre nodes of the batch cost (default ``max(16, 2n + 8)``).
    """

    #: certified branch and bound, the semicircle, figures, the arithmetic oracle's cost model (see :class:`~qtraj.problems.base.Problem`)
    capabilities = frozenset({"branch-and-bound", "reference", "figures", "arithmetic"})
    objective_name = "area"
    maximize = True
    #: states/s of the top-k kernel on 2 cores (paper-H: ~1e8 per core uncontended; conservative)
    exhaustive_rate = 5.0e7
    #: batch vs accurate cost for near-optimal states (area within 1% of pi/18): measured
    #: <= 4e-8 (paper-H, 18 nodes), <= 4e-11 (paper-G, 16 nodes)
    batch_rtol = 1e-7
    parallel_inside = True

    def __init__(
        self,
        name: str,
        space: SearchSpace,
        thetas: Sequence[float] | np.ndarray | None = None,
        spec: Isoperimetric | None = None,
        paper: PaperRecord | None = None,
        quad_points: int | None = None,
    ):
        super().__init__(name, space, paper)
        self.spec = spec or Isoperimetric()
        n = space.ndim
        if thetas is None:
            th = paper_thetas(n)[1:]
        else:
            th = np.asarray(thetas, dtype=float).reshape(-1)
        if th.size != n:
            raise ValueError(f"thetas: the space has {n} variables, got {th.size} free nodes")
        full = np.concatenate([[THETA_START], th])
        if not np.all(np.isfinite(th)) or not np.all(np.diff(full) > 0) or th[-1] > THETA_END + 1e-12:
            raise ValueError(f"thetas: free nodes must increase strictly inside (pi/2, pi], got {th.tolist()}")
        self.thetas = full
        self.quad_points = max(16, 2 * n + 8) if quad_points is None else check_int("quad_points", quad_points, 4)
        self.basis = _chebyshev_basis(full)
        self.dbasis = [b.deriv() for b in self.basis]
        lin = Chebyshev.identity(domain=[THETA_START, THETA_END], window=[-1, 1]) - THETA_START
        self.qbasis = [divmod(b, lin)[0] for b in self.basis]
        deg_q = n - 1
        self._Bq = np.array([_bernstein_of(q, deg_q) for q in self.qbasis])  # (n, n)
        self._gram = self._exact_gram()
        t, wgl = gauss_legendre(self.quad_points)
        half = 0.5 * (THETA_END - THETA_START)
        self._thq = THETA_START + half * (t + 1.0)
        self._w = np.ascontiguousarray(wgl * half)
        self._inv = np.ascontiguousarray(1.0 / (self._thq - THETA_START))
        Phi = np.array([b(self._thq) for b in self.basis])
        DPhi = np.array([b(self._thq) for b in self.dbasis])
        self._B = np.ascontiguousarray(np.concatenate([Phi, DPhi, self._Bq], axis=1))  # (n, 2Q + n)
        edges = np.linspace(THETA_START, THETA_END, _PIECES + 1)
        pieces = [np.array([_bernstein_of(q, deg_q, edges[i], edges[i + 1]) for q in self.qbasis]) for i in range(_PIECES)]
        #: with the Bernstein coefficients on _PIECES sub-intervals: exact costs certify r >= 0 faster
        self._Bp = np.ascontiguousarray(np.concatenate([self._B, *pieces], axis=1))
        # screening columns of the top-k kernel: p at n+1 Gauss nodes (exact I) and the chords
        # of the inscribed polygon at _FILTER_CHORDS + 1 equally spaced angles
        ta, wa = gauss_legendre(n + 1)
        tha = THETA_START + half * (ta + 1.0)
        self._wA = np.ascontiguousarray(wa * half)
        PhiA = np.array([b(tha) for b in self.basis])
        tj = np.linspace(THETA_START, THETA_END, _FILTER_CHORDS + 1)
        Pt = np.array([b(tj) for b in self.basis])
        CX = Pt[:, 1:] * np.cos(tj[1:]) - Pt[:, :-1] * np.cos(tj[:-1])
        CY = Pt[:, 1:] * np.sin(tj[1:]) - Pt[:, :-1] * np.sin(tj[:-1])
        self._Bk = np.ascontiguousarray(np.concatenate([PhiA, CX, CY, self._Bp], axis=1))
        self._const = self.spec.area_constant
        self._tables: tuple[np.ndarray, np.ndarray] | None = None

    # ------------------------------------------------------------------ set-up
    def _exact_gram(self) -> np.ndarray:
        n = len(self.basis)
        G = np.empty((n, n))
        for i in range(n):
            for j in range(i, n):
                prim = (self.basis[i] * self.basis[j]).integ()
                G[i, j] = G[j, i] = prim(THETA_END) - prim(THETA_START)
        return G

    def with_space(self, space: SearchSpace, name: str | None = None) -> IsoperimetricLagrange:
        return IsoperimetricLagrange(name or self.name, space, self.thetas[1:], self.spec, None, self.quad_points)

    def _check_values(self, values: Any) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        if v.ndim != 2 or v.shape[1] != self.space.ndim:
            raise ValueError(f"values: expected shape (n, {self.space.ndim}), got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise ValueError("values: must be finite")
        return np.ascontiguousarray(v)

    def _one(self, values: Any) -> np.ndarray:
        v = np.asarray(values, dtype=float).reshape(-1)
        if v.size != self.space.ndim:
            raise ValueError(f"values: expected {self.space.ndim} node values, got {v.size}")
        if not np.all(np.isfinite(v)):
            raise ValueError("values: must be finite")
        return v

    # ------------------------------------------------------------------- curve
    def polynomial(self, values: Any) -> Chebyshev:
        """``p(theta) = sum_k v_k phi_k(theta)`` before scaling (``r = c p``)."""
        v = self._one(values)
        p = 0.0 * self.basis[0]
        for vk, bk in zip(v, self.basis, strict=True):
            p = p + vk * bk
        return p

    def feasible(self, values: Any) -> bool:
        """``r >= 0`` on ``[pi/2, pi]`` (certified, see the module docstring) and ``r`` not identically 0."""
        v = self._one(values)
        beta = v @ self._Bq
        if not np.max(np.abs(beta)) > 0:
            return False
        return bernstein_nonnegative(beta, FEAS_TOL)

    def unscaled_length(self, values: Any, rtol: float = 1e-14) -> float:
        """``L[p] = int sqrt(p^2 + p'^2)`` by adaptive Gauss-Legendre."""
        p = self.polynomial(values)
        dp = p.deriv()

        def f(th: np.ndarray) -> np.ndarray:
            a = p(th)
            b = dp(th)
            out: np.ndarray = np.sqrt(a * a + b * b)
            return out

        return adaptive_gauss(f, THETA_START, THETA_END, rtol=rtol)

    def unscaled_area_integral(self, values: Any) -> float:
        """``I[p] = int p^2`` exactly (polynomial antiderivative)."""
        v = self._one(values)
        return float(v @ self._gram @ v)

    def scale(self, values: Any) -> float:
        """``c = length / L[p]``: ``r = c p`` has the prescribed length (``nan`` for p = 0)."""
        L = self.unscaled_length(values)
        return self.spec.length / L if L > 0 else math.nan

    def curve(self, values: Any) -> Chebyshev:
        """The scaled curve ``r(theta) = c p(theta)``."""
        return self.scale(values) * self.polynomial(values)

    def area(self, values: Any) -> float:
        """Accurate area after scaling (``nan`` if p = 0); feasibility is not checked."""
        L = self.unscaled_length(values)
        if not L > 0:
            return math.nan
        return self._const * self.unscaled_area_integral(values) / (L * L)

    # -------------------------------------------------------------------- cost
    def cost_values(self, values: np.ndarray) -> np.ndarray:
        v = self._check_values(values)
        out = np.empty(v.shape[0])
        if v.shape[0]:
            _iso_rows(v, self._Bp, self._w, self._inv, self.quad_points, self.space.ndim, _PIECES, self._const, FEAS_TOL, out)
        return out

    def _kernel_tables(self) -> tuple[np.ndarray, np.ndarray]:
        """Odometer tables ``T[k, d] = values[k][d] * B[k]`` (B with the Bernstein pieces)."""
        if self._tables is None:
            D = self.space.ndim
            T = np.zeros((D, max(self.space.levels), self._Bk.shape[1]))
            for k, vals in enumerate(self.space.values):
                T[k, : vals.size] = vals[:, None] * self._Bk[k]
            self._tables = (np.array(self.space.levels, dtype=np.int64), T)
        return self._tables

    def cost_range(self, start: int, stop: int) -> np.ndarray:
        if not self.space.small:
            return super().cost_range(start, stop)
        if not 0 <= start <= stop <= self.space.size:
            raise ValueError(f"range [{start}, {stop}) is not inside [0, {self.space.size}]")
        levels, T = self._kernel_tables()
        out = np.empty(stop - start)
        if stop > start:
            _iso_range(int(start), int(stop - start), levels, T, self._w, self._inv, self.quad_points,
                       self.space.ndim, _PIECES, self._wA, _FILTER_CHORDS, self._const, FEAS_TOL, out)
        return out

    def range_topk(self, start: int, stop: int, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The ``k`` cheapest states among ``start .. stop-1``; feasibility is decided only for
        states that would enter the running top-k, so this is the fast path of Method I."""
        k = check_int("k", k, 1)
        if not self.space.small:
            costs = super().cost_range(start, stop)
            kk = min(k, costs.size)
            part = np.argpartition(costs, kk - 1)[:kk] if kk < costs.size else np.arange(costs.size)
            return part.astype(np.int64) + start, costs[part]
        if not 0 <= start < stop <= self.space.size:
            raise ValueError(f"range [{start}, {stop}) is not a non-empty part of [0, {self.space.size}]")
        levels, T = self._kernel_tables()
        n = stop - start
        thresh0 = math.inf
        if n >= 1 << 16:
            # a sample of the range gives a first threshold: its k-th best feasible cost (a
            # little above it, so those k states are kept again whatever the rounding of the
            # two kernels): the top-k of the range stays exact
            idx = np.unique(np.linspace(start, stop - 1, 2048).astype(np.int64))
            sc = np.sort(self.cost_values(self.space.to_values(idx)))
            if sc.size >= k and np.isfinite(sc[k - 1]):
                thresh0 = float(sc[k - 1] + 1e-9 * abs(sc[k - 1]) + 1e-300)
        c, i = _iso_topk(int(start), int(n), levels, T, self._w, self._inv, self.quad_points,
                         self.space.ndim, _PIECES, self._wA, _FILTER_CHORDS, self._const, FEAS_TOL, int(k), thresh0)
        keep = i >= 0
        i, c = i[keep], c[keep]
        if i.size > k:  # the per-block buffers hold up to nblk * k; keep the k best
            sel = np.argsort(c, kind="stable")[:k]
            i, c = i[sel], c[sel]
        want = min(k, stop - start)
        if i.size < want:  # fewer feasible states than k: pad with infeasible ones, as the default does
            extra = np.setdiff1d(np.arange(start, start + min(stop - start, 2 * want), dtype=np.int64), i)[: want - i.size]
            i = np.concatenate([i, extra])
            c = np.concatenate([c, np.full(extra.size, np.inf)])
        return i, c

    def accurate_cost(self, values: Any) -> float:
        v = self._one(values)
        if not self.feasible(v):
            return math.inf
        L = self.unscaled_length(v)
        if not L > 0:
            return math.inf
        return -self._const * self.unscaled_area_integral(v) / (L * L)

    # ------------------------------------------------------ optional capabilities
    def branch_and_bound(self, **options: Any) -> SearchResult:
        """The certified grid optimum (capability ``"branch-and-bound"``); ``options`` are
        those of :func:`qtraj.problems.isoperimetric.branch_and_bound`: ``chords``, ``tau``,
        ``root_depth``, ``capacity``, ``finalists``, ``incumbent``, ``batches``, ``progress``."""
        from ._branch_and_bound import branch_and_bound

        return branch_and_bound(self, **options)

    def arithmetic_model(self) -> IsoperimetricArithmetic:
        """The cost model of the reversible area (capability ``"arithmetic"``; uniform grids starting at 0)."""
        return IsoperimetricArithmetic(self)

    def plot(self, values: Any, path: str | os.PathLike[str]) -> list[Path]:
        """Save the curve of the state ``values`` against the semicircle as one PNG
        (capability ``"figures"``; ``.png`` is added to ``path`` when missing)."""
        from .figures import plot_state

        return plot_state(self, values, path)

    # --------------------------------------------------------------- reporting
    def reference(self) -> dict[str, Any]:
        return self.spec.reference()

    def report_lines(self, values: Any) -> list[tuple[str, str]]:
        """What ``qtraj solve`` prints about a state: the coefficients of the printed form
        ``r(theta) = pi * sum_i a_i theta^i`` (6 significant digits; none for the zero state)."""
        coef = self.describe(values).get("coefficients")
        if coef is None:
            return []
        return [("coefficients", ", ".join(f"{c:.6g}" for c in coef))]

    def describe(self, values: Any) -> dict[str, Any]:
        v = self._one(values)
        ref = self.spec.semicircle()
        feas = self.feasible(v)
        L = self.unscaled_length(v)
        d: dict[str, Any] = {"feasible": bool(feas), "nodes_theta": self.thetas.tolist(),
                             "nodes_v": [0.0, *map(float, v)]}
        if not L > 0:
            d.update({"area": math.nan, "error_percent": math.nan, "scale_c": math.nan})
            return d
        c = self.spec.length / L
        area = self._const * self.unscaled_area_integral(v) / (L * L)
        r = c * self.polynomial(v)
        mono: np.ndarray = r.convert(kind=Polynomial, domain=[-1, 1], window=[-1, 1]).coef
        ts = np.linspace(THETA_START, THETA_END, 2001)
        dev = r(ts) - ref.r(ts)
        d.update({
            "area": area,
            "cost": -area if feas else math.inf,
            "reference_area": ref.area,
            "error_percent": 100.0 * (ref.area - area) / ref.area,
            "scale_c": c,
            "length_unscaled": L,
            "length_scaled": c * L,
            "coefficients": (mono / math.pi).tolist(),
            "coefficient_form": "r(theta) = pi * sum_i a_i theta^i",
            "nodes_r": [float(x) for x in r(self.thetas)],
            "r_end": float(r(THETA_END)),
            "rmse_vs_semicircle": float(np.sqrt(np.mean(dev**2))),
            "max_dev_vs_semicircle": float(np.max(np.abs(dev))),
        })
        ray = self._ray(v)
        if ray is not None:
            d.update(ray)
        return d

    def _ray(self, v: np.ndarray) -> dict[str, Any] | None:
        """The primitive digit vector of the state's ray and how many grid states share the curve
        (only for grids of evenly spaced values starting at 0)."""
        step = _uniform_step(self.space)
        if step is None:
            return None
        dig = np.rint(v / step).astype(np.int64)
        if not np.allclose(dig * step, v, atol=1e-9) or np.all(dig == 0):
            return None
        g = int(np.gcd.reduce(dig))
        prim = dig // g
        top = min((L - 1) // int(p) for L, p in zip(self.space.levels, prim, strict=True) if p > 0)
        return {"digits": dig.tolist(), "primitive_digits": prim.tolist(), "same_curve_states": int(top)}

    def path_polar(self, values: Any, n: int = 401) -> tuple[np.ndarray, np.ndarray]:
        """``(theta, r)`` of the scaled curve."""
        ts = np.linspace(THETA_START, THETA_END, n)
        return ts, self.curve(values)(ts)

    def path_xy(self, values: Any, n: int = 401) -> tuple[np.ndarray, np.ndarray]:
        """Cartesian ``(x, y)`` of the scaled curve (the line is the negative x-axis)."""
        ts, r = self.path_polar(values, n)
        return r * np.cos(ts), r * np.sin(ts)


def _uniform_step(space: SearchSpace) -> float | None:
    """The common step ``h`` when every variable takes the values ``0, h, 2h, ...``."""
    step = None
    for vals in space.values:
        if vals.size < 2 or vals[0] != 0.0:
            return None
        h = float(vals[1] - vals[0])
        if not np.allclose(vals, h * np.arange(vals.size), rtol=0, atol=1e-9 * max(1.0, h)):
            return None
        if step is not None and not math.isclose(h, step, rel_tol=1e-9):
            return None
        step = h
    return step


# ---------------------------------------------------------------------------
# scale invariance: distinct curves on a grid
def _mobius(n: int) -> np.ndarray:
    mu = np.ones(n + 1, dtype=np.int64)
    is_p = np.ones(n + 1, dtype=bool)
    is_p[:2] = False
    for p in range(2, n + 1):
        if is_p[p]:
            is_p[2 * p :: p] = False
            mu[p::p] *= -1
            mu[p * p :: p * p] = 0
    mu[0] = 0
    return mu


def distinct_curves(levels: int, nodes: int) -> dict[str, Any]:
    """How many different curves a grid ``{0..levels-1}^nodes`` holds (scale invariance).

    States ``v`` and ``a v`` are one curve, so the curves are the primitive digit vectors
    (gcd 1): ``sum_d mu(d) ((floor((levels-1)/d) + 1)^nodes - 1)`` by Moebius inversion.
    The "normalised" states with their largest digit equal to ``levels - 1`` number
    ``levels^nodes - (levels-1)^nodes`` but miss every ray whose primitive vector's largest
    digit does not divide ``levels - 1``, so they are *not* an exact reduction.
    """
    L = check_int("levels", levels, 2) - 1
    n = check_int("nodes", nodes, 1)
    mu = _mobius(L)
    prim = sum(int(mu[d]) * ((L // d + 1) ** n - 1) for d in range(1, L + 1))
    total = (L + 1) ** n
    face = (L + 1) ** n - L**n
    return {"states": total, "curves": prim, "fraction": prim / total,
            "nonzero_duplicates": total - 1 - prim, "max_digit_face": face, "face_fraction": face / total}
