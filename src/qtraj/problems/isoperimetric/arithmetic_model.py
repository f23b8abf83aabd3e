"""The isoperimetric problem's cost model of its reversible threshold oracle (capability ``"arithmetic"``).

:class:`IsoperimetricArithmetic` prices the area ``A = (l^2/2) I / L^2`` computed from the
index register in fixed point, with the Toffoli formulas of :mod:`qtraj.reversible.model`,
and emulates that arithmetic exactly in integers to choose the width. Reached through
:meth:`IsoperimetricLagrange.arithmetic_model <qtraj.problems.isoperimetric.IsoperimetricLagrange.arithmetic_model>`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ...reversible.model import (
    ArithmeticModel,
    digits_box,
    fixed,
    toff_add,
    toff_compare,
    toff_const_mult,
    toff_linear,
    toff_mult,
    toff_sqrt,
)

__all__ = ["IsoperimetricArithmetic"]


class IsoperimetricArithmetic(ArithmeticModel):
    """The isoperimetric area's batch form ``A = (l^2/2) I / L^2``, ``I = d^T G d`` (exact Gram matrix),
    ``L = sum_q w_q sqrt(P_q^2 + P'_q^2)``; by scale invariance the digits stand for the node
    values (the grid must start at 0)."""

    family = "isoperimetric area"
    construction = (
        "I = sum_i d_i (G d)_i (linear forms and digit products); per quadrature point: P_q and P'_q as linear "
        "forms, their squares, the sum, its square root, times w_q, added into L, the point uncomputed; then L^2, "
        "y L^2 for the round's threshold y (a classical constant), the comparison I > y L^2, the phase by a CZ with "
        "the feasibility flag (every Bernstein coefficient of q = p / (theta - pi/2) non-negative: the sufficient "
        "test qtraj applies first, its subdivision not modelled; the all-zero state excluded), and everything "
        "uncomputed")

    def __init__(self, problem: Any):
        self.p = problem
        self.lo, self.step, self.L = digits_box(problem)
        if np.any(np.abs(self.lo) > 0):
            raise ValueError(f"arithmetic oracle: {problem.name}'s node values must start at 0 (the model uses "
                             "the area's scale invariance: digits stand for the values)")
        th = problem._thq
        self.Phi = np.array([b(th) for b in problem.basis])
        self.DPhi = np.array([b(th) for b in problem.dbasis])
        self.G = np.asarray(problem._gram, dtype=float)
        self.w = np.asarray(problem._w, dtype=float)
        self.Q = int(problem.quad_points)
        self.const = float(problem._const)

    def float_cost(self, digits: Sequence[int]) -> float:
        d = np.asarray(digits, dtype=float)
        Iv = float(d @ self.G @ d)
        P = d @ self.Phi
        dP = d @ self.DPhi
        Lv = float(np.sum(self.w * np.sqrt(P * P + dP * dP)))
        return -self.const * Iv / (Lv * Lv) if Lv > 0 else math.inf

    def fixed_ratio(self, digits: Sequence[int], f: int) -> tuple[int, int]:
        """``(I, L)`` as the circuit computes them at ``f`` fraction bits (units ``2^-f``)."""
        dg = [int(x) for x in digits]
        n = len(dg)
        Gi = [[fixed(self.G[i, j], f) for j in range(n)] for i in range(n)]
        Iv = sum(dg[i] * sum(Gi[i][j] * dg[j] for j in range(n)) for i in range(n))
        Lv = 0
        for q in range(self.Q):
            P = sum(dg[k] * fixed(self.Phi[k, q], f) for k in range(n))
            dP = sum(dg[k] * fixed(self.DPhi[k, q], f) for k in range(n))
            S = (P * P + dP * dP) >> f
            Lv += (fixed(self.w[q], f) * math.isqrt(S << f)) >> f
        return Iv, Lv

    def separated(self, best_two: Sequence[Sequence[int]], f: int, best_cost: float) -> bool:
        (I1, L1), (I2, L2) = (self.fixed_ratio(s, f) for s in best_two)
        return L1 > 0 and L2 > 0 and I1 * L2 * L2 > I2 * L1 * L1  # area 1 > area 2

    def ranges(self, best_cost: float) -> float:
        Lm = np.asarray(self.L, dtype=float) - 1
        Pmax = float(np.max(np.abs(self.Phi).T @ Lm))
        dPmax = float(np.max(np.abs(self.DPhi).T @ Lm))
        Imax = float(Lm @ np.abs(self.G) @ Lm)
        Lmax = float(np.sum(self.w)) * math.hypot(Pmax, dPmax)
        return max(Pmax * Pmax + dPmax * dPmax, Imax, Lmax * Lmax)

    def toffolis(self, w: int, f: int, n: int) -> tuple[int, dict[str, int], int]:
        Q, nv = self.Q, len(self.L)
        acc = w + max(1, math.ceil(math.log2(Q)))
        nbits = [max(1, math.ceil(math.log2(L))) for L in self.L]
        per = {"linear forms P_q, P'_q": 2 * toff_linear(n, w), "squares P^2, P'^2": 2 * toff_mult(w, w),
               "P^2 + P'^2": toff_add(w), "square root": toff_sqrt(w)}
        weights = sum(toff_const_mult(w, fixed(x, f)) for x in self.w)
        length = 4 * (Q * sum(per.values()) + weights) + 2 * Q * toff_add(acc)
        area = nv * (toff_linear(n, w) + toff_mult(w, max(nbits)) + toff_add(acc))  # I = sum_i d_i (G d)_i
        compare = toff_mult(acc, acc) + (w // 2) * toff_add(2 * acc) + toff_compare(2 * acc)  # L^2, y L^2, I > y L^2
        feas = nv * toff_linear(n, w) + nv + (n - 1)  # Bernstein coefficients' signs, AND; not all zero
        breakdown = {k: 4 * Q * v for k, v in per.items()}
        breakdown["weights w_q x sqrt"] = 4 * weights
        breakdown["accumulate L"] = 2 * Q * toff_add(acc)
        breakdown["I = d^T G d"] = 2 * area
        breakdown["L^2, y L^2, compare I > y L^2"] = 2 * compare
        breakdown["feasibility (Bernstein signs, not all zero)"] = 2 * feas
        total = sum(breakdown.values())
        assert total == length + 2 * area + 2 * compare + 2 * feas
        workspace = 8 * w + 4 * acc + nv + 3
        return total, breakdown, workspace
