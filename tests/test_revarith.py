"""The reversible fixed-point blocks of qtraj.problems._revarith, on every basis state of small widths.

Each block is checked against integer arithmetic on every input, with every other qubit
(carry, scratch, padding, flags) back to |0>; the bit-sliced simulator is cross-checked once
against a statevector.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from qiskit.quantum_info import Statevector

from qtraj.problems._revarith import (
    RevBuilder,
    circuit_ops,
    inputs_of_values,
    read_register,
    simulate_basis,
)


def _run(b: RevBuilder, loads: list[tuple[list[int], list[int]]]) -> list[int]:
    inp: dict[int, int] = {}
    for reg, vals in loads:
        for q, v in inputs_of_values(reg, vals).items():
            inp[q] = inp.get(q, 0) | v
    return simulate_basis(b.ops, b.num_qubits, inp, len(loads[0][1]))


def _clean(b: RevBuilder, st: list[int], keep: list[list[int]]) -> bool:
    keepset = {q for r in keep for q in r}
    return all(st[q] == 0 for q in range(b.num_qubits) if q not in keepset)


@pytest.mark.parametrize(("na", "nb"), [(1, 1), (3, 3), (2, 4), (1, 3), (4, 4)])
def test_add_and_sub(na: int, nb: int) -> None:
    pairs = list(itertools.product(range(1 << na), range(1 << nb)))
    for sub in (False, True):
        b = RevBuilder()
        A, B = b.reg("a", na), b.reg("b", nb)
        (b.sub if sub else b.add)(B, A)
        st = _run(b, [(A, [p[0] for p in pairs]), (B, [p[1] for p in pairs])])
        for s, (x, y) in enumerate(pairs):
            want = (y - x if sub else y + x) % (1 << nb)
            assert read_register(st, B, s) == want and read_register(st, A, s) == x
        assert _clean(b, st, [A, B])


@pytest.mark.parametrize(("nx", "ny"), [(1, 1), (2, 2), (3, 3), (4, 2)])
def test_sign_of_sum(nx: int, ny: int) -> None:
    pairs = list(itertools.product(range(1 << nx), range(1 << ny)))
    b = RevBuilder()
    X, Y, f = b.reg("x", nx), b.reg("y", ny), b.reg("f", 1)
    b.sign_of_sum(X, Y, f[0])
    st = _run(b, [(X, [p[0] for p in pairs]), (Y, [p[1] for p in pairs])])
    for s, (x, y) in enumerate(pairs):
        top = (((x + y) % (1 << nx)) >> (nx - 1)) & 1
        assert (read_register(st, f, s), read_register(st, X, s), read_register(st, Y, s)) == (top, x, y)
    assert _clean(b, st, [X, Y, f])


@pytest.mark.parametrize(("nx", "ny"), [(1, 1), (3, 3), (4, 2), (3, 1)])
def test_compare_ge(nx: int, ny: int) -> None:
    pairs = list(itertools.product(range(1 << nx), range(1 << ny)))
    b = RevBuilder()
    X, Y, f = b.reg("x", nx), b.reg("y", ny), b.reg("f", 1)
    b.compare_ge(X, Y, f[0])
    st = _run(b, [(X, [p[0] for p in pairs]), (Y, [p[1] for p in pairs])])
    for s, (x, y) in enumerate(pairs):
        assert (read_register(st, f, s), read_register(st, X, s), read_register(st, Y, s)) == (int(x >= y), x, y)
    assert _clean(b, st, [X, Y, f])


@pytest.mark.parametrize("nc", [0, 1, 2])
def test_add_const_under_controls(nc: int) -> None:
    pairs = list(itertools.product(range(1 << nc), range(16)))
    for K in [-9, -1, 0, 1, 2, 3, 5, 8, 12, 15, 16, 23]:
        b = RevBuilder()
        C, B = b.reg("c", nc), b.reg("b", 4)
        b.add_const(B, K, C)
        st = _run(b, [(C, [p[0] for p in pairs]), (B, [p[1] for p in pairs])])
        for s, (c, y) in enumerate(pairs):
            on = c == (1 << nc) - 1
            assert read_register(st, B, s) == (y + (K if on else 0)) % 16
        assert _clean(b, st, [C, B])


@pytest.mark.parametrize("w", [1, 2, 3, 4])
def test_square(w: int) -> None:
    b = RevBuilder()
    A, T = b.reg("a", w), b.reg("t", 2 * w)
    b.square(T, A)
    st = _run(b, [(A, list(range(1 << w)))])
    assert all(read_register(st, T, s) == s * s for s in range(1 << w))
    assert _clean(b, st, [A, T])
    # accumulating into a nonzero target
    b = RevBuilder()
    A, T = b.reg("a", w), b.reg("t", 2 * w + 1)
    b.square(T, A, zero_target=False)
    pairs = list(itertools.product(range(1 << w), range(1 << (2 * w + 1))))
    st = _run(b, [(A, [p[0] for p in pairs]), (T, [p[1] for p in pairs])])
    assert all(read_register(st, T, s) == (y + x * x) % (1 << (2 * w + 1)) for s, (x, y) in enumerate(pairs))


@pytest.mark.parametrize("w", [2, 3, 5])
def test_abs(w: int) -> None:
    b = RevBuilder()
    X = b.reg("x", w)
    b.abs_(X)
    st = _run(b, [(X, list(range(1 << w)))])
    for v in range(1 << w):
        sv = v - (1 << w) if v >= 1 << (w - 1) else v
        if sv == -(1 << (w - 1)):
            continue
        assert read_register(st, X[:-1], v) == abs(sv) and read_register(st, [X[-1]], v) == (sv < 0)


@pytest.mark.parametrize("wr", [1, 2, 3, 4])
def test_isqrt(wr: int) -> None:
    b = RevBuilder()
    R, r = b.reg("R", 2 * wr + 1), b.reg("r", wr)
    b.isqrt(R, r)
    xs = list(range(1 << (2 * wr)))
    st = _run(b, [(R, xs)])
    for s, x in enumerate(xs):
        assert read_register(st, r, s) == math.isqrt(x)
    assert _clean(b, st, [R, r])  # R: the last partial remainder (garbage)


@pytest.mark.parametrize(("wq", "wd"), [(1, 1), (2, 2), (3, 2), (2, 3), (3, 3)])
def test_divide(wq: int, wd: int) -> None:
    b = RevBuilder()
    R, D, q = b.reg("R", wq + wd + 1), b.reg("D", wd), b.reg("q", wq)
    b.divide(R, D, q)
    pairs = [(N, d) for d in range(1, 1 << wd) for N in range(d << wq)]  # every N < D 2^wq
    st = _run(b, [(R, [p[0] for p in pairs]), (D, [p[1] for p in pairs])])
    for s, (N, d) in enumerate(pairs):
        assert (read_register(st, q, s), read_register(st, D, s)) == (N // d, d)
    assert _clean(b, st, [R, D, q])


@pytest.mark.parametrize("m", [1, 2, 3, 4])
def test_flag_interval(m: int) -> None:
    for lo in range(1 << m):
        for hi in range(lo, 1 << m):
            b = RevBuilder()
            d, f = b.reg("d", m), b.reg("f", 1)
            b.flag_interval(d, lo, hi, f[0])
            st = _run(b, [(d, list(range(1 << m)))])
            assert [read_register(st, f, s) for s in range(1 << m)] == [int(lo <= s <= hi) for s in range(1 << m)]


def test_simulator_against_statevector() -> None:
    """The bit-sliced simulator and a statevector agree on a circuit of every gate kind (a 3-control X
    included, as its CCX ladder)."""
    b = RevBuilder()
    R, r, A = b.reg("R", 3), b.reg("r", 1), b.reg("a", 2)
    b.isqrt(R, r)
    b.add(R[:2], A)
    b.x(A[1])
    b.mcx([R[0], R[1], A[1]], r[0])
    qc = b.circuit([("R", 3), ("r", 1), ("a", 2)], "t")
    n = qc.num_qubits
    assert n <= 14 and set(qc.count_ops()) == {"x", "cx", "ccx"}
    inputs = [x | (a << 4) for x in range(4) for a in range(4)]  # R < 4 (the root's domain), every a
    inp: dict[int, int] = {}
    for s, code in enumerate(inputs):
        for q in range(n):
            if (code >> q) & 1:
                inp[q] = inp.get(q, 0) | (1 << s)
    st = simulate_basis(circuit_ops(qc), n, inp, len(inputs))
    for s, code in enumerate(inputs):
        out = Statevector.from_int(code, 2**n).evolve(qc)
        probs = np.abs(out.data) ** 2
        k = int(np.argmax(probs))
        assert probs[k] == pytest.approx(1.0)
        assert k == sum(((st[q] >> s) & 1) << q for q in range(n))


@pytest.mark.parametrize("k", [0, 1, 2, 3, 4, 5])
def test_mcx_ladder(k: int) -> None:
    b = RevBuilder()
    c, t = b.reg("c", k), b.reg("t", 1)
    b.mcx(c, t[0])
    b.mcx_pattern(c, 0b10110 & ((1 << k) - 1), t[0])  # and an open-control pattern on top
    assert all(len(op) <= 3 for op in b.ops)
    st = _run(b, [(c, list(range(1 << k)))])
    pat = 0b10110 & ((1 << k) - 1)
    for s in range(1 << k):
        assert read_register(st, t, s) == int(s == (1 << k) - 1) ^ int(s == pat)
    assert _clean(b, st, [c, t])
    assert b.counts()["toffolis"] == 2 * (max(2 * k - 3, 0) if k >= 3 else (1 if k == 2 else 0))


def test_circuit_ops_refuses_other_gates() -> None:
    from qiskit import QuantumCircuit

    qc = QuantumCircuit(2)
    qc.h(0)
    with pytest.raises(ValueError, match="not X, CX, CCX or MCX"):
        circuit_ops(qc)
