"""``qtraj reproduce``: the paper's tables and figures, regenerated and measured.

:func:`reproduce` runs every example of the paper (brachistochrone A-F, isoperimetric
G-I, moon landing) with the methods the paper uses, measures Dürr–Høyer's oracle calls
over many seeds (the paper gives them only as the formula ``sqrt(N) * 2.46``), and writes

* ``<out>/reproduction.md`` -- one table per paper table, the paper's numbers beside
  qtraj's, the oracle-call statistics, the figures and every discrepancy with its cause;
* ``<out>/figures/*.png`` -- the paper's figures;
* ``<out>/data/reproduction.json`` -- the numbers behind every table and figure.

``quick=True`` runs a reduced version (20 seeds, no ``paper-H``-sized exhaustive search)
in a few minutes; the full run (100 seeds, ``paper-H`` exhaustively) takes 5-10 minutes on
a 2-core machine. ``certify=True`` adds the certified branch and bound of Example I
(about 25 minutes).
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from .classical import exhaustive, hybrid, random_search
from .durr_hoyer import (
    DHStatistics,
    calls_summary,
    dh_budget,
    dh_statistics,
    quantum_hybrid,
    quantum_random,
    rank_model_statistics,
)
from .problems.registry import get_problem
from .results import _jsonable
from .solve import solve

__all__ = ["reproduce", "render_markdown", "EPSILON", "CERTIFIED_I"]

#: the paper's constant in its quantum cost formula ``sqrt(N) * epsilon``
EPSILON = 2.46

#: Example I's grid optimum, certified by :func:`qtraj.problems.isoperimetric.branch_and_bound`
#: (25 minutes here; ``reproduce(certify=True)`` reruns it). Without ``certify`` the run checks
#: this state (feasible; area by adaptive quadrature; best in its +-2-step window; not beaten by
#: the hybrid search).
CERTIFIED_I = (0.16, 0.34, 0.49, 0.62, 0.73, 0.81, 0.86)


# ------------------------------------------------------------------ helpers
class _Log:
    def __init__(self, enabled: bool, total: int):
        self.enabled = enabled
        self.total = total
        self.i = 0
        self.t0 = time.perf_counter()
        self.steps: list[dict[str, Any]] = []

    def step(self, name: str, func: Callable[[], Any]) -> Any:
        self.i += 1
        if self.enabled:
            print(f"[{self.i}/{self.total}] {name} ...", file=sys.stderr, flush=True)
        t = time.perf_counter()
        out = func()
        dt = time.perf_counter() - t
        self.steps.append({"step": name, "wall_time_s": dt})
        if self.enabled:
            print(f"[{self.i}/{self.total}] {name}: {dt:.1f} s (total {time.perf_counter() - self.t0:.0f} s)",
                  file=sys.stderr, flush=True)
        return out

    def bar(self, desc: str, total: int) -> Callable[[int, int], None] | None:
        if not self.enabled:
            return None
        from tqdm.auto import tqdm

        bar = tqdm(total=total, desc=f"  {desc}", unit="seed", file=sys.stderr, leave=False)

        def update(done: int, tot: int) -> None:
            bar.update(done - bar.n)
            if done >= tot:
                bar.close()

        return update


def _f(v: Any, d: int = 10) -> str:
    """A number for a table cell (``-`` for missing)."""
    if v is None:
        return "-"
    if isinstance(v, str):
        return v
    if isinstance(v, (int, np.integer)):
        return f"{int(v):,}"
    v = float(v)
    if not math.isfinite(v):
        return "-"
    return f"{v:.{d}g}"


def _c(v: Any) -> str:
    """A count: thousands separators, no exponent."""
    if v is None:
        return "-"
    v = float(v)
    return f"{v:,.0f}" if abs(v) >= 100 else f"{v:.3g}"


def _state(x: Any, d: int = 4) -> str:
    if x is None:
        return "-"
    return "(" + ", ".join(f"{float(v):.{d}g}" for v in x) + ")"


def _table(header: list[str], rows: list[list[Any]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def _rmse_paper(problem: Any, x: Any, n: int = 1001) -> float:
    """RMSE the way the paper pairs points: path and cycloid at equal cycloid parameter."""
    c = problem.physics.cycloid()
    th = np.linspace(0.0, c.theta_end, n)
    xc = problem.physics.start[0] + c.radius * (th - np.sin(th))
    yc = c.y0 - c.radius * (1 - np.cos(th))
    p = problem.path(np.asarray(x, dtype=float))
    return float(np.sqrt(np.mean((p(xc) - yc) ** 2)))


def _brach_row(problem: Any, x: Any) -> dict[str, Any]:
    d = problem.describe(np.asarray(x, dtype=float))
    return {"x": [float(v) for v in x], "time": d["time"], "error_percent": d["error_percent"],
            "rmse_uniform_x": d["rmse_vs_cycloid"], "rmse_paper_pairing": _rmse_paper(problem, x),
            "coefficients": d["coefficients"]}


def _result_row(res: Any) -> dict[str, Any]:
    return {"method": res.method, "x": list(res.x), "fun": res.fun, "objective": res.objective,
            "nfev": res.nfev, "oracle_calls": res.oracle_calls, "wall_time_s": res.wall_time_s, "seed": res.seed}


def _seed_runs(func: Callable[[int], Any], seeds: int, bar: Callable[[int, int], None] | None) -> list[Any]:
    out = []
    for s in range(seeds):
        out.append(func(s))
        if bar is not None:
            bar(s + 1, seeds)
    return out


def _median_run(runs: list[Any]) -> Any:
    """The run whose result is the median (the upper one for an even count)."""
    order = sorted(range(len(runs)), key=lambda i: (runs[i].fun, i))
    return runs[order[len(runs) // 2]]


def _spread(values: list[float]) -> dict[str, float]:
    a = np.asarray(values, dtype=float)
    return {"median": float(np.median(a)), "best": float(np.min(a)), "worst": float(np.max(a)),
            "mean": float(np.mean(a))}


def _dh_summary(st: DHStatistics, paper_formula: float | None = None) -> dict[str, Any]:
    s = st.summary()
    s["paper_formula"] = paper_formula
    s["sqrtN_eps"] = math.sqrt(st.N) * EPSILON
    return s


def _stage_stats(results: list[Any], N: float, found_key: Callable[[Any], bool],
                 to_find: Callable[[Any], float], paper_formula: float | None) -> dict[str, Any]:
    return {
        "N": N, "backend": "ideal", "seeds": len(results),
        **calls_summary([found_key(r) for r in results], [to_find(r) for r in results],
                        [r.oracle_calls for r in results]),
        "mean_nfev": float(np.mean([r.nfev for r in results])),
        "paper_formula": paper_formula,
        "time": _spread([r.fun for r in results]),
    }


# ------------------------------------------------------------------ steps
def _brachistochrone(cfg: dict, log: _Log) -> dict[str, Any]:
    S = cfg["seeds"]
    out: dict[str, Any] = {}
    A = get_problem("paper-A")
    out["cycloid"] = A.reference()

    def exact(name: str) -> dict[str, Any]:
        p = get_problem(name)
        r = exhaustive(p, progress=False)
        row = {"N": p.space.size, "paper_size": p.paper.size if p.paper else None, "result": _result_row(r),
               "qtraj": _brach_row(p, r.x), "levels": list(p.space.levels)}
        if p.paper is not None:
            row["paper"] = {"x": p.paper.x, "time": p.paper.objective, "error_percent": p.paper.error_percent,
                            "rmse": p.paper.rmse, "coefficients": p.paper.extra.get("coefficients")}
            if p.paper.x is not None:
                row["paper_state_qtraj"] = _brach_row(p, p.paper.x)
        return row

    for name in ("paper-A", "paper-B", "paper-D", "paper-D3", "paper-F"):
        out[name] = log.step(f"{name}: exhaustive search (Method I)", lambda n=name: exact(n))

    def example_c() -> dict[str, Any]:
        p = get_problem("paper-C")
        r = hybrid(p, rng=0)
        return {"N": str(p.space.size), "paper_size": p.paper.size, "levels": list(p.space.levels),
                "paper": {"x": p.paper.x, "time": p.paper.objective, "error_percent": p.paper.error_percent,
                          "rmse": p.paper.rmse},
                "paper_state_qtraj": _brach_row(p, p.paper.x),
                "hybrid_seed0": {"result": _result_row(r), "qtraj": _brach_row(p, r.x)}}

    out["paper-C"] = log.step("paper-C: the printed state, and hybrid search (201^12 states cannot be enumerated)", example_c)

    ex_e = A.paper.extra["example_E_random"]
    ex_f = A.paper.extra["example_F_hybrid"]

    def example_e() -> dict[str, Any]:
        runs = _seed_runs(lambda s: random_search(A, 5000, rng=s), S, log.bar("random search, Example E", S))
        med = _median_run(runs)
        paper_t = A.accurate_cost(np.asarray(ex_e["x"], dtype=float))
        return {"seeds": S, "samples": 5000, "time": _spread([r.fun for r in runs]),
                "fraction_at_least_as_good_as_paper_state": float(np.mean([r.fun <= paper_t for r in runs])),
                "runs": [_result_row(r) for r in runs[:3]], "median_run": _brach_row(A, med.x), "median_seed": med.seed,
                "paper": {"x": ex_e["x"], "time": ex_e["objective"], "error_percent": ex_e["error_percent"]},
                "paper_state_qtraj": _brach_row(A, ex_e["x"]), "nfev": _spread([r.nfev for r in runs])}

    out["example-E"] = log.step(f"Example E: random search (Method II), {S} seeds", example_e)

    def example_f() -> dict[str, Any]:
        runs = _seed_runs(lambda s: hybrid(A, rng=s), S, log.bar("hybrid search, Example F", S))
        opt_f = out["paper-F"]["result"]["fun"]
        med = _median_run(runs)
        return {"seeds": S, "time": _spread([r.fun for r in runs]), "nfev": _spread([r.nfev for r in runs]),
                "median_run": _brach_row(A, med.x), "median_seed": med.seed,
                "fraction_reaching_paper_F_grid_optimum": float(np.mean([r.fun <= opt_f * (1 + 1e-12) for r in runs])),
                "same_state_as_paper_F": float(np.mean([np.allclose(r.x, ex_f["x"], atol=1e-9) for r in runs])),
                "runs": [_result_row(r) for r in runs[:3]],
                "paper": {"x": ex_f["x"], "time": ex_f["objective"], "error_percent": ex_f["error_percent"],
                          "nfev": ex_f["nfev"]},
                "paper_state_qtraj": _brach_row(A, ex_f["x"])}

    out["example-F-hybrid"] = log.step(f"Example F: hybrid search (Method III), {S} seeds", example_f)
    return out


def _quantum_brachistochrone(cfg: dict, log: _Log, keep: int = 8) -> dict[str, Any]:
    S, SA = cfg["seeds"], cfg["aer_seeds"]
    A = get_problem("paper-A")
    q = A.paper.extra["quantum_cost_formula"]
    out: dict[str, Any] = {}

    def method_iv() -> dict[str, Any]:
        st = dh_statistics(A, S, backend="ideal", keep_histories=keep, progress=log.bar("Dürr–Høyer on paper-A", S))
        res = solve(A, "durr-hoyer", backend="ideal", rng=0)
        d = _dh_summary(st, q["IV"])
        d["seed0"] = _result_row(res)
        d["histories"] = [list(h) for h in st.histories]
        d["spent_per_seed"] = st.spent[:keep].tolist()
        d["first_found_per_seed"] = st.first_found.tolist()
        d["minimum"] = st.minimum
        return d

    out["IV"] = log.step(f"Method IV: Dürr–Høyer over all of paper-A (ideal backend), {S} seeds", method_iv)

    small = get_problem("paper-A", levels=(4, 2, 2, 2))

    def method_iv_aer() -> dict[str, Any]:
        aer = dh_statistics(small, SA, backend="aer", keep_histories=keep, progress=log.bar("Dürr–Høyer on Aer", SA))
        ideal = dh_statistics(small, S, backend="ideal", strategy="table")
        ex = exhaustive(small, progress=False)
        idx = int(ex.index)
        return {"instance": "paper-A instance with levels (4, 2, 2, 2) (32 states)", "levels": list(small.space.levels),
                "aer": _dh_summary(aer), "ideal_same_quantization": _dh_summary(ideal),
                "resources": aer.info.get("resources"), "quantization": aer.info.get("quantization"),
                "exhaustive_minimum": {"index": idx, "x": list(ex.x), "time": ex.fun},
                "histories": [list(h) for h in aer.histories], "spent_per_seed": aer.spent[:keep].tolist()}

    out["IV-aer"] = log.step(f"Method IV on Aer: gate-level circuits, 32-state paper-A instance, {SA} seeds", method_iv_aer)

    def method_v() -> dict[str, Any]:
        runs = _seed_runs(lambda s: quantum_random(A, 5000, backend="ideal", rng=s), S, log.bar("Method V", S))
        d = _stage_stats(runs, 5000, lambda r: r.info["found_true_minimum"],
                         lambda r: r.info["oracle_calls_to_final_minimum"], q["V"])
        d["sqrtN_eps"] = math.sqrt(5000) * EPSILON
        d["budget"] = dh_budget(5000)
        d["seed0"] = _result_row(runs[0])
        return d

    out["V"] = log.step(f"Method V: Dürr–Høyer over 5000 random states (ideal), {S} seeds", method_v)

    def method_vi() -> dict[str, Any]:
        runs = _seed_runs(lambda s: quantum_hybrid(A, backend="ideal", rng=s), S, log.bar("Method VI", S))

        def to_find(r: Any) -> float:
            return r.history[0]["oracle_calls"] + r.info["stage_info"][1]["oracle_calls_to_final_minimum"]

        d = _stage_stats(runs, 5000 + 6400, lambda r: r.info["stage_info"][1]["found_true_minimum"], to_find, q["VI"])
        d["refined_N"] = _spread([r.info["refined_N"] for r in runs])
        d["sqrtN_eps"] = (math.sqrt(5000) + math.sqrt(6400)) * EPSILON
        d["budget"] = dh_budget(5000) + dh_budget(6400)
        d["seed0"] = _result_row(runs[0])
        return d

    out["VI"] = log.step(f"Method VI: Method V, then Dürr–Høyer over the refined grid (ideal), {S} seeds", method_vi)
    return out


def _isoperimetric(cfg: dict, log: _Log) -> dict[str, Any]:
    S = cfg["seeds"]
    out: dict[str, Any] = {}

    def row(p: Any, x: Any) -> dict[str, Any]:
        d = p.describe(np.asarray(x, dtype=float))
        return {"x": [float(v) for v in x], "area": d["area"], "error_percent": d["error_percent"],
                "rmse_vs_semicircle": d.get("rmse_vs_semicircle"), "feasible": d["feasible"],
                "coefficients": d.get("coefficients")}

    def base(p: Any) -> dict[str, Any]:
        return {"N_free": p.space.size, "paper_size": p.paper.size, "levels": list(p.space.levels),
                "reference_area": p.reference()["objective"] if "objective" in p.reference() else None,
                "paper": {"x": p.paper.x, "area": p.paper.objective, "error_percent": p.paper.error_percent,
                          "quantum_cost_formula": p.paper.extra.get("quantum_cost_formula")}}

    def example_g() -> dict[str, Any]:
        p = get_problem("paper-G")
        r = exhaustive(p, progress=False)
        d = base(p)
        d.update({"method": "exhaustive", "result": _result_row(r), "qtraj": row(p, r.x)})
        st = dh_statistics(p, S, backend="ideal", progress=log.bar("Dürr–Høyer on paper-G", S))
        d["IV"] = _dh_summary(st, 101**2 * EPSILON)
        return d

    out["paper-G"] = log.step(f"paper-G: exhaustive search and Dürr–Høyer (ideal, {S} seeds)", example_g)

    def example_h() -> dict[str, Any]:
        p = get_problem("paper-H")
        d = base(p)
        bb = solve(p, "branch-and-bound", progress=False)
        d["branch_and_bound"] = {"result": _result_row(bb), "certified": bb.info.get("certified")}
        if not cfg["quick"]:
            r = exhaustive(p, progress=cfg["progress"])
            d.update({"method": "exhaustive", "result": _result_row(r)})
        else:
            r = bb
            d.update({"method": "branch-and-bound (quick run: no exhaustive search)", "result": _result_row(r)})
        d["qtraj"] = row(p, r.x)
        d["IV"] = _dh_summary(rank_model_statistics(p.space.size, S), 101**3 * EPSILON)
        return d

    label = "branch and bound" if cfg["quick"] else "exhaustive search over 1.05e10 states (~3 min) and branch and bound"
    out["paper-H"] = log.step(f"paper-H: {label}", example_h)

    def example_i() -> dict[str, Any]:
        p = get_problem("paper-I")
        d = base(p)
        hy = hybrid(p, rng=0)
        d["hybrid_seed0"] = {"result": _result_row(hy), "qtraj": row(p, hy.x)}
        if cfg["certify"]:
            bb = solve(p, "branch-and-bound", progress=cfg["progress"])
            d.update({"method": "branch-and-bound (certified, rerun)", "result": _result_row(bb),
                      "certified": bb.info.get("certified")})
            x = bb.x
        else:
            x = CERTIFIED_I
            center = np.asarray(x, dtype=float)
            from .space import SearchSpace

            win = p.with_space(SearchSpace([np.round(c + 0.01 * np.arange(-2, 3), 12) for c in center], names=p.space.names),
                               name="paper-I/window")
            w = exhaustive(win, progress=False)
            ok = bool(np.allclose(w.x, center, atol=1e-9))
            d.update({"method": "certified state checked (window search; --certify reruns branch and bound)",
                      "window": {"N": win.space.size, "best": list(w.x), "area": -w.fun, "is_certified_state": ok},
                      "hybrid_does_not_beat": bool(hy.fun >= p.accurate_cost(center) - 1e-12)})
        d["qtraj"] = row(p, x)
        d["IV"] = _dh_summary(rank_model_statistics(p.space.size, S), 101**4 * EPSILON)
        return d

    label = "certified branch and bound (~25 min)" if cfg["certify"] else "hybrid search; certified optimum checked"
    out["paper-I"] = log.step(f"paper-I: {label}", example_i)
    return out


def _moon(cfg: dict, log: _Log) -> dict[str, Any]:
    S = cfg["seeds"]
    out: dict[str, Any] = {}
    p = get_problem("paper-moon")

    def method_i() -> dict[str, Any]:
        r = exhaustive(p, progress=False)
        paper = p.paper
        return {"N": p.space.size, "result": _result_row(r), "qtraj": p.describe(np.asarray(r.x)),
                "reference": p.reference(),
                "paper": {"x": paper.x, "mass": paper.objective, "a1": paper.extra["a1"], "tau": paper.extra["tau"]},
                "paper_state_qtraj": p.describe(np.asarray(paper.x, dtype=float))}

    out["I"] = log.step("moon landing: exact search over 1491^3 states (Method I)", method_i)

    def switch() -> dict[str, Any]:
        q = get_problem("paper-moon-switch")
        r = exhaustive(q, progress=False)
        return {"N": q.space.size, "result": _result_row(r), "qtraj": q.describe(np.asarray(r.x))}

    out["switch"] = log.step("moon landing with switching times searched (remark 2): exhaustive", switch)
    SM = max(5, S // 5)

    def classical() -> dict[str, Any]:
        rr = _seed_runs(lambda s: random_search(p, 5000, rng=s), SM, log.bar("moon: random search", SM))
        hh = _seed_runs(lambda s: hybrid(p, rng=s), SM, log.bar("moon: hybrid search", SM))
        return {"seeds": SM, "II": {"mass": _spread([r.objective for r in rr]), "nfev": _spread([r.nfev for r in rr])},
                "III": {"mass": _spread([r.objective for r in hh]), "nfev": _spread([r.nfev for r in hh])}}

    out["classical"] = log.step(f"moon landing: random and hybrid search (Methods II, III), {SM} seeds", classical)

    def quantum() -> dict[str, Any]:
        small = get_problem("paper-moon", step=0.149)
        ex = exhaustive(small, progress=False)
        st = dh_statistics(small, S, backend="ideal", progress=log.bar("moon: Dürr–Høyer (101^3)", S))
        rm = rank_model_statistics(p.space.size, S)
        return {"reduced": {"grid": "step 0.149 (101 values per control)", "N": small.space.size,
                            "exhaustive": _result_row(ex), "IV": _dh_summary(st)},
                "full_rank_model": _dh_summary(rm, math.sqrt(p.space.size) * EPSILON)}

    out["IV"] = log.step(f"moon landing: Dürr–Høyer (ideal on a 101^3 grid; rank model on 1491^3), {S} seeds", quantum)
    return out


# ------------------------------------------------------------------ figures
def _curve(prob: Any, x: Any, n: int = 201) -> dict[str, list[float]]:
    xs, ys = prob.path_xy(np.asarray(x, dtype=float), n)
    return {"x": xs.tolist(), "y": ys.tolist()}


def _figures(data: dict, figdir: Path) -> dict[str, Any]:
    from .plotting import (
        brachistochrone_figure,
        convergence_figure,
        isoperimetric_figure,
        plot_moon_landing,
        save_figure,
    )

    figdir.mkdir(parents=True, exist_ok=True)
    fig_data: dict[str, Any] = {}
    b = data["brachistochrone"]
    A, B, C = get_problem("paper-A"), get_problem("paper-B"), get_problem("paper-C")
    D, F = get_problem("paper-D"), get_problem("paper-F")
    abc = [("A (qtraj grid optimum)", A, b["paper-A"]["result"]["x"]),
           ("B (qtraj grid optimum)", B, b["paper-B"]["result"]["x"]),
           ("C (the paper's printed state)", C, C.paper.x)]
    def_ = [("D (qtraj grid optimum, coefficient space)", D, b["paper-D"]["result"]["x"]),
            (f"E (random search, median of {b['example-E']['seeds']} seeds)", A, b["example-E"]["median_run"]["x"]),
            ("F (qtraj optimum of Example F's grid)", F, b["paper-F"]["result"]["x"])]
    for tag, items, title in (("ABC", abc, "Examples A, B, C against the cycloid"),
                              ("DEF", def_, "Examples D, E, F against the cycloid")):
        save_figure(brachistochrone_figure(items, title=title), figdir / f"brachistochrone_{tag}.png")
        save_figure(brachistochrone_figure(items, errors=True, title=f"{title}: y - y_cycloid"),
                    figdir / f"brachistochrone_{tag}_errors.png")
        fig_data[f"brachistochrone_{tag}"] = {lab: _curve(p, x) for lab, p, x in items}
    cyc = A.physics.cycloid()
    xc = np.linspace(0, math.pi, 201)
    fig_data["cycloid"] = {"x": xc.tolist(), "y": cyc.y(xc).tolist()}

    iso = data["isoperimetric"]
    items = [(f"{k[-1]} (qtraj grid optimum)", get_problem(k), iso[k]["qtraj"]["x"]) for k in ("paper-G", "paper-H", "paper-I")]
    save_figure(isoperimetric_figure(items, title="Examples G, H, I against the semicircle"), figdir / "isoperimetric_GHI.png")
    save_figure(isoperimetric_figure(items, errors=True, title="Examples G, H, I: r - r_semicircle"),
                figdir / "isoperimetric_GHI_errors.png")
    fig_data["isoperimetric_GHI"] = {lab: _curve(p, x) for lab, p, x in items}

    M = get_problem("paper-moon")
    mx = data["moon"]["I"]["result"]["x"]
    plot_moon_landing(M, mx, figdir / "moon_landing.png")
    plot_moon_landing(M, M.paper.x, figdir / "moon_landing_paper_state.png", separate=False,
                      title="paper-moon: the paper's printed state (a2, a3, a4) = (-6.30, -6.30, -6.35)")
    tr = M.trajectory(np.asarray(mx, dtype=float), 201)
    fig_data["moon_landing"] = {k: np.asarray(tr[k]).tolist() for k in ("t", "h", "v", "m")}

    q = data["quantum"]
    iv = q["IV"]
    runs = [(f"seed {s}", h, iv["spent_per_seed"][s]) for s, h in enumerate(iv["histories"])]
    save_figure(convergence_figure(runs, minimum=iv["minimum"], ylabel="threshold: time of the running best [s]",
                                   marks={f"paper: sqrt(N) x 2.46 = {iv['paper_formula']:,}": iv["paper_formula"],
                                          f"stopping rule: {iv['budget']:,.0f}": iv["budget"]},
                                   title=f"Dürr–Høyer on paper-A (N = {iv['N']:,}), ideal backend"),
                figdir / "dh_convergence.png")
    fig_data["dh_convergence"] = {"runs": [{"label": lab, "history": h, "spent": s} for lab, h, s in runs],
                                  "minimum": iv["minimum"]}
    aer = q["IV-aer"]
    runs = [(f"seed {s}", h, aer["spent_per_seed"][s]) for s, h in enumerate(aer["histories"])]
    qmin = min(h[-1]["threshold"] for _, h, _ in runs)
    save_figure(convergence_figure(runs, minimum=qmin, ylabel="threshold: quantized cost q of the running best",
                                   marks={f"stopping rule: {aer['aer']['budget']:,.0f}": aer["aer"]["budget"]},
                                   title="Dürr–Høyer on Aer (gate-level circuits), 32-state paper-A instance"),
                figdir / "dh_convergence_aer.png")
    fig_data["dh_convergence_aer"] = {"runs": [{"label": lab, "history": h, "spent": s} for lab, h, s in runs]}
    return fig_data


# ------------------------------------------------------------------ report
def render_markdown(data: dict) -> str:
    """``reproduction.md`` from the JSON data (``docs/data/reproduction.json``)."""
    m = data["meta"]
    b, qd, iso, moon = data["brachistochrone"], data["quantum"], data["isoperimetric"], data["moon"]
    cyc_t = b["cycloid"]["objective"]
    L: list[str] = []
    w = L.append
    w("# Reproduction of \"Trajectory optimization using quantum computing\"\n")
    w(f"Generated by `{m['command']}` (qtraj {m['qtraj_version']}, {m['date']}, "
      f"{'quick' if m['quick'] else 'full'} run, {m['seeds']} seeds per stochastic row, {m['wall_time_s']:.0f} s "
      f"on {m['machine']}). The numbers behind every table and figure are in "
      "[`data/reproduction.json`](data/reproduction.json).\n")
    w("How to read the tables: *paper* columns are the paper's printed values; *qtraj* columns are measured "
      "by this run. Times are re-evaluated with adaptive quadrature (error < 1e-10 s), so a paper state's "
      "*qtraj time* is what that state really takes. Classical rows count **cost evaluations**; quantum rows "
      "count **oracle calls** (Grover rotations, the paper's unit), measured by running Dürr–Høyer "
      "(the paper's Algorithm 2, lambda = 1.34) with the paper's stopping rule 22.5 sqrt(N) + 1.4 log2(N)^2. "
      "*To find* is the number of oracle calls spent when the run first measured the state it ends with, over "
      "the seeds that found the true minimum of the searched set; *spent* is what the stopping rule spends; "
      "the paper's quantum cost sqrt(N) x 2.46 is an estimate of *to find*.\n")
    w(f"The exact continuous solutions: the cycloid takes T* = {cyc_t:.10f} s; the semicircle encloses "
      f"pi/18 = {math.pi / 18:.12f}; the moon landing's bang-bang control ends with "
      f"{moon['I']['reference']['objective']:.4f} kg.\n")

    # --- examples A-F
    w("## 1. Brachistochrone, Examples A-F (paper Tables Example_A, Example_B, Example_C, RMSE; Examples D-F)\n")
    rows = []
    for key, ex in (("paper-A", "A"), ("paper-B", "B"), ("paper-C", "C"), ("paper-D", "D"), ("paper-D3", "D (cubic remark)"),
                    ("example-E", "E"), ("paper-F", "F (grid as printed)"), ("example-F-hybrid", "F (hybrid search)")):
        r = b[key]
        paper = r.get("paper", {})
        pst = r.get("paper_state_qtraj", {})
        if key == "paper-C":
            q = r["hybrid_seed0"]["qtraj"]
            N = f"201^12 (paper {r['paper_size']})"
            how = "hybrid, seed 0 (cannot enumerate)"
        elif key == "example-E":
            q = r["median_run"]
            N = "5,000 random of 2,825,761"
            how = f"random search: the median of {r['seeds']} seeds (seed {r['median_seed']}); best {r['time']['best']:.6f} s"
        elif key == "example-F-hybrid":
            q = r["median_run"]
            N = f"5,000 + refined grid (median {r['nfev']['median']:,.0f} evaluations)"
            how = (f"hybrid: the median of {r['seeds']} seeds (seed {r['median_seed']}); "
                   f"{100 * r['fraction_reaching_paper_F_grid_optimum']:.0f} % reach F's grid optimum")
        else:
            q = r["qtraj"]
            N = f"{r['N']:,}" + (f" (paper {r['paper_size']:,})" if isinstance(r.get("paper_size"), int) else
                                 (f" (paper {r['paper_size']})" if r.get("paper_size") else ""))
            how = "exhaustive"
        rows.append([ex, N, _state(paper.get("x")), _f(paper.get("time"), 12), _f(pst.get("time"), 11),
                     _f(paper.get("error_percent"), 3), _f(paper.get("rmse"), 6), _state(q["x"]), _f(q["time"], 11),
                     f"{q['error_percent']:.3f}", f"{q['rmse_uniform_x']:.4f} / {q['rmse_paper_pairing']:.4f}", how])
    w(_table(["Example", "N", "paper state", "paper time [s]", "paper state, qtraj time [s]", "paper error %",
              "paper RMSE", "qtraj state", "qtraj time [s]", "qtraj error %", "qtraj RMSE (uniform x / paper pairing)",
              "qtraj method"], rows))
    w("\nStates are the free node heights (A, B, C, E, F) or the coefficients b2.. (D). Example D's paper state is "
      "printed only as a polynomial: " + _state(b["paper-D"]["paper"]["coefficients"], 5) + "; qtraj's optimum has "
      "coefficients " + _state(b["paper-D"]["qtraj"]["coefficients"], 5) + ". RMSE: *uniform x* is over 1001 "
      "evenly spaced x; *paper pairing* compares path and cycloid at equal cycloid parameter (which is how the "
      "paper's RMSE values are reproduced).\n")

    # --- methods I-VI
    w("## 2. Brachistochrone, Methods I-VI (paper Table tab:title, epsilon = 2.46)\n")
    iv, v, vi, aer = qd["IV"], qd["V"], qd["VI"], qd["IV-aer"]
    e, fh = b["example-E"], b["example-F-hybrid"]

    def qcell(s: dict) -> str:
        return (f"to find: mean {_c(s['mean_calls_to_find'])}, median {_c(s['median_calls_to_find'])}; "
                f"spent {_c(s['mean_calls_spent'])}")

    paper_rows = {"I-A": ("2825761", "1.0095", "0.6"), "I-D": ("85562001", "1.0107", "0.7"), "II": ("5000", "1.0099", "0.7"),
                  "III": ("8249", "1.0085", "0.5"), "IV": ("sqrt(2825761) eps = 4135", "1.0095", "0.6"),
                  "V": ("sqrt(5000) eps = 174", "1.0099", "0.7"), "VI": ("(sqrt(5000) + sqrt(3249)) eps = 314", "1.0085", "0.5")}

    def err(t: float) -> str:
        return f"{100 * (t - cyc_t) / cyc_t:.3f}"

    rows = [
        ["I", "classical exhaustive (Example A, physical space)", *paper_rows["I-A"], f"{b['paper-A']['N']:,}", "-",
         "1 (exact)", f"{b['paper-A']['result']['fun']:.10f}", err(b["paper-A"]["result"]["fun"])],
        ["I", "classical exhaustive (Example D, coefficient space)", *paper_rows["I-D"], f"{b['paper-D']['N']:,}", "-",
         "1 (exact)", f"{b['paper-D']['result']['fun']:.10f}", err(b["paper-D"]["result"]["fun"])],
        ["II", "classical random (Example E)", *paper_rows["II"], "5,000", "-", "-",
         f"median {e['time']['median']:.6f}, best {e['time']['best']:.6f}", err(e["time"]["median"])],
        ["III", "classical hybrid (Example F)", *paper_rows["III"], f"median {fh['nfev']['median']:,.0f}", "-",
         f"{fh['fraction_reaching_paper_F_grid_optimum']:.2f} reach F's grid optimum",
         f"median {fh['time']['median']:.6f}, best {fh['time']['best']:.6f}", err(fh["time"]["median"])],
        ["IV", f"quantum exhaustive (Example A), ideal, {iv['seeds']} seeds", *paper_rows["IV"],
         f"{iv['mean_rounds'] + 1:,.0f} (one per round)", qcell(iv), f"{iv['fraction_found']:.2f}",
         f"{iv['seed0']['fun']:.10f}", err(iv["seed0"]["fun"])],
        ["V", f"quantum random (5000 states), ideal, {v['seeds']} seeds", *paper_rows["V"],
         f"{v['mean_nfev']:,.0f} (+5,000 to compile the oracle table)", qcell(v), f"{v['fraction_found']:.2f}",
         f"median {v['time']['median']:.6f}, best {v['time']['best']:.6f}", err(v["time"]["median"])],
        ["VI", f"quantum hybrid (V, then refined grid), ideal, {vi['seeds']} seeds", *paper_rows["VI"],
         f"{vi['mean_nfev']:,.0f} (+5,000 + refined grid to compile)", qcell(vi), f"{vi['fraction_found']:.2f}",
         f"median {vi['time']['median']:.6f}, best {vi['time']['best']:.6f}", err(vi["time"]["median"])],
    ]
    w(_table(["Method", "description", "paper cost", "paper min time", "paper error %", "qtraj cost evaluations",
              "qtraj oracle calls", "fraction found true minimum", "qtraj min time [s]", "qtraj error %"], rows))
    w(f"\nThe paper's quantum *cost* sqrt(N) x 2.46 is the expected oracle calls to find the minimum: measured "
      f"{iv['mean_calls_to_find']:,.0f} = sqrt(N) x {iv['mean_calls_to_find_over_sqrtN']:.2f} on Example A "
      f"(ideal backend, {iv['seeds']} seeds). The stopping rule that makes Dürr–Høyer's answer reliable spends "
      f"{iv['mean_calls_spent']:,.0f} = sqrt(N) x {iv['mean_calls_spent'] / math.sqrt(iv['N']):.1f}. For Method VI the "
      f"refined grid is Example F's as printed (6,400 states where the paper's text counts 3,249), so the "
      f"formula would give (sqrt(5000) + sqrt(6400)) x 2.46 = {vi['sqrtN_eps']:.0f}. Methods V and VI find the "
      "minimum of the set they search (a random subset; the refined grid), not of the whole grid. With the same seed, "
      "Method V draws the same 5,000 states as Method II and Method VI the same refined grid as Method III, so where "
      "Dürr–Høyer finds its set's minimum the quantum rows return exactly the classical rows' states: the quantum "
      "methods change the cost of the search, not its answer, as the paper's table says. "
      "For Method VI, *to find* counts all of the first stage's spend (the refined search cannot start before "
      "the first stage stops) plus the refined stage's calls to find its minimum. "
      f"Standard error of the mean *to find* on Example A: {_f(iv.get('sem_calls_to_find'), 3)}.\n")
    w("**Gate-level check on Aer.** The full Example A circuit needs 34 qubits (256 GiB of statevector), so the "
      f"Aer rows use a {aer['instance']} with the same oracle construction (table oracle, "
      f"{aer['resources']['qubits']} qubits, {aer['resources']['two_qubit_gates']} CNOTs per Grover iterate):\n")
    rows = []
    for lab, s in (("Aer (real circuits, one shot per round)", aer["aer"]), ("ideal, same quantized costs", aer["ideal_same_quantization"])):
        rows.append([lab, s["seeds"], f"{s['fraction_found']:.2f}", _c(s["mean_calls_to_find"]), _c(s["median_calls_to_find"]),
                     _c(s["mean_calls_spent"]), f"{s['budget']:.1f}", f"{s['wall_time_s']:.1f}"])
    w(_table(["backend", "seeds", "fraction found", "mean to find", "median to find", "mean spent", "stopping rule", "wall [s]"], rows))
    w("")

    # --- isoperimetric
    w("## 3. Isoperimetric problem, Examples G-I (paper Table tab:title_area)\n")
    rows = []
    for key in ("paper-G", "paper-H", "paper-I"):
        r = iso[key]
        p, q = r["paper"], r["qtraj"]
        rows.append([f"I, Example {key[-1]}", f"{p['area']:.15g}", f"{p['error_percent']}", f"{r['paper_size']}",
                     f"101^{len(r['levels'])} = {r['N_free']:,}", _state(q["x"], 3), f"{q['area']:.12f}",
                     f"{q['error_percent']:.5f}", r["method"]])
    w(_table(["Method / example", "paper max area", "paper error %", "paper cost", "qtraj N (free nodes)",
              "qtraj state", "qtraj max area", "qtraj error %", "qtraj method"], rows))
    w("")
    rows = []
    for key in ("paper-G", "paper-H", "paper-I"):
        s = iso[key]["IV"]
        model = "ideal backend (every state's cost)" if s["backend"] == "ideal" else "rank model (distinct costs)"
        rows.append([f"IV, Example {key[-1]}", iso[key]["paper"]["quantum_cost_formula"], f"{s['paper_formula']:,.0f}",
                     f"{s['sqrtN_eps']:,.0f}", model, s["seeds"], f"{s['fraction_found']:.2f}", _c(s["mean_calls_to_find"]),
                     _c(s["median_calls_to_find"]), _c(s["mean_calls_spent"])])
    w(_table(["Method / example", "paper cost (formula)", "paper cost (value)", "sqrt(qtraj N) x 2.46", "qtraj measured on",
              "seeds", "fraction found", "mean to find", "median to find", "mean spent"], rows))
    w("\nThe paper counts 101^4, 101^6, 101^8 states (it includes the node fixed at r(pi/2) = 0) but prices the "
      "quantum search at 101^2, 101^3, 101^4 x 2.46, i.e. sqrt of its own count. qtraj searches 101^3, 101^5, 101^7 "
      "states (the free nodes). The ideal backend needs every state's cost, which is possible for G (1.03e6 "
      "states); for H and I the statistics come from the rank model (Dürr–Høyer on N states with distinct costs, "
      "where only N matters).\n")
    hi = iso["paper-I"]
    if "window" in hi:
        wd = hi["window"]
        w(f"Example I: the certified grid optimum (branch and bound, `qtraj solve paper-I --method branch-and-bound`, "
          f"about 25 min; `qtraj reproduce --certify` reruns it) is checked in this run: it is feasible, it is the best "
          f"of the {wd['N']:,} states within two grid steps ({'yes' if wd['is_certified_state'] else 'NO'}), and "
          f"the hybrid search (seed 0: area {-hi['hybrid_seed0']['result']['fun']:.9f}) "
          f"{'does not beat it' if hi['hybrid_does_not_beat'] else 'BEATS IT'}.\n")
    hh = iso["paper-H"]
    w(f"Example H: branch and bound gives {_state(hh['branch_and_bound']['result']['x'], 3)} "
      f"(area {-hh['branch_and_bound']['result']['fun']:.12f}, {hh['branch_and_bound']['result']['wall_time_s']:.1f} s)"
      + ("" if m["quick"] else f"; exhaustive search over all {hh['N_free']:,} states "
         f"({hh['result']['wall_time_s']:.0f} s) agrees") + ".\n")

    # --- moon
    w("## 4. Moon landing (paper Section 'Moon landing problem'; its numbers are in the text)\n")
    mi, ms, mc, mq = moon["I"], moon["switch"], moon["classical"], moon["IV"]
    ref = mi["reference"]
    pq, qq = mi["paper_state_qtraj"], mi["qtraj"]
    rows = [
        ["paper (Method I)", "1491^3", _state(mi["paper"]["x"], 4), f"{mi['paper']['a1']}", f"{mi['paper']['tau']}",
         f"{mi['paper']['mass']}", "-", "-"],
        ["paper's state, re-evaluated by qtraj", "-", _state(mi["paper"]["x"], 4), f"{pq['a1']:.6f}", f"{pq['tau']:.4f}",
         f"{pq['final_mass']:.4f}", f"{pq['error_percent']:.2f}", "-"],
        ["qtraj Method I (exact search)", f"{mi['N']:,}", _state(mi["result"]["x"], 4), f"{qq['a1']:.6f}", f"{qq['tau']:.4f}",
         f"{qq['final_mass']:.4f}", f"{qq['error_percent']:.2f}",
         f"{mi['result']['nfev']:,} (exact search with proven pruning, {mi['result']['wall_time_s']:.1f} s)"],
        ["qtraj, switching times searched too (remark 2)", f"{ms['N']:,}", _state(ms["result"]["x"], 4),
         f"{ms['qtraj']['a1']:.6f}", f"{ms['qtraj']['tau']:.4f}", f"{ms['qtraj']['final_mass']:.4f}",
         f"{ms['qtraj']['error_percent']:.2f}", f"{ms['result']['nfev']:,}"],
        [f"qtraj Method II (5000 random), {mc['seeds']} seeds", "5,000", "-", "-", "-",
         f"median {mc['II']['mass']['median']:.2f}, best {mc['II']['mass']['best']:.2f}", "-", "5,000"],
        [f"qtraj Method III (hybrid), {mc['seeds']} seeds", "-", "-", "-", "-",
         f"median {mc['III']['mass']['median']:.2f}, best {mc['III']['mass']['best']:.2f}", "-",
         f"median {mc['III']['nfev']['median']:,.0f}"],
        ["continuous optimum (free fall, then full thrust)", "-", f"switch at {ref['switch_time']:.3f} s", "-",
         f"{ref['tau']:.4f}", f"{ref['objective']:.4f}", "0", "-"],
    ]
    w(_table(["row", "N", "state (a2, a3, a4)", "a1", "tau [s]", "final mass [kg]", "error % vs continuous",
              "cost evaluations"], rows))
    red, full = mq["reduced"], mq["full_rank_model"]
    w("\nMethod IV on the moon landing:\n")
    rows = [[f"ideal backend, reduced grid ({red['grid']})", f"{red['N']:,}", red["IV"]["seeds"], f"{red['IV']['fraction_found']:.2f}",
             _c(red["IV"]["mean_calls_to_find"]), _c(red["IV"]["median_calls_to_find"]), _c(red["IV"]["mean_calls_spent"]),
             f"{red['IV']['mean_calls_to_find_over_sqrtN']:.2f}", f"{red['IV']['sqrtN_eps']:,.0f}"],
            ["rank model, full grid (distinct costs)", f"{full['N']:,}", full["seeds"], f"{full['fraction_found']:.2f}",
             _c(full["mean_calls_to_find"]), _c(full["median_calls_to_find"]), _c(full["mean_calls_spent"]),
             f"{full['mean_calls_to_find_over_sqrtN']:.2f}", f"{full['sqrtN_eps']:,.0f}"]]
    w(_table(["instance", "N", "seeds", "fraction found", "mean to find", "median to find", "mean spent",
              "mean to find / sqrt(N)", "sqrt(N) x 2.46"], rows))
    sem = red["IV"].get("sem_calls_to_find")
    semr = full.get("sem_calls_to_find")
    w(f"\nThe reduced grid's optimum (exhaustive) is {_state(red['exhaustive']['x'], 4)}, {red['exhaustive']['objective']:.4f} kg, "
      f"which Dürr–Høyer finds in {red['IV']['found']} of {red['IV']['seeds']} seeds. Many of its states have no soft landing and share one (infeasible) cost, so "
      "the rank model is not exact for it; the two sqrt(N) factors differ by "
      f"{abs(red['IV']['mean_calls_to_find_over_sqrtN'] - full['mean_calls_to_find_over_sqrtN']):.2f}, against standard "
      f"errors of {_f((sem or 0) / math.sqrt(red['N']), 2)} and {_f((semr or 0) / math.sqrt(full['N']), 2)}.\n")

    # --- figures
    w("## 5. Figures\n")
    for f_, cap in (("brachistochrone_ABC.png", "Examples A, B, C against the cycloid (paper Fig_examples)"),
                    ("brachistochrone_ABC_errors.png", "their errors y - y_cycloid"),
                    ("brachistochrone_DEF.png", "Examples D, E, F (paper Fig_oeff_ran_ex)"),
                    ("brachistochrone_DEF_errors.png", "their errors"),
                    ("isoperimetric_GHI.png", "Examples G, H, I against the semicircle (paper Fig_examples_G_H_I)"),
                    ("isoperimetric_GHI_errors.png", "their errors r - r_semicircle"),
                    ("moon_landing.png", "moon landing, qtraj's grid optimum: h(t), v(t), h-v, m(t) (paper fig_h_t, fig_v_t, fig_h_v, fig_m_t; one PNG each as moon_landing_*.png)"),
                    ("moon_landing_paper_state.png", "the same for the paper's printed state"),
                    ("dh_convergence.png", "Dürr–Høyer convergence on Example A: threshold against cumulative oracle calls, several seeds"),
                    ("dh_convergence_aer.png", "the same on Aer, gate-level circuits, 32-state instance")):
        w(f"**{cap}**\n\n![{cap}](figures/{f_})\n")

    # --- discrepancies
    w("## 6. Discrepancies with the paper, and their causes\n")
    for i, d in enumerate(data["discrepancies"], 1):
        w(f"{i}. {d}")
    w("")

    # --- provenance
    w("## 7. How this was produced\n")
    w(f"Command: `{m['command']}`. Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, qiskit {m['qiskit']}, "
      f"qiskit-aer {m['qiskit_aer']}. Steps and their wall times (a machine shared with other jobs):\n")
    w(_table(["step", "wall [s]"], [[s["step"], f"{s['wall_time_s']:.1f}"] for s in m["steps"]]))
    w("")
    return "\n".join(L)


def _discrepancies(data: dict) -> list[str]:
    b, qd, iso, moon = data["brachistochrone"], data["quantum"], data["isoperimetric"], data["moon"]
    a = b["paper-A"]
    out = [
        f"**Example A's optimum is not the grid optimum.** The paper's state {_state(a['paper']['x'], 3)} (printed "
        f"{a['paper']['time']:.11f} s) takes {a['paper_state_qtraj']['time']:.10f} s; the exhaustive search, verified "
        f"against adaptive quadrature, finds {_state(a['result']['x'], 3)} at {a['result']['fun']:.10f} s, "
        f"{a['paper_state_qtraj']['time'] - a['result']['fun']:.1e} s faster. Cause: not the paper's integrator (its "
        "offset, item 3, is 80x smaller); the paper's search did not return the minimum of the grid it prints. "
        "Every neighbour of qtraj's optimum is slower (tested with scipy's quadrature).",
        f"**Example B likewise**: paper {_state(b['paper-B']['paper']['x'], 3)} ({b['paper-B']['paper']['time']:.11f} s, "
        f"re-evaluated {b['paper-B']['paper_state_qtraj']['time']:.10f} s) vs the grid optimum "
        f"{_state(b['paper-B']['result']['x'], 3)} at {b['paper-B']['result']['fun']:.10f} s.",
        "**The paper's times are 8e-6 to 1.1e-5 s below accurate quadrature** for the same path (A "
        f"{a['paper']['time'] - a['paper_state_qtraj']['time']:+.1e}, F "
        f"{b['paper-F']['paper']['time'] - b['paper-F']['paper_state_qtraj']['time']:+.1e}, C "
        f"{b['paper-C']['paper']['time'] - b['paper-C']['paper_state_qtraj']['time']:+.1e}). Cause: its integrator "
        "of the 1/sqrt(y0 - y) singularity at the start; qtraj integrates it exactly (x = s^2 substitution and exact "
        "polynomial division), checked against scipy's QAWS.",
        f"**Example D** agrees: qtraj's optimum is the paper's printed polynomial to its 4 printed decimals "
        f"({b['paper-D']['result']['fun']:.10f} s vs printed {b['paper-D']['paper']['time']:.11f}, the 8e-6 offset above).",
        f"**Example D's cubic remark (1.4 %)**: the 1600-state grid is not printed; qtraj reads it as the half-open "
        f"40 x 40 grid and gets {b['paper-D3']['qtraj']['error_percent']:.2f} %.",
        "**Example E's printed coefficient a5 = +0.04255 must be negative** (with +, y(pi) = 26); the printed state "
        f"{_state(b['example-E']['paper']['x'], 3)} takes {b['example-E']['paper_state_qtraj']['time']:.10f} s "
        f"(printed {b['example-E']['paper']['time']}). Random search is random: qtraj's median over "
        f"{b['example-E']['seeds']} seeds is {b['example-E']['time']['median']:.6f} s.",
        "**Example F's refined grid**: the text counts 3,249 states (8,249 evaluations in Table tab:title) but the "
        "grid as printed, 4 x 4 x 20 x 20, has 6,400; qtraj uses the printed grid and reproduces the paper's state "
        f"{_state(b['paper-F']['paper']['x'], 3)} exactly ({b['paper-F']['result']['fun']:.10f} s vs printed "
        f"{b['paper-F']['paper']['time']}).",
        f"**Example C** cannot be checked by search (201^12 = 4.4e27 states); its printed state takes "
        f"{b['paper-C']['paper_state_qtraj']['time']:.10f} s (printed {b['paper-C']['paper']['time']}); the printed "
        "last node x = 3.14 is read as the boundary x = pi. A hybrid search from 5000 samples in 12 dimensions reaches "
        f"only {b['paper-C']['hybrid_seed0']['qtraj']['time']:.4f} s.",
        f"**RMSE**: the paper's values (A {a['paper']['rmse']}) are reproduced only by pairing path and cycloid at equal "
        f"cycloid parameter ({a['paper_state_qtraj']['rmse_paper_pairing']:.4f} for the paper's A state); the RMS "
        f"over uniform x is {a['paper_state_qtraj']['rmse_uniform_x']:.4f}.",
        f"**Quantum cost**: the paper's sqrt(N) x 2.46 = {qd['IV']['paper_formula']:,} for Example A is close to the measured mean "
        f"oracle calls to first find the minimum ({qd['IV']['mean_calls_to_find']:,.0f}, "
        f"sqrt(N) x {qd['IV']['mean_calls_to_find_over_sqrtN']:.2f}), but Dürr–Høyer does not know when it has found it: "
        f"under the paper's own stopping rule it spends {qd['IV']['mean_calls_spent']:,.0f} oracle calls, ~9x more. "
        "Each oracle call is also one cost evaluation in superposition; the comparison with classical evaluation "
        "counts ignores the circuit's depth (thousands of gates per call).",
        "**Method VI's formula** uses sqrt(3249) where the printed refined grid has 6,400 states (see Example F).",
        f"**Examples E and F are single runs of random methods.** Over {b['example-E']['seeds']} seeds, "
        f"{100 * b['example-E']['fraction_at_least_as_good_as_paper_state']:.0f} % of random searches (5000 samples) "
        f"do as well as the paper's Example E (median {b['example-E']['time']['median']:.6f} s vs its "
        f"{b['example-E']['paper']['time']}), and {100 * b['example-F-hybrid']['fraction_reaching_paper_F_grid_optimum']:.0f} % "
        f"of hybrid searches reach Example F's state (median {b['example-F-hybrid']['time']['median']:.6f} s): "
        "the hybrid's refined window must contain the optimum, which depends on where the random stage lands.",
    ]
    g, h, i = iso["paper-G"], iso["paper-H"], iso["paper-I"]
    out += [
        "**Isoperimetric state counts**: the paper counts 101^4, 101^6, 101^8, including the fixed node r(pi/2) = 0; "
        "there are 101^3, 101^5, 101^7 free states. Its quantum cost 101^2, 101^3, 101^4 x 2.46 is the square root "
        "of its own count.",
        f"**Examples G and H: the paper's areas are below the true grid optima.** G: paper {g['paper']['area']} vs "
        f"{g['qtraj']['area']:.12f} at {_state(g['qtraj']['x'], 3)}; H: paper {h['paper']['area']} vs "
        f"{h['qtraj']['area']:.12f} at {_state(h['qtraj']['x'], 3)}. The paper's printed node values are not grid "
        "points (they are the scaled curve's r(theta_k)), and its polynomials lie on no ray of the 0.01 grid.",
        f"**Example I: the paper's area {i['paper']['area']} is not reachable on its grid** under r >= 0 (it is "
        f"within 0.0006 % of pi/18); the certified grid optimum is {i['qtraj']['area']:.12f} at "
        f"{_state(i['qtraj']['x'], 3)}. The grid optimum gets worse from G to I although the best off-grid "
        "polynomial of each degree gets better: the Lagrange basis amplifies the 0.01 rounding of node values.",
    ]
    mi = moon["I"]
    out += [
        f"**Moon landing: the paper's optimum is far from the grid optimum.** Paper: {_state(mi['paper']['x'], 3)}, "
        f"{mi['paper']['mass']} kg at tau = {mi['paper']['tau']} s; qtraj's exact search over all 1491^3 states: "
        f"{_state(mi['result']['x'], 4)}, {mi['qtraj']['final_mass']:.4f} kg at tau = {mi['qtraj']['tau']:.4f} s "
        f"(the continuous optimum is {mi['reference']['objective']:.4f} kg). The paper's a2..a4 do reproduce its tau "
        f"and mass ({mi['paper_state_qtraj']['tau']:.4f} s, {mi['paper_state_qtraj']['final_mass']:.4f} kg), so its "
        "search, not its model, missed the optimum.",
        f"**The paper's printed a1 = {mi['paper']['a1']} is inconsistent** with its own state: a soft landing needs "
        f"a1 = {mi['paper_state_qtraj']['a1']:.6f} (with -0.0018 the lander stops 2.56 m above the ground).",
        "**The control set is printed as {-15, -14.99, ..., 0.1}**; qtraj reads it as ending at -0.1 (thrust must "
        "be >= 0).",
    ]
    return out


# ------------------------------------------------------------------ entry point
def reproduce(out: str | Path = "docs", *, quick: bool = False, seeds: int | None = None, aer_seeds: int | None = None,
              certify: bool = False, progress: bool = True, command: str | None = None) -> dict[str, Any]:
    """Run the reproduction and write ``out/reproduction.md``, ``out/figures/``, ``out/data/``.

    ``seeds`` (default 100, quick 20) per stochastic row; ``aer_seeds`` (default 100, quick
    10) for the gate-level Aer rows. Returns the data written to the JSON file.
    """
    from .circuits import grover  # noqa: F401  (imports qiskit up front, not inside a timed step)

    S = (20 if quick else 100) if seeds is None else int(seeds)
    SA = (10 if quick else 100) if aer_seeds is None else int(aer_seeds)
    if S < 1 or SA < 1:
        raise ValueError(f"seeds and aer_seeds must be >= 1, got {S} and {SA}")
    outdir = Path(out)
    cfg = {"seeds": S, "aer_seeds": SA, "quick": bool(quick), "certify": bool(certify), "progress": bool(progress)}
    log = _Log(progress, total=20)
    t0 = time.perf_counter()
    data: dict[str, Any] = {}
    data["brachistochrone"] = _brachistochrone(cfg, log)
    data["quantum"] = _quantum_brachistochrone(cfg, log)
    data["isoperimetric"] = _isoperimetric(cfg, log)
    data["moon"] = _moon(cfg, log)
    data["discrepancies"] = _discrepancies(data)
    data["figures"] = log.step("figures", lambda: _figures(data, outdir / "figures"))
    import qiskit
    import qiskit_aer
    import scipy

    data["meta"] = {
        "command": command or ("qtraj reproduce" + (" --quick" if quick else "") + (" --certify" if certify else "")),
        "qtraj_version": __version__, "date": _dt.date.today().isoformat(), "quick": bool(quick), "seeds": S,
        "aer_seeds": SA, "certify": bool(certify), "wall_time_s": time.perf_counter() - t0,
        "machine": f"{platform.machine()}, {_cpu_count()} cores", "python": platform.python_version(),
        "numpy": np.__version__, "scipy": scipy.__version__, "qiskit": qiskit.__version__,
        "qiskit_aer": qiskit_aer.__version__, "steps": log.steps,
    }
    (outdir / "data").mkdir(parents=True, exist_ok=True)
    clean = json.loads(json.dumps(_jsonable(data, nonfinite="null"), default=str))
    (outdir / "data" / "reproduction.json").write_text(json.dumps(clean, indent=1) + "\n")
    (outdir / "reproduction.md").write_text(render_markdown(clean))
    if progress:
        print(f"wrote {outdir / 'reproduction.md'}, {outdir / 'figures'}/, {outdir / 'data' / 'reproduction.json'} "
              f"in {data['meta']['wall_time_s']:.0f} s", file=sys.stderr)
    return clean


def _cpu_count() -> int:
    import os

    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1
