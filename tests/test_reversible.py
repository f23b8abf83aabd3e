"""The reversible arithmetic gates on every basis state of small widths, against Python integers.

Each gate is run through the classical permutation simulator (:mod:`qtraj.reversible.permutation`),
which a few statevector runs prove right on small circuits; the inverse of each gate is
checked to undo it, and clean workspace to come back to 0.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from qiskit import QuantumCircuit, transpile
from qiskit.circuit.library import MCXGate
from qiskit.quantum_info import Operator, Statevector
from qiskit.synthesis import adder_ripple_c04

from qtraj.reversible import (
    Absolute,
    Add,
    AddConstant,
    Compare,
    CompareConstant,
    Divide,
    Multiply,
    Square,
    SquareRoot,
    Subtract,
    compile_permutation,
    simulate,
    simulate_many,
)


def pack(fields: list[tuple[int, int]]) -> int:
    v, off = 0, 0
    for val, w in fields:
        assert 0 <= val < (1 << w), (val, w)
        v |= val << off
        off += w
    return v


def unpack(v: int, widths: list[int]) -> list[int]:
    out = []
    for w in widths:
        out.append(v & ((1 << w) - 1))
        v >>= w
    return out


def circuit_of(gate, inverse: bool = False) -> QuantumCircuit:
    qc = QuantumCircuit(gate.num_qubits)
    qc.append(gate.inverse() if inverse else gate, range(gate.num_qubits))
    return qc


def run(gate, inputs: list[tuple[int, ...]], widths: list[int], inverse: bool = False) -> list[list[int]]:
    assert sum(widths) == gate.num_qubits
    outs = simulate_many(circuit_of(gate, inverse), [pack(list(zip(i, widths, strict=True))) for i in inputs])
    return [unpack(o, widths) for o in outs]


def check_inverse(gate, inputs, widths) -> None:
    """The inverse maps the gate's outputs back to its inputs."""
    outs = run(gate, inputs, widths)
    back = run(gate, [tuple(o) for o in outs], widths, inverse=True)
    assert [tuple(b) for b in back] == [tuple(i) for i in inputs]


def signed(v: int, w: int) -> int:
    return v - (1 << w) if v >> (w - 1) else v


# ------------------------------------------------------------------ the simulator itself
def test_simulator_matches_statevector_on_random_permutation_circuits():
    rng = np.random.default_rng(7)
    n = 6
    for _ in range(4):
        qc = QuantumCircuit(n)
        for _ in range(40):
            kind = rng.integers(4)
            qs = [int(q) for q in rng.permutation(n)]
            if kind == 0:
                qc.x(qs[0])
            elif kind == 1:
                qc.cx(qs[0], qs[1])
            elif kind == 2:
                qc.ccx(qs[0], qs[1], qs[2])
            else:
                qc.append(MCXGate(3, ctrl_state=int(rng.integers(8))), qs[:4])
        U = Operator(qc).data  # column x: the image of basis state x
        assert np.allclose(np.abs(U) ** 2 @ np.ones(1 << n), 1) and np.allclose(np.abs(U).max(axis=0), 1)
        assert simulate_many(qc, range(1 << n)) == [int(np.argmax(np.abs(U[:, x]))) for x in range(1 << n)]


def test_simulator_matches_statevector_on_a_gate():
    # the composed gates go through the same expansion the family circuits use
    g = Divide(2, 2)
    qc = circuit_of(g)
    n = g.num_qubits
    for N, d in [(0, 1), (5, 2), (7, 3), (3, 3), (6, 2)]:
        x = pack([(N, 5), (d, 2), (0, 2), (0, 3)])
        sv = Statevector.from_int(x, 1 << n).evolve(transpile(qc, basis_gates=["x", "cx", "ccx"]))
        assert int(np.argmax(np.abs(sv.data))) == simulate(qc, x)


def test_simulator_refuses_non_permutations():
    qc = QuantumCircuit(2)
    qc.h(0)
    with pytest.raises(ValueError, match="'h'"):
        simulate(qc, 0)
    with pytest.raises(ValueError, match="states"):
        simulate(QuantumCircuit(2), 4)


def test_gates_transpile_to_x_cx_ccx():
    for g in (AddConstant(4, 5, 2), Multiply(2, 3), Square(3), Divide(3, 2), SquareRoot(3), CompareConstant(3, 5, True)):
        t = transpile(circuit_of(g), basis_gates=["x", "cx", "ccx"], optimization_level=0)
        assert set(t.count_ops()) <= {"x", "cx", "ccx"}
        xs = np.random.default_rng(1).integers(0, 1 << g.num_qubits, 200).tolist()
        assert simulate_many(t, xs) == simulate_many(circuit_of(g), xs)


# ------------------------------------------------------------------ addition
@pytest.mark.parametrize("w", [1, 2, 3, 4])
def test_ripple_add_mod_equals_qiskit_cdkm(w):
    mine = circuit_of(Add(w))
    theirs = adder_ripple_c04(w, kind="fixed")  # same qubit order: a, b, help
    states = [pack([(a, w), (b, w), (0, 1)]) for a in range(1 << w) for b in range(1 << w)]
    assert simulate_many(mine, states) == simulate_many(theirs, states)
    ops = compile_permutation(mine).counts()
    assert ops["ccx"] == 2 * w - 2


@pytest.mark.parametrize("w", [1, 2, 3, 4])
@pytest.mark.parametrize("carry", [False, True])
def test_add_and_subtract(w, carry):
    widths = [w, w] + ([1] if carry else []) + [1]
    ins = [(a, b, *([c] if carry else []), 0) for a in range(1 << w) for b in range(1 << w) for c in ((0, 1) if carry else (0,))]
    for i, o in zip(ins, run(Add(w, carry), ins, widths), strict=True):
        a, b = i[0], i[1]
        assert o[0] == a and o[1] == (a + b) % (1 << w) and o[-1] == 0
        if carry:
            assert o[2] == i[2] ^ ((a + b) >> w)
    for i, o in zip(ins, run(Subtract(w, carry), ins, widths), strict=True):
        a, b = i[0], i[1]
        assert o[0] == a and o[1] == (b - a) % (1 << w) and o[-1] == 0
        if carry:
            assert o[2] == i[2] ^ int(b < a)
    check_inverse(Add(w, carry), ins, widths)
    # Subtract undoes Add
    added = [tuple(o) for o in run(Add(w, carry), ins, widths)]
    assert [tuple(o) for o in run(Subtract(w, carry), added, widths)] == ins


@pytest.mark.parametrize("w", [1, 2, 3, 4])
@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_add_constant_every_state(w, k):
    work = AddConstant.work_qubits(w, k)
    for c in list(range(-(1 << w), 1 << w)) + [37, -1000]:
        g = AddConstant(w, c, k)
        widths = [k, w, work] if k else [w, work]
        ins = [((ctl, x, 0) if k else (x, 0)) for ctl in range(1 << k) for x in range(1 << w)]
        for i, o in zip(ins, run(g, ins, widths), strict=True):
            on = (i[0] == (1 << k) - 1) if k else True
            x = i[-2]
            assert o[-2] == ((x + c) % (1 << w) if on else x), (w, k, c, i, o)
            assert o[-1] == 0 and (not k or o[0] == i[0])
        check_inverse(g, ins, widths)


def test_add_constant_toffolis():
    # the ripple runs from the constant's lowest set bit up
    assert compile_permutation(circuit_of(AddConstant(8, 0b0110000, 1))).counts()["ccx"] == 2 * (8 - 4) - 2
    assert compile_permutation(circuit_of(AddConstant(8, 0, 1))).ops == ()
    with pytest.raises(ValueError, match="width"):
        AddConstant(0, 1)
    with pytest.raises(ValueError, match="num_controls"):
        AddConstant(3, 1, -1)


# ------------------------------------------------------------------ products
@pytest.mark.parametrize(("wa", "wb"), [(1, 1), (1, 3), (2, 2), (3, 2), (2, 4), (4, 3)])
def test_multiply_every_state(wa, wb):
    g = Multiply(wa, wb)
    widths = [wa, wb, wa + wb, wa + 1]
    ins = [(a, b, 0, 0) for a in range(1 << wa) for b in range(1 << wb)]
    for i, o in zip(ins, run(g, ins, widths), strict=True):
        assert o == [i[0], i[1], i[0] * i[1], 0]
    check_inverse(g, ins, widths)


@pytest.mark.parametrize("w", [1, 2, 3, 4, 5])
def test_square_every_state(w):
    g = Square(w)
    widths = [w, 2 * w, w + 1]
    ins = [(a, 0, 0) for a in range(1 << w)]
    for i, o in zip(ins, run(g, ins, widths), strict=True):
        assert o == [i[0], i[0] ** 2, 0]
    check_inverse(g, ins, widths)
    assert compile_permutation(circuit_of(g)).counts()["ccx"] == 2 * w * (w - 1)


@pytest.mark.parametrize("w", [2, 3, 4, 5])
def test_absolute_every_state(w):
    g = Absolute(w)
    widths = [w, 1, w + 1]
    ins = [(x, 0, 0) for x in range(1 << w)]
    for i, o in zip(ins, run(g, ins, widths), strict=True):
        s = signed(i[0], w)
        assert o[1] == int(s < 0) and o[2] == 0
        assert o[0] == (abs(s) if s != -(1 << (w - 1)) else i[0])
    check_inverse(g, ins, widths)


# ------------------------------------------------------------------ division and square root
@pytest.mark.parametrize("wq", [1, 2, 3, 4])
@pytest.mark.parametrize("wd", [1, 2, 3, 4])
def test_divide_every_promised_state(wq, wd):
    g = Divide(wq, wd)
    na = wq + wd + 1
    widths = [na, wd, wq, 2, 1]
    ins = [(N, d, 0, 0, 0) for d in range(1, 1 << wd) for N in range(min(d << wq, 1 << na))]
    for i, o in zip(ins, run(g, ins, widths), strict=True):
        assert o[1:] == [i[1], i[0] // i[1], 0, 0], (i, o)
    check_inverse(g, ins, widths)
    # outside the promise it is still a permutation (the inverse undoes it), computing garbage
    rest = [(N, d, 0, 0, 0) for d in range(1 << wd) for N in range(1 << na) if not (d and N < d << wq)]
    check_inverse(g, rest, widths)


@pytest.mark.parametrize("m", [1, 2, 3, 4, 5, 6])
def test_square_root_every_state(m):
    g = SquareRoot(m)
    widths = [2 * m + 1, m, m + 2, 1]
    ins = [(X, 0, 0, 0) for X in range(4**m)]
    for i, o in zip(ins, run(g, ins, widths), strict=True):
        assert o[1:] == [math.isqrt(i[0]), 0, 0], (i, o)
    check_inverse(g, ins, widths)


# ------------------------------------------------------------------ comparison
@pytest.mark.parametrize("w", [1, 2, 3, 4])
@pytest.mark.parametrize("is_signed", [False, True])
def test_compare_every_state(w, is_signed):
    g = Compare(w, is_signed)
    widths = [w, w, 1, 1]
    ins = [(a, b, f, 0) for a in range(1 << w) for b in range(1 << w) for f in (0, 1)]
    val = (lambda v: signed(v, w)) if is_signed else (lambda v: v)
    for i, o in zip(ins, run(g, ins, widths), strict=True):
        assert o == [i[0], i[1], i[2] ^ int(val(i[0]) < val(i[1])), 0]


@pytest.mark.parametrize("w", [1, 2, 3, 4])
@pytest.mark.parametrize("is_signed", [False, True])
def test_compare_constant_every_state(w, is_signed):
    widths = [w, 1, w + 1]
    val = (lambda v: signed(v, w)) if is_signed else (lambda v: v)
    lo = -(1 << (w - 1)) if is_signed else 0
    for c in range(lo - 2, lo + (1 << w) + 2):
        g = CompareConstant(w, c, is_signed)
        ins = [(a, f, 0) for a in range(1 << w) for f in (0, 1)]
        for i, o in zip(ins, run(g, ins, widths), strict=True):
            assert o == [i[0], i[1] ^ int(val(i[0]) < c), 0], (c, i, o)


def test_gate_parameters_distinguish_gates():
    assert AddConstant(4, 3) != AddConstant(4, 5)
    assert AddConstant(4, 3, 1) == AddConstant(4, 3, 1)
    assert list(itertools.chain(Divide(3, 2).params)) == [3, 2]


def test_program_to_circuit_and_inverse():
    g = Divide(2, 2)
    prog = compile_permutation(circuit_of(g))
    flat = prog.to_circuit()
    assert set(flat.count_ops()) <= {"x", "cx", "ccx"}
    xs = list(range(0, 1 << g.num_qubits, 7))
    ys = simulate_many(flat, xs)
    assert ys == simulate_many(prog, xs)
    assert simulate_many(prog.inverse(), ys) == xs


def test_chain_order_shortens_a_scrambled_chain():
    # a ripple-carry ladder on scrambled qubits: the order must bring the partners together
    from qtraj.reversible import chain_order
    from qtraj.reversible.gates import ripple_add

    rng = np.random.default_rng(3)
    n = 13
    perm = [int(x) for x in rng.permutation(n)]
    qc = QuantumCircuit(n)
    ripple_add(qc, [perm[i] for i in range(6)], [perm[6 + i] for i in range(6)], perm[12])
    prog = compile_permutation(qc)

    def span(order):
        pos = {q: i for i, q in enumerate(order)}
        return sum(max(pos[q] for q in (*c, t)) - min(pos[q] for q in (*c, t)) for c, _, t in prog.ops if c)

    order = chain_order(prog)
    assert sorted(order) == list(range(n))
    assert span(order) < span(list(range(n))) / 2
    kept = chain_order(prog, fixed_prefix=3)
    assert kept[:3] == [0, 1, 2] and sorted(kept) == list(range(n))
