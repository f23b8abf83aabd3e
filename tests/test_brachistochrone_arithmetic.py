"""The polynomial brachistochrone's reversible cost circuit on every basis state of its index register.

The circuit is run through the permutation simulator on every code of the index register
(valid digits and the codes beyond ``levels``): it must write ``emulate(d)`` into ``cost``, set
``valid`` exactly where ``emulate`` is not ``None``, leave the index unchanged and the clean
workspace at 0. ``emulate`` in turn is held to the family's float batch cost within its
stated bound, and infeasible states are never valid.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from qtraj.problems import get_problem
from qtraj.reversible import ReversibleCost, compile_permutation, simulate_many


def field(state: int, qubits: list[int]) -> int:
    return sum(((state >> q) & 1) << i for i, q in enumerate(qubits))


def codes_and_digits(rc):
    """Every code of the index register with its digit vector (digits may reach 2^bits - 1)."""
    out = []
    for x in range(1 << rc.n_index):
        d, off = [], 0
        for nb in rc.index_bits:
            d.append((x >> off) & ((1 << nb) - 1))
            off += nb
        out.append((x, d))
    return out


def check_every_basis_state(problem, rc):
    reg = rc.registers()
    prog = compile_permutation(rc.compute())
    assert set(k for k, v in prog.counts().items() if v) <= {"x", "cx", "ccx"}
    pairs = codes_and_digits(rc)
    outs = simulate_many(prog, [x for x, _ in pairs])
    # every point is uncomputed before the next: only the counter of failed checks is left
    clean = [q for name in ("help", "scratch", "D", "sign", "flag1", "flag2", "Q", "N", "R", "S") for q in reg[name]]
    n_valid = 0
    for (x, d), o in zip(pairs, outs, strict=True):
        assert field(o, reg["index"]) == x
        assert all(not (o >> q) & 1 for q in clean), (d, "clean workspace not returned to 0")
        in_box = all(dk < L for dk, L in zip(d, rc.levels, strict=True))
        if not in_box:
            continue  # codes beyond levels are the generic oracle's business
        e = rc.emulate(d)
        assert field(o, reg["bad"]) == rc.trace(d)["bad"]
        v = field(o, reg["valid"])
        assert v == int(e is not None), (d, v, e)
        if e is not None:
            assert field(o, reg["cost"]) == e, (d, field(o, reg["cost"]), e)
            n_valid += 1
    return n_valid


def check_emulation_against_float(problem, rc):
    digs = list(itertools.product(*[range(L) for L in problem.space.levels]))
    flt = problem.cost_values(problem.space.values_of_digits(np.asarray(digs)))
    for d, c in zip(digs, flt, strict=True):
        e = rc.emulate(d)
        if not math.isfinite(c):
            assert e is None, (d, "an infeasible state is valid")
            continue
        if e is None:  # saturated or within the margin of Q = 0: the cost is large or the state at the edge
            tr = rc.trace(d)
            assert tr["bad"] > 0
            continue
        assert abs(rc.cost_of_int(e) - c) <= rc.error_bound(d), (d, rc.cost_of_int(e), c, rc.error_bound(d))


def test_paper_a_levels_3_every_basis_state():
    problem = get_problem("paper-A", levels=3, nodes=2)
    assert problem.supports("arithmetic")
    rc = problem.reversible_cost(fraction_bits=6)
    assert isinstance(rc, ReversibleCost)
    assert rc.levels == (3, 3) and rc.index_bits == (2, 2) and rc.fraction_bits == 6
    n_valid = check_every_basis_state(problem, rc)
    flt = problem.cost(np.arange(problem.space.size))
    assert n_valid == int(np.isfinite(flt).sum()) == 4
    check_emulation_against_float(problem, rc)


def test_coefficient_space_every_basis_state():
    problem = get_problem("paper-D3", levels=[4, 3], quad_points=8)
    rc = problem.reversible_cost(fraction_bits=5)
    assert rc.index_bits == (2, 2)
    n_valid = check_every_basis_state(problem, rc)
    assert n_valid > 0
    check_emulation_against_float(problem, rc)


@pytest.mark.parametrize("f", [4, 8, 13, 20])
def test_emulation_within_bound_of_float_cost(f):
    problem = get_problem("paper-A", levels=4, nodes=2)
    rc = problem.reversible_cost(fraction_bits=f)
    check_emulation_against_float(problem, rc)
    ranks = rc.ranking([[1, 0], [0, 0], [2, 0]])
    assert ranks["fixed"][2] == math.inf and ranks["bound"][2] == math.inf  # (2, 0) is infeasible
    # two floors per point dominate the bound; the constants' rounding adds a small part
    lo, hi = 2 * problem.quad_points * 2.0**-f, 3 * problem.quad_points * 2.0**-f
    assert all(lo < b and (b < hi or f < 8) for b in ranks["bound"][:2])


def test_default_fraction_bits_are_chosen_a_priori_and_reported():
    problem = get_problem("paper-A", levels=4, nodes=2)
    rc = problem.reversible_cost()
    info = rc.info()
    Q, tol, scale = problem.quad_points, rc.tolerance, rc.cost_scale
    f = info["fraction_bits"]
    assert 2 * Q * 2.0**-f <= tol * scale < 2 * Q * 2.0 ** -(f - 1)
    assert "a priori" in info["fraction_rule"]
    # the straight line's time: length / mean speed
    assert scale == pytest.approx(math.hypot(math.pi, 2.0) / (math.sqrt(2 * 9.8 * 2.0) / 2))
    assert problem.reversible_cost(fraction_bits=9).info()["fraction_rule"].startswith("given")
    with pytest.raises(ValueError, match="fraction_bits"):
        problem.reversible_cost(fraction_bits=0)
    with pytest.raises(TypeError, match="unknown option"):
        problem.reversible_cost(bits=3)


def test_ranking_reports_misordered_pairs():
    problem = get_problem("paper-A", levels=4, nodes=2)
    digs = [list(d) for d in itertools.product(range(4), range(4))]
    coarse = problem.reversible_cost(fraction_bits=2).ranking(digs)
    fine = problem.reversible_cost(fraction_bits=16).ranking(digs)
    assert fine["misordered"] == []
    assert coarse["misordered"], "2 fraction bits should tie or swap some of the 16 states"
    for pair in coarse["misordered"]:
        (a, b), (x, y) = pair["float"], pair["fixed"]
        assert (a < b) != (x < y) or (a == b) != (x == y)


def test_threshold_int_is_one_rule():
    problem = get_problem("paper-A", levels=3, nodes=2)
    rc = problem.reversible_cost(fraction_bits=6)
    for y in (0.5, 1.05, 1.0500001, 1.2, 3.0):
        t = rc.threshold_int(y)
        for c in range(0, 400):
            assert (c < t) == (rc.cost_of_int(c) < y)
    assert rc.threshold_int(math.inf) == (1 << rc.word_bits) - 1
    assert rc.threshold_int(-1.0) == 0


def test_families_without_a_circuit_refuse():
    with pytest.raises(ValueError, match="arithmetic|reversible"):
        get_problem("paper-moon", levels=3).reversible_cost()


def test_mps_order_is_a_cached_permutation_and_digits_are_checked():
    rc = get_problem("paper-A", levels=3, nodes=2, quad_points=4).reversible_cost(fraction_bits=3)
    order = rc.mps_order(sweeps=1)
    assert sorted(order) == list(range(rc.num_qubits)) and rc.mps_order(sweeps=1) == order
    with pytest.raises(ValueError, match="digits"):
        rc.emulate([4, 0])
    with pytest.raises(ValueError, match="digits"):
        rc.emulate([0])
