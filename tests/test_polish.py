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
