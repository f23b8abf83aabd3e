"""The polynomial brachistochrone's cost model of its reversible threshold oracle (capability ``"arithmetic"``).

:class:`BrachistochroneArithmetic` prices the batch quadrature
``T = sum_q W_q sqrt((1 + D_q^2) / Q_q)`` computed from the index register in fixed point,
with the Toffoli formulas of :mod:`qtraj.reversible.model`, and emulates that arithmetic
exactly in integers to choose the width. Reached through
:meth:`PolynomialBrachistochrone.arithmetic_model <qtraj.problems.brachistochrone.PolynomialBrachistochrone.arithmetic_model>`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ...reversible.model import (
    ArithmeticModel,
    box_max,
    digits_box,
    fixed,
    linear_consts,
    toff_add,
    toff_compare,
    toff_const_mult,
    toff_div,
    toff_linear,
    toff_mult,
    toff_sqrt,
)

__all__ = ["BrachistochroneArithmetic"]


class BrachistochroneArithmetic(ArithmeticModel):
    """The brachistochrone's batch quadrature, ``T = sum_q W_q sqrt((1 + D_q^2) / Q_q)``, reversibly.

    ``D_q = y'(x_q)`` and ``Q_q`` (the depth quotient ``(y0 - y)/(x - x0)``) are linear in the
    node values, hence in the digits of the index register: Lagrange (or coefficient) basis
    values at the quadrature points are classical constants.
    """

    family = "brachistochrone quadrature"
    construction = (
        "per quadrature point: D_q and Q_q as linear forms in the digits (controlled constant additions), "
        "D_q^2, 1 + D_q^2, the quotient by Q_q, its square root, times the weight W_q (a classical constant), "
        "added into the accumulator, then the point's registers uncomputed; the sign bits of Q_q (and Q at x0) "
        "ANDed into a feasibility flag; the accumulator compared with the threshold, the phase set by a CZ on "
        "(below, feasible), and everything uncomputed")

    def __init__(self, problem: Any):
        self.p = problem
        self.lo, self.step, self.L = digits_box(problem)
        self.Q = int(problem.quad_points)
        self.aD, self.bD = linear_consts(problem._cD, problem._BD, self.lo, self.step)
        self.aQ, self.bQ = linear_consts(problem._cQ, problem._BQ, self.lo, self.step)  # Q + 1 columns (x0 last)
        self.W = np.asarray(problem._wq, dtype=float)

    def float_cost(self, digits: Sequence[int]) -> float:
        d = np.asarray(digits, dtype=float)
        D = self.aD + d @ self.bD
        Qv = self.aQ + d @ self.bQ
        if Qv.min() <= 0:
            return math.inf
        return float(np.sum(self.W * np.sqrt((1 + D * D) / Qv[:-1])))

    def fixed_cost(self, digits: Sequence[int], f: int, cap: int) -> float:
        """The cost as the circuit computes it at ``f`` fraction bits (every product, quotient and
        root truncated; intermediates saturating at ``cap``), in units of ``2^-f``."""
        one = 1 << f
        tot = 0
        dg = [int(x) for x in digits]
        for q in range(self.Q + 1):
            Qi = fixed(self.aQ[q], f) + sum(di * fixed(self.bQ[k, q], f) for k, di in enumerate(dg))
            if Qi <= 0:
                return math.inf
            if q == self.Q:
                break
            Di = fixed(self.aD[q], f) + sum(di * fixed(self.bD[k, q], f) for k, di in enumerate(dg))
            U = one + ((Di * Di) >> f)
            R = min((U << f) // Qi, cap)
            S = math.isqrt(R << f)
            tot += (fixed(self.W[q], f) * S) >> f
        return float(tot)

    def separated(self, best_two: Sequence[Sequence[int]], f: int, best_cost: float) -> bool:
        cap = self.rcap(best_cost, f)
        a, b = (self.fixed_cost(s, f, cap) for s in best_two)
        return a < b

    def ranges(self, best_cost: float) -> float:
        """The largest magnitude a register holds (states costing over ``2 x best`` saturate)."""
        Dmax = box_max(self.aD, self.bD, self.L)
        Qmax = box_max(self.aQ, self.bQ, self.L)
        rcap = (2 * best_cost / float(self.W.min())) ** 2
        return max(1 + Dmax * Dmax, Qmax, rcap, 2 * best_cost)

    def rcap(self, best_cost: float, f: int) -> int:
        """The saturation of the quotient register at ``f`` fraction bits (a state costing over twice the best)."""
        return int((2 * best_cost / float(self.W.min())) ** 2 * 2**f) + 1

    def toffolis(self, w: int, f: int, n: int) -> tuple[int, dict[str, int], int]:
        Q = self.Q
        acc = w + max(1, math.ceil(math.log2(Q)))
        per = {"linear forms D_q, Q_q": 2 * toff_linear(n, w), "square D_q^2": toff_mult(w, w),
               "1 + D_q^2": toff_add(w), "division (1 + D^2)/Q": toff_div(w), "square root": toff_sqrt(w)}
        weights = sum(toff_const_mult(w, fixed(x, f)) for x in self.W)
        accumulate = Q * toff_add(acc)
        point_total = Q * sum(per.values()) + weights
        # per point: compute, add into the accumulator, uncompute; twice (the accumulator is uncomputed too)
        feas = toff_linear(n, w) + (Q + 1)  # Q(x0) and the running AND of the Q + 1 sign bits
        breakdown = {k: 4 * Q * v for k, v in per.items()}
        breakdown["weights W_q x sqrt"] = 4 * weights
        breakdown["accumulate"] = 2 * accumulate
        breakdown["feasibility (Q_q > 0 at every point and x0)"] = 2 * feas
        breakdown["compare with the threshold"] = 2 * toff_compare(acc)
        total = sum(breakdown.values())
        assert total == 4 * point_total + 2 * accumulate + 2 * feas + 2 * toff_compare(acc)
        workspace = 9 * w + acc + (Q + 2) + 1  # 7 point registers, 2w scratch, accumulator, flags, result
        return total, breakdown, workspace
