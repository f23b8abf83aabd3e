"""Test helpers for the arithmetic oracle: a small ReversibleCost and a basis-state simulator.

``LinearCost``: ``c(d) = c0 + sum_k w_k d_k (mod 2^w)``, computed by controlled constant
additions (each index bit loads its constant into a scratch register with CX gates, Qiskit's
``adder_ripple_c04`` (CDKM) adds it into the cost register, the CX gates unload it); ``valid =
[c(d) < V]`` by a comparison (the carry of ``V + ~c``). ``garbage=True`` leaves a copy of the
first index bit in a work qubit (the contract allows workspace garbage; the oracle must clean it).

``run_basis``: applies a circuit of X, CX, CCX, Z, CZ (after unrolling) to many basis states
at once, returning the output basis states and the phases (+-1): an independent permutation
check that needs no statevector.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from qiskit import QuantumCircuit, QuantumRegister, transpile
from qiskit.synthesis import adder_ripple_c04


class LinearCost:
    def __init__(self, levels: Sequence[int], weights: Sequence[int], c0: int, word_bits: int, valid_below: int,
                 *, scale: float = 0.25, offset: float = 1.0, garbage: bool = False):
        self.levels = tuple(int(v) for v in levels)
        self.index_bits = tuple(max(0, math.ceil(math.log2(v))) if v > 1 else 0 for v in self.levels)
        self.weights = tuple(int(w) for w in weights)
        self.c0 = int(c0)
        self.word_bits = int(word_bits)
        self.fraction_bits = 2
        self.valid_below = int(valid_below)
        self.scale = scale
        self.offset = offset
        self.garbage = garbage

    def raw(self, digits: Sequence[int]) -> int:
        return (self.c0 + sum(w * int(d) for w, d in zip(self.weights, digits, strict=True))) % 2**self.word_bits

    def emulate(self, digits: Sequence[int]) -> int | None:
        c = self.raw(digits)
        return c if c < self.valid_below else None

    def threshold_int(self, y: float) -> int:
        if y == math.inf:
            return 2**self.word_bits
        return int(min(max(math.ceil((y - self.offset) / self.scale), 0), 2**self.word_bits))

    def cost_of_int(self, q: int) -> float:
        return self.offset + self.scale * q

    def float_cost(self, digits: Sequence[int]) -> float:
        c = self.emulate(digits)
        return math.inf if c is None else self.cost_of_int(c)

    def info(self) -> dict[str, Any]:
        return {"kind": "linear test cost", "word_bits": self.word_bits}

    def compute(self) -> QuantumCircuit:
        n = sum(self.index_bits)
        w = self.word_bits
        idx = QuantumRegister(n, "idx")
        cost = QuantumRegister(w, "cost")
        valid = QuantumRegister(1, "valid")
        work = QuantumRegister(w + 2 + (1 if self.garbage else 0), "work")
        qc = QuantumCircuit(idx, cost, valid, work)
        scratch, helper, cout = work[:w], work[w], work[w + 1]
        for i in range(w):
            if (self.c0 >> i) & 1:
                qc.x(cost[i])
        adder = adder_ripple_c04(w, kind="fixed").to_gate()
        off = 0
        for k, b in enumerate(self.index_bits):
            for j in range(b):
                a = (self.weights[k] << j) % 2**w
                ctrl = idx[off + j]
                ones = [scratch[i] for i in range(w) if (a >> i) & 1]
                for s in ones:
                    qc.cx(ctrl, s)
                qc.append(adder, [*scratch, *cost, helper])
                for s in ones:
                    qc.cx(ctrl, s)
            off += b
        # valid = [c < V]: the carry of V + ~c
        v = self.valid_below
        if v >= 2**w:
            qc.x(valid[0])
        else:
            for i in range(w):
                if (v >> i) & 1:
                    qc.x(scratch[i])
            half = adder_ripple_c04(w, kind="half").to_gate()
            qc.x(cost)
            qc.append(half, [*cost, *scratch, cout, helper])
            qc.cx(cout, valid[0])
            qc.append(half.inverse(), [*cost, *scratch, cout, helper])
            qc.x(cost)
            for i in range(w):
                if (v >> i) & 1:
                    qc.x(scratch[i])
        if self.garbage and n:
            qc.cx(idx[0], work[w + 2])
        return qc


_BASIS = ["x", "cx", "ccx", "z", "cz", "h"]


def unrolled(circuit: QuantumCircuit) -> QuantumCircuit:
    return transpile(circuit, basis_gates=_BASIS, optimization_level=0)


def run_basis(circuit: QuantumCircuit, inputs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Apply ``circuit`` (X, CX, CCX, Z, CZ after unrolling) to basis states ``inputs``
    (bool array, shape (k, num_qubits), column i = qubit i). Returns (outputs, phases)."""
    t = unrolled(circuit)
    pos = {q: i for i, q in enumerate(t.qubits)}
    s = np.array(inputs, dtype=bool, copy=True)
    ph = np.ones(s.shape[0], dtype=np.int8)
    for ci in t.data:
        name = ci.operation.name
        q = [pos[x] for x in ci.qubits]
        if name == "x":
            s[:, q[0]] ^= True
        elif name == "cx":
            s[:, q[1]] ^= s[:, q[0]]
        elif name == "ccx":
            s[:, q[2]] ^= s[:, q[0]] & s[:, q[1]]
        elif name == "z":
            ph[s[:, q[0]]] *= -1
        elif name == "cz":
            ph[s[:, q[0]] & s[:, q[1]]] *= -1
        elif name == "barrier":
            continue
        else:
            raise AssertionError(f"not a permutation-and-phase gate: {name}")
    return s, ph


def bits_of(values: np.ndarray, width: int) -> np.ndarray:
    v = np.asarray(values, dtype=np.int64)
    return ((v[:, None] >> np.arange(width)) & 1).astype(bool)


def int_of(bits: np.ndarray) -> np.ndarray:
    return (bits.astype(np.int64) << np.arange(bits.shape[1])).sum(axis=1)


def linear_problem(levels: Sequence[int] = (4, 4), weights: Sequence[int] = (3, 5), c0: int = 1, word_bits: int = 6,
                   valid_below: int = 40, *, perturb: Sequence[float] | None = None, garbage: bool = False) -> Any:
    """A GridProblem with the capability 'arithmetic': its float cost is the LinearCost's
    ``cost_of_int`` of the emulated integer, plus ``perturb[state]`` (to make fixed point and
    float disagree) where given."""
    from qtraj.problems.custom import GridProblem
    from qtraj.space import SearchSpace

    rc = LinearCost(levels, weights, c0, word_bits, valid_below, garbage=garbage)
    space = SearchSpace([np.arange(L, dtype=float) for L in rc.levels], names=[f"d{k}" for k in range(len(levels))])
    strides = space.strides

    def cost(v: np.ndarray) -> float:
        d = [int(round(x)) for x in v]
        base = rc.float_cost(d)
        if perturb is not None and math.isfinite(base):
            base += perturb[int(sum(int(s) * x for s, x in zip(strides, d, strict=True)))]
        return base

    class LinearProblem(GridProblem):
        def __init__(self) -> None:
            super().__init__(cost, space, name="linear-test")
            self.capabilities = self.capabilities | {"arithmetic"}

        def reversible_cost(self, **options: Any) -> Any:
            return rc

    return LinearProblem()
