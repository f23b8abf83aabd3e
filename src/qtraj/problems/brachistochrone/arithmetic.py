r"""The polynomial brachistochrone's cost as a reversible fixed-point circuit (capability ``"arithmetic"``).

The batch cost of :class:`~.model.PolynomialBrachistochrone` is

.. math:: T = \sum_q W_q \sqrt{(1 + D_q^2) / Q_q},

``D_q = y'(x_q)`` and ``Q_q`` the depth quotient at the quadrature points, both linear in the
node values and so in the digits of the index register; the state is feasible where
``Q > 0`` at every column, the start ``x0`` included. The circuit computes it from the index
register, point after point, reusing one workspace:

1. ``D_q`` (signed, ``f`` fraction bits) and ``Q'_q = Q_q / W_q^2`` (signed, scaled by
   ``2^g_q / W_q^2`` with ``g_q`` chosen so that every point's ``Q'`` has about ``f`` fraction
   bits of ``Q``) as linear forms: one controlled constant addition per index bit (the
   constant ``round(2^j beta_k s)`` for bit ``j`` of digit ``k``) and one for the offset. The
   weight is folded into the divisor, so no product by ``W_q`` is needed.
2. ``bad += [Q' < M]`` (a counter; ``M`` exceeds the rounding error of the linear form, so a
   state that passes has ``Q > 0`` in floating point too).
3. ``|D|``, its square, ``U = D^2 + 2^(2f)`` (that is ``(1 + D^2) 2^(2f)``), the dividend
   ``N = U * 2^a`` (or ``U >> -a``: the shift makes the quotient carry ``2f`` fraction bits).
4. ``bad += [N >= Q' 2^wR]`` (the quotient does not fit: the term is at least the cap).
5. ``R = floor(N / Q')`` (non-restoring division), ``S = isqrt(R)`` (``f`` fraction bits).
6. ``cost += S``, then steps 1-5 are undone (their mirror image), leaving the workspace clean
   for the next point. The column ``x0`` only runs steps 1-2.

At the end ``valid = [bad == 0]``. :meth:`BrachistochroneReversibleCost.emulate` is this
computation in Python integers, step for step; the tests hold the circuit to it on every
basis state.

Fixed point: every quantity is truncated (``floor``) where the circuit truncates; constants
are rounded to nearest. Saturation: a term whose quotient would not fit ``wR`` bits, i.e.
costing at least ``cap`` (``cap_factor`` times the cost scale), makes the state invalid
(never marked), which cannot move a threshold below it; so does ``Q'`` below the margin.
The cost scale is the time of the straight line from start to end (closed form, no state of
the grid evaluated). The number of fraction bits ``f`` is chosen a priori: the smallest with
``2 Q 2^-f <= tolerance * scale`` (the floors of the quotient and the root, at most one
unit each per point; the constants' rounding adds a relative ``~(1 + n) 2^-f`` which the same
``f`` keeps small), or given as ``fraction_bits``. It is not chosen by ranking states of the
grid: :meth:`BrachistochroneReversibleCost.ranking` says, for given states, where the fixed
point orders them differently from the float cost.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from ..._validation import check_float, check_int

__all__ = ["BrachistochroneReversibleCost", "DEFAULT_TOLERANCE", "DEFAULT_CAP_FACTOR"]

#: the a-priori bound on the truncations, relative to the cost scale, that picks ``f``
DEFAULT_TOLERANCE = 2.0**-7
#: terms (hence states) costing over this many cost scales saturate: ``valid = 0``
DEFAULT_CAP_FACTOR = 4.0


def _bitlen(x: int) -> int:
    return max(int(x).bit_length(), 1)


@dataclass(frozen=True)
class _Form:
    """``alpha + sum_b bit_b * beta[b]`` (integers) over the index bits ``b``."""

    alpha: int
    beta: tuple[int, ...]

    def value(self, bits: Sequence[int]) -> int:
        return self.alpha + sum(c for c, b in zip(self.beta, bits, strict=True) if b)

    def box(self, per_var: Sequence[Sequence[int]], levels: Sequence[int]) -> tuple[int, int]:
        """Smallest and largest value over the digit box (exact: per variable, every digit)."""
        lo = hi = self.alpha
        for bits_k, L in zip(per_var, levels, strict=True):
            vals = [sum(self.beta[b] for j, b in enumerate(bits_k) if (d >> j) & 1) for d in range(L)]
            lo += min(vals)
            hi += max(vals)
        return lo, hi


def _form(alpha: float, beta: np.ndarray, bit_var: Sequence[int], bit_pos: Sequence[int], scale: float) -> _Form:
    return _Form(int(round(alpha * scale)), tuple(int(round(float(beta[k]) * (1 << j) * scale))
                                                  for k, j in zip(bit_var, bit_pos, strict=True)))


@dataclass(frozen=True)
class _Point:
    D: _Form | None  # None for the column x0 (feasibility only)
    Q: _Form
    margin: int
    shift: int  # a: N = U << a (a >= 0) or U >> -a


class BrachistochroneReversibleCost:
    """The reversible cost circuit of a :class:`~.model.PolynomialBrachistochrone` (a
    :class:`qtraj.reversible.ReversibleCost`); see the module docstring for what it computes.

    ``fraction_bits``: ``f`` (default: the a-priori rule with ``tolerance``); ``cap_factor``:
    where terms saturate, in cost scales. Registers, in qubit order: ``index``, ``cost``,
    ``valid``, then the workspace (``bad`` counter, ``help``, ``scratch``, ``D``, ``sign``,
    ``flag1``, ``flag2``, ``Q``, ``N`` (square, dividend and remainder), ``R`` (quotient and
    radicand), ``S`` (root)). Every point is uncomputed before the next, so ``compute()`` leaves
    the whole workspace at 0 except ``bad``, which holds the number of failed checks
    (``trace(d)["bad"]``).
    """

    def __init__(self, problem: Any, fraction_bits: int | None = None, *, tolerance: float | None = None,
                 cap_factor: float | None = None):
        self.problem = problem
        space = problem.space
        self.levels = tuple(int(L) for L in space.levels)
        self.index_bits = tuple(max(0, math.ceil(math.log2(L))) if L > 1 else 0 for L in self.levels)
        lo, step = [], []
        for v in space.values:
            d = np.diff(v)
            if v.size > 1 and not np.allclose(d, d[0], rtol=1e-9, atol=1e-12):
                raise ValueError(f"problem: {problem.name}'s grid is not uniform (the arithmetic oracle needs each "
                                 "value affine in its digit)")
            lo.append(float(v[0]))
            step.append(float(d[0]) if v.size > 1 else 0.0)
        lo_a, step_a = np.array(lo), np.array(step)
        self.tolerance = DEFAULT_TOLERANCE if tolerance is None else check_float("tolerance", tolerance, minimum=1e-12)
        self.cap_factor = DEFAULT_CAP_FACTOR if cap_factor is None else check_float("cap_factor", cap_factor, minimum=1.0)
        ph = problem.physics
        dx, dh = ph.end[0] - ph.start[0], ph.start[1] - ph.end[1]
        self.cost_scale = math.hypot(dx, dh) * math.sqrt(2.0 / (ph.g * dh))  # the straight line's time
        Qn = int(problem.quad_points)
        if fraction_bits is None:
            f = 1
            while 2 * Qn * 2.0**-f > self.tolerance * self.cost_scale:
                f += 1
            self.fraction_rule = (f"a priori: smallest f with 2 Q 2^-f <= tolerance * scale "
                                  f"(Q = {Qn}, tolerance = {self.tolerance:g}, scale = {self.cost_scale:.6g})")
        else:
            f = check_int("fraction_bits", fraction_bits, 1, 40)
            self.fraction_rule = "given (fraction_bits=)"
        self.fraction_bits = f
        self.cap = self.cap_factor * self.cost_scale

        # the linear forms in the index bits
        bit_var = [k for k, nb in enumerate(self.index_bits) for _ in range(nb)]
        bit_pos = [j for nb in self.index_bits for j in range(nb)]
        self._per_var = []
        off = 0
        for nb in self.index_bits:
            self._per_var.append(list(range(off, off + nb)))
            off += nb
        self.n_index = off
        aD = problem._cD + lo_a @ problem._BD
        bD = step_a[:, None] * problem._BD
        aQ = problem._cQ + lo_a @ problem._BQ
        bQ = step_a[:, None] * problem._BQ  # Q + 1 columns, x0 last
        W = np.asarray(problem._wq, dtype=float)
        self.wR = _bitlen(int(self.cap * self.cap * 4.0**f))
        margin = int(0.5 * (1 + self.n_index)) + 1
        pts = []
        for q in range(Qn + 1):
            if q < Qn:
                e = round(math.log2(W[q] ** 2))
                g = f + e
                sQ = 2.0**g / W[q] ** 2  # ~ 2^f
                pts.append(_Point(_form(aD[q], bD[:, q], bit_var, bit_pos, 2.0**f),
                                  _form(aQ[q], bQ[:, q], bit_var, bit_pos, sQ), margin, 2 * f + g - 2 * f))
            else:
                pts.append(_Point(None, _form(aQ[q], bQ[:, q], bit_var, bit_pos, 2.0**f), margin, 0))
        self._points = tuple(pts)
        # register widths (the largest over the points)
        dmax = max(max(abs(v) for v in p.D.box(self._per_var, self.levels)) for p in pts if p.D is not None)
        qmax = max(max(abs(v) for v in p.Q.box(self._per_var, self.levels)) for p in pts)
        self.wm = _bitlen(dmax)  # |D| < 2^wm
        self.wD = self.wm + 2  # signed, with a spare bit (|D| never reaches -2^(wD-1))
        self.wP = max(2 * self.wm, _bitlen(dmax * dmax + 4**f))
        self.wQ = _bitlen(qmax) + 1  # signed
        self.wd = self.wQ - 1  # the divisor: Q' > 0 where it is used
        self.m = (self.wR + 1) // 2
        self.S_max = (1 << self.m) - 1
        self.wacc = _bitlen(Qn * self.S_max)
        self.word_bits = self.wacc + 1
        self.wc = _bitlen(2 * Qn + 1)
        a_max = max(p.shift for p in pts)
        a_min = min(p.shift for p in pts)
        na = self.wR + self.wd + 1
        self.wN = max(max(a_max, 0) + self.wP, max(-a_min, 0) + na, na, self.wP)
        # the comparison N >> wR < Q' on equal widths (zero padding from the scratch)
        self._cmp_w = {}
        for p in pts:
            if p.D is not None:
                a_start = max(-p.shift, 0)
                self._cmp_w[p.shift] = max(self.wN - a_start - self.wR, self.wQ)
        cmp_pad = max(2 * w - (self.wN - max(-a, 0) - self.wR) - self.wQ for a, w in self._cmp_w.items())
        self.wS = max(self.wD, self.wQ, self.wP, self.wc, self.wm, self.m + 2, self.wacc - self.m, cmp_pad, 2)
        self.Q_points = Qn
        self._orders: dict[int, list[int]] = {}

    # ------------------------------------------------------------------ the specification
    def _bits(self, digits: Sequence[int]) -> list[int]:
        if len(digits) != len(self.levels):
            raise ValueError(f"digits: expected {len(self.levels)} digits, got {len(digits)}")
        bits: list[int] = []
        for d, nb, L in zip(digits, self.index_bits, self.levels, strict=True):
            d = int(d)
            if not 0 <= d < max(L, 1 << nb):  # codes beyond levels are allowed: the circuit runs on them too
                raise ValueError(f"digits: expected each digit in [0, max(levels, 2^bits)) = [0, {max(L, 1 << nb)}), "
                                 f"got {list(digits)}")
            bits.extend((d >> j) & 1 for j in range(nb))
        return bits

    def trace(self, digits: Sequence[int]) -> dict[str, Any]:
        """Every intermediate the circuit computes for ``digits`` (integers; for reports and tests)."""
        bits = self._bits(digits)
        f = self.fraction_bits
        bad, acc = 0, 0
        terms: list[dict[str, Any]] = []
        for p in self._points:
            Qi = p.Q.value(bits)
            b1 = int(Qi < p.margin)
            if p.D is None:
                bad += b1
                terms.append({"Q": Qi, "bad": b1})
                continue
            Di = p.D.value(bits)
            U = Di * Di + 4**f
            N = U << p.shift if p.shift >= 0 else U >> -p.shift
            Qu = Qi % (1 << self.wQ)  # the register, read unsigned
            b2 = int(not (N >> self.wR) < Qu)
            bad += b1 + b2
            R = N // Qi if not (b1 or b2) else None
            S = math.isqrt(R) if R is not None else None
            if S is not None and not (b1 or b2):
                acc += S
            terms.append({"D": Di, "Q": Qi, "N": N, "R": R, "S": S, "bad": b1 + b2})
        return {"bad": bad, "cost": acc if bad == 0 else None, "terms": terms}

    def emulate(self, digits: Sequence[int]) -> int | None:
        """The integer the circuit writes into ``cost`` for ``digits`` (``None`` where ``valid = 0``)."""
        out = self.trace(digits)["cost"]
        return None if out is None else int(out)

    def threshold_int(self, y: float) -> int:
        """``t`` with ``c < t`` exactly where ``c 2^-f < y``: ``ceil(y 2^f)``, clamped to ``[0, 2^word_bits - 1]``
        (valid costs stay below ``2^(word_bits - 1)``)."""
        top = (1 << self.word_bits) - 1
        if math.isnan(y):
            raise ValueError("y: expected a number, got nan")
        if y == math.inf:
            return top
        if y == -math.inf:
            return 0
        return min(max(math.ceil(y * 2.0**self.fraction_bits), 0), top)

    def cost_of_int(self, q: int) -> float:
        return int(q) * 2.0**-self.fraction_bits

    def error_bound(self, digits: Sequence[int]) -> float:
        """A bound on ``|emulated - float|`` cost of one valid state: per point one unit of
        ``2^-f`` for each floor (quotient, root), plus the rounding of the linear-form
        constants and of the dividend's shift propagated through ``sqrt``."""
        tr = self.trace(digits)
        if tr["cost"] is None:
            return math.inf
        f = self.fraction_bits
        eps = 0.5 * (1 + self.n_index)  # units of the linear forms
        tot = 0.0
        for p, t in zip(self._points, tr["terms"], strict=True):
            if p.D is None:
                continue
            S = t["S"] * 2.0**-f
            U = t["D"] ** 2 + 4**f
            dU = (2 * abs(t["D"]) * eps + eps * eps) / U
            dQ = eps / max(t["Q"] - eps, 1e-300)
            dN = (2.0**-p.shift / U) if p.shift < 0 else 0.0
            tot += 2 * 2.0**-f + (S + 2 * 2.0**-f) * (0.5 * (dU + dQ + dN) + 0.5 * (dU + dQ + dN) ** 2)
        return tot

    def ranking(self, states: Sequence[Sequence[int]]) -> dict[str, Any]:
        """For ``states`` (digit vectors): the float cost, the emulated cost and bound of each,
        and every pair that the fixed point orders differently from the float cost (a tie
        on one side and not the other counts; invalid states sort last)."""
        digs = [[int(x) for x in s] for s in states]
        vals = self.problem.space.values_of_digits(np.asarray(digs, dtype=np.int64))
        flt = [float(c) for c in self.problem.cost_values(vals)]
        emu = [self.emulate(s) for s in digs]
        key_e = [math.inf if e is None else e * 2.0**-self.fraction_bits for e in emu]
        flips = []
        for i in range(len(digs)):
            for j in range(i + 1, len(digs)):
                a = (flt[i] > flt[j]) - (flt[i] < flt[j])
                b = (key_e[i] > key_e[j]) - (key_e[i] < key_e[j])
                if a != b:
                    flips.append({"states": [digs[i], digs[j]], "float": [flt[i], flt[j]], "fixed": [key_e[i], key_e[j]]})
        return {"states": digs, "float": flt, "fixed": key_e, "bound": [self.error_bound(s) for s in digs],
                "misordered": flips}

    # ------------------------------------------------------------------ the circuit
    @cached_property
    def _layout(self) -> dict[str, tuple[int, int]]:
        order = [("index", self.n_index), ("cost", self.word_bits), ("valid", 1), ("bad", self.wc), ("help", 1),
                 ("scratch", self.wS), ("D", self.wD), ("sign", 1), ("flag1", 1), ("flag2", 1), ("Q", self.wQ),
                 ("N", self.wN), ("R", 2 * self.m + 1), ("S", self.m)]
        out, off = {}, 0
        for name, w in order:
            out[name] = (off, w)
            off += w
        return out

    @property
    def num_qubits(self) -> int:
        off, w = self._layout["S"]
        return off + w

    def registers(self) -> dict[str, list[int]]:
        """Qubit indices of every register of :meth:`compute`, by name."""
        return {k: list(range(o, o + w)) for k, (o, w) in self._layout.items()}

    def _linear_form(self, qc: Any, form: _Form, target: list[int], reg: dict[str, list[int]]) -> None:
        from ...reversible import AddConstant

        w = len(target)
        sc, hp = reg["scratch"][:w], reg["help"][0]
        if form.alpha % (1 << w):
            qc.append(AddConstant(w, form.alpha, 0), [*target, *sc, hp])
        for b, c in enumerate(form.beta):
            if c % (1 << w):
                qc.append(AddConstant(w, c, 1), [reg["index"][b], *target, *sc, hp])

    def _point_block(self, p: _Point, reg: dict[str, list[int]]) -> Any:
        """Steps 1-5 of one point (1-2 for the column x0), on the whole circuit's qubits."""
        from qiskit import QuantumCircuit

        from ...reversible import Absolute, Compare, CompareConstant, Divide, Square, SquareRoot

        qc = QuantumCircuit(self.num_qubits)
        sc, hp = reg["scratch"], reg["help"][0]
        Qr = reg["Q"]
        self._linear_form(qc, p.Q, Qr, reg)
        qc.append(CompareConstant(self.wQ, p.margin, signed=True), [*Qr, reg["flag1"][0], *sc[: self.wQ], hp])
        if p.D is None:
            return qc
        Dr = reg["D"]
        self._linear_form(qc, p.D, Dr, reg)
        qc.append(Absolute(self.wD), [*Dr, reg["sign"][0], *sc[: self.wD], hp])
        wm = self.wm
        Nr = reg["N"]
        p_off = max(p.shift, 0)
        a_start = max(-p.shift, 0)
        P = Nr[p_off : p_off + self.wP]
        qc.append(Square(wm), [*Dr[:wm], *P[: 2 * wm], *sc[:wm], hp])
        from ...reversible import AddConstant

        qc.append(AddConstant(self.wP, 4**self.fraction_bits, 0), [*P, *sc[: self.wP], hp])
        # flag2 = [N >> wR >= Q'] (with Q' read unsigned; Q' <= 0 is flag1's)
        hi = Nr[a_start + self.wR :]
        wc = self._cmp_w[p.shift]
        pads = sc[: 2 * wc - len(hi) - self.wQ]
        a_op = [*hi, *pads[: wc - len(hi)]]
        b_op = [*Qr, *pads[wc - len(hi) :]]
        qc.append(Compare(wc), [*a_op, *b_op, reg["flag2"][0], hp])
        qc.x(reg["flag2"][0])
        A = Nr[a_start : a_start + self.wR + self.wd + 1]
        Rr = reg["R"]
        qc.append(Divide(self.wR, self.wd), [*A, *Qr[: self.wd], *Rr[: self.wR], *sc[:2], hp])
        qc.append(SquareRoot(self.m), [*Rr, *reg["S"], *sc[: self.m + 2], hp])
        return qc

    def compute(self) -> Any:
        """``U``: ``|d>|0>|0>|0> -> |d>|cost(d)>|valid(d)>|garbage>`` (a ``QuantumCircuit`` of X, CX, CCX, MCX)."""
        return self._circuit.copy()

    @cached_property
    def _circuit(self) -> Any:
        from qiskit import QuantumCircuit, QuantumRegister

        from ...reversible import AddConstant
        from ...reversible.gates import mcx_ladder, ripple_add

        regs = [QuantumRegister(w, name) for name, (_, w) in self._layout.items()]
        qc = QuantumCircuit(*regs, name=f"cost[{self.problem.name}]")
        reg = self.registers()
        hp, sc = reg["help"][0], reg["scratch"]
        for p in self._points:
            block = self._point_block(p, reg)
            qc.compose(block, inplace=True)
            bad = reg["bad"]
            for flag in (["flag1", "flag2"] if p.D is not None else ["flag1"]):
                qc.append(AddConstant(self.wc, 1, 1), [reg[flag][0], *bad, *sc[: self.wc], hp])
            if p.D is not None:
                acc = reg["cost"][: self.wacc]
                ripple_add(qc, [*reg["S"], *sc[: self.wacc - self.m]], acc, hp)
            qc.compose(block.inverse(), inplace=True)
        mcx_ladder(qc, reg["bad"], reg["valid"][0], sc, open_controls=True)
        return qc

    def mps_order(self, sweeps: int = 2) -> list[int]:
        """A qubit order for Aer's matrix-product-state method (``order[i]``: the qubit of
        :meth:`compute` to place at chain position ``i``): :func:`qtraj.reversible.chain_order`
        on this circuit. The circuit keeps the contract's register order; a simulator run
        relabels its qubits by this order (measured 1.4x faster per gate than the register order on
        ``paper-A --levels 4 --nodes 2 --quad-points 4`` at 6 fraction bits; README, "Reversible
        arithmetic")."""
        from ...reversible import chain_order, compile_permutation

        if sweeps not in self._orders:
            self._orders[sweeps] = chain_order(compile_permutation(self._circuit), sweeps=sweeps)
        return list(self._orders[sweeps])

    def info(self) -> Mapping[str, Any]:
        return {
            "family": "polynomial brachistochrone (T = sum_q W_q sqrt((1 + D_q^2) / Q_q))",
            "fraction_bits": self.fraction_bits, "fraction_rule": self.fraction_rule,
            "word_bits": self.word_bits, "integer_bits": self.word_bits - self.fraction_bits,
            "cost_scale": self.cost_scale, "cost_scale_rule": "time of the straight line from start to end",
            "cap": self.cap, "cap_rule": f"a term of {self.cap_factor:g} cost scales or more saturates (valid = 0)",
            "quad_points": self.Q_points, "index_qubits": self.n_index, "qubits": self.num_qubits,
            "widths": {"D": self.wD, "|D|": self.wm, "D^2 + 1": self.wP, "Q'": self.wQ, "N": self.wN,
                       "quotient": self.wR, "root": self.m, "cost": self.word_bits, "bad counter": self.wc,
                       "scratch": self.wS},
            "registers": {k: list(v) for k, v in self._layout.items()},
            "truncation": "floor after every division and square root; constants rounded to nearest",
            "error_bound_per_state": "error_bound(digits): 2 units of 2^-f per point plus the constants' rounding",
        }
