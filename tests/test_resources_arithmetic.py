"""Resources of the arithmetic oracle counted from its circuit: a small hand-written ReversibleCost (a linear
cost from Qiskit's CDKM ripple-carry adder synthesis) built into the threshold oracle, checked on every basis state by an
independent bit-level simulator, counted exactly as the export transpiles it, and set beside the cost model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from qiskit import QuantumCircuit, QuantumRegister, transpile
from qiskit.synthesis import adder_ripple_c04

import qtraj
from qtraj.problems.base import Problem
from qtraj.quantum.counts import arithmetic_oracle_circuit
from qtraj.reversible import ReversibleCost
from qtraj.reversible.model import ArithmeticModel, toff_compare, toff_linear
from qtraj.space import SearchSpace

LEVELS = (4, 4)
WEIGHTS = (3, 5)
C0 = 2
WORD = 5  # costs 2 .. 2 + 9 + 15 = 26 < 32


class _LinearCost:
    """``c(d) = C0 + sum_k w_k d_k`` by controlled constant additions (CX loads, CDKM adder, CX unloads); valid = 1."""

    levels = LEVELS
    index_bits = (2, 2)
    word_bits = WORD
    fraction_bits = 0

    def emulate(self, digits):
        return C0 + sum(w * int(d) for w, d in zip(WEIGHTS, digits, strict=True))

    def threshold_int(self, y):
        return int(min(max(math.ceil(y), 0), 2**WORD))

    def cost_of_int(self, q):
        return float(q)

    def info(self):
        return {"kind": "linear test cost (CDKM ripple-carry adders)", "word_bits": WORD}

    def compute(self):
        idx, cost, valid = QuantumRegister(4, "idx"), QuantumRegister(WORD, "cost"), QuantumRegister(1, "valid")
        scratch, helper = QuantumRegister(WORD, "scratch"), QuantumRegister(1, "helper")
        qc = QuantumCircuit(idx, cost, valid, scratch, helper)
        for i in range(WORD):
            if (C0 >> i) & 1:
                qc.x(cost[i])
        adder = adder_ripple_c04(WORD, kind="fixed").to_gate()  # Cuccaro-Draper-Kutin-Moulton
        for k, w in enumerate(WEIGHTS):
            for j in range(2):
                a, ctrl = (w << j) % 2**WORD, idx[2 * k + j]
                ones = [scratch[i] for i in range(WORD) if (a >> i) & 1]
                for s in ones:
                    qc.cx(ctrl, s)
                qc.append(adder, [*scratch, *cost, helper[0]])
                for s in ones:
                    qc.cx(ctrl, s)
        qc.x(valid[0])
        return qc


class _LinearModel(ArithmeticModel):
    family = "linear test cost"
    construction = "the linear form by controlled constant additions, compared with the threshold, uncomputed"

    def float_cost(self, digits):
        return float(_LinearCost().emulate(digits))

    def separated(self, best_two, f, best_cost):
        return True  # integer arithmetic: exact at any width

    def ranges(self, best_cost):
        return float(2**WORD - 1)

    def toffolis(self, w, f, n):
        total = 2 * toff_linear(n, w) + 2 * toff_compare(w)
        return total, {"linear form": 2 * toff_linear(n, w), "compare": 2 * toff_compare(w)}, 2 * w + 3


class _LinearProblem(Problem):
    capabilities = frozenset({"arithmetic"})
    exhaustive_rate = 1e5

    def __init__(self, build: bool = True):
        super().__init__("linear", SearchSpace([np.arange(4.0), np.arange(4.0)], names=["a", "b"]))
        self.build = build

    def cost_values(self, values):
        v = np.asarray(values, dtype=float)
        return C0 + v @ np.asarray(WEIGHTS, dtype=float)

    def with_space(self, space, name=None):
        return _LinearProblem(self.build)

    def reversible_cost(self, **options):
        if not self.build:
            raise ValueError("linear: this instance builds no circuit (test)")
        return _LinearCost()

    def arithmetic_model(self):
        return _LinearModel()


def _basis_run(circuit, inputs):
    """Apply a circuit of X, CX, CCX, CZ to basis states (bool rows, column i = qubit i): outputs and phases."""
    t = transpile(circuit, basis_gates=["x", "cx", "ccx", "cz"], optimization_level=0)
    pos = {q: i for i, q in enumerate(t.qubits)}
    s = np.array(inputs, dtype=bool, copy=True)
    phase = np.ones(len(s))
    for inst in t.data:
        q = [pos[b] for b in inst.qubits]
        name = inst.operation.name
        if name == "x":
            s[:, q[0]] ^= True
        elif name == "cx":
            s[:, q[1]] ^= s[:, q[0]]
        elif name == "ccx":
            s[:, q[2]] ^= s[:, q[0]] & s[:, q[1]]
        elif name == "cz":
            phase[s[:, q[0]] & s[:, q[1]]] *= -1
        else:
            raise AssertionError(f"gate {name} outside X, CX, CCX, CZ")
    return s, phase


def test_the_test_cost_is_a_reversible_cost_on_every_basis_state():
    rc = _LinearCost()
    assert isinstance(rc, ReversibleCost)
    U = rc.compute()
    rows = []
    for d in range(16):
        x = np.zeros(U.num_qubits, dtype=bool)
        x[:4] = [(d >> i) & 1 for i in range(4)]
        rows.append(x)
    out, ph = _basis_run(U, np.array(rows))
    for d in range(16):
        digits = (d & 3, d >> 2)
        c = sum(int(b) << i for i, b in enumerate(out[d, 4:4 + WORD]))
        assert c == rc.emulate(digits) == C0 + 3 * digits[0] + 5 * digits[1]
        assert out[d, 4 + WORD] and not out[d, 5 + WORD:].any() and ph[d] == 1


def test_oracle_marks_exactly_the_states_below_the_threshold_and_cleans_every_ancilla():
    rc = _LinearCost()
    circ = arithmetic_oracle_circuit(rc)
    k = rc.compute().num_qubits
    rows, want = [], []
    for t in (0, 3, 10, 17, 26, 27, 2**WORD):
        for d in range(16):
            x = np.zeros(circ.num_qubits, dtype=bool)
            x[:4] = [(d >> i) & 1 for i in range(4)]
            x[k:k + WORD + 1] = [(t >> i) & 1 for i in range(WORD + 1)]  # the threshold register follows U's qubits
            rows.append(x)
            want.append(-1.0 if rc.emulate((d & 3, d >> 2)) < t else 1.0)
    rows = np.array(rows)
    out, ph = _basis_run(circ, rows)
    assert np.array_equal(out, rows)  # every ancilla back to |0>, index and threshold unchanged
    assert np.array_equal(ph, want)
    assert 0 < sum(w < 0 for w in want) < len(want)


def test_resources_count_exactly_the_built_circuit_and_the_model_within_a_factor():
    p = _LinearProblem()
    calls = {"mean_calls_to_find": 3.0, "mean_calls_spent": 30.0, "mean_rounds": 4.0}
    est = qtraj.estimate_resources(p, "arithmetic", classical=0.01, calls=calls)
    o = est.oracles["arithmetic"]
    assert o.available and o.source == "circuit"
    t = transpile(arithmetic_oracle_circuit(_LinearCost()), basis_gates=["x", "cx", "ccx", "cz"], optimization_level=1,
                  seed_transpiler=0)
    ops = t.count_ops()
    c = o.details["circuit"]
    assert c["ccx"] == ops["ccx"] == o.oracle["toffolis"] > 0
    assert c["cx"] == ops["cx"] and c["cz"] == ops["cz"] == 1 and c["x"] == ops.get("x", 0)
    assert o.oracle["cx"] == ops["cx"] + ops["cz"] and o.oracle["depth"] == c["depth"] == t.depth()
    assert c["qubits"] == t.num_qubits == o.qubits["total"]
    assert c["t_count_as_written"] == 7 * ops["ccx"]
    # per run: the measured calls times the iterate (oracle + diffusion), the rounds times the preparation
    assert o.per_run["spent"]["toffolis"] == pytest.approx(30 * o.per_call["toffolis"] + 4 * 0)
    assert o.per_call["toffolis"] == ops["ccx"] + max(0, 4 - 2)  # the diffusion's multi-controlled Z: n - 2 ANDs
    # the model at the circuit's width: CDKM's two Toffolis per bit against the model's one (Gidney 2018)
    mv = o.details["model_vs_circuit"]
    assert mv["model_toffolis_at_circuit_width"] == 2 * toff_linear(4, WORD) + 2 * toff_compare(WORD)
    assert 1.0 <= mv["circuit_over_model_toffolis"] <= 3.0
    assert "counted from the circuit" in "\n".join(est.lines())


def test_the_model_where_the_circuit_is_not_built():
    calls = {"mean_calls_to_find": 3.0, "mean_calls_spent": 30.0, "mean_rounds": 4.0}
    for p, kw, why in ((_LinearProblem(), {"max_circuit_toffolis": 0}, "not built: the model prices"),
                       (_LinearProblem(build=False), {}, "builds no circuit")):
        o = qtraj.estimate_resources(p, "arithmetic", classical=0.01, calls=calls, **kw).oracles["arithmetic"]
        assert o.available and o.source == "cost model" and why in o.details["circuit"]
        assert o.oracle["toffolis"] == 2 * toff_linear(4, o.details["word_bits"]) + 2 * toff_compare(o.details["word_bits"])
