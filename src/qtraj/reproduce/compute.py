"""The reproduction's computation: run every search of the paper and fill the records.

Each step builds one record of :mod:`.records` from the problems (the presets and their
:class:`~qtraj.problems.PaperRecord`), the searches and the oracle-call statistics;
:func:`reproduce` runs the steps, writes the figures (:mod:`.figures`), the JSON and the
markdown (:mod:`.render`). Nothing here formats prose except the step labels.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import platform
import re
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from .._io import check_output_dir, publish, staging_dir, write_file
from ..classical import exhaustive, hybrid, random_search
from ..methods import solve
from ..problems import get_problem
from ..problems.base import Problem
from ..quantum import (
    DHStatistics,
    calls_summary,
    dh_budget,
    dh_statistics,
    quantum_hybrid,
    quantum_random,
    rank_model_statistics,
)
from ..result import SearchResult, to_jsonable
from ..space import SearchSpace
from ._format import grid_power, sci
from .discrepancies import discrepancies
from .records import (
    AerCheck,
    BrachistochroneSection,
    BranchAndBoundRun,
    CostScan,
    Crossover,
    CycloidReference,
    DHSummary,
    ExactExample,
    ExampleC,
    ExhaustiveMinimum,
    HistoryPoint,
    HybridExample,
    HybridRun,
    IsoExample,
    IsoHybrid,
    IsoPaper,
    IsoperimetricSection,
    IsoState,
    MassAndEvaluations,
    MethodIV,
    MoonClassical,
    MoonExact,
    MoonPaper,
    MoonQuantum,
    MoonReduced,
    MoonReference,
    MoonSection,
    MoonState,
    MoonSwitch,
    OracleCost,
    PaperExample,
    PaperExampleC,
    PaperHybridExample,
    PaperRandomExample,
    PathState,
    Provenance,
    Quantization,
    QuantumSection,
    RandomExample,
    Record,
    Reproduction,
    ResourceRow,
    Resources,
    ResourcesSection,
    SearchRun,
    Sections,
    Spread,
    StageStatistics,
    Step,
    WindowCheck,
)

__all__ = ["reproduce", "compute_sections", "Config", "CERTIFIED_I", "paper_epsilon", "RESOURCE_PRESETS"]

#: Example I's grid optimum, certified by the isoperimetric branch and bound (25 minutes
#: here; ``reproduce(certify=True)`` reruns it). Without ``certify`` the run checks this
#: state (feasible; area by adaptive quadrature; best in its +-2-step window; not beaten by
#: the hybrid search).
CERTIFIED_I = (0.16, 0.34, 0.49, 0.62, 0.73, 0.81, 0.86)

#: how many Dürr–Høyer histories the records keep (the convergence figures' seeds)
KEEP_HISTORIES = 8

RecordT = TypeVar("RecordT", bound=Record)


@dataclass(frozen=True)
class Config:
    """One run's settings: seeds per stochastic row, seeds of the Aer rows, and the switches."""

    seeds: int
    aer_seeds: int
    quick: bool
    certify: bool
    progress: bool


# ------------------------------------------------------------------ progress log
class _Log:
    def __init__(self, enabled: bool, total: int):
        self.enabled = enabled
        self.total = total
        self.i = 0
        self.t0 = time.perf_counter()
        self.steps: list[Step] = []

    def step(self, name: str, func: Callable[[], RecordT]) -> RecordT:
        self.i += 1
        if self.enabled:
            print(f"[{self.i}/{self.total}] {name} ...", file=sys.stderr, flush=True)
        t = time.perf_counter()
        out = func()
        dt = time.perf_counter() - t
        self.steps.append(Step(step=name, wall_time_s=dt))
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


# ------------------------------------------------------------------ paper values
def paper_epsilon() -> float:
    """The paper's constant in its quantum cost ``sqrt(N) x epsilon`` (Example A's record)."""
    return float(_paper(get_problem("paper-A")).extra["quantum_cost_formula"]["epsilon"])


def _paper(p: Problem) -> Any:
    if p.paper is None:
        raise ValueError(f"{p.name}: the preset has no paper record")
    return p.paper


def _printed(text: str, pattern: str, what: str) -> str:
    """A value the paper record states in words (``notes``, ``size``): the first group of
    ``pattern``; a changed record fails here rather than in the prose."""
    m = re.search(pattern, text)
    if m is None:
        raise ValueError(f"paper record: {what} not found in {text!r}")
    return m.group(1)


def _formula_value(formula: str) -> float:
    """The paper's printed quantum cost ``B^k * eps`` as a number (``101^2 * 2.46``)."""
    m = re.fullmatch(r"\s*(\d+)\^(\d+)\s*\*\s*([\d.]+)\s*", formula)
    if m is None:
        raise ValueError(f"quantum cost formula {formula!r}: expected 'B^k * eps'")
    return float(int(m.group(1)) ** int(m.group(2))) * float(m.group(3))


def _grid_step(p: Problem) -> float:
    steps = {round(float(v[1] - v[0]), 12) for v in p.space.values}
    if len(steps) != 1:
        raise ValueError(f"{p.name}: the variables' grids have different steps {sorted(steps)}")
    return steps.pop()


# ------------------------------------------------------------------ record builders
def _pick(cls: type[RecordT], data: Mapping[str, Any]) -> RecordT:
    """``cls`` from the entries of ``data`` it declares (a problem's or a backend's dict)."""
    names = {f.name for f in fields(cls)}
    return cls.from_dict({k: v for k, v in to_jsonable(dict(data), nonfinite="null").items() if k in names})


def _run(res: SearchResult) -> SearchRun:
    return SearchRun(method=res.method, x=tuple(res.x), fun=res.fun, objective=res.objective, nfev=res.nfev,
                     oracle_calls=res.oracle_calls, wall_time_s=res.wall_time_s, seed=res.seed)


def _rmse_paper(problem: Any, x: Any, n: int = 1001) -> float:
    """RMSE the way the paper pairs points: path and cycloid at equal cycloid parameter."""
    c = problem.physics.cycloid()
    th = np.linspace(0.0, c.theta_end, n)
    xc = problem.physics.start[0] + c.radius * (th - np.sin(th))
    yc = c.y0 - c.radius * (1 - np.cos(th))
    path = problem.path(np.asarray(x, dtype=float))
    return float(np.sqrt(np.mean((path(xc) - yc) ** 2)))


def _path_state(problem: Any, x: Any) -> PathState:
    d = problem.describe(np.asarray(x, dtype=float))
    return PathState(x=tuple(float(v) for v in x), time=d["time"], error_percent=d["error_percent"],
                     rmse_uniform_x=d["rmse_vs_cycloid"], rmse_paper_pairing=_rmse_paper(problem, x),
                     coefficients=tuple(d["coefficients"]))


def _spread(values: Sequence[float]) -> Spread:
    a = np.asarray(values, dtype=float)
    return Spread(median=float(np.median(a)), best=float(np.min(a)), worst=float(np.max(a)), mean=float(np.mean(a)))


def _seed_runs(func: Callable[[int], SearchResult], seeds: int, bar: Callable[[int, int], None] | None) -> list[SearchResult]:
    out = []
    for s in range(seeds):
        out.append(func(s))
        if bar is not None:
            bar(s + 1, seeds)
    return out


def _median_run(runs: list[SearchResult]) -> SearchResult:
    """The run whose result is the median (the upper one for an even count)."""
    order = sorted(range(len(runs)), key=lambda i: (runs[i].fun, i))
    return runs[order[len(runs) // 2]]


def _dh_summary(st: DHStatistics, eps: float, paper_formula: float | None = None) -> DHSummary:
    return DHSummary(**_dh_fields(st, eps, paper_formula))


def _dh_fields(st: DHStatistics, eps: float, paper_formula: float | None) -> dict[str, Any]:
    return {**st.summary(), "paper_formula": paper_formula, "sqrtN_eps": math.sqrt(st.N) * eps}


def _histories(st: DHStatistics) -> tuple[tuple[HistoryPoint, ...], ...]:
    return tuple(tuple(_pick(HistoryPoint, h) for h in run) for run in st.histories)


def _stage_fields(results: list[SearchResult], N: int, found: Callable[[SearchResult], bool],
                  to_find: Callable[[SearchResult], float], paper_formula: float | None) -> dict[str, Any]:
    return {
        "N": N, "backend": "ideal", "seeds": len(results),
        **calls_summary([found(r) for r in results], [to_find(r) for r in results],
                        [r.oracle_calls for r in results]),
        # the rounds' look-ups: the tabulated costs (the subset, the refined grid) are added by the table
        "mean_nfev": float(np.mean([r.nfev - r.info.get("cost_evals", {}).get("tabulation", 0) for r in results])),
        "paper_formula": paper_formula,
        "time": _spread([r.fun for r in results]),
    }


# ------------------------------------------------------------------ section 1: Examples A-F
def _exact_example(name: str) -> ExactExample:
    p = get_problem(name)
    r = exhaustive(p, progress=False)
    rec = p.paper
    paper = None if rec is None else PaperExample(
        x=rec.x, time=rec.objective, error_percent=rec.error_percent, rmse=rec.rmse,
        coefficients=None if rec.extra.get("coefficients") is None else tuple(rec.extra["coefficients"]))
    pst = None if rec is None or rec.x is None else _path_state(p, rec.x)
    return ExactExample(N=p.space.size, paper_size=None if rec is None else rec.size, result=_run(r),
                        qtraj=_path_state(p, r.x), levels=tuple(p.space.levels), paper=paper, paper_state_qtraj=pst)


def _example_c() -> ExampleC:
    p = get_problem("paper-C")
    rec = _paper(p)
    n = p.search_defaults.n_samples(None, p.space.size)
    r = hybrid(p, n, rng=0)
    last = float(_printed(rec.notes, r"last node printed as x = ([-+\d.]+)", "Example C's printed last node"))
    return ExampleC(
        N=str(p.space.size), paper_size=str(rec.size), levels=tuple(p.space.levels),
        paper=PaperExampleC(x=rec.x, time=rec.objective, error_percent=rec.error_percent, rmse=rec.rmse,
                            last_node_printed=last),
        paper_state_qtraj=_path_state(p, rec.x),
        hybrid_seed0=HybridRun(result=_run(r), qtraj=_path_state(p, r.x), samples=n))


def _example_e(cfg: Config, log: _Log) -> RandomExample:
    A = get_problem("paper-A")
    ex = _paper(A).extra["example_E_random"]
    S, n = cfg.seeds, int(ex["samples"])
    runs = _seed_runs(lambda s: random_search(A, n, rng=s), S, log.bar("random search, Example E", S))
    med = _median_run(runs)
    paper_t = A.accurate_cost(np.asarray(ex["x"], dtype=float))
    return RandomExample(
        seeds=S, samples=n, time=_spread([r.fun for r in runs]),
        fraction_at_least_as_good_as_paper_state=float(np.mean([r.fun <= paper_t for r in runs])),
        runs=tuple(_run(r) for r in runs[:3]), median_run=_path_state(A, med.x), median_seed=med.seed,
        paper=PaperRandomExample(x=tuple(ex["x"]), time=ex["objective"], error_percent=ex["error_percent"],
                                 coefficients=tuple(ex["coefficients"])),
        paper_state_qtraj=_path_state(A, ex["x"]), nfev=_spread([r.nfev for r in runs]))


def _example_f_hybrid(cfg: Config, log: _Log, grid_f: ExactExample) -> HybridExample:
    A = get_problem("paper-A")
    ex = _paper(A).extra["example_F_hybrid"]
    refined = int(_printed(str(_paper(get_problem("paper-F")).size), r"(\d+) \(text\)", "Example F's refined-state count"))
    S, n = cfg.seeds, A.search_defaults.n_samples(None, A.space.size)
    runs = _seed_runs(lambda s: hybrid(A, n, rng=s), S, log.bar("hybrid search, Example F", S))
    opt_f = grid_f.result.fun
    med = _median_run(runs)
    return HybridExample(
        seeds=S, samples=n, time=_spread([r.fun for r in runs]), nfev=_spread([r.nfev for r in runs]),
        median_run=_path_state(A, med.x), median_seed=med.seed,
        fraction_reaching_paper_F_grid_optimum=float(np.mean([r.fun <= opt_f * (1 + 1e-12) for r in runs])),
        same_state_as_paper_F=float(np.mean([np.allclose(r.x, ex["x"], atol=1e-9) for r in runs])),
        runs=tuple(_run(r) for r in runs[:3]),
        paper=PaperHybridExample(x=tuple(ex["x"]), time=ex["objective"], error_percent=ex["error_percent"],
                                 nfev=ex["nfev"], refined_states=refined),
        paper_state_qtraj=_path_state(A, ex["x"]))


def _later(func: Callable[[str], RecordT], name: str) -> Callable[[], RecordT]:
    return lambda: func(name)


def _brachistochrone(cfg: Config, log: _Log) -> BrachistochroneSection:
    A = get_problem("paper-A")
    exact = {name: log.step(f"{name}: exhaustive search (Method I)", _later(_exact_example, name))
             for name in ("paper-A", "paper-B", "paper-D", "paper-D3", "paper-F")}
    C = get_problem("paper-C")
    c = log.step(f"paper-C: the printed state, and hybrid search ({grid_power(C.space.levels)} states cannot be enumerated)",
                 _example_c)
    e = log.step(f"Example E: random search (Method II), {cfg.seeds} seeds", lambda: _example_e(cfg, log))
    f = log.step(f"Example F: hybrid search (Method III), {cfg.seeds} seeds",
                 lambda: _example_f_hybrid(cfg, log, exact["paper-F"]))
    return BrachistochroneSection(
        cycloid=_pick(CycloidReference, A.reference()), paper_a=exact["paper-A"], paper_b=exact["paper-B"],
        paper_d=exact["paper-D"], paper_d3=exact["paper-D3"], paper_f=exact["paper-F"], paper_c=c,
        example_e=e, example_f_hybrid=f)


# ------------------------------------------------------------------ section 2: Methods IV-VI, Aer
def _method_iv(cfg: Config, log: _Log, eps: float) -> MethodIV:
    A = get_problem("paper-A")
    q = _paper(A).extra["quantum_cost_formula"]
    S, keep = cfg.seeds, KEEP_HISTORIES
    st = dh_statistics(A, S, backend="ideal", keep_histories=keep, progress=log.bar("Dürr–Høyer on paper-A", S))
    res = solve(A, "durr-hoyer", backend="ideal", rng=0)
    return MethodIV(**_dh_fields(st, eps, q["IV"]), seed0=_run(res), histories=_histories(st),
                    spent_per_seed=tuple(st.spent[:keep].tolist()),
                    first_found_per_seed=tuple(st.first_found.tolist()), minimum=st.minimum)


def _aer_instance() -> Problem:
    return get_problem("paper-A", levels=(4, 2, 2, 2))


def _method_iv_aer(cfg: Config, log: _Log, eps: float) -> AerCheck:
    small = _aer_instance()
    S, SA, keep = cfg.seeds, cfg.aer_seeds, KEEP_HISTORIES
    aer = dh_statistics(small, SA, backend="aer", keep_histories=keep, progress=log.bar("Dürr–Høyer on Aer", SA))
    ideal = dh_statistics(small, S, backend="ideal", strategy="table")
    ex = exhaustive(small, progress=False)
    levels = tuple(small.space.levels)
    res, quant = aer.info.get("resources"), aer.info.get("quantization")
    return AerCheck(
        instance=f"paper-A instance with levels ({', '.join(map(str, levels))}) ({small.space.size} states)",
        levels=levels, aer=_dh_summary(aer, eps), ideal_same_quantization=_dh_summary(ideal, eps),
        resources=None if res is None else _pick(Resources, res),
        quantization=None if quant is None else _pick(Quantization, quant),
        exhaustive_minimum=ExhaustiveMinimum(index=int(ex.index), x=tuple(ex.x), time=ex.fun),
        histories=_histories(aer), spent_per_seed=tuple(aer.spent[:keep].tolist()))


def _method_v(cfg: Config, log: _Log, eps: float, n: int) -> StageStatistics:
    A = get_problem("paper-A")
    q = _paper(A).extra["quantum_cost_formula"]
    S = cfg.seeds
    runs = _seed_runs(lambda s: quantum_random(A, n, backend="ideal", rng=s), S, log.bar("Method V", S))
    d = _stage_fields(runs, n, lambda r: bool(r.info["found_true_minimum"]),
                      lambda r: float(r.info["oracle_calls_to_final_minimum"]), q["V"])
    return StageStatistics(**d, sqrtN_eps=math.sqrt(n) * eps, budget=dh_budget(n), seed0=_run(runs[0]))


def _method_vi(cfg: Config, log: _Log, eps: float, n: int) -> StageStatistics:
    A = get_problem("paper-A")
    q = _paper(A).extra["quantum_cost_formula"]
    refined = get_problem("paper-F").space.size  # the refined grid is Example F's as printed
    S = cfg.seeds
    runs = _seed_runs(lambda s: quantum_hybrid(A, backend="ideal", rng=s), S, log.bar("Method VI", S))

    def to_find(r: SearchResult) -> float:
        return float(r.history[0]["oracle_calls"] + r.info["stage_info"][1]["oracle_calls_to_final_minimum"])

    d = _stage_fields(runs, n + refined, lambda r: bool(r.info["stage_info"][1]["found_true_minimum"]), to_find, q["VI"])
    return StageStatistics(**d, refined_N=_spread([r.info["refined_N"] for r in runs]),
                           sqrtN_eps=(math.sqrt(n) + math.sqrt(refined)) * eps,
                           budget=dh_budget(n) + dh_budget(refined), seed0=_run(runs[0]))


def _quantum(cfg: Config, log: _Log, eps: float, n: int) -> QuantumSection:
    S, SA = cfg.seeds, cfg.aer_seeds
    iv = log.step(f"Method IV: Dürr–Høyer over all of paper-A (ideal backend), {S} seeds", lambda: _method_iv(cfg, log, eps))
    aer = log.step(f"Method IV on Aer: gate-level circuits, {_aer_instance().space.size}-state paper-A instance, {SA} seeds",
                   lambda: _method_iv_aer(cfg, log, eps))
    v = log.step(f"Method V: Dürr–Høyer over {n} random states (ideal), {S} seeds", lambda: _method_v(cfg, log, eps, n))
    vi = log.step(f"Method VI: Method V, then Dürr–Høyer over the refined grid (ideal), {S} seeds",
                  lambda: _method_vi(cfg, log, eps, n))
    return QuantumSection(method_iv=iv, aer=aer, method_v=v, method_vi=vi, paper_epsilon=eps)


# ------------------------------------------------------------------ section 3: Examples G-I
def _iso_state(p: Problem, x: Any) -> IsoState:
    d = p.describe(np.asarray(x, dtype=float))
    coef = d.get("coefficients")
    return IsoState(x=tuple(float(v) for v in x), area=d["area"], error_percent=d["error_percent"],
                    rmse_vs_semicircle=d.get("rmse_vs_semicircle"), feasible=bool(d["feasible"]),
                    coefficients=None if coef is None else tuple(coef))


def _iso_base(p: Problem) -> dict[str, Any]:
    rec = _paper(p)
    ref = p.reference()
    return {"N_free": p.space.size, "paper_size": rec.size, "levels": tuple(p.space.levels), "grid_step": _grid_step(p),
            "reference_area": ref.get("objective"),
            "paper": IsoPaper(x=rec.x, area=rec.objective, error_percent=rec.error_percent,
                              quantum_cost_formula=rec.extra.get("quantum_cost_formula"))}


def _paper_cost(p: Problem) -> float:
    return _formula_value(_paper(p).extra["quantum_cost_formula"])


def _example_g(cfg: Config, log: _Log, eps: float) -> IsoExample:
    p = get_problem("paper-G")
    r = exhaustive(p, progress=False)
    st = dh_statistics(p, cfg.seeds, backend="ideal", progress=log.bar("Dürr–Høyer on paper-G", cfg.seeds))
    return IsoExample(**_iso_base(p), method="exhaustive", result=_run(r), qtraj=_iso_state(p, r.x),
                      method_iv=_dh_summary(st, eps, _paper_cost(p)))


def _example_h(cfg: Config, eps: float) -> IsoExample:
    p = get_problem("paper-H")
    bb = solve(p, "branch-and-bound", progress=False)
    if cfg.quick:
        r, method = bb, "branch-and-bound (quick run: no exhaustive search)"
    else:
        r, method = exhaustive(p, progress=cfg.progress), "exhaustive"
    return IsoExample(**_iso_base(p), branch_and_bound=BranchAndBoundRun(result=_run(bb), certified=bb.info.get("certified")),
                      method=method, result=_run(r), qtraj=_iso_state(p, r.x),
                      method_iv=_dh_summary(rank_model_statistics(p.space.size, cfg.seeds), eps, _paper_cost(p)))


def _example_i(cfg: Config, eps: float) -> IsoExample:
    p = get_problem("paper-I")
    hy = hybrid(p, rng=0)
    seed0 = IsoHybrid(result=_run(hy), qtraj=_iso_state(p, hy.x))
    iv = _dh_summary(rank_model_statistics(p.space.size, cfg.seeds), eps, _paper_cost(p))
    if cfg.certify:
        bb = solve(p, "branch-and-bound", progress=cfg.progress)
        return IsoExample(**_iso_base(p), hybrid_seed0=seed0, method="branch-and-bound (certified, rerun)",
                          result=_run(bb), certified=bb.info.get("certified"), qtraj=_iso_state(p, bb.x), method_iv=iv)
    center = np.asarray(CERTIFIED_I, dtype=float)
    step = _grid_step(p)
    win = p.with_space(SearchSpace([np.round(c + step * np.arange(-2, 3), 12) for c in center], names=p.space.names),
                       name="paper-I/window")
    w = exhaustive(win, progress=False)
    return IsoExample(
        **_iso_base(p), hybrid_seed0=seed0,
        method="certified state checked (window search; --certify reruns branch and bound)",
        window=WindowCheck(N=win.space.size, best=tuple(w.x), area=-w.fun,
                           is_certified_state=bool(np.allclose(w.x, center, atol=1e-9))),
        hybrid_does_not_beat=bool(hy.fun >= p.accurate_cost(center) - 1e-12),
        qtraj=_iso_state(p, CERTIFIED_I), method_iv=iv)


def _isoperimetric(cfg: Config, log: _Log, eps: float) -> IsoperimetricSection:
    S = cfg.seeds
    g = log.step(f"paper-G: exhaustive search and Dürr–Høyer (ideal, {S} seeds)", lambda: _example_g(cfg, log, eps))
    H = get_problem("paper-H")
    label = "branch and bound" if cfg.quick else f"exhaustive search over {sci(H.space.size, 3)} states (~3 min) and branch and bound"
    h = log.step(f"paper-H: {label}", lambda: _example_h(cfg, eps))
    label = "certified branch and bound (~25 min)" if cfg.certify else "hybrid search; certified optimum checked"
    i = log.step(f"paper-I: {label}", lambda: _example_i(cfg, eps))
    return IsoperimetricSection(paper_g=g, paper_h=h, paper_i=i)


# ------------------------------------------------------------------ section 4: moon landing
def _moon_state(p: Problem, x: Any) -> MoonState:
    return _pick(MoonState, p.describe(np.asarray(x, dtype=float)))


def _lowest_height(p: Any, x: Any, a1: float, horizon: float) -> float:
    """The lowest height of state ``x`` flown with control ``a1`` (the turning point, v = 0)."""
    from scipy.optimize import brentq

    t = np.linspace(0.0, horizon, 20001)
    h, v, _ = p.state_at(x, t, a1=a1)
    i = int(np.nanargmin(h))
    if 0 < i < t.size - 1 and v[i - 1] < 0 < v[i + 1]:
        tv = brentq(lambda s: float(p.state_at(x, [s], a1=a1)[1][0]), t[i - 1], t[i + 1])
        return float(p.state_at(x, [tv], a1=a1)[0][0])
    return float(h[i])


def _moon_exact() -> MoonExact:
    p = get_problem("paper-moon")
    rec = _paper(p)
    r = solve(p, "exact", progress=False)
    a1, tau = float(rec.extra["a1"]), float(rec.extra["tau"])
    return MoonExact(
        N=p.space.size, levels=tuple(p.space.levels), control_max=float(max(np.max(v) for v in p.space.values[:3])),
        result=_run(r), qtraj=_moon_state(p, r.x), reference=_pick(MoonReference, p.reference()),
        paper=MoonPaper(x=rec.x, mass=rec.objective, a1=a1, tau=tau,
                        control_set=_printed(rec.extra["note"], r"(\{[^}]*\})", "the printed control set")),
        paper_state_qtraj=_moon_state(p, rec.x),
        printed_a1_lowest_height=_lowest_height(p, rec.x, a1, 2 * tau))


def _moon_switch() -> MoonSwitch:
    q = get_problem("paper-moon-switch")
    r = solve(q, "exact", progress=False)
    return MoonSwitch(N=q.space.size, result=_run(r), qtraj=_moon_state(q, r.x))


def _moon_classical(cfg: Config, log: _Log, seeds: int) -> MoonClassical:
    p = get_problem("paper-moon")
    n = p.search_defaults.n_samples(None, p.space.size)
    rr = _seed_runs(lambda s: random_search(p, n, rng=s), seeds, log.bar("moon: random search", seeds))
    hh = _seed_runs(lambda s: hybrid(p, n, rng=s), seeds, log.bar("moon: hybrid search", seeds))
    return MoonClassical(
        seeds=seeds, samples=n,
        method_ii=MassAndEvaluations(mass=_spread([r.objective for r in rr]), nfev=_spread([r.nfev for r in rr])),
        method_iii=MassAndEvaluations(mass=_spread([r.objective for r in hh]), nfev=_spread([r.nfev for r in hh])))


def _moon_reduced_instance() -> Problem:
    return get_problem("paper-moon", step=0.149)


def _moon_quantum(cfg: Config, log: _Log, eps: float) -> MoonQuantum:
    p, small = get_problem("paper-moon"), _moon_reduced_instance()
    S = cfg.seeds
    ex = solve(small, "exact", progress=False)
    st = dh_statistics(small, S, backend="ideal", progress=log.bar(f"moon: Dürr–Høyer ({grid_power(small.space.levels)})", S))
    rm = rank_model_statistics(p.space.size, S)
    step = float(small.space.values[0][1] - small.space.values[0][0])
    return MoonQuantum(
        reduced=MoonReduced(grid=f"step {round(step, 12):g} ({small.space.levels[0]} values per control)",
                            N=small.space.size, exhaustive=_run(ex), method_iv=_dh_summary(st, eps)),
        full_rank_model=_dh_summary(rm, eps, math.sqrt(p.space.size) * eps))


def _moon(cfg: Config, log: _Log, eps: float) -> MoonSection:
    S = cfg.seeds
    full = grid_power(get_problem("paper-moon").space.levels)
    exact = log.step(f"moon landing: exact search over {full} states (Method I)", _moon_exact)
    switch = log.step("moon landing with switching times searched (remark 2): exhaustive", _moon_switch)
    SM = max(5, S // 5)
    classical = log.step(f"moon landing: random and hybrid search (Methods II, III), {SM} seeds",
                         lambda: _moon_classical(cfg, log, SM))
    small = grid_power(_moon_reduced_instance().space.levels)
    quantum = log.step(f"moon landing: Dürr–Høyer (ideal on a {small} grid; rank model on {full}), {S} seeds",
                       lambda: _moon_quantum(cfg, log, eps))
    return MoonSection(exact=exact, switch=switch, classical=classical, quantum=quantum)


# ------------------------------------------------------------------ section 5: what a quantum search costs
#: the instances of the resources section: preset, label, the small grids searched exhaustively for the figure
RESOURCE_PRESETS: tuple[tuple[str, str, tuple[int, ...]], ...] = (
    ("paper-A", "A", (11, 21, 31)),
    ("paper-D", "D", (11, 21, 41)),
    ("paper-G", "G", (21, 41, 61)),
    ("paper-H", "H", (5, 9, 13)),
    ("paper-I", "I", (3, 5, 7)),
    ("paper-moon", "moon landing", (11, 21, 41)),
    ("pwl-5", "pwl-5 (A's grid, straight pieces)", (11, 21, 31)),
)


def _calls_of(s: DHSummary) -> dict[str, Any]:
    src = "rank model" if "rank" in s.backend else f"measured, {s.backend} backend"
    return {"mean_calls_to_find": s.mean_calls_to_find, "mean_calls_spent": s.mean_calls_spent,
            "mean_rounds": s.mean_rounds, "source": f"{src}, {s.seeds} seeds"}


def _oracle_cost(o: Any) -> OracleCost:
    if not o.available:
        return OracleCost(family=o.family, available=False, reason=o.reason, source=None, qubits=None,
                          cnots_per_call=None, rotations_per_call=None, t_per_call=None, toffolis_per_call=None,
                          depth_per_call=None, t_per_run_to_find=None, t_per_run_spent=None, precision=None,
                          t_per_rotation=None, code_distance=None, physical_qubits=None, limited_by=None,
                          wall_to_find_s=None, wall_spent_s=None, word_bits=None, precision_from=None)
    pc, ws = o.per_call, o.wall_time["spent"]
    wf = o.wall_time["to_find"]
    return OracleCost(
        family=o.family, available=True, reason=None, source=o.source, qubits=int(o.qubits["total"]),
        cnots_per_call=pc["cx"], rotations_per_call=pc["rz_arbitrary"], t_per_call=pc["t_count"],
        toffolis_per_call=pc["toffolis"], depth_per_call=pc["depth"], t_per_run_to_find=o.per_run["to_find"]["t_count"],
        t_per_run_spent=o.per_run["spent"]["t_count"], precision=o.precision, t_per_rotation=o.t_per_rotation,
        code_distance=int(ws["code_distance"]), physical_qubits=int(ws["physical_qubits"]), limited_by=str(ws["limited_by"]),
        wall_to_find_s=float(wf.get("wall_time_with_table_s", wf["wall_time_s"])),
        wall_spent_s=float(ws.get("wall_time_with_table_s", ws["wall_time_s"])),
        word_bits=o.details.get("word_bits"), precision_from=o.details.get("precision_from"))


def _resource_inputs(name: str, sec: Sections, cfg: Config) -> dict[str, Any]:
    """Dürr–Høyer's calls, the classical time and the best state of one instance, from the measured sections."""
    from ..estimation import measure_classical

    p = get_problem(name)
    b, iso, moon = sec.brachistochrone, sec.isoperimetric, sec.moon
    calls: dict[str, Any] | None = None
    reference: Any = None
    best: tuple[float | None, str | None] = (None, None)
    timed: tuple[float, str] | None = None
    if name == "paper-A":
        calls, timed = _calls_of(sec.quantum.method_iv), (b.paper_a.result.wall_time_s, "section 1")
    elif name == "paper-D":
        timed = (b.paper_d.result.wall_time_s, "section 1")
    elif name == "paper-G":
        g = iso.paper_g
        calls = _calls_of(g.method_iv)
        if g.result is not None and g.method == "exhaustive":
            timed = (g.result.wall_time_s, "section 3")
    elif name == "paper-H":
        h = iso.paper_h
        calls, reference = _calls_of(h.method_iv), h.qtraj.x
        if h.result is not None and h.method == "exhaustive":
            timed = (h.result.wall_time_s, "section 3")
        if h.branch_and_bound is not None:
            best = (h.branch_and_bound.result.wall_time_s, "branch and bound (certified), section 3")
    elif name == "paper-I":
        i = iso.paper_i
        calls, reference = _calls_of(i.method_iv), i.qtraj.x
        if i.result is not None and i.certified:
            best = (i.result.wall_time_s, "branch and bound (certified)")
    elif name == "paper-moon":
        calls = _calls_of(moon.quantum.full_rank_model)
        best = (moon.exact.result.wall_time_s, "exact search with proven pruning, section 4")
    if calls is None:
        calls = _calls_of(_dh_summary(rank_model_statistics(p.space.size, cfg.seeds), paper_epsilon()))
    if timed is not None:
        cl: dict[str, Any] = {"time_s": timed[0], "measured": True, "method": f"exhaustive (Method I), measured in {timed[1]}",
                              "states_per_s": p.space.size / timed[0], "N": p.space.size}
        if reference is None:  # the finalists of an exhaustive search give the best two states
            cl["result"] = measure_classical(p)["result"]
    else:
        cl = measure_classical(p)
    return {"problem": p, "calls": calls, "classical": cl, "reference": reference, "best": best}


def _factory(name: str) -> Callable[[int], Problem]:
    """The preset ``name`` refined to ``L`` values per variable (the scans' problem factory)."""
    return lambda L: get_problem(name, levels=L)


def _scan(name: str, label: str, small: Sequence[int], est: Any, cfg: Config, top: float) -> CostScan:
    from ..estimation import cost_against_n, measure_classical
    from ..quantum.counts import arithmetic_precision

    p = get_problem(name)
    D = p.space.ndim
    rate = float(est.classical["states_per_s"])
    L0 = int(round(p.space.size ** (1.0 / D)))
    ar = est.oracles["arithmetic"]
    # no scan without the family's cost model (a circuit counted at this size only has no word_bits of the model)
    aref = None if not (ar.available and "word_bits" in ar.details) else {
        "word_bits": ar.details["word_bits"], "fraction_bits": ar.details["fraction_bits"], "levels": L0}
    meas_s, meas_N, meas_w = [], [], []
    for L in small:
        q = get_problem(name, levels=L)
        m = measure_classical(q, max_seconds=30.0)
        meas_s.append(float(m["time_s"]))
        meas_N.append(float(q.space.size))
        w = None
        if aref is not None and m["result"] is not None:
            from ..estimation.classical_time import distinct_two, finalists

            two = distinct_two(finalists(q, m["result"]))
            if two is not None:
                w = int(arithmetic_precision(q, two)["word_bits"])
        meas_w.append(w)
    levels = sorted({*small, L0, *(int(round(L0 * 10 ** (k / 2))) for k in range(1, 40) if (L0 * 10 ** (k / 2)) ** D <= top)})
    table_levels = set(small) | {L0} if not cfg.quick else {L0}
    fams = ["table", "arithmetic"] + (["separable"] if p.separable_terms() is not None else [])
    q_s: dict[str, list[float | None]] = {f"{f}/{k}": [] for f in fams for k in ("to_find", "spent")}
    words: list[int | None] = []
    for L in levels:
        use = [f for f in fams if (f == "arithmetic" and aref is not None) or (f != "arithmetic" and L in table_levels)]
        pt = cost_against_n(_factory(name), [L], reference=p, calls_ref=est.calls, classical_rate=rate, families=use,
                            arith_ref=aref)[0]
        for f in fams:
            for k in ("to_find", "spent"):
                v = pt.quantum_s.get(f)
                q_s[f"{f}/{k}"].append(None if v is None else float(v[k]))
        words.append(pt.word_bits)
    Ns = [float(L) ** D for L in levels]
    return CostScan(preset=name, example=label, D=D, rate=rate, levels=tuple(levels), N=tuple(Ns),
                    classical_s=tuple(n / rate for n in Ns), quantum_s={k: tuple(v) for k, v in q_s.items()},
                    word_bits=tuple(words), measured_levels=tuple(small), measured_N=tuple(meas_N),
                    measured_s=tuple(meas_s), measured_word_bits=tuple(meas_w))


def _crossovers(name: str, est: Any, quick: bool = False) -> list[Crossover]:
    from ..estimation import crossover

    p = get_problem(name)
    D = p.space.ndim
    L0 = int(round(p.space.size ** (1.0 / D)))
    rate = float(est.classical["states_per_s"])
    out = []
    for fam, o in est.oracles.items():
        if not o.available:
            out.append(Crossover(preset=name, family=fam, key="spent", N=None, levels=None, quantum_s=None,
                                 classical_s=None, reason=f"no {fam} oracle: {o.reason}"))
            continue
        aref = None
        if fam == "arithmetic":
            if "word_bits" not in o.details:  # counted from its circuit at this size, no cost model to scan in N
                out.append(Crossover(preset=name, family=fam, key="spent", N=None, levels=None, quantum_s=None,
                                     classical_s=None, reason="no arithmetic cost model to scan in N (the circuit "
                                     "is counted at this size only)"))
                continue
            aref = {"word_bits": o.details["word_bits"], "fraction_bits": o.details["fraction_bits"], "levels": L0}
        for key in (("spent", "to_find") if fam == "arithmetic" and not quick else ("spent",)):
            c = crossover(_factory(name), fam, reference=p, calls_ref=est.calls, classical_rate=rate, arith_ref=aref,
                          key=key, max_N=1e9 if fam == "separable" else 1e80)
            out.append(Crossover(preset=name, family=fam, key=key, N=c["N"], levels=c.get("levels"),
                                 quantum_s=c.get("quantum_s"), classical_s=c.get("classical_s"), reason=c["reason"]))
    return out


def _resources(cfg: Config, log: _Log, sec: Sections) -> ResourcesSection:
    """Section 5: every instance of :data:`RESOURCE_PRESETS` priced per oracle family, scanned in N, crossed."""
    from ..estimation import TABLE_NOTE, estimate_resources
    from ..quantum.ft_model import FaultTolerantModel

    model = FaultTolerantModel()
    rows, scans, cross = [], [], []
    for name, label, small in RESOURCE_PRESETS:
        inp = _resource_inputs(name, sec, cfg)
        est = estimate_resources(inp["problem"], calls=inp["calls"], classical=inp["classical"], reference=inp["reference"],
                                 model=model, exact_table=not cfg.quick, seeds=cfg.seeds)
        c, cl = est.calls, est.classical
        rows.append(ResourceRow(
            preset=name, example=label, N=est.N, index_qubits=est.index_qubits, calls_to_find=c["mean_calls_to_find"],
            calls_spent=c["mean_calls_spent"], rounds=c["mean_rounds"], calls_source=c["source"],
            classical_s=float(cl["time_s"]), classical_measured=bool(cl["measured"]), classical_method=str(cl["method"]),
            best_classical_s=inp["best"][0], best_classical_method=inp["best"][1],
            oracles=tuple(_oracle_cost(o) for o in est.oracles.values())))
        cr = _crossovers(name, est, cfg.quick)
        top = max([1e27, *(30 * c.N for c in cr if c.N is not None)])  # the figure reaches past the crossovers
        scans.append(_scan(name, label, small, est, cfg, top))
        cross += cr
    return ResourcesSection(model={k: float(v) for k, v in model.to_dict().items()}, rows=tuple(rows), scans=tuple(scans),
                            crossovers=tuple(cross), table_note=TABLE_NOTE)


# ------------------------------------------------------------------ the run
def compute_sections(cfg: Config, log: _Log | None = None) -> Sections:
    """Every measured section (Examples A-F, Methods IV-VI and Aer, G-I, the moon landing)."""
    log = _Log(cfg.progress, total=22) if log is None else log
    eps = paper_epsilon()
    b = _brachistochrone(cfg, log)
    q = _quantum(cfg, log, eps, b.example_e.samples)
    iso = _isoperimetric(cfg, log, eps)
    moon = _moon(cfg, log, eps)
    return Sections(brachistochrone=b, quantum=q, isoperimetric=iso, moon=moon)


def _provenance(cfg: Config, command: str | None, wall: float, steps: Sequence[Step]) -> Provenance:
    from importlib.metadata import version

    return Provenance(
        command=command or ("qtraj reproduce" + (" --quick" if cfg.quick else "") + (" --certify" if cfg.certify else "")),
        qtraj_version=version("qtraj"), date=_dt.date.today().isoformat(), quick=cfg.quick, seeds=cfg.seeds,
        aer_seeds=cfg.aer_seeds, certify=cfg.certify, wall_time_s=wall,
        machine=f"{platform.machine()}, {_cpu_count()} cores", python=platform.python_version(),
        numpy=np.__version__, scipy=version("scipy"), qiskit=version("qiskit"),
        qiskit_aer=version("qiskit-aer"), steps=tuple(steps))


#: what :func:`reproduce` writes inside its output folder (checked before it computes anything)
OUTPUT_ENTRIES = (("figures", "dir"), ("data", "dir"), ("data/reproduction.json", "file"), ("reproduction.md", "file"))


def reproduce(out: str | Path = "docs", *, quick: bool = False, seeds: int | None = None, aer_seeds: int | None = None,
              certify: bool = False, progress: bool = True, command: str | None = None) -> dict[str, Any]:
    """Run the reproduction and write ``out/reproduction.md``, ``out/figures/``, ``out/data/``.

    ``seeds`` (default 100, quick 20) per stochastic row; ``aer_seeds`` (default 100, quick
    10) for the gate-level Aer rows. Returns the data written to the JSON file.
    """
    from ..quantum import grover  # noqa: F401  (imports qiskit up front, not inside a timed step)
    from .figures import RESOURCES_FIGURE, make_figures, resources_figure
    from .render import render_markdown

    S = (20 if quick else 100) if seeds is None else int(seeds)
    SA = (10 if quick else 100) if aer_seeds is None else int(aer_seeds)
    if S < 1 or SA < 1:
        raise ValueError(f"seeds and aer_seeds must be >= 1, got {S} and {SA}")
    outdir = check_output_dir(out, "out", OUTPUT_ENTRIES)  # before any computing
    cfg = Config(seeds=S, aer_seeds=SA, quick=bool(quick), certify=bool(certify), progress=bool(progress))
    log = _Log(cfg.progress, total=22)
    t0 = time.perf_counter()
    sec = compute_sections(cfg, log)
    res = log.step("what a quantum search costs: fault-tolerant resources and the crossover with classical search",
                   lambda: _resources(cfg, log, sec))
    text = tuple(discrepancies(sec))
    # every file is written into a staging folder inside ``out`` and published as one group at
    # the end (qtraj._io.publish): an interrupted or failed run leaves the previous run whole,
    # never figures of one run beside the report of another
    with staging_dir(outdir, out) as stage:
        figs = log.step("figures", lambda: make_figures(sec, stage / "figures"))
        resources_figure(res, stage / "figures" / RESOURCES_FIGURE)
        rep = Reproduction(brachistochrone=sec.brachistochrone, quantum=sec.quantum, isoperimetric=sec.isoperimetric,
                           moon=sec.moon, discrepancies=text, figures=figs,
                           meta=_provenance(cfg, command, time.perf_counter() - t0, log.steps), resources=res)
        clean = json.loads(json.dumps(to_jsonable(rep.to_dict(), nonfinite="null"), default=str))
        write_file(stage / "data" / "reproduction.json", json.dumps(clean, indent=1) + "\n")
        write_file(stage / "reproduction.md", render_markdown(clean))
        moves = [(f, outdir / f.relative_to(stage)) for f in sorted(stage.rglob("*")) if f.is_file()]
        for _, dst in moves:
            dst.parent.mkdir(parents=True, exist_ok=True)
        publish(moves)
    if progress:
        print(f"wrote {outdir / 'reproduction.md'}, {outdir / 'figures'}/, {outdir / 'data' / 'reproduction.json'} "
              f"in {rep.meta.wall_time_s:.0f} s", file=sys.stderr)
    return dict(clean)


def _cpu_count() -> int:
    import os

    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1
