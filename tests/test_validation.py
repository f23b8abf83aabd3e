"""qtraj._validation.accepts_seed and solve(): ``seed=`` is ``rng=`` for every random method."""

import inspect

import numpy as np
import pytest

import qtraj
from qtraj.classical import hybrid, random_search
from qtraj.quantum import durr_hoyer, quantum_hybrid, quantum_random

RANDOM = {  # method -> the options of a small, fast run
    "random": {"n_samples": 6},
    "hybrid": {"n_samples": 6, "refine_budget": 50},
    "durr-hoyer": {"backend": "ideal"},
    "quantum-random": {"n_samples": 6, "backend": "ideal"},
    "quantum-hybrid": {"n_samples": 6, "backend": "ideal", "refine_budget": 50},
}


@pytest.fixture(scope="module")
def prob():
    return qtraj.get_problem("pwl-small", levels=3)


def _same_run(a, b):
    assert np.array_equal(a.x, b.x) and a.index == b.index and a.fun == b.fun
    assert a.seed == b.seed and a.nfev == b.nfev and a.oracle_calls == b.oracle_calls


def test_every_random_method_of_the_table_takes_seed(prob):
    assert {name for name, m in qtraj.METHODS.items() if "rng" in m.option_names} == set(RANDOM)


@pytest.mark.parametrize("method", list(RANDOM))
def test_solve_seed_is_rng(prob, method):
    a = qtraj.solve(prob, method, seed=3, **RANDOM[method])
    b = qtraj.solve(prob, method, rng=3, **RANDOM[method])
    _same_run(a, b)
    assert a.seed == 3
    c = qtraj.solve(prob, method, seed=4, **RANDOM[method])
    assert c.seed == 4
    with pytest.raises(ValueError, match=r"^seed, rng: give one of them"):
        qtraj.solve(prob, method, seed=3, rng=3, **RANDOM[method])
    _same_run(qtraj.solve(prob, method, seed=None, rng=3, **RANDOM[method]), b)


@pytest.mark.parametrize("func, kw", [
    (random_search, {"n_samples": 6}), (hybrid, {"n_samples": 6, "refine_budget": 50}),
    (durr_hoyer, {"backend": "ideal"}), (quantum_random, {"n_samples": 6, "backend": "ideal"}),
    (quantum_hybrid, {"n_samples": 6, "backend": "ideal", "refine_budget": 50}),
])
def test_each_method_function_takes_seed(prob, func, kw):
    _same_run(func(prob, seed=5, **kw), func(prob, rng=5, **kw))
    gen_a, gen_b = np.random.default_rng(9), np.random.default_rng(9)
    _same_run(func(prob, seed=gen_a, **kw), func(prob, rng=gen_b, **kw))  # a Generator too
    with pytest.raises(ValueError, match=r"^seed, rng"):
        func(prob, seed=5, rng=6, **kw)
    assert func.accepts_seed is True and "rng" in inspect.signature(func).parameters


def test_positional_rng_and_seed_conflict(prob):
    with pytest.raises(ValueError, match=r"^seed, rng"):
        random_search(prob, 6, 1, seed=2)
    _same_run(random_search(prob, 6, None, seed=2), random_search(prob, 6, 2))


def test_seed_is_refused_where_a_run_is_not_random(prob):
    with pytest.raises(TypeError, match=r"unknown option\(s\) \['seed'\]"):
        qtraj.solve(prob, "exhaustive", seed=1)


def test_seed_values_are_checked_as_rng(prob):
    with pytest.raises(ValueError, match=r"^rng: a seed must be a non-negative integer"):
        qtraj.solve(prob, "random", seed=-1, n_samples=6)
    with pytest.raises(TypeError, match=r"^rng: expected"):
        qtraj.solve(prob, "random", seed="one", n_samples=6)
