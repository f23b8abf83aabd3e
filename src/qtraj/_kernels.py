"""Compiled inner loops (numba) for exhaustive enumeration.

These kernels walk consecutive state indices like an odometer: the path's values at
the quadrature nodes are kept as partial sums over the digits of the slower
variables, so moving to the next state costs one vector add of length Q (plus the
integrand), not D of them. That, and fusing the integrand into the same loop
without (chunk x Q) temporaries, is why this is compiled code and not numpy.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

_FAST = {"reassoc", "contract"}


@njit(cache=True, fastmath=_FAST)
def _linear_path_block(i0, n, levels, TQ, TD, cQ, cD, w, out, off):  # pragma: no cover - compiled
    D = levels.shape[0]
    Q = w.shape[0]
    d = np.empty(D, np.int64)
    r = i0
    for k in range(D):
        d[k] = r % levels[k]
        r //= levels[k]
    PQ = np.empty((D + 1, Q + 1))
    PD = np.empty((D + 1, Q))
    PQ[D, :] = cQ
    PD[D, :] = cD
    for k in range(D - 1, -1, -1):
        for q in range(Q + 1):
            PQ[k, q] = PQ[k + 1, q] + TQ[k, d[k], q]
        for q in range(Q):
            PD[k, q] = PD[k + 1, q] + TD[k, d[k], q]
    for i in range(n):
        qmin = np.inf
        for q in range(Q + 1):
            qmin = min(qmin, PQ[0, q])
        if qmin <= 0.0:
            out[off + i] = np.inf
        else:
            acc = 0.0
            for q in range(Q):
                yp = PD[0, q]
                acc += w[q] * math.sqrt((1.0 + yp * yp) / PQ[0, q])
            out[off + i] = acc
        if i == n - 1:
            break
        k = 0
        while k < D:
            d[k] += 1
            if d[k] < levels[k]:
                break
            d[k] = 0
            k += 1
        for j in range(k, -1, -1):
            for q in range(Q + 1):
                PQ[j, q] = PQ[j + 1, q] + TQ[j, d[j], q]
            for q in range(Q):
                PD[j, q] = PD[j + 1, q] + TD[j, d[j], q]


@njit(cache=True, parallel=True)
def linear_path_costs(start, n, levels, TQ, TD, cQ, cD, w, out):  # pragma: no cover - compiled
    """Brachistochrone quadrature for the states ``start .. start+n-1`` of a linear path family.

    At quadrature node q the depth quotient is ``q_q = cQ[q] + sum_k TQ[k, d_k, q]`` and the
    slope ``y'_q = cD[q] + sum_k TD[k, d_k, q]``; column Q of TQ/cQ is the quotient at the
    start, ``-y'(x0)``. The cost is ``sum_q w[q] sqrt((1 + y'_q^2) / q_q)``, +inf when any
    quotient is <= 0 (the path does not descend from the start, or regains its height).
    """
    nblk = max(1, min(n // 4096, 256))
    size = (n + nblk - 1) // nblk
    for b in prange(nblk):
        lo = b * size
        hi = min(n, lo + size)
        if hi > lo:
            _linear_path_block(start + lo, hi - lo, levels, TQ, TD, cQ, cD, w, out, lo)
