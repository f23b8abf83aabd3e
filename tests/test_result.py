"""qtraj.result.SearchResult: x an ndarray (scipy's OptimizeResult), named values, equality, JSON."""

import json

import numpy as np
import pytest

import qtraj
from qtraj.result import SearchResult


@pytest.fixture(scope="module")
def res():
    return qtraj.solve(qtraj.get_problem("pwl-small", levels=3), "exhaustive")


def test_x_is_a_read_only_float_ndarray(res):
    assert isinstance(res.x, np.ndarray) and res.x.dtype == np.float64 and res.x.shape == (3,)
    with pytest.raises(ValueError, match="read-only"):
        res.x[0] = 1.0
    prob = qtraj.get_problem("pwl-small", levels=3)
    assert prob.cost_values(res.x[None])[0] == pytest.approx(res.fun, rel=1e-6)  # usable as it is
    assert prob.space.index_of_values(res.x) == res.index


def test_named_values(res):
    prob = qtraj.get_problem("pwl-small", levels=3)
    assert res.names == tuple(prob.space.names)
    assert list(res.x_named) == list(prob.space.names)
    assert list(res.x_named.values()) == res.x.tolist()
    anonymous = res.replace(names=())
    assert list(anonymous.x_named) == ["x0", "x1", "x2"]
    with pytest.raises(ValueError, match="names: expected 3 names"):
        res.replace(names=("a",))


def test_equality_compares_arrays_and_results_stay_unhashable(res):
    same = SearchResult.from_json(res.to_json())
    assert same == res and not (same != res)
    assert res.replace(x=res.x + 1) != res
    assert res != "a result"
    with pytest.raises(TypeError):
        hash(res)


def test_json_round_trip_keeps_names_and_reads_records_without_them(res):
    d = json.loads(res.to_json())
    assert d["x"] == res.x.tolist() and d["names"] == list(res.names)
    del d["names"]  # a record written before the field existed
    old = SearchResult.from_dict(d)
    assert np.array_equal(old.x, res.x) and old.names == ()


def test_qubo_results_feed_the_quadratic_programs_own_evaluate():
    qo = pytest.importorskip("qiskit_optimization")
    qp = qo.QuadraticProgram()
    for v in "abcd":
        qp.binary_var(v)
    qp.minimize(linear={"a": 3, "b": -2, "c": 1, "d": -1}, quadratic={("a", "b"): -4, ("c", "d"): 2, ("b", "d"): 1})
    prob = qtraj.QUBOProblem.from_quadratic_program(qp)
    for method, kw in [("exhaustive", {}), ("durr-hoyer", {"backend": "ideal", "seed": 2}), ("random", {"seed": 1})]:
        r = qtraj.solve(prob, method, **kw)
        assert qp.objective.evaluate(r.x) == pytest.approx(r.objective)
        assert r.x_named == dict(zip("abcd", r.x.tolist(), strict=True))
    brute = min(qp.objective.evaluate(np.array([(k >> i) & 1 for i in range(4)], dtype=float)) for k in range(16))
    assert qtraj.solve(prob, "exhaustive").objective == pytest.approx(brute)
