r"""The piecewise-linear brachistochrone's cost as a reversible fixed-point circuit.

The cost of :class:`~qtraj.problems.brachistochrone.PiecewiseLinearBrachistochrone` is a sum
of exact straight-segment times (``Brachistochrone.segment_time``):

.. math:: t = \frac{2\,\ell}{\sqrt{2g}\,(\sqrt{h_a} + \sqrt{h_b})},\qquad
          \ell = \sqrt{\Delta x^2 + (h_b - h_a)^2},\quad h = y_0 - y .

**Grid units, constants folded.** Every length is measured in grid steps ``s`` (the common
step of the node heights): ``H = h / s``, ``X = dx / s``; then ``t = c_K T'`` with
``T' = sqrt(X^2 + (H_b - H_a)^2) / (sqrt(H_a) + sqrt(H_b))`` and the one constant
``c_K = sqrt(2 s / g)``, which the circuit never multiplies: it is the unit of the cost
register (:meth:`PwlReversibleCost.cost_of_int`). A free node's depth is ``H = c - d``
(``c = (y0 - lo) / s``, ``d`` its digit), an integer on the presets' grids.

**Fixed point** (``f`` fraction bits, ``u = 2^-f``), what :meth:`PwlReversibleCost.emulate`
computes and the circuit writes, per segment ``(a, b)``::

    H_int  = A - d 2^f                    A = round(c 2^f)   (= c 2^f exactly for integer c)
    S      = isqrt(H_int 2^f)             sqrt(H) in f fraction bits   (the ends: constants)
    den    = S_a + S_b
    Delta  = H_int(b) - H_int(a)          (a linear form in the two digits)
    l      = isqrt(Delta^2 + X2)          X2 = round(X^2 2^(2f))
    T      = floor(l 2^f / den)           T' in f fraction bits
    cost   = sum over segments of T       (cost register; cost = c_K u cost_int)

Every register is sized from the ranges of its value over the digit box (the depth of a
feasible digit, the largest ``Delta``, the smallest nonzero ``den``), so nothing saturates
or wraps for a valid state.

**Fraction bits** (``fraction_bits=`` overrides): the smallest ``f`` whose a-priori error
bound (rounding of ``A`` and ``X2`` and the truncations of the roots and the quotient, each
propagated through the segment formula with the smallest denominator of the grid; see
:meth:`PwlReversibleCost._error_bound`) is at most ``rtol`` (default ``1e-6``) times the
cycloid time, which no path beats: a relative bound on every feasible cost.
``info()["error_bound"]`` is the bound ``|c_K u emulate(d) - cost(d)|`` for every valid ``d``.

**Feasibility** (the float rule: a segment is infeasible when a depth is negative or both are
zero). Which digits of a node give a negative or a zero depth is a property of that node's
values alone (``L`` values, classical, not a cost), so the circuit decides feasibility from
the index bits: ``neg_k = [d_k in N_k]`` and ``zero_k = [d_k in Z_k]`` (``N_k``: digits with
``h < 0`` or ``H_int < 0``; ``Z_k``: ``h <= 0`` or ``H_int <= 0``; the start is a zero depth),
``valid = AND_k not neg_k AND_segments not (zero_a and zero_b)``. It is the float rule exactly
(plus, conservatively, digits whose rounded depth went non-positive, none on the presets).

**Circuit.** ``compute()``: the flags (MCX on aligned blocks of digits) into ``valid``,
uncomputed; then per segment the block above computed in a workspace reused by every
segment, ``T`` added into the cost register, and the block uncomputed, except after the last
segment: its workspace is the garbage ``g(d)`` that ``U^dagger`` uncomputes (uncomputing it in
``U`` only for ``U^dagger`` to recompute it at once would double that block for nothing).
``|d>|0>|0>|0> -> |d>|cost(d)>|valid(d)>|g(d)>``; every other work qubit (flags, scratch,
carries, padding) is back to |0> (the cost register of an invalid state holds the same
arithmetic on its garbage depths). Qubits: index, cost, valid,
then the workspace in the order it is used (depth radicands and roots, ``den``, ``Delta``,
``Delta^2 + X2``, ``l``, dividend, quotient, scratch and padding). The roots and the division
are :class:`qtraj.reversible.SquareRoot` and :class:`qtraj.reversible.Divide`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .._revarith import RevBuilder, bits_for

__all__ = ["PwlReversibleCost"]

#: default relative error bound of the fixed-point cost (against the cycloid time)
DEFAULT_RTOL = 1e-6


def _bits(x: int) -> int:
    return max(1, int(x).bit_length())


def _runs(digits: Sequence[int]) -> list[tuple[int, int]]:
    """Maximal runs ``(lo, hi)`` of consecutive integers in a sorted list."""
    out: list[tuple[int, int]] = []
    for d in digits:
        if out and d == out[-1][1] + 1:
            out[-1] = (out[-1][0], d)
        else:
            out.append((d, d))
    return out


class _Node:
    """One node of the path: a fixed end (``var = None``) or a free variable."""

    def __init__(self, var: int | None, c: float, f: int, L: int, h_float: np.ndarray | None):
        self.var = var
        self.c = c
        near = round(c)
        self.exact = abs(c - near) <= 1e-9 * max(1.0, abs(c))
        self.A = int(near) << f if self.exact else int(round(c * 2.0**f))
        self.L = L
        if var is None:
            self.h = [c]
            H = [self.A]
        else:
            assert h_float is not None
            self.h = [float(v) for v in h_float]
            H = [self.A - (d << f) for d in range(L)]
        self.H_int = H
        self.neg = [d for d in range(L) if self.h[d] < 0 or H[d] < 0]
        self.zero = [d for d in range(L) if self.h[d] <= 0 or H[d] <= 0]
        self.ok = [d for d in range(L) if d not in set(self.neg)]
        self.S = {d: math.isqrt(H[d] << f) if H[d] > 0 else 0 for d in self.ok}


class PwlReversibleCost:
    """:class:`qtraj.reversible.ReversibleCost` of a :class:`PiecewiseLinearBrachistochrone`
    (see the module docstring for the arithmetic, the widths and the feasibility test).

    Parameters: ``fraction_bits`` (``f``; default: from ``rtol``), ``rtol`` (relative error
    bound against the cycloid time that chooses ``f``, default ``1e-6``).
    """

    def __init__(self, problem: Any, *, fraction_bits: int | None = None, rtol: float | None = None):
        from .model import PiecewiseLinearBrachistochrone

        if not isinstance(problem, PiecewiseLinearBrachistochrone):
            raise TypeError(f"problem: expected a PiecewiseLinearBrachistochrone, got {type(problem).__name__}")
        if rtol is None:
            rtol = DEFAULT_RTOL
        if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not (0 < float(rtol) < 1):
            raise ValueError(f"rtol: expected a number in (0, 1), got {rtol!r}")
        self.problem = problem
        self.rtol = float(rtol)
        space = problem.space
        self.levels = tuple(int(L) for L in space.levels)
        self.index_bits = tuple(bits_for(L) for L in self.levels)
        # the common step of the node heights
        steps = []
        self._lo = []
        for k, v in enumerate(space.values):
            self._lo.append(float(v[0]))
            if v.size > 1:
                d = np.diff(v)
                if not np.allclose(d, d[0], rtol=1e-9, atol=0) or not d[0] > 0:
                    raise ValueError(f"arithmetic oracle: variable {k}'s heights are not evenly spaced and increasing "
                                     "(a depth must be an affine function of the digit)")
                steps.append(float(d[0]))
        if not steps:
            raise ValueError("arithmetic oracle: the grid has a single state")
        s = steps[0]
        if not all(math.isclose(t, s, rel_tol=1e-9) for t in steps):
            raise ValueError(f"arithmetic oracle: the variables' grid steps differ ({min(steps)!r} .. {max(steps)!r}); "
                             "the arithmetic works in units of one common step")
        self.step = s
        ph = problem.physics
        self.unit_time = math.sqrt(2.0 * s / ph.g)  # c_K
        self.X = [float(b - a) / s for a, b in zip(problem.nodes[:-1], problem.nodes[1:], strict=True)]
        self.cost_scale = float(ph.cycloid().time)
        if fraction_bits is None:
            f = None
            for ff in range(4, 61):
                self._setup(ff)
                if self._error_bound() <= self.rtol * self.cost_scale:
                    f = ff
                    break
            if f is None:
                raise ValueError(f"rtol: {self.rtol} needs more than 60 fraction bits")
            self.fraction_bits = f
        else:
            if isinstance(fraction_bits, bool) or not isinstance(fraction_bits, (int, np.integer)) or not 1 <= fraction_bits <= 60:
                raise ValueError(f"fraction_bits: expected an integer in [1, 60], got {fraction_bits!r}")
            self.fraction_bits = int(fraction_bits)
            self._setup(self.fraction_bits)
        self.error_bound = self._error_bound()
        self._circuit: Any = None
        self._builder: RevBuilder | None = None

    # ---------------------------------------------------------------- set-up
    def _setup(self, f: int) -> None:
        ph = self.problem.physics
        y0 = ph.start[1]
        s = self.step
        self.f = f
        nodes = [_Node(None, 0.0, f, 1, None)]
        for k, vals in enumerate(self.problem.space.values):
            nodes.append(_Node(k, (y0 - self._lo[k]) / s, f, int(vals.size), y0 - np.asarray(vals, dtype=float)))
        nodes.append(_Node(None, (y0 - ph.end[1]) / s, f, 1, None))
        self.nodes = nodes
        segs = []
        for i in range(len(nodes) - 1):
            a, b = nodes[i], nodes[i + 1]
            X2 = int(round(self.X[i] ** 2 * 4.0**f))
            dmax = 0
            for da in (min(a.ok, default=0), max(a.ok, default=0)):
                for db in (min(b.ok, default=0), max(b.ok, default=0)):
                    dmax = max(dmax, abs(b.H_int[db] - a.H_int[da]))
            lmax = math.isqrt(dmax * dmax + X2)
            # the smallest denominator of a valid pair (not both depths zero)
            sa = [a.S[d] for d in a.ok]
            sb = [b.S[d] for d in b.ok]
            pos_a = [v for v in sa if v > 0]
            pos_b = [v for v in sb if v > 0]
            cands = []
            if pos_a and sb:
                cands.append(min(pos_a) + min(sb))
            if pos_b and sa:
                cands.append(min(sa) + min(pos_b))
            den_min = min(cands) if cands else 1
            tmax = (lmax << f) // den_min
            segs.append({"X2": X2, "dmax": dmax, "lmax": lmax, "den_min": den_min, "tmax": tmax,
                         "den_max": max(sa, default=0) + max(sb, default=0)})
        self.segs = segs
        self.word_bits = _bits(sum(sg["tmax"] for sg in segs))

    def _error_bound(self) -> float:
        """A-priori bound of ``|c_K u emulate(d) - cost(d)|`` over the valid states (cost units).

        Per node, ``eS``: the largest error of ``S u`` against ``sqrt(H)`` over the node's
        feasible digits (``L`` square roots of depths, exact integer against float); per
        segment, with ``eH`` the rounding of ``A`` (``u |A - c 2^f|``), ``eD = eS_a + eS_b``,
        ``el = u + eH_a + eH_b + u^2 / (4 X)``, ``D0`` the smallest float denominator of a valid
        pair and ``lm`` the largest length: ``eT = u + el / (D0 - eD) + lm eD / (D0 (D0 - eD))``.
        """
        f = self.f
        u = 2.0**-f
        eS, eH, dpos = [], [], []
        for nd in self.nodes:
            eH.append(abs(nd.A - nd.c * 2.0**f) * u)
            err = 0.0
            pos = []
            for d in nd.ok:
                h = nd.h[d] / self.step if nd.var is not None else nd.c
                true = math.sqrt(max(h, 0.0))
                err = max(err, abs(nd.S[d] * u - true))
                if h > 0:
                    pos.append(true)
            eS.append(err)
            dpos.append(min(pos) if pos else math.inf)
        total = 0.0
        for i, sg in enumerate(self.segs):
            eD = eS[i] + eS[i + 1]
            D0 = min(dpos[i], dpos[i + 1])
            if not D0 > eD:
                return math.inf
            el = u + eH[i] + eH[i + 1] + u * u / (4.0 * self.X[i])
            lm = math.hypot(self.X[i], sg["dmax"] * u) + el
            total += u + el / (D0 - eD) + lm * eD / (D0 * (D0 - eD))
        return self.unit_time * total

    # ------------------------------------------------------------ the contract
    def emulate(self, digits: Sequence[int]) -> int | None:
        """The integer the circuit writes into the cost register for ``digits`` (``None``: not valid)."""
        dg = [int(x) for x in digits]
        if len(dg) != len(self.levels) or any(not 0 <= d < L for d, L in zip(dg, self.levels, strict=True)):
            raise ValueError(f"digits: expected {len(self.levels)} digits with 0 <= d_k < levels[k], got {list(digits)}")
        f = self.f
        nodes = self.nodes
        full = [0, *dg, 0]
        zero = []
        for nd, d in zip(nodes, full, strict=True):
            if d in nd.neg:
                return None
            zero.append(d in nd.zero)
        if any(zero[i] and zero[i + 1] for i in range(len(nodes) - 1)):
            return None
        acc = 0
        for i, sg in enumerate(self.segs):
            a, b = nodes[i], nodes[i + 1]
            da, db = full[i], full[i + 1]
            den = a.S[da] + b.S[db]
            delta = b.H_int[db] - a.H_int[da]
            ell = math.isqrt(delta * delta + sg["X2"])
            acc += (ell << f) // den
        return acc

    def cost_of_int(self, q: int) -> float:
        """``c_K 2^-f q``: the cost (seconds) an integer of the cost register stands for."""
        return self.unit_time * float(q) * 2.0**-self.f

    def threshold_int(self, y: float) -> int:
        """The smallest integer ``t`` with ``cost_of_int(t) >= y`` (clamped to ``[0, 2^word_bits]``):
        ``c < t`` exactly where ``cost_of_int(c) < y``."""
        top = 1 << self.word_bits
        if not math.isfinite(y):
            return top if y > 0 else 0
        t = math.ceil(y / (self.unit_time * 2.0**-self.f)) if y > 0 else 0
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
        idx = []
        for k, m in enumerate(self.index_bits):
            idx.append(B.reg(f"d{k}", m))
        cost = B.reg("cost", self.word_bits)
        valid = B.reg("valid", 1)[0]
        nodes = self.nodes
        segs = self.segs

        def dreg(nd: _Node) -> list[int]:
            return idx[nd.var] if nd.var is not None else []

        # ---- feasibility flags -> valid (flags uncomputed)
        m0 = B.mark()
        bad: list[int] = []
        zflag: list[int | None] = []
        for nd in nodes:
            if nd.var is None:
                zflag.append(-1 if nd.zero else None)  # -1: a constant zero depth
                continue
            if nd.neg:
                q = B.reg(f"neg{nd.var}", 1)[0]
                for lo, hi in _runs(nd.neg):
                    B.flag_interval(dreg(nd), lo, hi, q)
                bad.append(q)
            zs = [d for d in nd.zero if d not in set(nd.neg)]
            if zs:
                q = B.reg(f"zero{nd.var}", 1)[0]
                for lo, hi in _runs(zs):
                    B.flag_interval(dreg(nd), lo, hi, q)
                zflag.append(q)
            else:
                zflag.append(None)
        for i in range(len(nodes) - 1):
            za, zb = zflag[i], zflag[i + 1]
            if za is None or zb is None:
                continue
            if za == -1 and zb == -1:
                raise ValueError("arithmetic oracle: a segment between two fixed zero depths")
            if za == -1 or zb == -1:
                bad.append(zb if za == -1 else za)
            else:
                q = B.reg(f"pair{i}", 1)[0]
                B.ccx(za, zb, q)
                bad.append(q)
        m1 = B.mark()
        for q in bad:
            B.x(q)
        if bad:
            B.mcx(bad, valid)
        else:
            B.x(valid)
        for q in bad:
            B.x(q)
        B.undo(m0, m1)

        # ---- the workspace of one segment (reused)
        var_nodes = [nd for nd in nodes if nd.var is not None]
        mmax = max((len(dreg(nd)) for nd in var_nodes), default=0)
        wr = max(_bits(max(nd.S.values(), default=0)) for nd in nodes)
        radlen = max(2 * wr + 1, 2 * f + mmax + 1, max(_bits(nd.A) for nd in nodes) + f + 1)
        rad = [B.reg("rad_a", radlen), B.reg("rad_b", radlen)]
        root = [B.reg("root_a", wr), B.reg("root_b", wr)]
        wden = _bits(max(sg["den_max"] for sg in segs))
        den = B.reg("den", wden)
        wdel = max(_bits(max(sg["dmax"] for sg in segs)) + 1, f + mmax + 1)
        delta = B.reg("delta", wdel)
        wl = _bits(max(sg["lmax"] for sg in segs))
        sq = B.reg("lsq", max(2 * wl + 1, 2 * (wdel - 1)))
        ell = B.reg("l", wl)
        wq = _bits(max(sg["tmax"] for sg in segs))
        rem = B.reg("dividend", max(wq + wden + 1, wl + f))
        quo = B.reg("t", wq)
        for i, sg in enumerate(segs):
            s0 = B.mark()
            for side, nd in enumerate((nodes[i], nodes[i + 1])):
                if nd.var is None:
                    B.load_const(root[side], nd.S[0])
                    continue
                B.load_const(rad[side][f:], nd.A)  # H_int << f = (A - d 2^f) 2^f
                B.sub(rad[side][2 * f :], dreg(nd))
                B.isqrt(rad[side], root[side])
            for j in range(wr):
                B.cx(root[0][j], den[j])
            B.add(den, root[1])
            a, b = nodes[i], nodes[i + 1]
            B.load_const(delta, (b.A - a.A) % (1 << wdel))
            if a.var is not None:
                B.add(delta[f:], dreg(a))
            if b.var is not None:
                B.sub(delta[f:], dreg(b))
            B.abs_(delta, pad=rem)  # the dividend is |0> until l is copied in
            B.square(sq, delta[:-1])
            B.add_const(sq, sg["X2"], scratch=rem)
            B.isqrt(sq, ell)
            for j in range(wl):
                B.cx(ell[j], rem[f + j])
            B.divide(rem, den, quo)
            s1 = B.mark()
            B.add(cost, quo, pad=rad[0][:0])
            if i < len(segs) - 1:  # the last segment's workspace is left to U^dagger (no pair to cancel)
                B.undo(s0, s1)
        self._builder = B
        self._registers = {name: (start, size) for name, start, size in B.registers}
        return B

    def compute(self) -> Any:
        """``U`` as a ``QuantumCircuit`` (registers ``index``, ``cost``, ``valid``, ``work``)."""
        if self._circuit is None:
            B = self._build()
            self._circuit = B.circuit([("index", sum(self.index_bits)), ("cost", self.word_bits), ("valid", 1)],
                                      f"pwl_cost[{self.problem.name}]")
        return self._circuit

    def counts(self) -> dict[str, int]:
        """Gates and qubits of ``compute()`` (without building the ``QuantumCircuit``)."""
        return self._build().counts()

    def info(self) -> Mapping[str, Any]:
        B = self._build()
        return {
            "family": "piecewise-linear brachistochrone",
            "fraction_bits": self.f,
            "word_bits": self.word_bits,
            "integer_bits": self.word_bits - self.f,
            "fraction_bits_from": f"rtol={self.rtol:g} of the cycloid time {self.cost_scale:.6g} s (a-priori bound)",
            "error_bound": self.error_bound,
            "unit": self.unit_time * 2.0**-self.f,
            "cost_encoding": "cost = c_K 2^-f q, c_K = sqrt(2 s / g) (grid units), q the register",
            "grid_step": self.step,
            "feasibility": "exact: negative depths and segments with both depths zero, from the digits",
            "workspace_after_compute": "the last segment's registers (rad_a .. t) hold its values; the rest zero",
            "segments": len(self.segs),
            "registers": {name: [start, size] for name, start, size in B.registers},
            "counts": B.counts(),
        }
