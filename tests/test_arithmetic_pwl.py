"""The piecewise-linear brachistochrone's reversible cost (qtraj.problems.brachistochrone.arithmetic_pwl).

The circuit ``compute()`` is run on every index basis state of small instances: it must write
``emulate(d)`` into the cost register and the valid flag, leave the index unchanged, every
work qubit outside the last segment's registers at |0>, and its inverse must take every state
back. The emulation is held to the float cost (``segment_time``) within the
stated a-priori bound, and its valid flag to the float feasibility exactly.
"""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest

from _reversible_basis import digits_of, run_all_states
from qtraj.classical import dynamic_programming
from qtraj.problems import get_problem
from qtraj.problems._revarith import circuit_ops, read_register
from qtraj.reversible import ReversibleCost


def _float_costs(problem, states):
    return problem.cost_values(problem.space.values_of_digits(np.array(states)))


@pytest.fixture(scope="module")
def small():
    """pwl-small at 4 levels (3 free nodes, 64 states) and its reversible cost (circuit built once)."""
    p = get_problem("pwl-small", levels=4)
    rc = p.reversible_cost()
    rc.compute()
    return p, rc


def _check_every_state(p, rc, exported):
    assert isinstance(rc, ReversibleCost)
    assert p.supports("arithmetic")
    states, regs, final, nq = run_all_states(rc, exported=exported)
    fc = _float_costs(p, states)
    ni = sum(rc.index_bits)
    assert regs["cost"] == list(range(ni, ni + rc.word_bits)) and regs["valid"] == [ni + rc.word_bits]
    n_valid = 0
    for s, d in enumerate(states):
        e = rc.emulate(d)
        assert digits_of(final, rc, s) == d
        assert read_register(final, regs["valid"], s) == (e is not None)
        assert (e is not None) == bool(np.isfinite(fc[s]))  # the float rule, exactly
        if e is not None:
            n_valid += 1
            assert read_register(final, regs["cost"], s) == e
            assert abs(rc.cost_of_int(e) - fc[s]) <= rc.error_bound + 1e-12 * fc[s]
    assert 0 < n_valid < len(states)
    seg = {q for name in ("rad_a", "rad_b", "root_a", "root_b", "den", "delta", "lsq", "l", "dividend", "t")
           for q in regs[name]}  # the last segment's workspace: U^dagger uncomputes it
    assert all(final[q] == 0 for q in range(ni + rc.word_bits + 1, nq) if q not in seg)


def test_exported_circuit_on_every_basis_state(small):
    """The QuantumCircuit itself (its gates read back) on the 64 index states."""
    _check_every_state(*small, exported=True)


def test_circuit_on_every_basis_state_512():
    """pwl-small at its own 8 levels (512 states, 9 index qubits)."""
    p = get_problem("pwl-small")
    _check_every_state(p, p.reversible_cost(), exported=False)


def test_gates_registers_and_counts(small):
    p, rc = small
    qc = rc.compute()
    assert circuit_ops(qc) == rc._build().ops  # what the other tests simulate is the exported circuit
    ops = qc.count_ops()
    assert set(ops) <= {"x", "cx", "ccx", "mcx"}
    assert [r.name for r in qc.qregs] == ["index", "cost", "valid", "work"]
    assert [r.size for r in qc.qregs[:3]] == [sum(rc.index_bits), rc.word_bits, 1]
    c = rc.counts()
    assert (c["x"], c["cx"], c["ccx"], c["mcx"]) == (ops.get("x", 0), ops.get("cx", 0), ops.get("ccx", 0), ops.get("mcx", 0))
    assert c["qubits"] == qc.num_qubits
    info = rc.info()
    json.dumps(info)
    assert info["fraction_bits"] == rc.fraction_bits and info["word_bits"] == rc.word_bits


def test_emulation_against_float_cost_on_every_state():
    """pwl-5 at 6 levels (1296 states, 5 segments): the emulation on every state."""
    p = get_problem("pwl-5", levels=6)
    rc = p.reversible_cost()
    states = list(itertools.product(*[range(L) for L in rc.levels]))
    fc = _float_costs(p, states)
    for s, d in enumerate(states):
        e = rc.emulate(d)
        assert (e is not None) == bool(np.isfinite(fc[s]))
        if e is not None:
            assert abs(rc.cost_of_int(e) - fc[s]) <= rc.error_bound + 1e-12 * fc[s]


def test_pwl20_sample_and_optimum_within_bound():
    """pwl-20 (201^19 states): the dynamic-programming optimum and random states."""
    p = get_problem("pwl-20")
    rc = p.reversible_cost()
    assert rc.error_bound <= 1e-6 * p.reference()["objective"]
    best = dynamic_programming(p)
    dig = tuple(int(np.argmin(np.abs(p.space.values[k] - v))) for k, v in enumerate(best.x))
    rng = np.random.default_rng(7)
    samples = [dig] + [tuple(int(v) for v in rng.integers(0, 201, size=19)) for _ in range(40)]
    fc = _float_costs(p, samples)
    for d, c in zip(samples, fc, strict=True):
        e = rc.emulate(d)
        assert (e is not None) == bool(np.isfinite(c))
        if e is not None:
            assert abs(rc.cost_of_int(e) - c) <= rc.error_bound + 1e-12 * c
    assert rc.cost_of_int(rc.emulate(samples[0])) == pytest.approx(best.fun, rel=1e-6)


def test_fraction_bits_follow_rtol_and_override():
    p = get_problem("pwl-small", levels=4)
    loose, tight = p.reversible_cost(rtol=1e-3), p.reversible_cost(rtol=1e-8)
    assert loose.fraction_bits < tight.fraction_bits
    assert tight.error_bound <= 1e-8 * p.reference()["objective"] < loose.error_bound
    assert p.reversible_cost(fraction_bits=9).fraction_bits == 9
    for bad in (0, 61, 2.5, True):
        with pytest.raises(ValueError, match="fraction_bits"):
            p.reversible_cost(fraction_bits=bad)
    with pytest.raises(ValueError, match="rtol"):
        p.reversible_cost(rtol=0)


def test_threshold_int_is_the_cost_order(small):
    p, rc = small
    states = list(itertools.product(*[range(L) for L in rc.levels]))
    q = sorted({e for e in map(rc.emulate, states) if e is not None})
    ys = [rc.cost_of_int(v) for v in q] + [rc.cost_of_int(v) + 1e-12 for v in q] + [0.0, -1.0, math.inf, 1.0, 1.3]
    for y in ys:
        t = rc.threshold_int(y)
        assert all((v < t) == (rc.cost_of_int(v) < y) for v in q)
        assert 0 <= t <= 1 << rc.word_bits
    assert rc.threshold_int(math.inf) == 1 << rc.word_bits and rc.threshold_int(-math.inf) == 0


def test_negative_depths_are_infeasible_and_never_valid():
    """A start at y0 = 1 on heights in [0, 2]: nodes above the start are infeasible digits."""
    p = get_problem("pwl-small", levels=5, start=(0.0, 1.0), end=(math.pi, 0.0))
    rc = p.reversible_cost()
    states, regs, final, nq = run_all_states(rc, exported=False)
    fc = _float_costs(p, states)
    assert np.isfinite(fc).sum() > 0 and (~np.isfinite(fc)).sum() > len(states) // 2
    for s, d in enumerate(states):
        e = rc.emulate(d)
        assert read_register(final, regs["valid"], s) == (e is not None) == bool(np.isfinite(fc[s]))
        if e is not None:
            assert read_register(final, regs["cost"], s) == e
            assert abs(rc.cost_of_int(e) - fc[s]) <= rc.error_bound + 1e-12 * fc[s]
    seg = {q for name in ("rad_a", "rad_b", "root_a", "root_b", "den", "delta", "lsq", "l", "dividend", "t")
           for q in regs[name]}
    assert all(final[q] == 0 for q in range(sum(rc.index_bits) + rc.word_bits + 1, nq) if q not in seg)


def test_refusals():
    from qtraj.problems.brachistochrone import PiecewiseLinearBrachistochrone
    from qtraj.problems.brachistochrone.arithmetic_pwl import PwlReversibleCost
    from qtraj.space import SearchSpace

    p = get_problem("pwl-small", levels=4)
    odd = PiecewiseLinearBrachistochrone("odd", SearchSpace([[0.0, 0.5, 1.5]] * 3), p.nodes)
    with pytest.raises(ValueError, match="evenly spaced"):
        odd.reversible_cost()
    mixed = PiecewiseLinearBrachistochrone("mixed", SearchSpace([[0.0, 0.5], [0.0, 1.0], [0.0, 0.5]]), p.nodes)
    with pytest.raises(ValueError, match="steps differ"):
        mixed.reversible_cost()
    with pytest.raises(TypeError, match="PiecewiseLinearBrachistochrone"):
        PwlReversibleCost(get_problem("paper-G", levels=3))
    with pytest.raises(ValueError, match="digits"):
        p.reversible_cost().emulate([0, 0, 4])
