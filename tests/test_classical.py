"""Search methods against brute force over the same states."""

import itertools
import math

import numpy as np
import pytest

import qtraj
from _independent import coefficient_space_coeffs, lagrange_coeffs, scipy_time
from qtraj import ExhaustiveTooLarge, SearchResult, get_problem, solve


def brute_force_times(problem, coeffs_of):
    V = problem.space.to_values(np.arange(problem.space.size))
    return V, np.array([scipy_time(coeffs_of(v)) for v in V])


@pytest.mark.parametrize(
    "name, overrides",
    [("paper-A", dict(levels=6, nodes=3)), ("paper-B", dict(levels=5)), ("paper-A", dict(levels=[4, 5, 3], nodes=[0.4, 1.5, 2.9]))],
)
def test_exhaustive_equals_brute_force_physical(name, overrides):
    prob = get_problem(name, **overrides)
    xn = prob.family.nodes
    V, T = brute_force_times(prob, lambda v: lagrange_coeffs(xn, np.r_[2.0, v, 0.0]))
    res = qtraj.exhaustive(prob, top_k=3)
    i = int(np.argmin(T))
    assert res.index == i
    assert res.fun == pytest.approx(T[i], rel=1e-9)
    np.testing.assert_allclose(res.x, V[i])
    # the finalists are the brute-force ranking
    top = res.history[-1]["top"][:3]
    assert [t["index"] for t in top] == list(np.argsort(T, kind="stable")[:3])


def test_exhaustive_equals_brute_force_coefficient_space():
    prob = get_problem("paper-D", levels=5)
    V, T = brute_force_times(prob, coefficient_space_coeffs)
    res = qtraj.exhaustive(prob)
    assert np.isfinite(T).sum() > 10
    assert res.index == int(np.argmin(T))
    assert res.fun == pytest.approx(T.min(), rel=1e-9)


def test_paper_a_grid_optimum_beats_the_printed_one():
    # the paper prints (0.95, 0.50, 0.20, 0.05), 1.00946330885 s; the true optimum of its grid
    # is (0.90, 0.50, 0.20, 0.05) -- checked here with scipy's QAWS quadrature
    prob = get_problem("paper-A")
    res = qtraj.exhaustive(prob)
    xn = prob.family.nodes
    assert res.x == pytest.approx((0.90, 0.50, 0.20, 0.05))
    t_ours = scipy_time(lagrange_coeffs(xn, [2, 0.90, 0.50, 0.20, 0.05, 0]))
    t_paper = scipy_time(lagrange_coeffs(xn, [2, 0.95, 0.50, 0.20, 0.05, 0]))
    assert res.objective == pytest.approx(t_ours, rel=1e-9)
    assert t_ours < t_paper - 6e-4
    assert res.info["finalists_cover_margin"]
    # every neighbour on the grid (+-1 step in each variable) is slower, independently
    d0 = np.array(prob.space.digits_of_values(res.x))
    for delta in itertools.product((-1, 0, 1), repeat=4):
        if any(delta):
            v = prob.space.values_of_digits(d0 + np.array(delta))
            assert scipy_time(lagrange_coeffs(xn, np.r_[2, v, 0])) > t_ours


def test_random_search_is_min_of_its_sample_and_seeded():
    prob = get_problem("paper-A", levels=11)
    r1 = qtraj.random_search(prob, 300, rng=42)
    r2 = qtraj.random_search(prob, 300, rng=42)
    r3 = qtraj.random_search(prob, 300, rng=43)
    def untimed(r):  # everything but the clock
        d = r.to_dict()
        return d | {"wall_time_s": 0, "info": {k: v for k, v in d["info"].items() if k != "phases_s"}}

    assert untimed(r1) == untimed(r2)
    assert r1.index != r3.index or r1.fun != r3.fun
    sample = prob.space.sample(300, rng=42)
    xn = prob.family.nodes
    T = [scipy_time(lagrange_coeffs(xn, np.r_[2, v, 0])) for v in prob.space.to_values(sample)]
    assert r1.index == int(sample[int(np.argmin(T))])
    assert r1.fun == pytest.approx(min(T), rel=1e-9)
    assert r1.nfev == 300 and r1.seed == 42 and r1.oracle_calls == 0


def test_hybrid_is_exhaustive_over_refined_grid():
    prob = get_problem("paper-A")
    res = qtraj.hybrid(prob, rng=5)
    st_random, st_fine = res.history
    assert st_random["samples"] == 5000
    # Example F's windows (4, 4, 20, 20 values), cut to the grid's bounds [0, 2] around the random stage's best
    steps = (0.05, 0.05, 0.01, 0.01)
    window = [sum(1 for j in range(-50, 51) if -0.1 - 1e-12 <= j * h < 0.1 - 1e-12 and -1e-12 <= c + j * h <= 2 + 1e-12)
              for c, h in zip(st_random["x"], steps, strict=True)]
    assert st_fine["levels"] == window and st_fine["N"] == math.prod(window) <= 6400
    assert res.nfev == 5000 + st_fine["N"]
    # independently: brute force over the refined grid around the random stage's best
    fine = prob.space.refine(st_random["x"], 0.1, (0.05, 0.05, 0.01, 0.01))
    bf = qtraj.exhaustive(prob.with_space(fine))
    assert res.fun == pytest.approx(min(bf.fun, st_random["fun"]))
    assert res.fun <= st_random["fun"]


def test_dp_equals_exhaustive_and_brute_force_on_piecewise_linear():
    for overrides in (dict(levels=7), dict(levels=[5, 6, 4, 7], nodes=4), dict(levels=9, nodes=1)):
        prob = get_problem("pwl-small", **overrides)
        dp = qtraj.dynamic_programming(prob)
        ex = qtraj.exhaustive(prob)
        # brute force with itertools and a direct sum of segment times
        x = prob.nodes
        ph = prob.physics
        best = (math.inf, None)
        for ys in itertools.product(*prob.space.values):
            yy = [2.0, *ys, 0.0]
            t = sum(float(ph.segment_time(x[k], yy[k], x[k + 1], yy[k + 1])) for k in range(len(yy) - 1))
            best = min(best, (t, ys))
        assert dp.fun == pytest.approx(best[0], rel=1e-12)
        assert ex.fun == pytest.approx(best[0], rel=1e-12)
        np.testing.assert_allclose(dp.x, best[1])
        assert dp.index == ex.index


def test_dp_scales_to_huge_spaces():
    prob = get_problem("pwl-20")
    assert prob.space.size == 201**19
    res = qtraj.dynamic_programming(prob)
    c = prob.physics.cycloid()
    assert c.time < res.objective < 1.01 * c.time
    # the DP optimum is a local optimum of the grid: no single-node move improves it
    d = prob.space.digits_of_values(res.x)
    for k in range(prob.space.ndim):
        for step in (-1, 1):
            dd = d.copy()
            dd[k] += step
            if 0 <= dd[k] < 201:
                assert prob.cost_values(prob.space.values_of_digits(dd)[None])[0] >= res.fun


def test_exhaustive_refuses_huge_space_with_estimate():
    with pytest.raises(ExhaustiveTooLarge, match=r"N = 4.35e\+27 states \(201\^12\) would take about .* years"):
        qtraj.exhaustive(get_problem("paper-C"))
    with pytest.raises(ValueError, match="no separable structure"):
        qtraj.dynamic_programming(get_problem("paper-A", levels=3))


def test_search_result_json_roundtrip():
    res = solve("paper-F", "exhaustive")
    back = SearchResult.from_json(res.to_json())
    assert back == res
    inf = res.replace(fun=math.inf, objective=math.inf)
    assert SearchResult.from_json(inf.to_json()) == inf
    with pytest.raises(ValueError, match="unknown SearchResult fields"):
        SearchResult.from_dict(res.to_dict() | {"bogus": 1})


def test_paper_f_grid_contains_paper_optimum():
    res = solve("paper-F", "exhaustive")
    assert res.x == pytest.approx((0.90, 0.50, 0.21, 0.04))  # the paper's Example F path
    assert res.nfev == 6400


def test_solve_rejects_unknown_method():
    with pytest.raises(ValueError, match="unknown 'nope'"):
        solve("paper-F", "nope")
    with pytest.raises(ValueError, match="unknown override"):
        get_problem("paper-F", nodes=3)
    with pytest.raises(ValueError, match="n_samples"):
        qtraj.random_search(get_problem("paper-F"), 10**6)
