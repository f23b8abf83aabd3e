"""The arithmetic threshold oracle (qtraj.quantum.arithmetic) and its Dürr–Høyer runs on Aer.

Every check is against integer arithmetic written independently of the circuits (the
LinearCost's formula), on every basis state of the index and threshold registers.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import qtraj
from _reversible import LinearCost, bits_of, int_of, linear_problem, run_basis
from qtraj.quantum import QuantumOptions, durr_hoyer
from qtraj.quantum.arithmetic import (
    ArithmeticOracleGate,
    arithmetic_oracle,
    arithmetic_search_circuit,
)
from qtraj.quantum.arithmetic_aer import ArithmeticAerBackend
from qtraj.quantum.layout import ProductLayout
from qtraj.space import SearchSpace

CASES = [
    # levels, weights, c0, word bits, valid below, garbage
    ((3, 4), (3, 5), 1, 5, 20, True),
    ((4, 4), (7, 2), 0, 5, 32, False),  # every state valid (V = 2^w)
    ((3, 3, 2), (1, 4, 9), 2, 5, 17, True),
    ((5,), (6,), 3, 5, 25, False),
]


def _digits(code: int, bits: tuple[int, ...]) -> list[int]:
    out, off = [], 0
    for b in bits:
        out.append((code >> off) & ((1 << b) - 1))
        off += b
    return out


@pytest.mark.parametrize("case", CASES)
def test_the_test_cost_circuit_computes_its_formula(case):
    """The helper's U writes c0 + sum w_k d_k (mod 2^w) and valid = [c < V] on every code."""
    levels, weights, c0, w, V, garbage = case
    rc = LinearCost(levels, weights, c0, w, V, garbage=garbage)
    U = rc.compute()
    n = sum(rc.index_bits)
    codes = np.arange(2**n)
    inp = np.zeros((codes.size, U.num_qubits), bool)
    inp[:, :n] = bits_of(codes, n)
    out, ph = run_basis(U, inp)
    assert np.all(ph == 1)
    assert np.array_equal(out[:, :n], inp[:, :n])
    for row, code in zip(out, codes, strict=True):
        d = _digits(int(code), rc.index_bits)
        c = (c0 + sum(wk * dk for wk, dk in zip(weights, d, strict=True))) % 2**w
        assert int_of(row[None, n:n + w])[0] == c
        assert bool(row[n + w]) == (c < V)


@pytest.mark.parametrize("case", CASES)
def test_oracle_marks_exactly_valid_used_codes_below_every_threshold(case):
    """Every (index code, threshold t in [0, 2^w]) with every ancilla |0>: phase -1 exactly where the
    code is used, the state valid and its cost below t; every qubit returns to its input."""
    levels, weights, c0, w, V, garbage = case
    rc = LinearCost(levels, weights, c0, w, V, garbage=garbage)
    gate = ArithmeticOracleGate(rc)
    lay = gate.arith_layout
    qc = arithmetic_oracle(rc)
    n = sum(rc.index_bits)
    C, T = (a.ravel() for a in np.meshgrid(np.arange(2**n), np.arange(2**w + 1), indexing="ij"))
    inp = np.zeros((C.size, qc.num_qubits), bool)
    inp[:, list(lay.index)] = bits_of(C, n)
    inp[:, list(lay.threshold)] = bits_of(T, w + 1)
    out, ph = run_basis(qc, inp)
    assert np.array_equal(out, inp)  # index, threshold unchanged; cost, valid, work, flags, ladder back to 0
    expect = []
    for code, t in zip(C, T, strict=True):
        d = _digits(int(code), rc.index_bits)
        used = all(dk < L for dk, L in zip(d, levels, strict=True))
        c = (c0 + sum(wk * dk for wk, dk in zip(weights, d, strict=True))) % 2**w
        expect.append(used and c < V and c < t)
    assert np.array_equal(ph == -1, np.array(expect))
    assert 0 < sum(expect) < C.size


def test_oracle_with_a_loaded_threshold_keeps_the_contract_of_every_oracle():
    """arithmetic_oracle(rc, t) loads and unloads t: |x>|0..0> -> (-1)^[marked] |x>|0..0>."""
    rc = LinearCost((3, 4), (3, 5), 1, 5, 20, garbage=True)
    for t in (0, 9, 32):
        qc = arithmetic_oracle(rc, t)
        n = sum(rc.index_bits)
        codes = np.arange(2**n)
        inp = np.zeros((codes.size, qc.num_qubits), bool)
        inp[:, :n] = bits_of(codes, n)
        out, ph = run_basis(qc, inp)
        assert np.array_equal(out, inp)
        for code, p in zip(codes, ph, strict=True):
            d = _digits(int(code), rc.index_bits)
            e = rc.emulate(d) if d[0] < 3 else None
            assert (p == -1) == (e is not None and e < t)


def test_threshold_register_range_is_checked():
    rc = LinearCost((3, 4), (3, 5), 1, 5, 20)
    with pytest.raises(ValueError, match=r"\[0, 2\^5\]"):
        arithmetic_oracle(rc, 33)
    with pytest.raises(TypeError, match="integer"):
        arithmetic_oracle(rc, 1.5)


def _space(levels):
    return SearchSpace([np.arange(L, dtype=float) for L in levels])


@pytest.mark.parametrize("method", ["matrix_product_state", "statevector"])
def test_search_distribution_is_grovers_rotation(method):
    """A G^r |0> on Aer measures a marked state with probability sin^2((2r+1) theta), uniformly
    among the marked (BBHT), and never an unused code."""
    if method == "matrix_product_state":
        levels, rc = (3, 4), LinearCost((3, 4), (3, 5), 1, 5, 20)
    else:  # 17 qubits
        levels, rc = (4,), LinearCost((4,), (3,), 1, 3, 7)
    space = _space(levels)
    lay = ProductLayout(space)
    be = ArithmeticAerBackend(rc, lay, method, max_parallel_threads=1)
    assert be.method == method
    fixed = np.array([math.inf if (e := rc.emulate(space.digits(np.array([s]))[0].tolist())) is None else e
                      for s in range(space.size)])
    t = int(np.sort(fixed[np.isfinite(fixed)])[1]) + 1  # marks 2 or more states
    marked = fixed < t
    theta = math.asin(math.sqrt(marked.sum() / space.size))
    codes = lay.code_of_state(np.arange(space.size))
    for r in range(3):
        p = be.probabilities(t, r)
        assert p.sum() == pytest.approx(1.0)
        assert p[codes].sum() == pytest.approx(1.0, abs=1e-9)  # unused codes never measured
        pm = p[codes][marked]
        assert pm.sum() == pytest.approx(math.sin((2 * r + 1) * theta) ** 2, abs=1e-9)
        assert np.allclose(pm, pm.mean(), atol=1e-9)
    if method == "matrix_product_state":
        assert 1 <= be.max_bond_dimension <= be.max_bond_after_compute <= space.size


def test_search_circuit_exports_the_same_gates():
    """The one-shot search circuit (prep, threshold load, iterates, measure) is well formed."""
    rc = LinearCost((3, 4), (3, 5), 1, 5, 20)
    lay = ProductLayout(_space((3, 4)))
    qc = arithmetic_search_circuit(rc, lay, 9, 2)
    assert qc.num_clbits == 4 and qc.count_ops()["arithmetic_iterate"] == 2


def _brute_force(problem):
    costs = problem.cost(np.arange(problem.space.size))
    return int(np.argmin(costs)), float(np.min(costs))


class _Counting(LinearCost):
    calls = 0

    def emulate(self, digits):
        type(self).calls += 1
        return super().emulate(digits)


def test_durr_hoyer_on_mps_finds_the_minimum_and_evaluates_only_what_it_measures():
    problem = linear_problem((4, 4), (3, 5), 1, 6, 40)
    res = durr_hoyer(problem, oracle="arithmetic", backend="aer", aer_method="matrix_product_state", rng=3)
    best, fun = _brute_force(problem)
    assert res.index == best and res.fun == pytest.approx(fun)
    assert res.info["aer_method"] == "matrix_product_state" and res.info["oracle"] == "arithmetic"
    assert res.nfev == res.info["fixed_point_evals"] == res.info["fixed_point_ranking"]["candidates"]
    assert res.nfev <= res.info["rounds"] + 1
    assert "none built" in res.info["cost_table"]
    assert 1 <= res.info["max_bond_dimension"] <= 16


def test_nfev_counts_the_candidates_never_n():
    """On 32 states with a short budget, every emulation is one distinct measured state."""
    problem = linear_problem((8, 4), (3, 5), 1, 6, 50)
    rc = _Counting((8, 4), (3, 5), 1, 6, 50)
    problem.reversible_cost = lambda **kw: rc
    _Counting.calls = 0
    res = durr_hoyer(problem, oracle="arithmetic", backend="aer", budget=6, rng=5)
    assert res.nfev == _Counting.calls == res.info["fixed_point_ranking"]["candidates"]
    assert res.nfev <= res.info["rounds"] + 1 < problem.space.size
    assert res.info["aer_method_auto"] and res.info["aer_method"] == "matrix_product_state"


def test_fixed_point_disagreement_is_reported_and_the_float_best_returned():
    """Float costs perturbed so that the fixed-point minimum is not the float minimum: the
    result says so and answers with the float-best measured candidate."""
    levels = (4, 4)
    rc = LinearCost(levels, (3, 5), 1, 6, 40)
    space = _space(levels)
    fixed = np.array([rc.emulate(space.digits(np.array([s]))[0].tolist()) for s in range(space.size)], dtype=float)
    perturb = np.zeros(space.size)
    perturb[int(np.argmin(fixed))] = 100.0  # the fixed-point best is the float worst
    problem = linear_problem(levels, (3, 5), 1, 6, 40, perturb=perturb)
    res = durr_hoyer(problem, oracle="arithmetic", backend="aer", rng=2)
    rk = res.info["fixed_point_ranking"]
    assert rk["fixed_point_best"] == int(np.argmin(fixed)) and not rk["agree_on_best"]
    assert rk["discordant_pairs"] >= 1 and "disagree" in res.message
    assert res.index == rk["float_best"] != rk["fixed_point_best"]


def test_refusals_are_one_line():
    with pytest.raises(ValueError, match="arithmetic") as e:
        qtraj.solve("paper-moon", "durr-hoyer", oracle="arithmetic")
    assert "\n" not in str(e.value)
    problem = linear_problem()
    with pytest.raises(ValueError, match="backend 'aer'"):
        durr_hoyer(problem, oracle="arithmetic", backend="ideal")
    with pytest.raises(ValueError, match="aer_method"):
        durr_hoyer(problem, oracle="table", aer_method="matrix_product_state")
    with pytest.raises(ValueError, match="aer_method"):
        durr_hoyer(problem, oracle="arithmetic", aer_method="density")


def test_options_record_equals_keywords_and_strategy_is_an_alias():
    problem = linear_problem()
    a = durr_hoyer(problem, backend="ideal", strategy="table", lam=1.5, rng=4)
    b = durr_hoyer(problem, options=QuantumOptions(backend="ideal", oracle="table", lam=1.5), rng=4)
    c = qtraj.solve(problem, "durr-hoyer", backend="ideal", oracle="table", lam=1.5, rng=4)
    assert a.index == b.index == c.index and a.oracle_calls == b.oracle_calls == c.oracle_calls
    with pytest.raises(TypeError, match="both"):
        durr_hoyer(problem, options=QuantumOptions(backend="ideal"), lam=2.0)
    with pytest.raises(ValueError, match="older name"):
        durr_hoyer(problem, strategy="table", oracle="separable")
    with pytest.raises(ValueError, match="oracle"):
        QuantumOptions(oracle="fancy")
    r = qtraj.solve(problem, "quantum-random", n_samples=8, options=QuantumOptions(backend="ideal"), rng=1)
    assert r.info["subset_size"] == 8


def test_every_threshold_of_a_run_reuses_one_iterate():
    """The iterate has no parameter: thresholds differ only in the X gates of the round's start."""
    rc = LinearCost((3, 4), (3, 5), 1, 5, 20)
    be = ArithmeticAerBackend(rc, ProductLayout(_space((3, 4))), "matrix_product_state", max_parallel_threads=1)
    assert not be._iterate.parameters
    for t in itertools.islice(range(0, 33, 8), 3):
        be.probabilities(t, 1)
    assert be.aer_runs == 3 and be.iterates_simulated == 3


@pytest.mark.parametrize("fmt", ["qasm2"])
def test_exported_oracle_read_back_marks_every_basis_state_as_specified(tmp_path, fmt):
    """The exported file holds X, CX, CCX and CZ only; read back, it maps |x>|0..0> to
    (-1)^[used, valid, c(x) < t] |x>|0..0> on every index code; its layout names the registers."""
    import json

    from qtraj.quantum.qasm import export, load_qasm

    problem = linear_problem((3, 4), (3, 5), 1, 5, 20)
    rc = problem.reversible_cost()
    path = tmp_path / "a.qasm"
    y = 3.0
    text, rec = export(problem, "oracle", y, oracle="arithmetic", fmt=fmt, path=path)
    assert json.loads(path.with_suffix(".json").read_text()) == rec
    qc = load_qasm(path.read_text(), fmt)
    assert set(qc.count_ops()) <= {"x", "cx", "ccx", "cz"}
    t = rc.threshold_int(y)
    assert rec["threshold_integer"] == t
    n = sum(rc.index_bits)
    assert sorted(q for v in rec["variables"] for q in v["qubits"]) == list(range(n))
    codes = np.arange(2**n)
    inp = np.zeros((codes.size, qc.num_qubits), bool)
    inp[:, :n] = bits_of(codes, n)
    out, ph = run_basis(qc, inp)
    assert np.array_equal(out, inp)
    marked = []
    for code in codes:
        d = _digits(int(code), rc.index_bits)
        e = rc.emulate(d) if d[0] < 3 else None
        marked.append(e is not None and e < t)
    assert np.array_equal(ph == -1, np.array(marked))
    assert rec["marked"]["count"] == sum(marked) and 0 < sum(marked) < 12


def test_cli_refuses_the_moon_and_misplaced_flags_in_one_line(capsys):
    from qtraj.cli import main

    assert main(["solve", "paper-moon", "--method", "durr-hoyer", "--oracle", "arithmetic"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "arithmetic" in err
    assert main(["solve", "pwl-small", "--levels", "3", "--method", "durr-hoyer", "--aer-method", "matrix_product_state",
                 "--backend", "ideal"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "aer_method" in err
