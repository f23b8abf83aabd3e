"""Problems without a feasible state, and answers that must stay on (or inside) their grid.

Every method of :data:`qtraj.methods.METHODS`, on an infeasible instance of every problem
family, gives ``success=False``, ``fun = inf``, a state of the grid as ``x``, and one of the
two messages of :mod:`qtraj.result`: "no feasible state exists on this grid" (the search
covered the grid) or "no feasible state found among the n sampled states (of N = ...)".
A grid with exactly one feasible state gives that state. The hybrid methods' refined grids
stay inside the original bounds, contain the first stage's state, and say when the answer
is a state of the refined grid only.
"""

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import quad

import qtraj
from _independent import lagrange_coeffs, scipy_time
from qtraj.methods import METHODS
from qtraj.problems.custom import GridProblem, tabulate_term
from qtraj.result import NO_FEASIBLE_FOUND, NO_FEASIBLE_STATE, no_feasible_message
from qtraj.space import SearchSpace

PROVING = {"exhaustive", "dp", "durr-hoyer", "exact", "branch-and-bound"}
SAMPLING = {"random", "quantum-random"}
TWO_STAGE = {"hybrid", "quantum-hybrid"}
assert PROVING | SAMPLING | TWO_STAGE == set(METHODS)

# ------------------------------------------------------------------ instances
XS = np.linspace(0.0, 1.0, 5)


def _walled_fuel(h):
    """A hop over a wall at the second node: infeasible when ``|h2| < 0.3``."""
    if abs(h[1]) < 0.3:
        return math.inf
    ys = np.concatenate([[0.0], h, [0.0]])
    return float(np.sum(np.hypot(np.diff(XS), np.diff(ys))))


def _walled_terms(space):
    seg = np.diff(XS)
    return 0.0, [
        tabulate_term(space, (0,), lambda a: np.hypot(seg[0], a)),
        tabulate_term(space, (0, 1), lambda a, b: np.hypot(seg[1], b - a)),
        tabulate_term(space, (1,), lambda b: np.where(np.abs(b) < 0.3, np.inf, 0.0)),
        tabulate_term(space, (1, 2), lambda a, b: np.hypot(seg[2], b - a)),
        tabulate_term(space, (2,), lambda a: np.hypot(seg[3], a)),
    ]


def _brachistochrone_above_start():
    # start at height 0.5: every node height >= 0.6 climbs above it (infeasible by definition)
    p = qtraj.get_problem("paper-A", levels=4, nodes=2, start=(0, 0.5), end=(math.pi, 0))
    return p.with_space(SearchSpace.uniform([0.6, 0.6], [2.0, 2.0], 4, names=["y1", "y2"]))


def infeasible_cases():
    """family -> (problem with no feasible state, why)."""
    return {
        # the issue's instance: one state, the midpoint 1.0 of [0, 2], above the start height 0.5
        "brachistochrone-issue": qtraj.get_problem("paper-A", levels=1, nodes=2, start=(0, 0.5), end=(math.pi, 0)),
        "brachistochrone": _brachistochrone_above_start(),
        "piecewise-linear": qtraj.get_problem("pwl-small", levels=4, start=(0, 0.5)).with_space(
            SearchSpace.uniform([0.6] * 3, [2.0] * 3, 4, names=["y1", "y2", "y3"])),
        # r < 0 at every node
        "isoperimetric": qtraj.get_problem("paper-G", levels=4).with_space(
            SearchSpace.uniform([-1.0] * 3, [-0.1] * 3, 4, names=["r1", "r2", "r3"])),
        # r1 = 0, r2 > 0: the quadratic through (pi/2, 0), (theta1, 0), (theta2, r2) dips below 0 in between
        "isoperimetric-dip": qtraj.get_problem("paper-G", nodes=2, levels=4).with_space(
            SearchSpace([[0.0], [0.25, 0.5, 0.75, 1.0]], names=["r1", "r2"])),
        # controls -15 / -0.1 only: no soft landing
        "moon": qtraj.get_problem("paper-moon", levels=2),
        # t1 > t2: switching times not increasing
        "moon-switch": qtraj.get_problem("paper-moon-switch", levels=2, t1=[150.0], t2=[100.0], t3=[200.0]),
        "custom": GridProblem(_walled_fuel, SearchSpace.uniform([-0.25] * 3, [0.25] * 3, 5, names=["h1", "h2", "h3"]),
                              name="walled", objective_name="fuel", separable=_walled_terms),
        "custom-maximize": GridProblem(lambda v: -math.inf, SearchSpace.uniform([0.0] * 2, [1.0] * 2, 3),
                                       name="nothing", maximize=True),
    }


_CASES = infeasible_cases()


def _options(method, prob):
    n = min(3, prob.space.size)
    quantum = {"backend": "ideal", "rng": 1}
    return {"random": {"rng": 1, "n_samples": n}, "hybrid": {"rng": 1, "n_samples": n},
            "durr-hoyer": quantum, "quantum-random": {**quantum, "n_samples": n},
            "quantum-hybrid": {**quantum, "n_samples": n}, "exact": {"progress": False},
            "branch-and-bound": {"progress": False, "root_depth": 2}}.get(method, {})


def _on_grid(space, x):
    """Independently of qtraj: every value of ``x`` is one of its variable's grid values."""
    return len(x) == space.ndim and all(np.any(np.isclose(v, xv, rtol=0, atol=1e-9))
                                        for v, xv in zip(space.values, x, strict=True))


def _pairs():
    for fam, prob in _CASES.items():
        for name, m in METHODS.items():
            if m.requires is None or prob.supports(m.requires):
                yield fam, name


def test_every_family_has_cases_for_its_special_methods():
    pairs = set(_pairs())
    assert {m for _, m in pairs} == set(METHODS)  # dp, exact and branch-and-bound included
    assert {fam for fam, _ in pairs} >= {"brachistochrone", "isoperimetric", "moon", "custom"}


def test_the_instances_are_infeasible_by_brute_force():
    # independent where the definition allows: heights above the start, negative radii, the wall
    p = _CASES["brachistochrone"]
    xn = p.family.nodes
    for v in itertools.product(*p.space.values):
        assert scipy_time(lagrange_coeffs(xn, [0.5, *v, 0.0]), y0=0.5) == math.inf
    for v in itertools.product(*_CASES["custom"].space.values):
        assert abs(v[1]) < 0.3
    assert all(np.all(v < 0) for v in _CASES["isoperimetric"].space.values)
    for prob in _CASES.values():  # and by every state's accurate cost
        V = prob.space.to_values(np.arange(prob.space.size))
        assert all(prob.accurate_cost(v) == math.inf for v in V), prob.name


@pytest.mark.parametrize("family, method", list(_pairs()))
def test_no_feasible_state_gives_one_clear_outcome(family, method):
    prob = _CASES[family]
    r = qtraj.solve(prob, method, **_options(method, prob))
    assert r.success is False and r.fun == math.inf and r.method == method
    assert r.objective == (-math.inf if prob.maximize else math.inf)
    # x is a state of the original grid, and index is that state
    assert _on_grid(prob.space, r.x), r.x
    np.testing.assert_allclose(prob.space.to_values(np.array([r.index]))[0], r.x)
    N = prob.space.size
    n = min(3, N)
    if method in PROVING or (method in SAMPLING and n == N):
        assert r.message == "no feasible state exists on this grid"
    elif method in SAMPLING:
        assert r.message == f"no feasible state found among the {n} sampled states (of N = {N:,})"
    else:
        first = ("no feasible state exists on this grid" if n == N
                 else f"no feasible state found among the {n} sampled states (of N = {N:,})")
        M = r.info["refined_grid"]["N"]
        assert r.message == f"{first}; none on the refined grid around the first stage's state ({M:,} state" \
                            f"{'s' if M != 1 else ''}) either"
        assert r.info["on_original_grid"] is True and r.info["index_space"] == "coarse"
    assert r.message.startswith("no feasible state")


@pytest.mark.parametrize("family", ["brachistochrone", "piecewise-linear", "isoperimetric", "custom"])
def test_durr_hoyer_on_aer_runs_no_circuit_without_a_feasible_state(family):
    # no oracle can mark a state: the table oracle refuses to compile, the search reports why
    prob = _CASES[family]
    for method, kw in (("durr-hoyer", {}), ("quantum-random", {"n_samples": 3})):
        r = qtraj.solve(prob, method, backend="aer", rng=0, **kw)
        assert r.success is False and r.fun == math.inf and r.circuits_run == 0 and r.oracle_calls == 0
        assert _on_grid(prob.space, r.x)
        assert r.message.startswith("no feasible state")
    assert qtraj.solve(prob, "durr-hoyer", backend="aer", rng=0).message == NO_FEASIBLE_STATE


def test_a_durr_hoyer_run_that_misses_the_feasible_states_says_it_sampled():
    # one feasible state among 64; a zero budget measures nothing beyond the first random state
    space = SearchSpace.uniform([0.0] * 3, [3.0] * 3, 4)
    prob = GridProblem(lambda v: 1.0 if tuple(v) == (1.0, 2.0, 3.0) else math.inf, space, name="needle")
    seed = next(s for s in range(100) if not qtraj.solve(prob, "durr-hoyer", backend="ideal", rng=s, budget=0).success)
    r = qtraj.solve(prob, "durr-hoyer", backend="ideal", rng=seed, budget=0)
    assert r.fun == math.inf and r.message == "no feasible state found among the 1 sampled state (of N = 64)"
    assert tuple(qtraj.solve(prob, "durr-hoyer", backend="ideal", rng=seed).x) == (1.0, 2.0, 3.0)


def test_messages_are_defined_once():
    assert NO_FEASIBLE_STATE == "no feasible state exists on this grid"
    assert NO_FEASIBLE_FOUND.format(n=5000, N=2_825_761) == \
        "no feasible state found among the 5,000 sampled states (of N = 2,825,761)"
    assert no_feasible_message(None, 10) == no_feasible_message(10, 10) == NO_FEASIBLE_STATE
    assert no_feasible_message(3, 10) == "no feasible state found among the 3 sampled states (of N = 10)"


# ----------------------------------------------------- exactly one feasible state
def test_exhaustive_returns_the_only_feasible_brachistochrone_state():
    # the issue's second instance (start height 0.2: 9 states), and a 25-state grid (> 16 finalists)
    for levels in (3, 5):
        p = qtraj.get_problem("paper-A", levels=levels, nodes=2, start=(0, 0.2), end=(math.pi, 0))
        xn = p.family.nodes
        times = {v: scipy_time(lagrange_coeffs(xn, [0.2, *v, 0.0]), y0=0.2) for v in itertools.product(*p.space.values)}
        feasible = [v for v, t in times.items() if t < math.inf]
        assert feasible == [(0.0, 0.0)]
        r = qtraj.exhaustive(p)
        assert r.success and r.message == "" and r.info["finalists_cover_margin"]
        assert tuple(r.x) == (0.0, 0.0) and r.fun == pytest.approx(times[(0.0, 0.0)], rel=1e-9)


def _polar_area_if_feasible(thetas, r_nodes, length=math.pi / 3):
    """Independently: the curve through (pi/2, 0) and the nodes, scaled to ``length``; its area, or
    inf when r < 0 somewhere on [pi/2, pi] (dense sampling)."""
    th = np.r_[math.pi / 2, thetas]
    c = np.polynomial.polynomial.polyfit(th, np.r_[0.0, r_nodes], len(th) - 1)
    p = np.polynomial.Polynomial(c)
    t = np.linspace(math.pi / 2, math.pi, 20001)
    if p(t[1:]).min() < -1e-12 or np.all(p(t) == 0):
        return math.inf
    dp = p.deriv()
    L = quad(lambda s: math.hypot(p(s), dp(s)), math.pi / 2, math.pi, epsabs=0, epsrel=1e-13, limit=200)[0]
    integral = quad(lambda s: p(s) ** 2, math.pi / 2, math.pi, epsabs=0, epsrel=1e-13)[0]
    return 0.5 * integral * (length / L) ** 2


def test_exhaustive_and_branch_and_bound_return_the_only_feasible_isoperimetric_state():
    g = qtraj.get_problem("paper-G", nodes=2, levels=4)
    p = g.with_space(SearchSpace([[0.0, 0.5], [0.25, 0.5]], names=["r1", "r2"]))
    areas = {v: _polar_area_if_feasible(g.thetas[1:], v) for v in itertools.product(*p.space.values)}
    assert [v for v, a in areas.items() if a < math.inf] == [(0.5, 0.5)]
    for method, kw in (("exhaustive", {}), ("branch-and-bound", {"progress": False, "root_depth": 1})):
        r = qtraj.solve(p, method, **kw)
        assert r.success and tuple(r.x) == (0.5, 0.5), method
        assert r.objective == pytest.approx(areas[(0.5, 0.5)], rel=1e-9)


def test_exhaustive_and_exact_return_the_only_feasible_moon_state():
    # of the 3 soft landings on the levels=3 grid, only (-0.1, -7.55, -15) uses these values
    p = qtraj.get_problem("paper-moon", levels=3).with_space(SearchSpace([[-0.1, -7.55], [-7.55], [-15.0, -0.1]],
                                                                         names=["a2", "a3", "a4"]))
    V = p.space.to_values(np.arange(p.space.size))
    assert [tuple(v) for v in V if p.accurate_cost(v) < math.inf] == [(-0.1, -7.55, -15.0)]
    for method, kw in (("exhaustive", {}), ("exact", {"progress": False})):
        r = qtraj.solve(p, method, **kw)
        assert r.success and tuple(r.x) == (-0.1, -7.55, -15.0) and r.message == "", method


def test_every_exhaustive_method_returns_the_only_feasible_custom_state():
    # 100 states, more than exhaustive's 16 finalists; the other 99 are +inf
    space = SearchSpace.uniform([0.0, 0.0], [9.0, 9.0], 10)

    def cost(v):
        return 2.5 if tuple(v) == (7.0, 3.0) else math.inf

    def terms(sp):
        return 0.0, [tabulate_term(sp, (0, 1), lambda a, b: np.where((a == 7.0) & (b == 3.0), 2.5, np.inf))]

    prob = GridProblem(cost, space, name="needle", separable=terms)
    for method, kw in (("exhaustive", {}), ("dp", {}), ("durr-hoyer", {"backend": "ideal", "rng": 0}),
                       ("random", {"n_samples": 100, "rng": 0})):
        r = qtraj.solve(prob, method, **kw)
        assert r.success and tuple(r.x) == (7.0, 3.0) and r.fun == 2.5 and r.message == "", method


# ------------------------------------------------------------ refined grids
def _window(c, r, h, lo, hi):
    """Independently: the refined values c + j h, -r <= j h < r, inside [lo, hi]."""
    jm = int(math.ceil(r / h)) + 1
    return sorted(round(c + j * h, 12) for j in range(-jm, jm + 1)
                  if (-r - 1e-12 <= j * h < r - 1e-12 or j == 0) and lo - 1e-9 <= c + j * h <= hi + 1e-9)


def test_refine_stays_inside_the_bounds_keeping_the_step():
    sp = SearchSpace.uniform([-15.0] * 3, [-0.1] * 3, 2, names=["a2", "a3", "a4"])
    fine = sp.refine((-0.1, -15.0, -0.1), 0.25, 0.01)
    assert fine.bounds == ((-0.35, -0.1), (-15.0, -14.76), (-0.35, -0.1))
    for v in fine.values:
        np.testing.assert_allclose(np.diff(v), 0.01, atol=1e-9)
    # the issue's values: a3 = -15.25 (step 0.25 around -15) and a2 = -0.01 are outside [-15, -0.1]
    coarse = sp.refine((-0.1, -15.0, -15.0), 1.0, 0.25)
    assert coarse.values[1].min() == -15.0 and coarse.values[0].max() == -0.1
    assert -15.25 not in coarse.values[1] and not np.any(np.isclose(fine.values[0], -0.01))
    # Example F's grid (the window is inside [0, 2]) is unchanged
    paper = SearchSpace.uniform([0.0] * 4, [2.0] * 4, 41)
    assert paper.refine((0.90, 0.55, 0.30, 0.10), 0.1, (0.05, 0.05, 0.01, 0.01)).levels == (4, 4, 20, 20)
    # near a bound: the independent window, against the unclipped one
    f = paper.refine((0.90, 0.55, 0.30, 0.05), 0.1, (0.05, 0.05, 0.01, 0.01))
    assert f.values[3].tolist() == _window(0.05, 0.1, 0.01, 0.0, 2.0) and f.levels == (4, 4, 20, 15)
    assert paper.refine((0.90, 0.55, 0.30, 0.05), 0.1, (0.05, 0.05, 0.01, 0.01), clip=False).values[3].min() == -0.05
    # a variable with a single value keeps it; the center is always a state of the refined grid
    one = SearchSpace([[1.0], [0.0, 1.0, 2.0]]).refine((1.0, 2.0), 2.0, 0.2)
    assert one.values[0].tolist() == [1.0] and one.values[1].max() == 2.0
    assert sp.refine(0, 1e-3, 0.5).values[0].tolist() == [-15.0]  # a window narrower than a step: the center
    with pytest.raises(ValueError, match="center: variable 'a3' .* outside the grid's bounds"):
        sp.refine((-0.1, -16.0, -0.1), 0.25, 0.01)


#: preset, overrides, samples; the moon's levels=2 grid has no feasible state, and with start height 0.2
#: the refined grids' only feasible state, (0, 0), is on the original grid (every other value is >= 0.2)
HYBRID_PRESETS = [
    ("paper-moon", {"levels": 2}, 4), ("paper-moon", {"levels": 3}, 10), ("paper-moon", {"levels": 6}, 50),
    ("paper-A", {"levels": 5, "nodes": 2}, 10), ("paper-A", {"levels": 3, "nodes": 2, "start": (0, 0.2)}, 4),
    ("paper-G", {"levels": 6, "nodes": 2}, 10), ("paper-G", {"levels": 11}, 30),
]
ALWAYS_ON_THE_GRID = {("paper-moon", 2), ("paper-A", 3)}


def _check_two_stage(prob, r):
    bounds = [(float(v.min()), float(v.max())) for v in prob.space.values]
    # inside the original box, whatever the grid
    assert all(lo - 1e-12 <= x <= hi + 1e-12 for x, (lo, hi) in zip(r.x, bounds, strict=True)), (r.x, bounds)
    one, two = r.history[0], r.history[1]
    grid = r.info["refined_grid"]
    assert all(lo - 1e-12 <= a <= b <= hi + 1e-12 for (a, b), (lo, hi) in zip(grid["bounds"], bounds, strict=True))
    # the refined grid is the independent window around the first stage's state: it contains that state
    fine = prob.space.refine(one["x"], two["radius"], two["step"])
    for k, (c, rad, h) in enumerate(zip(one["x"], two["radius"], two["step"], strict=True)):
        assert np.allclose(fine.values[k], _window(c, rad, h, *bounds[k]), atol=1e-12)
        assert np.any(np.isclose(fine.values[k], c, atol=1e-12))
    assert list(fine.levels) == two["levels"] == grid["levels"] and fine.size == grid["N"]
    # so the refined answer is no worse than the first stage's
    assert r.fun <= one["fun"]
    if r.info["index_space"] == "refined":
        assert two["fun"] <= one["fun"] and r.fun == two["fun"]
    # the result says which grid x is a state of
    on = _on_grid(prob.space, r.x)
    assert r.info["on_original_grid"] is on
    assert ("x is a state of the refined grid" in r.message) is (not on and r.success)
    assert _on_grid(fine, r.x) or r.info["index_space"] == "coarse"


@pytest.mark.parametrize("name, overrides, samples", HYBRID_PRESETS)
def test_hybrid_answers_stay_inside_the_original_bounds(name, overrides, samples):
    prob = qtraj.get_problem(name, **overrides)
    off = 0
    for seed in range(6):
        r = qtraj.solve(prob, "hybrid", n_samples=samples, rng=seed)
        _check_two_stage(prob, r)
        off += not r.info["on_original_grid"]
    if (name, overrides["levels"]) in ALWAYS_ON_THE_GRID:
        assert off == 0
    else:
        assert off > 0  # the property is exercised on refined states, not only on coarse ones


@pytest.mark.parametrize("name, overrides, samples", [HYBRID_PRESETS[0], HYBRID_PRESETS[3], HYBRID_PRESETS[5]])
def test_quantum_hybrid_answers_stay_inside_the_original_bounds(name, overrides, samples):
    prob = qtraj.get_problem(name, **overrides)
    for seed in range(3):
        r = qtraj.solve(prob, "quantum-hybrid", n_samples=samples, backend="ideal", rng=seed, radius=0.5 if
                        name == "paper-moon" else None, step=0.05 if name == "paper-moon" else None)
        _check_two_stage(prob, r)


def test_the_issue_commands_stay_on_their_bounds():
    # qtraj solve paper-moon --levels 2 --method hybrid --seed 1 --samples 4 (a3 = -15.25 before)
    r = qtraj.solve(qtraj.get_problem("paper-moon", levels=2), "hybrid", rng=1, n_samples=4)
    assert all(-15.0 <= x <= -0.1 for x in r.x) and not r.success and r.message.startswith("no feasible state")
    # --levels 6 --samples 50 (a2 = -0.01 before)
    r = qtraj.solve(qtraj.get_problem("paper-moon", levels=6), "hybrid", rng=1, n_samples=50)
    assert all(-15.0 <= x <= -0.1 for x in r.x) and r.success
    assert r.info["on_original_grid"] is False and "x is a state of the refined grid" in r.message
    # the issue's first instance: hybrid returned (-0.6, -0.6), outside [0, 2], with success=True
    p = qtraj.get_problem("paper-A", levels=1, nodes=2, start=(0, 0.5), end=(math.pi, 0))
    r = qtraj.solve(p, "hybrid", rng=1)
    assert tuple(r.x) == (1.0, 1.0) and not r.success and r.info["refined_grid"]["N"] == 1


# ------------------------------------------------------------ huge grids
def test_random_sampling_on_grids_beyond_int64():
    # 201^12 ~ 4.3e27 states (Python-int indices) and 2^62 (the int64 limit)
    for space in (SearchSpace.uniform([0.0] * 12, [2.0] * 12, 201), SearchSpace([range(2)] * 62)):
        idx = space.sample(4000, rng=7)
        assert len({int(i) for i in idx}) == 4000 and all(0 <= int(i) < space.size for i in idx)
        d = space.digits(idx)
        assert np.array_equal(space.index(d), idx)
        # each digit uniform: chi-square over its levels (bins of 201 values grouped by 20)
        for k in range(3):
            L = space.levels[k]
            counts = np.bincount(d[:, k] * min(L, 10) // L, minlength=min(L, 10))
            expected = np.bincount(np.arange(L) * min(L, 10) // L) * 4000 / L
            chi2 = float(np.sum((counts - expected) ** 2 / expected))
            assert chi2 < 30.0, (k, counts)  # dof <= 9: p ~ 4e-4
    assert SearchSpace.uniform([0.0] * 12, [2.0] * 12, 201).sample(3, rng=7).tolist() == \
        SearchSpace.uniform([0.0] * 12, [2.0] * 12, 201).sample(3, rng=7).tolist()


def test_random_search_on_a_huge_grid_is_the_best_of_its_samples():
    prob = qtraj.get_problem("paper-C")
    r = qtraj.solve(prob, "random", n_samples=300, rng=11)
    idx = prob.space.sample(300, rng=11)
    assert int(r.index) in {int(i) for i in idx} and r.nfev == 300
    np.testing.assert_allclose(prob.space.to_values(np.array([r.index], dtype=object))[0], r.x)
    batch = prob.cost(idx)
    assert np.isfinite(batch).any() and r.success
    assert prob.cost(np.array([r.index], dtype=object))[0] == pytest.approx(batch.min(), rel=1e-7)
    assert r.fun == pytest.approx(prob.accurate_cost(np.array(r.x)), rel=1e-12)
