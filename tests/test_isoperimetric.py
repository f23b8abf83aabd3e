"""The isoperimetric problem (paper, Section 6.2, Examples G, H, I).

Physics is checked against independent computations: scipy.integrate.quad on a polynomial
built by numpy's own interpolation, and the semicircle's closed form pi/18.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from numpy.polynomial import Polynomial
from scipy.integrate import quad

import qtraj
import qtraj.problems.isoperimetric as iso
from qtraj.classical import ExhaustiveTooLarge, exhaustive, hybrid, random_search
from qtraj.problems.registry import PRESETS, get_problem
from qtraj.space import SearchSpace

PI = math.pi
LEN = PI / 3
AREA_REF = PI / 18


# ------------------------------------------------------------------ independent physics
def interp(thetas_free, values):
    """The interpolating polynomial through (pi/2, 0) and the free nodes, by numpy."""
    th = np.concatenate([[PI / 2], thetas_free])
    r = np.concatenate([[0.0], values])
    return Polynomial.fit(th, r, len(th) - 1, domain=[PI / 2, PI], window=[-1, 1])


def quad_length(p):
    dp = p.deriv()
    return quad(lambda t: math.sqrt(p(t) ** 2 + dp(t) ** 2), PI / 2, PI, epsabs=1e-15, epsrel=1e-13, limit=400)[0]


def quad_area(p):
    return quad(lambda t: 0.5 * p(t) ** 2, PI / 2, PI, epsabs=1e-15, epsrel=1e-13, limit=400)[0]


def quad_scaled_area(thetas_free, values, length=LEN):
    p = interp(thetas_free, values)
    L = quad_length(p)
    return quad_area(p) * (length / L) ** 2


def dense_feasible(thetas_free, values):
    """r >= 0 on [pi/2, pi] judged on a dense sample (and r not identically 0)."""
    p = interp(thetas_free, values)
    r = p(np.linspace(PI / 2, PI, 20001))
    scale = max(np.max(np.abs(r)), 1e-300)
    return bool(np.any(np.abs(values) > 0) and r.min() >= -1e-9 * scale)


def dense_feasible_batch(thetas_free, V, npts=4001):
    """dense_feasible for many states at once (numpy's own Lagrange basis on a dense sample)."""
    n = len(thetas_free)
    ts = np.linspace(PI / 2, PI, npts)
    basis = np.array([interp(thetas_free, np.eye(n)[k])(ts) for k in range(n)])  # (n, npts)
    R = np.asarray(V) @ basis
    scale = np.maximum(np.max(np.abs(R), axis=1), 1e-300)
    return np.any(np.abs(V) > 0, axis=1) & (R.min(axis=1) >= -1e-9 * scale)


def free_thetas(n):
    return np.array([PI / 2 + k * PI / (2 * (n + 1)) for k in range(1, n + 1)])


# ------------------------------------------------------------------------------- presets
def test_presets_registered_with_the_right_sizes_and_paper_records():
    for name, n, area in [("paper-G", 3, 0.174442279371647), ("paper-H", 5, 0.174481616034558),
                          ("paper-I", 7, 0.174531915079274)]:
        assert PRESETS[name].family == "isoperimetric"
        p = get_problem(name)
        assert isinstance(p, iso.IsoperimetricLagrange)
        assert p.space.size == 101**n and p.space.ndim == n
        assert p.space.names == tuple(f"r{k}" for k in range(1, n + 1))
        assert p.maximize and p.objective_name == "area"
        assert p.paper is not None and p.paper.objective == area
        np.testing.assert_allclose(p.space.values[0], np.arange(101) / 100, atol=1e-15)
        np.testing.assert_allclose(p.thetas, iso.paper_thetas(n))
        assert p.reference()["objective"] == pytest.approx(AREA_REF, rel=1e-15)
        assert p.reference()["name"] == "semicircle"
    assert PRESETS["paper-G"].paper.error_percent == 0.052
    assert PRESETS["paper-H"].paper.size == "101^6"
    assert len(PRESETS["paper-H"].paper.extra["coefficients"]) == 6


def test_node_layout_matches_the_paper_tables():
    np.testing.assert_allclose(iso.paper_thetas(3), [PI / 2, 5 * PI / 8, 3 * PI / 4, 7 * PI / 8])
    np.testing.assert_allclose(iso.paper_thetas(5)[1:], [7 * PI / 12, 2 * PI / 3, 3 * PI / 4, 5 * PI / 6, 11 * PI / 12])
    np.testing.assert_allclose(iso.paper_thetas(7)[-1], 15 * PI / 16)


def test_overrides():
    p = get_problem("paper-H", levels=6, nodes=2)
    assert p.space.size == 36 and p.space.ndim == 2 and p.paper is None
    np.testing.assert_allclose(p.thetas, [PI / 2, PI / 2 + PI / 6, PI / 2 + PI / 3])
    p = get_problem("paper-G", levels=[3, 4, 5], b=2.0)
    assert p.space.levels == (3, 4, 5) and p.space.bounds[0] == (0.0, 2.0)
    p = get_problem("paper-G", length=2.0, quad_points=20)
    assert p.quad_points == 20
    assert p.reference()["objective"] == pytest.approx(4.0 / (2 * PI), rel=1e-15)
    p = get_problem("paper-G", nodes=[1.8, 2.2, 2.6, PI], levels=5)  # free abscissae, theta = pi allowed
    assert p.space.ndim == 4 and p.thetas[-1] == PI
    with pytest.raises(ValueError, match="thetas"):
        get_problem("paper-G", nodes=[2.0, 1.9])
    with pytest.raises(ValueError, match="thetas"):
        get_problem("paper-G", nodes=[1.5, 2.0])


def test_cli_solve(capsys):
    from qtraj.cli import main

    assert main(["solve", "paper-G", "--levels", "11"]) == 0
    out = capsys.readouterr().out
    assert "area" in out and "semicircle" in out and "coefficients" in out
    assert main(["solve", "paper-H", "--levels", "5", "--nodes", "2.0,2.5", "--json"]) == 0
    assert '"objective_name": "area"' in capsys.readouterr().out


@pytest.mark.parametrize("kw, msg", [
    ({"nodes": 0}, "nodes"), ({"nodes": 2.5}, "nodes"), ({"nodes": 21}, "nodes"),
    ({"levels": 1}, "levels"), ({"levels": [5, 5]}, "levels"), ({"levels": "x"}, "levels"),
    ({"b": 0}, "b"), ({"b": -1.0}, "b"), ({"b": float("nan")}, "b"), ({"b": "1"}, "b"),
    ({"length": 0.0}, "length"), ({"length": -1.0}, "length"), ({"length": True}, "length"),
    ({"quad_points": 2}, "quad_points"), ({"colour": 1}, "unknown override"),
])
def test_bad_preset_input_raises_valueerror(kw, msg):
    with pytest.raises(ValueError, match=msg):
        get_problem("paper-G", **kw)


def test_bad_problem_input_raises_valueerror():
    p = get_problem("paper-G", levels=6)
    with pytest.raises(ValueError, match="expected shape"):
        p.cost_values(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="finite"):
        p.cost_values(np.full((1, 3), np.nan))
    with pytest.raises(ValueError, match="node values"):
        p.accurate_cost([0.1, 0.2])
    with pytest.raises(ValueError, match="thetas"):
        iso.IsoperimetricLagrange("x", p.space, thetas=[2.0, 1.9, 2.5])
    with pytest.raises(ValueError, match="thetas"):
        iso.IsoperimetricLagrange("x", p.space, thetas=[2.0, 2.5])
    with pytest.raises(ValueError, match="range"):
        p.cost_range(5, 4)
    with pytest.raises(TypeError, match="IsoperimetricLagrange"):
        iso.branch_and_bound(get_problem("paper-A", levels=3))


# ------------------------------------------------------------------------------- physics
def test_semicircle_closed_form():
    # the semicircle r = -d cos(theta), d = 2 length / pi, by quadrature
    d = 2 * LEN / PI
    r = lambda t: -d * math.cos(t)  # noqa: E731
    L = quad(lambda t: math.sqrt(r(t) ** 2 + (d * math.sin(t)) ** 2), PI / 2, PI)[0]
    A = quad(lambda t: 0.5 * r(t) ** 2, PI / 2, PI)[0]
    assert L == pytest.approx(LEN, rel=1e-14)
    assert A == pytest.approx(AREA_REF, rel=1e-14)
    s = iso.Isoperimetric().semicircle()
    assert s.area == pytest.approx(AREA_REF, rel=1e-15) and s.length == pytest.approx(LEN, rel=1e-15)


def test_semicircle_shaped_node_values_give_pi_over_18():
    # node values on the semicircle (any scale): the interpolant is within ~1e-9 of it
    p = get_problem("paper-G", nodes=12, levels=3)
    v = 0.37 * -np.cos(p.thetas[1:])
    d = p.describe(v)
    assert d["feasible"]
    assert d["area"] == pytest.approx(AREA_REF, rel=1e-9)
    assert abs(d["error_percent"]) < 1e-7
    assert d["max_dev_vs_semicircle"] < 1e-7
    assert p.accurate_cost(v) == pytest.approx(-AREA_REF, rel=1e-9)
    assert p.cost_values(v[None, :])[0] == pytest.approx(-AREA_REF, rel=1e-9)
    # and the scaled curve's nodes are the semicircle's
    np.testing.assert_allclose(d["nodes_r"], -(2 / 3) * np.cos(p.thetas), atol=1e-8)


@pytest.mark.parametrize("n", [2, 3, 5, 7])
def test_area_and_length_against_scipy_quad(n):
    p = get_problem("paper-G", nodes=n, levels=11)
    rng = np.random.default_rng(n)
    u = -np.cos(p.thetas[1:])
    checked = 0
    for noise in [0.0, 0.001, 0.003, 0.01, 0.03, 0.1] * 3:
        v = np.clip(u * rng.uniform(0.5, 1.4) + rng.normal(0, noise, n), 0, None)
        if not dense_feasible(p.thetas[1:], v):
            continue
        ref = quad_scaled_area(p.thetas[1:], v)
        assert -p.accurate_cost(v) == pytest.approx(ref, rel=1e-11)
        # the batch rule (quad_points Gauss nodes) is accurate where it matters, near the
        # optimum (see batch_rtol); wiggly curves far from it (noisy node values) are
        # integrated less accurately, which only ever affects states far from the best
        rtol = p.batch_rtol if ref > 0.173 else 5e-2
        assert -p.cost_values(v[None, :])[0] == pytest.approx(ref, rel=rtol)
        pp = interp(p.thetas[1:], v)
        assert p.unscaled_length(v) == pytest.approx(quad_length(pp), rel=1e-12)
        assert p.unscaled_area_integral(v) == pytest.approx(2 * quad_area(pp), rel=1e-12)
        checked += 1
    assert checked >= 6


@pytest.mark.parametrize("name, opt", [("paper-G", [41, 75, 98]), ("paper-H", [23, 44, 62, 76, 85])])
def test_batch_error_near_the_optimum_is_within_batch_rtol(name, opt):
    p = get_problem(name)
    n = p.space.ndim
    D = np.array(list(itertools.product(range(-1, 2), repeat=n))) + np.array(opt)
    V = D / 100.0
    acc = np.array([p.accurate_cost(v) for v in V])
    c = p.cost_values(V)
    near = np.isfinite(acc) & (-acc > 0.173)
    assert near.sum() > 10
    assert np.max(np.abs(c[near] / acc[near] - 1)) < p.batch_rtol


@pytest.mark.parametrize("name", ["paper-G", "paper-H", "paper-I"])
def test_length_constraint_after_scaling(name):
    p = get_problem(name)
    n = p.space.ndim
    v = np.round(-np.cos(p.thetas[1:]) * 0.9, 2)
    r = p.curve(v)
    assert abs(r(PI / 2)) < 1e-12
    assert quad_length(r) == pytest.approx(LEN, rel=1e-11, abs=1e-10)
    d = p.describe(v)
    assert abs(d["length_scaled"] - LEN) < 1e-10
    # r = c p, with c = length / L[p]
    assert d["scale_c"] == pytest.approx(LEN / quad_length(interp(free_thetas(n), v)), rel=1e-11)
    # the printed form r = pi sum a_i theta^i reproduces the scaled curve
    a = np.array(d["coefficients"])
    ts = np.linspace(PI / 2, PI, 7)
    np.testing.assert_allclose(PI * Polynomial(a)(ts), r(ts), atol=1e-9)


def test_scale_invariance():
    p = get_problem("paper-H", levels=11)
    v = np.array([0.2, 0.3, 0.5, 0.6, 0.7])
    c1 = p.accurate_cost(v)
    assert p.accurate_cost(2.5 * v) == pytest.approx(c1, rel=1e-13)
    c = p.cost_values(np.array([v, 0.3 * v, 7 * v]))
    np.testing.assert_allclose(c, c[0], rtol=1e-13)
    # b does not change the optimum's digits (it rescales every state)
    r1 = exhaustive(get_problem("paper-G", levels=11))
    r2 = exhaustive(get_problem("paper-G", levels=11, b=3.0))
    assert r1.objective == pytest.approx(r2.objective, rel=1e-13)
    np.testing.assert_allclose(np.array(r2.x) / 3.0, r1.x, atol=1e-12)


def test_distinct_curves_counts_primitive_vectors():
    for L, n in [(6, 2), (11, 3), (21, 3)]:
        grid = np.array(list(itertools.product(range(L), repeat=n)))
        grid = grid[grid.any(axis=1)]
        prim = int(np.sum(np.gcd.reduce(grid, axis=1) == 1))
        dc = iso.distinct_curves(L, n)
        assert dc["curves"] == prim and dc["states"] == L**n
        assert dc["max_digit_face"] == L**n - (L - 1) ** n
    g = iso.distinct_curves(101, 3)
    assert 0.82 < g["fraction"] < 0.84  # ~ 1/zeta(3)


# ---------------------------------------------------------------------------- feasibility
def test_bernstein_certificate():
    assert iso.bernstein_nonnegative([1.0, -0.1, 1.0])
    assert not iso.bernstein_nonnegative([1.0, -3.0, 1.0])
    assert iso.bernstein_nonnegative([0.0, 0.0, 1.0])
    assert not iso.bernstein_nonnegative([-1e-3, 1.0, 1.0])
    rng = np.random.default_rng(5)
    t = np.linspace(0, 1, 4001)
    from math import comb
    for _ in range(300):
        m = int(rng.integers(1, 7))
        b = rng.normal(0.6, 1.0, m + 1)
        vals = sum(b[j] * comb(m, j) * t**j * (1 - t) ** (m - j) for j in range(m + 1))
        if abs(vals.min()) < 1e-6:
            continue
        assert iso.bernstein_nonnegative(b) == bool(vals.min() >= 0)
    with pytest.raises(ValueError):
        iso.bernstein_nonnegative([])


def test_feasibility_is_checked_between_and_beyond_the_nodes():
    p = get_problem("paper-G", levels=101)
    # nonnegative node values whose interpolant dips below zero (between, and after the last node)
    for v in ([0.0, 0.0, 1.0], [1.0, 1.0, 0.0], [0.5, 0.0, 0.5], [0.02, 0.9, 0.1]):
        v = np.array(v)
        assert not dense_feasible(p.thetas[1:], v)
        assert p.accurate_cost(v) == math.inf
        assert p.cost_values(v[None, :])[0] == math.inf
        assert not p.describe(v)["feasible"]
    assert p.cost_values(np.zeros((1, 3)))[0] == math.inf  # the zero state: no curve
    assert p.accurate_cost(np.zeros(3)) == math.inf
    assert p.cost_values(np.array([[-0.01, 0.5, 0.6]]))[0] == math.inf  # negative node value
    v = np.array([0.26, 0.47, 0.62])
    assert dense_feasible(p.thetas[1:], v) and np.isfinite(p.cost_values(v[None, :])[0])


def test_batch_kernels_agree_with_each_other_and_with_dense_feasibility():
    p = get_problem("paper-G", levels=21)
    c = p.cost_range(0, p.space.size)
    V = p.space.values_of_digits(p.space.digits_range(0, p.space.size))
    np.testing.assert_array_equal(np.isfinite(c), np.isfinite(p.cost_values(V)))
    f = np.isfinite(c)
    np.testing.assert_allclose(c[f], p.cost_values(V)[f], rtol=1e-13)
    assert np.array_equal(dense_feasible_batch(p.thetas[1:], V), f)
    for a, b in [(0, p.space.size), (100, 3000), (5000, 5001)]:
        idx, top = p.range_topk(a, b, 16)
        ref = np.sort(c[a:b])[: min(16, b - a)]
        np.testing.assert_allclose(np.sort(top), ref, rtol=1e-13)
        assert np.all((idx >= a) & (idx < b))


# ------------------------------------------------------------------------------- searches
@pytest.mark.parametrize("levels, nodes", [(6, 2), (6, 3), (9, 3)])
def test_exhaustive_equals_quad_brute_force(levels, nodes):
    p = get_problem("paper-G", levels=levels, nodes=nodes)
    th = p.thetas[1:]
    best, best_v = -1.0, None
    V = p.space.values_of_digits(p.space.digits_range(0, p.space.size))
    acc = np.array([p.accurate_cost(v) for v in V])
    for v, a in zip(V, acc, strict=True):
        feas = dense_feasible(th, v)
        assert feas == np.isfinite(a)
        if feas:
            area = quad_scaled_area(th, v)
            assert -a == pytest.approx(area, rel=1e-10)
            if area > best + 1e-12:
                best, best_v = area, v
    res = exhaustive(p)
    assert res.objective == pytest.approx(best, rel=1e-11)
    # the same curve (states on one ray tie)
    x = np.array(res.x)
    assert np.allclose(x / np.linalg.norm(x), best_v / np.linalg.norm(best_v), atol=1e-12)


def test_exhaustive_paper_g_is_fast_and_finds_the_grid_optimum():
    p = get_problem("paper-G")
    exhaustive(get_problem("paper-G", levels=5))  # compile outside the timing
    res = exhaustive(p)
    assert res.wall_time_s < 2.0
    assert res.x == pytest.approx((0.41, 0.75, 0.98))
    assert res.objective == pytest.approx(0.17452870029264667, rel=1e-12)
    assert res.objective == pytest.approx(quad_scaled_area(p.thetas[1:], np.array(res.x)), rel=1e-11)
    # better than the paper's printed Example G (its curve is not on the grid)
    assert res.objective > p.paper.objective


def test_exhaustive_paper_h_is_not_refused_and_paper_i_is():
    h = get_problem("paper-H")
    assert h.space.size / h.exhaustive_rate < 1800
    with pytest.raises(ExhaustiveTooLarge):
        exhaustive(get_problem("paper-I"))


@pytest.mark.parametrize("levels, nodes", [(11, 3), (21, 3), (13, 4), (9, 7), (17, 5)])
def test_branch_and_bound_equals_exhaustive(levels, nodes):
    p = get_problem("paper-G", levels=levels, nodes=nodes)
    ex = exhaustive(p)
    bb = iso.branch_and_bound(p)
    assert bb.info["certified"]
    assert bb.objective == pytest.approx(ex.objective, rel=1e-12)
    assert bb.method == "branch-and-bound" and bb.index == int(p.space.index_of_values(bb.x))


def test_branch_and_bound_paper_g():
    p = get_problem("paper-G")
    bb = iso.branch_and_bound(p, root_depth=4)
    assert bb.x == pytest.approx((0.41, 0.75, 0.98))
    assert bb.objective == pytest.approx(0.17452870029264667, rel=1e-12)
    assert bb.info["boxes_bounded"] < 1e5  # vs ~1e6 states
    # in consecutive groups, from a poor incumbent: the same optimum
    bb2 = iso.branch_and_bound(p, root_depth=6, batches=5, progress=False, incumbent=[0.1, 0.2, 0.3])
    assert np.array_equal(bb2.x, bb.x) and bb2.info["certified"]
    with pytest.raises(ValueError, match="batches"):
        iso.branch_and_bound(p, batches=0)
    with pytest.raises(ValueError, match="tau"):
        iso.branch_and_bound(p, tau=0.5)


def test_random_and_hybrid_are_seeded_and_reproducible():
    p = get_problem("paper-G")
    a = random_search(p, 400, rng=11)
    b = random_search(p, 400, rng=11)
    assert np.array_equal(a.x, b.x) and a.fun == b.fun and a.seed == 11
    assert a.objective <= 0.17452870029264667 + 1e-15
    h1 = hybrid(p, 300, rng=4)
    h2 = hybrid(p, 300, rng=4)
    assert np.array_equal(h1.x, h2.x) and h1.fun == h2.fun
    assert h1.objective >= random_search(p, 300, rng=4).objective - 1e-15
    # the refined grid of the hybrid method may hold negative values: they are infeasible
    fine = p.with_space(SearchSpace([[-0.01, 0.0, 0.26], [0.47], [0.62]]))
    c = fine.cost_values(fine.space.values_of_digits(fine.space.digits_range(0, 3)))
    assert c[0] == math.inf and np.isfinite(c[2])


def test_solve_and_results_roundtrip():
    r = qtraj.solve(get_problem("paper-G", levels=11), "exhaustive")
    assert r.objective_name == "area" and r.fun == -r.objective
    assert np.array_equal(qtraj.SearchResult.from_json(r.to_json()).x, r.x)


# ---------------------------------------------------------------------- the paper's claims
@pytest.mark.parametrize("name", ["paper-G", "paper-H"])
def test_paper_printed_polynomials(name):
    rec = PRESETS[name].paper
    a = np.array(rec.extra["coefficients"])
    r = Polynomial(PI * a)
    assert abs(r(PI / 2)) < 1e-13  # r(pi/2) = 0
    assert quad_length(r) == pytest.approx(LEN, abs=1e-12)  # length pi/3
    assert quad_area(r) == pytest.approx(rec.objective, abs=1e-12)  # the printed area
    assert 100 * (AREA_REF - rec.objective) / AREA_REF == pytest.approx(rec.error_percent, abs=5e-4)
    # rounded node values as printed
    n = len(a) - 1
    np.testing.assert_allclose(r(free_thetas(n)), rec.x, atol=0.005)
    # no grid state lies on the printed curve's ray: its nodes are not a multiple of 0.01-grid digits
    v = r(free_thetas(n))
    for M in range(1, 101):
        dig = v / v.max() * M
        assert np.max(np.abs(dig - np.round(dig))) > 1e-6


def test_describe_reports_the_paper_form():
    p = get_problem("paper-G")
    d = p.describe([0.41, 0.75, 0.98])
    for key in ("area", "error_percent", "scale_c", "coefficients", "nodes_r", "rmse_vs_semicircle",
                "max_dev_vs_semicircle", "primitive_digits", "same_curve_states"):
        assert key in d
    assert d["error_percent"] == pytest.approx(100 * (AREA_REF - d["area"]) / AREA_REF)
    assert d["primitive_digits"] == [41, 75, 98] and d["same_curve_states"] == 1
    assert p.describe([0.19, 0.35, 0.46])["same_curve_states"] == 2  # (0.38, 0.70, 0.92) too
    x, y = p.path_xy([0.41, 0.75, 0.98], n=5)
    assert x[0] == pytest.approx(0.0, abs=1e-12) and y[-1] == pytest.approx(0.0, abs=1e-12)
    assert x[-1] < 0
