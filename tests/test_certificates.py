"""A proof is a proof: a user-given incumbent or bound never turns into a false certificate.

Random small grids and random incumbents (hypothesis, bounded examples); the certified
answer of the moon landing's ``certify`` strategy and of the isoperimetric branch and
bound is held to brute force over every state (independent of any search code).
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from qtraj.methods import solve
from qtraj.problems import isoperimetric as iso
from qtraj.problems.moon import MoonLanding
from qtraj.problems.registry import get_problem
from qtraj.result import NO_FEASIBLE_STATE
from qtraj.space import SearchSpace


def props(n: int) -> settings:
    return settings(max_examples=n, derandomize=True, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def brute(prob):
    """(best cost, its values) over every state, from the batch cost."""
    V = prob.space.to_values(np.arange(prob.space.size))
    c = prob.cost_values(V)
    i = int(np.argmin(c))
    return float(c[i]), tuple(V[i])


def test_moon_seed_below_the_optimum_is_not_a_proof():
    """The issue's case: --seed-tau 200 on the 3-level grid claimed 'no feasible state'."""
    prob = get_problem("paper-moon", levels=3)
    fun, _ = brute(prob)
    assert math.isfinite(fun)
    r = solve(prob, "exact", strategy="certify", seed_tau=200.0)
    assert r.success and r.fun == pytest.approx(fun, rel=1e-12)
    assert NO_FEASIBLE_STATE not in r.message and "seed_tau 200" in r.message and "again" in r.message


@props(25)
@given(seed=st.integers(0, 2**32 - 1), frac=st.floats(0.0, 1.5), sizes=st.tuples(*[st.integers(2, 6)] * 3))
def test_moon_certify_with_any_incumbent_equals_brute_force(seed, frac, sizes):
    rng = np.random.default_rng(seed)
    vals = [np.sort(rng.uniform(-15.5, 0.2, n)) for n in sizes]
    prob = MoonLanding("random", SearchSpace(vals, names=["a2", "a3", "a4"]))
    fun, _ = brute(prob)
    # an incumbent anywhere from far below the grid's touchdown times to far above
    seed_tau = 10.0 + frac * 400.0
    r = prob.exact_search("certify", seed_tau=seed_tau)
    assert r.success == math.isfinite(fun)
    if math.isfinite(fun):
        assert r.fun == pytest.approx(fun, rel=1e-12)
    else:
        assert r.message == NO_FEASIBLE_STATE


def test_isoperimetric_incumbent_off_the_grid_is_refused():
    """An off-grid incumbent better than every grid state pruned the grid's optimum."""
    p = get_problem("paper-G", levels=7)
    fun, x = brute(p)
    better = np.array([0.34357894, 0.62404851, 0.8078037])  # off the grid, area above the grid optimum
    assert p.cost_values(better[None, :])[0] < fun
    with pytest.raises(ValueError, match=r"^incumbent: expected node values on the grid"):
        iso.branch_and_bound(p, incumbent=better)
    r = iso.branch_and_bound(p, incumbent=list(x))  # a grid state (here the optimum itself) is fine
    assert r.fun == pytest.approx(fun, rel=1e-12) and r.info["certified"]


@props(15)
@given(levels=st.integers(3, 8), nodes=st.integers(2, 4), data=st.data())
def test_isoperimetric_branch_and_bound_with_any_grid_incumbent_equals_brute_force(levels, nodes, data):
    p = get_problem("paper-G", levels=levels, nodes=nodes)
    V = p.space.to_values(np.arange(p.space.size))
    c = p.cost_values(V)
    near = np.flatnonzero(c <= c.min() * (1 - 1e-4))  # the batch cost's best, within its error; costs < 0
    fun = min(p.accurate_cost(V[i]) for i in near)  # the grid's optimum by the accurate cost
    digits = [data.draw(st.integers(0, levels - 1)) for _ in range(nodes)]
    inc = p.space.values_of_digits(np.array([digits]))[0]
    r = iso.branch_and_bound(p, incumbent=list(inc), root_depth=data.draw(st.integers(0, 4)))
    assert r.fun == pytest.approx(fun, rel=1e-9)
