r"""The moon landing problem (paper, Section 6.3): vertical soft landing, maximal final mass.

Physics
-------
Height ``h``, velocity ``v`` (up positive), mass ``m``; the control is ``u = dm/dt``,
``-mu <= u <= 0``, and the thrust is ``-k u``::

    h' = v,   v' = -g - k u / m,   m' = u,   h(0) = h0, v(0) = v0, m(0) = m0.

A *soft landing* at ``tau`` means ``h(tau) = 0``, ``v(tau) = 0`` and ``h(t) > 0`` for
``0 <= t < tau``; the fuel bound is ``m(t) >= m_dry``. Integrating ``v'`` gives
``v(t) = v0 - g t - k ln(m(t)/m0)``, so ``v(tau) = 0`` forces

    m(tau) = M*(tau) = m0 exp((v0 - g tau)/k)                                     (1)

for *any* control: maximizing the final mass is minimizing the flight time. The fuel
bound is ``tau <= tau_fuel = (v0 - k ln(m_dry/m0))/g`` (the mass only decreases).

Discretization (the paper's)
----------------------------
Switching times ``0 = t0 < t1 < t2 < t3 < t4``; ``u = a_j`` on interval ``j``
(``[0, t1]``, ``(t1, t2]``, ``(t2, t3]``, ``(t3, t4]``). ``a2, a3, a4`` are the search
variables (paper: the grid ``-15, -14.99, ..., -0.1``, 1491 values; the printed set ends
in "0.1", read as -0.1, see ``PAPER-NOTES.md``); ``a1`` and ``tau`` are solved from the
landing conditions. A state with a control outside ``[-mu, 0]`` is infeasible. When the
lander touches down in interval ``j < 4``, the controls of later intervals are unused.
With variable switching times (paper, remark 2) ``t1, t2, t3`` are search variables
too; a state whose times are not increasing (``0 < t1 < t2 < t3 < t4``) is infeasible.

Closed form
-----------
On interval ``i`` (start ``s``, mass ``M`` at ``s``, ``d = t - s``, ``r = a_i d / M``)
``m = M + a_i d`` and, with ``psi(r) = ((1 + r) ln(1 + r) - r)/r`` (``psi(0) = 0``)::

    int_s^t ln(m(x)/m0) dx = d (ln(M/m0) + psi(r)),
    h(t) = h(s) + v0 d - g (t^2 - s^2)/2 - k d (ln(M/m0) + psi(r)).

``psi`` is evaluated from ``log1p`` and by its series for ``|r| < 1e-4`` (``a1`` near 0
is exactly where the optimum sits), so there is no cancellation. Tests check ``h, v, m``
against ``scipy.integrate.solve_ivp`` at ``rtol = 1e-12``.

Solving for ``(a1, tau)`` (one equation in ``tau`` per interval)
----------------------------------------------------------------
Fix the landing interval ``J`` (2, 3 or 4). Equation (1) and ``m(tau) = m1 + sum of the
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

Exact search of the grid (Method I)
-----------------------------------
:meth:`MoonLanding.exact_search` returns the true optimum of the grid without
evaluating all ``N`` states. For a prefix ``(a2, a3)`` (and switching times) the
landing candidates in intervals 1-3 do not depend on ``a4``. For a landing in interval
4, with ``G(tau, a4)`` the function ``G_4`` above:

(a) ``dG/da4 > 0`` at fixed ``tau > t3``: raising ``a4`` with ``m(tau)`` held by (1) lowers
    ``m1`` by ``(tau - t3) da4`` and every ``m(x)``, ``x < tau``, which raises ``h(tau)``.
(b) Along the solution curve (implicit function theorem on ``v(tau) = h(tau) = 0``)
    ``dm1/da4 = -J4/J1 < 0`` and ``dtau/da4 = (k/m)((tau - t3) - J4/J1)/v'(tau) > 0``,
    ``J1 = int_0^tau (dm/dm1)/m``, ``J4 = int_{t3}^tau (x - t3)/m`` (``J4 < (tau - t3) J1``).
(c) The set ``E`` of ``a4`` with a root is an interval: "root below ``min(t4, tau_fuel)``"
    is ``a4 <= alpha_hi`` by (a); "``G > 0`` at the left end" is ``a4 >= alpha_lo``
    because ``G(max(t3, tau_s(a4)), a4)`` is non-decreasing in ``a4`` (constant while
    ``tau_s <= t3``, then ``d/da4 = dG/da4 > 0`` since ``dG/dtau = 0`` at ``tau_s``).
(d) Feasibility is ``m1 <= m0`` (``a1 <= 0``), ``m1 >= m0 - mu t1`` and "``h > 0`` on
    ``[0, t3]``"; the last holds for ``m1`` below a threshold, because ``h(t)`` falls
    strictly with ``m1`` at every ``t > 0``.

By (b)-(d) the feasible ``a4`` form one interval of ``E`` and ``tau`` increases with ``a4``
on it, so the prefix's best state is its *smallest feasible* ``a4``. The predicate
``P(a4)`` = "no root because ``G`` is still positive at the right end (or the falling
branch is empty), or (root, ``m1 <= m0`` and ``h > 0`` before ``tau``)" is monotone
(false, then true) in ``a4``. Its first true grid value is the best ``a4`` if it is
feasible, and otherwise proves that no ``a4`` of the prefix is feasible. It is found by
a galloping search from the answer of the previous ``a3`` (answers move little between
neighbouring prefixes), then bisection: a few root solves per prefix (at most
``~2 log2(L4)``) instead of ``L4``. On the paper's grid: 8.2e6 root solves for 3.3e9
states, about 5 s on 2 cores. Tests compare with brute force on reduced, irregular and
re-timed grids (touchdown in each of the four intervals).

A second exact strategy, ``strategy="certify"``, uses only per-state bounds: with an
incumbent ``tau_b`` (from a coarse sub-grid), a state can beat it only if
``G(min(tau_b, t4, tau_fuel)) <= 0`` (``G`` falls on its branch) and
``R(max(t3, tau_s)) <= m0`` and ``R(min(tau_b, ...)) >= m0 - mu t1`` (``R`` rises on the
branch, so any root would have ``a1 > 0`` or ``a1 < -mu``); the few other states are
solved in full. It visits every state and is used to cross-check (about 100 s on the
paper's grid). ``strategy="all"`` solves every state in full, without any bound.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit, prange

from ..results import SearchResult
from ..space import SearchSpace
from .base import PaperRecord, Problem
from .registry import Preset, register

__all__ = ["MoonPhysics", "BangBang", "MoonLanding", "PAPER_SWITCH_TIMES", "paper_control_grid"]

#: the paper's switching times t1..t4
PAPER_SWITCH_TIMES = (25.0, 75.0, 200.0, 400.0)
_CTRL_NAMES = ("a2", "a3", "a4")
_TIME_NAMES = ("t1", "t2", "t3")
_SMALL = 1e-4  # below this |r| the series of psi, phi, chi are used


# ===========================================================================
# compiled kernels
@njit(cache=True)
def _psi(r, lp):  # pragma: no cover - compiled
    """((1 + r) ln(1 + r) - r) / r, with lp = ln(1 + r); psi(r) = r/2 - r^2/6 + r^3/12 - ..."""
    if abs(r) < _SMALL:
        return r * (0.5 + r * (-1.0 / 6.0 + r * (1.0 / 12.0 - r / 20.0)))
    return (1.0 + r) * lp / r - 1.0


@njit(cache=True)
def _phi(r, lp):  # pragma: no cover - compiled
    """ln(1 + r) / r."""
    if abs(r) < _SMALL:
        return 1.0 + r * (-0.5 + r * (1.0 / 3.0 - r * 0.25))
    return lp / r


@njit(cache=True)
def _chi(r, lp):  # pragma: no cover - compiled
    """(r - ln(1 + r)) / r^2."""
    if abs(r) < _SMALL:
        return 0.5 + r * (-1.0 / 3.0 + r * (0.25 - r * 0.2))
    return (r - lp) / (r * r)


@njit(cache=True)
def _ctrl(i, a1, a2, a3, a4):  # pragma: no cover - compiled
    if i == 0:
        return a1
    if i == 1:
        return a2
    if i == 2:
        return a3
    return a4


@njit(cache=True)
def _tk(i, t1, t2, t3, t4):  # pragma: no cover - compiled
    if i == 0:
        return 0.0
    if i == 1:
        return t1
    if i == 2:
        return t2
    if i == 3:
        return t3
    return t4


@njit(cache=True)
def _G(tau, J, a2, a3, a4, t1, t2, t3, t4, par):  # pragma: no cover - compiled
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
def _G0(tau, par):  # pragma: no cover - compiled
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
def _newton(J, lo, hi, Glo, Ghi, a2, a3, a4, t1, t2, t3, t4, par):  # pragma: no cover - compiled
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
def _tau_s(a, par):  # pragma: no cover - compiled
    """Start of the falling branch for control a: M*(tau) = k|a|/g (inf if a >= 0)."""
    v0, m0, g, k = par[1], par[2], par[3], par[4]
    if a >= 0.0:
        return np.inf
    return (v0 - k * math.log(k * (-a) / (g * m0))) / g


@njit(cache=True)
def _solve_interval(J, a2, a3, a4, t1, t2, t3, t4, par):  # pragma: no cover - compiled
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
def _height_positive(m1, J, a2, a3, a4, t1, t2, t3, t4, par):  # pragma: no cover - compiled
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
def _valid(a2, a3, a4, t1, t2, t3, t4, par):  # pragma: no cover - compiled
    mu = par[5]
    if not (0.0 < t1 < t2 < t3 < t4):
        return False
    for a in (a2, a3, a4):
        if not (-mu <= a <= 0.0):
            return False
    return True


@njit(cache=True)
def _feasible_m1(m1, J, a2, a3, a4, t1, t2, t3, t4, par):  # pragma: no cover - compiled
    m0, mu = par[2], par[5]
    if not (m0 - mu * t1 <= m1 <= m0):
        return False
    return _height_positive(m1, J, a2, a3, a4, t1, t2, t3, t4, par)


@njit(cache=True)
def _solve_state(a2, a3, a4, t1, t2, t3, t4, par):  # pragma: no cover - compiled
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


@njit(cache=True, parallel=True)
def _solve_batch(X, par, tau, a1, interval):  # pragma: no cover - compiled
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
def _pred_a4(a2, a3, a4, t1, t2, t3, t4, par):  # pragma: no cover - compiled
    """The monotone predicate P(a4) of the module docstring. Returns (P, code, tau, m1)."""
    code, tau, m1 = _solve_interval(3, a2, a3, a4, t1, t2, t3, t4, par)
    if code == 2 or code == 3:
        return True, code, tau, m1
    if code == 1:
        return False, code, tau, m1
    ok = m1 <= par[2] and _height_positive(m1, 3, a2, a3, a4, t1, t2, t3, t4, par)
    return ok, code, tau, m1


@njit(cache=True)
def _best_a4(a2, a3, A4, t1, t2, t3, t4, par, guess):  # pragma: no cover - compiled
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


@njit(cache=True, parallel=True)
def _exact_bisect(A2, A3, A4, t1, t2, t3, t4, par, out_tau, out_i3, out_i4, out_m1, out_solves):  # pragma: no cover
    """Best state per a2 (position in A2): tau, position of a3 in A3, of a4 in A4 (-1: any)."""
    n2, n3 = A2.shape[0], A3.shape[0]
    for i2 in prange(n2):
        a2 = A2[i2]
        best, b3, b4, bm = np.inf, -1, -1, np.nan
        solves = 1
        code, tau, m1 = _solve_interval(1, a2, 0.0, 0.0, t1, t2, t3, t4, par)
        if code == 0 and _feasible_m1(m1, 1, a2, 0.0, 0.0, t1, t2, t3, t4, par):
            best, b3, b4, bm = tau, 0, -1, m1
        else:
            guess = A4.shape[0] // 2
            for i3 in range(n3):
                a3 = A3[i3]
                code, tau, m1 = _solve_interval(2, a2, a3, 0.0, t1, t2, t3, t4, par)
                solves += 1
                if code == 0 and _feasible_m1(m1, 2, a2, a3, 0.0, t1, t2, t3, t4, par):
                    if tau < best:
                        best, b3, b4, bm = tau, i3, -1, m1
                    continue
                if A4.shape[0] == 0:
                    continue
                j4, tau, m1, s, guess = _best_a4(a2, a3, A4, t1, t2, t3, t4, par, guess)
                solves += s
                if j4 >= 0 and tau < best:
                    best, b3, b4, bm = tau, i3, j4, m1
        out_tau[i2] = best
        out_i3[i2] = b3
        out_i4[i2] = b4
        out_m1[i2] = bm
        out_solves[i2] = solves


@njit(cache=True, parallel=True)
def _exact_all(A2, A3, A4, t1, t2, t3, t4, par, out_tau, out_i3, out_i4, out_m1, out_solves):  # pragma: no cover
    """Every state solved in full, no bounds (the interval 1-3 candidates, which do not
    depend on a4, once per prefix): the brute-force reference of the exact strategies."""
    n2, n3, n4 = A2.shape[0], A3.shape[0], A4.shape[0]
    for i2 in prange(n2):
        a2 = A2[i2]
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
                    continue
                for i4 in range(n4):
                    code, tau, m1 = _solve_interval(3, a2, a3, A4[i4], t1, t2, t3, t4, par)
                    solves += 1
                    if code == 0 and tau < best and _feasible_m1(m1, 3, a2, a3, A4[i4], t1, t2, t3, t4, par):
                        best, b3, b4, bm = tau, i3, i4, m1
        out_tau[i2] = best
        out_i3[i2] = b3
        out_i4[i2] = b4
        out_m1[i2] = bm
        out_solves[i2] = solves


@njit(cache=True, parallel=True)
def _exact_certify(A2, A3, A4, t1, t2, t3, t4, par, seed_tau, out_tau, out_i3, out_i4, out_m1, out_solves):  # pragma: no cover
    """Visit every state; skip it only by the per-state bounds of the module docstring."""
    n2, n3, n4 = A2.shape[0], A3.shape[0], A4.shape[0]
    v0, m0, g, k, mu, tfuel = par[1], par[2], par[3], par[4], par[5], par[7]
    hi4 = min(t4, tfuel)
    TS = np.empty(n4)
    for i4 in range(n4):
        TS[i4] = _tau_s(A4[i4], par)
    Ms3 = m0 * math.exp((v0 - g * t3) / k)
    for i2 in prange(n2):
        a2 = A2[i2]
        tb = seed_tau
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
                burn = a2 * (t2 - t1) + a3 * (t3 - t2)
                for i4 in range(n4):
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
                    if _feasible_m1(m1, 3, a2, a3, a4, t1, t2, t3, t4, par) and tau < best:
                        best, b3, b4, bm = tau, i3, i4, m1
                        tb = min(tb, tau * (1.0 + 1e-13))
        out_tau[i2] = best
        out_i3[i2] = b3
        out_i4[i2] = b4
        out_m1[i2] = bm
        out_solves[i2] = solves


# ===========================================================================
# physics in Python
def _psi_np(r: np.ndarray) -> np.ndarray:
    r = np.asarray(r, dtype=float)
    small = np.abs(r) < _SMALL
    rs = np.where(small, 1.0, r)
    with np.errstate(invalid="ignore", divide="ignore"):
        direct = (1.0 + rs) * np.log1p(rs) / rs - 1.0
    series = r * (0.5 + r * (-1.0 / 6.0 + r * (1.0 / 12.0 - r / 20.0)))
    return np.where(small, series, direct)


@dataclass(frozen=True)
class BangBang:
    """The continuous optimum: free fall on ``[0, switch_time]``, then ``u = -mu`` until ``tau``."""

    switch_time: float
    tau: float
    final_mass: float
    physics: MoonPhysics

    @property
    def fuel_used(self) -> float:
        return self.physics.m0 - self.final_mass

    def state(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(h, v, m)`` at times ``t`` (closed form)."""
        p = self.physics
        t = np.asarray(t, dtype=float)
        ts = self.switch_time
        d = np.maximum(t - ts, 0.0)
        tf = np.minimum(t, ts)
        h = p.h0 + p.v0 * tf - 0.5 * p.g * tf**2
        v = p.v0 - p.g * tf
        r = -p.mu * d / p.m0
        h = h + v * d - 0.5 * p.g * d**2 - p.k * d * _psi_np(r)
        v = v - p.g * d - p.k * np.log1p(r)
        m = p.m0 - p.mu * d
        return h, v, m

    def trajectory(self, n: int = 801) -> dict[str, np.ndarray]:
        t = np.linspace(0.0, self.tau, int(n))
        h, v, m = self.state(t)
        return {"t": t, "h": h, "v": v, "m": m}


@dataclass(frozen=True)
class MoonPhysics:
    """Data of the landing (the paper's by default); SI units (m, s, kg)."""

    h0: float = 50002.65
    v0: float = -178.0
    m0: float = 2500.0
    g: float = 1.63
    k: float = 585.0
    mu: float = 15.0
    m_dry: float = 800.0

    def __post_init__(self) -> None:
        for name in ("h0", "v0", "m0", "g", "k", "mu", "m_dry"):
            val = getattr(self, name)
            if isinstance(val, bool) or not isinstance(val, (int, float, np.floating, np.integer)) or not math.isfinite(val):
                raise ValueError(f"{name}: expected a finite number, got {val!r}")
            object.__setattr__(self, name, float(val))
        for name in ("h0", "m0", "g", "k", "mu", "m_dry"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be positive, got {getattr(self, name)}")
        if not self.m_dry < self.m0:
            raise ValueError(f"m_dry: the dry mass must be below m0={self.m0}, got {self.m_dry}")

    @property
    def tau_fuel(self) -> float:
        """Latest touchdown the fuel allows: ``M*(tau) = m_dry``."""
        return (self.v0 - self.k * math.log(self.m_dry / self.m0)) / self.g

    def mass_at_touchdown(self, tau: Any) -> Any:
        """``M*(tau) = m0 exp((v0 - g tau)/k)``: the mass of any soft landing at ``tau``."""
        return self.m0 * np.exp((self.v0 - self.g * np.asarray(tau, dtype=float)) / self.k)

    def params(self) -> np.ndarray:
        return np.array([self.h0, self.v0, self.m0, self.g, self.k, self.mu, self.m_dry, self.tau_fuel])

    def bang_bang(self) -> BangBang | None:
        """Free fall, then full thrust (cached per physics); see :func:`_bang_bang`."""
        return _bang_bang(self)

    def _bang_bang_uncached(self) -> BangBang | None:
        """Free fall, then full thrust ``u = -mu`` until touchdown (None if infeasible).

        For a touchdown at ``tau`` the switch follows from the mass, ``t_s = tau -
        (m0 - M*(tau))/mu``; the height of that trajectory at ``tau`` falls with ``tau``
        wherever the final thrust exceeds the weight, and its root is found by Brent's
        method. This is the minimum-time (hence maximum-mass) soft landing (Meditch 1964;
        tests compare it with a direct numerical optimization).
        """
        from scipy.optimize import brentq

        def parts(tau: float) -> tuple[float, float]:
            ts = tau - (self.m0 - float(self.mass_at_touchdown(tau))) / self.mu
            return ts, float(BangBang(ts, tau, 0.0, self).state(tau)[0])

        # tau_lo: thrust from t = 0 (ts = 0); touchdown needs ts >= 0 and M* >= m_dry
        def ts_of(tau: float) -> float:
            return parts(tau)[0]

        hi = self.tau_fuel
        if ts_of(hi) < 0:
            return None
        lo = 0.0 if ts_of(0.0) >= 0 else brentq(ts_of, 0.0, hi, xtol=1e-14)
        # h(tau) along the family: positive where the lander is still airborne
        grid = np.linspace(lo, hi, 4097)
        hs = np.array([parts(t)[1] for t in grid])
        idx = np.flatnonzero((hs[:-1] > 0) & (hs[1:] <= 0))
        for i in idx:
            tau = brentq(lambda t: parts(t)[1], grid[i], grid[i + 1], xtol=1e-13, rtol=4 * np.finfo(float).eps)
            ts, _ = parts(tau)
            bb = BangBang(ts, tau, float(self.mass_at_touchdown(tau)), self)
            # soft landing needs thrust > weight at touchdown and h > 0 before
            if self.k * self.mu / bb.final_mass > self.g:
                tt = np.linspace(0.0, tau, 20001)[:-1]
                if np.all(bb.state(tt)[0] > 0):
                    return bb
        return None


@functools.lru_cache(maxsize=32)
def _bang_bang(physics: MoonPhysics) -> BangBang | None:
    return physics._bang_bang_uncached()


# ===========================================================================
def paper_control_grid(levels: int | None = None, step: float | None = None, low: float = -15.0, high: float = -0.1) -> np.ndarray:
    """The paper's control values ``low, low + step, ..., high`` (default 1491 values, step 0.01)."""
    if levels is not None and step is not None:
        raise ValueError("give levels or step, not both")
    if step is not None:
        if isinstance(step, bool) or not isinstance(step, (int, float, np.floating)) or not step > 0:
            raise ValueError(f"step: must be a positive number, got {step!r}")
        n = (high - low) / float(step)
        if abs(n - round(n)) > 1e-6:
            raise ValueError(f"step: {step} does not divide the control range [{low}, {high}] (width {high - low:g})")
        levels = int(round(n)) + 1
    if levels is None:
        levels = 1491
    if isinstance(levels, bool) or not isinstance(levels, (int, np.integer)) or levels < 1:
        raise ValueError(f"levels: expected an integer >= 1, got {levels!r}")
    if levels == 1:
        return np.array([high])
    return np.round(np.linspace(low, high, int(levels)), 12)


class MoonLanding(Problem):
    """The paper's moon landing on a grid of controls (and optionally switching times).

    Variables (index order, variable 0 least significant): ``a2, a3, a4`` and, when
    ``space`` has six variables, ``t1, t2, t3`` (``t4 = switch_times[3]``). With three
    variables the switching times are ``switch_times`` (default the paper's
    ``25, 75, 200, 400``). The cost is ``-m(tau)`` (``+inf`` without a soft landing);
    :attr:`maximize` is True and the objective is the final mass.
    """

    objective_name = "final mass"
    maximize = True
    exhaustive_rate = 5.0e5  # per-state solves per second on 2 cores (the brute-force batch path)
    parallel_inside = True

    def __init__(
        self,
        name: str,
        space: SearchSpace,
        physics: MoonPhysics | None = None,
        switch_times: Sequence[float] = PAPER_SWITCH_TIMES,
        paper: PaperRecord | None = None,
    ):
        super().__init__(name, space, paper)
        if physics is None:
            physics = MoonPhysics()
        if not isinstance(physics, MoonPhysics):
            raise TypeError(f"physics: expected MoonPhysics, got {type(physics).__name__}")
        self.physics = physics
        if space.ndim not in (3, 6):
            raise ValueError(f"space: expected 3 variables (a2, a3, a4) or 6 (a2, a3, a4, t1, t2, t3), got {space.ndim}")
        try:
            st = tuple(float(t) for t in switch_times)
        except TypeError:
            raise ValueError(f"switch_times: expected 4 numbers t1 < t2 < t3 < t4, got {switch_times!r}") from None
        if len(st) != 4 or not all(math.isfinite(t) for t in st):
            raise ValueError(f"switch_times: expected 4 finite numbers t1 < t2 < t3 < t4, got {switch_times!r}")
        if space.ndim == 3 and not (0 < st[0] < st[1] < st[2] < st[3]):
            raise ValueError(f"switch_times: need 0 < t1 < t2 < t3 < t4, got {st}")
        if not st[3] > 0:
            raise ValueError(f"switch_times: t4 must be positive, got {st[3]}")
        self.switch_times = st
        self.free_times = space.ndim == 6
        self._par = physics.params()
        self._ref: dict[str, Any] | None = None

    # ------------------------------------------------------------- plumbing
    def with_space(self, space: SearchSpace, name: str | None = None) -> MoonLanding:
        return MoonLanding(name or self.name, space, self.physics, self.switch_times)

    def _rows(self, values: Any) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        if v.ndim == 1:
            v = v.reshape(1, -1)
        if v.ndim != 2 or v.shape[1] != self.space.ndim:
            raise ValueError(f"values: expected shape (n, {self.space.ndim}), got {np.shape(values)}")
        X = np.empty((v.shape[0], 7))
        X[:, :3] = v[:, :3]
        if self.free_times:
            X[:, 3:6] = v[:, 3:6]
        else:
            X[:, 3:6] = self.switch_times[:3]
        X[:, 6] = self.switch_times[3]
        return X

    def solve(self, values: Any) -> dict[str, np.ndarray]:
        """Landing of each state: ``tau``, ``a1``, ``interval`` (1..4, 0 if none), ``final_mass``."""
        X = np.ascontiguousarray(self._rows(values))
        n = X.shape[0]
        tau = np.empty(n)
        a1 = np.empty(n)
        interval = np.empty(n, dtype=np.int64)
        if n:
            _solve_batch(X, self._par, tau, a1, interval)
        with np.errstate(over="ignore"):
            mass = np.where(np.isfinite(tau), self.physics.mass_at_touchdown(np.where(np.isfinite(tau), tau, 0.0)), -np.inf)
        return {"tau": tau, "a1": a1, "interval": interval, "final_mass": mass}

    def cost_values(self, values: np.ndarray) -> np.ndarray:
        v = np.asarray(values, dtype=float)
        if v.ndim != 2 or v.shape[1] != self.space.ndim:
            raise ValueError(f"values: expected shape (n, {self.space.ndim}), got {v.shape}")
        return -self.solve(v)["final_mass"]

    def accurate_cost(self, values: Any) -> float:
        """The batch solve is already converged to ~1e-15 relative in ``tau``; it is reused."""
        return float(self.cost_values(np.asarray(values, dtype=float).reshape(1, -1))[0])

    # ------------------------------------------------------------ reporting
    def reference(self) -> dict[str, Any]:
        if self._ref is None:
            bb = self.physics.bang_bang()
            if bb is None:
                self._ref = {"objective": math.nan, "name": "bang-bang", "switch_time": math.nan, "tau": math.nan, "feasible": False}
            else:
                self._ref = {"objective": bb.final_mass, "name": "bang-bang", "switch_time": bb.switch_time, "tau": bb.tau,
                             "fuel_used": bb.fuel_used, "feasible": True}
        return dict(self._ref)

    def times_of(self, values: Any) -> tuple[float, float, float, float]:
        X = self._rows(values)
        if X.shape[0] != 1:
            raise ValueError("values: expected one state")
        return tuple(float(t) for t in X[0, 3:7])  # type: ignore[return-value]

    def describe(self, values: Any) -> dict[str, Any]:
        v = np.asarray(values, dtype=float).reshape(1, -1)
        s = self.solve(v)
        tau, a1, J, mass = float(s["tau"][0]), float(s["a1"][0]), int(s["interval"][0]), float(s["final_mass"][0])
        ref = self.reference()
        times = self.times_of(v)
        ctrl = [float(c) for c in v[0, :3]]
        d: dict[str, Any] = {
            "feasible": bool(np.isfinite(tau)),
            "a1": a1,
            "controls": {"a1": a1, "a2": ctrl[0], "a3": ctrl[1], "a4": ctrl[2]},
            "switch_times": list(times),
            "tau": tau,
            "final_mass": mass,
            "fuel_used": self.physics.m0 - mass if np.isfinite(tau) else math.nan,
            "landing_interval": J,
            "unused_controls": [f"a{j}" for j in range(J + 1, 5)] if J else [],
            "reference_final_mass": ref["objective"],
            "reference_tau": ref["tau"],
        }
        if np.isfinite(tau) and ref.get("feasible"):
            d["error_percent"] = 100.0 * (ref["objective"] - mass) / ref["objective"]
            d["mass_gap"] = ref["objective"] - mass
            d["tau_gap"] = tau - ref["tau"]
        else:
            d["error_percent"] = math.inf
        return d

    def state_at(self, values: Any, t: Any, a1: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Closed-form ``(h, v, m)`` at times ``t`` for the state ``values`` (``a1`` solved unless given)."""
        v = np.asarray(values, dtype=float).reshape(1, -1)
        if a1 is None:
            a1 = float(self.solve(v)["a1"][0])
            if not math.isfinite(a1):
                raise ValueError(f"state {v[0].tolist()} has no soft landing (infeasible); pass a1 explicitly")
        T = (0.0, *self.times_of(v))
        a = (float(a1), *map(float, v[0, :3]))
        p = self.physics
        t = np.asarray(t, dtype=float)
        if np.any(t < 0):
            raise ValueError("t: times must be >= 0")
        h = np.full(t.shape, np.nan)
        vel = np.full(t.shape, np.nan)
        m = np.full(t.shape, np.nan)
        M, lnrel, hs = p.m0, 0.0, p.h0
        for i in range(4):
            s, e = T[i], T[i + 1]
            sel = (t >= s) if i == 0 else (t > s)
            if i < 3:
                sel = sel & (t <= e)
            d = t[sel] - s
            r = a[i] * d / M
            m[sel] = M + a[i] * d
            with np.errstate(invalid="ignore", divide="ignore"):  # beyond an empty tank: nan
                vel[sel] = p.v0 - p.g * t[sel] - p.k * (lnrel + np.log1p(r))
                h[sel] = hs + p.v0 * d - 0.5 * p.g * (t[sel] ** 2 - s * s) - p.k * d * (lnrel + _psi_np(r))
            if i == 3 or (t.size and e >= t.max()):
                break
            D = e - s
            rD = a[i] * D / M
            hs = hs + p.v0 * D - 0.5 * p.g * (e * e - s * s) - p.k * D * (lnrel + float(_psi_np(np.array(rD))))
            lnrel += math.log1p(rD)
            M += a[i] * D
        return h, vel, m

    def trajectory(self, values: Any, n: int = 801) -> dict[str, np.ndarray]:
        """``{"t", "h", "v", "m"}`` on ``n`` times from 0 to touchdown (ValueError if infeasible).

        The switching times inside ``[0, tau]`` are included among the samples.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise ValueError(f"n: expected an integer >= 2, got {n!r}")
        v = np.asarray(values, dtype=float).reshape(1, -1)
        s = self.solve(v)
        tau, a1 = float(s["tau"][0]), float(s["a1"][0])
        if not math.isfinite(tau):
            raise ValueError(f"state {v[0].tolist()} has no soft landing (infeasible)")
        t = np.linspace(0.0, tau, int(n))
        knots = [x for x in self.times_of(v) if 0 < x < tau]
        t = np.unique(np.concatenate([t, knots]))
        h, vel, m = self.state_at(v, t, a1)
        return {"t": t, "h": h, "v": vel, "m": m, "tau": tau, "a1": a1}

    # -------------------------------------------------------- exact search
    def _time_combos(self) -> list[tuple[tuple[float, float, float], tuple[int, int, int]]]:
        if not self.free_times:
            return [(self.switch_times[:3], (0, 0, 0))]
        out = []
        T1, T2, T3 = (self.space.values[k] for k in (3, 4, 5))
        t4 = self.switch_times[3]
        for d3, c in enumerate(T3):
            for d2, b in enumerate(T2):
                for d1, a in enumerate(T1):
                    if 0 < a < b < c < t4:
                        out.append(((float(a), float(b), float(c)), (d1, d2, d3)))
        return out

    def _in_bounds(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """In-bound values of control variable k, ascending, and their digits."""
        vals = self.space.values[k]
        ok = np.flatnonzero((vals >= -self.physics.mu) & (vals <= 0.0))
        order = ok[np.argsort(vals[ok], kind="stable")]
        return np.ascontiguousarray(vals[order]), order.astype(np.int64)

    def exact_search(self, strategy: str = "bisect", *, progress: bool | None = None, finalists: int = 8,
                     seed_tau: float | None = None, **_ignored: Any) -> SearchResult:
        """Method I: the true optimum of the grid (see the module docstring for the proofs).

        ``strategy="bisect"`` (default): per prefix ``(a2, a3)`` galloping/binary search for
        the best ``a4``. ``strategy="certify"``: every state, pruned only by per-state bounds
        from an incumbent (``seed_tau``, else the best of a coarse sub-grid).
        ``strategy="all"``: every state solved in full, no pruning (brute force; the
        ``a4``-independent touchdown candidates of intervals 1-3 once per prefix). All three
        are exact; ``nfev`` counts root solves. Extra keyword arguments of
        :func:`qtraj.classical.exhaustive` are accepted and ignored.
        """
        if strategy not in ("bisect", "certify", "all"):
            raise ValueError(f"strategy: expected 'bisect', 'certify' or 'all', got {strategy!r}")
        t0 = time.perf_counter()
        A2, D2 = self._in_bounds(0)
        A3, D3 = self._in_bounds(1)
        A4, D4 = self._in_bounds(2)
        par = self._par
        t4 = self.switch_times[3]
        cands: list[tuple[float, tuple[int, ...], float, int]] = []  # tau, digits, m1, interval-hint
        solves = 0
        combos = self._time_combos()
        if strategy == "certify" and seed_tau is None:
            seed_tau = self._coarse_seed()
        bar = None
        if progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=len(combos), desc=f"exact {self.name}", unit="time-combo")
        for (t1, t2, t3), tdig in combos:
            n2 = A2.shape[0]
            if n2 == 0 or A3.shape[0] == 0:
                break
            o_tau = np.empty(n2)
            o_i3 = np.empty(n2, dtype=np.int64)
            o_i4 = np.empty(n2, dtype=np.int64)
            o_m1 = np.empty(n2)
            o_s = np.empty(n2, dtype=np.int64)
            # interval 1 does not depend on any searched control
            code, tau1, a1 = _solve_interval(0, -1.0, -1.0, -1.0, t1, t2, t3, t4, par)
            if code == 0 and -self.physics.mu <= a1 <= 0.0 and A4.shape[0] > 0:
                cands.append((tau1, (int(D2[0]), int(D3[0]), int(D4[0]), *tdig), par[2] + a1 * t1, 1))
                solves += 1
                if bar is not None:
                    bar.update(1)
                continue
            if strategy == "bisect":
                _exact_bisect(A2, A3, A4, t1, t2, t3, t4, par, o_tau, o_i3, o_i4, o_m1, o_s)
            elif strategy == "all":
                _exact_all(A2, A3, A4, t1, t2, t3, t4, par, o_tau, o_i3, o_i4, o_m1, o_s)
            else:
                _exact_certify(A2, A3, A4, t1, t2, t3, t4, par, float(seed_tau) * (1 + 1e-12), o_tau, o_i3, o_i4, o_m1, o_s)
            solves += int(o_s.sum())
            fin = np.flatnonzero(np.isfinite(o_tau))
            keep = fin[np.argsort(o_tau[fin], kind="stable")[:finalists]]
            for i2 in keep:
                i3 = int(o_i3[i2])
                i4 = int(o_i4[i2])
                d4 = int(D4[i4]) if i4 >= 0 else (int(D4[0]) if A4.shape[0] else 0)
                cands.append((float(o_tau[i2]), (int(D2[i2]), int(D3[i3]), d4, *tdig), float(o_m1[i2]), 0))
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
        wall = time.perf_counter() - t0
        cands.sort(key=lambda c: c[0])
        cands = cands[:finalists]
        N = self.space.size
        if not cands:
            x = tuple(self.space.values_of_digits(np.zeros(self.space.ndim, dtype=np.int64)))
            return SearchResult(problem=self.name, method="exhaustive", x=x, index=0, fun=math.inf, objective=-math.inf,
                                objective_name=self.objective_name, nfev=solves, wall_time_s=wall, success=False,
                                message="no feasible state found",
                                history=({"stage": "exact", "strategy": strategy},), info={"N": N, "strategy": f"exact-{strategy}"})
        top = []
        for tau, dig, _m1, _ in cands:
            digits = np.array(dig[: self.space.ndim], dtype=np.int64)
            vals = self.space.values_of_digits(digits)
            fun = self.accurate_cost(vals)
            top.append({"index": int(self.space.index(digits)), "x": vals.tolist(), "fun": fun, "batch_fun": float(-self.physics.mass_at_touchdown(tau))})
        top.sort(key=lambda r: r["fun"])
        best = top[0]
        return SearchResult(
            problem=self.name, method="exhaustive", x=tuple(best["x"]), index=best["index"], fun=best["fun"],
            objective=float(self.objective(best["fun"])), objective_name=self.objective_name, nfev=solves,
            wall_time_s=wall, success=bool(np.isfinite(best["fun"])), message="",
            history=({"stage": "exact", "strategy": strategy, "time_combos": len(combos), "root_solves": solves},
                     {"stage": "finalists", "top": top}),
            info={"N": N, "strategy": f"exact-{strategy}", "root_solves": solves, "states_per_s": N / wall if wall > 0 else math.inf,
                  "seed_tau": seed_tau if strategy == "certify" else None},
        )

    def exhaustive_solver(self, **kwargs: Any) -> SearchResult:
        """Hook for :func:`qtraj.classical.exhaustive`: the exact search (Method I)."""
        return self.exact_search(progress=kwargs.get("progress"))

    def _coarse_seed(self) -> float:
        """Incumbent tau for ``certify``: the best state of a strided sub-grid (upper bound)."""
        sub = []
        for k in range(self.space.ndim):
            vals = self.space.values[k]
            stride = max(1, vals.size // 40)
            sub.append(vals[::stride])
        coarse = SearchSpace(sub, self.space.names)
        V = coarse.to_values(np.arange(coarse.size)) if coarse.size <= 5_000_000 else coarse.to_values(coarse.sample(5_000_000, 0))
        tau = self.solve(V)["tau"]
        fin = tau[np.isfinite(tau)]
        return float(fin.min()) if fin.size else float(min(self.switch_times[3], self.physics.tau_fuel))


# ===========================================================================
# presets
_PAPER_MOON = PaperRecord(
    example="moon landing",
    size="1491^3 (a2, a3, a4 on the grid; a1 and tau solved)",
    objective=819.76,
    error_percent=None,
    x=(-6.30, -6.30, -6.35),
    extra={"a1": -0.0018, "tau": 290.98, "method": "I",
           "switch_times": list(PAPER_SWITCH_TIMES),
           "note": "control set printed as {-15, -14.99, ..., 0.1}; read as ending at -0.1"},
    notes="Section 'Moon landing problem'; no table, values from the text",
)


def _levels3(levels: Any) -> list[int] | None:
    if levels is None:
        return None
    if isinstance(levels, (int, np.integer)) and not isinstance(levels, bool):
        return [int(levels)] * 3
    try:
        out = [int(v) for v in levels]
    except TypeError:
        raise ValueError(f"levels: expected an integer or 3 integers, got {levels!r}") from None
    if len(out) != 3:
        raise ValueError(f"levels: expected one integer or 3 integers, got {len(out)}")
    return out


def _control_values(levels: Any, step: Any, default_step: float) -> list[np.ndarray]:
    if levels is not None and step is not None:
        raise ValueError("give levels or step, not both")
    L = _levels3(levels)
    if L is not None:
        return [paper_control_grid(levels=n) for n in L]
    return [paper_control_grid(step=default_step if step is None else step)] * 3


def _build_paper_moon(levels=None, step=None, switch_times=None) -> Problem:
    vals = _control_values(levels, step, 0.01)
    st = PAPER_SWITCH_TIMES if switch_times is None else switch_times
    pristine = levels is None and step is None and switch_times is None
    prob = MoonLanding("paper-moon", SearchSpace(vals, names=list(_CTRL_NAMES)), MoonPhysics(), st, _PAPER_MOON if pristine else None)
    prob.defaults.update({"random": {"samples": 5000}, "hybrid": {"samples": 5000, "radius": 0.25, "step": 0.01}})
    return prob


#: default switching-time grids of ``paper-moon-switch`` (each includes the paper's value)
SWITCH_T1 = (25.0, 50.0, 75.0, 100.0, 125.0)
SWITCH_T2 = (75.0, 100.0, 125.0, 150.0, 175.0, 200.0)
SWITCH_T3 = (150.0, 175.0, 200.0, 225.0, 250.0)


def _time_grid(name: str, vals: Any, default: Sequence[float]) -> np.ndarray:
    if vals is None:
        return np.array(default, dtype=float)
    a = np.atleast_1d(np.asarray(vals, dtype=float))
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(f"{name}: expected positive finite switching times, got {vals!r}")
    return a


def _build_paper_moon_switch(levels=None, step=None, t1=None, t2=None, t3=None) -> Problem:
    vals = _control_values(levels, step, 0.1)
    T = [_time_grid("t1", t1, SWITCH_T1), _time_grid("t2", t2, SWITCH_T2), _time_grid("t3", t3, SWITCH_T3)]
    space = SearchSpace([*vals, *T], names=[*_CTRL_NAMES, *_TIME_NAMES])
    prob = MoonLanding("paper-moon-switch", space, MoonPhysics(), PAPER_SWITCH_TIMES, None)
    prob.defaults.update({"random": {"samples": 5000}})
    return prob


register(Preset(
    "paper-moon",
    "Moon landing: a2, a3, a4 in {-15, -14.99, ..., -0.1} (1491^3 states), t = 25, 75, 200, 400; a1 and tau solved; maximize m(tau)",
    _build_paper_moon, ("levels", "step", "switch_times"), _PAPER_MOON, family="moon",
))
register(Preset(
    "paper-moon-switch",
    "Moon landing, remark 2: switching times searched too; a2..a4 step 0.1 (150 values), "
    "t1 in {25..125}, t2 in {75..200}, t3 in {150..250} (step 25)",
    _build_paper_moon_switch, ("levels", "step", "t1", "t2", "t3"), None, family="moon",
))
