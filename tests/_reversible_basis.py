"""Run a family's reversible cost circuit on every index basis state (tests of the arithmetic oracle).

The circuit ``compute()`` of a :class:`qtraj.reversible.ReversibleCost` is a permutation of
basis states; :func:`qtraj.problems._revarith.simulate_basis` runs it on all index states at
once (one Python integer per qubit, bit ``s`` = the qubit in state ``s``), from the exported
``QuantumCircuit`` itself (its X, CX, CCX, MCX gates read back one by one).
"""

from __future__ import annotations

import itertools
from typing import Any

from qtraj.problems._revarith import circuit_ops, read_register, simulate_basis


def run_all_states(rc: Any, *, exported: bool = True) -> tuple[list[tuple[int, ...]], dict[str, list[int]], list[int], int]:
    """``(states, registers, final, num_qubits)``: every digit vector, the circuit's registers by
    name (qubit positions), and the bit-sliced final state. ``exported``: run the gates read back
    from ``compute()``'s ``QuantumCircuit`` (else the builder's gate list, which one test per
    family proves equal to it: building a circuit of 10^5 gates takes seconds). Also checks that
    the inverse (the gates reversed) takes every state back (the oracle's uncomputation)."""
    if exported:
        qc = rc.compute()
        ops, nq = circuit_ops(qc), qc.num_qubits
    else:
        b = rc._build()
        ops, nq = b.ops, b.num_qubits
    regs = {name: list(range(a, a + n)) for name, (a, n) in rc.info()["registers"].items()}
    states = list(itertools.product(*[range(L) for L in rc.levels]))
    inp: dict[int, int] = {}
    off = 0
    for k, m in enumerate(rc.index_bits):
        for j in range(m):
            v = 0
            for s, d in enumerate(states):
                if (d[k] >> j) & 1:
                    v |= 1 << s
            inp[off + j] = v
        off += m
    final = simulate_basis(ops, nq, inp, len(states))
    back = simulate_basis(list(reversed(ops)), nq, dict(enumerate(final)), len(states))
    assert back == [inp.get(q, 0) for q in range(nq)], "U^dagger U is not the identity"
    return states, regs, final, nq


def digits_of(final: list[int], rc: Any, s: int) -> tuple[int, ...]:
    """The digit vector the index register holds in state ``s`` after the circuit."""
    out = []
    off = 0
    for m in rc.index_bits:
        out.append(read_register(final, list(range(off, off + m)), s))
        off += m
    return tuple(out)
