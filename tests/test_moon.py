"""Moon landing: physics vs ODE integration, the (a1, tau) solver, the exact search."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

import qtraj
from qtraj import classical
from qtraj.problems.moon import MoonLanding, MoonPhysics, paper_control_grid
from qtraj.problems.registry import get_problem
from qtraj.space import SearchSpace

PH = MoonPhysics()
LIGHT = MoonPhysics(m_dry=500.0)  # more fuel: touchdown in the first interval becomes possible
H0, V0, M0, G, K, MU, MA = 50002.65, -178.0, 2500.0, 1.63, 585.0, 15.0, 800.0
T_PAPER = (25.0, 75.0, 200.0, 400.0)
# the optimum of the paper's 1491^3 grid (exact search; certified by both strategies)
GRID_BEST = (-0.11, -9.08, -15.0)
GRID_BEST_MASS = 985.3963244882136


# ----------------------------------------------------------- independent ODE
def rhs_of(u, ph=None):
    g, k = (G, K) if ph is None else (ph.g, ph.k)

    def f(t, y):
        return [y[1], -g - k * u / y[2], u]

    return f


def ivp(controls, times, t_end, t_eval=None, events=None, rtol=1e-12, ph=None):
    """Integrate h' = v, v' = -g - k u/m, m' = u interval by interval (DOP853).

    Returns (t, Y) at the requested times in [0, t_end], and the first terminal event
    (t, y) or None (the integration stops there).
    """
    y = np.array([H0, V0, M0] if ph is None else [ph.h0, ph.v0, ph.m0])
    T = (0.0, *times)
    req = np.sort(np.asarray([] if t_eval is None else t_eval, dtype=float))
    ts_out, ys_out = [], []
    for i, u in enumerate(controls):
        s, e = T[i], min(T[i + 1], t_end)
        if e <= s:
            break
        want = req[((req >= s) if i == 0 else (req > s)) & (req <= e)]
        te = np.unique(np.r_[want, e])
        sol = solve_ivp(rhs_of(u, ph), (s, e), y, method="DOP853", rtol=rtol, atol=[1e-9, 1e-11, 1e-11],
                        t_eval=te, events=events)
        assert sol.status >= 0, sol.message
        keep = np.isin(sol.t, want)
        ts_out.append(sol.t[keep])
        ys_out.append(sol.y[:, keep])
        if events is not None and sol.t_events[0].size:
            return np.concatenate(ts_out), np.concatenate(ys_out, axis=1), (sol.t_events[0][0], sol.y_events[0][0])
        y = sol.y[:, -1]
    return np.concatenate(ts_out), np.concatenate(ys_out, axis=1), None


# ------------------------------------------------------------------ physics
def test_closed_form_matches_ode():
    prob = get_problem("paper-moon", levels=5)
    rng = np.random.default_rng(3)
    for _ in range(4):
        a = rng.uniform(-15, -0.1, size=3)
        a1 = rng.uniform(-15, 0)
        t_eval = np.sort(np.r_[rng.uniform(0, 230, 40), 25.0, 75.0, 200.0])
        t, Y, _ = ivp((a1, *a), T_PAPER, 230.0, t_eval)
        h, v, m = prob.state_at(a, t, a1=a1)
        np.testing.assert_allclose(m, Y[2], rtol=1e-12)
        np.testing.assert_allclose(v, Y[1], rtol=0, atol=1e-7)
        np.testing.assert_allclose(h, Y[0], rtol=0, atol=1e-5)


def test_small_a1_series_branch_is_continuous():
    prob = get_problem("paper-moon", levels=5)
    a = [-3.0, -6.0, -9.0]
    for a1 in (0.0, -1e-9, -1e-6, -3e-3, -1e-2):
        t, Y, _ = ivp((a1, *a), T_PAPER, 150.0, [10.0, 25.0, 60.0, 150.0])
        h, v, m = prob.state_at(a, t, a1=a1)
        np.testing.assert_allclose(h, Y[0], atol=1e-5)
        np.testing.assert_allclose(v, Y[1], atol=1e-7)


def test_mass_identity_and_fuel_bound():
    assert PH.mass_at_touchdown(290.98) == pytest.approx(M0 * math.exp((V0 - G * 290.98) / K), rel=1e-15)
    assert PH.mass_at_touchdown(PH.tau_fuel) == pytest.approx(MA, rel=1e-13)
    assert PH.tau_fuel == pytest.approx((V0 - K * math.log(MA / M0)) / G, rel=1e-15)


# ---------------------------------------------------- the (a1, tau) solver
def check_soft_landing(controls, a1, tau, times=T_PAPER, physics=PH):
    """Independent checks with the ODE: lands softly at tau, and no larger a1 lands softly."""
    t = np.linspace(0, tau, 3001)
    tt, Y, _ = ivp((a1, *controls), times, tau, t)
    assert abs(Y[0, -1]) < 1e-4 and abs(Y[1, -1]) < 1e-7, (Y[0, -1], Y[1, -1])
    assert Y[0, :-30].min() > 0  # h > 0 before touchdown
    assert Y[2, -1] == pytest.approx(physics.mass_at_touchdown(tau), rel=1e-10)

    # independent root finder on (a1, tau) from a perturbed start
    def F(z):
        _, y, _ = ivp((z[0], *controls), times, z[1], [z[1]], rtol=1e-12)
        return [y[0, -1] / 100.0, y[1, -1]]

    z = fsolve(F, [a1 + 0.02 * (1 + abs(a1)), tau + 0.5], xtol=1e-13)
    assert z[0] == pytest.approx(a1, abs=1e-8) and z[1] == pytest.approx(tau, abs=1e-7)
    # less early burn (a1 larger): the lander hits the ground moving, before tau
    dense = np.linspace(0, tau, 20001)
    for b in np.linspace(a1, 0, 6)[1:]:
        _, Yb, _ = ivp((b, *controls), times, tau, dense)
        first = np.argmax(Yb[0] < 0)
        assert Yb[0, first] < 0 and first < dense.size - 1 and Yb[1, first] < -0.01, b
    # more early burn: still airborne at tau
    _, Y2, _ = ivp((a1 - 1e-3, *controls), times, tau, [tau])
    assert Y2[0, -1] > 0


@pytest.mark.parametrize("controls", [(-6.30, -6.30, -6.35), GRID_BEST, (-3.7, -6.8, -11.9)])
def test_solver_vs_independent_root_finding(controls):
    prob = get_problem("paper-moon", levels=5)
    s = prob.solve(np.array([controls]))
    tau, a1 = float(s["tau"][0]), float(s["a1"][0])
    assert np.isfinite(tau) and int(s["interval"][0]) == 4
    check_soft_landing(controls, a1, tau)


def test_landing_in_earlier_intervals_and_unused_controls():
    # t3 = 250 > tau_bb: touchdown can happen in interval 3, a4 is then unused
    prob = get_problem("paper-moon", levels=5, switch_times=(25, 75, 250, 400))
    v = np.array([[-0.1, -9.0, a4] for a4 in (-15.0, -7.0, -0.1)])
    s = prob.solve(v)
    assert set(s["interval"]) == {3} and np.ptp(s["tau"]) == 0
    d = prob.describe(v[0])
    assert d["landing_interval"] == 3 and d["unused_controls"] == ["a4"]
    check_soft_landing((-0.1, -9.0, -15.0), d["a1"], d["tau"], (25, 75, 250, 400))
    # t2 = 300: interval 2
    p2 = get_problem("paper-moon", levels=5, switch_times=(25, 300, 350, 400))
    s2 = p2.solve(np.array([[-6.3, -1.0, -1.0]]))
    assert s2["interval"][0] == 2
    check_soft_landing((-6.3, -1.0, -1.0), float(s2["a1"][0]), float(s2["tau"][0]), (25, 300, 350, 400))
    # t1 = 300 and m_dry = 500: touchdown in interval 1 for every state (a constant burn
    # from t = 0; with m_dry = 800 the fuel runs out first, and no state is feasible)
    p1 = MoonLanding("x", SearchSpace([paper_control_grid(4)] * 3), LIGHT, (330, 350, 370, 400))
    s1 = p1.solve(p1.space.to_values(np.arange(p1.space.size)))
    assert set(s1["interval"]) == {1} and np.ptp(s1["tau"]) == 0
    check_soft_landing((-1.0, -1.0, -1.0), float(s1["a1"][0]), float(s1["tau"][0]), (330, 350, 370, 400), LIGHT)
    p0 = get_problem("paper-moon", levels=4, switch_times=(330, 350, 370, 400))
    assert np.all(p0.cost_values(p0.space.to_values(np.arange(p0.space.size))) == np.inf)


def test_two_soft_landings_the_earlier_counts():
    """The (a1, tau) solution need not be unique: two a1 land softly, in intervals 2 and 4.

    Each interval holds at most one candidate; the state's cost is the earliest feasible one
    (the largest final mass). The other a1 burns slightly more, hovers past it and lands later.
    """
    ph = MoonPhysics(h0=8500.0, v0=8.0, m_dry=350.0)
    times = (85.0, 240.0, 305.0, 435.0)
    x = (-6.3, -1.95, -15.0)
    prob = MoonLanding("two", SearchSpace([[c] for c in x]), ph, times)
    s = prob.solve(np.array([x]))
    assert s["interval"][0] == 2 and s["tau"][0] == pytest.approx(223.1653049, abs=1e-6)
    late_a1, late_tau = -3.1646966574, 308.6939737366  # the interval-4 candidate
    for a1, tau in ((float(s["a1"][0]), float(s["tau"][0])), (late_a1, late_tau)):
        t = np.linspace(0, tau, 40001)
        _, Y, _ = ivp((a1, *x), times, tau, t, ph=ph)
        assert abs(Y[0, -1]) < 1e-3 and abs(Y[1, -1]) < 1e-6 and Y[0, :-40].min() > 0
        assert Y[2, -1] == pytest.approx(ph.mass_at_touchdown(tau), rel=1e-10)
    assert -prob.cost_values(np.array([x]))[0] > ph.mass_at_touchdown(late_tau)


def test_infeasible_states():
    prob = get_problem("paper-moon", levels=5)
    bad = np.array([
        [-0.1, -0.1, -0.1],  # thrust below weight: crashes
        [-15.0, -15.0, -15.0],  # would need a1 > 0
        [-16.0, -9.0, -15.0],  # outside the thrust bound
        [-0.1, -9.0, 0.5],  # u > 0
    ])
    c = prob.cost_values(bad)
    assert np.all(c == np.inf)
    d = prob.describe(bad[0])
    assert not d["feasible"] and d["landing_interval"] == 0 and d["error_percent"] == math.inf
    with pytest.raises(ValueError, match="no soft landing"):
        prob.trajectory(bad[0])


def test_paper_solution_verified():
    """The paper's a2..a4 reproduce tau = 290.98 and m = 819.76; its a1 = -0.0018 does not land."""
    prob = get_problem("paper-moon")
    rec = prob.paper
    assert rec.x == (-6.30, -6.30, -6.35) and rec.objective == 819.76 and rec.extra["tau"] == 290.98
    d = prob.describe(rec.x)
    assert d["tau"] == pytest.approx(290.98, abs=0.005) and d["final_mass"] == pytest.approx(819.76, abs=0.005)
    assert d["a1"] == pytest.approx(-0.000834304, abs=1e-9)  # not the printed -0.0018
    # with the printed a1 the lander stops 2.56 m above the ground and rises again
    f = [-0.0018, *rec.x]
    tv = brentq(lambda t: prob.state_at(rec.x, [t], a1=-0.0018)[1][0], 280, 300)
    h, v, m = prob.state_at(rec.x, [tv], a1=-0.0018)
    assert h[0] == pytest.approx(2.56, abs=0.01)
    _, Y, _ = ivp(f, T_PAPER, 300.0, np.linspace(0, 300, 30001))
    assert Y[0].min() == pytest.approx(2.56, abs=0.01)  # never lands before 300 s
    # the grid holds far better states
    assert prob.cost_values(np.array([GRID_BEST]))[0] == pytest.approx(-GRID_BEST_MASS, rel=1e-12)


# ------------------------------------------------------- continuous optimum
def test_bang_bang_reference_and_direct_check():
    prob = get_problem("paper-moon", levels=5)
    ref = prob.reference()
    assert ref["name"] == "bang-bang" and ref["feasible"]
    tau, ts, mass = ref["tau"], ref["switch_time"], ref["objective"]
    assert mass == pytest.approx(PH.mass_at_touchdown(tau), rel=1e-14)
    assert mass == pytest.approx(M0 - MU * (tau - ts), rel=1e-12)
    # ODE: free fall to ts, then u = -mu: soft landing at tau
    _, Y, _ = ivp((0.0, -MU), (ts, 1e3, 1e3 + 1, 1e3 + 2), tau, [tau])
    assert abs(Y[0, -1]) < 1e-3 and abs(Y[1, -1]) < 1e-7

    # direct check: free fall, then a constant u; the minimum-time touchdown for each u
    def landing_time(u):
        def h_at_stop(sw):
            y0 = [H0 + V0 * sw - G * sw * sw / 2, V0 - G * sw, M0]
            stop = lambda t, y: y[1]  # noqa: E731
            stop.terminal = True
            sol = solve_ivp(rhs_of(u), (sw, 2000), y0, method="DOP853", rtol=1e-12, atol=1e-10, events=stop)
            return sol.y_events[0][0][0], sol.t_events[0][0]

        sw = brentq(lambda s: h_at_stop(s)[0], 0.0, 161.0, xtol=1e-12)
        return h_at_stop(sw)[1]

    times = [landing_time(u) for u in (-15.0, -12.0, -9.0, -6.0)]
    assert times[0] == pytest.approx(tau, abs=1e-6)
    assert np.all(np.diff(times) > 0)  # less thrust lands later (less mass)
    # no grid state beats the continuous optimum; the optimized switch times come close
    sw = get_problem("paper-moon-switch", levels=6, t1=[100.0], t2=[125.0], t3=[150.0])
    assert -sw.cost_values(np.array([[-9.3, -15, -15, 100, 125, 150]]))[0] < mass
    rng = np.random.default_rng(0)
    V = rng.uniform(-15, -0.1, size=(20000, 3))
    full = get_problem("paper-moon", levels=5)
    assert np.nanmax(-full.cost_values(V)) < mass


# ------------------------------------------------------------ exact search
class Brute:
    """Brute force: the batch cost of every state (independent of any search code)."""

    def __init__(self, prob):
        V = prob.space.to_values(np.arange(prob.space.size))
        c = prob.cost_values(V)
        i = int(np.argmin(c))
        self.fun, self.x, self.index = float(c[i]), tuple(V[i]), i
        self.objective = -self.fun
        self.success = bool(np.isfinite(self.fun))


def assert_same_optimum(prob):
    b = Brute(prob)
    for strategy in ("bisect", "certify", "all"):
        r = prob.exact_search(strategy)
        assert r.objective == pytest.approx(b.objective, rel=1e-13, abs=0), (strategy, r.x, b.x)
        assert prob.cost_values(np.array([r.x]))[0] == pytest.approx(b.fun, rel=1e-13)
        assert r.success == b.success
    # Method I through the package entry point (brute force, or the exact hook once wired)
    e = classical.exhaustive(prob, progress=False)
    assert e.objective == pytest.approx(b.objective, rel=1e-13, abs=0)
    return b


@pytest.mark.parametrize("levels", [4, (7, 9, 11), 23])
def test_exact_equals_brute_force_regular(levels):
    prob = get_problem("paper-moon", levels=levels)
    b = assert_same_optimum(prob)
    assert b.success


@pytest.mark.parametrize("seed", range(4))
def test_exact_equals_brute_force_irregular(seed):
    rng = np.random.default_rng(seed)
    vals = [rng.uniform(-16, 0.5, size=n) for n in rng.integers(8, 16, size=3)]
    prob = MoonLanding("irregular", SearchSpace(vals, names=["a2", "a3", "a4"]))
    assert_same_optimum(prob)


_L = (9, 10, 11)


@pytest.mark.parametrize("times, physics, levels, intervals", [
    ((25, 75, 250, 400), PH, _L, {4}),
    ((25, 300, 350, 400), PH, (150, 5, 5), {2}),
    ((25, 230, 300, 400), PH, _L, {3}),
    ((330, 350, 370, 400), LIGHT, _L, {1}),
    ((25, 75, 120, 400), PH, _L, {4}),
    ((40, 90, 210, 260), PH, _L, {4}),
    ((60, 250, 330, 400), LIGHT, _L, {3, 4}),
    ((25, 293, 310, 400), LIGHT, (150, 6, 6), {2, 3, 4}),
])
def test_exact_equals_brute_force_other_switch_times(times, physics, levels, intervals):
    vals = [paper_control_grid(n) for n in levels]
    prob = MoonLanding("times", SearchSpace(vals, names=["a2", "a3", "a4"]), physics, times)
    s = prob.solve(prob.space.to_values(np.arange(prob.space.size)))
    assert set(s["interval"]) - {0} == intervals  # touchdown intervals present on this grid
    b = assert_same_optimum(prob)
    assert b.success


def test_exact_equals_brute_force_switch_preset():
    prob = get_problem("paper-moon-switch", levels=6, t1=[25, 100, 120], t2=[75, 125, 200], t3=[150, 200, 260])
    b = assert_same_optimum(prob)
    assert b.success and prob.describe(b.x)["switch_times"][0] in (100.0, 120.0)


def test_best_a4_is_monotone_and_contiguous():
    """The facts the bisection rests on: feasible a4 are contiguous, tau rises and a1 falls with a4."""
    prob = get_problem("paper-moon", levels=5)
    a4 = paper_control_grid(step=0.01)
    rng = np.random.default_rng(11)
    seen = 0
    for a2, a3 in rng.uniform(-15, -0.1, size=(60, 2)):
        V = np.column_stack([np.full(a4.size, a2), np.full(a4.size, a3), a4])
        s = prob.solve(V)
        ok = np.flatnonzero(np.isfinite(s["tau"]))
        if ok.size < 2:
            continue
        seen += 1
        assert np.all(np.diff(ok) == 1)
        assert np.all(np.diff(s["tau"][ok]) > 0)
        assert np.all(np.diff(s["a1"][ok]) < 0)
    assert seen > 5


@pytest.mark.slow
def test_paper_grid_exact_optimum():
    prob = get_problem("paper-moon")
    r = prob.exact_search()
    assert tuple(r.x) == GRID_BEST and r.objective == pytest.approx(GRID_BEST_MASS, rel=1e-12)
    assert r.info["N"] == 1491**3 and r.method == "exact"
    d = prob.describe(r.x)
    assert d["tau"] == pytest.approx(224.9302, abs=1e-4) and d["a1"] == pytest.approx(-0.006028, abs=1e-6)
    assert d["error_percent"] == pytest.approx(5.0375, abs=1e-3)
    assert tuple(qtraj.solve(prob, "exact", progress=False).x) == GRID_BEST


# ------------------------------------------------------- other methods
def test_random_and_hybrid_are_seeded():
    prob = get_problem("paper-moon", levels=40)
    r1 = classical.random_search(prob, 400, rng=7)
    r2 = classical.random_search(prob, 400, rng=7)
    assert np.array_equal(r1.x, r2.x) and r1.fun == r2.fun and r1.objective_name == "final mass"
    assert r1.objective == -r1.fun and r1.objective <= prob.exact_search().objective
    h1 = classical.hybrid(prob, 300, radius=0.5, step=0.1, rng=5)
    h2 = classical.hybrid(prob, 300, radius=0.5, step=0.1, rng=5)
    assert np.array_equal(h1.x, h2.x) and h1.fun == h2.fun and np.isfinite(h1.fun)
    assert h1.objective >= classical.random_search(prob, 300, rng=5).objective


def test_trajectory_and_describe():
    prob = get_problem("paper-moon", levels=5)
    tr = prob.trajectory(GRID_BEST, 201)
    assert tr["t"][0] == 0 and tr["t"][-1] == pytest.approx(tr["tau"], rel=1e-15)
    assert {25.0, 75.0, 200.0} <= set(tr["t"].tolist())
    assert abs(tr["h"][-1]) < 1e-6 and abs(tr["v"][-1]) < 1e-9
    assert tr["m"][-1] == pytest.approx(GRID_BEST_MASS, rel=1e-12) and np.all(tr["h"][:-1] > 0)
    d = prob.describe(GRID_BEST)
    for key in ("a1", "tau", "final_mass", "fuel_used", "error_percent", "landing_interval"):
        assert key in d
    assert d["fuel_used"] == pytest.approx(M0 - GRID_BEST_MASS) and d["landing_interval"] == 4
    assert prob.accurate_cost(GRID_BEST) == -d["final_mass"]
    ref = prob.reference()
    assert set(ref) >= {"objective", "name", "switch_time", "tau"}
    assert ref["objective"] == pytest.approx(1037.6684596693, rel=1e-12)
    assert ref["switch_time"] == pytest.approx(108.890939, abs=1e-5) and ref["tau"] == pytest.approx(206.379708, abs=1e-5)


# ----------------------------------------------------------- bad input
def test_bad_input():
    with pytest.raises(ValueError, match="levels"):
        get_problem("paper-moon", levels=0)
    with pytest.raises(ValueError, match="levels"):
        get_problem("paper-moon", levels=(5, 5))
    with pytest.raises(ValueError, match="not both"):
        get_problem("paper-moon", levels=5, step=0.1)
    with pytest.raises(ValueError, match="does not divide"):
        get_problem("paper-moon", step=0.3)
    with pytest.raises(ValueError, match="step"):
        get_problem("paper-moon", step=-0.1)
    with pytest.raises(ValueError, match="switch_times"):
        get_problem("paper-moon", levels=3, switch_times=(25, 20, 200, 400))
    with pytest.raises(ValueError, match="switch_times"):
        get_problem("paper-moon", levels=3, switch_times=(25, 75, 200))
    with pytest.raises(ValueError, match="unknown override"):
        get_problem("paper-moon", nodes=3)
    with pytest.raises(ValueError, match="t2"):
        get_problem("paper-moon-switch", levels=3, t2=[-5.0])
    with pytest.raises(ValueError, match="m_dry"):
        MoonPhysics(m_dry=3000.0)
    with pytest.raises(ValueError, match="g"):
        MoonPhysics(g=-1.0)
    with pytest.raises(ValueError, match="h0"):
        MoonPhysics(h0=float("nan"))
    with pytest.raises(ValueError, match="3 variables"):
        MoonLanding("x", SearchSpace([[-1.0], [-2.0]]))
    prob = get_problem("paper-moon", levels=3)
    with pytest.raises(ValueError, match="shape"):
        prob.cost_values(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="strategy"):
        prob.exact_search("greedy")
    with pytest.raises(ValueError, match="n:"):
        prob.trajectory(GRID_BEST, 1)
    with pytest.raises(TypeError, match="MoonPhysics"):
        MoonLanding("x", prob.space, physics="moon")


# ------------------------------------------------------------------ plots
def test_plots_written(tmp_path):
    from qtraj.plotting import plot_moon_landing

    prob = get_problem("paper-moon", levels=5)
    res = prob.exact_search()
    paths = plot_moon_landing(prob, res, tmp_path / "best.png", n=101, dpi=60)
    names = [p.name for p in paths]
    assert names == ["best.png", "best_h_t.png", "best_v_t.png", "best_h_v.png", "best_m_t.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 2000
    only = plot_moon_landing(prob, GRID_BEST, tmp_path / "sub" / "fig", separate=False, reference=False, dpi=60)
    assert [p.name for p in only] == ["fig.png"] and only[0].exists()
    d = plot_moon_landing(prob, GRID_BEST, tmp_path, separate=False, dpi=60)
    assert d[0] == tmp_path / "moon_landing.png"
    with pytest.raises(ValueError, match="no soft landing"):
        plot_moon_landing(prob, [-0.1, -0.1, -0.1], tmp_path / "bad.png")
    with pytest.raises(ValueError, match="expected 3 values"):
        plot_moon_landing(prob, [-0.1, -0.1], tmp_path / "bad.png")


@pytest.mark.parametrize("seed", range(10))
def test_exact_equals_brute_force_random_physics(seed):
    """Random data, switching times and grids (controls partly out of bounds, v0 > 0 too)."""
    rng = np.random.default_rng(100 + seed)
    ph = MoonPhysics(h0=rng.uniform(500, 30000), v0=rng.uniform(-150, 30), m_dry=rng.uniform(300, 1200))
    T = np.sort(rng.uniform(5, 350, 3))
    times = (*T, rng.uniform(T[-1] + 1, 450))
    vals = [np.sort(rng.uniform(-15.5, 0.2, n)) for n in rng.integers(6, 14, 3)]
    assert_same_optimum(MoonLanding("random", SearchSpace(vals), ph, times))
