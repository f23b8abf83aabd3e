"""Reversible fixed-point building blocks for the families' cost circuits, and a bit-sliced
basis-state simulator.

Written for the piecewise-linear brachistochrone and the isoperimetric family
(``brachistochrone/arithmetic_pwl.py``, ``isoperimetric/arithmetic.py``) before the shared gate
library of :mod:`qtraj.reversible` existed (its square root and division are used here);
every block is made of X, CX and CCX only (a multi-controlled X is a CCX ladder through clean
ancillas), so the circuit is a permutation of basis states that any simulator or transpiler
takes as it is.

:class:`RevBuilder` records gates as tuples ``(target, *controls)`` on integer qubit
positions (fast to build, count and simulate) and turns them into a ``QuantumCircuit`` at the
end. Registers are little-endian lists of positions. Blocks (each checked on every basis state
of small widths in ``tests/test_arithmetic_pwl.py``):

* :meth:`RevBuilder.add`: ``b += a (mod 2^len(b))``, the ripple-carry adder of Cuccaro, Draper,
  Kutin, Moulton, *A new quantum ripple-carry addition circuit*, quant-ph/0410184 (2004):
  ``2 n - 2`` Toffolis (the top bit by CNOTs), one carry ancilla; ``sub`` is its inverse.
* :meth:`RevBuilder.add_const`: ``b += K`` under zero, one or two controls (the constant loaded
  into a scratch register by X/CX from the control, added, unloaded); trailing zero bits of
  ``K`` shorten the adder.
* :meth:`RevBuilder.ctrl_add`: ``b += a`` if ``c`` (the addend ANDed into scratch, added, unANDed).
* :meth:`RevBuilder.compare_ge`: ``f ^= [x >= y]`` (the carry chain of ``x + ~y + 1``, undone);
  :meth:`RevBuilder.sign_of_sum`: ``f ^=`` the top bit of ``x + a`` (the carry chain, undone).
* :meth:`RevBuilder.square`: ``t += a^2``; into a zero target ``sum_i a_i 4^i + sum_{i<j} a_i a_j
  2^(i+j+1)``, each bit's row added on the window it can reach (about ``2 w^2`` Toffolis).
* :meth:`RevBuilder.abs_`: two's complement ``x -> |x|`` in place (sign kept in the top qubit).
* :meth:`RevBuilder.isqrt`: ``(x, 0) -> (x - r^2, r)``, ``r = floor(sqrt(x))``, the restoring
  digit-by-digit root (one trial subtraction and one controlled add-back per root bit, each on
  a window of ``w - i + 3`` bits).
* :meth:`RevBuilder.divide`: ``(N, 0) -> (N mod D, floor(N / D))`` for ``N < D 2^wq``,
  restoring division (windows of ``len(D) + 2`` bits).
* :meth:`RevBuilder.flag_interval`: ``f ^= [lo <= d <= hi]`` for a digit register, as MCX on
  the aligned dyadic blocks of the interval.

:func:`simulate_basis` runs a gate list (or a ``QuantumCircuit`` of those gates) on many basis
states at once: qubit ``q`` is one Python integer whose bit ``s`` is the qubit's value in input
state ``s``, so a CCX is one ``&`` and one ``^`` over all states.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

#: flattened library gates: (name, params) -> [(target, controls, control values)]
_LIBRARY: dict[tuple[str, tuple[int, ...]], list[tuple[int, tuple[int, ...], tuple[int, ...]]]] = {}

__all__ = ["RevBuilder", "simulate_basis", "read_register", "circuit_ops", "bits_for"]

Op = tuple[int, ...]  # (target, *controls)
Reg = list[int]


def bits_for(levels: int) -> int:
    """Index qubits of a variable with ``levels`` values (as :class:`qtraj.quantum.layout.ProductLayout`)."""
    return max(0, math.ceil(math.log2(levels))) if levels > 1 else 0


class RevBuilder:
    """A growing list of X/CX/CCX/MCX gates on integer qubit positions, with named registers."""

    def __init__(self) -> None:
        self.num_qubits = 0
        self.ops: list[Op] = []
        self.registers: list[tuple[str, int, int]] = []  # (name, start, size)
        self._pad: Reg = []
        self._tmp: Reg = []
        self._carry: int | None = None
        self._flag: int | None = None
        self._and: int | None = None
        self._ladder: Reg = []

    # ---------------------------------------------------------------- registers
    def reg(self, name: str, size: int) -> Reg:
        """A new register of ``size`` qubits at the end (``size`` may be 0)."""
        start = self.num_qubits
        self.num_qubits += int(size)
        self.registers.append((name, start, int(size)))
        return list(range(start, start + int(size)))

    def zeros(self, k: int) -> Reg:
        """``k`` qubits that are |0> whenever a block borrows them (the padding of adders)."""
        if len(self._pad) < k:
            self._pad += self.reg(f"pad{len(self._pad)}", k - len(self._pad))
        return self._pad[:k]

    def scratch(self, k: int) -> Reg:
        """``k`` scratch qubits (constant loads, AND copies), |0> between blocks."""
        if len(self._tmp) < k:
            self._tmp += self.reg(f"tmp{len(self._tmp)}", k - len(self._tmp))
        return self._tmp[:k]

    def _one(self, attr: str) -> int:
        q = getattr(self, attr)
        if q is None:
            q = self.reg(attr.strip("_"), 1)[0]
            setattr(self, attr, q)
        return int(q)

    # -------------------------------------------------------------------- gates
    def x(self, t: int) -> None:
        self.ops.append((t,))

    def cx(self, c: int, t: int) -> None:
        self.ops.append((t, c))

    def ccx(self, a: int, b: int, t: int) -> None:
        self.ops.append((t, a, b))

    def mcx(self, controls: Sequence[int], t: int) -> None:
        """Flip ``t`` where every control is 1: CX, CCX, or for ``k >= 3`` controls a CCX ladder
        through ``k - 2`` clean ancillas (``2k - 3`` Toffolis; the ancillas back to |0>), so the
        circuit holds X, CX and CCX only."""
        k = len(controls)
        if k == 0:
            self.x(t)
        elif k <= 2:
            self.ops.append((t, *controls))
        else:
            if len(self._ladder) < k - 2:
                self._ladder += self.reg(f"ladder{len(self._ladder)}", k - 2 - len(self._ladder))
            anc = self._ladder[: k - 2]
            m = self.mark()
            self.ccx(controls[0], controls[1], anc[0])
            for i in range(2, k - 1):
                self.ccx(controls[i], anc[i - 2], anc[i - 1])
            m2 = self.mark()
            self.ccx(controls[k - 1], anc[k - 3], t)
            self.undo(m, m2)

    def mark(self) -> int:
        return len(self.ops)

    def undo(self, start: int, stop: int | None = None) -> None:
        """Append the inverse of ``ops[start:stop]`` (every gate is its own inverse)."""
        seg = self.ops[start:stop]
        self.ops.extend(reversed(seg))

    def mcx_pattern(self, controls: Sequence[int], pattern: int, t: int) -> None:
        """Flip ``t`` where ``controls`` (little-endian) hold the bits of ``pattern``."""
        neg = [q for i, q in enumerate(controls) if not (pattern >> i) & 1]
        for q in neg:
            self.x(q)
        self.mcx(list(controls), t)
        for q in neg:
            self.x(q)

    # --------------------------------------------------------------- arithmetic
    def _fill(self, a: Sequence[int | None], n: int, pad: Sequence[int] = ()) -> Reg:
        """``a`` padded to ``n`` qubits, ``None`` entries and the tail taken from ``pad`` (qubits the
        caller knows are |0> here), then from :meth:`zeros`."""
        if len(a) > n:
            raise ValueError("addend wider than the target")
        need = sum(1 for q in a if q is None) + n - len(a)
        z = iter([*pad[:need], *self.zeros(max(0, need - len(pad)))])
        out = [next(z) if q is None else q for q in a]
        out += [next(z) for _ in range(n - len(a))]
        return out

    def add(self, b: Sequence[int], a: Sequence[int | None], pad: Sequence[int] = ()) -> None:
        """``b += a (mod 2^len(b))``; ``a`` zero-extended (``None`` = a zero bit; the padding from
        ``pad``, qubits that are |0> here, then :meth:`zeros`). Cuccaro et al. 2004."""
        n = len(b)
        if n == 0:
            return
        aa = self._fill(a, n, pad)
        zero = {q for i, q in enumerate(aa) if i >= len(a) or a[i] is None}  # padding: |0> on entry
        if n == 1:
            if aa[0] not in zero:
                self.cx(aa[0], b[0])
            return
        c = self._one("_carry")

        # where z is padding it is |0> before MAJ's Toffoli and again after UMA's, so the CNOTs it
        # controls there are identities and are left out (fewer gates; no cancellation cascades
        # for a transpiler to chase)
        def maj(x: int, y: int, z: int) -> None:
            if z not in zero:
                self.cx(z, y)
                self.cx(z, x)
            self.ccx(x, y, z)

        def uma(x: int, y: int, z: int) -> None:
            self.ccx(x, y, z)
            if z not in zero:
                self.cx(z, x)
            self.cx(x, y)

        # MAJ up to bit n-2 (a[n-2] then holds the carry into bit n-1), the top sum bit by CNOTs,
        # UMA back down: 2n - 2 Toffolis (the carry out is not needed modulo 2^n)
        maj(c, b[0], aa[0])
        for i in range(1, n - 1):
            maj(aa[i - 1], b[i], aa[i])
        if aa[n - 1] not in zero:
            self.cx(aa[n - 1], b[n - 1])
        self.cx(aa[n - 2], b[n - 1])
        for i in range(n - 2, 0, -1):
            uma(aa[i - 1], b[i], aa[i])
        uma(c, b[0], aa[0])

    def compare_ge(self, x: Sequence[int], y: Sequence[int], flag: int) -> None:
        """``flag ^= [x >= y]`` for unsigned ``x`` and ``y`` (``len(y) <= len(x)``), both unchanged:
        the carry out of ``x + ~y + 1`` by Cuccaro's MAJ chain, copied, and the chain undone
        (``2 len(x)`` Toffolis)."""
        n = len(x)
        yy = self._fill(list(y), n)
        c = self._one("_carry")
        m = self.mark()
        for q in (*yy, c):
            self.x(q)

        def maj(u: int, v: int, w: int) -> None:
            self.cx(w, v)
            self.cx(w, u)
            self.ccx(u, v, w)

        maj(c, x[0], yy[0])
        for i in range(1, n):
            maj(yy[i - 1], x[i], yy[i])
        m2 = self.mark()
        self.cx(yy[n - 1], flag)
        self.undo(m, m2)

    def sign_of_sum(self, x: Sequence[int], a: Sequence[int | None], flag: int) -> None:
        """``flag ^= top bit of (x + a mod 2^len(x))``, ``x`` and ``a`` unchanged (``a`` zero-extended):
        ``x_top ^ a_top ^ carry``, the carry into the top bit by the MAJ chain, which is then undone
        (``2 len(x) - 2`` Toffolis; a full addition and its uncomputation would cost twice that)."""
        n = len(x)
        aa = self._fill(a, n)
        if n > 1:
            c = self._one("_carry")
            m = self.mark()

            def maj(u: int, v: int, w: int) -> None:
                self.cx(w, v)
                self.cx(w, u)
                self.ccx(u, v, w)

            maj(c, x[0], aa[0])
            for i in range(1, n - 1):
                maj(aa[i - 1], x[i], aa[i])
            m2 = self.mark()
            self.cx(aa[n - 2], flag)
            self.undo(m, m2)
        self.cx(x[n - 1], flag)
        self.cx(aa[n - 1], flag)

    def sub(self, b: Sequence[int], a: Sequence[int | None]) -> None:
        """``b -= a (mod 2^len(b))``: the adder's gates in reverse."""
        m = self.mark()
        self.add(b, a)
        seg = self.ops[m:]
        del self.ops[m:]
        self.ops.extend(reversed(seg))

    def add_const(self, b: Sequence[int], K: int, controls: Sequence[int] = (), scratch: Sequence[int] = ()) -> None:
        """``b += K (mod 2^len(b))`` where every qubit of ``controls`` (0, 1 or 2 of them) is 1; the
        constant is loaded into ``scratch`` (qubits that are |0> here) when it is long enough,
        else into :meth:`scratch`."""
        n = len(b)
        K %= 1 << n if n else 1
        if K == 0:
            return
        s = (K & -K).bit_length() - 1
        K >>= s
        bb = list(b[s:])
        if len(controls) > 2:
            raise ValueError("controls: at most two")
        ctrl: int | None = None
        if len(controls) == 1:
            ctrl = controls[0]
        elif len(controls) == 2:
            ctrl = self._one("_and")
            self.ccx(controls[0], controls[1], ctrl)
        if len(bb) == 1:
            if ctrl is None:
                self.x(bb[0])
            else:
                self.cx(ctrl, bb[0])
        else:
            t = list(scratch[: len(bb)]) if len(scratch) >= len(bb) else self.scratch(len(bb))
            m = self.mark()
            for j in range(len(bb)):
                if (K >> j) & 1:
                    if ctrl is None:
                        self.x(t[j])
                    else:
                        self.cx(ctrl, t[j])
            m2 = self.mark()
            self.add(bb, t)
            self.undo(m, m2)
        if len(controls) == 2:
            self.ccx(controls[0], controls[1], ctrl)  # type: ignore[arg-type]

    def load_const(self, b: Sequence[int], K: int) -> None:
        """``b ^= K`` (X gates; ``b`` is |0> before, so this loads ``K``)."""
        for j, q in enumerate(b):
            if (K >> j) & 1:
                self.x(q)

    def ctrl_add(self, b: Sequence[int], a: Sequence[int | None], c: int) -> None:
        """``b += a`` if ``c`` (mod ``2^len(b)``); ``a`` zero-extended, ``None`` a zero bit."""
        t = self.scratch(len(a))
        m = self.mark()
        for j, q in enumerate(a):
            if q is None:
                continue
            if q == c:
                self.cx(c, t[j])
            else:
                self.ccx(q, c, t[j])
        m2 = self.mark()
        self.add(b, [t[j] if q is not None else None for j, q in enumerate(a)])
        self.undo(m, m2)

    def square(self, t: Sequence[int], a: Sequence[int], zero_target: bool = True) -> None:
        """``t += a^2 (mod 2^len(t))``; with ``zero_target`` (``t`` is 0 before, ``len(t) >= 2 len(a)``)
        each partial product is added on ``len(a) + 1`` bits only."""
        w = len(a)
        if zero_target and len(t) < 2 * w:
            raise ValueError("square: the target needs 2 len(a) qubits")
        if zero_target:
            # a^2 = sum_i a_i 4^i + sum_{i<j} a_i a_j 2^(i+j+1): step i adds a_i (1 + sum_{j>i} a_j 2^(j-i+1))
            # at bit 2i; the partial sum lo^2 + 2 lo hi (lo = a mod 2^(i+1)) stays below 2^(w+i+2), so
            # the step works on t[2i : w+i+2] only (about 2 w^2 Toffolis in all)
            for i in range(w):
                window = t[2 * i : min(w + i + 2, len(t))]
                addend: list[int | None] = [a[i], None, *a[i + 1 :]]
                tmp = self.scratch(len(addend))
                m = self.mark()
                self.cx(a[i], tmp[0])
                for j in range(i + 1, w):
                    self.ccx(a[j], a[i], tmp[j - i + 1])
                m2 = self.mark()
                self.add(window, [tmp[0], None, *tmp[2 : len(addend)]][: len(window)])
                self.undo(m, m2)
            return
        for i in range(w):
            window = t[i : i + w + 1] if zero_target else t[i:]
            if not window:
                continue
            tmp = self.scratch(w)
            m = self.mark()
            for j in range(w):
                if j == i:
                    self.cx(a[i], tmp[j])
                else:
                    self.ccx(a[j], a[i], tmp[j])
            m2 = self.mark()
            self.add(window, tmp[: min(w, len(window))])
            self.undo(m, m2)

    def abs_(self, x: Sequence[int], pad: Sequence[int] = ()) -> None:
        """Two's complement ``x`` -> ``|x|`` in ``x[:-1]``, the sign left in ``x[-1]``
        (``x = -2^(w-1)`` excluded); ``pad``: qubits that are |0> here (the increment's padding)."""
        s = x[-1]
        low = list(x[:-1])
        for q in low:
            self.cx(s, q)
        self.add(low, [s], pad)

    def library_gate(self, gate: Any, qubits: Sequence[int]) -> None:
        """Append a gate of :mod:`qtraj.reversible` on ``qubits``, flattened to X/CX/CCX/MCX
        (open controls conjugated by X); the flattening is cached per gate and widths."""
        key = (gate.name, tuple(int(p) for p in gate.params))
        prog = _LIBRARY.get(key)
        if prog is None:
            from qiskit import QuantumCircuit

            from ..reversible import compile_permutation

            qc = QuantumCircuit(gate.num_qubits)
            qc.append(gate, list(range(gate.num_qubits)))
            prog = [(t, tuple(c), tuple(v)) for c, v, t in compile_permutation(qc).ops]
            _LIBRARY[key] = prog
        if len(qubits) != gate.num_qubits:
            raise ValueError(f"{gate.name}: needs {gate.num_qubits} qubits, got {len(qubits)}")
        qs = list(qubits)
        for t, ctrls, vals in prog:
            neg = [qs[c] for c, v in zip(ctrls, vals, strict=True) if not v]
            for q in neg:
                self.x(q)
            self.ops.append((qs[t], *(qs[c] for c in ctrls)))
            for q in neg:
                self.x(q)

    def isqrt(self, R: Sequence[int], r: Sequence[int]) -> None:
        """``(R, r) = (x, 0) -> (g, floor(sqrt(x)))``, ``g`` the last partial remainder (garbage);
        needs ``x < 2^(2 len(r))`` and ``len(R) >= 2 len(r) + 1``: :class:`qtraj.reversible.SquareRoot`
        (non-restoring, one ripple addition per root bit), its work from the scratch and the carry."""
        from ..reversible import SquareRoot

        w = len(r)
        if len(R) < 2 * w + 1:
            raise ValueError("isqrt: the radicand register needs 2 len(root) + 1 qubits")
        self.library_gate(SquareRoot(w), [*R[: 2 * w + 1], *r, *self.scratch(w + 2), self._one("_carry")])

    def divide(self, R: Sequence[int], D: Sequence[int], q: Sequence[int]) -> None:
        """``(R, D, q) = (N, D, 0) -> (g, D, floor(N / D))``, ``g`` the last partial remainder; needs
        ``1 <= D``, ``N < D 2^len(q)``, ``len(R) >= len(q) + len(D) + 1``: :class:`qtraj.reversible.Divide`
        (non-restoring, one ripple addition per quotient bit)."""
        from ..reversible import Divide

        wq, wd = len(q), len(D)
        if len(R) < wq + wd + 1:
            raise ValueError("divide: the dividend register needs len(q) + len(D) + 1 qubits")
        self.library_gate(Divide(wq, wd), [*R[: wq + wd + 1], *D, *q, *self.scratch(2), self._one("_carry")])

    def flag_interval(self, d: Sequence[int], lo: int, hi: int, f: int) -> None:
        """``f ^= [lo <= d <= hi]`` for the little-endian register ``d`` (one MCX per aligned block)."""
        m = len(d)
        lo = max(lo, 0)
        hi = min(hi, (1 << m) - 1)
        while lo <= hi:
            k = 0
            while k < m and lo % (1 << (k + 1)) == 0 and lo + (1 << (k + 1)) - 1 <= hi:
                k += 1
            self.mcx_pattern(d[k:], lo >> k, f)
            lo += 1 << k

    # ------------------------------------------------------------------ output
    def counts(self) -> dict[str, int]:
        """Gates by kind: ``x``, ``cx``, ``ccx`` (``mcx``: none, :meth:`mcx` emits CCX ladders),
        ``toffolis`` (= ``ccx``) and ``qubits``."""
        c = {"x": 0, "cx": 0, "ccx": 0, "mcx": 0, "mcx_toffolis": 0}
        for op in self.ops:
            k = len(op) - 1
            if k == 0:
                c["x"] += 1
            elif k == 1:
                c["cx"] += 1
            elif k == 2:
                c["ccx"] += 1
            else:
                c["mcx"] += 1
                c["mcx_toffolis"] += 2 * k - 3
        c["toffolis"] = c["ccx"] + c["mcx_toffolis"]
        c["qubits"] = self.num_qubits
        return c

    def circuit(self, groups: Sequence[tuple[str, int]], name: str) -> Any:
        """The ``QuantumCircuit``: qubits in position order, cut into registers ``groups``
        (``(name, size)`` in order; the last takes the rest)."""
        from qiskit import QuantumCircuit, QuantumRegister
        from qiskit.circuit import CircuitInstruction
        from qiskit.circuit.library import CCXGate, CXGate, MCXGate, XGate

        regs = []
        used = 0
        for gname, size in groups:
            if size:
                regs.append(QuantumRegister(size, gname))
            used += size
        if self.num_qubits > used:
            regs.append(QuantumRegister(self.num_qubits - used, "work"))
        qc = QuantumCircuit(*regs, name=name)
        qs = qc.qubits
        gx, gcx, gccx = XGate(), CXGate(), CCXGate()
        mcx: dict[int, Any] = {}
        append = qc._append  # the unchecked path: every gate here is built right (20x faster than qc.append)
        for op in self.ops:
            k = len(op) - 1
            if k == 0:
                g = gx
            elif k == 1:
                g = gcx
            elif k == 2:
                g = gccx
            else:
                g = mcx.get(k)
                if g is None:
                    g = mcx[k] = MCXGate(k)
            append(CircuitInstruction(g, tuple(qs[i] for i in (*op[1:], op[0]))))
        return qc


def circuit_ops(qc: Any) -> list[Op]:
    """The gate tuples ``(target, *controls)`` of a circuit of X, CX, CCX, MCX (raises on anything else)."""
    index = {q: i for i, q in enumerate(qc.qubits)}
    out: list[Op] = []
    for inst in qc.data:
        name = inst.operation.name
        qs = [index[q] for q in inst.qubits]
        if name not in ("x", "cx", "ccx"):
            if not name.startswith("mcx"):
                raise ValueError(f"circuit: gate {name!r} is not X, CX, CCX or MCX")
            if getattr(inst.operation, "ctrl_state", None) not in (None, (1 << (len(qs) - 1)) - 1):
                raise ValueError("circuit: open controls are not supported")
        elif name != "x" and getattr(inst.operation, "ctrl_state", 1) != (1 << (len(qs) - 1)) - 1:
            raise ValueError("circuit: open controls are not supported")
        out.append((qs[-1], *qs[:-1]))
    return out


def simulate_basis(ops: Iterable[Op] | Any, num_qubits: int, inputs: Mapping[int, int], n_states: int) -> list[int]:
    """Bit-sliced run of a permutation circuit on ``n_states`` basis states at once.

    ``inputs[q]``: an integer whose bit ``s`` is qubit ``q``'s value in state ``s`` (qubits
    absent start at 0). Returns the same per qubit after the gates. ``ops``: gate tuples or a
    ``QuantumCircuit`` (read with :func:`circuit_ops`).
    """
    if not isinstance(ops, list):
        ops = circuit_ops(ops) if hasattr(ops, "data") else list(ops)
    full = (1 << n_states) - 1
    st = [0] * num_qubits
    for q, v in inputs.items():
        st[q] = v & full
    for op in ops:
        k = len(op)
        if k == 1:
            st[op[0]] ^= full
        elif k == 2:
            st[op[0]] ^= st[op[1]]
        elif k == 3:
            st[op[0]] ^= st[op[1]] & st[op[2]]
        else:
            m = full
            for c in op[1:]:
                m &= st[c]
            st[op[0]] ^= m
    return st


def read_register(state: Sequence[int], reg: Sequence[int], s: int) -> int:
    """The little-endian value of ``reg`` in basis state ``s`` of a :func:`simulate_basis` result."""
    v = 0
    for j, q in enumerate(reg):
        v |= ((state[q] >> s) & 1) << j
    return v


def inputs_of_values(reg: Sequence[int], values: Sequence[int]) -> dict[int, int]:
    """:func:`simulate_basis` inputs that load ``values[s]`` into ``reg`` in state ``s``."""
    out = {q: 0 for q in reg}
    for s, v in enumerate(values):
        for j, q in enumerate(reg):
            if (v >> j) & 1:
                out[q] |= 1 << s
    return out
