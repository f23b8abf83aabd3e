"""Reversible fixed-point arithmetic as Qiskit gates: X, CX, CCX (MCX where it pays) only.

Every gate is a permutation of basis states with a lazily built ``definition``; its
uncompute is ``gate.inverse()``. Registers are little-endian unsigned integers (qubit 0 of a
register its least significant bit) unless a gate says *signed* (two's complement). Each
gate's docstring lists its qubits in order; ``Gate.num_qubits`` is their sum, and the
static ``work_qubits(...)`` of each class says how many workspace qubits it takes.

Workspace: *clean* workspace enters as ``|0>`` and is returned to ``|0>``; *garbage*
registers (the remainder of a division, the radicand of a square root) are left holding a
function of the inputs, which the caller clears by applying the mirror image of its
circuit (compute, copy the result out, uncompute). Where a gate makes a *promise* on its
input (an output register starting at 0, a quotient that fits), it is a permutation on
every other input too, but what it computes there is unspecified.

Fixed point: a register with ``f`` fraction bits holds ``x * 2^f`` as an integer. The gates
here are integer gates; products and quotients of fixed-point values come out with the sum
(difference) of the fraction bits, and a caller truncates by reading only the upper part of
the result register (the lower bits are garbage for the mirror to clear). Nothing saturates
inside a gate: the caller sizes registers from ranges, or flags what cannot fit.

Adders are the ripple-carry adder of Cuccaro, Draper, Kutin, Moulton (CDKM,
quant-ph/0410184): with a carry-out it is Qiskit's own (:func:`qiskit.synthesis.adder_ripple_c04`,
``kind="half"``); modulo ``2^w`` it is the same MAJ/UMA ladder with the top carry dropped
(``2w - 2`` Toffolis where Qiskit's ``kind="fixed"`` spends ``2w``; the two are equal on
every basis state, tested). Constant additions load the constant into a scratch register
by CNOTs from the control (Clifford), add, and unload. Multiplication and squaring are
schoolbook (Toffoli-copy of the multiplicand under each multiplier bit, ripple-add, un-copy):
Qiskit's ``HRSCumulativeMultiplier`` needs a *controlled* adder, and a controlled CDKM
turns each Toffoli into a 3-controlled X, several times the Toffolis. Division
(non-restoring) and square root (non-restoring) are this module's own: Qiskit has neither.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from qiskit.circuit import Gate, QuantumCircuit
from qiskit.circuit.library import MCXGate

from .._validation import check_int

__all__ = [
    "Absolute", "Add", "AddConstant", "Compare", "CompareConstant", "Divide", "Multiply", "Square",
    "SquareRoot", "Subtract", "mcx_ladder", "ripple_add",
]

Wires = Sequence[Any]

#: the names of this module's gates (a gate is fixed by its name and parameters)
GATE_NAMES = frozenset({"add_const", "add", "sub", "mul", "square", "abs", "less", "less_const", "div", "isqrt"})


# ------------------------------------------------------------------ primitives (on wires)
def _maj(qc: QuantumCircuit, c: Any, b: Any, a: Any) -> None:
    qc.cx(a, b)
    qc.cx(a, c)
    qc.ccx(c, b, a)


def _uma(qc: QuantumCircuit, c: Any, b: Any, a: Any) -> None:
    qc.ccx(c, b, a)
    qc.cx(a, c)
    qc.cx(c, b)


def ripple_add(qc: QuantumCircuit, a: Wires, b: Wires, help_: Any, cout: Any | None = None) -> None:
    """Append the CDKM ripple-carry addition ``b += a + help`` to ``qc`` (on its wires).

    ``a`` and ``b``: equal widths ``w``; ``help_``: the carry-in (returned unchanged; a clean
    ``|0>`` makes it a plain addition, a ``|1>`` adds one more). With ``cout``: ``cout ^=``
    the carry out of the ``w``-bit sum (``2w`` Toffolis), else modulo ``2^w`` (``2w - 2``).
    ``a`` is returned unchanged."""
    w = len(a)
    if w != len(b) or w < 1:
        raise ValueError(f"a, b: expected equal non-zero widths, got {len(a)} and {len(b)}")
    carries = [help_, *a]  # carry into bit i sits in carries[i] after the MAJ ladder
    top = w if cout is not None else w - 1
    for i in range(top):
        _maj(qc, carries[i], b[i], a[i])
    if cout is not None:
        qc.cx(a[w - 1], cout)
    else:
        qc.cx(a[w - 1], b[w - 1])
        qc.cx(carries[w - 1], b[w - 1])
    for i in reversed(range(top)):
        _uma(qc, carries[i], b[i], a[i])


def mcx_ladder(qc: QuantumCircuit, controls: Wires, target: Any, ancillas: Wires, open_controls: bool = False) -> None:
    """Append ``target ^= AND(controls)`` (of their complements with ``open_controls``) as a
    Toffoli ladder: ``k`` controls use ``k - 2`` clean ``ancillas`` (returned clean) and
    ``2k - 3`` Toffolis, so the circuit stays X, CX, CCX (Qiskit's MCX synthesis without
    ancillas brings in T gates)."""
    k = len(controls)
    if open_controls:
        for c in controls:
            qc.x(c)
    if k == 0:
        qc.x(target)
    elif k == 1:
        qc.cx(controls[0], target)
    elif k == 2:
        qc.ccx(controls[0], controls[1], target)
    else:
        if len(ancillas) < k - 2:
            raise ValueError(f"ancillas: {k} controls need {k - 2} clean ancillas, got {len(ancillas)}")
        chain = [controls[0], *ancillas[: k - 2]]
        steps = [(chain[i], controls[i + 1], chain[i + 1]) for i in range(k - 2)]
        for a, b, t in steps:
            qc.ccx(a, b, t)
        qc.ccx(chain[k - 2], controls[k - 1], target)
        for a, b, t in reversed(steps):
            qc.ccx(a, b, t)
    if open_controls:
        for c in controls:
            qc.x(c)


def _less_than(qc: QuantumCircuit, a: Wires, b: Wires, flag: Any, help_: Any) -> None:
    """``flag ^= [a < b]`` (unsigned, equal widths): the carry of ``~a + b`` by the MAJ ladder, copied, unladdered."""
    w = len(a)
    for q in a:
        qc.x(q)
    carries = [help_, *a]
    for i in range(w):
        _maj(qc, carries[i], b[i], a[i])
    qc.cx(a[w - 1], flag)
    for i in reversed(range(w)):
        # the inverse of MAJ
        qc.ccx(carries[i], b[i], a[i])
        qc.cx(a[i], carries[i])
        qc.cx(a[i], b[i])
    for q in a:
        qc.x(q)


def _load(qc: QuantumCircuit, value: int, wires: Wires, ctrl: Any | None) -> None:
    """XOR the bits of ``value`` into ``wires`` (X gates, or CNOTs from ``ctrl``)."""
    for j, q in enumerate(wires):
        if (value >> j) & 1:
            if ctrl is None:
                qc.x(q)
            else:
                qc.cx(ctrl, q)


def _add_constant(qc: QuantumCircuit, c: int, x: Wires, scratch: Wires, help_: Any, ctrl: Any | None) -> None:
    """``x += c mod 2^w`` (under ``ctrl`` if given): ``scratch`` (>= w wires) and ``help_`` clean."""
    w = len(x)
    c %= 1 << w
    if c == 0:
        return
    t = (c & -c).bit_length() - 1  # trailing zeros: bits below t are untouched
    cs, xs = c >> t, x[t:]
    if len(xs) == 1:
        if ctrl is None:
            qc.x(xs[0])
        else:
            qc.cx(ctrl, xs[0])
        return
    sc = scratch[: len(xs)]
    _load(qc, cs, sc, ctrl)
    ripple_add(qc, sc, xs, help_)
    _load(qc, cs, sc, ctrl)


class _Reversible(Gate):  # type: ignore[misc]  # qiskit ships no type information
    """A gate whose ``definition`` is built on first use by ``_build(qc, wires)``."""

    def __init__(self, name: str, num_qubits: int, params: Sequence[int], label: str | None = None):
        super().__init__(name, num_qubits, list(params), label=label)

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _define(self) -> None:
        qc = QuantumCircuit(self.num_qubits, name=self.name)
        self._build(qc, list(qc.qubits))
        self.definition = qc


# ------------------------------------------------------------------ gates
class AddConstant(_Reversible):
    """``x += c (mod 2^w)`` under ``num_controls`` controls (all 1), ``c`` a classical integer.

    Qubits: ``controls`` (``num_controls``), ``x`` (``width``), clean work: ``scratch``
    (``width``), ``help`` (1), and with two or more controls ``and`` (1, the AND of the controls,
    by one MCX computed and uncomputed: a Toffoli for two controls; from three on, a transpiler
    synthesizes Qiskit's MCX, with T gates, unless the caller ANDs the controls with
    :func:`mcx_ladder` first). The constant is loaded into the scratch by X (no
    control) or CNOTs from the control, added by the ripple-carry adder on the bits from
    ``c``'s lowest set bit up, and unloaded: ``2 (w - t) - 2`` Toffolis, ``t`` the trailing zeros
    of ``c``. A negative ``c`` subtracts (``c mod 2^w``).
    """

    def __init__(self, width: int, constant: int, num_controls: int = 0, label: str | None = None):
        self.width = check_int("width", width, 1)
        self.num_controls = check_int("num_controls", num_controls, 0)
        self.constant = int(constant) % (1 << self.width)
        n = self.num_controls + self.width + self.work_qubits(self.width, self.num_controls)
        super().__init__("add_const", n, [self.width, self.constant, self.num_controls], label)

    @staticmethod
    def work_qubits(width: int, num_controls: int = 0) -> int:
        return width + 1 + (1 if num_controls >= 2 else 0)

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:
        k, w = self.num_controls, self.width
        ctrls, x = q[:k], q[k : k + w]
        scratch, help_ = q[k + w : k + 2 * w], q[k + 2 * w]
        ctrl = None
        if k == 1:
            ctrl = ctrls[0]
        elif k >= 2:
            ctrl = q[k + 2 * w + 1]
            qc.append(MCXGate(k), [*ctrls, ctrl])
        _add_constant(qc, self.constant, x, scratch, help_, ctrl)
        if k >= 2:
            qc.append(MCXGate(k), [*ctrls, ctrl])


class Add(_Reversible):
    """``b += a``: modulo ``2^w``, or with ``carry_out`` into one more qubit (``cout ^= carry``).

    Qubits: ``a`` (``width``, unchanged), ``b`` (``width``), ``cout`` (with ``carry_out``), clean
    work ``help`` (1). With a carry-out this is Qiskit's CDKM adder
    (``adder_ripple_c04(width, kind="half")``, whose qubit order this is); modulo ``2^w`` the
    same ladder without the top carry (:func:`ripple_add`)."""

    def __init__(self, width: int, carry_out: bool = False, label: str | None = None):
        self.width = check_int("width", width, 1)
        self.carry_out = bool(carry_out)
        super().__init__("add", 2 * self.width + 1 + int(self.carry_out), [self.width, int(self.carry_out)], label)

    @staticmethod
    def work_qubits(width: int, carry_out: bool = False) -> int:
        return 1

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:
        w = self.width
        if self.carry_out:
            from qiskit.synthesis import adder_ripple_c04

            qc.compose(adder_ripple_c04(w, kind="half"), q, inplace=True)
        else:
            ripple_add(qc, q[:w], q[w : 2 * w], q[2 * w])


class Subtract(_Reversible):
    """``b -= a`` (the inverse of :class:`Add`): modulo ``2^w``, or with ``borrow_out``
    ``cout ^= [b < a]`` (unsigned, before the subtraction). Qubits as :class:`Add`."""

    def __init__(self, width: int, borrow_out: bool = False, label: str | None = None):
        self.width = check_int("width", width, 1)
        self.borrow_out = bool(borrow_out)
        super().__init__("sub", 2 * self.width + 1 + int(self.borrow_out), [self.width, int(self.borrow_out)], label)

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:
        add = Add(self.width, self.borrow_out).definition
        assert add is not None
        qc.compose(add.inverse(), q, inplace=True)


class Multiply(_Reversible):
    """``p = a * b`` (schoolbook), ``p`` promised ``0`` on input.

    Qubits: ``a`` (``width_a``), ``b`` (``width_b``), both unchanged, ``p`` (``width_a + width_b``),
    clean work: ``scratch`` (``width_a``), ``help`` (1). Row ``j``: Toffoli-copy ``a AND b_j`` into the
    scratch, add it into ``p[j : j + width_a]`` with the carry into ``p[j + width_a]`` (still 0),
    un-copy; row 0 is copied straight into ``p``. ``(width_b - 1)(4 width_a) + width_a`` Toffolis."""

    def __init__(self, width_a: int, width_b: int, label: str | None = None):
        self.width_a = check_int("width_a", width_a, 1)
        self.width_b = check_int("width_b", width_b, 1)
        n = 2 * (self.width_a + self.width_b) + self.work_qubits(self.width_a, self.width_b)
        super().__init__("mul", n, [self.width_a, self.width_b], label)

    @staticmethod
    def work_qubits(width_a: int, width_b: int = 0) -> int:
        return width_a + 1

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:
        wa, wb = self.width_a, self.width_b
        a, b = q[:wa], q[wa : wa + wb]
        p = q[wa + wb : 2 * (wa + wb)]
        scratch, help_ = q[2 * (wa + wb) : 2 * (wa + wb) + wa], q[2 * (wa + wb) + wa]
        _schoolbook(qc, a, b, p, scratch, help_)


def _schoolbook(qc: QuantumCircuit, a: Wires, b: Wires, p: Wires, scratch: Wires, help_: Any) -> None:
    wa = len(a)
    same = a is b
    for j, bj in enumerate(b):
        dest = p[:wa] if j == 0 else scratch[:wa]

        def copy(dest: Wires = dest, bj: Any = bj, j: int = j) -> None:
            for i, ai in enumerate(a):
                if same and i == j:
                    qc.cx(ai, dest[i])
                else:
                    qc.ccx(ai, bj, dest[i])

        copy()
        if j > 0:
            ripple_add(qc, scratch[:wa], p[j : j + wa], help_, cout=p[j + wa])
            copy()


class Square(_Reversible):
    """``p = a^2``, ``p`` promised ``0``: the schoolbook rows of ``a x a`` folded on the diagonal.

    Qubits: ``a`` (``width``, unchanged), ``p`` (``2 width``), clean work: ``scratch`` (``width``),
    ``help`` (1). ``a^2 = sum_j a_j 4^j + sum_j a_j (a mod 2^j) 2^(j+1)``: the diagonal bit by a
    CNOT, then row ``j`` (``j`` Toffoli-copies of ``a_i AND a_j``, ``i < j``) added at bit ``j + 1``
    with the carry into bit ``2j + 1``, still 0 since ``p = (a mod 2^j)^2 < 4^j`` before the row:
    ``2 w (w - 1)`` Toffolis, half of ``Multiply(w, w)``."""

    def __init__(self, width: int, label: str | None = None):
        self.width = check_int("width", width, 1)
        super().__init__("square", 3 * self.width + self.work_qubits(self.width), [self.width], label)

    @staticmethod
    def work_qubits(width: int) -> int:
        return width + 1

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:
        w = self.width
        a, p = q[:w], q[w : 3 * w]
        scratch, help_ = q[3 * w : 4 * w], q[4 * w]
        # a^2 = sum_j a_j 4^j + sum_j a_j (a mod 2^j) 2^(j+1); before row j, p = (a mod 2^j)^2 < 4^j
        qc.cx(a[0], p[0])
        for j in range(1, w):
            qc.cx(a[j], p[2 * j])  # p < 4^j: bit 2j is free
            for i in range(j):
                qc.ccx(a[i], a[j], scratch[i])
            ripple_add(qc, scratch[:j], p[j + 1 : 2 * j + 1], help_, cout=p[2 * j + 1])
            for i in range(j):
                qc.ccx(a[i], a[j], scratch[i])


class Absolute(_Reversible):
    """``x := |x|`` for a signed (two's complement) ``x``, ``sign ^= [x < 0]``.

    Qubits: ``x`` (``width``), ``sign`` (1, promised 0: it becomes the sign), clean work
    (``width + 1``, a controlled increment's). ``-2^(w-1)`` maps to itself (its magnitude
    does not fit): size ``x`` with a spare bit. ``|x| = ~x + 1`` under the sign."""

    def __init__(self, width: int, label: str | None = None):
        self.width = check_int("width", width, 2)
        super().__init__("abs", 2 * self.width + 2, [self.width], label)

    @staticmethod
    def work_qubits(width: int) -> int:
        return width + 1

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:
        w = self.width
        x, sign = q[:w], q[w]
        qc.cx(x[w - 1], sign)
        for xi in x:
            qc.cx(sign, xi)
        _add_constant(qc, 1, x, q[w + 1 : 2 * w + 1], q[2 * w + 1], sign)


class Compare(_Reversible):
    """``flag ^= [a < b]`` between registers (unsigned, or ``signed`` two's complement).

    Qubits: ``a``, ``b`` (``width`` each, unchanged), ``flag`` (1), clean work ``help`` (1). The
    carry of ``~a + b`` by the CDKM MAJ ladder, copied into the flag and unladdered: ``2w``
    Toffolis. Signed: the top bits are flipped around it (``a <_s b`` iff
    ``a ^ 2^(w-1) <_u b ^ 2^(w-1)``)."""

    def __init__(self, width: int, signed: bool = False, label: str | None = None):
        self.width = check_int("width", width, 1)
        self.signed = bool(signed)
        super().__init__("less", 2 * self.width + 2, [self.width, int(self.signed)], label)

    @staticmethod
    def work_qubits(width: int) -> int:
        return 1

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:
        w = self.width
        a, b = q[:w], q[w : 2 * w]
        if self.signed:
            qc.x(a[w - 1])
            qc.x(b[w - 1])
        _less_than(qc, a, b, q[2 * w], q[2 * w + 1])
        if self.signed:
            qc.x(a[w - 1])
            qc.x(b[w - 1])


class CompareConstant(_Reversible):
    """``flag ^= [a < c]`` for a classical ``c`` (unsigned ``0 <= c < 2^w``, or ``signed``
    ``-2^(w-1) <= c < 2^(w-1)``; ``c`` outside the range is clamped, which keeps the answer).

    Qubits: ``a`` (``width``, unchanged), ``flag`` (1), clean work: ``scratch`` (``width``), ``help``
    (1). The constant is loaded into the scratch by X gates and compared as in :class:`Compare`."""

    def __init__(self, width: int, constant: int, signed: bool = False, label: str | None = None):
        self.width = check_int("width", width, 1)
        self.signed = bool(signed)
        lo, hi = (-(1 << (self.width - 1)), 1 << (self.width - 1)) if self.signed else (0, 1 << self.width)
        self.constant = min(max(int(constant), lo), hi)  # c = hi: every a is below (handled in _build)
        super().__init__("less_const", 2 * self.width + 2, [self.width, self.constant, int(self.signed)], label)

    @staticmethod
    def work_qubits(width: int) -> int:
        return width + 1

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:
        w = self.width
        a, flag, scratch, help_ = q[:w], q[w], q[w + 1 : 2 * w + 1], q[2 * w + 1]
        hi = (1 << (w - 1)) if self.signed else (1 << w)
        if self.constant >= hi:  # every representable a is below c
            qc.x(flag)
            return
        c = self.constant % (1 << w)
        if self.signed:
            qc.x(a[w - 1])
            c ^= 1 << (w - 1)
        _load(qc, c, scratch, None)
        _less_than(qc, a, scratch, flag, help_)
        _load(qc, c, scratch, None)
        if self.signed:
            qc.x(a[w - 1])


class Divide(_Reversible):
    """``q = floor(N / d)`` by non-restoring division, ``N`` the dividend held in ``A``.

    Qubits: ``A`` (``width_q + width_d + 1``: ``N`` in it; left holding garbage, the last partial
    remainder), ``d`` (``width_d``, the divisor, unchanged), ``q`` (``width_q``, promised 0), clean
    work: ``ext`` (2), ``help`` (1). Promise: ``1 <= d`` and ``N < d * 2^width_q`` (the quotient
    fits); elsewhere the gate is a permutation computing something unspecified.

    Step ``i = width_q - 1 .. 0`` adds ``-d * 2^i`` where the partial remainder is ``>= 0`` (the
    previous quotient bit is 1; at the first step always) and ``+d * 2^i`` where it is negative,
    on the ``width_d + 2``-bit window ``A[i : i + width_d + 2]`` (the remainder's magnitude stays
    below ``2 d 2^i``, so the window holds it and its sign); the choice is CNOTs from the
    previous quotient bit onto ``d``, its two extension qubits and the carry-in (``-d = ~d + 1``),
    so each step is one ripple addition, ``2 (width_d + 1)`` Toffolis. Quotient bit ``i`` is
    the complement of the window's sign after the step.
    """

    def __init__(self, width_q: int, width_d: int, label: str | None = None):
        self.width_q = check_int("width_q", width_q, 1)
        self.width_d = check_int("width_d", width_d, 1)
        n = (self.width_q + self.width_d + 1) + self.width_d + self.width_q + 3
        super().__init__("div", n, [self.width_q, self.width_d], label)

    @staticmethod
    def work_qubits(width_q: int = 0, width_d: int = 0) -> int:
        return 3

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:
        wq, wd = self.width_q, self.width_d
        na = wq + wd + 1
        A, d, quo = q[:na], q[na : na + wd], q[na + wd : na + wd + wq]
        ext, help_ = q[na + wd + wq : na + wd + wq + 2], q[na + wd + wq + 2]
        operand = [*d, *ext]
        for i in reversed(range(wq)):
            ctrl = None if i == wq - 1 else quo[i + 1]
            _load(qc, (1 << (wd + 2)) - 1, operand, ctrl)
            _load(qc, 1, [help_], ctrl)
            ripple_add(qc, operand, A[i : i + wd + 2], help_)
            _load(qc, 1, [help_], ctrl)
            _load(qc, (1 << (wd + 2)) - 1, operand, ctrl)
            qc.cx(A[i + wd + 1], quo[i])
            qc.x(quo[i])


class SquareRoot(_Reversible):
    """``r = isqrt(X)`` by the non-restoring digit-by-digit algorithm, ``X`` held in ``R``.

    Qubits: ``R`` (``2 width + 1``: the radicand ``X < 4^width`` in it, the top bit 0; left
    holding garbage, the last partial remainder), ``r`` (``width``, promised 0), clean work:
    ``operand`` (``width + 2``), ``help`` (1).

    Step ``k = width - 1 .. 0`` works on the window ``R[2k : 2k + width - k + 2]``: where the
    partial remainder is ``>= 0`` (root bit ``k + 1`` is 1; at the first step always) it
    subtracts ``(r << (k + 1)) + 4^k``, else it adds ``(r << (k + 1)) + 3 * 4^k`` (``r`` the root
    bits found so far); the operand is loaded by CNOTs from the root bits and the previous bit
    (``-t = ~t + 1``), added by one ripple addition, unloaded; root bit ``k`` is the complement
    of the window's sign after the step.
    """

    def __init__(self, width: int, label: str | None = None):
        self.width = check_int("width", width, 1)
        n = (2 * self.width + 1) + self.width + self.work_qubits(self.width)
        super().__init__("isqrt", n, [self.width], label)

    @staticmethod
    def work_qubits(width: int) -> int:
        return width + 3

    def _build(self, qc: QuantumCircuit, q: list[Any]) -> None:
        m = self.width
        nr = 2 * m + 1
        R, r = q[:nr], q[nr : nr + m]
        op, help_ = q[nr + m : nr + m + m + 2], q[nr + 2 * m + 2]
        for k in reversed(range(m)):
            W = m - k + 2
            win = R[2 * k : 2 * k + W]
            c = None if k == m - 1 else r[k + 1]
            ops = op[:W]

            def load(ops: Wires = ops, c: Any = c, k: int = k, W: int = W) -> None:
                # op_0 = not c, op_1 = 1, op_2 = c where no root bit k+1 exists else 0,
                # op_j = r_{k+j-1} ^ c (j >= 3, where that root bit exists), else c; help = c
                if c is None:  # c = 1: subtract 4^k: ~1 + 1
                    for j in range(1, W):
                        qc.x(ops[j])
                    qc.x(help_)
                    return
                qc.x(ops[0])
                qc.cx(c, ops[0])
                qc.x(ops[1])
                for j in range(3, W):
                    src = k + j - 1
                    if src <= m - 1:
                        qc.cx(r[src], ops[j])
                    qc.cx(c, ops[j])
                qc.cx(c, help_)

            load()
            ripple_add(qc, ops, win, help_)
            load()
            qc.cx(win[W - 1], r[k])
            qc.x(r[k])
