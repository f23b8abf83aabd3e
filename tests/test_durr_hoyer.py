"""Dürr–Høyer on Aer and on the ideal backend, against brute force."""

import math

import numpy as np
import pytest
from qiskit import transpile
from qiskit_aer import AerSimulator
from scipy.stats import chisquare

import qtraj
from qtraj.problems.qubo import QUBOProblem
from qtraj.quantum import dh_budget, problem_cost, search_circuit
from qtraj.quantum.samplers import AerBackend, IdealBackend


def small():
    # 4 x 8 heights, 2 free nodes: 32 states on 5 index qubits, table oracle
    return qtraj.get_problem("paper-A", levels=[4, 8], nodes=2)


def test_budget_formula():
    assert dh_budget(2825761) == pytest.approx(22.5 * math.sqrt(2825761) + 1.4 * math.log2(2825761) ** 2)
    assert dh_budget(1) == 0


def test_aer_finds_true_minimum_9_of_10():
    prob = small()
    truth = qtraj.exhaustive(prob)
    found = 0
    for seed in range(10):
        r = qtraj.durr_hoyer(prob, backend="aer", rng=seed, strategy="table", max_value_bits=6)
        assert r.info["backend"] == "aer" and r.circuits_run == r.shots > 0
        assert r.oracle_calls >= dh_budget(32)  # ran until the paper's stopping rule
        found += r.index == truth.index
    assert found >= 9


def test_aer_separable_finds_true_minimum():
    prob = QUBOProblem.random(5, rng=3)
    truth = qtraj.exhaustive(prob)
    hits = sum(qtraj.durr_hoyer(prob, backend="aer", rng=s, strategy="separable").index == truth.index for s in range(5))
    assert hits >= 4


def test_ideal_full_paper_a_19_of_20():
    prob = qtraj.get_problem("paper-A")
    truth = qtraj.exhaustive(prob)
    found = 0
    calls = []
    for seed in range(20):
        r = qtraj.durr_hoyer(prob, backend="ideal", rng=seed)
        found += r.index == truth.index
        calls.append(r.oracle_calls)
        assert r.info["N"] == 2825761 and r.nfev == 2825761 + r.circuits_run + 1  # the tabulated costs, then one a round
    assert found >= 19
    assert min(calls) >= dh_budget(2825761)


def test_ideal_and_aer_sample_the_same_distribution():
    prob = small()
    cost = problem_cost(prob, strategy="table", max_value_bits=6)
    codes = cost.layout.valid_codes()
    states = cost.layout.state_of_code(codes)
    q = cost.q_of_codes(codes)
    ideal = IdealBackend(states, q.astype(float))
    aer = AerBackend(cost)
    q_y = int(np.sort(np.unique(q))[3])  # a few states marked
    for r in (1, 2):
        # exact probabilities of the ideal model
        p_mark = ideal.success_probability(q_y, r)
        t = ideal.marked_count(q_y)
        N = states.size
        probs = np.where(q < q_y, p_mark / t, (1 - p_mark) / (N - t))
        # Aer: the real circuit, 4000 shots
        qc = transpile(search_circuit(cost, q_y, r), AerSimulator(), optimization_level=1)
        counts = AerSimulator().run(qc, shots=4000, seed_simulator=7).result().get_counts()
        obs_aer = np.array([counts.get(format(c, f"0{cost.layout.num_qubits}b"), 0) for c in codes])
        assert obs_aer.sum() == 4000  # nothing outside the valid codes
        # ideal backend: 4000 draws
        gen = np.random.default_rng(11)
        draws = [ideal.sample(q_y, r, gen) for _ in range(4000)]
        obs_ideal = np.array([draws.count(s) for s in states])
        for obs in (obs_aer, obs_ideal):
            keep = probs > 0
            assert chisquare(obs[keep], 4000 * probs[keep]).pvalue > 1e-4
        # and the one-shot AerBackend used by Dürr–Høyer returns valid states with the same odds
        hits = sum(aer.sample(q_y, r, gen) in set(states[q < q_y]) for _ in range(200))
        assert abs(hits / 200 - p_mark) < 4 * math.sqrt(p_mark * (1 - p_mark) / 200) + 0.02


def test_same_seed_same_result_on_every_backend():
    prob = small()
    for be in ("ideal", "aer"):
        a = qtraj.durr_hoyer(prob, backend=be, rng=5, strategy="table", max_value_bits=6)
        b = qtraj.durr_hoyer(prob, backend=be, rng=5, strategy="table", max_value_bits=6)
        assert a.index == b.index and a.oracle_calls == b.oracle_calls and a.history == b.history


def test_counts_and_threshold_history():
    prob = small()
    r = qtraj.durr_hoyer(prob, backend="ideal", rng=1, strategy="table", max_value_bits=6)
    th = [h["threshold"] for h in r.history]
    assert all(b < a for a, b in zip(th, th[1:], strict=False))  # thresholds strictly decrease
    assert r.history[-1]["oracle_calls"] == r.info["oracle_calls_to_final_minimum"] <= r.oracle_calls
    assert r.method == "durr-hoyer" and r.shots == r.circuits_run


def test_quantum_random_and_hybrid():
    prob = qtraj.get_problem("paper-A")
    v = qtraj.quantum_random(prob, 5000, backend="ideal", rng=2)
    assert v.info["N"] == 5000 and v.info["layout"] == "packed"
    # Method V finds the best of its subset (checked by brute force over the same subset)
    subset = prob.space.sample(5000, np.random.default_rng(2))
    assert v.info["found_true_minimum"]
    assert v.fun == pytest.approx(min(prob.cost(subset)), rel=1e-9)
    h = qtraj.quantum_hybrid(prob, backend="ideal", rng=2)
    # Example F's refined windows (4 x 4 x 20 x 20), cut to the grid's bounds [0, 2] around Method V's state
    window = [sum(1 for j in range(-50, 51) if -0.1 - 1e-12 <= j * hk < 0.1 - 1e-12 and -1e-12 <= c + j * hk <= 2 + 1e-12)
              for c, hk in zip(h.history[0]["x"], (0.05, 0.05, 0.01, 0.01), strict=True)]
    assert h.history[1]["levels"] == window and h.history[1]["N"] == int(np.prod(window)) <= 6400
    assert h.fun <= v.fun and h.oracle_calls == h.history[0]["oracle_calls"] + h.history[1]["oracle_calls"]


def test_refuses_circuits_too_large_for_memory():
    with pytest.raises(MemoryError, match=r"GiB"):
        qtraj.durr_hoyer(qtraj.get_problem("paper-A"), backend="aer", rng=0, strategy="table", max_value_bits=12)


def test_user_supplied_qiskit_sampler():
    from qiskit_aer.primitives import SamplerV2

    prob = small()
    r = qtraj.durr_hoyer(prob, backend=SamplerV2(seed=3), rng=4, strategy="table", max_value_bits=6)
    assert r.circuits_run > 0 and np.isfinite(r.fun)


def test_bad_parameters():
    with pytest.raises(ValueError, match="lam"):
        qtraj.durr_hoyer(small(), lam=1.0)
    with pytest.raises(ValueError, match="backend"):
        qtraj.durr_hoyer(small(), backend="quantum-annealer")


@pytest.mark.parametrize("name, overrides", [("paper-moon", {"levels": 5}), ("paper-G", {"levels": 6, "nodes": 2}),
                                             ("paper-D3", {"levels": 7})])
def test_every_method_applies_to_every_problem(name, overrides):
    prob = qtraj.get_problem(name, **overrides)
    truth = qtraj.exhaustive(prob)
    assert qtraj.durr_hoyer(prob, backend="ideal", rng=0).index == truth.index
    for method in ("random", "hybrid", "quantum-random", "quantum-hybrid"):
        kw = {"rng": 0}
        if method.startswith("quantum"):
            kw["backend"] = "ideal"
        r = qtraj.solve(prob, method, **kw)
        assert r.method == method and np.isfinite(r.fun) and r.objective_name == prob.objective_name
        # the exhaustive optimum of the coarse grid is a bound for the samples-only methods
        if method in ("random", "quantum-random"):
            assert r.fun >= truth.fun - 1e-12
