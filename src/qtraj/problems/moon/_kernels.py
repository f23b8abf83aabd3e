r"""Compiled kernels (numba) of the moon landing: the ``(a1, tau)`` solver and the exact searches.

Every function here is compiled; the Python side lives in :mod:`.physics` (closed forms
in numpy), :mod:`.model` (the problem) and :mod:`.exact` (the exact searches' driver).
``par`` is :meth:`MoonPhysics.params() <.physics.MoonPhysics.params>`:
``h0, v0, m0, g, k, mu, m_dry, tau_fuel``.

Solving for ``(a1, tau)`` (one equation in ``tau`` per interval)
----------------------------------------------------------------
Fix the landing interval ``J`` (2, 3 or 4). Equation (1) of :mod:`.physics`
(``m(tau) = M*(tau) = m0 exp((v0 - g tau)/k)`` at any soft landing) and ``m(tau) = m1 + sum of the
burns after t1`` give the mass ``m1 = m(t1)`` (hence ``a1 = (m1 - m0)/t1``) as an explicit
function of ``tau``::

    m1 = R_J(tau) = M*(tau) - sum_{2 <= i < J} a_i (t_i - t_{i-1}) - a_J (tau - t_{J-1}),

so ``v(tau) = 0`` holds identically and the landing is the single equation
``G_J(tau) = h(tau; m1 = R_J(tau)) = 0``. Along this curve ``dG_J/dtau = (dh/dm1) R_J'``
(the ``dh/dt = v`` term vanishes), with ``dh/dm1 = -k int_0^tau (dm/dm1)/m < 0`` and
``R_J' = |a_J| - (g/k) M*(tau)`` increasing in ``tau``. Hence:

* ``G_J`` rises while ``M*(tau) > k|a_J|/g`` and falls afterwards; the turning point is
  ``tau_s = (v0 - k ln(k|a_J|/(g m0)))/g``.
* At a soft landing ``h`` must approach 0 from above: ``v(tau) = 0`` and ``h > 0`` just
  before need ``v'(tau-) > 0`` (if ``v' <= 0`` the lander rises to, or reaches with zero
  curvature, the ground from below). ``v'(tau-) = -g + k|a_J|/m(tau) > 0`` is exactly
  ``tau > tau_s``: only the *falling* branch of ``G_J`` can hold a soft landing.
* So each interval holds **at most one** candidate, the root of ``G_J`` on
  ``(max(t_{J-1}, tau_s), min(t_J, tau_fuel)]`` (it exists iff ``G_J`` is ``> 0`` at the
  left end and ``<= 0`` at the right end), found by Newton's method safeguarded by the
  bracket, to a relative ``1e-15``.
* Interval 1 likewise: ``a1 = (M*(tau) - m0)/tau``; the same computation shows ``G_1``
  strictly falls where ``|a1| > (g/k) M*(tau)`` (all ``tau > 0`` when ``v0 <= 0``).

A candidate is feasible if ``-mu <= a1 <= 0`` and ``h > 0`` before ``tau``. The last is
checked exactly: ``v'' = k u^2/m^2 >= 0``, so ``v`` is convex on every interval; an
interior minimum of ``h`` (where a violation would show) is an upward zero of ``v``, of
which each interval has at most one, located from the closed-form minimizer of ``v``
(``m = k|a|/g``) and bisection; in the landing interval there is none before ``tau``.
The state's ``tau`` is the smallest feasible candidate (the first in interval order),
i.e. ``a1`` is chosen to maximize the final mass; ``+inf`` cost if there is none.

The exact-search kernel (:func:`_exact_kernel`, with one helper per strategy for the
interval-4 candidates: :func:`_best_a4`, :func:`_certify_a4`, :func:`_all_a4`) rests on
the monotonicity facts proved in :mod:`.exact`.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit, prange

from .physics import _SMALL

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@njit(cache=True)
def _psi(r: float, lp: float) -> float:  # pragma: no cover - compiled
    """((1 + r) ln(1 + r) - r) / r, with lp = ln(1 + r); psi(r) = r/2 - r^2/6 + r^3/12 - ..."""
    if abs(r) < _SMALL:
        return r * (0.5 + r * (-1.0 / 6.0 + r * (1.0 / 12.0 - r / 20.0)))
    return (1.0 + r) * lp / r - 1.0


@njit(cache=True)
def _phi(r: float, lp: float) -> float:  # pragma: no cover - compiled
    """ln(1 + r) / r."""
    if abs(r) < _SMALL:
        return 1.0 + r * (-0.5 + r * (1.0 / 3.0 - r * 0.25))
    return lp / r


@njit(cache=True)
def _chi(r: float, lp: float) -> float:  # pragma: no cover - compiled
    """(r - ln(1 + r)) / r^2."""
    if abs(r) < _SMALL:
        return 0.5 + r * (-1.0 / 3.0 + r * (0.25 - r * 0.2))
    return (r - lp) / (r * r)


@njit(cache=True)
def _ctrl(i: int, a1: float, a2: float, a3: float, a4: float) -> float:  # pragma: no cover - compiled
    """The (i+1)-th of four values (the last for i >= 3): the control of interval i (0-based)."""
    if i == 0:
        return a1
    if i == 1:
        return a2
    if i == 2:
        return a3
    return a4


@njit(cache=True)
def _tk(i: int, t1: float, t2: float, t3: float, t4: float) -> float:  # pragma: no cover - compiled
    """Switching time t_i (t_0 = 0; t4 for i >= 4)."""
    return 0.0 if i == 0 else _ctrl(i - 1, t1, t2, t3, t4)


@njit(cache=True)
def _G(tau: float, J: int, a2: float, a3: float, a4: float, t1: float, t2: float, t3: float, t4: float, par: FloatArray) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """Landing function of interval J (1, 2, 3 = the paper's 2, 3, 4) at tau.

    Returns (G, dG/dtau, m1): the height at tau of the trajectory whose m1 = m(t1) makes
    v(tau) = 0, its derivative along that curve, and that m1.
    """
    h0, v0, m0, g, k = par[0], par[1], par[2], par[3], par[4]
    cc = (v0 - g * tau) / k
    Ms = m0 * math.exp(cc)
    burn = 0.0
    for i in range(1, J + 1):
        s = _tk(i, t1, t2, t3, t4)
        e = tau if i == J else _tk(i + 1, t1, t2, t3, t4)
        burn += _ctrl(i, 0.0, a2, a3, a4) * (e - s)
    m1 = Ms - burn
    r0 = (m1 - m0) / m0
    lp0 = math.log1p(r0)
    L = t1 * _psi(r0, lp0)
    dJ = (t1 / m0) * _chi(r0, lp0)
    lnrel = lp0
    M = m1
    for i in range(1, J + 1):
        s = _tk(i, t1, t2, t3, t4)
        e = tau if i == J else _tk(i + 1, t1, t2, t3, t4)
        d = e - s
        a = _ctrl(i, 0.0, a2, a3, a4)
        r = a * d / M
        lp = (cc - lnrel) if i == J else math.log1p(r)
        L += d * (lnrel + _psi(r, lp))
        dJ += (d / M) * _phi(r, lp)
        lnrel += lp
        M += a * d
    G = h0 + v0 * tau - 0.5 * g * tau * tau - k * L
    aJ = _ctrl(J, 0.0, a2, a3, a4)
    dG = -k * dJ * (-(g / k) * Ms - aJ)
    return G, dG, m1


@njit(cache=True)
def _G0(tau: float, par: FloatArray) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """Landing function of the first interval: a1 = (M*(tau) - m0)/tau. Returns (G, dG, a1)."""
    h0, v0, m0, g, k = par[0], par[1], par[2], par[3], par[4]
    cc = (v0 - g * tau) / k
    Ms = m0 * math.exp(cc)
    r = math.expm1(cc)
    G = h0 + v0 * tau - 0.5 * g * tau * tau - k * tau * _psi(r, cc)
    q = (m0 - Ms) - tau * g * Ms / k
    dG = -k * _chi(r, cc) * q / m0
    return G, dG, (Ms - m0) / tau


@njit(cache=True)
def _newton(J: int, lo: float, hi: float, Glo: float, Ghi: float, a2: float, a3: float, a4: float, t1: float, t2: float, t3: float, t4: float,
            par: FloatArray) -> tuple[float, float]:  # pragma: no cover - compiled
    """Root of the falling G_J on [lo, hi] with G(lo) > 0 >= G(hi). Returns (tau, m1 or a1)."""
    x = lo + (hi - lo) * Glo / (Glo - Ghi)
    if not (lo < x < hi):
        x = 0.5 * (lo + hi)
    aux = 0.0
    for _ in range(200):
        if J == 0:
            Gx, dGx, aux = _G0(x, par)
        else:
            Gx, dGx, aux = _G(x, J, a2, a3, a4, t1, t2, t3, t4, par)
        if Gx == 0.0:
            return x, aux
        if Gx > 0.0:
            lo = x
        else:
            hi = x
        xn = x - Gx / dGx if dGx < 0.0 else 0.5 * (lo + hi)
        if not (lo < xn < hi):
            xn = 0.5 * (lo + hi)
        if abs(xn - x) <= 1e-15 * abs(x) or hi - lo <= 4e-16 * abs(hi):
            x = xn
            break
        x = xn
    if J == 0:
        Gx, dGx, aux = _G0(x, par)
    else:
        Gx, dGx, aux = _G(x, J, a2, a3, a4, t1, t2, t3, t4, par)
    return x, aux


@njit(cache=True)
def _tau_s(a: float, par: FloatArray) -> float:  # pragma: no cover - compiled
    """Start of the falling branch for control a: M*(tau) = k|a|/g (inf if a >= 0)."""
    v0, m0, g, k = par[1], par[2], par[3], par[4]
    if a >= 0.0:
        return np.inf
    ts: float = (v0 - k * math.log(k * (-a) / (g * m0))) / g
    return ts


@njit(cache=True)
def _solve_interval(J: int, a2: float, a3: float, a4: float, t1: float, t2: float, t3: float, t4: float,
                    par: FloatArray) -> tuple[int, float, float]:  # pragma: no cover - compiled
    """Candidate landing in interval J (0..3). Returns (code, tau, m1_or_a1).

    code 0: root found; 1: no root, G <= 0 at the left end of the falling branch;
    2: no root, G > 0 at its right end; 3: the falling branch misses the interval.
    For J == 0 the third value is a1, otherwise m1.
    """
    h0, v0, m0, g, k, tfuel = par[0], par[1], par[2], par[3], par[4], par[7]
    s = _tk(J, t1, t2, t3, t4)
    hi = min(_tk(J + 1, t1, t2, t3, t4), tfuel)
    if J == 0:
        # branch: q(tau) = (m0 - M*) - tau g M*/k > 0; q increases, q(0) = m0 (1 - e^{v0/k})
        ts = 0.0
        if v0 > 0.0:
            lo_q, hi_q = 0.0, max(hi, 1.0)
            for _ in range(200):
                Ms = m0 * math.exp((v0 - g * hi_q) / k)
                if (m0 - Ms) - hi_q * g * Ms / k > 0.0:
                    break
                hi_q *= 2.0
            for _ in range(200):
                mid = 0.5 * (lo_q + hi_q)
                Ms = m0 * math.exp((v0 - g * mid) / k)
                if (m0 - Ms) - mid * g * Ms / k > 0.0:
                    hi_q = mid
                else:
                    lo_q = mid
            ts = hi_q
        if ts >= hi:
            return 3, np.nan, np.nan
        lo = ts
        Glo = h0 if lo == 0.0 else _G0(lo, par)[0]
        if Glo <= 0.0:
            return 1, np.nan, np.nan
        Ghi = _G0(hi, par)[0]
        if Ghi > 0.0:
            return 2, np.nan, np.nan
        tau, a1 = _newton(0, lo, hi, Glo, Ghi, a2, a3, a4, t1, t2, t3, t4, par)
        return 0, tau, a1
    ts = _tau_s(_ctrl(J, 0.0, a2, a3, a4), par)
    if ts >= hi:
        return 3, np.nan, np.nan
    lo = max(s, ts)
    if lo >= hi:
        return 3, np.nan, np.nan
    Glo = _G(lo, J, a2, a3, a4, t1, t2, t3, t4, par)[0]
    if Glo <= 0.0:
        return 1, np.nan, np.nan
    Ghi = _G(hi, J, a2, a3, a4, t1, t2, t3, t4, par)[0]
    if Ghi > 0.0:
        return 2, np.nan, np.nan
    tau, m1 = _newton(J, lo, hi, Glo, Ghi, a2, a3, a4, t1, t2, t3, t4, par)
    return 0, tau, m1


@njit(cache=True)
def _height_positive(m1: float, J: int, a2: float, a3: float, a4: float, t1: float, t2: float, t3: float, t4: float,
                     par: FloatArray) -> bool:  # pragma: no cover - compiled
    """True iff h > 0 on (0, t_J] for the trajectory through m(t1) = m1 (intervals 0..J-1).

    v is convex on each interval (v'' = k u^2/m^2); a minimum of h is an upward zero of v,
    at most one per interval, found from the minimizer of v (m = k|a|/g) and bisection.
    """
    h0, v0, m0, g, k = par[0], par[1], par[2], par[3], par[4]
    a1 = (m1 - m0) / t1
    M = m0
    lnrel = 0.0
    hs = h0
    for i in range(J):
        s = _tk(i, t1, t2, t3, t4)
        e = _tk(i + 1, t1, t2, t3, t4)
        d = e - s
        a = _ctrl(i, a1, a2, a3, a4)
        r = a * d / M
        lp = math.log1p(r)
        lne = lnrel + lp
        ve = v0 - g * e - k * lne
        if ve >= 0.0:
            tmin = e
            if a < 0.0:
                mstar = k * (-a) / g
                if M <= mstar:
                    tmin = s
                elif M + a * d < mstar:
                    tmin = s + (mstar - M) / a
            vmin = v0 - g * tmin - k * (lnrel + math.log1p(a * (tmin - s) / M))
            if vmin <= 0.0:
                zl, zh = tmin, e
                for _ in range(200):
                    zm = 0.5 * (zl + zh)
                    if zm <= zl or zm >= zh:
                        break
                    vm = v0 - g * zm - k * (lnrel + math.log1p(a * (zm - s) / M))
                    if vm < 0.0:
                        zl = zm
                    else:
                        zh = zm
                z = zh
                dz = z - s
                rz = a * dz / M
                hz = hs + v0 * dz - 0.5 * g * (z * z - s * s) - k * dz * (lnrel + _psi(rz, math.log1p(rz)))
                if hz <= 0.0:
                    return False
        hs = hs + v0 * d - 0.5 * g * (e * e - s * s) - k * d * (lnrel + _psi(r, lp))
        if hs <= 0.0:  # h(t_{i+1}) > 0 is needed too (touchdown is after t_J)
            return False
        lnrel = lne
        M = M + a * d
    return True


@njit(cache=True)
def _valid(a2: float, a3: float, a4: float, t1: float, t2: float, t3: float, t4: float, par: FloatArray) -> bool:  # pragma: no cover - compiled
    mu = par[5]
    if not (0.0 < t1 < t2 < t3 < t4):
        return False
    for a in (a2, a3, a4):
        if not (-mu <= a <= 0.0):
            return False
    return True


@njit(cache=True)
def _feasible_m1(m1: float, J: int, a2: float, a3: float, a4: float, t1: float, t2: float, t3: float, t4: float, par: FloatArray) -> bool:  # pragma: no cover - compiled
    m0, mu = par[2], par[5]
    if not (m0 - mu * t1 <= m1 <= m0):
        return False
    return _height_positive(m1, J, a2, a3, a4, t1, t2, t3, t4, par)


@njit(cache=True)
def _solve_state(a2: float, a3: float, a4: float, t1: float, t2: float, t3: float, t4: float, par: FloatArray) -> tuple[float, float, int]:  # pragma: no cover - compiled
    """(tau, a1, interval 1..4) of the state's best soft landing, or (inf, nan, 0)."""
    if not _valid(a2, a3, a4, t1, t2, t3, t4, par):
        return np.inf, np.nan, 0
    mu = par[5]
    m0 = par[2]
    code, tau, a1 = _solve_interval(0, a2, a3, a4, t1, t2, t3, t4, par)
    if code == 0 and -mu <= a1 <= 0.0:
        return tau, a1, 1
    for J in range(1, 4):
        code, tau, m1 = _solve_interval(J, a2, a3, a4, t1, t2, t3, t4, par)
        if code == 0 and _feasible_m1(m1, J, a2, a3, a4, t1, t2, t3, t4, par):
            return tau, (m1 - m0) / t1, J + 1
    return np.inf, np.nan, 0


@njit(cache=True)
def _solve_rows(X: FloatArray, par: FloatArray, tau: FloatArray, a1: FloatArray, interval: IntArray) -> None:  # pragma: no cover - compiled
    """:func:`_solve_batch` in the calling thread: for a few states (polish's difference
    gradients, finalists) a parallel region's start costs more than the solves (40 ms
    against 0.1 ms for 7 states on a loaded 2-core machine)."""
    for i in range(X.shape[0]):
        t, a, j = _solve_state(X[i, 0], X[i, 1], X[i, 2], X[i, 3], X[i, 4], X[i, 5], X[i, 6], par)
        tau[i] = t
        a1[i] = a
        interval[i] = j


@njit(cache=True, parallel=True)
def _solve_batch(X: FloatArray, par: FloatArray, tau: FloatArray, a1: FloatArray, interval: IntArray) -> None:  # pragma: no cover - compiled
    """X: (n, 7) rows a2, a3, a4, t1, t2, t3, t4."""
    n = X.shape[0]
    nblk = max(1, min(n // 256, 512))
    size = (n + nblk - 1) // nblk
    for b in prange(nblk):
        for i in range(b * size, min(n, (b + 1) * size)):
            t, a, j = _solve_state(X[i, 0], X[i, 1], X[i, 2], X[i, 3], X[i, 4], X[i, 5], X[i, 6], par)
            tau[i] = t
            a1[i] = a
            interval[i] = j


@njit(cache=True)
def _pred_a4(a2: float, a3: float, a4: float, t1: float, t2: float, t3: float, t4: float, par: FloatArray) -> tuple[bool, int, float, float]:  # pragma: no cover - compiled
    """The monotone predicate P(a4) of the module docstring. Returns (P, code, tau, m1)."""
    code, tau, m1 = _solve_interval(3, a2, a3, a4, t1, t2, t3, t4, par)
    if code == 2 or code == 3:
        return True, code, tau, m1
    if code == 1:
        return False, code, tau, m1
    ok = m1 <= par[2] and _height_positive(m1, 3, a2, a3, a4, t1, t2, t3, t4, par)
    return ok, code, tau, m1


@njit(cache=True)
def _best_a4(a2: float, a3: float, A4: FloatArray, t1: float, t2: float, t3: float, t4: float, par: FloatArray,
             guess: int) -> tuple[int, float, float, int, int]:  # pragma: no cover - compiled
    """Smallest feasible a4 of the sorted (ascending, in-bound) A4 for landing in interval 4.

    Finds the first index where the monotone predicate P holds (P(n) is taken as true)
    by a galloping search from ``guess`` (the answer of the neighbouring prefix), then
    bisection; that index is the best a4 if it is feasible, and otherwise no a4 is.
    Returns (position in A4 or -1, tau, m1, root solves, first true index).
    """
    n = A4.shape[0]
    solves = 0
    g = min(max(guess, 0), n - 1)
    p, code, tau, m1 = _pred_a4(a2, a3, A4[g], t1, t2, t3, t4, par)
    solves += 1
    h_code, h_tau, h_m1 = -1, np.nan, np.nan  # values of P at hi (hi == n: virtual)
    if p:
        hi, h_code, h_tau, h_m1 = g, code, tau, m1
        step = 1
        lo = g - 1
        while lo >= 0:
            p, code, tau, m1 = _pred_a4(a2, a3, A4[lo], t1, t2, t3, t4, par)
            solves += 1
            if not p:
                break
            hi, h_code, h_tau, h_m1 = lo, code, tau, m1
            step *= 2
            lo = hi - step
        if lo < -1:
            lo = -1
    else:
        lo = g
        hi = n
        step = 1
        nxt = g + 1
        while nxt < n:
            p, code, tau, m1 = _pred_a4(a2, a3, A4[nxt], t1, t2, t3, t4, par)
            solves += 1
            if p:
                hi, h_code, h_tau, h_m1 = nxt, code, tau, m1
                break
            lo = nxt
            step *= 2
            nxt = lo + step
    while hi - lo > 1:  # P(lo) false (or lo == -1), P(hi) true
        mid = (lo + hi) // 2
        p, code, tau, m1 = _pred_a4(a2, a3, A4[mid], t1, t2, t3, t4, par)
        solves += 1
        if p:
            hi, h_code, h_tau, h_m1 = mid, code, tau, m1
        else:
            lo = mid
    if hi < n and h_code == 0 and h_m1 >= par[2] - par[5] * t1:
        return hi, h_tau, h_m1, solves, hi
    return -1, np.inf, np.nan, solves, hi


#: strategy codes of :func:`_exact_kernel` (how the interval-4 candidates of a prefix are found)
BISECT, CERTIFY, ALL = 0, 1, 2


@njit(cache=True)
def _all_a4(a2: float, a3: float, A4: FloatArray, t1: float, t2: float, t3: float, t4: float, par: FloatArray,
            best: float) -> tuple[int, float, float, int]:  # pragma: no cover - compiled
    """Every a4 of the prefix solved in full, no bounds (strategy ``all``).

    Returns (first position in A4 of the smallest feasible tau below ``best``, or -1; that
    tau; its m1; root solves).
    """
    j4, bt, bm = -1, best, np.nan
    n4 = A4.shape[0]
    for i4 in range(n4):
        code, tau, m1 = _solve_interval(3, a2, a3, A4[i4], t1, t2, t3, t4, par)
        if code == 0 and tau < bt and _feasible_m1(m1, 3, a2, a3, A4[i4], t1, t2, t3, t4, par):
            j4, bt, bm = i4, tau, m1
    return j4, bt, bm, n4


@njit(cache=True)
def _certify_a4(a2: float, a3: float, A4: FloatArray, TS: FloatArray, Ms3: float, t1: float, t2: float, t3: float, t4: float,
                par: FloatArray, best: float, tb: float) -> tuple[int, float, float, int, float]:  # pragma: no cover - compiled
    """Every a4 of the prefix, skipped only by the per-state bounds (strategy ``certify``).

    ``TS``: tau_s of each a4; ``Ms3``: M*(t3); ``tb``: the incumbent. Returns (first
    position in A4 of the smallest feasible tau below ``best``, or -1; that tau; its m1;
    root solves; the updated incumbent).
    """
    m0, g, k, mu, tfuel = par[2], par[3], par[4], par[5], par[7]
    hi4 = min(t4, tfuel)
    j4, bt, bm, solves = -1, best, np.nan, 0
    burn = a2 * (t2 - t1) + a3 * (t3 - t2)
    for i4 in range(A4.shape[0]):
        a4 = A4[i4]
        ts = TS[i4]
        top = min(hi4, tb)
        if ts >= top or t3 >= top:
            continue
        if ts > t3:
            lo = ts
            Rlo = k * (-a4) / g - burn - a4 * (ts - t3)  # M*(ts) = k|a4|/g
        else:
            lo = t3
            Rlo = Ms3 - burn
        if Rlo > m0:  # R rises on the branch: m1 > m0 at any root
            continue
        Gt, _, m1t = _G(top, 3, a2, a3, a4, t1, t2, t3, t4, par)
        if Gt > 0.0 or m1t < m0 - mu * t1:  # root above top, or a1 < -mu
            continue
        Glo = _G(lo, 3, a2, a3, a4, t1, t2, t3, t4, par)[0]
        if Glo <= 0.0:
            continue
        tau, m1 = _newton(3, lo, top, Glo, Gt, a2, a3, a4, t1, t2, t3, t4, par)
        solves += 1
        if _feasible_m1(m1, 3, a2, a3, a4, t1, t2, t3, t4, par) and tau < bt:
            j4, bt, bm = i4, tau, m1
            tb = min(tb, tau * (1.0 + 1e-13))
    return j4, bt, bm, solves, tb


@njit(cache=True, parallel=True)
def _exact_kernel(strategy: int, A2: FloatArray, A3: FloatArray, A4: FloatArray, t1: float, t2: float, t3: float, t4: float,
                  par: FloatArray, seed_tau: float, out_tau: FloatArray, out_i3: IntArray, out_i4: IntArray, out_m1: FloatArray,
                  out_solves: IntArray) -> None:  # pragma: no cover
    """Best state per a2 (position in A2): tau, position of a3 in A3, of a4 in A4 (-1: any).

    The interval-2 candidate (once per a2) and the interval-3 ones (once per prefix
    (a2, a3)) do not depend on a4; the interval-4 ones are found as ``strategy`` says: :data:`BISECT` (:func:`_best_a4`),
    :data:`CERTIFY` (:func:`_certify_a4`, from the incumbent ``seed_tau``) or :data:`ALL`
    (:func:`_all_a4`, the brute-force reference of the exact strategies). ``seed_tau`` is
    used by ``CERTIFY`` only.
    """
    n2, n3, n4 = A2.shape[0], A3.shape[0], A4.shape[0]
    v0, m0, g, k = par[1], par[2], par[3], par[4]
    TS = np.empty(n4)
    if strategy == CERTIFY:
        for i4 in range(n4):
            TS[i4] = _tau_s(A4[i4], par)
    Ms3 = m0 * math.exp((v0 - g * t3) / k)
    for i2 in prange(n2):
        a2 = A2[i2]
        tb = seed_tau
        guess = n4 // 2
        best, b3, b4, bm = np.inf, -1, -1, np.nan
        solves = 1
        code, tau, m1 = _solve_interval(1, a2, 0.0, 0.0, t1, t2, t3, t4, par)
        if code == 0 and _feasible_m1(m1, 1, a2, 0.0, 0.0, t1, t2, t3, t4, par):
            best, b3, b4, bm = tau, 0, -1, m1
        else:
            for i3 in range(n3):
                a3 = A3[i3]
                code, tau, m1 = _solve_interval(2, a2, a3, 0.0, t1, t2, t3, t4, par)
                solves += 1
                if code == 0 and _feasible_m1(m1, 2, a2, a3, 0.0, t1, t2, t3, t4, par):
                    if tau < best:
                        best, b3, b4, bm = tau, i3, -1, m1
                        tb = min(tb, tau)
                    continue
                if n4 == 0:
                    continue
                if strategy == BISECT:
                    j4, tau, m1, s, guess = _best_a4(a2, a3, A4, t1, t2, t3, t4, par, guess)
                elif strategy == CERTIFY:
                    j4, tau, m1, s, tb = _certify_a4(a2, a3, A4, TS, Ms3, t1, t2, t3, t4, par, best, tb)
                else:
                    j4, tau, m1, s = _all_a4(a2, a3, A4, t1, t2, t3, t4, par, best)
                solves += s
                if j4 >= 0 and tau < best:
                    best, b3, b4, bm = tau, i3, j4, m1
        out_tau[i2] = best
        out_i3[i2] = b3
        out_i4[i2] = b4
        out_m1[i2] = bm
        out_solves[i2] = solves
