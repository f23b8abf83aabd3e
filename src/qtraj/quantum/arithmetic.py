r"""The arithmetic threshold oracle: the cost computed reversibly from the index register.

No cost is tabulated. A family that declares the capability ``"arithmetic"`` hands over a
:class:`~qtraj.reversible.ReversibleCost`: a circuit ``U`` of X, CX and CCX gates with

    ``|d>_index |0>_cost |0>_valid |0>_work -> |d> |c(d)> |v(d)> |g(d)>``.

:class:`ArithmeticOracleGate` wraps it, without knowing which family it came from, into

    ``O |d>|t>_thr |0..0> = (-1)^[v(d) and c(d) < t and d used] |d>|t>_thr |0..0>``:

1. **used codes**: for every variable whose levels ``L_k`` are not a power of two, a flag
   ``u_k = [d_k < L_k]`` (the constant ``L_k`` loaded into a scratch register by X gates,
   the carry of ``L_k + ~d_k`` from Qiskit's Cuccaro-Draper-Kutin-Moulton ripple-carry adder (:func:`qiskit.synthesis.adder_ripple_c04`),
   copied out, the adder undone): unused codes are never marked, whatever ``U`` does on them;
2. ``U``;
3. **comparison** ``below = [c < t]``: the carry out of ``t + ~c`` (X on the cost register,
   the ripple-carry adder with carry out; the threshold register has one bit more than the
   cost, ``t`` in ``[0, 2^w]``, and its top bit is folded into ``below`` by one CX, so
   ``t = 2^w`` marks every valid state);
4. **kickback**: phase ``-1`` where ``valid AND below AND u_k ...``: a CZ on the last two of
   those qubits after a Toffoli ladder ANDs the others into clean ancillas (X, CX, CCX and
   one CZ: the only phase gate);
5. the comparison, ``U^dagger`` and the flags undone: every ancilla back to ``|0>`` on
   every basis state (the middle step is diagonal).

**The threshold is a register**, ``thr`` (``word_bits + 1`` qubits, little-endian), not a
parameter of the gate: one compiled iterate serves every round of Dürr–Høyer. Each round's
circuit loads ``t`` with X gates at its start (:func:`load_threshold`) and the iterate
never changes it. :func:`arithmetic_oracle` with an integer threshold gives the oracle with
the load and unload around it, so that it acts on ``|d>|0..0>`` like every other
threshold oracle (the exported part).

Qubits of the gate, in order (:class:`ArithmeticLayout`): the index qubits (bit order of
:mod:`qtraj.reversible.cost`), then ``U``'s cost, valid and work qubits, then ``thr``,
the comparison's carry and helper, the used-code flags, the scratch register and the
ladder's ancillas. :func:`chain_order` gives the order used for matrix product state
simulation (each qubit placed beside those it interacts with).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from qiskit.circuit import ClassicalRegister, Gate, QuantumCircuit, QuantumRegister
from qiskit.synthesis import adder_ripple_c04

from ..problems.base import Problem
from ..reversible.cost import ReversibleCost
from .grover import DiffusionGate, state_preparation
from .layout import IndexLayout, ProductLayout

__all__ = ["ArithmeticLayout", "ArithmeticOracleGate", "ArithmeticIterateGate", "arithmetic_oracle",
           "arithmetic_iterate", "arithmetic_search_circuit", "load_threshold", "check_reversible_cost",
           "chain_order", "ARITHMETIC_BASIS", "arithmetic_cost", "oracle_parts", "flat_oracle"]

#: the gates an exported arithmetic oracle is written in (X, CX, CCX and the kickback's CZ)
ARITHMETIC_BASIS = ("x", "cx", "ccx", "cz")


def arithmetic_cost(problem: Problem, options: Any = None) -> ReversibleCost:
    """``problem.reversible_cost(**options)``, checked; a problem without the capability
    ``"arithmetic"`` is refused in one line with the family's reason (``ValueError``)."""
    opts = dict(options or {})
    if not problem.supports("arithmetic"):
        problem.reversible_cost(**opts)  # the family's own reason (a ValueError)
        raise ValueError(f"oracle 'arithmetic': {problem.name} ({type(problem).__name__}) declares no reversible cost "
                         "(capability 'arithmetic')")
    return check_reversible_cost(problem.reversible_cost(**opts))


def check_reversible_cost(rc: Any) -> ReversibleCost:
    """``rc`` if it is a :class:`~qtraj.reversible.ReversibleCost` with consistent widths, else ``TypeError``/``ValueError``."""
    if not isinstance(rc, ReversibleCost):
        raise TypeError(f"reversible cost: expected a qtraj.reversible.ReversibleCost, got {type(rc).__name__}")
    levels = tuple(int(v) for v in rc.levels)
    bits = tuple(int(b) for b in rc.index_bits)
    if len(levels) != len(bits) or not levels:
        raise ValueError(f"reversible cost: levels {levels} and index_bits {bits} must be non-empty and of one length")
    for L, b in zip(levels, bits, strict=True):
        if L < 1 or (L > 1 and 2**b < L) or b < 0:
            raise ValueError(f"reversible cost: {b} index bits cannot hold {L} levels")
    if int(rc.word_bits) < 1:
        raise ValueError(f"reversible cost: word_bits must be >= 1, got {rc.word_bits}")
    return rc


@dataclass(frozen=True)
class ArithmeticLayout:
    """Where each register of the arithmetic oracle sits among the gate's qubits (positions)."""

    levels: tuple[int, ...]
    index_bits: tuple[int, ...]
    word_bits: int
    num_compute_qubits: int  # U's qubits: index, cost, valid, work
    index: tuple[int, ...]
    cost: tuple[int, ...]
    valid: int
    work: tuple[int, ...]
    threshold: tuple[int, ...]  # word_bits + 1 qubits, little-endian
    carry: int
    helper: int
    flags: tuple[int, ...]  # one per variable whose levels are not a power of two
    flagged: tuple[int, ...]  # which variables those are
    scratch: tuple[int, ...]
    ladder: tuple[int, ...]

    @classmethod
    def of(cls, rc: ReversibleCost, num_compute_qubits: int) -> ArithmeticLayout:
        levels = tuple(int(v) for v in rc.levels)
        bits = tuple(int(b) for b in rc.index_bits)
        w = int(rc.word_bits)
        n = sum(bits)
        if num_compute_qubits < n + w + 1:
            raise ValueError(f"reversible cost: compute() has {num_compute_qubits} qubits, fewer than the "
                             f"{n} index + {w} cost + 1 valid its widths declare")
        flagged = tuple(k for k, (L, b) in enumerate(zip(levels, bits, strict=True)) if b > 0 and L < 2**b)
        pos = num_compute_qubits

        def take(k: int) -> tuple[int, ...]:
            nonlocal pos
            out = tuple(range(pos, pos + k))
            pos += k
            return out

        thr = take(w + 1)
        carry, helper = take(2)
        flags = take(len(flagged))
        scratch = take(max((bits[k] for k in flagged), default=0))
        controls = 2 + len(flagged)
        ladder = take(max(0, controls - 2))
        return cls(levels, bits, w, num_compute_qubits, tuple(range(n)), tuple(range(n, n + w)), n + w,
                   tuple(range(n + w + 1, num_compute_qubits)), thr, carry, helper, flags, flagged, scratch, ladder)

    @property
    def num_qubits(self) -> int:
        return self.num_compute_qubits + len(self.threshold) + 2 + len(self.flags) + len(self.scratch) + len(self.ladder)

    @property
    def num_index_qubits(self) -> int:
        return len(self.index)

    def index_register(self, k: int) -> tuple[int, ...]:
        o = sum(self.index_bits[:k])
        return self.index[o:o + self.index_bits[k]]

    def ancillas(self) -> tuple[int, ...]:
        """Every qubit but the index and the threshold register (all ``|0>`` before and after)."""
        keep = set(self.index) | set(self.threshold)
        return tuple(q for q in range(self.num_qubits) if q not in keep)


def _carry_compare(qc: QuantumCircuit, a: Sequence[Any], b: Sequence[Any], carry: Any, helper: Any) -> None:
    """``carry ^= [a < b]`` (equal widths, ``carry`` and ``helper`` clean): X on ``a``, then the
    ripple-carry adder ``b += ~a`` with carry out ``[b + 2^m - 1 - a >= 2^m]``. Leaves ``b``
    changed and ``a`` complemented; :func:`_carry_compare_inverse` undoes it."""
    m = len(a)
    qc.x(list(a))
    qc.append(adder_ripple_c04(m, kind="half").to_gate(label="b+=~a"), [*a, *b, carry, helper])


def _carry_compare_inverse(qc: QuantumCircuit, a: Sequence[Any], b: Sequence[Any], carry: Any, helper: Any) -> None:
    m = len(a)
    g = adder_ripple_c04(m, kind="half").to_gate(label="b+=~a").inverse()
    qc.append(g, [*a, *b, carry, helper])
    qc.x(list(a))


def _load_constant(qc: QuantumCircuit, reg: Sequence[Any], value: int) -> None:
    for i, q in enumerate(reg):
        if (value >> i) & 1:
            qc.x(q)


def _used_flags(qc: QuantumCircuit, lay: ArithmeticLayout, inverse: bool = False) -> None:
    """``u_k ^= [d_k < L_k]`` for each flagged variable (scratch, carry and helper clean after)."""
    q = qc.qubits
    order = list(zip(lay.flagged, lay.flags, strict=True))
    for k, f in (reversed(order) if inverse else order):
        d = [q[i] for i in lay.index_register(k)]
        s = [q[i] for i in lay.scratch[:len(d)]]
        _load_constant(qc, s, lay.levels[k])
        _carry_compare(qc, d, s, q[lay.carry], q[lay.helper])
        qc.cx(q[lay.carry], q[f])
        _carry_compare_inverse(qc, d, s, q[lay.carry], q[lay.helper])
        _load_constant(qc, s, lay.levels[k])


def _phase_and(qc: QuantumCircuit, controls: Sequence[Any], ladder: Sequence[Any]) -> None:
    """Phase ``-1`` where every qubit of ``controls`` is 1: CCX ladder into ``ladder``, CZ, ladder undone."""
    if len(controls) == 1:
        qc.z(controls[0])
        return
    steps = []
    acc = controls[0]
    for c, anc in zip(controls[1:-1], ladder, strict=False):
        qc.ccx(acc, c, anc)
        steps.append((acc, c, anc))
        acc = anc
    qc.cz(acc, controls[-1])
    for a, c, anc in reversed(steps):
        qc.ccx(a, c, anc)


def oracle_parts(lay: ArithmeticLayout) -> tuple[QuantumCircuit, QuantumCircuit, QuantumCircuit]:
    """``(before, middle, after)`` on the gate's qubits: the oracle is ``before, U, middle, U^dagger, after``
    (the used-code flags; the comparison, the kickback and the comparison undone; the flags undone)."""
    before = QuantumCircuit(lay.num_qubits, name="flags")
    _used_flags(before, lay)
    middle = QuantumCircuit(lay.num_qubits, name="compare")
    q = middle.qubits
    cost = [q[i] for i in lay.cost]
    thr = [q[i] for i in lay.threshold]
    carry, helper = q[lay.carry], q[lay.helper]
    _carry_compare(middle, cost, thr[:-1], carry, helper)
    middle.cx(thr[-1], carry)  # t = 2^w: below for every cost
    _phase_and(middle, [q[lay.valid], *(q[f] for f in lay.flags), carry], [q[i] for i in lay.ladder])
    middle.cx(thr[-1], carry)
    _carry_compare_inverse(middle, cost, thr[:-1], carry, helper)
    after = QuantumCircuit(lay.num_qubits, name="flags†")
    _used_flags(after, lay, inverse=True)
    return before, middle, after


def _oracle_definition(rc: ReversibleCost, U: QuantumCircuit, lay: ArithmeticLayout) -> QuantumCircuit:
    qc = QuantumCircuit(lay.num_qubits, name="arithmetic_oracle")
    compute_qubits = qc.qubits[:lay.num_compute_qubits]
    before, middle, after = oracle_parts(lay)
    u = U.to_gate(label="U")
    qc.compose(before, inplace=True)
    qc.append(u, compute_qubits)
    qc.compose(middle, inplace=True)
    u_dg = u.inverse()
    u_dg.label = "U†"
    qc.append(u_dg, compute_qubits)
    qc.compose(after, inplace=True)
    return qc


class ArithmeticOracleGate(Gate):  # type: ignore[misc]  # qiskit ships no type information
    r"""``|d>|t>_thr|0..0> -> (-1)^[valid(d) and c(d) < t and d used] |d>|t>_thr|0..0>``, as a gate.

    ``rc``: a :class:`~qtraj.reversible.ReversibleCost`. The gate has no parameter: the
    threshold ``t`` is the state of its ``thr`` register (see the module docstring), so one
    gate, and one transpiled circuit, serves every threshold. Qubits as
    :class:`ArithmeticLayout` (:attr:`arith_layout`) numbers them. The definition is built on
    first use. The gate is diagonal and Hermitian: :meth:`inverse` is the gate itself.
    """

    def __init__(self, rc: ReversibleCost, label: str | None = None, *, compute: QuantumCircuit | None = None):
        rc = check_reversible_cost(rc)
        U = rc.compute() if compute is None else compute
        if not isinstance(U, QuantumCircuit):
            raise TypeError(f"reversible cost: compute() must return a QuantumCircuit, got {type(U).__name__}")
        lay = ArithmeticLayout.of(rc, U.num_qubits)
        super().__init__("arithmetic_oracle", lay.num_qubits, [], label=label)
        self.rc = rc
        self.compute_circuit = U
        self.arith_layout = lay

    def _define(self) -> None:
        self.definition = _oracle_definition(self.rc, self.compute_circuit, self.arith_layout)

    def inverse(self, annotated: bool = False) -> ArithmeticOracleGate:
        """``O^dagger = O`` (diagonal, entries +-1): a copy of the gate."""
        return ArithmeticOracleGate(self.rc, label=self.label, compute=self.compute_circuit)


class ArithmeticIterateGate(Gate):  # type: ignore[misc]  # qiskit ships no type information
    r"""The Grover iterate ``G = D O``: :class:`ArithmeticOracleGate` on every qubit, then the
    :class:`~qtraj.quantum.grover.DiffusionGate` on the index qubits only (the threshold and
    the ancillas are untouched by ``D``). No parameter: the threshold is the ``thr`` register."""

    def __init__(self, rc: ReversibleCost, layout: IndexLayout, label: str | None = None, *,
                 oracle: ArithmeticOracleGate | None = None):
        self.oracle = ArithmeticOracleGate(rc) if oracle is None else oracle
        lay = self.oracle.arith_layout
        if layout.num_qubits != lay.num_index_qubits or tuple(r.levels for r in layout.registers) != lay.levels:
            raise ValueError(f"layout: expected the index layout of levels {lay.levels} in {lay.num_index_qubits} qubits")
        super().__init__("arithmetic_iterate", lay.num_qubits, [], label=label)
        self.rc = rc
        self.layout = layout

    def _define(self) -> None:
        qc = QuantumCircuit(self.num_qubits, name="G")
        qc.append(self.oracle, qc.qubits)
        n = self.oracle.arith_layout.num_index_qubits
        qc.append(DiffusionGate(self.layout, label="D"), qc.qubits[:n])
        self.definition = qc


def _registers(lay: ArithmeticLayout, index_layout: IndexLayout | None) -> list[QuantumRegister]:
    """Named registers covering the gate's qubits in order (index registers named as the layout names them)."""
    regs: list[QuantumRegister] = []
    if index_layout is not None:
        regs += [QuantumRegister(r.size, r.name) for r in index_layout.registers if r.size > 0]
    else:
        regs += [QuantumRegister(b, f"d{k}") for k, b in enumerate(lay.index_bits) if b > 0]
    regs.append(QuantumRegister(lay.word_bits, "cost"))
    regs.append(QuantumRegister(1, "valid"))
    if lay.work:
        regs.append(QuantumRegister(len(lay.work), "work"))
    regs.append(QuantumRegister(len(lay.threshold), "thr"))
    rest = lay.num_qubits - (lay.threshold[-1] + 1)
    regs.append(QuantumRegister(rest, "anc"))
    return regs


def load_threshold(qc: QuantumCircuit, lay: ArithmeticLayout, t: int, qubits: Sequence[Any] | None = None) -> None:
    """X gates writing the integer ``t`` into the ``thr`` register (``0 <= t <= 2^word_bits``)."""
    check_threshold_int(lay, t)
    q = list(qc.qubits if qubits is None else qubits)
    _load_constant(qc, [q[i] for i in lay.threshold], int(t))


def check_threshold_int(lay: ArithmeticLayout, t: Any) -> int:
    if isinstance(t, bool) or not isinstance(t, (int, np.integer)):
        raise TypeError(f"threshold: expected an integer t of the cost register, got {t!r}")
    if not 0 <= int(t) <= 2**lay.word_bits:
        raise ValueError(f"threshold: the integer t must lie in [0, 2^{lay.word_bits}] = [0, {2**lay.word_bits}], got {t}")
    return int(t)


def arithmetic_oracle(rc: ReversibleCost, threshold: int | None = None, *,
                      layout: IndexLayout | None = None) -> QuantumCircuit:
    """A circuit holding one :class:`ArithmeticOracleGate` on named registers (the index
    registers of ``layout``, then ``cost``, ``valid``, ``work``, ``thr``, ``anc``).

    With an integer ``threshold`` ``t`` the circuit also loads ``t`` into ``thr`` before the
    gate and unloads it after, so it maps ``|d>|0..0> -> (-1)^[valid and c(d) < t and used] |d>|0..0>``
    (the contract of every threshold oracle; the exported part).
    """
    gate = ArithmeticOracleGate(rc)
    lay = gate.arith_layout
    qc = QuantumCircuit(*_registers(lay, layout), name="arithmetic_oracle")
    if threshold is not None:
        load_threshold(qc, lay, threshold)
    qc.append(gate, qc.qubits)
    if threshold is not None:
        load_threshold(qc, lay, threshold)
    qc.metadata = {"oracle": "arithmetic", "threshold_integer": threshold, "word_bits": lay.word_bits,
                   "threshold_register": list(lay.threshold)}
    return qc


def arithmetic_iterate(rc: ReversibleCost, layout: IndexLayout) -> QuantumCircuit:
    """A circuit holding one :class:`ArithmeticIterateGate` (registers as :func:`arithmetic_oracle`)."""
    gate = ArithmeticIterateGate(rc, layout)
    qc = QuantumCircuit(*_registers(gate.oracle.arith_layout, layout), name="G")
    qc.append(gate, qc.qubits)
    return qc


def arithmetic_search_circuit(rc: ReversibleCost, layout: IndexLayout, threshold: int, rotations: int,
                              iterate: ArithmeticIterateGate | None = None) -> QuantumCircuit:
    """``A`` on the index register, ``t`` loaded into ``thr``, ``rotations`` iterates, the index measured into ``meas``."""
    if rotations < 0:
        raise ValueError(f"rotations: must be >= 0, got {rotations}")
    gate = ArithmeticIterateGate(rc, layout) if iterate is None else iterate
    lay = gate.oracle.arith_layout
    meas = ClassicalRegister(lay.num_index_qubits, "meas")
    qc = QuantumCircuit(*_registers(lay, layout), meas, name=f"search(r={rotations})")
    n = lay.num_index_qubits
    qc.compose(state_preparation(layout), qc.qubits[:n], inplace=True)
    load_threshold(qc, lay, threshold)
    for _ in range(rotations):
        qc.append(gate, qc.qubits)
    qc.measure(qc.qubits[:n], meas)
    return qc


def flat_oracle(oracle: ArithmeticOracleGate, basis: Sequence[str], *, diffusion_layout: IndexLayout | None = None,
                threshold: int | None = None, registers: Sequence[QuantumRegister] | None = None) -> QuantumCircuit:
    """The oracle's gates as one flat circuit: the same gates as its definition, ``U`` and
    ``U^dagger`` flattened to X, CX, CCX by :func:`qtraj.reversible.permutation.compile_permutation`
    (each library gate expanded once: transpiling a million-gate ``U`` takes minutes), the flags,
    the comparison and the kickback transpiled to ``basis`` (small). ``diffusion_layout``: append
    the diffusion (the Grover iterate); ``threshold``: load and unload ``t`` around it;
    ``registers``: the circuit's registers (default one anonymous register)."""
    from qiskit import transpile
    from qiskit.circuit import CircuitInstruction
    from qiskit.circuit.library import CCXGate, CXGate, XGate

    from ..reversible.permutation import compile_permutation

    lay = oracle.arith_layout
    nq = lay.num_qubits
    prog = compile_permutation(oracle.compute_circuit)
    before, middle, after = oracle_parts(lay)
    parts = [before, middle, after]
    if diffusion_layout is not None:
        diff = QuantumCircuit(nq)
        diff.append(DiffusionGate(diffusion_layout), diff.qubits[:lay.num_index_qubits])
        parts.append(diff)
    small = [transpile(c, basis_gates=list(basis), optimization_level=1, seed_transpiler=0) for c in parts]
    qc = QuantumCircuit(*registers) if registers is not None else QuantumCircuit(nq)
    q = qc.qubits
    gates = (XGate(), CXGate(), CCXGate())

    def permutation(ops: Any) -> None:
        for ctrls, vals, t in ops:
            if len(ctrls) > 2 or not all(vals):
                raise ValueError("reversible cost: a multi-controlled X with 3+ or open controls; expected X, CX, CCX")
            qc._append(CircuitInstruction(gates[len(ctrls)], tuple(q[c] for c in ctrls) + (q[t],)))

    if threshold is not None:
        load_threshold(qc, lay, threshold)
    qc.compose(small[0], q, inplace=True)
    permutation(prog.ops)
    after_compute = len(qc.data)  # the widest point: the cost computed, before the comparison
    qc.compose(small[1], q, inplace=True)
    permutation(reversed(prog.ops))  # every op is its own inverse
    qc.compose(small[2], q, inplace=True)
    if diffusion_layout is not None:
        qc.compose(small[3], q, inplace=True)
    if threshold is not None:
        load_threshold(qc, lay, threshold)
    qc.metadata = {"after_compute": after_compute}
    return qc


def chain_order(circuit: QuantumCircuit, kind: str = "spectral") -> list[int]:
    """A linear order of ``circuit``'s qubits for matrix product state simulation.

    Aer's MPS method keeps the qubits on a chain in circuit order and swaps a gate's qubits
    together before applying it, so the cost of a gate grows with the distance of its
    qubits. ``kind="spectral"``: the Fiedler vector of the interaction graph (qubits joined
    by the number of multi-qubit gates between them) orders the qubits, a standard
    relaxation of the minimum linear arrangement that keeps registers which interact often
    side by side; ``"centre"``: each qubit at the mean position of the gates touching it.
    Returns ``order`` with ``order[i]`` the circuit qubit placed at chain position ``i``.
    """
    n = circuit.num_qubits
    pos = {q: i for i, q in enumerate(circuit.qubits)}
    if kind == "centre":
        tsum = np.zeros(n)
        cnt = np.zeros(n)
        for t, ci in enumerate(circuit.data):
            qs = [pos[q] for q in ci.qubits]
            if len(qs) < 2:
                continue
            for i in qs:
                tsum[i] += t
                cnt[i] += 1
        centre = np.where(cnt > 0, tsum / np.maximum(cnt, 1), np.arange(n) * (len(circuit.data) / max(n, 1)))
        return [int(i) for i in np.argsort(centre, kind="stable")]
    if kind != "spectral":
        raise ValueError(f"kind: expected 'spectral' or 'centre', got {kind!r}")
    W = np.zeros((n, n))
    for ci in circuit.data:
        qs = [pos[q] for q in ci.qubits]
        for a in range(len(qs)):
            for b in range(a + 1, len(qs)):
                W[qs[a], qs[b]] += 1.0
                W[qs[b], qs[a]] += 1.0
    used = W.sum(axis=1) > 0
    order: list[int] = []
    idx = np.flatnonzero(used)
    if idx.size > 2:
        Wu = W[np.ix_(idx, idx)]
        L = np.diag(Wu.sum(axis=1)) - Wu
        vals, vecs = np.linalg.eigh(L)
        fiedler = vecs[:, 1] if vals.size > 1 else np.zeros(idx.size)
        if fiedler[0] > 0:  # deterministic orientation: the first qubit towards the left
            fiedler = -fiedler
        order = [int(idx[i]) for i in np.argsort(fiedler, kind="stable")]
    else:
        order = [int(i) for i in idx]
    order += [int(i) for i in np.flatnonzero(~used)]
    return order


def product_layout_of(rc: ReversibleCost, layout: IndexLayout) -> ProductLayout:
    """``layout`` when it is the product layout whose registers match ``rc``'s index bits, else ``ValueError``."""
    if not isinstance(layout, ProductLayout):
        raise ValueError("oracle 'arithmetic': needs the product layout of the whole space (one register per variable); "
                         "a packed subset (Method V) has no reversible cost")
    got = tuple(r.size for r in layout.registers)
    if got != tuple(rc.index_bits) or tuple(r.levels for r in layout.registers) != tuple(rc.levels):
        raise ValueError(f"reversible cost: index bits {tuple(rc.index_bits)} / levels {tuple(rc.levels)} do not match "
                         f"the layout's {got} / {tuple(r.levels for r in layout.registers)}")
    return layout
