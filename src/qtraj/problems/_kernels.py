"""Compiled helpers (numba) shared by every family's exhaustive kernels.

* :func:`_advance`: the odometer carry over mixed-radix digits (digit 0 fastest),
  the index order of :class:`~qtraj.space.SearchSpace`;
* :func:`_keep`: insert a state into a fixed-size buffer of the K cheapest.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: fast-math flags the kernels use (no ``nnan``/``ninf``: +inf marks infeasible states)
FASTMATH = {"reassoc", "contract", "arcp", "nsz"}


@njit(cache=True)
def _advance(d: IntArray, levels: IntArray) -> int:  # pragma: no cover - compiled
    """Odometer carry after digit 0 wrapped: reset it, carry upwards; return the highest digit moved."""
    D = levels.shape[0]
    d[0] = 0
    k = 1
    while k < D:
        d[k] += 1
        if d[k] < levels[k]:
            break
        d[k] = 0
        k += 1
    return k


@njit(cache=True)
def _keep(cost: float, idx: int, bc: FloatArray, bi: IntArray) -> None:  # pragma: no cover - compiled
    """Insert (cost, idx) into the K-smallest buffer (bc, bi) if it beats its worst entry."""
    K = bc.shape[0]
    worst = 0
    for t in range(1, K):
        if bc[t] > bc[worst]:
            worst = t
    if cost < bc[worst]:
        bc[worst] = cost
        bi[worst] = idx


@njit(cache=True)
def block_split(n: int) -> tuple[int, int]:  # pragma: no cover - compiled
    """How the parallel kernels cut ``n`` consecutive states: ``(blocks, block size)``, at most
    256 blocks of at least 4096 states (the last block may be shorter or empty)."""
    nblk = max(1, min(n // 4096, 256))
    return nblk, (n + nblk - 1) // nblk



@njit(cache=True)
def _clenshaw(c: FloatArray, u: float) -> float:  # pragma: no cover - compiled
    """``sum_j c_j T_j(u)`` by Clenshaw's recurrence, the order of ``numpy.polynomial.chebyshev.chebval``."""
    n = c.shape[0]
    if n == 1:
        return float(c[0])
    if n == 2:
        return float(c[0] + c[1] * u)
    x2 = 2.0 * u
    c0 = c[n - 2]
    c1 = c[n - 1]
    for i in range(3, n + 1):
        tmp = c0
        c0 = c[n - i] - c1
        c1 = tmp + c1 * x2
    return float(c0 + c1 * u)


@njit(cache=True)
def _cheb_integrand(kind: int, t: float, c1: FloatArray, c2: FloatArray, off: float, scl: float,
                    x0: float, k: float) -> float:  # pragma: no cover - compiled
    """kind 0: ``sqrt(p(t)^2 + p'(t)^2)`` (c1 = p, c2 = p'); kind 1: ``k sqrt((1 + y'(x)^2) / q(x))`` at
    ``x = x0 + t^2`` (c1 = y', c2 = q); the series on ``u = off + scl x``."""
    if kind == 0:
        u = off + scl * t
        a = _clenshaw(c1, u)
        b = _clenshaw(c2, u)
        return math.sqrt(a * a + b * b)
    x = x0 + t * t
    u = off + scl * x
    yp = _clenshaw(c1, u)
    q = _clenshaw(c2, u)
    return k * math.sqrt((1.0 + yp * yp) / q)


@njit(cache=True)
def adaptive_cheb(kind: int, c1: FloatArray, c2: FloatArray, off: float, scl: float, x0: float, k: float,
                  a: float, b: float, rtol: float, max_intervals: int, x16: FloatArray, w16: FloatArray,
                  x32: FloatArray, w32: FloatArray) -> float:  # pragma: no cover - compiled
    """:func:`qtraj.problems._quadrature.adaptive_gauss` (same rules, order and tolerances) of
    :func:`_cheb_integrand`, compiled: the finalists' accurate costs without Python per interval."""
    def rule(lo: float, hi: float) -> tuple[float, float]:
        m = 0.5 * (lo + hi)
        r = 0.5 * (hi - lo)
        s16 = 0.0
        for i in range(x16.shape[0]):
            s16 += w16[i] * _cheb_integrand(kind, m + r * x16[i], c1, c2, off, scl, x0, k)
        s32 = 0.0
        for i in range(x32.shape[0]):
            s32 += w32[i] * _cheb_integrand(kind, m + r * x32[i], c1, c2, off, scl, x0, k)
        return r * s32, abs(r * s32 - r * s16)

    total0, _ = rule(a, b)
    scale = abs(total0) if (math.isfinite(total0) and total0 != 0.0) else 1.0
    stack = np.empty((2 * max_intervals + 8, 2))
    top = 0
    stack[0, 0] = a
    stack[0, 1] = b
    top = 1
    result = 0.0
    n = 0
    while top > 0:
        top -= 1
        lo = stack[top, 0]
        hi = stack[top, 1]
        val, err = rule(lo, hi)
        n += 1
        if not math.isfinite(val):
            return np.inf
        tol = rtol * scale * max((hi - lo) / (b - a), 1e-6)
        if err <= tol or n > max_intervals or hi - lo < 1e-14 * (b - a) or top + 2 > stack.shape[0]:
            result += val
        else:
            mid = 0.5 * (lo + hi)
            stack[top, 0] = mid
            stack[top, 1] = hi
            stack[top + 1, 0] = lo
            stack[top + 1, 1] = mid
            top += 2
    return result
