"""qtraj.optimization: DurrHoyerOptimizer on qiskit-optimization's own test programs.

The programs are those of qiskit-optimization's test/algorithms/test_grover_optimizer.py,
test/algorithms/test_min_eigen_optimizer.py and test/converters/test_converters.py, solved
with the same ``solve(qp)`` call. The expected optimum comes from qiskit-optimization's exact
solver (``MinimumEigenOptimizer(NumPyMinimumEigensolver())``, as the peer's own tests do) and
from a brute force over the program's own variables, which must agree.
"""

import itertools
import warnings

import numpy as np
import pytest

pytest.importorskip("qiskit_optimization", reason="qiskit-optimization not installed (pip install qtraj[optimization])")

with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)  # docplex / qiskit-optimization chatter on import
    from docplex.mp.model import Model
    from qiskit_optimization import QiskitOptimizationError, QuadraticProgram
    from qiskit_optimization.algorithms import MinimumEigenOptimizer, OptimizationResultStatus
    from qiskit_optimization.converters import (
        InequalityToEquality,
        IntegerToBinary,
        LinearEqualityToPenalty,
        MaximizeToMinimize,
        QuadraticProgramToQubo,
    )
    from qiskit_optimization.minimum_eigensolvers import NumPyMinimumEigensolver
    from qiskit_optimization.translators import from_docplex_mp
    from qiskit_optimization.utils import algorithm_globals

from qtraj.optimization import DurrHoyerOptimizationResult, DurrHoyerOptimizer

SUCCESS = OptimizationResultStatus.SUCCESS


# ------------------------------------------------------------------ the programs
def _docplex(build):
    model = Model()
    build(model)
    return from_docplex_mp(model)


def int_zero():
    def b(m):
        x0, x1 = m.binary_var(name="x0"), m.binary_var(name="x1")
        m.minimize(0 * x0 + 0 * x1)
    return _docplex(b)


def int_simple(maximize=False):
    def b(m):
        x0, x1 = m.binary_var(name="x0"), m.binary_var(name="x1")
        (m.maximize if maximize else m.minimize)(-x0 + 2 * x1)
    return _docplex(b)


def paper_example():  # https://arxiv.org/abs/1912.04088
    def b(m):
        x0, x1, x2 = (m.binary_var(name=f"x{i}") for i in range(3))
        m.minimize(-x0 + 2 * x1 - 3 * x2 - 2 * x0 * x2 - 1 * x1 * x2)
    return _docplex(b)


def bit_ordering():
    def b(m):
        x, y = m.binary_var("x"), m.binary_var("y")
        m.minimize(x - 2 * y)
    return _docplex(b)


def samples_program(maximize=False):
    op = QuadraticProgram()
    op.integer_var(0, 3, "x")
    op.binary_var("y")
    if maximize:
        op.maximize(linear={"x": 1, "y": 2})
        op.linear_constraint(linear={"x": 1, "y": 1}, sense="<=", rhs=1, name="xy")
    else:
        op.minimize(linear={"x": 1, "y": 2})
        op.linear_constraint(linear={"x": 1, "y": 1}, sense=">=", rhs=1, name="xy")
    return op


def min_eigen_converter_list():
    op = QuadraticProgram()
    op.integer_var(0, 3, "x")
    op.binary_var("y")
    op.maximize(linear={"x": 1, "y": 2})
    op.linear_constraint(linear={"x": 1, "y": 1}, sense="LE", rhs=3, name="xy_leq")
    return op


def op_ip1():  # test/algorithms/resources/op_ip1.lp
    op = QuadraticProgram("op_ip1")
    op.integer_var(0, 4, "x0")
    op.integer_var(0, 4, "x1")
    op.minimize(linear={"x0": 2, "x1": 2}, quadratic={("x0", "x0"): 2, ("x1", "x1"): 0.5, ("x0", "x1"): 0.5})
    op.linear_constraint(linear={"x0": 1, "x1": 1}, sense="EQ", rhs=2, name="constraint")
    return op


def auto_penalty_program():
    op = QuadraticProgram()
    op.binary_var("x")
    op.binary_var("y")
    op.binary_var("z")
    op.minimize(constant=3, linear={"x": 1}, quadratic={("x", "y"): 2})
    op.linear_constraint(linear={"x": 1, "y": 1, "z": 1}, sense="EQ", rhs=2, name="xyz_eq")
    return op


def penalty_1e5():
    return LinearEqualityToPenalty(penalty=1e5).convert(auto_penalty_program())


def penalty_auto():
    return LinearEqualityToPenalty().convert(auto_penalty_program())


PROGRAMS = {
    "gas_int_zero": int_zero, "gas_int_simple": int_simple, "gas_int_simple_maximize": lambda: int_simple(True),
    "gas_int_paper_example": paper_example, "gas_bit_ordering": bit_ordering, "gas_samples": samples_program,
    "mes_samples_maximize": lambda: samples_program(True), "mes_converter_list": min_eigen_converter_list,
    "mes_op_ip1": op_ip1, "conv_auto_penalty_1e5": penalty_1e5, "conv_auto_penalty_auto": penalty_auto,
    "conv_auto_penalty_constrained": auto_penalty_program,
}


# ------------------------------------------------------------------ the expected optimum
def brute_force(problem):
    """The optimal value and every optimal x over the program's own (binary, integer) variables."""
    domains = [range(int(v.lowerbound), int(v.upperbound) + 1) for v in problem.variables]
    sense = problem.objective.sense.value
    best, arg = np.inf, []
    for x in itertools.product(*domains):
        x = np.array(x, dtype=float)
        if not problem.is_feasible(x):
            continue
        f = sense * problem.objective.evaluate(x)
        if f < best - 1e-9:
            best, arg = f, [x]
        elif abs(f - best) <= 1e-9:
            arg.append(x)
    return sense * best, arg


def expected(problem):
    fval, xs = brute_force(problem)
    exact = MinimumEigenOptimizer(NumPyMinimumEigensolver()).solve(problem)
    assert exact.fval == pytest.approx(fval)  # the two independent answers agree
    return fval, xs


def check_optimum(problem, result):
    fval, xs = expected(problem)
    assert isinstance(result, DurrHoyerOptimizationResult)
    assert result.fval == pytest.approx(fval)
    assert any(np.allclose(result.x, x) for x in xs), (result.x, xs)
    assert result.status == SUCCESS
    assert result.fval == pytest.approx(problem.objective.evaluate(result.x))
    # as GroverOptimizer's: the minimization QUBO's value, signed back to the program's sense
    assert result.fval == pytest.approx(problem.objective.sense.value * result.intermediate_fval)


def _aer_sampler_v2():
    from qiskit.transpiler import generate_preset_pass_manager
    from qiskit_aer import AerSimulator
    from qiskit_aer.primitives import SamplerV2

    return SamplerV2(seed=123), generate_preset_pass_manager(optimization_level=1, target=AerSimulator().target)


# ------------------------------------------------------------------ the tests
@pytest.mark.parametrize("name", list(PROGRAMS))
def test_the_peers_programs_give_the_expected_optimum(name):
    problem = PROGRAMS[name]()
    check_optimum(problem, DurrHoyerOptimizer(sampler="ideal", seed=1).solve(problem))


#: on Aer (gate-level circuits; a few seconds each on 2 shared cores): the samples and the
#: penalty-1e5 programs have their own tests below
ON_AER = ["gas_int_simple_maximize", "gas_int_paper_example", "mes_converter_list"]


@pytest.mark.parametrize("name", ON_AER)
def test_the_peers_programs_on_aer(name):
    problem = PROGRAMS[name]()
    check_optimum(problem, DurrHoyerOptimizer(sampler="aer", seed=1).solve(problem))


@pytest.mark.parametrize("name", ["gas_int_simple"])
def test_a_qiskit_sampler_v2_with_a_pass_manager_as_in_the_peers_tests(name):
    sampler, pm = _aer_sampler_v2()
    problem = PROGRAMS[name]()
    result = DurrHoyerOptimizer(6, num_iterations=8, sampler=sampler, pass_manager=pm, seed=2).solve(problem)
    check_optimum(problem, result)
    assert result.search_result.circuits_run > 0


def test_statevector_sampler_without_a_pass_manager():
    from qiskit.primitives import StatevectorSampler

    problem = int_simple()
    check_optimum(problem, DurrHoyerOptimizer(sampler=StatevectorSampler(seed=5), seed=5).solve(problem))


def test_converter_list():
    problem = int_simple(maximize=True)
    converters = [InequalityToEquality(), IntegerToBinary(), LinearEqualityToPenalty(), MaximizeToMinimize()]
    check_optimum(problem, DurrHoyerOptimizer(4, converters=converters, sampler="ideal", seed=3).solve(problem))
    check_optimum(problem, DurrHoyerOptimizer(converters=QuadraticProgramToQubo(), sampler="ideal", seed=3).solve(problem))
    with pytest.raises(TypeError):
        DurrHoyerOptimizer(4, converters=[QuadraticProgramToQubo(), "invalid converter"])


def test_samples_and_raw_samples():
    problem = samples_program()
    result = DurrHoyerOptimizer(8, sampler="aer", seed=2).solve(problem)
    opt, _ = expected(problem)
    assert sum(s.probability for s in result.samples) == pytest.approx(1)
    assert sum(s.probability for s in result.raw_samples) == pytest.approx(1)
    assert min(s.fval for s in result.samples if s.status == SUCCESS) == pytest.approx(opt)
    assert min(s.fval for s in result.raw_samples) == pytest.approx(opt)
    assert all(s.status == SUCCESS for s in result.raw_samples)
    np.testing.assert_array_almost_equal(result.x, result.samples[0].x)
    assert result.fval == pytest.approx(result.samples[0].fval)
    assert result.status == result.samples[0].status
    assert result.fval == pytest.approx(result.raw_samples[0].fval)
    np.testing.assert_array_almost_equal([1, 0, 0, 0, 0], result.raw_samples[0].x)  # the peer's QUBO answer
    # every sample is a state the run accepted: its QUBO value is what the converted program gives
    qubo = QuadraticProgramToQubo().convert(problem)
    for s in result.raw_samples:
        assert s.fval == pytest.approx(qubo.objective.evaluate(s.x))


def test_the_penalty_1e5_qubo_stays_within_the_value_qubit_cap():
    problem = penalty_1e5()
    result = DurrHoyerOptimizer(sampler="aer", seed=4).solve(problem)
    check_optimum(problem, result)
    assert result.n_input_qubits == 3
    assert result.n_output_qubits <= 7  # the separable oracle at resolution 1 would need 21
    assert result.search_result.info["quantization"]["strategy"] == "table"
    # a constrained program with the peer's penalty, converted here: the same optimum
    constrained = auto_penalty_program()
    check_optimum(constrained, DurrHoyerOptimizer(penalty=1e5, sampler="aer", seed=4).solve(constrained))


def test_integer_programs_are_converted_and_mapped_back():
    problem = op_ip1()
    result = DurrHoyerOptimizer(sampler="ideal", seed=0).solve(problem)
    check_optimum(problem, result)
    assert len(result.x) == 2 and [v.name for v in result.variables] == ["x0", "x1"]
    assert result.n_input_qubits == 6  # two integers in [0, 4]: 3 binaries each


def test_seed_makes_runs_repeatable_and_algorithm_globals_seeds_the_default():
    problem = paper_example()
    a = DurrHoyerOptimizer(sampler="ideal", seed=11).solve(problem)
    b = DurrHoyerOptimizer(sampler="ideal", seed=11).solve(problem)
    assert a.search_result.history == b.search_result.history
    algorithm_globals.random_seed = 7
    c = DurrHoyerOptimizer(sampler="ideal").solve(problem)
    algorithm_globals.random_seed = 7
    d = DurrHoyerOptimizer(sampler="ideal").solve(problem)
    assert c.search_result.seed == d.search_result.seed is not None
    assert c.search_result.history == d.search_result.history


def test_refusals():
    op = QuadraticProgram()
    op.continuous_var(0, 1, "c")
    op.minimize(linear={"c": 1})
    with pytest.raises(QiskitOptimizationError, match="Incompatible"):
        DurrHoyerOptimizer(sampler="ideal").solve(op)
    with pytest.raises(TypeError, match="QuadraticProgram"):
        DurrHoyerOptimizer(sampler="ideal").solve("qp")
    with pytest.raises(ValueError, match="not both"):
        DurrHoyerOptimizer(4, max_value_bits=5)
    with pytest.raises(ValueError, match="num_value_qubits"):
        DurrHoyerOptimizer(0)
    with pytest.raises(TypeError, match="seed"):
        DurrHoyerOptimizer(seed="one")
    with pytest.raises(ValueError, match="strategy"):
        DurrHoyerOptimizer(strategy="fast")
    with pytest.raises(ValueError, match="backend"):
        DurrHoyerOptimizer(sampler="nowhere", seed=1).solve(paper_example())
