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
grid's 0.0024%). What the structure does buy is :func:`branch_and_bound`.

**Exact search beyond brute force.** :func:`branch_and_bound` finds the grid optimum
with a certificate: ``sqrt(I)`` is a Euclidean norm of ``v`` and the length is bounded
below by the (convex, 1-homogeneous) length of an inscribed polygon, so ``sqrt(A)`` is
bounded by a ratio of two norms and boxes of digit space can be bounded rigorously and
discarded: paper-H (1.05e10 states) in 1.6 s, paper-I (1.07e14) in 25 min (2.4e9 boxes
bounded, 2 cores, a shared machine; brute force would take ~11 days at 1.1e8 states/s).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit, prange
from numpy.polynomial import Chebyshev, Polynomial

from .._kernels import _advance, _keep  # shared odometer carry and k-smallest insert
from ..results import SearchResult
from ..space import SearchSpace
from .base import PaperRecord, Problem
from .brachistochrone import adaptive_gauss, gauss_legendre
from .registry import Preset, register

__all__ = [
    "Isoperimetric",
    "Semicircle",
    "IsoperimetricLagrange",
    "paper_thetas",
    "branch_and_bound",
    "distinct_curves",
    "bernstein_nonnegative",
]

THETA_START = 0.5 * math.pi
THETA_END = math.pi
#: relative tolerance of the r >= 0 test (on the Bernstein coefficients)
FEAS_TOL = 1e-12
_FAST = {"reassoc", "contract", "arcp", "nsz"}
_MAXDEPTH = 60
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
        return -self.diameter * np.cos(np.asarray(theta, dtype=float))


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
    n = _check_int("nodes", n, 1)
    return np.array([THETA_START + k * math.pi / (2 * (n + 1)) for k in range(n + 1)])


def _check_int(name: str, value: Any, minimum: int, maximum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    v = int(value)
    if v < minimum or (maximum is not None and v > maximum):
        rng = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ValueError(f"{name}: expected an integer {rng}, got {v}")
    return v


# ---------------------------------------------------------------------------
# compiled kernels
@njit(cache=True)
def _bern_nonneg(beta, atol, stack, depth):  # pragma: no cover - compiled
    """True iff the Bernstein polynomial with coefficients ``beta`` is >= -atol on [0, 1].

    Certified: a piece whose coefficients are all >= -atol is >= -atol; a piece with an
    end coefficient < -atol (an actual value) is negative; otherwise it is halved (de
    Casteljau). Undecided after ``_MAXDEPTH`` halvings counts as negative.
    """
    m = beta.shape[0]
    if beta[0] < -atol or beta[m - 1] < -atol:
        return False
    top = 0
    for j in range(m):
        stack[0, j] = beta[j]
    depth[0] = 0
    cur = np.empty(m)
    while top >= 0:
        cmin = np.inf
        for j in range(m):
            cur[j] = stack[top, j]
            cmin = min(cmin, cur[j])
        dep = depth[top]
        top -= 1
        if cmin >= -atol:
            continue
        if cur[0] < -atol or cur[m - 1] < -atol:
            return False
        if dep >= _MAXDEPTH:
            return False
        # halves: right into row top+1, left into row top+2 (left is examined first)
        ri = top + 1
        li = top + 2
        stack[li, 0] = cur[0]
        stack[ri, m - 1] = cur[m - 1]
        for r in range(1, m):
            for j in range(m - r):
                cur[j] = 0.5 * (cur[j] + cur[j + 1])
            stack[li, r] = cur[0]
            stack[ri, m - 1 - r] = cur[m - 1 - r]
        depth[ri] = dep + 1
        depth[li] = dep + 1
        top += 2
    return True


@njit(cache=True)
def _feasible_vec(X, ix, Y, iy, oQ, inv, Q, nb, K, tol, beta, stack, depth):  # pragma: no cover - compiled
    """r >= 0 on [pi/2, pi] for the state vector ``x = X[ix] + Y[iy]``.

    Layout of ``x`` from column ``oQ``: ``[p(theta_q) (Q) | p'(theta_q) (Q) | beta (nb) | beta on
    K pieces (K nb)]``; beta are the Bernstein coefficients of q = p / (theta - pi/2) on [pi/2, pi], the
    pieces those on K equal sub-intervals (the first levels of the subdivision, precomputed).
    Decides ``q >= -atol`` with ``atol = tol * max|beta|``: certified when all coefficients
    (of the whole, else of every piece) are >= -atol; rejected when q < -atol at a quadrature
    node or an end coefficient (a value of q) is < -atol; otherwise by subdivision.
    (Rows are indexed, not sliced: views in the hot loop cost atomic reference counting.)
    """
    o = oQ + 2 * Q
    bmin = np.inf
    bmax = 0.0
    for r in range(nb):
        b = X[ix, o + r] + Y[iy, o + r]
        bmin = min(bmin, b)
        bmax = max(bmax, abs(b))
    if not bmax > 0.0:
        return False  # p == 0: no curve
    atol = tol * bmax
    if bmin >= -atol:
        return True
    for q in range(Q):
        if (X[ix, oQ + q] + Y[iy, oQ + q]) * inv[q] < -atol:
            return False  # q < 0 at a quadrature node
    if K == 0:
        for r in range(nb):
            beta[r] = X[ix, o + r] + Y[iy, o + r]
        return _bern_nonneg(beta, atol, stack, depth)
    for i in range(K):
        off = o + nb * (i + 1)
        pmin = np.inf
        for r in range(nb):
            b = X[ix, off + r] + Y[iy, off + r]
            beta[r] = b
            pmin = min(pmin, b)
        if pmin >= -atol:
            continue
        if not _bern_nonneg(beta, atol, stack, depth):
            return False
    return True


@njit(cache=True, fastmath=_FAST)
def _iso_block(i0, n, levels, T, w, inv, Q, nb, K, wA, mC, const, tol, out, off, bc, bi):  # pragma: no cover - compiled
    """Odometer over states i0 .. i0+n-1 (partial sums of T over the slower digits).

    Row layout of T: ``[screen (nF = len(wA) + 2 mC) | p(theta_q) (Q) | p'(theta_q) (Q) |
    Bernstein (nb + K nb)]`` (see :func:`_feasible_vec`). The cost of a state is
    ``-const * sum_q w_q p_q^2 / (sum_q w_q sqrt(p_q^2 + p'_q^2))^2``; its feasibility is
    decided only when the cost is below the threshold (always for exact costs).

    ``out`` non-empty: exact costs into out[off:]. Otherwise the k best go into (bc, bi),
    and each state is first screened by a rigorous upper bound of its area: exact ``I``
    (Gauss-Legendre at ``len(wA)`` nodes) over the squared length of the inscribed
    ``mC``-chord polygon (shorter than the curve); the quadrature runs only when that bound
    beats the current k-th best. The states of one innermost row (all values of digit 0)
    are processed together, vectorized across the row (tables transposed, q-major).
    """
    D = levels.shape[0]
    M = T.shape[2]
    nA = wA.shape[0]
    nF = nA + 2 * mC
    oQ = nF
    H = nF + 2 * Q
    d = np.empty(D, np.int64)
    r = i0
    for k in range(D):
        d[k] = r % levels[k]
        r //= levels[k]
    P = np.zeros((D + 1, M))
    for k in range(D - 1, 0, -1):
        for q in range(M):
            P[k, q] = P[k + 1, q] + T[k, d[k], q]
    T0 = T[0]
    L0 = levels[0]
    Tt = np.empty((H, L0))  # innermost digit's screen and quadrature columns, q-major
    for j in range(L0):
        for q in range(H):
            Tt[q, j] = T0[j, q]
    base = np.empty(H)
    ar = np.empty(L0)
    lp = np.empty(L0)
    beta = np.empty(nb)
    stack = np.empty((_MAXDEPTH + 3, nb))
    depth = np.empty(_MAXDEPTH + 3, np.int64)
    topk = out.shape[0] == 0
    thresh = bc.max() if topk else np.inf
    i = 0
    while i < n:
        for q in range(H):
            base[q] = P[1, q]
        j0 = d[0]
        j1 = j0 + min(L0 - j0, n - i)
        # whole rows (0 .. L0-1) even at the ends of a block: loops from 0 vectorize
        # (numba checks negative indices otherwise)
        for j in range(L0):
            ar[j] = 0.0
            lp[j] = 0.0
        if topk:
            for q in range(nA):
                bq = base[q]
                wq = wA[q]
                for j in range(L0):
                    pa = bq + Tt[q, j]
                    ar[j] += wq * pa * pa
            for q in range(mC):
                bx = base[nA + q]
                by = base[nA + mC + q]
                for j in range(L0):
                    x = bx + Tt[nA + q, j]
                    y = by + Tt[nA + mC + q, j]
                    lp[j] += math.sqrt(x * x + y * y)
        else:
            for q in range(Q):
                bp = base[oQ + q]
                bd = base[oQ + Q + q]
                wq = w[q]
                for j in range(L0):
                    p = bp + Tt[oQ + q, j]
                    dp = bd + Tt[oQ + Q + q, j]
                    pp = p * p
                    ar[j] += wq * pp
                    lp[j] += wq * math.sqrt(pp + dp * dp)
        for j in range(j0, j1):
            if topk:
                if lp[j] > 0.0 and -const * ar[j] >= thresh * (lp[j] * lp[j]):
                    continue  # even the bound cannot beat the k-th best
                area = 0.0
                length = 0.0
                for q in range(Q):
                    p = base[oQ + q] + Tt[oQ + q, j]
                    dp = base[oQ + Q + q] + Tt[oQ + Q + q, j]
                    pp = p * p
                    area += w[q] * pp
                    length += w[q] * math.sqrt(pp + dp * dp)
            else:
                area = ar[j]
                length = lp[j]
            c = np.inf
            if length > 0.0:
                c = -const * area / (length * length)
                if c < thresh:
                    if not _feasible_vec(P, 1, T0, j, oQ, inv, Q, nb, K, tol, beta, stack, depth):
                        c = np.inf
            if topk:
                if c < thresh:
                    _keep(c, i0 + i + (j - j0), bc, bi)
                    thresh = bc.max()
            else:
                out[off + i + (j - j0)] = c
        i += j1 - j0
        if i >= n:
            break
        k = _advance(d, levels)
        for jj in range(min(k, D - 1), 0, -1):
            for q in range(M):
                P[jj, q] = P[jj + 1, q] + T[jj, d[jj], q]
    return 0


@njit(cache=True, parallel=True)
def _iso_range(start, n, levels, T, w, inv, Q, nb, K, wA, mC, const, tol, out):  # pragma: no cover - compiled
    """Exact costs of the states start .. start+n-1 (parallel blocks)."""
    nblk = max(1, min(n // 4096, 256))
    size = (n + nblk - 1) // nblk
    no_c = np.empty(0)
    no_i = np.empty(0, np.int64)
    for b in prange(nblk):
        lo = b * size
        hi = min(n, lo + size)
        if hi > lo:
            _iso_block(start + lo, hi - lo, levels, T, w, inv, Q, nb, K, wA, mC, const, tol, out, lo, no_c, no_i)


@njit(cache=True, parallel=True)
def _iso_topk(start, n, levels, T, w, inv, Q, nb, K, wA, mC, const, tol, k, thresh0):  # pragma: no cover - compiled
    """The k best (cost, index) per parallel block among start .. start+n-1 with cost < thresh0
    (padded with thresh0 / -1). Few, large blocks: each block's running threshold starts at
    thresh0 and improves as it goes, so a block's warm-up is paid only a few times."""
    nblk = max(1, min(n // 65536, 8))
    size = (n + nblk - 1) // nblk
    bc = np.full((nblk, k), thresh0)
    bi = np.full((nblk, k), -1, np.int64)
    no_out = np.empty(0)
    for b in prange(nblk):
        lo = b * size
        hi = min(n, lo + size)
        if hi > lo:
            _iso_block(start + lo, hi - lo, levels, T, w, inv, Q, nb, K, wA, mC, const, tol, no_out, lo, bc[b], bi[b])
    return bc.reshape(-1), bi.reshape(-1)


@njit(cache=True, parallel=True, fastmath=_FAST)
def _iso_rows(V, B, w, inv, Q, nb, K, const, tol, out):  # pragma: no cover - compiled
    """Exact costs of the rows of V (node values): x = V[i] @ B (layout: :func:`_feasible_vec`)."""
    n, D = V.shape
    M = B.shape[1]
    nchunk = max(1, min(n // 64, 256))
    size = (n + nchunk - 1) // nchunk
    for cidx in prange(nchunk):
        S = np.empty((1, M))
        Z = np.zeros((1, M))
        beta = np.empty(nb)
        stack = np.empty((_MAXDEPTH + 3, nb))
        depth = np.empty(_MAXDEPTH + 3, np.int64)
        for i in range(cidx * size, min(n, (cidx + 1) * size)):
            for j in range(M):
                S[0, j] = 0.0
            for k in range(D):
                vk = V[i, k]
                if vk != 0.0:
                    for j in range(M):
                        S[0, j] += vk * B[k, j]
            area = 0.0
            length = 0.0
            for q in range(Q):
                p = S[0, q]
                dp = S[0, Q + q]
                pp = p * p
                area += w[q] * pp
                length += w[q] * math.sqrt(pp + dp * dp)
            c = np.inf
            if length > 0.0:
                c = -const * area / (length * length)
                if not _feasible_vec(S, 0, Z, 0, 0, inv, Q, nb, K, tol, beta, stack, depth):
                    c = np.inf
            out[i] = c


def bernstein_nonnegative(beta: Any, tol: float = FEAS_TOL) -> bool:
    """True iff ``sum_j beta_j B_{j,m}(t) >= -tol * max|beta|`` on ``[0, 1]`` (certified)."""
    b = np.ascontiguousarray(beta, dtype=float).reshape(-1)
    if b.size == 0 or not np.all(np.isfinite(b)):
        raise ValueError("beta: need a non-empty vector of finite Bernstein coefficients")
    atol = tol * float(np.max(np.abs(b)))
    return bool(_bern_nonneg(b, atol, np.empty((_MAXDEPTH + 3, b.size)), np.empty(_MAXDEPTH + 3, np.int64)))


# ---------------------------------------------------------------------------
# branch and bound (compiled)
@njit(cache=True)
def _gl_length(v, B, w, Q):  # pragma: no cover - compiled
    """Gauss-Legendre length sum_q w_q sqrt(r_q^2 + r'_q^2), r = v @ B[:, :Q], r' = v @ B[:, Q:2Q]."""
    L = 0.0
    for q in range(Q):
        p = 0.0
        dp = 0.0
        for k in range(v.shape[0]):
            p += v[k] * B[k, q]
            dp += v[k] * B[k, Q + q]
        L += w[q] * math.sqrt(p * p + dp * dp)
    return L


@njit(cache=True)
def _bb_leaf_rho(v, A, Bl, wl, Ql, Bh, wh, Qh, Bq, tol, beta, stack, depth):  # pragma: no cover - compiled
    """(rho, certain) of one state: rho = I/L^2 (I exact, L by two GL rules); -1 if infeasible."""
    n = v.shape[0]
    nb = Bq.shape[1]
    bmax = 0.0
    bmin = np.inf
    for r in range(nb):
        s = 0.0
        for k in range(n):
            s += v[k] * Bq[k, r]
        beta[r] = s
        bmin = min(bmin, s)
        bmax = max(bmax, abs(s))
    if not bmax > 0.0:
        return -1.0, True
    if bmin < -tol * bmax:
        if not _bern_nonneg(beta, tol * bmax, stack, depth):
            return -1.0, True
    i2 = 0.0
    for i in range(n):
        for j in range(n):
            i2 += v[i] * A[i, j] * v[j]
    L1 = _gl_length(v, Bl, wl, Ql)
    L2 = _gl_length(v, Bh, wh, Qh)
    certain = abs(L1 - L2) <= 1e-12 * L2
    return i2 / (L2 * L2), certain


@njit(cache=True)
def _bb_tree(lo0, hi0, vals, A, absA, CH, Bl, wl, Ql, Bh, wh, Qh, Bq, rho0, tau, tol,
             cand_rho, cand_dig, cand_flag, stats):  # pragma: no cover - compiled
    """Depth-first branch and bound over the digit box [lo0, hi0] (inclusive); see
    :func:`branch_and_bound` for the bound.

    Every feasible state with rho >= rho_inc (1 - tau)^2 is written to the candidate
    buffer (the best ``cap`` of them if more); rho_inc starts at rho0 and rises with
    certain leaf values. stats: boxes bounded, boxes pruned, leaves bounded, leaves
    evaluated, candidates seen, uncertain leaves, uncertain candidates lost (buffer full).
    """
    n = lo0.shape[0]
    m = CH.shape[0]
    cap = cand_rho.shape[0]
    nb = Bq.shape[1]
    S = 64 * n + 16
    slo = np.empty((S, n), np.int64)
    shi = np.empty((S, n), np.int64)
    slo[0] = lo0
    shi[0] = hi0
    top = 0
    c = np.empty(n)
    h = np.empty(n)
    Ac = np.empty(n)
    gL = np.empty(n)
    beta = np.empty(nb)
    stack = np.empty((_MAXDEPTH + 3, nb))
    depth = np.empty(_MAXDEPTH + 3, np.int64)
    rho_inc = rho0
    s = math.sqrt(rho_inc) * (1.0 - tau)
    ncand = 0
    while top >= 0:
        lo = slo[top].copy()
        hi = shi[top].copy()
        top -= 1
        leaf = True
        for k in range(n):
            c[k] = 0.5 * (vals[k, lo[k]] + vals[k, hi[k]])
            h[k] = 0.5 * (vals[k, hi[k]] - vals[k, lo[k]])
            if hi[k] > lo[k]:
                leaf = False
        # ||c||_A^2 and A c
        a2 = 0.0
        for i in range(n):
            t = 0.0
            for j in range(n):
                t += A[i, j] * c[j]
            Ac[i] = t
            a2 += c[i] * t
        # inscribed-polygon length and a subgradient
        Lp = 0.0
        for k in range(n):
            gL[k] = 0.0
        for j in range(m):
            x = 0.0
            y = 0.0
            for k in range(n):
                x += CH[j, 0, k] * c[k]
                y += CH[j, 1, k] * c[k]
            rr = math.sqrt(x * x + y * y)
            Lp += rr
            if rr > 0.0:
                for k in range(n):
                    gL[k] += (x * CH[j, 0, k] + y * CH[j, 1, k]) / rr
        if leaf:
            stats[2] += 1
            if not a2 > 0.0:
                continue  # the zero state
            if a2 < (s * Lp) * (s * Lp) * (1.0 - 1e-12):
                continue  # rho <= rho_poly < threshold
            rho, certain = _bb_leaf_rho(c, A, Bl, wl, Ql, Bh, wh, Qh, Bq, tol, beta, stack, depth)
            stats[3] += 1
            if rho < 0.0:
                continue
            if not certain:
                stats[5] += 1
            if rho >= rho_inc * (1.0 - tau) * (1.0 - tau) or not certain:
                # a leaf whose two rules disagree is kept whatever its value (it passed the
                # polygon bound); its accurate cost decides later. Full buffer: replace the
                # worst certain entry (never an uncertain one)
                stats[4] += 1
                slot = ncand
                if ncand >= cap:
                    slot = -1
                    for t2 in range(cap):
                        if cand_flag[t2] == 1 and (slot < 0 or cand_rho[t2] < cand_rho[slot]):
                            slot = t2
                    if slot >= 0 and certain and cand_rho[slot] >= rho:
                        slot = -1
                    if slot < 0 and not certain:
                        stats[6] += 1  # an uncertain candidate was lost: not certified
                else:
                    ncand += 1
                if slot >= 0:
                    cand_rho[slot] = rho
                    cand_flag[slot] = 1 if certain else 0
                    for k in range(n):
                        cand_dig[slot, k] = lo[k]
            if certain and rho > rho_inc and rho * Lp * Lp <= a2 * (1.0 + 1e-9):
                rho_inc = rho
                s = math.sqrt(rho_inc) * (1.0 - tau)
            continue
        stats[0] += 1
        a = math.sqrt(a2)
        if a2 > 0.0:
            # g(v) = ||v||_A - s L_poly(v) <= g(c) + sum_k |G_k| h_k + h'|A|h / (2 ||c||_A)
            ub = a - s * Lp
            for k in range(n):
                ub += abs(Ac[k] / a - s * gL[k]) * h[k]
            qq = 0.0
            for i in range(n):
                for j in range(n):
                    qq += absA[i, j] * h[i] * h[j]
            ub += qq / (2.0 * a)
            if ub < -1e-12 * (a + s * Lp):
                stats[1] += 1
                continue
        # halve the digit range with the largest first-order effect |G_k| h_k
        # (the widest range at the zero vector)
        kk = -1
        bestw = -1.0
        for k in range(n):
            if hi[k] > lo[k]:
                wgt = float(hi[k] - lo[k])
                if a2 > 0.0:
                    wgt = abs(Ac[k] / a - s * gL[k]) * h[k]
                if wgt > bestw:
                    bestw = wgt
                    kk = k
        mid = (lo[kk] + hi[kk]) // 2
        top += 1
        slo[top] = lo
        shi[top] = hi
        slo[top, kk] = mid + 1
        top += 1
        slo[top] = lo
        shi[top] = hi
        shi[top, kk] = mid
    return ncand, rho_inc


@njit(cache=True, parallel=True)
def _bb_forest(roots_lo, roots_hi, vals, A, absA, CH, Bl, wl, Ql, Bh, wh, Qh, Bq, rho0, tau, tol,
               cand_rho, cand_dig, cand_flag, ncand, rho_best, stats):  # pragma: no cover - compiled
    for r in prange(roots_lo.shape[0]):
        nc, rb = _bb_tree(roots_lo[r], roots_hi[r], vals, A, absA, CH, Bl, wl, Ql, Bh, wh, Qh, Bq, rho0,
                          tau, tol, cand_rho[r], cand_dig[r], cand_flag[r], stats[r])
        ncand[r] = nc
        rho_best[r] = rb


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
        thetas: Sequence[float] | None = None,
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
        self.quad_points = max(16, 2 * n + 8) if quad_points is None else _check_int("quad_points", quad_points, 4)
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
        self._tables = None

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
            return np.sqrt(a * a + b * b)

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

    def _kernel_tables(self):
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
        k = _check_int("k", k, 1)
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

    # --------------------------------------------------------------- reporting
    def reference(self) -> dict[str, Any]:
        return self.spec.reference()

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
        mono = r.convert(kind=Polynomial, domain=[-1, 1], window=[-1, 1]).coef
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
    L = _check_int("levels", levels, 2) - 1
    n = _check_int("nodes", nodes, 1)
    mu = _mobius(L)
    prim = sum(int(mu[d]) * ((L // d + 1) ** n - 1) for d in range(1, L + 1))
    total = (L + 1) ** n
    face = (L + 1) ** n - L**n
    return {"states": total, "curves": prim, "fraction": prim / total,
            "nonzero_duplicates": total - 1 - prim, "max_digit_face": face, "face_fraction": face / total}


# ---------------------------------------------------------------------------
# exact search by branch and bound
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
) -> SearchResult:
    """The exact grid optimum of an isoperimetric problem, certified by branch and bound.

    The area is ``ell^2/2 * rho`` with ``rho = I / L^2``; ``sqrt(I) = ||v||_A`` (``A`` the
    exact Gram matrix of the Lagrange basis) is a Euclidean norm of the node values, and
    the length is bounded below by the length of the polygon inscribed at ``chords + 1``
    equally spaced angles, ``L_poly(v) = sum_j ||M_j v||`` (any inscribed polygon is
    shorter than the arc), a convex 1-homogeneous function of ``v``. So ``sqrt(rho) <=
    ||v||_A / L_poly(v)``, a ratio of two norms, and on a box ``|v - c| <= h`` of node values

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
    (or ``incumbent``, node values, if better); ``2**root_depth`` sub-boxes are searched in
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
    """
    if not isinstance(problem, IsoperimetricLagrange):
        raise TypeError(f"problem: expected an IsoperimetricLagrange, got {type(problem).__name__}")
    chords = _check_int("chords", chords, 8)
    root_depth = _check_int("root_depth", root_depth, 0, 20)
    capacity = _check_int("capacity", capacity, 1)
    finalists = _check_int("finalists", finalists, 1)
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
        iv = problem._one(incumbent)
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

    def gl_table(Q):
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
    cand_rho = np.full((R, capacity), -1.0)
    cand_dig = np.zeros((R, capacity, n), dtype=np.int64)
    cand_flag = np.zeros((R, capacity), dtype=np.int64)
    ncand = np.zeros(R, dtype=np.int64)
    rho_best = np.zeros(R)
    stats = np.zeros((R, 7), dtype=np.int64)
    import sys

    import numba

    batches = _check_int("batches", batches, 1)
    groups = np.array_split(np.arange(R), min(batches, R))
    bar = None
    if (progress if progress is not None else (batches > 1 and sys.stderr.isatty())):
        from tqdm.auto import tqdm

        bar = tqdm(total=R, unit="roots", desc=f"branch-and-bound {problem.name}", file=sys.stderr)
    old = numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(1)
    rho_run = rho0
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
    fin_v = space.values_of_digits(fin_d)
    acc = np.array([problem.accurate_cost(v) for v in fin_v])
    rank = np.argsort(acc, kind="stable")
    b = rank[0]
    fun = float(acc[b])
    wall = time.perf_counter() - t0
    idx = int(space.index(fin_d[b]))
    rho_thr = float(np.max(rho_best))
    info = {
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
    history = ({"stage": "branch-and-bound", **{k: info[k] for k in ("boxes_bounded", "leaves_evaluated", "candidates")}},
               {"stage": "finalists", "top": [{"index": int(space.index(fin_d[r])), "x": fin_v[r].tolist(),
                                               "fun": float(acc[r]), "batch_fun": float(-crho[order][r] * const)}
                                              for r in rank]})
    return SearchResult(
        problem=problem.name, method="branch-and-bound", x=tuple(fin_v[b]), index=idx, fun=fun,
        objective=float(problem.objective(fun)), objective_name=problem.objective_name,
        nfev=int(st[0] + st[2]), wall_time_s=wall, success=bool(np.isfinite(fun)),
        message="" if np.isfinite(fun) else "no feasible state found", history=history, info=info,
    )


# ---------------------------------------------------------------------------
# presets (paper, Examples G, H, I)
_PAPER_G = PaperRecord(
    example="G",
    size="101^4",
    objective=_PAPER_AREA["G"],
    error_percent=0.052,
    x=(0.26, 0.47, 0.62),
    extra={
        "coefficients": [-0.241651718296050, 0.0224680794862180, 0.128732612832473, -0.0287105866008127],
        "coefficient_form": "r(theta) = pi * sum_i a_i theta^i",
        "nodes_theta": ["pi/2", "5pi/8", "3pi/4", "7pi/8"],
        "quantum_cost_formula": "101^2 * 2.46",
        "free_states": 101**3,
    },
    notes="x: the scaled node values r(theta_k) as printed (rounded; not grid points). The printed "
          "polynomial has r(pi/2) = 0 and length pi/3 to 1e-15 and area 0.1744422793716; its node "
          "values are proportional to (523, 966, 1262): no state of the 0.01 grid lies on that ray.",
)
_PAPER_H = PaperRecord(
    example="H",
    size="101^6",
    objective=_PAPER_AREA["H"],
    error_percent=0.029,
    x=(0.17, 0.33, 0.47, 0.58, 0.64),
    extra={
        "coefficients": [0.117976693821150, -0.776296300192081, 0.826825768983352, -0.328818088810480,
                         0.0634200425140409, -0.00526623300376067],
        "coefficient_form": "r(theta) = pi * sum_i a_i theta^i",
        "nodes_theta": ["pi/2", "7pi/12", "2pi/3", "3pi/4", "5pi/6", "11pi/12"],
        "quantum_cost_formula": "101^3 * 2.46",
        "free_states": 101**5,
    },
    notes="x: scaled node values as printed (rounded; not grid points). The printed polynomial has "
          "r(pi/2) = 0 and length pi/3 (to 3e-14) and area 0.1744816160346; its node values are "
          "proportional to (353, 683, 966, 1184, 1320): not a ray of the 0.01 grid.",
)
_PAPER_I = PaperRecord(
    example="I",
    size="101^8",
    objective=_PAPER_AREA["I"],
    error_percent=0.0006,
    x=(0.13, 0.26, 0.37, 0.47, 0.55, 0.62, 0.65),
    extra={"nodes_theta": ["pi/2", "9pi/16", "5pi/8", "11pi/16", "3pi/4", "13pi/16", "7pi/8", "15pi/16"],
           "quantum_cost_formula": "101^4 * 2.46", "free_states": 101**7},
    notes="no coefficients printed; x: scaled node values as printed (rounded: they are the semicircle's). "
          "qtraj's certified grid optimum (branch_and_bound, 101^7 states) is 0.174492376659 at "
          "(0.16, 0.34, 0.49, 0.62, 0.73, 0.81, 0.86): the printed 0.174531915 is not reachable on this grid.",
)


def _iso_preset(name: str, default_nodes: int, paper: PaperRecord):
    def build(levels=None, nodes=None, b=None, length=None, quad_points=None) -> Problem:
        thetas = None
        if nodes is None:
            n = default_nodes
        elif isinstance(nodes, (int, np.integer)) and not isinstance(nodes, bool):
            n = _check_int("nodes", nodes, 1, 20)
        else:
            try:
                thetas = [float(t) for t in nodes]
            except (TypeError, ValueError):
                raise ValueError(f"nodes: expected a count (1..20) or the free abscissae in (pi/2, pi], got {nodes!r}") from None
            n = _check_int("nodes", len(thetas), 1, 20)
        if levels is None:
            L = [101] * n
        elif isinstance(levels, (int, np.integer)) and not isinstance(levels, bool):
            L = [_check_int("levels", levels, 2)] * n
        else:
            try:
                L = [_check_int("levels", x, 2) for x in levels]
            except TypeError:
                raise ValueError(f"levels: expected an integer >= 2 or {n} of them, got {levels!r}") from None
            if len(L) != n:
                raise ValueError(f"levels: expected one integer or {n} integers, got {len(L)}")
        bb = 1.0 if b is None else b
        if isinstance(bb, bool) or not isinstance(bb, (int, float, np.floating, np.integer)) or not (math.isfinite(bb) and bb > 0):
            raise ValueError(f"b: the largest node value must be a positive number, got {b!r}")
        if length is not None and (isinstance(length, bool) or not isinstance(length, (int, float, np.floating, np.integer))):
            raise ValueError(f"length: must be a positive finite number, got {length!r}")
        spec = Isoperimetric() if length is None else Isoperimetric(float(length))
        space = SearchSpace.uniform([0.0] * n, [float(bb)] * n, L, names=[f"r{k + 1}" for k in range(n)])
        pristine = levels is None and nodes is None and b is None and length is None
        return IsoperimetricLagrange(name, space, thetas, spec, paper if pristine else None, quad_points)

    return build


_ISO_OVR = ("levels", "nodes", "b", "length", "quad_points")
register(Preset("paper-G", "Example G: isoperimetric, Lagrange through theta_k = pi/2 + k pi/8, 3 free nodes, 101 values in [0, 1]",
                _iso_preset("paper-G", 3, _PAPER_G), _ISO_OVR, _PAPER_G, family="isoperimetric"))
register(Preset("paper-H", "Example H: isoperimetric, theta_k = pi/2 + k pi/12, 5 free nodes, 101 values in [0, 1] (101^5 states)",
                _iso_preset("paper-H", 5, _PAPER_H), _ISO_OVR, _PAPER_H, family="isoperimetric"))
register(Preset("paper-I", "Example I: isoperimetric, theta_k = pi/2 + k pi/16, 7 free nodes, 101 values in [0, 1] (101^7 states: hybrid or branch and bound)",
                _iso_preset("paper-I", 7, _PAPER_I), _ISO_OVR, _PAPER_I, family="isoperimetric"))


def _register_method() -> None:
    from ..solve import register_method

    register_method("branch-and-bound", branch_and_bound)


_register_method()
