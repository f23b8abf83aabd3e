"""Every run's account: nfev counts every cost evaluation (the N a table oracle or the ideal
backend tabulates included), wall_time_s is the whole run and info["phases_s"] splits it."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

import qtraj
from qtraj.cli import main
from qtraj.problems.custom import GridProblem
from qtraj.space import SearchSpace

# (method, problem factory, options): one small run per method of the table
SMALL = {
    "exhaustive": (lambda: qtraj.get_problem("paper-A", levels=5), {}),
    "random": (lambda: qtraj.get_problem("paper-A", levels=5), {"n_samples": 50, "rng": 1}),
    "hybrid": (lambda: qtraj.get_problem("paper-A", levels=5), {"n_samples": 50, "rng": 1, "refine_budget": 300}),
    "dp": (lambda: qtraj.get_problem("pwl-small"), {}),
    "durr-hoyer": (lambda: qtraj.get_problem("paper-A", levels=5), {"backend": "ideal", "rng": 1}),
    "quantum-random": (lambda: qtraj.get_problem("paper-A", levels=5), {"backend": "ideal", "rng": 1, "n_samples": 64}),
    "quantum-hybrid": (lambda: qtraj.get_problem("paper-A", levels=5),
                       {"backend": "ideal", "rng": 1, "n_samples": 64, "refine_budget": 300}),
    "exact": (lambda: qtraj.get_problem("paper-moon", levels=12), {}),
    "branch-and-bound": (lambda: qtraj.get_problem("paper-G", levels=21), {}),
}


def _check_account(res: qtraj.SearchResult, outer_s: float) -> None:
    phases, evals = res.info["phases_s"], res.info["cost_evals"]
    assert all(v >= 0 for v in phases.values()) and all(n >= 0 for n in evals.values())
    assert sum(evals.values()) == res.nfev
    assert sum(phases.values()) <= res.wall_time_s + 1e-9
    assert res.wall_time_s <= outer_s  # never more than the call itself took


def test_the_table_covers_every_method():
    assert set(SMALL) == set(qtraj.METHODS)


@pytest.mark.parametrize("method", sorted(SMALL))
def test_every_method_accounts_for_its_run(method):
    make, options = SMALL[method]
    problem = make()
    t0 = time.perf_counter()
    res = qtraj.solve(problem, method, **options)
    _check_account(res, time.perf_counter() - t0)


def test_ideal_durr_hoyer_counts_the_tabulated_costs():
    problem = qtraj.get_problem("paper-A", levels=6)
    N = problem.space.size
    res = qtraj.solve(problem, "durr-hoyer", backend="ideal", rng=1)
    assert res.info["cost_evals"]["tabulation"] == N
    assert res.nfev == N + res.info["cost_evals"]["search"] >= N
    assert res.info["cost_evals"]["search"] == res.circuits_run + 1  # one look-up per round and the initial state


def test_table_oracle_on_aer_counts_the_table():
    problem = qtraj.get_problem("paper-A", levels=(4, 2, 2, 2))
    res = qtraj.solve(problem, "durr-hoyer", backend="aer", rng=2, strategy="table", budget=4)
    assert res.info["cost_evals"]["tabulation"] == problem.space.size == 32
    assert res.nfev >= problem.space.size
    assert {"tabulation", "build", "search"} <= set(res.info["phases_s"])


def test_quantum_random_counts_its_subset():
    problem = qtraj.get_problem("paper-A", levels=5)
    res = qtraj.solve(problem, "quantum-random", backend="ideal", rng=3, n_samples=40)
    assert res.info["cost_evals"]["tabulation"] == 40 and res.nfev >= 40
    assert "sample" in res.info["phases_s"]


def _slow_problem(delay: float) -> tuple[GridProblem, list[int]]:
    """A vectorized cost that sleeps ``delay`` seconds per call; ``calls`` counts the states it saw."""
    seen: list[int] = []

    def cost(v: np.ndarray) -> np.ndarray:
        v = np.atleast_2d(v)
        seen.append(v.shape[0])
        if v.shape[0] > 1:
            time.sleep(delay)
        return np.asarray((v - 0.3) ** 2, dtype=float).sum(axis=1)

    space = SearchSpace.uniform([0.0, 0.0], [1.0, 1.0], 8)
    return GridProblem(cost, space, name="slow", vectorized=True), seen


def test_wall_time_includes_the_tabulation():
    """Independent of qtraj's clock: the cost itself sleeps while it is tabulated."""
    problem, seen = _slow_problem(0.3)
    seen.clear()
    res = qtraj.solve(problem, "durr-hoyer", backend="ideal", rng=0)
    assert sum(seen) >= problem.space.size  # the cost really saw every state
    assert res.nfev >= problem.space.size
    assert res.info["phases_s"]["tabulation"] >= 0.3
    assert res.wall_time_s >= 0.3


def test_polish_time_and_evaluations_are_in_the_account():
    problem = qtraj.get_problem("pwl-small")
    res = qtraj.solve(problem, "dp", polish=True)
    polish = res.info["polish"]
    assert res.info["phases_s"]["polish"] == pytest.approx(polish["wall_time_s"])
    assert res.info["cost_evals"]["polish"] == polish["nfev"] > 0
    assert res.wall_time_s >= polish["wall_time_s"]
    t0 = time.perf_counter()
    res = qtraj.solve(problem, "exhaustive", polish=True)
    _check_account(res, time.perf_counter() - t0)


def test_summary_and_cli_show_the_whole_run(capsys):
    assert main(["solve", "paper-A", "--levels", "6", "--method", "durr-hoyer", "--backend", "ideal", "--seed", "1"]) == 0
    out = capsys.readouterr().out
    line = next(t for t in out.splitlines() if "cost evals" in t)
    assert "tabulation 1,296" in line
    wall = next(t for t in out.splitlines() if "wall time" in t)
    assert "tabulation" in wall and "search" in wall
    assert main(["solve", "pwl-small", "--method", "dp", "--polish", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["wall_time_s"] >= rec["info"]["phases_s"]["polish"] > 0
    assert rec["nfev"] == sum(rec["info"]["cost_evals"].values())


def test_from_finalists_refuses_an_account_that_does_not_add_up():
    from qtraj.result import from_finalists

    problem = qtraj.get_problem("paper-A", levels=3)
    with pytest.raises(ValueError, match="do not sum to nfev"):
        from_finalists(problem, "x", [1.0], index=[0], nfev=5, wall_time_s=0.0, cost_evals={"search": 4})
    with pytest.raises(TypeError, match="exactly one of wall_time_s= or clock="):
        from_finalists(problem, "x", [1.0], index=[0], nfev=5)
