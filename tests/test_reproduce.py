"""``qtraj reproduce``: the quick run end to end, the committed docs, and the pieces it relies on."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from _independent import lagrange_coeffs, scipy_time
from qtraj import dh_budget, dh_statistics, durr_hoyer, get_problem, rank_model_statistics, solve
from qtraj.cli import main
from qtraj.plotting import (
    brachistochrone_figure,
    convergence_figure,
    isoperimetric_figure,
    save_figure,
)
from qtraj.quantum import IdealBackend, RankBackend
from qtraj.quantum.minimum_finding import Comparison as _Values
from qtraj.quantum.minimum_finding import RankComparison as _RankValues
from qtraj.quantum.minimum_finding import run_durr_hoyer
from qtraj.reproduce import render_markdown

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FIGURES = ("brachistochrone_ABC.png", "brachistochrone_ABC_errors.png", "brachistochrone_DEF.png",
           "brachistochrone_DEF_errors.png", "isoperimetric_GHI.png", "isoperimetric_GHI_errors.png",
           "moon_landing.png", "moon_landing_h_t.png", "moon_landing_v_t.png", "moon_landing_h_v.png",
           "moon_landing_m_t.png", "dh_convergence.png", "dh_convergence_aer.png")
PNG = b"\x89PNG\r\n\x1a\n"


def _run_dh(sampler, values, N, gen, lam, budget):
    """The loop of Algorithm 2 as a dict (``run_durr_hoyer`` returns a ``DHRun``; N is the comparison's)."""
    return dataclasses.asdict(run_durr_hoyer(sampler, values, gen, lam=lam, budget=budget))


# ------------------------------------------------------------ the quick run
@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduction")
    rc = main(["reproduce", "--quick", "--out", str(out), "--no-progress"])
    assert rc == 0
    return out, json.loads((out / "data" / "reproduction.json").read_text())


def _check_report(md: str, data: dict, seeds: int) -> None:
    for name in ("Example A", "Example B", "Example C", "Example D", "Example E", "Example F", "Example G",
                 "Example H", "Example I", "Moon landing"):
        assert name in md or name.replace("Example ", "| ") in md, name
    for head in ("Methods I-VI", "tab:title_area", "Moon landing", "Discrepancies", "Figures"):
        assert head in md
    assert "cost evaluations" in md and "oracle calls" in md
    for f in FIGURES:
        assert f"figures/{f}" in md or f.startswith("moon_landing_")
    assert data["quantum"]["IV"]["seeds"] == seeds
    assert len(data["discrepancies"]) >= 10


@pytest.mark.slow
def test_quick_run_writes_every_table_figure_and_json(quick):
    out, data = quick
    md = (out / "reproduction.md").read_text()
    _check_report(md, data, 20)
    for f in FIGURES:
        p = out / "figures" / f
        assert p.read_bytes()[:8] == PNG and p.stat().st_size > 10_000, f
    # the markdown is a function of the JSON alone
    assert render_markdown(data) == md
    assert data["meta"]["quick"] is True


@pytest.mark.slow
def test_quick_run_numbers_against_independent_checks(quick):
    _, data = quick
    b = data["brachistochrone"]
    A = get_problem("paper-A")
    # the Example A optimum's time, by scipy's QAWS quadrature of the same polynomial
    x = b["paper-A"]["result"]["x"]
    xn = [k * math.pi / 5 for k in range(6)]
    assert b["paper-A"]["result"]["fun"] == pytest.approx(scipy_time(lagrange_coeffs(xn, [2.0, *x, 0.0])), abs=1e-9)
    # ... and it beats the paper's state, also timed by scipy
    assert scipy_time(lagrange_coeffs(xn, [2.0, *A.paper.x, 0.0])) > b["paper-A"]["result"]["fun"] + 5e-4
    # Dürr–Høyer: every quantum row reports the measured statistics; IV finds the exhaustive optimum
    q = data["quantum"]
    assert q["IV"]["minimum"] == pytest.approx(min(A.cost_range(0, A.space.size)), rel=0, abs=0)
    assert q["IV"]["fraction_found"] >= 0.9
    assert q["IV"]["seed0"]["fun"] == pytest.approx(b["paper-A"]["result"]["fun"], abs=1e-12)
    N = A.space.size
    assert 0.5 * math.sqrt(N) < q["IV"]["mean_calls_to_find"] < 8 * math.sqrt(N)
    assert q["IV"]["mean_calls_spent"] >= dh_budget(N)
    for key in ("V", "VI"):
        assert q[key]["fraction_found"] >= 0.8 and q[key]["mean_calls_spent"] > q[key]["mean_calls_to_find"]
    aer = q["IV-aer"]
    assert aer["aer"]["fraction_found"] >= 0.8 and aer["ideal_same_quantization"]["fraction_found"] >= 0.8
    # the isoperimetric and moon rows agree with the methods run directly
    iso = data["isoperimetric"]
    assert iso["paper-H"]["qtraj"]["area"] == pytest.approx(-solve("paper-H", "branch-and-bound", progress=False).fun, rel=1e-12)
    assert iso["paper-I"]["window"]["is_certified_state"] is True
    assert iso["paper-G"]["qtraj"]["area"] > iso["paper-G"]["paper"]["area"]
    moon = data["moon"]
    assert moon["I"]["qtraj"]["final_mass"] > moon["I"]["paper"]["mass"]
    assert moon["I"]["qtraj"]["final_mass"] < moon["I"]["reference"]["objective"]


def test_committed_docs_are_a_full_run_and_consistent():
    data = json.loads((DOCS / "data" / "reproduction.json").read_text())
    md = (DOCS / "reproduction.md").read_text()
    assert data["meta"]["quick"] is False and data["meta"]["seeds"] >= 100
    assert data["quantum"]["IV-aer"]["aer"]["seeds"] >= 100
    _check_report(md, data, data["meta"]["seeds"])
    assert render_markdown(data) == md, "docs/reproduction.md is stale: run `qtraj reproduce --render` (or a full run)"
    for f in FIGURES:
        assert (DOCS / "figures" / f).read_bytes()[:8] == PNG, f
    assert "docs/reproduction.md" in (ROOT / "README.md").read_text()


def test_cli_rejects_bad_seed_counts(capsys, tmp_path):
    assert main(["reproduce", "--quick", "--seeds", "0", "--out", "unused"]) == 2
    assert "--seeds" in capsys.readouterr().err
    assert main(["reproduce", "--render", "--out", str(tmp_path)]) == 2
    assert "not found" in capsys.readouterr().err


def test_render_rewrites_the_markdown_from_the_json(tmp_path):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "reproduction.json").write_text((DOCS / "data" / "reproduction.json").read_text())
    assert main(["reproduce", "--render", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "reproduction.md").read_text() == (DOCS / "reproduction.md").read_text()


# ------------------------------------------------------------ statistics
def test_dh_statistics_equals_durr_hoyer_seed_by_seed():
    p = get_problem("paper-A", levels=(5, 4, 3, 2))
    st = dh_statistics(p, [0, 1, 2, 7], backend="ideal", keep_histories=4)
    for i, s in enumerate(st.seeds):
        r = durr_hoyer(p, backend="ideal", rng=s)
        assert st.spent[i] == r.oracle_calls
        assert st.first_found[i] == r.info["oracle_calls_to_final_minimum"]
        assert st.found[i] == r.info["found_true_minimum"]
        assert [h["oracle_calls"] for h in st.histories[i]] == [h["oracle_calls"] for h in r.history]
    s = st.summary()
    assert s["seeds"] == 4 and s["budget"] == pytest.approx(dh_budget(p.space.size))


def test_rank_model_is_the_ideal_backend_on_ranks():
    N = 3000
    ranks = np.arange(N)
    for seed in range(5):
        a = _run_dh(IdealBackend(ranks, ranks.astype(float)), _Values(ranks, ranks, N), N, np.random.default_rng(seed), 1.34, None)
        b = _run_dh(RankBackend(N), *_rank_values(N), np.random.default_rng(seed), 1.34, None)
        assert a["history"] == b["history"] and a["oracle_calls"] == b["oracle_calls"]


def _rank_values(N):
    return _RankValues(N), N


def test_rank_model_matches_ideal_statistics_on_distinct_random_costs():
    """Only N matters for distinct costs: the ideal backend on a shuffled cost table has the
    rank model's distribution of oracle calls to find the minimum (two-sample KS)."""
    N = 4096
    rng = np.random.default_rng(3)
    costs = rng.permutation(N).astype(float) * 0.37 + 1.0
    states = np.arange(N)
    be, val = IdealBackend(states, costs), _Values(states, costs, N)
    ideal = [_run_dh(be, val, N, np.random.default_rng(10_000 + s), 1.34, None) for s in range(300)]
    model = rank_model_statistics(N, 300)
    ff = np.array([r["first_found"] for r in ideal], dtype=float)
    assert all(r["value"] == costs.min() for r in ideal) and model.fraction_found == 1.0
    assert stats.ks_2samp(ff, model.first_found).pvalue > 1e-3
    assert model.summary()["mean_calls_to_find"] == pytest.approx(ff.mean(), rel=0.2)


def test_rank_model_validates_n():
    with pytest.raises(ValueError):
        rank_model_statistics(0, 3)
    with pytest.raises(ValueError):
        dh_statistics(get_problem("pwl-small"), [], backend="ideal")


# ------------------------------------------------------------ methods and figures
def test_branch_and_bound_is_a_solve_method():
    p = get_problem("paper-G", levels=21)
    bb = solve(p, "branch-and-bound", progress=False)
    ex = solve(p, "exhaustive", progress=False)
    assert tuple(bb.x) == tuple(ex.x) and bb.fun == pytest.approx(ex.fun, rel=1e-12)
    with pytest.raises(TypeError, match="IsoperimetricLagrange"):
        solve("paper-A", "branch-and-bound")


def test_paper_figures(tmp_path):
    A, D = get_problem("paper-A"), get_problem("paper-D3")
    f = save_figure(brachistochrone_figure([("A", A, A.paper.x), ("D3", D, (0.4, -0.2))], errors=True), tmp_path / "b")
    assert f.name == "b.png" and f.read_bytes()[:8] == PNG
    G = get_problem("paper-G")
    g = save_figure(isoperimetric_figure([("G", G, (0.41, 0.75, 0.98))]), tmp_path / "g.png")
    assert g.read_bytes()[:8] == PNG
    hist = [{"oracle_calls": 0, "threshold": math.inf}, {"oracle_calls": 3, "threshold": 2.0}, {"oracle_calls": 40, "threshold": 1.0}]
    c = save_figure(convergence_figure([("s0", hist, 100)], minimum=1.0, marks={"budget": 90}), tmp_path / "c.png")
    assert c.read_bytes()[:8] == PNG
    with pytest.raises(ValueError):
        brachistochrone_figure([])
    with pytest.raises(ValueError):
        convergence_figure([])
    with pytest.raises(ValueError):
        brachistochrone_figure([("bad", A, (1.0, 2.0))])


def test_convergence_histories_in_cost_units():
    """The Aer figure's runs compare quantized integers; the figure plots each running best's cost."""
    from qtraj.reproduce.figures import _in_cost_units
    from qtraj.reproduce.records import HistoryPoint

    small = get_problem("paper-A", levels=(4, 2, 2, 2))
    r = solve(small, "durr-hoyer", backend="ideal", strategy="table", rng=4)
    hist = [HistoryPoint(oracle_calls=h["oracle_calls"], threshold=h["threshold"], state=h["state"])
            for h in r.history if h.get("stage") == "durr-hoyer"]
    assert all(float(h.threshold).is_integer() for h in hist)  # the oracle's integers, not seconds
    shown = _in_cost_units(small, hist)
    states = [h.state for h in hist]
    expected = small.cost_values(small.space.to_values(np.array(states)))
    assert [p["threshold"] for p in shown] == pytest.approx(list(expected), rel=1e-12)
    times = [p["threshold"] for p in shown]
    assert all(b <= a for a, b in zip(times, times[1:], strict=False))
    assert min(p["threshold"] for p in shown) < 1.1  # seconds: a travel time near the cycloid's 1.0035
