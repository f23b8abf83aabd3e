"""qtraj.quantum.amplification: qiskit-algorithms' Grover on qtraj's oracle and iterate.

The Grover cases are qiskit-algorithms' own tests (test/test_grover.py), with the peer's
``Statevector`` or ``cz`` oracles replaced by qtraj's marking oracle on the same bitstrings;
the expected answers are the peer's.
"""

import copy
import itertools
import math

import numpy as np
import pytest
from qiskit import QuantumCircuit
from qiskit.circuit.library import grover_operator
from qiskit.primitives import StatevectorSampler
from qiskit.quantum_info import Operator

from _basis_states import on_every_code
from qtraj.problems.qubo import QUBOProblem
from qtraj.quantum import (
    amplification_problem,
    grover_iterate,
    grover_iterations,
    marking_cost,
    marking_oracle,
    problem_cost,
    state_preparation,
)
from qtraj.quantum.grover import GroverIterateGate
from qtraj.quantum.layout import ProductLayout

qa = pytest.importorskip("qiskit_algorithms", reason="qiskit-algorithms not installed (pip install qtraj[algorithms])")
Grover = qa.Grover


def _grover(iterations=None, growth_rate=None, **kw):
    return Grover(iterations=iterations, growth_rate=growth_rate, sampler=StatevectorSampler(seed=123), **kw)


def _problem(bits):
    return amplification_problem(marking_cost(bits), 1)


# ------------------------------------------------------------- the marking oracle
@pytest.mark.parametrize("marked", [["011", "110"], ["111"], ["000", "001", "010", "011", "100", "101", "110", "111"]])
def test_marking_oracle_flips_exactly_the_marked_codes(marked):
    oracle = marking_oracle(marked)
    n = 3
    states = on_every_code(oracle, n)
    want = {int(b, 2) for b in marked}
    for x, psi in enumerate(states):
        basis = np.zeros(2**oracle.num_qubits, dtype=complex)
        basis[x] = 1.0  # |x>|0...0>: the value qubits are the high bits
        sign = -1.0 if x in want else 1.0
        np.testing.assert_allclose(psi, sign * basis, atol=1e-9)


def test_marking_cost_on_a_layout_marks_states_of_the_space():
    q = QUBOProblem.random(3, rng=4)
    layout = ProductLayout(q.space)
    c = marking_cost([5, 2], layout=layout)
    marked_states = layout.state_of_code(np.flatnonzero(c.marked(1)))
    assert sorted(marked_states.tolist()) == [2, 5]
    assert marking_cost(["101"], layout=layout).marked(1).nonzero()[0].tolist() == [5]


@pytest.mark.parametrize("args, kw, match", [
    (([],), {}, "at least one"),
    ((["01", "1"],), {}, "one length"),
    ((["01", 1],), {}, "not a mix"),
    (([3],), {}, "num_qubits: required"),
    (([4], 2), {}, r"\[0, 3\]"),
    ((["011"], 2), {}, "does not match"),
    (("011",), {}, "a list of bitstrings"),
])
def test_marking_cost_refuses_bad_input(args, kw, match):
    with pytest.raises(ValueError, match=match):
        marking_cost(*args, **kw)


# ------------------------------------------------------------- the iterate Grover reads
def test_iterate_carries_reflection_qubits_of_the_index_register():
    c = problem_cost(QUBOProblem.random(3, rng=2))
    G = grover_iterate(c, c.q_lo + 1)
    assert G.num_qubits == 3 + c.value_bits
    assert G.reflection_qubits == [0, 1, 2]
    assert copy.copy(G).reflection_qubits == G.copy().reflection_qubits == [0, 1, 2]
    assert GroverIterateGate(c, c.q_lo + 1).reflection_qubits == [0, 1, 2]


def test_amplification_problem_is_good_state_matches_the_brute_force_costs():
    q = QUBOProblem.random(4, rng=3)
    costs = q.cost(np.arange(16))
    y = float(np.sort(costs)[4])  # four states strictly cheaper (ties excluded)
    problem = amplification_problem(q, from_cost=y)
    assert problem.objective_qubits == [0, 1, 2, 3]
    for x in range(16):
        bits = format(x, "04b")
        assert problem.is_good_state(bits) == bool(costs[x] < y), x
        assert problem.post_processing(bits) == x
    # qiskit-algorithms' Grover with its default iterations (growth rate 1.2) finds one
    result = _grover().amplify(problem)
    assert result.oracle_evaluation is True
    assert costs[int(result.top_measurement, 2)] < y
    assert result.assignment == int(result.top_measurement, 2)


def test_amplification_problem_grover_operator_equals_qiskits_on_the_index_qubits():
    problem = _problem(["01"])
    G = problem.grover_operator
    ref = grover_operator(problem.oracle, problem.state_preparation, reflection_qubits=[0, 1])
    assert Operator(G).equiv(Operator(ref))


def test_amplification_problem_refuses_two_thresholds_and_a_wrong_prep():
    c = marking_cost(["01"])
    with pytest.raises(ValueError, match="exactly one"):
        amplification_problem(c, 1, from_cost=0.5)
    with pytest.raises(ValueError, match="exactly one"):
        amplification_problem(c)
    with pytest.raises(ValueError, match="prep: expected 2 qubits"):
        amplification_problem(c, 1, prep=state_preparation(marking_cost(["011"]).layout))
    with pytest.raises(TypeError, match="cost: expected"):
        amplification_problem("01", 1)


# ------------------------------------------------------------- qiskit-algorithms' test_grover.py
@pytest.mark.parametrize("iterations", [[1, 2, 3], None, 2])
def test_iterations_with_good_state(iterations):
    result = _grover(iterations).amplify(_problem(["111"]))
    assert result.top_measurement == "111"


def test_fixed_iterations_without_good_state():
    problem = _problem(["111"])
    problem.is_good_state = None
    result = _grover(iterations=2).amplify(problem)
    assert result.top_measurement == "111"
    assert result.oracle_evaluation is None


@pytest.mark.parametrize("iterations", [[1, 2, 3], None])
def test_iterations_without_good_state(iterations):
    problem = _problem(["111"])
    problem.is_good_state = None
    with pytest.raises(TypeError, match="An is_good_state function is required with the provided oracle"):
        _grover(iterations=iterations).amplify(problem)


def test_iterator():
    def iterator():
        wait, value, count = 3, 1, 0
        while True:
            yield value
            count += 1
            if count % wait == 0:
                value += 1

    result = _grover(iterations=iterator()).amplify(_problem(["111"]))
    assert result.top_measurement == "111"


def test_growth_rate():
    result = _grover(growth_rate=8 / 7).amplify(_problem(["111"]))
    assert result.top_measurement == "111"


def test_max_num_iterations_counts_the_value_qubits_and_grover_iterations_does_not():
    n = 5
    problem = _problem(["1" * n])
    value_qubits = problem.oracle.num_qubits - n
    assert value_qubits == 3
    # the peer's test expects 2**n tries; Grover's cap reads oracle.num_qubits, ancillas included
    result = _grover(iterations=itertools.repeat(0)).amplify(problem)
    assert len(result.iterations) == 2 ** (n + value_qubits)
    # the documented remedy: the tries Grover would make for an ancilla-free oracle on n qubits
    result = _grover(iterations=grover_iterations(problem, itertools.repeat(0))).amplify(problem)
    assert len(result.iterations) == 2**n


def test_max_power():
    result = _grover(growth_rate=10.0).amplify(_problem(["111"]))
    assert len(result.iterations) == 0
    assert grover_iterations(3, growth_rate=10.0) == []


def test_run_circuit_oracle():
    result = _grover().amplify(_problem(["11"]))
    assert result.top_measurement == "11"


def test_construct_circuit():
    problem = _problem(["11"])
    constructed = Grover().construct_circuit(problem, 2, measurement=False)
    expected = QuantumCircuit(problem.oracle.num_qubits)
    expected.compose(problem.state_preparation, inplace=True)  # A on the index qubits
    expected.compose(grover_operator(problem.oracle, problem.state_preparation, reflection_qubits=[0, 1]).power(2),
                     inplace=True)
    assert Operator(constructed).equiv(Operator(expected))


def test_circuit_result():
    problem = _problem(["11"])
    problem.is_good_state = ["00"]  # intentionally wrong, as in the peer's test: every power is run
    result = _grover(iterations=[1, 2, 3, 4]).amplify(problem)
    # one marked state of 4: theta = pi/6, P(marked) = sin^2((2r+1) pi/6) = 1, 1/4, 1/4, 1
    for i, dist in enumerate(result.circuit_results):
        keys, values = zip(*sorted(dist.items()), strict=True)
        if i in (0, 3):
            assert keys == ("11",)
            np.testing.assert_allclose(values, [1], atol=0.2)
        else:
            assert keys == ("00", "01", "10", "11")
            np.testing.assert_allclose(values, [0.25] * 4, atol=0.2)


def test_max_probability():
    result = _grover().amplify(_problem(["11"]))
    assert result.max_probability == pytest.approx(1.0)


def test_oracle_evaluation():
    result = _grover().amplify(_problem(["011"]))
    assert result.oracle_evaluation is True
    assert result.top_measurement == "011"


def test_transpiler():
    from qiskit.transpiler import generate_preset_pass_manager

    pm = generate_preset_pass_manager(optimization_level=1, seed_transpiler=42)
    counts = [0]

    def callback(**kwargs):
        counts[0] = kwargs["count"]

    problem = _problem(["11"])
    Grover(iterations=1, sampler=StatevectorSampler(seed=42), transpiler=pm,
           transpiler_options={"callback": callback}).amplify(problem)
    assert counts[0] > 0


# ------------------------------------------------------------- grover_iterations
def test_grover_iterations_mirror_grovers_forms():
    assert grover_iterations(4, 3) == [3]
    assert grover_iterations(4, [0, 5, 9]) == [0, 5, 9]  # a list: no cap, as Grover
    default = grover_iterations(4)
    cap = math.ceil(2 ** (4 / 2))
    assert default == [int(1.2**k) for k in range(1, 40) if int(1.2**k) <= cap][: len(default)]
    assert max(default) <= cap < int(1.2 ** (len(default) + 1))
    assert grover_iterations(marking_cost(["0101"])) == default
    with pytest.raises(ValueError, match="not both"):
        grover_iterations(4, [1], growth_rate=2.0)
    with pytest.raises(ValueError, match="growth_rate"):
        grover_iterations(4, growth_rate=1.0)
