"""polish=True: a bounded local method from the best grid state (qtraj.polish)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import minimize

from qtraj.methods import METHODS, solve
from qtraj.polish import polish_result
from qtraj.problems import get_problem
from qtraj.result import SearchResult

CASES = [
    ("pwl-small", {}, "dp", {}),
    ("pwl-small", {}, "exhaustive", {}),
    ("pwl-small", {"levels": 3}, "random", {"rng": 1, "n_samples": 5}),
    ("paper-A", {"levels": 5}, "exhaustive", {}),
    ("paper-D3", {"levels": 8}, "exhaustive", {}),
    ("paper-G", {"levels": 6, "nodes": 2}, "exhaustive", {}),
    ("paper-moon", {"levels": 5}, "exact", {"progress": False}),
]


@pytest.mark.parametrize(("preset", "over", "method", "kw"), CASES)
def test_polish_never_worse_and_feasible_within_bounds(preset, over, method, kw):
    problem = get_problem(preset, **over)
    plain = solve(problem, method, **kw)
    res = solve(problem, method, polish=True, **kw)
    assert np.array_equal(res.x_grid, plain.x) and res.fun_grid == plain.fun
    assert res.index == plain.index
    assert res.fun <= res.fun_grid  # never worse than the grid optimum
    assert math.isfinite(problem.accurate_cost(res.x))  # feasible
    assert res.fun == problem.accurate_cost(res.x)  # the accurate cost is reported
    for v, (lo, hi) in zip(res.x, problem.space.bounds, strict=True):
        assert lo <= v <= hi
    assert res.info["grid"]["fun"] == plain.fun
    if res.info["polish"]["improved"]:
        assert "off the grid" in res.message
    if preset == "paper-G":
        assert all(v >= 0 for v in res.x)  # r >= 0
        assert -res.fun <= math.pi / 18 + 1e-12  # no area beyond the circle's


def test_polish_is_an_option_of_every_method():
    for m in METHODS.values():
        assert "polish" in m.option_names


def _segment_time(xa, ya, xb, yb, y0=2.0, g=9.8):
    """Constant acceleration along the chord, from speed sqrt(2 g (y0 - ya))."""
    seg = math.hypot(xb - xa, yb - ya)
    a = g * (ya - yb) / seg
    va = math.sqrt(2 * g * max(y0 - ya, 0.0))
    if abs(a) < 1e-14:
        return seg / va
    disc = va * va + 2 * a * seg
    if disc < 0:
        return math.inf
    return (-va + math.sqrt(disc)) / a


def test_pwl_small_polish_matches_independent_scipy_minimize():
    problem = get_problem("pwl-small")
    res = solve(problem, "dp", polish=True)
    xs = np.linspace(0.0, math.pi, 5)

    def total(y):
        ys = [2.0, *y, 0.0]
        return sum(_segment_time(xs[k], ys[k], xs[k + 1], ys[k + 1]) for k in range(4))

    ref = minimize(total, np.full(3, 1.0), method="Powell", bounds=[(0.0, 2.0)] * 3,
                   options={"xtol": 1e-12, "ftol": 1e-15, "maxiter": 100000})
    assert abs(res.fun - ref.fun) < 1e-9
    assert np.allclose(res.x, ref.x, atol=1e-4)
    assert res.fun < res.fun_grid - 1e-3


def test_polish_json_round_trip():
    res = solve("pwl-small", "dp", polish=True)
    back = SearchResult.from_json(res.to_json())
    assert back == res
    assert np.array_equal(back.x_grid, res.x_grid) and back.fun_grid == res.fun_grid
    plain = solve("pwl-small", "dp")
    assert plain.x_grid is None and SearchResult.from_json(plain.to_json()) == plain


def test_polish_of_an_infeasible_grid_state_is_a_no_op():
    problem = get_problem("pwl-small")
    r = solve(problem, "dp")
    bad = r.replace(x=(2.0, 2.0, 2.0), fun=math.inf, objective=math.inf)
    out = polish_result(problem, bad)
    assert np.array_equal(out.x, bad.x) and out.fun == math.inf and out.fun_grid == math.inf


def test_cli_polish_json_prints_both():
    p = subprocess.run([sys.executable, "-m", "qtraj", "solve", "pwl-small", "--method", "dp", "--polish", "--json"],
                       capture_output=True, text=True, timeout=120, check=True)
    out = json.loads(p.stdout)
    assert out["grid"]["objective"] > out["polished"]["objective"]
    assert out["x_grid"] == out["grid"]["x"] and out["fun"] == out["polished"]["fun"]
    p = subprocess.run([sys.executable, "-m", "qtraj", "solve", "pwl-small", "--method", "dp", "--polish"],
                       capture_output=True, text=True, timeout=120, check=True)
    assert "grid optimum" in p.stdout and "polished" in p.stdout


def test_pwl_50_polish_matches_casadi_ipopt():
    ca = pytest.importorskip("casadi", reason="the CasADi comparison needs the 'polish' extra (casadi)")
    problem = get_problem("pwl-50")
    res = solve(problem, "dp", polish=True)
    n = 50
    xs = np.linspace(0.0, math.pi, n + 1)
    y = ca.MX.sym("y", n - 1)
    ys = ca.vertcat(2.0, y, 0.0)
    T = 0
    for k in range(n):
        ha, hb = 2.0 - ys[k], 2.0 - ys[k + 1]
        length = ca.sqrt((xs[k + 1] - xs[k]) ** 2 + (ys[k + 1] - ys[k]) ** 2)
        T += 2 * length / (math.sqrt(2 * 9.8) * (ca.sqrt(ha) + ca.sqrt(hb)))
    solver = ca.nlpsol("s", "ipopt", {"x": y, "f": T}, {"ipopt.print_level": 0, "print_time": 0, "ipopt.tol": 1e-12})
    start = 2.0 * (1 - xs[1:-1] / math.pi)
    sol = solver(x0=start, lbx=0.0, ubx=2.0 - 1e-9)
    assert abs(float(sol["f"]) - res.fun) < 1e-7


# ------------------------------------------------------------------ exact derivatives
def _central(f, x, h):
    return np.array([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(x.size)])


GRADIENT_CASES = [
    ("pwl-small", {}, "dp"),
    ("pwl-50", {}, "dp"),
    ("paper-A", {}, "exhaustive"),
    ("paper-B", {"levels": 11}, "exhaustive"),
    ("paper-D3", {}, "exhaustive"),
    ("paper-G", {}, "exhaustive"),
    ("paper-H", {}, "branch-and-bound"),
]


@pytest.mark.parametrize(("preset", "over", "method"), GRADIENT_CASES)
def test_cost_and_gradient_against_differences_and_the_batch_cost(preset, over, method):
    problem = get_problem(preset, **over)
    assert problem.has_gradient
    rng = np.random.default_rng(3)
    lo = np.array([b[0] for b in problem.space.bounds])
    hi = np.array([b[1] for b in problem.space.bounds])
    # feasible states near the grid's optimum, jittered
    base = np.asarray(solve(problem, method, **({"progress": False} if method == "branch-and-bound" else {})).x, dtype=float)
    tried = 0
    for _ in range(20):
        x = np.clip(base + 0.005 * (hi - lo) * rng.standard_normal(base.size), lo, hi)
        f, g = problem.cost_and_gradient(x)
        if not math.isfinite(f):
            continue
        tried += 1
        # the value is the batch cost (the same rule the searches use) ...
        if preset.startswith("paper-G") or preset.startswith("paper-H"):
            assert abs(f - problem.accurate_cost(x)) <= 1e-12 * abs(f)  # iso: a finer fixed rule than the batch
        else:
            assert abs(f - float(problem.cost_values(x[None, :])[0])) <= 1e-13 * abs(f)
        # ... and the gradient its derivative: central differences (error ~h^2: 1e-4 -> 1e-6 gains 1e4)
        scale = max(1.0, np.max(np.abs(g)))
        coarse = np.max(np.abs(g - _central(lambda y: problem.cost_and_gradient(y)[0], x, 1e-4)))
        fine = np.max(np.abs(g - _central(lambda y: problem.cost_and_gradient(y)[0], x, 1e-6)))
        assert fine <= 1e-6 * scale
        assert fine <= max(1e-3 * coarse, 1e-8 * scale)
        if tried >= 3:
            break
    assert tried >= 1


@pytest.mark.parametrize("preset", ["pwl-small", "paper-A", "paper-G"])
def test_gradient_by_complex_step(preset):
    """An independent check: the complex-step derivative Im f(x + i h e_k) / h of an
    independent complex re-implementation of each cost (exact to rounding, no cancellation)."""
    problem = get_problem(preset)
    x = np.asarray(solve(problem, "exhaustive" if not preset.startswith("pwl") else "dp").x, dtype=float)
    x = x + 0.003
    _, g = problem.cost_and_gradient(x)
    h = 1e-30
    if preset.startswith("pwl"):
        xs = problem.nodes

        def f(y):
            ys = np.concatenate([[2.0], y, [0.0]]).astype(complex)
            L = np.sqrt(np.diff(xs) ** 2 + np.diff(ys) ** 2)
            return np.sum(2 * L / (np.sqrt(2 * 9.8) * (np.sqrt(2.0 - ys[:-1]) + np.sqrt(2.0 - ys[1:]))))
    elif preset == "paper-A":
        def f(y):
            Qd = problem._cQ + y @ problem._BQ
            D = problem._cD + y @ problem._BD
            return np.sum(problem._wq * np.sqrt((1 + D**2) / Qd[:-1]))
    else:
        t, w = np.polynomial.legendre.leggauss(200)
        th = 0.75 * math.pi + 0.25 * math.pi * t
        Phi = np.array([b(th) for b in problem.basis])
        DPhi = np.array([b.deriv()(th) for b in problem.basis])

        def f(y):
            p, dp = y @ Phi, y @ DPhi
            L = np.sum(0.25 * math.pi * w * np.sqrt(p * p + dp * dp))
            return -0.5 * (math.pi / 3) ** 2 * (y @ problem._gram @ y) / L**2
    cs = np.array([np.imag(f(x + 1j * h * e)) / h for e in np.eye(x.size)])
    assert np.allclose(g, cs, rtol=1e-9, atol=1e-12)


def test_polish_uses_the_analytic_gradient_and_reports_the_accurate_cost():
    problem = get_problem("paper-A")
    res = solve(problem, "exhaustive", polish=True)
    rec = res.info["polish"]
    assert rec["gradient"].startswith("analytic")
    assert res.fun == problem.accurate_cost(res.x)
    assert rec["smooth_vs_accurate"] < 1e-13
    # the same optimum as a derivative-free solve of the accurate cost from the same start
    ref = minimize(problem.accurate_cost, np.asarray(res.x_grid), method="Nelder-Mead",
                   options={"xatol": 1e-10, "fatol": 1e-15, "maxiter": 20000, "maxfev": 20000})
    assert res.fun <= ref.fun + 1e-12


def test_grid_problem_user_gradient():
    from qtraj.problems.custom import GridProblem
    from qtraj.space import SearchSpace

    c = np.array([0.3, -0.2, 0.1])

    def cost(v):
        return float(np.sum((v - c) ** 2) + 0.1 * np.sum(v**4))

    def grad(v):
        return 2 * (v - c) + 0.4 * v**3

    space = SearchSpace.uniform([-1.0] * 3, [1.0] * 3, 5)
    with_g = GridProblem(cost, space, gradient=grad)
    without = GridProblem(cost, space)
    assert with_g.has_gradient and not without.has_gradient
    f, g = with_g.cost_and_gradient(np.array([0.1, 0.2, 0.3]))
    assert f == cost(np.array([0.1, 0.2, 0.3])) and np.allclose(g, grad(np.array([0.1, 0.2, 0.3])))
    a = solve(with_g, "exhaustive", polish=True)
    b = solve(without, "exhaustive", polish=True)
    assert a.info["polish"]["gradient"].startswith("analytic")
    assert abs(a.fun - b.fun) < 1e-10
    # maximize: the gradient is of the user's objective; qtraj negates both
    m = GridProblem(lambda v: -cost(v), space, gradient=lambda v: -grad(v), maximize=True)
    r = solve(m, "exhaustive", polish=True)
    assert abs(r.fun - a.fun) < 1e-10
    with pytest.raises(ValueError, match="gradient"):
        GridProblem(cost, space, gradient=lambda v: np.zeros(2)).cost_and_gradient(np.zeros(3))
    with pytest.raises(TypeError, match="gradient"):
        GridProblem(cost, space, gradient=3)
