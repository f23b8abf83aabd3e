r"""The isoperimetric cost as a reversible fixed-point circuit.

The batch cost of :class:`~qtraj.problems.isoperimetric.IsoperimetricLagrange` is
``-(l^2/2) I / L^2`` with ``I = v^T G v`` (``G`` the exact Gram matrix of the cardinal
polynomials) and the Gauss-Legendre length ``L = sum_q w_q sqrt(P_q^2 + P'_q^2)``,
``P_q = sum_k v_k phi_k(theta_q)``. The ratio is invariant under ``v -> a v``, so the
circuit works on the digits ``d`` themselves (the grid must be ``{0, h, 2h, ...}`` with one
step ``h``, as on every preset), and ``w_q`` is folded into the linear forms.

**Fixed point** (``f`` fraction bits for every register, ``u = 2^-f``), what
:meth:`IsoReversibleCost.emulate` computes and the circuit writes::

    a_q   = sum over index bits of bit * round(w_q phi_k(theta_q) 2^j 2^f)   (bit j of digit k)
    b_q   = the same with phi_k'                                           (two's complement)
    r_q   = isqrt(a_q^2 + b_q^2)                   w_q sqrt(P_q^2 + P_q'^2) in f fraction bits
    Lint  = sum_q r_q
    Iint  = sum over pairs of index bits of bit bit' * round(G-term 2^f)     (d^T G d)
    Aint  = floor(Iint 2^(2f) / Lint^2)            I / L^2 in f fraction bits
    cost  = 2^W - 1 - Aint                         (W = word_bits: the bitwise NOT of Aint)

**Encoding of the cost register.** The cost is negative (minus the area) and a ratio: the
circuit divides, and stores the bitwise complement of the quotient, so the register is an
unsigned number that *increases* with the cost: ``cost_of_int(c) = -(l^2/2) (2^W - 1 - c) u``
and ``c < threshold_int(y)`` exactly where that cost is below ``y``. ``W = f + 1``: the
quotient holds ``I/L^2 < 2`` (:data:`RATIO_CAP`); a feasible curve has ``I/L^2 <= 1/pi`` (the
semicircle), so a larger quotient is an absurd length estimate, and the circuit tests
``Iint 2^(2f) < L2 2^W`` (one comparator) and clears ``valid`` where it fails.

**Fraction bits** (``fraction_bits=`` overrides): the smallest ``f`` whose a-priori bound of
``|cost_of_int(emulate(d)) - cost(d)|`` over every valid ``d`` (the constants' rounding,
propagated through the root, the ratio and the floor; the smallest length is
``sqrt(lmin(M))`` for a nonzero integer vector, ``M = sum_q w_q^2 (phi_q phi_q^T +
phi_q' phi_q'^T)``, since ``L >= sqrt(d^T M d)``) is at most ``rtol`` (default ``1e-6``) times
the semicircle's area ``l^2 / (2 pi)``, which no curve exceeds.

**Feasibility** (conservative). The float cost certifies ``r >= 0`` on the Bernstein
coefficients ``beta = v B_q`` of ``q = p / (theta - pi/2)`` and subdivides where a coefficient
is negative. The circuit applies the sufficient test only: every Bernstein coefficient on
``pieces`` equal sub-intervals (1, 2, 4 or 8; default 1) is positive, computed as
``beta_int = sum bit * round(B 2^j 2^f) - M_j`` with the margin ``M_j`` at least the rounding
of its terms, and the sign bit of each tested. ``beta_int >= 0`` implies the exact
coefficient is positive, hence (subdivision keeps non-negative coefficients non-negative)
the float test accepts the state: the circuit **never marks a state the float cost calls
infeasible**, but it may leave feasible states unmarked (``q >= 0`` with a negative
coefficient, or a coefficient in ``[0, M_j u)``); ``info()`` says so, and the tests count
them. The all-zero state has every ``beta_int = -M_j < 0``: never valid.

**Circuit.** ``compute()``: per quadrature node ``a_q, b_q`` (controlled constant additions),
their absolute values, squares, the sum, the root, added into ``Lint``, and the node's
workspace uncomputed; ``Iint`` by (doubly) controlled constant additions; ``Lint^2``; the
overflow test into ``fits``; the division; the complement copied into ``cost``; the sign
flags of the Bernstein coefficients and ``fits`` into ``valid``. Workspace after ``compute()``
(the garbage ``g(d)``, :meth:`IsoReversibleCost.garbage`, uncomputed by ``U^dagger``):
``Lint``, ``Iint``, ``L2``, the division's last partial remainder, the quotient ``Aint``,
``fits``, the sign flags ``neg`` and the last coefficient in ``beta``; every other work qubit
is 0. (Nothing that ``U^dagger`` would recompute at once is uncomputed in ``U``.) The root and
the division are :class:`qtraj.reversible.SquareRoot` and :class:`qtraj.reversible.Divide`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .._revarith import RevBuilder, bits_for

__all__ = ["IsoReversibleCost"]

#: default relative error bound of the fixed-point cost (against the semicircle's area)
DEFAULT_RTOL = 1e-6
#: the largest ``I / L^2`` the quotient register holds (a power of two); a feasible curve has
#: ``I / L^2 <= 1 / pi`` (the semicircle) up to the quadrature's error, so a state over it is
#: an absurd length estimate: its ``valid`` is 0 (tested: no float-feasible state of the test
#: grids reaches it)
RATIO_CAP = 2


def _bits(x: int) -> int:
    return max(1, int(x).bit_length())


class IsoReversibleCost:
    """:class:`qtraj.reversible.ReversibleCost` of an :class:`IsoperimetricLagrange` (see the
    module docstring). Options: ``fraction_bits``, ``rtol`` (default ``1e-6``), ``pieces``
    (sub-intervals of the Bernstein sign test: 1, 2, 4 or 8; default 1)."""

    def __init__(self, problem: Any, *, fraction_bits: int | None = None, rtol: float | None = None,
                 pieces: int | None = None):
        from .model import (
            THETA_END,
            THETA_START,
            IsoperimetricLagrange,
            _bernstein_of,
            _uniform_step,
        )

        if not isinstance(problem, IsoperimetricLagrange):
            raise TypeError(f"problem: expected an IsoperimetricLagrange, got {type(problem).__name__}")
        if rtol is None:
            rtol = DEFAULT_RTOL
        if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not (0 < float(rtol) < 1):
            raise ValueError(f"rtol: expected a number in (0, 1), got {rtol!r}")
        if pieces is None:
            pieces = 1
        if isinstance(pieces, bool) or pieces not in (1, 2, 4, 8):
            raise ValueError(f"pieces: expected 1, 2, 4 or 8 sub-intervals, got {pieces!r}")
        if _uniform_step(problem.space) is None:
            raise ValueError(f"arithmetic oracle: {problem.name}'s node values must be 0, h, 2h, ... with one step h "
                             "(the circuit uses the area's scale invariance: digits stand for the values)")
        self.problem = problem
        self.rtol = float(rtol)
        self.pieces = int(pieces)
        self.levels = tuple(int(L) for L in problem.space.levels)
        self.index_bits = tuple(bits_for(L) for L in self.levels)
        n = problem.space.ndim
        self.Q = int(problem.quad_points)
        self.const = float(problem._const)
        th = problem._thq
        w = np.asarray(problem._w, dtype=float)
        self.WPhi = np.array([b(th) for b in problem.basis]) * w  # (n, Q): w_q phi_k(theta_q)
        self.WDPhi = np.array([b(th) for b in problem.dbasis]) * w
        self.G = np.asarray(problem._gram, dtype=float)
        edges = np.linspace(THETA_START, THETA_END, self.pieces + 1)
        self.Bern = np.concatenate([np.array([_bernstein_of(q, n - 1, edges[i], edges[i + 1]) for q in problem.qbasis])
                                    for i in range(self.pieces)], axis=1)  # (n, pieces * n)
        # index bits: (variable, bit) in index order
        self.bitvars = [(k, j) for k, m in enumerate(self.index_bits) for j in range(m)]
        M = sum(np.outer(self.WPhi[:, q], self.WPhi[:, q]) + np.outer(self.WDPhi[:, q], self.WDPhi[:, q])
                for q in range(self.Q))
        self.lmin_M = float(np.linalg.eigvalsh(M)[0])
        self.lmax_G = float(np.linalg.eigvalsh(self.G)[-1])
        self.lmin_G = float(np.linalg.eigvalsh(self.G)[0])
        if not (self.lmin_M > 0 and self.lmin_G > 0):
            raise ValueError("arithmetic oracle: degenerate quadrature (the length or area form is singular)")
        self.cost_scale = self.const / math.pi  # l^2 / (2 pi), the semicircle's area
        if fraction_bits is None:
            f = None
            for ff in range(4, 61):
                self._setup(ff)
                if self._error_bound() <= self.rtol * self.cost_scale:
                    f = ff
                    break
            if f is None:
                raise ValueError(f"rtol: {self.rtol} needs more than 60 fraction bits")
        else:
            if isinstance(fraction_bits, bool) or not isinstance(fraction_bits, (int, np.integer)) or not 1 <= fraction_bits <= 60:
                raise ValueError(f"fraction_bits: expected an integer in [1, 60], got {fraction_bits!r}")
            f = int(fraction_bits)
            self._setup(f)
        self.fraction_bits = f
        self.error_bound = self._error_bound()
        self._builder: RevBuilder | None = None
        self._circuit: Any = None

    # ------------------------------------------------------------------ set-up
    def _setup(self, f: int) -> None:
        self.f = f
        sc = 2.0**f
        bv = self.bitvars
        self.alpha = [[int(round(self.WPhi[k, q] * (1 << j) * sc)) for (k, j) in bv] for q in range(self.Q)]
        self.beta = [[int(round(self.WDPhi[k, q] * (1 << j) * sc)) for (k, j) in bv] for q in range(self.Q)]
        self.ea = [sum(abs(self.alpha[q][i] - self.WPhi[k, q] * (1 << j) * sc) for i, (k, j) in enumerate(bv)) / sc
                   for q in range(self.Q)]
        self.eb = [sum(abs(self.beta[q][i] - self.WDPhi[k, q] * (1 << j) * sc) for i, (k, j) in enumerate(bv)) / sc
                   for q in range(self.Q)]
        # I = sum_{a <= b} bit_a bit_b c_ab
        mono = []
        eI = 0.0
        for a, (ka, ja) in enumerate(bv):
            for b in range(a, len(bv)):
                kb, jb = bv[b]
                c = self.G[ka, kb] * (1 << (ja + jb)) * (1.0 if a == b else 2.0) * sc
                ci = int(round(c))
                eI += abs(ci - c)
                if ci:
                    mono.append((a, b, ci))
        self.mono = mono
        self.eI = eI / sc
        # the Bernstein tests: beta_int = sum bit * round(B 2^j 2^f) - margin
        self.bern = []
        for col in range(self.Bern.shape[1]):
            cs = [int(round(self.Bern[k, col] * (1 << j) * sc)) for (k, j) in bv]
            err = sum(abs(ci - self.Bern[k, col] * (1 << j) * sc) for ci, (k, j) in zip(cs, bv, strict=True))
            self.bern.append((cs, int(math.floor(err)) + 1))
        # ranges over the digit box
        Lm1 = np.array([L - 1 for L in self.levels], dtype=float)
        amax = [float(np.abs(self.WPhi[:, q]) @ Lm1) * sc + self.ea[q] * sc + 1 for q in range(self.Q)]
        bmax = [float(np.abs(self.WDPhi[:, q]) @ Lm1) * sc + self.eb[q] * sc + 1 for q in range(self.Q)]
        self.wa = _bits(int(max(amax))) + 1
        self.wb = _bits(int(max(bmax))) + 1
        rmax = [math.isqrt(int(a) ** 2 + int(b) ** 2) for a, b in zip(amax, bmax, strict=True)]
        self.wr = _bits(max(rmax))
        self.wL = _bits(sum(rmax))
        norm2 = float(Lm1 @ Lm1)
        self.wI = _bits(int(self.lmax_G * norm2 * sc + self.eI * sc) + 1) + 1
        if not self.lmin_G * sc > self.eI * sc + 1:
            self.wI = -1  # I could round to <= 0: too few fraction bits (the bound below is inf)
        eL = sum(2.0**-f + self.ea[q] + self.eb[q] for q in range(self.Q))
        self.eL = eL
        # the quotient I/L^2 is kept below RATIO_CAP (f + 1 bits); a larger one clears ``valid``
        self.R = RATIO_CAP
        self.wq = f + RATIO_CAP.bit_length() - 1
        self.word_bits = self.wq
        self.wbeta = max(_bits(sum(abs(c) for c in cs) + mg) for cs, mg in self.bern) + 1

    def _error_bound(self) -> float:
        """A-priori bound of ``|cost_of_int(emulate(d)) - cost(d)|`` over the valid ``d`` (area units):
        ``(l^2/2) (eI / (Lm - eL)^2 + R ((Lm / (Lm - eL))^2 - 1) + u)`` with ``eI``, ``eL`` the
        constants' rounding (``eL = sum_q (u + e_a + e_b)``), ``Lm = sqrt(lmin(M))`` the smallest
        length of a nonzero integer vector and ``R = lmax(G) / lmin(M)`` the largest ``I / L^2``."""
        if self.wI < 0:
            return math.inf
        Lm = math.sqrt(self.lmin_M)
        if not Lm > self.eL:
            return math.inf
        u = 2.0**-self.f
        eA = self.eI / (Lm - self.eL) ** 2 + self.R * ((Lm / (Lm - self.eL)) ** 2 - 1) + u
        return self.const * eA

    # ------------------------------------------------------------ the contract
    def _bits_of(self, digits: Sequence[int]) -> list[int]:
        dg = [int(x) for x in digits]
        if len(dg) != len(self.levels) or any(not 0 <= d < L for d, L in zip(dg, self.levels, strict=True)):
            raise ValueError(f"digits: expected {len(self.levels)} digits with 0 <= d_k < levels[k], got {list(digits)}")
        return [(dg[k] >> j) & 1 for (k, j) in self.bitvars]

    def feasible(self, digits: Sequence[int]) -> bool:
        """The circuit's ``valid``: every ``beta_int >= 0`` (sufficient for ``r >= 0``)."""
        bits = self._bits_of(digits)
        return all(sum(c for c, x in zip(cs, bits, strict=True) if x) - mg >= 0 for cs, mg in self.bern)

    def garbage(self, digits: Sequence[int]) -> dict[str, int]:
        """Registers ``compute()`` leaves set: ``Lint``, ``Iint``, ``L2`` and the ``quotient`` (where
        it fits; the dividend register holds the division's last partial remainder)."""
        bits = self._bits_of(digits)
        Lint = 0
        for q in range(self.Q):
            a = sum(c for c, x in zip(self.alpha[q], bits, strict=True) if x)
            b = sum(c for c, x in zip(self.beta[q], bits, strict=True) if x)
            Lint += math.isqrt(a * a + b * b)
        Iint = sum(c for a, b, c in self.mono if bits[a] and bits[b])
        L2 = Lint * Lint
        N = Iint << (2 * self.f)
        if L2 == 0:
            return {"Lint": 0, "Iint": Iint, "L2": 0, "quotient": -1}
        return {"Lint": Lint, "Iint": Iint, "L2": L2, "quotient": N // L2}

    def fits(self, digits: Sequence[int]) -> bool:
        """The circuit's overflow test: ``Iint 2^(2f) < L2 2^W`` (the quotient fits ``W`` bits)."""
        g = self.garbage(digits)
        return g["L2"] > 0 and (g["Iint"] << (2 * self.f)) < (g["L2"] << self.word_bits)

    def emulate(self, digits: Sequence[int]) -> int | None:
        """The integer the circuit writes into the cost register (``None`` where ``valid = 0``:
        :meth:`feasible` fails or the quotient does not fit, :meth:`fits`)."""
        if not self.feasible(digits) or not self.fits(digits):
            return None
        g = self.garbage(digits)
        A = g["quotient"]
        if g["Iint"] < 0:
            raise RuntimeError(f"fixed point: the area form of {list(digits)} rounded below 0")
        return (1 << self.word_bits) - 1 - A

    def cost_of_int(self, q: int) -> float:
        """``-(l^2/2) (2^W - 1 - q) 2^-f``: the cost (minus the area) the register value ``q`` stands for."""
        return -self.const * float((1 << self.word_bits) - 1 - int(q)) * 2.0**-self.f

    def threshold_int(self, y: float) -> int:
        """The smallest integer ``t`` with ``cost_of_int(t) >= y`` (clamped to ``[0, 2^W]``)."""
        top = 1 << self.word_bits
        if not math.isfinite(y):
            return top if y > 0 else 0
        unit = self.const * 2.0**-self.f
        t = math.ceil(top - 1 + y / unit)
        t = min(max(t, 0), top)
        while t > 0 and self.cost_of_int(t - 1) >= y:
            t -= 1
        while t < top and self.cost_of_int(t) < y:
            t += 1
        return t

    # ---------------------------------------------------------------- circuit
    def _build(self) -> RevBuilder:
        if self._builder is not None:
            return self._builder
        f = self.f
        B = RevBuilder()
        idx: list[int] = []
        for k, m in enumerate(self.index_bits):
            idx += B.reg(f"d{k}", m)
        cost = B.reg("cost", self.word_bits)
        valid = B.reg("valid", 1)[0]
        # ---- the length: per quadrature node, reused workspace
        a = B.reg("a", self.wa)
        b = B.reg("b", self.wb)
        rlen = max(2 * self.wr + 1, 2 * (self.wa - 1))
        rad = B.reg("rad", rlen)
        sqb = B.reg("bsq", max(2 * (self.wb - 1), 1))
        root = B.reg("root", self.wr)
        Lint = B.reg("Lint", self.wL)
        for q in range(self.Q):
            s0 = B.mark()
            for i in range(len(idx)):
                B.add_const(a, self.alpha[q][i], (idx[i],))
                B.add_const(b, self.beta[q][i], (idx[i],))
            B.abs_(a, pad=rad)
            B.abs_(b, pad=rad)
            B.square(rad, a[:-1])
            B.square(sqb, b[:-1])
            B.add(rad, sqb, pad=root)
            B.isqrt(rad, root)
            s1 = B.mark()
            B.add(Lint, root)
            B.undo(s0, s1)
        # ---- the area form, L^2, the division, the complement
        Iint = B.reg("Iint", self.wI)
        for ia, ib, c in self.mono:
            B.add_const(Iint, c, (idx[ia],) if ia == ib else (idx[ia], idx[ib]))
        L2 = B.reg("L2", 2 * self.wL)
        B.square(L2, Lint)
        rem = B.reg("dividend", max(self.wI + 2 * f, self.wq + 2 * self.wL) + 1)
        for j in range(self.wI):
            B.cx(Iint[j], rem[2 * f + j])
        quo = B.reg("quotient", self.wq)
        # fits = [N < L2 2^W] = not [floor(N / 2^W) >= L2] (a comparator)
        fits = B.reg("fits", 1)[0]
        B.compare_ge(rem[self.wq :], L2, fits)
        B.x(fits)
        B.divide(rem, L2, quo)
        for j in range(self.wq):
            B.cx(quo[j], cost[j])
            B.x(cost[j])
        # ---- feasibility: sign flags of the Bernstein coefficients -> valid (flags uncomputed)
        flags = B.reg("neg", len(self.bern))
        breg = B.reg("beta", self.wbeta)
        last = len(self.bern) - 1
        for t, (cs, mg) in enumerate(self.bern):
            terms = [(i, c % (1 << self.wbeta)) for i, c in enumerate(cs) if c % (1 << self.wbeta)]
            s0 = B.mark()
            B.load_const(breg, (-mg) % (1 << self.wbeta))
            for i, c in terms[:-1]:
                B.add_const(breg, c, (idx[i],))
            s1 = B.mark()
            if terms:  # the last term only as far as the sign needs it
                i, c = terms[-1]
                tmp = B.scratch(self.wbeta)
                for j in range(self.wbeta):
                    if (c >> j) & 1:
                        B.cx(idx[i], tmp[j])
                B.sign_of_sum(breg, tmp, flags[t])
                for j in range(self.wbeta):
                    if (c >> j) & 1:
                        B.cx(idx[i], tmp[j])
            else:
                B.cx(breg[-1], flags[t])
            if t < last:  # the last coefficient stays loaded (garbage, for U^dagger)
                B.undo(s0, s1)
        for q in flags:
            B.x(q)
        B.mcx([*flags, fits], valid)
        for q in flags:
            B.x(q)
        # the flags and the last coefficient stay: U^dagger uncomputes them (no pair to cancel)
        self._builder = B
        return B

    def compute(self) -> Any:
        """``U`` as a ``QuantumCircuit`` (registers ``index``, ``cost``, ``valid``, ``work``)."""
        if self._circuit is None:
            B = self._build()
            self._circuit = B.circuit([("index", sum(self.index_bits)), ("cost", self.word_bits), ("valid", 1)],
                                      f"iso_cost[{self.problem.name}]")
        return self._circuit

    def counts(self) -> dict[str, int]:
        """Gates and qubits of ``compute()`` (without building the ``QuantumCircuit``)."""
        return self._build().counts()

    def info(self) -> Mapping[str, Any]:
        B = self._build()
        return {
            "family": "isoperimetric area",
            "fraction_bits": self.f,
            "word_bits": self.word_bits,
            "integer_bits": self.word_bits - self.f,
            "fraction_bits_from": f"rtol={self.rtol:g} of the semicircle's area {self.cost_scale:.6g} (a-priori bound)",
            "error_bound": self.error_bound,
            "unit": self.const * 2.0**-self.f,
            "cost_encoding": "cost = -(l^2/2) (2^W - 1 - q) 2^-f: q the bitwise NOT of the quotient I 2^(2f) / L^2",
            "feasibility": (f"sufficient: every Bernstein coefficient of q = p/(theta - pi/2) on {self.pieces} piece(s) "
                            "positive with a rounding margin; never marks an infeasible state, may leave feasible "
                            "states unmarked"),
            "pieces": self.pieces,
            "workspace_after_compute": "Lint, Iint, L2, dividend (the last partial remainder), quotient, fits, neg, beta; the rest zero",
            "quadrature_nodes": self.Q,
            "registers": {name: [start, size] for name, start, size in B.registers},
            "counts": B.counts(),
        }
