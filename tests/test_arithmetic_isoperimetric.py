"""The isoperimetric family's reversible cost (qtraj.problems.isoperimetric.arithmetic).

The circuit ``compute()`` is run on every index basis state of small paper-G grids: it writes
``emulate(d)`` and the valid flag, leaves the index unchanged, its documented garbage
(``Lint, Iint, L2``, the quotient) as emulated and every other work qubit at |0>. The
emulation is held to the float batch cost within the stated bound, and the valid flag never
marks a state the float cost calls infeasible (on every state of a 9261-state grid, and of
the full paper-G grid by the vectorized test below).
"""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest

from _reversible_basis import digits_of, run_all_states
from qtraj.problems import get_problem
from qtraj.problems._revarith import circuit_ops, read_register
from qtraj.problems.isoperimetric.arithmetic import IsoReversibleCost
from qtraj.reversible import ReversibleCost


def _float_costs(problem, states):
    return problem.cost_values(problem.space.values_of_digits(np.array(states)))


def _check_every_state(p, rc, exported):
    assert isinstance(rc, ReversibleCost) and p.supports("arithmetic")
    states, regs, final, nq = run_all_states(rc, exported=exported)
    fc = _float_costs(p, states)
    ni = sum(rc.index_bits)
    n_valid = unmarked = 0
    for s, d in enumerate(states):
        e = rc.emulate(d)
        assert digits_of(final, rc, s) == d
        assert read_register(final, regs["valid"], s) == (e is not None)
        if e is None:
            unmarked += bool(np.isfinite(fc[s]))
            continue
        n_valid += 1
        assert np.isfinite(fc[s])  # never a state the float cost calls infeasible
        assert read_register(final, regs["cost"], s) == e
        assert abs(rc.cost_of_int(e) - fc[s]) <= rc.error_bound
        g = rc.garbage(d)
        for name in ("Lint", "Iint", "L2", "quotient"):
            assert read_register(final, regs[name], s) == g[name]
    garbage = {q for name in ("Lint", "Iint", "L2", "dividend", "quotient", "fits", "neg", "beta") for q in regs[name]}
    assert all(final[q] == 0 for q in range(ni + rc.word_bits + 1, nq) if q not in garbage)
    return n_valid, unmarked


@pytest.fixture(scope="module")
def tiny():
    """paper-G with 2 free nodes, 3 levels, 4 quadrature nodes (9 states), the circuit built once."""
    p = get_problem("paper-G", levels=3, nodes=2, quad_points=4)
    rc = p.reversible_cost(pieces=8)
    rc.compute()
    return p, rc


def test_exported_circuit_on_every_basis_state(tiny):
    n_valid, _ = _check_every_state(*tiny, exported=True)
    assert n_valid >= 1


def test_gates_registers_and_counts(tiny):
    p, rc = tiny
    qc = rc.compute()
    assert circuit_ops(qc) == rc._build().ops  # what the other tests simulate is the exported circuit
    ops = qc.count_ops()
    assert set(ops) <= {"x", "cx", "ccx", "mcx"}
    assert [r.name for r in qc.qregs] == ["index", "cost", "valid", "work"]
    assert [r.size for r in qc.qregs[:3]] == [sum(rc.index_bits), rc.word_bits, 1]
    c = rc.counts()
    assert (c["x"], c["cx"], c["ccx"], c["mcx"]) == tuple(ops.get(k, 0) for k in ("x", "cx", "ccx", "mcx"))
    info = rc.info()
    json.dumps(info)
    assert info["pieces"] == 8 and info["fraction_bits"] == rc.fraction_bits


@pytest.mark.parametrize("pieces", [1, 8])
def test_paper_g_four_levels_every_basis_state(pieces):
    """paper-G at 4 levels (3 free nodes, 64 states, its 16 quadrature nodes)."""
    p = get_problem("paper-G", levels=4)
    n_valid, unmarked = _check_every_state(p, p.reversible_cost(pieces=pieces), exported=False)
    feasible = int(np.isfinite(_float_costs(p, list(itertools.product(range(4), repeat=3)))).sum())
    assert n_valid + unmarked == feasible and n_valid >= 1
    if pieces == 8:
        assert n_valid > 3 * unmarked  # the finer sign test leaves few feasible states out


def _valid_vectorized(rc, digits):
    bits = np.stack([(digits[:, k] >> j) & 1 for (k, j) in rc.bitvars], axis=1).astype(np.int64)
    ok = np.ones(len(digits), bool)
    for cs, mg in rc.bern:
        ok &= bits @ np.array(cs, dtype=np.int64) - mg >= 0
    return ok


def test_valid_never_marks_infeasible_full_grid():
    """Every state of paper-G (101^3): the sign test implies float feasibility, and it keeps the
    grid's best states."""
    p = get_problem("paper-G")
    rc = p.reversible_cost()
    N = p.space.size
    fc = p.cost_range(0, N)
    ok = _valid_vectorized(rc, p.space.digits(np.arange(N)))
    assert not np.any(ok & ~np.isfinite(fc))
    best = np.argsort(fc)[:200]
    assert ok[best].all()
    assert all(rc.feasible(d) == bool(v) for d, v in zip(p.space.digits(best[:20]), ok[best[:20]], strict=True))


def test_emulation_against_float_cost():
    """paper-G: the 30 best states and random ones, and every state of 21 levels (9261 states)."""
    p = get_problem("paper-G")
    rc = p.reversible_cost()
    assert rc.error_bound <= 1e-6 * p.reference()["objective"]
    idx, _ = p.range_topk(0, p.space.size, 30)
    rng = np.random.default_rng(11)
    idx = np.concatenate([idx, rng.integers(0, p.space.size, size=60)])
    dig = p.space.digits(idx)
    fc = p.cost(idx)
    n_valid = 0
    for d, c in zip(dig, fc, strict=True):
        e = rc.emulate(d)
        if e is not None:
            n_valid += 1
            assert np.isfinite(c) and abs(rc.cost_of_int(e) - c) <= rc.error_bound
    assert n_valid >= 30
    q = get_problem("paper-G", levels=21)
    rq = q.reversible_cost(fraction_bits=20)
    N = q.space.size
    fq = q.cost_range(0, N)
    for i, d in enumerate(q.space.digits(np.arange(N))):
        e = rq.emulate(d)
        if e is not None:
            assert np.isfinite(fq[i]) and abs(rq.cost_of_int(e) - fq[i]) <= rq.error_bound


def test_threshold_int_is_the_cost_order():
    p = get_problem("paper-G", levels=4)
    rc = p.reversible_cost(fraction_bits=16)
    q = sorted({e for e in map(rc.emulate, itertools.product(range(4), repeat=3)) if e is not None})
    assert len(q) >= 2
    ys = [rc.cost_of_int(v) for v in q] + [rc.cost_of_int(v) + 1e-9 for v in q] + [-1.0, -0.17, 0.0, 1.0]
    for y in ys:
        t = rc.threshold_int(y)
        assert all((v < t) == (rc.cost_of_int(v) < y) for v in q)
        assert 0 <= t <= 1 << rc.word_bits
    # larger area = smaller register value
    assert all(rc.cost_of_int(a) < rc.cost_of_int(b) for a, b in zip(q, q[1:], strict=False))
    assert rc.threshold_int(math.inf) == 1 << rc.word_bits and rc.threshold_int(-math.inf) == 0


def test_refusals():
    from qtraj.problems.isoperimetric import IsoperimetricLagrange
    from qtraj.space import SearchSpace

    p = get_problem("paper-G", levels=3)
    with pytest.raises(ValueError, match="pieces"):
        p.reversible_cost(pieces=3)
    with pytest.raises(ValueError, match="fraction_bits"):
        p.reversible_cost(fraction_bits=0)
    with pytest.raises(ValueError, match="rtol"):
        p.reversible_cost(rtol=2.0)
    shifted = IsoperimetricLagrange("shifted", SearchSpace([[0.1, 0.2, 0.3]] * 3))
    with pytest.raises(ValueError, match="0, h, 2h"):
        shifted.reversible_cost()
    with pytest.raises(TypeError, match="IsoperimetricLagrange"):
        IsoReversibleCost(get_problem("pwl-small", levels=3))
    with pytest.raises(ValueError, match="digits"):
        p.reversible_cost().emulate([0, 0, 3])
