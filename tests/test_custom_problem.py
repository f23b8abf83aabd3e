"""GridProblem (bring your own problem) and the QuadraticProgram adapter, against brute force.

Every reference value here is computed independently of qtraj's searches: by
``itertools.product`` over the grid with the user's own function, or by
``QuadraticProgram.objective.evaluate`` over every binary vector.
"""

import inspect
import itertools
import math
import re
import textwrap

import numpy as np
import pytest

import qtraj
from _basis_states import on_every_code
from qtraj.problems import custom
from qtraj.problems.base import Term
from qtraj.problems.custom import GridProblem, tabulate_term
from qtraj.problems.qubo import QUBOProblem
from qtraj.quantum import problem_cost, threshold_oracle
from qtraj.quantum.qasm import load_qasm
from qtraj.space import SearchSpace

# ----------------------------------------------------------------- problems
XS = np.linspace(0.0, 1.0, 5)


def hop_fuel(h):
    """Path length over three interior heights; infeasible through the obstacle at x = 0.5."""
    ys = np.concatenate([[0.0], h, [0.0]])
    if abs(h[1]) < 0.3:
        return math.inf
    return float(np.sum(np.hypot(np.diff(XS), np.diff(ys))) + 0.1 * h[0] ** 3 + 0.02 * h[2] ** 2)


def hop(levels=7, **kw):
    space = SearchSpace.uniform([-0.6] * 3, [0.6] * 3, levels, names=["h1", "h2", "h3"])
    return GridProblem(hop_fuel, space, name="hop", objective_name="fuel", **kw)


def chain_pair(a, b):
    return (b - a) ** 2 + 0.3 * np.sin(3 * a) * np.cos(2 * b)


def chain_unary(k, a):
    return 0.1 * (k + 1) * (a - 0.2 * k) ** 2


def chain_cost(y):
    y = np.asarray(y, dtype=float)
    return float(sum(chain_unary(k, y[k]) for k in range(y.size))
                 + sum(chain_pair(y[k], y[k + 1]) for k in range(y.size - 1)) + 1.5)


def chain_terms(space):
    D = space.ndim
    terms = [tabulate_term(space, (k,), lambda a, k=k: chain_unary(k, a)) for k in range(D)]
    terms += [tabulate_term(space, (k, k + 1), chain_pair) for k in range(D - 1)]
    return 1.5, terms


def chain(D=4, levels=6):
    space = SearchSpace.uniform([-1.0] * D, [1.0] * D, levels)
    return GridProblem(chain_cost, space, name="chain", separable=chain_terms)


def brute_force(fn, space, maximize=False):
    """The optimum of ``fn`` over every state of ``space`` by itertools.product (no qtraj search).

    The test problems are built with a unique optimum (so that the argument is checked too).
    """
    vals = {x: fn(np.array(x)) for x in itertools.product(*space.values)}
    best = (max if maximize else min)(vals.values())
    at = [x for x, v in vals.items() if abs(v - best) <= 1e-12 * max(1.0, abs(best))]
    assert len(at) == 1, f"the test problem's optimum is not unique: {at}"
    return best, at[0]


# ------------------------------------------------------- searches vs brute force
def test_exhaustive_equals_brute_force_with_infeasible_states():
    prob = hop()
    every = [hop_fuel(np.array(x)) for x in itertools.product(*prob.space.values)]
    assert 0 < sum(math.isinf(v) for v in every) < len(every)  # the obstacle cuts some states
    f, x = brute_force(hop_fuel, prob.space)
    res = qtraj.solve(prob, "exhaustive")
    assert res.fun == pytest.approx(f, rel=1e-12) and res.objective == pytest.approx(f, rel=1e-12)
    np.testing.assert_allclose(res.x, x)
    assert res.objective_name == "fuel" and res.nfev == prob.space.size


def test_vectorized_cost_gives_the_same_costs():
    plain = hop()

    def batch(v):
        return np.array([hop_fuel(row) for row in v])

    vec = GridProblem(batch, plain.space, vectorized=True)
    idx = np.arange(plain.space.size)
    np.testing.assert_array_equal(vec.cost(idx), plain.cost(idx))
    assert qtraj.solve(vec, "exhaustive").index == qtraj.solve(plain, "exhaustive").index


def test_maximize_reports_the_functions_own_value():
    space = SearchSpace.uniform([-1.0, -1.0], [1.0, 1.0], 9)

    def area(v):  # maximized; -inf marks infeasible
        return -math.inf if v[0] + v[1] > 1.2 else float(1 - v[0] ** 2 - (v[1] - 0.3) ** 2 + 0.1 * v[0])

    prob = GridProblem(area, space, maximize=True, objective_name="area")
    f, x = brute_force(area, space, maximize=True)
    res = qtraj.solve(prob, "exhaustive")
    assert res.objective == pytest.approx(f) and res.fun == pytest.approx(-f)
    np.testing.assert_allclose(res.x, x)
    assert math.isinf(prob.cost_values(np.array([[1.0, 1.0]]))[0]) and prob.cost_values(np.array([[1.0, 1.0]]))[0] > 0


def test_dp_equals_brute_force_on_a_separable_problem():
    prob = chain(D=4, levels=6)
    assert prob.supports("separable")
    f, x = brute_force(chain_cost, prob.space)
    dp = qtraj.solve(prob, "dp")
    assert dp.fun == pytest.approx(f, rel=1e-12)
    np.testing.assert_allclose(dp.x, x)
    ex = qtraj.solve(prob, "exhaustive")
    assert ex.index == dp.index


def test_separable_terms_reproduce_the_cost_on_every_state():
    prob = chain(D=3, levels=5)
    const, terms = prob.separable_terms()
    dg = prob.space.digits(np.arange(prob.space.size))
    total = const + sum(t.table[tuple(dg[:, v] for v in t.variables)] for t in terms)
    np.testing.assert_allclose(total, prob.cost(np.arange(prob.space.size)), rtol=1e-12)


def test_hybrid_refines_the_grid_with_with_space():
    prob = chain(D=3, levels=5)
    res = qtraj.solve(prob, "hybrid", n_samples=20, radius=0.5, step=0.1, rng=2)
    assert res.fun == pytest.approx(chain_cost(np.array(res.x)), rel=1e-12)
    fine = prob.with_space(SearchSpace.uniform([-1.0] * 3, [1.0] * 3, 21), name="fine")
    assert fine.name == "fine" and fine.supports("separable") and fine.space.levels == (21, 21, 21)
    # the refined search can only improve on the coarse grid's random stage
    assert res.fun <= qtraj.solve(prob, "random", n_samples=20, rng=2).fun + 1e-12
    with pytest.raises(ValueError, match="space: expected 3 variables"):
        prob.with_space(SearchSpace.uniform([0.0], [1.0], 3))


def test_durr_hoyer_ideal_finds_the_brute_force_minimum():
    prob = hop(levels=5)
    f, x = brute_force(hop_fuel, prob.space)
    for seed in range(5):
        r = qtraj.solve(prob, "durr-hoyer", backend="ideal", rng=seed)
        assert r.fun == pytest.approx(f, rel=1e-12), seed
        np.testing.assert_allclose(r.x, x)
    sep = chain(D=3, levels=4)
    f, _ = brute_force(chain_cost, sep.space)
    r = qtraj.solve(sep, "durr-hoyer", backend="ideal", strategy="separable", rng=0)
    assert r.fun == pytest.approx(f, rel=1e-12)


def test_quantum_random_and_quantum_hybrid_run_on_a_grid_problem():
    prob = chain(D=3, levels=5)
    r = qtraj.solve(prob, "quantum-random", n_samples=30, backend="ideal", rng=1)
    assert r.fun == pytest.approx(chain_cost(np.array(r.x)))
    r = qtraj.solve(prob, "quantum-hybrid", n_samples=30, radius=0.5, step=0.25, backend="ideal", rng=1)
    assert r.fun == pytest.approx(chain_cost(np.array(r.x)))


def test_durr_hoyer_on_aer_finds_the_brute_force_minimum():
    # 2 x 4 values: 16 states on 4 index qubits, table oracle with 5 value qubits
    space = SearchSpace.uniform([-0.6, -0.6], [0.6, 0.6], 4)

    def f(v):
        return float((v[0] - 0.25) ** 2 + 2 * (v[1] + 0.1) ** 2 + 0.3 * v[0] * v[1])

    prob = GridProblem(f, space, name="bowl")
    fmin, x = brute_force(f, space)
    r = qtraj.solve(prob, "durr-hoyer", backend="aer", strategy="table", max_value_bits=5, rng=11)
    assert r.info["backend"] == "aer" and r.circuits_run > 0
    assert r.fun == pytest.approx(fmin, rel=1e-12)
    np.testing.assert_allclose(r.x, x)


# -------------------------------------------------------------------- oracles
def oracle_phases(cost, q_y):
    """The oracle on |x>|0> for every code x of the index register (tests/_basis_states.py)."""
    return on_every_code(threshold_oracle(cost, q_y), cost.layout.num_qubits)


@pytest.mark.parametrize("strategy", ["table", "separable"])
def test_oracle_marks_exactly_the_states_cheaper_than_the_threshold(strategy):
    # 3 x 3 values: 9 of the 16 codes of 4 index qubits are states; one state infeasible
    space = SearchSpace([[0.0, 0.5, 1.0], [-1.0, 0.0, 2.0]], names=["a", "b"])

    def f(v):
        return math.inf if (v[0] == 1.0 and v[1] == 2.0) else float(v[0] + 0.5 * v[1] ** 2 - 0.25 * v[0] * v[1])

    def terms(s):
        ta = tabulate_term(s, (0,), lambda a: a)
        tb = tabulate_term(s, (1,), lambda b: 0.5 * b**2)
        tab = tabulate_term(s, (0, 1), lambda a, b: np.where((a == 1.0) & (b == 2.0), np.inf, -0.25 * a * b))
        return 0.0, [ta, tb, tab]

    prob = GridProblem(f, space, name="tiny", separable=terms)
    cost = problem_cost(prob, strategy=strategy, resolution=0.125)
    n = cost.layout.num_qubits
    assert n == 4 and cost.kind == strategy
    codes = np.arange(2**n)
    states = cost.layout.state_of_code(codes)
    classical = np.full(codes.size, np.nan)
    classical[states >= 0] = [f(x) for x in space.to_values(states[states >= 0])]
    feasible = np.isfinite(classical)
    costs = np.unique(classical[feasible])
    assert feasible.sum() == 8 and costs.size >= 5
    # thresholds between consecutive costs, and one above every feasible cost
    for y in [*(0.5 * (costs[:-1] + costs[1:]))[::2], math.inf]:
        q_y = cost.q_of_cost(y)
        for x, sv in enumerate(oracle_phases(cost, q_y)):
            expect = -1.0 if (feasible[x] and classical[x] < y) else 1.0
            assert abs(sv[x] - expect) < 1e-8, (strategy, y, x, sv[x], expect)
            assert np.sum(np.abs(sv) ** 2) - abs(sv[x]) ** 2 < 1e-12  # ancillas restored


def test_export_oracle_to_qasm3_and_back(tmp_path):
    prob = hop(levels=3)
    fins = np.sort(prob.cost(np.arange(prob.space.size)))
    text, layout = qtraj.export(prob, "oracle", float(fins[2]), strategy="table", fmt="qasm3",
                                path=tmp_path / "hop_oracle.qasm")
    assert (tmp_path / "hop_oracle.qasm").read_text() == text and (tmp_path / "hop_oracle.json").is_file()
    assert [v["name"] for v in layout["variables"]] == ["h1", "h2", "h3"]
    assert layout["problem"] == "hop" and load_qasm(text, "qasm3").num_qubits == layout["num_qubits"]


# ----------------------------------------------------------- reports, figures
def test_capabilities_are_declared_from_what_is_given(tmp_path):
    bare = hop()
    assert bare.capabilities == frozenset() and bare.separable_terms() is None and bare.reference() == {}
    with pytest.raises(ValueError, match="separable"):
        qtraj.solve(bare, "dp")
    with pytest.raises(NotImplementedError, match="path="):
        bare.plot((0.0, 0.6, 0.0), tmp_path / "x.png")
    full = hop(path=lambda h: (XS, np.concatenate([[0.0], h, [0.0]])), reference={"objective": 1.2},
               decorate=lambda ax: ax.axvspan(0.45, 0.55, color="0.8"))
    assert full.capabilities == {"figures", "reference"}
    assert full.with_space(full.space).capabilities == full.capabilities


def test_plot_writes_a_png(tmp_path):
    seen = []
    prob = hop(path=lambda h: (XS, np.concatenate([[0.0], h, [0.0]])), decorate=seen.append)
    res = qtraj.solve(prob, "exhaustive")
    (png,) = prob.plot(res, tmp_path / "hop")  # a result is accepted too; .png added
    assert png == tmp_path / "hop.png" and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(seen) == 1  # decorate got the axes
    (png2,) = prob.plot(res.x, tmp_path)  # a folder: <name>.png inside it
    assert png2 == tmp_path / "hop.png"
    with pytest.raises(ValueError, match="values: expected 3 values"):
        prob.plot((0.0, 0.6), tmp_path / "bad.png")


def test_describe_and_report_compare_with_the_reference():
    prob = hop(reference={"objective": 1.0})
    x = (0.0, 0.6, 0.0)
    d = prob.describe(x)
    assert d["fuel"] == pytest.approx(hop_fuel(np.array(x)))
    assert d["error_percent"] == pytest.approx(100 * (hop_fuel(np.array(x)) - 1.0))
    (label, text), = prob.report_lines(x)
    assert label == "reference" and "continuous optimum" in text
    assert prob.describe((0.0, 0.0, 0.0))["feasible"] is False


def test_accurate_cost_ranks_the_finalists():
    space = SearchSpace.uniform([0.0], [1.0], 11)

    def rough(v):  # the batch cost: accurate to 1e-3
        return float((v[0] - 0.52) ** 2 + 1e-3 * math.sin(40 * v[0]))

    def exact(v):
        return float((v[0] - 0.52) ** 2)

    prob = GridProblem(rough, space, accurate_cost=exact, batch_rtol=0.5)
    res = qtraj.solve(prob, "exhaustive")
    assert res.fun == pytest.approx(exact(np.array(res.x))) and res.x == pytest.approx((0.5,))


# ------------------------------------------------------------- bad input
def test_bad_arguments_name_the_parameter():
    space = SearchSpace.uniform([0.0], [1.0], 3)
    ok = lambda v: float(v[0])  # noqa: E731
    cases = [
        (TypeError, "cost:", lambda: GridProblem(3.0, space)),
        (TypeError, "space:", lambda: GridProblem(ok, [[0.0, 1.0]])),
        (TypeError, "name:", lambda: GridProblem(ok, space, name=7)),
        (ValueError, "name:", lambda: GridProblem(ok, space, name="")),
        (TypeError, "vectorized:", lambda: GridProblem(ok, space, vectorized="yes")),
        (TypeError, "separable:", lambda: GridProblem(ok, space, separable=[])),
        (TypeError, "accurate_cost:", lambda: GridProblem(ok, space, accurate_cost=1)),
        (ValueError, "batch_rtol:", lambda: GridProblem(ok, space, batch_rtol=-1e-3)),
        (TypeError, "objective_name:", lambda: GridProblem(ok, space, objective_name=None)),
        (TypeError, "maximize:", lambda: GridProblem(ok, space, maximize=1)),
        (TypeError, "reference:", lambda: GridProblem(ok, space, reference=[1.0])),
        (ValueError, r"reference\['objective'\]:", lambda: GridProblem(ok, space, reference={"objective": math.nan})),
        (TypeError, "path:", lambda: GridProblem(ok, space, path="curve")),
        (ValueError, "decorate:", lambda: GridProblem(ok, space, decorate=print)),
        # what cost returns is checked when the problem is built
        (TypeError, "cost: expected a number for one state", lambda: GridProblem(lambda v: v, space)),
        (TypeError, "cost: expected a real number", lambda: GridProblem(lambda v: "1", space)),
        (ValueError, "cost: returned NaN", lambda: GridProblem(lambda v: math.nan, space)),
        (ValueError, r"cost: returned -inf .* mark an infeasible state with \+inf",
         lambda: GridProblem(lambda v: -math.inf, space)),
        (ValueError, r"cost: returned \+inf .* with -inf", lambda: GridProblem(lambda v: math.inf, space, maximize=True)),
        (ValueError, r"cost: with vectorized=True it must return one value per row",
         lambda: GridProblem(lambda v: v.sum(), space, vectorized=True)),
    ]
    for exc, msg, build in cases:
        with pytest.raises(exc, match=msg):
            build()


def test_tabulate_term_validates():
    space = SearchSpace.uniform([0.0, 0.0], [1.0, 1.0], 3)
    assert tabulate_term(space, (0, 1), lambda a, b: a + 10 * b).table[2, 1] == pytest.approx(1.0 + 5.0)
    assert tabulate_term(space, (1,), lambda b: 2.0).table.shape == (3,)  # a constant broadcasts
    with pytest.raises(ValueError, match="variables: a pair must be ordered"):
        tabulate_term(space, (1, 0), lambda a, b: a * b)
    with pytest.raises(ValueError, match=r"variables: positions must lie in \[0, 2\)"):
        tabulate_term(space, (2,), lambda a: a)
    with pytest.raises(TypeError, match="variables:"):
        tabulate_term(space, 0, lambda a: a)
    with pytest.raises(TypeError, match="func:"):
        tabulate_term(space, (0,), None)


def test_separable_terms_that_do_not_reproduce_the_cost_are_refused():
    space = SearchSpace.uniform([-1.0] * 3, [1.0] * 3, 5)

    def off_by(rel):
        def terms(s):
            c, ts = chain_terms(s)
            return c * (1 + rel), ts
        return terms

    GridProblem(chain_cost, space, separable=off_by(1e-12))  # within 1e-9 relative: accepted
    with pytest.raises(ValueError, match="separable: the terms do not reproduce cost"):
        GridProblem(chain_cost, space, separable=off_by(1e-7))

    def missing_pair(s):  # a whole segment forgotten
        c, ts = chain_terms(s)
        return c, ts[:-1]

    with pytest.raises(ValueError, match="do not reproduce cost"):
        GridProblem(chain_cost, space, separable=missing_pair)

    def infeasible_in_cost(v):  # infeasible states the terms do not know about
        return math.inf if v[0] > 0.9 else chain_cost(v)

    with pytest.raises(ValueError, match="do not reproduce cost"):
        GridProblem(infeasible_in_cost, space, separable=chain_terms)

    bad = [
        (TypeError, "expected it to return \\(constant, terms\\)", lambda s: chain_terms(s)[1]),
        (TypeError, "the constant must be a number", lambda s: ("1", chain_terms(s)[1])),
        (TypeError, r"terms\[0\] is a tuple", lambda s: (0.0, [((0,), np.zeros(5))])),
        (ValueError, r"terms\[0\] on variables \(0,\) has a table of shape \(4,\)",
         lambda s: (0.0, [Term((0,), np.zeros(4))])),
        (ValueError, r"terms\[0\] is on variables \(0, 3\), outside 0..2", lambda s: (0.0, [Term((0, 3), np.zeros((5, 5)))])),
        (ValueError, r"a pair must be ordered", lambda s: (0.0, [Term((1, 0), np.zeros((5, 5)))])),
        (ValueError, r"NaN or -inf entries; mark infeasible entries with \+inf", lambda s: (0.0, [Term((0,), np.full(5, np.nan))])),
    ]
    for exc, msg, sep in bad:
        with pytest.raises(exc, match=msg):
            GridProblem(chain_cost, space, separable=sep)


def test_cost_errors_during_a_search_name_the_state():
    space = SearchSpace.uniform([0.0], [1.0], 101)

    armed = []

    def f(v):  # NaN at one state, once the problem is built
        return math.nan if armed and abs(v[0] - 0.37) < 1e-9 else float(v[0])

    prob = GridProblem(f, space)
    armed.append(True)
    with pytest.raises(ValueError, match=r"cost: returned NaN at \[0.37\]"):
        qtraj.solve(prob, "exhaustive")


# ------------------------------------------------------- the API docs' examples
def _docstring_code(doc):
    """The indented code blocks that follow ``::`` in a docstring."""
    blocks = re.findall(r"::\n\n((?:(?: {4,}.*)?\n)+)", doc)
    return [textwrap.dedent(b) for b in blocks]


@pytest.mark.parametrize("where", ["module", "class"])
def test_docstring_examples_run(where, tmp_path, monkeypatch):
    doc = inspect.getdoc(custom) if where == "module" else GridProblem.__doc__
    (block,) = _docstring_code(doc if where == "module" else textwrap.dedent(doc))
    monkeypatch.chdir(tmp_path)
    ns = {}
    exec(compile(block, f"<{where} docstring>", "exec"), ns)  # noqa: S102
    assert list(tmp_path.glob("*.png"))


# ------------------------------------------------------ QuadraticProgram adapter
def _qp_module():
    return pytest.importorskip(
        "qiskit_optimization",
        reason="qiskit-optimization is not installed: pip install -e '.[optimization]' for the adapter tests")


def random_qp(n, seed, sense):
    qo = _qp_module()
    g = np.random.default_rng(seed)
    qp = qo.QuadraticProgram(f"random-{seed}")
    names = [f"b{i}" for i in range(n)]
    for v in names:
        qp.binary_var(v)
    linear = {v: float(g.integers(-6, 7)) for v in names}
    # diagonal terms (x_i^2 = x_i) and both triangles, on purpose
    quadratic = {(names[i], names[j]): float(g.integers(-5, 6)) for i in range(n) for j in range(n) if g.random() < 0.5}
    getattr(qp, sense)(constant=float(g.integers(-3, 4)), linear=linear, quadratic=quadratic)
    return qp


def qp_brute_force(qp, maximize):
    vals = {x: qp.objective.evaluate(list(x)) for x in itertools.product([0, 1], repeat=qp.get_num_vars())}
    best = (max if maximize else min)(vals.values())
    return best, [x for x, v in vals.items() if v == best], vals


@pytest.mark.parametrize("sense", ["minimize", "maximize"])
def test_quadratic_program_adapter_matches_brute_force(sense):
    for seed in range(3):
        qp = random_qp(6, seed, sense)
        prob = QUBOProblem.from_quadratic_program(qp)
        best, argbest, vals = qp_brute_force(qp, sense == "maximize")
        assert prob.space.names == tuple(v.name for v in qp.variables) and prob.name == f"random-{seed}"
        assert prob.maximize == (sense == "maximize") and prob.supports("separable")
        # the objective of every state is the program's own value
        states = np.arange(prob.space.size)
        obj = prob.objective(prob.cost(states))
        for s, o in zip(states, obj, strict=True):
            assert o == pytest.approx(vals[tuple(int(b) for b in prob.space.to_values([s])[0])])
        for method, kw in [("exhaustive", {}), ("durr-hoyer", {"backend": "ideal", "rng": seed}),
                           ("durr-hoyer", {"backend": "ideal", "strategy": "separable", "rng": seed})]:
            r = qtraj.solve(prob, method, **kw)
            assert r.objective == pytest.approx(best), (seed, method, kw)
            assert tuple(int(b) for b in r.x) in argbest
            assert qp.objective.evaluate([int(b) for b in r.x]) == pytest.approx(r.objective)


def test_quadratic_program_adapter_refuses_what_is_not_a_qubo():
    qo = _qp_module()
    qp = qo.QuadraticProgram("constrained")
    qp.binary_var("a")
    qp.binary_var("b")
    qp.minimize(linear={"a": 1.0, "b": -2.0})
    qp.linear_constraint({"a": 1, "b": 1}, "<=", 1, name="one")
    with pytest.raises(ValueError, match=r"1 constraint\(s\).*QuadraticProgramToQubo"):
        QUBOProblem.from_quadratic_program(qp)
    qp = qo.QuadraticProgram("integer")
    qp.binary_var("a")
    qp.integer_var(0, 3, "n")
    qp.continuous_var(0.0, 1.0, "z")
    qp.minimize(linear={"a": 1.0, "n": 1.0})
    with pytest.raises(ValueError, match=r"n \(integer\), z \(continuous\).*QuadraticProgramToQubo"):
        QUBOProblem.from_quadratic_program(qp)
    with pytest.raises(ValueError, match="no variables"):
        QUBOProblem.from_quadratic_program(qo.QuadraticProgram("empty"))
    with pytest.raises(TypeError, match="qp: expected a qiskit_optimization QuadraticProgram"):
        QUBOProblem.from_quadratic_program({"a": 1})
    # the converter the message suggests gives a program the adapter reads, with the same optimum
    from qiskit_optimization.converters import QuadraticProgramToQubo

    qp = qo.QuadraticProgram("integer")
    qp.binary_var("a")
    qp.integer_var(0, 3, "n")
    qp.minimize(linear={"a": 1.0, "n": -1.0}, quadratic={("a", "n"): -2.0})
    qp.linear_constraint({"a": 1, "n": 1}, "<=", 3, name="cap")
    conv = QuadraticProgramToQubo().convert(qp)
    prob = QUBOProblem.from_quadratic_program(conv)
    assert prob.space.ndim == conv.get_num_vars()
    assert qtraj.solve(prob, "exhaustive").objective == pytest.approx(-5.0)  # a = 1, n = 2


def test_qubo_with_only_linear_terms_and_a_diagonal():
    qo = _qp_module()
    qp = qo.QuadraticProgram()
    qp.binary_var("x")
    qp.binary_var("y")
    qp.minimize(constant=2.0, linear={"x": -1.0}, quadratic={("y", "y"): -3.0})
    prob = QUBOProblem.from_quadratic_program(qp)
    assert prob.name == "qubo"
    res = qtraj.solve(prob, "exhaustive")
    assert tuple(res.x) == (1.0, 1.0) and res.objective == pytest.approx(qp.objective.evaluate([1, 1])) == -2.0
    qp1 = qo.QuadraticProgram()
    qp1.binary_var("only")
    qp1.maximize(linear={"only": 2.5})
    assert qtraj.solve(QUBOProblem.from_quadratic_program(qp1), "exhaustive").objective == 2.5
