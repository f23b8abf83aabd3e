"""Resource estimates: the formulas against transpiled circuits, the T count against exact Clifford+T
compilation, the arithmetic model's precision, the fault-tolerant model, the command line."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from qiskit import QuantumCircuit
from qiskit.quantum_info import Operator
from qiskit.synthesis import gridsynth_rz

import qtraj
from qtraj.cli import main
from qtraj.estimation import (
    arithmetic_oracle,
    cost_against_n,
    crossover,
    estimate_resources,
    measure_classical,
)
from qtraj.estimation.classical_time import distinct_two, finalists
from qtraj.problems.moon.model import NO_ARITHMETIC
from qtraj.quantum import grover_iterate, problem_cost, resources, table_cost, threshold_oracle
from qtraj.quantum.counts import (
    _circuit_block,
    _exact_chain,
    _generic_chain,
    _layout_blocks,
    _transpile0,
    arithmetic_precision,
    oracle_counts,
    prep_counts,
)
from qtraj.quantum.ft_model import FaultTolerantModel, rotation_class, t_per_rotation
from qtraj.quantum.layout import ProductLayout

#: small instances of every oracle family (preset, overrides, strategy)
SMALL = [
    ("paper-A", {"levels": (4, 3, 2, 2)}, "table"),
    ("paper-G", {"levels": 6, "nodes": 2}, "table"),
    ("paper-moon", {"levels": 5}, "table"),
    ("pwl-small", {}, "separable"),
    ("pwl-small", {"levels": 5}, "separable"),
]
FIELDS = ("cx", "rz_arbitrary", "rz_t", "rz_clifford", "sx", "x", "depth", "rotation_depth", "t_depth")


def _counts_of(circ):
    t = _transpile0(circ)
    return t, _circuit_block(t, range(t.num_qubits)).counts


@pytest.mark.parametrize("name,over,family", SMALL)
def test_formula_counts_equal_the_transpiled_circuit(name, over, family):
    """Oracle and Grover iterate: every count and the depth of the formula equal the circuit's."""
    p = qtraj.get_problem(name, **over)
    cost = problem_cost(p, strategy=family)
    q_y = cost.q_lo + 1
    model = oracle_counts(p, family, cost=cost, threshold=q_y)
    assert model.source == "exact" and model.qubits == cost.layout.num_qubits + cost.value_bits
    for circ, formula in ((threshold_oracle(cost, q_y), model.oracle()), (grover_iterate(cost, q_y), model.iterate())):
        t, got = _counts_of(circ)
        assert {f: getattr(formula, f) for f in FIELDS} == {f: getattr(got, f) for f in FIELDS}
        assert formula.ops() == dict(t.count_ops())
        assert formula.depth == t.depth()
        assert formula.rz == t.count_ops()["rz"]
    # qtraj's own resource count (optimization level 1) merges single-qubit gates only: same CNOTs
    assert resources(grover_iterate(cost, q_y)).ops["cx"] == model.iterate().cx


def test_closed_forms_of_the_skeleton():
    """The inverse QFT's and the H layer's counts in the module docstring."""
    from qtraj.quantum.counts import _qft_blocks

    for m in range(2, 9):
        inv, fwd = _qft_blocks(m, range(m))
        c = inv.counts
        assert c.cx == m * (m - 1) + 3 * (m // 2) == fwd.counts.cx
        assert c.rz == 3 * m * (m - 1) // 2 + 2 * m
        assert c.rz_t == 3 * (m - 1) and c.rz_arbitrary == 3 * (m - 1) * (m - 2) // 2 and c.rz_clifford == 2 * m
        assert c.sx == m


def test_generic_chain_is_every_parity_and_matches_a_circuit_with_every_parity():
    for n in range(1, 9):
        i = np.arange(1, 2**n)
        masks = (i ^ (i >> 1)).astype(np.int64)
        assert _generic_chain(n) == _exact_chain(masks, np.full(masks.size, 2, dtype=np.int8), n, 2)
        assert _generic_chain(n).counts().cx == 2**n  # m 2^n CNOTs per encoding
    # a table whose Walsh coefficients are all odd: every parity active at every value qubit
    space = qtraj.SearchSpace([np.arange(4.0), np.arange(4.0)], names=["a", "b"])
    layout = ProductLayout(space)
    costs = np.zeros(16)
    costs[0] = 1.0
    cost = table_cost(layout, costs)
    p = qtraj.GridProblem(lambda v: np.where(np.all(v == 0, axis=1), 1.0, 0.0), space, name="delta", vectorized=True)
    exact = oracle_counts(p, "table", cost=cost)
    generic = oracle_counts(p, "table", max_table_qubits=0, max_value_bits=cost.value_bits)
    assert generic.source == "generic"
    t, got = _counts_of(grover_iterate(cost, cost.q_lo + 1))
    for f in ("cx", "depth"):
        assert getattr(generic.iterate(), f) == getattr(exact.iterate(), f) == getattr(got, f)
    assert generic.iterate().rz == got.rz


def test_generic_counts_bound_the_exact_ones():
    p = qtraj.get_problem("paper-G", levels=6, nodes=2)
    exact = oracle_counts(p, "table")
    generic = oracle_counts(p, "table", max_table_qubits=0, max_value_bits=exact.value_qubits)
    e, g = exact.iterate(), generic.iterate()
    assert g.cx >= e.cx and g.rz >= e.rz and g.depth >= e.depth
    assert g.rz_arbitrary + g.rz_t >= e.rz_arbitrary + e.rz_t


def test_state_preparation_counts_per_register():
    p = qtraj.get_problem("paper-A", levels=(5, 6, 3, 4))
    _, prep = _layout_blocks(ProductLayout(p.space), 0)
    assert prep_counts(p.space.levels) == prep.counts


def _clifford_t(t, eps):
    """Every rz of a transpiled circuit compiled by gridsynth: (the Clifford+T circuit, its T count, arbitrary rz)."""
    compiled = QuantumCircuit(t.num_qubits)
    exact_t, arbitrary = 0, 0
    for inst in t.data:
        op = inst.operation
        qs = [compiled.qubits[t.find_bit(q).index] for q in inst.qubits]
        if op.name != "rz":
            compiled.append(op, qs)
            continue
        angle = float(op.params[0])
        cls = rotation_class(angle)
        if cls == "arbitrary":
            sub = gridsynth_rz(angle, epsilon=eps)
            exact_t += sub.count_ops().get("t", 0) + sub.count_ops().get("tdg", 0)
            arbitrary += 1
            compiled.compose(sub, qs, inplace=True)
        else:
            exact_t += cls == "t"
            compiled.append(op, qs)
    return compiled, exact_t, arbitrary


def _oracle(name, over):
    p = qtraj.get_problem(name, **over)
    cost = problem_cost(p, strategy="table")
    q_y = cost.q_lo + 1
    formula = oracle_counts(p, "table", cost=cost, threshold=q_y).oracle()
    return formula, _transpile0(threshold_oracle(cost, q_y))


def test_t_count_estimate_agrees_with_exact_clifford_t_compilation():
    """Every rz of a small oracle compiled to Clifford+T by gridsynth: the T count is the estimate's
    within 3 %; on a tiny one the compiled circuit is the oracle within the summed tolerance."""
    eps = 1e-4
    formula, t = _oracle("paper-A", {"levels": (4, 2, 2, 2)})
    _, exact_t, arbitrary = _clifford_t(t, eps)
    assert arbitrary == formula.rz_arbitrary > 100
    assert formula.t_count(t_per_rotation(eps)) == pytest.approx(exact_t, rel=0.03)
    formula, t = _oracle("paper-D3", {"levels": (2, 2)})
    compiled, exact_t, arbitrary = _clifford_t(t, eps)
    assert arbitrary == formula.rz_arbitrary and formula.rz_t > 0
    u, v = Operator(compiled).data, Operator(t).data
    phase = np.vdot(v.ravel(), u.ravel())
    dist = np.linalg.norm(u - v * phase / abs(phase), 2)
    assert dist <= arbitrary * eps


def test_t_per_rotation_follows_ross_selinger():
    for eps in (1e-3, 1e-8, 1e-14):
        assert 3 * math.log2(1 / eps) - 2 <= t_per_rotation(eps) <= 3 * math.log2(1 / eps) + 8
    assert rotation_class(math.pi / 2) == "clifford" and rotation_class(-math.pi / 4) == "t"
    assert rotation_class(0.3) == "arbitrary" and rotation_class(3 * math.pi) == "clifford"


# ------------------------------------------------------------ the arithmetic oracle
@pytest.mark.parametrize("name,over", [("paper-A", {"levels": 11}), ("paper-G", {"levels": 21}), ("paper-D3", {})])
def test_arithmetic_precision_is_the_smallest_width_that_separates_the_best_two(name, over):
    p = qtraj.get_problem(name, **over)
    res = measure_classical(p)
    assert res["measured"] and res["time_s"] > 0
    two = distinct_two(finalists(p, res["result"]))
    assert p.supports("arithmetic")
    model = p.arithmetic_model()
    for d in two:  # the modelled arithmetic is the batch cost
        assert model.float_cost(d) == pytest.approx(p.cost([int(p.space.index(np.array(d)))])[0], rel=1e-12)
    pr = arithmetic_precision(p, two)
    f = pr["fraction_bits"]
    assert pr["word_bits"] == f + pr["integer_bits"] and pr["gap"] > 0

    def separated(bits):
        if name.startswith("paper-G"):
            (i1, l1), (i2, l2) = (model.fixed_ratio(s, bits) for s in two)
            return i1 * l2 * l2 > i2 * l1 * l1
        cap = model.rcap(abs(pr["best_cost"]), bits)
        a, b = (model.fixed_cost(s, bits, cap) for s in two)
        return a < b

    assert all(separated(b) for b in range(f, f + 12))
    if f > 1:
        assert not separated(f - 1)
    ar = arithmetic_oracle(p, precision=pr)
    assert ar.toffolis == sum(ar.breakdown.values()) > 0
    assert ar.counts().toffolis == ar.toffolis


def test_arithmetic_primitives():
    from qtraj.reversible.model import toff_add, toff_const_mult, toff_div, toff_mult, toff_sqrt

    assert toff_add(32) == 31 and toff_add(1) == 0
    assert toff_mult(8, 8) == 8 * 15
    assert toff_const_mult(10, 0b1011) == 2 * 9 and toff_const_mult(10, 0b1000) == 0
    assert toff_div(16) == 16 * 15 and toff_sqrt(16) == 16 * 19 // 2


def test_families_without_a_model_say_why():
    est = estimate_resources(qtraj.get_problem("paper-moon", levels=5), "arithmetic", classical=1.0)
    o = est.oracles["arithmetic"]
    assert not o.available and "root" in o.reason and NO_ARITHMETIC in o.reason
    assert not qtraj.get_problem("paper-moon", levels=5).supports("arithmetic")
    est = estimate_resources(qtraj.get_problem("paper-A", levels=5), "separable", classical=1.0)
    assert not est.oracles["separable"].available


# ------------------------------------------------------------ the estimate, the model
def test_estimate_per_call_and_per_run():
    p = qtraj.get_problem("pwl-small")
    calls = {"mean_calls_to_find": 30.0, "mean_calls_spent": 400.0, "mean_rounds": 12.0}
    est = estimate_resources(p, ("table", "separable"), calls=calls, classical=0.01, precision=1e-8)
    for fam in ("table", "separable"):
        o = est.oracles[fam]
        model = oracle_counts(p, fam)
        call, prep = model.iterate(), model.prep.counts
        assert o.per_call["cx"] == call.cx and o.qubits["total"] == model.qubits
        tr = t_per_rotation(1e-8)
        assert o.t_per_rotation == tr and o.precision == 1e-8
        run = o.per_run["spent"]
        assert run["cx"] == 400 * call.cx + 12 * prep.cx
        assert run["t_count"] == pytest.approx(400 * call.t_count(tr) + 12 * prep.t_count(tr))
        w = o.wall_time["spent"]
        assert w["wall_time_s"] == max(w["factory_s"], w["reaction_s"], w["clifford_s"]) > 0
        assert w["code_distance"] % 2 == 1 and w["within_budget"]
    assert est.oracles["table"].classical_first_s == 0.01  # the table needs every cost first
    d = est.to_dict()
    assert json.loads(json.dumps(d))["oracles"]["separable"]["per_run"]["to_find"]["calls"] == 30.0


def test_ft_model():
    m = FaultTolerantModel()
    small = m.run_time(logical_qubits=50, t_count=1e6, toffolis=1e5, nonclifford_depth=1e5, depth=1e6)
    big = m.run_time(logical_qubits=50, t_count=1e12, toffolis=1e11, nonclifford_depth=1e11, depth=1e12)
    assert big.code_distance > small.code_distance and big.wall_time_s > small.wall_time_s
    assert small.logical_error <= m.error_budget * (1 - m.synthesis_share)
    more = FaultTolerantModel(factories=100).run_time(logical_qubits=50, t_count=1e12, toffolis=1e11,
                                                     nonclifford_depth=1e3, depth=1e3)
    assert more.factory_s < big.factory_s and more.limited_by == "factories"
    assert m.logical_error_rate(5) == pytest.approx(0.1 * 0.1**3)


@pytest.mark.parametrize("kwargs,name", [({"cycle_time_s": 0}, "cycle_time_s"), ({"physical_error_rate": 0.02}, "physical_error_rate"),
                                         ({"factories": 0}, "factories"), ({"error_budget": 2.0}, "error_budget")])
def test_ft_model_rejects_bad_parameters(kwargs, name):
    with pytest.raises(ValueError, match=name) as exc:
        FaultTolerantModel(**kwargs)
    assert "\n" not in str(exc.value)


def test_estimate_rejects_bad_parameters():
    p = qtraj.get_problem("pwl-small")
    for kw, match in (({"precision": 0}, "precision"), ({"precision": -1e-3}, "precision"),
                      ({"oracle": "lookup"}, "oracle: unknown family"), ({"oracle": ()}, "oracle")):
        with pytest.raises(ValueError, match=match) as exc:
            estimate_resources(p, classical=1.0, **kw)
        assert "\n" not in str(exc.value)


def test_cli_bad_parameters_are_one_line_errors(capsys):
    for argv, match in ((["--precision", "0"], "precision"), (["--cycle-time", "0"], "cycle_time_s"),
                        (["--oracle", "lookup"], "oracle: unknown family")):
        assert main(["resources", "pwl-small", *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert match in err and "\n" not in err


def test_cli_resources_paper_a_json(capsys):
    """`qtraj resources paper-A --json`: one object with per family, per call and per run, the counts,
    and the wall time beside the measured classical time (``--fast``: the table counted generically)."""
    assert main(["resources", "paper-A", "--json", "--fast"]) == 0
    out = capsys.readouterr().out
    d = json.loads(out)
    assert out.count("\n") == 1
    assert d["N"] == 2825761 and d["classical"]["measured"] and d["classical"]["time_s"] > 0
    for fam in ("table", "arithmetic"):
        o = d["oracles"][fam]
        assert o["available"]
        for per in (o["per_call"], o["per_run"]["to_find"], o["per_run"]["spent"]):
            for key in ("cx", "rz_arbitrary", "t_count", "toffolis", "depth"):
                assert per[key] is not None
        assert o["qubits"]["total"] > o["qubits"]["index"] - 1
        assert o["wall_time"]["spent"]["wall_time_s"] > d["classical"]["time_s"]
    assert d["oracles"]["arithmetic"]["per_call"]["toffolis"] > 0 and d["oracles"]["table"]["per_call"]["toffolis"] == 0
    assert d["oracles"]["table"]["per_call"]["cx"] >= 7 * 2**24 * 2
    assert not d["oracles"]["separable"]["available"]


def test_cost_against_n_and_crossover():
    est = estimate_resources("paper-G", classical=0.05)
    ar = est.oracles["arithmetic"].details
    ref = {"word_bits": ar["word_bits"], "fraction_bits": ar["fraction_bits"], "levels": 101}
    rate = est.classical["states_per_s"]
    base = qtraj.get_problem("paper-G")

    def factory(L):
        return qtraj.get_problem("paper-G", levels=L)

    pt = cost_against_n(factory, [101], reference=base, calls_ref=est.calls, classical_rate=rate, arith_ref=ref)[0]
    assert pt.classical_s == pytest.approx(0.05)
    # at the preset's grid the scan reproduces the estimate (up to the fitted T per rotation)
    assert pt.quantum_s["arithmetic"]["spent"] == pytest.approx(est.oracles["arithmetic"].wall_time["spent"]["wall_time_s"], rel=0.02)
    c = crossover(factory, "arithmetic", reference=base, calls_ref=est.calls, classical_rate=rate, arith_ref=ref)
    assert c["N"] is not None and c["N"] > 1e12
    assert c["quantum_s"] <= c["classical_s"]
    assert crossover(factory, "table", reference=base, calls_ref=est.calls, classical_rate=rate)["N"] is None
    with pytest.raises(TypeError, match="factory: expected a callable"):
        cost_against_n("paper-G", [101], reference=base, calls_ref=est.calls, classical_rate=rate)


def test_depth_increment_per_iterate_is_the_transpiled_one():
    """``G^r``: the (max, +) iterate matrix's asymptotic increment equals the transpiled depth's."""
    p = qtraj.get_problem("pwl-small", levels=3)
    cost = problem_cost(p, strategy="separable")
    q_y = cost.q_lo + 1
    model = oracle_counts(p, "separable", cost=cost, threshold=q_y)
    G = grover_iterate(cost, q_y)
    depths = []
    for r in (1, 2, 3):
        qc = QuantumCircuit(*G.qregs)
        for _ in range(r):
            qc.compose(G, qc.qubits, inplace=True)
        depths.append(_transpile0(qc).depth())
    assert depths[0] == model.iterate().depth
    assert depths[2] - depths[1] == depths[1] - depths[0] == model.iterate_increment()["depth"]
