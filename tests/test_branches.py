"""The branch simulator (qtraj.quantum.branches) against Qiskit's statevector and Aer.

Random circuits of every gate kind it handles are checked amplitude by amplitude against
``qiskit.quantum_info.Statevector``; the arithmetic oracle's rounds against Aer's statevector
and Grover's rotation formula; Dürr–Høyer on it against brute force.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from qiskit import QuantumCircuit
from qiskit.quantum_info import Statevector

from _reversible import LinearCost, linear_problem
from qtraj.quantum import durr_hoyer
from qtraj.quantum.arithmetic_aer import ArithmeticAerBackend
from qtraj.quantum.branches import ArithmeticBranchBackend, BranchState, compile_branches
from qtraj.quantum.layout import ProductLayout
from qtraj.space import SearchSpace


def _dense(state: BranchState) -> np.ndarray:
    out = np.zeros(2**state.num_qubits, dtype=complex)
    rows = state.rows()
    for row, a in zip(rows, state.amp, strict=True):
        out[int(sum(int(b) << q for q, b in enumerate(row)))] += a
    return out


def _random_circuit(rng: np.random.Generator, n: int, gates: int) -> QuantumCircuit:
    qc = QuantumCircuit(n)
    for _ in range(gates):
        kind = int(rng.integers(11))
        a, b, c = (int(x) for x in rng.permutation(n)[:3])
        t = float(rng.uniform(-np.pi, np.pi))
        if kind == 0:
            qc.x(a)
        elif kind == 1:
            qc.cx(a, b)
        elif kind == 2:
            qc.ccx(a, b, c)
        elif kind == 3:
            qc.h(a)
        elif kind == 4:
            qc.ry(t, a)
        elif kind == 5:
            qc.rz(t, a)
        elif kind == 6:
            qc.cz(a, b)
        elif kind == 7:
            qc.sx(a)
        elif kind == 8:
            qc.u(t, 2 * t, -t, a)
        elif kind == 9:
            qc.p(t, a)
        else:
            qc.mcx([a, b], c, ctrl_state="01")
    return qc


@pytest.mark.parametrize("seed", range(12))
def test_random_circuits_match_the_statevector(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 7))
    qc = _random_circuit(rng, n, 40)
    got = _dense(compile_branches(qc).run(BranchState.zero(n)))
    want = Statevector(qc).data
    assert np.allclose(got, want, atol=1e-12)


def test_cancellations_leave_one_branch_and_measurements_are_refused():
    qc = QuantumCircuit(3)
    qc.h(0)
    qc.cx(0, 1)
    qc.ccx(0, 1, 2)
    qc.ccx(0, 1, 2)
    qc.cx(0, 1)
    qc.h(0)
    st = compile_branches(qc).run(BranchState.zero(3))
    assert st.branches == 1 and abs(st.amp[0]) == pytest.approx(1.0)
    qc.measure_all()
    with pytest.raises(ValueError, match="measure"):
        compile_branches(qc)


def _space(levels):
    return SearchSpace([np.arange(L, dtype=float) for L in levels])


def test_rounds_equal_aer_statevector_and_grovers_rotation():
    levels, rc = (4,), LinearCost((4,), (3,), 1, 3, 7)  # 17 qubits: Aer's statevector is the reference
    space = _space(levels)
    lay = ProductLayout(space)
    br = ArithmeticBranchBackend(rc, lay)
    aer = ArithmeticAerBackend(rc, lay, "statevector", max_parallel_threads=1)
    fixed = np.array([math.inf if (e := rc.emulate([s])) is None else e for s in range(space.size)])
    t = int(np.sort(fixed[np.isfinite(fixed)])[1]) + 1
    marked = fixed < t
    theta = math.asin(math.sqrt(marked.sum() / space.size))
    for r in range(4):
        p = br.probabilities(t, r)
        assert np.allclose(p, aer.probabilities(t, r), atol=1e-10)
        assert p[marked].sum() == pytest.approx(math.sin((2 * r + 1) * theta) ** 2, abs=1e-10)
    assert br.iterates_simulated == 3 and br.info()["ancillas_checked_clean"] == 3


def test_rounds_on_a_wider_cost_match_grovers_rotation_and_never_unused_codes():
    levels = (3, 4)
    rc = LinearCost(levels, (3, 5), 1, 5, 20, garbage=True)
    space = _space(levels)
    lay = ProductLayout(space)
    be = ArithmeticBranchBackend(rc, lay)
    fixed = np.array([math.inf if (e := rc.emulate(space.digits(np.array([s]))[0].tolist())) is None else e
                      for s in range(space.size)])
    codes = lay.code_of_state(np.arange(space.size))
    for t in sorted({int(v) + 1 for v in fixed[np.isfinite(fixed)]})[:4]:
        marked = fixed < t
        theta = math.asin(math.sqrt(marked.sum() / space.size))
        for r in range(3):
            p = be.probabilities(t, r)
            assert p[codes].sum() == pytest.approx(1.0, abs=1e-12)
            pm = p[codes][marked]
            assert pm.sum() == pytest.approx(math.sin((2 * r + 1) * theta) ** 2, abs=1e-10)
            assert np.allclose(pm, pm.mean(), atol=1e-12)
    assert be.max_branches <= 2 * space.size


def test_a_dirty_ancilla_is_caught():
    levels = (3, 4)
    rc = LinearCost(levels, (3, 5), 1, 5, 20)
    be = ArithmeticBranchBackend(rc, ProductLayout(_space(levels)))
    stray = QuantumCircuit(be.num_qubits)
    stray.x(be.num_qubits - 1)
    be._iterate = type(be._iterate)(be.num_qubits, be._iterate.steps + compile_branches(stray).steps,
                                    be._iterate.gates + 1)
    with pytest.raises(RuntimeError, match="not \\|0>"):
        be.probabilities(5, 1)


def test_durr_hoyer_on_branches_finds_the_brute_force_minimum():
    problem = linear_problem((8, 8), (3, 5), 1, 6, 50)
    costs = problem.cost(np.arange(problem.space.size))
    res = durr_hoyer(problem, oracle="arithmetic", backend="branches", rng=2)
    assert res.index == int(np.argmin(costs)) and res.fun == pytest.approx(float(np.min(costs)))
    assert res.info["backend"] == "branches" and "none built" in res.info["cost_table"]
    assert res.nfev == res.info["fixed_point_evals"] <= res.info["rounds"] + 1
    with pytest.raises(ValueError, match="branches"):
        durr_hoyer(problem, oracle="table", backend="branches", rng=2)
